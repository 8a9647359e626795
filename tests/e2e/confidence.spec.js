// No silent failures in the page: a doubtful skeleton says so in a banner (the
// core's own words) and its joints are coloured by the core's confidence; a
// confident one shows no banner and its joints are coloured as sure.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp } from './page.js';
import { initSync, extract_obj, mannequin } from '../../web/pkg/isorig_wasm.js';
import { meshToObj } from '../../web/obj.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

/**
 * The T-posed mannequin with its left arm (x > 0.3 m, past the shoulder)
 * swollen `factor` times about its own axis, as a sleeve or a pauldron would
 * make it: the core doubts a figure whose arms differ in girth (2.5 times
 * scores 0.05, 3.5 times 0.00).
 */
function swollenArmObj(factor) {
  const { positions, indices } = mannequin('t', 0.02);
  const p = Float32Array.from(positions);
  const start = 0.3;
  const ramp = 0.06; // from the shoulder, so the surface stays in one piece
  const slab = (x) => Math.floor(x / 0.02);
  const centres = new Map();
  for (let i = 0; i < p.length; i += 3) {
    if (p[i] <= start) continue;
    const c = centres.get(slab(p[i])) ?? [0, 0, 0];
    c[0] += p[i + 1];
    c[1] += p[i + 2];
    c[2] += 1;
    centres.set(slab(p[i]), c);
  }
  for (let i = 0; i < p.length; i += 3) {
    if (p[i] <= start) continue;
    const [sy, sz, n] = centres.get(slab(p[i]));
    const f = 1 + (factor - 1) * Math.min(1, (p[i] - start) / ramp);
    p[i + 1] = sy / n + f * (p[i + 1] - sy / n);
    p[i + 2] = sz / n + f * (p[i + 2] - sz / n);
  }
  return Buffer.from(meshToObj(p, indices));
}

/** The same figure turned on its side in the file (head along -X, Y still up): it lies as the file has it. */
function turnedOnItsSide(obj) {
  return Buffer.from(obj.toString().replace(/^v (\S+) (\S+) (\S+)/gm, (_, x, y, z) => `v ${-Number(y)} ${x} ${z}`));
}

/**
 * The figure standing on a ground quad larger than itself: the core leaves
 * the ground out and says so, a warning before its doubt.
 */
function onTheGround(obj) {
  const n = (obj.toString().match(/^v /gm) ?? []).length;
  const ground = `v -2 -0.01 -2\nv 2 -0.01 -2\nv 2 -0.01 2\nv -2 -0.01 2\nf ${n + 1} ${n + 4} ${n + 3} ${n + 2}\n`;
  return Buffer.concat([obj, Buffer.from(`\n${ground}`)]);
}

let swollen;
let grounded;
let core;
test.beforeAll(() => {
  mkdirSync(RESULTS, { recursive: true });
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  swollen = swollenArmObj(3.5);
  grounded = onTheGround(swollen);
  // What the core itself says of the figure, to hold the page to its words.
  const extraction = extract_obj(new Uint8Array(grounded), {}, null);
  core = JSON.parse(extraction.skeleton_json);
  extraction.free();
});

const jointTiers = (page) => page.evaluate(() => window.isorig.viewer.jointMarkers.map((m) => m.userData.tier));

test('a confident skeleton: no banner, joints sure, its confidence shown', async ({ page }) => {
  const errors = await openApp(page);
  await expect(page.locator('body')).toHaveAttribute('data-doubtful', 'false');
  await expect(page.locator('#doubt')).toBeHidden();
  await expect(page.locator('#warnings li.doubt')).toHaveCount(0);
  const skeleton = await page.evaluate(() => window.isorig.lastResult.confidence.skeleton);
  expect(skeleton).toBeGreaterThanOrEqual(0.75);
  await expect(page.locator('#confidence')).toHaveAttribute('data-tier', 'sure');
  await expect(page.locator('#confidence')).toContainText(skeleton.toFixed(2));
  // The legend counts all 22 joints as sure, and so are they drawn.
  const legend = page.locator('#joint-legend');
  await expect(legend).toBeVisible();
  await expect(legend.locator('[data-tier="sure"]')).toHaveAttribute('data-count', '22');
  await expect(legend.locator('[data-tier="unsure"]')).toHaveAttribute('data-count', '0');
  await expect(legend.locator('[data-tier="doubtful"]')).toHaveAttribute('data-count', '0');
  expect(await jointTiers(page)).toEqual(Array(22).fill('sure'));
  await page.screenshot({ path: shot('confident.png') });
  await page.locator('#warnings').scrollIntoViewIfNeeded();
  await page.locator('#panel').screenshot({ path: shot('confident-panel.png') });
  // The legend goes with the joints.
  await page.locator('[data-layer="skeleton"]').uncheck();
  await expect(legend).toBeHidden();
  expect(errors).toEqual([]);
});

