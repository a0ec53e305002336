// Browser benchmark: EEMD of the benchmark workload in a web worker of Debian's headless Chromium, beside the
// same work natively (`cwi bench eemd`, one thread).
//
//   make build-web && cargo build --release && node tests/e2e/bench/eemd-wasm.mjs [samples] [trials] [stop]
//
// The worker times the job itself (performance.now around the engine call), so message passing is excluded.
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { runJobsInWorker } from '../lib/worker.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const [samples = 20000, trials = 100, stop = 'fixed:10'] = process.argv.slice(2);
const rule = stop.startsWith('fixed')
  ? { rule: 'fixed', siftings: Number(stop.split(':')[1]) }
  : { rule: 's_number', s: Number(stop.split(':')[1]), max: Number(stop.split(':')[2]) };
const ROUNDS = 3;

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage();
await page.goto(server.url);
const runs = (await runJobsInWorker(page, Array.from({ length: ROUNDS }, () => ({ kind: 'bench_eemd', samples: Number(samples), trials: Number(trials), stop: rule })))).map(
  (r) => ({ ms: r.elapsed_ms, energy: r.result.Ok.imf1_energy }),
);
await browser.close();
await server.close();

const ms = runs.map((r) => r.ms).sort((a, b) => a - b);
const wasm = ms[Math.floor(ms.length / 2)] / 1e3;
console.log(`wasm (Chromium worker): ${samples} samples, ${trials} trials, ${stop}: median ${wasm.toFixed(3)} s over ${ROUNDS} (IMF 1 energy ${runs[0].energy.toExponential(6)})`);
const cwi = join(repo, 'target/release/cwi');
if (existsSync(cwi)) {
  const out = execFileSync(cwi, ['bench', 'eemd', '--samples', String(samples), '--trials', String(trials), '--stop', stop, '--threads', '1', '--repeat', String(ROUNDS)]).toString();
  const native = Number(out.match(/median ([0-9.]+) s/)[1]);
  console.log(out.trim());
  console.log(`wasm / native = ${(wasm / native).toFixed(2)}`);
}
