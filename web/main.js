// The page: opens with the procedural mannequin rigged, takes dropped or picked
// files, runs the extraction in a worker and shows the result.
import { Viewer } from './viewer.js';
import { drawProfile } from './plot.js';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { baseName, download } from './export.js';
import { DOFS, MOTIONS, SLIDERS, bodyFrame, boneRotations } from './pose.js';
import * as retarget from './retarget.js';
import * as clipLib from './lib/clips.js';
import * as bake from './lib/bake.js';
import { withVrmMeta } from './lib/vrm-meta.js';
import { drawVrmPreview } from './vrm-preview.js';
import { ClipPanel } from './clips.js';
import { MarkMode, markable, markingPanel } from './marks.js';
import {
  ACCEPTED, droppedEntries, extensionOf, meshAndCompanions, readCompanions, readMeshFile,
} from './loaders.js';
import { WorkerClient, workerStats } from './lib/worker-client.js';
import { STAGES, progressOfRun } from './lib/stages.js';
import { TIERS, countTiers, offersSwap, splitDoubt, tierOf } from './lib/confidence.js';
import { swapFeatureSides, swapFileSides, swapSideWords, swapSides } from './lib/sides.js';
import initWasm, { option_specs } from './pkg/isorig_wasm.js';
/** Larger files are refused before reading (a wasm32 tab has 4 GB in all). */
const MAX_FILE_BYTES = 512 * 1024 * 1024;
const DEFAULT_POSE = 'a';

const $ = (id) => document.getElementById(id);
const viewer = new Viewer($('viewport'));
/** What the tests (and a curious person at the console) can look at. */
const app = {
  viewer,
  lastResult: null,
  lastError: null,
  source: null,
  runs: 0,
  workerStats,
  /** The rigged GLB (canonical names) of the current joints, as shown; `joints` those joints (Float32Array(66)). */
  rigGlb: null,
  joints: null,
  /** three.js, its glTF loader, retargeting, clip files and baking, for tests that load a GLB in the page. */
  lib: { THREE, GLTFLoader, retarget, clips: clipLib, bake },
};
window.isorig = app;

// ---- the worker --------------------------------------------------------------

const client = new WorkerClient();

/** Run one job in the worker; a job still running is cancelled first (it rejects with an AbortError). */
function runJob(job) {
  client.cancel();
  const progress = progressOfRun();
  return client.run(job, { onProgress: (stage) => showStage(stage, progress(stage)) });
}

// ---- status -------------------------------------------------------------------

function setState(state) {
  document.body.dataset.state = state;
}

function showStage(stage, { words, at } = progressOfRun()(stage)) {
  $('busy').hidden = false;
  $('busy-label').textContent = `${words}…`;
  $('busy-bar').value = at;
  $('busy').dataset.stage = stage;
}

function hideBusy() {
  $('busy').hidden = true;
}

/** `mark`: the message offers marking the ends (a refusal of a mesh that can be marked). */
function showMessage(text, kind = 'error', { mark = false } = {}) {
  $('message-text').textContent = text;
  $('message').className = kind;
  $('message').hidden = false;
  $('message-mark').hidden = !mark;
}

function hideMessage() {
  $('message').hidden = true;
}

/** Clips on the rig (clips.js): the built-in wave and walk, and dropped or picked clip files. */
const clips = new ClipPanel({
  viewer,
  rig: () => (app.rigGlb && app.frame ? { glb: app.rigGlb, frame: app.frame } : null),
  showMessage,
  onStart: () => {
    for (const { input } of sliders.values()) input.value = 0;
    sliderValues();
  },
});
app.clips = clips;

$('message-close').addEventListener('click', hideMessage);

// ---- marking the head, hands and feet (marks.js) --------------------------------

