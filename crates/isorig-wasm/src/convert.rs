//! Plain-Rust conversions between the core's types and what crosses the wasm
//! boundary: settings by name, flat arrays, and the debug data as JSON. Nothing
//! here touches JavaScript, so it is tested natively.

use isorig_core::debug::{AttemptRecord, DebugData};
use isorig_core::input::{in_input_frame, LoadedMesh};
use isorig_core::options::{Options, UnknownName};
use isorig_core::pipeline::Extraction;
use isorig_core::skeleton::{Skeleton, JOINT_NAMES, JOINT_PARENTS};
use serde::Serialize;

/// Extraction settings as the page gives them: every field optional, names as
/// strings. [`Settings::to_options`] fills the rest with the core's defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Settings {
    pub method: Option<String>,
    pub solver: Option<String>,
    pub levels: Option<f64>,
    pub window: Option<f64>,
    pub angle_threshold_deg: Option<f64>,
    /// `auto` (the input itself when it is one closed piece) or `proxy`
    /// (always the solid rebuilt from voxels).
    pub surface: Option<String>,
    /// Defaults to true: the viewer draws the isolines and profiles.
    pub keep_debug: Option<bool>,
    /// The head top, two hand tips and two toe tips a person marked, 15
    /// numbers (see [`isorig_core::GivenEnds::from_flat`]).
    pub ends: Option<Vec<f64>>,
}

/// The keys of the JavaScript options object, in the order of [`Settings`].
pub const SETTING_KEYS: [&str; 8] = [
    "method",
    "solver",
    "levels",
    "window",
    "angleThresholdDeg",
    "surface",
    "keepDebug",
    "ends",
];

impl Settings {
    /// The core's options; an unknown name or a non-whole count is an error that
    /// says which setting and what is allowed. Ranges are checked by the core.
    pub fn to_options(&self) -> Result<Options, String> {
        let mut options = Options {
            keep_debug: self.keep_debug.unwrap_or(true),
            ..Options::default()
        };
        let named = |e: UnknownName| format!("bad option: {e}");
        if let Some(name) = &self.method {
            options.method = name.parse().map_err(named)?;
        }
        if let Some(name) = &self.solver {
            options.solver = name.parse().map_err(named)?;
        }
        if let Some(levels) = self.levels {
            options.levels = whole("levels", levels)?;
        }
        if let Some(window) = self.window {
            options.window = whole("window", window)?;
        }
        if let Some(angle) = self.angle_threshold_deg {
            options.angle_threshold_deg = angle as f32;
        }
        if let Some(name) = &self.surface {
            options.surface = name.parse().map_err(named)?;
        }
        if let Some(ends) = &self.ends {
            let ends = isorig_core::GivenEnds::from_flat(ends).map_err(|e| e.to_string())?;
            options.ends = Some(ends);
        }
        Ok(options)
    }
}

fn whole(what: &str, value: f64) -> Result<usize, String> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 1e9 {
        Ok(value as usize)
    } else {
        Err(format!(
            "bad option: {what} must be a whole number, not {value}"
        ))
    }
}

/// Everything the page needs from one extraction, flattened.
#[derive(Debug, Clone, Default)]
pub struct Flat {
    /// xyz per joint, [`JOINT_NAMES`] order (66 floats), for drawing: single
    /// precision (the skeleton file has them in double).
    pub joints: Vec<f32>,
    /// Index of each joint's parent in [`JOINT_NAMES`], -1 for the root.
    pub parents: Vec<i32>,
    /// xyz of head, hand_l, hand_r, foot_l, foot_r (15 floats).
    pub features: Vec<f32>,
    pub skeleton_json: String,
    /// [`DebugView`] as JSON, when debug data was kept.
    pub debug_json: Option<String>,
    /// Head isolines: xyz of all points, polyline after polyline.
    pub isoline_points: Vec<f32>,
    /// Polyline `i` is points `starts[i]..starts[i + 1]` (so one more entry than polylines).
    pub isoline_starts: Vec<u32>,
    /// Level index (1 = nearest the head) of each polyline.
    pub isoline_levels: Vec<u32>,
    /// The working surface: xyz per vertex (input frame).
    pub surface_positions: Vec<f32>,
    /// The working surface: three vertex indices per triangle.
    pub surface_triangles: Vec<u32>,
    /// Geodesic distance from the head top per working-surface vertex
    /// (`f32::INFINITY` where a piece was not reached).
    pub from_head: Vec<f32>,
    /// Isoline spacing: head isoline level `k` lies at distance `k * step`.
    pub step: f32,
    /// The mesh the core read (welded), for display: xyz per vertex, input frame.
    pub mesh_positions: Vec<f32>,
    /// Three vertex indices per triangle of `mesh_positions`.
    pub mesh_indices: Vec<u32>,
}

