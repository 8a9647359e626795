// Marking the ends: five clicks on the mesh (head top, hand tips, toe tips)
// re-run the extraction with the core's `ends`; a drag orbits and marks
// nothing, Undo takes the last mark back, Esc leaves with nothing changed; a
// bad marking shows the core's words and keeps the skeleton shown; the marks
// stay for re-runs until cleared, and the rig (export) is the marked run's.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp, screenOf } from './page.js';
import { formatEnds } from '../../web/lib/ends.js';
import { initSync, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';
import { meshToObj } from '../../web/obj.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

/** The page's demo mannequin (pose a, cell 0.02): its true joints by name, and its height. */
function demoMannequin() {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('a', 0.02);
  const names = joint_names();
  const joints = Object.fromEntries(names.map((n, j) => [n, Array.from(m.joints.slice(3 * j, 3 * j + 3))]));
  const p = m.positions;
  let [low, high] = [Infinity, -Infinity];
  for (let i = 1; i < p.length; i += 3) [low, high] = [Math.min(low, p[i]), Math.max(high, p[i])];
  return { joints, height: high - low };
}

const { joints: truth, height } = demoMannequin();
/** A point a little inside each end, towards its joint, where a click on the tip of a hand lands. */
const inward = (tip, joint, t) => truth[tip].map((x, k) => x + (truth[joint][k] - x) * t);
const TIPS = [
  ['head_top', inward('head_top', 'head', 0.1)],
  ['hand_tip_r', inward('hand_tip_r', 'wrist_r', 0.25)],
  ['hand_tip_l', inward('hand_tip_l', 'wrist_l', 0.25)],
  ['toe_tip_l', inward('toe_tip_l', 'ankle_l', 0.25)],
  ['toe_tip_r', inward('toe_tip_r', 'ankle_r', 0.25)],
];

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const state = (page) => page.evaluate(() => {
  const { lastResult, marks, runs, lastOptions } = window.isorig;
  const at = (n) => Array.from(lastResult.joints.slice(3 * lastResult.names.indexOf(n), 3 * lastResult.names.indexOf(n) + 3));
  const names = ['head_top', 'hand_tip_l', 'hand_tip_r', 'toe_tip_l', 'toe_tip_r'];
  return {
    runs,
    joints: Array.from(lastResult.joints),
    ends: Object.fromEntries(names.map((n) => [n, at(n)])),
    pending: marks.pending.length,
    applied: marks.applied,
    optionEnds: lastOptions?.ends ?? null,
    marking: document.body.dataset.marking ?? null,
  };
});

/** Click a point of the model where the camera shows it now. */
async function clickAt(page, point) {
  const [{ x, y }] = await screenOf(page, [point]);
  await page.mouse.click(x, y);
}

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

test('five marks re-run the extraction; Undo, Esc and a drag change nothing; a bad marking is refused in words', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  const prompt = page.locator('#marking-text');
  const first = await state(page);
  expect(first.applied).toBeNull();

  // Into the mode: a drag orbits and marks nothing; a click marks; Undo takes it back; Esc leaves.
  await page.locator('#mark-ends').click();
  await expect(page.locator('body')).toHaveAttribute('data-marking', 'on');
  await expect(prompt).toContainText('Click the top of the head (1 of 5)');
  const cameraBefore = await page.evaluate(() => window.isorig.viewer.camera.position.toArray());
  const [centre] = await screenOf(page, [truth.chest]);
  await page.mouse.move(centre.x, centre.y);
  await page.mouse.down();
  await page.mouse.move(centre.x + 60, centre.y + 10, { steps: 6 });
  await page.mouse.up();
  const cameraAfter = await page.evaluate(() => window.isorig.viewer.camera.position.toArray());
  expect(distance(cameraBefore, cameraAfter)).toBeGreaterThan(0.01);
  expect((await state(page)).pending).toBe(0);
  await clickAt(page, TIPS[0][1]);
  await expect(prompt).toContainText('Click the tip of one hand (2 of 5)');
  await clickAt(page, TIPS[1][1]);
  await expect(prompt).toContainText('the tip of the other hand (3 of 5)');
  await page.locator('#marking-undo').click();
  await expect(prompt).toContainText('Click the tip of one hand (2 of 5)');
  expect((await state(page)).pending).toBe(1);
  await page.keyboard.press('Escape');
  await expect(page.locator('#marking')).toBeHidden();
  let now = await state(page);
  expect(now.marking).toBeNull();
  expect(now.pending).toBe(0);
  expect(now.runs).toBe(first.runs);
  expect(now.joints).toEqual(first.joints);

  // A bad marking (five clicks on one hand): the core's words; the skeleton shown stays.
  await page.locator('#mark-ends').click();
  for (let i = 0; i < 5; i++) await clickAt(page, TIPS[2][1]);
  const message = page.locator('#message');
  await expect(message).toBeVisible();
  await expect(message).toContainText('with the marks');
  await expect(message).toContainText('fall on the same point of it: mark each tip once');
  await expect(message).toContainText('The previous skeleton is still shown');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'error');
  now = await state(page);
  expect(now.joints).toEqual(first.joints);
  expect(now.runs).toBe(first.runs);
  expect(now.applied).toBeNull();

  // The five tips, each from where the camera shows it, after orbiting a little.
  await page.locator('#mark-ends').click();
  await expect(message).toBeHidden();
  for (const [i, [, point]] of TIPS.entries()) {
    if (i === 4) {
      await expect(prompt).toContainText('the tip of the other foot (5 of 5)');
      await page.screenshot({ path: shot('marks-marking.png') });
    }
    await clickAt(page, point);
  }
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('body')).toHaveAttribute('data-marks', 'on');
  now = await state(page);
  expect(now.runs).toBe(first.runs + 1);
  expect(now.applied).toHaveLength(5);
  expect(now.optionEnds).toEqual(now.applied);
  // Each end of the new skeleton lies near its click (the hands and feet in either order).
  const [head, handA, handB, footA, footB] = now.applied;
  const near = (name, mark) => distance(now.ends[name], mark) / height;
  expect(near('head_top', head)).toBeLessThan(0.05);
  expect(Math.max(Math.min(near('hand_tip_l', handA), near('hand_tip_l', handB)),
    Math.min(near('hand_tip_r', handA), near('hand_tip_r', handB)))).toBeLessThan(0.05);
  expect(Math.max(Math.min(near('toe_tip_l', footA), near('toe_tip_l', footB)),
    Math.min(near('toe_tip_r', footA), near('toe_tip_r', footB)))).toBeLessThan(0.05);
  await expect(page.locator('#marks-state')).toContainText('five marks');
  await page.screenshot({ path: shot('marks-result.png') });

  // The rig shown (and exported) is bound to the marked run's joints.
  const offset = await page.evaluate(async () => {
    const { THREE, GLTFLoader } = window.isorig.lib;
    const { rigGlb, joints, lastResult } = window.isorig;
    const gltf = await new GLTFLoader().parseAsync(rigGlb.slice().buffer, '');
    gltf.scene.updateMatrixWorld(true);
    let worst = 0;
    let seen = 0;
    lastResult.names.forEach((name, j) => {
      const node = gltf.scene.getObjectByName(name);
      if (!node) return;
      seen += 1;
      worst = Math.max(worst, node.getWorldPosition(new THREE.Vector3()).distanceTo(new THREE.Vector3().fromArray(joints, 3 * j)));
    });
    return { worst, seen };
  });
  expect(offset.seen).toBeGreaterThan(15);
  expect(offset.worst).toBeLessThan(1e-4);

  // The doubt banner offers the same (shown here by hand: the mannequin is not doubtful).
  await page.evaluate(() => { document.getElementById('doubt').hidden = false; });
  await page.locator('#doubt-mark').click();
  await expect(page.locator('body')).toHaveAttribute('data-marking', 'on');
  await expect(page.locator('#doubt')).toBeHidden();
  await page.locator('#marking-cancel').click();
  await expect(page.locator('#marking')).toBeHidden();
  await page.evaluate(() => { document.getElementById('doubt').hidden = true; });
  expect((await state(page)).runs).toBe(first.runs + 1);

  // A re-run with changed parameters keeps the marks; Clear marks runs without them.
  await page.locator('#params input[name="levels"]').fill('120');
  await page.locator('#run').click();
  await expect(page.locator('body')).toHaveAttribute('data-runs', String(first.runs + 2));
  now = await state(page);
  expect(now.optionEnds).toEqual(now.applied);
  expect(near('head_top', head)).toBeLessThan(0.05);
  await page.locator('#clear-marks').click();
  await expect(page.locator('body')).toHaveAttribute('data-runs', String(first.runs + 3));
  await expect(page.locator('body')).toHaveAttribute('data-marks', 'off');
  now = await state(page);
  expect(now.applied).toBeNull();
  expect(now.optionEnds).toBeNull();
  await expect(page.locator('#clear-marks')).toBeHidden();
  expect(errors).toEqual([]);
});

