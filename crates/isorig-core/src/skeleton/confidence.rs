//! How sure the tool is of each joint and of the skeleton as a whole, in
//! [0, 1], from evidence the pipeline already has, by one formula.
//!
//! **The skeleton.** Each [`Cue`] measures one thing every humanoid body
//! shows whatever its style: left and right limbs alike (in length, in the
//! length of their ends, in girth), each end what it is named (a hand
//! continues its forearm, a foot turns off its shin), the trunk's shape (the
//! shoulders not turned far against the hips, above the hips along the
//! trunk, the head on the trunk's line, the trunk neither far shorter nor far
//! longer than a leg, the head thicker than any limb). Each has a range that right skeletons and the
//! artists' rigs of the bench lie in, chibi, cartoon and robot figures
//! included (see [`CUES`]); inside it the cue raises no doubt. Past it by
//! `x`, on the cue's scale (a share for a difference, a half turn for an
//! angle, the logarithm for a ratio), it counts `z = x / TOLERANCE`, and
//!
//! ```text
//! skeleton = 2 ^ -(z1² + z2² + ...)
//! ```
//!
//! so a cue one tolerance past its range halves the confidence, and two
//! cues 0.7 of a tolerance past theirs do too: the doubts add like the
//! squared deviations of independent measurements. Every cue bears on the
//! whole skeleton: the head, hands and feet are named together, and where
//! two of them are taken for one another every joint moves.
//!
//! **A joint.** The skeleton's confidence times the share of joints placed
//! as it was that lie within 5 % of the height of their true place on
//! skeletons without doubt: [`SURFACE_MARKED`] for the limb joints and the
//! extremities, which the surface marks, [`TRUNK_PROPORTION`] for the trunk's
//! joints, shoulders and hips, placed by the trunk's proportions; and half
//! that (as likely wrong as right) for a limb joint placed by proportion
//! alone, its limb's centreline stopping short of it. The trunk's joints
//! are sure only as far as the figure has the proportions they were
//! measured on: its head's share of its length past [`HEAD_SHARE`] (a
//! chibi's, a cartoon's) lowers them as a cue past its range would. So are
//! the limb joints, whose rules' ranges were fitted on adults: arms past
//! [`ARMS_TO_LEGS`] of the legs (a chibi's stub legs) lower them
//! ([`limb_prior_fits`]).
//!
//! Not counted, measured: the working surface (on the mannequin benches 16
//! of 16 skeletons found on a proxy and 10 of 10 on a cut surface are right;
//! on the bench the 11 wrong ones on a proxy are chibi and robot figures the
//! cues doubt on any surface) and the search's margin over the runner-up (a
//! runner-up exists for 11 of 254 skeletons; where the best is of human
//! proportions its distance says nothing, a right one's at 0.004; where it
//! is not, the cues see it).

use super::proportions::{arms_to_legs, ARMS_TO_LEGS};
use super::{joint_index, limb_joint_names, twin_of, Assembled, SidesDoubt, JOINT_NAMES};
use crate::limbs::joints::Rule;
use crate::limbs::Limb;
use glam::Vec3;
use serde::Serialize;

/// Under this a joint or a skeleton is doubtful, and a doubtful skeleton says so.
pub const DOUBTFUL: f32 = 0.5;

/// How far past a cue's range (on its scale) halves the confidence. Right
/// skeletons new to a range pass its edge by little: between the widest
/// right skeleton of the bench and the mannequin benches and the 99th
/// percentile lie 0.01-0.12 on these scales (0.26 for the trunk's length,
/// a soldier bent double), so one 0.05 past keeps 0.84. Every wrong
/// skeleton of the bench has a cue 0.18-0.67 past (the chibis' feet, a
/// hand taken for one, differ by 0.59-0.92 where the range ends at 0.25).
pub const TOLERANCE: f32 = 0.1;

/// Of the limb joints and extremities of skeletons without doubt (bench and
/// mannequin benches, 228 skeletons), the share within 5 % of the height of
/// their true place: 0.985 and 0.97.
pub const SURFACE_MARKED: f32 = 0.98;

/// The same for the trunk's joints, shoulders and hips, placed by the
/// trunk's proportions (the riggers' spines differ most: 0.71 of them).
pub const TRUNK_PROPORTION: f32 = 0.91;

/// The share of the head (head top to neck) in the figure's head, trunk
/// and leg lengths, over which the trunk's proportions were measured: the
/// adults and scans of the bench come out at 0.11-0.21, every skeleton. The
/// big-headed characters, at 0.16-0.53 (most over 0.25), place their trunk
/// joints 5-13 % of the height off with proportions taken from adults, while
/// their limbs' joints, placed along each limb's own chain, stay near.
const HEAD_SHARE: (f32, f32) = (0.10, 0.22);

