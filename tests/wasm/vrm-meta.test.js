// The VRM meta the user fills in (lib/vrm-meta.js) is what three-vrm reads
// from the file, the rest of the file unchanged; bad meta and files that are
// not VRM are refused in words.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin } from '@pixiv/three-vrm';
import validator from 'gltf-validator';
import { initSync, mannequin, rig_arrays_with_joints } from '../../web/pkg/isorig_wasm.js';
import { checkMeta, withVrmMeta } from '../../web/lib/vrm-meta.js';
import { parseGlb } from '../../web/lib/bake.js';

let vrm;
let glb;
beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  const m = mannequin('t', 0.03);
  vrm = rig_arrays_with_joints(m.positions, m.indices, m.joints, 'vrm');
  glb = rig_arrays_with_joints(m.positions, m.indices, m.joints, 'canonical');
});

function loadVrm(bytes) {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => loader.parse(buffer, '', resolve, reject));
}

const META = {
  name: 'Ada',
  authors: 'Ada L., B. Babbage',
  version: '2.1',
  copyrightInformation: '© 2026 Ada L.',
  contactInformation: 'ada@example.org',
  otherLicenseUrl: 'https://example.org/licence',
  avatarPermission: 'everyone',
  commercialUsage: 'corporation',
  creditNotation: 'unnecessary',
  modification: 'allowModification',
  allowRedistribution: true,
};

describe('VRM meta', () => {
  it('is read back by three-vrm as the user gave it', async () => {
    const out = withVrmMeta(vrm, META);
    const { meta } = (await loadVrm(out)).userData.vrm;
    expect(meta.metaVersion).toBe('1');
    expect(meta.name).toBe('Ada');
    expect(meta.authors).toEqual(['Ada L.', 'B. Babbage']);
    expect(meta.version).toBe('2.1');
    expect(meta.copyrightInformation).toBe('© 2026 Ada L.');
    expect(meta.contactInformation).toBe('ada@example.org');
    expect(meta.licenseUrl).toBe('https://vrm.dev/licenses/1.0/');
    expect(meta.otherLicenseUrl).toBe('https://example.org/licence');
    expect(meta.avatarPermission).toBe('everyone');
    expect(meta.commercialUsage).toBe('corporation');
    expect(meta.creditNotation).toBe('unnecessary');
    expect(meta.modification).toBe('allowModification');
    expect(meta.allowRedistribution).toBe(true);
    // What the form does not ask keeps the core's value.
    expect(meta.allowExcessivelyViolentUsage).toBe(false);
  });

  it('leaves the rest of the file as the core wrote it', async () => {
    const before = parseGlb(vrm);
    const after = parseGlb(withVrmMeta(vrm, META));
    expect(Buffer.from(after.bin).equals(Buffer.from(before.bin))).toBe(true);
    expect(after.json.extensions.VRMC_vrm.humanoid).toEqual(before.json.extensions.VRMC_vrm.humanoid);
    expect(JSON.stringify(after.json.nodes)).toBe(JSON.stringify(before.json.nodes));
    const [a, b] = await Promise.all([validator.validateBytes(withVrmMeta(vrm, META)), validator.validateBytes(vrm)]);
    expect(a.issues.numErrors).toBe(0);
    expect(a.issues.numWarnings).toBe(0);
    expect(a.issues.numInfos).toBe(b.issues.numInfos);
  });

  it('refuses meta a VRM cannot hold, in words', () => {
    expect(checkMeta(META)).toEqual([]);
    expect(checkMeta({ ...META, name: '  ' })).toContain('the avatar needs a name');
    expect(checkMeta({ ...META, authors: ' , ' })).toContain('the avatar needs at least one author');
    expect(checkMeta({ ...META, otherLicenseUrl: 'file:///etc/passwd' })).toContain(
      'the other licence URL must start with http:// or https://',
    );
    expect(checkMeta({ ...META, commercialUsage: 'anything' })[0]).toMatch(/^commercialUsage must be one of/);
    expect(checkMeta({ ...META, name: 'x'.repeat(201) })).toContain('name is longer than 200 characters');
    expect(() => withVrmMeta(vrm, { ...META, name: '' })).toThrow('the avatar needs a name');
  });

  it('refuses a file that is not VRM 1.0', () => {
    expect(() => withVrmMeta(glb, META)).toThrow('not a VRM 1.0 file');
    expect(() => withVrmMeta(new Uint8Array([1, 2, 3]), META)).toThrow('not a binary glTF');
  });
});
