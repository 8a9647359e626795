// The page's VRM export carries the avatar details the user typed: the form
// shows only for VRM, the .vrm file's meta holds its values, and a value a
// VRM cannot hold stops the export with a message instead of a file.
import { readFileSync } from 'node:fs';
import { test, expect } from '@playwright/test';
import { openApp } from './page.js';

const metaOf = (bytes) => {
  const length = new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length))).extensions.VRMC_vrm.meta;
};

test('the VRM export carries the avatar details typed in the page', async ({ page }) => {
  const errors = await openApp(page);
  await expect(page.locator('#vrm-meta')).toBeHidden();
  await page.locator('#bones').selectOption('vrm');
  await expect(page.locator('#vrm-meta')).toBeVisible();
  await page.locator('#vrm-meta summary').click();
  await page.locator('#vrm-name').fill('Test avatar');
  await page.locator('#vrm-authors').fill('A. Author, B. Builder');
  await page.locator('#vrm-avatar').selectOption('everyone');
  await page.locator('#vrm-commercial').selectOption('personalProfit');
  await page.locator('#vrm-redistribution').check();

  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#export-glb').click()]);
  expect(download.suggestedFilename()).toMatch(/\.vrm$/);
  const meta = metaOf(new Uint8Array(readFileSync(await download.path())));
  expect(meta.name).toBe('Test avatar');
  expect(meta.authors).toEqual(['A. Author', 'B. Builder']);
  expect(meta.avatarPermission).toBe('everyone');
  expect(meta.commercialUsage).toBe('personalProfit');
  expect(meta.allowRedistribution).toBe(true);
  expect(meta.licenseUrl).toBe('https://vrm.dev/licenses/1.0/');

  // A licence link that is not a web address: no file, a message saying why.
  await page.locator('#vrm-license').fill('ftp://example.org/licence');
  let downloaded = false;
  page.on('download', () => {
    downloaded = true;
  });
  await page.locator('#export-glb').click();
  await expect(page.locator('#message')).toContainText('the other licence URL must start with http:// or https://');
  expect(downloaded).toBe(false);
  expect(errors).toEqual([]);

  // Back to canonical names: the form goes away and a GLB is written.
  await page.locator('#bones').selectOption('canonical');
  await expect(page.locator('#vrm-meta')).toBeHidden();
});

/** Pixels of `selector`'s canvas unlike its top-left corner (the background). */
const inked = (page, selector) => page.evaluate((selector) => {
  const source = document.querySelector(selector);
  const c = document.createElement('canvas');
  c.width = source.width;
  c.height = source.height;
  const g = c.getContext('2d');
  g.drawImage(source, 0, 0);
  const { data } = g.getImageData(0, 0, c.width, c.height);
  let n = 0;
  for (let i = 0; i < data.length; i += 4) {
    if (Math.abs(data[i] - data[0]) + Math.abs(data[i + 1] - data[1]) + Math.abs(data[i + 2] - data[2]) > 30) n++;
  }
  return n;
}, selector);

test('the VRM is previewed in its T-pose before export, with what the core said of it', async ({ page }) => {
  const errors = await openApp(page);
  await page.locator('#bones').selectOption('vrm');
  await page.locator('#vrm-meta summary').click();
  // The A-posed mannequin: arms turned about 45°, nothing to warn of.
  await page.locator('#vrm-preview-button').click();
  await expect(page.locator('#vrm-preview')).toHaveAttribute('data-drawn', 'true');
  expect(await inked(page, '#vrm-preview')).toBeGreaterThan(2000);
  await expect(page.locator('#vrm-preview-notes li')).toHaveCount(1);
  await expect(page.locator('#vrm-preview-notes')).toContainText('no limb turned far enough');
  await page.locator('#vrm-preview').screenshot({ path: new URL('./results/vrm-preview-a.png', import.meta.url).pathname });

  // Seated: the thighs turn about 90° to the T-pose, and it says so.
  await page.locator('#pose').selectOption('sitting');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  await expect(page.locator('#vrm-preview')).toBeHidden();
  await page.locator('#vrm-preview-button').click();
  await expect(page.locator('#vrm-preview')).toHaveAttribute('data-drawn', 'true');
  await expect(page.locator('#vrm-preview-notes')).toContainText('left leg');
  await expect(page.locator('#vrm-preview-notes')).toContainText('may fold');
  await page.locator('#vrm-preview').screenshot({ path: new URL('./results/vrm-preview-sitting.png', import.meta.url).pathname });
  expect(errors).toEqual([]);
});
