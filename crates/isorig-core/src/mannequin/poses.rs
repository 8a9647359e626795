//! The mannequin's poses: named test poses and the variations the tests use,
//! built from world-space bone directions, and the forward kinematics that
//! turns a pose into joint positions and rotations.

use super::ground_poses as ground;
use super::{
    rest_joints, ANKLE_L, ANKLE_R, BONE_CHILD, ELBOW_L, ELBOW_R, HEAD, HIP_L, HIP_R, KNEE_L,
    KNEE_R, NECK, PARENT, PELVIS, SHOULDER_L, SHOULDER_R, SPINE,
};
use glam::{Quat, Vec3};

/// The named test poses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseName {
    /// Arms horizontal.
    T,
    /// Arms about 45° down.
    A,
    /// Arms raised about 150° from hanging, clear of the head.
    ArmsRaised,
    /// Elbows bent 90° (forearms forward), left thigh lifted forward with the knee bent 90°.
    Bent,
    /// Hips and knees at 90°, arms resting forward.
    Sitting,
    /// Deep knee bend, torso leaning forward, arms forward.
    Crouching,
    /// Walking: left leg forward, right back, arms swinging opposite, elbows slightly bent.
    Stride,
    /// Upright on both knees: thighs vertical, shins flat on the ground behind, insteps down.
    Kneeling,
    /// On the right knee, the left foot planted in front (thigh and shin
    /// angles chosen from the figure's own leg lengths so that the knee and
    /// the foot both reach the ground).
    KneelingOne,
    /// Sitting on the ground, legs straight forward, leaning back a little on the arms.
    SittingFloor,
    /// On the back, arms a little out, the left knee raised with its foot flat.
    LyingBack,
    /// On the left side, hips and knees bent, arms in front.
    LyingSide,
}

impl PoseName {
    pub const ALL: [PoseName; 7] = [
        PoseName::T,
        PoseName::A,
        PoseName::ArmsRaised,
        PoseName::Bent,
        PoseName::Sitting,
        PoseName::Crouching,
        PoseName::Stride,
    ];

    /// The poses on or near the ground, not in [`PoseName::ALL`] (whose poses
    /// the pipeline's tests and the mannequin bench hold to their figures).
    pub const GROUND: [PoseName; 5] = [
        PoseName::Kneeling,
        PoseName::KneelingOne,
        PoseName::SittingFloor,
        PoseName::LyingBack,
        PoseName::LyingSide,
    ];

    /// Every named pose: [`PoseName::ALL`], then [`PoseName::GROUND`].
    pub const EVERY: [PoseName; 12] = [
        PoseName::T,
        PoseName::A,
        PoseName::ArmsRaised,
        PoseName::Bent,
        PoseName::Sitting,
        PoseName::Crouching,
        PoseName::Stride,
        PoseName::Kneeling,
        PoseName::KneelingOne,
        PoseName::SittingFloor,
        PoseName::LyingBack,
        PoseName::LyingSide,
    ];

    /// What kind of pose it is: standing, sitting, kneeling, crouching or lying.
    pub fn kind(&self) -> &'static str {
        match self {
            PoseName::T
            | PoseName::A
            | PoseName::ArmsRaised
            | PoseName::Bent
            | PoseName::Stride => "standing",
            PoseName::Sitting | PoseName::SittingFloor => "sitting",
            PoseName::Kneeling | PoseName::KneelingOne => "kneeling",
            PoseName::Crouching => "crouching",
            PoseName::LyingBack | PoseName::LyingSide => "lying",
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            PoseName::T => "t",
            PoseName::A => "a",
            PoseName::ArmsRaised => "arms_raised",
            PoseName::Bent => "bent",
            PoseName::Sitting => "sitting",
            PoseName::Crouching => "crouching",
            PoseName::Stride => "stride",
            PoseName::Kneeling => "kneeling",
            PoseName::KneelingOne => "kneeling_one",
            PoseName::SittingFloor => "sitting_floor",
            PoseName::LyingBack => "lying_back",
            PoseName::LyingSide => "lying_side",
        }
    }

    pub fn from_name(name: &str) -> Option<PoseName> {
        PoseName::EVERY.into_iter().find(|p| p.name() == name)
    }
}

