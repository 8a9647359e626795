// Retargeting: play a clip made for one humanoid skeleton on another, whatever
// pose each was rigged in, with rest-pose compensation.
//
// Bones are matched by their humanoid role (Mixamo's names, with or without
// the `mixamorig:` prefix, VRM 1.0's humanBones names, the project's
// canonical names and the names BVH files carry all map to one key,
// bone-names.js). For every matched bone the source's
// world rotation away from its rest pose is carried over, after turning the
// target's rest direction onto the source's: so the target's bones point
// where the source's point in every frame, even when the source was rigged
// in a T-pose and the target in an A-pose, and whatever the two rigs' bone
// frames are. The two bodies may face and stand in different frames: both
// are brought to their body axes (left, up, forward from hips, shoulders
// and head), and the hips' travel is scaled by the ratio of leg lengths.
import * as THREE from 'three';
import { isKnownRole, namingOf, roleOf as nameRole } from './bone-names.js';

/** The role key of a bone name (a bare Mixamo name; `naming` from `namingOf`; see bone-names.js). */
export function roleOf(name, naming) {
  return nameRole(name, naming);
}

/**
 * The joints of a skeleton under `root`: its bones, or, in a file whose
 * skeleton is plain nodes (a clip without a skinned mesh), the nodes named
 * after a humanoid role.
 */
export function jointsUnder(root) {
  const bones = [];
  root.traverse((o) => { if (o.isBone) bones.push(o); });
  if (bones.length) return bones;
  const nodes = [];
  root.traverse((o) => { if (o !== root && !o.isMesh && isKnownRole(nameRole(o.name))) nodes.push(o); });
  return nodes;
}

/** The bones under `root` (a glTF scene, a SkinnedMesh's skeleton root), keyed by role. */
export function bonesByRole(root) {
  const joints = jointsUnder(root);
  const naming = namingOf(joints.map((o) => o.name));
  const out = new Map();
  for (const o of joints) {
    const role = nameRole(o.name, naming);
    if (!out.has(role)) out.set(role, o);
  }
  trunkByPlace(out, new Set(joints));
  return out;
}

/**
 * The spine's roles by place, not by name: namings count the spine bones
 * differently (Mixamo Spine–Spine1–Spine2, CMU LowerBack–Spine–Spine1, VRM
 * spine–chest–upperChest, ours spine–chest), so the bone the arms branch
 * from is the chest (Spine2), the one below it Spine1, the next Spine.
 */
function trunkByPlace(byRole, joints) {
  const hips = byRole.get('Hips');
  const left = byRole.get('LeftArm');
  const right = byRole.get('RightArm');
  if (!hips || !left || !right) return;
  const above = (o) => {
    const chain = [];
    for (let p = o.parent; p && p !== hips; p = p.parent) if (joints.has(p)) chain.push(p);
    return chain;
  };
  const fromRight = new Set(above(right));
  const fromLeft = above(left);
  const branch = fromLeft.findIndex((p) => fromRight.has(p));
  if (branch < 0) return;
  // Hips up to the branch, then the branch: shoulders (clavicles) below it are left out.
  const chain = fromLeft.slice(branch).reverse();
  if (!chain.length) return;
  for (const role of ['Spine', 'Spine1', 'Spine2']) byRole.delete(role);
  ['Spine2', 'Spine1', 'Spine'].forEach((role, k) => {
    const bone = chain[chain.length - 1 - k];
    if (bone) byRole.set(role, bone);
  });
}

/**
 * Which bones of `target` a clip on `source` drives: `matched` [{ target,
 * source }] (names), `unmatched` (target bones with a child that no source
 * bone has the role of), `ends` (unmatched end bones: they move nothing),
 * `unused` (source bones with no role on the target).
 */
export function matchBones(source, target) {
  const sourceBones = bonesByRole(source);
  const targetBones = bonesByRole(target);
  const matched = [];
  const unmatched = [];
  const ends = [];
  for (const [role, bone] of targetBones) {
    const src = sourceBones.get(role);
    if (src) matched.push({ target: bone.name, source: src.name });
    else (mainChild(bone) ? unmatched : ends).push(bone.name);
  }
  const used = new Set(matched.map((m) => m.source));
  // Names once each: a file with several skinned meshes may hold a copy of the skeleton per mesh.
  const unused = [...new Set(jointsUnder(source).map((o) => o.name))].filter((n) => !used.has(n) && !/^ENDSITE$/.test(n));
  return { matched, unmatched, ends, unused };
}

