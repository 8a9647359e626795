// A VRM written by the core (wasm, VRM bone names) loads in three-vrm's
// VRMLoaderPlugin as VRM 1.0 with its humanoid bones, placed as VRM asks
// (metres, facing +Z, feet on the ground), and its normalized bones drive it.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin } from '@pixiv/three-vrm';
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

/** The T-pose mannequin Z up, facing -Y, in centimetres, rigged with VRM names. */
function vrmBytes() {
  const m = mannequin('t', 0.03);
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
