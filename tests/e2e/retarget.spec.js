// Retargeting (web/retarget.js) in the page with three.js: a clip authored on
// the procedural mannequin rigged in its T-pose with Mixamo names plays on
// the rig extracted from the same mannequin in other poses, its bones
// pointing where the source's point. Also a picture of one frame, the
// skeletons drawn.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp } from './page.js';
import validator from 'gltf-validator';
import { initSync, mannequin, rig_arrays, rig_arrays_with_joints } from '../../web/pkg/isorig_wasm.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

/** Mixamo-named rigs: the T-pose one from the mannequin's exact joints, the others extracted. */
function rigs(poses) {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const t = mannequin('t', 0.025);
  const source = rig_arrays_with_joints(t.positions, t.indices, t.joints, 'mixamo');
  const targets = poses.map((pose) => {
    const m = mannequin(pose, 0.025);
    return { pose, glb: rig_arrays(m.positions, m.indices, 'mixamo', {}, null) };
  });
  return { source, targets };
}

/**
 * In the page: author a walk-and-wave clip on the source rig (body-frame turns
 * put on the rest frames), retarget it onto the target, play both with
 * AnimationMixer and compare every bone's direction (to its child) at times
 * between the keys. Also measures copying the clip by name, for comparison.
 */
function retargetInPage(page, source, target, picture) {
  return page.evaluate(async ({ s64, t64, picture }) => {
    const { THREE, GLTFLoader, retarget } = window.isorig.lib;
    const load = async (b64) => {
      const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      return (await new GLTFLoader().parseAsync(data.buffer, '')).scene;
    };
    const S = await load(s64);
    const T = await load(t64);
    const rest = retarget.restRotations(S);
    const bone = (scene, n) => scene.getObjectByName(`mixamorig${n}`);
    const left = new THREE.Vector3(1, 0, 0);
    const up = new THREE.Vector3(0, 1, 0);
    const forward = new THREE.Vector3(0, 0, 1);
    // Turns in degrees about body axes, as functions of the phase.
    const moves = [
      ['LeftUpLeg', left, (s) => -35 * s], ['RightUpLeg', left, (s) => 35 * s],
      ['LeftLeg', left, (s) => 10 + 50 * Math.max(0, -s)], ['RightLeg', left, (s) => 10 + 50 * Math.max(0, s)],
      ['LeftArm', forward, () => -65], ['LeftArm', left, (s) => 30 * s],
      ['LeftForeArm', up, (s) => -40 - 20 * s],
      ['RightArm', forward, (s) => -50 + 20 * s], ['RightForeArm', forward, (s) => -60 - 30 * s],
      ['Spine1', left, () => 8], ['Spine2', up, (s) => 12 * s], ['Neck', left, (s) => -10 * s],
      ['LeftFoot', left, (s) => 15 * s],
    ];
    const times = Array.from({ length: 12 }, (_, i) => i * 0.1);
    const perBone = new Map();
    for (const t of times) {
      const s = Math.sin((2 * Math.PI * t) / 1.1);
      const turns = new Map();
      for (const [name, axis, f] of moves) {
        const q = new THREE.Quaternion().setFromAxisAngle(axis, THREE.MathUtils.degToRad(f(s)));
        turns.set(name, (turns.get(name) ?? new THREE.Quaternion()).multiply(q));
      }
      for (const [name, turn] of turns) {
        const b = bone(S, name);
        const local = retarget.onRest(turn, b.quaternion, rest.get(b.parent) ?? new THREE.Quaternion());
        if (!perBone.has(name)) perBone.set(name, []);
        perBone.get(name).push(...local.toArray());
      }
    }
    const tracks = [...perBone].map(([name, values]) => new THREE.QuaternionKeyframeTrack(`mixamorig${name}.quaternion`, times, values));
    const hipsRest = bone(S, 'Hips').position;
    tracks.push(new THREE.VectorKeyframeTrack('mixamorigHips.position', times,
      times.flatMap((t) => [hipsRest.x, hipsRest.y - 0.03 * Math.abs(Math.sin((2 * Math.PI * t) / 1.1)), hipsRest.z + 0.2 * t])));
    const clip = new THREE.AnimationClip('walk and wave', 1.1, tracks);
    const moved = retarget.retargetClip(clip, S, T);

    // Compare bone directions at times between the keys.
    const pairs = [];
    T.traverse((o) => {
      if (!o.isBone) return;
      const child = retarget.mainChild(o);
      const src = S.getObjectByName(o.name);
      const srcChild = child && S.getObjectByName(child.name);
      if (child && src && srcChild) pairs.push([o, child, src, srcChild]);
    });
    const dir = (a, b) => b.getWorldPosition(new THREE.Vector3()).sub(a.getWorldPosition(new THREE.Vector3())).normalize();
    const measure = (targetClip) => {
      const mS = new THREE.AnimationMixer(S);
      const mT = new THREE.AnimationMixer(T);
      mS.clipAction(clip).play();
      mT.clipAction(targetClip).play();
      const angles = [];
      const byBone = {};
      for (let t = 0.05; t < 1.1; t += 0.1) {
        mS.setTime(t);
        mT.setTime(t);
        S.updateMatrixWorld(true);
        T.updateMatrixWorld(true);
        for (const [b, c, sb, sc] of pairs) {
          const a = THREE.MathUtils.radToDeg(dir(b, c).angleTo(dir(sb, sc)));
          angles.push(a);
          byBone[b.name] = Math.max(byBone[b.name] ?? 0, a);
        }
      }
      mS.stopAllAction();
      mT.stopAllAction();
      const mean = angles.reduce((x, y) => x + y, 0) / angles.length;
      return { mean, max: Math.max(...angles), n: angles.length, byBone };
    };
    // How far the rest poses differ: the quantity retargeting has to make up.
    const restAngles = pairs.map(([b, c, sb, sc]) => THREE.MathUtils.radToDeg(dir(b, c).angleTo(dir(sb, sc))));
    const restMean = restAngles.reduce((x, y) => x + y, 0) / restAngles.length;
    const retargeted = measure(moved);
    const byName = measure(clip);
    let picturePng = null;
    if (picture) {
      // The source (left, T-pose rig) and the target (right) at one moment.
      const mS = new THREE.AnimationMixer(S);
      const mT = new THREE.AnimationMixer(T);
      mS.clipAction(clip).play();
      mT.clipAction(moved).play();
      mS.setTime(0.35);
      mT.setTime(0.35);
      const scene = new THREE.Scene();
      scene.background = new THREE.Color(0xf4f4f0);
      scene.add(new THREE.HemisphereLight(0xffffff, 0x777777, 2.5));
      const material = new THREE.MeshLambertMaterial({ color: 0x9fb7d0, transparent: true, opacity: 0.55 });
      for (const [root, x] of [[S, -0.7], [T, 0.7]]) {
        root.position.x = x;
        root.traverse((o) => { if (o.isSkinnedMesh) { o.material = material; o.frustumCulled = false; } });
        scene.add(root);
        const helper = new THREE.SkeletonHelper(root);
        helper.material.linewidth = 3;
        scene.add(helper);
      }
      const camera = new THREE.PerspectiveCamera(35, 4 / 3, 0.1, 50);
      camera.position.set(1.6, 1.4, 4.6);
      camera.lookAt(0, 0.9, 0);
      const canvas = document.createElement('canvas');
      canvas.width = 800;
      canvas.height = 600;
      const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
      scene.updateMatrixWorld(true);
      renderer.render(scene, camera);
      picturePng = canvas.toDataURL('image/png');
      renderer.dispose();
    }
    return { restMean, retargeted, byName, tracks: moved.tracks.length, picturePng };
  }, { s64: Buffer.from(source).toString('base64'), t64: Buffer.from(target).toString('base64'), picture });
}

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

