// A person cleans the sample line on the workers, reads the dropper pattern off its envelope, then tweaks the
// band fit of the envelope's PSD: typing and dragging band edges, switching the fitting scale, exporting.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();

async function cleanLineA(d) {
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
}

const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('cleaning line_a on the workers finds its overlaps, dropper interval and span', async () => {
  const d = await open();
  await d.testid('nav-envelope').click();
  assert.match(await text(d, 'envelope-no-record'), /Load a record/);
  await d.testid('nav-data').click();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  // The paper's 100 trials go out over all the workers, with progress.
  assert.match(await text(d, 'clean-status'), /^Cleaning on the workers: \d+ of 100 trials in [\d.]+ s/);
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  // The CLI's figures for this file (docs/validation.md): made with 8.25 m droppers and 50 m spans.
  assert.equal(await text(d, 'envelope-interval'), '8.35 m');
  assert.equal(await text(d, 'envelope-span'), '50.00 m');
  assert.match(await text(d, 'envelope-overlaps'), /^13\d\d-14\d\d m, 27\d\d-28\d\d m$/);
  const ink = await d.plotInk('envelope-plot');
  assert.ok(ink.ink > 0.02 && ink.red > 0.001, `cleaned record and red CUE drawn: ${JSON.stringify(ink)}`);
  await d.screenshot('envelope-view-line_a');
  await d.testid('envelope-local').click();
  await d.screenshot('envelope-view-line_a-local');
  // A wider peak window (10 m, above the 8.25 m dropper interval) merges neighbouring dropper points.
  const peaks = Number(await text(d, 'envelope-peaks'));
  await d.testid('envelope-window').evaluate((el) => {
    el.value = '10';
    el.dispatchEvent(new Event('change', { bubbles: true }));
  });
  await d.page.waitForFunction(() => document.querySelector('[data-testid=envelope-window-value]').textContent.trim() === '10.0 m');
  const wider = Number(await text(d, 'envelope-peaks'));
  assert.ok(wider < peaks * 0.9, `10 m window: ${wider} dropper points against ${peaks} with 7 m`);
  assert.deepEqual(d.consoleErrors, []);
});

test('band edges typed or dragged refit the CUE PSD, the scale switch refits, exports carry the fit', async () => {
  const d = await open();
  await cleanLineA(d);
  await d.testid('nav-psd').click();
  await d.testid('psd-table').waitFor();
  assert.equal(await d.page.locator('[data-testid^=psd-row-]').count(), 3);
  const b1 = await text(d, 'psd-b-1');
  assert.ok(Number(b1) > 0, `band 1 b ${b1}`);
  // The fit starts where the record holds ten cycles: 10 / (samples x 0.25 m).
  const from = (await text(d, 'psd-fit-from')).match(/^Fitted from ([\d.]+) 1\/m \(wavelength (\d+) m/);
  assert.ok(from && Number(from[1]) > 0 && Math.abs(Number(from[2]) * Number(from[1]) - 1) < 0.01, await text(d, 'psd-fit-from'));
  const ink = await d.plotInk('psd-plot');
  assert.ok(ink.blue > 0.001 && ink.red > 0.001, `spectrum and fit drawn: ${JSON.stringify(ink)}`);
  await d.screenshot('psd-view-line_a');
  const plotBox = await d.testid('psd-plot').boundingBox();
  await d.page.mouse.move(plotBox.x + plotBox.width * 0.5, plotBox.y + plotBox.height * 0.5);
  assert.match((await text(d, 'psd-readout')), /^f = [\d.]+ 1\/m \(wavelength [\d.]+ m\), PSD [\d.]+e-\d+, fit [\d.]+e-\d+$/);

  // Typed edges: the first band ends at 0.03 1/m instead of 0.04.
  await d.testid('psd-edges').fill('0.03, 0.08');
  await d.testid('psd-edges').press('Enter');
  await d.page.waitForFunction((b) => document.querySelector('[data-testid=psd-b-1]').textContent.trim() !== b, b1);
  assert.equal(await d.testid('psd-edges').inputValue(), '0.0300, 0.0800');

  // A bad edit names the value and keeps the fit.
  const before = await text(d, 'psd-b-2');
  await d.testid('psd-edges').fill('0.03, abc');
  await d.testid('psd-edges').press('Enter');
  assert.match(await text(d, 'psd-error'), /'abc' is not a number/);
  assert.equal(await text(d, 'psd-b-2'), before);

  // Dragging the second edge line (0.08 1/m) to the right on the plot.
  const plot = d.testid('psd-plot');
  const box = await plot.boundingBox();
  const [edgeX, bufferWidth] = await plot.evaluate((canvas) => [canvas.dataset.edge2px ?? null, canvas.width]);
  assert.ok(edgeX !== null, 'the plot tells where the second edge line is');
  const x = box.x + (Number(edgeX) * box.width) / bufferWidth;
  const y = box.y + box.height / 2;
  await d.page.mouse.move(x, y);
  await d.page.mouse.down();
  await d.page.mouse.move(x + 40, y, { steps: 5 });
  await d.page.mouse.up();
  const edges = (await d.testid('psd-edges').inputValue()).split(',').map(Number);
  assert.equal(edges[0], 0.03);
  assert.ok(edges[1] > 0.085, `second edge dragged right: ${edges}`);
  assert.notEqual(await text(d, 'psd-b-2'), before);

  // The paper's scale.
  const loglog = await text(d, 'psd-b-1');
  await d.testid('psd-scale').selectOption('linear');
  await d.page.waitForFunction((b) => document.querySelector('[data-testid=psd-b-1]').textContent.trim() !== b, loglog);

  // Exports: the fit as JSON that cwi generate reads, the table as CSV.
  const [json] = await Promise.all([d.page.waitForEvent('download'), d.testid('psd-export-json').click()]);
  const psd = JSON.parse(await readFile(await json.path(), 'utf8'));
  assert.equal(psd.bands.length, 3);
  assert.equal(psd.bands[1].f_lo, edges[0]);
  assert.equal(psd.bands[1].b.toFixed(3), await text(d, 'psd-b-2'));
  const [csv] = await Promise.all([d.page.waitForEvent('download'), d.testid('psd-export-csv').click()]);
  assert.match(await readFile(await csv.path(), 'utf8'), /^f_lo,f_hi,a,b,/);
  await d.screenshot('psd-view-line_a-edited');
  assert.deepEqual(d.consoleErrors, []);
});
