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

/** The meshes of a three.js object tree whose triangles are read, in order. */
function meshesOf(object) {
  const meshes = [];
  object.traverse((o) => {
    if (!o.isMesh || !o.geometry?.getAttribute('position')) return;
    if (o.isPoints || o.isLine) return;
    meshes.push(o);
  });
  return meshes;
}

/** Triangles of a three.js object tree as { positions, indices }. */
export function trianglesOf(object) {
  object.updateMatrixWorld(true);
  const positions = [];
  const indices = [];
  const v = new THREE.Vector3();
  meshesOf(object).forEach((o) => {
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
  let gltf;
  if (ext === '.glb' || ext === '.gltf') {
    const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
    try {
      gltf = await new GLTFLoader().parseAsync(buffer, '');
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
  if (gltf) mesh.looks = await looksOf(gltf, object);
  return mesh;
}

/**
 * A glTF file's looks over the triangles of `trianglesOf(object)`, for the core
 * (isorig-wasm `bind_arrays_looks`): texture coordinates (v up, as OBJ has them),
 * each triangle's material, and the materials (base colour; the base colour
 * texture's bytes as stored in the file, not decoded). Undefined without materials.
 */
async function looksOf(gltf, object) {
  const json = gltf.parser.json;
  if (!json.materials?.length) return undefined;
  const uvs = [];
  const triangleMaterials = [];
  const ours = new Map();
  let anyUv = false;
  for (const o of meshesOf(object)) {
    const uv = o.geometry.getAttribute('uv');
    const count = o.geometry.getAttribute('position').count;
    anyUv ||= Boolean(uv);
    for (let i = 0; i < count; i++) uvs.push(uv ? uv.getX(i) : 0, uv ? 1 - uv.getY(i) : 0);
    const at = gltf.parser.associations.get(o);
    const index = at ? json.meshes[at.meshes]?.primitives[at.primitives]?.material : undefined;
    if (index !== undefined && !ours.has(index)) ours.set(index, ours.size);
    const material = index === undefined ? 0xffffffff : ours.get(index);
    const triangles = Math.floor((o.geometry.getIndex()?.count ?? count) / 3);
    for (let t = 0; t < triangles; t++) triangleMaterials.push(material);
  }
  const materials = [];
  for (const index of ours.keys()) materials.push(await givenMaterial(gltf.parser, index));
  return {
    uvs: anyUv ? new Float32Array(uvs) : undefined,
    triangleMaterials: new Uint32Array(triangleMaterials),
    materials,
  };
}

async function givenMaterial(parser, index) {
  const m = parser.json.materials[index] ?? {};
  const pbr = m.pbrMetallicRoughness ?? {};
  const colour = [...(pbr.baseColorFactor ?? [1, 1, 1, 1])];
  // Cut-out (MASK) and opaque materials are written opaque.
  if (m.alphaMode !== 'BLEND') colour[3] = 1;
  const out = { name: m.name || `material ${index}`, colour };
  const info = pbr.baseColorTexture;
  if (!info) return out;
  const image = parser.json.images?.[parser.json.textures?.[info.index]?.source];
  try {
    if ((info.texCoord ?? 0) !== 0) out.imageError = 'uses a second set of texture coordinates';
    else if (!image) out.imageError = 'is in a format only an extension names (WebP, KTX2)';
    else if (image.bufferView !== undefined) out.image = new Uint8Array(await parser.getDependency('bufferView', image.bufferView));
    else if (image.uri?.startsWith('data:')) out.image = new Uint8Array(await (await fetch(image.uri)).arrayBuffer());
    else out.imageError = `is a file of its own ('${image.uri}'), not given with the glTF`;
  } catch (e) {
    out.imageError = `cannot be read (${e.message ?? e})`;
  }
  return out;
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

// ---- files dropped together: an OBJ with its MTL and textures ------------------

/** Files read beside an OBJ (its MTL, textures): each at most this, all together at most 4×. */
const MAX_COMPANION_BYTES = 128 * 1024 * 1024;
/** Files looked at in a dropped folder, so a drop of a whole disk stops. */
const MAX_DROPPED_FILES = 2000;

/**
 * The files of a drop, folders walked, each as { file, path } (path with `/`,
 * from the dropped folder's parent). Call it inside the drop event: the
 * browser lets the entries be read only then (the files are read later).
 */
export function droppedEntries(dataTransfer) {
  const items = [...(dataTransfer?.items ?? [])].filter((i) => i.kind === 'file');
  const entries = items.map((i) => i.webkitGetAsEntry?.() ?? null);
  const files = [...(dataTransfer?.files ?? [])];
  return async () => {
    if (entries.length === 0 || entries.some((e) => !e)) {
      return files.map((file) => ({ file, path: file.webkitRelativePath || file.name }));
    }
    const out = [];
    for (const entry of entries) await walk(entry, '', out);
    return out;
  };
}

async function walk(entry, prefix, out) {
  if (out.length >= MAX_DROPPED_FILES) return;
  const path = prefix + entry.name;
  if (entry.isFile) {
    const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
    out.push({ file, path });
  } else if (entry.isDirectory) {
    const reader = entry.createReader();
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (batch.length === 0) break;
      for (const child of batch) await walk(child, `${path}/`, out);
    }
  }
}

/**
 * Among files dropped or picked together ([{ file, path }]), the mesh to rig
 * (the first OBJ nearest the top, else the first other mesh) and the files
 * in its folder or below it, keyed by their path from that folder, which is
 * what the core asks for by the names in the OBJ and its MTL.
 */
export function meshAndCompanions(list) {
  const depth = (p) => p.split('/').length;
  const meshes = list
    .filter(({ path }) => ACCEPTED.includes(extensionOf(path)))
    .sort((a, b) => depth(a.path) - depth(b.path) || a.path.localeCompare(b.path));
  const mesh = meshes.find(({ path }) => extensionOf(path) === '.obj') ?? meshes[0];
  if (!mesh) return { mesh: null, companions: [] };
  const folder = mesh.path.includes('/') ? mesh.path.slice(0, mesh.path.lastIndexOf('/') + 1) : '';
  const companions = list
    .filter((f) => f !== mesh && f.path.startsWith(folder) && !ACCEPTED.includes(extensionOf(f.path)))
    .map(({ file, path }) => ({ file, path: path.slice(folder.length) }));
  return { mesh, companions };
}

/** The companions' bytes, { path: Uint8Array }, within the size limits (larger ones are left out). */
export async function readCompanions(companions) {
  const files = {};
  let total = 0;
  for (const { file, path } of companions) {
    if (file.size > MAX_COMPANION_BYTES || total + file.size > 4 * MAX_COMPANION_BYTES) continue;
    total += file.size;
    files[path] = new Uint8Array(await file.arrayBuffer());
  }
  return files;
}
