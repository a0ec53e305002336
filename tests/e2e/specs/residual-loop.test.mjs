// A person diagnoses a measured record in the Residual view: drops it there, runs the diagnosis against the
// declared design, reads the effect found (a dropper missing: the truth is not in the fixtures), the errors
// before and after and the contact-force comparison, zooms to the effect, exports the report, and takes the
// corrected model into a campaign, which gives what `cwi campaign --model` gives.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo } from '../lib/paths.mjs';

const fixtures = join(repo, 'tests/e2e/fixtures');
const cli = JSON.parse(await readFile(join(fixtures, 'residual_missing_dropper_cli.json'), 'utf8'));
const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();

test('a record dropped in the Residual view is diagnosed in workers as cwi diagnose does, and its model runs a campaign', async () => {
  const d = await open();
  await d.testid('nav-residual').click();
  assert.match(await text(d, 'residual-record'), /^No record loaded/);
  await d.testid('residual-run').click();
  assert.match(await text(d, 'residual-error'), /no record loaded: drop one here or in the Data view/);

  await d.dropFile(join(fixtures, 'residual_missing_dropper.csv'), undefined, 'residual-dropzone');
  await d.page.waitForFunction(() => /^Record: residual_missing_dropper\.csv \(2000 m every 0\.1 m\)/.test(
    document.querySelector('[data-testid=residual-record]')?.textContent ?? ''), null, { timeout: 30000 });
  // A speed out of range is refused before any work, naming the field.
  await d.testid('residual-speeds').fill('300, fast');
  await d.testid('residual-speeds').press('Enter');
  await d.testid('residual-run').click();
  assert.match(await text(d, 'residual-error'), /speeds: 'fast' is not a speed in km\/h/);
  await d.testid('residual-speeds').fill('300, 350');
  await d.testid('residual-speeds').press('Enter');
  await d.testid('residual-run').click();
  await d.testid('residual-progress').waitFor({ timeout: 10000 });
  assert.match(await text(d, 'residual-status'), /^(Diagnosing the record in a worker|Record diagnosed)/);
  await d.page.waitForFunction(() => document.querySelectorAll('[data-testid=residual-force-row]').length === 2
    && !document.querySelector('[data-testid=residual-status]'), null, { timeout: 120000 });

  // The layout and the effect, as the CLI finds them.
  const summary = await text(d, 'residual-summary');
  assert.match(summary, new RegExp(`span ${cli.span_m.toFixed(2)} m, 7 droppers a span .*, ${cli.supports} supports \\(from the dropper pattern\\)`), summary);
  const effects = await d.testid('residual-effect').allTextContents();
  assert.equal(effects.length, cli.effects.length);
  assert.equal(cli.effects[0].kind, 'missing_dropper');
  assert.match(effects[0], new RegExp(`^missing_dropperGeometry.*${cli.effects[0].locations_m[0].toFixed(1)} m`), effects[0]);
  const levels = await d.testid('residual-level').allTextContents();
  assert.match(levels[0], new RegExp(`^geometry.*${cli.geometry[0].toFixed(4)}${cli.geometry[1].toFixed(4)}mm$`), levels[0]);
  const forces = await d.testid('residual-force-row').allTextContents();
  cli.contact_force.forEach((c, i) => {
    const [b, a] = c.sigma_n.map((v) => v.toFixed(1));
    assert.ok(forces[i].startsWith(`${c.speed_kmh}${b} → ${a}`), `${forces[i]} against the CLI's ${b} → ${a}`);
  });

  // The three levels drawn: the residual before (grey) and after (blue) with the effect shaded.
  const ink = await d.plotInk('residual-plot');
  assert.ok(ink.blue > 0.002, `residual drawn: ${JSON.stringify(ink)}`);
  for (const id of ['residual-folded', 'residual-spectrum']) {
    const i = await d.plotInk(id);
    assert.ok(i.blue > 0.0005, `${id}: ${JSON.stringify(i)}`);
  }
  // Zoomed to the effect, the readout names it.
  const at = cli.effects[0].locations_m[0];
  await d.testid('residual-from').fill(String(Math.round(at - 20)));
  await d.testid('residual-from').press('Enter');
  await d.testid('residual-to').fill(String(Math.round(at + 20)));
  await d.testid('residual-to').press('Enter');
  await d.pointAt('residual-plot', 0.5 + 0.5 * (at - Math.round(at)) / 40, 0.5);
  assert.match(await text(d, 'residual-readout'), /^x = (69\d|70\d)\.\d\d m: residual [+-]\d+\.\d\d mm before, [+-]\d+\.\d\d mm after; missing_dropper$/);
  await d.screenshot('residual-view');

  // The report as JSON, the CLI's format.
  const [report] = await Promise.all([d.page.waitForEvent('download'), d.testid('residual-report-json').click()]);
  const json = JSON.parse(await readFile(await report.path(), 'utf8'));
  assert.deepEqual(json.effects.map((e) => e.kind), cli.effects.map((e) => e.kind));
  assert.equal(json.contact_force.length, 2);
  assert.equal(json.geometry.before, cli.geometry[0]);

  // The corrected model into the other views, and a campaign on it.
  await d.testid('residual-take').click();
  assert.match(await text(d, 'residual-taken'), /^Taken: the corrected model \(residual_missing_dropper\.csv against china350\)/);
  await d.testid('nav-campaign').click();
  assert.equal(await d.testid('campaign-catenary').inputValue(), 'corrected-model');
  assert.equal(await d.testid('campaign-source').inputValue(), 'model');
  await d.testid('campaign-speeds').fill('300');
  await d.testid('campaign-speeds').press('Enter');
  await d.testid('campaign-samples').fill('2');
  await d.testid('campaign-samples').press('Enter');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => /^3 of 3 runs/.test(document.querySelector('[data-testid=campaign-progress-text]')?.textContent ?? ''), null, { timeout: 60000 });
  const row = (await d.testid('campaign-table').locator('tr').nth(1).allTextContents())[0];
  const expected = `3002${cli.campaign.ideal_std_n.toFixed(1)}${cli.campaign.median_std_n.toFixed(1)}`;
  assert.ok(row.startsWith(expected), `${row} against the CLI's ${expected}`);
  // The model stays across a reload, and is still the campaign's catenary.
  await d.page.reload();
  await d.testid('dropzone').waitFor();
  await d.testid('nav-campaign').click();
  assert.equal(await d.testid('campaign-catenary').inputValue(), 'corrected-model');
  assert.deepEqual(d.consoleErrors, []);
});
