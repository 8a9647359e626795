// Clips in the page: a clip file dropped on (or picked for) the rigged
// character plays on it, retargeted (lib/clips.js, lib/retarget.js): a GLB
// with Mixamo names (with and without `mixamorig:`) authored on the T-pose
// mannequin, a BVH with CMU-style names and a VRM Animation written by the
// tests. The rig's bones point where the clip's own skeleton's point; play,
// pause and the timeline move the pose; the export carries the clip as glTF
// animation channels that GLTFLoader reads back; bad clips say why in words.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp, exportGlb } from './page.js';
import validator from 'gltf-validator';
import { initSync, mannequin, rig_arrays_with_joints } from '../../web/pkg/isorig_wasm.js';
import { PERIOD, bvhText, vrmaBytes } from './clip-files.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

function tPose() {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  return mannequin('t', 0.025);
}

/** Drop a file on the view, as a user dragging it from the desktop. */
async function dropFile(page, name, bytes) {
  const dataTransfer = await page.evaluateHandle(({ b64, name }) => {
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const dt = new DataTransfer();
    dt.items.add(new File([data], name));
    return dt;
  }, { b64: Buffer.from(bytes).toString('base64'), name });
  await page.dispatchEvent('#viewport', 'drop', { dataTransfer });
}

/**
 * In the page: the clip file read again by the library (its own skeleton and
 * clip, as the page read it), played on that skeleton; the page's rig put at
 * the same times through the timeline (an `input` on #clip-time); every rig
 * bone with a counterpart (by role) compared by direction to its child.
 */
function compareInPage(page, name, bytes, times) {
  return page.evaluate(async ({ b64, name, times }) => {
    const { THREE, retarget, clips } = window.isorig.lib;
    const { viewer } = window.isorig;
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const read = await clips.readClipFile(name, data);
    const S = read.source;
    const byRole = retarget.bonesByRole(S);
    const joints = new Set(retarget.jointsUnder(S));
    const pairs = [];
    for (const bone of viewer.skinned.skeleton.bones) {
      const child = retarget.mainChild(bone);
      const sb = byRole.get(retarget.roleOf(bone.name));
      // A clip skeleton without our end joints (a BVH's unnamed end sites): its bone's own child.
      const sc = child && sb && (byRole.get(retarget.roleOf(child.name)) ?? retarget.mainChild(sb, joints));
      if (sb && sc) pairs.push([bone, child, sb, sc]);
    }
    const mixer = new THREE.AnimationMixer(S);
    mixer.clipAction(read.clips[0]).play();
    const dir = (a, b) => b.getWorldPosition(new THREE.Vector3()).sub(a.getWorldPosition(new THREE.Vector3())).normalize();
    const slider = document.getElementById('clip-time');
    // How far the hips leave their rest height, in heights of the body: the clips bob by 3 % of the legs.
    const { lastResult } = window.isorig;
    const joint = (n) => new THREE.Vector3().fromArray(lastResult.joints, 3 * lastResult.names.indexOf(n));
    const height = joint('head_top').distanceTo(joint('ankle_l'));
    let hipsRise = 0;
    const angles = [];
    const byBone = {};
    for (const t of times) {
      slider.value = String(t);
      slider.dispatchEvent(new Event('input'));
      mixer.setTime(t);
      S.updateMatrixWorld(true);
      viewer.rig.updateMatrixWorld(true);
      const pelvis = viewer.bones.get('pelvis').getWorldPosition(new THREE.Vector3());
      hipsRise = Math.max(hipsRise, Math.abs(pelvis.y - joint('pelvis').y) / height);
      for (const [b, c, sb, sc] of pairs) {
        const a = THREE.MathUtils.radToDeg(dir(b, c).angleTo(dir(sb, sc)));
        angles.push(a);
        byBone[b.name] = Math.max(byBone[b.name] ?? 0, a);
      }
    }
    mixer.stopAllAction();
    const mean = angles.reduce((x, y) => x + y, 0) / angles.length;
    return { mean, max: Math.max(...angles), n: angles.length, pairs: pairs.length, byBone, hipsRise };
  }, { b64: Buffer.from(bytes).toString('base64'), name, times });
}

