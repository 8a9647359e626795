//! Procedural humans with known joints, for tests and the demo page.
//!
//! The body is an implicit surface: round cones (tapered capsules), ellipsoids
//! and rounded boxes, each attached to a bone of the 22-joint skeleton of
//! [`crate::skeleton::JOINT_NAMES`], joined by a polynomial smooth minimum so
//! that the parts flow into each other (shoulders into the chest, the neck into
//! the head) instead of meeting in creases. Posing rotates the bones (forward
//! kinematics from per-joint local rotations); the primitives move with their
//! bones, and the field is meshed with [`volume::mesh_distance_field`]
//! (marching tetrahedra, closed and manifold).
//!
//! Conventions: metres, +Y up, the figure faces +Z and its left side is +X
//! (so the `_l` joints have x > 0); 1.75 m tall; feet on y = 0 in the T-pose.
//! Every pose is moved vertically so that its lowest point is on y = 0.
//!
//! [`build_in_pieces`] gives the same figure as separate closed shells, one
//! per body segment, overlapping at the joints (like armour, or a character
//! whose limbs are separate objects), plus two eyes half sunk into the head:
//! the input [`volume::solid_proxy`] exists for.

use crate::volume;
use crate::TriMesh;
use glam::{Mat3, Quat, Vec3};

// Joint indices, in `JOINT_NAMES` order.
const PELVIS: usize = 0;
const SPINE: usize = 1;
const CHEST: usize = 2;
const NECK: usize = 3;
const HEAD: usize = 4;
const HEAD_TOP: usize = 5;
const SHOULDER_L: usize = 6;
const ELBOW_L: usize = 7;
const WRIST_L: usize = 8;
const HAND_TIP_L: usize = 9;
const SHOULDER_R: usize = 10;
const ELBOW_R: usize = 11;
const WRIST_R: usize = 12;
const HAND_TIP_R: usize = 13;
const HIP_L: usize = 14;
const KNEE_L: usize = 15;
const ANKLE_L: usize = 16;
const TOE_TIP_L: usize = 17;
const HIP_R: usize = 18;
const KNEE_R: usize = 19;
const ANKLE_R: usize = 20;
const TOE_TIP_R: usize = 21;

/// Parent of each joint (the root is its own parent), as in `JOINT_PARENTS`.
const PARENT: [usize; 22] = [
    PELVIS, PELVIS, SPINE, CHEST, NECK, HEAD, CHEST, SHOULDER_L, ELBOW_L, WRIST_L, CHEST,
    SHOULDER_R, ELBOW_R, WRIST_R, PELVIS, HIP_L, KNEE_L, ANKLE_L, PELVIS, HIP_R, KNEE_R, ANKLE_R,
];

/// The child that gives each joint's bone direction (tips have none).
const BONE_CHILD: [Option<usize>; 22] = [
    Some(SPINE),
    Some(CHEST),
    Some(NECK),
    Some(HEAD),
    Some(HEAD_TOP),
    None,
    Some(ELBOW_L),
    Some(WRIST_L),
    Some(HAND_TIP_L),
    None,
    Some(ELBOW_R),
    Some(WRIST_R),
    Some(HAND_TIP_R),
    None,
    Some(KNEE_L),
    Some(ANKLE_L),
    Some(TOE_TIP_L),
    None,
    Some(KNEE_R),
    Some(ANKLE_R),
    Some(TOE_TIP_R),
    None,
];

