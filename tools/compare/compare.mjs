// Renders every treesway preset beside ez-tree's comparable preset, with the same three.js
// renderer, camera framing and light, in headless Chromium (WebGL2 on SwiftShader), and measures
// the crown fill of each; writes the PNGs and the generated part of docs/comparison.md.
// Usage: node compare.mjs --treesway BUILD/treesway --docs DOCS_DIR [--size 480] [--chromium PATH]
//        [--only oak,maple]   (--only: a page with just those rows, for trying a change)
// Driven by scripts/compare-eztree.sh. Bad arguments exit 2; nothing is written unless every
// render succeeded (the PNGs and the page are written to temporary names and then renamed).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';

const here = path.dirname(fileURLToPath(import.meta.url));

// Our preset -> ez-tree 1.1.0's closest preset (TreePreset in @dgreenheck/ez-tree). ez-tree has
// no maple, birch, willow or spruce: the nearest in habit stands in, named in the table.
export const PAIRS = [
  ['oak', 'Oak Large'],
  ['maple', 'Ash Large'],
  ['birch', 'Aspen Large'],
  ['willow', 'Ash Medium'],
  ['spruce', 'Pine Medium'],
  ['pine', 'Pine Large'],
];

function fail(msg) {
  console.error(`compare.mjs: ${msg}`);
  process.exit(2);
}

const args = { size: '480', chromium: process.env.CHROMIUM ?? '/usr/bin/chromium' };
for (let i = 2; i < process.argv.length; i += 2) {
  const k = process.argv[i], v = process.argv[i + 1];
  if (!k.startsWith('--') || v === undefined) fail(`expected --key value, got '${k}'`);
  const key = k.slice(2);
  if (!['treesway', 'docs', 'size', 'chromium', 'only'].includes(key))
    fail(`unknown option ${k} (allowed: --treesway --docs --size --chromium --only)`);
  args[key] = v;
}
if (!args.treesway || !fs.existsSync(args.treesway)) fail(`--treesway: no executable at '${args.treesway}'`);
if (!args.docs || !fs.existsSync(args.docs)) fail(`--docs: no folder at '${args.docs}'`);
if (!fs.existsSync(args.chromium)) fail(`no Chromium at '${args.chromium}' (set --chromium or CHROMIUM)`);
const size = Number(args.size);
if (!Number.isInteger(size) || size < 64 || size > 2048) fail(`--size ${args.size}: an integer 64..2048`);
let pairs = PAIRS;
if (args.only) {
  const want = args.only.split(',');
  for (const w of want) if (!PAIRS.some(([p]) => p === w)) fail(`--only: unknown preset '${w}' (known: ${PAIRS.map(([p]) => p).join(', ')})`);
  pairs = PAIRS.filter(([p]) => want.includes(p));
}

