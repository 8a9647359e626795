//! The four limbs: each one's region, centreline and joints, arms first.
//!
//! A limb's region is what lies beyond the level where it leaves the trunk in
//! the head's field ([`isolines::region_beyond`]); its centreline runs through
//! the centres of its own tip's isolines ([`centreline::trace`]); its joints
//! are chosen on that centreline by the method's rules ([`rules`], [`joints`]).
//! Legs pressed together are followed up through their contact ([`fused`]),
//! and a limb whose hand rests on the body ends at the cut ([`cut_ends`]).

pub mod cut_ends;
pub mod joints;
pub mod rules;

use crate::centreline::{self, Centreline};
use crate::error::Error;
use crate::features::FeatureFields;
use crate::fused;
use crate::geodesic::Geodesic;
use crate::isolines;
use crate::TriMesh;
use glam::Vec3;
use joints::{Criterion, JointChoice};
use rules::Rules;

/// The limbs, in the order used inside the pipeline: two arms then two legs,
/// same-side pairs at the same index (sides are decided at the end).
pub struct Limb {
    pub tip: u32,
    /// Where the limb's end is: the tip vertex, or, on a limb cut open where
    /// its hand or foot rests on the body, an estimate past the cut.
    pub tip_point: Vec3,
    /// The limb was cut free where its hand or foot rests on the body.
    pub ends_at_cut: bool,
    /// Distance from the limb's tip.
    pub from_tip: Vec<f32>,
    /// Vertices of the limb: beyond its separation level in the head's field.
    pub region: Vec<bool>,
    pub centreline: Centreline,
    /// Centre of the head isoline where the limb leaves the torso.
    pub root: Vec3,
    /// Distal joint (wrist, ankle) and proximal joint (elbow, knee).
    pub distal: JointChoice,
    pub proximal: JointChoice,
}

/// The four limbs' regions, centrelines and joints, arms first. Refuses (as
/// not a human) a body whose two arms or two legs differ in length by more than
/// a person's do: on a surface where a hand touches the head or a hip the
/// extremities can be misnamed, and another surface may do better.
/// Also returns the head-field level of the crotch, where the legs join the trunk.
/// Legs pressed together are followed up through their contact only on a
/// surface of `one_piece`: on separate shells joined by bridges the isolines
/// are broken into plates and show no waist worth cutting.
pub fn trace_limbs(
    surface: &TriMesh,
    geodesic: &Geodesic,
    fields: &FeatureFields,
    one_piece: bool,
    step: f32,
    rules: &Rules,
) -> Result<(Vec<Limb>, f32), Error> {
    let neighbours = |v: u32| geodesic.neighbours(v).iter().map(|e| e.0);
    let e = fields.extremities;
    let tips = [e.hands[0], e.hands[1], e.feet[0], e.feet[1]];
    let separations = [
        fields.arm_separation[0],
        fields.arm_separation[1],
        fields.leg_separation,
        fields.leg_separation,
    ];
    let mut limbs = Vec::with_capacity(4);
    for (i, (&tip, &separation)) in tips.iter().zip(&separations).enumerate() {
        let from_tip = if i < 2 {
            fields.from_hands[i].clone()
        } else {
            fields.from_feet[i - 2].clone()
        };
        // The region just beyond the separation: a hair above it, so the other
        // limb (legs join each other exactly there) is not included.
        let region =
            isolines::region_beyond(neighbours, &fields.from_head, tip, separation + 0.5 * step);
        let reach = if rules.reach_past_region {
            limb_reach(&region, &from_tip, neighbours)
        } else {
            region.clone()
        };
        limbs.push(trace_limb(
            surface, fields, tip, from_tip, region, &reach, separation, step, rules,
        ));
    }
    let crotch = if one_piece {
        follow_fused_legs(surface, fields, &mut limbs[2..], step)
    } else {
        fields.leg_separation
    };
    for (i, limb) in limbs.iter_mut().enumerate() {
        place_joints(limb, i < 2, fields.body_length, rules);
    }
    for leg in &mut limbs[2..] {
        if let Some(toes) = toes(surface, leg) {
            leg.tip_point = toes;
        }
    }
    Ok((limbs, crotch))
}

/// Which pair of limbs, `arms` or `legs`, differ in span past
/// [`LIMBS_DIFFER`], if either does (the four limbs as [`trace_limbs`]
/// gives them: two arms, then two legs).
pub fn unlike(limbs: &[Limb]) -> Option<&'static str> {
    [([0, 1], "arms"), ([2, 3], "legs")]
        .into_iter()
        .find(|(pair, _)| {
            let (a, b) = (limb_span(&limbs[pair[0]]), limb_span(&limbs[pair[1]]));
            a.max(b) > LIMBS_DIFFER * a.min(b)
        })
        .map(|(_, name)| name)
}

/// Two arms, or two legs, whose spans differ by more than this factor are
/// refused as misnamed ends ([`crate::error::Refusal::LimbsDiffer`]), so another surface
/// is tried (ends a person marked are kept aside instead, in case no
/// surface does better: see `crate::pipeline::trace`). No measurement is
/// recorded for it; the plausibility model's
/// `Cue::LegsDiffer` judges the same spans, `Cue::ArmsDiffer` barely at
/// this size (see `docs/rules.md`).
const LIMBS_DIFFER: f32 = 1.8;

