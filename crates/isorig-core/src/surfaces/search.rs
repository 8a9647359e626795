//! The search over working surfaces: it walks the plan of attempts
//! ([`super::attempts::plan`]), has each surface rigged by the caller, keeps
//! the best skeleton and the first refusal, and says why when no surface
//! shows a human.

use super::attempts::{Attempt, SurfaceKind, Turn};
use super::build::{main_piece, main_share};
use crate::contacts::loops_through;
use crate::error::{Error, Refusal};
use crate::input::LoadedMesh;
use std::collections::VecDeque;

/// A figure scoring under this ends the search (a skeleton's confidence,
/// 2^-doubts, is over one half there: not doubtful), unless it is
/// [`TIED`].
pub const PLAUSIBLE: f32 = 1.0;

/// A figure whose share of the plausibility among the rival readings of its
/// roles is at most this is tied with another: the surface cannot tell them
/// apart, so it does not end the search however plausible it is, and the
/// figures are compared with the rivals counted (as many doubts again as
/// -log2 of the share, as the skeleton's confidence counts them). Measured
/// (2026-12-21): on the 100 varied mannequins a seated adult with twin
/// tails, named upside down on its first surface (share 0.44, 47 % of the
/// height off), is found right on a proxy (2.9 %); nothing else changes on
/// them or on the bench. Counting every share, not only ties, also moved
/// three bench poses (xbot striding tried 6 surfaces instead of 1, 6.3
/// times the time, for 1.96 -> 1.68 % and its trunk 1.48 -> 1.81 %).
const TIED: f32 = 0.5;

/// How far out of proportion (see [`crate::skeleton::disproportion`]) counts
/// as one tolerance of doubt.
const DISPROPORTION_TOLERANCE: f32 = 0.1;

/// The work the search may spend, counted in the vertices of the surfaces
/// it rigs (rigging costs about as much per vertex on every surface, and a
/// proxy's vertices do not follow the input's: a chibi's proxies have
/// 36-100k vertices whatever its own count). Counted, not timed, so that a
/// figure comes out the same on every machine.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    left: usize,
    spent: bool,
}

/// How many surfaces made of the input itself (its pieces bridged, as trees,
/// the input cut or open) the budget makes room for: the table has ten, and
/// a figure in pieces is tried on seven of them.
const INPUT_SURFACES: usize = 10;

impl Budget {
    pub fn new(vertices: usize) -> Budget {
        Budget {
            left: vertices,
            spent: false,
        }
    }

    /// The budget for an input of `vertices`: room for every surface made of
    /// it ([`INPUT_SURFACES`]), and `beyond` vertices more for the proxies
    /// and the cuts, whose size does not follow the input's.
    pub fn for_input(vertices: usize, beyond: usize) -> Budget {
        Budget::new(
            INPUT_SURFACES
                .saturating_mul(vertices)
                .saturating_add(beyond),
        )
    }

    /// Whether a surface of this many vertices may be rigged.
    pub fn allows(&self, vertices: usize) -> bool {
        !self.spent || vertices <= self.left
    }

    /// Whether a surface of this many vertices may be rigged, and if so
    /// spend them. The first surface always may: a figure larger than the
    /// budget is still rigged once.
    pub fn take(&mut self, vertices: usize) -> bool {
        if !self.allows(vertices) {
            return false;
        }
        self.left = self.left.saturating_sub(vertices);
        self.spent = true;
        true
    }
}

