//! Which extremity is the head, which the hands and feet: a scored search
//! over the candidate extremities.
//!
//! The candidates are the most persistent maxima of the distance from the
//! body's middle ([`CANDIDATES`] of them: a head, four limbs and what else
//! sticks out, such as hair, a hat's brim, a cape's corners, a heel). Every
//! assignment of a head, two hands and two feet among them is checked and
//! charged by one plausibility model of a humanoid ([`score`]), and the
//! cheapest is chosen; how much more the runner-up costs is the margin, a
//! measure of how sure the choice is.
//!
//! The model uses only what does not change with pose: the candidates'
//! geodesic distances to each other, and the levels of the head's distance at
//! which their regions join (the arms leave the trunk nearer the head than
//! the legs; hair and a hat leave the head nearer still).

pub mod given;
pub mod score;

#[cfg(test)]
mod diagnose;
#[cfg(test)]
mod tests;

use crate::error::{Error, Refusal};
use crate::geodesic::{Geodesic, GeodesicSolver};
use crate::isolines;
use score::{Charges, LimbOut, Roles, View};

/// How many of the most persistent maxima are candidates. Five are the
/// figure's ends; the bench's stylised characters show up to three more of
/// similar size (a hat's brim in two places, a cape's two corners, hair),
/// and past the eighth they are bumps.
pub const CANDIDATES: usize = 8;

/// The share of the surface's vertices the candidates' distances must
/// reach. The robot's head and legs left unlinked on its bridged surfaces
/// leave 49 % of them apart; every other character of the bench is reached
/// whole (a prop lying apart is left out with a warning, up to this).
const REACHED: f32 = 0.6;

/// The share of the surface a distance field reaches, by area: each vertex
/// stands for the square of its mean edge length (a low-poly head of few
/// large faces weighs as much as its area).
pub fn reached_share(geodesic: &Geodesic, field: &[f32]) -> f32 {
    let (mut total, mut reached) = (0.0f32, 0.0f32);
    for (v, d) in field.iter().enumerate() {
        let edges = geodesic.neighbours(v as u32);
        if edges.is_empty() {
            continue;
        }
        let mean = edges.iter().map(|e| e.1).sum::<f32>() / edges.len() as f32;
        let weight = mean * mean;
        total += weight;
        if d.is_finite() {
            reached += weight;
        }
    }
    if total > 0.0 {
        reached / total
    } else {
        1.0
    }
}

/// Candidates this share of the body's length apart lie on the same part:
/// the margin is to the next assignment that names another body.
const NEAR: f32 = 0.1;

/// The candidate extremities and their distance fields.
pub struct Candidates {
    /// Vertices, most persistent first.
    pub points: Vec<u32>,
    pub persistence: Vec<f32>,
    /// Distance from each candidate.
    pub fields: Vec<Vec<f32>>,
    /// Pairwise distances (both directions averaged: the solvers are not
    /// exactly symmetric).
    pub pair: Vec<Vec<f32>>,
}

