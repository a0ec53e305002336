// A person runs a small Monte Carlo campaign on all workers (the ideal catenary and Table 1 samples at two
// speeds), reads the boxplots, PDFs and table, exports the runs, and cancels a long campaign.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('a campaign runs every sample at every speed and shows their spread against the ideal catenary', async () => {
  const d = await open();
  await d.testid('nav-campaign').click();
  // The view opens on the paper's study; the reference catenary and pantograph run faster.
  await d.testid('campaign-catenary').selectOption('en50318');
  await d.testid('campaign-pantograph').selectOption('en50318');
  await d.testid('campaign-speeds').fill('250, fast');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-run').click();
  assert.match(await text(d, 'campaign-error'), /speeds: 'fast' is not a speed in km\/h/);
  await d.testid('campaign-speeds').fill('250, 300');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-samples').fill('4');
  await d.testid('campaign-samples').press('Enter');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=campaign-progress-text]')?.textContent === '10 of 10 runs', null, { timeout: 120000 });
  const rows = await d.page.locator('[data-testid=campaign-table] tr').allTextContents();
  assert.equal(rows.length, 3, rows.join(' | '));
  assert.match(rows[1], /^2504/, 'four samples at 250 km/h');
  assert.match(rows[2], /^3004/, 'four samples at 300 km/h');
  // The shares worse than ideal and over 350 N, each with its 95 % Wilson interval (four samples: wide).
  const shares = await d.page.$$eval('[data-testid=campaign-shares] tr', (trs) =>
    trs.map((tr) => [...tr.querySelectorAll('td')].map((td) => td.textContent.trim())).filter((cells) => cells.length > 0));
  assert.deepEqual(shares.map((cells) => cells[0]), ['250', '300']);
  for (const [, ...cells] of shares) {
    assert.equal(cells.length, 6, cells.join(' | '));
    for (const c of cells) {
      const m = c.match(/^(\d+) % \((\d+)-(\d+)\)$/);
      assert.ok(m, `a share with its interval: ${c}`);
      const [share, lo, hi] = m.slice(1).map(Number);
      assert.ok(lo <= share && share <= hi && hi - lo > 30, `an interval around its share, wide at n = 4: ${c}`);
    }
  }
  const box = await d.plotInk('campaign-boxplots');
  assert.ok(box.blue > 0.001 && box.red > 0.0002, `boxes and ideal markers: ${JSON.stringify(box)}`);
  const pdf = await d.plotInk('campaign-pdfs');
  assert.ok(pdf.ink > 0.02, `PDFs drawn: ${JSON.stringify(pdf)}`);
  // Any quantity's figures, drawn by the same code as cwi campaign's SVG and PNG files.
  const pixels = () => d.testid('campaign-boxplots').evaluate((c) => c.toDataURL());
  const sigmaBoxes = await pixels();
  await d.testid('campaign-quantity').selectOption('fsmax');
  await d.page.waitForFunction((before) => document.querySelector('[data-testid=campaign-boxplots]').toDataURL() !== before, sigmaBoxes);
  const fsmax = await d.plotInk('campaign-boxplots');
  assert.ok(fsmax.blue > 0.001 && fsmax.red > 0.0002, `Fsmax boxes and ideal markers: ${JSON.stringify(fsmax)}`);
  await d.screenshot('campaign-view-fsmax');
  await d.testid('campaign-quantity').selectOption('sigma');
  const [csv] = await Promise.all([d.page.waitForEvent('download'), d.testid('campaign-csv').click()]);
  const lines = (await readFile(await csv.path(), 'utf8')).trim().split('\n');
  assert.equal(lines[0], 'speed_kmh,sample,seed,sigma_n,fm_n,fmax_n,fmin_n,fsmax_n,fsmin_n,max_uplift_mm,loss_of_contact_percent,failure');
  assert.equal(lines.length, 1 + 2 * 5);
  assert.deepEqual(lines.slice(1, 6).map((l) => l.split(',')[1]), ['ideal', '0', '1', '2', '3'], 'every run in plan order');
  // With the EN 50367 target uplift the mean force follows 0.00097 v^2 + 70 N at every run.
  for (const line of lines.slice(1)) {
    const [v, , , , mean] = line.split(',').map(Number);
    const target = 0.00097 * v * v + 70;
    assert.ok(Math.abs(mean - target) < 0.08 * target, `${line}: mean against ${target}`);
  }
  await d.screenshot('campaign-view');
  assert.deepEqual(d.consoleErrors, []);
});

