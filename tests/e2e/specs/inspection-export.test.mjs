// A person drops what an inspection car exported (preamble, km+m chainage, 22 Finnish columns, two wires):
// it imports without overrides, the report names the columns, the metadata and the side channels, and the
// second wire is drawn at its overlap. A file whose height column cannot be told apart asks, and the answer
// imports it; a "height" that holds speeds is refused. The record in view stays until an import succeeds.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo } from '../lib/paths.mjs';

const open = useDashboard();
const exports = join(repo, 'tests/fixtures/exports');

/** Share of the record plot's pixels in the second wire's orange. */
async function orange(d) {
  return d.testid('record-plot').evaluate((canvas) => {
    const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i] > 200 && data[i + 1] > 90 && data[i + 1] < 150 && data[i + 2] < 60) n++;
    return n / (data.length / 4);
  });
}

test('an OHL export imports as it comes: columns by name, km+m, metadata, side channels, the second wire', async () => {
  const d = await open();
  await d.dropFile(join(exports, 'ohl_kvrp.csv'));
  await d.waitForReport('ohl_kvrp.csv');
  assert.equal(await d.reportValue('rows-read'), '4001');
  assert.equal(await d.reportValue('first-chainage'), '193418.000 m');
  assert.equal(await d.reportValue('chainage-column'), "3 'Location [km+m]'");
  assert.equal(await d.reportValue('height-column'), "9 'Over Head Line Geometry and Wear.Korkeus 1 [mm]'");
  const metadata = await d.page.locator('[data-testid=report-metadata]').allTextContents();
  assert.ok(metadata.some((m) => m.includes('run date') && m.includes('03/10/2022 9:12:10 AM')), metadata.join(' / '));
  assert.ok(metadata.some((m) => m.includes('track') && m.includes('006 KVRP 847')), metadata.join(' / '));
  const channels = (await d.testid('report-channels').textContent()).replace(/\s+/g, ' ');
  assert.match(channels, /Korkeus 2 \[mm\]second wire \(overlaps\)/);
  assert.match(channels, /Pylväsnumerosupport marks17 marks/);
  assert.match(channels, /Ajonopeus \[Km\/h\]car speed32\.\d to 33\.\d km\/h/);
  assert.match(await d.testid('import-warnings').textContent(), /reversed/);
  // The overlap, where the second wire is in reach (193 744-193 808 m), is drawn in orange.
  await d.testid('data-from').fill('193700');
  await d.testid('data-from').press('Enter');
  await d.testid('data-to').fill('193850');
  await d.testid('data-to').press('Enter');
  await d.page.waitForTimeout(300);
  const drawn = await orange(d);
  assert.ok(drawn > 0.0003, `the second wire is drawn: ${drawn}`);
  await d.screenshot('data-view-ohl-overlap');
  assert.deepEqual(d.consoleErrors, []);
});

test('two height-like columns stop the import with a question; the answer imports, the record stays meanwhile', async () => {
  const d = await open();
  await d.dropFile(join(exports, 'db_strecke.csv'));
  await d.waitForReport('db_strecke.csv');
  assert.equal(await d.reportValue('units'), 'chainage km, height m (absolute height)');
  await d.dropFile(join(exports, 'two_heights.csv'));
  await d.testid('column-question').waitFor({ timeout: 30000 });
  assert.match(await d.testid('column-question').textContent(), /which column is the contact-wire height\? several columns/);
  assert.equal(await d.page.locator('[data-testid=column-question] polyline').count(), 2, 'a sparkline per candidate');
  assert.match(await d.testid('candidate-2').textContent(), /height_left_mm/);
  assert.equal(await d.reportValue('file'), 'db_strecke.csv', 'the previous record stays while the import asks');
  await d.screenshot('data-view-column-question');
  await d.testid('pick-column-3').click();
  await d.waitForReport('two_heights.csv');
  assert.equal(await d.reportValue('height-column'), "3 'height_right_mm'");
  assert.equal(await d.testid('column-question').count(), 0, 'the question is answered');
  // Asked again, the answer can be typed by name.
  await d.dropFile(join(exports, 'two_heights.csv'));
  await d.testid('column-question').waitFor({ timeout: 30000 });
  await d.page.locator('[data-testid=import-overrides] summary').click();
  await d.testid('override-height-column').fill('height_left_mm');
  await d.testid('override-height-column').press('Enter');
  await d.testid('override-reread').click();
  await d.page.waitForFunction(() => /height_left_mm/.test(document.querySelector('[data-testid=report-height-column]')?.textContent ?? ''));
  assert.deepEqual(d.consoleErrors, []);
});

test('a height column that holds speeds is refused with the reason, and the record stays', async () => {
  const d = await open();
  await d.dropFile(join(exports, 'sncf_pk.txt'));
  await d.waitForReport('sncf_pk.txt');
  await d.dropFile(join(exports, 'speed_as_height.csv'));
  const error = await d.waitForErrorText(/cannot be one/);
  assert.match(error, /column 2 'Height \[m\]' was taken as the contact-wire height \(from its name\)/);
  assert.equal(await d.reportValue('file'), 'sncf_pk.txt');
  assert.deepEqual(d.consoleErrors, []);
});

test('a sensor that lost the wire: its gaps are named as not measured, a tunnel splits the file', async () => {
  const d = await open();
  await d.dropFile(join(exports, 'dropouts.csv'));
  await d.waitForReport('dropouts.csv');
  assert.equal(await d.reportValue('gaps'), '2 not measured (39.0 m in all, each over 2 m: filled but left out of the envelope and the diagnosis, grey on the plot)');
  assert.equal(await d.reportValue('sections'), '2 (the chainage restarts or breaks off); section 1 imported');
  const sections = (await d.testid('report-section-table').textContent()).replace(/\s+/g, ' ');
  assert.match(sections, /2after 400\.2 m not measured4002-6002/);
  const warnings = await d.testid('import-warnings').textContent();
  assert.match(warnings, /gap of 3\.750 m from 3299\.750 m to 3303\.500 m \(line 1216\) not measured/);
  assert.match(warnings, /gap of 35\.250 m/);
  assert.match(warnings, /broken by a gap of 400\.2 m without heights before line 4002/);
  await d.screenshot('data-view-dropouts');
  // The other section, asked for by number.
  await d.page.locator('[data-testid=import-overrides] summary').click();
  await d.testid('override-section').fill('2');
  await d.testid('override-section').dispatchEvent('change');
  await d.testid('override-reread').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=report-first-chainage]')?.textContent === '4400.000 m');
  assert.equal(await d.reportValue('samples'), '2001');
  assert.equal(await d.testid('report-gaps').count(), 0, 'no gap in the tunnel\'s far side');
  assert.deepEqual(d.consoleErrors, []);
});
