// A person using a screen reader or the keyboard: axe-core (from npm) finds no serious or critical violation in
// any view, empty and with results.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo } from '../lib/paths.mjs';

const axe = await readFile(join(repo, 'tests/e2e/node_modules/axe-core/axe.min.js'), 'utf8');
const open = useDashboard();
const VIEWS = ['data', 'eemd', 'envelope', 'psd', 'samples', 'catenary', 'dynamics', 'campaign', 'residual'];

/** The serious and critical violations axe finds in the page as it is, one line each. */
async function violations(d, where) {
  // Evaluated through the debugging protocol, which the page's policy does not govern (it refuses inline scripts).
  await d.page.evaluate(axe);
  const found = await d.page.evaluate(async () => {
    const r = await window.axe.run(document, { resultTypes: ['violations'] });
    return r.violations
      .filter((v) => v.impact === 'serious' || v.impact === 'critical')
      .map((v) => `${v.id} (${v.impact}): ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', ')}`);
  });
  return found.map((f) => `${where}: ${f}`);
}

test('no serious or critical accessibility violation in any view, empty or with results', async () => {
  const d = await open();
  const found = [];
  for (const slug of VIEWS) {
    await d.testid(`nav-${slug}`).click();
    await d.testid(`view-${slug}`).waitFor();
    found.push(...await violations(d, `${slug} (empty)`));
  }
  await d.testid('nav-data').click();
  await d.testid('sample-line_b').click();
  await d.waitForReport('line_b.tsv');
  found.push(...await violations(d, 'data (line_b)'));
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  for (const slug of ['eemd', 'envelope', 'psd']) {
    await d.testid(`nav-${slug}`).click();
    await d.testid(`view-${slug}`).waitFor();
    found.push(...await violations(d, `${slug} (cleaned)`));
  }
  await d.testid('nav-samples').click();
  await d.testid('samples-run').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  found.push(...await violations(d, 'samples (run)'));
  await d.testid('nav-dynamics').click();
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  found.push(...await violations(d, 'dynamics (run)'));
  assert.deepEqual(found, []);
  assert.deepEqual(d.consoleErrors, []);
});
