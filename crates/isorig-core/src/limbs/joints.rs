//! Joints on a limb centreline.
//!
//! The paper's rule (Hao 2011): with `C_i` the centre of section `i`, the angle
//! between `C_{i-t} - C_i` and `C_{i+t} - C_i` is 180° on a straight stretch and
//! has a minimum at a bent joint. Where the smallest angle in a joint's search
//! range stays above the threshold the limb is straight there, and the section of
//! smallest circularity 4πS/C² marks the joint instead (mid-bone sections are
//! round, sections at a joint are not).
//!
//! Baselines from the paper's Table 1: circularity minima alone (Yu 2008) and the
//! perimeter minimum (Ju 2000).
//!
//! Each joint is searched within a range of distance from the limb's tip, given
//! in units of the body's own geodesic length (head to foot), since the
//! proportions of a human limb do not change with pose.

use crate::centreline::Centreline;
use glam::Vec3;

/// How a joint was chosen, for reporting and drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Rule {
    AngleMinimum,
    CircularityMinimum,
    PerimeterMinimum,
    /// Where the circularity rises to that of a round limb (see [`Criterion::TurnsRound`]).
    CircularityRise,
    /// Where the two straight runs of the centreline meet (see [`Criterion::TwoLinesThenAngle`]).
    TwoLines,
    /// The narrowest section of the range that is narrower than both its
    /// neighbours (see [`waist`]).
    Waist,
    /// Placed at the middle of its range: the limb is straight there, or its
    /// centreline does not reach the range.
    Proportion,
    /// At the end of a limb cut open where its hand or foot rests on the body
    /// (see [`crate::contacts`]).
    AtCut,
}

