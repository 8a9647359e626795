// The app in a real browser: default skeleton, a dropped OBJ, bad files,
// parameters, export, and no request leaving the origin.
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp } from './page.js';
import { initSync, mannequin } from '../../web/pkg/isorig_wasm.js';
import { meshToObj } from '../../web/obj.js';
import validator from 'gltf-validator';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

/** A human OBJ made at test time from the wasm mannequin (a pose the page does not open with). */
function humanObj() {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('stride', 0.02);
  return Buffer.from(meshToObj(m.positions, m.indices));
}

/** The same kind of figure as a binary STL (Z up, centimetres: another frame and scale). */
function humanStl() {
  const m = mannequin('bent', 0.025);
  const p = m.positions;
  const t = m.indices;
  const count = t.length / 3;
  const out = Buffer.alloc(84 + 50 * count);
  out.writeUInt32LE(count, 80);
  for (let i = 0; i < count; i++) {
    const at = 84 + 50 * i + 12;
    for (let k = 0; k < 3; k++) {
      const v = t[3 * i + k];
      // (x, y, z) Y-up metres → (x, -z, y) Z-up centimetres.
      out.writeFloatLE(100 * p[3 * v], at + 12 * k);
      out.writeFloatLE(-100 * p[3 * v + 2], at + 12 * k + 4);
      out.writeFloatLE(100 * p[3 * v + 1], at + 12 * k + 8);
    }
  }
  return out;
}

let walker;
let bentStl;
test.beforeAll(() => {
  mkdirSync(RESULTS, { recursive: true });
  walker = humanObj();
  bentStl = humanStl();
});

/** Every request must go to the page's own origin (or be data:/blob:). */
function watchRequests(page, baseURL) {
  const origin = new URL(baseURL).origin;
  const foreign = [];
  page.on('request', (request) => {
    const url = request.url();
    if (url.startsWith('data:') || url.startsWith('blob:')) return;
    if (new URL(url).origin !== origin) foreign.push(url);
  });
  return foreign;
}

const joints = (page) => page.evaluate(() => Array.from(window.isorig.lastResult.joints));

test('opens with the mannequin rigged: 22 joints, a drawn canvas', async ({ page, baseURL }) => {
  const foreign = watchRequests(page, baseURL);
  const errors = await openApp(page);
  await expect(page.locator('body')).toHaveAttribute('data-joints', '22');
  const names = await page.evaluate(() => window.isorig.lastResult.names);
  expect(names).toHaveLength(22);
  expect(names).toContain('head_top');
  const xyz = await joints(page);
  expect(xyz).toHaveLength(66);
  expect(xyz.every(Number.isFinite)).toBe(true);
  // Stage timings are shown.
  await expect(page.locator('#timings')).toContainText('geodesic');
  await expect(page.locator('#timings')).toContainText('total');
  // The search's attempts: the clean mannequin is used as it is, one surface.
  const attempts = page.locator('#attempts');
  await expect(attempts).toHaveAttribute('data-count', '1');
  await expect(attempts).toContainText('1 surface tried');
  expect(await attempts.getAttribute('title')).toMatch(/^Input: \d+ ms, rigged: implausibility \d/);
  const drawn = await page.evaluate(() => window.isorig.viewer.drawnPixels());
  expect(drawn.count / drawn.total).toBeGreaterThan(0.03);
  // A joint is named on hover, with the core's confidence in it.
  const knee = await page.evaluate(() => {
    const { viewer, lastResult } = window.isorig;
    const joint = viewer.layers.skeleton.getObjectByName('knee_l');
    const p = joint.getWorldPosition(joint.position.clone()).project(viewer.camera);
    const rect = viewer.canvas.getBoundingClientRect();
    const confidence = lastResult.confidence.joints.knee_l;
    return { x: rect.left + ((p.x + 1) / 2) * rect.width, y: rect.top + ((1 - p.y) / 2) * rect.height, confidence };
  });
  await page.mouse.move(knee.x, knee.y);
  expect(knee.confidence).toBeGreaterThanOrEqual(0.75);
  await expect(page.locator('.tooltip')).toHaveText(`joint knee_l (confidence ${knee.confidence.toFixed(2)})`);
  await page.screenshot({ path: shot('default.png') });
  await page.locator('#xray').uncheck();
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('opaque.png') });
  expect(errors).toEqual([]);
  expect(foreign).toEqual([]);
});

