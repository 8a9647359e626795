// Marking the ends: five clicks on the mesh (head top, a hand tip, the other,
// a toe tip, the other) that the page re-runs the extraction with (the core's
// `ends` option), for a figure whose head, hands or feet came out wrong. The
// marks are kept, drawn, for the source they were made on, until cleared.
import * as THREE from 'three';
import { CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { MARKS, formatEnds } from './lib/ends.js';
import { trianglesOf } from './loaders.js';

/** One colour for the marks, none of the overlays' (feature points yellow, red, blue; joints green, amber, red). */
const MARK_COLOUR = 0xff4fd8;
/** A press that moves further than this (pixels) is a drag (orbiting), not a click. */
const CLICK_SLOP = 4;

export class MarkMode {
  /** elements: { bar, text, hint, undo, cancel } of the prompt over the view. */
  constructor(viewer, elements) {
    this.viewer = viewer;
    this.ui = elements;
    this.active = false;
    /** The marks the runs of `source` use (five [x, y, z], the file's frame), or null. */
    this.applied = null;
    this.source = null;
    this.pending = [];
    this.group = new THREE.Group();
    this.group.name = 'marks';
    viewer.scene.add(this.group);
    this.geometry = new THREE.SphereGeometry(1, 16, 12);
    this.material = new THREE.MeshBasicMaterial({ color: MARK_COLOUR, depthTest: false });
    let down = null;
    viewer.canvas.addEventListener('pointerdown', (e) => { down = e.button === 0 ? { x: e.clientX, y: e.clientY } : null; });
    viewer.canvas.addEventListener('pointerup', (e) => {
      if (!this.active || !down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > CLICK_SLOP) return;
      this.pick(e);
    });
    window.addEventListener('keydown', (e) => {
      if (this.active && e.key === 'Escape') this.cancel();
    });
    elements.undo.addEventListener('click', () => this.undo());
    elements.cancel.addEventListener('click', () => this.cancel());
  }

  /**
   * Enter marking mode on the mesh shown, or on `mesh` ({ positions, indices },
   * a refused file's) drawn alone in place of the model until `release()`.
   * `onDone(points)` gets the five marks; `onCancel()` runs on Esc or Cancel.
   */
  start({ mesh, onDone, onCancel = () => {} }) {
    if (mesh) this.showAlone(mesh);
    this.target = this.alone ?? this.viewer.mesh;
    if (!this.target) return;
    this.callbacks = { onDone, onCancel };
    this.active = true;
    this.pending = [];
    this.ui.hint.textContent = '';
    document.body.dataset.marking = 'on';
    this.ui.bar.hidden = false;
    this.update();
  }

  /** A click on the mesh (the plain mesh in the bind pose, even under the rig) drops the next mark. */
  pick(event) {
    const rect = this.viewer.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(
      ((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1,
    );
    this.viewer.raycaster.setFromCamera(ndc, this.viewer.camera);
    const hit = this.viewer.raycaster.intersectObject(this.target, false)[0];
    this.ui.hint.textContent = hit ? '' : 'That was not on the mesh: click on it.';
    if (!hit) return;
    this.pending.push(hit.point.toArray());
    if (this.pending.length < MARKS.length) {
      this.update();
      return;
    }
    // The marks stay drawn while the extraction runs (the busy bar says so).
    this.leave();
    this.ui.bar.hidden = true;
    this.draw();
    this.callbacks.onDone(this.pending.slice());
  }

  undo() {
    this.pending.pop();
    this.ui.hint.textContent = '';
    this.update();
  }

  cancel() {
    if (!this.active) return;
    this.leave();
    this.pending = [];
    this.ui.bar.hidden = true;
    this.draw();
    this.callbacks.onCancel();
  }

  leave() {
    this.active = false;
    delete document.body.dataset.marking;
  }

  /** The run with the marks rigged `source`: its later runs use them too. */
  keep(source, points) {
    this.applied = points;
    this.source = source;
    this.settle();
  }

  /** The run with the marks failed (or was cancelled): the marks in use stay as they were. */
  revert() {
    this.settle();
  }

  clear() {
    this.applied = null;
    this.source = null;
    this.settle();
  }

  settle() {
    this.pending = [];
    this.ui.bar.hidden = true;
    this.draw();
  }

  update() {
    const n = this.pending.length;
    this.ui.text.textContent = `${MARKS[n].prompt} (${n + 1} of ${MARKS.length})`;
    this.ui.undo.disabled = n === 0;
    this.ui.bar.dataset.next = MARKS[n].role;
    this.ui.bar.dataset.count = String(n);
    this.draw();
  }

  /** The marks being made, or else those in use (on the model they were made on). */
  draw() {
    this.group.traverse((o) => { if (o.isCSS2DObject) o.element.remove(); });
    this.group.clear();
    const points = this.active || this.pending.length ? this.pending : (this.applied ?? []);
    const mesh = this.alone ?? this.viewer.mesh;
    const radius = 0.02 * (mesh?.geometry.boundingSphere?.radius ?? 1);
    points.forEach((p, i) => {
      const { role } = MARKS[i];
      const marker = new THREE.Mesh(this.geometry, this.material);
      marker.position.fromArray(p);
      marker.scale.setScalar(radius);
      marker.renderOrder = 6;
      const label = document.createElement('div');
      label.className = 'mark-label';
      label.dataset.role = role;
      label.textContent = `${i + 1} ${role}`;
      const tag = new CSS2DObject(label);
      // Below the mark: the core's feature labels sit above the ends.
      tag.position.set(0, -2.6, 0);
      marker.add(tag);
      this.group.add(marker);
    });
    this.viewer.requestRender();
  }

  /** Draw a mesh alone (the model and its overlays hidden) to be marked. */
  showAlone({ positions, indices }) {
    this.release();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(indices, 1));
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
    this.alone = new THREE.Mesh(geometry, this.viewer.material);
    this.alone.name = 'mesh to mark';
    this.viewer.scene.add(this.alone);
    this.viewer.model.visible = false;
    this.viewer.overlays.visible = false;
    document.body.dataset.markingAlone = 'on';
    this.viewer.frame(geometry.boundingSphere);
  }

  /** Remove the mesh drawn alone, if any: the model and its overlays show again. */
  release() {
    if (!this.alone) return;
    this.alone.removeFromParent();
    this.alone.geometry.dispose();
    this.alone = null;
    this.viewer.overlays.visible = true;
    this.viewer.updateView();
    delete document.body.dataset.markingAlone;
    this.draw();
  }
}

/** A refusal that marks may answer: no human's ends found, in a mesh the page can draw. */
export function markable(source, message, shown) {
  if (!message.includes('does not look like a human')) return false;
  return source === shown || source.type === 'arrays' || source.type === 'obj';
}

/**
 * The largest refused OBJ read a second time, by three.js, to be drawn for
 * marking: its OBJLoader took 4.4 s and 190 MB for a 34 MB file (318k
 * vertices, Node 20, 2026-12-20), growing with the file, so a file at the
 * core's 512 MB limit would take a minute and some 3 GB.
 */
const MAX_OBJ_TO_DRAW = 64 * 1024 * 1024;

/** A refused file's mesh, to draw and mark: its arrays, or its OBJ text read by three.js. */
function meshToMark(source) {
  if (source.type === 'arrays') return { positions: source.positions, indices: source.indices };
  if (source.bytes.byteLength > MAX_OBJ_TO_DRAW) {
    const mb = (n) => `${Math.round(n / 1024 / 1024)} MB`;
    throw new Error(`the OBJ is too large to be read a second time for drawing (${mb(source.bytes.byteLength)}; up to ${mb(MAX_OBJ_TO_DRAW)}): give the ends with the command line's --ends`);
  }
  const mesh = trianglesOf(new OBJLoader().parse(new TextDecoder().decode(source.bytes)));
  if (mesh.indices.length === 0) throw new Error('three.js finds no triangles in it');
  return mesh;
}

/**
 * The page's buttons for marking (the panel's, the doubt banner's, the error
 * message's) and its line on the marks in use. `page`: { app, busy(), rig(source,
 * { keepMesh, ends }) → rigged?, showMessage, hideMessage, beforeMarking() }.
 * Returns { show() }: the panel after a run.
 */
export function markingPanel(marks, page) {
  const $ = (id) => document.getElementById(id);
  const { app } = page;

  // On the model shown (its skeleton doubtful or wrong), or on `refused`, a file
  // the core refused, drawn alone in place of the model until it rigs; the
  // previous model comes back if it does not.
  function start(refused = null) {
    if (page.busy() || marks.active) return;
    page.beforeMarking();
    if (!refused || refused === app.source) {
      if (!app.lastResult) return;
      page.hideMessage();
      marks.start({ onDone: (points) => page.rig(app.source, { keepMesh: true, ends: points }) });
      return;
    }
    let mesh;
    try {
      mesh = meshToMark(refused);
    } catch (e) {
      page.showMessage(`Could not draw ${refused.name} to mark it: ${e.message}.`);
      return;
    }
    const refusal = $('message-text').textContent;
    page.hideMessage();
    const back = () => {
      marks.release();
      if (app.lastResult) marks.viewer.orient(app.lastResult);
    };
    marks.start({
      mesh,
      onDone: async (points) => {
        if (await page.rig(refused, { ends: points })) marks.release();
        else back();
      },
      onCancel: () => {
        back();
        app.refused = refused;
        page.showMessage(refusal, 'error', { mark: true });
      },
    });
  }

  $('mark-ends').addEventListener('click', () => start());
  $('doubt-mark').addEventListener('click', () => start());
  $('message-mark').addEventListener('click', () => start(app.refused));
  $('clear-marks').addEventListener('click', () => {
    if (app.source && !page.busy()) page.rig(app.source, { keepMesh: true, ends: null });
  });

  return {
    show() {
      $('marks-panel').hidden = false;
      const on = Boolean(marks.applied) && marks.source === app.source;
      $('clear-marks').hidden = !on;
      $('marks-state').textContent = on ? 'The skeleton follows your five marks; re-runs keep them until cleared.' : '';
      $('marks-state').title = on ? `the same on the command line: isorig extract --ends "${formatEnds(marks.applied)}"` : '';
      document.body.dataset.marks = on ? 'on' : 'off';
    },
  };
}
