// Browser benchmark: Yule-Walker (100) + Welch + three band fits of a 20 000-sample history in a Chromium web
// worker, beside `cwi bench psd` natively. The worker times the job (50 repetitions) with performance.now.
//
//   make build-web && cargo build --release && node tests/e2e/bench/psd-wasm.mjs
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { runJobsInWorker } from '../lib/worker.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const REPEAT = 50;
const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage();
await page.goto(server.url);
const runs = (await runJobsInWorker(page, Array.from({ length: 5 }, () => ({ kind: 'bench_psd', samples: 20000, order: 100, repeat: REPEAT })))).map(
  (r) => ({ ms: r.elapsed_ms / REPEAT, b: r.result.Ok.band1_b }),
);
await browser.close();
await server.close();
const ms = runs.map((r) => r.ms).sort((a, b) => a - b);
const wasm = ms[Math.floor(ms.length / 2)];
console.log(`wasm (Chromium worker): psd + fit of 20000 samples: median ${wasm.toFixed(3)} ms per run (band 1 b ${runs[0].b.toFixed(4)})`);
const cwi = join(repo, 'target/release/cwi');
if (existsSync(cwi)) {
  const out = execFileSync(cwi, ['bench', 'psd', '--repeat', String(REPEAT)]).toString();
  const native = Number(out.match(/median ([0-9.]+) ms/)[1]);
  console.log(out.trim());
  console.log(`wasm / native = ${(wasm / native).toFixed(2)}`);
}
