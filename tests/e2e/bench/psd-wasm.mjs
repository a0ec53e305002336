// Browser benchmark: Yule-Walker (100) + Welch + three band fits of a 20 000-sample history in a Chromium web
// worker, beside `cwi bench psd` natively. The worker times the job (50 repetitions) with performance.now.
//
//   make build-web && cargo build --release && node tests/e2e/bench/psd-wasm.mjs
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const REPEAT = 50;
const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage();
await page.goto(server.url);
const runs = await page.evaluate(async (repeat) => {
  const base = document.baseURI;
  const loader = `importScripts(${JSON.stringify(new URL('worker.js', base).href)}); wasm_bindgen(${JSON.stringify(new URL('worker_bg.wasm', base).href)});`;
  const worker = new Worker(URL.createObjectURL(new Blob([loader], { type: 'text/javascript' })));
  const next = () => new Promise((ok) => { worker.onmessage = (e) => ok(e.data); });
  if ((await next()) !== 'ready') throw new Error('worker did not start');
  const out = [];
  for (let i = 0; i < 5; i++) {
    worker.postMessage(JSON.stringify({ id: i + 1, job: { kind: 'bench_psd', samples: 20000, order: 100, repeat } }));
    const reply = JSON.parse(await next());
    if (!reply.result.Ok) throw new Error(JSON.stringify(reply.result));
    out.push({ ms: reply.elapsed_ms / repeat, b: reply.result.Ok.band1_b });
  }
  worker.terminate();
  return out;
}, REPEAT);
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
