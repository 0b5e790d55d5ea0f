// treesway in the browser (docs/web.md): the page composes a scene file from its controls, the
// WebAssembly module (web/api/treesway_c.h) grows the tree and steps the sway solver at 60 Hz,
// and three.js draws it, skinned on the GPU from a pose texture the module fills in place.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import createTreeswayModule from './treesway_web.js';

const DT = 1 / 60;            // s per solver step: the page steps in real time at 60 Hz
const MAX_STEPS_PER_FRAME = 15; // a slow frame catches up at most 0.25 s; beyond that the sim slows
const TEX_W = 2048;            // TSW_TEXTURE_WIDTH: 2 texels per segment, 1024 segments a row
const PLOT_SECONDS = 20;
const SERIES_MAX = 216000;     // TSW_SERIES_MAX: samples the module keeps from t = 0
const $ = (id) => document.getElementById(id);

const moduleStart = performance.now();
const M = await createTreeswayModule();
const moduleReady = performance.now();  // the .wasm fetched, compiled, instantiated

// ---- the C API, with strings through the module's heap ----
function withString(s, fn) {
  const n = M.lengthBytesUTF8(s) + 1;
  const p = M._malloc(n);
  M.stringToUTF8(s, p, n);
  try { return fn(p); } finally { M._free(p); }
}
const lastError = () => M.UTF8ToString(M._tsw_error());
const f32 = (ptr, n) => new Float32Array(M.HEAPF32.buffer, ptr, n);
const f64 = (ptr, n) => new Float64Array(M.HEAPF64.buffer, ptr, n);

M.FS.mkdir('/scene');
function newSim(sceneText, treeText) {
  M.FS.writeFile('/scene/scene.toml', sceneText);
  if (treeText != null) M.FS.writeFile('/scene/tree.toml', treeText);
  const sim = withString('/scene/scene.toml', (p) => M._tsw_sim_new(p, DT));
  if (!sim) throw new Error(lastError());
  return sim;
}
function stepSim(sim, n) {
  if (M._tsw_sim_step(sim, n) !== 0) throw new Error(lastError());
}
const poseHash = (sim) => M.UTF8ToString(M._tsw_pose_hash(sim));

// ---- controls ----
const presets = M.UTF8ToString(M._tsw_presets()).trim().split('\n').map((l) => l.split('\t'));
for (const [name, description] of presets) {
  const o = new Option(name, name);
  o.title = description;
  $('species').add(o);
}
$('species').add(new Option('pasted tree file', '(pasted)'));
$('species').value = presets.some(([n]) => n === 'spruce') ? 'spruce' : presets[0][0];
const beaufortSpeed = [];
for (let b = 0; b <= 12; ++b) {
  beaufortSpeed.push(M._tsw_beaufort_speed(b));
  $('beaufort').add(new Option(`${b} (${beaufortSpeed[b].toFixed(1)} m/s)`, String(b)));
}
$('beaufort').add(new Option('custom speed', 'custom'));
$('beaufort').value = '5';
$('speed').value = beaufortSpeed[5];
$('treeText').value = '';

const outputs = { speed: ' m/s', direction: '°', turbulence: '', gusts: '', gustStrength: '', flutterAmount: '' };
function showOutputs() {
  for (const [id, unit] of Object.entries(outputs)) $(id + 'Out').textContent = $(id).value + unit;
}
showOutputs();

// A TOML float: always with a decimal point (an integer-looking value would be a TOML integer).
const num = (x) => (Number.isInteger(x) ? x.toFixed(1) : String(x));

// The scene file the page simulates, byte for byte what "Scene TOML" downloads.
function sceneText() {
  const pasted = $('species').value === '(pasted)';
  const b = $('beaufort').value;
  const lines = [
    '# treesway scene written by the web page (docs/web.md). Run it natively:',
    '#   treesway simulate --scene scene.toml --dt 0.016666666666666666 --duration 10 --csv sway.csv',
    '', '[wind]',
    `seed = ${parseInt($('windSeed').value, 10) || 0}`,
    b === 'custom' ? `mean_speed = ${num(parseFloat($('speed').value))}` : `beaufort = ${b}`,
    `direction_deg = ${num(parseFloat($('direction').value))}`,
    `turbulence_intensity = ${num(parseFloat($('turbulence').value))}`,
    `gust_probability = ${num(parseFloat($('gusts').value))}`,
    `gust_strength = ${num(parseFloat($('gustStrength').value))}`,
    '', '[sim]',
    `solver = "${$('solver').value}"`,
    `leaf_dynamics = ${$('flutter').checked}`,
    `leaf_flutter = ${num(parseFloat($('flutterAmount').value))}`,
    '', '[[tree]]',
    pasted ? 'file = "tree.toml"' : `preset = "${$('species').value}"`,
    `seed = ${parseInt($('seed').value, 10) || 0}`,
    '',
  ];
  return lines.join('\n');
}

