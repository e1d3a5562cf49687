// lipc preview's page: the face drawn by three.js from the .glb's morph targets and the
// script's curves, the audio in sync, a timeline to scrub, loop and retime, live updates
// pushed by the server (Server-Sent Events). docs/preview.md describes it.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const TOKEN = new URLSearchParams(location.search).get('token') || '';
const $ = (id) => document.getElementById(id);
const api = (path) => `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(TOKEN)}`;

// -- state -------------------------------------------------------------------------------
const state = {
  good: null,          // the last good version's payload, its arrays decoded
  glbKey: null,        // the face's targets loaded
  meshes: [],          // the meshes with morph targets
  headNode: null, gazeNodes: [],
  view: 'front', speed: 1, playing: false, loop: false,
  selection: null,     // [t0, t1] s, the loop
  clockTime: 0, clockWall: 0,   // media time at the wall time (ms) the clock was last set
  drawnNumber: 0,      // the version whose curves are on screen
  frameTimes: [],      // requestAnimationFrame intervals while playing, ms
  drawn: {},           // version number -> Date.now() when its curves were first drawn
  received: {},        // version number -> Date.now() when the page heard of it
  diagnostics: null,
  waveform: null,      // per-pixel peaks of the audio
  drag: null,
  zoomed: null,        // the timeline's window [from, to] s, or null: the whole script
};
window.lipc = state;   // read by the tests (tests/test_preview_browser.py)
state.three = {};      // the renderer, scene and camera, for profiling a frame in the page

// The curves of a good version: one float32 buffer, each array a view on it.
async function loadCurves(good) {
  const response = await fetch(api(`/api/curves?number=${good.number}`));
  if (!response.ok) return false;   // a newer version replaced it: the next refresh has it
  const buffer = await response.arrayBuffer();
  const view = ([at, count]) => new Float32Array(buffer, 4 * at, count);
  good.timesArray = view(good.arrays.times);
  good.weightsArray = view(good.arrays.weights);
  good.headArray = view(good.arrays.head);
  good.gazeArray = view(good.arrays.gaze);
  return true;
}

// -- the face ----------------------------------------------------------------------------
const canvas = $('face');
// An opaque context (alpha: false: the compositor copies the canvas instead of blending it;
// three.js asks for alpha whatever its own option says, so the page makes the context).
const context = canvas.getContext('webgl2', { alpha: false, antialias: false, depth: true, stencil: false,
                                               premultipliedAlpha: true, preserveDrawingBuffer: false });
const renderer = new THREE.WebGLRenderer({ canvas, context });
renderer.setPixelRatio(1);
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;  // the shader writes sRGB itself
const scene = new THREE.Scene();
const camera = new THREE.Camera();
Object.assign(state.three, { renderer, scene, camera, THREE });
camera.matrixAutoUpdate = false;

// The renderer's lighting (lipscript/render/shaders/face.vert and face.frag), in camera
// space: a soft key and fill with wrapped diffuse, a sky/ground ambient, a normalised
// Blinn-Phong highlight from the key, a rim light from behind, gamma 2.2.
const LIGHTS = `
const vec3 KEY_DIR = normalize(vec3(-0.55, 0.55, 0.65));
const vec3 KEY_RGB = vec3(1.00, 0.96, 0.90) * 0.95;
const vec3 FILL_DIR = normalize(vec3(0.75, 0.05, 0.55));
const vec3 FILL_RGB = vec3(0.80, 0.88, 1.00) * 0.35;
const vec3 SKY_RGB = vec3(0.75, 0.80, 0.90) * 0.16;
const vec3 GROUND_RGB = vec3(0.45, 0.35, 0.30) * 0.10;
const vec3 SCATTER_TINT = vec3(0.0, -0.39, -0.45);
const vec3 RIM_DIR = normalize(vec3(0.30, 0.45, -0.85));
const vec3 RIM_RGB = vec3(1.00, 0.97, 0.94) * 0.55;
uniform vec4 u_material;   // specular strength, shininess, diffuse wrap, rim strength
uniform float u_exposure;  // the share of light the material gets (the mouth's inside)
// (lit per vertex, PLAYING: the terms stay in the vertex shader, v_color is the one varying)
#ifdef PLAYING
#define SHADING_TERM
#else
#define SHADING_TERM varying
#endif
SHADING_TERM vec3 v_position;
SHADING_TERM vec3 v_normal;
SHADING_TERM vec3 v_albedo;
SHADING_TERM vec3 v_diffuse;
`;

