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
import { vrmaFile } from '../e2e/clip-files.js';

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

/**
 * A VRM Animation made here: the mannequin's T-pose skeleton and one second
 * from the rest to a pose given as local rotations by canonical joint.
 */
function vrmaBytes(pose) {
  const rotations = Object.fromEntries(Object.entries(pose).map(([joint, q]) => [joint, [0, 0, 0, 1, ...q.toArray()]]));
  return vrmaFile(mannequin('t', 0.05).joints, { name: 'pose', times: [0, 1], rotations });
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