/** World position of a rig bone, now. */
const boneAt = (page, name) => page.evaluate((n) => window.isorig.viewer.bones.get(n).getWorldPosition(new window.isorig.lib.THREE.Vector3()).toArray(), name);
const gap = (a, b) => Math.hypot(...a.map((x, i) => x - b[i]));
const TIMES = Array.from({ length: 11 }, (_, i) => 0.05 + 0.1 * i);

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

test('a Mixamo-named GLB clip dropped on the rig plays; play, pause and the timeline move it', async ({ page }) => {
  test.setTimeout(180_000);
  const t = tPose();
  const source = rig_arrays_with_joints(t.positions, t.indices, t.joints, 'mixamo');
  const errors = await openApp(page, { consoleErrors: true });
  // Authored in the page on the T-pose rig (body-frame turns put on its rest frames), baked into its GLB.
  const files = await page.evaluate(async (b64) => {
    const { THREE, GLTFLoader, retarget, bake } = window.isorig.lib;
    const glb = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const gltf = await new GLTFLoader().parseAsync(glb.slice().buffer, '');
    const S = gltf.scene;
    const rest = retarget.restRotations(S);
    const bone = (n) => S.getObjectByName(`mixamorig${n}`);
    const left = new THREE.Vector3(1, 0, 0);
    const up = new THREE.Vector3(0, 1, 0);
    const forward = new THREE.Vector3(0, 0, 1);
    const moves = [
      ['LeftUpLeg', left, (s) => -35 * s], ['RightUpLeg', left, (s) => 35 * s],
      ['LeftLeg', left, (s) => 10 + 50 * Math.max(0, -s)], ['RightLeg', left, (s) => 10 + 50 * Math.max(0, s)],
      ['LeftArm', forward, () => -65], ['LeftArm', left, (s) => 30 * s], ['LeftForeArm', up, (s) => -40 - 20 * s],
      ['RightArm', forward, (s) => 50 - 20 * s], ['RightForeArm', up, (s) => 60 + 30 * s],
      ['Spine1', left, () => 8], ['Spine2', up, (s) => 12 * s], ['Neck', left, (s) => -10 * s],
    ];
    const times = Array.from({ length: 34 }, (_, i) => (i * 1.1) / 33);
    const perBone = new Map();
    for (const time of times) {
      const s = Math.sin((2 * Math.PI * time) / 1.1);
      const turns = new Map();
      for (const [name, axis, f] of moves) {
        const q = new THREE.Quaternion().setFromAxisAngle(axis, THREE.MathUtils.degToRad(f(s)));
        turns.set(name, (turns.get(name) ?? new THREE.Quaternion()).multiply(q));
      }
      for (const [name, turn] of turns) {
        const b = bone(name);
        const local = retarget.onRest(turn, b.quaternion, rest.get(b.parent) ?? new THREE.Quaternion());
        if (!perBone.has(name)) perBone.set(name, []);
        perBone.get(name).push(...local.toArray());
      }
    }
    const tracks = [...perBone].map(([name, values]) => new THREE.QuaternionKeyframeTrack(`mixamorig${name}.quaternion`, times, values));
    const hips = bone('Hips').position;
    tracks.push(new THREE.VectorKeyframeTrack('mixamorigHips.position', times,
      times.flatMap((x) => [hips.x, hips.y - 0.03 * Math.abs(Math.sin((2 * Math.PI * x) / 1.1)), hips.z + 0.2 * x])));
    const clip = new THREE.AnimationClip('walk and wave', 1.1, tracks);
    const withPrefix = bake.bakeAnimation(glb, clip, bake.nodeIndices(gltf));
    // The same file with the names Mixamo's FBX-to-glTF conversions often give: no prefix.
    const { json, bin } = bake.parseGlb(withPrefix);
    for (const n of json.nodes) if (n.name) n.name = n.name.replace(/^mixamorig:/, '');
    const bare = bake.writeGlb(json, bin);
    const b = (u8) => btoa(Array.from(u8, (c) => String.fromCharCode(c)).join(''));
    return { withPrefix: b(withPrefix), bare: b(bare) };
  }, Buffer.from(source).toString('base64'));
  const withPrefix = Buffer.from(files.withPrefix, 'base64');
  const bare = Buffer.from(files.bare, 'base64');
  const report = await validator.validateBytes(new Uint8Array(withPrefix));
  expect(report.issues.numErrors, JSON.stringify(report.issues.messages.slice(0, 5))).toBe(0);
  expect(report.issues.numWarnings, JSON.stringify(report.issues.messages.slice(0, 5))).toBe(0);

  await dropFile(page, 'walk-and-wave.glb', withPrefix);
  await expect(page.locator('body')).toHaveAttribute('data-clip', 'walk and wave');
  await expect(page.locator('body')).toHaveAttribute('data-clip-state', 'playing');
  await expect(page.locator('#clip-name')).toHaveText('walk and wave');
  await expect(page.locator('#clip-info')).toContainText('glTF from walk-and-wave.glb; drives 17 of 17 bones of the rig');
  // The mesh shown is still the A-pose mannequin: the GLB was taken as a clip, not rigged.
  await expect(page.locator('#model-name')).toHaveText('mannequin-a');
  await page.waitForTimeout(400);
  await page.screenshot({ path: shot('clip-mixamo.png') });
  await page.locator('#clip-panel').screenshot({ path: shot('clip-panel.png') });

  // Pause: the time and the pose hold.
  await page.locator('#clip-play').click();
  await expect(page.locator('body')).toHaveAttribute('data-clip-state', 'paused');
  const held = await page.evaluate(() => window.isorig.clips.time);
  const handHeld = await boneAt(page, 'wrist_l');
  await page.waitForTimeout(300);
  expect(await page.evaluate(() => window.isorig.clips.time)).toBe(held);
  expect(gap(await boneAt(page, 'wrist_l'), handHeld)).toBe(0);
  // The timeline moves the pose, and the clock says where.
  await page.locator('#clip-time').fill(String((held + 0.4) % 1.1));
  await expect(page.locator('#clip-clock')).toHaveText(`${((held + 0.4) % 1.1).toFixed(2)} / 1.10 s`);
  expect(gap(await boneAt(page, 'wrist_l'), handHeld)).toBeGreaterThan(0.02);
  // Play again: the time runs.
  await page.locator('#clip-play').click();
  await expect(page.locator('body')).toHaveAttribute('data-clip-state', 'playing');
  await page.waitForTimeout(300);
  expect(await page.evaluate(() => window.isorig.clips.time)).not.toBe((held + 0.4) % 1.1);

  const r = await compareInPage(page, 'walk-and-wave.glb', withPrefix, TIMES);
  console.log(`Mixamo GLB (mixamorig:) on the A-pose rig: mean ${r.mean.toFixed(2)}°, max ${r.max.toFixed(2)}° over ${r.n} (${r.pairs} bones)`);
  expect(r.pairs).toBe(17);
  expect(r.mean, JSON.stringify(r.byBone)).toBeLessThan(5);
  expect(r.hipsRise).toBeLessThan(0.05);
  expect(r.max, JSON.stringify(r.byBone)).toBeLessThan(15);

  await dropFile(page, 'walk-and-wave-bare.glb', bare);
  await expect(page.locator('#clip-select option')).toHaveCount(4);
  await expect(page.locator('#clip-select')).toContainText('walk-and-wave-bare.glb');
  const rb = await compareInPage(page, 'walk-and-wave-bare.glb', bare, TIMES);
  console.log(`Mixamo GLB (bare names): mean ${rb.mean.toFixed(2)}°, max ${rb.max.toFixed(2)}°`);
  expect(rb.pairs).toBe(17);
  expect(rb.mean).toBeLessThan(5);
  expect(errors).toEqual([]);
});

