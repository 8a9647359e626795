//! The five feature points (head top, two hand tips, two foot tips) and which is which.
//!
//! * **Finding them** (after Yu 2008): the ends of the head and limbs are the tips
//!   of the body's protrusions in geodesic distance. From a point in the middle of
//!   the body (the vertex whose largest distance to three far-apart points is
//!   smallest), they are the five most persistent maxima of the distance: a peak's
//!   persistence is its height above the level where its region joins a higher
//!   peak's, so small bumps never compete with limbs.
//! * **Naming them**: for the isorig method, a scored search over more candidates
//!   than five ([`crate::roles`]: every assignment of head, hands and feet is
//!   checked and charged by one model of a humanoid), or as a person marked them
//!   ([`crate::roles::given`]). The paper's rule, kept for its method and
//!   baselines ([`identify`]): geodesic distance does not change with pose, and
//!   the head-to-hand distances are the shortest of all pairs; the head is the
//!   point they share, the hands the other ends, the feet the rest. When the two
//!   shortest pairs share no point, the head is the point with the smallest sum of
//!   distances to the others, which the same proportions imply.
//! * **Checking them** ([`crate::roles::score`]): a human's limbs are long
//!   protrusions. Each hand and foot must lie well beyond the level where its
//!   region separates from the rest in the distance field from the head; a cube or
//!   a sphere has no such protrusions and is refused as "not a human".

use crate::error::{Error, Refusal};
use crate::geodesic::{Geodesic, GeodesicSolver};
use crate::isolines;
use crate::limbs::rules::RoleRule;
use crate::roles;

/// Extremities by role, as vertex indices of the working mesh. Sides are still
/// unknown here: `hands[0]` and `feet[0]` are on the same side of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Extremities {
    pub head: u32,
    pub hands: [u32; 2],
    pub feet: [u32; 2],
}

/// A guess at the head top where the five extremities cannot all be told (a
/// hand resting on a hip hides one, two joined hands make one end of two).
/// Of the ends that stand out, the feet are the pair nearest in space for how
/// far apart they are over the body (the legs fold back between them), and
/// the head is the other end most nearly in a straight line with them: the
/// way over the body from a foot to a hand, free or joined to the other,
/// runs up to the shoulder and back down the arm.
pub fn likely_head(geodesic: &Geodesic) -> Option<u32> {
    let peaks = ranked_peaks(geodesic).ok()?;
    // Ends that stand out: a fifth of the second strongest at least (the first
    // is the farthest point, of unbounded persistence).
    let strong = 0.2 * peaks.get(1).map_or(0.0, |p| p.1);
    let ends: Vec<u32> = peaks
        .iter()
        .take(5)
        .filter(|p| p.1 >= strong)
        .map(|p| p.0)
        .collect();
    if ends.len() < 3 {
        return None;
    }
    let fields: Vec<Vec<f32>> = ends
        .iter()
        .map(|&p| geodesic.distances(&[p], GeodesicSolver::Dijkstra))
        .collect();
    let apart = |i: usize, j: usize| fields[i][ends[j] as usize];
    let folded = |(i, j): (usize, usize)| {
        let straight = geodesic
            .position(ends[i])
            .distance(geodesic.position(ends[j]));
        straight / apart(i, j).max(f32::MIN_POSITIVE)
    };
    let pairs = (0..ends.len()).flat_map(|i| (i + 1..ends.len()).map(move |j| (i, j)));
    let (a, b) = pairs.min_by(|&x, &y| folded(x).total_cmp(&folded(y)))?;
    let straight_to_feet = |k: usize| folded((k, a)) + folded((k, b));
    (0..ends.len())
        .filter(|&k| k != a && k != b)
        .max_by(|&x, &y| straight_to_feet(x).total_cmp(&straight_to_feet(y)))
        .map(|k| ends[k])
}

