// A person reloads the page, or sends a project file to a colleague: the record and the fit come back.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';
import { waitForSaved } from '../lib/kept.mjs';

const open = useDashboard();

async function cleanAndEdit(d) {
  await d.dropFile(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  await d.testid('nav-psd').click();
  await d.testid('psd-edges').fill('0.05, 0.09');
  await d.testid('psd-edges').press('Enter');
  await d.page.waitForFunction(() => document.querySelector('[data-testid=psd-edges]').value === '0.0500, 0.0900');
  return (await d.testid('psd-b-2').textContent()).trim();
}

async function expectRestored(d, b2) {
  await d.waitForReport('line_b.tsv');
  // The import survey comes back with the record (as `cwi inspect assets/samples/line_b.tsv`: two overlaps).
  assert.match(await d.reportValue('survey'), /^Import survey \(as cwi inspect, before any cleaning\): \d+ spike\(s\), .*; 2 overlap\(s\) at /);
  await d.testid('nav-psd').click();
  await d.testid('psd-table').waitFor({ timeout: 120000 });
  assert.equal(await d.testid('psd-edges').inputValue(), '0.0500, 0.0900');
  // The record is cleaned again with the same seed: the same fit, to the printed digit.
  assert.equal((await d.testid('psd-b-2').textContent()).trim(), b2);
}

test('a reload brings back the record, its cleaning and the edited band edges', async () => {
  const d = await open();
  const b2 = await cleanAndEdit(d);
  // A person reloads once the page has kept the edit (the save runs in a task after the change is drawn; on a
  // loaded machine a reload at once can come before it).
  await waitForSaved(d, ['fit', 'edges'], (e) => e.join() === '0.05,0.09', 'the edited band edges');
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await expectRestored(d, b2);
  await d.screenshot('psd-view-after-reload');
  assert.deepEqual(d.consoleErrors, []);
});

test('a saved project file dropped in a fresh browser restores the session', async () => {
  const d = await open();
  const b2 = await cleanAndEdit(d);
  const [download] = await Promise.all([d.page.waitForEvent('download'), d.testid('project-save').click()]);
  assert.equal(download.suggestedFilename(), 'line_b.cwi-project.json');
  const path = await download.path();
  const fresh = await open();
  await fresh.testid('nav-psd').click();
  await fresh.testid('psd-no-cue').waitFor();
  await fresh.testid('nav-data').click();
  await fresh.dropFile(path, 'line_b.cwi-project.json');
  await expectRestored(fresh, b2);
  assert.deepEqual(fresh.consoleErrors, []);
});

/** Drops a 600 000-sample record (150 km at 0.25 m): about 13 MB as the saved session, over the 5 MB of
 * local storage Chromium gives a site. */
async function dropLong(d) {
  const rows = ['chainage_m,height_mm'];
  for (let i = 0; i < 600000; i++) rows.push(`${(i * 0.25).toFixed(2)},${(5300 + 10 * Math.sin(i / 200)).toFixed(1)}`);
  await d.dropText(rows.join('\n'), 'long.csv');
  await d.waitForReport('long.csv');
}

const saved = (d, file) => d.page.waitForFunction(
  (f) => document.querySelector('[data-testid=project-save]')?.dataset.saved === f, file, { timeout: 60000 });

test('a session too big for local storage is kept in IndexedDB and comes back after a reload', async () => {
  const d = await open();
  await dropLong(d);
  await saved(d, 'long.csv');
  assert.equal(await d.testid('keep-warning').count(), 0);
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.waitForReport('long.csv');
  assert.equal(await d.reportValue('samples'), '600000');
  assert.deepEqual(d.consoleErrors, []);
});

test('a session the browser refuses says so, and a reload never brings back the one before it', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  await saved(d, 'line_b.tsv');
  // From here the browser refuses every write as over its quota (as a full disk or a tight quota would).
  await d.page.evaluate(() => {
    IDBObjectStore.prototype.put = function () {
      throw new DOMException('the quota is exceeded', 'QuotaExceededError');
    };
  });
  await dropLong(d);
  await saved(d, 'refused');
  assert.match(await d.testid('keep-warning').textContent(), /^the session \(1\d\.\d MB\) could not be kept in this browser \(IndexedDB: QuotaExceededError.*\): save a project file to keep it \(the copy kept before was removed: a reload starts afresh/);
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.page.waitForTimeout(1000);
  assert.equal(await d.testid('report-file').count(), 0, 'no record comes back: neither long.csv nor the older line_b.tsv');
  assert.deepEqual(d.consoleErrors, []);
});

test('the Samples, Catenary, Dynamics and Campaign results come back after a reload, the same', async () => {
  const d = await open();
  const text = async (id) => (await d.testid(id).textContent()).trim();
  const type = async (id, value) => {
    await d.testid(id).fill(value);
    await d.testid(id).press('Enter');
  };
  await d.testid('nav-samples').click();
  await type('samples-count', '3');
  await d.testid('samples-run').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-catenary').click();
  await type('catenary-seed', '5');
  await d.testid('catenary-run').click();
  await d.testid('catenary-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-dynamics').click();
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-campaign').click();
  await d.testid('campaign-catenary').selectOption('en50318');
  await d.testid('campaign-pantograph').selectOption('en50318');
  await type('campaign-speeds', '250');
  await type('campaign-samples', '2');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => /^3 of 3 runs/.test(document.querySelector('[data-testid=campaign-progress-text]')?.textContent ?? ''), null, { timeout: 60000 });
  const before = { campaign: await d.testid('campaign-table').textContent() };
  await d.testid('nav-samples').click();
  before.samples = await text('samples-summary');
  await d.testid('nav-catenary').click();
  before.catenary = await text('catenary-summary');
  await d.testid('nav-dynamics').click();
  before.dynamics = await text('dynamics-summary');

  await d.page.waitForTimeout(300);
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.testid('nav-samples').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  assert.equal(await text('samples-summary'), before.samples);
  await d.testid('nav-catenary').click();
  await d.testid('catenary-summary').waitFor({ timeout: 60000 });
  assert.equal(await text('catenary-summary'), before.catenary);
  await d.testid('nav-dynamics').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  assert.equal(await text('dynamics-summary'), before.dynamics);
  await d.testid('nav-campaign').click();
  assert.equal(await d.testid('campaign-table').textContent(), before.campaign);
  assert.match(await text('campaign-progress-text'), /^3 of 3 runs/);
  assert.deepEqual(d.consoleErrors, []);
});

