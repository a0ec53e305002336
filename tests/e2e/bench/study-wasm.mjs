// Browser benchmark: the paper's study as the Campaign view opens on it (china350-song2020, DSA380, 300, 330,
// 350 and 370 km/h, the ideal catenary and N samples a speed), run in the dashboard on all workers, beside
// `cwi campaign` with the same plan on as many threads, in the same session. Wall time, click to last run
// (the page's clock) against the CLI's process time.
//
//   make build-web && cargo build --release && node tests/e2e/bench/study-wasm.mjs [N]   (N = 500: the study)
//   (CWI=path/to/cwi if the release binary is not in target/release)
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { launch } from '../lib/browser.mjs';
import { serve } from '../lib/server.mjs';
import { dist, repo } from '../lib/paths.mjs';

const [samples = '47'] = process.argv.slice(2);
const cwi = process.env.CWI ?? join(repo, 'target/release/cwi');

const server = await serve(dist);
const browser = await launch();
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.goto(server.url);
await page.waitForFunction(() => /\d+ workers/.test(document.querySelector('[data-testid=worker-count]')?.textContent ?? ''));
const workers = Number((await page.getByTestId('worker-count').textContent()).match(/(\d+) workers/)[1]);
await page.getByTestId('nav-campaign').click();
await page.getByTestId('campaign-samples').fill(samples);
await page.getByTestId('campaign-samples').press('Enter');
const total = 4 * (Number(samples) + 1);
const t0 = await page.evaluate(() => performance.now());
await page.getByTestId('campaign-run').click();
await page.waitForFunction((t) => document.querySelector('[data-testid=campaign-progress-text]')?.textContent.startsWith(`${t} of ${t} runs`), total, { timeout: 3600e3, polling: 200 });
const browserS = ((await page.evaluate(() => performance.now())) - t0) / 1e3;
const failures = await page.getByTestId('campaign-failures').count();
await browser.close();
await server.close();

const start = process.hrtime.bigint();
execFileSync(cwi, ['campaign', '--catenary', 'china350-song2020', '--pantograph', 'dsa380', '--speeds', '300,330,350,370',
  '--samples', samples, '--seed', '0', '--threads', String(workers), '--json']);
const nativeS = Number(process.hrtime.bigint() - start) / 1e9;
console.log(`${total} runs (4 speeds x ${samples} samples and the ideal), ${workers} workers / threads`);
console.log(`browser: ${browserS.toFixed(1)} s (${failures ? 'with failures' : 'no failures'}); cwi campaign: ${nativeS.toFixed(1)} s`);
console.log(`browser / native = ${(browserS / nativeS).toFixed(2)}`);