// The sharp terms (rim, highlight) and the gamma, per fragment for a still frame, per vertex
// (PLAYING) while the page plays: SwiftShader's cost is in the fragments, so playback
// draws with a fragment shader that only writes the interpolated colour.
const SHARP = `
vec3 lit(vec3 n, vec3 position, vec3 albedo, vec3 diffuse) {
  vec3 v = normalize(-position);
  float edge = 1.0 - max(dot(n, v), 0.0);
  float rim = edge * edge * edge * max(dot(n, RIM_DIR) + 0.4, 0.0) * u_material.w;
  vec3 h = normalize(KEY_DIR + v);
  float shininess = u_material.y;
  float highlight = pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) * 0.0398
                    * max(dot(n, KEY_DIR), 0.0);
  vec3 color = albedo * diffuse + RIM_RGB * rim * mix(albedo, vec3(1.0), 0.5)
             + u_material.x * highlight * KEY_RGB;
  return pow(clamp(color, 0.0, 1.0), vec3(1.0 / 2.2));
}`;

const VERTEX = `
#include <common>
#include <color_pars_vertex>
#include <morphtarget_pars_vertex>
${LIGHTS}
float wrapped(float n_dot_l, float wrap) { return max((n_dot_l + wrap) / (1.0 + wrap), 0.0); }
vec3 soft_light(vec3 n, float wrap) {
  float key_plain = max(dot(n, KEY_DIR), 0.0);
  float key_soft = wrapped(dot(n, KEY_DIR), wrap);
  vec3 key = KEY_RGB * (key_soft + (key_soft - key_plain) * SCATTER_TINT);
  vec3 fill = FILL_RGB * wrapped(dot(n, FILL_DIR), wrap);
  vec3 ambient = mix(GROUND_RGB, SKY_RGB, 0.5 + 0.5 * n.y);
  return key + fill + ambient;
}
#ifdef PLAYING
varying vec3 v_color;
${SHARP}
#endif
void main() {
  #include <color_vertex>
  #include <beginnormal_vertex>
  #include <morphinstance_vertex>
  #include <morphnormal_vertex>
  #include <begin_vertex>
  #include <morphtarget_vertex>
  vec4 mv = modelViewMatrix * vec4(transformed, 1.0);
  v_position = mv.xyz;
  v_normal = normalize(normalMatrix * objectNormal);
  v_albedo = vColor.rgb * u_exposure;   // (the colours made albedos once: albedos())
  vec3 n = dot(v_normal, -v_position) < 0.0 ? -v_normal : v_normal;
  v_diffuse = soft_light(n, u_material.z);
#ifdef PLAYING
  v_color = lit(n, v_position, v_albedo, v_diffuse);
#endif
  gl_Position = projectionMatrix * mv;
}`;

const FRAGMENT = `
${LIGHTS}
#ifdef PLAYING
varying vec3 v_color;
void main() { gl_FragColor = vec4(v_color, 1.0); }
#else
${SHARP}
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  gl_FragColor = vec4(lit(n, v_position, v_albedo, v_diffuse), 1.0);
}
#endif`;

// Per mesh, its two materials: [still, playing] (the PLAYING define: lit per vertex); a
// closed surface (`culled`) drawn without its back faces, which are always hidden.
function shaded(material, shading, culled) {
  const name = material.name in shading ? material.name : 'skin';
  const uniforms = { u_material: { value: new THREE.Vector4(...shading[name]) },
                     u_exposure: { value: material.color ? material.color.r : 1.0 } };
  const made = (defines) => new THREE.ShaderMaterial({
    vertexShader: VERTEX, fragmentShader: FRAGMENT, vertexColors: true,
    side: culled ? THREE.FrontSide : THREE.DoubleSide, uniforms, defines,
  });
  return [made({}), made({ PLAYING: '' })];
}

// The morph targets are blended here, on the CPU, for the targets that move at the instant
// (a few dozen of the face's few hundred): three.js's own morphing loops over every target
// for every vertex in the vertex shader, seconds a frame on a software GL (SwiftShader).
// Per geometry: its rest positions and normals, and per target that moves it the vertices
// it moves with their offsets (most targets move a small part of a mesh: the tongue's, the
// lids', one lip region's), so a frame adds only those and uploads only the span they touch.
function sparseOffsets(d) {
  const vertices = d.length / 3, index = new Uint32Array(vertices);
  let count = 0;
  for (let v = 0; v < vertices; v++) {
    if (d[3 * v] !== 0 || d[3 * v + 1] !== 0 || d[3 * v + 2] !== 0) index[count++] = v;
  }
  if (count === 0) return null;
  const at = index.slice(0, count), values = new Float32Array(3 * count);
  for (let i = 0; i < count; i++) {
    const o = 3 * at[i];
    values[3 * i] = d[o]; values[3 * i + 1] = d[o + 1]; values[3 * i + 2] = d[o + 2];
  }
  return { at, values, lo: at[0], hi: at[count - 1] + 1 };
}