const marks = new MarkMode(viewer, {
  bar: $('marking'), text: $('marking-text'), hint: $('marking-hint'), undo: $('marking-undo'), cancel: $('marking-cancel'),
});
app.marks = marks;
const marking = markingPanel(marks, {
  app,
  busy: () => client.busy,
  rig,
  showMessage,
  hideMessage,
  // The marks are raycast on the mesh in the bind pose, and a click is a mark, not a joint grabbed.
  beforeMarking: () => {
    if ($('edit-joints').checked) {
      $('edit-joints').checked = false;
      $('edit-joints').dispatchEvent(new Event('change'));
    }
    stopMotion();
    $('pose-reset').click();
  },
});
$('cancel').addEventListener('click', () => client.cancel());

// ---- parameters -------------------------------------------------------------

// The fields' defaults and ranges are the core's (its table of settings, read
// from the wasm module), so they are written in one place. A field left empty
// (before the table is read) takes the core's default.
initWasm()
  .then(() => applyOptionSpecs(JSON.parse(option_specs())))
  .catch((error) => console.error('isorig: cannot read the settings table', error));

function applyOptionSpecs(specs) {
  const form = $('params');
  for (const spec of specs) {
    const field = form.elements.namedItem(spec.key);
    if (!field) continue;
    if (spec.type !== 'choice') {
      field.min = String(spec.min);
      field.max = String(spec.max);
    }
    if (field.value === '') field.value = String(spec.default);
    if (!field.title) field.title = spec.help;
  }
}

function readOptions() {
  const form = new FormData($('params'));
  const number = (key) => (form.get(key) === '' ? undefined : Number(form.get(key)));
  return {
    method: form.get('method'),
    solver: form.get('solver'),
    levels: number('levels'),
    window: number('window'),
    angleThresholdDeg: number('angleThresholdDeg'),
    surface: form.get('surface'),
    keepDebug: true,
  };
}

$('params').addEventListener('submit', (event) => {
  event.preventDefault();
  if (app.source) rig(app.source, { keepMesh: true });
});

// ---- running an extraction ----------------------------------------------------

/**
 * source: { name, type: 'mannequin', pose } | { name, type: 'obj', bytes }
 *       | { name, type: 'arrays', positions, indices }
 * The previous model stays until the new one is rigged.
 */
async function rig(source, { keepMesh = false, ends } = {}) {
  marks.cancel();
  hideMessage();
  setState('working');
  showStage(source.type === 'mannequin' ? 'mannequin' : 'load');
  const options = readOptions();
  // The marks made on this source go with every run of it until cleared.
  // `ends: null` runs without them (clearing).
  const marked = ends === undefined ? (source === marks.source ? marks.applied : null) : ends;
  if (marked) options.ends = marked;
  // Bound too: the preview shows the skinned mesh (canonical bone names).
  const job = { type: source.type, options, bind: 'canonical' };
  if (source.type === 'mannequin') Object.assign(job, { pose: source.pose, cell: 0.02 });
  if (source.type === 'obj') Object.assign(job, { bytes: source.bytes, files: source.files, haveMesh: keepMesh });
  if (source.type === 'arrays') Object.assign(job, { positions: source.positions, indices: source.indices, looks: source.looks });
  // A re-run of the mannequin uses the mesh already shown.
  if (keepMesh && source.type === 'mannequin' && app.mesh) {
    Object.assign(job, { type: 'arrays', positions: app.mesh.positions, indices: app.mesh.indices });
  }
  const started = performance.now();
  let result;
  try {
    result = await runJob(job);
  } catch (e) {
    if (ends) marks.revert();
    if (e.name === 'AbortError') {
      if (!client.busy) {
        hideBusy();
        setState(app.lastResult ? 'ready' : 'error');
      }
      return false;
    }
    hideBusy();
    app.lastError = e.message;
    setState('error');
    document.body.dataset.error = e.message;
    const what = source.name ? `${source.name}${marked ? ' with the marks' : ''}: ` : '';
    const kept = source === app.source ? 'skeleton' : `model (${app.source?.name})`;
    const still = app.lastResult ? ` The previous ${kept} is still shown.` : '';
    // A mesh refused as not human may be one whose ends the search named wrongly.
    app.refused = markable(source, e.message, app.source) ? source : null;
    showMessage(`Could not rig ${what}${e.message}.${still}`, 'error', { mark: Boolean(app.refused) });
    $('marks-panel').hidden = false;
    return false;
  }
  hideBusy();
  if (result.mesh) {
    app.mesh = result.mesh;
  } else if (source.type === 'arrays' && !keepMesh) {
    app.mesh = { positions: source.positions, indices: source.indices };
  }
  if (result.mesh || !keepMesh) viewer.setMesh(app.mesh.positions, app.mesh.indices);
  result.wallMs = performance.now() - started;
  app.source = source;
  app.lastResult = result;
  app.lastError = null;
  app.runs += 1;
  app.lastOptions = options;
  app.refused = null;
  if (ends) marks.keep(source, ends);
  else if (ends === null || source !== marks.source) marks.clear();
  marking.show();
  delete document.body.dataset.error;
  viewer.setResult(result, { frame: Boolean(result.mesh) || !keepMesh });
  app.joints = viewer.jointPositions;
  app.edited = false;
  $('rebind').disabled = true;
  $('swap-sides').disabled = false;
  document.body.dataset.swapped = 'false';
  stopMotion();
  try {
    await showRig(result.glb);
  } catch (e) {
    showMessage(`The skeleton is shown, but the rigged mesh could not be loaded: ${e.message}`);
  }
  showResult(result, source);
  setState('ready');
  return true;
}

