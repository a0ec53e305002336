// Browser benchmark: the residual loop on a 6 km record (`cwi bench diagnose`'s, written by it) in a Chromium
// web worker, beside the same work natively. The worker times the job itself (import and diagnosis; message
// passing excluded); the native figure comes from the same command that wrote the record.
//
//   make build-web && cargo build --release && node tests/e2e/bench/diagnose-wasm.mjs [dx_m]
//   (CWI=path/to/cwi if the release binary is not in target/release)
import { execFileSync } from 'node:child_process';
import { readFileSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { runJobsInWorker } from '../lib/worker.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const [dx = '0.25'] = process.argv.slice(2);
const cwi = process.env.CWI ?? join(repo, 'target/release/cwi');
const file = join(mkdtempSync(join(tmpdir(), 'cwi-bench-')), 'six.csv');
const out = execFileSync(cwi, ['bench', 'diagnose', '--dx', dx, '--repeat', '5', '--write-record', file]).toString().trim();
const native = Number(out.match(/median ([0-9.]+) s/)[1]);
const text = readFileSync(file, 'utf8');
// The design `cwi bench diagnose` declares: china350's wires at the generator's 27 kN.
const design = JSON.parse(readFileSync(join(repo, 'assets/catenaries/china350.json'), 'utf8'));
design.contact_wire.tension = 27000;
const job = { kind: 'diagnose', file: 'six.csv', text, import: {}, design, settings: { contact_force: false } };

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage();
await page.goto(server.url);
const runs = await runJobsInWorker(page, Array.from({ length: 5 }, () => job));
await browser.close();
await server.close();
const ms = runs.map((r) => r.elapsed_ms).sort((a, b) => a - b);
const wasm = ms[Math.floor(ms.length / 2)] / 1e3;
console.log(out);
console.log(`wasm (Chromium worker): median ${wasm.toFixed(3)} s over ${ms.length} runs, ${runs[0].result.Ok.report.effects.length} effect(s) claimed`);
console.log(`wasm / native = ${(wasm / native).toFixed(2)}`);
