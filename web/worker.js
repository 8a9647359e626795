// The extraction worker: runs isorig-wasm off the main thread.
//
// In:  { id, type: 'mannequin', pose, cell, options }
//      { id, type: 'obj', bytes: ArrayBuffer, options }
//      { id, type: 'arrays', positions: Float32Array, indices: Uint32Array, options }
//      (obj: haveMesh true skips parsing the file a second time for display)
// Out: { id, type: 'progress', stage }
//      { id, type: 'result', result }   (lib/pack.js `pack`, plus `mesh` for display; typed arrays are transferred)
//      { id, type: 'error', message, fatal }  fatal: the module trapped; start a new worker.
import init, { extract_arrays, extract_obj, joint_names, mannequin } from './pkg/isorig_wasm.js';
import { BufferAttribute, BufferGeometry } from 'three';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { mergeVertices } from 'three/addons/utils/BufferGeometryUtils.js';
import { pack, transferables } from './lib/pack.js';

const ready = init();

self.onmessage = async (event) => {
  const job = event.data;
  const progress = (stage) => self.postMessage({ id: job.id, type: 'progress', stage });
  try {
    await ready;
    let mesh;
    let extraction;
    if (job.type === 'mannequin') {
      progress('mannequin');
      const m = mannequin(job.pose, job.cell);
      mesh = { positions: m.positions, indices: m.indices };
      m.free();
      extraction = extract_arrays(mesh.positions, mesh.indices, job.options, progress);
    } else if (job.type === 'obj') {
      const bytes = new Uint8Array(job.bytes);
      extraction = extract_obj(bytes, job.options, progress);
      // The core read the file; read it again with three.js for display.
      if (!job.haveMesh) mesh = objMesh(bytes);
    } else if (job.type === 'arrays') {
      extraction = extract_arrays(job.positions, job.indices, job.options, progress);
    } else {
      throw new Error(`unknown job type ${job.type}`);
    }
    const result = pack(extraction, joint_names());
    extraction.free();
    if (mesh) result.mesh = mesh;
    self.postMessage({ id: job.id, type: 'result', result }, transferables(result));
  } catch (e) {
    // Errors from the core are Errors with its message; a trap is a RuntimeError
    // (the panic message went to the console) after which the module is unusable.
    const fatal = e instanceof WebAssembly.RuntimeError;
    const message = fatal
      ? `internal error in the extractor (${e.message}); please report it with the file`
      : String(e?.message ?? e);
    self.postMessage({ id: job.id, type: 'error', message, fatal });
  }
};

/** OBJ bytes to one indexed triangle mesh (all groups merged) for display. */
function objMesh(bytes) {
  const text = new TextDecoder().decode(bytes);
  const group = new OBJLoader().parse(text);
  const parts = [];
  group.traverse((o) => {
    if (o.isMesh) parts.push(o.geometry.getAttribute('position').array);
  });
  const total = parts.reduce((n, p) => n + p.length, 0);
  const positions = new Float32Array(total);
  let at = 0;
  for (const p of parts) {
    positions.set(p, at);
    at += p.length;
  }
  // OBJLoader un-indexes; weld back for smooth shading.
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(positions, 3));
  const welded = mergeVertices(geometry);
  const index = welded.getIndex();
  return {
    positions: welded.getAttribute('position').array,
    indices: Uint32Array.from(index.array),
  };
}
