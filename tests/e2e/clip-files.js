// Clip files written by the tests, from the procedural mannequin's T-pose
// joints (never from a downloaded file): a BVH with CMU-style names and a VRM
// Animation. Each moves the body with the same walk-and-reach cycle.
import * as THREE from 'three';
import { writeGlb } from '../../web/lib/bake.js';

export const JOINTS = ['pelvis', 'spine', 'chest', 'neck', 'head', 'head_top',
  'shoulder_l', 'elbow_l', 'wrist_l', 'hand_tip_l', 'shoulder_r', 'elbow_r', 'wrist_r', 'hand_tip_r',
  'hip_l', 'knee_l', 'ankle_l', 'toe_tip_l', 'hip_r', 'knee_r', 'ankle_r', 'toe_tip_r'];

/** The cycle: degrees about the body's axes (x left, y up, z forward) by joint, at phase s = sin(2πt/1.1). */
export const MOVES = [
  ['hip_l', 'x', (s) => -30 * s], ['hip_r', 'x', (s) => 30 * s],
  ['knee_l', 'x', (s) => 10 + 45 * Math.max(0, s)], ['knee_r', 'x', (s) => 10 + 45 * Math.max(0, -s)],
  ['shoulder_l', 'z', (s) => -60 + 15 * s], ['shoulder_r', 'z', (s) => 55 - 20 * s],
  ['elbow_l', 'y', (s) => 35 + 20 * s], ['elbow_r', 'y', (s) => -30 + 15 * s],
  ['spine', 'y', (s) => 10 * s], ['neck', 'x', (s) => 8 * s], ['ankle_l', 'x', (s) => 12 * s],
];
export const PERIOD = 1.1;
const phase = (t) => Math.sin((2 * Math.PI * t) / PERIOD);
/** Local rotations (degrees about x, y, z) of every moved joint at time t. */
function turnsAt(t) {
  const out = {};
  for (const [joint, axis, f] of MOVES) {
    out[joint] ??= { x: 0, y: 0, z: 0 };
    out[joint][axis] += f(phase(t));
  }
  return out;
}

/**
 * A BVH (centimetres, 30 frames a second) with CMU-style names, rest pose the
 * mannequin's T-pose: LHipJoint, LowerBack and Neck1 have no counterpart on
 * our rig; the spine is LowerBack–Spine–Spine1 as in the CMU conversions.
 * `names`: override of the BVH name per joint key (for a naming nothing knows).
 */