const SIDED = /^(Left|Right)/;
/** A child nearer its parent than this fraction of the parent's own length is on its head. */
const COINCIDENT = 1e-4;
const ROLE_WORDS = {
  Hips: 'the hips', LeftUpLeg: 'the left thigh', RightUpLeg: 'the right thigh',
  LeftArm: 'the left upper arm', RightArm: 'the right upper arm', Head: 'the head',
};

/**
 * The child a bone points to: its only bone child, the one without a side
 * (the spine from the hips, the neck from the chest), or else the one that
 * carries on most straight from the bone's parent (the middle finger from
 * the hand). Positions are taken as they are now: call it in the rest pose.
 */
export function mainChild(bone, joints = null) {
  const at = (o) => o.getWorldPosition(new THREE.Vector3());
  const here = at(bone);
  // A child on the bone's own head gives it no direction (Blender's FBX export
  // adds one named as its parent under each foot of the three.js soldier).
  const reach = bone.parent ? here.distanceTo(at(bone.parent)) : 1;
  const kids = bone.children.filter((c) => (joints ? joints.has(c) : c.isBone))
    .filter((c) => at(c).distanceTo(here) > COINCIDENT * (reach || 1));
  if (kids.length <= 1) return kids[0] ?? null;
  const trunk = kids.filter((c) => !SIDED.test(roleOf(c.name)));
  if (trunk.length === 1) return trunk[0];
  const incoming = bone.parent ? here.clone().sub(at(bone.parent)).normalize() : new THREE.Vector3();
  let best = kids[0];
  let bestCos = -Infinity;
  for (const k of kids) {
    const cos = at(k).sub(here).normalize().dot(incoming);
    if (cos > bestCos) [best, bestCos] = [k, cos];
  }
  return best;
}

/** World (relative to `root`) rotation and position of every bone, as they are now. */
function snapshot(root, bones) {
  root.updateMatrixWorld(true);
  const rootInverse = root.matrixWorld.clone().invert();
  const out = new Map();
  const m = new THREE.Matrix4();
  for (const bone of bones) {
    m.multiplyMatrices(rootInverse, bone.matrixWorld);
    const position = new THREE.Vector3();
    const rotation = new THREE.Quaternion();
    m.decompose(position, rotation, new THREE.Vector3());
    out.set(bone, { position, rotation });
  }
  return out;
}

/** Unit left, up, forward of a body from its bones' positions (a snapshot), as a rotation matrix. */
function bodyBasis(byRole, at, whose) {
  const p = (role) => at.get(byRole.get(role))?.position;
  const need = ['Hips', 'LeftUpLeg', 'RightUpLeg', 'LeftArm', 'RightArm', 'Head'];
  const missing = need.filter((r) => !p(r));
  if (missing.length) throw new Error(`${whose} has no bone for ${missing.map((r) => ROLE_WORDS[r]).join(', ')}`);
  const left = p('LeftUpLeg').clone().sub(p('RightUpLeg')).add(p('LeftArm').clone().sub(p('RightArm'))).normalize();
  const up = p('Head').clone().sub(p('Hips'));
  up.addScaledVector(left, -up.dot(left)).normalize();
  const forward = new THREE.Vector3().crossVectors(left, up);
  return new THREE.Matrix4().makeBasis(left, up, forward);
}

/** Hip-to-ankle length, the scale of a body's steps (hips to head where the legs are not all there). */
function legLength(byRole, at) {
  const p = (role) => at.get(byRole.get(role))?.position;
  if (!p('LeftLeg') || !p('LeftFoot')) return p('Hips').distanceTo(p('Head'));
  return p('LeftUpLeg').distanceTo(p('LeftLeg')) + p('LeftLeg').distanceTo(p('LeftFoot'));
}

