// "Swap left and right": every `_l` joint takes its `_r` twin's place, the
// skin is bound again as after editing, and the exported rig (canonical and
// Mixamo names) carries the swapped joints; pressed again, the rig is back.
// It swaps what is shown: joints dragged in edit mode, or a marked run's.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp, exportGlb, screenOf } from './page.js';
import { initSync, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

/** The eight sided joints (each as `_l` and `_r`), and how close a swapped joint must be to its twin's place. */
const SIDED = ['shoulder', 'elbow', 'wrist', 'hand_tip', 'hip', 'knee', 'ankle', 'toe_tip'];
const TOL = 1e-4;

/** Every node's world position in a GLB, by its name in the file, as three.js's GLTFLoader reads the file (in the page). */
function nodesOf(page, bytes) {
  return page.evaluate(async (b64) => {
    const { THREE, GLTFLoader } = window.isorig.lib;
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const gltf = await new GLTFLoader().parseAsync(data.buffer, '');
    gltf.scene.updateMatrixWorld(true);
    const out = {};
    // By the file's own names (three.js drops the ':' of `mixamorig:` from `name`).
    gltf.scene.traverse((o) => {
      const name = o.userData.name ?? o.name;
      if (name) out[name] = o.getWorldPosition(new THREE.Vector3()).toArray();
    });
    return out;
  }, bytes.toString('base64'));
}

const exported = async (page, bones = 'canonical') => nodesOf(page, (await exportGlb(page, bones)).bytes);
const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Press Swap and wait for its re-bind (the n-th of the page). */
async function swap(page, rebinds) {
  await page.locator('#swap-sides').click();
  await expect(page.locator('body')).toHaveAttribute('data-rebinds', String(rebinds));
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
}

/** Every sided joint of `after` sits where its twin was in `before`; the middle joints stay. */
function expectSwapped(before, after) {
  for (const part of SIDED) {
    expect(distance(after[`${part}_l`], before[`${part}_r`]), `${part}_l`).toBeLessThan(TOL);
    expect(distance(after[`${part}_r`], before[`${part}_l`]), `${part}_r`).toBeLessThan(TOL);
    expect(distance(before[`${part}_l`], before[`${part}_r`]), `${part} sides apart`).toBeGreaterThan(0.05);
  }
  for (const name of ['pelvis', 'spine', 'chest', 'neck', 'head']) {
    expect(distance(after[name], before[name]), name).toBeLessThan(TOL);
  }
}

function expectSame(a, b) {
  for (const part of SIDED) {
    for (const s of ['l', 'r']) expect(distance(a[`${part}_${s}`], b[`${part}_${s}`]), `${part}_${s}`).toBeLessThan(TOL);
  }
}

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

test('Swap left and right swaps the exported rig and, pressed again, swaps it back', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  await expect(page.locator('#swap-sides')).toBeEnabled();
  await expect(page.locator('#marks-panel')).toContainText('left arm is named right');
  const before = await exported(page);
  const mixamoBefore = await exported(page, 'mixamo');
  const featuresBefore = await page.evaluate(() => Array.from(window.isorig.viewer.featurePositions));
  await page.locator('#bones').selectOption('canonical');
  await page.screenshot({ path: shot('swap-before.png') });
  await page.locator('#bones').selectOption('vrm');
  await page.locator('#vrm-meta summary').click();
  await page.locator('#vrm-preview-button').click();
  await expect(page.locator('#vrm-preview')).toHaveAttribute('data-drawn', 'true');
  await page.locator('#vrm-preview').screenshot({ path: shot('swap-vrm-before.png') });

  await swap(page, 1);
  await expect(page.locator('body')).toHaveAttribute('data-swapped', 'true');
  const after = await exported(page);
  expectSwapped(before, after);
  // The skeleton drawn and the joints the page holds are the swapped ones.
  const shown = await page.evaluate(() => {
    const { viewer, joints, lastResult } = window.isorig;
    const j = lastResult.names.indexOf('elbow_l');
    return { marker: viewer.jointMarkers[j].position.toArray(), joint: Array.from(joints.slice(3 * j, 3 * j + 3)), features: Array.from(viewer.featurePositions) };
  });
  expect(distance(shown.marker, before.elbow_r)).toBeLessThan(TOL);
  expect(distance(shown.joint, before.elbow_r)).toBeLessThan(TOL);
  // The feature points' hand L and foot L are drawn where hand R and foot R were.
  expect(shown.features.slice(3, 6)).toEqual(featuresBefore.slice(6, 9));
  expect(shown.features.slice(9, 12)).toEqual(featuresBefore.slice(12, 15));
  // Another naming is bound to the swapped joints too.
  const mixamo = await exported(page, 'mixamo');
  expect(distance(mixamo['mixamorig:LeftForeArm'], mixamoBefore['mixamorig:RightForeArm'])).toBeLessThan(TOL);
  expect(distance(mixamo['mixamorig:RightUpLeg'], mixamoBefore['mixamorig:LeftUpLeg'])).toBeLessThan(TOL);
  await page.locator('#bones').selectOption('canonical');
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('swap-swapped.png') });
  await page.locator('#marks-panel').screenshot({ path: shot('swap-panel.png') });
  // The T-pose preview of the rig before the swap is gone; it is drawn again from the swapped joints.
  await page.locator('#bones').selectOption('vrm');
  await expect(page.locator('#vrm-preview')).toBeHidden();
  await page.locator('#vrm-preview-button').click();
  await expect(page.locator('#vrm-preview')).toHaveAttribute('data-drawn', 'true');
  await expect(page.locator('#vrm-preview')).toBeVisible();
  await page.locator('#vrm-preview').screenshot({ path: shot('swap-vrm-after.png') });

  // Pressed again: back to the core's sides.
  await swap(page, 2);
  await expect(page.locator('body')).toHaveAttribute('data-swapped', 'false');
  expectSame(await exported(page), before);
  expect(errors).toEqual([]);
});

