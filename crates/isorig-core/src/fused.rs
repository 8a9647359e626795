//! Limbs pressed together.
//!
//! Where two limbs touch (thighs pressed together, knees together, thigh
//! plates of armour overlapping), the surface joins them, and the head's
//! distance field sees them part only below the contact: the legs would start
//! at the knees, with no knee left to find and the crotch far too low. Above
//! that level the head's isolines still show two limbs: either as two loops, or
//! as one loop pinched in the middle like a figure eight. [`follow_pair`] climbs
//! from the level where the limbs part, one isoline step at a time, splitting a
//! pinched loop at its waist, and stops where the two limbs really join the
//! trunk: the first level whose loop has no waist. Where the contact is so
//! broad that its loop shows no waist either, it can look higher for the two
//! limbs apart again and join them straight across.

use crate::centreline::{section, Section};
use crate::isolines::{self, Isoline};
use crate::TriMesh;
use glam::Vec3;

/// A loop is pinched when its narrowest chord (between points at least a
/// quarter of the loop apart both ways) is shorter than this fraction of the
/// diameter of a circle of the same length (a circle measures 0.71). Two round
/// limbs pressed together measure 0.0–0.25; just above a crotch the loop
/// starts near 0.1 and passes 0.3 within a few levels (about 0.02 body
/// lengths, on every bench body), as the thighs merge into the pelvis.
pub const PINCH: f32 = 0.3;

/// Points a loop is resampled to before looking for its waist.
const SAMPLES: usize = 96;

/// What [`follow_pair`] found above the level where two limbs part.
#[derive(Debug, Clone, Default)]
pub struct Followed {
    /// One section per climbed level for each of the two limbs, lowest first.
    /// Their `level` is that of the head's field.
    pub sections: [Vec<Section>; 2],
    /// The highest head-field level at which the two limbs were still apart
    /// (the start level when nothing was climbed).
    pub join_level: f32,
}

/// How [`follow_pair`] climbs.
#[derive(Debug, Clone, Copy)]
pub struct Climb {
    /// Head-field distance between two levels.
    pub step: f32,
    /// How far above the start level to climb at most.
    pub max_climb: f32,
    /// How far a limb's centre may move from one level to the next.
    pub max_jump: f32,
    /// Where the two limbs cannot be told apart, look higher for them apart
    /// again (a broad contact); else stop there.
    pub look_past_contacts: bool,
}