/** Load the rigged GLB into the view (the pose preview and weight view work on it). */
async function showRig(glb) {
  app.rigGlb = glb;
  // A preview of the previous rig's VRM is stale now (a new run, a re-bind, a swap).
  $('vrm-preview').hidden = true;
  $('vrm-preview-notes').replaceChildren();
  const gltf = await new GLTFLoader().parseAsync(glb.slice().buffer, '');
  clips.rigChanged();
  viewer.setRig(gltf.scene);
  app.frame = bodyFrame(app.joints, app.lastResult.names);
  fillWeightBones();
  applySliders();
}

function showResult(result, source) {
  document.body.dataset.joints = String(result.names.length);
  document.body.dataset.runs = String(app.runs);
  $('model-name').textContent = source.name;
  const vertices = app.mesh.positions.length / 3;
  const triangles = app.mesh.indices.length / 3;
  const summary = [
    ['model', source.name],
    ['mesh', `${vertices.toLocaleString()} vertices, ${triangles.toLocaleString()} triangles`],
    ['joints', String(result.names.length)],
    ['surface', result.debug?.surface ?? '—'],
  ];
  $('summary').replaceChildren(...summary.flatMap(([k, v]) => [el('dt', k), el('dd', v)]), ...confidenceRow(result));
  const rows = [...STAGES, 'total']
    .filter((s) => result.timings[s] !== undefined)
    .map((s) => {
      const tr = el('tr');
      tr.append(el('td', s), el('td', `${result.timings[s].toFixed(0)} ms`));
      return tr;
    });
  $('timings').replaceChildren(...rows, ...attemptsRow(result.debug?.attempts));
  showDoubt(result);
  $('export-json').disabled = false;
  $('export-glb').disabled = false;
  $('vrm-preview-button').disabled = false;
  redrawProfile();
}

// ---- how sure the core is ------------------------------------------------------

/**
 * How many working surfaces the core's search tried (a slow figure tries many:
 * see docs/working-surfaces.md), each with its time and what came of it in
 * the row's tooltip; nothing without the debug data.
 */
function attemptsRow(attempts) {
  if (!attempts?.length) return [];
  const tr = el('tr');
  tr.id = 'attempts';
  tr.dataset.count = String(attempts.length);
  const words = attempts.length === 1 ? '1 surface tried' : `${attempts.length} surfaces tried`;
  tr.append(el('td', 'search'), el('td', words));
  tr.title = attempts.map((a) => `${a.surface}: ${a.ms.toFixed(0)} ms, ${a.outcome}`).join('\n');
  return [tr];
}