/// Persistent maxima of the distance from the body's middle, strongest first.
pub(crate) fn ranked_peaks(geodesic: &Geodesic) -> Result<Vec<(u32, f32)>, Error> {
    // Three far-apart points, each with its own distance field: the farthest
    // point from an arbitrary start, the farthest from that, and the farthest
    // from both.
    let argmax = |d: &[f32]| {
        d.iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, _)| i as u32)
    };
    let start = geodesic.distances(&[0], GeodesicSolver::Dijkstra);
    let mut far_fields: Vec<Vec<f32>> = Vec::new();
    let mut next = argmax(&start);
    while let Some(p) = next {
        far_fields.push(geodesic.distances(&[p], GeodesicSolver::Dijkstra));
        if far_fields.len() == 3 {
            break;
        }
        let nearest: Vec<f32> = (0..geodesic.vertex_count())
            .map(|v| {
                far_fields
                    .iter()
                    .map(|f| f[v])
                    .fold(f32::INFINITY, f32::min)
            })
            .collect();
        next = argmax(&nearest);
    }
    if far_fields.len() < 3 {
        return Err(Error::NotHuman(Refusal::FewerThanFiveExtremities));
    }
    let mut peaks = peaks_from_fields(geodesic, &far_fields);
    // A body bent over, or a hand resting on the head or a hip, can put the
    // centre where one protrusion hides; place the centre again among the four
    // strongest ends and keep the better look.
    let fifth = |p: &[(u32, f32)]| p.get(4).map_or(0.0, |x| x.1);
    let fourth = |p: &[(u32, f32)]| p.get(3).map_or(0.0, |x| x.1);
    if fifth(&peaks) < 0.25 * fourth(&peaks) {
        let strongest: Vec<Vec<f32>> = peaks
            .iter()
            .take(4)
            .map(|p| geodesic.distances(&[p.0], GeodesicSolver::Dijkstra))
            .collect();
        let again = peaks_from_fields(geodesic, &strongest);
        if fifth(&again) > fifth(&peaks) {
            peaks = again;
        }
    }
    Ok(peaks)
}

/// Persistent maxima of the distance from the vertex whose largest distance
/// to a few far-apart points (given by their distance `fields`) is smallest: a
/// point in the middle of the body.
fn peaks_from_fields(geodesic: &Geodesic, fields: &[Vec<f32>]) -> Vec<(u32, f32)> {
    let centre = (0..geodesic.vertex_count())
        .min_by(|&a, &b| {
            let ma = fields.iter().map(|f| f[a]).fold(0.0, f32::max);
            let mb = fields.iter().map(|f| f[b]).fold(0.0, f32::max);
            ma.total_cmp(&mb)
        })
        .unwrap_or(0) as u32;
    let from_centre = geodesic.distances(&[centre], GeodesicSolver::Dijkstra);
    isolines::persistent_maxima(|v| geodesic.neighbours(v).iter().map(|e| e.0), &from_centre)
}

/// Name five extremities from their pairwise geodesic distances `pair[i][j]`.
pub fn identify(points: [u32; 5], pair: &[[f32; 5]; 5]) -> Extremities {
    let mut pairs: Vec<(f32, usize, usize)> = (0..5)
        .flat_map(|i| (i + 1..5).map(move |j| (i, j)))
        .map(|(i, j)| (pair[i][j], i, j))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (first, second) = (pairs[0], pairs[1]);
    let shared = [first.1, first.2]
        .into_iter()
        .find(|&p| p == second.1 || p == second.2);
    let head = match shared {
        Some(h) if is_consistent_head(h, pair) => h,
        _ => (0..5)
            .min_by(|&a, &b| {
                let sa: f32 = pair[a].iter().sum();
                let sb: f32 = pair[b].iter().sum();
                sa.total_cmp(&sb)
            })
            .unwrap_or(0),
    };
    let mut others: Vec<usize> = (0..5).filter(|&i| i != head).collect();
    others.sort_by(|&a, &b| pair[head][a].total_cmp(&pair[head][b]));
    let (hand_a, hand_b, foot_a, foot_b) = (others[0], others[1], others[2], others[3]);
    // Same side: the pairing with the smaller total hand-foot distance.
    let straight = pair[hand_a][foot_a] + pair[hand_b][foot_b];
    let crossed = pair[hand_a][foot_b] + pair[hand_b][foot_a];
    let feet = if straight <= crossed {
        [foot_a, foot_b]
    } else {
        [foot_b, foot_a]
    };
    Extremities {
        head: points[head],
        hands: [points[hand_a], points[hand_b]],
        feet: [points[feet[0]], points[feet[1]]],
    }
}

/// The head's two nearest points (the hands) must be nearer to it than the other two are.
fn is_consistent_head(head: usize, pair: &[[f32; 5]; 5]) -> bool {
    let mut d: Vec<f32> = (0..5)
        .filter(|&i| i != head)
        .map(|i| pair[head][i])
        .collect();
    d.sort_by(f32::total_cmp);
    d[1] < d[2]
}

/// Geodesic distance fields from each extremity, and the checks that make the
/// shape a plausible human.
pub struct FeatureFields {
    pub extremities: Extremities,
    /// Distance from the head top.
    pub from_head: Vec<f32>,
    /// Distance from each hand tip (same order as `extremities.hands`).
    pub from_hands: [Vec<f32>; 2],
    /// Distance from each foot tip.
    pub from_feet: [Vec<f32>; 2],
    /// Head-isoline levels at which each hand's region and the legs' region separate.
    pub arm_separation: [f32; 2],
    pub leg_separation: f32,
    /// Mean head-to-foot geodesic distance: the body's own length scale.
    pub body_length: f32,
    /// What the plausibility model of roles charges this assignment (see
    /// [`roles::score`]): 0 for a body that shows nothing a body would not.
    pub role_cost: f32,
}

