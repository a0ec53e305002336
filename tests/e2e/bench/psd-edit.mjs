// Browser benchmark: from a typed band-edge change to the refitted table and redrawn plot, in the PSD & fit
// view of line_a's CUE (Chromium, the release build). Measured in the page: the change event is dispatched and
// the time taken until two animation frames later (the redraw has been painted) is recorded.
//
//   make build-web && node tests/e2e/bench/psd-edit.mjs
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { serve } from '../lib/server.mjs';
import { dist, samples } from '../lib/paths.mjs';
import { Dashboard } from '../pages/dashboard.mjs';

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const d = new Dashboard(page, server.url);
await d.open();
await d.dropFile(join(samples, 'line_a.csv'));
await d.waitForReport('line_a.csv');
await d.testid('nav-envelope').click();
await d.testid('clean-run').click();
await d.testid('envelope-interval').waitFor({ timeout: 120000 });
await d.testid('nav-psd').click();
await d.testid('psd-table').waitFor();
const times = await page.evaluate(async () => {
  const input = document.querySelector('[data-testid=psd-edges]');
  const frame = () => new Promise((r) => requestAnimationFrame(() => r()));
  const out = [];
  for (let i = 0; i < 30; i++) {
    const edge = (0.03 + 0.0005 * i).toFixed(4);
    const before = document.querySelector('[data-testid=psd-b-1]').textContent;
    const t0 = performance.now();
    input.value = `${edge}, 0.08`;
    input.dispatchEvent(new Event('change', { bubbles: true }));
    await frame();
    await frame();
    const t1 = performance.now();
    if (document.querySelector('[data-testid=psd-b-1]').textContent === before) throw new Error(`edge ${edge}: table did not change`);
    out.push(t1 - t0);
  }
  return out;
});
await browser.close();
await server.close();
times.sort((a, b) => a - b);
console.log(`band-edge change to redrawn fit (line_a CUE, Burg 100 spectrum, 3 bands): median ${times[15].toFixed(1)} ms, worst ${times[29].toFixed(1)} ms over 30 edits`);