/** The summary's confidence row (nothing from a core that writes none). */
function confidenceRow(result) {
  const c = result.confidence?.skeleton;
  const tier = tierOf(c);
  if (!tier) return [];
  const dd = el('dd');
  dd.id = 'confidence';
  dd.dataset.tier = tier;
  dd.append(el('span', c.toFixed(2)), swatch(tier), el('span', tier));
  dd.title = 'How sure the extractor is of this skeleton, 0 to 1; below 0.5 it is doubtful';
  return [el('dt', 'confidence'), dd];
}

/**
 * The core's doubt warning as a banner over the view (a caution: the skeleton
 * is shown, it may be wrong) and first among the warnings; the joints' legend.
 */
function showDoubt(result) {
  // The warnings name the sides the core read; after a swap, the joints' sides.
  const warnings = sidesSwapped() ? result.warnings.map(swapSideWords) : result.warnings;
  const { doubt, others } = splitDoubt(warnings);
  $('doubt-text').textContent = doubt ?? '';
  $('doubt').hidden = !doubt;
  $('doubt-swap').hidden = !offersSwap(doubt);
  document.body.dataset.doubtful = String(Boolean(doubt));
  const items = others.map((w) => el('li', w));
  if (doubt) {
    const first = el('li', doubt);
    first.className = 'doubt';
    items.unshift(first);
  }
  $('warnings').replaceChildren(...items);
  showJointLegend(result.confidence?.joints);
}

/** Whether the joints shown have their sides swapped from the core's (the Swap button). */
const sidesSwapped = () => document.body.dataset.swapped === 'true';

/**
 * The skeleton file of `result` as the page shows it: with its sides swapped
 * when the joints are (lib/sides.js `swapFileSides`: the feature points, the
 * joints' confidences and the warnings' words go with the joints).
 */
function shownFile(result) {
  const file = JSON.parse(result.skeletonJson);
  return sidesSwapped() ? swapFileSides(file) : file;
}

/** What the joints' colours mean, with how many joints are in each tier. */
function showJointLegend(joints) {
  const counts = countTiers(joints);
  const legend = $('joint-legend');
  legend.hidden = !joints;
  if (!joints) return;
  legend.replaceChildren(el('span', 'joint confidence'), ...TIERS.map(({ key, words }) => {
    const row = el('span');
    row.className = 'tier';
    row.dataset.tier = key;
    row.dataset.count = String(counts[key]);
    row.append(swatch(key), el('span', `${words}: ${counts[key]}`));
    return row;
  }));
  legend.firstChild.className = 'title';
}

function swatch(tier) {
  const s = el('span');
  s.className = `swatch ${tier}`;
  return s;
}

function el(tag, text) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  return e;
}

function redrawProfile() {
  drawProfile($('profile'), app.lastResult?.debug, $('limb').value, readOptions().angleThresholdDeg);
}
$('limb').addEventListener('change', redrawProfile);
new ResizeObserver(redrawProfile).observe($('profile'));

// ---- files ------------------------------------------------------------------

/** Open the mesh among files dropped or picked together ([{ file, path }]); an OBJ takes the others in its folder (MTL, textures). */
async function openFiles(list) {
  if (list.length === 1) {
    await openFile(list[0].file);
    return;
  }
  const { mesh, companions } = meshAndCompanions(list);
  if (!mesh) {
    const names = list.map(({ path }) => path).slice(0, 3).join(', ');
    fail(names || 'the files', `no mesh among them (use ${ACCEPTED.join(', ')})`);
    return;
  }
  await openFile(mesh.file, extensionOf(mesh.file.name) === '.obj' ? companions : []);
}