impl Candidates {
    /// The first [`CANDIDATES`] of `peaks` (persistent maxima, strongest first).
    pub fn new(geodesic: &Geodesic, solver: GeodesicSolver, peaks: &[(u32, f32)]) -> Candidates {
        let chosen = &peaks[..peaks.len().min(CANDIDATES)];
        let points: Vec<u32> = chosen.iter().map(|p| p.0).collect();
        let persistence: Vec<f32> = chosen.iter().map(|p| p.1).collect();
        let fields: Vec<Vec<f32>> = points
            .iter()
            .map(|&p| geodesic.distances(&[p], solver))
            .collect();
        let k = points.len();
        let pair = (0..k)
            .map(|i| {
                (0..k)
                    .map(|j| 0.5 * (fields[i][points[j] as usize] + fields[j][points[i] as usize]))
                    .collect()
            })
            .collect();
        Candidates {
            points,
            persistence,
            fields,
            pair,
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// What the model sees from `roles`' head.
    pub fn view<'a>(&'a self, joins: &'a [Vec<Vec<f32>>], roles: &Roles) -> View<'a> {
        View {
            pair: &self.pair,
            persistence: &self.persistence,
            join: &joins[roles.head],
        }
    }
}

/// One assignment of roles and what it is charged.
#[derive(Debug, Clone, Copy)]
pub struct Choice {
    pub roles: Roles,
    pub charges: Charges,
}

impl Choice {
    pub fn cost(&self) -> f32 {
        self.charges.total()
    }
}

/// Head-field join levels of every pair of candidates, for each candidate as
/// the head.
pub fn join_levels(geodesic: &Geodesic, candidates: &Candidates) -> Vec<Vec<Vec<f32>>> {
    let neighbours = |v: u32| geodesic.neighbours(v).iter().map(|e| e.0);
    candidates
        .fields
        .iter()
        .map(|f| isolines::join_levels(neighbours, f, &candidates.points))
        .collect()
}

/// Every assignment of a head, two hands and two feet among `k` candidates,
/// the hands and feet paired by side: a hand with the foot nearer it over the
/// body, the pairing of the smaller total distance.
pub fn assignments(pair: &[Vec<f32>]) -> Vec<Roles> {
    let k = pair.len();
    let mut out = Vec::new();
    for head in 0..k {
        for a0 in (0..k).filter(|&a| a != head) {
            for a1 in (a0 + 1..k).filter(|&a| a != head) {
                for f0 in (0..k).filter(|&f| f != head && f != a0 && f != a1) {
                    for f1 in (f0 + 1..k).filter(|&f| f != head && f != a0 && f != a1) {
                        let straight = pair[a0][f0] + pair[a1][f1];
                        let crossed = pair[a0][f1] + pair[a1][f0];
                        let feet = if straight <= crossed {
                            [f0, f1]
                        } else {
                            [f1, f0]
                        };
                        out.push(Roles {
                            head,
                            hands: [a0, a1],
                            feet,
                        });
                    }
                }
            }
        }
    }
    out
}

/// How many assignments naming different bodies [`ranked`] returns: the
/// pipeline assembles a skeleton for each and keeps the most plausible.
pub const RIVALS: usize = 3;

/// Assignments dearer than the cheapest by more than this are not assembled.
pub const RIVAL_WINDOW: f32 = 4.0;

/// The assignments that pass the checks, cheapest first, one per body (see
/// [`same_body`]), at most [`RIVALS`] and within [`RIVAL_WINDOW`] of the
/// cheapest. When none passes, the refusal is what the five most persistent
/// candidates, named by the paper's rule, fail: the cue a figure of five
/// ends lacks. When the cheapest leaves out an end it cannot explain as
/// large as a limb, the figure has more than five.
pub fn ranked(
    geodesic: &Geodesic,
    candidates: &Candidates,
    limb_out: LimbOut,
) -> Result<Vec<Choice>, Error> {
    let joins = reached_joins(geodesic, candidates)?;
    let mut all: Vec<Choice> = assignments(&candidates.pair)
        .into_iter()
        .filter_map(|roles| charged(candidates, &joins, roles, limb_out).ok())
        .collect();
    all.sort_by(|a, b| a.cost().total_cmp(&b.cost()));
    let Some(best) = all.first().copied() else {
        return Err(Error::NotHuman(paper_refusal(candidates, &joins)));
    };
    if best.charges.unexplained >= 1.0 {
        return Err(Error::NotHuman(Refusal::MoreThanFive));
    }
    let mut out: Vec<Choice> = Vec::new();
    for choice in all {
        if out.len() == RIVALS || choice.cost() > best.cost() + RIVAL_WINDOW {
            break;
        }
        if choice.charges.unexplained < 1.0
            && !out
                .iter()
                .any(|o| same_body(candidates, &o.roles, &choice.roles))
        {
            out.push(choice);
        }
    }
    Ok(out)
}

/// The paper's reading alone: the five most persistent candidates named by
/// its rule ([`paper_roles`]), refused as [`ranked`] refuses a reading (the
/// checks, and a left-out end as large as a limb's). For the paper's method
/// and its baselines, which do not search.
pub fn paper_choice(geodesic: &Geodesic, candidates: &Candidates) -> Result<Vec<Choice>, Error> {
    let joins = reached_joins(geodesic, candidates)?;
    let choice = charged(candidates, &joins, paper_roles(candidates), LimbOut::Clear)
        .map_err(Error::NotHuman)?;
    if choice.charges.unexplained >= 1.0 {
        return Err(Error::NotHuman(Refusal::MoreThanFive));
    }
    Ok(vec![choice])
}

/// The join levels of the candidates, once the surface is one that shows a
/// figure's ends: five candidates at least, on the part of the surface the
/// distances reach. A surface whose pieces are joined so that most of it
/// lies apart (a head left unlinked) shows only part of the figure, and its
/// ends are not the figure's.
fn reached_joins(
    geodesic: &Geodesic,
    candidates: &Candidates,
) -> Result<Vec<Vec<Vec<f32>>>, Error> {
    let k = candidates.len();
    if k < 5 {
        return Err(Error::NotHuman(Refusal::ExtremityCount(k)));
    }
    if reached_share(geodesic, &candidates.fields[0]) < REACHED {
        return Err(Error::NotHuman(Refusal::ExtremitiesApart));
    }
    Ok(join_levels(geodesic, candidates))
}

/// An assignment checked and charged by the model ([`score`]), or the check
/// it fails.
fn charged(
    candidates: &Candidates,
    joins: &[Vec<Vec<f32>>],
    roles: Roles,
    limb_out: LimbOut,
) -> Result<Choice, Refusal> {
    let view = candidates.view(joins, &roles);
    let measures = score::check(&view, &roles, limb_out)?;
    Ok(Choice {
        roles,
        charges: score::charges(&view, &roles, &measures),
    })
}

/// Two assignments name the same body when each role falls on the same part
/// in both: candidates within [`NEAR`] of the body's length of each other (a
/// head's two tips, a heel and a toe).
fn same_body(candidates: &Candidates, r: &Roles, o: &Roles) -> bool {
    let pair = &candidates.pair;
    let length = 0.5 * (pair[o.head][o.feet[0]] + pair[o.head][o.feet[1]]);
    let near = |a: usize, b: usize| a == b || pair[a][b] < NEAR * length;
    let pair_near = |x: [usize; 2], y: [usize; 2]| {
        (near(x[0], y[0]) && near(x[1], y[1])) || (near(x[0], y[1]) && near(x[1], y[0]))
    };
    near(r.head, o.head) && pair_near(r.hands, o.hands) && pair_near(r.feet, o.feet)
}

/// The five most persistent candidates named by the paper's rule
/// ([`crate::features::identify`]). There must be five.
pub fn paper_roles(candidates: &Candidates) -> Roles {
    let mut pair = [[0.0f32; 5]; 5];
    for (i, row) in pair.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = candidates.pair[i][j];
        }
    }
    let named = crate::features::identify([0, 1, 2, 3, 4], &pair);
    Roles {
        head: named.head as usize,
        hands: named.hands.map(|h| h as usize),
        feet: named.feet.map(|f| f as usize),
    }
}

/// What the five most persistent candidates, named by the paper's rule,
/// fail of the checks.
fn paper_refusal(candidates: &Candidates, joins: &[Vec<Vec<f32>>]) -> Refusal {
    let roles = paper_roles(candidates);
    let view = candidates.view(joins, &roles);
    score::check(&view, &roles, LimbOut::Clear)
        .err()
        .unwrap_or(Refusal::MoreThanFive)
}
