// A person fits line_a's PSD, runs a small campaign on that fit, then carries the fit's own uncertainty into it:
// the samples run again on draws from the fit's bounds, and each quantity's mean gets an interval with the fit's
// uncertainty beside the phases' alone.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';
import { waitForKept } from '../lib/kept.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();
const cells = (d, id) => d.page.$$eval(`[data-testid=${id}] tr`, (trs) =>
  trs.map((tr) => [...tr.querySelectorAll('td')].map((td) => td.textContent.trim())).filter((c) => c.length > 0));

test("the fit's uncertainty widens a campaign's intervals, measured on the same samples", async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  await d.testid('nav-envelope').click();
  await d.testid('clean-run').click();
  await d.testid('envelope-interval').waitFor({ timeout: 180000 });
  await d.testid('nav-campaign').click();
  // With a fit, the campaign samples it by default.
  assert.equal(await d.testid('campaign-source').inputValue(), 'fit');
  await d.testid('campaign-catenary').selectOption('en50318');
  await d.testid('campaign-pantograph').selectOption('en50318');
  await d.testid('campaign-speeds').fill('250');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-samples').fill('10');
  await d.testid('campaign-samples').press('Enter');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=campaign-progress-text]')?.textContent === '11 of 11 runs', null, { timeout: 180000 });
  await d.testid('fit-spread-run').click();
  // Ten samples again, two groups of five draws.
  await d.page.waitForFunction(() => document.querySelector('[data-testid=fit-spread-progress]')?.textContent.startsWith('10 runs done'), null, { timeout: 180000 });
  const rows = await cells(d, 'fit-spread-table');
  assert.deepEqual(rows.map((r) => r[1]), ['std of the contact force, 0-20 Hz', 'largest contact force Fmax', 'statistical maximum Fm + 3 sigma', 'statistical minimum Fm - 3 sigma']);
  const campaignShares = await cells(d, 'campaign-shares');
  for (const [speed, quantity, mean, phases, withFit, sds, share, worse, worseFit] of rows) {
    assert.equal(speed, '250');
    const [lo, hi] = phases.split(' to ').map(Number);
    const [flo, fhi] = withFit.split(' to ').map(Number);
    // Both intervals about the campaign's mean, the fit's holding the phases'.
    assert.ok(lo < Number(mean) && Number(mean) < hi, `${quantity}: ${mean} in ${phases}`);
    assert.ok(flo <= lo + 0.005 && hi <= fhi + 0.005, `${quantity}: ${withFit} holds ${phases}`);
    assert.match(sds, /^\d+\.\d\d \/ \d+\.\d\d$/);
    const pct = Number(share.replace(' %', ''));
    assert.ok(pct >= 0 && pct <= 100, share);
    const w = worse.match(/^(\d+) % \((\d+) to (\d+) %\)$/);
    assert.ok(w, `${quantity}: ${worse}`);
    const f = worseFit.match(/^(\d+) to (\d+) %$/);
    assert.ok(f && Number(f[1]) <= Number(w[2]) && Number(w[3]) <= Number(f[2]), `${quantity}: ${worseFit} holds ${worse}`);
  }
  // The phases' share of sigma worse than ideal is the campaign's own.
  assert.equal(rows[0][7].split(' (')[0], campaignShares[0][1].split(' (')[0]);
  await d.screenshot('campaign-fit-uncertainty');
  // It belongs to the session: leaving the view keeps it, and a reload brings it back with its campaign once
  // the session with it is saved.
  await d.testid('nav-dynamics').click();
  await d.testid('nav-campaign').click();
  const before = await d.page.$$eval('[data-testid=fit-spread-table] tr', (trs) => trs.map((tr) => tr.textContent));
  assert.equal(before.length, 1 + 4);
  await waitForKept(d, (k) => k.fit_spread?.runs === 10, "the run on the fit's PSDs");
  await d.page.reload();
  await d.testid('nav-campaign').click();
  await d.testid('fit-spread-table').waitFor({ timeout: 120000 });
  assert.deepEqual(await d.page.$$eval('[data-testid=fit-spread-table] tr', (trs) => trs.map((tr) => tr.textContent)), before);
  assert.match(await text(d, 'fit-spread-progress'), /^10 runs done/);
  // The record is cleaned again on restore: its fit is back once the PSD view shows the table.
  await d.testid('nav-psd').click();
  await d.testid('psd-table').waitFor({ timeout: 180000 });
  await d.testid('nav-campaign').click();
  // A campaign on Table 1 is not of the fit: the panel says why and runs nothing.
  await d.testid('campaign-source').selectOption('song2020');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=campaign-progress-text]')?.textContent === '11 of 11 runs', null, { timeout: 180000 });
  assert.equal(await d.testid('fit-spread-table').count(), 0, "the earlier campaign's table is not shown with this one");
  await d.testid('fit-spread-run').click();
  assert.match(await text(d, 'fit-spread-note'), /not of the PSD view's fit/);
});