test('a BVH with CMU-style names plays, says which bones found no match, and exports baked in', async ({ page }) => {
  test.setTimeout(180_000);
  const bvh = Buffer.from(bvhText(tPose().joints));
  const errors = await openApp(page, { consoleErrors: true });
  await dropFile(page, 'cmu-walk.bvh', bvh);
  await expect(page.locator('body')).toHaveAttribute('data-clip-state', 'playing');
  await expect(page.locator('#clip-info')).toContainText('BVH from cmu-walk.bvh; drives 17 of 17 bones of the rig');
  await expect(page.locator('#clip-info')).not.toContainText('Not driven');
  await expect(page.locator('#clip-info')).toContainText('LHipJoint');
  await expect(page.locator('#clip-info')).toContainText('Neck1');
  const r = await compareInPage(page, 'cmu-walk.bvh', bvh, TIMES);
  console.log(`BVH (CMU names, cm) on the A-pose rig: mean ${r.mean.toFixed(2)}°, max ${r.max.toFixed(2)}° over ${r.n} (${r.pairs} bones)`, JSON.stringify(r.byBone));
  // Every rig bone with a child: the hands, feet and head aimed at the BVH's end sites and toes.
  expect(r.pairs).toBe(17);
  expect(r.mean, JSON.stringify(r.byBone)).toBeLessThan(5);
  expect(r.hipsRise).toBeLessThan(0.05);
  expect(r.max, JSON.stringify(r.byBone)).toBeLessThan(15);
  await page.screenshot({ path: shot('clip-bvh.png') });

  // Export with the clip: animation channels on our joints, valid, read back by GLTFLoader.
  await page.locator('#clip-play').click();
  await page.locator('#clip-time').fill('0.35');
  for (const bones of ['canonical', 'mixamo', 'vrm']) {
    const { name, bytes } = await exportGlb(page, bones);
    const length = bytes.readUInt32LE(12);
    const gltf = JSON.parse(bytes.subarray(20, 20 + length).toString('utf8'));
    expect(gltf.animations, name).toHaveLength(1);
    const channels = gltf.animations[0].channels;
    const joints = new Set(gltf.skins[0].joints);
    expect(channels.filter((c) => c.target.path === 'rotation' && joints.has(c.target.node)).length).toBe(joints.size);
    expect(channels.filter((c) => c.target.path === 'translation')).toHaveLength(1);
    const report = await validator.validateBytes(new Uint8Array(bytes));
    expect(report.issues.numErrors, `${bones}: ${JSON.stringify(report.issues.messages.slice(0, 5))}`).toBe(0);
    expect(report.issues.numWarnings, `${bones}: ${JSON.stringify(report.issues.messages.slice(0, 5))}`).toBe(0);
    // Read back: the clip on the exported file puts its bones where the preview has them.
    const back = await page.evaluate(async ({ b64, t }) => {
      const { THREE, GLTFLoader, retarget } = window.isorig.lib;
      const { viewer } = window.isorig;
      const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const file = await new GLTFLoader().parseAsync(data.buffer, '');
      const clip = file.animations[0];
      const mixer = new THREE.AnimationMixer(file.scene);
      mixer.clipAction(clip).play();
      mixer.setTime(t);
      file.scene.updateMatrixWorld(true);
      const byRole = retarget.bonesByRole(file.scene);
      const dir = (a, b) => b.getWorldPosition(new THREE.Vector3()).sub(a.getWorldPosition(new THREE.Vector3())).normalize();
      const angles = [];
      for (const bone of viewer.skinned.skeleton.bones) {
        const child = retarget.mainChild(bone);
        const fb = byRole.get(retarget.roleOf(bone.name));
        const fc = child && byRole.get(retarget.roleOf(child.name));
        if (fb && fc) angles.push(THREE.MathUtils.radToDeg(dir(bone, child).angleTo(dir(fb, fc))));
      }
      return { name: clip.name, duration: clip.duration, tracks: clip.tracks.length, n: angles.length, max: Math.max(...angles) };
    }, { b64: bytes.toString('base64'), t: 0.35 });
    console.log(`export ${bones}: ${back.tracks} tracks, read back ${back.n} bones, max ${back.max.toFixed(2)}° from the preview`);
    expect(back.name).toBe('cmu-walk');
    expect(Math.abs(back.duration - PERIOD)).toBeLessThan(0.05);
    expect(back.n).toBeGreaterThanOrEqual(15);
    expect(back.max).toBeLessThan(bones === 'canonical' ? 0.5 : 3);
  }
  // Unticked, the export carries no animation.
  await page.locator('#export-clip').uncheck();
  const plain = (await exportGlb(page, 'canonical')).bytes;
  expect(JSON.parse(plain.subarray(20, 20 + plain.readUInt32LE(12)).toString('utf8')).animations).toBeUndefined();
  expect(errors).toEqual([]);
});

