// The rig works: the exported GLB (the core's skinned file) loads in three.js
// as a SkinnedMesh, bends at the left elbow as a left arm should, and passes the
// Khronos validator in the page; the pose preview and the weight view draw.
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp, exportGlb, validateInPage } from './page.js';
import { initSync, mannequin } from '../../web/pkg/isorig_wasm.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

const CANONICAL = [
  'pelvis', 'spine', 'chest', 'neck', 'head', 'head_top',
  'shoulder_l', 'elbow_l', 'wrist_l', 'hand_tip_l',
  'shoulder_r', 'elbow_r', 'wrist_r', 'hand_tip_r',
  'hip_l', 'knee_l', 'ankle_l', 'toe_tip_l',
  'hip_r', 'knee_r', 'ankle_r', 'toe_tip_r',
];

/** The wasm mannequin as binary STL, Z up in centimetres (a non-OBJ input in another frame). */
function humanStl() {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('t', 0.025);
  const p = m.positions;
  const t = m.indices;
  const count = t.length / 3;
  const out = Buffer.alloc(84 + 50 * count);
  out.writeUInt32LE(count, 80);
  for (let i = 0; i < count; i++) {
    for (let k = 0; k < 3; k++) {
      const v = t[3 * i + k];
      const at = 84 + 50 * i + 12 + 12 * k;
      out.writeFloatLE(100 * p[3 * v], at);
      out.writeFloatLE(-100 * p[3 * v + 2], at + 4);
      out.writeFloatLE(100 * p[3 * v + 1], at + 8);
    }
  }
  return out;
}

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

/**
 * In the page: load the GLB with three.js's GLTFLoader, turn `elbowName` by 90°
 * about an axis across the forearm, and measure how far the skinned vertices move
 * (SkinnedMesh.getVertexPosition), in fractions of the height.
 */
function bendElbowInPage(page, bytes, names) {
  return page.evaluate(async ({ b64, names }) => {
    const { THREE, GLTFLoader } = window.isorig.lib;
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const gltf = await new GLTFLoader().parseAsync(data.buffer, '');
    let mesh = null;
    gltf.scene.traverse((o) => { if (o.isSkinnedMesh) mesh = o; });
    if (!mesh) return { skinned: false };
    gltf.scene.updateMatrixWorld(true);
    const bone = (n) => mesh.skeleton.bones.find((b) => b.name === n);
    const world = (n) => bone(n).getWorldPosition(new THREE.Vector3());
    const [shoulder, elbow, wrist, pelvis, neck, shoulderR] = [names.shoulder, names.elbow, names.wrist, names.pelvis, names.neck, names.shoulderR].map(world);
    const count = mesh.geometry.getAttribute('position').count;
    const before = [];
    for (let i = 0; i < count; i++) before.push(mesh.getVertexPosition(i, new THREE.Vector3()));
    const box = new THREE.Box3().setFromPoints(before);
    const height = box.max.y - box.min.y;
    // Axis across the forearm: the body's left-right axis, less its part along the forearm.
    const forearm = wrist.clone().sub(elbow);
    const axis = shoulder.clone().sub(shoulderR);
    axis.addScaledVector(forearm.clone().normalize(), -axis.dot(forearm.clone().normalize())).normalize();
    // The turn is about a world axis: in the parent's frame, on top of the rest rotation.
    const elbowBone = bone(names.elbow);
    const parentWorld = elbowBone.parent.getWorldQuaternion(new THREE.Quaternion());
    const local = axis.clone().applyQuaternion(parentWorld.invert());
    elbowBone.quaternion.premultiply(new THREE.Quaternion().setFromAxisAngle(local, Math.PI / 2));
    gltf.scene.updateMatrixWorld(true);
    mesh.skeleton.update();
    const moved = before.map((p, i) => mesh.getVertexPosition(i, new THREE.Vector3()).distanceTo(p) / height);
    const segment = (p, a, b) => {
      const ab = b.clone().sub(a);
      const t = THREE.MathUtils.clamp(p.clone().sub(a).dot(ab) / ab.lengthSq(), 0, 1);
      return p.distanceTo(a.clone().addScaledVector(ab, t)) / height;
    };
    const pick = (keep) => moved.filter((_, i) => keep(before[i]));
    const hand = pick((p) => p.distanceTo(wrist) / height < 0.035);
    const upperArm = pick((p) => p.distanceTo(shoulder) / height < 0.05);
    const torso = pick((p) => segment(p, pelvis, neck) < 0.08 && segment(p, shoulder, wrist) > 0.12);
    const mean = (a) => a.reduce((s, x) => s + x, 0) / a.length;
    return {
      skinned: true,
      bones: mesh.skeleton.bones.map((b) => b.name),
      forearm: forearm.length() / height,
      hand: { n: hand.length, mean: mean(hand) },
      upperArm: { n: upperArm.length, max: Math.max(...upperArm) },
      torso: { n: torso.length, max: Math.max(...torso) },
    };
  }, { b64: bytes.toString('base64'), names });
}