/**
 * The hips' travel is measured from the rest pose, unless the clip's first
 * frame has the hips this many leg lengths away from it: then the rest pose
 * stands elsewhere than the clip (a BVH whose root offset is zero while its
 * frames carry the hips' height, one leg length up), and the travel is
 * measured from the first frame. Clips made on their own rest pose start
 * much nearer (measured at 0.02–0.1 leg lengths: the Mixamo soldier's walk
 * and run, the tests' clips).
 */
const HIPS_ELSEWHERE = 0.5;

/** Keys closer than this (seconds) are one key. */
const KEY_APART = 1e-4;

/**
 * When the retargeted clip is keyed: at `fps`, and at every key of the clip
 * itself, so the source's own poses are met exactly (the three.js soldier is
 * keyed at 24 a second: on the T-pose mannequin, sampled at 30 alone, its
 * run's limbs came out up to 4.6° off between keys, 0.80° on average over
 * the bones; with its keys 0.1° and 0.33°).
 */
function sampleTimes(clip, duration, fps) {
  const count = Math.max(2, Math.round(duration * fps) + 1);
  const all = Array.from({ length: count }, (_, i) => (duration * i) / (count - 1));
  for (const track of clip.tracks) for (const t of track.times) if (t > 0 && t < duration) all.push(t);
  all.sort((x, y) => x - y);
  const out = [];
  for (const t of all) if (!out.length || t - out[out.length - 1] > KEY_APART) out.push(t);
  return out;
}

/**
 * A clip for `target` that moves it as `clip` moves `source`.
 * `source`, `target`: the roots holding each skeleton's bones (a glTF scene),
 * both in their rest (bind) pose. `fps`: samples per second (the clip is
 * resampled, at its own keys too). Returns a THREE.AnimationClip on the target's bone names:
 * a quaternion track per matched bone, a position track on the hips.
 */
