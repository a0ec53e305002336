// A person drops a broken file after a good one: the error names the problem, the good record stays.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();

test('a malformed file shows its error and keeps the previous record', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  const before = await d.plotInk();

  await d.dropText('chainage_m,height_mm\n0,5300\n0.25,5301\n0.5,53O2\n0.75,5300\n', 'broken.csv');
  const error = await d.waitForError();
  assert.match(error, /broken\.csv: line 4, column 2: '53O2' is not a number/);
  assert.equal(await d.reportValue('file'), 'line_a.csv', 'the previous report stays');
  assert.equal(await d.reportValue('rows-read'), '16000');
  assert.deepEqual(await d.plotInk(), before, 'the plot is untouched');
  await d.screenshot('data-view-error');

  await d.dropText('\xff\xfe\x00binary', 'image.png');
  assert.match(await d.waitForErrorText(/image\.png/), /not UTF-8 text/);
  assert.equal(await d.reportValue('file'), 'line_a.csv');
});
