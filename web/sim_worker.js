// The page's solver thread (docs/web.md): a module worker that owns the WebAssembly module and
// its scene, steps it at the wall-clock rate (dt = 1/60 s) whatever the drawing thread's frame
// time, and posts poses to the page (web/app.js) as transferable buffers.
//
// Flow control: the page asks for a pose after each frame it draws ('want', handing back the
// buffers of the pose it drew, which the worker reuses) and gets the latest one at once (at
// most one chunk of steps old). So a slow frame never queues poses: the page draws the newest
// pose, and the solver never waits for the page.
//
// Messages from the page: {type: 'scene' | 'series' | 'glb' | 'obj' | 'hash', req, ...}
// answered by {type: 'reply', req, ok, value | error}; {type: 'want', pose, flutter}. To the
// page: {type: 'hello', ...} once the module is ready, {type: 'pose', ...}, {type: 'error'}.
const DT = 1 / 60;               // s per step, in real time
const MAX_BEHIND = 15;           // steps: beyond 0.25 s behind the wall clock the sim slows down rather than skip
const CHUNK_MS = 30;             // at most this long stepping before messages are looked at again

// Which module: ?wasm=portable|simd in the page's address (the worker gets it too); by default
// the SIMD one where this browser validates simd128 (a v128 instruction), else the portable.
const SIMD_PROBE = new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0,
                                   253, 15, 253, 98, 11]);
const asked = new URL(self.location.href).searchParams.get('wasm');
const simd = asked === 'portable' ? false : asked === 'simd' ? true : WebAssembly.validate(SIMD_PROBE);

// Wall-clock marks (ms since the epoch) of the worker's start-up, for the page's load record
// (the page subtracts its own performance.timeOrigin).
const epoch = () => performance.timeOrigin + performance.now();
const t0 = performance.now();
const marks = { workerCreated: performance.timeOrigin, workerStart: epoch() };
self.postMessage({ type: 'started' });  // for the page's load record
// The .wasm is requested at once, beside the loader script (not after it has run), and
// compiled while it downloads; Emscripten's loader is handed the instance.
const wasmUrl = new URL(simd ? './treesway_web_simd.wasm' : './treesway_web.wasm', import.meta.url);
const wasmFetch = fetch(wasmUrl);
const ready = (async () => {
  const { default: create } = await import(simd ? './treesway_web_simd.js' : './treesway_web.js');
  const M = await new Promise((resolve, reject) => {
    create({
      instantiateWasm(imports, receive) {
        WebAssembly.instantiateStreaming(wasmFetch, imports)
          .catch(() => fetch(wasmUrl).then((r) => r.arrayBuffer()).then((b) => WebAssembly.instantiate(b, imports)))
          .then((r) => receive(r.instance, r.module), reject);
        return {};
      },
    }).then(resolve, reject);
  });
  M.FS.mkdir('/scene');
  return M;
})();
let M = null;

const str = (s, fn) => {
  const n = M.lengthBytesUTF8(s) + 1, p = M._malloc(n);
  M.stringToUTF8(s, p, n);
  try { return fn(p); } finally { M._free(p); }
};
const lastError = () => M.UTF8ToString(M._tsw_error());
const f32 = (ptr, n) => new Float32Array(M.HEAPF32.buffer, ptr, n);
const f64 = (ptr, n) => new Float64Array(M.HEAPF64.buffer, ptr, n);
function newSim(path, text, treeText, dt = DT) {
  M.FS.writeFile(path, text);
  if (treeText != null) M.FS.writeFile('/scene/tree.toml', treeText);
  const sim = str(path, (p) => M._tsw_sim_new(p, dt));
  if (!sim) throw new Error(lastError());
  return sim;
}
function step(sim, n) {
  if (M._tsw_sim_step(sim, n) !== 0) throw new Error(lastError());
}

// ---- the live scene ----
let live = null;  // {sim, id, start, done, texels, nl, posted (series rows sent), postedSteps}
let wanted = false;
const pool = { pose: [], flutter: [] };
const perf = { windowStart: performance.now(), steps: 0, stepMs: 0, stepsPerSec: 0, stepMsAvg: 0 };

