//! Bone frames: each joint's bind orientation, with its local +Y along the
//! bone to its main child and a roll chosen from the body, so that importers
//! that draw a bone along +Y (Blender) show the bones along the limbs and a
//! clip's rotations mean the same on every rig we write.
//!
//! - The main child of a joint with several is the only one without a side
//!   (the spine from the hips, the neck from the chest, however the neck
//!   leans); failing that, of the root the one with the largest subtree, of
//!   any other joint the one that carries its own bone on most straight.
//! - Trunk joints (no side) take the body's left as +X, so that +Z is the
//!   body's forward, as on a Mixamo rig in its T-pose.
//! - A limb's joints (the chain from a clavicle or hip to its tip) all take
//!   the limb's bend axis as +X: the normal of the plane of its three main
//!   joints (shoulder, elbow, wrist; hip, knee, ankle), ordered so that a
//!   positive turn about +X bends the elbow or knee further. A limb bent by
//!   less than [`STRAIGHT_BELOW_DEG`] is taken as straight and its axis comes
//!   from the body: the elbow bends towards the front, the knee towards the
//!   back. As that rule is the same on both sides, the frames of a symmetric
//!   pose mirror: left +Y and +Z are the mirror images of right +Y and +Z,
//!   and +X the opposite of its mirror image, so the same turn about +X is
//!   the same movement left and right.
//! - A tip (no child) keeps its parent's orientation.
//!
//! Left and right come from the joint names of the three conventions
//! ([`super::BoneNames`]: `_l`/`_r`, `Left`/`Right`, `left`/`right`); a rig
//! with other names gets trunk frames about an arbitrary left.

use crate::skin::Rig;
use glam::{Mat3, Quat, Vec3};

/// A limb whose two segments are within this angle of a straight line (in
/// degrees) takes its bend axis from the body rather than from its joints.
/// A T- or A-pose limb of the bench bends by 0–8° between extracted joints,
/// a bent elbow or knee of the posed bench characters by 25° or more.
pub const STRAIGHT_BELOW_DEG: f32 = 15.0;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Side {
    Left,
    Right,
}

/// The side a joint name says, in any of the three conventions.
fn side(name: &str) -> Option<Side> {
    let bare = name.strip_prefix("mixamorig:").unwrap_or(name);
    let lower = bare.to_ascii_lowercase();
    if lower.ends_with("_l") || lower.starts_with("left") {
        Some(Side::Left)
    } else if lower.ends_with("_r") || lower.starts_with("right") {
        Some(Side::Right)
    } else {
        None
    }
}

/// The rig's tree: children of each joint and the size of each subtree.
struct Tree {
    children: Vec<Vec<usize>>,
    subtree: Vec<usize>,
}

impl Tree {
    fn new(rig: &Rig) -> Tree {
        let n = rig.joints.len();
        let mut children = vec![Vec::new(); n];
        for (k, j) in rig.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                children[p].push(k);
            }
        }
        // Parents come first, so a backward sweep sees children first.
        let mut subtree = vec![1; n];
        for k in (0..n).rev() {
            if let Some(p) = rig.joints[k].parent {
                subtree[p] += subtree[k];
            }
        }
        Tree { children, subtree }
    }
}

/// The child each joint's bone points to, `None` for a tip.
pub fn main_children(rig: &Rig) -> Vec<Option<usize>> {
    let tree = Tree::new(rig);
    main_children_of(rig, &tree)
}

fn main_children_of(rig: &Rig, tree: &Tree) -> Vec<Option<usize>> {
    let pos = |k: usize| rig.joints[k].position;
    (0..rig.joints.len())
        .map(|k| {
            let kids = &tree.children[k];
            let incoming = rig.joints[k]
                .parent
                .and_then(|p| (pos(k) - pos(p)).try_normalize());
            let trunk: Vec<usize> = kids
                .iter()
                .copied()
                .filter(|&c| side(&rig.joints[c].name).is_none())
                .collect();
            if kids.len() > 1 && trunk.len() == 1 {
                return Some(trunk[0]);
            }
            match incoming {
                Some(dir) => kids.iter().copied().max_by(|&a, &b| {
                    let cos = |c: usize| (pos(c) - pos(k)).normalize_or_zero().dot(dir);
                    cos(a).total_cmp(&cos(b))
                }),
                None => kids.iter().copied().max_by_key(|&c| tree.subtree[c]),
            }
        })
        .collect()
}