/// The head's girth over the thickest limb's (see [`Cue::HeadGirth`]): at
/// least 1.23 on the bench's right skeletons, every character and pose.
const HEAD_GIRTH_LOW: f32 = 1.1;

/// How far past [`HEAD_SHARE`] halves the trunk joints' confidence.
const HEAD_SHARE_TOLERANCE: f32 = 0.05;

/// How far the figure's proportions lie from those the trunk's joints are
/// placed by: 1 within [`HEAD_SHARE`], halved at each
/// [`HEAD_SHARE_TOLERANCE`] past it, squared as a cue's (see [`assess`]).
fn trunk_prior_fits(head_share: f32) -> f32 {
    let (low, high) = HEAD_SHARE;
    halved_per_tolerance(
        past(head_share, low, high, Scale::Share),
        HEAD_SHARE_TOLERANCE,
    )
}

/// The head's length (head top to neck) over the head's, the trunk's and a
/// leg's: the share the trunk's joints are placed by (see [`HEAD_SHARE`]).
fn head_share(joints: &[Vec3; 22]) -> f32 {
    let path = |names: &[&str]| path_length(joints, names);
    let head = path(&["head_top", "neck"]);
    let trunk = path(&["neck", "chest", "spine", "pelvis"]);
    let leg = 0.5 * (path(&["hip_l", "knee_l", "ankle_l"]) + path(&["hip_r", "knee_r", "ankle_r"]));
    head / (head + trunk + leg)
}

/// 1 at no distance `past` a range, halved at one `tolerance` past it,
/// squared as a cue's (see [`assess`]); 0 infinitely far.
fn halved_per_tolerance(past: f32, tolerance: f32) -> f32 {
    let z = past / tolerance;
    2f32.powf(-z * z)
}

/// How far past the arms' share of the legs' length that the skeleton's
/// warning allows ([`ARMS_TO_LEGS`], on the log scale) halves the limb
/// joints' confidence.
const ARMS_TO_LEGS_TOLERANCE: f32 = 0.2;

/// How far the figure's limbs lie from the proportions the limb joints'
/// rules were measured on: 1 while its arms are within [`ARMS_TO_LEGS`] of
/// its legs' length, halved at each [`ARMS_TO_LEGS_TOLERANCE`] past it (as
/// a ratio), squared as a cue's. The rules' ranges are shares of the body's
/// length, fitted on adults; measured on the skeletons of the bench and the
/// 100 varied mannequins, of the limb joints of figures whose arms come out
/// at least as long as their legs, 74 % lie more than 5 % of the height off,
/// against 1 % on the bench's adults (arms 0.40-0.65 of the legs) and 35 %
/// on the varied mannequins at 0.5-0.9. Arms under the range's low end
/// (hands found short of their ends) lower them alike; on the bench and
/// the varied mannequins that side changed no count.
fn limb_prior_fits(joints: &[Vec3; 22]) -> f32 {
    let (low, high) = ARMS_TO_LEGS;
    let past = past(arms_to_legs(joints), low, high, Scale::Ratio);
    halved_per_tolerance(past, ARMS_TO_LEGS_TOLERANCE)
}

/// The length of the path through the named joints, in order; NaN if one
/// is not a joint name.
fn path_length(joints: &[Vec3; 22], names: &[&str]) -> f32 {
    let at = |name: &str| joint_index(name).map_or(Vec3::NAN, |i| joints[i]);
    names.windows(2).map(|w| at(w[0]).distance(at(w[1]))).sum()
}

/// What the pipeline knows of a skeleton.
#[derive(Debug, Clone)]
pub struct Evidence {
    /// In [`JOINT_NAMES`] order.
    pub joints: [Vec3; 22],
    /// Which limb joints were placed by proportion alone: their limb's
    /// centreline does not reach their range.
    pub by_proportion: [bool; 22],
    /// The girth of each limb, `arm_l`, `arm_r`, `leg_l`, `leg_r`: the median
    /// perimeter of its centreline's sections; NaN where there are none.
    pub girths: [f32; 4],
    /// The head's girth (see [`Assembled::head_girth`]).
    pub head_girth: f32,
    /// Whether left and right may be swapped, and why (see
    /// [`Assembled::sides_doubt`]).
    pub sides_doubt: SidesDoubt,
}

impl Evidence {
    /// A skeleton known by its joints alone.
    pub fn of_joints(joints: [Vec3; 22]) -> Evidence {
        Evidence {
            joints,
            by_proportion: [false; 22],
            girths: [f32::NAN; 4],
            head_girth: f32::NAN,
            sides_doubt: SidesDoubt::None,
        }
    }

