// The isorig library: `extractSkeleton(input, { options, onProgress, signal })`.
// The extraction runs in a module worker (../worker.js, isorig-core as wasm);
// this module only prepares the input and shapes the result.
//
//   import { extractSkeleton } from 'isorig';
//   const { joints } = await extractSkeleton(await file.arrayBuffer(), { onProgress: console.log });
import { WorkerClient, abortError, workerStats } from './worker-client.js';
import { toPublicResult } from './pack.js';
import { endsOption } from './ends.js';

export { workerStats, WorkerClient };
export { STAGES, STAGE_WORDS } from './stages.js';

/** The 22 joint names, in the order the result lists them. */
export const JOINT_NAMES = Object.freeze([
  'pelvis', 'spine', 'chest', 'neck', 'head', 'head_top',
  'shoulder_l', 'elbow_l', 'wrist_l', 'hand_tip_l',
  'shoulder_r', 'elbow_r', 'wrist_r', 'hand_tip_r',
  'hip_l', 'knee_l', 'ankle_l', 'toe_tip_l',
  'hip_r', 'knee_r', 'ankle_r', 'toe_tip_r',
]);

/** Mesh formats a named File can be in (OBJ goes to the core's reader, the rest through three.js). */
const MESH_EXTENSIONS = ['.glb', '.gltf', '.ply', '.stl'];

let shared = null;

/**
 * Extract the skeleton of a human mesh.
 *
 * input: OBJ bytes (ArrayBuffer or a typed array / DataView over them), a Blob or
 *   File (OBJ; a File named .glb/.gltf/.ply/.stl is read with three.js), or
 *   `{ positions: Float32Array (xyz per vertex), indices: Uint32Array (3 per triangle) }`.
 * options: `method` ('isorig' | 'paper' | 'circularity' | 'perimeter'), `solver`
 *   ('unfolding' | 'dijkstra'), `levels`, `window`, `angleThresholdDeg`,
 *   `surface` ('auto' | 'proxy': always the solid rebuilt from voxels),
 *   `keepDebug` (default false here: true adds `result.debug`), `ends` (the head
 *   top, one hand tip, the other, one toe tip, the other, marked by a person for a
 *   figure whose ends come out wrong: five `[x, y, z]` in the input's frame, 15
 *   numbers, a Float32Array or `'x,y,z;x,y,z;…'`; each snaps to the nearest tip).
 * onProgress(stage): called with 'load', 'surface', 'geodesic', 'isolines', 'joints'.
 * signal: an AbortSignal; aborting terminates the worker and rejects with its
 *   reason (an AbortError DOMException by default).
 *
 * Resolves with `{ joints: [{ name, parent, position }], features, timings,
 * warnings, confidence, skeletonJson, debug? }` (see pack.js `toPublicResult`); rejects with
 * an Error carrying the core's message ("not a readable OBJ file: ...", "the
 * mesh does not look like a human ...").
 *
 * Calls share one worker and run one after another.
 */
export async function extractSkeleton(input, { options = {}, onProgress, signal } = {}) {
  if (signal?.aborted) throw abortError(signal);
  const job = await toJob(input, signal);
  if (signal?.aborted) throw abortError(signal);
  job.options = { keepDebug: false, ...options };
  if (options.ends !== undefined) job.options.ends = endsOption(options.ends);
  shared ??= new WorkerClient();
  const packed = await shared.run(job, { onProgress, signal });
  return toPublicResult(packed);
}

async function toJob(input, signal) {
  if (input instanceof ArrayBuffer) return { type: 'obj', bytes: input, haveMesh: true };
  if (ArrayBuffer.isView(input)) {
    const bytes = new Uint8Array(input.buffer, input.byteOffset, input.byteLength);
    return { type: 'obj', bytes, haveMesh: true };
  }
  if (typeof Blob !== 'undefined' && input instanceof Blob) {
    const buffer = await input.arrayBuffer();
    const name = typeof input.name === 'string' ? input.name : '';
    const ext = name.includes('.') ? name.slice(name.lastIndexOf('.')).toLowerCase() : '';
    if (MESH_EXTENSIONS.includes(ext)) {
      const { readMeshFile } = await import('../loaders.js');
      if (signal?.aborted) throw abortError(signal);
      const mesh = await readMeshFile(name, buffer);
      return { type: 'arrays', positions: mesh.positions, indices: mesh.indices };
    }
    return { type: 'obj', bytes: buffer, haveMesh: true };
  }
  if (input && typeof input === 'object' && 'positions' in input && 'indices' in input) {
    const positions = input.positions instanceof Float32Array ? input.positions : Float32Array.from(input.positions);
    const indices = input.indices instanceof Uint32Array ? input.indices : Uint32Array.from(input.indices);
    if (positions.length % 3 !== 0) throw new Error('positions must hold three numbers (x, y, z) per vertex');
    if (indices.length % 3 !== 0) throw new Error('indices must hold three vertex indices per triangle');
    return { type: 'arrays', positions, indices };
  }
  throw new TypeError('extractSkeleton: input must be OBJ bytes (ArrayBuffer or Uint8Array), a Blob/File, or { positions, indices }');
}
