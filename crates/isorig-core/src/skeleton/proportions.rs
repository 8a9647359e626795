//! Whether a skeleton has a human's proportions: arms and trunk in their
//! measured ratios to the legs. (Left and right limbs alike is the
//! plausibility model's to judge: `Cue::ArmsDiffer` and `Cue::LegsDiffer`
//! in [`super::confidence`].)

use super::joint_index;
use crate::error::Refusal;
use glam::Vec3;

/// The arms (shoulder to wrist) are 0.54–0.69 as long as the legs (hip to
/// ankle) in the artists' rigs of the bench (skeletons found by isorig that
/// are right come out at 0.41–0.68). A skeleton far outside that is likely
/// wrong somewhere the checks on the extremities cannot see (armour taken
/// for a hand, hands that cross or rest on the body and end short). Lengths
/// are summed over the bones, so they do not change with the pose.
struct Proportions {
    arms_to_legs: f32,
    /// The trunk (pelvis to neck, through the spine and chest) over a leg.
    trunk_to_legs: f32,
}

impl Proportions {
    fn of(joints: &[Vec3; 22]) -> Proportions {
        // A name that is not a joint's gives NaN, which no skeleton passes.
        let at = |name: &str| joint_index(name).map_or(Vec3::NAN, |i| joints[i]);
        let chain = |names: [&str; 3]| {
            at(names[0]).distance(at(names[1])) + at(names[1]).distance(at(names[2]))
        };
        let arms = [
            chain(["shoulder_l", "elbow_l", "wrist_l"]),
            chain(["shoulder_r", "elbow_r", "wrist_r"]),
        ];
        let legs = [
            chain(["hip_l", "knee_l", "ankle_l"]),
            chain(["hip_r", "knee_r", "ankle_r"]),
        ];
        let trunk = chain(["pelvis", "spine", "chest"]) + at("chest").distance(at("neck"));
        // Not `max`, which would turn legs of no number into the smallest length.
        let over_legs = |x: f32| {
            let legs = legs[0] + legs[1];
            if legs > 0.0 {
                x / legs
            } else {
                f32::NAN
            }
        };
        Proportions {
            arms_to_legs: over_legs(arms[0] + arms[1]),
            trunk_to_legs: 2.0 * over_legs(trunk),
        }
    }

    /// How far outside a human's proportions, 0 inside them; infinite for
    /// lengths that are not numbers.
    fn excess(&self) -> f32 {
        if !self.arms_to_legs.is_finite() {
            return f32::INFINITY;
        }
        (ARMS_TO_LEGS.0 - self.arms_to_legs).max(0.0)
            + (self.arms_to_legs - ARMS_TO_LEGS.1).max(0.0)
    }
}

/// The arms' length (shoulder to wrist, both) over the legs' (hip to ankle);
/// NaN where the legs have no length.
pub fn arms_to_legs(joints: &[Vec3; 22]) -> f32 {
    Proportions::of(joints).arms_to_legs
}

/// How far a skeleton's limbs are from a human's proportions (see
/// [`proportion_warnings`]): 0 when they are within them, more the farther out.
pub fn disproportion(joints: &[Vec3; 22]) -> f32 {
    Proportions::of(joints).excess()
}

/// Why a skeleton cannot be a human's, if it cannot: a trunk far too short
/// for its legs, which no pose changes, means the extremities are named
/// wrong (arms lying against the body along their length hide the hands, and
/// a hand is taken for the head).
pub fn implausible(joints: &[Vec3; 22]) -> Option<Refusal> {
    let p = Proportions::of(joints);
    (p.trunk_to_legs < TRUNK_TO_LEGS).then_some(Refusal::TrunkTooShort(p.trunk_to_legs))
}

/// See [`implausible`]: the shortest trunk (pelvis to neck) for a leg (hip
/// to ankle). Skeletons that are right come out at 0.43-0.94 on the bench
/// and 0.53-0.69 on the mannequin bench; the mannequin in pieces with its
/// arms lowered 48° onto its sides, a hand named the head, at 0.27.
const TRUNK_TO_LEGS: f32 = 0.3;

/// What is said when a skeleton's limbs are far from a human's proportions,
/// so the user is told to look.
pub fn proportion_warnings(joints: &[Vec3; 22]) -> Vec<String> {
    let p = Proportions::of(joints);
    let mut warnings = Vec::new();
    if p.arms_to_legs < ARMS_TO_LEGS.0 {
        warnings.push(format!(
            "the arms come out {:.0} % as long as the legs (a human's are 55-70 %): the hands may be joined or resting on the body and found short of their ends; check the hands",
            100.0 * p.arms_to_legs
        ));
    } else if p.arms_to_legs > ARMS_TO_LEGS.1 {
        warnings.push(format!(
            "the arms come out {:.0} % as long as the legs (a human's are 55-70 %): check the hands and feet",
            100.0 * p.arms_to_legs
        ));
    }
    warnings
}