    /// The skeleton assembled from `limbs` (in the order of
    /// [`Assembled::limb_names`]).
    pub fn of(assembled: &Assembled, limbs: &[Limb]) -> Evidence {
        let mut evidence = Evidence::of_joints(assembled.joints);
        evidence.head_girth = assembled.head_girth;
        evidence.sides_doubt = assembled.sides_doubt;
        for (limb, name) in limbs.iter().zip(assembled.limb_names) {
            let Some(k) = LIMBS.iter().position(|n| *n == name) else {
                continue;
            };
            evidence.girths[k] = median_perimeter(limb);
            let [distal, proximal] = limb_joint_names(name);
            for (choice, joint) in [(&limb.distal, distal), (&limb.proximal, proximal)] {
                // A joint at the cut where a hand rests on the body has its
                // own evidence: the cut.
                if choice.section.is_none() && choice.rule != Rule::AtCut {
                    if let Some(i) = joint_index(&joint) {
                        evidence.by_proportion[i] = true;
                    }
                }
            }
        }
        evidence
    }
}

const LIMBS: [&str; 4] = ["arm_l", "arm_r", "leg_l", "leg_r"];

fn median_perimeter(limb: &Limb) -> f32 {
    let mut perimeters: Vec<f32> = limb
        .centreline
        .sections
        .iter()
        .map(|s| s.perimeter)
        .filter(|p| p.is_finite())
        .collect();
    perimeters.sort_by(f32::total_cmp);
    perimeters
        .get(perimeters.len() / 2)
        .copied()
        .unwrap_or(f32::NAN)
}

/// One side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    fn suffix(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }

    fn word(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// One thing a humanoid skeleton is checked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cue {
    /// The two arms' lengths (shoulder to wrist), as a share of the longer.
    ArmsDiffer,
    /// The two hands' lengths (wrist to tip).
    HandsDiffer,
    /// The two arms' girths.
    ArmGirthsDiffer,
    /// The two legs' lengths (hip to ankle).
    LegsDiffer,
    /// The two feet's lengths (ankle to toe tip).
    FeetDiffer,
    LegGirthsDiffer,
    /// The angle at a wrist, between the forearm and the hand (degrees).
    Wrist(Side),
    /// The angle at an ankle, between the shin and the foot.
    Ankle(Side),
    /// The angle between the line through the shoulders and the one through the hips.
    Twist,
    /// The angle between the trunk (pelvis to neck) and the line from the
    /// hips' middle to the shoulders' middle: arms and legs leave the trunk
    /// one above the other.
    RootsOffTrunk,
    /// The angle between the trunk and the neck-to-head-top line.
    HeadOffTrunk,
    /// The trunk's length (pelvis to neck through the spine and chest) over a leg's.
    TrunkToLeg,
    /// The head's girth over the thickest limb's (the median perimeter of
    /// each): a head is thicker than an arm or a leg, a hand or a foot
    /// taken for it is not.
    HeadGirth,
}

/// How a cue's distance past its range is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scale {
    Share,
    /// Degrees, counted in half turns.
    Angle,
    /// Counted by its logarithm: twice as long is as far as half as long.
    Ratio,
}

/// A cue's range: where right skeletons and the artists' rigs lie.
struct Range {
    cue: Cue,
    low: f32,
    high: f32,
    scale: Scale,
}

const fn range(cue: Cue, low: f32, high: f32, scale: Scale) -> Range {
    Range {
        cue,
        low,
        high,
        scale,
    }
}