test('a picked OBJ gets a new skeleton; x-ray and overlays draw', async ({ page, baseURL }) => {
  const foreign = watchRequests(page, baseURL);
  const errors = await openApp(page);
  const before = await joints(page);
  await page.locator('#file').setInputFiles({ name: 'walker.obj', mimeType: 'text/plain', buffer: walker });
  await expect(page.locator('body')).toHaveAttribute('data-runs', '2');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#model-name')).toHaveText('walker.obj');
  const after = await joints(page);
  expect(after).toHaveLength(66);
  expect(after).not.toEqual(before);
  await page.locator('[data-layer="headIsolines"]').check();
  await page.waitForTimeout(200);
  const drawn = await page.evaluate(() => window.isorig.viewer.drawnPixels());
  expect(drawn.count / drawn.total).toBeGreaterThan(0.03);
  await page.screenshot({ path: shot('dropped-xray.png') });
  await page.locator('#xray').uncheck();
  await page.locator('[data-layer="headIsolines"]').uncheck();
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('dropped-opaque.png') });
  expect(errors).toEqual([]);
  expect(foreign).toEqual([]);
});

test('the hands-on-hips demo is rigged, with the hands said to rest on the body', async ({ page }) => {
  const errors = await openApp(page);
  await page.locator('#pose').selectOption('hands_on_hips');
  await expect(page.locator('body')).toHaveAttribute('data-runs', '2');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('body')).toHaveAttribute('data-joints', '22');
  await expect(page.locator('#warnings')).toContainText('left hand rests on the body');
  await expect(page.locator('#warnings')).toContainText('right hand rests on the body');
  // Each elbow sits out to its side of the shoulders, as the arms bend out.
  const at = await page.evaluate(() => {
    const { names, joints } = window.isorig.lastResult;
    const x = (n) => joints[3 * names.indexOf(n)];
    return { el: x('elbow_l'), sl: x('shoulder_l'), er: x('elbow_r'), sr: x('shoulder_r') };
  });
  expect(Math.sign(at.el - at.sl)).toBe(Math.sign(at.sl - at.sr));
  expect(Math.sign(at.er - at.sr)).toBe(Math.sign(at.sr - at.sl));
  await page.screenshot({ path: shot('hands-on-hips.png') });
  expect(errors).toEqual([]);
});

test('an STL in another frame and scale is rigged and framed', async ({ page }) => {
  const errors = await openApp(page);
  await page.locator('#file').setInputFiles({ name: 'bent.stl', mimeType: 'model/stl', buffer: bentStl });
  await expect(page.locator('#model-name')).toHaveText('bent.stl');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  const xyz = await joints(page);
  const names = await page.evaluate(() => window.isorig.lastResult.names);
  const z = (name) => xyz[3 * names.indexOf(name) + 2];
  // Z is up here, in centimetres: the head is well above the ankles.
  expect(z('head_top') - z('ankle_r')).toBeGreaterThan(100);
  const drawn = await page.evaluate(() => window.isorig.viewer.drawnPixels());
  expect(drawn.count / drawn.total).toBeGreaterThan(0.03);
  await page.screenshot({ path: shot('stl-z-up.png') });
  expect(errors).toEqual([]);
});

test('a file dropped on the page (drop event) is rigged', async ({ page }) => {
  await openApp(page);
  const text = walker.toString('utf8');
  await page.evaluate((objText) => {
    const transfer = new DataTransfer();
    transfer.items.add(new File([objText], 'dropped.obj', { type: 'text/plain' }));
    document.querySelector('#viewport').dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true }));
  }, text);
  await expect(page.locator('#model-name')).toHaveText('dropped.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
});

