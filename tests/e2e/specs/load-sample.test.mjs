// A person without a file of their own loads a bundled sample record from the Data view.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();

test('the bundled samples load as if dropped, each with its own units', async () => {
  const d = await open();
  await d.testid('sample-line_b').click();
  await d.waitForReport('line_b.tsv');
  assert.match(await d.reportValue('units'), /chainage km, height m/);
  assert.equal(await d.reportValue('spacing'), '0.25 m');
  await d.testid('sample-line_a').click();
  await d.waitForReport('line_a.csv');
  assert.equal(await d.reportValue('rows-read'), '16000');
  assert.ok((await d.plotInk()).blue > 0.002, 'the record is drawn');
  assert.deepEqual(d.consoleErrors, []);
});

test('on a large screen the plots fill the width at full sharpness', async () => {
  const d = await open();
  await d.testid('sample-line_a').click();
  await d.waitForReport('line_a.csv');
  // Drawn at 1280 px, then the window grows: the plot redraws at its new width once the resize settles.
  await d.page.setViewportSize({ width: 2560, height: 1440 });
  await d.page.waitForFunction(() => {
    const c = document.querySelector('[data-testid=record-plot]');
    return c.width === c.clientWidth;
  }, null, { timeout: 5000 });
  const [buffer, laidOut, height] = await d.testid('record-plot').evaluate((c) => [c.width, c.clientWidth, c.height]);
  assert.equal(buffer, laidOut, 'one drawing-buffer pixel per CSS pixel');
  assert.ok(laidOut > 2000, `the plot spans the screen: ${laidOut} px`);
  assert.ok(height > 340, `and grows in height with it: ${height} px`);
  assert.ok((await d.plotInk()).blue > 0.001, 'the record is drawn');
  await d.screenshot('data-view-large-screen');
  assert.deepEqual(d.consoleErrors, []);
});
