// The page: opens with the procedural mannequin rigged, takes dropped or picked
// files, runs the extraction in a worker and shows the result.
import { Viewer } from './viewer.js';
import { drawProfile } from './plot.js';
import { baseName, download, exportGlb } from './export.js';
import { ACCEPTED, extensionOf, readMeshFile } from './loaders.js';
import { WorkerClient, workerStats } from './lib/worker-client.js';
import { STAGES, STAGE_WORDS } from './lib/stages.js';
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
};
window.isorig = app;

// ---- the worker --------------------------------------------------------------

const client = new WorkerClient();

/** Run one job in the worker; a job still running is cancelled first (it rejects with an AbortError). */
function runJob(job) {
  client.cancel();
  return client.run(job, { onProgress: showStage });
}

// ---- status -------------------------------------------------------------------

function setState(state) {
  document.body.dataset.state = state;
}

function showStage(stage) {
  $('busy').hidden = false;
  $('busy-label').textContent = `${STAGE_WORDS[stage] ?? stage}…`;
  $('busy-bar').value = Math.max(0, STAGES.indexOf(stage)) + (STAGES.includes(stage) ? 0.5 : 0);
  $('busy').dataset.stage = stage;
}

function hideBusy() {
  $('busy').hidden = true;
}

function showMessage(text, kind = 'error') {
  $('message-text').textContent = text;
  $('message').className = kind;
  $('message').hidden = false;
}

function hideMessage() {
  $('message').hidden = true;
}

$('message-close').addEventListener('click', hideMessage);
$('cancel').addEventListener('click', () => client.cancel());

// ---- parameters -------------------------------------------------------------

function readOptions() {
  const form = new FormData($('params'));
  return {
    method: form.get('method'),
    solver: form.get('solver'),
    levels: Number(form.get('levels')),
    window: Number(form.get('window')),
    angleThresholdDeg: Number(form.get('angleThresholdDeg')),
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
async function rig(source, { keepMesh = false } = {}) {
  hideMessage();
  setState('working');
  showStage(source.type === 'mannequin' ? 'mannequin' : 'load');
  const options = readOptions();
  const job = { type: source.type, options };
  if (source.type === 'mannequin') Object.assign(job, { pose: source.pose, cell: 0.02 });
  if (source.type === 'obj') Object.assign(job, { bytes: source.bytes, haveMesh: keepMesh });
  if (source.type === 'arrays') Object.assign(job, { positions: source.positions, indices: source.indices });
  // A re-run of the mannequin uses the mesh already shown.
  if (keepMesh && source.type === 'mannequin' && app.mesh) {
    Object.assign(job, { type: 'arrays', positions: app.mesh.positions, indices: app.mesh.indices });
  }
  const started = performance.now();
  let result;
  try {
    result = await runJob(job);
  } catch (e) {
    if (e.name === 'AbortError') {
      if (!client.busy) {
        hideBusy();
        setState(app.lastResult ? 'ready' : 'error');
      }
      return;
    }
    hideBusy();
    app.lastError = e.message;
    setState('error');
    document.body.dataset.error = e.message;
    const what = source.name ? `${source.name}: ` : '';
    const still = app.lastResult ? ` The previous model (${app.source?.name}) is still shown.` : '';
    showMessage(`Could not rig ${what}${e.message}.${still}`);
    return;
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
  delete document.body.dataset.error;
  viewer.setResult(result, { frame: Boolean(result.mesh) || !keepMesh });
  showResult(result, source);
  setState('ready');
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
  $('summary').replaceChildren(...summary.flatMap(([k, v]) => [el('dt', k), el('dd', v)]));
  const rows = [...STAGES, 'total']
    .filter((s) => result.timings[s] !== undefined)
    .map((s) => {
      const tr = el('tr');
      tr.append(el('td', s), el('td', `${result.timings[s].toFixed(0)} ms`));
      return tr;
    });
  $('timings').replaceChildren(...rows);
  $('warnings').replaceChildren(...result.warnings.map((w) => el('li', w)));
  $('export-json').disabled = false;
  $('export-glb').disabled = false;
  redrawProfile();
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

async function openFile(file) {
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
      source = { name: file.name, type: 'obj', bytes: buffer };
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
  const file = $('file').files[0];
  $('file').value = '';
  if (file) openFile(file);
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
  const file = e.dataTransfer?.files?.[0];
  if (file) openFile(file);
});

// ---- view toggles -------------------------------------------------------------

$('xray').addEventListener('change', (e) => viewer.setXray(e.target.checked));
viewer.setDistanceView($('distance').checked);
$('distance').addEventListener('change', (e) => viewer.setDistanceView(e.target.checked));
for (const box of document.querySelectorAll('[data-layer]')) {
  viewer.setLayer(box.dataset.layer, box.checked);
  box.addEventListener('change', () => viewer.setLayer(box.dataset.layer, box.checked));
}

// ---- export -------------------------------------------------------------------

$('export-json').addEventListener('click', () => {
  if (!app.lastResult) return;
  download(app.lastResult.skeletonJson, `${baseName(app.source.name)}.skeleton.json`, 'application/json');
});

$('export-glb').addEventListener('click', async () => {
  if (!app.lastResult || !viewer.mesh) return;
  try {
    const name = baseName(app.source.name);
    const glb = await exportGlb(viewer.mesh, app.lastResult, name);
    download(glb, `${name}.glb`, 'model/gltf-binary');
  } catch (e) {
    showMessage(`Could not export the GLB: ${e.message}`);
  }
});

// ---- the demo mannequin ---------------------------------------------------------

const POSES = ['a', 't', 'arms_raised', 'bent', 'sitting', 'crouching', 'stride'];
$('pose').replaceChildren(...POSES.map((p) => {
  const o = el('option', p.replace('_', ' '));
  o.value = p;
  return o;
}));
$('pose').value = DEFAULT_POSE;
$('pose').addEventListener('change', () => {
  rig({ name: `mannequin-${$('pose').value}`, type: 'mannequin', pose: $('pose').value });
});

rig({ name: `mannequin-${DEFAULT_POSE}`, type: 'mannequin', pose: DEFAULT_POSE });
