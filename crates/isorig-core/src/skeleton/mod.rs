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

use glam::Vec3;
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

/// Index of a canonical joint in [`JOINT_NAMES`].
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name)
}

/// One joint of the output skeleton.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    pub name: &'static str,
    pub parent: Option<&'static str>,
    /// In the input's frame and units.
    pub position: [f32; 3],
}

/// The five extremities found on the surface, in the input's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Features {
    pub head: [f32; 3],
    pub hand_l: [f32; 3],
    pub hand_r: [f32; 3],
    pub foot_l: [f32; 3],
    pub foot_r: [f32; 3],
}

/// The skeleton file of the bench protocol (`format: isorig-skeleton`,
/// version 2: version 1 and `confidence`).
#[derive(Debug, Clone, Serialize)]
pub struct Skeleton {
    pub format: &'static str,
    pub version: u32,
    pub units: &'static str,
    pub joints: Vec<Joint>,
    pub features: Features,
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
        let joints = JOINT_NAMES
            .iter()
            .zip(JOINT_PARENTS.iter())
            .zip(positions.iter())
            .map(|((name, parent), p)| Joint {
                name,
                parent: *parent,
                position: p.to_array(),
            })
            .collect();
        Skeleton {
            format: "isorig-skeleton",
            version: 2,
            units: "same as the input",
            joints,
            features,
            confidence: confidence::assess(&confidence::Evidence::of_joints(*positions)).confidence,
            warnings: Vec::new(),
            timings_ms: BTreeMap::new(),
        }
    }

    pub fn joint(&self, name: &str) -> Option<Vec3> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| Vec3::from_array(j.position))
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
