//! The named humanoid skeleton: the 22 canonical joints of the bench protocol,
//! their parents, and the skeleton file format.
//!
//! The joints are placed by [`assemble`] (from the limbs and the torso's
//! centreline), checked against a human's proportions
//! ([`proportion_warnings`], [`implausible`]), and rated: how sure the tool
//! is of each joint and of the whole ([`confidence`]).

mod assemble;
pub mod confidence;
pub mod face;
mod proportions;

pub use assemble::{assemble, Assembled, BodyParts, SidesDoubt};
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

/// The index of a joint's twin on the other side (`elbow_l` and `elbow_r`);
/// None for a joint of the middle.
pub fn twin_of(index: usize) -> Option<usize> {
    let name = JOINT_NAMES.get(index)?;
    let (stem, other) = match (name.strip_suffix("_l"), name.strip_suffix("_r")) {
        (Some(stem), _) => (stem, "r"),
        (_, Some(stem)) => (stem, "l"),
        _ => return None,
    };
    joint_index(&format!("{stem}_{other}"))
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

/// `text` with the words left and right exchanged, whole words, a capital
/// kept; both named together ("left and right may be swapped") name no side
/// and stay. As the page's `swapSideWords` (`web/lib/sides.js`).
fn swap_side_words(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while !rest.is_empty() {
        let word_len = rest
            .find(|c: char| !c.is_alphanumeric() && c != '_')
            .unwrap_or(rest.len());
        if word_len == 0 {
            let c = rest.chars().next().unwrap_or(' ');
            out.push(c);
            rest = &rest[c.len_utf8()..];
            continue;
        }
        let (word, after) = rest.split_at(word_len);
        let pair = ["left and right", "right and left"]
            .into_iter()
            .find(|p| rest.starts_with(p) && !rest[p.len()..].starts_with(char::is_alphanumeric));
        if let Some(pair) = pair {
            out.push_str(pair);
            rest = &rest[pair.len()..];
            continue;
        }
        out.push_str(match word {
            "left" => "right",
            "right" => "left",
            "Left" => "Right",
            "Right" => "Left",
            other => other,
        });
        rest = after;
    }
    out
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
    /// Left and right were swapped as asked ([`Skeleton::swap_sides`]); the
    /// page's "Swap left and right" writes the same field.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub sides_swapped: bool,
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
            sides_swapped: false,
        }
    }

    /// Left and right the other way round, for a figure whose sides came
    /// out wrong (the doubt "its left and right may be swapped"): every `_l`
    /// joint takes its `_r` twin's place and confidence, the hands and feet
    /// among the extremities change sides, and the warnings name the sides
    /// the joints now have. Twice is as never.
    pub fn swap_sides(&mut self) {
        // The joints and their confidences are in JOINT_NAMES order.
        for i in 0..JOINT_NAMES.len() {
            let Some(twin) = twin_of(i).filter(|&t| t > i) else {
                continue;
            };
            let position = self.joints[i].position;
            self.joints[i].position = self.joints[twin].position;
            self.joints[twin].position = position;
            self.confidence.joints.swap(i, twin);
        }
        let f = &mut self.features;
        std::mem::swap(&mut f.hand_l, &mut f.hand_r);
        std::mem::swap(&mut f.foot_l, &mut f.foot_r);
        for warning in &mut self.warnings {
            *warning = swap_side_words(warning);
        }
        self.sides_swapped = !self.sides_swapped;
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
    fn swapping_the_sides_exchanges_every_twin_and_twice_is_as_never() {
        // Each joint at its index along x, so every one is told apart.
        let positions: [Vec3; 22] = std::array::from_fn(|i| Vec3::new(i as f32, 0.0, 0.0));
        let features = Features {
            head: [0.0; 3],
            hand_l: [1.0, 0.0, 0.0],
            hand_r: [-1.0, 0.0, 0.0],
            foot_l: [2.0, 0.0, 0.0],
            foot_r: [-2.0, 0.0, 0.0],
        };
        let mut skeleton = Skeleton::from_positions(&positions, features);
        skeleton.confidence.joints = std::array::from_fn(|i| i as f32 / 22.0);
        skeleton.warnings = vec![
            "the left knee was placed by proportion".to_string(),
            "its left and right may be swapped".to_string(),
        ];
        let before = skeleton.clone();
        skeleton.swap_sides();
        let at = |s: &Skeleton, name: &str| s.joint(name).unwrap();
        let confidence = |s: &Skeleton, name: &str| s.confidence.joints[joint_index(name).unwrap()];
        for (l, r) in [
            ("elbow_l", "elbow_r"),
            ("hip_l", "hip_r"),
            ("hand_tip_l", "hand_tip_r"),
        ] {
            assert_eq!(at(&skeleton, l), at(&before, r), "{l}");
            assert_eq!(at(&skeleton, r), at(&before, l), "{r}");
            assert_eq!(confidence(&skeleton, l), confidence(&before, r), "{l}");
        }
        for middle in ["pelvis", "neck", "head_top"] {
            assert_eq!(at(&skeleton, middle), at(&before, middle), "{middle}");
        }
        assert_eq!(skeleton.features.hand_l, before.features.hand_r);
        assert_eq!(skeleton.features.foot_r, before.features.foot_l);
        assert_eq!(
            skeleton.warnings[0],
            "the right knee was placed by proportion"
        );
        assert_eq!(skeleton.warnings[1], "its left and right may be swapped");
        assert!(skeleton.sides_swapped);
        skeleton.swap_sides();
        assert!(!skeleton.sides_swapped);
        for name in JOINT_NAMES {
            assert_eq!(at(&skeleton, name), at(&before, name), "{name}");
        }
        assert_eq!(skeleton.warnings, before.warnings);
    }

    #[test]
    fn each_sided_joint_has_its_twin_and_a_middle_one_none() {
        let twin = |name: &str| twin_of(joint_index(name).unwrap()).map(|t| JOINT_NAMES[t]);
        assert_eq!(twin("elbow_l"), Some("elbow_r"));
        assert_eq!(twin("toe_tip_r"), Some("toe_tip_l"));
        assert_eq!(twin("pelvis"), None);
        assert_eq!(twin("head_top"), None);
        // Eight pairs: shoulders, elbows, wrists, hand tips, hips, knees, ankles, toe tips.
        assert_eq!(
            (0..JOINT_NAMES.len())
                .filter(|&i| twin_of(i).is_some())
                .count(),
            16
        );
    }

    #[test]
    fn side_words_are_exchanged_whole_and_a_pair_stays() {
        assert_eq!(
            swap_side_words("Left knee bent; the right foot is lifted, leftover"),
            "Right knee bent; the left foot is lifted, leftover"
        );
        assert_eq!(
            swap_side_words("right and left; the left foot (left)"),
            "right and left; the right foot (right)"
        );
        assert_eq!(swap_side_words("rightly left"), "rightly right");
    }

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
