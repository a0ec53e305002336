// A person runs the EN 50318 reference case in a worker and finds every range met, then a Table 1 catenary with
// the EN 50367 target uplift, and reads the contact force off the plot.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('the EN 50318 reference case meets every range in the browser; an irregular run is judged by EN 50367', async () => {
  const d = await open();
  await d.testid('nav-dynamics').click();
  await d.testid('dynamics-speed').fill('fast');
  await d.testid('dynamics-speed').press('Enter');
  await d.testid('dynamics-run').click();
  assert.match(await text(d, 'dynamics-error'), /speed: 'fast' is not a number of km\/h/);
  await d.testid('dynamics-speed').fill('300');
  await d.testid('dynamics-speed').press('Enter');
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  // EN 50318:2002 at 300 km/h (cwi validate en50318: Fm 116.42 N, std 32.83 N).
  assert.match(await text(d, 'dynamics-summary'), /^300 km\/h over en50318 \(the ideal catenary\) with en50318: .* Fm 116\.4 N \(EN 50367 target 157\.3 N\), std 32\.8 N/);
  const verdicts = await d.testid('dynamics-verdict').allTextContents();
  assert.equal(verdicts.length, 3 + 8, 'EN 50367 criteria and the eight EN 50318 ranges');
  assert.deepEqual([...new Set(verdicts)], ['met']);
  // The speed against the wave speed (en50318: 20 kN on 1.35 kg/m, c = 438 km/h), within EN 50119's 0.7 c.
  const notes = await d.page.locator('[data-testid=dynamics-speed-notes] li').allTextContents();
  assert.deepEqual(notes, ['contact-wire wave speed c = 438 km/h; v / c = 0.68']);
  const ink = await d.plotInk('dynamics-plot');
  assert.ok(ink.blue > 0.002, `force drawn: ${JSON.stringify(ink)}`);
  // The plot opens on the analysis section and says what lies outside it.
  const [from, to] = [Number(await d.testid('dynamics-from').inputValue()), Number(await d.testid('dynamics-to').inputValue())];
  assert.ok(from > 200 && to < 400 && to - from > 100, `the two middle spans: ${from}-${to}`);
  assert.match(await text(d, 'dynamics-outside'), /^The plot opens on the analysis section \(\d+-\d+ m\); outside it, .* the computed force runs from -?\d+ N to \d+ N/);
  await d.testid('dynamics-whole').click();
  assert.equal(await d.testid('dynamics-from').inputValue(), '');
  await d.testid('dynamics-section').click();
  assert.equal(Number(await d.testid('dynamics-from').inputValue()), from);
  await d.pointAt('dynamics-plot', 0.5);
  const m = (await text(d, 'dynamics-readout')).match(/^x = ([\d.]+) m: contact force (-?[\d.]+) N computed, (-?[\d.]+) N filtered$/);
  assert.ok(m && Number(m[1]) > from && Number(m[1]) < to, await text(d, 'dynamics-readout'));
  await d.screenshot('dynamics-view-en50318');
  const [csv] = await Promise.all([d.page.waitForEvent('download'), d.testid('dynamics-csv').click()]);
  const lines = (await readFile(await csv.path(), 'utf8')).trim().split('\n');
  assert.equal(lines[0], 'position_m,force_n,filtered_n');
  // One row per 1 ms step to one span past the section (420 m at 83.3 m/s: 5040 steps), the last position there.
  assert.equal(lines.length, 1 + 5040, `one row per 1 ms step: ${lines.length}`);
  assert.ok(Math.abs(Number(lines[lines.length - 1].split(',')[0]) - 420) < 0.1, lines[lines.length - 1]);
  // Table 1 irregularity and the EN 50367 target mean force: no longer the reference case.
  await d.testid('dynamics-source').selectOption('song2020');
  await d.testid('dynamics-uplift').selectOption('target');
  await d.testid('dynamics-run').click();
  await d.page.waitForFunction(() => document.querySelectorAll('[data-testid=dynamics-verdict]').length === 3, null, { timeout: 60000 });
  const fm = Number((await text(d, 'dynamics-summary')).match(/Fm ([\d.]+) N/)[1]);
  assert.ok(Math.abs(fm - 157.3) < 8, `the mean force follows the target uplift: ${fm} N`);
  // Past 0.7 c and past the reference ranges: the run is shown, and says what it is not.
  await d.testid('dynamics-speed').fill('320');
  await d.testid('dynamics-speed').press('Enter');
  await d.testid('dynamics-run').click();
  await d.page.waitForFunction(() => /^320 km\/h/.test(document.querySelector('[data-testid=dynamics-summary]')?.textContent ?? ''), null, { timeout: 60000 });
  const fast = await d.page.locator('[data-testid=dynamics-speed-notes] li').allTextContents();
  assert.equal(fast.length, 3, fast.join(' | '));
  assert.match(fast[0], /v \/ c = 0\.73$/);
  assert.match(fast[1], /^above 0\.7 c \(307 km\/h\), the most EN 50119 allows/);
  assert.match(fast[2], /up to 300 km\/h; at 320 km\/h it is not validated$/);
  assert.deepEqual(d.consoleErrors, []);
});