test('Swap works on dragged joints and on a marked run', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  // A dragged elbow goes to the other side with the rest.
  await page.locator('#edit-joints').check();
  const elbowAt = () => page.evaluate(() => {
    const { joints, lastResult } = window.isorig;
    const j = lastResult.names.indexOf('elbow_l');
    return Array.from(joints.slice(3 * j, 3 * j + 3));
  });
  const [at] = await screenOf(page, [await elbowAt()]);
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + 15, at.y - 25, { steps: 5 });
  await page.mouse.up();
  await expect(page.locator('body')).toHaveAttribute('data-edited', 'true');
  const dragged = await elbowAt();
  await swap(page, 1);
  const edited = await exported(page);
  expect(distance(edited.elbow_r, dragged)).toBeLessThan(TOL);
  await page.locator('#edit-joints').uncheck();

  // Five marks rig the mannequin again; Swap then swaps the marked run's joints.
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('a', 0.02);
  const names = joint_names();
  const truth = (n) => Array.from(m.joints.slice(3 * names.indexOf(n), 3 * names.indexOf(n) + 3));
  const inward = (tip, joint, t) => truth(tip).map((x, k) => x + (truth(joint)[k] - x) * t);
  const tips = [inward('head_top', 'head', 0.1), inward('hand_tip_r', 'wrist_r', 0.25), inward('hand_tip_l', 'wrist_l', 0.25),
    inward('toe_tip_l', 'ankle_l', 0.25), inward('toe_tip_r', 'ankle_r', 0.25)];
  const runs = Number(await page.locator('body').getAttribute('data-runs'));
  await page.locator('#mark-ends').click();
  for (const point of tips) {
    const [{ x, y }] = await screenOf(page, [point]);
    await page.mouse.click(x, y);
  }
  await expect(page.locator('body')).toHaveAttribute('data-runs', String(runs + 1));
  await expect(page.locator('body')).toHaveAttribute('data-marks', 'on');
  await expect(page.locator('body')).toHaveAttribute('data-swapped', 'false');
  const marked = await exported(page);
  await swap(page, 2);
  expectSwapped(marked, await exported(page));
  expect(errors).toEqual([]);
});

