// A person types values no run can take: a seed whose samples would pass the largest 64-bit number, a speed of
// a billionth of a km/h, a speed above the contact wire's wave speed. Each form says what is wrong with which
// value and what it may be; nothing runs, the page keeps working, and the earlier results stay. A record longer
// than the browser takes is refused before it is read.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { useDashboard } from '../lib/fixture.mjs';
import { samples } from '../lib/paths.mjs';

const open = useDashboard();
const text = async (d, id) => (await d.testid(id).textContent()).trim();
const type = async (d, id, value) => {
  await d.testid(id).fill(value);
  await d.testid(id).press('Enter');
};

test('the Campaign view refuses an overflowing seed, a tiny speed and one above the wave speed, then runs', async () => {
  const d = await open();
  await d.testid('nav-campaign').click();
  await d.testid('campaign-catenary').selectOption('en50318');
  await d.testid('campaign-pantograph').selectOption('en50318');
  await type(d, 'campaign-speeds', '300');
  await type(d, 'campaign-samples', '2');
  await type(d, 'campaign-seed', '18446744073709551615');
  await d.testid('campaign-run').click();
  assert.match(await text(d, 'campaign-error'), /^seed: 18446744073709551615 is outside 0 to 18446744073709551614 for 2 samples/);
  assert.equal(await d.testid('campaign-progress-text').count(), 0, 'nothing started');
  await type(d, 'campaign-seed', '18446744073709551616');
  await d.testid('campaign-run').click();
  assert.match(await text(d, 'campaign-error'), /^first seed: '18446744073709551616' is not a whole number from 0 to 18446744073709551615$/);
  await type(d, 'campaign-seed', '0');
  await type(d, 'campaign-speeds', '300, 0.000000001');
  await d.testid('campaign-run').click();
  assert.match(await text(d, 'campaign-error'), /^at 1e-9 km\/h: speed: 1e-9 km\/h is outside 10 to 500 km\/h/);
  await type(d, 'campaign-speeds', '300, 480');
  await d.testid('campaign-run').click();
  assert.match(await text(d, 'campaign-error'), /^at 480 km\/h: speed 480\.0 km\/h is at or above the contact wire's wave speed 438\.2 km\/h \(v\/c 1\.10\)/);
  await d.screenshot('campaign-refused');
  // The form still works: the largest seed that fits runs.
  await type(d, 'campaign-speeds', '300');
  await type(d, 'campaign-seed', '18446744073709551614');
  await d.testid('campaign-run').click();
  await d.page.waitForFunction(() => document.querySelector('[data-testid=campaign-progress-text]')?.textContent === '3 of 3 runs', null, { timeout: 120000 });
  assert.equal(await d.testid('campaign-error').count(), 0);
  assert.equal(await d.testid('campaign-failures').count(), 0);
  assert.deepEqual(d.consoleErrors, []);
});

test('the Dynamics view refuses a tiny speed before any worker runs it, and keeps the last run', async () => {
  const d = await open();
  await d.testid('nav-dynamics').click();
  await type(d, 'dynamics-speed', '250');
  await d.testid('dynamics-run').click();
  await d.testid('dynamics-summary').waitFor({ timeout: 60000 });
  const before = await text(d, 'dynamics-summary');
  for (const [speed, message] of [
    ['0.000000001', /^speed: 1e-9 km\/h is outside 10 to 500 km\/h/],
    ['1e-300', /^speed: 1e-300 km\/h is outside 10 to 500 km\/h/],
    ['480', /^speed 480\.0 km\/h is at or above the contact wire's wave speed 438\.2 km\/h/],
  ]) {
    await type(d, 'dynamics-speed', speed);
    await d.testid('dynamics-run').click();
    assert.match(await text(d, 'dynamics-error'), message);
    assert.equal(await text(d, 'dynamics-summary'), before, 'the last run stays');
  }
  await d.screenshot('dynamics-refused');
  assert.deepEqual(d.consoleErrors, []);
});

/** Drops a file made in the page (too big to send from here): `kind` 'zeros' of `bytes`, or 'rows' of `0,1`. */
async function dropMade(d, name, kind, count) {
  const transfer = await d.page.evaluateHandle(([name, kind, count]) => {
    const dt = new DataTransfer();
    const parts = kind === 'zeros' ? [new Uint8Array(count)] : ['x,h\n', '0,1\n'.repeat(count)];
    dt.items.add(new File(parts, name, { type: 'text/plain' }));
    return dt;
  }, [name, kind, count]);
  await d.testid('dropzone').dispatchEvent('dragover', { dataTransfer: transfer });
  await d.testid('dropzone').dispatchEvent('drop', { dataTransfer: transfer });
}

test('a record longer than the browser takes is refused, a file too big before it is read, and the last one stays', async () => {
  const d = await open();
  await d.dropFile(join(samples, 'line_a.csv'));
  await d.waitForReport('line_a.csv');
  // 403 MB: over the 402 MB (48 bytes a row for 8 388 608 rows) a file may have; refused by its size alone.
  await dropMade(d, 'huge.csv', 'zeros', 403_000_000);
  let error = await d.waitForErrorText(/huge\.csv/);
  assert.match(error, /^huge\.csv: 403\.0 MB, more than the 402\.7 MB a file may have here/);
  assert.match(error, /nothing was read/);
  assert.equal(await d.reportValue('file'), 'line_a.csv', 'the previous record stays');
  // 8 400 000 rows: past the 8 388 608 samples a browser record may have, counted before anything is parsed.
  await dropMade(d, 'long.csv', 'rows', 8_400_000);
  error = await d.waitForErrorText(/long\.csv/);
  assert.match(error, /long\.csv: 8400002 lines or samples, more than the 8388608 a record may have here \(the browser's limit/);
  assert.equal(await d.reportValue('file'), 'line_a.csv', 'the previous record stays');
  assert.deepEqual(d.consoleErrors, []);
});