// ---- three.js scene ----
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
$('view').appendChild(renderer.domElement);
const SKY = new THREE.Color(0.62, 0.78, 0.92);
const scene = new THREE.Scene();
scene.background = SKY;
const camera = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, 0.05, 2000);
camera.up.set(0, 0, 1);  // treesway is +z up; the data stays in its own axes
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = true;
const SUN = new THREE.Vector3(-0.4, -0.6, 0.7).normalize();
scene.add(new THREE.HemisphereLight(0xdfeeff, 0x4a4030, 1.2).translateZ(10));
const sunLight = new THREE.DirectionalLight(0xfff4e0, 1.6);
sunLight.position.copy(SUN).multiplyScalar(50);
scene.add(sunLight);
const ground = new THREE.Mesh(new THREE.CircleGeometry(200, 64), new THREE.MeshLambertMaterial({ color: 0x8a9a62 }));
ground.position.z = -0.01;
scene.add(ground);

const COMMON = /* glsl */ `
uniform highp sampler2D uPose;
uniform highp sampler2D uRest;
uniform vec3 uSun;
ivec2 tx(int t) { return ivec2(t % ${TEX_W}, t / ${TEX_W}); }
vec3 qrot(vec4 q, vec3 v) { vec3 t = 2.0 * cross(q.xyz, v); return v + q.w * t + cross(q.xyz, t); }
vec4 qmul(vec4 a, vec4 b) { return vec4(a.w * b.xyz + b.w * a.xyz + cross(a.xyz, b.xyz), a.w * b.w - dot(a.xyz, b.xyz)); }
`;
const LIGHT = /* glsl */ `
uniform vec3 uSun;
vec3 shade(vec3 albedo, vec3 n) {
  float sun = max(dot(n, uSun), 0.0);
  float sky = 0.55 + 0.45 * n.z;
  vec3 c = albedo * (vec3(0.42, 0.47, 0.55) * sky + vec3(1.0, 0.95, 0.85) * 1.1 * sun);
  return pow(c, vec3(1.0 / 2.2));
}
`;
// Bark: two-segment skinning (MeshVertex: segment with weight, its parent with 1 - weight).
// skin(s) = T(pose base) R(pose rot) R(rest rot)^-1 T(-rest base), segment_skin_matrix of pose.h.
const barkVertex = COMMON + /* glsl */ `
in float aSeg;
in float aWeight;
out vec3 vN;
void skin(int s, vec3 p, vec3 n, out vec3 wp, out vec3 wn) {
  vec4 rb = texelFetch(uRest, tx(2 * s), 0), rq = texelFetch(uRest, tx(2 * s + 1), 0);
  vec4 pb = texelFetch(uPose, tx(2 * s), 0), pq = texelFetch(uPose, tx(2 * s + 1), 0);
  vec4 inv = vec4(-rq.xyz, rq.w);
  wp = pb.xyz + qrot(pq, qrot(inv, p - rb.xyz));
  wn = qrot(pq, qrot(inv, n));
}
void main() {
  int s = int(aSeg + 0.5);
  vec3 p, n;
  skin(s, position, normal, p, n);
  int parent = int(texelFetch(uRest, tx(2 * s), 0).w);
  if (parent >= 0 && aWeight < 1.0) {
    vec3 p2, n2;
    skin(parent, position, normal, p2, n2);
    p = mix(p2, p, aWeight);
    n = mix(n2, n, aWeight);
  }
  vN = normalize(n);
  gl_Position = projectionMatrix * viewMatrix * vec4(p, 1.0);
}
`;
const barkFragment = LIGHT + /* glsl */ `
uniform vec3 uColor;
in vec3 vN;
void main() { gl_FragColor = vec4(shade(uColor, normalize(vN)), 1.0); }
`;
// Leaves: one instance per leaf, leaf_world_matrix of pose.h:
// T(pose base) R(pose rot) T(stalk) R(leaf rot * flutter) S(size).
const leafVertex = COMMON + /* glsl */ `
in vec4 iA;        // stalk position in the segment frame, segment
in vec4 iRot;      // rotation relative to the segment
in vec4 iB;        // size, tint, phase
in vec4 iFlutter;  // the solver's flutter rotation, updated every step
out vec3 vN;
out vec2 vUv;
out float vTint;
void main() {
  int s = int(iA.w + 0.5);
  vec4 pb = texelFetch(uPose, tx(2 * s), 0), pq = texelFetch(uPose, tx(2 * s + 1), 0);
  vec4 lr = qmul(iRot, iFlutter);
  vec3 w = pb.xyz + qrot(pq, iA.xyz + qrot(lr, position * iB.x));
  vN = qrot(pq, qrot(lr, normal));
  vUv = uv;
  vTint = iB.y;
  gl_Position = projectionMatrix * viewMatrix * vec4(w, 1.0);
}
`;
const leafFragment = LIGHT + /* glsl */ `
uniform vec3 uColor;
in vec3 vN;
in vec2 vUv;
in float vTint;
void main() {
  vec2 q = vUv * 2.0 - 1.0;               // blade: an ellipse over the card, stalk at v = 0
  if (q.x * q.x + q.y * q.y > 1.0) discard;
  vec3 n = normalize(gl_FrontFacing ? vN : -vN);
  gl_FragColor = vec4(shade(uColor * (1.0 + 0.18 * vTint), n), 1.0);
}
`;

