// A person generates sample histories from the paper's Table 1 and from the fit of a cleaned line, and compares
// their PSD with the target.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('Table 1 samples have the PSD RMS, are drawn, and export as a CSV the CLI reads', async () => {
  const d = await open();
  await d.testid('nav-samples').click();
  assert.equal(await d.testid('samples-source').inputValue(), 'song2020', 'no fit yet: Table 1');
  await d.testid('samples-count').fill('abc');
  await d.testid('samples-count').press('Enter');
  await d.testid('samples-run').click();
  assert.match(await text(d, 'samples-error'), /samples: 'abc' is not a whole number of 1 or more/);
  await d.testid('samples-count').fill('12');
  await d.testid('samples-count').press('Enter');
  await d.testid('samples-run').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  // Phases only: each history has the PSD's RMS exactly (Table 1 over 0.5 m to 2 km: about 8 mm).
  const m = (await text(d, 'samples-summary')).match(/^12 histories of 2000 m \(seed \d+\): RMS ([\d.]+) mm each on average; the PSD gives ([\d.]+) mm\.$/);
  assert.ok(m, await text(d, 'samples-summary'));
  assert.equal(m[1], m[2]);
  assert.ok(Number(m[2]) > 5 && Number(m[2]) < 12, m[2]);
  for (const id of ['samples-history', 'samples-psd']) {
    const ink = await d.plotInk(id);
    assert.ok(ink.blue > 0.001, `${id} drawn: ${JSON.stringify(ink)}`);
  }
  const [csv] = await Promise.all([d.page.waitForEvent('download'), d.testid('samples-export').click()]);
  const lines = (await readFile(await csv.path(), 'utf8')).trim().split('\n');
  assert.equal(lines[0], 'chainage_m,cwi_m');
  assert.equal(lines.length, 8001);
  const [png] = await Promise.all([d.page.waitForEvent('download'), d.testid('samples-png').click()]);
  const bytes = await readFile(await png.path());
  assert.equal(bytes.subarray(1, 4).toString('latin1'), 'PNG');
  // Read-outs under the mouse: the history's value, the PSDs at a frequency; the wheel zooms the history.
  await d.pointAt('samples-history', 0.5);
  assert.match(await text(d, 'samples-history-readout'), /^x = [\d.]+ m, CWI = -?[\d.]+ mm$/);
  for (let i = 0; i < 4; i++) await d.page.mouse.wheel(0, -300);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=samples-from]').value !== '');
  await d.pointAt('samples-psd', 0.5);
  const r = (await text(d, 'samples-psd-readout')).match(/^f = ([\d.]+) 1\/m \(wavelength ([\d.]+) m\): mean of the samples ([\d.e+-]+), target ([\d.e+-]+) m\^2\/\(1\/m\)$/);
  assert.ok(r, await text(d, 'samples-psd-readout'));
  assert.ok(Math.abs(Number(r[1]) * Number(r[2]) - 1) < 0.01, 'wavelength is 1/f');
  const ratio = Number(r[3]) / Number(r[4]);
  assert.ok(ratio > 0.3 && ratio < 3, `mean PSD near the target at ${r[1]} 1/m: ratio ${ratio}`);
  await d.screenshot('samples-view-table1');
  assert.deepEqual(d.consoleErrors, []);
});

test('samples from the fit of a cleaned line', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  await d.testid('nav-samples').click();
  assert.equal(await d.testid('samples-source').inputValue(), 'fit');
  await d.testid('samples-run').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  assert.match(await text(d, 'samples-summary'), /^20 histories of 2000 m \(seed 0\)/);
  // A new seed from the browser's randomness: shown in the field, used by the run, named in its summary, kept.
  await d.testid('samples-new-seed').click();
  const seed = await d.testid('samples-seed').inputValue();
  assert.match(seed, /^\d{1,9}$/);
  await d.testid('samples-new-seed').click();
  const another = await d.testid('samples-seed').inputValue();
  assert.notEqual(another, seed, 'two draws differ (equal with odds of one in a billion)');
  await d.testid('samples-run').click();
  await d.page.waitForFunction((s) => document.querySelector('[data-testid=samples-summary]')?.textContent.includes(`(seed ${s})`), another, { timeout: 60000 });
  await d.screenshot('samples-view-fit');
  assert.deepEqual(d.consoleErrors, []);
});
