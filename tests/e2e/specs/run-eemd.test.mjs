// A person runs EEMD on the sample line with its trials spread over the workers, cancels a long run, and
// chooses which IMFs to keep.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo, samples } from '../lib/paths.mjs';

const open = useDashboard();
const cli = JSON.parse(await readFile(join(repo, 'tests/e2e/fixtures/line_a_eemd40.json'), 'utf8'));
const text = async (d, id) => (await d.testid(id).textContent()).trim();

async function loadLineA(d) {
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-eemd').click();
}

test('EEMD over all workers gives the CLI IMFs bit for bit, with progress, and IMF choices reach the envelope', async () => {
  const d = await open();
  await loadLineA(d);
  await d.testid('eemd-trials').fill('40');
  await d.testid('eemd-trials').press('Enter');
  await d.testid('eemd-run').click();
  await d.testid('imf-list').waitFor({ timeout: 120000 });
  assert.match(await text(d, 'eemd-progress-text'), /^40 of 40 trials in [\d.]+ s$/);
  const ours = await d.page.$$eval('[data-testid=imf-list] .imf', (rows) => rows.map((r) => Number(r.dataset.meanSquare)));
  assert.deepEqual(ours, cli.mean_square_m2, 'every IMF mean square equals cwi envelope --trials 40, to the last bit');
  assert.equal(await text(d, 'eemd-kept'), `Kept: IMFs ${cli.kept_imfs.join(', ')} and the residue`);
  for (const k of [1, cli.mean_square_m2.length]) {
    const ink = await d.plotInk(`imf-plot-${k}`);
    assert.ok(ink.blue > 0.002, `IMF ${k} drawn: ${JSON.stringify(ink)}`);
  }
  await d.screenshot('eemd-view-line_a');
  // Drop IMF 4 (mean wavelength about 4 m): the reconstruction and its envelope follow.
  await d.testid('imf-keep-4').uncheck();
  await d.page.waitForFunction(() => !/IMFs 4,/.test(document.querySelector('[data-testid=eemd-kept]').textContent));
  await d.testid('nav-envelope').click();
  assert.equal(await text(d, 'envelope-kept'), cli.kept_imfs.filter((k) => k !== 4).join(', '));
  assert.deepEqual(d.consoleErrors, []);
});

test('a long EEMD run stops promptly on Cancel and the page stays usable', async () => {
  const d = await open();
  await loadLineA(d);
  await d.testid('eemd-trials').fill('2000');
  await d.testid('eemd-trials').press('Enter');
  await d.testid('eemd-run').click();
  await d.page.waitForFunction(() => Number(document.querySelector('[data-testid=eemd-progress]')?.value ?? 0) >= 8, null, { timeout: 60000 });
  const t0 = Date.now();
  await d.testid('eemd-cancel').click();
  assert.match(await text(d, 'eemd-status'), /^Cancelled after \d+ trials/);
  // The workers finish at most the block each is on (5 trials), then take new work at once.
  await d.testid('eemd-trials').fill('8');
  await d.testid('eemd-trials').press('Enter');
  await d.testid('eemd-run').click();
  await d.testid('imf-list').waitFor({ timeout: 60000 });
  assert.ok(Date.now() - t0 < 20000, `a new run finished ${Date.now() - t0} ms after the cancel`);
  assert.match(await text(d, 'eemd-progress-text'), /^8 of 8 trials/);
  assert.deepEqual(d.consoleErrors, []);
});
