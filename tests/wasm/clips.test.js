// The clip library from Node: bone names of other skeletons mapped to roles
// (lib/bone-names.js), a BVH read and matched against our rig, and a clip
// baked into the core's GLB (lib/bake.js) that the Khronos validator passes
// and three.js reads back.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import validator from 'gltf-validator';
import { initSync, mannequin, rig_arrays_with_joints } from '../../web/pkg/isorig_wasm.js';
// The library's animation entry (`isorig/clips`), as a user imports it.
import {
  bakeAnimation, bonesByRole, jointsUnder, mainChild, matchBones, namingOf, nodeIndices, onRest, parseGlb,
  readClipFile, restRotations, retargetClip, roleOf, writeGlb,
} from '../../web/lib/animation.js';
import { bvhText } from '../e2e/clip-files.js';

beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
});

const load = (bytes) => new GLTFLoader().parseAsync(bytes.slice().buffer, '');

describe('bone names', () => {
  it('maps the common namings to one role each', () => {
    const cases = {
      Hips: ['mixamorig:Hips', 'mixamorigHips', 'Hips', 'hips', 'pelvis', 'Bip01 Pelvis', 'hip', 'mixamorig1_Hips'],
      LeftArm: ['mixamorig:LeftArm', 'LeftArm', 'leftUpperArm', 'shoulder_l', 'lhumerus', 'LeftUpArm', 'lShldr', 'Bip01 L UpperArm', 'Bip01_L_UpperArm', 'upper_arm.L'],
      RightForeArm: ['mixamorigRightForeArm', 'rightLowerArm', 'elbow_r', 'rradius', 'RightLowArm', 'rForeArm', 'Bip01 R Forearm'],
      LeftShoulder: ['LeftShoulder', 'leftShoulder', 'lclavicle', 'LeftCollar', 'lCollar', 'Bip01 L Clavicle'],
      LeftUpLeg: ['LeftUpLeg', 'leftUpperLeg', 'hip_l', 'lfemur', 'lThigh', 'Bip01 L Thigh', 'LeftHip', 'thigh_l'],
      RightLeg: ['RightLeg', 'rightLowerLeg', 'knee_r', 'rtibia', 'RightLowLeg', 'rShin', 'Bip01 R Calf', 'RightKnee'],
      LeftFoot: ['LeftFoot', 'leftFoot', 'ankle_l', 'lfoot', 'LeftAnkle'],
      Spine2: ['Spine2', 'chest', 'upperChest', 'Chest', 'thorax'],
      Head: ['Head', 'head', 'mixamorig:Head', 'Bip01 Head'],
    };
    for (const [role, names] of Object.entries(cases)) {
      for (const name of names) expect(roleOf(name), name).toBe(role);
    }
    // Bones no role is known for keep their name and match nothing on our rig.
    for (const name of ['LHipJoint', 'Neck1', 'LeftHandIndex1', 'ENDSITE', 'Bip01']) expect(roleOf(name)).not.toMatch(/^(Left|Right)?(Hips|Arm|Leg|UpLeg|Head|Neck|Hand)$/);
  });

  it('reads LeftShoulder as the upper arm in a skeleton named after its joints', () => {
    const names = ['Hips', 'LeftHip', 'LeftKnee', 'LeftAnkle', 'LeftShoulder', 'LeftElbow', 'LeftWrist', 'Neck', 'Head'];
    const naming = namingOf(names);
    expect(naming.jointNamed).toBe(true);
    expect(roleOf('LeftShoulder', naming)).toBe('LeftArm');
    expect(roleOf('LeftElbow', naming)).toBe('LeftForeArm');
    expect(namingOf(['LeftShoulder', 'LeftArm', 'LeftForeArm']).jointNamed).toBe(false);
  });
});

