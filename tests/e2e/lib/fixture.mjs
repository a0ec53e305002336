// One browser and one server for a spec file; a fresh page per test.
import { after, before } from 'node:test';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from './browser.mjs';
import { serve } from './server.mjs';
import { dist } from './paths.mjs';
import { Dashboard } from '../pages/dashboard.mjs';

export function useDashboard() {
  const ctx = {};
  before(async () => {
    if (!existsSync(join(dist, 'index.html'))) throw new Error(`no built dashboard in ${dist}: run trunk build first`);
    ctx.server = await serve(dist);
    ctx.browser = await launch();
  });
  after(async () => {
    await ctx.browser?.close();
    await ctx.server?.close();
  });
  return async () => {
    const page = await ctx.browser.newPage({ viewport: { width: 1280, height: 800 } });
    const dashboard = new Dashboard(page, ctx.server.url);
    await dashboard.open();
    return dashboard;
  };
}
