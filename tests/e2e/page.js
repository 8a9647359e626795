// What the page's tests share: opening the app, exporting its GLB, and the
// Khronos validator run inside the page.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { expect } from '@playwright/test';

const VALIDATOR = fileURLToPath(new URL('../../node_modules/gltf-validator/gltf_validator.dart.js', import.meta.url));

/**
 * Open the page and wait until its mannequin is rigged; the list of the
 * page's uncaught errors (and, with `consoleErrors`, what it logs as errors)
 * fills as the test goes.
 */
export async function openApp(page, { consoleErrors = false } = {}) {
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  if (consoleErrors) page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto('/');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  return errors;
}

/** Export the GLB with `bones` names: the file's suggested name and bytes. */
export async function exportGlb(page, bones) {
  await page.locator('#bones').selectOption(bones);
  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#export-glb').click()]);
  return { name: download.suggestedFilename(), bytes: readFileSync(await download.path()) };
}

/** Khronos glTF-Validator, loaded into the page as a classic script (it exports to `self.exports`). */
export async function validateInPage(page, bytes) {
  const loaded = await page.evaluate(() => Boolean(window.gltfValidator));
  if (!loaded) {
    await page.addScriptTag({ content: 'window.exports = {};' });
    await page.addScriptTag({ path: VALIDATOR });
    await page.evaluate(() => { window.gltfValidator = window.exports; });
  }
  return page.evaluate(async (b64) => {
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const report = await window.gltfValidator.validateBytes(data, { maxIssues: 100 });
    return { errors: report.issues.numErrors, warnings: report.issues.numWarnings, messages: report.issues.messages.slice(0, 5) };
  }, bytes.toString('base64'));
}

/** Where points of the model's frame ([x, y, z]) are on the page now, as the viewer's camera sees them. */
export function screenOf(page, points) {
  return page.evaluate((points) => {
    const { viewer, lib: { THREE } } = window.isorig;
    const rect = viewer.canvas.getBoundingClientRect();
    return points.map((p) => {
      const v = new THREE.Vector3(...p).project(viewer.camera);
      return { x: rect.left + ((v.x + 1) / 2) * rect.width, y: rect.top + ((1 - v.y) / 2) * rect.height };
    });
  }, points);
}