export function retargetClip(clip, source, target, { fps = 30 } = {}) {
  const sourceBones = bonesByRole(source);
  const targetBones = bonesByRole(target);
  const sourceJoints = new Set(jointsUnder(source));
  // Every joint, the unnamed ones too: a bone may aim at an end site no role names.
  const restS = snapshot(source, [...sourceJoints]);
  const restT = snapshot(target, [...targetBones.values()]);
  // G takes directions in the source's frame to the target's.
  const G = new THREE.Quaternion().setFromRotationMatrix(
    bodyBasis(targetBones, restT, 'the rig').multiply(bodyBasis(sourceBones, restS, "the clip's skeleton").invert()),
  );
  const Ginv = G.clone().invert();
  const stepScale = legLength(targetBones, restT) / legLength(sourceBones, restS);

  // Per target bone: the turn of its rest direction onto the source's (in
  // the target's frame); a bone without a matched child takes its parent's.
  const pairs = [];
  const correction = new Map();
  const order = [];
  order.push(...jointsUnder(target));
  const targetRole = new Map([...targetBones].map(([role, bone]) => [bone, role]));
  for (const bone of order) {
    const src = sourceBones.get(targetRole.get(bone));
    const child = mainChild(bone);
    // A source without that child (end bones stripped) aims by its own main child.
    const srcChild = child && src && (sourceBones.get(targetRole.get(child)) ?? mainChild(src, sourceJoints));
    let turn = correction.get(bone.parent) ?? new THREE.Quaternion();
    if (src && child && srcChild && restS.has(srcChild)) {
      const dt = restT.get(child).position.clone().sub(restT.get(bone).position).normalize();
      const ds = restS.get(srcChild).position.clone().sub(restS.get(src).position).applyQuaternion(G).normalize();
      turn = new THREE.Quaternion().setFromUnitVectors(dt, ds);
    }
    correction.set(bone, turn);
    if (src) pairs.push({ bone, src });
  }

  // The rest world transform of a target bone's parent (a bone, or the node
  // above the skeleton, which may carry the file's own turn and scale).
  const parentRest = new Map();
  for (const bone of order) {
    if (bone.parent?.isBone) continue;
    target.updateMatrixWorld(true);
    const m = target.matrixWorld.clone().invert().multiply(bone.parent.matrixWorld);
    const rotation = new THREE.Quaternion();
    m.decompose(new THREE.Vector3(), rotation, new THREE.Vector3());
    parentRest.set(bone, { matrix: m, rotation });
  }

  const saved = [...sourceBones.values()].map((b) => [b, b.quaternion.clone(), b.position.clone()]);
  const mixer = new THREE.AnimationMixer(source);
  mixer.clipAction(clip).play();
  // A clip of one pose (no duration) is held for one frame, so its keys still increase.
  const duration = clip.duration > 0 ? clip.duration : 1 / fps;
  const times = sampleTimes(clip, duration, fps);
  const tracks = new Map(order.map((b) => [b, []]));
  const hips = targetBones.get('Hips');
  const hipsSource = sourceBones.get('Hips');
  const hipsPath = [];
  let hipsFrom = hipsSource && restS.get(hipsSource).position;
  if (hipsSource) {
    mixer.setTime(0);
    const first = snapshot(source, [hipsSource]).get(hipsSource).position;
    if (first.distanceTo(hipsFrom) > HIPS_ELSEWHERE * legLength(sourceBones, restS)) hipsFrom = first;
  }
  const world = new Map();
  const matched = new Map(pairs.map((p) => [p.bone, p.src]));
  for (const t of times) {
    // A looping action at its duration is back at its start: the last key is met just before.
    mixer.setTime(Math.min(t, duration * (1 - 1e-6)));
    const now = snapshot(source, [...sourceBones.values()]);
    world.clear();
    for (const bone of order) {
      const parentWorld = world.get(bone.parent) ?? parentRest.get(bone)?.rotation ?? new THREE.Quaternion();
      const src = matched.get(bone);
      let w;
      if (src) {
        // Δ = G · (source now · source rest⁻¹) · G⁻¹, applied to the corrected target rest.
        const delta = now.get(src).rotation.clone().multiply(restS.get(src).rotation.clone().invert());
        delta.premultiply(G).multiply(Ginv);
        w = delta.multiply(correction.get(bone)).multiply(restT.get(bone).rotation);
      } else {
        w = parentWorld.clone().multiply(bone.quaternion);
      }
      world.set(bone, w);
      tracks.get(bone).push(...parentWorld.clone().invert().multiply(w).toArray());
    }
    if (hips && hipsSource) {
      const travel = now.get(hipsSource).position.clone().sub(hipsFrom)
        .applyQuaternion(G).multiplyScalar(stepScale);
      const at = restT.get(hips).position.clone().add(travel);
      const up = parentRest.get(hips);
      if (up) at.applyMatrix4(up.matrix.clone().invert());
      hipsPath.push(...at.toArray());
    }
  }
  mixer.stopAllAction();
  mixer.uncacheRoot(source);
  for (const [b, q, p] of saved) {
    b.quaternion.copy(q);
    b.position.copy(p);
  }
  source.updateMatrixWorld(true);
  const out = [];
  for (const bone of order) {
    out.push(new THREE.QuaternionKeyframeTrack(`${bone.name}.quaternion`, times, tracks.get(bone)));
  }
  if (hipsPath.length) out.push(new THREE.VectorKeyframeTrack(`${hips.name}.position`, times, hipsPath));
  return new THREE.AnimationClip(`${clip.name || 'clip'} (retargeted)`, duration, out);
}

/**
 * The local rotation that turns `bone` by `delta`, a rotation in the frame of
 * its parent's rest pose as if every rest rotation were the identity (the
 * body-frame rotations of pose.js), on top of the bone's rest rotation
 * `rest` (local). `parentRest`: the parent's rest world rotation.
 */
export function onRest(delta, rest, parentRest) {
  const inverse = parentRest.clone().invert();
  return inverse.multiply(delta).multiply(parentRest).multiply(rest);
}

/** Rest world rotation of every bone under `root` (call in the bind pose). */
export function restRotations(root) {
  const bones = [];
  root.traverse((o) => { if (o.isBone) bones.push(o); });
  const at = snapshot(root, bones);
  return new Map(bones.map((b) => [b, at.get(b).rotation]));
}