test('bad files show their message and the page keeps working', async ({ page, baseURL }) => {
  const foreign = watchRequests(page, baseURL);
  const errors = await openApp(page);
  const before = await joints(page);
  const message = page.locator('#message');
  const cases = [
    ['notes.obj', 'hello, this is not a mesh\n', /not a readable OBJ file/],
    ['empty.obj', '', /the file is empty/],
    ['cube.obj', 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n'
      + 'f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 3 4 8\nf 3 8 7\nf 2 3 7\nf 2 7 6\nf 1 5 8\nf 1 8 4\n',
    /does not look like a human/],
    ['picture.png', 'PNG', /unsupported file type/],
    ['broken.stl', 'solid nothing\nendsolid\n', /STL|no triangles/],
  ];
  for (const [name, content, expected] of cases) {
    await page.locator('#file').setInputFiles({ name, mimeType: 'application/octet-stream', buffer: Buffer.from(content) });
    await expect(message).toBeVisible();
    await expect(message).toContainText(name);
    await expect(message).toContainText(expected);
    await expect(message).toContainText('previous model');
    await expect(page.locator('body')).toHaveAttribute('data-state', 'error');
    expect(await joints(page)).toEqual(before);
    if (name === 'cube.obj') await page.screenshot({ path: shot('bad-file.png') });
  }
  // Still works: a good file after the bad ones.
  await page.locator('#file').setInputFiles({ name: 'walker.obj', mimeType: 'text/plain', buffer: walker });
  await expect(page.locator('#model-name')).toHaveText('walker.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(message).toBeHidden();
  expect(errors).toEqual([]);
  expect(foreign).toEqual([]);
});

test('OBJs as exporters write them are rigged as the plain file', async ({ page }) => {
  const errors = await openApp(page);
  const text = walker.toString();
  const lines = text.trimEnd().split('\n');
  const shownVertices = () => page.evaluate(() => window.isorig.lastResult && document.querySelector('#summary').textContent);
  await page.locator('#file').setInputFiles({ name: 'walker.obj', mimeType: 'text/plain', buffer: walker });
  await expect(page.locator('#model-name')).toHaveText('walker.obj');
  const plain = await joints(page);
  const plainSummary = await shownVertices();
  const latin1 = Buffer.concat([Buffer.from('# mod\xe8le caf\xe9\no Mod\xe8le\n', 'latin1'), walker]);
  const accepted = [
    ['bom.obj', Buffer.concat([Buffer.from('\ufeff'), walker])],
    ['cr.obj', Buffer.from(lines.join('\r') + '\r')],
    ['latin1.obj', latin1],
    ['comments.obj', Buffer.from(lines.map((l) => `${l} # note`).join('\n'))],
    ['continued.obj', Buffer.from(lines.map((l) => l.replace(' ', ' \\\n ')).join('\n'))],
  ];
  for (const [name, buffer] of accepted) {
    await page.locator('#file').setInputFiles({ name, mimeType: 'text/plain', buffer });
    await expect(page.locator('#model-name')).toHaveText(name);
    await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
    expect(await joints(page), name).toEqual(plain);
    // The mesh shown is the one the core read (worker.js), so a CR-only file
    // or a comment after a face shows as the plain file does.
    expect(await shownVertices(), name).toEqual(plainSummary.replace('walker.obj', name));
  }
  expect(plainSummary).toMatch(/[1-9][\d,]* vertices, [1-9][\d,]* triangles/);
  expect(errors).toEqual([]);
});

test('hostile OBJs show their fault, and the page keeps working', async ({ page }) => {
  const errors = await openApp(page);
  const message = page.locator('#message');
  const before = await joints(page);
  // One face of 10 000 003 corners: one triangle over the limit.
  const corners = 10_000_003;
  const polygon = Buffer.alloc(corners * 2 + 40, 0x20);
  polygon.write('v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf');
  for (let i = 0; i < corners; i++) polygon[36 + 2 * i + 1] = 0x31 + (i % 4);
  polygon[polygon.length - 1] = 0x0a;
  const tetrahedron = (v4) => `v 0 0 0\nv 1 0 0\nv 0 1 0\n${v4}\nf 4 2 3\nf 1 3 2\nf 1 4 3\nf 1 2 4\n`;
  const refused = [
    ['nan.obj', Buffer.from(tetrahedron('v nan 0 0')), /vertex 4 has a NaN or infinite coordinate/],
    ['far.obj', Buffer.from(tetrahedron('v 3e38 0 0')), /coordinates are out of range.*scale it down/],
    ['polygon.obj', polygon, /10000001 triangles, more than the limit of 10000000/],
  ];
  for (const [name, buffer, expected] of refused) {
    await page.locator('#file').setInputFiles({ name, mimeType: 'text/plain', buffer });
    await expect(message).toContainText(name);
    await expect(message).toContainText(expected);
    await expect(page.locator('body')).toHaveAttribute('data-state', 'error');
    expect(await joints(page)).toEqual(before);
  }
  await page.locator('#file').setInputFiles({ name: 'walker.obj', mimeType: 'text/plain', buffer: walker });
  await expect(page.locator('#model-name')).toHaveText('walker.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  expect(errors).toEqual([]);
});

test('the parameter panel re-runs the extraction; a bad value is explained', async ({ page }) => {
  await openApp(page);
  await page.locator('select[name="method"]').selectOption('paper');
  await page.locator('input[name="levels"]').fill('100');
  await page.locator('#run').click();
  await expect(page.locator('body')).toHaveAttribute('data-runs', '2');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#summary')).toContainText('input surface');
  // Forcing the solid proxy rebuilds the figure from voxels.
  await page.locator('select[name="surface"]').selectOption('proxy');
  await page.locator('#run').click();
  await expect(page.locator('body')).toHaveAttribute('data-runs', '3');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#summary')).toContainText('solid proxy');
  await expect(page.locator('body')).toHaveAttribute('data-joints', '22');
  await page.locator('input[name="levels"]').fill('5');
  await page.locator('#run').click();
  await expect(page.locator('#message')).toContainText('levels must be between 20 and 1000');
  // The profile plot has been drawn.
  const inked = await page.evaluate(() => {
    const c = document.getElementById('profile');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
    return n;
  });
  expect(inked).toBeGreaterThan(500);
});

test('exports the skeleton JSON and a valid GLB named after the input', async ({ page }) => {
  await openApp(page);
  await page.locator('#file').setInputFiles({ name: 'walker.obj', mimeType: 'text/plain', buffer: walker });
  await expect(page.locator('#model-name')).toHaveText('walker.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');

  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#export-json').click()]);
  expect(json.suggestedFilename()).toBe('walker.skeleton.json');
  const skeleton = JSON.parse(readFileSync(await json.path(), 'utf8'));
  expect(skeleton.format).toBe('isorig-skeleton');
  expect(skeleton.joints).toHaveLength(22);

  const [glb] = await Promise.all([page.waitForEvent('download'), page.locator('#export-glb').click()]);
  expect(glb.suggestedFilename()).toBe('walker.glb');
  const bytes = new Uint8Array(readFileSync(await glb.path()));
  writeFileSync(shot('walker.glb'), bytes);
  const report = await validator.validateBytes(bytes);
  expect(report.issues.numErrors, JSON.stringify(report.issues.messages.slice(0, 5))).toBe(0);
  // The joints are nodes named after them, in the skeleton's hierarchy.
  const length = new DataView(bytes.buffer).getUint32(12, true);
  const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length)));
  const nodes = gltf.nodes.map((n) => n.name);
  for (const name of ['pelvis', 'head_top', 'wrist_l', 'toe_tip_r']) expect(nodes).toContain(name);
  const pelvis = gltf.nodes.find((n) => n.name === 'pelvis');
  const children = pelvis.children.map((i) => gltf.nodes[i].name).sort();
  expect(children).toEqual(['hip_l', 'hip_r', 'spine']);
  expect(gltf.meshes).toHaveLength(1);

  // The exported GLB opens in the page again (through three.js's loader).
  await page.locator('#file').setInputFiles({ name: 'walker.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from(bytes) });
  await expect(page.locator('#model-name')).toHaveText('walker.glb');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('body')).toHaveAttribute('data-joints', '22');
});