function cpuMorph(mesh) {
  const geometry = mesh.geometry;
  const position = geometry.attributes.position, normal = geometry.attributes.normal;
  const targets = [];
  const offsets = geometry.morphAttributes.position || [], turns = geometry.morphAttributes.normal || [];
  offsets.forEach((attribute, j) => {
    const moved = sparseOffsets(attribute.array);
    if (moved) targets[j] = [moved, turns[j] ? sparseOffsets(turns[j].array) : null];
  });
  geometry.morphAttributes = {};
  mesh.morphTargetInfluences = undefined;
  mesh.morphTargetDictionary = undefined;
  position.setUsage(THREE.DynamicDrawUsage);
  normal.setUsage(THREE.DynamicDrawUsage);
  return { position, normal, rest: position.array.slice(), restNormal: normal.array.slice(), targets,
           span: null };
}

// Adds `weight` times a sparse target (sparseOffsets) to `array`; widens `span` [lo, hi)
// (vertices) to cover it.
function addSparse(array, target, weight, span) {
  const at = target.at, values = target.values;
  for (let i = 0; i < at.length; i++) {
    const o = 3 * at[i], q = 3 * i;
    array[o] += weight * values[q];
    array[o + 1] += weight * values[q + 1];
    array[o + 2] += weight * values[q + 2];
  }
  span[0] = Math.min(span[0], target.lo);
  span[1] = Math.max(span[1], target.hi);
}

// Whether a span [lo, hi) of vertices holds none.
const isEmpty = (span) => span[0] >= span[1];

// The smallest span [lo, hi) of vertices holding two spans.
function union(a, b) {
  if (isEmpty(a)) return b;
  if (isEmpty(b)) return a;
  return [Math.min(a[0], b[0]), Math.max(a[1], b[1])];
}

// Marks the vertices [lo, hi) of `attribute` for upload (three.js sends only that span).
function upload(attribute, [lo, hi]) {
  if (hi <= lo) return;  // nothing moved in either frame (a zero count would send it all)
  attribute.clearUpdateRanges();
  attribute.addUpdateRange(3 * lo, 3 * (hi - lo));
  attribute.needsUpdate = true;
}

// The .glb's vertex colours (linear, as glTF has them) made the albedos the renderer's
// shader takes, once per attribute, in place: back to sRGB, then raised to 2.2 (the
// renderer's face.vert reads sRGB colours that way). Done per vertex per frame in the
// shader, it was a third of a software GL's vertex shading.
function albedos(attribute) {
  const c = attribute.array, size = attribute.itemSize;
  for (let i = 0; i < c.length; i++) {
    if (i % size === 3) continue;   // (an alpha)
    const v = c[i], srgb = v < 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
    c[i] = Math.pow(Math.max(srgb, 0), 2.2);
  }
  attribute.needsUpdate = true;
}

async function loadFace(good) {
  const response = await fetch(api(`/api/face.glb?key=${good.glb}`));
  if (!response.ok) throw new Error(`the face's targets: HTTP ${response.status}`);
  const gltf = await new GLTFLoader().parseAsync(await response.arrayBuffer(), '');
  if (state.root) scene.remove(state.root);
  state.root = gltf.scene;
  state.meshes = [];
  state.gazeNodes = [];
  state.shadedNodes = [];   // [mesh, [still, playing]]
  const seen = new Map();  // the skin's two primitives share one geometry's attributes
  const coloured = new Set();
  // The renderer's draw order and closed surfaces, by the .glb's mesh names (three.js
  // renames the nodes): the skin first, so what it hides fails the depth test unshaded.
  const blocks = new Map(good.blocks.map(([name, culled], order) => [name, { order, culled }]));
  const meshName = (node) => {
    const at = gltf.parser.associations.get(node);
    return at && at.meshes !== undefined ? gltf.parser.json.meshes[at.meshes].name : node.name;
  };
  gltf.scene.traverse((node) => {
    if (node.isMesh) {
      const block = blocks.get(meshName(node)) || { order: blocks.size, culled: false };
      const materials = shaded(node.material, good.shading, block.culled);
      node.renderOrder = block.order;
      const color = node.geometry.attributes.color;
      if (color && !coloured.has(color)) { coloured.add(color); albedos(color); }
      node.material = materials[0];
      state.shadedNodes.push([node, materials]);
      node.frustumCulled = false;
      if (node.morphTargetInfluences) {
        const key = node.geometry.attributes.position;
        if (!seen.has(key)) { seen.set(key, cpuMorph(node)); state.meshes.push(seen.get(key)); }
        else { node.geometry.morphAttributes = {}; node.morphTargetInfluences = undefined; }
      }
    }
    if (node.name === 'head') state.headNode = node;
    if (node.name.startsWith('gaze.')) state.gazeNodes.push(node);
  });
  scene.add(gltf.scene);
  state.glbKey = good.glb;
}