/// The cues and their ranges. "Right skeletons": limb joints within 5 % of
/// the height on average, on the bench (11 characters, chibis and a robot
/// among them) and the mannequin benches (80 figures in 20 poses, 80 in
/// random poses); "rigs": the artists' rigs of the bench, whose two sides
/// are alike.
const CUES: [Range; 15] = {
    use Cue::*;
    use Scale::*;
    [
        // Right skeletons: up to 0.42 (a random pose with a shoulder 8 % off).
        range(ArmsDiffer, 0.0, 0.42, Share),
        // Up to 0.65: the mannequin in pieces, whose hands are several.
        range(HandsDiffer, 0.0, 0.65, Share),
        // Up to 0.28 (0.15 at the 99th percentile).
        range(ArmGirthsDiffer, 0.0, 0.28, Share),
        // Up to 0.20, in random poses.
        range(LegsDiffer, 0.0, 0.20, Share),
        // 0.24: the soldier running, its boots of armour plates.
        range(FeetDiffer, 0.0, 0.25, Share),
        // Up to 0.19.
        range(LegGirthsDiffer, 0.0, 0.19, Share),
        // Rigs down to 110.6° (the robot's hands bent back), right
        // skeletons to 116°.
        range(Wrist(Side::Left), 110.0, 180.0, Angle),
        range(Wrist(Side::Right), 110.0, 180.0, Angle),
        // Rigs up to 154° (the cartoon boy on tiptoe), right skeletons to 151°.
        range(Ankle(Side::Left), 0.0, 155.0, Angle),
        range(Ankle(Side::Right), 0.0, 155.0, Angle),
        // Rigs up to 34°, right skeletons of random poses to 54.6°.
        range(Twist, 0.0, 55.0, Angle),
        // Rigs up to 18.3° (the chibi knight and mage), right skeletons to 12.5°.
        range(RootsOffTrunk, 0.0, 18.5, Angle),
        // Right skeletons up to 45.8°, rigs to 36°.
        range(HeadOffTrunk, 0.0, 46.0, Angle),
        // Rigs 0.48-1.86 (the chibis' trunks are nearly twice their legs),
        // right skeletons 0.43-0.94.
        range(TrunkToLeg, 0.4, 1.9, Ratio),
        // Right skeletons 1.23 (the soldier, its armour thickening its
        // limbs) to 10.1 (the chibi mage); on wrong ones down to 0 (a foot
        // taken for the head).
        range(HeadGirth, HEAD_GIRTH_LOW, f32::INFINITY, Ratio),
    ]
};

impl Range {
    /// How far `value` lies past the range, on its scale; infinitely far
    /// for a value that is not a number (bones of no length).
    fn past(&self, value: f32) -> f32 {
        past(value, self.low, self.high, self.scale)
    }
}

/// How far `value` lies past `low`..`high` on `scale`; infinitely far for a
/// value that is not a number (bones of no length).
fn past(value: f32, low: f32, high: f32, scale: Scale) -> f32 {
    if value.is_nan() {
        return f32::INFINITY;
    }
    let (value, low, high) = match scale {
        Scale::Share => (value, low, high),
        Scale::Angle => (value / 180.0, low / 180.0, high / 180.0),
        // A length of 0 (or an infinite one) is as far out as can be.
        Scale::Ratio => (value.max(f32::MIN_POSITIVE).ln(), low.ln(), high.ln()),
    };
    (low - value).max(value - high).max(0.0)
}

/// One cue past its range: its value and how many tolerances past.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Doubt {
    pub cue: Cue,
    pub value: f32,
    pub z: f32,
}

/// The skeleton's confidence in itself and in each joint, in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Confidence {
    pub skeleton: f32,
    /// In [`JOINT_NAMES`] order.
    pub joints: [f32; 22],
}

impl Confidence {
    /// The skeleton's confidence and every joint's times `by`.
    fn scale(&mut self, by: f32) {
        self.skeleton *= by;
        for joint in &mut self.joints {
            *joint *= by;
        }
    }
}

/// Of the figures found only with stub limbs allowed, the share found
/// right: measured 2026-12-21, 5 of the 11 (the bench's 8 and 3 of the 100
/// varied mannequins, all refused before) have their limb joints within 8 %
/// of the height (2.7-6.3 %), the other 6 are 12-73 % off.
const STUB_LIMBS_RIGHT: f32 = 0.4;

/// Of the figures of ends a person marked that the search would refuse for
/// their shape (two arms or two legs of unlike length, a trunk far too
/// short; see `crate::pipeline::Figure::odd`), the share found right:
/// measured 2026-12-22, 8 of the 19 (the marked bench's 8 and 11 of the 100
/// varied mannequins, all refused before) have their limb joints within 8 %
/// of the height (2.2-6.6 %), the other 11 are 8.6-52 % off.
const ODD_SHAPE_RIGHT: f32 = 0.4;

/// Of skeletons whose cues of which way the body faces disagree (see
/// [`crate::skeleton::assemble::Assembled::sides_doubt`]), the share whose
/// left and right are right. Measured 2026-12-21, for feet that disagree: 1
/// of the 3 such figures whose ends were found right, on the bench and the
/// varied mannequins; with so few, counted as (1 + 1) / (3 + 2), which
/// leans towards "as likely as not" and keeps every such skeleton doubtful.
/// Taken the same where the face points against the feet.
const SIDES_UNSURE_RIGHT: f32 = 0.4;

/// Below this share of the plausibility among the readings of the roles, the
/// doubt says another reading is nearly as likely.
const RIVALLED: f32 = 0.75;

