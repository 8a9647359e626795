// An OBJ dropped on the page with its MTL and a PNG: the view shows the
// texture on the rigged mesh, and the exported GLB (canonical, and bound again
// with Mixamo names) carries the material and the PNG's bytes as they are,
// and passes the Khronos validator; that GLB opened again keeps them.
import { readFileSync, mkdirSync, writeFileSync } from 'node:fs';
import { deflateSync } from 'node:zlib';
import { test, expect } from '@playwright/test';
import { exportGlb, validateInPage } from './page.js';
import { initSync, mannequin } from '../../web/pkg/isorig_wasm.js';

const RESULTS = new URL('./results/', import.meta.url);
const shot = (name) => new URL(name, RESULTS).pathname;

test.beforeAll(() => mkdirSync(RESULTS, { recursive: true }));

function crc32(bytes) {
  let crc = ~0;
  for (const b of bytes) {
    crc ^= b;
    for (let k = 0; k < 8; k++) crc = crc & 1 ? (crc >>> 1) ^ 0xedb88320 : crc >>> 1;
  }
  return ~crc >>> 0;
}

/** A `size`² RGBA PNG of stripes (red and blue), written here. */
function png(size) {
  const raw = Buffer.alloc(size * (4 * size + 1));
  for (let y = 0; y < size; y++) {
    for (let x = 0; x < size; x++) {
      const at = y * (4 * size + 1) + 1 + 4 * x;
      const red = Math.floor(y / 4) % 2 === 0;
      raw.set(red ? [230, 40, 40, 255] : [40, 60, 230, 255], at);
    }
  }
  const chunk = (kind, data) => {
    const body = Buffer.concat([Buffer.from(kind, 'ascii'), data]);
    const out = Buffer.alloc(body.length + 8);
    out.writeUInt32BE(data.length, 0);
    body.copy(out, 4);
    out.writeUInt32BE(crc32(body), body.length + 4);
    return out;
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(size, 0);
  ihdr.writeUInt32BE(size, 4);
  ihdr.set([8, 6, 0, 0, 0], 8);
  return Buffer.concat([
    Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    chunk('IHDR', ihdr), chunk('IDAT', deflateSync(raw)), chunk('IEND', Buffer.alloc(0)),
  ]);
}

/** The wasm mannequin as an OBJ with planar texture coordinates, the faces above the hips in `skin`, the rest in `cloth`. */
function texturedObj() {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('t', 0.025);
  const p = m.positions;
  const lines = ['mtllib man.mtl'];
  for (let v = 0; v < p.length; v += 3) {
    lines.push(`v ${p[v]} ${p[v + 1]} ${p[v + 2]}`, `vt ${p[v] / 2 + 0.5} ${p[v + 1] / 2}`);
  }
  const t = m.indices;
  const hips = m.joints[1 + 14 * 3];
  const faces = { skin: [], cloth: [] };
  for (let i = 0; i < t.length / 3; i++) {
    const c = [0, 1, 2].map((k) => `${t[3 * i + k] + 1}/${t[3 * i + k] + 1}`);
    faces[p[3 * t[3 * i] + 1] > hips ? 'skin' : 'cloth'].push(`f ${c.join(' ')}`);
  }
  lines.push('usemtl skin', ...faces.skin, 'usemtl cloth', ...faces.cloth);
  return lines.join('\n') + '\n';
}

function glbParts(bytes) {
  const length = bytes.readUInt32LE(12);
  const json = JSON.parse(bytes.subarray(20, 20 + length).toString('utf8'));
  const bin = bytes.subarray(20 + length + 8);
  return { json, bin };
}

test('an OBJ dropped with its MTL and PNG shows and exports its texture', async ({ page }) => {
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto('/');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  const texture = png(32);
  const mtl = 'newmtl skin\nKd 0.8 0.8 0.8\nmap_Kd skin.png\nnewmtl cloth\nKd 0.2 0.6 0.3\n';
  await page.evaluate(({ obj, mtl, png }) => {
    const transfer = new DataTransfer();
    const bytes = Uint8Array.from(atob(png), (c) => c.charCodeAt(0));
    transfer.items.add(new File([mtl], 'man.mtl', { type: 'text/plain' }));
    transfer.items.add(new File([obj], 'man.obj', { type: 'text/plain' }));
    transfer.items.add(new File([bytes], 'skin.png', { type: 'image/png' }));
    document.querySelector('#viewport').dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true }));
  }, { obj: texturedObj(), mtl, png: texture.toString('base64') });
  await expect(page.locator('#model-name')).toHaveText('man.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');

  // The view draws the rigged mesh with the texture and the cloth's colour.
  const shown = await page.evaluate(() => window.isorig.viewer.skinnedParts.map((p) => ({
    name: p.material.name, map: Boolean(p.material.map?.image), size: p.material.map?.image?.width ?? 0,
    colour: p.material.color.getHexString(),
  })));
  expect(shown.map((s) => s.name)).toEqual(['skin', 'cloth']);
  expect(shown[0]).toMatchObject({ map: true, size: 32 });
  expect(shown[1].map).toBe(false);
  expect(await page.locator('#warnings li').allTextContents()).not.toContainEqual(expect.stringContaining('texture'));
  await page.locator('#xray').uncheck();
  await page.screenshot({ path: shot('textured-obj.png') });

  for (const bones of ['canonical', 'mixamo']) {
    const bytes = (await exportGlb(page, bones)).bytes;
    writeFileSync(shot(`textured-${bones}.glb`), bytes);
    const { json, bin } = glbParts(bytes);
    const primitives = json.meshes[0].primitives;
    expect(primitives.map((p) => json.materials[p.material].name)).toEqual(['skin', 'cloth']);
    const skin = json.materials[primitives[0].material].pbrMetallicRoughness;
    const image = json.images[json.textures[skin.baseColorTexture.index].source];
    expect(image.mimeType).toBe('image/png');
    const view = json.bufferViews[image.bufferView];
    expect(Buffer.compare(bin.subarray(view.byteOffset, view.byteOffset + view.byteLength), texture)).toBe(0);
    const uv = json.accessors[primitives[0].attributes.TEXCOORD_0];
    expect(uv.count).toBe(json.accessors[primitives[0].attributes.POSITION].count);
    const report = await validateInPage(page, bytes);
    expect(report.errors, JSON.stringify(report.messages)).toBe(0);
    expect(report.warnings, JSON.stringify(report.messages)).toBe(0);
  }

  // That GLB opened as the input keeps its materials and the PNG's bytes through a second rig.
  const textured = readFileSync(shot('textured-canonical.glb'));
  await page.locator('#file').setInputFiles({ name: 'textured.glb', mimeType: 'model/gltf-binary', buffer: textured });
  await expect(page.locator('#model-name')).toHaveText('textured.glb');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  const again = (await exportGlb(page, 'canonical')).bytes;
  const { json, bin } = glbParts(again);
  const primitives = json.meshes[0].primitives;
  expect(primitives.map((p) => json.materials[p.material].name)).toEqual(['skin', 'cloth']);
  const skin = json.materials[primitives[0].material].pbrMetallicRoughness;
  const view = json.bufferViews[json.images[json.textures[skin.baseColorTexture.index].source].bufferView];
  expect(Buffer.compare(bin.subarray(view.byteOffset, view.byteOffset + view.byteLength), texture)).toBe(0);
  const cloth = json.materials[primitives[1].material].pbrMetallicRoughness.baseColorFactor;
  expect(cloth.map((c) => Math.round(c * 100) / 100)).toEqual([0.2, 0.6, 0.3, 1]);
  const report = await validateInPage(page, again);
  expect(report.errors, JSON.stringify(report.messages)).toBe(0);
  expect(report.warnings, JSON.stringify(report.messages)).toBe(0);
  expect(errors).toEqual([]);
});

test('an OBJ whose MTL is not among the dropped files is rigged untextured, with a warning', async ({ page }) => {
  await page.goto('/');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await page.locator('#file').setInputFiles([
    { name: 'man.obj', mimeType: 'text/plain', buffer: Buffer.from(texturedObj()) },
    { name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('not a material') },
  ]);
  await expect(page.locator('#model-name')).toHaveText('man.obj');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#warnings')).toContainText("material library 'man.mtl' was not given with the OBJ");
});
