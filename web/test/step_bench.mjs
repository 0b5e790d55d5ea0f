// Times the browser module's solver outside the browser (node runs the same V8 as Chromium):
//   node web/test/step_bench.mjs MODULE.js SCENE.toml [STEPS=300] [REPEATS=3]
// MODULE.js: build-wasm/treesway_web.js (portable kernels) or treesway_web_simd.js. Prints the
// time to grow the scene and, for each repeat, the mean time of one tsw_sim_step (wind, beam
// solver, leaves) at dt = 1/60 s, plus the pose hash at the end (equal for both modules).
// treesway_web_hash prints the same figures natively. A benchmark: nothing is asserted.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [modPath, scenePath, stepsArg = '300', repArg = '3'] = process.argv.slice(2);
if (!modPath || !scenePath || !/^\d+$/.test(stepsArg) || !/^\d+$/.test(repArg)) {
  console.error('usage: node web/test/step_bench.mjs MODULE.js SCENE.toml [STEPS] [REPEATS]');
  process.exit(2);
}
const mod = await import(pathToFileURL(path.resolve(modPath)).href);
const create = mod.default;
// The loader is built for the web (-sENVIRONMENT=web): hand it the .wasm bytes ourselves.
const wasmBinary = readFileSync(path.resolve(modPath).replace(/\.js$/, '.wasm'));
const t0 = performance.now();
const M = await create({ wasmBinary });
const t1 = performance.now();
M.FS.writeFile('/scene.toml', readFileSync(scenePath, 'utf8'));
const p = M._malloc(16);
M.stringToUTF8('/scene.toml', p, 16);
const t2 = performance.now();
const sim = M._tsw_sim_new(p, 1 / 60);
const t3 = performance.now();
if (!sim) { console.error(M.UTF8ToString(M._tsw_error())); process.exit(2); }
const isa = M.UTF8ToString(M._tsw_kernel_isa());
console.log(`${path.basename(modPath)}: ${isa} kernels, ${M._tsw_segment_count(sim)} segments, ${M._tsw_leaf_count(sim)} leaves; ` +
            `module ${(t1 - t0).toFixed(0)} ms, tsw_sim_new (growth, meshes, solver) ${(t3 - t2).toFixed(0)} ms`);
const steps = +stepsArg;
for (let r = 0; r < +repArg; ++r) {
  const s0 = performance.now();
  if (M._tsw_sim_step(sim, steps) !== 0) { console.error(M.UTF8ToString(M._tsw_error())); process.exit(1); }
  const ms = (performance.now() - s0) / steps;
  console.log(`  ${steps} steps: ${ms.toFixed(3)} ms a step (${(1000 / ms).toFixed(0)} steps/s)`);
}
console.log(`  pose hash after ${steps * +repArg} steps: ${M.UTF8ToString(M._tsw_pose_hash(sim))}`);
