// Page object for the dashboard: what a person does and sees, by data-testid.
import { readFile } from 'node:fs/promises';
import { basename, join } from 'node:path';
import { screenshots } from '../lib/paths.mjs';

export class Dashboard {
  constructor(page, url) {
    this.page = page;
    this.url = url;
    this.consoleErrors = [];
    // Every request the page and its workers make, to check that none leaves the origin.
    this.requests = [];
    page.on('request', (r) => this.requests.push(r.url()));
    page.on('console', (m) => { if (m.type() === 'error') this.consoleErrors.push(m.text()); if (process.env.CWI_CONSOLE) console.log('console:', m.text()); });
    page.on('pageerror', (e) => this.consoleErrors.push(String(e)));
  }

  testid(id) {
    return this.page.getByTestId(id);
  }

  async open() {
    await this.page.goto(this.url);
    await this.testid('dropzone').waitFor();
    await this.page.waitForFunction(() => /\d+ workers/.test(document.querySelector('[data-testid=worker-count]')?.textContent ?? ''));
  }

  /** Drops a file on the drop zone as a browser does: a drop event carrying a DataTransfer. */
  async dropFile(path, name = basename(path), zone = 'dropzone') {
    return this.dropText(await readFile(path, 'latin1'), name, zone);
  }

  async dropText(text, name, zone = 'dropzone') {
    const transfer = await this.page.evaluateHandle(([text, name]) => {
      const dt = new DataTransfer();
      const bytes = Uint8Array.from(text, (c) => c.charCodeAt(0));
      dt.items.add(new File([bytes], name, { type: 'text/plain' }));
      return dt;
    }, [text, name]);
    await this.testid(zone).dispatchEvent('dragover', { dataTransfer: transfer });
    await this.testid(zone).dispatchEvent('drop', { dataTransfer: transfer });
  }

  async pickFile(path) {
    await this.testid('file-input').setInputFiles(path);
  }

  async waitForReport(file) {
    await this.page.waitForFunction(
      (f) => document.querySelector('[data-testid=report-file]')?.textContent === f,
      file,
      { timeout: 30000 },
    );
  }

  async reportValue(key) {
    return (await this.testid(`report-${key}`).textContent()).trim();
  }

  async waitForError() {
    await this.testid('import-error').waitFor({ timeout: 30000 });
    return (await this.testid('import-error').textContent()).trim();
  }

  async waitForErrorText(pattern) {
    await this.page.waitForFunction(
      (src) => new RegExp(src).test(document.querySelector('[data-testid=import-error]')?.textContent ?? ''),
      pattern.source,
      { timeout: 30000 },
    );
    return (await this.testid('import-error').textContent()).trim();
  }

  /** Share of a canvas's pixels that are not white, and of those that are the data's blue and red. */
  async plotInk(id = 'record-plot') {
    return this.testid(id).evaluate((canvas) => {
      const { data } = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
      let ink = 0;
      let blue = 0;
      let red = 0;
      for (let i = 0; i < data.length; i += 4) {
        const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
        if (r < 250 || g < 250 || b < 250) ink++;
        if (b > 150 && r < 100 && g < 100) blue++;
        if (r > 150 && g < 100 && b < 100) red++;
      }
      const n = data.length / 4;
      return { ink: ink / n, blue: blue / n, red: red / n };
    });
  }

  /** Scrolls the element into view and puts the pointer at fractions (fx, fy) of its box; returns the box. */
  async pointAt(id, fx, fy = 0.5) {
    await this.testid(id).scrollIntoViewIfNeeded();
    const box = await this.testid(id).boundingBox();
    // Arrive from a pixel away so that a pointer already there still moves.
    await this.page.mouse.move(box.x + box.width * fx + 1, box.y + box.height * fy);
    await this.page.mouse.move(box.x + box.width * fx, box.y + box.height * fy);
    return box;
  }

  async screenshot(name) {
    const path = join(screenshots, `${name}.png`);
    await this.page.screenshot({ path, fullPage: true });
    return path;
  }
}