/// Climb from `start_level` (the head-field level where the two limbs part)
/// towards the head one `step` at a time, following the two limbs last seen
/// near `tops` (their roots). A level is climbed while the two limbs show there
/// as two loops, or as one pinched loop, each within `max_jump` of the limb's
/// centre one level down.
pub fn follow_pair(
    mesh: &TriMesh,
    from_head: &[f32],
    start_level: f32,
    tops: [Vec3; 2],
    climb: &Climb,
) -> Followed {
    let Climb {
        step,
        max_climb,
        max_jump,
        look_past_contacts,
    } = *climb;
    let mut followed = Followed {
        join_level: start_level,
        ..Followed::default()
    };
    if !(step > 0.0) || !start_level.is_finite() {
        return followed;
    }
    // Levels climbed are start_level - k step, k = 1..=levels; each level cuts
    // only the triangles bucketed under it.
    let levels = (max_climb / step).ceil().max(0.0) as usize;
    let mut crossing: Vec<Vec<usize>> = vec![Vec::new(); levels + 1];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let f = tri.map(|v| from_head[v as usize]);
        if !f.iter().all(|x| x.is_finite()) {
            continue;
        }
        let (lo, hi) = (f[0].min(f[1]).min(f[2]), f[0].max(f[1]).max(f[2]));
        // Level start - k step lies in (lo, hi] for k in [first, last]; the
        // bounds are widened a little against rounding (a triangle that does
        // not cross a level gives no segment there anyway).
        let first = ((start_level - hi) / step - 0.01).ceil().max(1.0);
        let last = ((start_level - lo) / step + 0.01).floor();
        if last < first {
            continue;
        }
        for bucket in &mut crossing[(first as usize).min(levels + 1)..=(last as usize).min(levels)]
        {
            bucket.push(t);
        }
    }
    let loops_at = |level: f32| -> Vec<Isoline> {
        let k = ((start_level - level) / step).round() as usize;
        let Some(triangles) = crossing.get(k) else {
            return Vec::new();
        };
        // Cut exactly at the bucket's level, so no crossing triangle is missed.
        let level = start_level - k as f32 * step;
        let cut = isolines::extract(mesh, from_head, level, triangles.iter().copied());
        isolines::join_open(cut, step)
            .into_iter()
            .filter(|l| l.closed && l.points.len() >= 3)
            .collect()
    };
    let mut tops = tops;
    let mut level = start_level - step;
    while level > 0.0 && start_level - level <= max_climb {
        let found = two_limbs(&loops_at(level), tops, true).filter(|pair| {
            // The first level is taken as found: `tops` are only rough there.
            followed.sections[0].is_empty()
                || pair
                    .iter()
                    .zip(&tops)
                    .all(|(l, top)| l.centre().distance(*top) <= max_jump)
        });
        let (pair, skipped) = match found {
            Some(pair) => (pair, 0),
            None if followed.sections[0].is_empty() || !look_past_contacts => break,
            // Where the contact is broad, the loop round both limbs has no
            // waist; look a little higher for the two limbs apart again.
            None => {
                let highest = start_level - max_climb;
                match look_past_contact(&loops_at, level, highest, step, tops, &followed, max_jump)
                {
                    Some(found) => found,
                    None => break,
                }
            }
        };
        let top_level = level - skipped as f32 * step;
        for (k, l) in pair.into_iter().enumerate() {
            let found = section(top_level, vec![l]);
            // Across the contact, the limb runs straight between its two ends.
            if let Some(below) = followed.sections[k].last().cloned() {
                for i in 1..=skipped {
                    let t = i as f32 / (skipped + 1) as f32;
                    followed.sections[k].push(Section {
                        level: below.level - i as f32 * step,
                        centre: below.centre.lerp(found.centre, t),
                        perimeter: below.perimeter + t * (found.perimeter - below.perimeter),
                        circularity: below.circularity
                            + t * (found.circularity - below.circularity),
                        loops: Vec::new(),
                    });
                }
            }
            tops[k] = found.centre;
            followed.sections[k].push(found);
        }
        followed.join_level = top_level;
        level = top_level - step;
    }
    followed
}

/// Above a level where two pressed-together limbs could not be told apart,
/// the first level (not above `highest`) where they show as two
/// separate loops, each near where the limb would have climbed to and about
/// as long round as the limb was: the two loops and how many levels were skipped.
fn look_past_contact(
    loops_at: &dyn Fn(f32) -> Vec<Isoline>,
    level: f32,
    highest: f32,
    step: f32,
    tops: [Vec3; 2],
    followed: &Followed,
    max_jump: f32,
) -> Option<([Isoline; 2], usize)> {
    let perimeters = [0, 1].map(|k| followed.sections[k].last().map(|s| s.perimeter));
    for skipped in 1.. {
        let above = level - skipped as f32 * step;
        if above <= 0.0 || above < highest {
            return None;
        }
        let Some(pair) = two_limbs(&loops_at(above), tops, false) else {
            continue;
        };
        let reach = max_jump + skipped as f32 * step * 1.5;
        let plausible = pair
            .iter()
            .zip(&tops)
            .zip(&perimeters)
            .all(|((l, top), p)| {
                let ratio = l.length() / p.unwrap_or(f32::NAN);
                l.centre().distance(*top) <= reach && (0.6..=1.6).contains(&ratio)
            });
        if plausible {
            return Some((pair, skipped));
        }
    }
    None
}

