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

/// What the pipeline saw on the way, for inspection and drawing (input frame).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct DebugData {
    /// Isolines from the head: (level index, closed polyline points).
    pub head_isolines: Vec<(usize, Vec<[f32; 3]>)>,
    /// Limb isolines, per limb name (`arm_l`, `arm_r`, `leg_l`, `leg_r`).
    pub limb_isolines: Vec<(String, Vec<Vec<[f32; 3]>>)>,
    /// Centreline points per limb and for the torso.
    pub centrelines: Vec<(String, Vec<[f32; 3]>)>,
}

/// The result of one extraction.
#[derive(Debug, Clone)]
pub struct Extraction {
    pub skeleton: Skeleton,
    /// Present when `Options::keep_debug` is set.
    pub debug: Option<DebugData>,
}

/// Extract a skeleton from OBJ bytes.
pub fn extract_obj(_bytes: &[u8], _options: &Options) -> Result<Extraction, Error> {
    Err(Error::BadOption("not implemented yet".into()))
}
