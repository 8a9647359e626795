//! Limbs that end at a cut: a hand (or foot) resting on the body is cut off
//! just short of it ([`crate::contacts`]), and its limb ends there.

use super::joints::{JointChoice, Rule};
use super::rules::Rules;
use super::{limb_span, place_joints, Limb};
use crate::features::FeatureFields;
use crate::TriMesh;
use glam::Vec3;

/// A hand (or foot) resting on the body is cut off just short of it (see
/// [`contacts`]), and its limb ends at the cut. Its distances from the tip
/// then lack the hand's length, and its joints would be searched too near
/// the end: count them from where the hand's end would be, put the wrist at
/// the cut, and the hand's end a hand's length past it, along the forearm.
pub fn end_cut_limbs(
    surface: &TriMesh,
    fields: &FeatureFields,
    limbs: &mut [Limb],
    on_cut: &[bool],
    rules: &Rules,
) {
    let length = fields.body_length;
    // Where each limb ends at a cut: the centre of the cut's vertices near its tip.
    let ends: Vec<Option<Vec3>> = limbs
        .iter()
        .map(|limb| {
            let cut: Vec<Vec3> = (0..surface.positions.len())
                .filter(|&v| on_cut[v] && limb.from_tip[v] < CUT_NEAR_TIP * length)
                .map(|v| surface.positions[v])
                .collect();
            (!cut.is_empty()).then(|| cut.iter().sum::<Vec3>() / cut.len() as f32)
        })
        .collect();
    let spans: Vec<f32> = limbs.iter().map(limb_span).collect();
    for (i, limb) in limbs.iter_mut().enumerate() {
        let Some(end) = ends[i] else {
            continue;
        };
        let is_arm = i < 2;
        let whole = if is_arm { CUT_HAND } else { CUT_FOOT } * length;
        // How much the cut took off: the limb on the other side tells, if it
        // is whole; for an arm, else the legs do. A hand on a hip loses about
        // all of itself; two hands joined are cut between them, and keep most.
        let other = i ^ 1;
        let legs_whole = ends[2].is_none() && ends[3].is_none();
        let reference = if ends[other].is_none() {
            Some(spans[other])
        } else if is_arm && legs_whole {
            Some(ARM_TO_LEG * 0.5 * (spans[2] + spans[3]))
        } else {
            None
        };
        // It may have taken some of the forearm too (the ring lies where the
        // head's paths meet); up to the whole hand, the levels say where the
        // joints lie from the tip.
        let taken = reference.map_or(whole, |r| (r - spans[i]).clamp(0.0, MOST_TAKEN * whole));
        let missing = taken.min(whole);
        for section in &mut limb.centreline.sections {
            section.level += missing;
        }
        place_joints(limb, is_arm, length, rules);
        if missing > 0.5 * whole {
            limb.distal = JointChoice {
                position: end,
                section: None,
                rule: Rule::AtCut,
                angle_deg: 180.0,
            };
        }
        // The end goes on along the last stretch before the cut.
        let back = limb
            .centreline
            .sections
            .iter()
            .find(|s| s.level >= missing + CUT_DIRECTION * length)
            .map_or(limb.proximal.position, |s| s.centre);
        let along = (end - back).normalize_or_zero();
        // Past the whole hand, the wrist was cut off too: it goes on past
        // the cut by what the cut took beyond the hand.
        if taken > whole {
            limb.distal.position = end + along * (taken - whole);
        }
        limb.tip_point = end + along * taken;
        limb.ends_at_cut = true;
    }
}

/// How near a limb's tip (body lengths) a cut must be to be its end.
const CUT_NEAR_TIP: f32 = 0.05;
/// Tip to wrist and toe to ankle, in body lengths (the middle of the ranges
/// measured on artist rigs, see [`super::rules`]).
const CUT_HAND: f32 = 0.12;
const CUT_FOOT: f32 = 0.13;
/// An arm's length over a leg's, as [`limb_span`] measures them (bench rigs
/// and the mannequin standing: 0.61–0.79).
const ARM_TO_LEG: f32 = 0.7;
/// The most a cut is taken to have cut off a limb, in hand (foot) lengths
/// ([`CUT_HAND`], [`CUT_FOOT`]). On the mannequin with one hand on its hip the
/// other arm says 1.04 (the wrist lies 1 cm past the cut, 1.7 % of height
/// off on the fine figure); with both, the legs say 0.7-0.9.
const MOST_TAKEN: f32 = 2.0;
/// How far back from the cut the direction of the limb's end is taken.
const CUT_DIRECTION: f32 = 0.06;
