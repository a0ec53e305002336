// Browser benchmark: one EN 50318 reference run at 300 km/h (7.2 s simulated) in a Chromium web worker, beside
// `cwi bench simulate` natively. The worker times the job itself with performance.now.
//
//   make build-web && cargo build --release && node tests/e2e/bench/simulate-wasm.mjs
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { runJobsInWorker } from '../lib/worker.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage();
await page.goto(server.url);
const runs = await runJobsInWorker(page, Array.from({ length: 5 }, () => ({ kind: 'bench_simulate', speed_kmh: 300 })));
await browser.close();
await server.close();
const ms = runs.map((r) => r.elapsed_ms).sort((a, b) => a - b);
const wasm = ms[Math.floor(ms.length / 2)] / 1e3;
console.log(`wasm (Chromium worker): EN 50318 at 300 km/h: median ${wasm.toFixed(3)} s over ${ms.length} runs (sigma ${runs[0].result.Ok.std_n.toFixed(3)} N)`);
const cwi = join(repo, 'target/release/cwi');
if (existsSync(cwi)) {
  const out = execFileSync(cwi, ['bench', 'simulate', '--repeat', '5']).toString();
  const native = Number(out.match(/median ([0-9.]+) s/)[1]);
  console.log(out.trim().split('\n')[0]);
  console.log(`wasm / native = ${(wasm / native).toFixed(2)}`);
}