/**
 * The demo mannequin holding a sword (a thin box, 0.7 m, through the right
 * hand) as OBJ text: the core refuses it plain ("more than five extremities
 * of similar size") and rigs it from the marked ends.
 */
function swordObj() {
  const m = mannequin('a', 0.02);
  const mid = truth.hand_tip_r.map((x, k) => (x + truth.wrist_r[k]) / 2);
  const r = 0.015;
  const box = [];
  for (const y of [mid[1] + 0.1, mid[1] - 0.7]) {
    for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) box.push(mid[0] + a * r, y, mid[2] + b * r);
  }
  const quads = [[0, 1, 2, 3], [7, 6, 5, 4], [0, 4, 5, 1], [1, 5, 6, 2], [2, 6, 7, 3], [3, 7, 4, 0]];
  const n = m.positions.length / 3;
  const positions = Float32Array.from([...m.positions, ...box]);
  const indices = Uint32Array.from([...m.indices, ...quads.flatMap(([a, b, c, d]) => [a, b, c, a, c, d].map((i) => i + n))]);
  return Buffer.from(meshToObj(positions, indices));
}

test('a refused mesh is drawn alone to be marked: Esc brings the previous model back, five marks rig it', async ({ page }) => {
  const errors = await openApp(page, { consoleErrors: true });
  const before = await state(page);
  await page.locator('#file').setInputFiles({ name: 'sword.obj', mimeType: 'text/plain', buffer: swordObj() });
  const message = page.locator('#message');
  await expect(message).toContainText('more than five extremities');
  await expect(message).toContainText('previous model');
  await expect(page.locator('#message-mark')).toBeVisible();

  const drawn = () => page.evaluate(() => {
    const { viewer } = window.isorig;
    const alone = viewer.scene.getObjectByName('mesh to mark');
    return { alone: Boolean(alone?.visible), model: viewer.model.visible, overlays: viewer.overlays.visible };
  });
  await page.locator('#message-mark').click();
  await expect(page.locator('body')).toHaveAttribute('data-marking', 'on');
  await expect(message).toBeHidden();
  expect(await drawn()).toEqual({ alone: true, model: false, overlays: false });
  await clickAt(page, TIPS[0][1]);
  expect((await state(page)).pending).toBe(1);
  await page.keyboard.press('Escape');
  await expect(message).toContainText('more than five extremities');
  await expect(message).toContainText('previous model');
  expect(await drawn()).toEqual({ alone: false, model: true, overlays: true });
  expect((await state(page)).joints).toEqual(before.joints);

  // Marked, it rigs: a hand's mark near its tip, off the sword's hilt.
  await page.locator('#message-mark').click();
  const tips = [TIPS[0], ['hand_tip_r', inward('hand_tip_r', 'wrist_r', 0.1)], ...TIPS.slice(2)];
  for (const [i, [, point]] of tips.entries()) {
    if (i === 4) await page.screenshot({ path: shot('marks-refused.png') });
    await clickAt(page, point);
  }
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#model-name')).toHaveText('sword.obj');
  await expect(page.locator('body')).toHaveAttribute('data-marks', 'on');
  expect(await drawn()).toEqual({ alone: false, model: true, overlays: true });
  const now = await state(page);
  expect(now.runs).toBe(before.runs + 1);
  for (const name of ['head_top', 'hand_tip_l', 'hand_tip_r', 'toe_tip_l', 'toe_tip_r']) {
    expect(distance(now.ends[name], truth[name]) / height, name).toBeLessThan(0.05);
  }
  await expect(page.locator('#export-glb')).toBeEnabled();
  await page.screenshot({ path: shot('marks-refused-rigged.png') });
  expect(errors).toEqual([]);
});