async function openFile(file, companions = []) {
  hideMessage();
  const ext = extensionOf(file.name);
  if (!ACCEPTED.includes(ext)) {
    fail(file.name, `unsupported file type (use ${ACCEPTED.join(', ')})`);
    return;
  }
  if (file.size === 0) {
    fail(file.name, 'the file is empty');
    return;
  }
  if (file.size > MAX_FILE_BYTES) {
    const mb = (n) => `${Math.round(n / 1024 / 1024)} MB`;
    fail(file.name, `the file is too large (${mb(file.size)}; the limit is ${mb(MAX_FILE_BYTES)}): decimate it first`);
    return;
  }
  setState('working');
  showStage('reading');
  let source;
  try {
    const buffer = await file.arrayBuffer();
    if (ext === '.obj') {
      // The MTL and textures its names ask for (none given: each is a warning).
      const files = await readCompanions(companions);
      source = { name: file.name, type: 'obj', bytes: buffer, files };
    } else {
      const mesh = await readMeshFile(file.name, buffer);
      source = { name: file.name, type: 'arrays', ...mesh };
    }
  } catch (e) {
    hideBusy();
    fail(file.name, e.message);
    return;
  }
  await rig(source);
}

function fail(name, message) {
  app.lastError = message;
  document.body.dataset.error = message;
  setState('error');
  const still = app.lastResult ? ` The previous model (${app.source?.name}) is still shown.` : '';
  showMessage(`Could not rig ${name}: ${message}.${still}`);
}

$('file').addEventListener('change', () => {
  const list = [...$('file').files].map((file) => ({ file, path: file.webkitRelativePath || file.name }));
  $('file').value = '';
  if (list.length > 0) openFiles(list);
});

let dragDepth = 0;
window.addEventListener('dragenter', (e) => {
  e.preventDefault();
  dragDepth++;
  $('drop-hint').hidden = false;
});
window.addEventListener('dragleave', () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (dragDepth === 0) $('drop-hint').hidden = true;
});
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  $('drop-hint').hidden = true;
  const entries = droppedEntries(e.dataTransfer);
  entries().then(async (list) => {
    // One clip file (or a GLB holding animations) plays on the rig; anything
    // else (a mesh, or a mesh with its MTL and textures) is rigged.
    if (list.length === 1 && (await clips.takeDrop(list[0].file))) return;
    if (list.length > 0) openFiles(list);
  }, (error) => fail('the dropped files', `they cannot be read (${error?.message ?? error})`));
});

// ---- view toggles -------------------------------------------------------------

$('xray').addEventListener('change', (e) => viewer.setXray(e.target.checked));
viewer.setDistanceView($('distance').checked);
$('distance').addEventListener('change', (e) => viewer.setDistanceView(e.target.checked));
for (const box of document.querySelectorAll('[data-layer]')) {
  const apply = () => {
    viewer.setLayer(box.dataset.layer, box.checked);
    // The joints' legend goes with the joints.
    if (box.dataset.layer === 'skeleton') document.body.dataset.skeleton = box.checked ? 'on' : 'off';
  };
  apply();
  box.addEventListener('change', apply);
}

// ---- export -------------------------------------------------------------------

$('export-json').addEventListener('click', () => {
  if (!app.lastResult) return;
  let text = app.lastResult.skeletonJson;
  if (app.edited) {
    // Edited (or swapped) joints replace the extracted positions; the rest
    // of the file stays, its sides swapped with the joints'.
    const file = shownFile(app.lastResult);
    for (const joint of file.joints) {
      const j = app.lastResult.names.indexOf(joint.name);
      if (j >= 0) joint.position = Array.from(app.joints.subarray(3 * j, 3 * j + 3));
    }
    file.edited = true;
    text = JSON.stringify(file, null, 2);
  }
  download(text, `${baseName(app.source.name)}.skeleton.json`, 'application/json');
});

