// The extraction worker: runs isorig-wasm off the main thread.
//
// In:  { id, type: 'mannequin', pose, cell, options }   (options: as extract_obj's, `ends` included)
//      { id, type: 'obj', bytes: ArrayBuffer, files?: { path: Uint8Array }, options }
//      { id, type: 'arrays', positions: Float32Array, indices: Uint32Array, looks?, options }
//      (looks: a glTF file's UVs and materials, loaders.js `looksOf`, kept in the GLB)
//      (obj: the mesh for display is the one the core read and welded, so a file
//       three.js would misread shows as it was rigged; haveMesh true leaves it out;
//       bind: 'canonical' | 'mixamo' | 'vrm' also binds the mesh to the extracted
//       joints and adds `glb`, the rigged GLB as a Uint8Array)
//      { id, type: 'bind', bytes: ArrayBuffer (OBJ) + files? | positions + indices, joints: Float32Array(66), bones }
//      (skin weights for the given joints, no extraction: an edited skeleton, or another naming;
//       `files`: the MTL and textures dropped with the OBJ, by path from its folder, kept in the GLB)
// Out: { id, type: 'progress', stage }
//      { id, type: 'result', result }   (lib/pack.js `pack`, plus `mesh` for display and `glb` when
//                                        bound, the binding's warnings added; bind: { glb, warnings };
//                                        typed arrays are transferred)
//      { id, type: 'error', message, fatal }  fatal: the module trapped; start a new worker.
import init, {
  bind_arrays_looks, bind_obj_files, extract_arrays, extract_obj, joint_names, mannequin, rig_arrays_with_joints, rig_with_joints,
} from './pkg/isorig_wasm.js';
import { pack, transferables } from './lib/pack.js';

const ready = init();

self.onmessage = async (event) => {
  const job = event.data;
  const progress = (stage) => self.postMessage({ id: job.id, type: 'progress', stage });
  try {
    await ready;
    if (job.type === 'bind') {
      progress('weights');
      const { glb, warnings } = bind(job, job.joints, job.bones);
      self.postMessage({ id: job.id, type: 'result', result: { glb, warnings } }, [glb.buffer]);
      return;
    }
    let mesh;
    let extraction;
    let arrays;
    if (job.type === 'mannequin') {
      progress('mannequin');
      const m = mannequin(job.pose, job.cell);
      mesh = { positions: m.positions, indices: m.indices };
      m.free();
      arrays = mesh;
      extraction = extract_arrays(mesh.positions, mesh.indices, job.options, progress);
    } else if (job.type === 'obj') {
      const bytes = new Uint8Array(job.bytes);
      extraction = extract_obj(bytes, job.options, progress);
      if (!job.haveMesh) {
        mesh = { positions: extraction.mesh_positions, indices: extraction.mesh_indices };
      }
    } else if (job.type === 'arrays') {
      arrays = job;
      extraction = extract_arrays(job.positions, job.indices, job.options, progress);
    } else {
      throw new Error(`unknown job type ${job.type}`);
    }
    const result = pack(extraction, joint_names());
    extraction.free();
    if (mesh) result.mesh = mesh;
    const transfer = transferables(result);
    if (job.bind) {
      progress('weights');
      const bound = bind(arrays ?? job, result.joints, job.bind);
      result.glb = bound.glb;
      result.warnings = [...(result.warnings ?? []), ...bound.warnings];
      transfer.push(result.glb.buffer);
    }
    self.postMessage({ id: job.id, type: 'result', result }, transfer);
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

/**
 * { glb (Uint8Array), warnings } of a mesh bound to `joints` (Float32Array(66)):
 * `source.bytes` (OBJ, read by the core, UVs kept; with `source.files` its materials
 * and textures too) or `source.positions` + `source.indices`.
 */
function bind(source, joints, bones) {
  if (source.bytes && source.files) {
    const bound = bind_obj_files(new Uint8Array(source.bytes), joints, bones, source.files);
    const out = { glb: bound.glb, warnings: bound.warnings };
    bound.free();
    return out;
  }
  if (source.looks) {
    const bound = bind_arrays_looks(source.positions, source.indices, joints, bones, source.looks);
    const out = { glb: bound.glb, warnings: bound.warnings };
    bound.free();
    return out;
  }
  if (source.bytes) return { glb: rig_with_joints(new Uint8Array(source.bytes), joints, bones), warnings: [] };
  return { glb: rig_arrays_with_joints(source.positions, source.indices, joints, bones), warnings: [] };
}
