// Animation clips from files, for retargeting onto a rig (retarget.js):
// glTF/GLB with a skeleton and animations (Mixamo names with or without
// `mixamorig:`, or any naming bone-names.js knows), VRM Animation (.vrma,
// read by @pixiv/three-vrm-animation), BVH and FBX (three.js's loaders).
//
//   const file = await readClipFile('walk.bvh', bytes);   // { format, source, clips }
//   const { clip, report } = retargetOnto(file.clips[0], file.source, rig);
//
// `source` is the clip's own skeleton in its rest pose; the clips animate it
// by its objects' names. Errors are in words: a file that is not one of
// these, a file with no animation, a skeleton with no bone our rig has.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { bonesByRole, matchBones, retargetClip } from './retarget.js';
import { parseGlb } from './bake.js';

export const CLIP_EXTENSIONS = ['.glb', '.gltf', '.vrma', '.bvh', '.fbx'];

const extensionOf = (name) => (name.includes('.') ? name.slice(name.lastIndexOf('.')).toLowerCase() : '');
const asBuffer = (data) => (data instanceof ArrayBuffer ? data : data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength));

/** The glTF JSON of GLB or .gltf bytes, or null if they are neither. */
function gltfJson(data) {
  try {
    const bytes = new Uint8Array(asBuffer(data));
    if (bytes[0] === 0x67 && bytes[1] === 0x6c && bytes[2] === 0x54 && bytes[3] === 0x46) return parseGlb(bytes).json;
    return JSON.parse(new TextDecoder().decode(bytes));
  } catch {
    return null;
  }
}

/**
 * Whether a file is meant as a clip rather than a mesh to rig: a .vrma, .bvh
 * or .fbx, or a glTF/GLB that holds animations.
 */
export function isClipFile(name, data) {
  const ext = extensionOf(name);
  if (ext === '.vrma' || ext === '.bvh' || ext === '.fbx') return true;
  if (ext !== '.glb' && ext !== '.gltf') return false;
  const json = gltfJson(data);
  return Boolean(json?.animations?.length);
}

/**
 * `isClipFile` for a File or Blob, reading no more than it needs: a GLB's
 * header and JSON chunk, not its binary one (a mesh to rig may be large).
 */
export async function isClipBlob(blob, name = blob.name ?? '') {
  const ext = extensionOf(name);
  if (ext !== '.glb') return isClipFile(name, ext === '.gltf' ? await blob.arrayBuffer() : null);
  const head = new DataView(await blob.slice(0, 20).arrayBuffer());
  if (head.byteLength < 20 || head.getUint32(0, true) !== 0x46546c67) return false;
  return isClipFile(name, await blob.slice(0, 20 + head.getUint32(12, true)).arrayBuffer());
}

/**
 * Read a clip file. Resolves with `{ format: 'gltf' | 'vrma' | 'bvh' | 'fbx',
 * source: Object3D (the clip's skeleton, rest pose), clips: AnimationClip[] }`;
 * rejects with an Error in words.
 */
export async function readClipFile(name, data) {
  const ext = extensionOf(name);
  if (!CLIP_EXTENSIONS.includes(ext)) throw new Error(`not a clip file (use ${CLIP_EXTENSIONS.join(', ')})`);
  if (!data || data.byteLength === 0) throw new Error('the file is empty');
  let out;
  if (ext === '.bvh') out = readBvh(data, name);
  else if (ext === '.fbx') out = await readFbx(data);
  else out = await readGltf(data, ext);
  out.clips = out.clips.filter((c) => c.tracks.length > 0);
  if (!out.clips.length) throw new Error('the file holds no animation');
  return out;
}

