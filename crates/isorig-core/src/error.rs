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
    /// The shape does not look like a human (fewer than five extremities, etc.).
    NotHuman(String),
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
            Error::NotHuman(why) => write!(f, "this does not look like a human figure: {why}"),
            Error::BadOption(why) => write!(f, "bad option: {why}"),
        }
    }
}

impl std::error::Error for Error {}
