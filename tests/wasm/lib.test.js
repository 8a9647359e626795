// The library's pure parts from Node: the package entry, and the packing of a
// real wasm extraction into the public result (what extractSkeleton resolves with).
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { initSync, extract_arrays, joint_names, mannequin } from '../../web/pkg/isorig_wasm.js';
import { pack, toPublicResult, transferables } from '../../web/lib/pack.js';

beforeAll(() => {
  initSync({ module: readFileSync(new URL('../../web/pkg/isorig_wasm_bg.wasm', import.meta.url)) });
});

describe('the isorig package', () => {
  it("resolves 'isorig' to the library entry", async () => {
    const lib = await import('isorig');
    expect(typeof lib.extractSkeleton).toBe('function');
    expect(lib.JOINT_NAMES).toEqual(joint_names());
  });

  it('refuses an input it cannot read, before starting a worker', async () => {
    const { extractSkeleton } = await import('isorig');
    await expect(extractSkeleton('model.obj')).rejects.toThrow(/input must be OBJ bytes/);
    await expect(extractSkeleton({ positions: new Float32Array(4), indices: new Uint32Array(3) }))
      .rejects.toThrow(/three numbers/);
    await expect(extractSkeleton(new ArrayBuffer(8), { signal: AbortSignal.abort() }))
      .rejects.toHaveProperty('name', 'AbortError');
  });
});

describe('pack and toPublicResult', () => {
  it('turn a wasm extraction into the documented result', () => {
    const m = mannequin('a', 0.03);
    const extraction = extract_arrays(m.positions, m.indices, { keepDebug: true }, null);
    const packed = pack(extraction, joint_names());
    extraction.free();
    const n = packed.distance.positions.length / 3;
    expect(packed.distance.triangles.length % 3).toBe(0);
    expect(packed.distance.fromHead).toHaveLength(n);
    expect(packed.distance.step).toBeGreaterThan(0);
    expect(Math.max(...packed.distance.triangles)).toBeLessThan(n);
    // Every buffer is transferable, none twice.
    const buffers = transferables(packed);
    expect(new Set(buffers).size).toBe(buffers.length);

    const result = toPublicResult(packed);
    expect(result.joints).toHaveLength(22);
    expect(result.joints.map((j) => j.name)).toEqual(joint_names());
    expect(result.joints[0]).toEqual({ name: 'pelvis', parent: null, position: expect.any(Array) });
    expect(Object.keys(result.features).sort()).toEqual(['foot_l', 'foot_r', 'hand_l', 'hand_r', 'head']);
    expect(result.timings.total).toBeGreaterThan(0);
    expect(JSON.parse(result.skeletonJson).format).toBe('isorig-skeleton');
    expect(result.debug.workingSurface).toBe(packed.distance);
    expect(result.debug.headIsolines.starts.length).toBe(result.debug.headIsolines.levels.length + 1);
    // The core's confidence, passed through to the page and the library.
    expect(Object.keys(packed.confidence.joints)).toEqual(joint_names());
    expect(packed.confidence.skeleton).toBeGreaterThanOrEqual(0);
    expect(packed.confidence.skeleton).toBeLessThanOrEqual(1);
    expect(result.confidence).toEqual(packed.confidence);
  });

  it('leave debug out when it was not kept', () => {
    const m = mannequin('t', 0.03);
    const extraction = extract_arrays(m.positions, m.indices, { keepDebug: false }, null);
    const packed = pack(extraction, joint_names());
    extraction.free();
    expect(packed.distance).toBeNull();
    expect('debug' in toPublicResult(packed)).toBe(false);
  });
});

describe('progressOfRun', () => {
  it('says when another working surface is tried, and never moves the bar back', async () => {
    const { progressOfRun, STAGES } = await import('../../web/lib/stages.js');
    const progress = progressOfRun();
    const seen = ['load', 'surface', 'geodesic', 'isolines', 'surface', 'geodesic', 'joints']
      .map((stage) => progress(stage));
    expect(seen[1].words).toBe('Choosing the working surface');
    expect(seen[4].words).toBe('Trying another working surface (2)');
    const bar = seen.map((s) => s.at);
    expect(bar).toEqual([...bar].sort((a, b) => a - b));
    expect(bar.at(-1)).toBe(STAGES.indexOf('joints') + 0.5);
    // A new run starts from the beginning.
    expect(progressOfRun()('surface')).toEqual({ words: 'Choosing the working surface', at: 1.5 });
  });
});