/// The cross-sections of the two limbs at one level, in the order of `tops`:
/// the loops nearest each top when they differ, else (if `split`) the two
/// halves of their shared loop cut at its waist, if it has one.
fn two_limbs(loops: &[Isoline], tops: [Vec3; 2], split: bool) -> Option<[Isoline; 2]> {
    let nearest = |top: Vec3| {
        (0..loops.len()).min_by(|&a, &b| gap(&loops[a], top).total_cmp(&gap(&loops[b], top)))
    };
    let (a, b) = (nearest(tops[0])?, nearest(tops[1])?);
    if a != b {
        return Some([loops[a].clone(), loops[b].clone()]);
    }
    if !split {
        return None;
    }
    let [h0, h1] = split_at_waist(&loops[a])?;
    let straight = h0.centre().distance(tops[0]) + h1.centre().distance(tops[1]);
    let crossed = h0.centre().distance(tops[1]) + h1.centre().distance(tops[0]);
    Some(if straight <= crossed {
        [h0, h1]
    } else {
        [h1, h0]
    })
}

/// Distance from `p` to the nearest point of the loop.
fn gap(l: &Isoline, p: Vec3) -> f32 {
    l.points
        .iter()
        .map(|q| q.distance_squared(p))
        .fold(f32::INFINITY, f32::min)
        .sqrt()
}