/// The confidence, and the cues that lowered it, most first.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    pub confidence: Confidence,
    pub doubts: Vec<Doubt>,
    /// The chosen roles' share of the plausibility among other readings of
    /// which end is the head, the hands and the feet (1 when none comes
    /// close; see [`Assessment::with_rivals`]).
    pub roles_share: f32,
    /// The head, hands and feet were marked by a person (see
    /// [`crate::roles::given`]): a doubt then does not suggest they were
    /// taken for one another.
    pub roles_marked: bool,
    /// The figure was found only once hands and feet that barely stick out
    /// were allowed (see [`Assessment::with_stub_limbs`]).
    pub stub_limbs: bool,
    /// Why the search would have refused the figure for its shape, rigged
    /// as it was marked (see [`Assessment::with_odd_shape`]).
    pub odd_shape: Option<crate::error::Refusal>,
    /// Whether its left and right may be swapped, and why
    /// ([`Evidence::sides_doubt`]).
    pub sides_doubt: SidesDoubt,
    /// The head's share of the figure's length, which the trunk's joints'
    /// confidence follows (see [`HEAD_SHARE`]); NaN where the joints are not
    /// all numbers.
    pub head_share: f32,
}

/// Assess a skeleton (see the module's notes).
pub fn assess(evidence: &Evidence) -> Assessment {
    if !evidence.joints.iter().all(|p| p.is_finite()) {
        return Assessment {
            confidence: Confidence {
                skeleton: 0.0,
                joints: [0.0; 22],
            },
            doubts: Vec::new(),
            roles_share: 1.0,
            roles_marked: false,
            stub_limbs: false,
            odd_shape: None,
            sides_doubt: SidesDoubt::None,
            head_share: f32::NAN,
        };
    }
    let mut doubts: Vec<Doubt> = CUES
        .iter()
        .filter_map(|r| {
            let value = measure(r.cue, evidence)?;
            let z = r.past(value) / TOLERANCE;
            (z > 0.0).then_some(Doubt {
                cue: r.cue,
                value,
                z,
            })
        })
        .collect();
    doubts.sort_by(|a, b| b.z.total_cmp(&a.z));
    let skeleton = 2f32.powf(-doubts.iter().map(|d| d.z * d.z).sum::<f32>());
    let mut joints = [0.0; 22];
    let head_share = head_share(&evidence.joints);
    let trunk_fits = trunk_prior_fits(head_share);
    let limb_fits = limb_prior_fits(&evidence.joints);
    for (i, name) in JOINT_NAMES.iter().enumerate() {
        let placed = if TRUNK_JOINTS.contains(name) {
            TRUNK_PROPORTION * trunk_fits
        } else if LIMB_JOINTS.contains(name) {
            SURFACE_MARKED * limb_fits
        } else {
            SURFACE_MARKED
        };
        let alone = if evidence.by_proportion[i] { 0.5 } else { 1.0 };
        // A swapped figure moves every joint of a side, not the trunk's.
        let sides = if evidence.sides_doubt.is_doubt() && twin_of(i).is_some() {
            SIDES_UNSURE_RIGHT
        } else {
            1.0
        };
        joints[i] = skeleton * placed * alone * sides;
    }
    let skeleton = if evidence.sides_doubt.is_doubt() {
        SIDES_UNSURE_RIGHT * skeleton
    } else {
        skeleton
    };
    Assessment {
        confidence: Confidence { skeleton, joints },
        doubts,
        roles_share: 1.0,
        roles_marked: false,
        stub_limbs: false,
        odd_shape: None,
        sides_doubt: evidence.sides_doubt,
        head_share,
    }
}

/// The joints placed by the trunk's proportions (see [`TRUNK_PROPORTION`]).
const TRUNK_JOINTS: [&str; 9] = [
    "pelvis",
    "spine",
    "chest",
    "neck",
    "head",
    "shoulder_l",
    "shoulder_r",
    "hip_l",
    "hip_r",
];

/// The joints placed along a limb by its rules (see [`limb_prior_fits`]).
const LIMB_JOINTS: [&str; 8] = [
    "elbow_l", "elbow_r", "wrist_l", "wrist_r", "knee_l", "knee_r", "ankle_l", "ankle_r",
];

