// A person drops the sample measurement on the page: a worker imports it, the report and the plot appear.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { sharedData } from '../lib/paths.mjs';

const open = useDashboard();

test('dropping line_a.csv shows the worker report and draws the record', async () => {
  const d = await open();
  await d.dropFile(join(sharedData, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  assert.equal(await d.reportValue('rows-read'), '16000');
  assert.equal(await d.reportValue('spacing'), '0.25 m');
  assert.equal(await d.reportValue('length'), '3999.75 m');
  assert.match(await d.reportValue('units'), /chainage m, height mm/);
  const ink = await d.plotInk();
  assert.ok(ink.ink > 0.02, `canvas has axes and data, ink ${ink.ink}`);
  assert.ok(ink.blue > 0.002, `the record is drawn in blue, ${ink.blue}`);
  await d.screenshot('data-view-line_a');
  assert.deepEqual(d.consoleErrors, []);
});