/// The body's unit left, up and forward (`left × up`) from the rig.
fn body_axes(rig: &Rig, main: &[Option<usize>]) -> (Vec3, Vec3, Vec3) {
    // Limb roots: sided joints whose parent has no side.
    let mut sums = [Vec3::ZERO; 2];
    let mut counts = [0.0f32; 2];
    for j in &rig.joints {
        let Some(s) = side(&j.name) else { continue };
        if j.parent
            .is_some_and(|p| side(&rig.joints[p].name).is_none())
        {
            let i = usize::from(s == Side::Right);
            sums[i] += j.position;
            counts[i] += 1.0;
        }
    }
    let left = if counts[0] > 0.0 && counts[1] > 0.0 {
        (sums[0] / counts[0] - sums[1] / counts[1])
            .try_normalize()
            .unwrap_or(Vec3::X)
    } else {
        Vec3::X
    };
    // Up: from the root to the end of its chain of main children (the head's top).
    let mut end = 0;
    while let Some(c) = main[end] {
        end = c;
    }
    let rise = rig.joints[end].position - rig.joints[0].position;
    let up = perpendicular(rise, left)
        .or_else(|| perpendicular(Vec3::Y, left))
        .unwrap_or(Vec3::Z);
    (left, up, left.cross(up))
}

/// `v` less its part along the unit `axis`, normalised; `None` if little is left.
fn perpendicular(v: Vec3, axis: Vec3) -> Option<Vec3> {
    let rest = v - axis * v.dot(axis);
    (rest.length() > 1e-3 * v.length().max(f32::MIN_POSITIVE)).then(|| rest.normalize())
}

/// The bend axis of a limb from its three main joints `a`, `b`, `c`
/// (shoulder, elbow, wrist), or from the body when it is straight: the
/// elbow bends towards `towards` (the front for an arm, the back for a leg),
/// or towards `second` when the upper segment points along `towards`.
fn bend_axis(a: Vec3, b: Vec3, c: Vec3, towards: Vec3, second: Vec3) -> Option<Vec3> {
    let (upper, lower) = ((b - a).try_normalize()?, (c - b).try_normalize()?);
    let normal = upper.cross(lower);
    if normal.length() > STRAIGHT_BELOW_DEG.to_radians().sin() && upper.dot(lower) > -0.5 {
        return Some(normal.normalize());
    }
    let hint = upper.cross(towards);
    if hint.length() > 0.5 {
        return Some(hint.normalize());
    }
    upper.cross(second).try_normalize()
}