test('a VRM Animation written by the test plays when picked', async ({ page }) => {
  test.setTimeout(120_000);
  const vrma = Buffer.from(vrmaBytes(tPose().joints));
  const errors = await openApp(page, { consoleErrors: true });
  await page.locator('#clip-file').setInputFiles({ name: 'reach.vrma', mimeType: 'application/octet-stream', buffer: vrma });
  await expect(page.locator('body')).toHaveAttribute('data-clip', 'reach and walk');
  await expect(page.locator('#clip-info')).toContainText('VRM Animation from reach.vrma');
  const r = await compareInPage(page, 'reach.vrma', vrma, TIMES);
  console.log(`VRMA on the A-pose rig: mean ${r.mean.toFixed(2)}°, max ${r.max.toFixed(2)}° over ${r.n} (${r.pairs} bones)`);
  // The animation has no bones past the hands, feet and head: every other rig bone with a child.
  expect(r.pairs).toBe(12);
  expect(r.mean, JSON.stringify(r.byBone)).toBeLessThan(5);
  expect(r.hipsRise).toBeLessThan(0.05);
  expect(r.max, JSON.stringify(r.byBone)).toBeLessThan(15);
  await page.screenshot({ path: shot('clip-vrma.png') });
  expect(errors).toEqual([]);
});

