//! Bone names of the exported rig: the project's canonical names, Mixamo's
//! or VRM 1.0's humanoid names, and where the joints those conventions add
//! (clavicles, Mixamo's extra spine joint) are placed.

use crate::skeleton::{joint_index, Skeleton, JOINT_NAMES};
use crate::skin::{Rig, RigJoint};
use crate::Error;
use glam::Vec3;

pub use crate::options::BoneNames;

/// A clavicle joint sits this fraction of the way from the upper-arm head to
/// the neck (Mixamo rigs of the bench: 0.30–0.33 of the shoulder's lateral
/// offset from the midline, at 0.1–0.9 of the way up to the neck).
pub const CLAVICLE_TOWARDS_NECK: f32 = 0.67;

/// Mixamo's `Spine` sits this fraction of the way from `Hips` to `Spine1`
/// (0.36–0.51 on the bench's Mixamo rigs).
pub const MIXAMO_SPINE: f32 = 0.45;

/// Where an exported joint is: at a canonical joint, or between two.
#[derive(Clone, Copy)]
enum At {
    Joint(&'static str),
    Between(&'static str, &'static str, f32),
}

/// One exported joint: name, parent's exported name, place.
type Entry = (String, Option<String>, At);

fn humanoid_entries(names: BoneNames) -> Vec<Entry> {
    let e = |n: &str, p: Option<&str>, at: At| (n.to_string(), p.map(str::to_string), at);
    let mut out: Vec<Entry> = Vec::new();
    match names {
        BoneNames::Canonical => {
            for (n, p) in JOINT_NAMES
                .iter()
                .zip(crate::skeleton::JOINT_PARENTS.iter())
            {
                out.push(e(n, *p, At::Joint(n)));
            }
        }
        BoneNames::Mixamo => {
            let m = |s: &str| format!("mixamorig:{s}");
            let em = |n: &str, p: Option<&str>, at: At| (m(n), p.map(m), at);
            out.push(em("Hips", None, At::Joint("pelvis")));
            out.push(em(
                "Spine",
                Some("Hips"),
                At::Between("pelvis", "spine", MIXAMO_SPINE),
            ));
            out.push(em("Spine1", Some("Spine"), At::Joint("spine")));
            out.push(em("Spine2", Some("Spine1"), At::Joint("chest")));
            out.push(em("Neck", Some("Spine2"), At::Joint("neck")));
            out.push(em("Head", Some("Neck"), At::Joint("head")));
            out.push(em("HeadTop_End", Some("Head"), At::Joint("head_top")));
            for (side, s) in [("Left", "l"), ("Right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(em(
                    &n("Shoulder"),
                    Some("Spine2"),
                    At::Between(j("shoulder"), "neck", CLAVICLE_TOWARDS_NECK),
                ));
                out.push(em(
                    &n("Arm"),
                    Some(&n("Shoulder")),
                    At::Joint(j("shoulder")),
                ));
                out.push(em(&n("ForeArm"), Some(&n("Arm")), At::Joint(j("elbow"))));
                out.push(em(&n("Hand"), Some(&n("ForeArm")), At::Joint(j("wrist"))));
                out.push(em(
                    &n("HandMiddle4"),
                    Some(&n("Hand")),
                    At::Joint(j("hand_tip")),
                ));
            }
            for (side, s) in [("Left", "l"), ("Right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(em(&n("UpLeg"), Some("Hips"), At::Joint(j("hip"))));
                out.push(em(&n("Leg"), Some(&n("UpLeg")), At::Joint(j("knee"))));
                out.push(em(&n("Foot"), Some(&n("Leg")), At::Joint(j("ankle"))));
                out.push(em(&n("Toe_End"), Some(&n("Foot")), At::Joint(j("toe_tip"))));
            }
        }
        BoneNames::Vrm => {
            out.push(e("hips", None, At::Joint("pelvis")));
            out.push(e("spine", Some("hips"), At::Joint("spine")));
            out.push(e("chest", Some("spine"), At::Joint("chest")));
            out.push(e("neck", Some("chest"), At::Joint("neck")));
            out.push(e("head", Some("neck"), At::Joint("head")));
            out.push(e("headEnd", Some("head"), At::Joint("head_top")));
            for (side, s) in [("left", "l"), ("right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(e(
                    &n("Shoulder"),
                    Some("chest"),
                    At::Between(j("shoulder"), "neck", CLAVICLE_TOWARDS_NECK),
                ));
                out.push(e(
                    &n("UpperArm"),
                    Some(&n("Shoulder")),
                    At::Joint(j("shoulder")),
                ));
                out.push(e(
                    &n("LowerArm"),
                    Some(&n("UpperArm")),
                    At::Joint(j("elbow")),
                ));
                out.push(e(&n("Hand"), Some(&n("LowerArm")), At::Joint(j("wrist"))));
                out.push(e(&n("HandEnd"), Some(&n("Hand")), At::Joint(j("hand_tip"))));
            }
            for (side, s) in [("left", "l"), ("right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(e(&n("UpperLeg"), Some("hips"), At::Joint(j("hip"))));
                out.push(e(
                    &n("LowerLeg"),
                    Some(&n("UpperLeg")),
                    At::Joint(j("knee")),
                ));
                out.push(e(&n("Foot"), Some(&n("LowerLeg")), At::Joint(j("ankle"))));
                out.push(e(&n("FootEnd"), Some(&n("Foot")), At::Joint(j("toe_tip"))));
            }
        }
    }
    out
}

/// The `&'static` canonical name equal to `name` (`pelvis` if there is none,
/// which the fixed tables above never ask for).
fn canonical_name(name: &str) -> &'static str {
    JOINT_NAMES
        .iter()
        .find(|n| **n == name)
        .copied()
        .unwrap_or("pelvis")
}

