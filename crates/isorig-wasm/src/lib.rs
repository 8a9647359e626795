//! isorig-wasm: the browser's door to isorig-core.
//!
//! A thin layer: it converts settings, errors and results and does nothing else.
//! Errors reach JavaScript as `Error`s carrying the core's message; a panic (a bug)
//! is logged with `console.error` before the module traps.
//!
//! Results are copied out of wasm memory once, as typed arrays whose layout is
//! spelled out on each getter. Every getter copies, so call each one once.
//!
//! ```js
//! import init, { mannequin, extract_arrays } from './pkg/isorig_wasm.js';
//! await init();
//! const m = mannequin('a', 0.02);
//! const r = extract_arrays(m.positions, m.indices, { levels: 150 }, stage => console.log(stage));
//! const xyz = r.joints; // Float32Array(66), JOINT_NAMES order
//! ```

pub mod convert;
mod materials;
mod surface;

pub use materials::{bind_arrays_looks, bind_obj_files, BoundObj};

use convert::{Flat, Settings, SETTING_KEYS};
use isorig_core::gltf::BoneNames;
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::options::OptionSpec;
use isorig_core::rig::joint_positions;
use isorig_core::skeleton::JOINT_NAMES;
use isorig_core::{Input, Options};
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);

    /// Milliseconds, in windows, workers and Node alike.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// The settings a person chooses, with their defaults and ranges, as JSON:
/// `[{key, flag, help, type: "choice" | "whole" | "number", default,
/// choices | min, max}]` (the core's [`OptionSpec`] table). The page builds
/// its fields' ranges from it.
#[wasm_bindgen]
pub fn option_specs() -> String {
    OptionSpec::table_json().to_string()
}

/// Runs when the module is instantiated.
#[wasm_bindgen(start)]
pub fn start() {
    set_panic_hook();
}

/// Send panic messages to `console.error` (otherwise a trap says only "unreachable").
/// Called at start; calling it again is harmless.
#[wasm_bindgen]
pub fn set_panic_hook() {
    #[cfg(target_arch = "wasm32")]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            std::panic::set_hook(Box::new(|info| {
                console_error(&format!(
                    "isorig-wasm panicked (a bug, please report it): {info}"
                ));
            }));
        });
    }
}

/// The 22 joint names, in the order of every joint array.
#[wasm_bindgen]
pub fn joint_names() -> Vec<String> {
    JOINT_NAMES.iter().map(|n| n.to_string()).collect()
}

/// The names of the procedural mannequin's poses: the named test poses, then
/// hands on the hips (each arm closes a loop through the body, see
/// `isorig_core::contacts`).
#[wasm_bindgen]
pub fn pose_names() -> Vec<String> {
    PoseName::ALL
        .iter()
        .map(|p| p.name())
        .chain([HANDS_ON_HIPS])
        .map(String::from)
        .collect()
}

const HANDS_ON_HIPS: &str = "hands_on_hips";

fn pose_by_name(name: &str) -> Option<Pose> {
    if name == HANDS_ON_HIPS {
        return Some(Pose::hands_on_hips(true));
    }
    PoseName::from_name(name).map(Pose::named)
}

/// A triangle mesh copied out of wasm.
#[wasm_bindgen]
pub struct MeshArrays {
    positions: Vec<f32>,
    indices: Vec<u32>,
    joints: Vec<f32>,
}

#[wasm_bindgen]
impl MeshArrays {
    /// xyz per vertex (Float32Array, 3 × vertex count).
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Vec<f32> {
        self.positions.clone()
    }

    /// Three vertex indices per counter-clockwise triangle (Uint32Array).
    #[wasm_bindgen(getter)]
    pub fn indices(&self) -> Vec<u32> {
        self.indices.clone()
    }

    /// For a mannequin, its exact joints: xyz per joint in `joint_names()` order
    /// (Float32Array(66)); empty otherwise.
    #[wasm_bindgen(getter)]
    pub fn joints(&self) -> Vec<f32> {
        self.joints.clone()
    }
}