/// A pose: the local rotation of each joint (in `JOINT_NAMES` order), applied
/// at the joint to everything below it, expressed in the parent's frame (all
/// frames are the world axes in the rest pose). `local[PELVIS]` turns the whole body.
#[derive(Debug, Clone)]
pub struct Pose {
    pub local: [Quat; 22],
}

impl Pose {
    /// The T-pose.
    pub fn rest() -> Pose {
        Pose {
            local: [Quat::IDENTITY; 22],
        }
    }

    pub fn named(p: PoseName) -> Pose {
        Pose::named_on(p, &rest_joints())
    }

    /// The named pose for a figure whose rest (T-pose) joints are `rest`: the
    /// bones are aimed in the same world directions whatever their lengths.
    pub(super) fn named_on(p: PoseName, rest: &[Vec3; 22]) -> Pose {
        let mut b = PoseBuilder::new(*rest);
        let deg = |d: f32| d.to_radians();
        // Mirror a left-side direction to the right.
        let m = |v: Vec3| v * Vec3::new(-1.0, 1.0, 1.0);
        let arm = |b: &mut PoseBuilder, upper: Vec3, fore: Option<Vec3>| {
            b.aim(SHOULDER_L, upper);
            b.aim(SHOULDER_R, m(upper));
            if let Some(f) = fore {
                b.aim(ELBOW_L, f);
                b.aim(ELBOW_R, m(f));
            }
        };
        match p {
            PoseName::T => {}
            PoseName::A => arm(
                &mut b,
                Vec3::new(deg(45.0).cos(), -deg(45.0).sin(), 0.0),
                None,
            ),
            PoseName::ArmsRaised => arm(
                &mut b,
                Vec3::new(deg(150.0).sin(), -deg(150.0).cos(), 0.0),
                None,
            ),
            PoseName::Bent => {
                arm(&mut b, Vec3::X, Some(Vec3::Z));
                b.aim(HIP_L, Vec3::Z);
                b.aim(KNEE_L, Vec3::NEG_Y);
                b.set_world(ANKLE_L, Quat::IDENTITY);
            }
            PoseName::Sitting => {
                arm(
                    &mut b,
                    Vec3::new(0.25, -0.75, 0.6),
                    Some(Vec3::new(0.05, -0.25, 1.0)),
                );
                for (hip, knee, ankle, s) in [
                    (HIP_L, KNEE_L, ANKLE_L, 1.0),
                    (HIP_R, KNEE_R, ANKLE_R, -1.0),
                ] {
                    b.aim(hip, Vec3::new(0.08 * s, 0.0, 1.0));
                    b.aim(knee, Vec3::NEG_Y);
                    b.set_world(ankle, Quat::IDENTITY);
                }
            }
            PoseName::Crouching => {
                b.aim(SPINE, Vec3::new(0.0, deg(25.0).cos(), deg(25.0).sin()));
                b.aim(NECK, Vec3::new(0.0, 1.0, 0.1));
                b.aim(HEAD, Vec3::new(0.0, 1.0, 0.02));
                arm(
                    &mut b,
                    Vec3::new(0.25, -0.45, 0.86),
                    Some(Vec3::new(0.05, -0.15, 1.0)),
                );
                for (hip, knee, ankle, s) in [
                    (HIP_L, KNEE_L, ANKLE_L, 1.0),
                    (HIP_R, KNEE_R, ANKLE_R, -1.0),
                ] {
                    b.aim(hip, Vec3::new(0.22 * s, -deg(70.0).cos(), deg(70.0).sin()));
                    b.aim(
                        knee,
                        Vec3::new(0.02 * s, -deg(25.0).cos(), -deg(25.0).sin()),
                    );
                    b.set_world(ankle, Quat::IDENTITY);
                }
            }
            PoseName::Kneeling => ground::kneeling(&mut b),
            PoseName::KneelingOne => ground::kneeling_one(&mut b),
            PoseName::SittingFloor => ground::sitting_floor(&mut b),
            PoseName::LyingBack => ground::lying_back(&mut b),
            PoseName::LyingSide => ground::lying_side(&mut b),
            PoseName::Stride => {
                // Left arm back, right arm forward; elbows bent about 20°.
                b.aim(SHOULDER_L, Vec3::new(0.34, -0.92, -0.22));
                b.aim(ELBOW_L, Vec3::new(0.3, -0.93, 0.12));
                b.aim(SHOULDER_R, Vec3::new(-0.34, -0.92, 0.25));
                b.aim(ELBOW_R, Vec3::new(-0.3, -0.8, 0.55));
                b.aim(HIP_L, Vec3::new(0.0, -deg(25.0).cos(), deg(25.0).sin()));
                b.aim(KNEE_L, Vec3::new(0.0, -deg(8.0).cos(), deg(8.0).sin()));
                b.set_world(ANKLE_L, Quat::from_rotation_x(-deg(10.0)));
                b.aim(HIP_R, Vec3::new(0.0, -deg(15.0).cos(), -deg(15.0).sin()));
                b.aim(KNEE_R, Vec3::new(0.0, -deg(45.0).cos(), -deg(45.0).sin()));
                b.set_world(ANKLE_R, Quat::from_rotation_x(deg(25.0)));
            }
        }
        b.pose
    }

