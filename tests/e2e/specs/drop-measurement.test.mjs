// A person drops the sample measurement on the page: a worker imports it, the report and the plot appear.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();

test('dropping line_a.csv shows the worker report and draws the record', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  assert.equal(await d.reportValue('rows-read'), '16000');
  assert.equal(await d.reportValue('spacing'), '0.25 m');
  assert.equal(await d.reportValue('length'), '3999.75 m');
  assert.match(await d.reportValue('units'), /chainage m, height mm/);
  // What the import survey finds, as `cwi inspect assets/samples/line_a.csv` says: 34 spikes, two overlaps.
  assert.match(await d.reportValue('survey'), /^Import survey \(as cwi inspect, before any cleaning\): 34 spike\(s\), the largest .* mm at [\d.]+ m; 2 overlap\(s\) at 1338\.2-1405\.0 m, 2736\.5-2805\.0 m\./);
  const ink = await d.plotInk();
  assert.ok(ink.ink > 0.02, `canvas has axes and data, ink ${ink.ink}`);
  assert.ok(ink.blue > 0.002, `the record is drawn in blue, ${ink.blue}`);
  await d.screenshot('data-view-line_a');
  // Hovering reads the record off under the mouse, in the plot's units.
  await d.testid('record-plot').scrollIntoViewIfNeeded();
  const box = await d.testid('record-plot').boundingBox();
  await d.page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  assert.match((await d.testid('data-readout').textContent()).trim(), /^x = \d+\.\d\d m, CWI = -?\d+\.\d mm$/);
  // Zooming on the first overlap (1338-1406 m) by typing the window.
  await d.testid('data-from').fill('1300');
  await d.testid('data-from').press('Enter');
  await d.testid('data-to').fill('1450');
  await d.testid('data-to').press('Enter');
  await d.page.mouse.move(box.x + box.width * 0.1, box.y + box.height / 2);
  const m = (await d.testid('data-readout').textContent()).match(/^x = ([\d.]+) m/);
  assert.ok(m && Number(m[1]) >= 1300 && Number(m[1]) < 1320, `left of the zoomed plot: ${m && m[1]}`);
  await d.screenshot('data-view-line_a-zoomed');
  assert.deepEqual(d.consoleErrors, []);
});
