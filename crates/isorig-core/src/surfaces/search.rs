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
/// 2^-doubts times its share among rival readings, is over one half there:
/// not doubtful).
pub const PLAUSIBLE: f32 = 1.0;

/// How far out of proportion (see [`crate::skeleton::disproportion`]) counts
/// as one tolerance of doubt.
const DISPROPORTION_TOLERANCE: f32 = 0.1;

/// What came of one attempt.
pub enum Outcome<R> {
    /// A skeleton; how far it is from human proportions (0 within them;
    /// see [`crate::skeleton::disproportion`]); and how implausible the
    /// figure is: its roles' charges, the skeleton's own doubts and its
    /// rival readings' (0 for a body that shows nothing a body would not).
    Rigged { rig: R, off: f32, cost: f32 },
    /// The surface shows no human; `loops`: how many loops it closes
    /// through itself, as far as it can tell.
    Refused { refusal: Refusal, loops: usize },
    /// The surface is one whose pieces lie apart: not one figure.
    Apart(Refusal),
    /// A proxy with nothing inside (a mesh open wide, or thinner than a
    /// voxel): the next one may close the gaps.
    Empty,
    /// A surface only worth trying cut open had no loop to cut.
    Skipped,
    /// The surface could not be built, or rigging it failed for a reason
    /// other than its shape (a proxy too large for memory).
    Failed(Error),
}

impl<R> Outcome<R> {
    /// What came of the attempt, in a few words (for the debug data).
    pub fn summary(&self) -> String {
        match self {
            Outcome::Rigged { off, cost, .. } => {
                format!("rigged: implausibility {cost:.2}, out of proportion by {off:.2}")
            }
            Outcome::Refused { refusal, loops: 0 } => format!("refused: {refusal}"),
            Outcome::Refused { refusal, loops } => {
                format!("refused, {loops} loops through itself: {refusal}")
            }
            Outcome::Apart(refusal) => format!("pieces apart: {refusal}"),
            Outcome::Empty => "empty: nothing inside the proxy".into(),
            Outcome::Skipped => "skipped: no loop to cut".into(),
            Outcome::Failed(e) => format!("failed: {e}"),
        }
    }
}

/// The state of the search: what is left to try, the best skeleton so far,
/// and what the refusals said.
pub struct Search<R> {
    queue: VecDeque<Attempt>,
    /// The best skeleton so far, and how far it is from human proportions.
    /// It is kept whole (its surface and fields too) while the others are
    /// built: at most one more working surface's worth of memory.
    best: Option<(f32, R)>,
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
    pub fn new(plan: Vec<Attempt>) -> Search<R> {
        Search {
            queue: plan.into(),
            best: None,
            first_refusal: None,
            missing_limb: false,
            solid_loops: 0,
            empty: false,
        }
    }

    /// Try the attempts in order with `rig` until one shows a human of human
    /// proportions; where none does, the one nearest them. `loaded` is the
    /// input, for the words of a refusal.
    pub fn run(
        mut self,
        loaded: &LoadedMesh,
        mut rig: impl FnMut(SurfaceKind) -> Outcome<R>,
    ) -> Result<R, Error> {
        while let Some(attempt) = self.queue.pop_front() {
            if attempt.turn == Turn::AfterMissingLimb && !self.missing_limb {
                continue;
            }
            let done = match rig(attempt.kind) {
                Outcome::Rigged { rig, off, cost } => self.rigged(rig, off, cost),
                Outcome::Refused { refusal, loops } => {
                    self.refused(attempt.kind, refusal, loops);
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
                Outcome::Skipped => false,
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
    fn rigged(&mut self, rig: R, off: f32, cost: f32) -> bool {
        // Out of proportion by a tenth counts as one of the figure's doubts
        // past its range by one tolerance (see the skeleton's confidence).
        let disproportion = (off / DISPROPORTION_TOLERANCE).powi(2);
        let score = cost + disproportion;
        if self.best.as_ref().is_none_or(|(best, _)| score < *best) {
            self.best = Some((score, rig));
        }
        // A plausible figure ends the search; one that is not (armour taken
        // for a hand, a head taken for a foot, or roles that bridges between
        // pieces make lopsided) is kept while the other surfaces are tried,
        // and the most plausible one is used.
        if score < PLAUSIBLE {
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

    /// The best skeleton, or why there is none.
    fn finish(self, loaded: &LoadedMesh) -> Result<R, Error> {
        if let Some((_, rig)) = self.best {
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