    /// The A-pose with both arms lowered by `extra_deg` more, towards the
    /// thighs (the hands reach them at about 38°, and are fused into them by 44°).
    pub fn arms_lowered(extra_deg: f32) -> Pose {
        let mut pose = Pose::named(PoseName::A);
        let a = extra_deg.to_radians();
        pose.local[SHOULDER_L] = Quat::from_rotation_z(-a) * pose.local[SHOULDER_L];
        pose.local[SHOULDER_R] = Quat::from_rotation_z(a) * pose.local[SHOULDER_R];
        pose
    }

    /// Hands on the hips, elbows out: each upper arm 50° below the
    /// horizontal, each forearm bent 80° further down and in, so the hands sink
    /// into the hips and each arm closes a loop with the body. With `both`
    /// false only the left arm does; the right one hangs as in the A-pose.
    pub fn hands_on_hips(both: bool) -> Pose {
        let mut pose = Pose::named(PoseName::A);
        let (upper, fore) = (50f32.to_radians(), 80f32.to_radians());
        pose.local[SHOULDER_L] = Quat::from_rotation_z(-upper);
        pose.local[ELBOW_L] = Quat::from_rotation_z(-fore);
        if both {
            pose.local[SHOULDER_R] = Quat::from_rotation_z(upper);
            pose.local[ELBOW_R] = Quat::from_rotation_z(fore);
        }
        pose
    }

    /// Hands joined, in front of the belly (`front`) or behind the back: the
    /// upper arms down and forward (or back), the forearms in towards each
    /// other, the hands crossing. The arms and the chest close a loop.
    pub fn hands_joined(front: bool) -> Pose {
        let mut pose = Pose::named(PoseName::A);
        let (upper, fore) = if front {
            (Vec3::new(0.1, -0.85, 0.5), Vec3::new(-0.75, -0.45, 0.35))
        } else {
            (Vec3::new(0.3, -0.8, -0.2), Vec3::new(-0.6, -0.1, -0.5))
        };
        let mirror = Vec3::new(-1.0, 1.0, 1.0);
        for (shoulder, side) in [(SHOULDER_L, Vec3::ONE), (SHOULDER_R, mirror)] {
            // From the T-pose's arm direction, world and local agree at the chest.
            let rest = Vec3::X * side;
            let q = Quat::from_rotation_arc(rest, (upper * side).normalize());
            pose.local[shoulder] = q;
            pose.local[shoulder + 1] =
                q.inverse() * Quat::from_rotation_arc(rest, (fore * side).normalize());
        }
        pose
    }