function useCamera(good, view) {
  const c = good.cameras[view];
  const viewMatrix = new THREE.Matrix4().fromArray(c.view);
  camera.matrix.copy(viewMatrix).invert();
  camera.matrixWorld.copy(camera.matrix);
  camera.matrixWorldInverse.copy(viewMatrix);
  camera.projectionMatrix.fromArray(c.projection);
  camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
}

// The frame pair around time t and the share of the later one (the .glb's LINEAR sampler).
function bracket(times, t) {
  const n = times.length;
  if (n === 0 || t <= times[0]) return [0, 0, 0];
  if (t >= times[n - 1]) return [n - 1, n - 1, 0];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (times[mid] <= t) lo = mid; else hi = mid; }
  return [lo, hi, (t - times[lo]) / (times[hi] - times[lo])];
}

const q0 = new THREE.Quaternion(), q1 = new THREE.Quaternion();
function turn(node, rows, a, b, s) {
  if (!node || !rows) return;
  q0.fromArray(rows, 4 * a); q1.fromArray(rows, 4 * b);
  node.quaternion.slerpQuaternions(q0, q1, s);
}

function pose(t) {
  const good = state.good;
  if (!good || state.glbKey !== good.glb) return;
  const [a, b, s] = bracket(good.timesArray, t);
  // Only the columns that move in this script are sent; every other target stays at 0.
  const columns = good.columns, k = columns.length, w = good.weightsArray;
  for (const morph of state.meshes) {
    // A mesh no moving target moves now, and did not move last frame, is not sent again.
    let moving = false;
    for (let j = 0; j < k && !moving; j++) {
      moving = morph.targets[columns[j]] !== undefined && (w[a * k + j] !== 0 || w[b * k + j] !== 0);
    }
    // The vertices the last frame moved off rest (none yet: the buffers hold the rest).
    const last = morph.span || { p: [0, 0], n: [0, 0] };
    if (!moving && isEmpty(last.p) && isEmpty(last.n)) continue;
    const p = morph.position.array, n = morph.normal.array;
    // Back to rest where the last frame's targets moved, then this frame's added: the
    // span to send is both frames' (what the last one moved returns to rest).
    const vertices = p.length / 3;
    p.set(morph.rest.subarray(3 * last.p[0], 3 * last.p[1]), 3 * last.p[0]);
    n.set(morph.restNormal.subarray(3 * last.n[0], 3 * last.n[1]), 3 * last.n[0]);
    const now = { p: [vertices, 0], n: [vertices, 0] };
    for (let j = 0; j < k; j++) {
      const weight = (1 - s) * w[a * k + j] + s * w[b * k + j];
      const target = morph.targets[columns[j]];
      if (weight === 0 || !target) continue;
      addSparse(p, target[0], weight, now.p);
      if (target[1]) addSparse(n, target[1], weight, now.n);
    }
    upload(morph.position, union(last.p, now.p));
    upload(morph.normal, union(last.n, now.n));
    morph.span = { p: now.p, n: now.n };
  }
  turn(state.headNode, good.headArray, a, b, s);
  for (const node of state.gazeNodes) turn(node, good.gazeArray, a, b, s);
}

// A still frame (paused, scrubbing, a snapshot): the full shading, 4x multisampled into
// `still`, resolved and copied to the canvas. While playing: lit per vertex, one sample a
// pixel, straight to the canvas: SwiftShader (a browser without a GPU) draws that at
// several times the rate (docs/preview.md "Measured" has both frames' PSNR).
let still = null;
function render(playing) {
  for (const [node, materials] of state.shadedNodes) node.material = materials[playing ? 1 : 0];
  if (playing) { renderer.render(scene, camera); return; }
  const [w, h] = state.good.size;
  if (!still || still.width !== w || still.height !== h) {
    if (still) still.dispose();
    still = new THREE.WebGLRenderTarget(w, h, { samples: 4 });
  }
  renderer.setRenderTarget(still);
  renderer.render(scene, camera);   // (three.js resolves the samples into still's texture)
  renderer.setRenderTarget(null);
  const gl = renderer.getContext();
  gl.bindFramebuffer(gl.READ_FRAMEBUFFER, renderer.properties.get(still).__webglFramebuffer);
  gl.bindFramebuffer(gl.DRAW_FRAMEBUFFER, null);
  gl.blitFramebuffer(0, 0, w, h, 0, 0, w, h, gl.COLOR_BUFFER_BIT, gl.NEAREST);
  renderer.resetState();
}

