//! Working surfaces: what the later stages run on.
//!
//! A clean closed figure is used as it is. Anything else (a figure in
//! pieces, an open scan, a hand resting on the body, a very large mesh) is
//! tried on a sequence of surfaces built from it: its pieces joined by
//! bridges, a tree of them, a watertight solid proxy, the input cut open
//! where a hand rests on it. [`attempts`] is the table of them, in order;
//! [`search`] walks it; [`build`] builds one surface.

pub mod attempts;
pub mod build;
pub mod search;

pub use attempts::{plan, Attempt, SurfaceKind, ATTEMPTS, FINE_PROXY};
pub use build::{sheet_edges, working_surface, WorkingSurface};
pub use search::{Budget, Outcome, Search};
