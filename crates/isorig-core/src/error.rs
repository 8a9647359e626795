//! Errors the pipeline reports to the user: each says what is wrong with the input.

use std::fmt;

/// Why an extraction could not be done. Every variant is a property of the input
/// (or of the options), worded for the person who supplied it.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The file has no bytes at all.
    EmptyInput,
    /// The bytes are not a readable OBJ file.
    NotObj(String),
    /// The file parsed but holds no triangles after cleaning.
    NoFaces,
    /// A vertex coordinate is NaN or infinite (1-based vertex number as in the file).
    NonFiniteVertex(usize),
    /// A face refers to a vertex that does not exist.
    BadIndex(String),
    /// The mesh has more vertices or faces (`what`) than the configured limit.
    TooLarge {
        what: &'static str,
        count: usize,
        limit: usize,
    },
    /// All vertices coincide, or the mesh is flat: it has no volume to rig.
    Degenerate(String),
    /// The mesh is larger or smaller than single precision rigs reliably:
    /// its size, and what to do.
    OutOfRange(String),
    /// The solid proxy has nothing inside: the mesh is open wide or thinner
    /// than a voxel. A proxy closing gaps may still do.
    EmptySolid,
    /// The shape does not look like a human: what was missing or wrong.
    NotHuman(Refusal),
    /// An option is out of its range.
    BadOption(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::EmptyInput => write!(f, "the file is empty"),
            Error::NotObj(why) => write!(f, "not a readable OBJ file: {why}"),
            Error::NoFaces => write!(
                f,
                "the mesh has no faces (only points or lines, or every face is degenerate)"
            ),
            Error::NonFiniteVertex(i) => write!(f, "vertex {i} has a NaN or infinite coordinate"),
            Error::BadIndex(why) => write!(f, "a face refers to a missing vertex: {why}"),
            Error::TooLarge { what, count, limit } => write!(
                f,
                "the mesh has {count} {what}, more than the limit of {limit}; decimate it first"
            ),
            Error::Degenerate(why) => write!(f, "the mesh has no volume to rig: {why}"),
            Error::OutOfRange(why) => write!(f, "the coordinates are out of range: {why}"),
            Error::EmptySolid => write!(
                f,
                "the mesh has no volume to rig: the solid proxy came out empty (the mesh is open wide enough to let the outside in, or thinner than a voxel)"
            ),
            Error::NotHuman(why @ Refusal::SeparateFigures(_)) => write!(f, "{why}"),
            Error::NotHuman(why) => write!(f, "this does not look like a human figure: {why}"),
            Error::BadOption(why) => write!(f, "bad option: {why}"),
        }
    }
}

impl std::error::Error for Error {}