function geometry(sim) {
  const texels = M._tsw_pose_texels(sim), nl = M._tsw_leaf_count(sim);
  const nv = M._tsw_bark_vertex_count(sim), ni = M._tsw_bark_index_count(sim), nm = M._tsw_leaf_model_count(sim);
  const fp = M._tsw_leaf_flutter(sim);
  const g = {
    texels, nl, ns: M._tsw_segment_count(sim),
    rest: f32(M._tsw_rest_texels(sim), texels * 4).slice(),
    pose: f32(M._tsw_pose_pack(sim), texels * 4).slice(),
    info: Float64Array.from(f64(M._tsw_tree_info(sim), 13)),
    bark: f32(M._tsw_bark_vertices(sim), nv * 8).slice(),
    barkIndex: new Uint32Array(M.HEAPU32.buffer, M._tsw_bark_indices(sim), ni).slice(),
    leafModel: f32(M._tsw_leaf_model(sim), nm * 8).slice(),
    leaves: f32(M._tsw_leaf_instances(sim), nl * 12).slice(),
    flutter: fp ? f32(fp, nl * 4).slice() : null,
    kernels: M.UTF8ToString(M._tsw_sim_kernels(sim)),
  };
  const transfer = [g.rest, g.pose, g.info, g.bark, g.barkIndex, g.leafModel, g.leaves, g.flutter]
    .filter(Boolean).map((a) => a.buffer);
  return [g, transfer];
}

function postPose() {
  const s = live;
  const take = (list, n) => { const a = list.pop(); return a && a.length === n ? a : new Float32Array(n); };
  const pose = take(pool.pose, s.texels * 4);
  pose.set(f32(M._tsw_pose_pack(s.sim), s.texels * 4));
  const fp = M._tsw_leaf_flutter(s.sim);
  const flutter = fp ? take(pool.flutter, s.nl * 4) : null;
  if (flutter) flutter.set(f32(fp, s.nl * 4));
  // The samples since the last pose (wind, top displacement), for the page's plots.
  const len = M._tsw_series_length(s.sim);
  const rows = Math.min(len - s.posted, 600);
  const samples = rows > 0 ? f64(M._tsw_series(s.sim) + 40 * (len - rows), 5 * rows).slice() : new Float64Array(0);
  s.posted = len;
  s.postedSteps = s.done;
  wanted = false;
  const transfer = [pose.buffer, samples.buffer];
  if (flutter) transfer.push(flutter.buffer);
  self.postMessage({ type: 'pose', id: s.id, time: M._tsw_sim_time(s.sim), steps: s.done, pose, flutter, samples,
                     stats: { stepsPerSec: perf.stepsPerSec, stepMs: perf.stepMsAvg } }, transfer);
}

// Steps what the wall clock asks for (in chunks, so that messages get through), then posts.
let scheduled = false;
const channel = new MessageChannel();
channel.port1.onmessage = () => { scheduled = false; tick(); };
function schedule(ms) {
  if (scheduled) return;
  scheduled = true;
  if (ms <= 0) channel.port2.postMessage(null);
  else setTimeout(() => { scheduled = false; tick(); }, ms);
}
function tick() {
  if (!live) return;
  const s = live;
  // The page's first tree: one step, then the clock waits until the page has taken the tree
  // (its first 'want'). Meanwhile the page's thread waits for the GPU process (the WebGL
  // context, the renderer), which on a 2-core machine needs the core that stepping in real
  // time would take.
  if (s.held && s.done >= 1) return;
  const w0 = performance.now();
  let due = Math.floor((w0 - s.start) / (DT * 1000)) - s.done;
  if (due > MAX_BEHIND) {  // too far behind: let the simulated time slip
    s.start += (due - MAX_BEHIND) * DT * 1000;
    due = MAX_BEHIND;
  }
  let n = 0;
  try {
    while (n < due && performance.now() - w0 < CHUNK_MS) { step(s.sim, 1); ++n; }
  } catch (e) {
    self.postMessage({ type: 'error', id: s.id, message: e.message });
    live = null;
    return;
  }
  const now = performance.now();
  s.done += n;
  perf.steps += n;
  perf.stepMs += now - w0;
  if (now - perf.windowStart >= 1000) {
    perf.stepsPerSec = perf.steps / ((now - perf.windowStart) / 1000);
    perf.stepMsAvg = perf.steps ? perf.stepMs / perf.steps : 0;
    perf.steps = 0, perf.stepMs = 0, perf.windowStart = now;
  }
  if (n > 0 && wanted) postPose();
  const next = s.start + (s.done + 1) * DT * 1000 - performance.now();
  schedule(n < due ? 0 : Math.max(0, next));
}