/// What came of one attempt.
pub enum Outcome<R> {
    /// A skeleton; how far it is from human proportions (0 within them;
    /// see [`crate::skeleton::disproportion`]); and how implausible the
    /// figure is: its roles' charges and the skeleton's own doubts (0 for a
    /// body that shows nothing a body would not); and its roles' share of
    /// the plausibility among their rival readings (1 with none).
    Rigged {
        rig: R,
        off: f32,
        cost: f32,
        share: f32,
    },
    /// The surface shows no human; `loops`: how many loops it closes
    /// through itself, as far as it can tell.
    Refused { refusal: Refusal, loops: usize },
    /// A skeleton of a shape the search refuses (`refusal`: two arms or two
    /// legs of unlike length, a trunk far too short), of ends a person
    /// marked: the search goes on as from that refusal, and the skeleton is
    /// kept aside, the one used (the most plausible of them, as
    /// [`Outcome::Rigged`] ranks) if no surface shows a figure.
    OddShape {
        rig: R,
        off: f32,
        cost: f32,
        share: f32,
        refusal: Refusal,
        loops: usize,
    },
    /// The surface is one whose pieces lie apart: not one figure.
    Apart(Refusal),
    /// A proxy with nothing inside (a mesh open wide, or thinner than a
    /// voxel): the next one may close the gaps.
    Empty,
    /// The surface was not rigged, for the reason given: a surface only
    /// worth trying cut open had no loop to cut, or a proxy in the search
    /// for stub limbs (see `crate::pipeline::search_surfaces`).
    Skipped(&'static str),
    /// The surface is one already rigged (a tree of pieces that drops no
    /// bridge is the bridged surface again): it would rig alike.
    Same(SurfaceKind),
    /// Rigging the surface would take the search past its [`Budget`]: it
    /// is not rigged, and the search goes on to the next, which may be
    /// smaller.
    OverBudget { vertices: usize },
    /// The surface could not be built, or rigging it failed for a reason
    /// other than its shape (a proxy too large for memory).
    Failed(Error),
}

impl<R> Outcome<R> {
    /// What came of the attempt, in a few words (for the debug data).
    pub fn summary(&self) -> String {
        match self {
            Outcome::Rigged {
                off, cost, share, ..
            } => {
                let tied = if *share <= TIED {
                    format!(", tied with another reading ({:.0} %)", 100.0 * share)
                } else {
                    String::new()
                };
                format!("rigged: implausibility {cost:.2}, out of proportion by {off:.2}{tied}")
            }
            Outcome::Refused { refusal, loops: 0 } => format!("refused: {refusal}"),
            Outcome::Refused { refusal, loops } => {
                format!("refused, {loops} loops through itself: {refusal}")
            }
            Outcome::OddShape { cost, refusal, .. } => {
                format!("kept aside, as marked: implausibility {cost:.2}, and {refusal}")
            }
            Outcome::Apart(refusal) => format!("pieces apart: {refusal}"),
            Outcome::Empty => "empty: nothing inside the proxy".into(),
            Outcome::Skipped(why) => format!("skipped: {why}"),
            Outcome::Same(kind) => format!("skipped: the same surface as {kind:?}"),
            Outcome::OverBudget { vertices } => {
                format!("not rigged: its {vertices} vertices are past the search's budget")
            }
            Outcome::Failed(e) => format!("failed: {e}"),
        }
    }
}

/// How implausible a figure is, its disproportion counted: out of
/// proportion by a tenth counts as one of the figure's doubts past its range
/// by one tolerance (see the skeleton's confidence).
fn score(off: f32, cost: f32) -> f32 {
    cost + (off / DISPROPORTION_TOLERANCE).powi(2)
}

/// What figures are compared by: [`score`], and for a figure tied with
/// another reading ([`TIED`]) as many doubts again as -log2 of its share.
fn rank(off: f32, cost: f32, share: f32) -> f32 {
    if share <= TIED {
        score(off, cost) - share.max(f32::MIN_POSITIVE).log2()
    } else {
        score(off, cost)
    }
}

/// The state of the search: what is left to try, the best skeleton so far,
/// and what the refusals said.
pub struct Search<R> {
    queue: VecDeque<Attempt>,
    /// What is left to spend.
    budget: Budget,
    /// The best skeleton so far, and how far it is from human proportions.
    /// It is kept whole (its surface and fields too) while the others are
    /// built: at most one more working surface's worth of memory.
    best: Option<(f32, R)>,
    /// The best skeleton of an odd shape ([`Outcome::OddShape`]), ranked
    /// alike: used only if no surface shows a figure.
    set_aside: Option<(f32, R)>,
    /// If no surface shows a human, the reason given is the first one's: it
    /// is found on the surface nearest the input (the later ones are
    /// fallbacks, and a proxy's reason, such as a hand fused into the body,
    /// says less).
    first_refusal: Option<Refusal>,
    /// A proxy showed fewer than five limbs: the attempts that can only free
    /// a fused limb ([`Turn::AfterMissingLimb`]) are worth their time.
    missing_limb: bool,
    /// The loops the solid closed through itself when it was cut and still
    /// showed no human: the refusal then says why a limb is missing.
    solid_loops: usize,
    /// A proxy came out empty.
    empty: bool,
}

impl<R> Search<R> {
    pub fn new(plan: Vec<Attempt>, budget: Budget) -> Search<R> {
        Search {
            queue: plan.into(),
            budget,
            best: None,
            set_aside: None,
            first_refusal: None,
            missing_limb: false,
            solid_loops: 0,
            empty: false,
        }
    }