/// The candidate extremities of a surface and the assignments of roles
/// among them worth assembling, cheapest first (see [`roles::ranked`]).
pub struct Found {
    pub candidates: roles::Candidates,
    pub choices: Vec<roles::Choice>,
}

/// The candidate extremities and the assignments of roles worth assembling.
/// `rule` says how: by the scored search, the paper's rule alone
/// ([`roles::paper_choice`]), or as a person marked them.
///
/// For the search, a maximum on `on_open_edge` (the edge of an open sheet,
/// see [`crate::surfaces::sheet_edges`]) is no candidate: no end of a body
/// lies on a sheet's edge, while a cape's corners, a brim's or a hair
/// card's tip lie there, as far from the body's middle as a hand. On the
/// bench no true tip lies on a border; the kaykit figures' capes made a
/// candidate in every pose.
pub fn find_roles(
    geodesic: &Geodesic,
    solver: GeodesicSolver,
    rule: &RoleRule,
    on_open_edge: &[bool],
) -> Result<Found, Error> {
    if let RoleRule::Given(marks) = rule {
        let (candidates, choices) = roles::given::given(geodesic, solver, marks)?;
        return Ok(Found {
            candidates,
            choices,
        });
    }
    let n = geodesic.vertex_count();
    if n < 20 {
        return Err(Error::NotHuman(Refusal::TooFewVertices(n)));
    }
    let mut peaks = ranked_peaks(geodesic)?;
    if matches!(rule, RoleRule::Search { .. }) {
        peaks.retain(|p| !on_open_edge.get(p.0 as usize).copied().unwrap_or(false));
    }
    if peaks.len() < 5 {
        return Err(Error::NotHuman(Refusal::ExtremityCount(peaks.len())));
    }
    let candidates = roles::Candidates::new(geodesic, solver, &peaks);
    let choices = if let RoleRule::Search { limb_out } = *rule {
        roles::ranked(geodesic, &candidates, limb_out)?
    } else {
        roles::paper_choice(geodesic, &candidates)?
    };
    Ok(Found {
        candidates,
        choices,
    })
}

/// The feature fields of one assignment of roles.
pub fn fields_for(geodesic: &Geodesic, found: &Found, choice: &roles::Choice) -> FeatureFields {
    let r = choice.roles;
    let candidates = &found.candidates;
    let point = |i: usize| candidates.points[i];
    let extremities = Extremities {
        head: point(r.head),
        hands: r.hands.map(point),
        feet: r.feet.map(point),
    };
    let field_of = |i: usize| candidates.fields[i].clone();
    let from_head = field_of(r.head);
    let marks = [
        extremities.hands[0],
        extremities.hands[1],
        extremities.feet[0],
        extremities.feet[1],
    ];
    let separation = isolines::separation_levels(
        |v| geodesic.neighbours(v).iter().map(|e| e.0),
        &from_head,
        &marks,
    );
    let foot_reach = [from_head[marks[2] as usize], from_head[marks[3] as usize]];
    let body_length = 0.5 * (foot_reach[0] + foot_reach[1]);
    FeatureFields {
        extremities,
        from_hands: r.hands.map(field_of),
        from_feet: r.feet.map(field_of),
        from_head,
        arm_separation: [separation[0], separation[1]],
        leg_separation: separation[2].min(separation[3]),
        body_length,
        role_cost: choice.cost(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_rule_names_a_t_pose() {
        // Rough geodesic distances of a T-pose, points in a shuffled order:
        // 0 foot, 1 hand, 2 head, 3 foot, 4 hand.
        let head_hand = 1.15;
        let hand_hand = 1.8;
        let head_foot = 1.7;
        let hand_foot_same = 2.0;
        let hand_foot_cross = 2.1;
        let foot_foot = 1.0;
        let mut pair = [[0.0f32; 5]; 5];
        let mut set = |i: usize, j: usize, d: f32| {
            pair[i][j] = d;
            pair[j][i] = d;
        };
        set(2, 1, head_hand);
        set(2, 4, head_hand + 0.01);
        set(1, 4, hand_hand);
        set(2, 0, head_foot);
        set(2, 3, head_foot);
        set(0, 3, foot_foot);
        set(1, 0, hand_foot_same);
        set(4, 3, hand_foot_same);
        set(1, 3, hand_foot_cross);
        set(4, 0, hand_foot_cross);
        let e = identify([10, 11, 12, 13, 14], &pair);
        assert_eq!(e.head, 12);
        assert_eq!(e.hands, [11, 14]);
        assert_eq!(e.feet, [10, 13], "hands and feet paired by side");
    }
}