/// The loop resampled to `n` points evenly spaced along its length.
fn resample(l: &Isoline, n: usize) -> Vec<Vec3> {
    let m = l.points.len();
    let total = l.length();
    if m < 2 || !(total > 0.0) {
        return l.points.clone();
    }
    let spacing = total / n as f32;
    let mut out = Vec::with_capacity(n);
    let (mut i, mut walked) = (0, 0.0f32);
    for k in 0..n {
        let target = k as f32 * spacing;
        loop {
            let (a, b) = (l.points[i % m], l.points[(i + 1) % m]);
            let len = a.distance(b);
            if walked + len >= target || i + 1 >= m {
                let t = if len > 0.0 {
                    ((target - walked) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                out.push(a.lerp(b, t));
                break;
            }
            walked += len;
            i += 1;
        }
    }
    out
}

/// The narrowest chord of a closed loop between points at least a quarter of
/// the loop apart both ways, over the loop resampled to [`SAMPLES`] points.
struct Waist {
    /// The chord's ends, as indices of `samples`.
    ends: (usize, usize),
    /// Its length over the diameter of a circle as long round as the loop
    /// (0.71 for a circle, 0 for two loops touching at a point).
    pinch: f32,
    samples: Vec<Vec3>,
}

fn waist(l: &Isoline) -> Option<Waist> {
    let p = resample(l, SAMPLES);
    let n = p.len();
    let diameter = l.length() / std::f32::consts::PI;
    if n < 8 || !(diameter > 0.0) {
        return None;
    }
    let mut best: Option<(usize, usize, f32)> = None;
    for i in 0..n {
        for j in (i + n / 4)..=(i + 3 * n / 4).min(n - 1) {
            let d = p[i].distance(p[j]);
            if best.is_none_or(|b| d < b.2) {
                best = Some((i, j, d));
            }
        }
    }
    best.map(|(i, j, d)| Waist {
        ends: (i, j),
        pinch: d / diameter,
        samples: p,
    })
}

/// How pinched a closed loop is (see [`PINCH`]).
pub fn pinch(l: &Isoline) -> Option<f32> {
    waist(l).map(|w| w.pinch)
}

/// The two halves of a pinched loop, each closed across the waist.
fn split_at_waist(l: &Isoline) -> Option<[Isoline; 2]> {
    let w = waist(l).filter(|w| w.pinch < PINCH)?;
    let ((i, j), p, n) = (w.ends, &w.samples, w.samples.len());
    let half = |points: Vec<Vec3>| Isoline {
        points,
        closed: true,
    };
    let first = p[i..=j].to_vec();
    let second = (j..i + n + 1).map(|k| p[k % n]).collect();
    Some([half(first), half(second)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume;

    /// A closed loop in the y = 0 plane with radius `r(angle)`.
    fn polar(r: impl Fn(f32) -> f32) -> Isoline {
        let points = (0..300)
            .map(|k| {
                let a = k as f32 / 300.0 * std::f32::consts::TAU;
                Vec3::new(r(a) * a.cos(), 0.0, r(a) * a.sin())
            })
            .collect();
        Isoline {
            points,
            closed: true,
        }
    }

    #[test]
    fn round_and_oval_loops_are_not_pinched_and_a_figure_eight_is() {
        let circle = pinch(&polar(|_| 1.0)).unwrap();
        // The narrowest chord a quarter of the way round: √2 r over 2 r.
        assert!((circle - 0.707).abs() < 0.01, "circle {circle}");
        // Twice as wide as deep, like a cut through the pelvis.
        let oval = pinch(&polar(|a| {
            2.0 / (4.0 * a.sin().powi(2) + a.cos().powi(2)).sqrt()
        }))
        .unwrap();
        assert!(oval > PINCH + 0.2, "oval {oval}");
        // A peanut whose waist is a fifth of its length across.
        let peanut = pinch(&polar(|a| 1.0 + 0.8 * (2.0 * a).cos())).unwrap();
        assert!(peanut < PINCH, "peanut {peanut}");
        let [h0, h1] = split_at_waist(&polar(|a| 1.0 + 0.8 * (2.0 * a).cos())).unwrap();
        let xs = [h0.centre().x, h1.centre().x];
        assert!(
            xs[0] * xs[1] < 0.0 && xs.iter().all(|x| x.abs() > 0.8),
            "halves at {xs:?}"
        );
    }

    #[test]
    fn two_cylinders_pressed_together_are_followed_up_to_where_they_join() {
        // Two vertical legs of radius 0.1, 0.19 apart (pressed together), from
        // y = 0 to 1, both under a wide block from y = 1 to 1.4; the field is
        // the height below the top, like the distance from a head above.
        let legs = |p: Vec3| {
            let y = p.y.clamp(0.0, 1.0);
            let leg = |x: f32| (p - Vec3::new(x, y, 0.0)).length() - 0.1;
            let block = {
                let q = (p - Vec3::new(0.0, 1.2, 0.0)).abs() - Vec3::new(0.25, 0.2, 0.15);
                q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
            };
            leg(-0.095).min(leg(0.095)).min(block)
        };
        let mesh = volume::mesh_implicit(
            &legs,
            Vec3::new(-0.4, -0.2, -0.3),
            Vec3::new(0.4, 1.6, 0.3),
            0.01,
        );
        let from_head: Vec<f32> = mesh.positions.iter().map(|p| 1.4 - p.y).collect();
        // The legs "part" at y = 0.3 (as if a sweep had stopped there).
        let tops = [Vec3::new(-0.095, 0.3, 0.0), Vec3::new(0.095, 0.3, 0.0)];
        let climb = Climb {
            step: 0.02,
            max_climb: 1.0,
            max_jump: 0.08,
            look_past_contacts: true,
        };
        let f = follow_pair(&mesh, &from_head, 1.1, tops, &climb);
        let joined_at_y = 1.4 - f.join_level;
        assert!(
            (joined_at_y - 1.0).abs() < 0.05,
            "the legs join the block at y = {joined_at_y}, not 1.0"
        );
        for (k, x) in [(0, -0.095f32), (1, 0.095)] {
            assert!(f.sections[k].len() > 25);
            for s in &f.sections[k] {
                assert!(
                    (s.centre.x - x).abs() < 0.03 && s.centre.z.abs() < 0.02,
                    "limb {k} centre {:?}",
                    s.centre
                );
            }
        }
    }
}
