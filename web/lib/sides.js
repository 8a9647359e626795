// Left and right swapped: on a stylised figure the core may take the sides
// the wrong way round (it reads them from where the feet point, which stub
// feet leave unsure), and a rig with its sides swapped plays every clip
// mirrored. The page's "Swap left and right" gives each `_l` joint its `_r`
// twin's place and back; the skin is then bound again to the new joints.

/**
 * The flat joint positions (3 per name, `names` as `joint_names()` gives them)
 * with every `_l`/`_r` pair's positions exchanged; the joints without a twin
 * (pelvis, spine, chest, neck, head, head_top) stay. A new array of the
 * input's kind; swapping twice gives the input back.
 */
export function swapSides(names, joints) {
  if (joints.length !== 3 * names.length) {
    throw new Error(`the skeleton has ${joints.length} coordinates for ${names.length} joints (3 each expected)`);
  }
  const out = joints.slice();
  names.forEach((name, j) => {
    const twin = twinOf(name);
    const t = twin === null ? -1 : names.indexOf(twin);
    if (t < 0) return;
    for (let k = 0; k < 3; k++) out[3 * j + k] = joints[3 * t + k];
  });
  return out;
}

/**
 * The core's five feature points (15 numbers: head, hand_l, hand_r, foot_l,
 * foot_r) with the hands and the feet exchanged, to go with `swapSides`.
 */
export function swapFeatureSides(features) {
  if (features.length !== 15) throw new Error(`the feature points have ${features.length} coordinates (15 expected)`);
  const out = features.slice();
  for (const [a, b] of [[1, 2], [3, 4]]) {
    for (let k = 0; k < 3; k++) [out[3 * a + k], out[3 * b + k]] = [features[3 * b + k], features[3 * a + k]];
  }
  return out;
}

/** A joint's twin on the other side (`elbow_l` → `elbow_r`), or null for a middle joint. */
export function twinOf(name) {
  if (name.endsWith('_l')) return `${name.slice(0, -2)}_r`;
  if (name.endsWith('_r')) return `${name.slice(0, -2)}_l`;
  return null;
}

/**
 * `text` with the words left and right exchanged (whole words; a capital
 * stays a capital): the core's warnings name the sides it read ("the left
 * elbow was placed by proportion"), which a swap exchanges. Both named
 * together ("left and right may be swapped") name no side and stay.
 */
export function swapSideWords(text) {
  const other = { left: 'right', right: 'left', Left: 'Right', Right: 'Left' };
  return text.replace(/\b(left and right|right and left|left|right|Left|Right)\b/g, (word) => other[word] ?? word);
}

/**
 * What a skeleton file (`format: isorig-skeleton`, parsed) says of each side,
 * exchanged to go with joints whose sides were swapped: the hands and feet
 * among the five feature points, each joint's confidence (it follows the
 * joint, not the name), and the sides the warnings name; `sides_swapped`
 * says so. The joints' positions are the caller's (`swapSides`). A new
 * object; the input is left alone.
 */
export function swapFileSides(file) {
  const out = structuredClone(file);
  if (out.features) {
    for (const [a, b] of [['hand_l', 'hand_r'], ['foot_l', 'foot_r']]) {
      [out.features[a], out.features[b]] = [file.features[b], file.features[a]];
    }
  }
  const joints = file.confidence?.joints;
  if (joints) {
    for (const name of Object.keys(joints)) {
      const twin = twinOf(name);
      if (twin !== null && twin in joints) out.confidence.joints[name] = joints[twin];
    }
  }
  if (Array.isArray(file.warnings)) out.warnings = file.warnings.map(swapSideWords);
  out.sides_swapped = !file.sides_swapped;
  return out;
}