test('the library and the element take the marks: extractSkeleton options.ends, <isorig-viewer ends>', async ({ page }) => {
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto('/embed.html');
  const small = page.locator('#small');
  await expect(small).toHaveAttribute('data-state', 'ready');
  const tips = TIPS.map(([name]) => truth[name]);
  const m = mannequin('a', 0.02);
  const out = await page.evaluate(async ({ positions, indices, flat }) => {
    const { extractSkeleton } = await import('./lib/isorig.js');
    const mesh = { positions: new Float32Array(positions), indices: new Uint32Array(indices) };
    const marked = await extractSkeleton(mesh, { options: { ends: new Float32Array(flat) } });
    const together = await extractSkeleton(mesh, { options: { ends: Array(5).fill(flat.slice(6, 9)) } })
      .then(() => null, (e) => e.message);
    const bad = await extractSkeleton(mesh, { options: { ends: '1,2,3' } }).then(() => null, (e) => e.message);
    return { joints: marked.joints, together, bad };
  }, { positions: Array.from(m.positions), indices: Array.from(m.indices), flat: tips.flat() });
  const at = (joints, name) => joints.find((j) => j.name === name).position;
  for (const [name] of TIPS) expect(distance(at(out.joints, name), truth[name]) / height, name).toBeLessThan(0.05);
  expect(out.together).toMatch(/fall on the same point of it: mark each tip once/);
  expect(out.bad).toMatch(/are not five points/);

  // The element: bad text is an error in words; the marks rig the mannequin.
  await page.evaluate(() => document.getElementById('small').setAttribute('ends', '1,2,3'));
  await expect(small).toHaveAttribute('data-state', 'error');
  await expect(small.locator('.status')).toContainText('are not five points');
  await page.evaluate((ends) => document.getElementById('small').setAttribute('ends', ends), formatEnds(tips));
  await expect(small).toHaveAttribute('data-state', 'ready');
  const joints = await page.evaluate(() => document.getElementById('small').result.joints);
  for (const [name] of TIPS) expect(distance(at(joints, name), truth[name]) / height, name).toBeLessThan(0.05);
  expect(errors).toEqual([]);
});
