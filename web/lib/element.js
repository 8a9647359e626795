// <isorig-viewer>: the viewer as a custom element, to embed anywhere.
//
//   <script type="module" src="…/lib/isorig-viewer.js"></script>
//   <isorig-viewer src="model.obj" method="isorig" xray></isorig-viewer>
//
// Attributes: src (an OBJ, or .glb/.gltf/.ply/.stl, fetched; without it the
// procedural mannequin), pose (the mannequin's pose, default a), method
// (isorig | paper | circularity | perimeter), xray (boolean: skeleton seen
// through the surface), view (surface | distance: coloured by geodesic distance
// from the head), ends (the head top, hand tips and toe tips marked for a figure
// whose ends come out wrong, as the CLI's --ends: "x,y,z;x,y,z;x,y,z;x,y,z;x,y,z"
// in the file's frame). Property `.result`: the last result (as extractSkeleton's),
// or null. Events (bubbling, composed): isorig-progress (detail: stage name),
// isorig-skeleton (detail: the result), isorig-error (detail: message).
//
// Each element owns its worker and its WebGL renderer, both released in
// disconnectedCallback (and made again if the element is put back). The view
// follows the element's box (ResizeObserver), draws only when something
// changes, and comes back after a WebGL context loss.
import { Viewer } from '../viewer.js';
import { WorkerClient } from './worker-client.js';
import { toPublicResult } from './pack.js';
import { STAGES, progressOfRun } from './stages.js';
import { ACCEPTED, extensionOf, readMeshFile } from '../loaders.js';
import { parseEnds } from './ends.js';

const STYLE = `
:host {
  display: block; position: relative; overflow: hidden; width: 360px; height: 420px;
  background: #1d2127; color: #e6e9ee; font: 13px/1.4 system-ui, -apple-system, 'Segoe UI', sans-serif;
  contain: content;
}
:host([hidden]) { display: none; }
[hidden] { display: none !important; }
.viewport { position: absolute; inset: 0; }
.viewport canvas { display: block; width: 100%; height: 100%; touch-action: none; }
.labels { position: absolute; inset: 0; pointer-events: none; }
.feature-label { font-size: 11px; padding: 1px 4px; border-radius: 3px; background: #000a; color: #ffd400; white-space: nowrap; }
.tooltip { position: absolute; pointer-events: none; padding: 3px 7px; border-radius: 4px; background: #000d; color: #fff; font-size: 12px; white-space: nowrap; }
.distance-legend { position: absolute; right: 8px; bottom: 8px; display: grid; gap: 2px; justify-items: end;
  padding: 4px 7px; border-radius: 4px; background: #000a; font-size: 11px; pointer-events: none; }
.distance-legend .bar { width: 110px; height: 8px; border-radius: 2px;
  background: linear-gradient(90deg, #440154, #472d7b, #3b528b, #2c728e, #21918c, #28ae80, #5ec962, #addc30, #fde725); }
.distance-legend .ends { color: #9aa4b2; font-variant-numeric: tabular-nums; }
.status { position: absolute; left: 8px; right: 8px; bottom: 8px; padding: 6px 9px; border-radius: 5px;
  background: #000b; pointer-events: none; }
.status progress { display: block; width: 100%; margin-top: 4px; height: 6px; }
.status.error { top: 8px; bottom: auto; background: #3b1f23; border: 1px solid #ff6b6b; color: #ffd9d9; pointer-events: auto; }
`;

const METHODS = ['isorig', 'paper', 'circularity', 'perimeter'];

export class IsorigViewer extends HTMLElement {
  static observedAttributes = ['src', 'pose', 'method', 'xray', 'view', 'ends'];

  #viewport;
  #status;
  #statusText;
  #statusBar;
  #viewer = null;
  #client = null;
  #listeners = null;
  #fetching = null;
  #result = null;
  #run = 0;
  #scheduled = false;

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent = STYLE;
    this.#viewport = document.createElement('div');
    this.#viewport.className = 'viewport';
    this.#viewport.part = 'viewport';
    this.#status = document.createElement('div');
    this.#status.className = 'status';
    this.#status.part = 'status';
    this.#status.setAttribute('role', 'status');
    this.#status.hidden = true;
    this.#statusText = document.createElement('div');
    this.#statusBar = document.createElement('progress');
    this.#statusBar.max = STAGES.length;
    this.#status.append(this.#statusText, this.#statusBar);
    root.append(style, this.#viewport, this.#status);
  }

  /** The last result (see extractSkeleton), or null before the first one or after an error. */
  get result() {
    return this.#result;
  }

  /** The Viewer while connected (for tests and advanced use), else null. */
  get viewer() {
    return this.#viewer;
  }

  get src() {
    return this.getAttribute('src') ?? '';
  }

  set src(value) {
    if (value) this.setAttribute('src', value);
    else this.removeAttribute('src');
  }

  get method() {
    return this.getAttribute('method') ?? 'isorig';
  }

  set method(value) {
    this.setAttribute('method', value);
  }

  get xray() {
    return this.hasAttribute('xray');
  }

  set xray(on) {
    this.toggleAttribute('xray', Boolean(on));
  }