export function bvhText(joints, { seconds = PERIOD, names = {} } = {}) {
  const at = (n) => new THREE.Vector3().fromArray(joints, 3 * JOINTS.indexOf(n)).multiplyScalar(100);
  const mid = (a, b, f = 0.5) => at(a).lerp(at(b), f);
  const sides = (side) => {
    const j = (n) => `${n}_${side}`;
    const S = side === 'l' ? 'Left' : 'Right';
    const L = side === 'l' ? 'L' : 'R';
    return {
      legs: [
        { key: `${L}HipJoint`, at: mid('pelvis', j('hip')), parent: 'Hips' },
        { key: `${S}UpLeg`, joint: j('hip'), at: at(j('hip')), parent: `${L}HipJoint` },
        { key: `${S}Leg`, joint: j('knee'), at: at(j('knee')), parent: `${S}UpLeg` },
        { key: `${S}Foot`, joint: j('ankle'), at: at(j('ankle')), parent: `${S}Leg` },
        { key: `${S}ToeBase`, at: mid(j('ankle'), j('toe_tip'), 0.65), parent: `${S}Foot`, end: at(j('toe_tip')) },
      ],
      arms: [
        { key: `${S}Shoulder`, at: mid('neck', j('shoulder'), 0.3), parent: 'Spine1' },
        { key: `${S}Arm`, joint: j('shoulder'), at: at(j('shoulder')), parent: `${S}Shoulder` },
        { key: `${S}ForeArm`, joint: j('elbow'), at: at(j('elbow')), parent: `${S}Arm` },
        { key: `${S}Hand`, joint: j('wrist'), at: at(j('wrist')), parent: `${S}ForeArm`, end: at(j('hand_tip')) },
      ],
    };
  };
  const l = sides('l');
  const r = sides('r');
  const bones = [
    { key: 'Hips', joint: 'pelvis', at: at('pelvis'), parent: null },
    ...l.legs, ...r.legs,
    { key: 'LowerBack', at: mid('pelvis', 'spine', 0.3), parent: 'Hips' },
    { key: 'Spine', joint: 'spine', at: at('spine'), parent: 'LowerBack' },
    { key: 'Spine1', joint: 'chest', at: at('chest'), parent: 'Spine' },
    { key: 'Neck', joint: 'neck', at: at('neck'), parent: 'Spine1' },
    { key: 'Neck1', at: mid('neck', 'head'), parent: 'Neck' },
    { key: 'Head', joint: 'head', at: at('head'), parent: 'Neck1', end: at('head_top') },
    ...l.arms, ...r.arms,
  ];
  const byKey = new Map(bones.map((b) => [b.key, b]));
  const name = (b) => names[b.key] ?? b.key;
  const f = (v) => v.toArray().map((x) => x.toFixed(4)).join(' ');
  const lines = ['HIERARCHY'];
  const order = [];
  const write = (b, depth) => {
    const pad = '  '.repeat(depth);
    // The root's offset is zero and its channels carry where the hips are, as CMU's and Mixamo's BVH files have it.
    const offset = b.parent ? b.at.clone().sub(byKey.get(b.parent).at) : new THREE.Vector3();
    lines.push(`${pad}${b.parent ? 'JOINT' : 'ROOT'} ${name(b)}`, `${pad}{`, `${pad}  OFFSET ${f(offset)}`);
    lines.push(`${pad}  CHANNELS ${b.parent ? '3' : '6 Xposition Yposition Zposition'} Zrotation Xrotation Yrotation`);
    order.push(b);
    for (const c of bones.filter((x) => x.parent === b.key)) write(c, depth + 1);
    if (b.end) lines.push(`${pad}  End Site`, `${pad}  {`, `${pad}    OFFSET ${f(b.end.clone().sub(b.at))}`, `${pad}  }`);
    lines.push(`${pad}}`);
  };
  write(bones[0], 0);
  const dt = 1 / 30;
  const frames = Math.round(seconds / dt) + 1;
  lines.push('MOTION', `Frames: ${frames}`, `Frame Time: ${dt.toFixed(7)}`);
  for (let i = 0; i < frames; i++) {
    const t = i * dt;
    const turns = turnsAt(t);
    const values = [];
    for (const b of order) {
      if (!b.parent) {
        const p = b.at.clone().add(new THREE.Vector3(0, -3 * Math.abs(phase(t)), 25 * t));
        values.push(...p.toArray());
      }
      const q = turns[b.joint] ?? { x: 0, y: 0, z: 0 };
      values.push(q.z, q.x, q.y);
    }
    lines.push(values.map((v) => v.toFixed(4)).join(' '));
  }
  return `${lines.join('\n')}\n`;
}

const VRMA_BONES = {
  pelvis: 'hips', spine: 'spine', chest: 'chest', neck: 'neck', head: 'head',
  shoulder_l: 'leftUpperArm', elbow_l: 'leftLowerArm', wrist_l: 'leftHand',
  shoulder_r: 'rightUpperArm', elbow_r: 'rightLowerArm', wrist_r: 'rightHand',
  hip_l: 'leftUpperLeg', knee_l: 'leftLowerLeg', ankle_l: 'leftFoot',
  hip_r: 'rightUpperLeg', knee_r: 'rightLowerLeg', ankle_r: 'rightFoot',
};
const VRMA_PARENT = {
  spine: 'pelvis', chest: 'spine', neck: 'chest', head: 'neck',
  shoulder_l: 'chest', elbow_l: 'shoulder_l', wrist_l: 'elbow_l',
  shoulder_r: 'chest', elbow_r: 'shoulder_r', wrist_r: 'elbow_r',
  hip_l: 'pelvis', knee_l: 'hip_l', ankle_l: 'knee_l',
  hip_r: 'pelvis', knee_r: 'hip_r', ankle_r: 'knee_r',
};

