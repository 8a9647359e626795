// Turning one wasm `Extraction` into plain data (in the worker), and that data
// into the library's public result (on the page). Pure functions: the tests
// call them from Node on the real wasm output.

/**
 * Copy everything out of the wasm object once (every getter copies).
 * `names`: `joint_names()`. Typed arrays here are transferred to the page.
 */
export function pack(extraction, names) {
  const skeletonJson = extraction.skeleton_json;
  const skeleton = JSON.parse(skeletonJson);
  const debugJson = extraction.debug_json;
  const surface = extraction.surface_positions;
  return {
    names,
    joints: extraction.joints,
    parents: extraction.parents,
    features: extraction.features,
    skeletonJson,
    timings: skeleton.timings_ms,
    warnings: skeleton.warnings ?? [],
    // { skeleton, joints: { name: c } } in [0, 1]; null from a core that does not write it.
    confidence: skeleton.confidence ?? null,
    debug: debugJson ? JSON.parse(debugJson) : null,
    isolines: {
      points: extraction.isoline_points,
      starts: extraction.isoline_starts,
      levels: extraction.isoline_levels,
    },
    // The working surface coloured by the distance view; null without debug data.
    distance: surface.length > 0
      ? {
        positions: surface,
        triangles: extraction.surface_triangles,
        fromHead: extraction.from_head,
        step: extraction.isoline_step,
      }
      : null,
  };
}

/** The buffers of a packed result (and of a mesh sent along) to transfer. */
export function transferables(packed) {
  const list = [packed.joints, packed.parents, packed.features, packed.isolines.points,
    packed.isolines.starts, packed.isolines.levels];
  if (packed.distance) {
    const d = packed.distance;
    list.push(d.positions, d.triangles, d.fromHead);
  }
  if (packed.mesh) list.push(packed.mesh.positions, packed.mesh.indices);
  return list.map((a) => a.buffer);
}

/**
 * The library's result (what `extractSkeleton` resolves with and
 * `<isorig-viewer>` has as `.result`):
 *   joints:       [{ name, parent (a name or null), position: [x, y, z] }], 22, in the input's frame and units
 *   features:     { head, hand_l, hand_r, foot_l, foot_r }: [x, y, z] each
 *   timings:      { load, surface, geodesic, isolines, joints, total } in ms
 *   warnings:     [string]; when the skeleton is doubtful, one begins "the skeleton is doubtful"
 *   confidence:   { skeleton, joints: { name: c } }, each in [0, 1] (below 0.5: doubtful)
 *   skeletonJson: the skeleton file as the core writes it (`format: isorig-skeleton`)
 *   debug:        only with `keepDebug`: the core's debug data (profiles, centrelines,
 *                 limb_isolines, limb_ends, joint_rows, joint_rules: [[joint, rule]],
 *                 body_length, leg_separation,
 *                 surface, attempts: [{ surface, ms, outcome }] of the search) plus `headIsolines` { points, starts, levels } and
 *                 `workingSurface` { positions, triangles, fromHead, step } as typed arrays.
 */
export function toPublicResult(packed) {
  const file = JSON.parse(packed.skeletonJson);
  const result = {
    joints: file.joints,
    features: file.features,
    timings: file.timings_ms,
    warnings: file.warnings ?? [],
    confidence: file.confidence ?? null,
    skeletonJson: packed.skeletonJson,
  };
  if (packed.debug) {
    result.debug = {
      ...packed.debug,
      headIsolines: packed.isolines,
      workingSurface: packed.distance,
    };
  }
  return result;
}
