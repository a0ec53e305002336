// A person corrects what the importer guessed: a given nominal height, the column read as a ready irregularity;
// a bad override names the problem and keeps the record.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();

test('overrides read the same file again; a bad one keeps the record', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  assert.equal(await d.reportValue('nominal-height-removed'), '5298.1 mm');
  await d.page.locator('[data-testid=import-overrides] summary').click();
  await d.testid('override-nominal').fill('5300');
  await d.testid('override-nominal').press('Enter');
  await d.testid('override-reread').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=report-nominal-height-removed]')?.textContent === '5300.0 mm');
  // The height column read as a ready irregularity in m: nothing is removed.
  await d.testid('override-nominal').fill('');
  await d.testid('override-nominal').press('Enter');
  await d.testid('override-kind').selectOption('irregularity');
  await d.testid('override-height-unit').selectOption('m');
  await d.testid('override-reread').click();
  await d.page.waitForFunction(() => /irregularity/.test(document.querySelector('[data-testid=report-units]')?.textContent ?? ''));
  assert.equal(await d.reportValue('nominal-height-removed'), '0.0 mm');
  // A column the file does not have.
  await d.testid('override-kind').selectOption('');
  await d.testid('override-height-unit').selectOption('');
  await d.testid('override-height-column').fill('7');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  const error = await d.waitForError();
  assert.match(error, /line_a\.csv/);
  assert.match(error, /column 7|7 columns|column/);
  assert.match(await d.reportValue('units'), /irregularity/, 'the previous record stays');
  await d.testid('override-height-column').fill('x');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  assert.match((await d.testid('override-error').textContent()).trim(), /height column: 'x' is not a column number/);
  await d.screenshot('data-view-overrides');
  assert.deepEqual(d.consoleErrors, []);
});
