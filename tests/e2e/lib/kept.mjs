// What the page's saved session keeps, read from its IndexedDB store the way a reload reads it.
import assert from 'node:assert/strict';

// The saved project's `kept` results (null when none is saved yet).
const readKept = (d) => d.page.evaluate(() => new Promise((done) => {
  const open = indexedDB.open('cwi-lab', 1);
  open.onerror = () => done(null);
  open.onsuccess = () => {
    const get = open.result.transaction('sessions', 'readonly').objectStore('sessions').get('cwi-lab-project');
    get.onsuccess = () => done(typeof get.result === 'string' ? JSON.parse(get.result).kept ?? null : null);
    get.onerror = () => done(null);
  };
}));

// Waits until the saved session's kept results satisfy `test` (page.evaluate awaits the read; waitForFunction
// takes a returned promise itself for a truthy value, so it cannot wait on IndexedDB).
export async function waitForKept(d, test, what, timeoutMs = 60000) {
  for (const end = Date.now() + timeoutMs; ; await new Promise((r) => setTimeout(r, 500))) {
    const kept = await readKept(d);
    if (kept && test(kept)) return kept;
    assert.ok(Date.now() < end, `the saved session holds ${what} within ${timeoutMs / 1000} s`);
  }
}
