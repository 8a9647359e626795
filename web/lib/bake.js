// Writing a three.js AnimationClip into a GLB as glTF animation channels:
// the GLB's JSON gains samplers and channels on its nodes, its binary chunk
// the keys; nothing else in the file changes (mesh, skin, extensions such as
// VRMC_vrm stay as the core wrote them).
import * as THREE from 'three';

const GLB_MAGIC = 0x46546c67;
const JSON_CHUNK = 0x4e4f534a;
const BIN_CHUNK = 0x004e4942;
const PATHS = { quaternion: ['rotation', 'VEC4', 4], position: ['translation', 'VEC3', 3], scale: ['scale', 'VEC3', 3] };

/** A GLB's JSON and binary chunk. */
export function parseGlb(bytes) {
  const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
  if (data.byteLength < 20 || dv.getUint32(0, true) !== GLB_MAGIC) throw new Error('not a binary glTF (GLB) file');
  const jsonLength = dv.getUint32(12, true);
  if (dv.getUint32(16, true) !== JSON_CHUNK) throw new Error('the GLB does not start with its JSON chunk');
  const json = JSON.parse(new TextDecoder().decode(data.subarray(20, 20 + jsonLength)));
  let bin = new Uint8Array(0);
  const at = 20 + jsonLength;
  if (at + 8 <= data.byteLength && dv.getUint32(at + 4, true) === BIN_CHUNK) {
    bin = data.subarray(at + 8, at + 8 + dv.getUint32(at, true));
  }
  return { json, bin };
}

const pad4 = (n) => Math.ceil(n / 4) * 4;

/** A GLB from its JSON and binary chunk (both padded to 4 bytes, as the format asks). */
export function writeGlb(json, bin) {
  const text = new TextEncoder().encode(JSON.stringify(json));
  const textLength = pad4(text.length);
  const binLength = pad4(bin.length);
  const out = new Uint8Array(12 + 8 + textLength + (binLength ? 8 + binLength : 0));
  const dv = new DataView(out.buffer);
  dv.setUint32(0, GLB_MAGIC, true);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, out.length, true);
  dv.setUint32(12, textLength, true);
  dv.setUint32(16, JSON_CHUNK, true);
  out.fill(0x20, 20, 20 + textLength);
  out.set(text, 20);
  if (binLength) {
    dv.setUint32(20 + textLength, binLength, true);
    dv.setUint32(24 + textLength, BIN_CHUNK, true);
    out.set(bin, 28 + textLength);
  }
  return out;
}

/** Node index of every object of a GLTFLoader result, by the object's name (as clip tracks name it). */
export function nodeIndices(gltf) {
  const out = new Map();
  for (const [object, where] of gltf.parser.associations) {
    if (object?.isObject3D && where?.nodes !== undefined && !out.has(object.name)) out.set(object.name, where.nodes);
  }
  return out;
}

/**
 * The GLB `glb` (bytes) with `clip` added as one glTF animation: a sampler and
 * a channel per track (quaternion → rotation, position → translation, scale),
 * linear, keys shared where the tracks' times are the same. `nodes`: Map from
 * the tracks' object names to node indices (`nodeIndices`). A track on an
 * object the file does not have is an error (it would be dropped silently).
 */
export function bakeAnimation(glb, clip, nodes) {
  const { json, bin } = parseGlb(glb);
  if (json.buffers?.length > 1) throw new Error('the GLB has more than one buffer');
  const parts = [];
  let length = pad4(bin.length);
  const views = (json.bufferViews ??= []);
  const accessors = (json.accessors ??= []);
  const add = (floats, type, extra = {}) => {
    const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
    views.push({ buffer: 0, byteOffset: length, byteLength: bytes.length });
    parts.push([length, bytes]);
    length += pad4(bytes.length);
    const width = { SCALAR: 1, VEC3: 3, VEC4: 4 }[type];
    accessors.push({ bufferView: views.length - 1, componentType: 5126, count: floats.length / width, type, ...extra });
    return accessors.length - 1;
  };
  const inputs = new Map();
  const samplers = [];
  const channels = [];
  const seen = new Set();
  for (const track of clip.tracks) {
    const { nodeName, propertyName } = THREE.PropertyBinding.parseTrackName(track.name);
    const path = PATHS[propertyName];
    if (!path) continue;
    const node = nodes.get(nodeName);
    if (node === undefined) throw new Error(`the clip moves ${nodeName}, which the GLB has no node for`);
    const key = `${node}/${path[0]}`;
    if (seen.has(key)) continue;
    seen.add(key);
    const times = Float32Array.from(track.times);
    const timesKey = times.join(',');
    if (!inputs.has(timesKey)) {
      inputs.set(timesKey, add(times, 'SCALAR', { min: [times[0]], max: [times[times.length - 1]] }));
    }
    const values = Float32Array.from(track.values);
    if (path[0] === 'rotation') {
      for (let i = 0; i < values.length; i += 4) {
        const n = Math.hypot(values[i], values[i + 1], values[i + 2], values[i + 3]) || 1;
        for (let k = 0; k < 4; k++) values[i + k] /= n;
      }
    }
    samplers.push({ input: inputs.get(timesKey), output: add(values, path[1]), interpolation: 'LINEAR' });
    channels.push({ sampler: samplers.length - 1, target: { node, path: path[0] } });
  }
  if (!channels.length) throw new Error('the clip has no track the GLB can carry');
  (json.animations ??= []).push({ name: clip.name || 'clip', samplers, channels });
  const out = new Uint8Array(length);
  out.set(bin);
  for (const [offset, bytes] of parts) out.set(bytes, offset);
  if (!json.buffers?.length) json.buffers = [{ byteLength: 0 }];
  json.buffers[0].byteLength = out.length;
  return writeGlb(json, out);
}
