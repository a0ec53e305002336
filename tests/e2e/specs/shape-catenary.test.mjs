// A person shape-finds a catenary preset in a worker, ideal and with a Table 1 irregularity, reads its wires and
// droppers off the plot and exports the dropper table.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo } from '../lib/paths.mjs';

const cli = JSON.parse(await readFile(join(repo, 'tests/e2e/fixtures/en50318_table1_seed3_shape.json'), 'utf8'));

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('a Table 1 catenary is shape-found in a worker with the CLI dropper lengths, drawn, read out and exported', async () => {
  const d = await open();
  await d.testid('nav-catenary').click();
  await d.testid('catenary-seed').fill('x');
  await d.testid('catenary-seed').press('Enter');
  await d.testid('catenary-run').click();
  assert.match(await text(d, 'catenary-error'), /seed: 'x' is not a whole number/);
  await d.testid('catenary-seed').fill('3');
  await d.testid('catenary-seed').press('Enter');
  await d.testid('catenary-run').click();
  await d.testid('catenary-summary').waitFor({ timeout: 60000 });
  const summary = await text(d, 'catenary-summary');
  const m = summary.match(/^en50318: 10 spans, 600 m, (\d+) droppers; converged in (\d+) iterations/);
  assert.ok(m, summary);
  const droppers = Number(m[1]);
  const ink = await d.plotInk('catenary-plot');
  assert.ok(ink.blue > 0.002 && ink.red > 0.0002, `wires and droppers drawn: ${JSON.stringify(ink)}`);
  // The same dropper lengths as `cwi shape` with the same preset and sample (fixtures/make.sh), to the CSV's
  // 0.001 mm.
  const [csv] = await Promise.all([d.page.waitForEvent('download'), d.testid('catenary-csv').click()]);
  const rows = (await readFile(await csv.path(), 'utf8')).trim().split('\n');
  assert.equal(rows[0], 'span,dropper,x_m,irregularity_mm,unstrained_length_mm,loaded_length_mm,force_n');
  assert.equal(rows.length - 1, droppers);
  assert.equal(cli.unstrained_length_m.length, droppers);
  assert.equal(Number(m[2]), cli.iterations);
  rows.slice(1).forEach((row, i) => {
    const unstrained = Number(row.split(',')[4]);
    assert.ok(Math.abs(unstrained - cli.unstrained_length_m[i] * 1e3) < 0.0006, `dropper ${i}: ${unstrained}`);
  });
  // Zoom to the first two spans and read a dropper off.
  await d.testid('catenary-spans').click();
  assert.equal(await d.testid('catenary-from').inputValue(), '0.0');
  assert.equal(await d.testid('catenary-to').inputValue(), '120.0');
  await d.pointAt('catenary-plot', 0.3, 0.8);
  assert.match(await text(d, 'catenary-readout'), /^x = [\d.]+ m: contact wire [+-][\d.]+ mm, messenger [\d.]+ m; nearest dropper \(span \d+, \d+\) at [\d.]+ m: [\d.]+ mm long unloaded, [\d.]+ N$/);
  await d.screenshot('catenary-view-table1');
  // The ideal catenary: the contact wire sits at the pre-sag, so every dropper's irregularity is zero.
  await d.testid('catenary-source').selectOption('none');
  await d.testid('catenary-run').click();
  await d.page.waitForFunction(() => !document.querySelector('[data-testid=catenary-status]'));
  const [ideal] = await Promise.all([d.page.waitForEvent('download'), d.testid('catenary-csv').click()]);
  const idealRows = (await readFile(await ideal.path(), 'utf8')).trim().split('\n').slice(1);
  assert.ok(idealRows.every((r) => Number(r.split(',')[3]) === 0), 'no irregularity on the ideal catenary');
  assert.deepEqual(d.consoleErrors, []);
});