let drawnKey = '';
function draw(t, force = false, playing = state.playing && !force) {
  if (!state.good || state.glbKey !== state.good.glb) return;
  // A still page draws nothing new: only a new instant, version, view or quality is drawn
  // (a pause redraws the last instant with the full shading).
  const key = `${t}|${state.good.number}|${state.view}|${playing}`;
  if (key === drawnKey && !force) return;
  drawnKey = key;
  pose(t);
  useCamera(state.good, state.view);
  render(playing);
  const number = state.good.number;
  if (state.drawnNumber !== number) {
    state.drawnNumber = number;
    state.drawn[number] = Date.now();
  }
}

// -- the clock and the audio -------------------------------------------------------------
const audio = $('audio');
audio.preservesPitch = true;   // time-stretched at 0.5x and 0.25x, not lowered

function duration() { return state.good ? state.good.plan.video_duration : 0; }
// The play head: the sound's own time while it plays (the face follows what is heard),
// else a clock at the chosen speed (no sound, or the browser would not play it yet).
function hearing() { return audio.src && !audio.paused && !audio.seeking && audio.readyState >= 2 && audio.currentTime > 0; }
const SOUND_WAIT_MS = 500;  // how long the face waits for the sound to start
// In a loop, an instant past the selection's end is the same distance into it (the next
// frame seeks the sound back there).
function now() {
  const t = rawNow();
  if (!state.playing || !state.loop || !state.selection) return t;
  const [from, to] = state.selection;
  // (the sound reports a time a little before where it was sent, while it refills)
  return t >= to && to > from ? from + ((t - from) % (to - from)) : Math.max(t, from);
}
function rawNow() {
  if (!state.playing) return state.clockTime;
  if (hearing()) {
    state.clockTime = audio.currentTime;
    state.clockWall = performance.now();
    return state.clockTime;
  }
  const waited = performance.now() - state.clockWall;
  if (audio.src && !audio.ended && waited < SOUND_WAIT_MS) return state.clockTime;
  return state.clockTime + waited / 1000 * state.speed;
}
function setClock(t) {
  state.clockTime = Math.max(0, Math.min(t, duration()));
  state.clockWall = performance.now();
}
// The server poses a long script's edit around the play head first: tell it where it is.
let toldPlayhead = -1;
function tellPlayhead() {
  const t = Math.round(now() * 10) / 10;
  if (t === toldPlayhead) return;
  toldPlayhead = t;
  fetch(api('/api/playhead'), { method: 'POST', body: JSON.stringify({ time: t }) }).catch(() => {});
}
setInterval(tellPlayhead, 1000);

function seek(t) {
  setClock(t);
  tellPlayhead();
  if (audio.src) audio.currentTime = Math.min(state.clockTime, audio.duration || Infinity);
}
function play() {
  if (state.clockTime >= duration() - 1e-3) setClock(state.selection && state.loop ? state.selection[0] : 0);
  setClock(state.clockTime);
  state.playing = true;
  state.frameTimes = [];
  state.lastFrame = null;
  if (audio.src) {
    audio.playbackRate = state.speed;
    audio.currentTime = state.clockTime;
    audio.play().catch(() => { $('note').textContent = 'audio blocked by the browser: click play'; });
  }
  $('play').textContent = '❚❚';
}
function pause() {
  setClock(now());
  state.playing = false;
  audio.pause();
  $('play').textContent = '▶';
}
function setSpeed(speed) {
  setClock(now());
  state.speed = speed;
  audio.playbackRate = speed;
  for (const b of document.querySelectorAll('#speeds button')) b.classList.toggle('on', +b.dataset.speed === speed);
}

function tick(stamp) {
  requestAnimationFrame(tick);  // first: an error in one frame does not stop the loop
  try { frame(stamp); } catch (error) { state.error = `${error.message}\n${error.stack}`; }
}

function frame(stamp) {
  const began = performance.now();
  if (state.playing) {
    if (state.lastFrame != null && state.frameTimes.length < 36000) state.frameTimes.push(stamp - state.lastFrame);
    state.lastFrame = stamp;
    let t = rawNow();
    const [from, to] = state.loop && state.selection ? state.selection : [0, duration()];
    if (t >= to) {
      if (state.loop) seek(from); else { setClock(to); pause(); }
      t = now();
    }
  }
  const t = now();
  draw(t);
  const drawnAt = performance.now();
  drawTimeline(t);
  if (state.playing) {  // ms of the main thread per frame (face, timeline): the tests' breakdown
    state.costs = (state.costs || []).slice(-599);
    state.costs.push([drawnAt - began, performance.now() - drawnAt]);
  }
  const shown = `${t.toFixed(3)} s`;
  if ($('clock').textContent !== shown) $('clock').textContent = shown;  // no layout when still
}

