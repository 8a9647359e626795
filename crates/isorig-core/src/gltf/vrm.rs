//! VRM 1.0: the `VRMC_vrm` extension (spec version 1.0: meta, the humanoid
//! bone table) and the placement VRM asks of the rest pose: metres, +Y up,
//! facing +Z with the character's left on +X, feet on y = 0, the hips above
//! the origin.
//!
//! The rest pose is brought to VRM's T-pose through the skin after the
//! placement ([`super::tpose`]).

use crate::skeleton::joint_index;
use crate::skin::Rig;
use glam::{Mat3, Mat4, Quat, Vec3};
use serde_json::{json, Map, Value};

/// The `meta` of a VRM 1.0 file: who made it and what others may do with it.
/// The defaults are the most restrictive VRM licence terms, with the
/// project as the author, for the user to change.
#[derive(Debug, Clone, PartialEq)]
pub struct VrmMeta {
    pub name: String,
    pub version: String,
    pub authors: Vec<String>,
    pub copyright: String,
    pub contact: String,
    pub license_url: String,
    /// `onlyAuthor`, `onlySeparatelyLicensedPerson` or `everyone`.
    pub avatar_permission: String,
    /// `personalNonProfit`, `personalProfit` or `corporation`.
    pub commercial_usage: String,
    /// `required` or `unnecessary`.
    pub credit_notation: String,
    pub allow_redistribution: bool,
    /// `prohibited`, `allowModification` or `allowModificationRedistribution`.
    pub modification: String,
}

impl Default for VrmMeta {
    fn default() -> Self {
        VrmMeta {
            name: "avatar".into(),
            version: "1.0".into(),
            authors: vec!["unknown (rigged by isorig)".into()],
            copyright: String::new(),
            contact: String::new(),
            license_url: "https://vrm.dev/licenses/1.0/".into(),
            avatar_permission: "onlyAuthor".into(),
            commercial_usage: "personalNonProfit".into(),
            credit_notation: "required".into(),
            allow_redistribution: false,
            modification: "prohibited".into(),
        }
    }
}

/// The VRM 1.0 human bones among our joint names (the tips `headEnd`,
/// `leftHandEnd`, … are not human bones).
const HUMAN_BONES: [&str; 23] = [
    "hips",
    "spine",
    "chest",
    "upperChest",
    "neck",
    "head",
    "leftShoulder",
    "leftUpperArm",
    "leftLowerArm",
    "leftHand",
    "rightShoulder",
    "rightUpperArm",
    "rightLowerArm",
    "rightHand",
    "leftUpperLeg",
    "leftLowerLeg",
    "leftFoot",
    "leftToes",
    "rightUpperLeg",
    "rightLowerLeg",
    "rightFoot",
    "rightToes",
    "jaw",
];

/// The `VRMC_vrm` extension object for `rig` (VRM names), its joint `k`
/// being node `k + 1`.
pub fn vrmc_vrm(rig: &Rig, meta: &VrmMeta) -> Value {
    let mut bones = Map::new();
    for (k, j) in rig.joints.iter().enumerate() {
        if HUMAN_BONES.contains(&j.name.as_str()) {
            bones.insert(j.name.clone(), json!({ "node": k + 1 }));
        }
    }
    json!({
        "specVersion": "1.0",
        "meta": {
            "name": meta.name,
            "version": meta.version,
            "authors": meta.authors,
            "copyrightInformation": meta.copyright,
            "contactInformation": meta.contact,
            "licenseUrl": meta.license_url,
            "avatarPermission": meta.avatar_permission,
            "allowExcessivelyViolentUsage": false,
            "allowExcessivelySexualUsage": false,
            "commercialUsage": meta.commercial_usage,
            "allowPoliticalOrReligiousUsage": false,
            "allowAntisocialOrHateUsage": false,
            "creditNotation": meta.credit_notation,
            "allowRedistribution": meta.allow_redistribution,
            "modification": meta.modification,
        },
        "humanoid": { "humanBones": bones },
    })
}

/// A body axis within this angle (degrees) of a coordinate axis is taken
/// as that axis: models are nearly always built axis-aligned, and the axes
/// estimated from extracted joints lean by 1–4° on the bench's upright
/// characters.
pub const SNAP_WITHIN_DEG: f32 = 20.0;

/// Heights (in the input's units) from which a unit is guessed: a human
/// between 0.5 and 2.5 m tall, in metres, centimetres, millimetres or inches.
const UNITS: [(f32, &str); 4] = [
    (1.0, "metres"),
    (0.01, "centimetres"),
    (0.001, "millimetres"),
    (0.0254, "inches"),
];
const HUMAN_HEIGHT_M: (f32, f32) = (0.5, 2.5);
/// The height given to a character whose unit cannot be guessed.
const DEFAULT_HEIGHT_M: f32 = 1.7;

