// A person runs EEMD and looks at the reconstruction from the kept IMFs, with its overlaps shaded and with them
// cut out (the paper's Fig. 6 a and b), and reads values off the IMF small multiples.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('the reconstruction shows its overlaps, the joined record leaves them out, IMFs read out under the mouse', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-eemd').click();
  await d.testid('eemd-trials').fill('8');
  await d.testid('eemd-trials').press('Enter');
  await d.testid('eemd-run').click();
  await d.testid('reconstruction-plot').waitFor({ timeout: 120000 });
  await d.page.waitForTimeout(300);
  for (const id of ['reconstruction-plot', 'joined-plot']) {
    const ink = await d.plotInk(id);
    assert.ok(ink.blue > 0.002, `${id} drawn: ${JSON.stringify(ink)}`);
  }
  // Shaded overlaps: the with-overlaps plot carries a red tint the joined one has not.
  const tint = async (id) => d.testid(id).evaluate((canvas) => {
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i] > 240 && data[i + 1] < 235 && data[i + 1] > 180) n++;
    return n / (data.length / 4);
  });
  assert.ok((await tint('reconstruction-plot')) > 0.005, 'overlaps shaded');
  assert.equal(await tint('joined-plot'), 0, 'no shading once they are cut out');
  // In the middle of the first overlap the read-out names it; the measured value is beside the reconstruction.
  await d.testid('reconstruction-from').fill('1300');
  await d.testid('reconstruction-from').press('Enter');
  await d.testid('reconstruction-to').fill('1450');
  await d.testid('reconstruction-to').press('Enter');
  await d.pointAt('reconstruction-plot', 0.5);
  assert.match(
    await text(d, 'reconstruction-readout'),
    /^x = 13\d\d\.\d\d m: reconstruction -?[\d.]+ mm, measured -?[\d.]+ mm \(overlap 13\d\d-14\d\d m\)$/,
  );
  // The joined record is the record less its two overlaps (about 70 m each), and maps back to chainage.
  await d.pointAt('joined-plot', 0.93);
  const m = (await text(d, 'joined-readout')).match(/^([\d.]+) m along the joined record \(chainage ([\d.]+) m\): -?[\d.]+ mm$/);
  assert.ok(m, await text(d, 'joined-readout'));
  const [along, chainage] = [Number(m[1]), Number(m[2])];
  assert.ok(chainage - along > 120 && chainage - along < 160, `two overlaps cut: ${chainage} - ${along}`);
  // A small multiple reads its IMF out.
  await d.pointAt('imf-plot-6', 0.5, 0.4);
  assert.match(await text(d, 'imf-readout-6'), /^IMF 6 at [\d.]+ m along the record: -?[\d.]+ mm$/);
  await d.screenshot('eemd-view-reconstruction');
  assert.deepEqual(d.consoleErrors, []);
});