/// A cue's value for a skeleton: NaN where its bones have no length (no
/// direction), None where the evidence is not there (a limb with no
/// sections has no girth).
fn measure(cue: Cue, e: &Evidence) -> Option<f32> {
    let at = |name: &str| joint_index(name).map_or(Vec3::NAN, |i| e.joints[i]);
    let sided = |name: &str, side: Side| at(&format!("{name}_{}", side.suffix()));
    let chain = |names: [&str; 3], side: Side| {
        let [a, b, c] = names.map(|n| sided(n, side));
        a.distance(b) + b.distance(c)
    };
    let both = |f: &dyn Fn(Side) -> f32| differ(f(Side::Left), f(Side::Right));
    let arm = |s| chain(["shoulder", "elbow", "wrist"], s);
    let leg = |s| chain(["hip", "knee", "ankle"], s);
    let up = at("neck") - at("pelvis");
    let middle = |a: &str, b: &str| 0.5 * (at(a) + at(b));
    let girths = |a: f32, b: f32| (a.is_finite() && b.is_finite()).then(|| differ(a, b));
    Some(match cue {
        Cue::ArmsDiffer => both(&arm),
        Cue::HandsDiffer => both(&|s| sided("wrist", s).distance(sided("hand_tip", s))),
        Cue::ArmGirthsDiffer => girths(e.girths[0], e.girths[1])?,
        Cue::LegsDiffer => both(&leg),
        Cue::FeetDiffer => both(&|s| sided("ankle", s).distance(sided("toe_tip", s))),
        Cue::LegGirthsDiffer => girths(e.girths[2], e.girths[3])?,
        Cue::Wrist(s) => angle_at(sided("elbow", s), sided("wrist", s), sided("hand_tip", s)),
        Cue::Ankle(s) => angle_at(sided("knee", s), sided("ankle", s), sided("toe_tip", s)),
        Cue::Twist => angle(
            at("shoulder_l") - at("shoulder_r"),
            at("hip_l") - at("hip_r"),
        ),
        Cue::RootsOffTrunk => angle(
            up,
            middle("shoulder_l", "shoulder_r") - middle("hip_l", "hip_r"),
        ),
        Cue::HeadOffTrunk => angle(up, at("head_top") - at("neck")),
        Cue::TrunkToLeg => {
            let trunk = path_length(&e.joints, &["pelvis", "spine", "chest", "neck"]);
            2.0 * trunk / (leg(Side::Left) + leg(Side::Right))
        }
        Cue::HeadGirth => {
            let thickest = e.girths.iter().copied().fold(f32::NAN, f32::max);
            if !(e.head_girth.is_finite() && thickest > 0.0) {
                return None;
            }
            e.head_girth / thickest
        }
    })
}

/// How much two lengths differ, as a share of the longer; NaN if neither has one.
fn differ(a: f32, b: f32) -> f32 {
    let longer = a.max(b);
    if longer > 0.0 {
        (a - b).abs() / longer
    } else {
        f32::NAN
    }
}

/// The angle between two directions, degrees; NaN if either has no length.
fn angle(a: Vec3, b: Vec3) -> f32 {
    match (a.try_normalize(), b.try_normalize()) {
        (Some(a), Some(b)) => a.dot(b).clamp(-1.0, 1.0).acos().to_degrees(),
        _ => f32::NAN,
    }
}

/// The angle at `b` between the bones to `a` and to `c`.
fn angle_at(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    angle(a - b, c - b)
}

impl Assessment {
    /// The doubts as one cost: -log2 of the skeleton's confidence, the sum
    /// of the squared tolerances each cue lies past its range (infinite for
    /// joints that are not numbers). On the scale of the roles' charges.
    pub fn cost(&self) -> f32 {
        if self.confidence.skeleton <= 0.0 {
            return f32::INFINITY;
        }
        self.doubts.iter().map(|d| d.z * d.z).sum()
    }

    /// The confidence when other readings of the roles were assembled too:
    /// scaled by this one's share of the plausibility among them, so that a
    /// reading another one ties with is doubtful however plausible it looks.
    pub fn with_rivals(mut self, share: f32) -> Assessment {
        let share = share.clamp(0.0, 1.0);
        self.roles_share = share;
        self.confidence.scale(share);
        self
    }

    /// The confidence of a figure found only once hands and feet that barely
    /// stick out of the body were allowed (see
    /// [`crate::roles::score::LimbOut::Stubs`]): scaled by the share of such
    /// figures found right ([`STUB_LIMBS_RIGHT`]), so that every one is
    /// doubtful and says why.
    pub fn with_stub_limbs(mut self) -> Assessment {
        self.stub_limbs = true;
        self.confidence.scale(STUB_LIMBS_RIGHT);
        self
    }

    /// The confidence of a figure of marked ends that the search would have
    /// refused for its shape (`why`): scaled by the share of such figures
    /// found right ([`ODD_SHAPE_RIGHT`]), so that every one is doubtful and
    /// says why.
    pub fn with_odd_shape(mut self, why: crate::error::Refusal) -> Assessment {
        self.odd_shape = Some(why);
        self.confidence.scale(ODD_SHAPE_RIGHT);
        self
    }

