// Swapping left and right (web/lib/sides.js) on the core's own joint names
// and the mannequin's exact joints: every `_l` joint takes its `_r` twin's
// place, the middle joints stay, twice is the identity, bad input is refused.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { initSync, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';
import { swapFeatureSides, swapFileSides, swapSideWords, swapSides, twinOf } from '../../web/lib/sides.js';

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

describe('swapSideWords', () => {
  it('exchanges left and right in the core\'s warnings, whole words only', () => {
    expect(swapSideWords('the left elbow was placed by proportion: the isolines along that limb stop short of it'))
      .toBe('the right elbow was placed by proportion: the isolines along that limb stop short of it');
    expect(swapSideWords('Left knee bent; the right foot is lifted')).toBe('Right knee bent; the left foot is lifted');
    // Not inside other words.
    expect(swapSideWords('leftover brightness')).toBe('leftover brightness');
    expect(swapSideWords(swapSideWords('the left and right legs differ'))).toBe('the left and right legs differ');
  });

  it('leaves both sides named together alone: they name no side', () => {
    const doubt = 'its left and right may be swapped; check which side is which (Swap left and right in the page, or --swap-sides, mends it)';
    expect(swapSideWords(doubt)).toBe(doubt);
    expect(swapSideWords('right and left; the left foot')).toBe('right and left; the right foot');
  });
});

describe('swapFileSides', () => {
  const file = {
    format: 'isorig-skeleton',
    joints: [{ name: 'elbow_l', position: [1, 2, 3] }, { name: 'elbow_r', position: [-1, 2, 3] }],
    features: { head: [0, 9, 0], hand_l: [5, 5, 0], hand_r: [-5, 5, 0], foot_l: [1, 0, 0], foot_r: [-1, 0, 0] },
    confidence: { skeleton: 0.3, joints: { elbow_l: 0.2, elbow_r: 0.9, neck: 0.6, knee_l: 0.4, knee_r: 0.7 } },
    warnings: ['the left elbow was placed by proportion: the isolines along that limb stop short of it'],
  };

  it('moves the feature points, the confidences and the warnings\' sides with the joints', () => {
    const out = swapFileSides(file);
    expect(out.features.hand_l).toEqual([-5, 5, 0]);
    expect(out.features.hand_r).toEqual([5, 5, 0]);
    expect(out.features.foot_l).toEqual([-1, 0, 0]);
    expect(out.features.head).toEqual([0, 9, 0]);
    // A joint's confidence goes with the joint that moved to the other name.
    expect(out.confidence.joints).toEqual({ elbow_l: 0.9, elbow_r: 0.2, neck: 0.6, knee_l: 0.7, knee_r: 0.4 });
    expect(out.confidence.skeleton).toBe(0.3);
    expect(out.warnings).toEqual(['the right elbow was placed by proportion: the isolines along that limb stop short of it']);
    expect(out.sides_swapped).toBe(true);
    // Positions are the caller's, and the input is left alone.
    expect(out.joints).toEqual(file.joints);
    expect(file.features.hand_l).toEqual([5, 5, 0]);
    expect(file.confidence.joints.elbow_l).toBe(0.2);
    expect(file.sides_swapped).toBeUndefined();
  });

  it('swaps back, and takes a file without confidences or warnings', () => {
    const back = swapFileSides(swapFileSides(file));
    expect(back.features).toEqual(file.features);
    expect(back.confidence).toEqual(file.confidence);
    expect(back.warnings).toEqual(file.warnings);
    expect(back.sides_swapped).toBe(false);
    const bare = swapFileSides({ joints: [], features: file.features });
    expect(bare.features.hand_l).toEqual([-5, 5, 0]);
    expect(bare.confidence).toBeUndefined();
  });

  it('names each joint\'s twin', () => {
    expect(twinOf('toe_tip_l')).toBe('toe_tip_r');
    expect(twinOf('hip_r')).toBe('hip_l');
    expect(twinOf('pelvis')).toBeNull();
  });
});