let live = null;  // { sim, bark, leaves, poseTex, flutterAttr, info, ... }
const plots = { wind: [], tip: [] };

function floatTexture(data, texels) {
  const t = new THREE.DataTexture(data, TEX_W, texels / TEX_W, THREE.RGBAFormat, THREE.FloatType);
  t.minFilter = t.magFilter = THREE.NearestFilter;
  t.generateMipmaps = false;
  t.needsUpdate = true;
  return t;
}

function buildTree(sim) {
  const texels = M._tsw_pose_texels(sim);
  const rest = floatTexture(f32(M._tsw_rest_texels(sim), texels * 4).slice(), texels);
  const pose = floatTexture(f32(M._tsw_pose_pack(sim), texels * 4).slice(), texels);
  const info = Array.from(f64(M._tsw_tree_info(sim), 13));
  const uniforms = (color) => ({
    uPose: { value: pose }, uRest: { value: rest }, uSun: { value: SUN }, uColor: { value: new THREE.Vector3(...color) },
  });

  const nv = M._tsw_bark_vertex_count(sim);
  const v = f32(M._tsw_bark_vertices(sim), nv * 8).slice();  // uploaded once
  const inter = new THREE.InterleavedBuffer(v, 8);
  const barkGeo = new THREE.BufferGeometry();
  barkGeo.setAttribute('position', new THREE.InterleavedBufferAttribute(inter, 3, 0));
  barkGeo.setAttribute('normal', new THREE.InterleavedBufferAttribute(inter, 3, 3));
  barkGeo.setAttribute('aSeg', new THREE.InterleavedBufferAttribute(inter, 1, 6));
  barkGeo.setAttribute('aWeight', new THREE.InterleavedBufferAttribute(inter, 1, 7));
  const ni = M._tsw_bark_index_count(sim);
  barkGeo.setIndex(new THREE.BufferAttribute(new Uint32Array(M.HEAPU32.buffer, M._tsw_bark_indices(sim), ni).slice(), 1));
  const bark = new THREE.Mesh(barkGeo, new THREE.ShaderMaterial({
    vertexShader: barkVertex, fragmentShader: barkFragment, uniforms: uniforms(info.slice(3, 6)),
  }));
  bark.frustumCulled = false;  // positions come from the pose texture

  const nl = M._tsw_leaf_count(sim);
  let leaves = null, flutter = null;
  if (nl > 0) {
    const nm = M._tsw_leaf_model_count(sim);
    const model = new THREE.InterleavedBuffer(f32(M._tsw_leaf_model(sim), nm * 8).slice(), 8);
    const geo = new THREE.InstancedBufferGeometry();
    geo.setAttribute('position', new THREE.InterleavedBufferAttribute(model, 3, 0));
    geo.setAttribute('normal', new THREE.InterleavedBufferAttribute(model, 3, 3));
    geo.setAttribute('uv', new THREE.InterleavedBufferAttribute(model, 2, 6));
    const inst = new THREE.InstancedInterleavedBuffer(f32(M._tsw_leaf_instances(sim), nl * 12).slice(), 12);
    geo.setAttribute('iA', new THREE.InterleavedBufferAttribute(inst, 4, 0));
    geo.setAttribute('iRot', new THREE.InterleavedBufferAttribute(inst, 4, 4));
    geo.setAttribute('iB', new THREE.InterleavedBufferAttribute(inst, 4, 8));
    const fp = M._tsw_leaf_flutter(sim);
    const identity = new Float32Array(nl * 4);
    for (let i = 0; i < nl; ++i) identity[4 * i + 3] = 1;
    flutter = new THREE.InstancedBufferAttribute(fp ? f32(fp, nl * 4) : identity, 4);
    flutter.setUsage(THREE.DynamicDrawUsage);
    flutter.dynamic = fp !== 0;
    geo.setAttribute('iFlutter', flutter);
    geo.instanceCount = nl;
    leaves = new THREE.Mesh(geo, new THREE.ShaderMaterial({
      vertexShader: leafVertex, fragmentShader: leafFragment,
      uniforms: uniforms(info.slice(6, 9)), side: THREE.DoubleSide,
    }));
    leaves.frustumCulled = false;
  }
  return { sim, bark, leaves, pose, rest, texels, flutter, info, nl, ns: M._tsw_segment_count(sim) };
}

