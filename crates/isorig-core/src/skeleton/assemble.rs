//! Placing the 22 named joints from what the earlier stages found: the
//! limbs' joints, the torso's centreline and the levels where the arms and
//! legs branch off.

use super::proportions::proportion_warnings;
use super::{joint_index, Features};
use crate::centreline::Centreline;
use crate::error::{Error, Refusal};
use crate::limbs::joints::Rule;
use crate::limbs::Limb;
use glam::Vec3;

/// Proportions that place the joints the isolines do not mark, measured on
/// artist rigs (Mixamo and MakeHuman characters, many poses) and kept as named
/// constants so they can be re-measured. Every trunk joint sits on the torso
/// centreline at a level of the head's distance field, given relative to two
/// levels the body itself marks: where the arms branch off (the armpits, A) and
/// where the legs do (the crotch, C). Head, neck and shoulders are fractions
/// of A; the chest is at A on every rig measured; spine and
/// pelvis a fraction of the way from A to C. Hips are below the pelvis by a
/// fraction of the pelvis-to-neck distance, and shoulders and hips lie out to
/// the sides by fractions of that distance (straight-line, so they do not grow
/// with the longer paths of a surface made of many pieces).
mod proportion {
    /// The neck at 0.60-0.67 of the armpits' level on the adults of the
    /// bench, 0.71 on the avatar, 0.79 on the cartoon boy and 0.86 on the
    /// robot: a steadier share than of the crotch's (0.31-0.36 on the
    /// adults, 0.56 and 0.70 on the big heads), since a big head lengthens
    /// the way down to the armpits and to the crotch alike, but the legs do
    /// not. The head's joint, where the rigs put it, at 0.35-0.56 of A on the
    /// adults and 0.56-0.69 on the big heads.
    pub const NECK_OF_ARMPIT: f32 = 0.66;
    pub const HEAD_OF_ARMPIT: f32 = 0.5;
    pub const SHOULDER_OF_ARMPIT: f32 = 0.80;
    pub const CHEST_OF_ARMPIT: f32 = 1.0;
    pub const SPINE_ARMPIT_TO_CROTCH: f32 = 0.25;
    pub const PELVIS_ARMPIT_TO_CROTCH: f32 = 0.67;
    pub const SHOULDER_LATERAL: f32 = 0.34;
    pub const HIP_HEIGHT: f32 = -0.07;
    pub const HIP_LATERAL: f32 = 0.19;
    pub const HIP_BY_THIGH: f32 = 0.3;
    pub const SHOULDER_MOVE_MAX: f32 = 0.25;
}

/// What the earlier stages found, for placing the named joints.
pub struct BodyParts<'a> {
    pub positions: &'a [Vec3],
    /// The head's extremity (where the head's distance field starts).
    pub head_top: Vec3,
    /// Distance from the head top at each of `positions`.
    pub from_head: &'a [f32],
    /// Two arms then two legs; index 0 and 2 are on one side, 1 and 3 on the other.
    pub limbs: &'a [Limb],
    pub torso: &'a Centreline,
    /// Mean head-to-foot geodesic distance.
    pub body_length: f32,
    /// Head-field level at which the legs separate (the crotch).
    pub leg_separation: f32,
    /// Head-field levels at which the two arms separate (the armpits).
    pub arm_separation: [f32; 2],
    /// Weigh each elbow with the arm's proportions (see `elbow`); off for
    /// the paper's method and its baselines, which place the elbow by the
    /// centreline alone.
    pub elbows_by_proportion: bool,
    /// The input's small pieces, whose place on the head shows which way it
    /// faces (see [`super::face`]); empty for a figure of one piece, and for
    /// the paper's method and its baselines.
    pub small_pieces: &'a [super::face::Piece],
}

/// Joint positions in [`JOINT_NAMES`](super::JOINT_NAMES) order, the named
/// extremities, and warnings.
pub struct Assembled {
    pub joints: [Vec3; 22],
    pub features: Features,
    /// The name of each of `BodyParts::limbs`: `arm_l`, `arm_r`, `leg_l` or `leg_r`.
    pub limb_names: [&'static str; 4],
    pub warnings: Vec<String>,
    /// The head's girth: the largest perimeter of the trunk's sections above
    /// the neck; NaN where there are none.
    pub head_girth: f32,
    /// Whether left and right may be swapped, and why (see [`left_of`]).
    pub sides_doubt: SidesDoubt,
}

/// Why the body's left and right may be swapped: the cues of which way it
/// faces disagree (see [`left_of`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SidesDoubt {
    /// The cues agree, or the one heard is not contradicted.
    #[default]
    None,
    /// The feet, read from their tips and from their toes, point opposite
    /// ways, and no face settles it.
    FeetDisagree,
    /// The face points against both readings of the feet (the feet were
    /// followed).
    FaceAgainstFeet,
}

impl SidesDoubt {
    pub fn is_doubt(self) -> bool {
        self != SidesDoubt::None
    }
}

/// Point on a centreline at `level`, interpolated between sections.
fn point_at(line: &Centreline, level: f32) -> Option<Vec3> {
    let s = &line.sections;
    let first = s.first()?;
    if level <= first.level {
        return Some(first.centre);
    }
    for w in s.windows(2) {
        if level <= w[1].level {
            let t = (level - w[0].level) / (w[1].level - w[0].level).max(f32::MIN_POSITIVE);
            return Some(w[0].centre.lerp(w[1].centre, t));
        }
    }
    s.last().map(|l| l.centre)
}

/// The point of the upper arm's axis nearest to `guess`, or None when the
/// arm's centreline holds too little of the upper arm to give an axis.
///
/// The axis is the least-squares line through the centres of the arm's
/// sections above the elbow, from a little past it (the elbow's own bend pulls
/// the nearest centres off the line) up to the last one. It knows the two
/// coordinates across the arm better than the trunk's proportions do (on an
/// arm held out, the shoulder's height and depth; on an arm hanging down, its
/// depth and how far out it is), while the proportions still say where along
/// the arm the shoulder lies.
fn on_upper_arm(arm: &Limb, guess: Vec3, body_length: f32) -> Option<Vec3> {
    let sections = &arm.centreline.sections;
    let elbow_level = sections.get(arm.proximal.section?)?.level;
    let start = elbow_level + UPPER_ARM_SKIP * body_length;
    let points: Vec<Vec3> = sections
        .iter()
        .filter(|s| s.level >= start)
        .map(|s| s.centre)
        .collect();
    let (direction, _) = crate::limbs::joints::line_fit(&points)?;
    let centre = points.iter().copied().sum::<Vec3>() / points.len() as f32;
    Some(centre + direction * (guess - centre).dot(direction))
}

