// A VRM written by the core (wasm, VRM bone names) loads in three-vrm's
// VRMLoaderPlugin as VRM 1.0 with its humanoid bones, placed as VRM asks
// (metres, facing +Z, feet on the ground), and its normalized bones drive it.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin } from '@pixiv/three-vrm';
import { VRMAnimationLoaderPlugin, createVRMAnimationClip } from '@pixiv/three-vrm-animation';
import { initSync, mannequin, rig_arrays_with_joints } from '../../web/pkg/isorig_wasm.js';

const HUMAN_BONES = [
  'hips', 'spine', 'chest', 'neck', 'head',
  'leftShoulder', 'leftUpperArm', 'leftLowerArm', 'leftHand',
  'rightShoulder', 'rightUpperArm', 'rightLowerArm', 'rightHand',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot',
];

beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
});

/** The mannequin (T-pose unless told) Z up, facing -Y, in centimetres, rigged with VRM names. */
function vrmBytes(pose = 't') {
  const m = mannequin(pose, 0.03);
  const turn = (a) => {
    const out = new Float32Array(a.length);
    for (let i = 0; i < a.length; i += 3) {
      out[i] = 100 * a[i];
      out[i + 1] = -100 * a[i + 2];
      out[i + 2] = 100 * a[i + 1];
    }
    return out;
  };
  return rig_arrays_with_joints(turn(m.positions), m.indices, turn(m.joints), 'vrm');
}

function loadVrm(bytes) {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  loader.register((parser) => new VRMAnimationLoaderPlugin(parser));
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => loader.parse(buffer, '', resolve, reject));
}