/// Where a foot's toes are, when they are not where its tip was found. The
/// tip is the foot's point farthest from the body's middle, which on a short
/// foot (a chibi's, a cartoon boy's) can be its heel; the ankle stands over
/// the back of a foot, so its toes are the point beyond the ankle farthest
/// from it. Only a point clearly farther ([`TOES_FARTHER`]) moves the tip:
/// on a long foot the tip found is the toes already.
fn toes(surface: &TriMesh, leg: &Limb) -> Option<Vec3> {
    let ankle = leg.distal.position;
    let level = leg.centreline.sections.get(leg.distal.section?)?.level;
    let (far, at) = (0..surface.positions.len())
        .filter(|&v| leg.region[v] && leg.from_tip[v] <= level)
        .map(|v| (surface.positions[v].distance(ankle), surface.positions[v]))
        .fold(
            (0.0f32, ankle),
            |best, x| if x.0 > best.0 { x } else { best },
        );
    (far > TOES_FARTHER * leg.tip_point.distance(ankle)).then_some(at)
}

/// How much farther from the ankle than the tip found the toes must lie to
/// move it: a heel found as the tip lies at half the toes' distance or less.
const TOES_FARTHER: f32 = 1.25;

/// The part of the surface a limb's centreline may follow: its region, and
/// beyond it the upper arm up towards the armpit, or the thigh up towards
/// the crotch.
///
/// The head's isoline where a limb leaves the trunk runs across it at a
/// slant: from the armpit it climbs the arm's outer side, since the head's
/// field comes down over the shoulder (and from the crotch, the outer side of
/// a thigh that is spread or lifted). On an arm held out this cuts little;
/// on a raised arm, or under a shoulder pad, it leaves the region no upper
/// arm at all, and the centreline stops at the elbow. The limb's own field
/// cuts it square, so the region is grown, over vertices outside it, up to
/// the tip's distance that lies LIMB_REACH of the way from the nearest to the
/// farthest point of its border (the armpit, the crotch). Short of them,
/// since the tip's isolines there start to take in the trunk.
fn limb_reach<I: IntoIterator<Item = u32>>(
    region: &[bool],
    from_tip: &[f32],
    neighbours: impl Fn(u32) -> I,
) -> Vec<bool> {
    let mut reach = region.to_vec();
    let border: Vec<u32> = (0..region.len() as u32)
        .filter(|&v| region[v as usize] && neighbours(v).into_iter().any(|w| !region[w as usize]))
        .collect();
    let (nearest, farthest) = border
        .iter()
        .map(|&v| from_tip[v as usize])
        .filter(|d| d.is_finite())
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    if border.is_empty() || !nearest.is_finite() {
        return reach;
    }
    let limit = nearest + LIMB_REACH * (farthest - nearest);
    let mut stack = border;
    while let Some(v) = stack.pop() {
        for w in neighbours(v) {
            if !reach[w as usize] && from_tip[w as usize] <= limit {
                reach[w as usize] = true;
                stack.push(w);
            }
        }
    }
    reach
}

/// How far a limb's centreline may reach past its region, as a fraction of
/// the way from its border's nearest point to the tip to its farthest.
/// Measured on the bench and the mannequin (0.5 and 1.0 do a little worse).
const LIMB_REACH: f32 = 0.7;

#[allow(clippy::too_many_arguments)]
fn trace_limb(
    surface: &TriMesh,
    fields: &FeatureFields,
    tip: u32,
    from_tip: Vec<f32>,
    region: Vec<bool>,
    // Where the centreline may run: the region, or more (see [`limb_reach`]).
    reach: &[bool],
    separation: f32,
    step: f32,
    rules: &Rules,
) -> Limb {
    let within = |inside: &[bool]| -> Vec<usize> {
        (0..surface.triangles.len())
            .filter(|&t| surface.triangles[t].iter().all(|&v| inside[v as usize]))
            .collect()
    };
    let triangles = within(reach);
    let tip_head = fields.from_head[tip as usize];
    // Yu 2008 cuts the limbs with the head's isolines.
    let centreline = if rules.head_isolines {
        let towards_root: Vec<f32> = fields.from_head.iter().map(|f| tip_head - f).collect();
        centreline::trace(
            surface,
            &towards_root,
            &triangles,
            step,
            tip_head - separation,
        )
    } else {
        centreline::trace(surface, &from_tip, &triangles, step, f32::INFINITY)
    };
    // Root: centre of the head isoline just beyond the separation, around this limb.
    let root_loops = isolines::extract(
        surface,
        &fields.from_head,
        separation + step,
        within(&region),
    );
    let root = root_loops
        .iter()
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .map(|l| l.centre())
        .or_else(|| centreline.sections.last().map(|s| s.centre))
        .unwrap_or(surface.positions[tip as usize]);
    let unplaced = JointChoice {
        position: root,
        section: None,
        rule: joints::Rule::Proportion,
        angle_deg: 180.0,
    };
    Limb {
        tip,
        tip_point: surface.positions[tip as usize],
        ends_at_cut: false,
        from_tip,
        region,
        centreline,
        root,
        distal: unplaced,
        proximal: unplaced,
    }
}

