//! An OBJ bound with its materials: the MTL files and textures dropped with
//! it, held by the page in memory and looked up here by the path the core
//! asks for (relative to the OBJ's folder; the core never asks for one out of
//! it, see `isorig_core::input::mtl`).

use isorig_core::rig::joint_positions;
use isorig_core::Options;
use wasm_bindgen::prelude::*;

/// A rigged GLB and what the binding had to say (materials that could not be
/// had, and the like).
#[wasm_bindgen]
pub struct BoundObj {
    glb: Vec<u8>,
    warnings: Vec<String>,
}

#[wasm_bindgen]
impl BoundObj {
    /// The rigged GLB (Uint8Array).
    #[wasm_bindgen(getter)]
    pub fn glb(&self) -> Vec<u8> {
        self.glb.clone()
    }

    /// Warnings, in words.
    #[wasm_bindgen(getter)]
    pub fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
}

/// [`crate::rig_with_joints`] keeping the OBJ's materials: `files` is an
/// object from each file's path relative to the OBJ's folder (`tex/skin.png`,
/// `/` between folders) to its bytes (a Uint8Array or ArrayBuffer), or
/// undefined. The GLB has one primitive per material, with its base colour
/// and its PNG or JPEG texture; a missing MTL or texture is a warning.
#[wasm_bindgen]
pub fn bind_obj_files(
    bytes: &[u8],
    joints: &[f64],
    bones: Option<String>,
    files: JsValue,
) -> Result<BoundObj, JsError> {
    let options = Options {
        bones: crate::bone_names(bones)?,
        ..Options::default()
    };
    let joints = joint_positions(joints).map_err(|e| JsError::new(&e.to_string()))?;
    let mut fetch = |path: &str, limit: usize| -> Result<Vec<u8>, String> {
        let value = if files.is_object() {
            js_sys::Reflect::get(&files, &JsValue::from_str(path)).unwrap_or(JsValue::UNDEFINED)
        } else {
            JsValue::UNDEFINED
        };
        if value.is_undefined() || value.is_null() {
            return Err(
                "was not given with the OBJ (drop or pick it together with the OBJ)".into(),
            );
        }
        let array = if value.is_instance_of::<js_sys::ArrayBuffer>() {
            js_sys::Uint8Array::new(&value)
        } else if value.is_instance_of::<js_sys::Uint8Array>() {
            value.unchecked_into::<js_sys::Uint8Array>()
        } else {
            return Err("was given as something other than bytes".into());
        };
        if array.length() as usize > limit {
            return Err(format!("is over the {} MB read for one", limit >> 20));
        }
        Ok(array.to_vec())
    };
    isorig_core::bind_obj(bytes, &joints, &options, &mut fetch)
        .map(|bound| BoundObj {
            glb: bound.glb,
            warnings: bound.warnings,
        })
        .map_err(|e| JsError::new(&e.to_string()))
}

/// [`crate::rig_arrays_with_joints`] keeping a glTF file's looks, as the page
/// read them with three.js: `looks` is `{ uvs: Float32Array (two per vertex,
/// v growing upwards), triangleMaterials: Uint32Array (an index into
/// materials per triangle), materials: [{ name, colour: [r, g, b, a] (linear),
/// image?: Uint8Array (PNG or JPEG as stored), imageError?: string }] }`.
#[wasm_bindgen]
pub fn bind_arrays_looks(
    positions: &[f32],
    indices: &[u32],
    joints: &[f64],
    bones: Option<String>,
    looks: JsValue,
) -> Result<BoundObj, JsError> {
    let options = Options {
        bones: crate::bone_names(bones)?,
        ..Options::default()
    };
    let joints = joint_positions(joints).map_err(|e| JsError::new(&e.to_string()))?;
    let get = |from: &JsValue, key: &str| {
        js_sys::Reflect::get(from, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
    };
    let uvs = get(&looks, "uvs")
        .dyn_into::<js_sys::Float32Array>()
        .ok()
        .map(|a| a.to_vec());
    let per_triangle = get(&looks, "triangleMaterials")
        .dyn_into::<js_sys::Uint32Array>()
        .map(|a| a.to_vec())
        .unwrap_or_default();
    let mut given = Vec::new();
    if let Ok(list) = get(&looks, "materials").dyn_into::<js_sys::Array>() {
        for m in list.iter() {
            let colour = get(&m, "colour")
                .dyn_into::<js_sys::Array>()
                .ok()
                .map(|c| [0, 1, 2, 3].map(|k| c.get(k).as_f64().unwrap_or(1.0) as f32))
                .unwrap_or([1.0; 4]);
            let image = match get(&m, "image").dyn_into::<js_sys::Uint8Array>() {
                Ok(bytes) => Some(Ok(bytes.to_vec())),
                Err(_) => get(&m, "imageError").as_string().map(Err),
            };
            given.push(isorig_core::input::GivenMaterial {
                name: get(&m, "name").as_string().unwrap_or_default(),
                base_colour: colour,
                image,
            });
        }
    }
    let materials = isorig_core::input::given_materials(given, &per_triangle);
    isorig_core::bind_arrays(
        positions,
        indices,
        uvs.as_deref(),
        materials,
        &joints,
        &options,
    )
    .map(|bound| BoundObj {
        glb: bound.glb,
        warnings: bound.warnings,
    })
    .map_err(|e| JsError::new(&e.to_string()))
}
