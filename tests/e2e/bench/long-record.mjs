// Browser benchmark: the long-record spec's 250 km record at 0.05 m (5 000 001 rows, 88 MB, written by
// `lib/long-record.mjs`) dropped on the page and cleaned in sections with `trials` EEMD trials; prints the
// import's time, the view's own time for the sections, and the page's WebAssembly memory (its module's
// `memory.buffer`, which only grows: the high-water mark) after the import and after the cleaning, the envelope
// and the PSD. The native figures for the same file come from
//   /usr/bin/time -f "%e s %M KB" cwi envelope FILE --trials 2 [--section-samples 262144] --json
//
//   make build-web && node tests/e2e/bench/long-record.mjs [trials]
import { launch } from '../lib/browser.mjs';
import { serve } from '../lib/server.mjs';
import { dist } from '../lib/paths.mjs';
import { Dashboard } from '../pages/dashboard.mjs';
import { longRecord } from '../lib/long-record.mjs';

const [trials = '2'] = process.argv.slice(2);
const path = await longRecord();
const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.addInitScript(() => addEventListener('TrunkApplicationStarted', (e) => { window.cwiWasm = e.detail.wasm; }));
const d = new Dashboard(page, server.url);
await d.open();
const memory = () => page.evaluate(() => window.cwiWasm.memory.buffer.byteLength / 1e6);
const start = Date.now();
await d.pickFile(path);
await page.waitForFunction(() => document.querySelector('[data-testid=report-file]'), null, { timeout: 300000 });
const imported = { seconds: (Date.now() - start) / 1e3, memory_mb: await memory() };
await d.testid('nav-eemd').click();
await d.testid('eemd-trials').fill(trials);
await d.testid('eemd-trials').press('Enter');
await d.testid('eemd-run').click();
await d.testid('eemd-sections').waitFor({ timeout: 3600000 });
const sections = (await d.testid('eemd-progress-text').textContent()).trim();
await d.testid('nav-envelope').click();
await d.testid('nav-psd').click();
await d.testid('psd-table').waitFor({ timeout: 120000 });
console.log(JSON.stringify({ file: path, trials: Number(trials), imported, sections, cleaned_memory_mb: await memory() }));
if (d.consoleErrors.length) console.error(d.consoleErrors);
await browser.close();
await server.close();
