// A person explores a long record with the mouse: the wheel zooms about the point under the pointer, a drag
// pans, a double click shows the whole record again; typed limits and the read-out follow.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();
const value = async (d, id) => Number(await d.testid(id).inputValue());
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('wheel zooms the record about the mouse, a drag pans it, a double click shows it whole', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('record-plot').scrollIntoViewIfNeeded();
  const box = await d.testid('record-plot').boundingBox();
  const y = box.y + box.height / 2;
  // The chainage under the pointer before the zoom...
  await d.page.mouse.move(box.x + box.width * 0.5, y);
  const before = Number((await text(d, 'data-readout')).match(/^x = ([\d.]+) m/)[1]);
  assert.equal(await d.testid('data-from').inputValue(), '', 'whole record: no limits typed');
  for (let i = 0; i < 5; i++) await d.page.mouse.wheel(0, -300);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=data-from]').value !== '');
  const [from, to] = [await value(d, 'data-from'), await value(d, 'data-to')];
  assert.ok(to - from < 4000 * 0.2, `five notches in zoom to under a fifth of 4 km: ${from}-${to}`);
  // ...is still under it after the zoom (to the read-out's sample).
  await d.page.mouse.move(box.x + box.width * 0.5 + 1, y);
  await d.page.mouse.move(box.x + box.width * 0.5, y);
  const after = Number((await text(d, 'data-readout')).match(/^x = ([\d.]+) m/)[1]);
  assert.ok(Math.abs(after - before) < (to - from) / 100, `pointer stays on ${before} m: now ${after} m`);
  await d.screenshot('data-view-wheel-zoom');
  // Dragging a quarter of the plot to the left moves the window about a quarter of its width to the right.
  await d.page.mouse.move(box.x + box.width * 0.6, y);
  await d.page.mouse.down();
  await d.page.mouse.move(box.x + box.width * 0.35, y, { steps: 5 });
  await d.page.mouse.up();
  const [from2, to2] = [await value(d, 'data-from'), await value(d, 'data-to')];
  assert.ok(Math.abs(to2 - from2 - (to - from)) < 0.2, `panning keeps the width: ${to - from} then ${to2 - from2}`);
  const shift = (from2 - from) / (to - from);
  assert.ok(shift > 0.2 && shift < 0.3, `moved by ${shift} of the width`);
  // Zooming out past the whole record stops at it; so does a double click.
  await d.page.mouse.dblclick(box.x + box.width * 0.5, y);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=data-from]').value === '');
  for (let i = 0; i < 3; i++) await d.page.mouse.wheel(0, -300);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=data-from]').value !== '');
  for (let i = 0; i < 10; i++) await d.page.mouse.wheel(0, 300);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=data-from]').value === '');
  // A limit that is not a number says so and keeps the window.
  await d.testid('data-from').fill('abc');
  await d.testid('data-from').press('Enter');
  assert.match(await text(d, 'data-range-error'), /from: 'abc' is not a chainage in m/);
  assert.deepEqual(d.consoleErrors, []);
});

test('the envelope zooms and reads out the cleaned record, the CUE and the nearest dropper point', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  await d.pointAt('envelope-plot', 0.3);
  for (let i = 0; i < 8; i++) await d.page.mouse.wheel(0, -300);
  await d.page.waitForFunction(() => document.querySelector('[data-testid=envelope-from]').value !== '');
  const [from, to] = [await value(d, 'envelope-from'), await value(d, 'envelope-to')];
  assert.ok(to - from < 300, `zoomed to ${from}-${to} m`);
  await d.pointAt('envelope-plot', 0.5);
  const m = (await text(d, 'envelope-readout')).match(
    /^x = ([\d.]+) m, cleaned = (-?[\d.]+) mm, CUE = (-?[\d.]+) mm, nearest dropper point ([\d.]+) m$/,
  );
  assert.ok(m, await text(d, 'envelope-readout'));
  const [x, cleaned, cue, dropper] = m.slice(1).map(Number);
  assert.ok(x > from && x < to, `${x} inside ${from}-${to}`);
  assert.ok(cue >= cleaned - 0.05, `the upper envelope lies on or above the cleaned record: ${cue} vs ${cleaned}`);
  assert.ok(Math.abs(dropper - x) < 8.35, `a dropper point within one interval: ${dropper} from ${x}`);
  // Over the first overlap (1338-1406 m) the CUE is cut out.
  await d.testid('envelope-from').fill('1350');
  await d.testid('envelope-from').press('Enter');
  // A start past the current end moves the window there, keeping its width.
  assert.equal(await value(d, 'envelope-from'), 1350);
  assert.ok(Math.abs(await value(d, 'envelope-to') - 1350 - (to - from)) < 0.2);
  await d.testid('envelope-to').fill('1390');
  await d.testid('envelope-to').press('Enter');
  await d.pointAt('envelope-plot', 0.5);
  assert.match(await text(d, 'envelope-readout'), /in an overlap \(cut out\)/);
  await d.screenshot('envelope-view-zoomed-overlap');
  assert.deepEqual(d.consoleErrors, []);
});
