// A person who must keep measurements in the browser checks that the page holds to its Content-Security-Policy
// and that nothing it does, in any view, sends a request off its own origin.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();
const VIEWS = ['data', 'eemd', 'envelope', 'psd', 'samples', 'catenary', 'dynamics', 'campaign', 'residual'];

test('the page runs under its own-origin policy and no request leaves the origin in any view', async () => {
  const d = await open();
  const policy = await d.page.evaluate(() => document.querySelector('meta[http-equiv="Content-Security-Policy"]')?.content ?? '');
  assert.match(policy, /^default-src 'self'; script-src 'self' 'wasm-unsafe-eval' 'sha256-[A-Za-z0-9+/]+=*'; worker-src 'self' blob:; connect-src 'self';/, policy);
  await d.testid('sample-line_b').click();
  await d.waitForReport('line_b.tsv');
  for (const slug of VIEWS) {
    await d.testid(`nav-${slug}`).click();
    await d.testid(`view-${slug}`).waitFor();
  }
  // The work of each view that runs in a worker: cleaning, samples, a shape, a run, a diagnosis.
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 120000 });
  await d.testid('nav-samples').click();
  await d.testid('samples-run').click();
  await d.testid('samples-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-catenary').click();
  await d.testid('catenary-run').click();
  await d.testid('catenary-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-dynamics').click();
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  await d.testid('nav-residual').click();
  await d.testid('residual-force').uncheck();
  await d.testid('residual-run').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=residual-summary]') || document.querySelector('[data-testid=residual-error]'), null, { timeout: 60000 });
  const origin = new URL(d.url).origin;
  const away = d.requests.filter((u) => !(u.startsWith(`${origin}/`) || u.startsWith('blob:') || u.startsWith('data:')));
  assert.ok(d.requests.length > 5, `requests seen: ${d.requests.length}`);
  assert.deepEqual(away, [], 'every request stays on the origin');
  assert.deepEqual(d.consoleErrors, [], 'nothing the page does breaks its policy');

  // The policy is in force: the browser itself refuses a request to another origin.
  const refused = await d.page.evaluate(() => new Promise((resolve) => {
    document.addEventListener('securitypolicyviolation', (e) => resolve(e.effectiveDirective), { once: true });
    fetch('https://example.com/').catch(() => {});
  }));
  assert.equal(refused, 'connect-src');
});