/// Rest (T-pose) joint positions of the left side and the middle; the right
/// side mirrors x.
fn rest_joints() -> [Vec3; 22] {
    let mut j = [Vec3::ZERO; 22];
    j[PELVIS] = Vec3::new(0.0, 0.95, 0.0);
    j[SPINE] = Vec3::new(0.0, 1.08, -0.01);
    j[CHEST] = Vec3::new(0.0, 1.26, -0.01);
    j[NECK] = Vec3::new(0.0, 1.47, -0.015);
    j[HEAD] = Vec3::new(0.0, 1.585, 0.0);
    // The top of the skull ellipsoid below.
    j[HEAD_TOP] = Vec3::new(0.0, 1.75, -0.005);
    j[SHOULDER_L] = Vec3::new(0.175, 1.43, -0.01);
    j[ELBOW_L] = Vec3::new(0.455, 1.43, -0.01);
    j[WRIST_L] = Vec3::new(0.715, 1.43, -0.01);
    // The end of the hand paddle.
    j[HAND_TIP_L] = Vec3::new(HAND_END, 1.43, -0.01);
    j[HIP_L] = Vec3::new(0.10, 0.91, 0.0);
    j[KNEE_L] = Vec3::new(0.105, 0.50, 0.01);
    j[ANKLE_L] = Vec3::new(0.105, 0.085, -0.01);
    // The front of the foot box.
    j[TOE_TIP_L] = Vec3::new(0.105, FOOT_Y, FOOT_Z + FOOT_HALF.z + FOOT_ROUND);
    for (r, l) in [
        (SHOULDER_R, SHOULDER_L),
        (ELBOW_R, ELBOW_L),
        (WRIST_R, WRIST_L),
        (HAND_TIP_R, HAND_TIP_L),
        (HIP_R, HIP_L),
        (KNEE_R, KNEE_L),
        (ANKLE_R, ANKLE_L),
        (TOE_TIP_R, TOE_TIP_L),
    ] {
        j[r] = j[l] * Vec3::new(-1.0, 1.0, 1.0);
    }
    j
}