/// The debug data for the viewer, without the head isolines (those go out as flat
/// arrays).
#[derive(Debug, Clone, Serialize)]
pub struct DebugView {
    /// Per limb (`arm_l`, `arm_r`, `leg_l`, `leg_r`) and `torso`: rows of
    /// `[level, angle_deg, circularity, perimeter]`, tip first.
    pub profiles: Vec<(String, Vec<[f32; 4]>)>,
    /// Centreline points per limb and torso; point `i` is the centre of profile row `i`.
    pub centrelines: Vec<(String, Vec<[f32; 3]>)>,
    /// Limb isolines per limb (closed polylines).
    pub limb_isolines: Vec<(String, Vec<Vec<[f32; 3]>>)>,
    /// Per limb: its tip and its root.
    pub limb_ends: Vec<(String, [f32; 3], [f32; 3])>,
    /// Per limb: the joints placed on it and the profile row each was chosen at.
    pub joint_rows: Vec<(String, Vec<(String, usize)>)>,
    /// Per limb joint: the rule that placed it (see the core's `DebugData`).
    pub joint_rules: Vec<(String, String)>,
    pub body_length: f32,
    pub leg_separation: f32,
    /// Which working surface was used.
    pub surface: String,
    /// Every working surface the search tried: its name, milliseconds, and
    /// what came of it.
    pub attempts: Vec<AttemptRecord>,
}

/// Flatten one extraction.
pub fn flatten(extraction: &Extraction) -> Flat {
    let skeleton = &extraction.skeleton;
    let joints = skeleton
        .joints
        .iter()
        .flat_map(|j| j.position.map(|x| x as f32))
        .collect::<Vec<f32>>();
    let parents = JOINT_PARENTS
        .iter()
        .map(|p| {
            p.and_then(|p| JOINT_NAMES.iter().position(|n| *n == p))
                .map_or(-1, |i| i as i32)
        })
        .collect();
    let f = &skeleton.features;
    let features = [f.head, f.hand_l, f.hand_r, f.foot_l, f.foot_r]
        .iter()
        .flatten()
        .map(|&x| x as f32)
        .collect();
    let mut flat = Flat {
        joints,
        parents,
        features,
        skeleton_json: skeleton.to_json(),
        ..Flat::default()
    };
    if let Some(debug) = &extraction.debug {
        flat.isoline_starts.push(0);
        for (level, line) in &debug.head_isolines {
            flat.isoline_points.extend(line.iter().flatten());
            flat.isoline_starts
                .push((flat.isoline_points.len() / 3) as u32);
            flat.isoline_levels.push(*level as u32);
        }
        flat.surface_positions = debug.surface_positions.iter().flatten().copied().collect();
        flat.surface_triangles = debug.surface_triangles.iter().flatten().copied().collect();
        flat.from_head = debug.from_head.clone();
        flat.step = debug.step;
        let view = debug_view(debug, &extraction.attempts);
        flat.debug_json = serde_json::to_string(&view).ok();
    }
    flat
}

fn debug_view(debug: &DebugData, attempts: &[AttemptRecord]) -> DebugView {
    DebugView {
        profiles: debug.profiles.clone(),
        centrelines: debug.centrelines.clone(),
        limb_isolines: debug.limb_isolines.clone(),
        limb_ends: debug.limb_ends.clone(),
        joint_rows: debug.joint_rows.clone(),
        joint_rules: debug.joint_rules.clone(),
        body_length: debug.body_length,
        leg_separation: debug.leg_separation,
        surface: debug.surface.clone(),
        attempts: attempts.to_vec(),
    }
}

/// The welded mesh the core read, as flat arrays in the input's frame
/// (single precision, as it is drawn).
pub fn display_mesh(loaded: &LoadedMesh) -> (Vec<f32>, Vec<u32>) {
    let positions = loaded
        .mesh
        .positions
        .iter()
        .flat_map(|&p| in_input_frame(p, loaded.origin).map(|x| x as f32))
        .collect();
    let indices = loaded.mesh.triangles.iter().flatten().copied().collect();
    (positions, indices)
}

/// Count `load_ms`, spent loading before the extraction, in its timings.
pub fn add_load_time(skeleton: &mut Skeleton, load_ms: f64) {
    skeleton.timings_ms.insert("load".into(), load_ms);
    if let Some(total) = skeleton.timings_ms.get_mut("total") {
        *total += load_ms;
    }
}

/// A triangle mesh as flat arrays: xyz per vertex, three vertex indices per triangle.
pub fn mesh_arrays(mesh: &isorig_core::TriMesh) -> (Vec<f32>, Vec<u32>) {
    (
        mesh.positions.iter().flat_map(|p| p.to_array()).collect(),
        mesh.triangles.iter().flatten().copied().collect(),
    )
}
