// A person drops in the Residual view a record whose spans change along it (twenty of 50 m, twenty of 60 m,
// twenty of 50 m, made apart from `cwi synth-record`): the diagnosis says which stretch it diagnosed and
// which it left out, names the layout change where it lies, and claims no effect there, as `cwi diagnose`.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { repo } from '../lib/paths.mjs';

const fixtures = join(repo, 'tests/e2e/fixtures');
const cli = JSON.parse(await readFile(join(fixtures, 'residual_layout_change_cli.json'), 'utf8'));
const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();
// The stretches `a-b m` a text names, as numbers.
const stretches = (s) => [...s.matchAll(/(\d+\.\d)-(\d+\.\d) m/g)].map((m) => [Number(m[1]), Number(m[2])]);
const near = (got, want, what) => {
  assert.equal(got.length, want.length, `${what}: ${JSON.stringify(got)} against ${JSON.stringify(want)}`);
  got.forEach(([a, b], i) => assert.ok(Math.abs(a - want[i][0]) <= 0.06 && Math.abs(b - want[i][1]) <= 0.06,
    `${what}: ${JSON.stringify(got)} against the CLI's ${JSON.stringify(want)}`));
};

test('a record whose layout changes is diagnosed on one layout, the rest left out and named as a layout change', async () => {
  const d = await open();
  await d.testid('nav-residual').click();
  await d.dropFile(join(fixtures, 'residual_layout_change.csv'), undefined, 'residual-dropzone');
  await d.page.waitForFunction(() => /^Record: residual_layout_change\.csv/.test(
    document.querySelector('[data-testid=residual-record]')?.textContent ?? ''), null, { timeout: 30000 });
  await d.testid('residual-run').click();
  await d.page.waitForFunction(() => document.querySelectorAll('[data-testid=residual-force-row]').length === 2
    && !document.querySelector('[data-testid=residual-status]'), null, { timeout: 120000 });

  const summary = await text(d, 'residual-summary');
  // The length as the view prints it (to the metre: 1024.5 m may print as 1024 or 1025).
  const length = summary.match(/^residual_layout_change\.csv: (\d+) m against china350/);
  assert.ok(length && Math.abs(Number(length[1]) - cli.length_m) <= 0.5, summary);
  assert.match(summary, new RegExp(`span ${cli.span_m.toFixed(2)} m, ${cli.droppers_per_span} droppers a span`), summary);
  const leftOut = summary.match(/Left out: (.*?) \(the layout changes there/);
  assert.ok(leftOut, summary);
  near(stretches(leftOut[1]), cli.left_out_m, 'left out');
  assert.equal(cli.effects, 0);
  await d.testid('residual-no-effects').waitFor();
  const notes = await d.testid('residual-unexplained').locator('li').allTextContents();
  const changes = notes.filter((n) => n.includes('layout_change'));
  near(changes.map((n) => stretches(n)[0]), cli.layout_changes, 'layout changes');
  assert.match(changes[0], /does not hold here: the record shows the wire held at \d+ places where it has no point/);
  await d.screenshot('residual-layout-change');
  assert.deepEqual(d.consoleErrors, []);
});