/// Why a surface shows no human: the cue that was missing. The search over
/// working surfaces branches on these (a missing limb may be freed by cutting
/// the solid's loops), and the message says it to the user.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// The surface has too few vertices to hold a figure.
    TooFewVertices(usize),
    /// Fewer than five maxima of the distance from the body's middle.
    ExtremityCount(usize),
    /// Too few far points to find five extremities from.
    FewerThanFiveExtremities,
    /// The extremities lie on pieces the distances do not join.
    ExtremitiesApart,
    /// The fifth extremity is a bump, not a limb.
    TooFewLimbs,
    /// A sixth extremity as large as the fifth.
    MoreThanFive,
    /// This limb (`hand`, `foot`) does not stick out of the body.
    NoClearLimb(&'static str),
    /// The arms branch off farther from the head than the legs.
    LimbsDoNotBranch,
    /// The two `arms` or two `legs` differ in length more than a person's.
    LimbsDiffer(&'static str),
    /// The skeleton could not be assembled from fewer than four limbs.
    NotFourLimbs,
    /// No trunk between the arms and the legs.
    NoTorso,
    /// The trunk's line has no length.
    TorsoWithoutLength,
    /// The trunk (pelvis to neck) came out this share of a leg's length.
    TrunkTooShort(f32),
    /// The pieces lie apart: the largest group that touches holds this share
    /// of the surface.
    PiecesApart { pieces: usize, held: f32 },
    /// The file holds this many separate figures of similar size (groups of
    /// pieces lying apart, each about as large as the largest).
    SeparateFigures(usize),
    /// A surface tried only cut open had no loop that could be cut.
    NoLoopCut,
    /// No surface showed an extremity.
    NoExtremities,
    /// The head, hands and feet a person marked lie on pieces the distances
    /// do not join.
    MarksApart,
    /// Two of the marked ends fall on one point of the surface.
    MarksTogether,
    /// A refusal of a surface that closes loops through itself.
    WithLoops { refusal: Box<Refusal>, loops: usize },
}

/// Hands and feet resting on a body close a few loops through it, one or two
/// each; past this, a refusal does not blame the pose.
const MAX_BODY_LOOPS: usize = 5;

impl Refusal {
    /// The refusal says a limb is missing: one may lie fused to the body (a
    /// hand resting on a hip), which cutting loops open or opening the proxy
    /// can free.
    pub fn lacks_limb(&self) -> bool {
        match self {
            Refusal::TooFewLimbs | Refusal::NoClearLimb(_) => true,
            Refusal::WithLoops { refusal, .. } => refusal.lacks_limb(),
            _ => false,
        }
    }

    /// This refusal, on a surface that closes `loops` through itself: a hand
    /// resting on a hip, or two hands joined, closes a loop through the body,
    /// and the limb it belongs to then joins the trunk at its tip. That is the
    /// likely reason, and the user can do something about it.
    pub fn with_loops(self, loops: usize) -> Refusal {
        match loops {
            0 => self,
            loops => Refusal::WithLoops {
                refusal: Box::new(self),
                loops,
            },
        }
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const TOO_FEW_LIMBS: &str = "fewer than five limb-like extremities";
        match self {
            Refusal::TooFewVertices(n) => write!(f, "the mesh has only {n} vertices"),
            Refusal::ExtremityCount(n) => {
                let noun = if *n == 1 { "extremity" } else { "extremities" };
                write!(f, "it has {n} {noun}, not five")
            }
            Refusal::FewerThanFiveExtremities => write!(f, "it has fewer than five extremities"),
            Refusal::ExtremitiesApart => {
                write!(f, "its extremities are not connected to each other")
            }
            Refusal::TooFewLimbs => write!(f, "it has {TOO_FEW_LIMBS}"),
            Refusal::MoreThanFive => {
                write!(f, "it has more than five extremities of similar size")
            }
            Refusal::NoClearLimb(name) => write!(
                f,
                "it has no clear {name}: {TOO_FEW_LIMBS} (a head, two arms, two legs)"
            ),
            Refusal::LimbsDoNotBranch => write!(f, "its limbs do not branch like arms and legs"),
            Refusal::LimbsDiffer(pair) => write!(
                f,
                "its two {pair} differ too much in length (a hand or foot may rest against the body)"
            ),
            Refusal::NotFourLimbs => write!(f, "it does not have four limbs"),
            Refusal::NoTorso => write!(f, "no torso was found between the arms and the legs"),
            Refusal::TorsoWithoutLength => write!(f, "its torso has no length"),
            Refusal::TrunkTooShort(share) => write!(
                f,
                "its trunk comes out {:.0} % as long as its legs, where a human's is about 60 %: arms lying against the body may hide the hands",
                100.0 * share
            ),
            Refusal::PiecesApart { pieces, held } => write!(
                f,
                "its {pieces} pieces lie apart: the largest group of them that touch holds {:.0} % of its surface",
                100.0 * held
            ),
            Refusal::SeparateFigures(count) => write!(
                f,
                "the file holds {count} separate figures of similar size; rig one at a time"
            ),
            Refusal::NoLoopCut => write!(f, "no loop could be cut"),
            Refusal::NoExtremities => write!(f, "no extremities were found"),
            Refusal::MarksApart => write!(
                f,
                "the head, hands and feet marked lie on parts of it that do not join"
            ),
            Refusal::MarksTogether => write!(
                f,
                "two of the head, hands and feet marked fall on the same point of it: mark each tip once"
            ),
            Refusal::WithLoops { refusal, loops } if *loops > MAX_BODY_LOOPS => write!(
                f,
                "{refusal}; its surface closes {loops} loops through itself, more than hands and feet resting on a body could"
            ),
            Refusal::WithLoops { refusal, loops } => write!(
                f,
                "{refusal}; its surface closes {loops} loop{} through the body, as a hand resting on a hip or hands joined together do: pose the hands apart from the body",
                if *loops == 1 { "" } else { "s" }
            ),
        }
    }
}