/// Each joint's bind orientation in the rig's frame (world rotation of its
/// node); see the module notes for the rules.
pub fn bone_frames(rig: &Rig) -> Vec<Quat> {
    let n = rig.joints.len();
    if n == 0 {
        return Vec::new();
    }
    let tree = Tree::new(rig);
    let main = main_children_of(rig, &tree);
    let (left, up, forward) = body_axes(rig, &main);
    let pos = |k: usize| rig.joints[k].position;

    // The bend axis every joint of a limb chain shares.
    let mut limb_axis: Vec<Option<Vec3>> = vec![None; n];
    for k in 0..n {
        let Some(parent) = rig.joints[k].parent else {
            continue;
        };
        if side(&rig.joints[k].name).is_none() || side(&rig.joints[parent].name).is_some() {
            continue;
        }
        let mut chain = vec![k];
        while let Some(c) = main[*chain.last().unwrap_or(&k)] {
            chain.push(c);
        }
        // A leg hangs from the root; an arm from the chest.
        let leg = parent == 0;
        let (towards, second) = if leg { (-forward, -up) } else { (forward, up) };
        // The elbow or knee is third from the tip: wrist and hand tip, or
        // ankle and toe tip, follow it.
        let axis = (chain.len() >= 3).then(|| {
            let knee = chain.len().saturating_sub(3).max(1);
            bend_axis(
                pos(chain[knee - 1]),
                pos(chain[knee]),
                pos(chain[knee + 1]),
                towards,
                second,
            )
        });
        for &j in &chain {
            limb_axis[j] = axis.flatten();
        }
    }

    let mut world = vec![Quat::IDENTITY; n];
    for k in 0..n {
        let parent_frame = rig.joints[k].parent.map_or(Quat::IDENTITY, |p| world[p]);
        let Some(y) = main[k].and_then(|c| (pos(c) - pos(k)).try_normalize()) else {
            world[k] = parent_frame;
            continue;
        };
        let x = limb_axis[k]
            .and_then(|a| perpendicular(a, y))
            .or_else(|| perpendicular(left, y))
            .or_else(|| perpendicular(forward, y))
            .unwrap_or_else(|| y.any_orthonormal_vector());
        world[k] = Quat::from_mat3(&Mat3::from_cols(x, y, x.cross(y))).normalize();
    }
    world
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf::{rig_from_positions, BoneNames};
    use crate::mannequin::{self, Pose, PoseName};

    /// Reflection across the mannequin's midplane (x = 0).
    fn mirror(v: Vec3) -> Vec3 {
        Vec3::new(-v.x, v.y, v.z)
    }

    fn mirror_pairs(rig: &Rig) -> Vec<(usize, usize)> {
        rig.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| side(&j.name) == Some(Side::Left))
            .filter_map(|(k, j)| {
                let other = j
                    .name
                    .replace("Left", "Right")
                    .replace("left", "right")
                    .replace("_l", "_r");
                rig.index(&other).map(|o| (k, o))
            })
            .collect()
    }

    #[test]
    fn bones_point_to_their_main_child_and_mirror() {
        for pose in [PoseName::T, PoseName::A] {
            let m = mannequin::build(&Pose::named(pose), 0.05);
            for names in BoneNames::ALL {
                let rig = rig_from_positions(&m.joints, names);
                let frames = bone_frames(&rig);
                let main = main_children(&rig);
                for (k, q) in frames.iter().enumerate() {
                    assert!((q.length() - 1.0).abs() < 1e-5);
                    if let Some(c) = main[k] {
                        let d = (rig.joints[c].position - rig.joints[k].position).normalize();
                        let angle = (*q * Vec3::Y).angle_between(d).to_degrees();
                        assert!(angle < 0.1, "{names:?} {}: {angle}°", rig.joints[k].name);
                    }
                }
                let pairs = mirror_pairs(&rig);
                assert!(pairs.len() >= 8, "{names:?}");
                for (l, r) in pairs {
                    let (ql, qr) = (frames[l], frames[r]);
                    for (axis, sign) in [(Vec3::X, -1.0), (Vec3::Y, 1.0), (Vec3::Z, 1.0)] {
                        let a = sign * mirror(ql * axis);
                        let angle = a.angle_between(qr * axis).to_degrees();
                        assert!(
                            angle < 0.5,
                            "{names:?} {pose:?} {}: {angle}°",
                            rig.joints[l].name
                        );
                    }
                }
                // The trunk: +X the body's left, +Z its front.
                assert!((frames[0] * Vec3::X).dot(Vec3::X) > 0.99);
                assert!((frames[0] * Vec3::Z).dot(Vec3::Z) > 0.99);
            }
        }
    }

    #[test]
    fn a_bent_limb_takes_the_plane_of_its_joints() {
        let m = mannequin::build(&Pose::named(PoseName::Bent), 0.05);
        let rig = rig_from_positions(&m.joints, BoneNames::Mixamo);
        let frames = bone_frames(&rig);
        let at = |n: &str| rig.joints[rig.index(n).unwrap()].position;
        let mut checked = 0;
        for (upper, knee, lower) in [("Arm", "ForeArm", "Hand"), ("UpLeg", "Leg", "Foot")] {
            for side in ["Left", "Right"] {
                let name = |b: &str| format!("mixamorig:{side}{b}");
                let (a, b, c) = (at(&name(upper)), at(&name(knee)), at(&name(lower)));
                let normal = (b - a).cross(c - b).normalize();
                let bend = (b - a).angle_between(c - b).to_degrees();
                if bend < STRAIGHT_BELOW_DEG {
                    continue;
                }
                for bone in [upper, knee] {
                    let x = frames[rig.index(&name(bone)).unwrap()] * Vec3::X;
                    assert!(x.dot(normal) > 0.999, "{side}{bone}: bend {bend}°");
                    checked += 1;
                }
            }
        }
        // Both elbows and the lifted knee are bent 90°.
        assert!(checked >= 6, "{checked}");
    }

    #[test]
    fn the_chest_points_to_the_neck_however_it_leans() {
        // A neck leaning far forward and a clavicle straight above the chest
        // (as extracted on two bench characters): the chest still aims at the neck.
        let mut joints = mannequin::build(&Pose::rest(), 0.05).joints;
        let chest = joints[crate::skeleton::joint_index("chest").unwrap()];
        let neck = crate::skeleton::joint_index("neck").unwrap();
        joints[neck] = chest + Vec3::new(0.0, 0.08, 0.12);
        for names in BoneNames::ALL {
            let rig = rig_from_positions(&joints, names);
            let main = main_children(&rig);
            let chest = rig
                .joints
                .iter()
                .position(|j| ["chest", "mixamorig:Spine2"].contains(&j.name.as_str()))
                .unwrap();
            let neck = rig
                .joints
                .iter()
                .position(|j| ["neck", "mixamorig:Neck"].contains(&j.name.as_str()))
                .unwrap();
            assert_eq!(main[chest], Some(neck), "{names:?}");
            let y = bone_frames(&rig)[chest] * Vec3::Y;
            let d = (rig.joints[neck].position - rig.joints[chest].position).normalize();
            assert!(y.angle_between(d).to_degrees() < 0.1);
        }
    }

    #[test]
    fn a_rig_without_sides_still_gets_frames() {
        let rig = rig_from_positions(
            &mannequin::build(&Pose::rest(), 0.05).joints,
            BoneNames::Canonical,
        );
        let bare = Rig {
            joints: rig.joints[..6]
                .iter()
                .cloned()
                .map(|mut j| {
                    j.name = format!("bone{}", j.name.len());
                    j
                })
                .collect(),
        };
        let frames = bone_frames(&bare);
        assert_eq!(frames.len(), 6);
        assert!(frames.iter().all(|q| q.is_finite() && q.is_normalized()));
    }
}