/** The skeleton file the page exports, parsed. */
async function exportedFile(page) {
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#export-json').click()]);
  return JSON.parse(readFileSync(await json.path(), 'utf8'));
}

test('what the core said of each side goes with the joints: the file, the joints\' colours and the warnings', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  // Hands on the hips: the core warns of each hand by its side.
  await page.locator('#pose').selectOption('hands_on_hips');
  await expect(page.locator('#model-name')).toHaveText('mannequin-hands_on_hips');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  const warningsShown = () => page.locator('#warnings li').allTextContents();
  const warnings = await warningsShown();
  expect(warnings.some((w) => /\bleft\b/.test(w)), warnings.join(' | ')).toBe(true);
  const markerConfidence = () => page.evaluate(() => {
    const out = {};
    for (const m of window.isorig.viewer.jointMarkers) if (m) out[m.name] = m.userData.confidence;
    return out;
  });
  // The core is as sure of either side of this mannequin; one elbow is
  // made unsure here (its marker's confidence and colour), so that a swap
  // leaving the colours where they were would fail below.
  await page.evaluate(() => {
    const { viewer, lastResult } = window.isorig;
    const elbow = viewer.jointMarkers[lastResult.names.indexOf('elbow_l')];
    elbow.material = elbow.material.clone();
    elbow.material.name = 'unsure elbow';
    Object.assign(elbow.userData, { confidence: 0.3, tier: 'unsure' });
  });
  const coloursBefore = await markerConfidence();
  expect(coloursBefore.elbow_l).not.toBe(coloursBefore.elbow_r);
  const before = await exportedFile(page);
  expect(before.sides_swapped).toBeUndefined();

  await swap(page, 1);
  await page.screenshot({ path: shot('swap-warnings.png') });
  // The warnings now name the joints' sides.
  const other = { left: 'right', right: 'left' };
  expect(await warningsShown()).toEqual(warnings.map((w) => w.replace(/\b(left|right)\b/g, (s) => other[s])));
  // Each joint keeps the confidence the core gave it, under its new name.
  const colours = await markerConfidence();
  for (const part of SIDED) {
    expect(colours[`${part}_l`], part).toBe(coloursBefore[`${part}_r`]);
    expect(colours[`${part}_r`], part).toBe(coloursBefore[`${part}_l`]);
  }
  const unsure = await page.evaluate(() => {
    const { viewer, lastResult } = window.isorig;
    const m = viewer.jointMarkers[lastResult.names.indexOf('elbow_r')];
    return { material: m.material.name, tier: m.userData.tier, label: m.userData.label };
  });
  expect(unsure).toEqual({ material: 'unsure elbow', tier: 'unsure', label: 'joint elbow_r (confidence 0.30)' });
  // The file: joints, feature points and confidences swapped together.
  const after = await exportedFile(page);
  expect(after.sides_swapped).toBe(true);
  const position = (file, name) => file.joints.find((j) => j.name === name).position;
  for (const part of SIDED) {
    expect(distance(position(after, `${part}_l`), position(before, `${part}_r`)), part).toBeLessThan(TOL);
    expect(after.confidence.joints[`${part}_l`], part).toBe(before.confidence.joints[`${part}_r`]);
  }
  expect(after.features.hand_l).toEqual(before.features.hand_r);
  expect(after.features.foot_r).toEqual(before.features.foot_l);
  expect(after.features.head).toEqual(before.features.head);
  expect(after.warnings).toEqual(before.warnings.map((w) => w.replace(/\b(left|right)\b/g, (s) => other[s])));

  // Swapped back, the page says what the core said.
  await swap(page, 2);
  expect(await warningsShown()).toEqual(warnings);
  expect(await markerConfidence()).toEqual(coloursBefore);
  expect(errors).toEqual([]);
});