    /// The A-pose with each thigh turned in by `inward_deg` and the shin turned
    /// back out by as much, so that the legs touch from the thighs to the knees
    /// (about 6° on this figure; at 8° the feet merge too): the case
    /// [`crate::fused`] and the skin's branch rule exist for.
    pub fn legs_pressed_together(inward_deg: f32) -> Pose {
        let mut pose = Pose::named(PoseName::A);
        let a = inward_deg.to_radians();
        pose.local[HIP_L] = Quat::from_rotation_z(-a);
        pose.local[HIP_R] = Quat::from_rotation_z(a);
        pose.local[KNEE_L] = Quat::from_rotation_z(a);
        pose.local[KNEE_R] = Quat::from_rotation_z(-a);
        pose
    }
}

/// Builds a pose from world-space bone directions, parents first.
pub(super) struct PoseBuilder {
    pub(super) pose: Pose,
    pub(super) rest: [Vec3; 22],
}

impl PoseBuilder {
    pub(super) fn new(rest: [Vec3; 22]) -> PoseBuilder {
        PoseBuilder {
            pose: Pose::rest(),
            rest,
        }
    }

    fn parent_world(&self, j: usize) -> Quat {
        if j == PELVIS {
            return Quat::IDENTITY;
        }
        forward(&self.pose, &self.rest).1[PARENT[j]]
    }

    /// Turn joint `j` so that its bone points along `dir` in the world, by the
    /// smallest rotation from its rest direction.
    pub(super) fn aim(&mut self, j: usize, dir: Vec3) {
        let Some(child) = BONE_CHILD[j] else {
            return;
        };
        let rest_dir = (self.rest[child] - self.rest[j]).normalize_or_zero();
        let target = (self.parent_world(j).inverse() * dir).normalize_or_zero();
        if rest_dir == Vec3::ZERO || target == Vec3::ZERO {
            return;
        }
        self.pose.local[j] = Quat::from_rotation_arc(rest_dir, target);
    }

    /// Give joint `j` the world rotation `q`.
    pub(super) fn set_world(&mut self, j: usize, q: Quat) {
        self.pose.local[j] = self.parent_world(j).inverse() * q;
    }
}

/// Forward kinematics: world positions and rotations of the joints.
pub(super) fn forward(pose: &Pose, rest: &[Vec3; 22]) -> ([Vec3; 22], [Quat; 22]) {
    let mut pos = [Vec3::ZERO; 22];
    let mut rot = [Quat::IDENTITY; 22];
    pos[PELVIS] = rest[PELVIS];
    rot[PELVIS] = pose.local[PELVIS].normalize();
    for j in 1..22 {
        let p = PARENT[j];
        rot[j] = (rot[p] * pose.local[j]).normalize();
        pos[j] = pos[p] + rot[p] * (rest[j] - rest[p]);
    }
    (pos, rot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{build, WRIST_L, WRIST_R};

    fn angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
        (a - b).angle_between(c - b).to_degrees()
    }

    #[test]
    fn bent_pose_has_right_angles() {
        let m = build(&Pose::named(PoseName::Bent), 0.02);
        let j = &m.joints;
        for (s, e, w) in [
            (SHOULDER_L, ELBOW_L, WRIST_L),
            (SHOULDER_R, ELBOW_R, WRIST_R),
        ] {
            let a = angle(j[s], j[e], j[w]);
            assert!((a - 90.0).abs() < 2.0, "elbow {a}");
        }
        let knee = angle(j[HIP_L], j[KNEE_L], j[ANKLE_L]);
        assert!((knee - 90.0).abs() < 2.0, "knee {knee}");
        // The lifted foot is off the ground.
        assert!(j[ANKLE_L].y > 0.3);
        let straight = angle(j[HIP_R], j[KNEE_R], j[ANKLE_R]);
        assert!(straight > 170.0);
    }
}
