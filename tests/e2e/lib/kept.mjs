// What the page's saved session keeps, read from its IndexedDB store the way a reload reads it.
import assert from 'node:assert/strict';

// The saved project's entry at `path` (a list of keys; null when none is saved yet, or it has no such entry).
const readSaved = (d, path) => d.page.evaluate((path) => new Promise((done) => {
  const open = indexedDB.open('cwi-lab', 1);
  open.onerror = () => done(null);
  open.onsuccess = () => {
    const get = open.result.transaction('sessions', 'readonly').objectStore('sessions').get('cwi-lab-project');
    get.onsuccess = () => done(typeof get.result === 'string'
      ? path.reduce((value, key) => value?.[key] ?? null, JSON.parse(get.result))
      : null);
    get.onerror = () => done(null);
  };
}), path);

// Waits until the saved project's entry at `path` satisfies `test` (page.evaluate awaits the read;
// waitForFunction takes a returned promise itself for a truthy value, so it cannot wait on IndexedDB).
export async function waitForSaved(d, path, test, what, timeoutMs = 60000) {
  for (const end = Date.now() + timeoutMs; ; await new Promise((r) => setTimeout(r, 500))) {
    const saved = await readSaved(d, path);
    if (saved && test(saved)) return saved;
    assert.ok(Date.now() < end, `the saved session holds ${what} within ${timeoutMs / 1000} s`);
  }
}

// Waits until the saved session's kept results satisfy `test`.
export const waitForKept = (d, test, what, timeoutMs = 60000) => waitForSaved(d, ['kept'], test, what, timeoutMs);
