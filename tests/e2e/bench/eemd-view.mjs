// Browser benchmark: the EEMD view on the 20 000-sample benchmark signal (`cwi bench eemd --write-signal`),
// 100 trials spread over the page's workers, timed by the view's own progress line; beside `cwi bench eemd` on
// one thread natively. Goal (issue 7): at most 1.5 x native single-thread time / workers. Each run starts once
// the page has settled from the last one (the result's plots drawn), as a person reading them would, and is
// timed to the millisecond from its start to its last block (the progress line's data-elapsed-ms).
//
//   make build-web && cargo build --release && node tests/e2e/bench/eemd-view.mjs
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { launch } from '../lib/browser.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';
import { Dashboard } from '../pages/dashboard.mjs';

const cwi = join(repo, 'target/release/cwi');
const signalPath = join(tmpdir(), 'cwi-bench-signal.txt');
const native = execFileSync(cwi, ['bench', 'eemd', '--threads', '1', '--repeat', '3', '--write-signal', signalPath]).toString().trim();
const nativeS = Number(native.match(/median ([0-9.]+) s/)[1]);
const values = readFileSync(signalPath, 'utf8').trim().split('\n');
const csv = 'chainage_m,cwi_m\n' + values.map((v, i) => `${(i * 0.25).toFixed(2)},${v}`).join('\n') + '\n';
const csvPath = join(tmpdir(), 'cwi-bench-signal.csv');
writeFileSync(csvPath, csv);

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const d = new Dashboard(page, server.url);
await d.open();
const workers = Number((await d.testid('worker-count').textContent()).match(/\d+/)[0]);
await d.dropFile(csvPath, 'bench.csv');
await d.waitForReport('bench.csv');
await d.testid('nav-eemd').click();
// Main-thread tasks over 50 ms while EEMD runs (the Long Tasks API reports exactly those).
await page.evaluate(() => {
  window.__longTasks = [];
  new PerformanceObserver((list) => window.__longTasks.push(...list.getEntries().map((e) => e.duration))).observe({ type: 'longtask' });
});
const times = [];
const order = [];
const longTasks = [];
const runs = 5;
for (let run = 0; run < runs; run++) {
  await page.waitForTimeout(1500);
  await page.evaluate(() => { window.__longTasks = []; });
  await d.testid('eemd-run').click();
  await page.waitForFunction(() => /^100 of 100 trials in/.test(document.querySelector('[data-testid=eemd-progress-text]')?.textContent ?? ''), null, { timeout: 120000 });
  await d.testid('imf-list').waitFor();
  times.push(Number(await d.testid('eemd-progress-text').getAttribute('data-elapsed-ms')) / 1e3);
  order.push(times[times.length - 1]);
  longTasks.push(...(await page.evaluate(() => window.__longTasks)));
}
await browser.close();
await server.close();
times.sort((a, b) => a - b);
const wasm = times[Math.floor(runs / 2)];
console.log(native);
console.log(`in run order: ${order.map((t) => t.toFixed(3)).join(", ")}`);
console.log(`EEMD view, ${values.length} samples, 100 trials over ${workers} workers: median ${wasm.toFixed(3)} s over ${runs} runs (${times.map((t) => t.toFixed(3)).join(', ')})`);
console.log(`main-thread tasks over 50 ms during ${runs} runs: ${longTasks.length}${longTasks.length ? ` (longest ${Math.max(...longTasks).toFixed(0)} ms; they include drawing the results)` : ''}`);
console.log(`goal 1.5 x ${nativeS.toFixed(2)} s / ${workers} = ${((1.5 * nativeS) / workers).toFixed(2)} s; ratio to native / workers: ${(wasm / (nativeS / workers)).toFixed(2)}`);