/// How far past the elbow (body lengths) the upper arm's axis starts.
const UPPER_ARM_SKIP: f32 = 0.025;

/// The elbow, from two estimates. On every rig measured the elbow is
/// halfway from the wrist to the shoulder (0.48–0.51 of the way), so one
/// estimate is the point of the centreline past the wrist that is as far from
/// the wrist as from the shoulder. The other is where the centreline bends
/// ([`crate::limbs::joints`]). A straight arm shows no bend, and its elbow is the
/// halfway point. A bent arm's elbow is the mean of the two, since each
/// alone can be thrown: the bend by armour plates, which make the centreline
/// zigzag, and the halfway point by an error in the shoulder or the wrist.
/// Without a centreline past the wrist the bend's estimate stands alone;
/// without a bend either, the elbow is halfway from the wrist to the shoulder.
fn elbow(arm: &Limb, shoulder: Vec3) -> Vec3 {
    let bend = arm.proximal.position;
    let Some(halfway) = halfway_along(arm, shoulder) else {
        // A centreline that stops short of the elbow (the arm hangs joined
        // to the body above it) leaves the bend at its last section: the
        // point as far from the wrist as from the shoulder on the forearm's
        // line, carried on past its end, is nearer; without a forearm
        // pointing back towards the shoulder, the halfway point of the
        // straight line.
        if arm.proximal.section.is_none() {
            return forearm_carried_on(arm, shoulder)
                .unwrap_or_else(|| shoulder.lerp(arm.distal.position, 0.5));
        }
        return bend;
    };
    if arm.proximal.rule == Rule::Proportion {
        halfway
    } else {
        halfway.lerp(bend, 0.5)
    }
}

/// The point of the arm's centreline, past the wrist, as far from the wrist
/// as from the shoulder; None if the centreline stops before it.
fn halfway_along(arm: &Limb, shoulder: Vec3) -> Option<Vec3> {
    let wrist = arm.distal.position;
    let sections = &arm.centreline.sections[arm.distal.section?..];
    // Nearer the wrist than the shoulder at the start; the first crossing.
    let nearer_wrist_by = |p: Vec3| p.distance(shoulder) - p.distance(wrist);
    sections.windows(2).find_map(|w| {
        let (a, b) = (nearer_wrist_by(w[0].centre), nearer_wrist_by(w[1].centre));
        (a >= 0.0 && b < 0.0).then(|| w[0].centre.lerp(w[1].centre, a / (a - b)))
    })
}

/// The point as far from the wrist as from the shoulder on the straight line
/// from the wrist through the last section of the arm's centreline: the
/// elbow of an arm whose forearm is traced and whose upper arm lies joined
/// to the body (upper arm and forearm about as long). None where the
/// forearm traced is too short to give a line ([`FOREARM_TRACED`]), or the
/// line runs away from the shoulder; at most as far from the wrist as the
/// shoulder is (an elbow bent to 60°).
fn forearm_carried_on(arm: &Limb, shoulder: Vec3) -> Option<Vec3> {
    let wrist = arm.distal.position;
    let last = arm.centreline.sections.get(arm.distal.section?..)?.last()?;
    let reach = wrist - shoulder;
    if last.centre.distance(wrist) < FOREARM_TRACED * reach.length() {
        return None;
    }
    let along = (last.centre - wrist).try_normalize()?;
    // |wrist + t along - shoulder| = t.
    let towards = -along.dot(reach);
    if towards <= 0.0 {
        return None;
    }
    let t = (reach.length_squared() / (2.0 * towards)).min(reach.length());
    Some(wrist + t * along)
}

/// See [`forearm_carried_on`]: the least length of forearm traced past the
/// wrist, as a share of the way from the wrist to the shoulder, whose line
/// is carried on. The mannequin with its upper arm against its side traces
/// 0.44-0.45; a soldier walking, its arm joined to its armour, 0.18, and
/// that short stretch curves in towards the body: carried on, its line puts
/// the elbow inside the chest, while the halfway point to the shoulder lies
/// near the true elbow.
const FOREARM_TRACED: f32 = 0.3;

/// The level of the armpits for the trunk's proportions: midway between the
/// two arms' separation levels, unless one lies far below the other. Then
/// that arm hangs joined to the body (bridges along a soldier's arm to its
/// armour, at the farthest reach) and parts from it only low down, and the
/// other arm's level is the armpit. On the bench the two differ by at most
/// 0.12 of the crotch's level, and by 0.29 where one arm hangs joined.
fn trunk_armpit(first: f32, second: f32, crotch: f32) -> f32 {
    if second - first > ARMPITS_APART * crotch {
        first
    } else {
        0.5 * (first + second)
    }
}

/// See [`trunk_armpit`].
const ARMPITS_APART: f32 = 0.2;

/// Place all 22 joints and decide the character's left and right.
///
/// Left and right come from the body itself: "up" runs from the pelvis to the
/// neck, "forward" is where the feet point and the knees bend (made
/// perpendicular to up), and the character's left is up × forward
/// (facing +Z with +Y up, its left hand is at +X). Each limb takes the side its
/// root lies on, so crossed hands or feet do not swap names.
pub fn assemble(parts: &BodyParts) -> Result<Assembled, Error> {
    let mut warnings = Vec::new();
    let limbs = parts.limbs;
    if limbs.len() != 4 {
        return Err(Error::NotHuman(Refusal::NotFourLimbs));
    }
    let line = TrunkLine::new(parts);
    let trunk = trunk_joints(&line)?;
    let neck_level = proportion::NECK_OF_ARMPIT * line.armpit;
    let (left, sides_doubt) = left_of(parts, &trunk, neck_level, &mut warnings);
    let sides = Sides {
        arms: left_then_right(limbs, left, 0, 1),
        legs: left_then_right(limbs, left, 2, 3),
    };
    let shoulders = shoulders(parts, &line, &trunk, left, &sides);
    let hips = hips(limbs, &trunk, left, &sides);
    let head_top = head_top(parts, &trunk, line.armpit);
    let joints = named_joints(parts, &trunk, head_top, &shoulders, &hips, &sides);
    let tip = |i: usize| limbs[i].tip_point;
    let features = Features {
        head: head_top.to_array(),
        hand_l: tip(sides.arms[0]).to_array(),
        hand_r: tip(sides.arms[1]).to_array(),
        foot_l: tip(sides.legs[0]).to_array(),
        foot_r: tip(sides.legs[1]).to_array(),
    };
    let limb_names = limb_names(&sides);
    warnings.extend(limb_warnings(limbs, limb_names));
    warnings.extend(proportion_warnings(&joints));
    Ok(Assembled {
        joints,
        features,
        limb_names,
        warnings,
        head_girth: head_girth(&line),
        sides_doubt,
    })
}

