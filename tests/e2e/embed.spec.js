// Embedding: the example page with two <isorig-viewer> elements, the library's
// extractSkeleton (the built lib/isorig.js, imported by a page), and the
// distance-from-head view of the demo page.
import { readFileSync, mkdirSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { initSync, mannequin } from '../../web/pkg/isorig_wasm.js';
import { meshToObj } from '../../web/obj.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

let sittingObj;
test.beforeAll(() => {
  mkdirSync(RESULTS, { recursive: true });
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('sitting', 0.03);
  sittingObj = meshToObj(m.positions, m.indices);
});

function watch(page, baseURL) {
  const origin = new URL(baseURL).origin;
  const foreign = [];
  const errors = [];
  page.on('request', (request) => {
    const url = request.url();
    if (url.startsWith('data:') || url.startsWith('blob:')) return;
    if (new URL(url).origin !== origin) foreign.push(url);
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  return { foreign, errors };
}

/** Non-background pixels of the canvas in an element's shadow root (drawn into a 2D canvas). */
function inked(page, id) {
  return page.evaluate((elementId) => {
    const canvas = document.getElementById(elementId).shadowRoot.querySelector('canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const g = copy.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const d = g.getImageData(0, 0, copy.width, copy.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0x1d) + Math.abs(d[i + 1] - 0x21) + Math.abs(d[i + 2] - 0x27) > 24) n++;
    }
    return n / (copy.width * copy.height);
  }, id);
}

const skeletons = (page) => page.evaluate(() => window.isorigEmbed.events.filter((e) => e.type === 'isorig-skeleton'));

async function openExample(page) {
  await page.goto('/embed.html');
  await expect(page.locator('#small')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#large')).toHaveAttribute('data-state', 'ready');
}

test('the example page: two viewers rig and draw, events are logged, nothing leaves the origin', async ({ page, baseURL }) => {
  const { foreign, errors } = watch(page, baseURL);
  await openExample(page);
  const done = await skeletons(page);
  expect(done.map((e) => e.id).sort()).toEqual(['large', 'small']);
  expect(done.every((e) => e.joints === 22)).toBe(true);
  const progress = await page.evaluate(() => window.isorigEmbed.events.filter((e) => e.type === 'isorig-progress' && e.id === 'large').map((e) => e.detail));
  expect(progress).toEqual(['fetch', 'load', 'surface', 'geodesic', 'isolines', 'joints']);
  await expect(page.locator('#log')).toContainText('large: skeleton with 22 joints');
  await expect(page.locator('#log')).toContainText('small: skeleton with 22 joints');
  // .result: the library's shape.
  const result = await page.evaluate(() => {
    const r = document.getElementById('large').result;
    return { joints: r.joints, features: Object.keys(r.features), total: r.timings.total, json: JSON.parse(r.skeletonJson).format };
  });
  expect(result.joints).toHaveLength(22);
  expect(result.joints[0]).toMatchObject({ name: 'pelvis', parent: null });
  expect(result.joints.find((j) => j.name === 'knee_l').parent).toBe('hip_l');
  expect(result.features.sort()).toEqual(['foot_l', 'foot_r', 'hand_l', 'hand_r', 'head']);
  expect(result.json).toBe('isorig-skeleton');
  // Both canvases, in their shadow roots, are drawn, at their own sizes.
  await page.waitForTimeout(150);
  expect(await inked(page, 'small')).toBeGreaterThan(0.03);
  expect(await inked(page, 'large')).toBeGreaterThan(0.03);
  const sizes = await page.evaluate(() => ['small', 'large'].map((id) => {
    const c = document.getElementById(id).shadowRoot.querySelector('canvas');
    return [c.clientWidth, c.clientHeight];
  }));
  expect(sizes).toEqual([[260, 320], [520, 440]]);
  // Renders only on change: a still view draws no frames.
  const frames = () => page.evaluate(() => ['small', 'large'].map((id) => document.getElementById(id).viewer.frames));
  const before = await frames();
  await page.waitForTimeout(400);
  expect(await frames()).toEqual(before);
  await page.screenshot({ path: shot('embed.png'), fullPage: true });
  expect(errors).toEqual([]);
  expect(foreign).toEqual([]);
});

test('resizing an element resizes its canvas; attributes re-run or restyle it', async ({ page }) => {
  await openExample(page);
  const canvasSize = () => page.evaluate(() => {
    const c = document.getElementById('small').shadowRoot.querySelector('canvas');
    return { w: c.width, h: c.height, cw: c.clientWidth, ch: c.clientHeight };
  });
  const before = await canvasSize();
  await page.evaluate(() => Object.assign(document.getElementById('small').style, { width: '400px', height: '300px' }));
  await expect.poll(async () => (await canvasSize()).cw).toBe(400);
  // The ResizeObserver runs after layout, so the drawing buffer follows the
  // box a frame later than clientWidth does.
  await expect.poll(async () => (await canvasSize()).w).toBeGreaterThan(before.w);
  const after = await canvasSize();
  expect(after.ch).toBe(300);
  expect(after.w).toBeGreaterThan(before.w);
  expect(after.w / after.h).toBeCloseTo(400 / 300, 1);
  await page.waitForTimeout(100);
  expect(await inked(page, 'small')).toBeGreaterThan(0.03);
  // xray and view change the drawing without a new extraction.
  const count = async () => (await skeletons(page)).length;
  const n = await count();
  await page.evaluate(() => {
    const el = document.getElementById('small');
    el.removeAttribute('xray');
    el.setAttribute('view', 'distance');
  });
  await page.waitForTimeout(200);
  expect(await count()).toBe(n);
  // method re-runs it.
  await page.evaluate(() => document.getElementById('small').setAttribute('method', 'paper'));
  await expect.poll(count).toBe(n + 1);
  // A bad src is reported in an event and in words in the element.
  await page.evaluate(() => document.getElementById('small').setAttribute('src', 'examples/missing.obj'));
  await expect(page.locator('#small')).toHaveAttribute('data-state', 'error');
  const error = await page.evaluate(() => window.isorigEmbed.events.findLast((e) => e.type === 'isorig-error'));
  expect(error.detail).toMatch(/HTTP 404/);
  await expect(page.locator('#small').locator('.status')).toContainText('Could not rig missing.obj');
  expect(await page.evaluate(() => document.getElementById('small').result)).toBeNull();
});

test('removing an element terminates its worker and releases its view', async ({ page, baseURL }) => {
  const { errors } = watch(page, baseURL);
  await openExample(page);
  const stats = () => page.evaluate(() => ({ ...window.isorigEmbed.workerStats }));
  const before = await stats();
  expect(before.started - before.terminated).toBe(2);
  await page.evaluate(() => {
    window.removed = document.getElementById('large');
    window.removed.remove();
  });
  const after = await stats();
  expect(after.terminated).toBe(before.terminated + 1);
  expect(after.started - after.terminated).toBe(1);
  const gone = await page.evaluate(() => {
    const el = window.removed;
    return { viewer: el.viewer, canvas: el.shadowRoot.querySelector('canvas'), state: el.dataset.state };
  });
  expect(gone).toEqual({ viewer: null, canvas: null, state: 'disconnected' });
  // Removed while working: the job is dropped, no event or error follows.
  const events = await page.evaluate(async () => {
    const el = document.createElement('isorig-viewer');
    el.id = 'third';
    document.body.append(el);
    await new Promise((r) => setTimeout(r, 30));
    el.remove();
    await new Promise((r) => setTimeout(r, 1500));
    return window.isorigEmbed.events.filter((e) => e.id === 'third' && e.type !== 'isorig-progress');
  });
  expect(events).toEqual([]);
  expect((await stats()).started - (await stats()).terminated).toBe(1);
  // Put back, it starts again: a new worker, a new skeleton.
  await page.evaluate(() => document.querySelector('.row').append(window.removed));
  await expect.poll(async () => (await skeletons(page)).filter((e) => e.id === 'large').length).toBe(2);
  await expect(page.locator('#large')).toHaveAttribute('data-state', 'ready');
  expect(await inked(page, 'large')).toBeGreaterThan(0.03);
  expect(errors).toEqual([]);
});

test('an element survives a WebGL context loss', async ({ page }) => {
  await openExample(page);
  const lose = await page.evaluate(() => {
    const el = document.getElementById('small');
    const ext = el.viewer.renderer.getContext().getExtension('WEBGL_lose_context');
    ext.loseContext();
    window.__restoreContext = () => ext.restoreContext();
    return Boolean(ext);
  });
  expect(lose).toBe(true);
  await expect(page.locator('#small')).toHaveAttribute('data-context', 'lost');
  await expect(page.locator('#small').locator('.status')).toContainText('3D view was lost');
  await page.evaluate(() => window.__restoreContext());
  await expect(page.locator('#small')).toHaveAttribute('data-context', 'restored');
  await page.waitForTimeout(200);
  expect(await inked(page, 'small')).toBeGreaterThan(0.03);
  await expect(page.locator('#small').locator('.status')).toBeHidden();
});

test('extractSkeleton (built lib/isorig.js): OBJ bytes, Blob, arrays, a bad file, an abort', async ({ page, baseURL }) => {
  const { foreign, errors } = watch(page, baseURL);
  await page.goto('/embed.html');
  const out = await page.evaluate(async (objText) => {
    const { extractSkeleton, JOINT_NAMES } = await import('./lib/isorig.js');
    const bytes = new TextEncoder().encode(objText);
    const stages = [];
    const fromBytes = await extractSkeleton(bytes.buffer, { onProgress: (s) => stages.push(s) });
    const fromBlob = await extractSkeleton(new Blob([objText]), { options: { method: 'paper', keepDebug: true } });
    // Arrays: the same mesh, parsed here.
    const positions = [];
    const indices = [];
    for (const line of objText.split('\n')) {
      const [k, ...rest] = line.split(' ');
      if (k === 'v') positions.push(...rest.map(Number));
      if (k === 'f') indices.push(...rest.map((x) => Number(x) - 1));
    }
    const fromArrays = await extractSkeleton({ positions: new Float32Array(positions), indices: new Uint32Array(indices) });
    const failure = await extractSkeleton(new TextEncoder().encode('hello, this is not a mesh\n'))
      .then(() => null, (e) => ({ isError: e instanceof Error, message: e.message }));
    const badInput = await extractSkeleton(42).then(() => null, (e) => e.message);
    // Aborted mid-run: at a progress report, not after a delay, which a
    // quick extraction on a busy machine can outrun.
    const controller = new AbortController();
    const abortMidway = (stage) => { if (stage === 'geodesic') controller.abort(); };
    const aborted = await extractSkeleton(bytes, { signal: controller.signal, onProgress: abortMidway })
      .then(() => null, (e) => ({ name: e.name, isError: e instanceof Error }));
    const early = await extractSkeleton(bytes, { signal: AbortSignal.abort() }).then(() => null, (e) => e.name);
    // Still works after the abort (a fresh worker).
    const again = await extractSkeleton(bytes);
    return {
      stages,
      names: fromBytes.joints.map((j) => j.name),
      expected: JOINT_NAMES,
      first: fromBytes.joints[5],
      debugDefault: 'debug' in fromBytes,
      blob: fromBlob.joints.length,
      blobSurface: fromBlob.debug.workingSurface.fromHead.length === fromBlob.debug.workingSurface.positions.length / 3,
      arrays: fromArrays.joints.length,
      same: fromArrays.joints.every((j, i) => j.position.every((x, k) => Math.abs(x - fromBytes.joints[i].position[k]) < 1e-3)),
      failure,
      badInput,
      aborted,
      early,
      again: again.joints.length,
    };
  }, sittingObj);
  expect(out.stages).toEqual(['load', 'surface', 'geodesic', 'isolines', 'joints']);
  expect(out.names).toHaveLength(22);
  expect(out.names).toEqual(out.expected);
  expect(out.first.name).toBe('head_top');
  expect(out.first.parent).toBe('head');
  expect(out.first.position).toHaveLength(3);
  expect(out.debugDefault).toBe(false);
  expect(out.blob).toBe(22);
  expect(out.blobSurface).toBe(true);
  expect(out.arrays).toBe(22);
  expect(out.same).toBe(true);
  expect(out.failure).toEqual({ isError: true, message: expect.stringMatching(/not a readable OBJ file/) });
  expect(out.badInput).toMatch(/input must be OBJ bytes/);
  expect(out.aborted).toEqual({ name: 'AbortError', isError: true });
  expect(out.early).toBe('AbortError');
  expect(out.again).toBe(22);
  expect(errors).toEqual([]);
  expect(foreign).toEqual([]);
});

test('the demo page draws the working surface by distance from the head', async ({ page }) => {
  await page.goto('/');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  // Colourful pixels: viridis is saturated, the plain model is not.
  const saturated = () => page.evaluate(() => {
    const { viewer } = window.isorig;
    viewer.renderNow();
    const gl = viewer.renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const p = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, p);
    let n = 0;
    for (let i = 0; i < p.length; i += 4) {
      const max = Math.max(p[i], p[i + 1], p[i + 2]);
      const min = Math.min(p[i], p[i + 1], p[i + 2]);
      if (max > 60 && (max - min) / max > 0.45) n++;
    }
    return n / (w * h);
  });
  await page.locator('#xray').uncheck();
  const plain = await saturated();
  await page.locator('#distance').check();
  await page.waitForTimeout(200);
  const coloured = await saturated();
  expect(coloured).toBeGreaterThan(0.05);
  expect(coloured).toBeGreaterThan(plain * 3);
  expect(await page.evaluate(() => window.isorig.viewer.model.visible)).toBe(false);
  await expect(page.locator('.distance-legend')).toBeVisible();
  await expect(page.locator('.distance-legend')).toContainText('distance from head');
  await page.screenshot({ path: shot('distance.png') });
  await page.locator('[data-layer="headIsolines"]').check();
  await page.waitForTimeout(200);
  await page.screenshot({ path: shot('distance-isolines.png') });
  await page.locator('#distance').uncheck();
  await page.waitForTimeout(100);
  expect(await page.evaluate(() => window.isorig.viewer.model.visible)).toBe(true);
  await expect(page.locator('.distance-legend')).toBeHidden();
});
