// A person drops a 250 km inspection export sampled every 0.05 m (5 000 001 rows, 88 MB, km and m with
// semicolons): it imports, plots, is kept across a reload (IndexedDB: it is twenty times what local storage
// takes) and is cleaned section by section with the memory of one section a worker.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { basename } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { BAYS, SPAN_M, longRecord } from '../lib/long-record.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('a 250 km record at 0.05 m imports, plots, survives a reload and is cleaned in sections', async () => {
  const path = await longRecord();
  const name = basename(path);
  const d = await open();
  await d.pickFile(path);
  await d.page.waitForFunction((f) => document.querySelector('[data-testid=report-file]')?.textContent === f, name, { timeout: 180000 });
  assert.equal(await d.reportValue('rows-read'), '5000001');
  assert.equal(await d.reportValue('spacing'), '0.05 m');
  assert.equal(await d.reportValue('length'), '250000.00 m');
  assert.match(await d.reportValue('units'), /chainage km, height m/);
  // An overlap every 1.5 km, 700-780 m into each: the first eight named, the rest counted.
  assert.match(await d.reportValue('survey'), /; 167 overlap\(s\) at 70\d\.\d-7[78]\d\.\d m, 22\d\d\.\d-22\d\d\.\d m, .* and 159 more\./);
  const ink = await d.plotInk();
  assert.ok(ink.blue > 0.01, `the whole record is drawn (decimated): ${JSON.stringify(ink)}`);
  await d.screenshot('data-view-250km');

  // Kept for the next visit (about 110 MB of JSON), and back after a reload.
  await d.page.waitForFunction((f) => document.querySelector('[data-testid=project-save]')?.dataset.saved === f, name, { timeout: 120000 });
  assert.equal(await d.testid('keep-warning').count(), 0);
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.page.waitForFunction((f) => document.querySelector('[data-testid=report-file]')?.textContent === f, name, { timeout: 120000 });
  assert.equal(await d.reportValue('samples'), '5000001');

  // Cleaned in sections of 2^18 samples, two trials each to keep the test short.
  await d.testid('nav-eemd').click();
  await d.testid('eemd-trials').fill('2');
  await d.testid('eemd-trials').press('Enter');
  await d.testid('eemd-run').click();
  await d.testid('eemd-sections').waitFor({ timeout: 300000 });
  assert.match(await text(d, 'eemd-progress-text'), /^20 of 20 sections in [\d.]+ s$/);
  const note = await text(d, 'eemd-sections');
  assert.match(note, /cleaned in 20 sections, each decomposed with 200 m beyond its ends, each keeping its IMFs of 4 m and longer; every section kept the same IMFs/);
  assert.match(note, /The IMFs below are section 1's \(0\.000-12\.700 km\)/);
  assert.match(note, /cwi envelope --section-samples 262144/);
  assert.equal(await d.testid('imf-keep-1').isDisabled(), true, 'IMFs are chosen by wavelength in every section');
  await d.screenshot('eemd-view-250km');

  await d.testid('nav-envelope').click();
  assert.match(await text(d, 'envelope-overlaps'), /^70\d-7[78]\d m, 22\d\d-22\d\d m, .* and 159 more$/);
  const interval = Number((await text(d, 'envelope-interval')).replace(/ m$/, ''));
  assert.ok(Math.abs(interval - SPAN_M / BAYS) < 0.2, `dropper interval ${interval} m, the wire's ${SPAN_M / BAYS} m`);
  assert.equal(await text(d, 'envelope-span'), `${SPAN_M.toFixed(2)} m`);
  await d.screenshot('envelope-view-250km');
  await d.testid('nav-psd').click();
  await d.testid('psd-table').waitFor({ timeout: 60000 });
  assert.deepEqual(d.consoleErrors, []);
});
