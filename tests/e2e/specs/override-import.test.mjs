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
  // The heights read as a ready irregularity would be a 5.3 m deviation: refused with the reason, whatever
  // the unit, and the record read with the given nominal height stays.
  await d.testid('override-nominal').fill('');
  await d.testid('override-nominal').press('Enter');
  await d.testid('override-kind').selectOption('irregularity');
  await d.testid('override-reread').click();
  assert.match(await d.waitForErrorText(/cannot be one/), /irregularity .* stays within 1 m/);
  await d.testid('override-height-unit').selectOption('m');
  await d.testid('override-reread').click();
  await d.page.waitForFunction(() => /\d m\) cannot be one/.test(document.querySelector('[data-testid=import-error]')?.textContent ?? ''));
  assert.equal(await d.reportValue('nominal-height-removed'), '5300.0 mm');
  // A column the file does not have.
  await d.testid('override-kind').selectOption('');
  await d.testid('override-height-unit').selectOption('');
  await d.testid('override-height-column').fill('7');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  const error = await d.waitForError();
  assert.match(error, /line_a\.csv/);
  assert.match(error, /column 7|7 columns|column/);
  assert.equal(await d.reportValue('nominal-height-removed'), '5300.0 mm', 'the previous record stays');
  // Columns go by name too: a name the header does not have is named, with the names it has.
  await d.testid('override-height-column').fill('x');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  const named = await d.waitForErrorText(/no column named 'x'/);
  assert.match(named, /'chainage_m', 'height_mm'/);
  await d.testid('override-height-column').fill('0');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  assert.match((await d.testid('override-error').textContent()).trim(), /height column: '0' is not a column number from 1.*\(columns are numbered from 1\)/);
  await d.screenshot('data-view-overrides');
  assert.deepEqual(d.consoleErrors, []);
});