test('a clip made on the T-pose mannequin plays on the same mannequin rigged in other poses', async ({ page }) => {
  test.setTimeout(240_000);
  const { source, targets } = rigs(['a', 'bent']);
  for (const glb of [source, ...targets.map((t) => t.glb)]) {
    const report = await validator.validateBytes(glb);
    expect(report.issues.numErrors, JSON.stringify(report.issues.messages.slice(0, 5))).toBe(0);
    expect(report.issues.numWarnings, JSON.stringify(report.issues.messages.slice(0, 5))).toBe(0);
  }
  const errors = await openApp(page, { consoleErrors: true });
  for (const [k, { pose, glb }] of targets.entries()) {
    const r = await retargetInPage(page, source, glb, k === 0);
    const { picturePng, ...figures } = r;
    const brief = (m) => `mean ${m.mean.toFixed(2)}°, max ${m.max.toFixed(2)}° over ${m.n}`;
    console.log(`${pose}: rest poses ${figures.restMean.toFixed(1)}° apart; retargeted ${brief(figures.retargeted)}; copied by name ${brief(figures.byName)}`);
    if (picturePng) {
      const png = Buffer.from(picturePng.split(',')[1], 'base64');
      (await import('node:fs')).writeFileSync(shot(`retarget-${pose}.png`), png);
    }
    expect(r.retargeted.n).toBeGreaterThan(100);
    // The issue's bar: within 5° of the source's bone directions on average.
    expect(r.retargeted.mean, JSON.stringify(r.retargeted.byBone)).toBeLessThan(5);
    expect(r.retargeted.max, JSON.stringify(r.retargeted.byBone)).toBeLessThan(15);
    // The rest poses differ: copying the clip by name leaves them apart.
    expect(r.restMean).toBeGreaterThan(5);
    expect(r.byName.mean).toBeGreaterThan(r.retargeted.mean + 3);
  }
  expect(errors).toEqual([]);
});