  connectedCallback() {
    this.#listeners = new AbortController();
    this.#viewer = new Viewer(this.#viewport);
    this.#viewer.setXray(this.xray);
    this.#viewer.setDistanceView(this.getAttribute('view') === 'distance');
    for (const layer of ['centrelines', 'headIsolines', 'limbIsolines']) this.#viewer.setLayer(layer, false);
    this.#client = new WorkerClient();
    const { signal } = this.#listeners;
    const canvas = this.#viewer.canvas;
    canvas.addEventListener('webglcontextlost', () => {
      this.dataset.context = 'lost';
      this.#show('The 3D view was lost; waiting for the browser to give it back…');
    }, { signal });
    canvas.addEventListener('webglcontextrestored', () => {
      this.dataset.context = 'restored';
      if (this.dataset.state !== 'working') this.#status.hidden = true;
    }, { signal });
    this.#schedule();
  }

  disconnectedCallback() {
    this.#run += 1; // whatever was on its way is dropped
    this.#listeners?.abort();
    this.#fetching?.abort();
    this.#client?.dispose();
    this.#viewer?.dispose();
    this.#listeners = this.#fetching = this.#client = this.#viewer = null;
    this.dataset.state = 'disconnected';
  }

  attributeChangedCallback(name, before, value) {
    if (!this.#viewer || before === value) return;
    if (name === 'xray') this.#viewer.setXray(value !== null);
    else if (name === 'view') this.#viewer.setDistanceView(value === 'distance');
    else this.#schedule();
  }

  /** Attribute changes in one task make one extraction. */
  #schedule() {
    if (this.#scheduled) return;
    this.#scheduled = true;
    queueMicrotask(() => {
      this.#scheduled = false;
      if (this.#viewer) this.#load();
    });
  }

  async #load() {
    const run = ++this.#run;
    this.#client.cancel();
    this.#fetching?.abort();
    this.dataset.state = 'working';
    const src = this.getAttribute('src');
    const method = this.getAttribute('method');
    try {
      if (method && !METHODS.includes(method)) {
        throw new Error(`unknown method '${method}' (one of ${METHODS.join(', ')})`);
      }
      const options = { keepDebug: true, ...(method ? { method } : {}) };
      const ends = this.getAttribute('ends');
      if (ends) options.ends = parseEnds(ends);
      let job;
      if (!src) {
        this.#progress('mannequin');
        job = { type: 'mannequin', pose: this.getAttribute('pose') || 'a', cell: 0.02 };
      } else {
        this.#progress('fetch');
        job = await this.#fetchJob(src);
        if (run !== this.#run) return;
      }
      const progress = progressOfRun();
      const packed = await this.#client.run({ ...job, options }, {
        onProgress: (stage) => this.#progress(stage, progress(stage)),
      });
      if (run !== this.#run) return;
      const mesh = packed.mesh ?? { positions: job.positions, indices: job.indices };
      this.#viewer.setMesh(mesh.positions, mesh.indices);
      this.#viewer.setResult(packed);
      this.#result = toPublicResult(packed);
      this.#status.hidden = true;
      this.dataset.state = 'ready';
      this.#emit('isorig-skeleton', this.#result);
    } catch (e) {
      if (run !== this.#run || e?.name === 'AbortError') return;
      const message = String(e?.message ?? e);
      this.#result = null;
      this.dataset.state = 'error';
      this.#show(`Could not rig ${src ? baseOf(src) : 'the mannequin'}: ${message}`, 'error');
      this.#emit('isorig-error', message);
    }
  }

  async #fetchJob(src) {
    const url = new URL(src, document.baseURI);
    const ext = extensionOf(url.pathname) || '.obj';
    if (!ACCEPTED.includes(ext)) throw new Error(`unsupported file type '${ext}' (use ${ACCEPTED.join(', ')})`);
    this.#fetching = new AbortController();
    let response;
    try {
      response = await fetch(url, { signal: this.#fetching.signal });
    } catch (e) {
      if (e?.name === 'AbortError') throw e;
      throw new Error(`could not fetch it (${e?.message ?? e})`);
    }
    if (!response.ok) throw new Error(`could not fetch it (HTTP ${response.status})`);
    if ((response.headers.get('content-type') ?? '').includes('text/html')) {
      throw new Error('the server sent a web page, not a model (is the address right?)');
    }
    const buffer = await response.arrayBuffer();
    if (buffer.byteLength === 0) throw new Error('the file is empty');
    if (ext === '.obj') return { type: 'obj', bytes: buffer, haveMesh: false };
    this.#progress('reading');
    const mesh = await readMeshFile(url.pathname, buffer);
    return { type: 'arrays', positions: mesh.positions, indices: mesh.indices };
  }

  #progress(stage, { words, at } = progressOfRun()(stage)) {
    this.#statusBar.value = at;
    this.#show(`${words}…`, 'busy');
    this.#emit('isorig-progress', stage);
  }

  #show(text, kind = 'busy') {
    this.#statusText.textContent = text;
    this.#status.className = `status ${kind}`;
    this.#statusBar.hidden = kind !== 'busy';
    this.#status.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    this.#status.hidden = false;
  }

  #emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail, bubbles: true, composed: true }));
  }
}

function baseOf(src) {
  return src.split(/[?#]/)[0].split('/').pop() || src;
}

if (!customElements.get('isorig-viewer')) customElements.define('isorig-viewer', IsorigViewer);