test('Cancel stops a long campaign and keeps what it had', async () => {
  const d = await open();
  await d.testid('nav-campaign').click();
  // The paper's study as the view opens on it, with the paper's 500 samples a speed.
  await d.testid('campaign-samples').fill('500');
  await d.testid('campaign-samples').press('Enter');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => /^[1-9]\d* of 2004 runs$/.test(document.querySelector('[data-testid=campaign-progress-text]')?.textContent ?? ''), null, { timeout: 60000 });
  await d.testid('campaign-cancel').click();
  const stopped = await text(d, 'campaign-progress-text');
  const m = stopped.match(/^cancelled after (\d+) of 2004 runs; the results below are of those$/);
  assert.ok(m && Number(m[1]) < 2004, stopped);
  const rows = await d.page.locator('[data-testid=campaign-table] tr').allTextContents();
  assert.equal(rows.length, 5, `the runs done before the cancel stay, a row a speed: ${rows.join(' | ')}`);
  await d.page.waitForTimeout(1500);
  assert.equal(await text(d, 'campaign-progress-text'), stopped, 'no run lands after Cancel');
  assert.equal(await d.testid('campaign-run').isEnabled(), true);
  // A new campaign keeps the last one's results on screen until its own first run arrives; cancelled before
  // that, the last one's results stay.
  await d.testid('campaign-speeds').fill('250');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-run').click();
  await d.testid('campaign-cancel').click();
  const again = await text(d, 'campaign-progress-text');
  if (/^cancelled before any/.test(again)) {
    assert.equal(again, 'cancelled before any of its 501 runs; the results below are of the previous campaign');
    const kept = await d.page.locator('[data-testid=campaign-table] tr').allTextContents();
    assert.deepEqual(kept, rows, 'the previous campaign\'s rows stay');
  } else {
    // A run had already arrived (a fast machine): its results replace the last one's.
    assert.match(again, /^cancelled after [1-9]\d* of 501 runs; the results below are of those$/);
  }
  assert.deepEqual(d.consoleErrors, []);
});

test('a speed typed runs the ideal catenary and the first sample there at once, as the campaign then does', async () => {
  const d = await open();
  await d.testid('nav-campaign').click();
  await d.testid('campaign-speeds').fill('300, 330, 350, 370, 320');
  await d.testid('campaign-speeds').press('Enter');
  await d.page.waitForFunction(() => /2 runs in [\d.]+ s/.test(document.querySelector('[data-testid=campaign-quick]')?.textContent ?? ''), null, { timeout: 30000 });
  const rows = await d.testid('campaign-quick').locator('tr').allTextContents();
  assert.equal(rows.length, 2, `one row, the new speed: ${rows.join(' | ')}`);
  const quick = await d.testid('campaign-quick').locator('tr').nth(1).locator('td').allTextContents();
  assert.equal(quick[0], '320');
  const [ideal, sample] = quick.slice(1).map((c) => c.match(/^([\d.]+) \/ ([\d.]+) \/ ([\d.]+)$/));
  assert.ok(ideal && sample, quick.join(' | '));
  await d.screenshot('campaign-quick-look');
  // The campaign at that speed gives the same ideal sigma and the same first sample.
  await d.testid('campaign-speeds').fill('320');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-samples').fill('1');
  await d.testid('campaign-samples').press('Enter');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => /^2 of 2 runs/.test(document.querySelector('[data-testid=campaign-progress-text]')?.textContent ?? ''), null, { timeout: 60000 });
  const cells = await d.testid('campaign-table').locator('tr').nth(1).locator('td').allTextContents();
  assert.equal(cells[2], ideal[1], 'the ideal sigma');
  assert.equal(cells[3], sample[1], 'the one sample\'s sigma is the median');
  assert.deepEqual(d.consoleErrors, []);
});