/**
 * The mesh of the current model as the worker binds it: OBJ bytes (UVs kept)
 * or arrays. `warned` sends empty files or looks where there are none, so the
 * worker binds through the calls that return the core's warnings (the same file).
 */
function bindSource({ warned = false } = {}) {
  if (app.source.type === 'obj') {
    return { bytes: app.source.bytes, files: app.source.files ?? (warned ? {} : undefined) };
  }
  return { positions: app.mesh.positions, indices: app.mesh.indices, looks: app.source.looks ?? (warned ? {} : undefined) };
}

/** Bind the current mesh to `joints` in the worker: `{ glb, warnings }` (see `bindSource`). */
async function bindRig(joints, bones, { warned = false } = {}) {
  const job = { type: 'bind', ...bindSource({ warned }), joints: Float32Array.from(joints), bones };
  const bound = await client.run(job, { onProgress: showStage });
  hideBusy();
  return bound;
}

/** Bind the current mesh to `joints` in the worker: the rigged GLB (Uint8Array). */
async function bindGlb(joints, bones) {
  return (await bindRig(joints, bones)).glb;
}

/** The VRM meta form's values; the avatar's name defaults to the file's. */
function vrmMetaOfForm(fileName) {
  const text = (id) => $(id).value.trim();
  return {
    name: text('vrm-name') || fileName,
    authors: text('vrm-authors') || 'unknown (rigged by isorig)',
    version: text('vrm-version'),
    copyrightInformation: text('vrm-copyright'),
    contactInformation: text('vrm-contact'),
    otherLicenseUrl: text('vrm-license'),
    avatarPermission: $('vrm-avatar').value,
    commercialUsage: $('vrm-commercial').value,
    creditNotation: $('vrm-credit').value,
    modification: $('vrm-modification').value,
    allowRedistribution: $('vrm-redistribution').checked,
  };
}

// The form shows only when a VRM is to be written.
const showVrmMeta = () => {
  $('vrm-meta').hidden = $('bones').value !== 'vrm';
};

// The VRM as the export would write it, in VRM's T-pose, with what the core
// said of bringing it there.
$('vrm-preview-button').addEventListener('click', async () => {
  if (!app.lastResult || !app.rigGlb) return;
  const notes = $('vrm-preview-notes');
  notes.replaceChildren();
  const canvas = $('vrm-preview');
  canvas.dataset.drawn = 'false';
  try {
    const { glb, warnings } = await bindRig(app.joints, 'vrm', { warned: true });
    canvas.hidden = false;
    await drawVrmPreview(canvas, glb);
    canvas.dataset.drawn = 'true';
    const said = (warnings ?? []).filter((w) => w.startsWith('VRM export'));
    for (const text of said.length ? said : ['VRM export: the arms and legs were brought to the T-pose; no limb turned far enough to fold its skin']) {
      const li = document.createElement('li');
      li.textContent = text;
      notes.append(li);
    }
  } catch (e) {
    hideBusy();
    if (e.name !== 'AbortError') showMessage(`Could not preview the VRM: ${e.message}`);
  }
});
$('bones').addEventListener('change', showVrmMeta);
showVrmMeta();

$('export-glb').addEventListener('click', async () => {
  if (!app.lastResult || !app.rigGlb) return;
  const bones = $('bones').value;
  try {
    const name = baseName(app.source.name);
    // The preview's GLB is already bound with canonical names; others are bound again.
    const bound = bones === 'canonical' ? app.rigGlb : await bindGlb(app.joints, bones);
    // The clip on the rig, if any, retargeted onto the file's joints and baked in.
    const glb = await clips.bakeInto(bound, app.rigGlb);
    // VRM names write a VRM 1.0 file (the core adds VRMC_vrm and places it in
    // metres, facing +Z); its meta is the user's, from the form.
    if (bones === 'vrm') {
      download(withVrmMeta(glb, vrmMetaOfForm(name)), `${name}.vrm`, 'model/gltf-binary');
    } else {
      download(glb, `${name}.glb`, 'model/gltf-binary');
    }
  } catch (e) {
    hideBusy();
    if (e.name !== 'AbortError') showMessage(`Could not export the GLB: ${e.message}`);
  }
});