    /// What a doubtful skeleton says of itself: its confidence, the cues
    /// past their ranges (the three farthest) and what to check. A skeleton
    /// that is not doubtful says so of its trunk's joints where they are
    /// (see [`Assessment::trunk_warning`]); otherwise None.
    pub fn warning(&self) -> Option<String> {
        if self.confidence.skeleton >= DOUBTFUL {
            return self.trunk_warning();
        }
        let mut reasons: Vec<String> = self.doubts.iter().take(3).map(Doubt::says).collect();
        reasons.dedup();
        // What to check, in the body's order, a side's limb only where the
        // other is not in doubt too.
        let named = |part: Part| self.doubts.iter().any(|d| d.parts().contains(&part));
        let mut parts: Vec<&str> = Vec::new();
        for (part, words) in [
            (Part::Head, "the head"),
            (Part::Roots, "the shoulders and hips"),
            (Part::Trunk, "the trunk"),
        ] {
            if named(part) {
                parts.push(words);
            }
        }
        for (both, words) in [
            (
                [Part::Arm(Side::Left), Part::Arm(Side::Right)],
                ["the arms", "the left arm", "the right arm"],
            ),
            (
                [Part::Leg(Side::Left), Part::Leg(Side::Right)],
                ["the legs", "the left leg", "the right leg"],
            ),
        ] {
            match (named(both[0]), named(both[1])) {
                (true, true) => parts.push(words[0]),
                (true, false) => parts.push(words[1]),
                (false, true) => parts.push(words[2]),
                (false, false) => {}
            }
        }
        // Another reading of the roles nearly as plausible, or more: the ends
        // may be taken for one another whatever the skeleton's own cues say.
        let rivalled = self.roles_share < RIVALLED;
        if rivalled {
            // The rivals' shares add up: together they may outweigh the
            // cheapest reading, which is kept as the likeliest single one.
            let others = if self.roles_share < 0.5 {
                "other readings of which end is the head, the hands and the feet are together likelier"
            } else {
                "another reading of which end is the head, the hands and the feet is nearly as likely"
            };
            reasons.push(format!(
                "{others} ({:.0} % against this one's {:.0} %)",
                100.0 * (1.0 - self.roles_share),
                100.0 * self.roles_share
            ));
        }
        if self.stub_limbs {
            reasons.push(
                "its hands or feet barely stick out of the body (it was found only once ends that short were allowed)"
                    .to_string(),
            );
        }
        if let Some(why) = &self.odd_shape {
            reasons.push(format!(
                "it is rigged as marked, though the search would refuse it as it is: {why}"
            ));
        }
        match self.sides_doubt {
            SidesDoubt::None => {}
            SidesDoubt::FeetDisagree => reasons.push(
                "its feet do not show which way it faces (read from their tips and from their toes, they point opposite ways), so its left and right may be swapped"
                    .to_string(),
            ),
            SidesDoubt::FaceAgainstFeet => reasons.push(
                "its face (the small pieces on its head) and its feet point opposite ways, so its left and right may be swapped"
                    .to_string(),
            ),
        }
        let why = if reasons.is_empty() {
            "its joints are not all numbers".to_string()
        } else {
            reasons.join(", ")
        };
        let swapped = if !self.roles_marked && (parts.len() > 1 || rivalled || self.stub_limbs) {
            " (the head, hands and feet may have been taken for one another)"
        } else {
            ""
        };
        if self.sides_doubt.is_doubt() {
            parts.push(
                "which side is which (Swap left and right in the page, or --swap-sides, mends it)",
            );
        }
        let check = if parts.is_empty() {
            "every joint".to_string()
        } else {
            list(&parts)
        };
        Some(format!(
            "the skeleton is doubtful (confidence {:.2}): {why}; check {check}{swapped}",
            self.confidence.skeleton
        ))
    }