// -- the timeline ------------------------------------------------------------------------
const timeline = $('timeline');
const LANES = { wave: [0, 70], words: [72, 96], phones: [98, 146] };
const GRAB_PX = 5;

// The timeline's window, [from, to] s: the whole script, or a zoom into it (wheel, + / -).
const ZOOM_STEP = 1.5, NARROWEST_S = 0.25;
function span() {
  const d = duration();
  if (!state.zoomed) return [0, Math.max(d, 1e-6)];
  const width = Math.min(state.zoomed[1] - state.zoomed[0], d);
  const from = Math.max(0, Math.min(state.zoomed[0], d - width));
  return [from, from + Math.max(width, 1e-6)];
}
function xOf(t) { const [a, b] = span(); return 8 + (timeline.width - 16) * (t - a) / (b - a); }
function tOf(x) { const [a, b] = span(); return a + (x - 8) / (timeline.width - 16) * (b - a); }
// Zoom by factor (< 1: in) keeping the instant `at` where it is on screen.
function zoom(factor, at = now()) {
  const [a, b] = span(), d = duration();
  const width = Math.max(NARROWEST_S, Math.min(d, (b - a) * factor));
  if (width >= d) { state.zoomed = null; return; }
  const from = at - (at - a) * width / (b - a);
  state.zoomed = [Math.max(0, Math.min(from, d - width)), 0];
  state.zoomed[1] = state.zoomed[0] + width;
}
// While playing, a zoomed window pages along with the play head.
function follow(t) {
  if (!state.zoomed) return;
  const [a, b] = span();
  if (t < a || t > b) state.zoomed = [t - 0.1 * (b - a), t + 0.9 * (b - a)];
}

async function loadAudio(url) {
  if (!url) { audio.removeAttribute('src'); state.waveform = null; return; }
  if (audio.dataset.url === url) return;
  audio.dataset.url = url;
  audio.src = api(url);
  try {
    const data = await (await fetch(api(url))).arrayBuffer();
    const context = new OfflineAudioContext(1, 1, 44100);
    const buffer = await context.decodeAudioData(data);
    state.waveform = { samples: buffer.getChannelData(0), rate: buffer.sampleRate };
  } catch (error) {
    state.waveform = null;
    $('note').textContent = `audio: ${error.message}`;
  }
}

// Per pixel column, the lowest and highest sample under it: computed once per width and
// duration, not per frame (a minute of sound is millions of samples).
function wavePeaks() {
  const wave = state.waveform, key = `${timeline.width}|${span()}`;
  if (wave.key === key) return wave.peaks;
  const peaks = new Float32Array(2 * timeline.width);
  for (let x = 8; x < timeline.width - 8; x++) {
    const a = Math.max(0, Math.floor(tOf(x) * wave.rate)), b = Math.min(wave.samples.length, Math.floor(tOf(x + 1) * wave.rate));
    let lo = 0, hi = 0;
    for (let i = a; i < b; i++) { const v = wave.samples[i]; if (v < lo) lo = v; if (v > hi) hi = v; }
    peaks[2 * x] = lo; peaks[2 * x + 1] = hi;
  }
  wave.key = key; wave.peaks = peaks;
  return peaks;
}

function drawWave(g) {
  if (!state.waveform) return;
  const peaks = wavePeaks();
  const [top, bottom] = LANES.wave, middle = (top + bottom) / 2, half = (bottom - top) / 2;
  g.fillStyle = '#5f8fcf';
  for (let x = 8; x < timeline.width - 8; x++) {
    const lo = peaks[2 * x], hi = peaks[2 * x + 1];
    g.fillRect(x, middle - hi * half, 1, Math.max(1, (hi - lo) * half));
  }
}

// The play head is its own element over the canvas, moved by the compositor: a frame of
// playback redraws none of the timeline (a software compositor repaints what changes).
const playhead = $('playhead');
let timelineKey = '', playheadX = null;
function drawTimeline(t) {
  const width = timeline.clientWidth;
  if (state.playing) follow(t);
  drawLanes(width);
  const x = state.good ? Math.round(xOf(t) - 1) : -10;
  if (x !== playheadX) { playheadX = x; playhead.style.transform = `translateX(${x}px)`; }
}