    /// Try the attempts in order with `rig` until one shows a human of human
    /// proportions; where none does, the one nearest them, of those the
    /// budget let it rig. `rig` spends what it rigs from the budget it is
    /// given. `loaded` is the input, for the words of a refusal.
    pub fn run(
        mut self,
        loaded: &LoadedMesh,
        mut rig: impl FnMut(SurfaceKind, &mut Budget) -> Outcome<R>,
    ) -> Result<R, Error> {
        while let Some(attempt) = self.queue.pop_front() {
            if attempt.turn == Turn::AfterMissingLimb && !self.missing_limb {
                continue;
            }
            let done = match rig(attempt.kind, &mut self.budget) {
                Outcome::Rigged {
                    rig,
                    off,
                    cost,
                    share,
                } => self.rigged(rig, off, cost, share),
                Outcome::Refused { refusal, loops } => {
                    self.refused(attempt.kind, refusal, loops);
                    false
                }
                Outcome::OddShape {
                    rig,
                    off,
                    cost,
                    share,
                    refusal,
                    loops,
                } => {
                    self.refused(attempt.kind, refusal, loops);
                    let rank = rank(off, cost, share);
                    if self.set_aside.as_ref().is_none_or(|(best, _)| rank < *best) {
                        self.set_aside = Some((rank, rig));
                    }
                    false
                }
                Outcome::Apart(refusal) => {
                    self.first_refusal.get_or_insert(refusal);
                    false
                }
                Outcome::Empty => {
                    self.empty = true;
                    self.best.is_some()
                }
                Outcome::Skipped(_) | Outcome::Same(_) | Outcome::OverBudget { .. } => false,
                // A failure ends the search, but not a skeleton already found.
                Outcome::Failed(e) if self.best.is_none() => return Err(e),
                Outcome::Failed(_) => true,
            };
            if done {
                break;
            }
        }
        self.finish(loaded)
    }

    /// Keep a skeleton if it is the best so far; whether the search is done.
    fn rigged(&mut self, rig: R, off: f32, cost: f32, share: f32) -> bool {
        let score = score(off, cost);
        let tied = share <= TIED;
        let rank = rank(off, cost, share);
        if self.best.as_ref().is_none_or(|(best, _)| rank < *best) {
            self.best = Some((rank, rig));
        }
        // A plausible figure ends the search; one that is not (armour taken
        // for a hand, a head taken for a foot, or roles that bridges between
        // pieces make lopsided), or that ties with another reading, is kept
        // while the other surfaces are tried, and the most plausible one is
        // used.
        if score < PLAUSIBLE && !tied {
            return true;
        }
        if off == 0.0 {
            return false;
        }
        // Out of proportion mostly means a contact the trees of pieces cut
        // (xbot's forearms crossed over its head, each hand on the other
        // arm): they are tried next, which reaches that skeleton in a third
        // of the time.
        let (first, others): (Vec<_>, Vec<_>) = self
            .queue
            .drain(..)
            .partition(|a| a.turn == Turn::FirstAfterDisproportion);
        self.queue.extend(first);
        self.queue.extend(others);
        false
    }

    fn refused(&mut self, kind: SurfaceKind, refusal: Refusal, loops: usize) {
        if matches!(kind, SurfaceKind::Proxy { .. }) && refusal.lacks_limb() {
            self.missing_limb = true;
        }
        if kind == SurfaceKind::SolidCut {
            self.solid_loops = loops;
        }
        if self.first_refusal.is_none() {
            self.first_refusal = Some(refusal.with_loops(loops));
        }
    }