test('a doubtful skeleton: the core\'s words in a caution banner, first among the warnings', async ({ page }) => {
  const doubt = (core.warnings ?? []).find((w) => w.startsWith('the skeleton is doubtful'));
  expect(core.confidence.skeleton).toBeLessThan(0.5);
  expect(doubt).toMatch(/^the skeleton is doubtful \(confidence 0\.\d\d\): .*the two arms differ in girth/);
  // The core warns of more than the doubt, and the doubt is not its first warning.
  expect(core.warnings.length).toBeGreaterThan(1);
  expect(core.warnings[0]).not.toBe(doubt);

  const errors = await openApp(page);
  await page.locator('#file').setInputFiles({ name: 'swollen-arm.obj', mimeType: 'text/plain', buffer: grounded });
  await expect(page.locator('#model-name')).toHaveText('swollen-arm.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('body')).toHaveAttribute('data-doubtful', 'true');
  const banner = page.locator('#doubt');
  await expect(banner).toBeVisible();
  await expect(page.locator('#doubt-text')).toHaveText(doubt);
  // A caution (the skeleton is there, it may be wrong), not the error message.
  await expect(banner).toHaveAttribute('role', 'status');
  await expect(page.locator('#message')).toBeHidden();
  const border = (id) => page.evaluate((i) => getComputedStyle(document.getElementById(i)).borderColor, id);
  expect(await border('doubt')).toBe('rgb(242, 163, 58)');
  expect(await border('message')).not.toBe(await border('doubt'));
  // Above the other warnings, which all stay.
  const items = page.locator('#warnings li');
  await expect(items).toHaveCount(core.warnings.length);
  await expect(items.first()).toHaveText(doubt);
  await expect(items.first()).toHaveClass('doubt');
  for (const w of core.warnings) await expect(page.locator('#warnings')).toContainText(w);
  // The joints are coloured by the core's confidence in each.
  const tierOf = (c) => (c >= 0.75 ? 'sure' : c >= 0.5 ? 'unsure' : 'doubtful');
  const names = await page.evaluate(() => window.isorig.lastResult.names);
  expect(await jointTiers(page)).toEqual(names.map((n) => tierOf(core.confidence.joints[n])));
  const doubtful = names.filter((n) => tierOf(core.confidence.joints[n]) === 'doubtful').length;
  expect(doubtful).toBeGreaterThan(0);
  await expect(page.locator('#joint-legend [data-tier="doubtful"]')).toHaveAttribute('data-count', String(doubtful));
  await expect(page.locator('#confidence')).toHaveAttribute('data-tier', 'doubtful');
  await expect(page.locator('#confidence')).toContainText(core.confidence.skeleton.toFixed(2));
  await page.screenshot({ path: shot('doubtful.png') });
  await page.locator('#warnings').scrollIntoViewIfNeeded();
  await page.locator('#panel').screenshot({ path: shot('doubtful-panel.png') });

  // A confident figure afterwards takes the banner away.
  await page.locator('#pose').selectOption('t');
  await expect(page.locator('#model-name')).toHaveText('mannequin-t');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(banner).toBeHidden();
  await expect(page.locator('#warnings li.doubt')).toHaveCount(0);
  expect(errors).toEqual([]);
});

test('a doubtful skeleton is viewed in the file\'s own up, not its own', async ({ page }) => {
  // On its side, the figure's skeleton runs along -X; doubtful, it may be
  // anything (a chibi's hat brim taken for its head showed it from above),
  // so the view keeps the file's +Y up and looks from the front, +Z.
  const turned = turnedOnItsSide(swollen);
  const extraction = extract_obj(new Uint8Array(turned), {}, null);
  const file = JSON.parse(extraction.skeleton_json);
  extraction.free();
  expect(file.confidence.skeleton).toBeLessThan(0.5);
  const joint = (n) => file.joints.find((j) => j.name === n).position;
  expect(joint('head_top')[0] - joint('pelvis')[0]).toBeLessThan(-0.5);

  const errors = await openApp(page);
  await page.locator('#file').setInputFiles({ name: 'turned.obj', mimeType: 'text/plain', buffer: turned });
  await expect(page.locator('#model-name')).toHaveText('turned.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('body')).toHaveAttribute('data-doubtful', 'true');
  const view = await page.evaluate(() => {
    const { camera, controls } = window.isorig.viewer;
    return { up: camera.up.toArray(), from: camera.position.clone().sub(controls.target).normalize().toArray() };
  });
  expect(view.up).toEqual([0, 1, 0]);
  // From the front and a little to the side: most of the view along +Z.
  expect(view.from[2]).toBeGreaterThan(0.8);
  await page.screenshot({ path: shot('doubtful-turned.png') });
  expect(errors).toEqual([]);
});
