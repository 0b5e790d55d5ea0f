// Where the page's load time goes (bench/results/web.md): serves a built site, opens it in
// headless Chromium (WebGL on SwiftShader) and prints, from navigation start, when each
// resource arrived (Resource Timing), the page's own phase marks (window.treesway.timing)
// and, after a few seconds of running, its stats. A benchmark: nothing is asserted.
//   node web/test/load_probe.mjs --site DIR [--chromium PATH] [--runs N] [--query '?x=y'] [--wait-ms 4000]
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
if (!args.site) { console.error('load_probe.mjs: --site is required'); process.exit(2); }
const chromium = args.chromium ?? process.env.CHROMIUM ?? '/usr/bin/chromium';
const server = spawn(process.execPath, [path.join(here, '..', 'serve.mjs'), args.site, '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve) => {
  let text = '';
  server.stdout.on('data', (d) => { text += d; const m = text.match(/http:\/\/localhost:\d+\//); if (m) resolve(m[0]); });
});
const profile = mkdtempSync(path.join(os.tmpdir(), 'treesway-probe-'));
const browser = await puppeteer.launch({
  executablePath: chromium, headless: true, userDataDir: profile, defaultViewport: { width: 1024, height: 700 },
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox',
         '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
         '--disable-dev-shm-usage', '--window-size=1024,700'],
});
try {
  for (let run = 0; run < +(args.runs ?? 1); ++run) {
    const page = await browser.newPage();
    page.on('pageerror', (e) => console.log(`  page error: ${e.message}`));
    await page.goto(url + (args.query ?? ''), { waitUntil: 'load' });
    await page.waitForFunction(() => window.treesway?.ready === true, { timeout: 120000 });
    const r = await page.evaluate(() => ({
      timing: window.treesway.timing, readyMs: window.treesway.readyMs,
      res: performance.getEntriesByType('resource').map((e) => [e.name.replace(/^.*\//, ''), e.startTime, e.responseEnd]),
      nav: performance.getEntriesByType('navigation').map((e) => [e.domContentLoadedEventEnd, e.loadEventEnd])[0],
    }));
    await new Promise((res) => setTimeout(res, +(args['wait-ms'] ?? 4000)));
    const s = await page.evaluate(() => window.treesway.stats());
    console.log(`run ${run + 1}: ready (first frame of the moving tree) ${r.readyMs.toFixed(0)} ms after navigation start`);
    for (const [n, a, b] of r.res) console.log(`  resource ${n}: ${a.toFixed(0)} -> ${b.toFixed(0)} ms`);
    console.log(`  DOMContentLoaded ${r.nav[0].toFixed(0)} ms, load ${r.nav[1].toFixed(0)} ms`);
    for (const [k, v] of Object.entries(r.timing)) console.log(`  ${k}: ${typeof v === 'number' ? v.toFixed(0) + ' ms' : JSON.stringify(v)}`);
    console.log(`  stats: ${s.statsLine}`);
    await page.close();
  }
} finally {
  await browser.close().catch(() => {});
  server.kill();
  rmSync(profile, { recursive: true, force: true });
}
