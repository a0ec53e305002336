// A person without a file of their own loads a bundled sample record from the Data view.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();

test('the bundled samples load as if dropped, each with its own units', async () => {
  const d = await open();
  await d.testid('sample-line_b').click();
  await d.waitForReport('line_b.tsv');
  assert.match(await d.reportValue('units'), /chainage km, height m/);
  assert.equal(await d.reportValue('spacing'), '0.25 m');
  await d.testid('sample-line_a').click();
  await d.waitForReport('line_a.csv');
  assert.equal(await d.reportValue('rows-read'), '16000');
  assert.ok((await d.plotInk()).blue > 0.002, 'the record is drawn');
  assert.deepEqual(d.consoleErrors, []);
});