const t0 = Date.now();
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'treesway-compare-'));
try {
  // 1. Our trees, as the glTF a user would load (rest pose: the shortest clip, no flutter joints).
  for (const [preset] of pairs) {
    execFileSync(args.treesway, ['export', '--preset', preset, '--duration', '0.1', '--fps', '10',
      '--leaf-flutter', 'none', '-q', '-o', path.join(tmp, `${preset}.glb`)], { stdio: 'inherit' });
  }
  const tExport = Date.now();

  // 2. A local server for the page, three.js, ez-tree and the .glb files (ES modules do not load
  //    from file://).
  const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
    '.json': 'application/json', '.glb': 'model/gltf-binary', '.png': 'image/png', '.jpg': 'image/jpeg' };
  const server = http.createServer((req, res) => {
    const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = url.startsWith('/glb/') ? path.join(tmp, path.basename(url)) : path.join(here, path.normalize(url));
    if (!file.startsWith(here) && !file.startsWith(tmp)) { res.writeHead(403).end(); return; }
    fs.readFile(file, (err, data) => {
      if (err) { res.writeHead(404).end(); return; }
      res.writeHead(200, { 'content-type': types[path.extname(file)] ?? 'application/octet-stream' }).end(data);
    });
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const port = server.address().port;

  // 3. Headless Chromium with WebGL2 on SwiftShader (no GPU needed; same pixels on any machine).
  const browser = await puppeteer.launch({
    executablePath: args.chromium,
    headless: true,
    userDataDir: path.join(tmp, 'chromium-profile'),
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
    defaultViewport: { width: size, height: size },
    protocolTimeout: 240000,
  });
  const results = [];
  let gl = '', chromium = '';
  try {
    chromium = await browser.version();
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(`http://127.0.0.1:${port}/page.html`);
    await page.waitForFunction('window.pageReady === true', { timeout: 60000 }).catch(() => {
      throw new Error(`page did not load: ${errors.join('; ')}`);
    });
    gl = await page.evaluate(() => {
      const g = document.createElement('canvas').getContext('webgl2');
      const ext = g && g.getExtension('WEBGL_debug_renderer_info');
      return g ? (ext ? g.getParameter(ext.UNMASKED_RENDERER_WEBGL) : g.getParameter(g.RENDERER)) : 'no WebGL2';
    });
    for (const [preset, theirs] of pairs) {
      const row = { preset, theirs };
      for (const [side, opts] of [['ours', { kind: 'ours', url: `/glb/${preset}.glb` }],
                                  ['eztree', { kind: 'eztree', preset: theirs }]]) {
        const r = await page.evaluate((o) => window.renderTree(o), { ...opts, size }).catch((e) => {
          throw new Error(`${side} ${side === 'ours' ? preset : theirs}: ${e.message} ${errors.join('; ')}`);
        });
        const name = side === 'ours' ? `${preset}-ours.png` : `${preset}-eztree.png`;
        fs.writeFileSync(path.join(tmp, name), Buffer.from(r.png.split(',')[1], 'base64'));
        row[side] = { file: name, crown_fill: r.crown_fill, silhouette_px: r.silhouette_px,
          height_m: r.height_m, width_m: r.width_m };
        console.log(`${side === 'ours' ? preset : theirs}: crown fill ${r.crown_fill.toFixed(3)}, ` +
          `${r.height_m.toFixed(1)} m tall, ${r.width_m.toFixed(1)} m wide`);
      }
      results.push(row);
    }
  } finally {
    await browser.close();
    server.close();
  }
  const seconds = (Date.now() - t0) / 1000;

  // 4. Everything rendered: move the PNGs in and write the generated part of the page.
  const outDir = path.join(args.docs, 'comparison');
  fs.mkdirSync(outDir, { recursive: true });
  for (const row of results) {
    for (const side of ['ours', 'eztree']) fs.renameSync(path.join(tmp, row[side].file), path.join(outDir, row[side].file));
  }
  const version = execFileSync(args.treesway, ['--version']).toString().trim();
  const threeVersion = JSON.parse(fs.readFileSync(path.join(here, 'node_modules/three/package.json'))).version;
  const lines = [
    '<!-- BEGIN generated by scripts/compare-eztree.sh: do not edit by hand -->',
    `Generated ${new Date().toISOString().replace(/\.\d+Z$/, 'Z')} by \`scripts/compare-eztree.sh\` ` +
      `(${version}; ez-tree 1.1.0; three.js ${threeVersion}; ${chromium}, WebGL: ${gl}; ` +
      `${os.cpus()[0]?.model ?? 'unknown CPU'}, ${os.cpus().length} cores; ${seconds.toFixed(0)} s, ` +
      `of which ${((tExport - t0) / 1000).toFixed(0)} s exporting). Images ${size}x${size}.`,
    '',
    '| preset | ours | ez-tree | crown fill ours / theirs |',
    '|---|---|---|---|',
  ];
  for (const r of results) {
    lines.push(`| **${r.preset}** vs ${r.theirs} | <img src="comparison/${r.ours.file}" width="240" alt="treesway ${r.preset}"> | ` +
      `<img src="comparison/${r.eztree.file}" width="240" alt="ez-tree ${r.theirs}"> | ` +
      `${r.ours.crown_fill.toFixed(2)} / ${r.eztree.crown_fill.toFixed(2)} |`);
  }
  lines.push('', '| preset | height x width, ours (m) | ez-tree (its scene units; its presets are not to scale) |', '|---|---|---|');
  for (const r of results) {
    lines.push(`| ${r.preset} / ${r.theirs} | ${r.ours.height_m.toFixed(1)} x ${r.ours.width_m.toFixed(1)} | ` +
      `${r.eztree.height_m.toFixed(1)} x ${r.eztree.width_m.toFixed(1)} |`);
  }
  lines.push('<!-- END generated -->');
  const generated = lines.join('\n');
  const mdPath = path.join(args.docs, 'comparison.md');
  let md;
  if (fs.existsSync(mdPath)) {
    const old = fs.readFileSync(mdPath, 'utf8');
    const a = old.indexOf('<!-- BEGIN generated'), b = old.indexOf('<!-- END generated -->');
    if (a < 0 || b < a) fail(`${mdPath} has no '<!-- BEGIN generated' ... '<!-- END generated -->' block to replace`);
    md = old.slice(0, a) + generated + old.slice(b + '<!-- END generated -->'.length);
  } else {
    md = `# treesway beside ez-tree\n\n${generated}\n`;
  }
  fs.writeFileSync(`${mdPath}.tmp-compare`, md);
  fs.renameSync(`${mdPath}.tmp-compare`, mdPath);
  console.log(`wrote ${mdPath} and ${results.length * 2} images in ${outDir} (${seconds.toFixed(1)} s)`);
} finally {
  fs.rmSync(tmp, { recursive: true, force: true });
}