async function readGltf(data, ext) {
  const json = gltfJson(data);
  if (!json) throw new Error(`not a readable ${ext === '.gltf' ? 'glTF' : 'GLB'} file`);
  const vrma = json.extensionsUsed?.includes('VRMC_vrm_animation');
  const loader = new GLTFLoader();
  if (vrma) {
    const { VRMAnimationLoaderPlugin } = await import('@pixiv/three-vrm-animation');
    loader.register((parser) => new VRMAnimationLoaderPlugin(parser));
  }
  let gltf;
  try {
    gltf = await loader.parseAsync(asBuffer(data), '');
  } catch (e) {
    throw new Error(`not a readable glTF file: ${e.message ?? e}`);
  }
  if (vrma) return fromVrma(gltf);
  if (ext === '.vrma') throw new Error('the file has no VRMC_vrm_animation extension (not a VRM Animation)');
  toBindPose(gltf.scene);
  return { format: 'gltf', source: gltf.scene, clips: gltf.animations };
}

/**
 * Put a file's skinned skeleton in its bind pose (from the skin's inverse
 * bind matrices): the pose its clips are made relative to. The nodes' own
 * transforms in a file can be any pose (the three.js soldier's stand turned
 * 43° about the vertical from its clips' heading, its arms lowered).
 * `root` is the file's scene, untransformed. Bones no skin names keep theirs.
 */
export function toBindPose(root) {
  root.updateMatrixWorld(true);
  const bind = new Map();
  root.traverse((o) => {
    if (!o.isSkinnedMesh) return;
    o.skeleton.bones.forEach((bone, i) => {
      if (!bind.has(bone)) bind.set(bone, o.skeleton.boneInverses[i].clone().invert());
    });
  });
  if (!bind.size) return;
  const order = [];
  root.traverse((o) => { if (bind.has(o)) order.push(o); });
  const world = new Map();
  const local = new THREE.Matrix4();
  for (const bone of order) {
    const parentWorld = world.get(bone.parent) ?? bone.parent?.matrixWorld ?? new THREE.Matrix4();
    local.copy(parentWorld).invert().multiply(bind.get(bone));
    local.decompose(bone.position, bone.quaternion, bone.scale);
    bone.updateMatrixWorld(true);
    world.set(bone, bone.matrixWorld.clone());
  }
  root.updateMatrixWorld(true);
}

/** VRM 1.0 humanoid bones and their parents (VRMC_vrm's humanoid, fingers included). */
const VRM_PARENT = {
  hips: null, spine: 'hips', chest: 'spine', upperChest: 'chest', neck: 'upperChest', head: 'neck',
  leftEye: 'head', rightEye: 'head', jaw: 'head',
};
for (const side of ['left', 'right']) {
  Object.assign(VRM_PARENT, {
    [`${side}UpperLeg`]: 'hips', [`${side}LowerLeg`]: `${side}UpperLeg`, [`${side}Foot`]: `${side}LowerLeg`,
    [`${side}Toes`]: `${side}Foot`, [`${side}Shoulder`]: 'upperChest', [`${side}UpperArm`]: `${side}Shoulder`,
    [`${side}LowerArm`]: `${side}UpperArm`, [`${side}Hand`]: `${side}LowerArm`,
  });
  for (const [finger, joints] of [['Thumb', ['Metacarpal', 'Proximal', 'Distal']],
    ...['Index', 'Middle', 'Ring', 'Little'].map((f) => [f, ['Proximal', 'Intermediate', 'Distal']])]) {
    joints.forEach((j, k) => {
      VRM_PARENT[`${side}${finger}${j}`] = k === 0 ? `${side}Hand` : `${side}${finger}${joints[k - 1]}`;
    });
  }
}

/**
 * A VRMA as a skeleton and a clip: three-vrm-animation gives the humanoid
 * bones' rotations normalised (world-aligned, the identity at the rest pose)
 * and the hips' path in the animation's world; so the skeleton is the
 * animation's own rest pose (its humanBones' world positions) with every
 * rest rotation the identity, its bones named by VRM's bone names.
 */