// ---- requests ----
const handlers = {
  scene({ id, text, treeText }) {
    const t = performance.now();
    if (id === 1) marks.treeStart = epoch();
    const sim = newSim('/scene/scene.toml', text, treeText);
    const built = performance.now() - t;
    if (id === 1) marks.treeGrown = epoch();
    if (live) M._tsw_sim_free(live.sim);
    const [g, transfer] = geometry(sim);
    live = { sim, id, start: performance.now(), held: id === 1, done: 0, texels: g.texels, nl: g.nl, posted: M._tsw_series_length(sim),
             postedSteps: 0 };
    pool.pose.length = pool.flutter.length = 0;
    wanted = false;
    g.buildMs = built;
    g.packMs = performance.now() - t - built;
    g.marks = { ...marks };
    schedule(0);
    return [g, transfer];
  },
  series() {
    const s = live;
    const a = f64(M._tsw_series(s.sim), M._tsw_series_length(s.sim) * 5).slice();
    return [a, [a.buffer]];
  },
  glb({ seconds }) {
    const path = '/scene/tree.glb';
    if (str(path, (p) => M._tsw_export_glb(live.sim, p, seconds, 30.0, 0)) !== 0) throw new Error(lastError());
    const b = M.FS.readFile(path);
    M.FS.unlink(path);
    return [b, [b.buffer]];
  },
  obj() {
    const path = '/scene/treesway.obj';
    if (str(path, (p) => M._tsw_export_obj(live.sim, p)) !== 0) throw new Error(lastError());
    const obj = M.FS.readFile(path), mtl = M.FS.readFile('/scene/treesway.mtl');
    M.FS.unlink(path);
    M.FS.unlink('/scene/treesway.mtl');
    return [{ obj, mtl }, [obj.buffer, mtl.buffer]];
  },
  // A scene apart from the live one: the pose hash after each step count (treesway_web_hash
  // prints the same natively).
  hash({ text, dt, counts }) {
    const sim = newSim('/scene/hash.toml', text, null, dt);
    const hashes = [];
    let done = 0;
    const t = performance.now();
    try {
      for (const c of counts) { step(sim, c - done); done = c; hashes.push(M.UTF8ToString(M._tsw_pose_hash(sim))); }
    } finally {
      M._tsw_sim_free(sim);
    }
    return [{ hashes, ms: performance.now() - t }, []];
  },
};

self.onmessage = async (e) => {
  const m = e.data;
  if (m.type === 'ping') {  // answered at once: the page then knows its earlier messages arrived
    self.postMessage({ type: 'pong' });
    return;
  }
  if (m.type === 'want') {
    if (m.pose) pool.pose.push(m.pose);
    if (m.flutter) pool.flutter.push(m.flutter);
    if (live && m.id === live.id) {
      if (live.held) {  // the page has the first tree: real time from now on
        live.held = false;
        live.start = performance.now() - live.done * DT * 1000;
        schedule(0);
      }
      wanted = true;
      if (live.done > live.postedSteps) postPose();  // else after the next step
    }
    return;
  }
  if (!M) M = await ready;
  try {
    const [value, transfer] = handlers[m.type](m);
    self.postMessage({ type: 'reply', req: m.req, ok: true, value }, transfer);
  } catch (err) {
    self.postMessage({ type: 'reply', req: m.req, ok: false, error: err.message });
  }
};

ready.then((mod) => {
  M = mod;
  marks.moduleReady = epoch();
  // After a scene already waiting (the first tree comes first; the page needs the preset list
  // only after its first frame).
  setTimeout(hello, 0);
}, (err) => self.postMessage({ type: 'fatal', message: `the WebAssembly module did not load: ${err.message ?? err}` }));
function hello() {
  const presets = M.UTF8ToString(M._tsw_presets()).trim().split('\n').map((l) => l.split('\t'));
  const beaufort = [];
  for (let b = 0; b <= 12; ++b) beaufort.push(M._tsw_beaufort_speed(b));
  self.postMessage({ type: 'hello', presets, beaufort, kernels: M.UTF8ToString(M._tsw_kernel_isa()), simd,
                     moduleMs: marks.moduleReady - marks.workerStart });
}
