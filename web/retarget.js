// Retargeting: play a clip made for one humanoid skeleton on another, whatever
// pose each was rigged in, with rest-pose compensation.
//
// Bones are matched by their humanoid role (Mixamo's names, with or without
// the `mixamorig:` prefix, VRM 1.0's humanBones names and the project's
// canonical names all map to one key). For every matched bone the source's
// world rotation away from its rest pose is carried over, after turning the
// target's rest direction onto the source's: so the target's bones point
// where the source's point in every frame, even when the source was rigged
// in a T-pose and the target in an A-pose, and whatever the two rigs' bone
// frames are. The two bodies may face and stand in different frames: both
// are brought to their body axes (left, up, forward from hips, shoulders
// and head), and the hips' travel is scaled by the ratio of leg lengths.
import * as THREE from 'three';

/** Canonical and VRM names → the bare Mixamo name of the same role. */
const ROLES = {
  pelvis: 'Hips', hips: 'Hips', spine: 'Spine1', chest: 'Spine2', upperChest: 'Spine2',
  neck: 'Neck', head: 'Head', head_top: 'HeadTop_End', headEnd: 'HeadTop_End',
};
const SIDE_ROLES = {
  // canonical stem, VRM stem, Mixamo stem
  shoulder: ['Shoulder', 'Shoulder'],
  upper_arm: ['UpperArm', 'Arm'],
  elbow: ['LowerArm', 'ForeArm'],
  wrist: ['Hand', 'Hand'],
  hand_tip: ['HandEnd', 'HandMiddle4'],
  hip: ['UpperLeg', 'UpLeg'],
  knee: ['LowerLeg', 'Leg'],
  ankle: ['Foot', 'Foot'],
  toe_tip: ['FootEnd', 'Toe_End'],
};
for (const [stem, [vrm, mixamo]] of Object.entries(SIDE_ROLES)) {
  for (const [side, Side] of [['l', 'Left'], ['r', 'Right']]) {
    // The canonical shoulder joint is the upper arm's head (Mixamo's Arm).
    const canonical = stem === 'shoulder' ? null : stem === 'upper_arm' ? `shoulder_${side}` : `${stem}_${side}`;
    if (canonical) ROLES[canonical] = `${Side}${mixamo}`;
    ROLES[`${Side.toLowerCase()}${vrm}`] = `${Side}${mixamo}`;
  }
}

/** The role key of a bone name (bare Mixamo name), or the name without its prefix. */
export function roleOf(name) {
  const bare = name.replace(/^mixamorig\d*[:_]?/, '');
  return ROLES[bare] ?? bare;
}

/** The bones under `root` (a glTF scene, a SkinnedMesh's skeleton root), keyed by role. */
export function bonesByRole(root) {
  const out = new Map();
  root.traverse((o) => {
    if (o.isBone && !out.has(roleOf(o.name))) out.set(roleOf(o.name), o);
  });
  return out;
}

const SIDED = /^(Left|Right)/;

/**
 * The child a bone points to: its only bone child, the one without a side
 * (the spine from the hips, the neck from the chest), or else the one that
 * carries on most straight from the bone's parent (the middle finger from
 * the hand). Positions are taken as they are now: call it in the rest pose.
 */
export function mainChild(bone) {
  const kids = bone.children.filter((c) => c.isBone);
  if (kids.length <= 1) return kids[0] ?? null;
  const trunk = kids.filter((c) => !SIDED.test(roleOf(c.name)));
  if (trunk.length === 1) return trunk[0];
  const at = (o) => o.getWorldPosition(new THREE.Vector3());
  const here = at(bone);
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
function bodyBasis(byRole, at) {
  const p = (role) => at.get(byRole.get(role))?.position;
  const need = ['Hips', 'LeftUpLeg', 'RightUpLeg', 'LeftArm', 'RightArm', 'Head'];
  const missing = need.filter((r) => !p(r));
  if (missing.length) throw new Error(`the skeleton lacks ${missing.join(', ')}`);
  const left = p('LeftUpLeg').clone().sub(p('RightUpLeg')).add(p('LeftArm').clone().sub(p('RightArm'))).normalize();
  const up = p('Head').clone().sub(p('Hips'));
  up.addScaledVector(left, -up.dot(left)).normalize();
  const forward = new THREE.Vector3().crossVectors(left, up);
  return new THREE.Matrix4().makeBasis(left, up, forward);
}

/** Hip-to-ankle length: the scale of a body's steps. */
function legLength(byRole, at) {
  const p = (role) => at.get(byRole.get(role)).position;
  return p('LeftUpLeg').distanceTo(p('LeftLeg')) + p('LeftLeg').distanceTo(p('LeftFoot'));
}

/**
 * A clip for `target` that moves it as `clip` moves `source`.
 * `source`, `target`: the roots holding each skeleton's bones (a glTF scene),
 * both in their rest (bind) pose. `fps`: samples per second (the clip is
 * resampled). Returns a THREE.AnimationClip on the target's bone names:
 * a quaternion track per matched bone, a position track on the hips.
 */
export function retargetClip(clip, source, target, { fps = 30 } = {}) {
  const sourceBones = bonesByRole(source);
  const targetBones = bonesByRole(target);
  const restS = snapshot(source, [...sourceBones.values()]);
  const restT = snapshot(target, [...targetBones.values()]);
  // G takes directions in the source's frame to the target's.
  const G = new THREE.Quaternion().setFromRotationMatrix(
    bodyBasis(targetBones, restT).multiply(bodyBasis(sourceBones, restS).invert()),
  );
  const Ginv = G.clone().invert();
  const stepScale = legLength(targetBones, restT) / legLength(sourceBones, restS);

  // Per target bone: the turn of its rest direction onto the source's (in
  // the target's frame); a bone without a matched child takes its parent's.
  const pairs = [];
  const correction = new Map();
  const order = [];
  target.traverse((o) => { if (o.isBone) order.push(o); });
  for (const bone of order) {
    const role = roleOf(bone.name);
    const src = sourceBones.get(role);
    const child = mainChild(bone);
    // A source without that child (end bones stripped) aims by its own main child.
    const srcChild = child && src && (sourceBones.get(roleOf(child.name)) ?? mainChild(src));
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
  const count = Math.max(2, Math.round(clip.duration * fps) + 1);
  const times = Array.from({ length: count }, (_, i) => (clip.duration * i) / (count - 1));
  const tracks = new Map(order.map((b) => [b, []]));
  const hips = targetBones.get('Hips');
  const hipsSource = sourceBones.get('Hips');
  const hipsPath = [];
  const world = new Map();
  const matched = new Map(pairs.map((p) => [p.bone, p.src]));
  for (const t of times) {
    mixer.setTime(t);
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
      const travel = now.get(hipsSource).position.clone().sub(restS.get(hipsSource).position)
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
  return new THREE.AnimationClip(`${clip.name || 'clip'} (retargeted)`, clip.duration, out);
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