/// The middle of the head: the mean of the surface's points nearer the head
/// top than the neck's level. Not the point halfway from the neck to the
/// head top, which on a bowed head is its face.
fn head_middle(parts: &BodyParts, neck_level: f32) -> Option<Vec3> {
    let (sum, count) = parts
        .positions
        .iter()
        .zip(parts.from_head)
        .filter(|(_, &d)| d <= neck_level)
        .fold((Vec3::ZERO, 0usize), |(sum, count), (p, _)| {
            (sum + *p, count + 1)
        });
    (count > 0).then(|| sum / count as f32)
}

/// The largest perimeter of the trunk's sections above the neck's level.
fn head_girth(line: &TrunkLine) -> f32 {
    let neck_level = proportion::NECK_OF_ARMPIT * line.armpit;
    line.torso
        .sections
        .iter()
        .filter(|s| s.level <= neck_level && s.perimeter.is_finite())
        .map(|s| s.perimeter)
        .fold(f32::NAN, f32::max)
}

/// The torso's centreline, read at levels of the head's distance field
/// relative to the armpits and the crotch.
struct TrunkLine<'a> {
    torso: &'a Centreline,
    /// Head-field level of the legs' separation.
    crotch: f32,
    /// Head-field level of the armpits for the trunk's proportions ([`trunk_armpit`]).
    armpit: f32,
    /// The stretch between the two armpits across which the line is straight
    /// (see [`TrunkLine::new`]).
    calm_above: f32,
    calm_below: f32,
}