/**
 * A VRM Animation (VRMC_vrm_animation 1.0) on the T-pose skeleton `joints`
 * (canonical order, metres, facing +Z, rest rotations the identity), keyed
 * at `times`: `rotations` holds, by canonical joint, its local rotation at
 * every key (xyzw, one after another); `hips`, if given, the hips' position
 * at every key (xyz).
 */
export function vrmaFile(joints, { name, times, rotations, hips }) {
  const at = (n) => new THREE.Vector3().fromArray(joints, 3 * JOINTS.indexOf(n));
  const names = Object.keys(VRMA_BONES);
  const nodes = names.map((n) => {
    const t = VRMA_PARENT[n] ? at(n).sub(at(VRMA_PARENT[n])) : at(n);
    const children = names.filter((c) => VRMA_PARENT[c] === n).map((c) => names.indexOf(c));
    return { name: VRMA_BONES[n], translation: t.toArray(), ...(children.length ? { children } : {}) };
  });
  const floats = [];
  const accessors = [];
  const views = [];
  const add = (values, type, count) => {
    views.push({ buffer: 0, byteOffset: 4 * floats.length, byteLength: 4 * values.length });
    floats.push(...values);
    accessors.push({ bufferView: views.length - 1, componentType: 5126, count, type });
    return accessors.length - 1;
  };
  const keys = times.length;
  const input = add(times, 'SCALAR', keys);
  Object.assign(accessors[input], { min: [times[0]], max: [times[keys - 1]] });
  const samplers = [];
  const channels = [];
  const key = (values, type, node, path) => {
    samplers.push({ input, output: add(values, type, keys), interpolation: 'LINEAR' });
    channels.push({ sampler: samplers.length - 1, target: { node, path } });
  };
  for (const [joint, values] of Object.entries(rotations)) key(values, 'VEC4', names.indexOf(joint), 'rotation');
  if (hips) key(hips, 'VEC3', 0, 'translation');
  const humanBones = Object.fromEntries(names.map((n, i) => [VRMA_BONES[n], { node: i }]));
  const bin = new Uint8Array(new Float32Array(floats).buffer);
  const json = {
    asset: { version: '2.0', generator: 'isorig tests' },
    extensionsUsed: ['VRMC_vrm_animation'],
    extensions: { VRMC_vrm_animation: { specVersion: '1.0', humanoid: { humanBones } } },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes,
    animations: [{ name, channels, samplers }],
    accessors,
    bufferViews: views,
    buffers: [{ byteLength: bin.length }],
  };
  return writeGlb(json, bin);
}

/** The walk-and-reach cycle as a VRM Animation, keyed at 30 frames a second, with the hips' path. */
export function vrmaBytes(joints) {
  const at = (n) => new THREE.Vector3().fromArray(joints, 3 * JOINTS.indexOf(n));
  const frames = Math.round(PERIOD * 30) + 1;
  const times = Array.from({ length: frames }, (_, i) => (i * PERIOD) / (frames - 1));
  const d = THREE.MathUtils.degToRad;
  const moved = [...new Set(MOVES.map(([j]) => j))];
  const rotations = Object.fromEntries(moved.map((joint) => [joint, times.flatMap((t) => {
    const { x, y, z } = turnsAt(t)[joint];
    return new THREE.Quaternion().setFromEuler(new THREE.Euler(d(x), d(y), d(z), 'ZXY')).toArray();
  })]));
  const hips = times.flatMap((t) => at('pelvis').add(new THREE.Vector3(0, -0.03 * Math.abs(phase(t)), 0.25 * t)).toArray());
  return vrmaFile(joints, { name: 'reach and walk', times, rotations, hips });
}
