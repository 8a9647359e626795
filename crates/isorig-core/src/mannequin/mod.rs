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
//!
//! [`Figure`] gives figures of other proportions (chibi to long-legged,
//! thin to heavy, stub to long hands and feet), drawn from a seed, with
//! clothing and hair as separate shells (a skirt or a long coat, long hair or
//! twin tails, a tail), in the named poses made valid for their proportions;
//! the joints are exact for them too. With today's proportions and nothing
//! on it is today's figure, bit for bit.
//!
//! `poses.rs` holds the poses and the forward kinematics, `ground_poses.rs`
//! the kneeling, seated and lying ones, `shapes.rs` the body's parts, their
//! distance field and the meshing, `varied.rs` the proportions and the
//! bodies built from them, `figure.rs` the varied figure and its poses,
//! `clothes.rs` the clothing and hair.
//!
//! [`volume::mesh_distance_field`]: crate::volume::mesh_distance_field
//! [`volume::solid_proxy`]: crate::volume::solid_proxy

mod clothes;
mod figure;
mod ground_poses;
mod poses;
mod shapes;
mod varied;
#[cfg(test)]
mod varied_tests;

pub use figure::{Figure, Garment, Hair};
pub use poses::{Pose, PoseName};
pub use varied::Proportions;

use crate::TriMesh;
use glam::Vec3;
use shapes::Body;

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
///
/// [`volume::MAX_VOXELS`]: crate::volume::MAX_VOXELS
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
    Mannequin {
        mesh: in_pieces(&body, cell),
        joints: body.joints,
        height: rest_height(),
    }
}

/// Each segment of `body` meshed on its own, the meshes concatenated.
fn in_pieces(body: &Body, cell: f32) -> TriMesh {
    let mut mesh = TriMesh::default();
    for (_, parts) in body.segments() {
        append(&mut mesh, &Body::mesh(&parts, cell));
    }
    mesh
}

/// `piece` added to `mesh` as a separate piece.
fn append(mesh: &mut TriMesh, piece: &TriMesh) {
    let base = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&piece.positions);
    mesh.triangles
        .extend(piece.triangles.iter().map(|t| t.map(|v| v + base)));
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
    use crate::volume;
    use crate::volume::tests::{assert_closed, volume};
    use glam::Mat3;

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