// The waveform, words and phones, redrawn only when they change (a version, the zoom,
// the width, a drag or a selection).
function drawLanes(width) {
  const key = `${width}|${span()}|${state.good && state.good.number}|${JSON.stringify(state.drag)}|${state.selection}|${state.loop}|${!!state.waveform}`;
  if (key === timelineKey) return;
  timelineKey = key;
  if (timeline.width !== width) { timeline.width = width; }
  const g = timeline.getContext('2d');
  g.fillStyle = '#202228'; g.fillRect(0, 0, timeline.width, timeline.height);
  const good = state.good;
  if (!good) return;
  if (state.selection) {
    const [a, b] = state.selection;
    g.fillStyle = state.loop ? 'rgba(120,160,255,0.25)' : 'rgba(120,160,255,0.12)';
    g.fillRect(xOf(a), 0, xOf(b) - xOf(a), timeline.height);
  }
  drawWave(g);
  g.font = '11px system-ui, sans-serif';
  g.textBaseline = 'middle';
  for (const word of good.words) {
    const [top, bottom] = LANES.words;
    g.fillStyle = '#3b4252'; g.fillRect(xOf(word.start), top, xOf(word.end) - xOf(word.start) - 1, bottom - top);
    g.fillStyle = '#e8e8e8'; g.fillText(word.text, xOf(word.start) + 3, (top + bottom) / 2);
  }
  good.phones.forEach((phone, i) => {
    const [top, bottom] = LANES.phones;
    let end = phone.end;
    if (state.drag && state.drag.index === i) end = state.drag.end;
    const x0 = xOf(phone.start), x1 = xOf(end);
    g.fillStyle = phone.phoneme === '_' ? '#2c3038' : (i % 2 ? '#45506a' : '#4d5a78');
    g.fillRect(x0, top, Math.max(1, x1 - x0), bottom - top);
    g.fillStyle = phone.retime ? '#ffd27a' : '#777';
    g.fillRect(x1 - 1, top, 2, bottom - top);
    g.save(); g.beginPath(); g.rect(x0, top, x1 - x0, bottom - top); g.clip();
    g.fillStyle = '#f2f2f2'; g.fillText(phone.label, x0 + 3, (top + bottom) / 2);
    g.restore();
  });
  if (state.drag) {
    g.fillStyle = '#ffd27a';
    g.fillText(`${(state.drag.end - good.phones[state.drag.index].start).toFixed(2)} s`, xOf(state.drag.end) + 4, LANES.phones[0] - 8);
  }
}

function boundaryAt(x, y) {
  const good = state.good;
  if (!good || y < LANES.phones[0] || y > LANES.phones[1]) return -1;
  let best = -1, bestDistance = GRAB_PX;
  good.phones.forEach((phone, i) => {
    const d = Math.abs(xOf(phone.end) - x);
    if (phone.retime && d <= bestDistance) { best = i; bestDistance = d; }
  });
  return best;
}

timeline.addEventListener('pointerdown', (event) => {
  const x = event.offsetX, y = event.offsetY;
  const index = boundaryAt(x, y);
  timeline.setPointerCapture(event.pointerId);
  if (index >= 0) state.drag = { kind: 'retime', index, end: state.good.phones[index].end };
  else if (event.shiftKey) state.drag = { kind: 'select', from: tOf(x) };
  else { state.drag = { kind: 'scrub' }; seek(tOf(x)); }
});
timeline.addEventListener('pointermove', (event) => {
  const drag = state.drag;
  timeline.style.cursor = boundaryAt(event.offsetX, event.offsetY) >= 0 ? 'col-resize' : 'crosshair';
  if (!drag) return;
  const t = Math.max(0, Math.min(tOf(event.offsetX), duration()));
  if (drag.kind === 'scrub') seek(t);
  if (drag.kind === 'select') state.selection = [Math.min(drag.from, t), Math.max(drag.from, t)];
  if (drag.kind === 'retime') drag.end = Math.max(t, state.good.phones[drag.index].start + 0.01);
});
timeline.addEventListener('wheel', (event) => {
  event.preventDefault();
  zoom(event.deltaY < 0 ? 1 / ZOOM_STEP : ZOOM_STEP, tOf(event.offsetX));
}, { passive: false });
timeline.addEventListener('pointerup', () => {
  const drag = state.drag;
  state.drag = null;
  if (drag && drag.kind === 'select' && state.selection && state.selection[1] - state.selection[0] < 0.02) state.selection = null;
  if (drag && drag.kind === 'retime') {
    const phone = state.good.phones[drag.index];
    retime(phone, drag.end - phone.start);
  }
});

async function post(path, body) {
  const response = await fetch(api(path), { method: 'POST', body: JSON.stringify(body),
                                            headers: { 'Content-Type': 'application/json' } });
  return [response.ok, await response.json()];
}