const NAMES = {
  canonical: { shoulder: 'shoulder_l', elbow: 'elbow_l', wrist: 'wrist_l', pelvis: 'pelvis', neck: 'neck', shoulderR: 'shoulder_r' },
  // three.js drops ':' from node names (PropertyBinding.sanitizeNodeName): the
  // file's `mixamorig:LeftForeArm` is `mixamorigLeftForeArm` once loaded.
  mixamo: {
    shoulder: 'mixamorigLeftArm', elbow: 'mixamorigLeftForeArm', wrist: 'mixamorigLeftHand',
    pelvis: 'mixamorigHips', neck: 'mixamorigNeck', shoulderR: 'mixamorigRightArm',
  },
};

/** Node names of a GLB, as written (from its JSON chunk). */
function nodeNames(bytes) {
  const length = bytes.readUInt32LE(12);
  return JSON.parse(bytes.subarray(20, 20 + length).toString('utf8')).nodes.map((n) => n.name);
}

test('the exported GLB is a working rig: skinned, named, bends at the left elbow, valid', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  for (const bones of ['canonical', 'mixamo']) {
    const { name, bytes } = await exportGlb(page, bones);
    expect(name).toBe('mannequin-a.glb');
    writeFileSync(shot(`mannequin-${bones}.glb`), bytes);
    const report = await validateInPage(page, bytes);
    expect(report.errors, JSON.stringify(report.messages)).toBe(0);
    expect(report.warnings, JSON.stringify(report.messages)).toBe(0);

    const r = await bendElbowInPage(page, bytes, NAMES[bones]);
    console.log(bones, JSON.stringify({ ...r, bones: undefined }));
    expect(r.skinned).toBe(true);
    if (bones === 'canonical') expect([...r.bones].sort()).toEqual([...CANONICAL].sort());
    else {
      expect(r.bones).toHaveLength(25);
      const written = nodeNames(bytes);
      for (const n of ['Hips', 'LeftForeArm', 'RightUpLeg', 'LeftShoulder']) {
        expect(written).toContain(`mixamorig:${n}`);
        expect(r.bones).toContain(`mixamorig${n}`);
      }
    }
    // A 90° turn moves a point at forearm length from the elbow by √2 × that length.
    expect(r.hand.n).toBeGreaterThan(20);
    expect(r.hand.mean / r.forearm, JSON.stringify(r)).toBeGreaterThan(1.1);
    expect(r.hand.mean / r.forearm, JSON.stringify(r)).toBeLessThan(1.6);
    // The upper arm near the shoulder and the torso stay (in fractions of the height).
    expect(r.upperArm.n).toBeGreaterThan(20);
    expect(r.upperArm.max, JSON.stringify(r)).toBeLessThan(0.005);
    expect(r.torso.n).toBeGreaterThan(100);
    expect(r.torso.max, JSON.stringify(r)).toBeLessThan(0.002);
  }
  expect(errors).toEqual([]);
});

test('an STL (not OBJ) exports a skinned VRM too', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  await page.locator('#file').setInputFiles({ name: 'tee.stl', mimeType: 'model/stl', buffer: humanStl() });
  await expect(page.locator('#model-name')).toHaveText('tee.stl');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  const { name, bytes } = await exportGlb(page, 'vrm');
  expect(name).toBe('tee.vrm');
  const length = bytes.readUInt32LE(12);
  const gltf = JSON.parse(bytes.subarray(20, 20 + length).toString('utf8'));
  expect(gltf.extensions.VRMC_vrm.specVersion).toBe('1.0');
  expect(gltf.extensions.VRMC_vrm.humanoid.humanBones.leftLowerArm.node).toBe(gltf.nodes.findIndex((n) => n.name === 'leftLowerArm'));
  expect(gltf.skins).toHaveLength(1);
  const names = gltf.nodes.map((n) => n.name);
  for (const n of ['hips', 'leftLowerArm', 'rightUpperLeg']) expect(names).toContain(n);
  const attributes = gltf.meshes[0].primitives[0].attributes;
  expect(Object.keys(attributes)).toEqual(expect.arrayContaining(['POSITION', 'JOINTS_0', 'WEIGHTS_0']));
  const report = await validateInPage(page, bytes);
  expect(report.errors).toBe(0);
  expect(report.warnings).toBe(0);
  expect(errors).toEqual([]);
});

