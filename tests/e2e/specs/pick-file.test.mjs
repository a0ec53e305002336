// A person uses the file picker instead of dropping: the km / m tab-separated sample is read with its units.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();

test('picking line_b.tsv imports the km and m columns', async () => {
  const d = await open();
  await d.pickFile(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  assert.equal(await d.reportValue('rows-read'), '12000');
  assert.equal(await d.reportValue('spacing'), '0.25 m');
  assert.match(await d.reportValue('units'), /chainage km, height m/);
  assert.ok((await d.plotInk()).blue > 0.002);
  assert.deepEqual(d.consoleErrors, []);
});

test('the drop zone is reached with Tab and Enter opens the file picker', async () => {
  const d = await open();
  // Listening first: Playwright starts intercepting file choosers asynchronously, so a listener added just
  // before the key would race the chooser.
  const chosen = d.page.waitForEvent('filechooser');
  let focused = '';
  for (let i = 0; i < 30 && focused !== 'dropzone'; i++) {
    await d.page.keyboard.press('Tab');
    focused = await d.page.evaluate(() => document.activeElement?.getAttribute('data-testid') ?? '');
  }
  assert.equal(focused, 'dropzone', 'Tab reaches the drop zone');
  await d.page.keyboard.press('Enter');
  const chooser = await chosen;
  await chooser.setFiles(join(samples, 'line_b.tsv'));
  await d.waitForReport('line_b.tsv');
  assert.equal(await d.reportValue('rows-read'), '12000');
  assert.deepEqual(d.consoleErrors, []);
});
