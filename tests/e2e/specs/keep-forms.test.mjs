// A person sets up a campaign and a run, looks at another view, clicks a tab again, reloads: what they typed
// stays (issue 20: "Forms forget"). The Campaign view opens on the paper's study.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();
const type = async (d, id, value) => {
  await d.testid(id).fill(value);
  await d.testid(id).press('Enter');
};
const values = (d, ids) => Promise.all(ids.map((id) => d.testid(id).inputValue()));
const campaignIds = ['campaign-catenary', 'campaign-pantograph', 'campaign-speeds', 'campaign-samples', 'campaign-seed', 'campaign-source'];
const dynamicsIds = ['dynamics-catenary', 'dynamics-pantograph', 'dynamics-speed', 'dynamics-source', 'dynamics-seed', 'dynamics-uplift'];

test('form inputs stay when the view is left, its tab clicked again, and the page reloaded', async () => {
  const d = await open();
  await d.testid('nav-campaign').click();
  assert.deepEqual(await values(d, campaignIds), ['china350-song2020', 'dsa380', '300, 330, 350, 370', '20', '0', 'song2020'], "the paper's study");
  await d.testid('campaign-catenary').selectOption('china350');
  await type(d, 'campaign-speeds', '300, 370');
  await type(d, 'campaign-samples', '10');
  await type(d, 'campaign-seed', '42');
  const campaign = ['china350', 'dsa380', '300, 370', '10', '42', 'song2020'];
  assert.deepEqual(await values(d, campaignIds), campaign);

  await d.testid('nav-dynamics').click();
  assert.deepEqual(await values(d, dynamicsIds), ['en50318', 'en50318', '300', 'none', '0', 'preset']);
  await d.testid('dynamics-pantograph').selectOption('dsa380');
  await type(d, 'dynamics-speed', '370');
  await d.testid('dynamics-source').selectOption('song2020');
  await type(d, 'dynamics-seed', '7');
  await d.testid('dynamics-uplift').selectOption('target');
  const dynamics = ['en50318', 'dsa380', '370', 'song2020', '7', 'target'];

  await d.testid('nav-campaign').click();
  assert.deepEqual(await values(d, campaignIds), campaign, 'back in Campaign');
  await d.testid('nav-campaign').click();
  assert.deepEqual(await values(d, campaignIds), campaign, 'its tab clicked again');
  await d.testid('nav-dynamics').click();
  assert.deepEqual(await values(d, dynamicsIds), dynamics, 'back in Dynamics');

  // What is typed is what runs: the run's summary names the speed and the pantograph kept.
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 120000 });
  assert.match((await d.testid('dynamics-summary').textContent()).trim(), /^370 km\/h over en50318 \((the ideal catenary|sample \(seed\) \d+)\) with dsa380/);

  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.testid('nav-dynamics').click();
  assert.deepEqual(await values(d, dynamicsIds), dynamics, 'after a reload, Dynamics');
  await d.testid('nav-campaign').click();
  assert.deepEqual(await values(d, campaignIds), campaign, 'after a reload, Campaign');
  await d.screenshot('campaign-view-kept-inputs');
  assert.deepEqual(d.consoleErrors, []);
});