describe('VRM 1.0 export', () => {
  it('loads in three-vrm as VRM 1.0 with every humanoid bone', async () => {
    const gltf = await loadVrm(vrmBytes());
    const vrm = gltf.userData.vrm;
    expect(vrm).toBeDefined();
    expect(vrm.meta.metaVersion).toBe('1');
    expect(vrm.meta.name).toBeTruthy();
    expect(vrm.meta.authors.length).toBeGreaterThan(0);
    expect(vrm.meta.licenseUrl).toMatch(/^https:\/\//);
    for (const name of HUMAN_BONES) {
      const node = vrm.humanoid.getRawBoneNode(name);
      expect(node, name).toBeTruthy();
      expect(node.name).toBe(name);
    }
    // Placed as VRM asks: metres, +Y up, facing +Z (left hand on +X), feet on y = 0.
    vrm.scene.updateMatrixWorld(true);
    const at = (name) => vrm.humanoid.getRawBoneNode(name).getWorldPosition(new THREE.Vector3());
    expect(at('leftHand').x).toBeGreaterThan(0.5);
    expect(at('rightHand').x).toBeLessThan(-0.5);
    expect(at('head').y).toBeGreaterThan(1.4);
    expect(at('head').y).toBeLessThan(1.8);
    expect(Math.abs(at('leftFoot').y)).toBeLessThan(0.15);
    const box = new THREE.Box3().setFromObject(vrm.scene, true);
    expect(Math.abs(box.min.y)).toBeLessThan(0.01);

    // The normalized bones drive the raw ones: the left arm lowered 60°.
    const rest = at('leftHand');
    vrm.humanoid.getNormalizedBoneNode('leftUpperArm').rotation.z = -Math.PI / 3;
    vrm.update(0);
    vrm.scene.updateMatrixWorld(true);
    const lowered = at('leftHand');
    const shoulder = at('leftUpperArm');
    const angle = THREE.MathUtils.radToDeg(Math.atan2(shoulder.y - lowered.y, lowered.x - shoulder.x));
    expect(lowered.y).toBeLessThan(rest.y - 0.2);
    expect(angle).toBeGreaterThan(55);
    expect(angle).toBeLessThan(65);
  });
});

// Canonical joint → VRM bone, for the animation's own skeleton.
const VRMA_BONES = {
  pelvis: 'hips', spine: 'spine', chest: 'chest', neck: 'neck', head: 'head',
  shoulder_l: 'leftUpperArm', elbow_l: 'leftLowerArm', wrist_l: 'leftHand',
  shoulder_r: 'rightUpperArm', elbow_r: 'rightLowerArm', wrist_r: 'rightHand',
  hip_l: 'leftUpperLeg', knee_l: 'leftLowerLeg', ankle_l: 'leftFoot',
  hip_r: 'rightUpperLeg', knee_r: 'rightLowerLeg', ankle_r: 'rightFoot',
};
const PARENT = {
  spine: 'pelvis', chest: 'spine', neck: 'chest', head: 'neck',
  shoulder_l: 'chest', elbow_l: 'shoulder_l', wrist_l: 'elbow_l',
  shoulder_r: 'chest', elbow_r: 'shoulder_r', wrist_r: 'elbow_r',
  hip_l: 'pelvis', knee_l: 'hip_l', ankle_l: 'knee_l',
  hip_r: 'pelvis', knee_r: 'hip_r', ankle_r: 'knee_r',
};
const JOINTS = ['pelvis', 'spine', 'chest', 'neck', 'head', 'head_top',
  'shoulder_l', 'elbow_l', 'wrist_l', 'hand_tip_l', 'shoulder_r', 'elbow_r', 'wrist_r', 'hand_tip_r',
  'hip_l', 'knee_l', 'ankle_l', 'toe_tip_l', 'hip_r', 'knee_r', 'ankle_r', 'toe_tip_r'];

/**
 * A VRM Animation (VRMC_vrm_animation 1.0) made here: the mannequin's T-pose
 * skeleton (metres, facing +Z, rest rotations the identity) and one second
 * from the rest to a pose given as local rotations by canonical joint.
 */
function vrmaBytes(pose) {
  const m = mannequin('t', 0.05);
  const at = (n) => new THREE.Vector3().fromArray(m.joints, 3 * JOINTS.indexOf(n));
  const names = Object.keys(VRMA_BONES);
  const nodes = names.map((n) => {
    const t = PARENT[n] ? at(n).sub(at(PARENT[n])) : at(n);
    const children = names.filter((c) => PARENT[c] === n).map((c) => names.indexOf(c));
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
  const times = add([0, 1], 'SCALAR', 2);
  accessors[times].min = [0];
  accessors[times].max = [1];
  const samplers = [];
  const channels = [];
  for (const [joint, q] of Object.entries(pose)) {
    samplers.push({ input: times, output: add([0, 0, 0, 1, ...q.toArray()], 'VEC4', 2), interpolation: 'LINEAR' });
    channels.push({ sampler: samplers.length - 1, target: { node: names.indexOf(joint), path: 'rotation' } });
  }
  const humanBones = Object.fromEntries(names.map((n, i) => [VRMA_BONES[n], { node: i }]));
  const bin = new Uint8Array(new Float32Array(floats).buffer);
  const json = {
    asset: { version: '2.0', generator: 'isorig tests' },
    extensionsUsed: ['VRMC_vrm_animation'],
    extensions: { VRMC_vrm_animation: { specVersion: '1.0', humanoid: { humanBones } } },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes,
    animations: [{ name: 'pose', channels, samplers }],
    accessors,
    bufferViews: views,
    buffers: [{ byteLength: bin.length }],
  };
  let text = new TextEncoder().encode(JSON.stringify(json));
  const pad = (a, fill) => {
    const out = new Uint8Array(Math.ceil(a.length / 4) * 4).fill(fill);
    out.set(a);
    return out;
  };
  text = pad(text, 0x20);
  const body = pad(bin, 0);
  const out = new Uint8Array(12 + 8 + text.length + 8 + body.length);
  const dv = new DataView(out.buffer);
  dv.setUint32(0, 0x46546c67, true);
  dv.setUint32(4, 2, true);
  dv.setUint32(8, out.length, true);
  dv.setUint32(12, text.length, true);
  dv.setUint32(16, 0x4e4f534a, true);
  out.set(text, 20);
  dv.setUint32(20 + text.length, body.length, true);
  dv.setUint32(24 + text.length, 0x004e4942, true);
  out.set(body, 28 + text.length);
  return out;
}

describe('VRM Animation on the exported VRM', () => {
  it('plays a VRMA made by the test: bones where the animation puts them', async () => {
    const axis = (x, y, z, deg) => new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(x, y, z), THREE.MathUtils.degToRad(deg));
    // Left arm lowered 60°, left elbow bent 45° forwards, right thigh 30° forwards, right knee 50° back.
    const pose = {
      shoulder_l: axis(0, 0, 1, -60),
      elbow_l: axis(0, 1, 0, -45),
      hip_r: axis(1, 0, 0, -30),
      knee_r: axis(1, 0, 0, 50),
    };
    // The bones' directions in VRM's T-pose, turned: a VRMA's rotations are
    // relative to it, and every VRM the tool writes is bound in it (arms
    // along +X on the left, legs straight down), whatever pose it was rigged in.
    const out = new THREE.Vector3(1, 0, 0);
    const down = new THREE.Vector3(0, -1, 0);
    const expected = {
      leftUpperArm: out.clone().applyQuaternion(pose.shoulder_l),
      leftLowerArm: out.clone().applyQuaternion(pose.elbow_l).applyQuaternion(pose.shoulder_l),
      rightUpperLeg: down.clone().applyQuaternion(pose.hip_r),
      rightLowerLeg: down.clone().applyQuaternion(pose.knee_r).applyQuaternion(pose.hip_r),
    };
    const child = { leftUpperArm: 'leftLowerArm', leftLowerArm: 'leftHand', rightUpperLeg: 'rightLowerLeg', rightLowerLeg: 'rightFoot' };
    const vrma = await loadVrm(vrmaBytes(pose));
    const animation = vrma.userData.vrmAnimations?.[0];
    expect(animation).toBeDefined();
    const errors = {};
    for (const restPose of ['t', 'a']) {
      const vrm = (await loadVrm(vrmBytes(restPose))).userData.vrm;
      const clip = createVRMAnimationClip(animation, vrm);
      expect(clip.tracks.length).toBeGreaterThanOrEqual(4);
      const mixer = new THREE.AnimationMixer(vrm.scene);
      // Held at its last key (a looping action at its duration is back at 0).
      const action = mixer.clipAction(clip).setLoop(THREE.LoopOnce, 1);
      action.clampWhenFinished = true;
      action.play();
      mixer.setTime(1);
      vrm.update(0);
      vrm.scene.updateMatrixWorld(true);
      const at = (n) => vrm.humanoid.getRawBoneNode(n).getWorldPosition(new THREE.Vector3());
      errors[restPose] = Object.fromEntries(Object.entries(expected).map(([bone, dir]) => {
        const got = at(child[bone]).sub(at(bone)).normalize();
        return [bone, THREE.MathUtils.radToDeg(got.angleTo(dir))];
      }));
    }
    console.log('VRMA bone-direction error (degrees), T-pose VRM:', JSON.stringify(errors.t), 'A-pose VRM (brought to the T-pose):', JSON.stringify(errors.a));
    for (const [bone, e] of Object.entries(errors.t)) expect(e, bone).toBeLessThan(1);
    // Rigged in an A-pose, the VRM is bound in the T-pose too.
    for (const [bone, e] of Object.entries(errors.a)) expect(e, bone).toBeLessThan(1);
  });
});