/// The rig to export for `skeleton` under a naming convention.
pub fn named_rig(skeleton: &Skeleton, names: BoneNames) -> Result<Rig, Error> {
    let mut positions = [Vec3::ZERO; 22];
    for (k, name) in JOINT_NAMES.iter().enumerate() {
        positions[k] = skeleton
            .joint(name)
            .ok_or_else(|| Error::BadOption(format!("the skeleton has no joint '{name}'")))?;
    }
    Ok(rig_from_positions(&positions, names))
}

/// The rig to export for canonical joint positions ([`JOINT_NAMES`] order).
pub fn rig_from_positions(positions: &[Vec3; 22], names: BoneNames) -> Rig {
    let at = |a: At| match a {
        At::Joint(n) => joint_index(n).map_or(Vec3::ZERO, |k| positions[k]),
        At::Between(a, b, t) => {
            let pa = joint_index(a).map_or(Vec3::ZERO, |k| positions[k]);
            let pb = joint_index(b).map_or(Vec3::ZERO, |k| positions[k]);
            pa.lerp(pb, t)
        }
    };
    let entries = humanoid_entries(names);
    let mut rig = Rig::default();
    for (name, parent, place) in &entries {
        let parent = parent
            .as_ref()
            .and_then(|p| rig.joints.iter().position(|j| &j.name == p));
        rig.joints.push(RigJoint {
            name: name.clone(),
            parent,
            position: at(*place),
        });
    }
    rig
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_convention_names_every_joint_once() {
        let joints = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05).joints;
        for names in BoneNames::ALL {
            let rig = rig_from_positions(&joints, names);
            rig.validate().unwrap();
            let mut seen: Vec<&str> = rig.joints.iter().map(|j| j.name.as_str()).collect();
            seen.sort_unstable();
            seen.dedup();
            assert_eq!(seen.len(), rig.joints.len(), "{names:?}");
        }
        let vrm = rig_from_positions(&joints, BoneNames::Vrm);
        for required in [
            "hips",
            "spine",
            "head",
            "leftUpperArm",
            "leftLowerArm",
            "leftHand",
            "rightUpperArm",
            "rightLowerArm",
            "rightHand",
            "leftUpperLeg",
            "leftLowerLeg",
            "leftFoot",
            "rightUpperLeg",
            "rightLowerLeg",
            "rightFoot",
            "chest",
            "neck",
        ] {
            assert!(vrm.index(required).is_some(), "{required}");
        }
        let mixamo = rig_from_positions(&joints, BoneNames::Mixamo);
        let arm = mixamo.index("mixamorig:LeftArm").unwrap();
        let shoulder = mixamo.index("mixamorig:LeftShoulder").unwrap();
        assert_eq!(mixamo.joints[arm].parent, Some(shoulder));
        assert_eq!(mixamo.joints.len(), 25);
    }
}