test('the EEMD view keeps its inputs, and a reload cleans the record again with them and the IMF choice', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  await d.testid('nav-eemd').click();
  for (const [id, value] of [['eemd-trials', '8'], ['eemd-seed', '3'], ['eemd-noise', '0.3']]) {
    await d.testid(id).fill(value);
    await d.testid(id).press('Enter');
  }
  await d.testid('eemd-stop').selectOption('snumber');
  await d.testid('eemd-run').click();
  await d.testid('imf-list').waitFor({ timeout: 120000 });
  await d.testid('imf-keep-4').uncheck();
  await d.page.waitForFunction(() => !/IMFs 4,/.test(document.querySelector('[data-testid=eemd-kept]').textContent));
  const squares = () => d.page.$$eval('[data-testid=imf-list] .imf', (rows) => rows.map((r) => r.dataset.meanSquare));
  const before = { kept: await d.testid('eemd-kept').textContent(), squares: await squares() };
  await d.testid('nav-data').click();
  await d.testid('nav-eemd').click();
  const inputs = async () => [await d.testid('eemd-trials').inputValue(), await d.testid('eemd-seed').inputValue(),
    await d.testid('eemd-noise').inputValue(), await d.testid('eemd-stop').inputValue()];
  assert.deepEqual(await inputs(), ['8', '3', '0.3', 'snumber'], 'the view left and opened again');
  await d.page.waitForTimeout(1000);
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.waitForReport('line_b.tsv');
  await d.testid('nav-eemd').click();
  await d.testid('imf-list').waitFor({ timeout: 120000 });
  assert.deepEqual(await inputs(), ['8', '3', '0.3', 'snumber'], 'after a reload');
  assert.equal(await d.testid('eemd-kept').textContent(), before.kept, 'the IMF choice');
  assert.deepEqual(await squares(), before.squares, 'the same IMFs, bit for bit: the same trials, seed, noise and stop');
  assert.deepEqual(d.consoleErrors, []);
});