async function fromVrma(gltf) {
  const animation = gltf.userData.vrmAnimations?.[0];
  if (!animation) throw new Error('the file holds no animation');
  const humanBones = gltf.parser.json.extensions.VRMC_vrm_animation.humanoid?.humanBones ?? {};
  gltf.scene.updateMatrixWorld(true);
  const world = new Map();
  for (const [bone, { node } = {}] of Object.entries(humanBones)) {
    if (node === undefined || !(bone in VRM_PARENT)) continue;
    const object = await gltf.parser.getDependency('node', node);
    world.set(bone, object.getWorldPosition(new THREE.Vector3()));
  }
  if (!world.has('hips')) throw new Error('the VRM Animation has no hips bone');
  const root = new THREE.Group();
  root.name = 'vrma';
  const bones = new Map();
  for (const bone of Object.keys(VRM_PARENT)) {
    if (!world.has(bone)) continue;
    let parent = VRM_PARENT[bone];
    while (parent && !world.has(parent)) parent = VRM_PARENT[parent];
    const b = new THREE.Bone();
    b.name = bone;
    b.position.copy(world.get(bone)).sub(parent ? world.get(parent) : new THREE.Vector3());
    (parent ? bones.get(parent) : root).add(b);
    bones.set(bone, b);
  }
  root.updateMatrixWorld(true);
  const tracks = [];
  for (const [bone, track] of animation.humanoidTracks.rotation) {
    if (bones.has(bone)) tracks.push(new THREE.QuaternionKeyframeTrack(`${bone}.quaternion`, track.times, track.values));
  }
  const hips = animation.humanoidTracks.translation.get('hips');
  if (hips) tracks.push(new THREE.VectorKeyframeTrack('hips.position', hips.times, hips.values));
  const name = gltf.animations[0]?.name || 'VRM Animation';
  return { format: 'vrma', source: root, clips: [new THREE.AnimationClip(name, animation.duration, tracks)] };
}

function readBvh(data, fileName) {
  const text = new TextDecoder().decode(new Uint8Array(asBuffer(data)));
  if (!/^\s*HIERARCHY/.test(text)) throw new Error('not a BVH file (it does not start with HIERARCHY)');
  let result;
  try {
    result = new BVHLoader().parse(text);
  } catch (e) {
    throw new Error(`not a readable BVH file: ${e.message ?? e}`);
  }
  // Names as three.js binds them (a `.` or `:` in a name would break the tracks).
  const renamed = new Map();
  for (const bone of result.skeleton.bones) {
    const clean = THREE.PropertyBinding.sanitizeNodeName(bone.name);
    renamed.set(bone.name, clean);
    bone.name = clean;
  }
  for (const track of result.clip.tracks) {
    const dot = track.name.lastIndexOf('.');
    track.name = `${renamed.get(track.name.slice(0, dot)) ?? track.name.slice(0, dot)}${track.name.slice(dot)}`;
  }
  const root = new THREE.Group();
  root.name = 'bvh';
  root.add(result.skeleton.bones[0]);
  root.updateMatrixWorld(true);
  // BVHLoader names every clip `animation`: the file's name says more.
  result.clip.name = fileName.replace(/^.*[\\/]/, '').replace(/\.bvh$/i, '');
  if (!(result.clip.duration > 0)) result.clip.tracks = [];
  return { format: 'bvh', source: root, clips: [result.clip] };
}

async function readFbx(data) {
  const { FBXLoader } = await import('three/addons/loaders/FBXLoader.js');
  let group;
  try {
    group = new FBXLoader().parse(asBuffer(data), '');
  } catch (e) {
    throw new Error(`not a readable FBX file: ${e.message ?? e}`);
  }
  toBindPose(group);
  return { format: 'fbx', source: group, clips: group.animations ?? [] };
}

/**
 * `clip` (on `source`) made for `target` (our rig, its bind pose): `{ clip,
 * report }`, report as `matchBones` (which of our bones it drives, which it
 * cannot, which of its bones found no place). Throws in words when no bone
 * matches, or the clip's skeleton lacks what aligns two bodies.
 */
export function retargetOnto(clip, source, target, options) {
  const report = matchBones(source, target);
  if (!report.matched.length) {
    const names = [...bonesByRole(source).values()].slice(0, 6).map((b) => b.name);
    throw new Error(`no bone of the clip's skeleton matches a bone of the rig (its bones: ${names.join(', ') || 'none'}…)`);
  }
  return { clip: retargetClip(clip, source, target, options), report };
}