/// The procedural human in a named pose (`t`, `a`, `arms_raised`, `bent`,
/// `sitting`, `crouching`, `stride`, `hands_on_hips`), meshed with cells of `cell` metres
/// (0.02 gives a few thousand vertices). Y is up, metres.
#[wasm_bindgen]
pub fn mannequin(pose: &str, cell: f32) -> Result<MeshArrays, JsError> {
    build_mannequin(pose, cell).map_err(|e| JsError::new(&e))
}

fn build_mannequin(pose: &str, cell: f32) -> Result<MeshArrays, String> {
    let named = pose_by_name(pose)
        .ok_or_else(|| format!("unknown pose '{pose}' (one of {})", pose_names().join(", ")))?;
    let built = mannequin::build(&named, cell);
    let (positions, indices) = convert::mesh_arrays(&built.mesh);
    Ok(MeshArrays {
        positions,
        indices,
        joints: built.joints.iter().flat_map(|p| p.to_array()).collect(),
    })
}

/// One extraction's results, copied out of wasm.
#[wasm_bindgen]
pub struct Extraction {
    flat: Flat,
}

#[wasm_bindgen]
impl Extraction {
    /// xyz per joint in `joint_names()` order (Float32Array(66)), in the input's frame.
    #[wasm_bindgen(getter)]
    pub fn joints(&self) -> Vec<f32> {
        self.flat.joints.clone()
    }

    /// Parent index of each joint, -1 for the root (Int32Array(22)).
    #[wasm_bindgen(getter)]
    pub fn parents(&self) -> Vec<i32> {
        self.flat.parents.clone()
    }

    /// The five feature points: xyz of head, hand_l, hand_r, foot_l, foot_r (Float32Array(15)).
    #[wasm_bindgen(getter)]
    pub fn features(&self) -> Vec<f32> {
        self.flat.features.clone()
    }

    /// The skeleton file (`format: isorig-skeleton`): joints, features, stage
    /// timings in ms, warnings.
    #[wasm_bindgen(getter)]
    pub fn skeleton_json(&self) -> String {
        self.flat.skeleton_json.clone()
    }

    /// Debug data as JSON (profiles, centrelines, limb isolines, limb ends, the rows
    /// of the chosen joints, the surface used), or undefined when not kept. Limbs
    /// are named `arm_l`, `arm_r`, `leg_l`, `leg_r`; profile rows are
    /// `[level, angle_deg, circularity, perimeter]`.
    #[wasm_bindgen(getter)]
    pub fn debug_json(&self) -> Option<String> {
        self.flat.debug_json.clone()
    }

    /// Head isolines: xyz of every point, polyline after polyline (Float32Array).
    #[wasm_bindgen(getter)]
    pub fn isoline_points(&self) -> Vec<f32> {
        self.flat.isoline_points.clone()
    }

    /// Polyline `i` holds points `starts[i]..starts[i+1]` of `isoline_points`
    /// (Uint32Array, polyline count + 1; empty without debug data).
    #[wasm_bindgen(getter)]
    pub fn isoline_starts(&self) -> Vec<u32> {
        self.flat.isoline_starts.clone()
    }

    /// For an OBJ, the mesh as the core read and welded it, in the input's
    /// frame: xyz per vertex (Float32Array; empty for arrays, which the
    /// caller has). The page shows this, not its own reading of the file.
    #[wasm_bindgen(getter)]
    pub fn mesh_positions(&self) -> Vec<f32> {
        self.flat.mesh_positions.clone()
    }

    /// Three vertex indices per triangle of [`Extraction::mesh_positions`]
    /// (Uint32Array).
    #[wasm_bindgen(getter)]
    pub fn mesh_indices(&self) -> Vec<u32> {
        self.flat.mesh_indices.clone()
    }

