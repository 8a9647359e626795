//! Runs the stages in order and times each one.
//! (API contract; body in progress.)

use crate::skeleton::Skeleton;
use crate::Error;

/// Which method places the limb joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Hao et al. 2011: isolines from each limb end, angle minima, else circularity minima.
    Paper,
    /// Yu 2008: isolines from the head only, circularity minima.
    Circularity,
    /// Ju 2000: perimeter changes along the limb.
    Perimeter,
}

/// Which geodesic distance solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeodesicSolver {
    /// Dijkstra on mesh edges (the paper's; 4-5 % long).
    Dijkstra,
    /// Dijkstra-ordered propagation with triangle unfolding (default; < 1 % error).
    Unfolding,
}

#[derive(Debug, Clone)]
pub struct Options {
    pub method: Method,
    pub solver: GeodesicSolver,
    /// Number of isoline levels between the head and the farthest extremity.
    pub levels: usize,
    /// Angle window, in levels.
    pub window: usize,
    /// Above this smallest centreline angle a joint counts as unbent (degrees).
    pub angle_threshold_deg: f32,
    /// Keep the isolines and centrelines for inspection.
    pub keep_debug: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Paper,
            solver: GeodesicSolver::Unfolding,
            levels: 150,
            window: 4,
            angle_threshold_deg: 160.0,
            keep_debug: false,
        }
    }
}

/// Extract a skeleton from OBJ bytes.
pub fn extract_obj(_bytes: &[u8], _options: &Options) -> Result<Skeleton, Error> {
    Err(Error::BadOption("not implemented yet".into()))
}