// ---- pose preview -------------------------------------------------------------------

const sliders = new Map();
$('pose-sliders').replaceChildren(...SLIDERS.flatMap((dof) => {
  const input = Object.assign(document.createElement('input'), {
    type: 'range', min: dof.min, max: dof.max, step: 1, value: 0, id: `dof-${dof.id}`,
  });
  input.dataset.dof = dof.id;
  const label = el('label', dof.label);
  label.htmlFor = input.id;
  const output = el('output', '0°');
  input.addEventListener('input', () => {
    stopMotion();
    applySliders();
  });
  sliders.set(dof.id, { input, output });
  return [label, input, output];
}));

function sliderValues() {
  const values = {};
  for (const [id, { input, output }] of sliders) {
    values[id] = Number(input.value);
    output.textContent = `${input.value}°`;
  }
  return values;
}

/** Pose the rig from DOF values (degrees by DOF id, see pose.js). */
function poseFrom(values) {
  if (!app.frame) return;
  viewer.setPose(boneRotations(values, app.frame));
  document.body.dataset.posed = String(viewer.posed);
}

function applySliders() {
  poseFrom(sliderValues());
}

/** The built-in motions are clips (clips.js), with the timeline and export of any clip. */
function playMotion(name) {
  clips.select(name, { play: true });
}

function stopMotion() {
  clips.stop();
}

for (const button of document.querySelectorAll('[data-motion]')) {
  button.addEventListener('click', () => playMotion(button.dataset.motion));
}
$('motion-stop').addEventListener('click', () => {
  stopMotion();
  applySliders();
});
$('pose-reset').addEventListener('click', () => {
  stopMotion();
  for (const { input } of sliders.values()) input.value = 0;
  applySliders();
});

/** For tests and screenshots: stop any motion and show one moment of it (`t` in seconds), or DOF values. */
app.pose = {
  dofs: DOFS,
  motion(name, t) {
    stopMotion();
    poseFrom(MOTIONS[name](t));
  },
  set(values) {
    stopMotion();
    poseFrom(values);
  },
  reset() {
    $('pose-reset').click();
  },
};

// ---- weight view ----------------------------------------------------------------------

const BONE_WORDS = {
  pelvis: 'pelvis', spine: 'lower spine', chest: 'chest', neck: 'neck', head: 'head',
  shoulder_l: 'left upper arm', elbow_l: 'left forearm', wrist_l: 'left hand',
  shoulder_r: 'right upper arm', elbow_r: 'right forearm', wrist_r: 'right hand',
  hip_l: 'left thigh', knee_l: 'left shin', ankle_l: 'left foot',
  hip_r: 'right thigh', knee_r: 'right shin', ankle_r: 'right foot',
};

function fillWeightBones() {
  const keep = $('weight-bone').value || 'elbow_l';
  const owners = app.lastResult.names.filter((n) => n in BONE_WORDS && viewer.bones.has(n));
  $('weight-bone').replaceChildren(...owners.map((n) => {
    const o = el('option', `${n} (${BONE_WORDS[n]})`);
    o.value = n;
    return o;
  }));
  $('weight-bone').value = owners.includes(keep) ? keep : owners[0];
  updateWeights();
}

function updateWeights() {
  viewer.setWeightView($('weights').checked ? $('weight-bone').value : null);
}
$('weights').addEventListener('change', updateWeights);
$('weight-bone').addEventListener('change', updateWeights);

// A click (not a drag) on a joint chooses it for the weight view.
let down = null;
// While marking, a click is a mark (marks.js).
viewer.canvas.addEventListener('pointerdown', (e) => { down = marks.active ? null : { x: e.clientX, y: e.clientY }; });
viewer.canvas.addEventListener('pointerup', (e) => {
  if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 4 || editing()) return;
  const name = viewer.jointAt(e);
  if (name && [...$('weight-bone').options].some((o) => o.value === name)) {
    $('weight-bone').value = name;
    updateWeights();
  }
});