    /// Level of each head isoline, 1 nearest the head (Uint32Array).
    #[wasm_bindgen(getter)]
    pub fn isoline_levels(&self) -> Vec<u32> {
        self.flat.isoline_levels.clone()
    }
}

/// Extract the skeleton of an OBJ file.
///
/// `options`: an object with any of `method` (`isorig`, `paper`, `circularity`,
/// `perimeter`), `solver` (`unfolding`, `dijkstra`), `levels`, `window`,
/// `angleThresholdDeg`, `surface` (`auto`, `proxy`), `keepDebug` (default
/// true), `ends` (the head top, a hand tip, the other, a toe tip, the other:
/// five `[x, y, z]` in the file's frame, taken as given for a figure whose
/// ends come out wrong), or undefined for the defaults.
/// `progress` is called with each stage's name (`load`, `surface`, `geodesic`,
/// `isolines`, `joints`) as it starts.
#[wasm_bindgen]
pub fn extract_obj(
    bytes: &[u8],
    options: JsValue,
    progress: Option<js_sys::Function>,
) -> Result<Extraction, JsError> {
    let options = settings_from_js(&options)?
        .to_options()
        .map_err(|e| JsError::new(&e))?;
    let mut report = reporter(progress);
    let fail = |e: isorig_core::Error| JsError::new(&e.to_string());
    options.validate().map_err(fail)?;
    let start = performance_now();
    report("load");
    let loaded = isorig_core::input::load_obj(bytes, options.limits).map_err(fail)?;
    let load_ms = performance_now() - start;
    let mut extraction =
        isorig_core::extract_loaded_with(&loaded, &options, &performance_now, &mut report)
            .map_err(fail)?;
    convert::add_load_time(&mut extraction.skeleton, load_ms);
    let mut flat = convert::flatten(&extraction);
    (flat.mesh_positions, flat.mesh_indices) = convert::display_mesh(&loaded);
    Ok(Extraction { flat })
}

/// Extract the skeleton of a mesh given as arrays: `positions` xyz per vertex,
/// `indices` three per triangle. Options and progress as for [`extract_obj`].
#[wasm_bindgen]
pub fn extract_arrays(
    positions: &[f32],
    indices: &[u32],
    options: JsValue,
    progress: Option<js_sys::Function>,
) -> Result<Extraction, JsError> {
    let options = settings_from_js(&options)?
        .to_options()
        .map_err(|e| JsError::new(&e))?;
    let mut report = reporter(progress);
    let arrays = Input::Arrays { positions, indices };
    let extraction = isorig_core::extract_with(arrays, &options, &performance_now, &mut report)
        .map_err(|e| JsError::new(&e.to_string()))?;
    Ok(Extraction {
        flat: convert::flatten(&extraction),
    })
}

fn reporter(progress: Option<js_sys::Function>) -> impl FnMut(&str) {
    move |stage: &str| {
        if let Some(f) = &progress {
            // A throwing callback must not stop the extraction.
            let _ = f.call1(&JsValue::NULL, &JsValue::from_str(stage));
        }
    }
}

fn settings_from_js(value: &JsValue) -> Result<Settings, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(Settings::default());
    }
    if !value.is_object() {
        return Err(JsError::new("bad option: options must be an object"));
    }
    for key in js_sys::Object::keys(value.unchecked_ref::<js_sys::Object>()).iter() {
        let key = key.as_string().unwrap_or_default();
        if !SETTING_KEYS.contains(&key.as_str()) {
            return Err(JsError::new(&format!(
                "bad option: unknown option '{key}' (known: {})",
                SETTING_KEYS.join(", ")
            )));
        }
    }
    let get = |key: &str| -> Option<JsValue> {
        js_sys::Reflect::get(value, &JsValue::from_str(key))
            .ok()
            .filter(|v| !v.is_undefined() && !v.is_null())
    };
    let string = |key: &str| -> Result<Option<String>, JsError> {
        get(key)
            .map(|v| {
                v.as_string()
                    .ok_or_else(|| JsError::new(&format!("bad option: {key} must be a string")))
            })
            .transpose()
    };
    let number = |key: &str| -> Result<Option<f64>, JsError> {
        get(key)
            .map(|v| {
                v.as_f64()
                    .ok_or_else(|| JsError::new(&format!("bad option: {key} must be a number")))
            })
            .transpose()
    };
    Ok(Settings {
        method: string("method")?,
        solver: string("solver")?,
        levels: number("levels")?,
        window: number("window")?,
        angle_threshold_deg: number("angleThresholdDeg")?,
        surface: string("surface")?,
        keep_debug: get("keepDebug").map(|v| v.is_truthy()),
        ends: get("ends").map(|v| flat_numbers("ends", &v)).transpose()?,
    })
}