/// See [`proportion_warnings`]: the arms' length over the legs' outside which
/// a warning is given. The artists' rigs of the bench are at 0.54-0.69, the
/// skeletons isorig finds right on it at 0.41-0.68.
pub const ARMS_TO_LEGS: (f32, f32) = (0.35, 1.0);

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing figure 1.8 tall (y up, x to its left), arms hanging: arms
    /// 0.55 long from shoulder to wrist, legs 0.85 from hip to ankle.
    fn standing() -> [Vec3; 22] {
        let mut joints = [Vec3::ZERO; 22];
        for (side, x) in [("l", 1.0f32), ("r", -1.0)] {
            let at = [
                ("shoulder", 0.18, 1.45),
                ("elbow", 0.2, 1.15),
                ("wrist", 0.21, 0.9),
                ("hip", 0.1, 0.95),
                ("knee", 0.1, 0.52),
                ("ankle", 0.1, 0.1),
            ];
            for (name, out, height) in at {
                let i = joint_index(&format!("{name}_{side}")).unwrap();
                joints[i] = Vec3::new(x * out, height, 0.0);
            }
        }
        joints
    }

    fn set(joints: &mut [Vec3; 22], name: &str, p: Vec3) {
        joints[joint_index(name).unwrap()] = p;
    }

    #[test]
    fn a_well_proportioned_figure_gets_no_warning_in_any_pose_or_size() {
        assert!(proportion_warnings(&standing()).is_empty());
        // The left elbow bent 90 degrees, the right arm raised: the same bones.
        let mut posed = standing();
        let elbow = Vec3::new(0.2, 1.15, 0.0);
        set(&mut posed, "wrist_l", elbow + Vec3::new(0.0, 0.0, 0.25));
        set(&mut posed, "elbow_r", Vec3::new(-0.18, 1.75, 0.0));
        set(&mut posed, "wrist_r", Vec3::new(-0.18, 2.0, 0.0));
        let turned = glam::Quat::from_rotation_z(1.0);
        let far = posed.map(|p| turned * p * 40.0 + Vec3::splat(7.0));
        assert!(proportion_warnings(&posed).is_empty());
        assert!(proportion_warnings(&far).is_empty());
    }

    #[test]
    fn arms_too_short_for_the_legs_are_told() {
        // Hands crossed over the head, both found where the forearms cross.
        let mut joints = standing();
        for (side, x) in [("l", 1.0f32), ("r", -1.0)] {
            set(
                &mut joints,
                &format!("elbow_{side}"),
                Vec3::new(x * 0.25, 1.55, 0.0),
            );
            set(
                &mut joints,
                &format!("wrist_{side}"),
                Vec3::new(x * 0.25, 1.6, 0.0),
            );
        }
        let warnings = proportion_warnings(&joints);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].starts_with("the arms come out 20 %"),
            "{warnings:?}"
        );
    }

    #[test]
    fn disproportion_grows_with_how_far_out_the_limbs_are() {
        assert_eq!(disproportion(&standing()), 0.0);
        let mut lost = standing();
        set(&mut lost, "knee_l", Vec3::NAN);
        assert_eq!(disproportion(&lost), f32::INFINITY);
        // Both arms `share` of their length, hanging: 0.55 each against legs
        // of 0.85, so at a share of 0.5 the arms come out 0.32 of the legs.
        let with_arms = |share: f32| {
            let mut joints = standing();
            for (side, x) in [("l", 1.0f32), ("r", -1.0)] {
                let elbow = Vec3::new(x * 0.18, 1.45 - 0.3 * share, 0.0);
                set(&mut joints, &format!("elbow_{side}"), elbow);
                set(
                    &mut joints,
                    &format!("wrist_{side}"),
                    elbow - Vec3::Y * 0.25 * share,
                );
            }
            disproportion(&joints)
        };
        assert_eq!(with_arms(1.0), 0.0);
        assert!(with_arms(0.5) > 0.0);
        assert!(with_arms(0.4) > with_arms(0.5));
        // One arm much shorter than the other is the plausibility model's to
        // judge (`Cue::ArmsDiffer`), not a disproportion.
        let mut one_short = standing();
        set(&mut one_short, "elbow_r", Vec3::new(-0.2, 1.35, 0.0));
        set(&mut one_short, "wrist_r", Vec3::new(-0.2, 1.25, 0.0));
        assert_eq!(disproportion(&one_short), 0.0);
        assert!(proportion_warnings(&one_short).is_empty());
    }

    #[test]
    fn a_trunk_far_too_short_for_the_legs_is_no_human() {
        let mut joints = standing();
        for (name, height) in [
            ("pelvis", 0.95),
            ("spine", 1.1),
            ("chest", 1.3),
            ("neck", 1.5),
        ] {
            set(&mut joints, name, Vec3::new(0.0, height, 0.0));
        }
        // Trunk 0.55, legs 0.85.
        assert_eq!(implausible(&joints), None);
        // Trunk 0.2: a hand taken for the head leaves the neck low.
        for (name, height) in [("spine", 1.0), ("chest", 1.05), ("neck", 1.15)] {
            set(&mut joints, name, Vec3::new(0.0, height, 0.0));
        }
        let why = implausible(&joints).expect("refused").to_string();
        assert!(why.starts_with("its trunk comes out 24 %"), "{why}");
    }
}