test('pose preview: sliders, wave and walk, reset; overlays follow the skeleton', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  expect(await page.evaluate(() => Boolean(window.isorig.viewer.skinned))).toBe(true);
  await page.locator('#xray').uncheck();
  // A slider bends the left knee; the knee marker stays on its bone, the ankle marker moves.
  const ankleBefore = await page.evaluate(() => window.isorig.viewer.layers.skeleton.getObjectByName('ankle_l').position.toArray());
  await page.locator('#dof-knee_l').fill('90');
  await expect(page.locator('body')).toHaveAttribute('data-posed', 'true');
  const follow = await page.evaluate(() => {
    const { viewer } = window.isorig;
    const marker = viewer.layers.skeleton.getObjectByName('ankle_l').position;
    const bone = viewer.bones.get('ankle_l').getWorldPosition(marker.clone());
    return { gap: marker.distanceTo(bone), ankle: marker.toArray(), features: viewer.layers.features.visible };
  });
  expect(follow.gap).toBeLessThan(1e-5);
  expect(Math.hypot(...follow.ankle.map((x, i) => x - ankleBefore[i]))).toBeGreaterThan(0.2);
  expect(follow.features).toBe(false);

  await page.locator('#motion-walk').click();
  await expect(page.locator('body')).toHaveAttribute('data-motion', 'walk');
  await page.waitForTimeout(300);
  await page.locator('#motion-stop').click();
  await expect(page.locator('body')).not.toHaveAttribute('data-motion', 'walk');
  await page.locator('#motion-wave').click();
  await expect(page.locator('body')).toHaveAttribute('data-motion', 'wave');
  await page.waitForTimeout(300);
  await page.screenshot({ path: shot('wave.png') });
  // One moment of the walk, for the picture.
  await page.evaluate(() => window.isorig.pose.motion('walk', 0.3));
  await page.waitForTimeout(200);
  const drawn = await page.evaluate(() => window.isorig.viewer.drawnPixels());
  expect(drawn.count / drawn.total).toBeGreaterThan(0.03);
  await page.screenshot({ path: shot('walk.png') });
  // From the character's left, in x-ray: the skeleton overlay on the posed bones.
  await page.locator('#xray').check();
  await page.evaluate(() => {
    const { viewer, frame } = window.isorig;
    const sphere = viewer.mesh.geometry.boundingSphere;
    viewer.frame(sphere, frame.up, frame.left.clone().addScaledVector(frame.forward, 0.25).normalize());
  });
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('walk-side.png') });

  await page.locator('#pose-reset').click();
  await expect(page.locator('body')).toHaveAttribute('data-posed', 'false');
  const back = await page.evaluate(() => {
    const { viewer, lastResult } = window.isorig;
    const j = lastResult.names.indexOf('ankle_l');
    const marker = viewer.layers.skeleton.getObjectByName('ankle_l').position;
    return marker.distanceTo(marker.clone().fromArray(lastResult.joints, 3 * j));
  });
  expect(back).toBeLessThan(1e-6);
  expect(await page.locator('#dof-knee_l').inputValue()).toBe('0');
  expect(errors).toEqual([]);
});