const HAND_START: f32 = 0.72;
const HAND_END: f32 = 0.905;
const HAND_ROUND: f32 = 0.012;
const FOOT_Y: f32 = 0.035;
const FOOT_Z: f32 = 0.055;
const FOOT_HALF: Vec3 = Vec3::new(0.028, 0.017, 0.11);
const FOOT_ROUND: f32 = 0.018;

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

    pub fn name(&self) -> &'static str {
        match self {
            PoseName::T => "t",
            PoseName::A => "a",
            PoseName::ArmsRaised => "arms_raised",
            PoseName::Bent => "bent",
            PoseName::Sitting => "sitting",
            PoseName::Crouching => "crouching",
            PoseName::Stride => "stride",
        }
    }

    pub fn from_name(name: &str) -> Option<PoseName> {
        PoseName::ALL.into_iter().find(|p| p.name() == name)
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
        let mut b = PoseBuilder::new();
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
struct PoseBuilder {
    pose: Pose,
    rest: [Vec3; 22],
}

impl PoseBuilder {
    fn new() -> PoseBuilder {
        PoseBuilder {
            pose: Pose::rest(),
            rest: rest_joints(),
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
    fn aim(&mut self, j: usize, dir: Vec3) {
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
    fn set_world(&mut self, j: usize, q: Quat) {
        self.pose.local[j] = self.parent_world(j).inverse() * q;
    }
}

/// Forward kinematics: world positions and rotations of the joints.
fn forward(pose: &Pose, rest: &[Vec3; 22]) -> ([Vec3; 22], [Quat; 22]) {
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

/// A procedural human: its mesh and exact joints.
pub struct Mannequin {
    pub mesh: TriMesh,
    /// Exact joint positions in JOINT_NAMES order. head_top, hand_tip_*, toe_tip_* are points ON the surface
    /// (top of head; tip of the middle finger of the paddle; front tip of the foot); the others are inside the body
    /// at the joint centres (shoulder = upper-arm head, hip = thigh head, etc., like a Mixamo rig).
    pub joints: [Vec3; 22],
    /// Rest-pose height (T-pose), same for every pose.
    pub height: f32,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    /// Convex hull of two spheres.
    Cone {
        a: Vec3,
        b: Vec3,
        ra: f32,
        rb: f32,
    },
    Ellipsoid {
        centre: Vec3,
        radii: Vec3,
    },
    /// Box of half extents `half`, grown by `round`.
    RoundBox {
        centre: Vec3,
        half: Vec3,
        round: f32,
    },
}

/// Body segments: one closed piece each in `build_in_pieces`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Segment {
    Pelvis,
    Abdomen,
    Chest,
    Neck,
    Head,
    EyeL,
    EyeR,
    UpperArmL,
    ForearmL,
    HandL,
    UpperArmR,
    ForearmR,
    HandR,
    ThighL,
    ShinL,
    FootL,
    ThighR,
    ShinR,
    FootR,
}

#[derive(Debug, Clone, Copy)]
struct Part {
    shape: Shape,
    /// The joint whose bone carries it.
    bone: usize,
    segment: Segment,
    /// Blend radius with what comes before it.
    blend: f32,
}

/// The rest-pose parts of the body (left side; the right mirrors it).
fn rest_parts() -> Vec<Part> {
    use Segment as S;
    let j = rest_joints();
    let mut parts = Vec::new();
    let mut add = |shape, bone, segment, blend| {
        parts.push(Part {
            shape,
            bone,
            segment,
            blend,
        })
    };
    let ell = |c: [f32; 3], r: [f32; 3]| Shape::Ellipsoid {
        centre: Vec3::from_array(c),
        radii: Vec3::from_array(r),
    };
    let cone = |a: Vec3, b: Vec3, ra: f32, rb: f32| Shape::Cone { a, b, ra, rb };
    // Torso.
    add(
        ell([0.0, 0.93, -0.01], [0.165, 0.115, 0.11]),
        PELVIS,
        S::Pelvis,
        0.0,
    );
    for s in [1.0f32, -1.0] {
        add(
            ell([0.07 * s, 0.895, -0.05], [0.085, 0.095, 0.075]),
            PELVIS,
            S::Pelvis,
            0.04,
        );
    }
    add(
        ell([0.0, 1.10, 0.0], [0.14, 0.14, 0.105]),
        SPINE,
        S::Abdomen,
        0.06,
    );
    add(
        ell([0.0, 1.30, 0.0], [0.165, 0.17, 0.115]),
        CHEST,
        S::Chest,
        0.06,
    );
    add(
        cone(
            Vec3::new(-0.14, 1.405, -0.02),
            Vec3::new(0.14, 1.405, -0.02),
            0.065,
            0.065,
        ),
        CHEST,
        S::Chest,
        0.05,
    );
    add(
        cone(
            Vec3::new(0.0, 1.43, -0.02),
            Vec3::new(0.0, 1.62, 0.0),
            0.056,
            0.05,
        ),
        NECK,
        S::Neck,
        0.04,
    );
    // Head: skull, jaw and chin, nose.
    add(
        ell([0.0, 1.655, -0.005], [0.078, 0.095, 0.095]),
        HEAD,
        S::Head,
        0.03,
    );
    add(
        ell([0.0, 1.598, 0.035], [0.058, 0.055, 0.06]),
        HEAD,
        S::Head,
        0.03,
    );
    add(
        ell([0.0, 1.64, 0.094], [0.014, 0.022, 0.018]),
        HEAD,
        S::Head,
        0.012,
    );
    for (side, s) in [(0usize, 1.0f32), (1, -1.0)] {
        let mx = |v: Vec3| v * Vec3::new(s, 1.0, 1.0);
        let (sh, el, wr, hip, kn, an) = if side == 0 {
            (SHOULDER_L, ELBOW_L, WRIST_L, HIP_L, KNEE_L, ANKLE_L)
        } else {
            (SHOULDER_R, ELBOW_R, WRIST_R, HIP_R, KNEE_R, ANKLE_R)
        };
        let seg = |l: Segment, r: Segment| if side == 0 { l } else { r };
        // Arm: deltoid, upper arm, forearm with its muscle, hand paddle and thumb.
        add(
            ell([0.185 * s, 1.435, -0.01], [0.075, 0.066, 0.066]),
            sh,
            seg(S::UpperArmL, S::UpperArmR),
            0.04,
        );
        add(
            cone(j[sh], j[el], 0.052, 0.038),
            sh,
            seg(S::UpperArmL, S::UpperArmR),
            0.03,
        );
        add(
            cone(j[el], j[wr], 0.040, 0.026),
            el,
            seg(S::ForearmL, S::ForearmR),
            0.02,
        );
        add(
            ell([0.54 * s, 1.432, -0.012], [0.08, 0.042, 0.044]),
            el,
            seg(S::ForearmL, S::ForearmR),
            0.02,
        );
        let hand_half_x = 0.5 * (HAND_END - HAND_START) - HAND_ROUND;
        add(
            Shape::RoundBox {
                centre: Vec3::new(0.5 * (HAND_START + HAND_END) * s, 1.43, -0.01),
                half: Vec3::new(hand_half_x, 0.011, 0.036),
                round: HAND_ROUND,
            },
            wr,
            seg(S::HandL, S::HandR),
            0.015,
        );
        add(
            cone(
                mx(Vec3::new(0.74, 1.425, 0.02)),
                mx(Vec3::new(0.785, 1.422, 0.056)),
                0.017,
                0.014,
            ),
            wr,
            seg(S::HandL, S::HandR),
            0.025,
        );
        // Leg: thigh, shin with calf, foot.
        add(
            cone(j[hip], j[kn], 0.085, 0.052),
            hip,
            seg(S::ThighL, S::ThighR),
            0.03,
        );
        add(
            cone(j[kn], j[an], 0.05, 0.034),
            kn,
            seg(S::ShinL, S::ShinR),
            0.02,
        );
        add(
            ell([0.105 * s, 0.36, -0.028], [0.05, 0.10, 0.05]),
            kn,
            seg(S::ShinL, S::ShinR),
            0.03,
        );
        add(
            Shape::RoundBox {
                centre: Vec3::new(0.105 * s, FOOT_Y, FOOT_Z),
                half: FOOT_HALF,
                round: FOOT_ROUND,
            },
            an,
            seg(S::FootL, S::FootR),
            0.025,
        );
    }
    parts
}

/// Eyes, only in the pieces version: half sunk into the face.
fn rest_eyes() -> [Part; 2] {
    [(1.0f32, Segment::EyeL), (-1.0, Segment::EyeR)].map(|(s, segment)| Part {
        shape: Shape::Ellipsoid {
            centre: Vec3::new(0.031 * s, 1.668, 0.071),
            radii: Vec3::splat(0.0135),
        },
        bone: HEAD,
        segment,
        blend: 0.0,
    })
}

/// A part placed in the world: the shape in its bone's rest frame, and the
/// world-to-rest transform of that bone.
#[derive(Debug, Clone, Copy)]
struct Placed {
    shape: Shape,
    /// world → rest: rest = to_rest * (world - origin) + rest_origin.
    to_rest: Mat3,
    origin: Vec3,
    rest_origin: Vec3,
    blend: f32,
    segment: Segment,
    lo: Vec3,
    hi: Vec3,
}

impl Placed {
    fn new(part: &Part, pos: &[Vec3; 22], rot: &[Quat; 22], rest: &[Vec3; 22]) -> Placed {
        let r = Mat3::from_quat(rot[part.bone]);
        let (origin, rest_origin) = (pos[part.bone], rest[part.bone]);
        let to_world = |p: Vec3| origin + r * (p - rest_origin);
        // World bounds, exact for cones and ellipsoids, conservative for boxes.
        let (lo, hi) = match part.shape {
            Shape::Cone { a, b, ra, rb } => {
                let (a, b) = (to_world(a), to_world(b));
                ((a - ra).min(b - rb), (a + ra).max(b + rb))
            }
            Shape::Ellipsoid { centre, radii } => {
                let ext = Vec3::new(
                    (r.row(0) * radii).length(),
                    (r.row(1) * radii).length(),
                    (r.row(2) * radii).length(),
                );
                let c = to_world(centre);
                (c - ext, c + ext)
            }
            Shape::RoundBox {
                centre,
                half,
                round,
            } => {
                let ext = Vec3::new(
                    r.row(0).abs().dot(half),
                    r.row(1).abs().dot(half),
                    r.row(2).abs().dot(half),
                ) + round;
                let c = to_world(centre);
                (c - ext, c + ext)
            }
        };
        Placed {
            shape: part.shape,
            to_rest: r.transpose(),
            origin,
            rest_origin,
            blend: part.blend,
            segment: part.segment,
            lo,
            hi,
        }
    }

    #[inline]
    fn distance(&self, world: Vec3) -> f32 {
        let p = self.to_rest * (world - self.origin) + self.rest_origin;
        match self.shape {
            Shape::Cone { a, b, ra, rb } => round_cone(p, a, b, ra, rb),
            Shape::Ellipsoid { centre, radii } => ellipsoid(p - centre, radii),
            Shape::RoundBox {
                centre,
                half,
                round,
            } => {
                let q = (p - centre).abs() - half;
                q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - round
            }
        }
    }
}

/// Signed distance to the convex hull of the spheres (a, ra) and (b, rb).
/// In the plane of the axis: the side line touches both circles with normal
/// (s, c), s = (ra - rb) / L; points project onto it between the tangent points
/// or else are nearest to one of the spheres.
#[inline]
fn round_cone(p: Vec3, a: Vec3, b: Vec3, ra: f32, rb: f32) -> f32 {
    let ab = b - a;
    let len = ab.length();
    let pa = p - a;
    if len <= (ra - rb).abs() {
        return (pa.length() - ra).min((p - b).length() - rb);
    }
    let d = ab / len;
    let u = pa.dot(d);
    let v = (pa.length_squared() - u * u).max(0.0).sqrt();
    let s = (ra - rb) / len;
    let c = (1.0 - s * s).sqrt();
    let q = u * c - v * s;
    if q < 0.0 {
        pa.length() - ra
    } else if q > len * c {
        (p - b).length() - rb
    } else {
        u * s + v * c - ra
    }
}

/// Approximate signed distance to an ellipsoid centred at the origin (exact on
/// the surface, a close bound near it).
#[inline]
fn ellipsoid(p: Vec3, radii: Vec3) -> f32 {
    let k0 = (p / radii).length();
    let k1 = (p / (radii * radii)).length();
    if k1 < 1e-9 {
        return -radii.min_element();
    }
    k0 * (k0 - 1.0) / k1
}

/// Polynomial smooth minimum with blend radius k (quadratic; at most k/4 below min).
#[inline]
fn smin(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - 0.25 * k * h * h
}

/// The posed body: its parts in the world and the posed joints.
struct Body {
    parts: Vec<Placed>,
    eyes: Vec<Placed>,
    joints: [Vec3; 22],
}

impl Body {
    fn new(pose: &Pose) -> Body {
        let rest = rest_joints();
        let (mut pos, rot) = forward(pose, &rest);
        let place = |p: &Part| Placed::new(p, &pos, &rot, &rest);
        let parts: Vec<Placed> = rest_parts().iter().map(place).collect();
        // Put the lowest point on the ground.
        let ground = parts.iter().map(|p| p.lo.y).fold(f32::INFINITY, f32::min);
        let shift = Vec3::new(0.0, -ground, 0.0);
        pos.iter_mut().for_each(|p| *p += shift);
        let place = |p: &Part| Placed::new(p, &pos, &rot, &rest);
        let parts: Vec<Placed> = rest_parts().iter().map(place).collect();
        let eyes: Vec<Placed> = rest_eyes().iter().map(place).collect();
        Body {
            parts,
            eyes,
            joints: pos,
        }
    }

    /// The blended field of the given parts.
    fn field_of(parts: &[Placed], p: Vec3) -> f32 {
        let mut f = f32::INFINITY;
        for part in parts {
            f = smin(f, part.distance(p), part.blend);
        }
        f
    }

    fn field(&self, p: Vec3) -> f32 {
        Body::field_of(&self.parts, p)
    }

    fn bounds(parts: &[Placed]) -> (Vec3, Vec3) {
        parts.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p.lo), hi.max(p.hi)),
        )
    }

    fn mesh(parts: &[Placed], cell: f32) -> TriMesh {
        let (lo, hi) = Body::bounds(parts);
        let cell = fitting_cell(hi - lo, cell);
        let margin = Vec3::splat(2.0 * cell + 0.01);
        let field = |p: Vec3| Body::field_of(parts, p);
        // The ellipsoid distance is approximate, and the smooth minimum of
        // distances is a distance bound; 1.5 leaves room for both.
        volume::mesh_distance_field(&field, lo - margin, hi + margin, cell, 1.5)
    }

    /// The parts grouped by segment, in order (eyes included).
    fn segments(&self) -> Vec<(Segment, Vec<Placed>)> {
        let mut out: Vec<(Segment, Vec<Placed>)> = Vec::new();
        for p in self.parts.iter().chain(self.eyes.iter()) {
            match out.iter_mut().find(|(s, _)| *s == p.segment) {
                Some((_, list)) => list.push(*p),
                None => out.push((p.segment, vec![*p])),
            }
        }
        out
    }
}

/// `cell`, or, where a grid over a box of `size` (plus the meshing margins)
/// would pass the voxel limit, the cell just coarse enough to fit: a mesh a
/// little coarser than asked rather than no mesh at all.
fn fitting_cell(size: Vec3, cell: f32) -> f32 {
    let size = size + Vec3::splat(0.1);
    let finest = (size.x * size.y * size.z / (0.9 * volume::MAX_VOXELS as f32)).cbrt();
    cell.max(finest)
}

fn clean_cell(cell: f32) -> f32 {
    if cell.is_finite() && cell > 0.0 {
        cell.clamp(0.002, 0.2)
    } else {
        0.012
    }
}

/// The largest connected piece (by vertex count). At the cells meant for the
/// mannequin the mesh is one piece already; this guards very coarse cells,
/// where a thin part (the thumb) could break off.
fn largest_component(mesh: TriMesh) -> TriMesh {
    let (component, count) = mesh.components();
    if count <= 1 {
        return mesh;
    }
    let mut size = vec![0usize; count];
    for &c in &component {
        size[c as usize] += 1;
    }
    let best = (0..count).max_by_key(|&c| size[c]).unwrap_or(0) as u32;
    mesh.filter_vertices(|v| component[v as usize] == best)
}

fn rest_height() -> f32 {
    rest_joints()[HEAD_TOP].y
}

/// Build the mannequin in `pose`.
/// `cell` = marching cell size in metres (0.012 gives roughly 10–20k vertices; test also coarser 0.02 and finer 0.008).
/// Cells are clamped to [0.002, 0.2], and made coarser where the grid would
/// pass [`volume::MAX_VOXELS`]; a non-finite or non-positive one means 0.012.
pub fn build(pose: &Pose, cell: f32) -> Mannequin {
    let cell = clean_cell(cell);
    let body = Body::new(pose);
    Mannequin {
        mesh: largest_component(Body::mesh(&body.parts, cell)),
        joints: body.joints,
        height: rest_height(),
    }
}

/// The same figure cut into separate closed pieces along the bones (like a character made of armour shells):
/// e.g. evaluate each body segment's own implicit (slightly overlapping the neighbours) and mesh each separately,
/// concatenated into one TriMesh with many components.
///
/// Here: 19 pieces (pelvis, abdomen, chest, neck, head, two eyes half sunk into
/// the face, and per side upper arm, forearm, hand, thigh, shin, foot), which
/// overlap where they meet, as each segment's parts reach into the joint.
pub fn build_in_pieces(pose: &Pose, cell: f32) -> Mannequin {
    let cell = clean_cell(cell);
    let body = Body::new(pose);
    let mut mesh = TriMesh::default();
    for (_, parts) in body.segments() {
        let piece = Body::mesh(&parts, cell);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&piece.positions);
        mesh.triangles
            .extend(piece.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    Mannequin {
        mesh,
        joints: body.joints,
        height: rest_height(),
    }
}

/// The signed field of the whole (blended) body in `pose`, negative inside, in
/// metres (close to a signed distance): for tests that need inside/outside.
pub fn field(pose: &Pose) -> impl Fn(Vec3) -> f32 {
    let body = Body::new(pose);
    move |p| body.field(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{joint_index, JOINT_NAMES, JOINT_PARENTS};
    use crate::volume::tests::{assert_closed, volume};

    const TIPS: [usize; 5] = [HEAD_TOP, HAND_TIP_L, HAND_TIP_R, TOE_TIP_L, TOE_TIP_R];

    #[test]
    fn parents_match_the_skeleton() {
        for j in 1..22 {
            assert_eq!(
                joint_index(JOINT_PARENTS[j].unwrap()),
                Some(PARENT[j]),
                "{}",
                JOINT_NAMES[j]
            );
        }
        assert_eq!(JOINT_NAMES[TOE_TIP_R], "toe_tip_r");
    }

    fn angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
        (a - b).angle_between(c - b).to_degrees()
    }

    #[test]
    fn every_pose_is_one_closed_human() {
        for name in PoseName::ALL {
            let pose = Pose::named(name);
            let m = build(&pose, 0.02);
            assert_closed(&m.mesh);
            let raw = Body::mesh(&Body::new(&pose).parts, 0.02);
            assert_eq!(raw.components().1, 1, "{name:?}");
            assert!(volume(&m.mesh) > 0.0);
            let f = field(&pose);
            for (j, p) in m.joints.iter().enumerate() {
                let v = f(*p);
                if TIPS.contains(&j) {
                    assert!(
                        v.abs() < 1e-3,
                        "{name:?} {} off the surface by {v}",
                        JOINT_NAMES[j]
                    );
                } else {
                    assert!(v < -0.01, "{name:?} {} not inside ({v})", JOINT_NAMES[j]);
                }
            }
            let (lo, _) = m.mesh.bounds();
            assert!(lo.y.abs() < 0.01, "{name:?} floats at {}", lo.y);
            assert_eq!(m.height, 1.75);
        }
    }

    #[test]
    fn t_pose_proportions() {
        let m = build(&Pose::rest(), 0.012);
        let (lo, hi) = m.mesh.bounds();
        assert!(
            ((hi.y - lo.y) / 1.75 - 1.0).abs() < 0.05,
            "height {}",
            hi.y - lo.y
        );
        assert!(lo.y.abs() < 0.005);
        let top = m.joints[HEAD_TOP];
        assert!(
            hi.y - top.y < 0.004,
            "head_top {top} but the mesh reaches {}",
            hi.y
        );
        assert!(m.mesh.positions.iter().all(|p| p.y <= top.y + 0.004));
        for (j, name) in JOINT_NAMES.iter().enumerate() {
            if let Some(base) = name.strip_suffix("_l") {
                let r = joint_index(&format!("{base}_r")).unwrap();
                assert!(m.joints[j].x > m.joints[r].x + 0.05, "{name}");
            }
        }
        // Faces +Z: the nose and the toes are in front.
        assert!(m.joints[TOE_TIP_L].z > m.joints[ANKLE_L].z + 0.1);
        assert!(hi.z > 0.15);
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

    /// Limb ends (forearms, hands, shins, feet) keep clear of the body parts
    /// they are not joined to, in every pose.
    #[test]
    fn limbs_do_not_touch_the_body() {
        use Segment as S;
        let neighbours = |a: Segment, b: Segment| {
            let pairs = [
                (S::ForearmL, S::UpperArmL),
                (S::ForearmL, S::HandL),
                (S::ForearmR, S::UpperArmR),
                (S::ForearmR, S::HandR),
                (S::ShinL, S::ThighL),
                (S::ShinL, S::FootL),
                (S::ShinR, S::ThighR),
                (S::ShinR, S::FootR),
            ];
            a == b || pairs.contains(&(a, b)) || pairs.contains(&(b, a))
        };
        let ends = [
            S::ForearmL,
            S::HandL,
            S::ForearmR,
            S::HandR,
            S::ShinL,
            S::FootL,
            S::ShinR,
            S::FootR,
        ];
        for name in PoseName::ALL {
            let body = Body::new(&Pose::named(name));
            let segments = body.segments();
            for (sa, pa) in segments.iter().filter(|(s, _)| ends.contains(s)) {
                let piece = Body::mesh(pa, 0.02);
                for (sb, pb) in segments.iter().filter(|(s, _)| !neighbours(*sa, *s)) {
                    let gap = piece
                        .positions
                        .iter()
                        .map(|&p| Body::field_of(pb, p))
                        .fold(f32::INFINITY, f32::min);
                    assert!(gap > 0.02, "{name:?}: {sa:?} is {gap} from {sb:?}");
                }
            }
        }
    }

    #[test]
    fn a_cell_too_fine_for_the_voxel_limit_is_made_to_fit() {
        let body = Body::new(&Pose::rest());
        let (lo, hi) = Body::bounds(&body.parts);
        let cell = fitting_cell(hi - lo, 0.002);
        assert!(cell > 0.002, "the finest cell is coarsened");
        let margin = Vec3::splat(2.0 * cell + 0.01);
        let size = hi - lo + 2.0 * margin;
        let voxels = (size / cell).ceil() + Vec3::ONE;
        assert!(
            (voxels.x * voxels.y * voxels.z) as usize <= volume::MAX_VOXELS,
            "{voxels:?}"
        );
        // Usual cells are left alone.
        assert_eq!(fitting_cell(hi - lo, 0.012), 0.012);
    }

    #[test]
    fn pieces_are_many_closed_shells() {
        let m = build_in_pieces(&Pose::named(PoseName::A), 0.015);
        assert_closed(&m.mesh);
        let (_, count) = m.mesh.components();
        assert!(count > 10, "{count}");
        assert_eq!(count, 19);
        let whole = build(&Pose::named(PoseName::A), 0.015);
        assert_eq!(m.joints, whole.joints);
    }

    #[test]
    fn resolutions_and_speed() {
        for cell in [0.02, 0.012, 0.008] {
            let t = std::time::Instant::now();
            let m = build(&Pose::named(PoseName::Stride), cell);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let raw = Body::mesh(&Body::new(&Pose::named(PoseName::Stride)).parts, cell);
            assert!(raw == m.mesh, "the raw mesh is not one piece");
            eprintln!(
                "cell {cell}: {} vertices, {} triangles, {ms:.0} ms",
                m.mesh.positions.len(),
                m.mesh.triangles.len()
            );
            assert_closed(&m.mesh);
            assert_eq!(m.mesh.components().1, 1);
        }
    }

    #[test]
    fn the_proxy_of_the_pieces_is_one_closed_body() {
        let pieces = build_in_pieces(&Pose::rest(), 0.012);
        let cell = 1.75 / 160.0;
        let t = std::time::Instant::now();
        let proxy = volume::solid_proxy(&pieces.mesh, Mat3::IDENTITY, cell, 2).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        eprintln!(
            "proxy of {} vertices / {} triangles: {} vertices, {ms:.1} ms",
            pieces.mesh.positions.len(),
            pieces.mesh.triangles.len(),
            proxy.positions.len()
        );
        assert_closed(&proxy);
        assert_eq!(proxy.components().1, 1);
        let whole = build(&Pose::rest(), 0.012);
        let (vp, vw) = (volume(&proxy), volume(&whole.mesh));
        assert!((vp / vw - 1.0).abs() < 0.05, "{vp} vs {vw}");
    }
}