    /// The trunk's joints doubtful (confidence under [`DOUBTFUL`]) because
    /// the head's share of the figure lies outside an adult's, by which they
    /// are placed: said even of a skeleton that is not doubtful itself.
    /// Measured (2026-12-21): on the bench, 14 skeletons of the cartoon boy,
    /// the knight and the robot get it, each besides other warnings, their
    /// trunk joints 6.4-14 % of the height off on average; none of the
    /// realistic characters'. On the 100 varied mannequins, 24; it is the
    /// only warning of 12: the 3 skeletons over 8 % off that carried none
    /// (two named upside down, a seated chibi's legs taken for its arms) and
    /// 9 whose limbs are right and whose trunk joints are 3.2-7.1 % off.
    fn trunk_warning(&self) -> Option<String> {
        let trunk = TRUNK_JOINTS
            .iter()
            .filter_map(|name| joint_index(name))
            .map(|i| self.confidence.joints[i])
            .fold(0.0f32, f32::max);
        let (low, high) = HEAD_SHARE;
        let outside = !(low..=high).contains(&self.head_share);
        let swapped = if self.roles_marked {
            ""
        } else {
            " (the head, hands and feet may have been taken for one another)"
        };
        (trunk < DOUBTFUL && outside && self.head_share.is_finite()).then(|| {
            format!(
                "the trunk's joints are doubtful (confidence {trunk:.2}): the head comes out {:.0} % of the length from the head top to the ankles, where an adult's is {:.0}-{:.0} %, and the neck, shoulders and hips are placed by an adult's proportions; check them{swapped}",
                100.0 * self.head_share,
                100.0 * low,
                100.0 * high
            )
        })
    }
}

impl Doubt {
    /// The cue's finding, in words.
    fn says(&self) -> String {
        if self.value.is_nan() {
            return "some of its bones have no length".into();
        }
        let share = 100.0 * self.value;
        let v = self.value;
        match self.cue {
            Cue::ArmsDiffer => format!("the two arms differ in length by {share:.0} %"),
            Cue::HandsDiffer => format!("the two hands differ in length by {share:.0} %"),
            Cue::ArmGirthsDiffer => format!("the two arms differ in girth by {share:.0} %"),
            Cue::LegsDiffer => format!("the two legs differ in length by {share:.0} %"),
            Cue::FeetDiffer => format!("the two feet differ in length by {share:.0} %"),
            Cue::LegGirthsDiffer => format!("the two legs differ in girth by {share:.0} %"),
            Cue::Wrist(s) => format!(
                "the {} hand is bent {:.0}° off its forearm (a hand goes on along it)",
                s.word(),
                180.0 - v
            ),
            Cue::Ankle(s) => format!(
                "the {} foot runs on in line with its shin ({v:.0}°; a foot turns off it)",
                s.word()
            ),
            Cue::Twist => format!("the shoulders are turned {v:.0}° against the hips"),
            Cue::RootsOffTrunk => {
                format!("the shoulders are {v:.0}° off the trunk's line above the hips")
            }
            Cue::HeadOffTrunk => format!("the head leans {v:.0}° off the trunk's line"),
            Cue::TrunkToLeg => format!("the trunk is {share:.0} % as long as a leg"),
            Cue::HeadGirth => format!(
                "the head is {share:.0} % as thick as the thickest limb (a head is thicker)"
            ),
        }
    }

    /// What to check for it.
    fn parts(&self) -> Vec<Part> {
        let both = |part: fn(Side) -> Part| vec![part(Side::Left), part(Side::Right)];
        match self.cue {
            Cue::ArmsDiffer | Cue::HandsDiffer | Cue::ArmGirthsDiffer => both(Part::Arm),
            Cue::LegsDiffer | Cue::FeetDiffer | Cue::LegGirthsDiffer => both(Part::Leg),
            Cue::Wrist(s) => vec![Part::Arm(s)],
            Cue::Ankle(s) => vec![Part::Leg(s)],
            Cue::Twist | Cue::RootsOffTrunk => vec![Part::Roots],
            Cue::HeadOffTrunk => vec![Part::Head],
            Cue::TrunkToLeg => vec![Part::Trunk],
            Cue::HeadGirth => vec![Part::Head],
        }
    }
}

/// A part of the body a warning says to check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Head,
    /// The shoulders and hips.
    Roots,
    Trunk,
    Arm(Side),
    Leg(Side),
}

/// "a", "a and b", "a, b and c".
fn list(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

impl Default for Confidence {
    fn default() -> Confidence {
        Confidence {
            skeleton: 1.0,
            joints: [1.0; 22],
        }
    }
}

/// `{"skeleton": c, "joints": {"pelvis": c, ...}}`, the joints in
/// [`JOINT_NAMES`] order, to three decimals (all a confidence can say).
impl Serialize for Confidence {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeStruct};
        struct Joints<'a>(&'a [f32; 22]);
        impl Serialize for Joints<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let mut map = serializer.serialize_map(Some(22))?;
                for (name, c) in JOINT_NAMES.iter().zip(self.0) {
                    map.serialize_entry(name, &rounded(*c))?;
                }
                map.end()
            }
        }
        let mut s = serializer.serialize_struct("Confidence", 2)?;
        s.serialize_field("skeleton", &rounded(self.skeleton))?;
        s.serialize_field("joints", &Joints(&self.joints))?;
        s.end()
    }
}

fn rounded(c: f32) -> f64 {
    (f64::from(c) * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests;
