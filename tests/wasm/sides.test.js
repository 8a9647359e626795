// Swapping left and right (web/lib/sides.js) on the core's own joint names
// and the mannequin's exact joints: every `_l` joint takes its `_r` twin's
// place, the middle joints stay, twice is the identity, bad input is refused.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { initSync, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';
import { swapFeatureSides, swapSides } from '../../web/lib/sides.js';

let names;
let joints;
beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
  names = joint_names();
  joints = mannequin('a', 0.02).joints;
});

const at = (flat, j) => Array.from(flat.slice(3 * j, 3 * j + 3));

describe('swapSides', () => {
  it('exchanges the eight pairs the core names and leaves the middle joints', () => {
    const swapped = swapSides(names, joints);
    expect(swapped).toBeInstanceOf(Float32Array);
    expect(swapped).not.toBe(joints);
    const sided = ['shoulder', 'elbow', 'wrist', 'hand_tip', 'hip', 'knee', 'ankle', 'toe_tip'];
    for (const part of sided) {
      const [l, r] = [names.indexOf(`${part}_l`), names.indexOf(`${part}_r`)];
      expect(l, part).toBeGreaterThanOrEqual(0);
      expect(r, part).toBeGreaterThanOrEqual(0);
      expect(at(swapped, l), part).toEqual(at(joints, r));
      expect(at(swapped, r), part).toEqual(at(joints, l));
      // The mannequin's sides lie apart, so a swap that did nothing would fail here.
      expect(at(joints, l), part).not.toEqual(at(joints, r));
    }
    const middle = names.filter((n) => !n.endsWith('_l') && !n.endsWith('_r'));
    expect(middle.length + 2 * sided.length).toBe(names.length);
    for (const n of middle) expect(at(swapped, names.indexOf(n)), n).toEqual(at(joints, names.indexOf(n)));
  });

  it('swaps back when pressed again, and leaves its input alone', () => {
    const before = Float32Array.from(joints);
    expect(swapSides(names, swapSides(names, joints))).toEqual(before);
    expect(joints).toEqual(before);
  });

  it('keeps a plain array plain, and a joint without a twin where it is', () => {
    const flat = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];
    expect(swapSides(['pelvis', 'knee_l', 'knee_r', 'tail_l'], flat)).toEqual([1, 2, 3, 7, 8, 9, 4, 5, 6, 10, 11, 12]);
  });

  it('refuses positions that do not match the names, in words', () => {
    expect(() => swapSides(names, joints.slice(3))).toThrow(/63 coordinates for 22 joints/);
  });
});

describe('swapFeatureSides', () => {
  it('exchanges the hands and the feet, keeps the head, and swaps back', () => {
    const f = Float32Array.from({ length: 15 }, (_, i) => i);
    expect(Array.from(swapFeatureSides(f))).toEqual([0, 1, 2, 6, 7, 8, 3, 4, 5, 12, 13, 14, 9, 10, 11]);
    expect(swapFeatureSides(swapFeatureSides(f))).toEqual(f);
    expect(() => swapFeatureSides(f.slice(1))).toThrow(/14 coordinates \(15 expected\)/);
  });
});