describe('skeletons', () => {
  it("aims a bone at a child off its head, not at one on it", () => {
    const bone = (name, x, y, z) => Object.assign(new THREE.Bone(), { name }).translateX(x).translateY(y).translateZ(z);
    const leg = bone('RightLeg', 0, 1, 0);
    const foot = bone('RightFoot', 0, -0.45, 0);
    const copy = bone('RightFoot', 0, 0, 0);
    // Forward and a little up from the ankle: less along the shin than the copy's no direction.
    const toe = bone('RightToeBase', 0, 0.02, 0.12);
    leg.add(foot);
    foot.add(copy, toe);
    leg.updateMatrixWorld(true);
    expect(mainChild(foot)).toBe(toe);
  });
});

describe('clips', () => {
  it('a BVH with CMU-style names matches every limb bone of our rig and names the rest', async () => {
    const t = mannequin('t', 0.04);
    const rig = (await load(rig_arrays_with_joints(t.positions, t.indices, t.joints, 'canonical'))).scene;
    const read = await readClipFile('walk.bvh', new TextEncoder().encode(bvhText(t.joints)));
    expect(read.format).toBe('bvh');
    const report = matchBones(read.source, rig);
    const driven = new Map(report.matched.map((m) => [m.target, m.source]));
    expect(driven.get('shoulder_l')).toBe('LeftArm');
    expect(driven.get('knee_r')).toBe('RightLeg');
    expect(driven.get('chest')).toBe('Spine1');
    expect(report.unused).toEqual(expect.arrayContaining(['LHipJoint', 'RHipJoint', 'LowerBack', 'Neck1']));
    // Our end joints have no bone in a BVH (its end sites have no names).
    expect(report.ends).toEqual(expect.arrayContaining(['hand_tip_l', 'toe_tip_r', 'head_top']));
    // Every bone that moves part of the mesh is driven.
    expect(report.unmatched).toEqual([]);
  });

  it('bakes a retargeted clip into the core GLB: valid, and read back with its keys', async () => {
    const t = mannequin('t', 0.04);
    const a = mannequin('a', 0.04);
    const source = await readClipFile('walk.bvh', new TextEncoder().encode(bvhText(t.joints)));
    for (const bones of ['canonical', 'mixamo', 'vrm']) {
      const glb = rig_arrays_with_joints(a.positions, a.indices, a.joints, bones);
      const target = await load(glb);
      const clip = retargetClip(source.clips[0], source.source, target.scene);
      const baked = bakeAnimation(glb, clip, nodeIndices(target));
      const report = await validator.validateBytes(baked);
      expect(report.issues.numErrors, `${bones}: ${JSON.stringify(report.issues.messages.slice(0, 3))}`).toBe(0);
      expect(report.issues.numWarnings, `${bones}: ${JSON.stringify(report.issues.messages.slice(0, 3))}`).toBe(0);
      // Nor a note the file did not have already (VRM's: the validator does not know VRMC_vrm).
      expect(report.issues.numInfos).toBe((await validator.validateBytes(glb)).issues.numInfos);
      // Everything the core wrote is still there (as JSON: a -0 reads back as 0).
      const before = parseGlb(glb).json;
      const after = parseGlb(baked).json;
      expect(JSON.stringify(after.nodes)).toBe(JSON.stringify(before.nodes));
      expect(JSON.stringify(after.extensions)).toBe(JSON.stringify(before.extensions));
      const back = await load(baked);
      expect(back.animations).toHaveLength(1);
      const got = back.animations[0];
      expect(got.tracks.length).toBe(clip.tracks.length);
      const want = clip.tracks.find((k) => k.name.endsWith('.position'));
      const read = got.tracks.find((k) => k.name === want.name);
      expect(Array.from(read.values).every((v, i) => Math.abs(v - want.values[i]) < 1e-5)).toBe(true);
    }
  });

  it("plays a skinned clip file from its bind pose, not from its nodes' own pose", async () => {
    // A Mixamo-named T-pose rig with a clip, whose nodes are then left in another pose
    // (the hips turned 45° about the vertical, the left arm lowered 50°), as files have them.
    const t = mannequin('t', 0.04);
    const glb = rig_arrays_with_joints(t.positions, t.indices, t.joints, 'mixamo');
    const gltf = await load(glb);
    const S = gltf.scene;
    const rest = restRotations(S);
    const times = Array.from({ length: 12 }, (_, i) => i / 10);
    const axis = new THREE.Vector3(1, 0, 0);
    const tracks = [['LeftUpLeg', -35], ['RightForeArm', 40], ['LeftLeg', 50]].map(([name, deg]) => {
      const bone = S.getObjectByName(`mixamorig${name}`);
      const values = times.flatMap((x) => {
        const turn = new THREE.Quaternion().setFromAxisAngle(axis, THREE.MathUtils.degToRad(deg * Math.sin(3 * x)));
        return onRest(turn, bone.quaternion, rest.get(bone.parent) ?? new THREE.Quaternion()).toArray();
      });
      return new THREE.QuaternionKeyframeTrack(`${bone.name}.quaternion`, times, values);
    });
    // Every other bone keyed at its bind pose, as exported clips do.
    for (const bone of jointsUnder(S)) {
      if (tracks.some((k) => k.name.startsWith(`${bone.name}.`))) continue;
      tracks.push(new THREE.QuaternionKeyframeTrack(`${bone.name}.quaternion`, [0, 1.1], [...bone.quaternion.toArray(), ...bone.quaternion.toArray()]));
    }
    const baked = bakeAnimation(glb, new THREE.AnimationClip('swing', 1.1, tracks), nodeIndices(gltf));
    const { json, bin } = parseGlb(baked);
    const turn = (name, q) => {
      const node = json.nodes.find((n) => n.name === name);
      node.rotation = q.multiply(new THREE.Quaternion().fromArray(node.rotation ?? [0, 0, 0, 1])).toArray();
    };
    turn('mixamorig:Hips', new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), Math.PI / 4));
    turn('mixamorig:LeftArm', new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 0, 1), -THREE.MathUtils.degToRad(50)));
    const file = writeGlb(json, bin);
    const read = await readClipFile('posed.glb', file);
    const a = mannequin('a', 0.04);
    const target = (await load(rig_arrays_with_joints(a.positions, a.indices, a.joints, 'canonical'))).scene;
    const clip = retargetClip(read.clips[0], read.source, target);
    // The file's own clip on the file's own skeleton is the reference.
    const source = (await load(file)).scene;
    const byRole = bonesByRole(source);
    const pairs = jointsUnder(target).flatMap((bone) => {
      const child = mainChild(bone);
      const sb = byRole.get(roleOf(bone.name));
      const sc = child && byRole.get(roleOf(child.name));
      return sb && sc ? [[bone, child, sb, sc]] : [];
    });
    const mS = new THREE.AnimationMixer(source);
    mS.clipAction(read.clips[0]).play();
    const mT = new THREE.AnimationMixer(target);
    mT.clipAction(clip).play();
    const dir = (p, q) => q.getWorldPosition(new THREE.Vector3()).sub(p.getWorldPosition(new THREE.Vector3())).normalize();
    const angles = [];
    for (const x of [0.15, 0.45, 0.75, 1.05]) {
      mS.setTime(x);
      mT.setTime(x);
      source.updateMatrixWorld(true);
      target.updateMatrixWorld(true);
      for (const [b, c, sb, sc] of pairs) angles.push(THREE.MathUtils.radToDeg(dir(b, c).angleTo(dir(sb, sc))));
    }
    const mean = angles.reduce((x, y) => x + y, 0) / angles.length;
    expect(pairs.length).toBe(17);
    expect(mean).toBeLessThan(5);
    expect(Math.max(...angles)).toBeLessThan(15);
  });

  it('says in words what is wrong with a clip file', async () => {
    await expect(readClipFile('a.bvh', new TextEncoder().encode('hello'))).rejects.toThrow('not a BVH file');
    await expect(readClipFile('a.txt', new Uint8Array(4))).rejects.toThrow('not a clip file');
    await expect(readClipFile('a.glb', new Uint8Array(0))).rejects.toThrow('the file is empty');
    const t = mannequin('t', 0.05);
    const still = rig_arrays_with_joints(t.positions, t.indices, t.joints, 'mixamo');
    await expect(readClipFile('still.glb', still)).rejects.toThrow('the file holds no animation');
    await expect(readClipFile('still.vrma', still)).rejects.toThrow('not a VRM Animation');
  });
});