function disposeTree(t) {
  for (const m of [t.bark, t.leaves]) {
    if (!m) continue;
    scene.remove(m);
    m.geometry.dispose();
    m.material.dispose();
  }
  t.pose.dispose();
  t.rest.dispose();
  M._tsw_sim_free(t.sim);
}

function frameCamera(info) {
  const h = Math.max(info[0], 0.5), w = Math.max(info[1], 0.5);
  const fit = Math.max(h, w) * 0.62 / Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  controls.target.set(0, 0, h * 0.5);
  camera.position.set(0, -fit, h * 0.5);
  controls.update();
}

let lastSpecies = null;
function rebuild() {
  const t0 = performance.now();
  const pasted = $('species').value === '(pasted)';
  let sim;
  try {
    if (pasted && !$('treeText').value.trim()) throw new Error('paste a tree file (docs/tree-format.md) first');
    sim = newSim(sceneText(), pasted ? $('treeText').value : null);
  } catch (e) {
    $('message').textContent = e.message;
    return false;
  }
  $('message').textContent = '';
  if (live) disposeTree(live);
  live = buildTree(sim);
  scene.add(live.bark);
  if (live.leaves) scene.add(live.leaves);
  const speciesKey = `${$('species').value}/${$('seed').value}`;
  if (speciesKey !== lastSpecies) frameCamera(live.info);
  lastSpecies = speciesKey;
  plots.wind.length = plots.tip.length = 0;
  live.buildMs = performance.now() - t0;
  clock.acc = 0;
  return true;
}

// ---- controls -> scene ----
for (const id of ['species', 'seed', 'beaufort', 'direction', 'turbulence', 'gusts', 'gustStrength', 'windSeed', 'solver',
                  'flutter', 'flutterAmount']) {
  $(id).addEventListener('change', () => {
    if (id === 'beaufort' && $('beaufort').value !== 'custom') $('speed').value = beaufortSpeed[+$('beaufort').value];
    if (id === 'species' && $('species').value === '(pasted)') $('paste').open = true;
    showOutputs();
    rebuild();
  });
}
$('speed').addEventListener('change', () => { $('beaufort').value = 'custom'; showOutputs(); rebuild(); });
for (const id of Object.keys(outputs)) $(id).addEventListener('input', showOutputs);
$('growPasted').addEventListener('click', () => { $('species').value = '(pasted)'; rebuild(); });

