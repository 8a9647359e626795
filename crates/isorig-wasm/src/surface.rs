//! The working surface and its geodesic distance from the head, for colouring
//! the surface by distance (the viewer's "distance from head" view).
//!
//! The surface is the one the pipeline measured on: the input as loaded and
//! cleaned, the input with bridges between pieces, or the solid proxy. So its
//! vertices are not the input's. Each getter copies once out of wasm memory;
//! all are empty (and `isoline_step` is 0) when debug data was not kept.
//!
//! ```js
//! const r = extract_obj(bytes, {}, null);
//! const xyz = r.surface_positions;   // Float32Array, 3 per vertex
//! const tri = r.surface_triangles;   // Uint32Array, 3 per triangle
//! const d = r.from_head;             // Float32Array, 1 per vertex; Infinity where unreached
//! const step = r.isoline_step;       // head isoline k lies at d = k * step
//! ```

use super::Extraction;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
impl Extraction {
    /// The working surface: xyz per vertex, input frame (Float32Array, 3 × vertex count).
    #[wasm_bindgen(getter)]
    pub fn surface_positions(&self) -> Vec<f32> {
        self.flat.surface_positions.clone()
    }

    /// The working surface: three vertex indices per triangle (Uint32Array).
    #[wasm_bindgen(getter)]
    pub fn surface_triangles(&self) -> Vec<u32> {
        self.flat.surface_triangles.clone()
    }

    /// Geodesic distance from the head top at each working-surface vertex, in
    /// the input's units (Float32Array, one per vertex; `Infinity` on pieces the
    /// distance did not reach).
    #[wasm_bindgen(getter)]
    pub fn from_head(&self) -> Vec<f32> {
        self.flat.from_head.clone()
    }

    /// Spacing of the head isolines: level `k` (see `isoline_levels`) lies at
    /// distance `k × isoline_step` from the head; 0 without debug data.
    #[wasm_bindgen(getter)]
    pub fn isoline_step(&self) -> f32 {
        self.flat.step
    }
}

#[cfg(test)]
mod tests {
    use crate::convert::{self, Settings};
    use isorig_core::mannequin::{self, Pose, PoseName};
    use isorig_core::Input;

    #[test]
    fn surface_arrays_have_the_documented_layout() {
        let built = mannequin::build(&Pose::named(PoseName::A), 0.03);
        let (positions, indices) = convert::mesh_arrays(&built.mesh);
        let options = Settings::default().to_options().unwrap();
        let extraction = isorig_core::extract(
            Input::Arrays {
                positions: &positions,
                indices: &indices,
            },
            &options,
        )
        .unwrap();
        let flat = convert::flatten(&extraction);
        let n = flat.surface_positions.len() / 3;
        assert!(n > 0);
        assert_eq!(flat.surface_positions.len() % 3, 0);
        assert_eq!(flat.surface_triangles.len() % 3, 0);
        assert!(flat.surface_triangles.iter().all(|&i| (i as usize) < n));
        assert_eq!(flat.from_head.len(), n);
        assert!(flat.step > 0.0);
        // The head top is at distance 0; the feet are farthest, well over a metre away.
        let finite: Vec<f32> = flat
            .from_head
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        assert!(finite.iter().all(|&d| d >= 0.0));
        assert!(finite.iter().copied().fold(f32::MAX, f32::min) < 0.05);
        assert!(finite.iter().copied().fold(0.0, f32::max) > 1.2);
        // The big arrays stay out of the debug JSON.
        assert!(!flat.debug_json.unwrap().contains("from_head"));
    }

    #[test]
    fn without_debug_data_the_arrays_are_empty() {
        let built = mannequin::build(&Pose::named(PoseName::A), 0.03);
        let (positions, indices) = convert::mesh_arrays(&built.mesh);
        let options = Settings {
            keep_debug: Some(false),
            ..Settings::default()
        }
        .to_options()
        .unwrap();
        let extraction = isorig_core::extract(
            Input::Arrays {
                positions: &positions,
                indices: &indices,
            },
            &options,
        )
        .unwrap();
        let flat = convert::flatten(&extraction);
        assert!(flat.surface_positions.is_empty() && flat.from_head.is_empty());
        assert_eq!(flat.step, 0.0);
    }
}