impl Rule {
    /// The rule's name, as `docs/rules.md` spells it (in the debug data).
    pub fn name(self) -> &'static str {
        match self {
            Rule::AngleMinimum => "AngleMinimum",
            Rule::CircularityMinimum => "CircularityMinimum",
            Rule::PerimeterMinimum => "PerimeterMinimum",
            Rule::CircularityRise => "CircularityRise",
            Rule::TwoLines => "TwoLines",
            Rule::Waist => "Waist",
            Rule::Proportion => "Proportion",
            Rule::AtCut => "AtCut",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointChoice {
    pub position: Vec3,
    /// Index of the chosen section.
    pub section: Option<usize>,
    pub rule: Rule,
    /// Angle at the chosen section, degrees (180 when not computed).
    pub angle_deg: f32,
}

/// Centreline angle at each section, degrees; 180 where the window does not fit.
pub fn angles_deg(line: &Centreline, window: usize) -> Vec<f32> {
    let points = line.points();
    let n = points.len();
    (0..n)
        .map(|i| {
            if i < window || i + window >= n {
                return 180.0;
            }
            let a = points[i - window] - points[i];
            let b = points[i + window] - points[i];
            match (a.try_normalize(), b.try_normalize()) {
                (Some(a), Some(b)) => a.dot(b).clamp(-1.0, 1.0).acos().to_degrees(),
                _ => 180.0,
            }
        })
        .collect()
}

/// Which quantity picks the joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Angle minimum, else circularity minimum (the paper).
    AngleThenCircularity {
        threshold_deg: f32,
    },
    /// The same, but the sharpest angle in the range counts as a bend only if
    /// it is sharper than its neighbours on both sides (those just outside the
    /// range included): a slope that runs on out of the range is the edge of
    /// a bend elsewhere (a knee pad at the top of the shin), not a joint,
    /// unless the slope ends within a window's length past the range in a
    /// bend sharper than 130°. With no bend, the limb's waist in the range
    /// (see [`waist`]) before the circularity minimum.
    BendThenCircularity {
        threshold_deg: f32,
    },
    /// Where two straight runs meet: the section that best splits the
    /// centreline from section `from` (the wrist) on into two straight runs
    /// (the upper one 1.5 times the lower's length), by least-squares lines;
    /// used if the runs meet at less than `threshold_deg`. Sturdier than the
    /// angle at one section where armour plates or folds make the centreline
    /// zigzag. Else the angle minimum, if below `angle_threshold_deg`; else the
    /// middle of the range (a straight elbow shows no mark).
    TwoLinesThenAngle {
        threshold_deg: f32,
        angle_threshold_deg: f32,
        from: usize,
    },
    Circularity,
    Perimeter,
    /// Where the limb turns round: the first section (from the tip) whose
    /// circularity reaches `threshold` and stays near it, then the narrowest of
    /// it and its two neighbours. Marks the wrist, where the flat hand meets
    /// the round forearm; the narrowest section alone can sit mid-forearm on
    /// stylised arms.
    TurnsRound {
        threshold: f32,
    },
}

/// An angle at which a limb is unmistakably bent at a joint (see
/// [`Criterion::BendThenCircularity`]).
const SHARP_BEND_DEG: f32 = 130.0;

/// Find a joint among the sections whose level lies in `range` (distance from the tip).
pub fn find_joint(
    line: &Centreline,
    range: (f32, f32),
    window: usize,
    criterion: Criterion,
) -> JointChoice {
    let angles = angles_deg(line, window);
    let in_range: Vec<usize> = (0..line.sections.len())
        .filter(|&i| (range.0..=range.1).contains(&line.sections[i].level))
        .collect();
    let Some(&first) = in_range.first() else {
        return proportional(line, range);
    };
    let arg_min = |key: &dyn Fn(usize) -> f32| {
        in_range
            .iter()
            .copied()
            .min_by(|&a, &b| key(a).total_cmp(&key(b)))
            .unwrap_or(first)
    };
    let (index, rule) = match criterion {
        Criterion::AngleThenCircularity { threshold_deg }
        | Criterion::BendThenCircularity { threshold_deg } => {
            let i = arg_min(&|i| angles[i]);
            let local_minimum = |i: usize| {
                let before = i.checked_sub(1).map_or(f32::INFINITY, |j| angles[j]);
                let after = angles.get(i + 1).copied().unwrap_or(f32::INFINITY);
                before >= angles[i] && after >= angles[i]
            };
            // The isorig knee's rule: a bend must be a local minimum, and a
            // straight limb's waist comes before its least round section.
            let isorig = matches!(criterion, Criterion::BendThenCircularity { .. });
            let bend = !isorig || local_minimum(i);
            // A slope that runs out of the range may end, within a window's
            // length, in a bend too sharp to be anything but the joint (the
            // range, measured in body lengths, falls short when a deep crouch
            // fuses the folded leg and shortens the body's geodesic length).
            let sharp_past_range = (!bend).then(|| {
                let mut j = i;
                for _ in 0..window {
                    if j + 1 < angles.len() && angles[j + 1] < angles[j] {
                        j += 1;
                    } else if j > 0 && angles[j - 1] < angles[j] {
                        j -= 1;
                    }
                }
                j
            });
            if let Some(j) =
                sharp_past_range.filter(|&j| local_minimum(j) && angles[j] < SHARP_BEND_DEG)
            {
                (j, Rule::AngleMinimum)
            } else if angles[i] < threshold_deg && bend {
                (i, Rule::AngleMinimum)
            } else if let Some(i) = isorig.then(|| waist(line, &in_range)).flatten() {
                (i, Rule::Waist)
            } else {
                (
                    arg_min(&|i| line.sections[i].circularity),
                    Rule::CircularityMinimum,
                )
            }
        }
        Criterion::TwoLinesThenAngle {
            threshold_deg,
            angle_threshold_deg,
            from,
        } => {
            let points = line.points();
            let best = in_range
                .iter()
                .filter_map(|&i| {
                    // The upper run reaches half again as far as the lower: an
                    // elbow near the end of the centreline still has a run
                    // beyond it long enough to show the bend.
                    let run = i.checked_sub(from)?;
                    let end = (i + run * 3 / 2).min(points.len() - 1);
                    if run < 3 || end < i + 3 {
                        return None;
                    }
                    let (lower, lower_residual) = line_fit(&points[from..=i])?;
                    let (upper, upper_residual) = line_fit(&points[i..=end])?;
                    // Both lines pointed away from the tip.
                    let lower = lower * lower.dot(points[i] - points[from]).signum();
                    let upper = upper * upper.dot(points[end] - points[i]).signum();
                    let angle = 180.0 - lower.dot(upper).clamp(-1.0, 1.0).acos().to_degrees();
                    let cost = (lower_residual + upper_residual) / (end - from + 1) as f32;
                    Some((cost, i, angle))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let sharpest = arg_min(&|i| angles[i]);
            match best {
                Some((_, i, angle)) if angle < threshold_deg => (i, Rule::TwoLines),
                _ if angles[sharpest] < angle_threshold_deg => (sharpest, Rule::AngleMinimum),
                _ => {
                    let middle = 0.5 * (range.0 + range.1);
                    (
                        arg_min(&|i| (line.sections[i].level - middle).abs()),
                        Rule::Proportion,
                    )
                }
            }
        }
        Criterion::Circularity => (
            arg_min(&|i| line.sections[i].circularity),
            Rule::CircularityMinimum,
        ),
        Criterion::Perimeter => (
            arg_min(&|i| line.sections[i].perimeter),
            Rule::PerimeterMinimum,
        ),
        Criterion::TurnsRound { threshold } => {
            let sections = &line.sections;
            let stays_round = |k: usize| {
                sections[k].circularity >= threshold
                    && in_range
                        .iter()
                        .filter(|&&j| j > k && j <= k + 3)
                        .all(|&j| sections[j].circularity >= threshold - 0.03)
            };
            match in_range.iter().copied().find(|&k| stays_round(k)) {
                Some(k) => {
                    let near = k.saturating_sub(1)..=(k + 1).min(sections.len() - 1);
                    let narrowest = near
                        .min_by(|&a, &b| sections[a].perimeter.total_cmp(&sections[b].perimeter));
                    (narrowest.unwrap_or(k), Rule::CircularityRise)
                }
                None => (arg_min(&|i| sections[i].perimeter), Rule::PerimeterMinimum),
            }
        }
    };
    JointChoice {
        position: matches!(rule, Rule::AngleMinimum)
            .then(|| across_gap(line, index))
            .flatten()
            .unwrap_or(line.sections[index].centre),
        section: Some(index),
        rule,
        angle_deg: angles[index],
    }
}

/// A straight limb's waist among the sections `in_range`: the narrowest
/// section narrower than the sections on either side of it (those just
/// outside the range count as neighbours). A straight knee shows no bend, and
/// its circularity hardly changes along the leg (0.93-0.96 on the realistic
/// avatar's legs, whose least round section was at the top of the calf, 11 %
/// of the height below the knee); a knee is the leg's waist between the
/// calf's bulge and the thigh. None on a limb of even or tapering width, which
/// has no waist.
fn waist(line: &Centreline, in_range: &[usize]) -> Option<usize> {
    let sections = &line.sections;
    in_range
        .iter()
        .copied()
        .filter(|&i| {
            let width = sections[i].perimeter;
            let before = i.checked_sub(1).map(|j| sections[j].perimeter);
            let after = sections.get(i + 1).map(|s| s.perimeter);
            before.is_some_and(|w| w > width) && after.is_some_and(|w| w > width)
        })
        .min_by(|&a, &b| sections[a].perimeter.total_cmp(&sections[b].perimeter))
}

/// Where levels are missing next to a bend (skipped because their isolines
/// run open, as at the rim of a boot round the soldier's ankle), the bend
/// lies in the gap: its middle, halfway between the sections on either side.
/// A gap is more than [`GAP_LEVELS`] times the usual spacing of levels.
fn across_gap(line: &Centreline, index: usize) -> Option<Vec3> {
    let sections = &line.sections;
    // The usual spacing: the median step between levels (a centreline
    // followed up past a contact may have levels of its own spacing).
    let mut steps: Vec<f32> = sections
        .windows(2)
        .map(|w| w[1].level - w[0].level)
        .collect();
    steps.sort_by(f32::total_cmp);
    let spacing = *steps.get(steps.len() / 2)?;
    if !(spacing > 0.0) {
        return None;
    }
    let gap = |a: usize, b: usize| sections[b].level - sections[a].level > GAP_LEVELS * spacing;
    let (a, b) = if index + 1 < sections.len() && gap(index, index + 1) {
        (index, index + 1)
    } else if index > 0 && gap(index - 1, index) {
        (index - 1, index)
    } else {
        return None;
    };
    Some(0.5 * (sections[a].centre + sections[b].centre))
}

/// See [`across_gap`].
const GAP_LEVELS: f32 = 2.5;

/// The least-squares line through `points`: its direction and the sum of
/// squared distances of the points from it. None for fewer than two points or
/// points all in one place.
pub(crate) fn line_fit(points: &[Vec3]) -> Option<(Vec3, f32)> {
    if points.len() < 2 {
        return None;
    }
    let centre = points.iter().copied().sum::<Vec3>() / points.len() as f32;
    let mut scatter = glam::Mat3::ZERO;
    for p in points {
        let d = *p - centre;
        scatter += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    // The largest eigenvector by power iteration, started from the chord
    // (already close to the answer on a limb).
    let mut direction = (points[points.len() - 1] - points[0]).try_normalize()?;
    for _ in 0..30 {
        direction = (scatter * direction).try_normalize()?;
    }
    let along = direction.dot(scatter * direction);
    let total = scatter.x_axis.x + scatter.y_axis.y + scatter.z_axis.z;
    Some((direction, (total - along).max(0.0)))
}

/// Fallback when the centreline does not reach the range: interpolate along what
/// there is, or give up with the last centre.
fn proportional(line: &Centreline, range: (f32, f32)) -> JointChoice {
    let target = 0.5 * (range.0 + range.1);
    let position = line
        .nearest(target)
        .map(|i| line.sections[i].centre)
        .unwrap_or(Vec3::ZERO);
    JointChoice {
        position,
        section: None,
        rule: Rule::Proportion,
        angle_deg: 180.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::centreline::Section;

    fn line_through(points: &[Vec3], circularity: &[f32]) -> Centreline {
        Centreline {
            sections: points
                .iter()
                .zip(circularity)
                .enumerate()
                .map(|(i, (p, c))| Section {
                    level: i as f32,
                    centre: *p,
                    perimeter: *c,
                    circularity: *c,
                    loops: Vec::new(),
                })
                .collect(),
        }
    }

    /// 21 points a unit apart: along x up to index `at`, then along `then`
    /// (a unit vector).
    fn turning_at(at: usize, then: Vec3) -> Vec<Vec3> {
        (0..=20)
            .map(|i| {
                let corner = Vec3::new(i.min(at) as f32, 0.0, 0.0);
                corner + then * i.saturating_sub(at) as f32
            })
            .collect()
    }

    #[test]
    fn a_right_angle_is_found_by_its_angle() {
        // Along x to (10, 0), then along y: the bend is at index 10.
        let points = turning_at(10, Vec3::Y);
        let line = line_through(&points, &[1.0; 21]);
        let angles = angles_deg(&line, 3);
        assert!((angles[10] - 90.0).abs() < 1e-3);
        let joint = find_joint(
            &line,
            (2.0, 18.0),
            3,
            Criterion::AngleThenCircularity {
                threshold_deg: 160.0,
            },
        );
        assert_eq!(joint.section, Some(10));
        assert_eq!(joint.rule, Rule::AngleMinimum);
    }

    #[test]
    fn a_bend_where_levels_are_missing_is_placed_in_the_gap() {
        // Along x to (10, 0), then along y, with the levels from 8 to 12
        // missing (their isolines ran open): the sharpest angle is at one
        // end of the gap, the bend is in its middle.
        let points = turning_at(10, Vec3::Y);
        let mut line = line_through(&points, &[1.0; 21]);
        line.sections.retain(|s| !(8.0 < s.level && s.level < 12.0));
        let rule = Criterion::AngleThenCircularity {
            threshold_deg: 160.0,
        };
        let joint = find_joint(&line, (2.0, 18.0), 3, rule);
        assert_eq!(joint.rule, Rule::AngleMinimum);
        let at = line.sections[joint.section.unwrap()].level;
        assert!(at == 8.0 || at == 12.0, "the sharpest angle is at {at}");
        // Halfway between (8, 0) and (10, 2).
        let expected = Vec3::new(9.0, 1.0, 0.0);
        assert!(
            joint.position.distance(expected) < 1e-4,
            "{:?}",
            joint.position
        );
        // Without the gap, the section itself.
        let whole = line_through(&points, &[1.0; 21]);
        let joint = find_joint(&whole, (2.0, 18.0), 3, rule);
        assert_eq!(joint.position, points[10]);
    }

    #[test]
    fn two_straight_runs_meet_at_the_bend_even_on_a_zigzag() {
        // Along x to (10, 0), then along y, with a zigzag of ±0.6 on every
        // point: local angles are all small, the two runs still meet at 10.
        let points: Vec<Vec3> = (0..=20)
            .map(|i| {
                let wiggle = if i % 2 == 0 { 0.6 } else { -0.6 };
                if i <= 10 {
                    Vec3::new(i as f32, wiggle, 0.0)
                } else {
                    Vec3::new(10.0 + wiggle, (i - 10) as f32, 0.0)
                }
            })
            .collect();
        let line = line_through(&points, &[1.0; 21]);
        let criterion = Criterion::TwoLinesThenAngle {
            threshold_deg: 160.0,
            angle_threshold_deg: 170.0,
            from: 2,
        };
        let joint = find_joint(&line, (6.0, 14.0), 3, criterion);
        assert_eq!(joint.rule, Rule::TwoLines);
        assert!(
            joint.section.is_some_and(|i| (9..=11).contains(&i)),
            "{joint:?}"
        );
        // A straight limb is not bent: the middle of the range.
        let straight: Vec<Vec3> = (0..=20).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
        let joint = find_joint(
            &line_through(&straight, &[1.0; 21]),
            (6.0, 14.0),
            3,
            criterion,
        );
        assert_eq!((joint.rule, joint.section), (Rule::Proportion, Some(10)));
    }

    #[test]
    fn a_bend_outside_the_range_is_not_taken_at_the_ranges_edge() {
        // Bent at 5 (outside the range 7..12), straight from there on; the
        // angle falls towards 5 across the range's lower edge.
        let points = turning_at(5, Vec3::new(0.8, 0.6, 0.0));
        let mut circularity = [0.9f32; 21];
        circularity[10] = 0.6;
        let mut line = line_through(&points, &circularity);
        // Of even width: no waist to take before the least round section.
        line.sections.iter_mut().for_each(|s| s.perimeter = 1.0);
        let angles = angles_deg(&line, 3);
        assert!(
            angles[7] < 175.0,
            "the slope reaches into the range: {}",
            angles[7]
        );
        let paper = Criterion::AngleThenCircularity {
            threshold_deg: 175.0,
        };
        assert_eq!(find_joint(&line, (7.0, 12.0), 3, paper).section, Some(7));
        let bend = Criterion::BendThenCircularity {
            threshold_deg: 175.0,
        };
        let joint = find_joint(&line, (7.0, 12.0), 3, bend);
        assert_eq!(
            (joint.section, joint.rule),
            (Some(10), Rule::CircularityMinimum)
        );
        // A right angle just past the range is the joint all the same.
        let mut line = line_through(&turning_at(13, Vec3::Y), &circularity);
        line.sections.iter_mut().for_each(|s| s.perimeter = 1.0);
        let joint = find_joint(&line, (7.0, 12.0), 3, bend);
        assert_eq!((joint.section, joint.rule), (Some(13), Rule::AngleMinimum));
    }

    #[test]
    fn a_straight_knee_is_the_legs_waist() {
        // A straight leg from the toes (0) up: the calf bulges round 6, the
        // knee is narrowest at 9, the thigh widens from there; the least
        // round section is on the calf, at 7.
        let points: Vec<Vec3> = (0..=20).map(|i| Vec3::new(0.0, i as f32, 0.0)).collect();
        let perimeter = [
            0.5, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 0.95, 0.9, 0.85, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5,
            1.6, 1.7, 1.8, 1.9,
        ];
        let mut line = line_through(&points, &[0.95; 21]);
        line.sections[7].circularity = 0.93;
        for (s, w) in line.sections.iter_mut().zip(perimeter) {
            s.perimeter = w;
        }
        let bend = Criterion::BendThenCircularity {
            threshold_deg: 170.0,
        };
        let joint = find_joint(&line, (5.0, 12.0), 3, bend);
        assert_eq!((joint.section, joint.rule), (Some(9), Rule::Waist));
        // A leg widening evenly all the way up has no waist: the least round.
        for (i, s) in line.sections.iter_mut().enumerate() {
            s.perimeter = 0.5 + 0.1 * i as f32;
        }
        let joint = find_joint(&line, (5.0, 12.0), 3, bend);
        assert_eq!(
            (joint.section, joint.rule),
            (Some(7), Rule::CircularityMinimum)
        );
    }

    #[test]
    fn a_straight_limb_falls_back_to_circularity() {
        let points: Vec<Vec3> = (0..=20).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
        let mut circularity = [0.9f32; 21];
        circularity[7] = 0.6;
        circularity[15] = 0.5; // outside the range
        let line = line_through(&points, &circularity);
        let joint = find_joint(
            &line,
            (3.0, 12.0),
            3,
            Criterion::AngleThenCircularity {
                threshold_deg: 160.0,
            },
        );
        assert_eq!(joint.section, Some(7));
        assert_eq!(joint.rule, Rule::CircularityMinimum);
        let joint = find_joint(&line, (3.0, 12.0), 3, Criterion::Perimeter);
        assert_eq!(joint.rule, Rule::PerimeterMinimum);
    }
}