function download(name, bytes, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([bytes], { type }));
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}
function exportFile(fn, path) {
  if (!live) return null;
  const ok = withString(path, (p) => fn(p));
  if (ok !== 0) {
    $('message').textContent = lastError();
    return null;
  }
  const bytes = M.FS.readFile(path);
  M.FS.unlink(path);
  return bytes;
}
$('dlGlb').addEventListener('click', () => {
  const seconds = Math.min(60, Math.max(0.1, parseFloat($('clipSeconds').value) || 4));
  const b = exportFile((p) => M._tsw_export_glb(live.sim, p, seconds, 30.0, 0), '/scene/tree.glb');
  if (b) download('treesway.glb', b, 'model/gltf-binary');
});
$('dlObj').addEventListener('click', () => {
  const b = exportFile((p) => M._tsw_export_obj(live.sim, p), '/scene/treesway.obj');
  if (!b) return;
  download('treesway.obj', b, 'model/obj');
  download('treesway.mtl', M.FS.readFile('/scene/treesway.mtl'), 'text/plain');
  M.FS.unlink('/scene/treesway.mtl');
});
$('dlToml').addEventListener('click', () => {
  download('scene.toml', sceneText(), 'application/toml');
  if ($('species').value === '(pasted)') download('tree.toml', $('treeText').value, 'application/toml');
});

// ---- plots ----
function plot(canvas, data, label, unit, color) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  g.clearRect(0, 0, w, h);
  let lo = Infinity, hi = -Infinity;
  for (const [, y] of data) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
  if (!(hi > lo)) { lo = (isFinite(lo) ? lo : 0) - 0.5; hi = lo + 1; }
  const pad = (hi - lo) * 0.1;
  lo -= pad; hi += pad;
  const tEnd = data.length ? data[data.length - 1][0] : PLOT_SECONDS;
  const x = (t) => ((t - (tEnd - PLOT_SECONDS)) / PLOT_SECONDS) * w;
  const y = (v) => h - ((v - lo) / (hi - lo)) * h;
  g.strokeStyle = color;
  g.lineWidth = 1.5;
  g.beginPath();
  data.forEach(([t, v], i) => (i ? g.lineTo(x(t), y(v)) : g.moveTo(x(t), y(v))));
  g.stroke();
  g.fillStyle = '#223';
  g.font = '11px system-ui';
  const now = data.length ? data[data.length - 1][1] : 0;
  g.fillText(`${label}: ${now.toFixed(unit === 'm' ? 3 : 2)} ${unit}   (last ${PLOT_SECONDS} s)`, 4, 12);
}

// ---- the loop ----
const clock = { last: performance.now(), acc: 0 };
const perf = { frames: 0, steps: 0, stepMs: 0, frameMs: 0, workMs: 0, windowStart: performance.now(), stepsPerSec: 0,
               fps: 0, stepMsAvg: 0, frameMsAvg: 0, workMsAvg: 0, lastPlot: 0 };
const api = {
  ready: false, readyMs: null, timing: { moduleStart, moduleReady }, frames: 0, steps: 0, error: null, sky: SKY.toArray(),
  stats: () => ({ stepsPerSec: perf.stepsPerSec, fps: perf.fps, stepMs: perf.stepMsAvg, frameMs: perf.frameMsAvg,
                  workMs: perf.workMsAvg, segments: live?.ns, leaves: live?.nl, buildMs: live?.buildMs,
                  kernels: M.UTF8ToString(M._tsw_kernel_isa()), statsLine: $('stats').textContent }),
  sceneText,
  series: () => Array.from(f64(M._tsw_series(live.sim), M._tsw_series_length(live.sim) * 5)),
  time: () => M._tsw_sim_time(live.sim),
  liveHash: () => poseHash(live.sim),
  // Runs a scene apart from the live one: the hash after each step count (the native test
  // program, treesway_web_hash, prints the same).
  hashScene(text, dt, counts) {
    M.FS.writeFile('/scene/hash.toml', text);
    const sim = withString('/scene/hash.toml', (p) => M._tsw_sim_new(p, dt));
    if (!sim) throw new Error(lastError());
    const out = [];
    let done = 0;
    const t0 = performance.now();
    for (const c of counts) { stepSim(sim, c - done); done = c; out.push(poseHash(sim)); }
    const ms = performance.now() - t0;
    M._tsw_sim_free(sim);
    return { hashes: out, ms };
  },
  // The tree's upper part (above the camera's eye height) on screen, CSS pixels.
  upperBox() {
    const h = live.info[0], w = live.info[1] / 2;
    const pts = [];
    for (const z of [camera.position.z + 0.1 * h, h]) for (const sx of [-w, w]) for (const sy of [-w, w])
      pts.push(new THREE.Vector3(sx, sy, z).project(camera));
    const xs = pts.map((p) => (p.x + 1) / 2 * window.innerWidth), ys = pts.map((p) => (1 - p.y) / 2 * window.innerHeight);
    return { x0: Math.min(...xs), x1: Math.max(...xs), y0: Math.min(...ys), y1: Math.max(...ys) };
  },
};
window.treesway = api;