/// An array of numbers, or of arrays of numbers (`[[x, y, z], ...]`), as
/// one flat list.
fn flat_numbers(key: &str, value: &JsValue) -> Result<Vec<f64>, JsError> {
    let bad = || JsError::new(&format!("bad option: {key} must be an array of numbers"));
    if !js_sys::Array::is_array(value) {
        return Err(bad());
    }
    let mut out = Vec::new();
    for item in js_sys::Array::from(value).iter() {
        if js_sys::Array::is_array(&item) {
            for x in js_sys::Array::from(&item).iter() {
                out.push(x.as_f64().ok_or_else(bad)?);
            }
        } else {
            out.push(item.as_f64().ok_or_else(bad)?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use isorig_core::options::{Method, SurfaceMode};

    fn a_pose_obj() -> Vec<u8> {
        let m = build_mannequin("a", 0.03).unwrap();
        let mut obj = String::new();
        for p in m.positions.chunks_exact(3) {
            obj.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
        for t in m.indices.chunks_exact(3) {
            obj.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
        }
        obj.into_bytes()
    }

    #[test]
    fn mannequin_arrays_are_consistent() {
        let m = build_mannequin("t", 0.03).unwrap();
        assert_eq!(m.positions.len() % 3, 0);
        assert_eq!(m.indices.len() % 3, 0);
        assert!(!m.indices.is_empty());
        let n = (m.positions.len() / 3) as u32;
        assert!(m.indices.iter().all(|&i| i < n));
        assert_eq!(m.joints.len(), 66);
    }

    #[test]
    fn hands_on_the_hips_are_a_demo_pose() {
        assert!(pose_names().iter().any(|p| p == "hands_on_hips"));
        let m = build_mannequin("hands_on_hips", 0.03).unwrap();
        assert!(!m.indices.is_empty());
    }

    #[test]
    fn unknown_pose_names_the_known_ones() {
        let e = build_mannequin("dab", 0.03).err().unwrap();
        assert!(
            e.contains("unknown pose 'dab'") && e.contains("arms_raised"),
            "{e}"
        );
    }

    #[test]
    fn settings_default_to_the_core_defaults_with_debug() {
        let o = Settings::default().to_options().unwrap();
        assert_eq!(o.levels, Options::default().levels);
        assert!(o.keep_debug);
    }

    #[test]
    fn marked_ends_are_fifteen_numbers() {
        let marks: Vec<f64> = (0..15).map(f64::from).collect();
        let s = Settings {
            ends: Some(marks),
            ..Settings::default()
        };
        let ends = s.to_options().unwrap().ends.unwrap();
        assert_eq!(ends.feet[1].to_array(), [12.0, 13.0, 14.0]);
        let short = Settings {
            ends: Some(vec![1.0; 14]),
            ..Settings::default()
        };
        let e = short.to_options().unwrap_err();
        assert!(e.contains("five points, 15 numbers"), "{e}");
    }

    #[test]
    fn settings_by_name() {
        let s = Settings {
            method: Some("paper".into()),
            solver: Some("dijkstra".into()),
            levels: Some(80.0),
            window: Some(3.0),
            angle_threshold_deg: Some(150.0),
            surface: Some("proxy".into()),
            keep_debug: Some(false),
            ends: None,
        };
        let o = s.to_options().unwrap();
        assert_eq!(o.surface, SurfaceMode::Proxy);
        assert_eq!(o.method, Method::Paper);
        assert_eq!(o.levels, 80);
        assert_eq!(o.window, 3);
        assert_eq!(o.angle_threshold_deg, 150.0);
        assert!(!o.keep_debug);
    }

    #[test]
    fn the_page_settings_are_the_core_table() {
        let table: Vec<&str> = isorig_core::options::OPTION_SPECS
            .iter()
            .filter(|s| s.applies_to_extraction())
            .map(|s| s.key)
            .collect();
        let keys: Vec<&str> = SETTING_KEYS
            .into_iter()
            .filter(|k| *k != "keepDebug" && *k != "ends")
            .collect();
        assert_eq!(keys, table);
        let specs: serde_json::Value = serde_json::from_str(&option_specs()).unwrap();
        assert_eq!(specs[2]["key"], "levels");
        assert_eq!(
            (specs[2]["min"].as_u64(), specs[2]["max"].as_u64()),
            (Some(20), Some(1000))
        );
    }

    #[test]
    fn bad_settings_say_what_is_wrong() {
        let method = Settings {
            method: Some("magic".into()),
            ..Settings::default()
        };
        assert!(method
            .to_options()
            .unwrap_err()
            .contains("unknown method 'magic'"));
        let levels = Settings {
            levels: Some(10.5),
            ..Settings::default()
        };
        assert!(levels
            .to_options()
            .unwrap_err()
            .contains("levels must be a whole number"));
        let surface = Settings {
            surface: Some("voxels".into()),
            ..Settings::default()
        };
        assert!(surface
            .to_options()
            .unwrap_err()
            .contains("unknown surface 'voxels'"));
    }

    #[test]
    fn flattened_extraction_has_the_documented_layout() {
        let options = Settings::default().to_options().unwrap();
        let extraction = isorig_core::extract(Input::Obj(&a_pose_obj()), &options).unwrap();
        let flat = convert::flatten(&extraction);
        assert_eq!(flat.joints.len(), 66);
        assert!(flat.joints.iter().all(|x| x.is_finite()));
        assert_eq!(flat.parents.len(), 22);
        assert_eq!(flat.parents[0], -1);
        assert!(flat.parents[1..].iter().all(|p| (0..22).contains(p)));
        assert_eq!(flat.features.len(), 15);
        // Isoline offsets: one more than polylines, increasing, ending at the point count.
        assert_eq!(flat.isoline_starts.len(), flat.isoline_levels.len() + 1);
        assert!(flat.isoline_starts.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(
            *flat.isoline_starts.last().unwrap() as usize,
            flat.isoline_points.len() / 3
        );
        assert!(!flat.isoline_levels.is_empty());
        let debug: serde_json::Value =
            serde_json::from_str(flat.debug_json.as_ref().unwrap()).unwrap();
        let mut limbs: Vec<&str> = debug["profiles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[0].as_str().unwrap())
            .collect();
        limbs.sort_unstable();
        assert_eq!(limbs, ["arm_l", "arm_r", "leg_l", "leg_r", "torso"]);
        let rows = debug["joint_rows"].as_array().unwrap();
        assert_eq!(rows.len(), 4);
        // Every limb joint says which rule placed it.
        let rules = debug["joint_rules"].as_array().unwrap();
        let mut named: Vec<&str> = rules.iter().map(|r| r[0].as_str().unwrap()).collect();
        named.sort_unstable();
        assert_eq!(
            named,
            [
                "ankle_l", "ankle_r", "elbow_l", "elbow_r", "knee_l", "knee_r", "wrist_l",
                "wrist_r"
            ]
        );
        assert!(rules.iter().all(|r| !r[1].as_str().unwrap().is_empty()));
        let skeleton: serde_json::Value = serde_json::from_str(&flat.skeleton_json).unwrap();
        assert_eq!(skeleton["joints"].as_array().unwrap().len(), 22);
    }
}

/// Rig an OBJ file: extract its skeleton, compute skin weights and return a
/// rigged binary glTF 2.0 file (Uint8Array) with the mesh in the input's frame
/// and units. `bones` names the joints: `canonical` (default), `mixamo` or
/// `vrm`. `options` and `progress` as for [`extract_obj`]; progress also
/// reports `weights` and `export`.
#[wasm_bindgen]
pub fn rig_glb(
    bytes: &[u8],
    bones: Option<String>,
    options: JsValue,
    progress: Option<js_sys::Function>,
) -> Result<Vec<u8>, JsError> {
    let options = rig_options(bones, &options)?;
    let mut report = reporter(progress);
    isorig_core::rig_with(Input::Obj(bytes), &options, &performance_now, &mut report)
        .map(|rigged| rigged.glb)
        .map_err(|e| JsError::new(&e.to_string()))
}

/// Rigging options from the JS side: bone names and the extraction settings.
fn rig_options(bones: Option<String>, options: &JsValue) -> Result<Options, JsError> {
    let options = settings_from_js(options)?
        .to_options()
        .map_err(|e| JsError::new(&e))?;
    Ok(Options {
        bones: bone_names(bones)?,
        ..options
    })
}

fn bone_names(bones: Option<String>) -> Result<BoneNames, JsError> {
    bones.map_or(Ok(BoneNames::Canonical), |name| {
        name.parse()
            .map_err(|e| JsError::new(&format!("bad option: {e}")))
    })
}

/// [`rig_glb`] for a mesh given as arrays (`positions` xyz per vertex,
/// `indices` three per triangle): extract, bind, write the GLB (Uint8Array).
/// The GLB keeps the given vertex order; it has no texture coordinates.
#[wasm_bindgen]
pub fn rig_arrays(
    positions: &[f32],
    indices: &[u32],
    bones: Option<String>,
    options: JsValue,
    progress: Option<js_sys::Function>,
) -> Result<Vec<u8>, JsError> {
    let options = rig_options(bones, &options)?;
    let mut report = reporter(progress);
    let arrays = Input::Arrays { positions, indices };
    isorig_core::rig_with(arrays, &options, &performance_now, &mut report)
        .map(|rigged| rigged.glb)
        .map_err(|e| JsError::new(&e.to_string()))
}

/// Bind an OBJ to the given joints (no extraction: an edited skeleton) and
/// return the rigged GLB (Uint8Array). `joints`: 66 numbers (a Float32Array
/// or Float64Array), xyz per joint in `joint_names()` order, the OBJ's frame
/// and units. `bones` as for
/// [`rig_glb`]; the extra Mixamo/VRM joints are placed from these.
#[wasm_bindgen]
pub fn rig_with_joints(
    bytes: &[u8],
    joints: &[f64],
    bones: Option<String>,
) -> Result<Vec<u8>, JsError> {
    let options = Options {
        bones: bone_names(bones)?,
        ..Options::default()
    };
    let joints = joint_positions(joints).map_err(|e| JsError::new(&e.to_string()))?;
    isorig_core::bind(Input::Obj(bytes), &joints, &options)
        .map(|bound| bound.glb)
        .map_err(|e| JsError::new(&e.to_string()))
}

/// [`rig_with_joints`] for a mesh given as arrays.
#[wasm_bindgen]
pub fn rig_arrays_with_joints(
    positions: &[f32],
    indices: &[u32],
    joints: &[f64],
    bones: Option<String>,
) -> Result<Vec<u8>, JsError> {
    let options = Options {
        bones: bone_names(bones)?,
        ..Options::default()
    };
    let joints = joint_positions(joints).map_err(|e| JsError::new(&e.to_string()))?;
    isorig_core::bind(Input::Arrays { positions, indices }, &joints, &options)
        .map(|bound| bound.glb)
        .map_err(|e| JsError::new(&e.to_string()))
}
