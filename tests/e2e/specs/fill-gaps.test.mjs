// A person's file has a dropout of 1.5 m and one of 6 m. The Data view says which gaps were filled and read as
// measured and which were left out as not measured, marks them on the record plot, and the limit between the
// two is an override like the others: kept when the view is left, refused with its reason when it makes no
// sense (the record stays), and back to its default when another file is read.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useDashboard } from '../lib/fixture.mjs';

const open = useDashboard();

// 1200 m at 0.25 m, a sag of a few mm a 50 m span, no rows over 300.25-301.25 m and 600.25-605.75 m.
function gappyRecord() {
  const rows = ['chainage_m,height_mm'];
  for (let i = 0; i <= 4800; i++) {
    const x = i * 0.25;
    if ((x > 300.1 && x < 301.4) || (x > 600.1 && x < 605.9)) continue;
    const u = (x % 50) / 50;
    rows.push(`${x.toFixed(2)},${(5300 - 40 * u * (1 - u) + Math.sin(x)).toFixed(2)}`);
  }
  return rows.join('\n') + '\n';
}

const gapsRow = (d) => d.reportValue('gaps');
const waitForGaps = (d, pattern) =>
  d.page.waitForFunction(
    (src) => new RegExp(src).test(document.querySelector('[data-testid=report-gaps]')?.textContent ?? ''),
    pattern.source,
    { timeout: 30000 },
  );

/** The longest runs of pixels, over three rows of the record plot, that are the amber and the grey of the
 * gap marks (over white or over a light mesh line; the mesh's own lines are one pixel wide). */
const gapInk = (d) =>
  d.testid('record-plot').evaluate((canvas) => {
    const longest = (is) => {
      let best = 0;
      for (const f of [0.4, 0.5, 0.6]) {
        const { data } = canvas.getContext('2d').getImageData(0, Math.round(f * canvas.height), canvas.width, 1);
        let run = 0;
        for (let i = 0; i < data.length; i += 4) {
          run = is(data[i], data[i + 1], data[i + 2]) ? run + 1 : 0;
          best = Math.max(best, run);
        }
      }
      return best;
    };
    return {
      amber: longest((r, g, b) => r > 200 && r - g > 20 && g - b > 40),
      grey: longest((r, g, b) => Math.abs(r - g) < 4 && Math.abs(g - b) < 4 && r > 170 && r < 215),
      width: canvas.width,
    };
  });

/** `gapInk` once it meets `ok`, within 10 s (a redraw follows an edit within a frame or two). */
async function gapInkWhen(d, ok) {
  let ink;
  for (let tries = 0; tries < 100; tries++) {
    ink = await gapInk(d);
    if (ok(ink)) return ink;
    await d.page.waitForTimeout(100);
  }
  assert.fail(`the gap marks never showed as expected: ${JSON.stringify(ink)}`);
}

test('gaps are named, marked and read by the limit the person sets', async () => {
  const d = await open();
  const text = gappyRecord();
  await d.dropText(text, 'gappy.csv');
  await d.waitForReport('gappy.csv');
  assert.match(await gapsRow(d), /^1 filled and read as measured \(each up to 2 m, amber on the plot\); 1 not measured \(6\.0 m in all, each over 2 m/);
  await gapInkWhen(d, (ink) => ink.amber >= 2 && ink.grey >= 3);
  await d.testid('data-from').fill('590');
  await d.testid('data-from').press('Enter');
  await d.testid('data-to').fill('620');
  await d.testid('data-to').press('Enter');
  // The 6 m gap fills a fifth of the 30 m shown.
  await gapInkWhen(d, (ink) => ink.grey > 0.15 * ink.width && ink.amber === 0);
  await d.screenshot('data-view-gaps');

  // Gaps of up to 10 m read as measured: both are.
  await d.page.locator('[data-testid=import-overrides] summary').click();
  assert.equal(await d.testid('override-max-gap').inputValue(), '2');
  await d.testid('override-max-gap').fill('10');
  await d.testid('override-max-gap').press('Enter');
  await d.testid('override-reread').click();
  await waitForGaps(d, /^2 filled and read as measured \(each up to 10 m, amber on the plot\)$/);

  // Kept when the view is left and its tab clicked again, the choices as the typed values.
  await d.testid('override-decimal-comma').selectOption('no');
  await d.testid('override-nominal').fill('5300');
  await d.testid('override-nominal').press('Enter');
  await d.testid('nav-campaign').click();
  await d.testid('nav-data').click();
  await d.testid('nav-data').click();
  assert.equal(await d.testid('override-max-gap').inputValue(), '10');
  assert.equal(await d.testid('override-decimal-comma').inputValue(), 'no');
  assert.equal(await d.testid('override-nominal').inputValue(), '5300');

  // What makes no sense is refused, named, and the record read before stays.
  await d.page.locator('[data-testid=import-overrides] summary').click();
  await d.testid('override-max-gap').fill('two');
  await d.testid('override-max-gap').press('Enter');
  await d.testid('override-reread').click();
  assert.equal((await d.testid('override-error').textContent()).trim(),
    "longest gap read as measured: 'two' is not zero or a positive number of metres");
  await d.testid('override-max-gap').fill('-1');
  await d.testid('override-max-gap').press('Enter');
  await d.testid('override-reread').click();
  const error = await d.waitForErrorText(/longest gap to interpolate/);
  assert.match(error, /gappy\.csv/);
  assert.match(error, /-1/);
  assert.match(await gapsRow(d), /^2 filled .*each up to 10 m/, 'the record read before stays');

  // Another file is read with the defaults, and the overrides say so.
  await d.dropText(text, 'again.csv');
  await d.waitForReport('again.csv');
  assert.match(await gapsRow(d), /^1 filled .*; 1 not measured/);
  assert.equal(await d.testid('override-max-gap').inputValue(), '2');
  assert.equal(await d.testid('override-decimal-comma').inputValue(), '');
  assert.equal(await d.testid('override-nominal').inputValue(), '');
  assert.deepEqual(d.consoleErrors, []);
});
