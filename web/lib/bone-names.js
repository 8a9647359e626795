// Humanoid bone names of other skeletons → one role key per bone (Mixamo's
// bare name: `Hips`, `LeftForeArm`, …), so a clip made for one naming plays
// on another. Exact names first (Mixamo with or without `mixamorig:`, VRM
// 1.0 humanBones, the project's canonical joints), then the names BVH files
// commonly carry: Mixamo/MotionBuilder style, CMU (converted, and the ASF
// names lfemur, lhumerus, …), Biovision (LeftUpArm, LeftLowLeg), Poser/DAZ
// (lShldr, lThigh), 3ds Max Biped (`Bip01 L Thigh`) and joint-named skeletons
// (LeftHip, LeftKnee, LeftElbow). A name none of these knows keeps itself
// (without a Mixamo prefix) and matches nothing on our rig.

/** Canonical and VRM names → the bare Mixamo name of the same role. */
const EXACT = {
  pelvis: 'Hips', hips: 'Hips', spine: 'Spine1', chest: 'Spine2', upperChest: 'Spine2',
  neck: 'Neck', head: 'Head', head_top: 'HeadTop_End', headEnd: 'HeadTop_End',
};
const SIDE_ROLES = {
  // canonical stem, VRM stem, Mixamo stem
  shoulder: ['Shoulder', 'Shoulder'],
  upper_arm: ['UpperArm', 'Arm'],
  elbow: ['LowerArm', 'ForeArm'],
  wrist: ['Hand', 'Hand'],
  hand_tip: ['HandEnd', 'HandMiddle4'],
  hip: ['UpperLeg', 'UpLeg'],
  knee: ['LowerLeg', 'Leg'],
  ankle: ['Foot', 'Foot'],
  toe: ['Toes', 'ToeBase'],
  toe_tip: ['FootEnd', 'Toe_End'],
};
for (const [stem, [vrm, mixamo]] of Object.entries(SIDE_ROLES)) {
  for (const [side, Side] of [['l', 'Left'], ['r', 'Right']]) {
    // The canonical shoulder joint is the upper arm's head (Mixamo's Arm); it has no clavicle or toe joint.
    if (stem === 'upper_arm') EXACT[`shoulder_${side}`] = `${Side}${mixamo}`;
    else if (stem !== 'shoulder' && stem !== 'toe') EXACT[`${stem}_${side}`] = `${Side}${mixamo}`;
    EXACT[`${Side.toLowerCase()}${vrm}`] = `${Side}${mixamo}`;
  }
}

/** Mixamo's own bare names (they are their own role). */
const MIXAMO = new Set(['Hips', 'Spine', 'Spine1', 'Spine2', 'Neck', 'Head', 'HeadTop_End']);
for (const Side of ['Left', 'Right']) {
  for (const b of ['Shoulder', 'Arm', 'ForeArm', 'Hand', 'HandMiddle4', 'UpLeg', 'Leg', 'Foot', 'ToeBase', 'Toe_End']) {
    MIXAMO.add(`${Side}${b}`);
  }
}

/** Names without a side, lower case without separators → role. */
const TRUNK = {
  hips: 'Hips', hip: 'Hips', pelvis: 'Hips',
  spine: 'Spine', lowerback: 'Spine', abdomen: 'Spine1', spine1: 'Spine1', upperback: 'Spine1',
  spine2: 'Spine2', chest: 'Spine2', thorax: 'Spine2', upperchest: 'Spine2',
  neck: 'Neck', lowerneck: 'Neck', head: 'Head',
};
/** Sided stems, lower case without separators → Mixamo stem. */
const LIMB = {
  shoulder: 'Shoulder', collar: 'Shoulder', clavicle: 'Shoulder', clav: 'Shoulder',
  arm: 'Arm', uparm: 'Arm', upperarm: 'Arm', shldr: 'Arm', humerus: 'Arm',
  forearm: 'ForeArm', lowarm: 'ForeArm', lowerarm: 'ForeArm', radius: 'ForeArm', elbow: 'ForeArm',
  hand: 'Hand', wrist: 'Hand',
  upleg: 'UpLeg', upperleg: 'UpLeg', thigh: 'UpLeg', femur: 'UpLeg', hip: 'UpLeg',
  leg: 'Leg', lowleg: 'Leg', lowerleg: 'Leg', shin: 'Leg', calf: 'Leg', tibia: 'Leg', knee: 'Leg',
  foot: 'Foot', ankle: 'Foot',
  toebase: 'ToeBase', toe: 'ToeBase', toes: 'ToeBase', toe0: 'ToeBase',
};

/** `mixamorig:`, `mixamorig1_`, three.js's sanitised `mixamorigHips`, `Bip01 `, `Character1_`. */
const PREFIX = /^(mixamorig\d*[:_]?|bip0?0?1[\s_]*|character\d*_)/i;

function sided(lower) {
  // Separated sides first (`_l`, `.R`, `l_`, ` L `), then glued ones (`lShldr`, `LeftArm`).
  let m = lower.match(/^(.*?)[\s_.-](l|r|left|right)$/) ?? lower.match(/^(l|r|left|right)[\s_.-](.*)$/);
  if (m) {
    const [side, stem] = /^(l|r|left|right)$/.test(m[2]) ? [m[2], m[1]] : [m[1], m[2]];
    return { side: side[0], stem: stem.replace(/[^a-z0-9]/g, '') };
  }
  const flat = lower.replace(/[^a-z0-9]/g, '');
  m = flat.match(/^(left|right)(.+)$/) ?? flat.match(/^(.+?)(left|right)$/);
  if (m) return m[1] === 'left' || m[1] === 'right' ? { side: m[1][0], stem: m[2] } : { side: m[2][0], stem: m[1] };
  m = flat.match(/^([lr])(.+)$/);
  if (m && LIMB[m[2]]) return { side: m[1], stem: m[2] };
  return null;
}

/**
 * The role key of a bone name (a bare Mixamo name), or the name without its
 * prefix when no convention knows it. `jointNamed`: the skeleton names its
 * bones after the joint at their head (LeftShoulder is the upper arm, as in
 * LeftShoulder–LeftElbow–LeftWrist); `namingOf` tells.
 */
export function roleOf(name, { jointNamed = false } = {}) {
  const bare = name.replace(/^mixamorig\d*[:_]?/, '');
  if (EXACT[bare]) return EXACT[bare];
  if (MIXAMO.has(bare) && !(jointNamed && /Shoulder$/.test(bare))) return bare;
  const lower = name.replace(PREFIX, '').toLowerCase();
  const flat = lower.replace(/[^a-z0-9]/g, '');
  if (TRUNK[flat]) return TRUNK[flat];
  const s = sided(lower);
  if (s && LIMB[s.stem]) {
    let stem = LIMB[s.stem];
    if (jointNamed && s.stem === 'shoulder') stem = 'Arm';
    return `${s.side === 'l' ? 'Left' : 'Right'}${stem}`;
  }
  return bare;
}

/** Whether a set of names is joint-named (elbows and knees named, not forearms and legs). */
export function namingOf(names) {
  const roles = names.map((n) => n.replace(PREFIX, '').toLowerCase().replace(/[^a-z]/g, ''));
  const has = (re) => roles.some((r) => re.test(r));
  return { jointNamed: has(/elbow$/) && !has(/(forearm|lowarm|lowerarm|radius)$/) };
}

/** Every role key a bone of our rig can have (Mixamo names included): a name outside maps to nothing. */
export function isKnownRole(role) {
  return MIXAMO.has(role);
}
