// The marked ends (web/lib/ends.js): the forms the `ends` option is given in,
// brought to the core's, and the core reading them (a marked run of the
// mannequin keeps its ends; marks on one point are refused in words).
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { initSync, extract_arrays, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';
import { MARKS, endsOption, formatEnds, parseEnds } from '../../web/lib/ends.js';

beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
});

const FIVE = [[0, 1.7, 0], [-0.7, 0.9, 0], [0.7, 0.9, 0], [0.1, 0, 0.2], [-0.1, 0, 0.2]];

describe('the ends option', () => {
  it('asks for the head first, then hands, then feet', () => {
    expect(MARKS.map((m) => m.role)).toEqual(['head', 'hand', 'hand', 'foot', 'foot']);
    expect(MARKS[0].prompt).toBe('Click the top of the head');
  });

  it('reads the command line form and writes it back', () => {
    const text = '0,1.7,0; -0.7,0.9,0;0.7,0.9,0;0.1,0,0.2;-0.1,0,0.2';
    expect(parseEnds(text)).toEqual(FIVE);
    expect(formatEnds(FIVE)).toBe('0,1.7,0;-0.7,0.9,0;0.7,0.9,0;0.1,0,0.2;-0.1,0,0.2');
    expect(parseEnds(formatEnds(FIVE))).toEqual(FIVE);
  });

  it('refuses text that is not five points, in words', () => {
    for (const bad of ['', '1,2,3', '1,2,3;1,2,3;1,2,3;1,2,3', '1,2;1,2,3;1,2,3;1,2,3;1,2,3', 'a,b,c;1,2,3;1,2,3;1,2,3;1,2,3', '1,,3;1,2,3;1,2,3;1,2,3;1,2,3']) {
      expect(() => parseEnds(bad), bad).toThrow(/are not five points: give x,y,z;/);
    }
  });

  it('brings typed arrays to plain arrays the core reads, and leaves no marks as none', () => {
    const flat = Float32Array.from(FIVE.flat());
    expect(Array.isArray(endsOption(flat))).toBe(true);
    expect(endsOption(flat)).toHaveLength(15);
    expect(endsOption(FIVE.map((p) => Float64Array.from(p)))).toEqual(FIVE);
    expect(endsOption(FIVE)).toEqual(FIVE);
    expect(endsOption(undefined)).toBeUndefined();
    expect(endsOption(null)).toBeUndefined();
    expect(() => endsOption(42)).toThrow(/five points/);
  });
});

describe('the core with marked ends', () => {
  let m;
  let height;
  let names;
  beforeAll(() => {
    m = mannequin('a', 0.03);
    names = joint_names();
    const ys = m.positions.filter((_, i) => i % 3 === 1);
    height = Math.max(...ys) - Math.min(...ys);
  });
  const at = (joints, n) => Array.from(joints.slice(3 * names.indexOf(n), 3 * names.indexOf(n) + 3));
  const tips = ['head_top', 'hand_tip_r', 'hand_tip_l', 'toe_tip_l', 'toe_tip_r'];

  it('rigs from the marks in any of the forms, the ends where they were marked', () => {
    const marks = tips.map((n) => at(m.joints, n));
    for (const ends of [marks, endsOption(Float32Array.from(marks.flat())), parseEnds(formatEnds(marks))]) {
      const e = extract_arrays(m.positions, m.indices, { keepDebug: false, ends }, null);
      const joints = e.joints;
      e.free();
      for (const n of tips) {
        const [a, b] = [at(joints, n), at(m.joints, n)];
        expect(Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) / height, n).toBeLessThan(0.05);
      }
    }
  });

  it('refuses two marks on one point in words', () => {
    const hand = at(m.joints, 'hand_tip_l');
    expect(() => extract_arrays(m.positions, m.indices, { ends: [hand, hand, hand, hand, hand] }, null))
      .toThrow(/same point of it: mark each tip once/);
  });
});