impl<'a> TrunkLine<'a> {
    fn new(parts: &BodyParts<'a>) -> TrunkLine<'a> {
        let [first_armpit, second_armpit] = {
            let [a, b] = parts.arm_separation;
            [a.min(b), a.max(b)]
        };
        let crotch = parts.leg_separation;
        let armpit = trunk_armpit(first_armpit, second_armpit, crotch);
        // Between the two armpits the torso's cut still holds one arm, and its centre
        // swings towards it; across that stretch (with a margin) the line is taken
        // straight from just above the first armpit to just below the second.
        let (calm_above, calm_below) = (
            0.95 * first_armpit,
            second_armpit + 0.08 * (crotch - second_armpit),
        );
        TrunkLine {
            torso: parts.torso,
            crotch,
            armpit,
            calm_above,
            calm_below,
        }
    }

    /// The point of the line at a head-field level.
    fn at(&self, level: f32) -> Option<Vec3> {
        let (calm_above, calm_below) = (self.calm_above, self.calm_below);
        if level > calm_above && level < calm_below {
            let (a, b) = (
                point_at(self.torso, calm_above)?,
                point_at(self.torso, calm_below)?,
            );
            Some(a.lerp(b, (level - calm_above) / (calm_below - calm_above)))
        } else {
            point_at(self.torso, level)
        }
    }

    /// The point a fraction of the way from the armpits to the crotch.
    fn below_armpit(&self, fraction: f32) -> Option<Vec3> {
        self.at(self.armpit + fraction * (self.crotch - self.armpit))
    }
}

/// The joints on the torso's centreline, the trunk's up and its length.
struct Trunk {
    pelvis: Vec3,
    spine: Vec3,
    chest: Vec3,
    neck: Vec3,
    head: Vec3,
    /// From the pelvis to the neck, unit length.
    up: Vec3,
    /// Pelvis to neck, straight-line.
    torso_length: f32,
}

fn trunk_joints(line: &TrunkLine) -> Result<Trunk, Error> {
    use proportion::*;
    let (Some(neck), Some(pelvis)) = (
        line.at(NECK_OF_ARMPIT * line.armpit),
        line.below_armpit(PELVIS_ARMPIT_TO_CROTCH),
    ) else {
        return Err(Error::NotHuman(Refusal::NoTorso));
    };
    let torso_length = neck.distance(pelvis);
    let up = (neck - pelvis)
        .try_normalize()
        .ok_or(Error::NotHuman(Refusal::TorsoWithoutLength))?;
    let head = line.at(HEAD_OF_ARMPIT * line.armpit).unwrap_or(neck);
    let chest = line
        .at(CHEST_OF_ARMPIT * line.armpit)
        .unwrap_or(neck.lerp(pelvis, 0.4));
    let spine = line
        .below_armpit(SPINE_ARMPIT_TO_CROTCH)
        .unwrap_or(neck.lerp(pelvis, 0.7));
    Ok(Trunk {
        pelvis,
        spine,
        chest,
        neck,
        head,
        up,
        torso_length,
    })
}

/// The character's left: up × forward, forward from the legs
/// ([`forward_of_legs`]) and the elbows ([`elbows_point_back`]). Where the
/// legs give no forward, any direction across `up`, and a warning.
///
/// Also whether the sides are in doubt: a foot's tip is the point farthest
/// from the body's middle over the surface, which on a short round foot (a
/// cartoon boy's boot) is as likely its heel as its toes. Read with each
/// foot's point farthest from its knee in a straight line instead (the
/// heel lies under the shin, the toes ahead of it), the same cues must
/// still point the same way; where they point opposite ways the feet do
/// not say which way the body faces. Measured 2026-12-21 on the poses whose
/// head, hands and feet were found right: on the bench, of 89, the cartoon
/// boy's bind and sad poses, both with their sides swapped, and no other;
/// on the 100 varied mannequins, of 55, one chibi lying on its side, its
/// sides right. The other reading is not used for the forward by itself: it
/// turned the cartoon boy running round and, on the varied mannequins, one
/// more figure than it set right.
///
/// A figure in pieces may show its face ([`super::face`]): where the feet's
/// two readings disagree, the one the face agrees with is followed and the
/// sides are not in doubt; where the face points against both, the feet
/// are followed and the sides doubted. The face is not let outvote both
/// readings: on the robot, whose head wears a ring of bolts, it points
/// backward in some poses.
fn left_of(
    parts: &BodyParts,
    trunk: &Trunk,
    neck_level: f32,
    warnings: &mut Vec<String>,
) -> (Vec3, SidesDoubt) {
    let up = trunk.up;
    let limbs = parts.limbs;
    let legs_to = |toes: &dyn Fn(&Limb) -> Vec3| {
        [2, 3].map(|i| LegPoints {
            root: limbs[i].root,
            knee: limbs[i].proximal.position,
            ankle: limbs[i].distal.position,
            tip: toes(&limbs[i]),
        })
    };
    let arms = [0, 1].map(|i| ArmPoints {
        root: limbs[i].root,
        elbow: limbs[i].proximal.position,
        wrist: limbs[i].distal.position,
    });
    let elbows = elbows_point_back(&arms, up);
    let by_tips = forward_of_legs(&legs_to(&|leg| leg.tip_point), up) + elbows;
    let by_toes = forward_of_legs(
        &legs_to(&|leg| farthest_from_knee(parts.positions, leg)),
        up,
    ) + elbows;
    let hands = [
        limbs[0].tip_point,
        limbs[0].distal.position,
        limbs[1].tip_point,
        limbs[1].distal.position,
    ];
    // The head's middle is a pass over the surface: made only for a figure
    // with pieces to read.
    let face = (!parts.small_pieces.is_empty())
        .then(|| {
            let middle = head_middle(parts, neck_level)
                .unwrap_or_else(|| trunk.neck.lerp(parts.head_top, 0.5));
            let height = trunk.neck.distance(parts.head_top);
            super::face::facing(parts.small_pieces, middle, height, &hands, up)
        })
        .flatten();
    let feet_agree = by_tips.dot(by_toes) >= 0.0;
    let (forward, doubt) = match face {
        Some(face) if !feet_agree && by_tips.dot(face) < 0.0 => (by_toes, SidesDoubt::None),
        Some(_) if !feet_agree => (by_tips, SidesDoubt::None),
        Some(face) if by_tips.dot(face) < 0.0 => (by_tips, SidesDoubt::FaceAgainstFeet),
        _ if !feet_agree => (by_tips, SidesDoubt::FeetDisagree),
        _ => (by_tips, SidesDoubt::None),
    };
    let forward = forward.try_normalize().unwrap_or_else(|| {
        warnings
            .push("the feet give no forward direction; left and right may be swapped".to_string());
        up.any_orthonormal_vector()
    });
    (up.cross(forward), doubt)
}

/// The point of a leg, between its tip and its knee over the surface (the
/// whole leg where the knee has no section), farthest from the knee in a
/// straight line: the toes (see [`left_of`]).
fn farthest_from_knee(positions: &[Vec3], leg: &Limb) -> Vec3 {
    let knee = leg.proximal.position;
    let level = leg
        .proximal
        .section
        .and_then(|k| leg.centreline.sections.get(k))
        .map_or(f32::INFINITY, |s| s.level);
    (0..positions.len())
        .filter(|&v| leg.region[v] && leg.from_tip[v] < level)
        .map(|v| positions[v])
        .max_by(|a, b| {
            a.distance_squared(knee)
                .total_cmp(&b.distance_squared(knee))
        })
        .unwrap_or(leg.tip_point)
}

/// Indices into `BodyParts::limbs` of the arms and of the legs, left first.
struct Sides {
    arms: [usize; 2],
    legs: [usize; 2],
}

/// Limbs `a` and `b`, left first: each limb takes the side its root (where
/// it leaves the trunk) lies on.
fn left_then_right(limbs: &[Limb], left: Vec3, a: usize, b: usize) -> [usize; 2] {
    if (limbs[a].root - limbs[b].root).dot(left) >= 0.0 {
        [a, b]
    } else {
        [b, a]
    }
}

/// A point out to one side of the trunk. Shoulders and hips sit at fixed
/// places on the trunk, out to either side: they are pivots, so they do not
/// follow where the arm or thigh points.
fn lateral(base: Vec3, side: Vec3, sign: f32, fraction: f32, torso_length: f32) -> Vec3 {
    base + side * sign * fraction * torso_length
}

/// The two shoulders, in the order of the arms in `BodyParts::limbs`.
fn shoulders(
    parts: &BodyParts,
    line: &TrunkLine,
    trunk: &Trunk,
    left: Vec3,
    sides: &Sides,
) -> [Vec3; 2] {
    use proportion::*;
    let (limbs, up, torso_length) = (parts.limbs, trunk.up, trunk.torso_length);
    let arm_left = sides.arms;
    let flat = |v: Vec3| v - up * v.dot(up);
    let shoulder_base = line
        .at(SHOULDER_OF_ARMPIT * line.armpit)
        .unwrap_or(trunk.neck);
    // The shoulders' line also follows the arms' roots: a trunk that twists
    // or bends sideways turns the shoulders away from the feet's frame. Half
    // and half, since either alone can be thrown (the roots by a shoulder
    // pad, the feet by a kick); on the bench the mix comes closer than either.
    let between_arms = flat(limbs[arm_left[0]].root - limbs[arm_left[1]].root);
    let shoulder_side = (left + between_arms.normalize_or_zero())
        .try_normalize()
        .unwrap_or(left);
    let mut shoulders = [Vec3::ZERO; 2];
    shoulders[arm_left[0]] = lateral(
        shoulder_base,
        shoulder_side,
        1.0,
        SHOULDER_LATERAL,
        torso_length,
    );
    shoulders[arm_left[1]] = lateral(
        shoulder_base,
        shoulder_side,
        -1.0,
        SHOULDER_LATERAL,
        torso_length,
    );
    // Then each is moved onto its upper arm's axis, where the arm gives one
    // (see [`on_upper_arm`]).
    for (arm, shoulder) in shoulders.iter_mut().enumerate() {
        if let Some(p) = on_upper_arm(&limbs[arm], *shoulder, parts.body_length) {
            // At most a quarter of the trunk's length: an axis that would move
            // it farther is more likely thrown (by a shoulder pad, or a bend
            // near the armpit) than right.
            let step = (p - *shoulder).clamp_length_max(SHOULDER_MOVE_MAX * torso_length);
            *shoulder += step;
        }
    }
    shoulders
}

/// The two hips, in the order of the legs in `BodyParts::limbs`.
fn hips(limbs: &[Limb], trunk: &Trunk, left: Vec3, sides: &Sides) -> [Vec3; 2] {
    use proportion::*;
    let leg_left = sides.legs;
    let hip_base = trunk.pelvis + trunk.up * HIP_HEIGHT * trunk.torso_length;
    let mut hips = [Vec3::ZERO; 2];
    hips[leg_left[0] - 2] = lateral(hip_base, left, 1.0, HIP_LATERAL, trunk.torso_length);
    hips[leg_left[1] - 2] = lateral(hip_base, left, -1.0, HIP_LATERAL, trunk.torso_length);
    // The thigh is about as long as the shank (on every rig measured the knee
    // is 0.48-0.51 of the way from the ankle to the hip), which gives a second
    // hip: at the shank's length from the knee, towards the first. The trunk's
    // levels can be thrown by a skirt of armour plates or a bent trunk, the
    // second hip by a misplaced knee or ankle; each hip moves HIP_BY_THIGH of
    // the way to its second, the mix that is closest on the bench.
    for (leg, hip) in hips.iter_mut().enumerate() {
        let (knee, ankle) = (
            limbs[leg + 2].proximal.position,
            limbs[leg + 2].distal.position,
        );
        let by_thigh = knee + (*hip - knee).normalize_or_zero() * knee.distance(ankle);
        *hip = hip.lerp(by_thigh, HIP_BY_THIGH);
    }
    hips
}

/// The top of the head: the point of the head (above the neck's level)
/// farthest along the line from the chest to the head. The extremity the
/// geodesics found is the head's farthest point from the body's middle,
/// which on a helmet with a visor, or a face with a long chin, can be the chin.
fn head_top(parts: &BodyParts, trunk: &Trunk, armpit: f32) -> Vec3 {
    let dir = (trunk.head - trunk.chest)
        .try_normalize()
        .unwrap_or(trunk.up);
    let neck_level = proportion::NECK_OF_ARMPIT * armpit;
    parts
        .positions
        .iter()
        .zip(parts.from_head)
        .filter(|(_, f)| **f < neck_level)
        .map(|(p, _)| *p)
        .max_by(|a, b| {
            (*a - trunk.neck)
                .dot(dir)
                .total_cmp(&(*b - trunk.neck).dot(dir))
        })
        .unwrap_or(parts.head_top)
}

/// All 22 joints in [`JOINT_NAMES`](super::JOINT_NAMES) order.
fn named_joints(
    parts: &BodyParts,
    trunk: &Trunk,
    head_top: Vec3,
    shoulders: &[Vec3; 2],
    hips: &[Vec3; 2],
    sides: &Sides,
) -> [Vec3; 22] {
    let limbs = parts.limbs;
    let tip = |i: usize| limbs[i].tip_point;
    let mut joints = [Vec3::ZERO; 22];
    let mut set = |name: &str, p: Vec3| {
        if let Some(i) = joint_index(name) {
            joints[i] = p;
        }
    };
    set("pelvis", trunk.pelvis);
    set("spine", trunk.spine);
    set("chest", trunk.chest);
    set("neck", trunk.neck);
    set("head", trunk.head);
    set("head_top", head_top);
    for (side, (arm, leg)) in ["l", "r"]
        .iter()
        .zip(sides.arms.iter().zip(sides.legs.iter()))
    {
        let (a, l) = (&limbs[*arm], &limbs[*leg]);
        set(&format!("shoulder_{side}"), shoulders[*arm]);
        let elbow = if parts.elbows_by_proportion {
            elbow(a, shoulders[*arm])
        } else {
            a.proximal.position
        };
        set(&format!("elbow_{side}"), elbow);
        set(&format!("wrist_{side}"), a.distal.position);
        set(&format!("hand_tip_{side}"), tip(*arm));
        set(&format!("hip_{side}"), hips[*leg - 2]);
        set(&format!("knee_{side}"), l.proximal.position);
        set(&format!("ankle_{side}"), l.distal.position);
        set(&format!("toe_tip_{side}"), tip(*leg));
    }
    joints
}

/// The name of each of `BodyParts::limbs`: `arm_l`, `arm_r`, `leg_l` or `leg_r`.
fn limb_names(sides: &Sides) -> [&'static str; 4] {
    let mut limb_names = [""; 4];
    limb_names[sides.arms[0]] = "arm_l";
    limb_names[sides.arms[1]] = "arm_r";
    limb_names[sides.legs[0]] = "leg_l";
    limb_names[sides.legs[1]] = "leg_r";
    limb_names
}

/// A joint whose limb's centreline does not reach its search range was placed
/// by proportion alone: say so. (A straight elbow placed by proportion, on a
/// full centreline, is the rule working as meant.) A limb cut free where it
/// rests on the body has an estimated tip: say that too.
fn limb_warnings(limbs: &[Limb], limb_names: [&'static str; 4]) -> Vec<String> {
    let mut warnings = Vec::new();
    for (limb, name) in limbs.iter().zip(limb_names) {
        let side = if name.ends_with('l') { "left" } else { "right" };
        let (limb_name, end, distal, proximal) = if name.starts_with("arm") {
            ("arm", "hand", "wrist", "elbow")
        } else {
            ("leg", "foot", "ankle", "knee")
        };
        if limb.ends_at_cut {
            warnings.push(format!(
                "the {side} {end} rests on the body: the {limb_name} was cut free there, and its {end} tip is an estimate"
            ));
        }
        for (choice, joint) in [(&limb.distal, distal), (&limb.proximal, proximal)] {
            if choice.section.is_none() && choice.rule != Rule::AtCut {
                warnings.push(format!(
                    "the {side} {joint} was placed by proportion: the isolines along that limb stop short of it"
                ));
            }
        }
    }
    warnings
}

/// Where a leg leaves the trunk, its knee, ankle and toe tip.
struct LegPoints {
    root: Vec3,
    knee: Vec3,
    ankle: Vec3,
    tip: Vec3,
}

/// The way the body faces, across `up`, not normalised. Two cues, both from
/// the legs: the feet point forward (a foot lifted, kicked back or on tiptoe
/// points mostly up or down, so each foot is weighed by how level it is), and
/// a bent knee sticks out forward of the line from the leg's root to its
/// ankle. Where the feet point opposite ways and the knees are bent, a foot
/// that points against the knees (a runner's back foot, kicked up behind) is
/// not heard: summed with it, the cues can turn a runner's forward 34
/// degrees to one side, enough to put its legs on the wrong sides. Feet
/// turned out in a V, knees straight, also point more than 90 degrees
/// apart, and both are heard.
fn forward_of_legs(legs: &[LegPoints; 2], up: Vec3) -> Vec3 {
    let flat = |v: Vec3| v - up * v.dot(up);
    let feet = legs.each_ref().map(|leg| {
        let foot = leg.tip - leg.ankle;
        let level = flat(foot);
        level * (level.length() / foot.length().max(f32::MIN_POSITIVE))
    });
    let knees: Vec3 = legs
        .iter()
        .map(|leg| flat(leg.knee - (leg.root + leg.ankle) * 0.5))
        .sum();
    let leg_length: f32 = legs.iter().map(|leg| leg.root.distance(leg.ankle)).sum();
    let knees_bent = knees.length() > KNEES_BENT * leg_length;
    let heard = |foot: Vec3| feet[0].dot(feet[1]) >= 0.0 || !knees_bent || foot.dot(knees) > 0.0;
    feet.into_iter().filter(|&f| heard(f)).sum::<Vec3>() + knees
}

/// Where an arm leaves the trunk, its elbow and its wrist.
struct ArmPoints {
    root: Vec3,
    elbow: Vec3,
    wrist: Vec3,
}

/// The way the body faces, as a bent elbow shows it, across `up`, not
/// normalised: an arm folds its forearm forward, so a bent elbow sticks out
/// backward of the line from the arm's root to its wrist (its bulge to the
/// side, along the line between the two arms' roots, is not heard: a hand
/// on the hip sticks its elbow out sideways, and that turned the hips of
/// the hands-on-hip test 3.3 % off). Heard only on an upper arm that hangs
/// down, [`ARM_HANGS`] or more below level: a raised arm folds any way
/// (hands behind the head), and the root lies under the shoulder, so an arm
/// held out level looks lower than it is (at 15°, a sitting chibi mannequin
/// of the varied bench turned round). It adds to the legs' cues and does
/// not outweigh long feet. Measured: the robot sitting turned right way
/// round (limb joints 21.2 → 4.5 %), a kneeling cartoon mannequin 28.5 →
/// 2.6 %; the realistic characters within 0.04 % of the height, the varied
/// mannequins rigged right unchanged.
fn elbows_point_back(arms: &[ArmPoints; 2], up: Vec3) -> Vec3 {
    let flat = |v: Vec3| v - up * v.dot(up);
    // Only the bulge across the body, front or back: an elbow also sticks
    // out to the side (a hand on the hip), which says nothing of the front.
    let side = flat(arms[0].root - arms[1].root).normalize_or_zero();
    let across = |v: Vec3| v - side * v.dot(side);
    arms.iter()
        .filter(|arm| {
            let upper = arm.elbow - arm.root;
            upper.dot(up) < -ARM_HANGS * upper.length()
        })
        .map(|arm| -across(flat(arm.elbow - (arm.root + arm.wrist) * 0.5)))
        .sum()
}

/// See [`elbows_point_back`]: the sine of the angle below level an upper arm
/// must hang at (30°).
const ARM_HANGS: f32 = 0.5;

/// See [`forward_of_legs`]: how far the knees stick out forward, summed over
/// both legs and as a share of the legs' summed length, before they count as
/// bent. The runner of the test is at 0.3, the soldier running on its proxy
/// at 0.18; straight legs are near 0.
const KNEES_BENT: f32 = 0.1;

#[cfg(test)]
mod tests {
    use super::*;

    /// An arm along +X from the hand tip at 0 to the shoulder at 0.6: its
    /// centreline has a section every 0.02, the wrist at 0.1 and a bend
    /// found at `bend_x`.
    fn arm(bend_x: f32, rule: Rule) -> Limb {
        use crate::centreline::Section;
        let sections: Vec<Section> = (1..30)
            .map(|k| Section {
                level: k as f32 * 0.02,
                centre: Vec3::new(k as f32 * 0.02, 0.0, 0.0),
                perimeter: 0.2,
                circularity: 0.9,
                loops: Vec::new(),
            })
            .collect();
        let choice = |x: f32, rule: Rule| crate::limbs::joints::JointChoice {
            position: Vec3::new(x, 0.0, 0.0),
            section: Some((x / 0.02).round() as usize - 1),
            rule,
            angle_deg: 180.0,
        };
        Limb {
            tip: 0,
            tip_point: Vec3::ZERO,
            ends_at_cut: false,
            from_tip: Vec::new(),
            region: Vec::new(),
            centreline: Centreline { sections },
            root: Vec3::new(0.58, 0.0, 0.0),
            distal: choice(0.1, Rule::CircularityRise),
            proximal: choice(bend_x, rule),
        }
    }

    #[test]
    fn a_shoulder_is_moved_onto_the_upper_arms_axis() {
        // The axis is y = z = 0; only the guess's place along it is kept.
        let guess = Vec3::new(0.55, 0.04, -0.03);
        let moved = on_upper_arm(&arm(0.3, Rule::TwoLines), guess, 1.0);
        assert!(moved.is_some_and(|p| p.distance(Vec3::new(0.55, 0.0, 0.0)) < 1e-4));
        // An upper arm with no sections past the elbow gives no axis.
        assert!(on_upper_arm(&arm(0.58, Rule::TwoLines), guess, 1.0).is_none());
    }

    #[test]
    fn a_straight_elbow_is_halfway_from_wrist_to_shoulder() {
        let shoulder = Vec3::new(0.6, 0.0, 0.0);
        let e = elbow(&arm(0.3, Rule::Proportion), shoulder);
        assert!(e.distance(Vec3::new(0.35, 0.0, 0.0)) < 1e-4, "{e}");
    }

    #[test]
    fn a_bent_elbow_is_the_mean_of_the_bend_and_the_halfway_point() {
        let shoulder = Vec3::new(0.6, 0.0, 0.0);
        let e = elbow(&arm(0.31, Rule::TwoLines), shoulder);
        assert!(e.distance(Vec3::new(0.33, 0.0, 0.0)) < 1e-4, "{e}");
        // A shoulder beyond the centreline's end leaves the bend alone.
        let far = Vec3::new(2.0, 0.0, 0.0);
        assert_eq!(
            elbow(&arm(0.31, Rule::TwoLines), far),
            Vec3::new(0.31, 0.0, 0.0)
        );
    }

    #[test]
    fn an_elbow_past_a_short_centreline_carries_the_forearm_on() {
        // The centreline ends at 0.58; the shoulder lies far beyond it. The
        // elbow is on the forearm's line (the x axis), as far from the
        // wrist (0.1) as from the shoulder: 0.52 from each.
        let mut short = arm(0.3, Rule::Proportion);
        short.proximal.section = None;
        let shoulder = Vec3::new(1.1, 0.0, 0.2);
        let e = elbow(&short, shoulder);
        assert!(e.distance(Vec3::new(0.62, 0.0, 0.0)) < 1e-4, "{e}");
        // A forearm whose line runs away from the shoulder says nothing of
        // the elbow: halfway from the wrist to the shoulder.
        let behind = Vec3::new(-0.9, 0.0, 0.2);
        let e = elbow(&short, behind);
        assert!(e.distance(Vec3::new(-0.4, 0.0, 0.1)) < 1e-4, "{e}");
        // Nor does a forearm traced too short to give a line (0.06 past the
        // wrist, of 1.02 to the shoulder).
        short.centreline.sections.truncate(8);
        let e = elbow(&short, shoulder);
        assert!(e.distance(Vec3::new(0.6, 0.0, 0.1)) < 1e-4, "{e}");
    }

    #[test]
    fn an_arm_parting_far_below_the_other_does_not_set_the_armpit() {
        assert!((trunk_armpit(0.6, 0.64, 1.2) - 0.62).abs() < 1e-6);
        assert!((trunk_armpit(0.7, 1.05, 1.18) - 0.7).abs() < 1e-6);
    }

    #[test]
    fn a_runner_faces_the_way_its_knees_bend_when_its_feet_disagree() {
        // Facing -z, y up, in mid-stride: the front leg reaches forward with
        // its foot level, the back one is bent with its foot kicked up
        // behind, pointing back and out. The feet and knees summed point
        // 19 degrees off.
        let up = Vec3::Y;
        let front = LegPoints {
            root: Vec3::new(0.08, 0.85, -0.1),
            knee: Vec3::new(0.08, 0.55, -0.3),
            ankle: Vec3::new(0.08, 0.15, -0.2),
            tip: Vec3::new(0.06, 0.05, -0.38),
        };
        let back = LegPoints {
            root: Vec3::new(-0.08, 0.85, 0.1),
            knee: Vec3::new(-0.08, 0.5, -0.05),
            ankle: Vec3::new(-0.08, 0.3, 0.3),
            tip: Vec3::new(-0.2, 0.22, 0.5),
        };
        let forward = forward_of_legs(&[front, back], up).normalize();
        let off = forward.angle_between(Vec3::NEG_Z).to_degrees();
        assert!(off < 10.0, "forward {forward:?} is {off:.0} degrees off");
    }

    #[test]
    fn bent_elbows_of_hanging_arms_point_back() {
        // Both upper arms hang down from roots at y = 1.4, the elbows bent
        // back to z = -0.1, the wrists forward at z = 0.2: forward is +Z.
        let arm = |x: f32| ArmPoints {
            root: Vec3::new(x, 1.4, 0.0),
            elbow: Vec3::new(x, 1.1, -0.1),
            wrist: Vec3::new(x, 1.0, 0.2),
        };
        let forward = elbows_point_back(&[arm(0.2), arm(-0.2)], Vec3::Y);
        assert!(forward.normalize().dot(Vec3::Z) > 0.99, "{forward}");
        // Raised arms, the elbows above the roots, are not heard.
        let raised = |x: f32| ArmPoints {
            root: Vec3::new(x, 1.4, 0.0),
            elbow: Vec3::new(x, 1.7, 0.1),
            wrist: Vec3::new(x, 1.8, -0.2),
        };
        assert_eq!(
            elbows_point_back(&[raised(0.2), raised(-0.2)], Vec3::Y),
            Vec3::ZERO
        );
    }

    #[test]
    fn feet_turned_out_in_a_v_face_forward() {
        // Knees straight, heels together, each foot turned out 60 degrees.
        let leg = |x: f32| LegPoints {
            root: Vec3::new(x, 0.85, 0.0),
            knee: Vec3::new(x, 0.5, 0.0),
            ankle: Vec3::new(x, 0.1, 0.0),
            tip: Vec3::new(x + x.signum() * 0.13, 0.0, -0.075),
        };
        let forward = forward_of_legs(&[leg(0.05), leg(-0.05)], Vec3::Y);
        assert!(forward.length() > 0.1, "{forward:?}");
        let off = forward.normalize().angle_between(Vec3::NEG_Z).to_degrees();
        assert!(off < 1.0, "{forward:?} is {off:.0} degrees off");
    }

    /// Four limbs of a figure facing -Z: arms hanging straight, legs straight
    /// at x = ±0.1 with the knee at 0.5 and the ankle at 0.1, each foot's
    /// tip at `tip` and another point of it at `other` (both relative to the
    /// ankle), and the positions their regions index.
    fn straight_figure(tip: Vec3, other: Vec3) -> (Vec<Vec3>, Vec<Limb>) {
        let mut positions = Vec::new();
        let mut limbs: Vec<Limb> = [0.2f32, -0.2]
            .map(|x| {
                let mut arm = arm(0.35, Rule::TwoLines);
                arm.root = Vec3::new(x, 1.4, 0.0);
                arm.proximal.position = Vec3::new(x, 1.1, 0.0);
                arm.distal.position = Vec3::new(x, 0.8, 0.0);
                arm
            })
            .into();
        for x in [0.1f32, -0.1] {
            let ankle = Vec3::new(x, 0.1, 0.0);
            let mut leg = arm(0.4, Rule::Waist);
            leg.root = Vec3::new(x, 0.85, 0.0);
            leg.proximal.position = Vec3::new(x, 0.5, 0.0);
            leg.distal.position = ankle;
            leg.tip_point = ankle + tip;
            // The tip, the other point of the foot, and the shin, each at
            // its distance from the tip.
            positions.extend([ankle + tip, ankle + other, Vec3::new(x, 0.3, 0.0)]);
            limbs.push(leg);
        }
        let n = positions.len();
        for (k, limb) in limbs.iter_mut().enumerate() {
            limb.region = (0..n).map(|v| k >= 2 && v / 3 == k - 2).collect();
            limb.from_tip = (0..n).map(|v| [0.0, 0.15, 0.3][v % 3]).collect();
        }
        (positions, limbs)
    }

    /// Left and right of a figure standing up +Y, its neck at 1.5 and its
    /// head top at 1.8, with `pieces` on it.
    fn sides_of(
        positions: &[Vec3],
        limbs: &[Limb],
        pieces: &[super::super::face::Piece],
    ) -> (Vec3, SidesDoubt) {
        let torso = Centreline::default();
        let parts = BodyParts {
            positions,
            head_top: Vec3::new(0.0, 1.8, 0.0),
            from_head: &[],
            limbs,
            torso: &torso,
            body_length: 1.8,
            leg_separation: 0.9,
            arm_separation: [0.4, 0.4],
            elbows_by_proportion: true,
            small_pieces: pieces,
        };
        let trunk = Trunk {
            pelvis: Vec3::new(0.0, 0.9, 0.0),
            spine: Vec3::new(0.0, 1.1, 0.0),
            chest: Vec3::new(0.0, 1.3, 0.0),
            neck: Vec3::new(0.0, 1.5, 0.0),
            head: Vec3::new(0.0, 1.6, 0.0),
            up: Vec3::Y,
            torso_length: 0.6,
        };
        // No surface above the neck: the head's middle is halfway from the
        // neck to the head top, (0, 1.65, 0).
        left_of(&parts, &trunk, 0.3, &mut Vec::new())
    }

    /// Two eyes on the head of [`sides_of`]'s figure, on its side `z`.
    fn eyes(z: f32) -> [super::super::face::Piece; 2] {
        [-0.05, 0.05].map(|x| super::super::face::Piece {
            centre: Vec3::new(x, 1.7, z),
            size: 0.03,
        })
    }

    #[test]
    fn a_round_foot_whose_tip_is_its_heel_leaves_the_sides_unsure() {
        // The tip found is the heel, behind the ankle (+Z); the toes, ahead
        // of it, lie farther from the knee: the two readings of the feet
        // disagree.
        let (positions, limbs) =
            straight_figure(Vec3::new(0.0, -0.1, 0.08), Vec3::new(0.0, -0.1, -0.1));
        let (_, doubt) = sides_of(&positions, &limbs, &[]);
        assert_eq!(doubt, SidesDoubt::FeetDisagree);
        // A long foot whose tip is its toes: the heel lies nearer the knee,
        // both readings agree, and the figure, facing -Z, has its left at -X.
        let (positions, limbs) =
            straight_figure(Vec3::new(0.0, -0.1, -0.2), Vec3::new(0.0, -0.1, 0.05));
        let (left, doubt) = sides_of(&positions, &limbs, &[]);
        assert_eq!(doubt, SidesDoubt::None);
        assert!(left.dot(Vec3::NEG_X) > 0.99, "{left}");
    }

    #[test]
    fn the_face_settles_what_the_feet_leave_open_and_doubts_what_they_agree_on() {
        // Feet whose tips are their heels: the face (eyes at -Z) sides with
        // the toes, and the figure faces -Z, its left at -X, without doubt.
        let (positions, limbs) =
            straight_figure(Vec3::new(0.0, -0.1, 0.08), Vec3::new(0.0, -0.1, -0.1));
        let (left, doubt) = sides_of(&positions, &limbs, &eyes(-0.1));
        assert_eq!(doubt, SidesDoubt::None);
        assert!(left.dot(Vec3::NEG_X) > 0.99, "{left}");
        // The same feet and a face at +Z: it sides with the tips.
        let (left, doubt) = sides_of(&positions, &limbs, &eyes(0.1));
        assert_eq!(doubt, SidesDoubt::None);
        assert!(left.dot(Vec3::X) > 0.99, "{left}");
        // Long feet that agree on -Z and a face at +Z: the feet are followed
        // and the sides doubted.
        let (positions, limbs) =
            straight_figure(Vec3::new(0.0, -0.1, -0.2), Vec3::new(0.0, -0.1, 0.05));
        let (left, doubt) = sides_of(&positions, &limbs, &eyes(0.1));
        assert_eq!(doubt, SidesDoubt::FaceAgainstFeet);
        assert!(left.dot(Vec3::NEG_X) > 0.99, "{left}");
        let (_, doubt) = sides_of(&positions, &limbs, &eyes(-0.1));
        assert_eq!(doubt, SidesDoubt::None);
    }

    #[test]
    fn feet_that_agree_are_heard() {
        // Knees straight (no cue), both feet pointing forward and a little out.
        let leg = |x: f32| LegPoints {
            root: Vec3::new(x, 0.85, 0.0),
            knee: Vec3::new(x, 0.5, 0.0),
            ankle: Vec3::new(x, 0.1, 0.0),
            tip: Vec3::new(1.5 * x, 0.0, -0.15),
        };
        let forward = forward_of_legs(&[leg(0.1), leg(-0.1)], Vec3::Y).normalize();
        assert!(
            forward.angle_between(Vec3::NEG_Z).to_degrees() < 1.0,
            "{forward:?}"
        );
    }
}
