//! Bringing a VRM's rest pose to VRM's T-pose through the character's own
//! skin: arms straight out to the sides, legs straight down, everything else
//! (trunk, head, clavicles, feet) carried along as it was.
//!
//! Each arm and leg bone is turned, from the root down, by the least
//! rotation that lays it along its T-pose direction (after its parents'
//! turns); the other joints keep their parent's turn. The mesh follows by
//! linear blend skinning with the weights it will be exported with, so the
//! file's bind pose is the posed mesh and the clip that plays on it sees a
//! T-pose. The frame is VRM's (+Y up, facing +Z, the character's left on
//! +X), already placed ([`super::vrm::placement`]).
//!
//! Linear blending folds the skin where a bone turns far: an arm lowered by
//! the side and raised 80° pinches the armpit. The turns are reported, and
//! a limb turned more than [`FAR_TURN_DEG`] is named in a warning.

use crate::skin::{Rig, SkinWeights};
use glam::{Quat, Vec3};

/// Past this turn of an arm or a leg bone (degrees), its skin may fold
/// under linear blending: the warning names the limb.
pub const FAR_TURN_DEG: f32 = 60.0;

/// The T-pose direction of a bone, by the VRM name of the joint it starts at.
fn t_direction(name: &str) -> Option<Vec3> {
    match name {
        "leftUpperArm" | "leftLowerArm" | "leftHand" => Some(Vec3::X),
        "rightUpperArm" | "rightLowerArm" | "rightHand" => Some(-Vec3::X),
        "leftUpperLeg" | "leftLowerLeg" | "rightUpperLeg" | "rightLowerLeg" => Some(-Vec3::Y),
        _ => None,
    }
}

/// What [`to_t_pose`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Posed {
    /// The largest turn of each limb's bones, degrees: left arm, right arm,
    /// left leg, right leg.
    pub turns: [f32; 4],
    /// Warnings in words: limbs turned far, where the skin may fold.
    pub warnings: Vec<String>,
}

/// Pose `rig`, the mesh's `positions` and `normals` (bound by `skin`) to the
/// T-pose, in place; then stand the figure on y = 0 again with its hips over
/// the origin. A rig without VRM names is left as it is.
pub fn to_t_pose(
    rig: &mut Rig,
    positions: &mut [Vec3],
    normals: &mut [Vec3],
    skin: &SkinWeights,
) -> Posed {
    let joints = &rig.joints;
    let n = joints.len();
    // Each joint's first child: the bone a T-pose direction is given for
    // runs from the joint to it.
    let mut child = vec![None; n];
    for (k, j) in joints.iter().enumerate() {
        if let Some(p) = j.parent {
            child[p].get_or_insert(k);
        }
    }
    let mut turn = vec![Quat::IDENTITY; n];
    let mut turns = [0f32; 4];
    for k in 0..n {
        let parent_turn = joints[k].parent.map_or(Quat::IDENTITY, |p| turn[p]);
        turn[k] = parent_turn;
        let (Some(target), Some(c)) = (t_direction(&joints[k].name), child[k]) else {
            continue;
        };
        let Some(now) = (parent_turn * (joints[c].position - joints[k].position)).try_normalize()
        else {
            continue;
        };
        let extra = Quat::from_rotation_arc(now, target);
        turn[k] = extra * parent_turn;
        let limb = limb_of(&joints[k].name);
        turns[limb] = turns[limb].max(now.angle_between(target).to_degrees());
    }
    let posed: Vec<Vec3> = {
        let mut out = vec![Vec3::ZERO; n];
        for k in 0..n {
            out[k] = match joints[k].parent {
                None => joints[k].position,
                Some(p) => out[p] + turn[p] * (joints[k].position - joints[p].position),
            };
        }
        out
    };
    for ((v, normal), (ks, ws)) in positions
        .iter_mut()
        .zip(normals.iter_mut())
        .zip(skin.joints.iter().zip(&skin.weights))
    {
        let (mut p, mut m) = (Vec3::ZERO, Vec3::ZERO);
        for (&k, &w) in ks.iter().zip(ws) {
            if w > 0.0 {
                let k = k as usize;
                p += w * (turn[k] * (*v - joints[k].position) + posed[k]);
                m += w * (turn[k] * *normal);
            }
        }
        *v = p;
        *normal = m.normalize_or(*normal);
    }
    // Legs straightened reach lower (or higher) than the feet stood: the
    // figure stands on y = 0 again, its hips over the origin.
    let lowest = positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let hips = posed.first().copied().unwrap_or(Vec3::ZERO);
    let shift = Vec3::new(
        -hips.x,
        if lowest.is_finite() { -lowest } else { 0.0 },
        -hips.z,
    );
    for v in positions.iter_mut() {
        *v += shift;
    }
    for (joint, p) in rig.joints.iter_mut().zip(posed) {
        joint.position = p + shift;
    }
    let names = ["left arm", "right arm", "left leg", "right leg"];
    let warnings = turns
        .iter()
        .zip(names)
        .filter(|(t, _)| **t > FAR_TURN_DEG)
        .map(|(t, name)| {
            format!(
                "VRM export: the {name} was turned {t:.0}° to the T-pose; its skin may fold where it joins the body: check it"
            )
        })
        .collect();
    Posed { turns, warnings }
}

