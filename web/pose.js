// Posing a rigged mesh for preview: degrees of freedom named after the body
// (raise an arm, bend an elbow, swing a leg), turned into bone rotations in the
// body's own frame, and two built-in motions (a wave, a walk cycle).
//
// The rotations are in the model's frame carried by the parents, as if every
// rest rotation were the identity: one body frame (up, left, forward from the
// skeleton) serves every bone, and a rotation set on the elbow follows the
// upper arm. The viewer puts them on top of the bones' rest frames
// (retarget.js, `onRest`), which lie along the bones.
import * as THREE from 'three';

/**
 * Degrees of freedom: `bone` (canonical name), `axis` of the body frame, `sign`
 * so that a positive angle means the same movement on both sides, slider range.
 * `slider: false` ones are only driven by the motions.
 */
export const DOFS = [
  { id: 'shoulder_l', label: 'L shoulder raise', bone: 'shoulder_l', axis: 'forward', sign: 1, min: -40, max: 150 },
  { id: 'shoulder_r', label: 'R shoulder raise', bone: 'shoulder_r', axis: 'forward', sign: -1, min: -40, max: 150 },
  { id: 'elbow_l', label: 'L elbow bend', bone: 'elbow_l', axis: 'left', sign: -1, min: 0, max: 140 },
  { id: 'elbow_r', label: 'R elbow bend', bone: 'elbow_r', axis: 'left', sign: -1, min: 0, max: 140 },
  { id: 'hip_l', label: 'L hip swing', bone: 'hip_l', axis: 'left', sign: -1, min: -40, max: 110 },
  { id: 'hip_r', label: 'R hip swing', bone: 'hip_r', axis: 'left', sign: -1, min: -40, max: 110 },
  { id: 'knee_l', label: 'L knee bend', bone: 'knee_l', axis: 'left', sign: 1, min: 0, max: 140 },
  { id: 'knee_r', label: 'R knee bend', bone: 'knee_r', axis: 'left', sign: 1, min: 0, max: 140 },
  { id: 'spine', label: 'spine bend', bone: 'spine', axis: 'left', sign: 1, min: -30, max: 60 },
  { id: 'neck', label: 'neck bend', bone: 'neck', axis: 'left', sign: 1, min: -40, max: 50 },
  // Motion-only: arms swinging forward, the forearm waving in the body's plane.
  { id: 'arm_swing_l', bone: 'shoulder_l', axis: 'left', sign: -1, slider: false },
  { id: 'arm_swing_r', bone: 'shoulder_r', axis: 'left', sign: -1, slider: false },
  { id: 'forearm_wave_l', bone: 'elbow_l', axis: 'forward', sign: 1, slider: false },
  { id: 'forearm_wave_r', bone: 'elbow_r', axis: 'forward', sign: -1, slider: false },
  { id: 'chest', bone: 'chest', axis: 'up', sign: 1, slider: false },
];

export const SLIDERS = DOFS.filter((d) => d.slider !== false);

/** The body frame from canonical joints (flat xyz, `names` order): unit up, left, forward. */
export function bodyFrame(joints, names) {
  const at = (n) => new THREE.Vector3().fromArray(joints, 3 * names.indexOf(n));
  const up = at('neck').sub(at('pelvis')).normalize();
  const left = at('shoulder_l').sub(at('shoulder_r'));
  left.addScaledVector(up, -left.dot(up));
  if (left.lengthSq() < 1e-12) left.set(1, 0, 0);
  left.normalize();
  // The character's left is up × forward, so forward is left × up.
  const forward = new THREE.Vector3().crossVectors(left, up).normalize();
  return { up, left, forward };
}

/**
 * Bone rotations for DOF values (degrees by DOF id): Map bone name → Quaternion.
 * Several DOFs on one bone compose in DOFS order.
 */
export function boneRotations(values, frame) {
  const out = new Map();
  const q = new THREE.Quaternion();
  for (const dof of DOFS) {
    const deg = values[dof.id];
    if (!deg) continue;
    q.setFromAxisAngle(frame[dof.axis], THREE.MathUtils.degToRad(dof.sign * deg));
    const current = out.get(dof.bone) ?? new THREE.Quaternion();
    out.set(dof.bone, current.multiply(q));
  }
  return out;
}

export const MOTIONS = {
  /** The right arm raised, the forearm waving side to side (period 0.9 s). */
  wave(t) {
    const s = Math.sin((2 * Math.PI * t) / 0.9);
    return {
      shoulder_r: 115,
      forearm_wave_r: 35 + 30 * s,
      elbow_r: 10,
      shoulder_l: -5,
      neck: -5 + 3 * s,
    };
  },
  /** Walking in place (period 1.1 s): legs and arms swing in opposition. */
  walk(t) {
    const phase = (2 * Math.PI * t) / 1.1;
    const s = Math.sin(phase);
    // The knee bends while its leg swings forward (hip flexing) and stays
    // nearly straight while the foot is down.
    const knee = (p) => 8 + 50 * Math.max(0, Math.sin(p + 0.9)) ** 2;
    return {
      hip_l: 25 * s,
      hip_r: -25 * s,
      knee_l: knee(phase),
      knee_r: knee(phase + Math.PI),
      arm_swing_l: -22 * s,
      arm_swing_r: 22 * s,
      elbow_l: 18 - 8 * s,
      elbow_r: 18 + 8 * s,
      spine: 4,
      chest: 6 * s,
    };
  },
};