    /// The best skeleton (else the best set aside), or why there is none.
    fn finish(self, loaded: &LoadedMesh) -> Result<R, Error> {
        if let Some((_, rig)) = self.best.or(self.set_aside) {
            return Ok(rig);
        }
        if self.first_refusal.is_none() && self.empty {
            return Err(Error::EmptySolid);
        }
        let refusal = self.first_refusal.unwrap_or(Refusal::NoExtremities);
        if matches!(refusal, Refusal::WithLoops { .. }) {
            return Err(Error::NotHuman(refusal));
        }
        // A proxy's loops cannot be counted; the input's, when it is one
        // closed piece, can.
        let loops = if main_share(loaded) > 0.97 {
            loops_through(&main_piece(loaded).0, &[])
        } else {
            self.solid_loops
        };
        Err(Error::NotHuman(refusal.with_loops(loops)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{load_obj, LoadLimits};
    use crate::surfaces::attempts::Applies;

    /// A plan of `n` (up to four) bridged surfaces.
    fn plan(n: usize) -> Vec<Attempt> {
        let kinds = [
            SurfaceKind::Bridged { wider: 0 },
            SurfaceKind::Bridged { wider: 1 },
            SurfaceKind::Bridged { wider: 2 },
            SurfaceKind::Bridged { wider: 3 },
        ];
        kinds[..n]
            .iter()
            .map(|&kind| Attempt {
                kind,
                applies: Applies::Always,
                turn: Turn::InOrder,
                rescues: "",
            })
            .collect()
    }

    fn tetrahedron() -> LoadedMesh {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
        load_obj(obj.as_bytes(), LoadLimits::default()).unwrap()
    }

    /// A search over three surfaces whose figures are given: each
    /// `(cost, share)`, and which figure it returns (its index).
    fn search(figures: &[(f32, f32)]) -> (usize, usize) {
        let mut tried = 0;
        let chosen = Search::new(plan(figures.len()), Budget::new(usize::MAX))
            .run(&tetrahedron(), |_, _| {
                let (cost, share) = figures[tried];
                tried += 1;
                Outcome::Rigged {
                    rig: tried - 1,
                    off: 0.0,
                    cost,
                    share,
                }
            })
            .unwrap();
        (chosen, tried)
    }

    #[test]
    fn a_plausible_figure_ends_the_search() {
        assert_eq!(search(&[(0.2, 0.9), (0.0, 1.0)]), (0, 1));
    }

    #[test]
    fn a_figure_tied_with_another_reading_does_not_end_it() {
        // The first surface cannot tell two readings apart; the second can,
        // and its figure, dearer by itself, is the more plausible once the
        // tie is counted (0.1 + 1.3 doubts against 0.6).
        assert_eq!(search(&[(0.1, 0.4), (0.6, 1.0)]), (1, 2));
        // Tied on every surface: the least tied one, all tried.
        assert_eq!(search(&[(0.1, 0.3), (0.1, 0.5), (0.9, 0.2)]), (1, 3));
    }

    #[test]
    fn a_figure_of_an_odd_shape_is_used_only_where_no_surface_shows_one() {
        // Marked ends: an odd figure (cheap as it is) on the first surface,
        // a refusal, then a plausible-shaped figure dearer than it.
        let run = |n: usize| {
            let mut tried = 0;
            let chosen =
                Search::new(plan(n), Budget::new(usize::MAX)).run(&tetrahedron(), |_, _| {
                    tried += 1;
                    match tried {
                        1 => Outcome::OddShape {
                            rig: 1,
                            off: 0.0,
                            cost: 0.1,
                            share: 1.0,
                            refusal: Refusal::LimbsDiffer("arms"),
                            loops: 0,
                        },
                        2 => Outcome::Refused {
                            refusal: Refusal::TooFewLimbs,
                            loops: 0,
                        },
                        _ => Outcome::Rigged {
                            rig: 3,
                            off: 0.0,
                            cost: 3.0,
                            share: 1.0,
                        },
                    }
                });
            (chosen, tried)
        };
        assert_eq!(run(3).0.ok(), Some(3), "the figure of a plausible shape");
        assert_eq!(run(3).1, 3, "the odd figure does not end the search");
        assert_eq!(run(2).0.ok(), Some(1), "no other figure: the odd one");
    }

    #[test]
    fn a_surface_past_the_budget_is_not_rigged() {
        // Four doubtful figures, of 100, 100, 300 and 50 vertices, and room
        // for 250: the third is not rigged, the fourth, smaller, still is,
        // and the best of the three rigged is kept.
        let sizes = [100, 100, 300, 50];
        let costs = [3.0, 2.0, 0.5, 2.5];
        let (mut tried, mut rigged) = (0, Vec::new());
        let chosen = Search::new(plan(4), Budget::new(250))
            .run(&tetrahedron(), |_, budget| {
                let i = tried;
                tried += 1;
                if !budget.take(sizes[i]) {
                    return Outcome::OverBudget { vertices: sizes[i] };
                }
                rigged.push(i);
                Outcome::Rigged {
                    rig: i,
                    off: 0.0,
                    cost: costs[i],
                    share: 1.0,
                }
            })
            .unwrap();
        assert_eq!(rigged, [0, 1, 3]);
        assert_eq!(chosen, 1);
    }

    #[test]
    fn a_figure_larger_than_the_budget_is_still_rigged_once() {
        let mut budget = Budget::new(10);
        assert!(budget.take(100), "the first surface");
        assert!(!budget.take(1), "nothing is left after it");
    }
}