/// Index into [`Posed::turns`] of the limb a T-posed bone belongs to.
fn limb_of(name: &str) -> usize {
    let left = name.starts_with("left");
    let arm = name.contains("Arm") || name.contains("Hand");
    match (arm, left) {
        (true, true) => 0,
        (true, false) => 1,
        (false, true) => 2,
        (false, false) => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf::{rig_from_positions, BoneNames};
    use crate::mannequin::{self, Pose, PoseName};
    use crate::skin::{skin_weights, SkinOptions};

    /// The mannequin in `pose` (its own frame is VRM's: +Y up, facing +Z,
    /// left on +X), rigged with VRM names and skinned.
    fn rigged(pose: PoseName) -> (Rig, Vec<Vec3>, Vec<Vec3>, SkinWeights) {
        let m = mannequin::build(&Pose::named(pose), 0.03);
        let rig = rig_from_positions(&m.joints, BoneNames::Vrm);
        let skin = skin_weights(&m.mesh, &rig, &SkinOptions::default()).expect("skin");
        let normals = vec![Vec3::Y; m.mesh.positions.len()];
        (rig, m.mesh.positions.clone(), normals, skin)
    }

    fn at(rig: &Rig, name: &str) -> Vec3 {
        rig.joints.iter().find(|j| j.name == name).unwrap().position
    }

    fn angle(a: Vec3, b: Vec3) -> f32 {
        a.angle_between(b).to_degrees()
    }

    #[test]
    fn an_a_pose_is_brought_to_a_t_pose_and_its_skin_follows() {
        let (mut rig, mut positions, mut normals, skin) = rigged(PoseName::A);
        let before_hand = at(&rig, "leftHandEnd");
        // The vertex nearest the left hand's tip, before.
        let tip_vertex = (0..positions.len())
            .min_by(|&a, &b| {
                positions[a]
                    .distance(before_hand)
                    .total_cmp(&positions[b].distance(before_hand))
            })
            .unwrap();
        let tip_offset = positions[tip_vertex].distance(before_hand);
        let height = |p: &[Vec3]| {
            let (lo, hi) = p
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v.y), hi.max(v.y))
                });
            hi - lo
        };
        let tall = height(&positions);
        let posed = to_t_pose(&mut rig, &mut positions, &mut normals, &skin);
        for (side, out) in [("left", Vec3::X), ("right", -Vec3::X)] {
            for (a, b) in [
                ("UpperArm", "LowerArm"),
                ("LowerArm", "Hand"),
                ("Hand", "HandEnd"),
            ] {
                let d = at(&rig, &format!("{side}{b}")) - at(&rig, &format!("{side}{a}"));
                assert!(angle(d, out) < 1.0, "{side}{a}: {:.1}°", angle(d, out));
            }
            for (a, b) in [("UpperLeg", "LowerLeg"), ("LowerLeg", "Foot")] {
                let d = at(&rig, &format!("{side}{b}")) - at(&rig, &format!("{side}{a}"));
                assert!(
                    angle(d, -Vec3::Y) < 1.0,
                    "{side}{a}: {:.1}°",
                    angle(d, -Vec3::Y)
                );
            }
        }
        // The arms turned by the A-pose's angle, the legs barely.
        assert!(
            posed.turns[0] > 20.0 && posed.turns[0] < 60.0,
            "{:?}",
            posed.turns
        );
        assert!(posed.turns[2] < 15.0, "{:?}", posed.turns);
        assert!(posed.warnings.is_empty(), "{:?}", posed.warnings);
        // The hand's skin went with the hand, and the figure kept its height.
        let tip_after = positions[tip_vertex].distance(at(&rig, "leftHandEnd"));
        assert!(
            tip_after < tip_offset + 0.01,
            "{tip_after} against {tip_offset}"
        );
        assert!((height(&positions) - tall).abs() < 0.03 * tall);
        // On the ground, hips over the origin.
        let lowest = positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        assert!(lowest.abs() < 1e-5);
        let hips = at(&rig, "hips");
        assert!(hips.x.abs() < 1e-5 && hips.z.abs() < 1e-5);
    }

    #[test]
    fn a_t_pose_stays_as_it_is() {
        let (mut rig, mut positions, mut normals, skin) = rigged(PoseName::T);
        let (joints, mesh) = (rig.clone(), positions.clone());
        let posed = to_t_pose(&mut rig, &mut positions, &mut normals, &skin);
        // The mannequin's T-pose is within a few degrees of VRM's.
        assert!(posed.turns.iter().all(|t| *t < 6.0), "{:?}", posed.turns);
        let shift = rig.joints[0].position - joints.joints[0].position;
        let moved = mesh
            .iter()
            .zip(&positions)
            .map(|(a, b)| (*b - shift).distance(*a))
            .fold(0f32, f32::max);
        assert!(moved < 0.05, "{moved}");
    }

    #[test]
    fn a_seated_figure_says_its_legs_were_turned_far() {
        let (mut rig, mut positions, mut normals, skin) = rigged(PoseName::Sitting);
        let posed = to_t_pose(&mut rig, &mut positions, &mut normals, &skin);
        assert!(posed.turns[2] > FAR_TURN_DEG, "{:?}", posed.turns);
        assert!(
            posed.warnings.iter().any(|w| w.contains("left leg")),
            "{:?}",
            posed.warnings
        );
        assert!(positions.iter().all(|p| p.is_finite()));
    }
}