test('the built-in walk is a clip: timeline, export; bad clip files say why', async ({ page }) => {
  test.setTimeout(120_000);
  const t = tPose();
  const errors = await openApp(page, { consoleErrors: true });
  await page.locator('#motion-walk').click();
  await expect(page.locator('body')).toHaveAttribute('data-motion', 'walk');
  await expect(page.locator('#clip-select')).toHaveValue('walk');
  await page.locator('#clip-play').click();
  await expect(page.locator('body')).not.toHaveAttribute('data-motion', 'walk');
  // Paused where the walk happened to be: seek to two known times (from
  // where it paused, 0.55 s could fall on a like pose and the test on luck).
  await page.locator('#clip-time').fill('0.05');
  const early = await boneAt(page, 'ankle_l');
  await page.locator('#clip-time').fill('0.55');
  expect(gap(await boneAt(page, 'ankle_l'), early)).toBeGreaterThan(0.02);
  const { bytes } = await exportGlb(page, 'mixamo');
  const gltf = JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString('utf8'));
  expect(gltf.animations[0].name).toBe('walk');
  const report = await validator.validateBytes(new Uint8Array(bytes));
  expect(report.issues.numErrors).toBe(0);
  expect(report.issues.numWarnings).toBe(0);

  // A GLB with no animation, picked as a clip.
  const still = rig_arrays_with_joints(t.positions, t.indices, t.joints, 'mixamo');
  await page.locator('#clip-file').setInputFiles({ name: 'still.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from(still) });
  await expect(page.locator('#message-text')).toHaveText('Could not play still.glb: the file holds no animation.');
  // A BVH whose bones no naming knows.
  const names = Object.fromEntries(['Hips', 'LeftUpLeg', 'RightUpLeg', 'LeftLeg', 'RightLeg', 'LeftFoot', 'RightFoot',
    'LeftToeBase', 'RightToeBase', 'LHipJoint', 'RHipJoint', 'LowerBack', 'Spine', 'Spine1', 'Neck', 'Neck1', 'Head',
    'LeftShoulder', 'RightShoulder', 'LeftArm', 'RightArm', 'LeftForeArm', 'RightForeArm', 'LeftHand', 'RightHand']
    .map((n, i) => [n, `joint${i}`]));
  await dropFile(page, 'numbered.bvh', Buffer.from(bvhText(t.joints, { names })));
  await expect(page.locator('#message-text')).toContainText("Could not play numbered.bvh: no bone of the clip's skeleton matches a bone of the rig");
  // Not a BVH at all.
  await dropFile(page, 'notes.bvh', Buffer.from('just some words\n'));
  await expect(page.locator('#message-text')).toHaveText('Could not play notes.bvh: not a BVH file (it does not start with HIERARCHY).');
  // The walk is still on the rig.
  await expect(page.locator('body')).toHaveAttribute('data-clip', 'walk');
  expect(errors).toEqual([]);
});
