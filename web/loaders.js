// Non-OBJ inputs (glTF/GLB, PLY, STL) through three.js loaders: all their
// triangles, in world space, as one indexed mesh for `extract_arrays`.
// OBJ goes to the core's own reader in the worker instead.
import * as THREE from 'three';
import { mergeVertices } from 'three/addons/utils/BufferGeometryUtils.js';

export const ACCEPTED = ['.obj', '.glb', '.gltf', '.ply', '.stl'];

export function extensionOf(fileName) {
  const dot = fileName.lastIndexOf('.');
  return dot >= 0 ? fileName.slice(dot).toLowerCase() : '';
}

/** Triangles of a three.js object tree as { positions, indices }. */
export function trianglesOf(object) {
  object.updateMatrixWorld(true);
  const positions = [];
  const indices = [];
  const v = new THREE.Vector3();
  object.traverse((o) => {
    if (!o.isMesh || !o.geometry?.getAttribute('position')) return;
    if (o.isPoints || o.isLine) return;
    const attribute = o.geometry.getAttribute('position');
    const base = positions.length / 3;
    for (let i = 0; i < attribute.count; i++) {
      v.fromBufferAttribute(attribute, i).applyMatrix4(o.matrixWorld);
      positions.push(v.x, v.y, v.z);
    }
    const index = o.geometry.getIndex();
    const count = index ? index.count : attribute.count;
    for (let i = 0; i + 2 < count; i += 3) {
      for (let k = 0; k < 3; k++) indices.push(base + (index ? index.getX(i + k) : i + k));
    }
  });
  return { positions: new Float32Array(positions), indices: new Uint32Array(indices) };
}

/** Read a glTF/GLB, PLY or STL file. Throws an Error with a message for the person. */
export async function readMeshFile(fileName, buffer) {
  const ext = extensionOf(fileName);
  let object;
  if (ext === '.glb' || ext === '.gltf') {
    const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
    try {
      const gltf = await new GLTFLoader().parseAsync(buffer, '');
      object = gltf.scene;
    } catch (e) {
      throw new Error(`not a readable glTF file: ${e.message ?? e}`);
    }
  } else if (ext === '.ply') {
    const { PLYLoader } = await import('three/addons/loaders/PLYLoader.js');
    object = new THREE.Mesh(welded(parseOrExplain(() => new PLYLoader().parse(buffer), 'PLY')));
  } else if (ext === '.stl') {
    const { STLLoader } = await import('three/addons/loaders/STLLoader.js');
    object = new THREE.Mesh(welded(parseOrExplain(() => new STLLoader().parse(buffer), 'STL')));
  } else {
    throw new Error(`unsupported file type '${ext || fileName}' (use ${ACCEPTED.join(', ')})`);
  }
  const mesh = trianglesOf(object);
  if (mesh.indices.length === 0) throw new Error(`the ${ext.slice(1).toUpperCase()} file has no triangles`);
  return mesh;
}

/** STL (and some PLY) repeat each vertex per triangle: weld them for smooth shading. */
function welded(geometry) {
  if (geometry.getIndex()) return geometry;
  const positions = new THREE.BufferGeometry();
  positions.setAttribute('position', geometry.getAttribute('position'));
  return mergeVertices(positions);
}

function parseOrExplain(parse, what) {
  try {
    return parse();
  } catch (e) {
    throw new Error(`not a readable ${what} file: ${e.message ?? e}`);
  }
}