// ---- editing joints ---------------------------------------------------------------

function editing() {
  return $('edit-joints').checked && Boolean(app.rigGlb);
}

$('edit-joints').addEventListener('change', () => {
  document.body.dataset.edit = editing() ? 'on' : 'off';
  // Joints are edited in the bind pose.
  if (editing()) $('pose-reset').click();
});

// Drag a joint on the plane through it facing the camera. Capture on the
// container, so the orbit controls on the canvas never see the drag.
let drag = null;
viewer.container.addEventListener('pointerdown', (e) => {
  if (!editing() || e.button !== 0) return;
  const name = viewer.jointAt(e);
  if (!name) return;
  e.stopPropagation();
  const j = app.lastResult.names.indexOf(name);
  const start = new THREE.Vector3().fromArray(app.joints, 3 * j);
  const normal = viewer.camera.getWorldDirection(new THREE.Vector3());
  drag = { j, plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, start), pointer: e.pointerId };
  if (viewer.posed || clips.active) $('pose-reset').click();
}, { capture: true });

window.addEventListener('pointermove', (e) => {
  if (!drag || e.pointerId !== drag.pointer) return;
  const rect = viewer.canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
  viewer.raycaster.setFromCamera(ndc, viewer.camera);
  const point = viewer.raycaster.ray.intersectPlane(drag.plane, new THREE.Vector3());
  if (!point) return;
  viewer.moveJoint(drag.j, point);
  markEdited();
});

/** The joints shown are not the extraction's: the export writes them, the skin waits to be re-bound to them. */
function markEdited() {
  app.edited = true;
  $('rebind').disabled = false;
  document.body.dataset.edited = 'true';
}

window.addEventListener('pointerup', () => { drag = null; });

/** Recompute the skin weights for the edited joints (in the worker); preview and export then use them. */
async function rebind() {
  if (!app.rigGlb) return;
  $('rebind').disabled = true;
  try {
    const glb = await bindGlb(app.joints, 'canonical');
    await showRig(glb);
    document.body.dataset.rebinds = String(Number(document.body.dataset.rebinds ?? 0) + 1);
  } catch (e) {
    hideBusy();
    $('rebind').disabled = false;
    if (e.name !== 'AbortError') showMessage(`Could not re-bind the skin: ${e.message}`);
  }
}
$('rebind').addEventListener('click', rebind);

// Left and right the wrong way round (lib/sides.js): the joints (edited or
// not) change sides and the skin is bound to them as after editing.
$('swap-sides').addEventListener('click', () => {
  if (!app.rigGlb || client.busy || marks.active) return;
  viewer.placeJoints(swapSides(app.lastResult.names, app.joints), swapFeatureSides(viewer.featurePositions));
  viewer.swapJointConfidence();
  markEdited();
  document.body.dataset.swapped = String(!sidesSwapped());
  showDoubt(app.lastResult);
  rebind();
});

// The doubt banner's own swap, where the core says the sides may be swapped.
$('doubt-swap').addEventListener('click', () => $('swap-sides').click());

// ---- the demo mannequin ---------------------------------------------------------

const POSES = ['a', 't', 'arms_raised', 'bent', 'sitting', 'crouching', 'stride', 'hands_on_hips'];
$('pose').replaceChildren(...POSES.map((p) => {
  const o = el('option', p.replaceAll('_', ' '));
  o.value = p;
  return o;
}));
$('pose').value = DEFAULT_POSE;
$('pose').addEventListener('change', () => {
  rig({ name: `mannequin-${$('pose').value}`, type: 'mannequin', pose: $('pose').value });
});

rig({ name: `mannequin-${DEFAULT_POSE}`, type: 'mannequin', pose: DEFAULT_POSE });