/// Choose the limb's distal and proximal joint on its centreline.
pub fn place_joints(limb: &mut Limb, is_arm: bool, body_length: f32, rules: &Rules) {
    let (distal_rule, proximal_rule) = rules.joints(is_arm);
    let scaled = |r: (f32, f32)| (r.0 * body_length, r.1 * body_length);
    limb.distal = joints::find_joint(
        &limb.centreline,
        scaled(distal_rule.0),
        rules.window,
        distal_rule.1,
    );
    // A criterion that starts from the distal joint learns where it is.
    let mut proximal_criterion = proximal_rule.1;
    if let Criterion::TwoLinesThenAngle { from, .. } = &mut proximal_criterion {
        *from = limb.distal.section.unwrap_or(0);
    }
    limb.proximal = joints::find_joint(
        &limb.centreline,
        scaled(proximal_rule.0),
        rules.window,
        proximal_criterion,
    );
}

/// Legs pressed together (thighs or knees touching) part, in the head's field,
/// only below the contact. Follow both up through it (see [`fused`]), add what
/// was climbed to their centrelines, and return the level where they really
/// join the trunk: the crotch.
pub fn follow_fused_legs(
    surface: &TriMesh,
    fields: &FeatureFields,
    legs: &mut [Limb],
    step: f32,
) -> f32 {
    let [a, b] = legs else {
        return fields.leg_separation;
    };
    let climb = fused::Climb {
        step,
        max_climb: FUSED_LEG_CLIMB * fields.body_length,
        max_jump: FUSED_LEG_JUMP * step,
        look_past_contacts: fields.leg_separation > FUSED_LOW_PARTING * fields.body_length,
    };
    let followed = fused::follow_pair(
        surface,
        &fields.from_head,
        fields.leg_separation,
        [a.root, b.root],
        &climb,
    );
    for (leg, climbed) in [a, b].into_iter().zip(followed.sections) {
        let Some(last) = leg.centreline.sections.last() else {
            continue;
        };
        // Climbed sections carry head-field levels; along the limb they continue
        // the distance from the tip one step per level.
        let base = last.level;
        for (k, mut s) in climbed.into_iter().enumerate() {
            s.level = base + (k + 1) as f32 * step;
            leg.centreline.sections.push(s);
        }
    }
    // Thighs always stay pinched for a little above the level where they part
    // (about 0.02 body lengths on every bench body, the same measure the
    // trunk's proportions were fitted to): only a longer climb moves the crotch.
    let normal = FUSED_NORMAL_CLIMB * fields.body_length;
    (followed.join_level + normal).min(fields.leg_separation)
}

/// How far above the level where pressed-together legs part they are followed
/// (body lengths: knee to crotch is about 0.2), and how far a leg's centre may
/// move from one level to the next (isoline steps).
const FUSED_LEG_CLIMB: f32 = 0.3;
const FUSED_LEG_JUMP: f32 = 4.0;
const FUSED_NORMAL_CLIMB: f32 = 0.02;
/// Legs that part farther than this from the head (body lengths) may be
/// pressed together over a broad stretch: only then is a contact with no
/// waist looked past, which costs a few isoline cuts. On the bench's bodies
/// the legs part at 0.49–0.59; knees pressed together part near 0.75.
const FUSED_LOW_PARTING: f32 = 0.62;

/// A limb's length: the farthest its own region reaches from its tip.
pub fn limb_span(limb: &Limb) -> f32 {
    limb.region
        .iter()
        .zip(&limb.from_tip)
        .filter(|(inside, d)| **inside && d.is_finite())
        .fold(0.0f32, |m, (_, d)| m.max(*d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arm_cut_at_a_slant_reaches_up_its_outer_side() {
        // A ladder: the outer side a0..a9 (vertices 0..9) and the inner side
        // b0..b9 (10..19), rungs between them; the hand's distance is the
        // index along. The region is cut at a slant: a0..a3 and b0..b6.
        let neighbours = |v: u32| {
            let (side, k) = (v / 10, v % 10);
            let mut n = vec![(1 - side) * 10 + k];
            if k > 0 {
                n.push(v - 1);
            }
            if k < 9 {
                n.push(v + 1);
            }
            n
        };
        let from_hand: Vec<f32> = (0..20).map(|v| (v % 10) as f32).collect();
        let region: Vec<bool> = (0..20)
            .map(|v| if v < 10 { v <= 3 } else { v - 10 <= 6 })
            .collect();
        let reach = limb_reach(&region, &from_hand, neighbours);
        // The border runs from a3 (3) to b6 (6): the reach ends at 3 + 0.7 * 3.
        let grown: Vec<u32> = (0..20)
            .filter(|&v| reach[v as usize] && !region[v as usize])
            .collect();
        assert_eq!(grown, vec![4, 5]);
    }
}
