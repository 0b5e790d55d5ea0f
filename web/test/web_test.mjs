// The browser test of treesway's page (scripts/test-web.sh runs it; docs/web.md).
//   node web/test/web_test.mjs --site DIR --out DIR --cli TREESWAY --hash TREESWAY_WEB_HASH
//                             --validator tools/gltf-check/validate.mjs [--chromium PATH]
// Serves the built site on a free local port, drives Debian's Chromium headless (WebGL on
// SwiftShader) with puppeteer-core and checks, failing with a message on the first miss:
//  1. the page draws its first frame; the tree is drawn (non-sky pixels where it stands) and
//     moves between two screenshots; the stats line reports the solver's steps/s (its worker)
//     and the frames/s apart (printed, not asserted: speed is for benchmarks), and the time
//     from navigation to the first frame of the moving tree;
//  2. changing the species control changes the picture;
//  3. the page's pose hash equals the native one (treesway_web_hash) for a fixed scene, with
//     the module the page chose (SIMD where the browser has it) and with the portable one
//     (the page at ?wasm=portable);
//  4. the GLB the page downloads passes the Khronos validator, and the scene TOML it downloads
//     gives in `treesway simulate` the trunk-top and wind series the page computed, equal at
//     the CSV's printed precision (9 significant digits);
//  5. nothing was logged as an error in the browser console.
// Screenshots and downloads stay in --out for a person to look at.
import { spawn, execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';
import { PNG } from 'pngjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
for (const k of ['site', 'out', 'cli', 'hash', 'validator'])
  if (!args[k]) { console.error(`web_test.mjs: --${k} is required`); process.exit(2); }
const chromium = args.chromium ?? process.env.CHROMIUM ?? '/usr/bin/chromium';
const out = path.resolve(args.out);
mkdirSync(out, { recursive: true });
const downloads = path.join(out, 'downloads');
rmSync(downloads, { recursive: true, force: true });
mkdirSync(downloads);

const DT = '0.016666666666666666';  // 1/60 s, the page's step, to 17 digits (round-trips)
const W = 1024, H = 700;
const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
  return ok;
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---- the local server ----
const server = spawn(process.execPath, [path.join(here, '..', 'serve.mjs'), args.site, '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => {
    text += d;
    const m = text.match(/http:\/\/localhost:\d+\//);
    if (m) resolve(m[0]);
  });
  server.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}`)));
});

const profile = mkdtempSync(path.join(os.tmpdir(), 'treesway-chromium-'));
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  userDataDir: profile,
  defaultViewport: { width: W, height: H },
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox',
         '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
         '--disable-dev-shm-usage', `--window-size=${W},${H}`],
});
let exitCode = 1;
const consoleErrors = [];
const consoleAll = [];
try {
  const page = await browser.newPage();
  page.on('console', (m) => {
    consoleAll.push(`${m.type()}: ${m.text()}`);
    if (m.type() === 'error') consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => consoleErrors.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  const cdp = await page.createCDPSession();
  await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });

  // ---- 1. first frame, drawn, moving ----
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.treesway?.ready === true, { timeout: 60000 });
  const readyWall = Date.now() - t0;
  const readyMs = await page.evaluate(() => window.treesway.readyMs);
  const tm = await page.evaluate(() => window.treesway.timing);
  const f0 = (x) => (x == null ? '-' : x.toFixed(0));
  console.log(`  of which (ms after navigation start): app.js starts ${f0(tm.pageStart)}, WebGL context ${f0(tm.contextReady)}, ` +
              `three.js loaded ${f0(tm.threeLoaded)}, ` +
              `WebGL renderer ${f0(tm.rendererReady)}, shader programs compiled ${f0(tm.programsReady)}; in the worker: ` +
              `started ${f0(tm.worker_workerStart)}, module ready ${f0(tm.worker_moduleReady)} ` +
              `(${f0(tm.moduleMs)} ms to fetch + compile), tree grown ${f0(tm.worker_treeStart)} -> ${f0(tm.worker_treeGrown)} ` +
              `(${f0(tm.treeBuildMs)} ms), meshes on the page ${f0(tm.treeArrived)}`);
  console.log(`time to the first moving frame (page ready: the tree drawn, stepping): ${readyMs.toFixed(0)} ms after navigation start ` +
              `(${readyWall} ms wall from goto)`);
  // The first moving frame draws the bark; the leaves join in the next one.
  await page.waitForFunction(() => window.treesway.timing.firstLeafFrame != null, { timeout: 60000 });
  const leafMs = await page.evaluate(() => window.treesway.timing.firstLeafFrame);
  const doneMs = await page.evaluate(() => window.treesway.timing.firstFrameDone);
  console.log(`  the first frame finished on the GPU (its fence) by ${f0(doneMs)} ms; ` +
              `the first frame with the leaves: ${leafMs.toFixed(0)} ms after navigation start`);
  const box = await page.evaluate(() => window.treesway.upperBox());
  const clip = {
    x0: Math.max(330, Math.floor(box.x0)), x1: Math.min(W - 1, Math.ceil(box.x1)),
    y0: Math.max(0, Math.floor(box.y0)), y1: Math.min(H - 40, Math.ceil(box.y1)),
  };
  const shot = async (name) => {
    const file = path.join(out, name);
    await page.screenshot({ path: file });
    return PNG.sync.read(readFileSync(file));
  };
  const px = (png, x, y) => { const i = 4 * (y * png.width + x); return [png.data[i], png.data[i + 1], png.data[i + 2]]; };
  const far = (a, b, tol) => Math.max(Math.abs(a[0] - b[0]), Math.abs(a[1] - b[1]), Math.abs(a[2] - b[2])) > tol;
  const fraction = (png, pred) => {
    let n = 0, hit = 0;
    for (let y = clip.y0; y <= clip.y1; ++y) for (let x = clip.x0; x <= clip.x1; ++x, ++n) if (pred(png, x, y)) ++hit;
    return { hit, n, f: n ? hit / n : 0 };
  };
  await sleep(800);
  const a = await shot('web-1-spruce-t1.png');
  await sleep(1500);
  const b = await shot('web-2-spruce-t2.png');
  const sky = px(a, 345, 60);  // right of the panel, above the tree's box and the horizon
  const drawn = fraction(a, (p, x, y) => far(px(p, x, y), sky, 40));
  check(clip.x1 - clip.x0 > 20 && clip.y1 - clip.y0 > 20, `the tree's upper part is on screen (box ${JSON.stringify(clip)})`);
  check(drawn.f > 0.05, `tree drawn: ${(100 * drawn.f).toFixed(1)} % of the pixels in its upper box are not sky (need > 5 %)`);
  const moved = fraction(a, (p, x, y) => far(px(p, x, y), px(b, x, y), 30));
  check(moved.hit > 150 && moved.f > 0.002,
        `tree moved: ${moved.hit} pixels (${(100 * moved.f).toFixed(2)} %) of its box changed in 1.5 s (need > 150 and > 0.2 %)`);

  // ---- the spruce's speed, from the page's own stats line ----
  await sleep(2000);
  const s = await page.evaluate(() => window.treesway.stats());
  console.log(`spruce (${s.segments} segments, ${s.leaves} leaves, leaf flutter on, ${s.kernels} kernels): ` +
              `physics ${s.stepsPerSec.toFixed(1)} steps/s at dt 1/60 s in its worker (one step ${s.stepMs.toFixed(2)} ms, ` +
              `${(1000 / s.stepMs).toFixed(0)} steps/s possible); render ${s.fps.toFixed(2)} frames/s (frame ` +
              `${s.frameMs.toFixed(1)} ms, JS per frame ${s.workMs.toFixed(2)} ms); tree grown in ${s.buildMs.toFixed(0)} ms`);
  console.log(`page stats line: ${s.statsLine}`);
  check(/physics .* steps\/s/.test(s.statsLine) && /frames\/s/.test(s.statsLine) && s.stepsPerSec > 0,
        'the stats line reports physics steps/s and frames/s');

  // ---- 3. pose hash: the same bits as the native build ----
  const fixed = readFileSync(path.join(here, 'hash_scene.toml'), 'utf8');
  const counts = [0, 1, 60, 300];  // 0: the rest pose (the grown tree alone)
  const web = await page.evaluate((text, c) => window.treesway.hashScene(text, 1 / 60, c), fixed, counts);
  const nativeOut = execFileSync(args.hash, [path.join(here, 'hash_scene.toml'), DT, ...counts.map(String)], { encoding: 'utf8' });
  const native = [...nativeOut.matchAll(/hash ([0-9a-f]{16})/g)].map((m) => m[1]);
  console.log(`pose hash after ${counts.join(', ')} steps: web (${s.kernels}) ${web.hashes.join(' ')} | native ` +
              `${native.join(' ')} (${nativeOut.split('\n')[0]}); the page's worker ran 300 steps in ${web.ms.toFixed(0)} ms`);
  check(native.length === counts.length && web.hashes.every((h, i) => h === native[i]),
        `the WebAssembly pose hash (${s.kernels} kernels) equals the native one at every step count`);
  // The portable module (the reference) in a page of its own.
  {
    const p2 = await browser.newPage();
    p2.on('pageerror', (e) => consoleErrors.push(`page error (portable): ${e.message}`));
    await p2.goto(url + '?wasm=portable', { waitUntil: 'load' });
    await p2.waitForFunction(() => window.treesway?.ready === true, { timeout: 120000 });
    const k2 = await p2.evaluate(() => window.treesway.stats().kernels);
    // Up to 60 steps: the portable kernels are 3-8x slower in wasm; the SIMD module above ran 300.
    const c2 = counts.filter((c) => c <= 60);
    const w2 = await p2.evaluate((text, c) => window.treesway.hashScene(text, 1 / 60, c), fixed, c2);
    await p2.close();
    console.log(`pose hash, portable module (${k2} kernels) after ${c2.join(', ')} steps: ${w2.hashes.join(' ')}; ` +
                `${c2[c2.length - 1]} steps in ${w2.ms.toFixed(0)} ms`);
    check(k2 === 'portable' && w2.hashes.length === c2.length && w2.hashes.every((h, i) => h === native[i]),
          'the portable WebAssembly module (?wasm=portable) gives the same pose hashes');
  }

  // ---- 2. another species: another picture ----
  const other = await page.evaluate(() => [...document.querySelectorAll('#species option')].map((o) => o.value)
    .find((v) => v !== 'spruce' && v !== '(pasted)' && !v.includes('pine')));
  const trees = await page.evaluate(() => window.treesway.trees);
  await page.select('#species', other);
  // The worker grows the new tree, then a few frames of it (the full-crown birch has 164k
  // leaves: SwiftShader frames of 2-5 s on a loaded 2-core host).
  await page.waitForFunction((t) => window.treesway.trees > t, { timeout: 180000 }, trees);
  const before = await page.evaluate(() => window.treesway.frames);
  await page.waitForFunction((f) => window.treesway.frames > f + 2, { timeout: 180000 }, before);
  const c = await shot(`web-3-${other}.png`);
  const changed = (() => {
    let n = 0, hit = 0;
    for (let y = 0; y < H - 40; y += 2) for (let x = 330; x < W; x += 2, ++n) if (far(px(b, x, y), px(c, x, y), 30)) ++hit;
    return hit / n;
  })();
  check(changed > 0.02, `species '${other}' instead of spruce changes ${(100 * changed).toFixed(1)} % of the picture (need > 2 %)`);
  const so = await page.evaluate(() => window.treesway.stats());
  console.log(`${other}: ${so.segments} segments, ${so.leaves} leaves`);

  // ---- 4. downloads: GLB through the validator, scene TOML through treesway simulate ----
  const waitFile = async (name, ms = 120000) => {
    const end = Date.now() + ms;
    while (Date.now() < end) {
      const f = path.join(downloads, name);
      if (existsSync(f) && !readdirSync(downloads).some((n) => n.endsWith('.crdownload'))) return f;
      await sleep(200);
    }
    throw new Error(`download ${name} did not arrive in ${ms / 1000} s (have: ${readdirSync(downloads).join(', ')})`);
  };
  await page.click('#dlToml');
  const tomlFile = await waitFile('scene.toml');
  const series = await page.evaluate(() => window.treesway.series());
  const sceneInPage = await page.evaluate(() => window.treesway.sceneText());
  check(readFileSync(tomlFile, 'utf8') === sceneInPage, 'the downloaded scene TOML is the scene the page simulates');
  const rows = Math.min(series.length / 5, 601);
  const steps = rows - 1;
  const csv = path.join(out, 'simulate.csv');
  execFileSync(args.cli, ['simulate', '--scene', tomlFile, '--dt', DT, '--duration', String(steps / 60), '--csv', csv, '-q'],
               { stdio: ['ignore', 'ignore', 'inherit'] });
  const lines = readFileSync(csv, 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const col = (n) => head.indexOf(n);
  const [ct, cw, cd] = [col('time_s'), col('tree0_wind_mps'), col('tree0_top_m')];
  let same = lines.length - 1 === rows && ct >= 0 && cw >= 0 && cd >= 0;
  let firstDiff = '';
  const at9 = (v) => parseFloat(v.toPrecision(9));
  for (let r = 0; same && r < rows; ++r) {
    const cells = lines[r + 1].split(',').map(parseFloat);
    const pageRow = series.slice(5 * r, 5 * r + 5);
    for (const [c, k] of [[ct, 0], [cw, 1], [cd, 2]]) {
      if (at9(pageRow[k]) !== cells[c]) {
        same = false;
        firstDiff = ` (row ${r}, ${head[c]}: page ${pageRow[k]} vs CSV ${cells[c]})`;
      }
    }
  }
  const last = series.slice(5 * (rows - 1), 5 * rows);
  console.log(`trunk-top series: ${rows} samples to t = ${last[0].toFixed(3)} s; last: wind ${last[1].toFixed(4)} m/s, ` +
              `trunk top ${last[2].toFixed(5)} m; CSV ${lines.length - 1} rows`);
  check(same, `treesway simulate on the downloaded scene TOML gives the page's wind and top series at 9 digits${firstDiff}`);

  // A short clip keeps the test quick (the page simulates the clip again from t = 0).
  await page.evaluate(() => { document.getElementById('clipSeconds').value = '1'; });
  const g0 = Date.now();
  await page.click('#dlGlb');
  const glb = await waitFile('treesway.glb');
  console.log(`GLB export in the page: ${readFileSync(glb).length} bytes in ${((Date.now() - g0) / 1000).toFixed(1)} s`);
  let valid = true;
  try {
    const v = execFileSync(process.execPath, [args.validator, glb], { encoding: 'utf8' });
    console.log(v.trim().split('\n').map((l) => `  ${l}`).join('\n'));
  } catch (e) {
    valid = false;
    console.log(String(e.stdout ?? e.message));
  }
  check(valid, 'the downloaded GLB passes the Khronos glTF validator (no errors, no warnings)');
  await page.click('#dlObj');
  const obj = await waitFile('treesway.obj');
  const objText = readFileSync(obj, 'utf8');
  check(/^v /m.test(objText) && /^f /m.test(objText) && existsSync(path.join(downloads, 'treesway.mtl')),
        `the downloaded OBJ has vertices and faces, and its MTL came too (${objText.length} bytes)`);

  // ---- a bad pasted tree file: a message, not a crash ----
  await page.evaluate(() => { document.getElementById('paste').open = true; });
  await page.type('#treeText', 'name = "bad"\ndepth = "deep"\n');
  await page.click('#growPasted');
  await page.waitForFunction(() => document.getElementById('message').textContent !== '', { timeout: 60000 });
  const msg = await page.evaluate(() => document.getElementById('message').textContent);
  check(/depth/.test(msg), `a bad pasted tree file shows the library's message: "${msg.split('\n')[0]}"`);
  const f1 = await page.evaluate(() => window.treesway.frames);
  const running = await page.waitForFunction((f) => window.treesway.frames > f + 2, { timeout: 90000 }, f1).then(() => true, () => false);
  check(running && !(await page.evaluate(() => window.treesway.error)), 'the page keeps running after it');

  // ---- 5. console ----
  check(consoleErrors.length === 0, `no errors in the browser console${consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''}`);
  exitCode = failures.length ? 1 : 0;
} catch (e) {
  console.error(`web_test.mjs: ${e.stack ?? e}`);
  if (consoleErrors.length) console.error(`browser console errors: ${consoleErrors.join(' | ')}`);
} finally {
  writeFileSync(path.join(out, 'console.log'), consoleAll.join('\n') + '\n');
  await browser.close().catch(() => {});
  server.kill();
  rmSync(profile, { recursive: true, force: true });
}
console.log(failures.length ? `web_test.mjs: ${failures.length} check(s) failed` : (exitCode === 0 ? 'web_test.mjs: all checks passed' : ''));
console.log(`screenshots and downloads: ${out}`);
process.exit(exitCode);
