//! The named humanoid skeleton: the 22 canonical joints of the bench protocol,
//! their parents, and the skeleton file format.
//!
//! The joints are placed by [`assemble`] (from the limbs and the torso's
//! centreline), checked against a human's proportions
//! ([`proportion_warnings`], [`implausible`]), and rated: how sure the tool
//! is of each joint and of the whole ([`confidence`]).

mod assemble;
pub mod confidence;
mod proportions;

pub use assemble::{assemble, Assembled, BodyParts};
pub use proportions::{disproportion, implausible, proportion_warnings};

use crate::input::{in_input_frame, in_mesh_frame};
use glam::{DVec3, Vec3};
use serde::Serialize;
use std::collections::BTreeMap;

/// The canonical joints, parents before children. `parent` of each is in [`JOINT_PARENTS`].
pub const JOINT_NAMES: [&str; 22] = [
    "pelvis",
    "spine",
    "chest",
    "neck",
    "head",
    "head_top",
    "shoulder_l",
    "elbow_l",
    "wrist_l",
    "hand_tip_l",
    "shoulder_r",
    "elbow_r",
    "wrist_r",
    "hand_tip_r",
    "hip_l",
    "knee_l",
    "ankle_l",
    "toe_tip_l",
    "hip_r",
    "knee_r",
    "ankle_r",
    "toe_tip_r",
];

/// Parent of each entry of [`JOINT_NAMES`] (same order).
pub const JOINT_PARENTS: [Option<&str>; 22] = [
    None,
    Some("pelvis"),
    Some("spine"),
    Some("chest"),
    Some("neck"),
    Some("head"),
    Some("chest"),
    Some("shoulder_l"),
    Some("elbow_l"),
    Some("wrist_l"),
    Some("chest"),
    Some("shoulder_r"),
    Some("elbow_r"),
    Some("wrist_r"),
    Some("pelvis"),
    Some("hip_l"),
    Some("knee_l"),
    Some("ankle_l"),
    Some("pelvis"),
    Some("hip_r"),
    Some("knee_r"),
    Some("ankle_r"),
];

/// The distal and proximal joint of the limb named `limb` (`arm_l`, ...):
/// `["wrist_l", "elbow_l"]`, or an ankle and a knee for a leg.
pub fn limb_joint_names(limb: &str) -> [String; 2] {
    let side = &limb[limb.len() - 1..];
    let (distal, proximal) = if limb.starts_with("arm") {
        ("wrist", "elbow")
    } else {
        ("ankle", "knee")
    };
    [format!("{distal}_{side}"), format!("{proximal}_{side}")]
}

/// Index of a canonical joint in [`JOINT_NAMES`].
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name)
}

/// One joint of the output skeleton.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    pub name: &'static str,
    pub parent: Option<&'static str>,
    /// In the input's frame and units, in double precision (a mesh far from
    /// its origin is rigged re-centred and moved back here).
    pub position: [f64; 3],
}

/// The five extremities found on the surface, in the frame of the mesh the
/// stages see (re-centred on [`crate::input::LoadedMesh::origin`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Features {
    pub head: [f32; 3],
    pub hand_l: [f32; 3],
    pub hand_r: [f32; 3],
    pub foot_l: [f32; 3],
    pub foot_r: [f32; 3],
}

/// The five extremities in the input's frame, as the skeleton file has them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Extremities {
    pub head: [f64; 3],
    pub hand_l: [f64; 3],
    pub hand_r: [f64; 3],
    pub foot_l: [f64; 3],
    pub foot_r: [f64; 3],
}

impl Extremities {
    fn of(f: &Features, origin: DVec3) -> Extremities {
        let at = |p: [f32; 3]| in_input_frame(Vec3::from_array(p), origin);
        Extremities {
            head: at(f.head),
            hand_l: at(f.hand_l),
            hand_r: at(f.hand_r),
            foot_l: at(f.foot_l),
            foot_r: at(f.foot_r),
        }
    }
}

/// The skeleton file of the bench protocol (`format: isorig-skeleton`,
/// version 2: version 1 and `confidence`).
#[derive(Debug, Clone, Serialize)]
pub struct Skeleton {
    pub format: &'static str,
    pub version: u32,
    pub units: &'static str,
    pub joints: Vec<Joint>,
    pub features: Extremities,
    /// How sure the tool is of the skeleton and of each joint (see [`confidence`]).
    pub confidence: confidence::Confidence,
    /// Things that went less than well but did not stop the extraction.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    pub timings_ms: BTreeMap<String, f64>,
}

impl Skeleton {
    /// Build from joint positions in [`JOINT_NAMES`] order.
    pub fn from_positions(positions: &[Vec3; 22], features: Features) -> Skeleton {
        Skeleton::from_positions_at(positions, features, DVec3::ZERO)
    }

    /// Build from joint positions and extremities in the frame of a mesh
    /// re-centred on `origin`: the skeleton holds them in the input's frame.
    pub fn from_positions_at(
        positions: &[Vec3; 22],
        features: Features,
        origin: DVec3,
    ) -> Skeleton {
        let joints = JOINT_NAMES
            .iter()
            .zip(JOINT_PARENTS.iter())
            .zip(positions.iter())
            .map(|((name, parent), p)| Joint {
                name,
                parent: *parent,
                position: in_input_frame(*p, origin),
            })
            .collect();
        Skeleton {
            format: "isorig-skeleton",
            version: 2,
            units: "same as the input",
            joints,
            features: Extremities::of(&features, origin),
            confidence: confidence::assess(&confidence::Evidence::of_joints(*positions)).confidence,
            warnings: Vec::new(),
            timings_ms: BTreeMap::new(),
        }
    }

    /// A joint's position in the input's frame, rounded to single precision.
    pub fn joint(&self, name: &str) -> Option<Vec3> {
        self.joint_at(name, DVec3::ZERO)
    }

    /// A joint's position in the input's frame, in double precision.
    pub fn joint_f64(&self, name: &str) -> Option<DVec3> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| DVec3::from_array(j.position))
    }

    /// A joint's position in the frame of a mesh re-centred on `origin`.
    pub fn joint_at(&self, name: &str, origin: DVec3) -> Option<Vec3> {
        self.joint_f64(name).map(|p| in_mesh_frame(p, origin))
    }

    pub fn to_json(&self) -> String {
        // Serialising plain numbers and strings cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parent_comes_before_its_child() {
        for (i, parent) in JOINT_PARENTS.iter().enumerate() {
            if let Some(p) = parent {
                let pi = joint_index(p).unwrap();
                assert!(pi < i, "{} before {}", p, JOINT_NAMES[i]);
            }
        }
        assert_eq!(JOINT_PARENTS.iter().filter(|p| p.is_none()).count(), 1);
    }
}
