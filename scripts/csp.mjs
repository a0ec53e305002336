// Trunk post-build hook: puts the page's Content-Security-Policy into the built index.html. Nothing but the
// page's own origin: scripts from it and the one inline module Trunk writes to start the app (allowed by its
// SHA-256, computed here because its text changes with every build's file hashes), WebAssembly compiled from
// those scripts ('wasm-unsafe-eval'), workers from the origin or from the blob: loader the worker pool makes,
// fetches to the origin only (the bundled samples), images from the origin, data: (the empty icon) and blob:
// (plot exports), style sheets from the origin and style attributes (plotters measures text in a styled span).
// Run by Trunk with TRUNK_STAGING_DIR set (Trunk.toml, [[hooks]]).
import { readFileSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { join } from 'node:path';

const dir = process.env.TRUNK_STAGING_DIR;
if (!dir) throw new Error('csp.mjs runs as a Trunk post_build hook (TRUNK_STAGING_DIR is not set)');
const file = join(dir, 'index.html');
const html = readFileSync(file, 'utf8');
const inline = [...html.matchAll(/<script(?![^>]*\bsrc=)[^>]*>([\s\S]*?)<\/script>/g)].map((m) => m[1]);
if (inline.length === 0) throw new Error(`${file}: no inline script to allow (has Trunk changed its loader?)`);
const hashes = inline.map((text) => `'sha256-${createHash('sha256').update(text, 'utf8').digest('base64')}'`);
const policy = [
  "default-src 'self'",
  `script-src 'self' 'wasm-unsafe-eval' ${hashes.join(' ')}`,
  "worker-src 'self' blob:",
  "connect-src 'self'",
  "img-src 'self' data: blob:",
  "style-src 'self'",
  // Style attributes only (no inline style sheets): plotters measures each label's text in a span it styles.
  "style-src-attr 'unsafe-inline'",
  "object-src 'none'",
  "base-uri 'self'",
  "form-action 'none'",
].join('; ');
const meta = `<meta http-equiv="Content-Security-Policy" content="${policy}" />`;
if (html.includes('http-equiv="Content-Security-Policy"')) throw new Error(`${file}: already has a policy`);
// Right after the character set, which must come first.
const at = /<meta charset="[^"]*"\s*\/?>/.test(html) ? /(<meta charset="[^"]*"\s*\/?>)/ : /(<head>)/;
writeFileSync(file, html.replace(at, `$1\n    ${meta}`));
