// A person visits each pipeline stage: stages without an engine say so instead of pretending.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();
const PLANNED = ['residual'];

test('every planned stage states that it is not built yet', async () => {
  const d = await open();
  for (const slug of PLANNED) {
    await d.testid(`nav-${slug}`).click();
    const text = await d.testid(`view-${slug}`).textContent();
    assert.match(text, /Not built yet/, slug);
  }
  await d.screenshot('planned-view');
  await d.testid('nav-data').click();
  await d.testid('dropzone').waitFor();
});