/// Where VRM wants the character: the similarity that takes the input's
/// frame and units to metres, +Y up, facing +Z, feet on y = 0, and a note
/// saying what was assumed.
#[derive(Debug, Clone)]
pub struct Placement {
    pub transform: Mat4,
    pub rotation: Quat,
    pub scale: f32,
    pub note: String,
}

/// The placement for canonical `joints` and the mesh's `positions`.
pub fn placement(joints: &[Vec3; 22], positions: &[Vec3]) -> Placement {
    let at = |n: &str| joint_index(n).map_or(Vec3::ZERO, |k| joints[k]);
    let left = ((at("shoulder_l") - at("shoulder_r")) + (at("hip_l") - at("hip_r")))
        .try_normalize()
        .unwrap_or(Vec3::X);
    let rise = at("head") - at("pelvis");
    let up = (rise - left * rise.dot(left))
        .try_normalize()
        .unwrap_or(Vec3::Y);
    let (left, up) = snap(left, up);
    let forward = left.cross(up);
    // The rotation taking left, up, forward to +X, +Y, +Z.
    let rotation = Quat::from_mat3(&Mat3::from_cols(left, up, forward).transpose()).normalize();
    let heights: Vec<f32> = positions.iter().map(|p| p.dot(up)).collect();
    let lo = heights.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = heights.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let height = (hi - lo).max(f32::MIN_POSITIVE);
    let (scale, note) = match UNITS.iter().find(|(f, _)| {
        let h = height * f;
        (HUMAN_HEIGHT_M.0..=HUMAN_HEIGHT_M.1).contains(&h)
    }) {
        Some((f, unit)) => (*f, format!("taken as {unit}: {:.2} m tall", height * f)),
        None => (
            DEFAULT_HEIGHT_M / height,
            format!("{height} units tall, in no usual unit: scaled to {DEFAULT_HEIGHT_M} m"),
        ),
    };
    let pelvis = rotation * at("pelvis") * scale;
    let offset = Vec3::new(-pelvis.x, -lo * scale, -pelvis.z);
    let transform = Mat4::from_translation(offset)
        * Mat4::from_scale(Vec3::splat(scale))
        * Mat4::from_quat(rotation);
    Placement {
        transform,
        rotation,
        scale,
        note,
    }
}

/// `left` and `up` snapped to signed coordinate axes when both are within
/// [`SNAP_WITHIN_DEG`] of one.
fn snap(left: Vec3, up: Vec3) -> (Vec3, Vec3) {
    let nearest = |v: Vec3| {
        let a = v.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            Vec3::X * v.x.signum()
        } else if a.y >= a.z {
            Vec3::Y * v.y.signum()
        } else {
            Vec3::Z * v.z.signum()
        };
        (axis, v.angle_between(axis).to_degrees())
    };
    let ((l, la), (u, ua)) = (nearest(left), nearest(up));
    if la < SNAP_WITHIN_DEG && ua < SNAP_WITHIN_DEG && l.dot(u) == 0.0 {
        (l, u)
    } else {
        (left, (up - left * up.dot(left)).normalize_or(up))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{self, Pose, PoseName};

    fn lowest(points: &[Vec3]) -> f32 {
        points.iter().map(|p| p.y).fold(f32::MAX, f32::min)
    }

    #[test]
    fn a_z_up_centimetre_character_is_placed_in_metres_facing_z() {
        let m = mannequin::build(&Pose::named(PoseName::A), 0.05);
        // Z up, facing -Y, in centimetres.
        let to_input = |p: Vec3| Vec3::new(p.x, -p.z, p.y) * 100.0 + Vec3::new(30.0, 40.0, 50.0);
        let joints = m.joints.map(to_input);
        let positions: Vec<Vec3> = m.mesh.positions.iter().map(|p| to_input(*p)).collect();
        let place = placement(&joints, &positions);
        assert!(place.note.contains("centimetres"), "{}", place.note);
        for (p, q) in m.mesh.positions.iter().zip(&positions).step_by(37) {
            let back = place.transform.transform_point3(*q);
            let pelvis = m.joints[0];
            let expected = *p - Vec3::new(pelvis.x, lowest(&m.mesh.positions), pelvis.z);
            assert!(back.distance(expected) < 1e-4, "{back} vs {expected}");
        }
    }

    #[test]
    fn a_character_in_no_unit_is_scaled_to_a_human_height() {
        let m = mannequin::build(&Pose::named(PoseName::T), 0.05);
        let joints = m.joints.map(|p| p * 0.095);
        let positions: Vec<Vec3> = m.mesh.positions.iter().map(|p| *p * 0.095).collect();
        let place = placement(&joints, &positions);
        let extent = m
            .mesh
            .positions
            .iter()
            .map(|p| p.y)
            .fold(f32::MIN, f32::max)
            - lowest(&m.mesh.positions);
        assert!((place.scale * 0.095 * extent - DEFAULT_HEIGHT_M).abs() < 1e-3);
        assert!(place.note.contains("no usual unit"), "{}", place.note);
    }
}
