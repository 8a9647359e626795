// The wasm module (web/pkg, built by `npm run build:wasm`) called from Node.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import {
  initSync,
  extract_arrays,
  extract_obj,
  joint_names,
  mannequin,
  pose_names,
  rig_arrays,
  rig_arrays_with_joints,
  rig_glb,
  rig_with_joints,
} from '../../web/pkg/isorig_wasm.js';
import { meshToObj } from '../../web/obj.js';

const NAMES = [
  'pelvis', 'spine', 'chest', 'neck', 'head', 'head_top',
  'shoulder_l', 'elbow_l', 'wrist_l', 'hand_tip_l',
  'shoulder_r', 'elbow_r', 'wrist_r', 'hand_tip_r',
  'hip_l', 'knee_l', 'ankle_l', 'toe_tip_l',
  'hip_r', 'knee_r', 'ankle_r', 'toe_tip_r',
];

beforeAll(() => {
  const bytes = readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url));
  initSync({ module: bytes });
});

describe('isorig-wasm from Node', () => {
  it('names the 22 joints and the poses', () => {
    expect(joint_names()).toEqual(NAMES);
    expect(pose_names()).toContain('a');
  });

  it('rigs the procedural mannequin: 22 named joints at finite positions', () => {
    const m = mannequin('a', 0.02);
    const positions = m.positions;
    const indices = m.indices;
    expect(positions).toBeInstanceOf(Float32Array);
    expect(indices).toBeInstanceOf(Uint32Array);
    expect(indices.length % 3).toBe(0);
    const stages = [];
    const r = extract_arrays(positions, indices, undefined, (s) => stages.push(s));
    expect(stages).toEqual(['load', 'surface', 'geodesic', 'isolines', 'joints']);
    const joints = r.joints;
    expect(joints).toHaveLength(66);
    expect(joints.every(Number.isFinite)).toBe(true);
    expect(Array.from(r.parents)).toHaveLength(22);
    const skeleton = JSON.parse(r.skeleton_json);
    expect(skeleton.format).toBe('isorig-skeleton');
    expect(skeleton.joints.map((j) => j.name)).toEqual(NAMES);
    expect(skeleton.timings_ms.total).toBeGreaterThan(0);
    // Close to the mannequin's own joints: within 15 cm on a 1.8 m figure.
    const truth = m.joints;
    for (let j = 0; j < 22; j++) {
      const d = Math.hypot(
        joints[3 * j] - truth[3 * j],
        joints[3 * j + 1] - truth[3 * j + 1],
        joints[3 * j + 2] - truth[3 * j + 2],
      );
      expect(d, NAMES[j]).toBeLessThan(0.15);
    }
    const debug = JSON.parse(r.debug_json);
    expect(debug.profiles.map((p) => p[0]).sort()).toEqual(['arm_l', 'arm_r', 'leg_l', 'leg_r', 'torso']);
    const starts = r.isoline_starts;
    expect(starts.length).toBe(r.isoline_levels.length + 1);
    expect(starts[starts.length - 1] * 3).toBe(r.isoline_points.length);
  });

  it('reads OBJ bytes', () => {
    const m = mannequin('t', 0.03);
    const obj = new TextEncoder().encode(meshToObj(m.positions, m.indices));
    const r = extract_obj(obj, { levels: 120, method: 'paper' }, null);
    expect(r.joints).toHaveLength(66);
  });

  it('throws an Error with the core message on bad input, and keeps working', () => {
    const notObj = new TextEncoder().encode('hello world\n');
    expect(() => extract_obj(notObj, undefined, null)).toThrow(/not a readable OBJ file/);
    expect(() => extract_obj(new Uint8Array(0), undefined, null)).toThrow(/the file is empty/);
    let error;
    try {
      extract_arrays(new Float32Array([0, 0, 0, 1, 0, 0]), new Uint32Array([0, 1, 5]), undefined, null);
    } catch (e) {
      error = e;
    }
    expect(error).toBeInstanceOf(Error);
    expect(error.message).toMatch(/missing vertex|refers/);
    expect(() => extract_obj(notObj, { levels: 5 }, null)).toThrow(/levels must be between 20 and 1000/);
    expect(() => extract_obj(notObj, { level: 5 }, null)).toThrow(/unknown option 'level'/);
    expect(() => extract_obj(notObj, { method: 'magic' }, null)).toThrow(/unknown method 'magic'/);
    expect(() => mannequin('dab', 0.02)).toThrow(/unknown pose 'dab'/);
    // A shape that is not human: a cube.
    const cube = meshToObj(
      new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1]),
      new Uint32Array([0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3]),
    );
    expect(() => extract_obj(new TextEncoder().encode(cube), undefined, null)).toThrow(/human/);
    // The module still works after errors.
    const m = mannequin('a', 0.03);
    expect(extract_arrays(m.positions, m.indices, { keepDebug: false }, null).debug_json).toBeUndefined();
  });

  it('rigs arrays and given joints: skinned GLBs, bad joints explained', () => {
    const m = mannequin('a', 0.03);
    const json = (glb) => {
      expect(new TextDecoder().decode(glb.subarray(0, 4))).toBe('glTF');
      const length = new DataView(glb.buffer, glb.byteOffset).getUint32(12, true);
      return JSON.parse(new TextDecoder().decode(glb.subarray(20, 20 + length)));
    };
    const stages = [];
    const extracted = json(rig_arrays(m.positions, m.indices, 'mixamo', { keepDebug: false }, (s) => stages.push(s)));
    expect(stages).toEqual(['load', 'surface', 'geodesic', 'isolines', 'joints', 'weights', 'export']);
    expect(extracted.skins[0].joints).toHaveLength(25);
    const given = json(rig_arrays_with_joints(m.positions, m.indices, m.joints, 'vrm'));
    expect(given.nodes.map((n) => n.name)).toContain('leftLowerArm');
    const obj = new TextEncoder().encode(meshToObj(m.positions, m.indices));
    const fromObj = json(rig_with_joints(obj, m.joints, undefined));
    const elbow = fromObj.nodes.find((n) => n.name === 'elbow_l');
    expect(elbow).toBeDefined();
    expect(() => rig_with_joints(obj, new Float32Array(65), null)).toThrow(/66 numbers/);
    expect(() => rig_arrays_with_joints(m.positions, m.indices, m.joints, 'unreal')).toThrow(/unknown bone names/);
  });

  it('reads what exporters write as the plain file, and names each hostile file\'s fault', () => {
    const m = mannequin('t', 0.03);
    const text = meshToObj(m.positions, m.indices);
    const bytes = (s) => new TextEncoder().encode(s);
    const options = { keepDebug: false };
    const plain = Array.from(extract_obj(bytes(text), options, null).joints);
    const lines = text.trimEnd().split('\n');
    const latin1 = Uint8Array.from([...'# mod\xe8le caf\xe9\no Mod\xe8le\n'].map((c) => c.charCodeAt(0)));
    const variants = {
      bom: bytes('\ufeff' + text),
      cr: bytes(lines.join('\r') + '\r'),
      crlf: bytes(lines.join('\r\n')),
      latin1: new Uint8Array([...latin1, ...bytes(text)]),
      comments: bytes(lines.map((l) => `${l} # note`).join('\n')),
      continued: bytes(lines.map((l) => l.replace(' ', ' \\\n ')).join('\n')),
    };
    const shown = extract_obj(bytes(text), options, null);
    expect(shown.mesh_positions.length).toBe(m.positions.length);
    expect(shown.mesh_indices.length).toBe(m.indices.length);
    for (const [name, file] of Object.entries(variants)) {
      const read = extract_obj(file, options, null);
      expect(Array.from(read.joints), name).toEqual(plain);
      // The mesh the page shows is the one the core read.
      expect(Array.from(read.mesh_positions), name).toEqual(Array.from(shown.mesh_positions));
      expect(Array.from(read.mesh_indices), name).toEqual(Array.from(shown.mesh_indices));
    }
    const tetrahedron = (v4) => bytes(`v 0 0 0\nv 1 0 0\nv 0 1 0\n${v4}\nf 4 2 3\nf 1 3 2\nf 1 4 3\nf 1 2 4\n`);
    const hostile = [
      [tetrahedron('v nan 0 0'), /vertex 4 has a NaN or infinite coordinate/],
      [tetrahedron('v 3e38 0 0'), /out of range: it spans 3\.0e38 units \(vertex 4 .*scale it down/],
      [tetrahedron('v 1 2'), /line 4: vertex 4 has 2 coordinates, not three/],
      [bytes('v 0 0 0\nv 1 0 0\nf 1 2 0\n'), /line 3: index 0/],
      [bytes('v 0 0 0\x00\x01'), /binary data/],
      [bytes('\ufeff'), /the file is empty/],
    ];
    for (const [file, message] of hostile) {
      expect(() => extract_obj(file, options, null)).toThrow(message);
      expect(() => rig_glb(file, undefined, options, null)).toThrow(message);
    }
    // One face of 21 million corners: refused by the count of its triangles
    // before the reader allocates for them.
    const head = bytes('v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf');
    const corners = 21_000_000;
    const polygon = new Uint8Array(head.length + 2 * corners + 1);
    polygon.set(head);
    for (let i = 0; i < corners; i++) {
      polygon[head.length + 2 * i] = 0x20;
      polygon[head.length + 2 * i + 1] = 0x31 + (i % 4);
    }
    polygon[polygon.length - 1] = 0x0a;
    expect(() => extract_obj(polygon, options, null)).toThrow(/20999998 triangles, more than the limit of 10000000/);
    // The module still works.
    expect(extract_obj(bytes(text), options, null).joints).toHaveLength(66);
  });
});
