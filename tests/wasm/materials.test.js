// Files dropped or picked with an OBJ: which is the mesh, which files are its
// companions (its folder and below, keyed by path from it), a dropped folder
// walked; and the wasm binding asks only for paths inside the folder.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { initSync, bind_obj_files, mannequin } from '../../web/pkg/isorig_wasm.js';
import { droppedEntries, meshAndCompanions, readCompanions } from '../../web/loaders.js';

beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
});

const file = (name, text = name) => ({ name, size: text.length, arrayBuffer: async () => new TextEncoder().encode(text).buffer });

/** A directory entry as `webkitGetAsEntry` gives one, two entries per `readEntries` call. */
function directory(name, children) {
  return {
    name, isFile: false, isDirectory: true,
    createReader() {
      let at = 0;
      return { readEntries: (done) => { done(children.slice(at, at + 2)); at += 2; } };
    },
  };
}
const fileEntry = (name) => ({ name, isFile: true, isDirectory: false, file: (done) => done(file(name)) });

describe('files dropped with an OBJ', () => {
  it('take the OBJ nearest the top and the files in its folder, by path from it', () => {
    const list = [
      { file: file('secret.png'), path: 'pack/secret.png' },
      { file: file('man.mtl'), path: 'pack/model/man.mtl' },
      { file: file('man.obj'), path: 'pack/model/man.obj' },
      { file: file('skin.png'), path: 'pack/model/tex/skin.png' },
      { file: file('other.obj'), path: 'pack/model/old/other.obj' },
      { file: file('man.glb'), path: 'pack/model/man.glb' },
    ];
    const { mesh, companions } = meshAndCompanions(list);
    expect(mesh.path).toBe('pack/model/man.obj');
    expect(companions.map((c) => c.path).sort()).toEqual(['man.mtl', 'tex/skin.png']);
    expect(meshAndCompanions([{ file: file('a.mtl'), path: 'a.mtl' }]).mesh).toBeNull();
    // No OBJ: the first other mesh, alone.
    expect(meshAndCompanions([{ file: file('x.stl'), path: 'x.stl' }]).mesh.path).toBe('x.stl');
  });

  it('walk a dropped folder, however many batches its entries come in', async () => {
    const tree = directory('pack', [
      fileEntry('readme.txt'),
      directory('model', [fileEntry('man.obj'), fileEntry('man.mtl'), directory('tex', [fileEntry('skin.png')])]),
    ]);
    const transfer = { items: [{ kind: 'file', webkitGetAsEntry: () => tree }], files: [] };
    const list = await droppedEntries(transfer)();
    expect(list.map((f) => f.path).sort()).toEqual(
      ['pack/model/man.mtl', 'pack/model/man.obj', 'pack/model/tex/skin.png', 'pack/readme.txt'],
    );
    const { companions } = meshAndCompanions(list);
    const files = await readCompanions(companions);
    expect(Object.keys(files).sort()).toEqual(['man.mtl', 'tex/skin.png']);
    expect(new TextDecoder().decode(files['man.mtl'])).toBe('man.mtl');
    // Files without entries (a synthetic drop, a file input) keep their names.
    const plain = await droppedEntries({ items: [], files: [file('a.obj')] })();
    expect(plain.map((f) => f.path)).toEqual(['a.obj']);
  });

  it('are asked for by the core only inside the folder', () => {
    const m = mannequin('t', 0.03);
    const p = m.positions;
    let obj = 'mtllib ../up.mtl\nmtllib man.mtl\n';
    for (let v = 0; v < p.length; v += 3) obj += `v ${p[v]} ${p[v + 1]} ${p[v + 2]}\nvt ${p[v]} ${p[v + 1]}\n`;
    obj += 'usemtl skin\n';
    const t = m.indices;
    for (let i = 0; i < t.length; i += 3) obj += `f ${[0, 1, 2].map((k) => `${t[i + k] + 1}/${t[i + k] + 1}`).join(' ')}\n`;
    const png = Uint8Array.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 0x49, 0x48, 0x44, 0x52]);
    const asked = [];
    const files = new Proxy({
      'man.mtl': new TextEncoder().encode('newmtl skin\nmap_Kd ../secret.png\n'),
      '../up.mtl': new TextEncoder().encode('newmtl skin\nKd 1 0 0\n'),
      '../secret.png': png,
    }, { get: (target, key) => { asked.push(key); return target[key]; } });
    const bound = bind_obj_files(new TextEncoder().encode(obj), m.joints, 'canonical', files);
    const warnings = bound.warnings;
    bound.free();
    expect(asked).toEqual(['man.mtl']);
    expect(warnings.join('\n')).toContain("'../up.mtl' leaves the OBJ's folder");
    expect(warnings.join('\n')).toContain("'../secret.png' leaves the OBJ's folder");
  });
});
