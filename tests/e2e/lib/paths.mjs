import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { mkdirSync } from 'node:fs';

export const repo = resolve(dirname(fileURLToPath(import.meta.url)), '../../..');
export const dist = process.env.CWI_DIST ?? resolve(repo, 'dist');
export const samples = resolve(repo, 'assets/samples');
export const screenshots = resolve(repo, 'tests/e2e/screenshots');
mkdirSync(screenshots, { recursive: true });
