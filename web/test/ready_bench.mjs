// Page-ready benchmark (bench/results/web.md): for each run and each site (interleaved, so
// that a loaded machine treats them alike), a fresh headless Chromium (new profile: nothing
// cached, as in web_test.mjs) opens the page and reports the time from navigation start to
// the first frame of the moving tree (window.treesway.readyMs, the test's definition of
// ready) and the page's phase marks (window.treesway.timing). Prints each run and the
// medians. Nothing is asserted.
//   node web/test/ready_bench.mjs --site DIR[,DIR2...] [--runs N] [--chromium PATH] [--query '?x=y']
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
if (!args.site) { console.error('ready_bench.mjs: --site DIR[,DIR...] is required'); process.exit(2); }
const sites = args.site.split(',');
const runs = +(args.runs ?? 3);
const chromium = args.chromium ?? process.env.CHROMIUM ?? '/usr/bin/chromium';
const W = 1024, H = 700;

async function serve(dir) {
  const server = spawn(process.execPath, [path.join(here, '..', 'serve.mjs'), dir, '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve) => {
    let text = '';
    server.stdout.on('data', (d) => { text += d; const m = text.match(/http:\/\/localhost:\d+\//); if (m) resolve(m[0]); });
  });
  return { server, url };
}
const servers = [];
for (const s of sites) servers.push(await serve(s));
const results = sites.map(() => []);
const median = (a) => { const b = [...a].sort((x, y) => x - y); const n = b.length; return n % 2 ? b[(n - 1) / 2] : (b[n / 2 - 1] + b[n / 2]) / 2; };
const load = () => os.loadavg()[0].toFixed(1);
try {
  for (let run = 0; run < runs; ++run) {
    for (let k = 0; k < sites.length; ++k) {
      const profile = mkdtempSync(path.join(os.tmpdir(), 'treesway-ready-'));
      const browser = await puppeteer.launch({
        executablePath: chromium, headless: true, userDataDir: profile, defaultViewport: { width: W, height: H },
        args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox',
               '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
               '--disable-dev-shm-usage', `--window-size=${W},${H}`],
      });
      try {
        const page = await browser.newPage();
        const errors = [];
        page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
        page.on('pageerror', (e) => errors.push(e.message));
        const l0 = load();
        await page.goto(servers[k].url + (args.query ?? ''), { waitUntil: 'load' });
        await page.waitForFunction(() => window.treesway?.ready === true, { timeout: 120000, polling: 50 });
        const r = await page.evaluate(() => ({ readyMs: window.treesway.readyMs, timing: window.treesway.timing }));
        results[k].push(r);
        const phases = Object.entries(r.timing).map(([n, v]) => `${n} ${typeof v === 'number' ? v.toFixed(0) : v}`).join(', ');
        console.log(`run ${run + 1} site ${k + 1} (${path.basename(sites[k])}, load ${l0}): ready ${r.readyMs.toFixed(0)} ms | ${phases}` +
                    (errors.length ? ` | ERRORS: ${errors.join('; ')}` : ''));
      } finally {
        await browser.close().catch(() => {});
        rmSync(profile, { recursive: true, force: true });
      }
    }
  }
  for (let k = 0; k < sites.length; ++k) {
    const keys = Object.keys(results[k][0].timing);
    const med = keys.map((n) => {
      const v = results[k].map((r) => r.timing[n]).filter((x) => typeof x === 'number');
      return v.length ? `${n} ${median(v).toFixed(0)}` : null;
    }).filter(Boolean).join(', ');
    console.log(`site ${k + 1} (${sites[k]}): median ready ${median(results[k].map((r) => r.readyMs)).toFixed(0)} ms over ${results[k].length} runs ` +
                `[${results[k].map((r) => r.readyMs.toFixed(0)).join(' ')}] | medians: ${med}`);
  }
} finally {
  for (const s of servers) s.server.kill();
}