function frame(now) {
  requestAnimationFrame(frame);
  const interval = now - clock.last;
  clock.last = now;
  const w0 = performance.now();
  if (live) {
    clock.acc = Math.min(clock.acc + interval / 1000, MAX_STEPS_PER_FRAME * DT);
    let n = Math.floor(clock.acc / DT + 1e-9);
    if (!api.ready) n = Math.max(n, 1);  // the first frame already shows the tree moving
    clock.acc = Math.max(0, clock.acc - n * DT);
    if (n > 0) {
      const s0 = performance.now();
      try {
        stepSim(live.sim, n);
      } catch (e) {
        $('message').textContent = e.message;
        api.error = e.message;
        n = 0;
      }
      perf.stepMs += performance.now() - s0;
      perf.steps += n;
      api.steps += n;
      // Every step's sample (the series the module keeps), or the latest once it is full.
      const len = M._tsw_series_length(live.sim);
      const rows = len < SERIES_MAX ? f64(M._tsw_series(live.sim) + 40 * (len - Math.min(n, len)), 5 * Math.min(n, len))
                                : f64(M._tsw_trunk_tip(live.sim), 5);
      for (let k = 0; k < rows.length; k += 5) {
        plots.wind.push([rows[k], rows[k + 1]]);
        plots.tip.push([rows[k], rows[k + 2]]);
      }
      const tEnd = rows[rows.length - 5];
      while (plots.wind.length && plots.wind[0][0] < tEnd - PLOT_SECONDS) { plots.wind.shift(); plots.tip.shift(); }
      // The pose texture and the flutter attribute read the module's memory in place.
      live.pose.image.data = f32(M._tsw_pose_pack(live.sim), live.texels * 4);
      live.pose.needsUpdate = true;
      if (live.flutter && live.flutter.dynamic) {
        live.flutter.array = f32(M._tsw_leaf_flutter(live.sim), live.nl * 4);
        live.flutter.needsUpdate = true;
      }
    }
  }
  controls.update();
  renderer.render(scene, camera);
  perf.workMs += performance.now() - w0;
  perf.frameMs += interval;
  perf.frames++;
  api.frames++;
  if (live && !api.ready && api.steps > 0) {
    api.ready = true;
    api.readyMs = performance.now();
    api.timing.firstFrameMs = performance.now() - w0;  // step + upload + shader compile + draw
  }
  if (live && now - perf.lastPlot > 100) {  // plots at most 10 times a second
    perf.lastPlot = now;
    plot($('plotWind'), plots.wind, 'wind at 2/3 height', 'm/s', '#2b6cb0');
    plot($('plotTip'), plots.tip, 'top displacement (main axis through the crown)', 'm', '#2f7d32');
  }
  const span = now - perf.windowStart;
  if (span >= 1000) {
    perf.stepsPerSec = perf.steps / (span / 1000);
    perf.fps = perf.frames / (span / 1000);
    perf.stepMsAvg = perf.steps ? perf.stepMs / perf.steps : 0;
    perf.frameMsAvg = perf.frames ? perf.frameMs / perf.frames : 0;
    perf.workMsAvg = perf.frames ? perf.workMs / perf.frames : 0;
    perf.frames = perf.steps = 0;
    perf.stepMs = perf.frameMs = perf.workMs = 0;
    perf.windowStart = now;
    if (live) {
      $('stats').textContent =
        `${perf.stepsPerSec.toFixed(1)} steps/s (dt 1/60 s; one step ${perf.stepMsAvg.toFixed(2)} ms, ` +
        `${perf.stepMsAvg > 0 ? Math.round(1000 / perf.stepMsAvg) : '-'} steps/s possible) | ` +
        `frame ${perf.frameMsAvg.toFixed(1)} ms (${perf.fps.toFixed(1)} fps, JS ${perf.workMsAvg.toFixed(2)} ms) | ` +
        `${live.ns} segments, ${live.nl} leaves | t = ${M._tsw_sim_time(live.sim).toFixed(1)} s | ` +
        `${M.UTF8ToString(M._tsw_kernel_isa())} kernels`;
    }
  }
}

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

rebuild();
api.timing.treeBuilt = performance.now();
requestAnimationFrame(frame);