async function retime(phone, seconds) {
  const [ok, answer] = await post('/api/retime', { line: phone.line, column: phone.column,
                                                  token: phone.label, seconds });
  $('note').textContent = ok ? `${phone.label}: ${seconds.toFixed(2)} s written` : `retime refused: ${answer.error}`;
  if (ok) await apply(answer);
}

// -- versions ----------------------------------------------------------------------------
async function apply(current) {
  state.diagnostics = current.diagnostics;
  const box = $('diagnostics');
  box.hidden = !current.diagnostics;
  box.textContent = current.diagnostics || '';
  const good = current.good;
  if (good && (!state.good || good.number !== state.good.number) && await loadCurves(good)) {
    const first = !state.good;
    if (state.glbKey !== good.glb) await loadFace(good);
    canvas.width = good.size[0]; canvas.height = good.size[1];
    renderer.setSize(good.size[0], good.size[1], false);
    renderer.setClearColor(new THREE.Color(...good.background), 1);
    const t = now();
    state.good = good;
    setClock(Math.min(t, duration()));   // the play head stays where it was
    if (first) setView(good.view === 'both' ? 'front' : good.view);
    $('file').textContent = good.file;
    await loadAudio(good.audio);
    draw(now());
  }
  const status = $('status');
  status.textContent = current.diagnostics ? 'errors: showing the last good version'
    : `version ${current.number}, ${state.good ? state.good.plan.video_duration.toFixed(2) : '?'} s`
      + (state.good && state.good.window ? ' (posing the rest…)' : '');
  status.classList.toggle('broken', !!current.diagnostics);
  state.number = current.number;
}

let fetching = Promise.resolve();
function refresh() {
  fetching = fetching.then(async () => {
    const response = await fetch(api('/api/version'));
    await apply(await response.json());
  }).catch((error) => { $('status').textContent = `error: ${error.message}`; });
  return fetching;
}

function listen() {
  const events = new EventSource(api('/api/events'));
  events.onmessage = (event) => {
    const number = +event.data;
    if (!(number in state.received)) state.received[number] = Date.now();  // for the tests' figures
    if (number !== state.number) refresh();
  };
}

// -- controls ----------------------------------------------------------------------------
function setView(view) {
  state.view = view;
  for (const b of document.querySelectorAll('#views button')) b.classList.toggle('on', b.dataset.view === view);
}
for (const b of document.querySelectorAll('#views button')) b.onclick = () => setView(b.dataset.view);
for (const b of document.querySelectorAll('#speeds button')) b.onclick = () => setSpeed(+b.dataset.speed);
$('play').onclick = () => (state.playing ? pause() : play());
$('zoom-in').onclick = () => zoom(1 / ZOOM_STEP);
$('zoom-out').onclick = () => zoom(ZOOM_STEP);
$('loop').onclick = () => { state.loop = !state.loop; $('loop').classList.toggle('on', state.loop); };
document.addEventListener('keydown', (event) => {
  if (event.code === 'Space') { event.preventDefault(); state.playing ? pause() : play(); }
  if (event.key === '+' || event.key === '=') zoom(1 / ZOOM_STEP);
  if (event.key === '-') zoom(ZOOM_STEP);
});
async function exportFile(kind) {
  $('note').textContent = kind === 'still' ? 'lipc frame…' : 'lipc compile… (this takes a while)';
  const [ok, answer] = await post('/api/export', { kind, time: now(), view: state.view });
  $('note').textContent = ok && answer.ok ? `wrote ${answer.output}` : (answer.message || answer.error);
  return answer;
}
$('still').onclick = () => exportFile('still');
$('video').onclick = () => exportFile('video');

// Hooks for the tests: the same functions the buttons call.
Object.assign(state, {
  play, pause, seek, setSpeed, setView, refresh, exportFile, now, zoom, span,
  // The frame drawn at t in view, a PNG data URL: the still frame, or (playing) the one
  // playback draws.
  snapshot(t, view, playing = false) {
    setView(view); pause(); seek(t); draw(t, true, playing);
    return canvas.toDataURL('image/png');
  },
  timelineX: (t) => xOf(t),
  // ms spent posing and drawing one instant, [pose, still frame, playing frame] (a pixel
  // read back waits for the GPU: WebGL's finish() does not)
  timing(t) {
    const gl = renderer.getContext(), pixel = new Uint8Array(4);
    const done = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    done();
    const t0 = performance.now(); pose(t); const t1 = performance.now();
    useCamera(state.good, state.view);
    render(false); done(); const t2 = performance.now();
    render(true); done();
    return [t1 - t0, t2 - t1, performance.now() - t2];
  },
});

setSpeed(1);
refresh().then(() => { listen(); state.ready = true; });
requestAnimationFrame(tick);