test('weight view: the left forearm from 0 to 1; a click on a joint chooses it', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  await page.locator('#weight-bone').selectOption('elbow_l');
  await page.locator('#weights').check();
  await expect(page.locator('.distance-legend')).toContainText('influence of elbow_l');
  const colours = await page.evaluate(() => {
    const { viewer, lastResult } = window.isorig;
    const { THREE } = window.isorig.lib;
    const geometry = viewer.skinned.geometry;
    const colour = geometry.getAttribute('color');
    const position = geometry.getAttribute('position');
    const at = (n) => new THREE.Vector3().fromArray(lastResult.joints, 3 * lastResult.names.indexOf(n));
    // The forearm's middle is bright (weight 1, viridis yellow), the torso dark (0, purple).
    const mid = at('elbow_l').lerp(at('wrist_l'), 0.5);
    const chest = at('chest');
    let best = [Infinity, 0];
    let far = [Infinity, 0];
    const p = new THREE.Vector3();
    for (let i = 0; i < position.count; i++) {
      p.fromBufferAttribute(position, i);
      if (p.distanceTo(mid) < best[0]) best = [p.distanceTo(mid), i];
      if (p.distanceTo(chest) < far[0]) far = [p.distanceTo(chest), i];
    }
    const rgb = (i) => [colour.getX(i), colour.getY(i), colour.getZ(i)];
    return { forearm: rgb(best[1]), chest: rgb(far[1]), material: viewer.skinned.material.type };
  });
  expect(colours.material).toBe('MeshLambertMaterial');
  expect(colours.forearm[0] + colours.forearm[1]).toBeGreaterThan(1.5); // yellow
  expect(colours.chest[1]).toBeLessThan(0.1); // dark purple
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('weights-forearm.png') });

  // Click on the right knee's marker.
  const knee = await page.evaluate(() => {
    const { viewer } = window.isorig;
    const joint = viewer.layers.skeleton.getObjectByName('knee_r');
    const p = joint.getWorldPosition(joint.position.clone()).project(viewer.camera);
    const rect = viewer.canvas.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  });
  await page.mouse.click(knee.x, knee.y);
  await expect(page.locator('#weight-bone')).toHaveValue('knee_r');
  await expect(page.locator('.distance-legend')).toContainText('influence of knee_r');
  await page.locator('#weights').uncheck();
  await expect(page.locator('.distance-legend')).toBeHidden();
  expect(errors).toEqual([]);
});

test('edit joints: drag the left elbow, re-bind; preview and export use the edited rig', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  const screen = (name) => page.evaluate((n) => {
    const { viewer } = window.isorig;
    const joint = viewer.layers.skeleton.getObjectByName(n);
    const p = joint.getWorldPosition(joint.position.clone()).project(viewer.camera);
    const rect = viewer.canvas.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height };
  }, name);
  // The elbow's place in the file: its node's world position (nodes are
  // translated and turned in their parent's frame).
  const elbow = (glb) => {
    const length = glb.readUInt32LE(12);
    const { nodes } = JSON.parse(glb.subarray(20, 20 + length).toString('utf8'));
    const parent = new Map(nodes.flatMap((n, i) => (n.children ?? []).map((c) => [c, i])));
    const turn = ([x, y, z, w], v) => {
      // v + 2w (q × v) + 2 q × (q × v), q = (x, y, z)
      const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
      const t = cross([x, y, z], v).map((c) => 2 * c);
      const u = cross([x, y, z], t);
      return v.map((c, k) => c + w * t[k] + u[k]);
    };
    let p = [0, 0, 0];
    for (let i = nodes.findIndex((n) => n.name === 'elbow_l'); i !== undefined; i = parent.get(i)) {
      p = turn(nodes[i].rotation ?? [0, 0, 0, 1], p).map((c, k) => c + (nodes[i].translation ?? [0, 0, 0])[k]);
    }
    return p;
  };
  const before = elbow((await exportGlb(page, 'canonical')).bytes);
  const cameraBefore = await page.evaluate(() => window.isorig.viewer.camera.position.toArray());
  await page.locator('#edit-joints').check();
  const at = await screen('elbow_l');
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + 15, at.y - 25, { steps: 5 });
  await page.mouse.up();
  await expect(page.locator('body')).toHaveAttribute('data-edited', 'true');
  // The drag moved the joint, not the camera.
  expect(await page.evaluate(() => window.isorig.viewer.camera.position.toArray())).toEqual(cameraBefore);
  const moved = await page.evaluate(() => {
    const { lastResult, joints } = window.isorig;
    const j = lastResult.names.indexOf('elbow_l');
    return Math.hypot(...[0, 1, 2].map((k) => joints[3 * j + k] - lastResult.joints[3 * j + k]));
  });
  expect(moved).toBeGreaterThan(0.02);
  await page.locator('#rebind').click();
  await expect(page.locator('body')).toHaveAttribute('data-rebinds', '1');
  const after = elbow((await exportGlb(page, 'canonical')).bytes);
  expect(Math.hypot(...after.map((x, i) => x - before[i]))).toBeGreaterThan(0.02);
  // Another naming is bound to the edited joints too.
  const mixamo = (await exportGlb(page, 'mixamo')).bytes;
  expect(nodeNames(mixamo)).toContain('mixamorig:LeftForeArm');
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#export-json').click()]);
  const skeleton = JSON.parse(readFileSync(await json.path(), 'utf8'));
  expect(skeleton.edited).toBe(true);
  await page.locator('#weight-bone').selectOption('shoulder_l');
  await page.locator('#weights').check();
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('edited-elbow-weights.png') });
  expect(errors).toEqual([]);
});
