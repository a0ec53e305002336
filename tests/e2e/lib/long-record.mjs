// A long inspection export written for the long-record spec: 250 km at 0.05 m (5 000 001 rows, about 88 MB),
// chainage in km and height in m with semicolons, as the user had it. The wire: a 55 m span with 6
// dropper bays, each bay (9.17 m) sagging 6 mm between its dropper points, two long waves of irregularity, a 0.3 mm
// sensor noise and an overlap every 1.5 km (a 400 mm rise over 80 m). Written once per machine and reused.
import { createWriteStream, existsSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const LONG_ROWS = 5_000_001;
export const SPAN_M = 55;
export const BAYS = 6;

/** The wire's height at chainage x (m), mm, and `noise` a value in [-0.5, 0.5). */
function height(x, noise) {
  const bay = SPAN_M / BAYS;
  const d = x % bay;
  const sag = 6 * (4 * d * (bay - d)) / (bay * bay);
  const waves = 3 * Math.sin(x / 37.1) + 5 * Math.sin(x / 211.7);
  const o = x % 1500;
  const overlap = o > 700 && o < 780 ? 400 * Math.sin((Math.PI * (o - 700)) / 80) ** 2 : 0;
  return 5300 - sag + waves + overlap + 0.6 * noise;
}

export async function longRecord() {
  const path = join(tmpdir(), `cwi-long-250km-${LONG_ROWS}-${BAYS}bays.csv`);
  if (existsSync(path) && statSync(path).size > 80e6) return path;
  const out = createWriteStream(path);
  out.write('Chainage [km];Contact wire height [m]\n');
  let seed = 12345;
  const chunk = [];
  for (let i = 0; i < LONG_ROWS; i++) {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    const x = i * 0.05;
    chunk.push(`${(x / 1000).toFixed(5)};${(height(x, seed / 2147483648 - 0.5) / 1000).toFixed(5)}\n`);
    if (chunk.length === 100_000) {
      if (!out.write(chunk.join(''))) await new Promise((r) => out.once('drain', r));
      chunk.length = 0;
    }
  }
  out.write(chunk.join(''));
  await new Promise((r) => out.end(r));
  return path;
}
