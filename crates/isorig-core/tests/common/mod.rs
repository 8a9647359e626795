//! Helpers shared by the core's integration tests: running the pipeline on a
//! mesh, scoring its joints against the mannequin's exact ones, binding the
//! mannequin's own joints, and moving a mesh rigidly.

// Each test file is its own crate and uses a part of these helpers.
#![allow(dead_code)]
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

pub mod uv_obj;

use glam::{Mat4, Vec3};
use isorig_core::mannequin::{self, Mannequin, Pose, PoseName};
use isorig_core::skeleton::{joint_index, JOINT_NAMES};
use isorig_core::skin::{skin_weights, Rig, SkinOptions, SkinWeights};
use isorig_core::{Error, TriMesh};
use isorig_core::{Extraction, Input, Options};
use std::path::{Path, PathBuf};

/// The limb joints whose worst error the pose tests bound.
pub const LIMB: [&str; 4] = ["elbow", "wrist", "knee", "ankle"];
/// The roots of the limbs, bounded separately (they sit inside the trunk).
pub const ROOTS: [&str; 2] = ["shoulder", "hip"];

/// The pipeline on `mesh`, given as arrays as a library user would.
pub fn extract(mesh: &TriMesh, options: &Options) -> Result<Extraction, Error> {
    let positions: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let arrays = Input::Arrays {
        positions: &positions,
        indices: &indices,
    };
    isorig_core::extract(arrays, options)
}

/// The mannequin in `pose`, whole or cut into pieces.
pub fn build(pose: &Pose, cell: f32, pieces: bool) -> Mannequin {
    if pieces {
        mannequin::build_in_pieces(pose, cell)
    } else {
        mannequin::build(pose, cell)
    }
}

/// The mannequin in the T pose at the usual resolution.
pub fn t_pose() -> Mannequin {
    mannequin::build(&Pose::named(PoseName::T), 0.02)
}

/// `mesh` with every vertex moved by `transform`, the same triangles.
pub fn transformed(mesh: &TriMesh, transform: &dyn Fn(Vec3) -> Vec3) -> TriMesh {
    TriMesh {
        positions: mesh.positions.iter().map(|p| transform(*p)).collect(),
        triangles: mesh.triangles.clone(),
    }
}

/// Error of each joint in % of height, in JOINT_NAMES order.
pub fn errors(
    m: &Mannequin,
    result: &Extraction,
    transform: &dyn Fn(Vec3) -> Vec3,
    scale: f32,
) -> Vec<(&'static str, f32)> {
    JOINT_NAMES
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let predicted = result.skeleton.joint(name).expect("every joint is present");
            let truth = transform(m.joints[i]);
            (
                *name,
                predicted.distance(truth) / (m.height * scale) * 100.0,
            )
        })
        .collect()
}

/// The largest of `errors` among the joints whose names start with one of `names`.
pub fn worst(errors: &[(&'static str, f32)], names: &[&str]) -> (&'static str, f32) {
    errors
        .iter()
        .filter(|(n, _)| names.iter().any(|prefix| n.starts_with(prefix)))
        .copied()
        .fold(("", 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

/// The index of the joint `name`.
pub fn j(name: &str) -> usize {
    joint_index(name).unwrap()
}

/// Skin weights of the mannequin against its exact joints.
pub fn bind(m: &Mannequin) -> SkinWeights {
    skin_weights(&m.mesh, &Rig::canonical(&m.joints), &SkinOptions::default()).unwrap()
}

/// Sum of the weights `v` takes from the named joints.
pub fn weight_from(skin: &SkinWeights, v: usize, names: &[&str]) -> f32 {
    names.iter().map(|n| skin.weight(v, j(n))).sum()
}

/// Linear blend skinning with per-joint transforms (world, applied to bind positions).
pub fn blend(p: Vec3, js: &[u16; 4], ws: &[f32; 4], transforms: &[Mat4]) -> Vec3 {
    js.iter()
        .zip(ws)
        .map(|(jj, w)| transforms[*jj as usize].transform_point3(p) * *w)
        .sum()
}

/// The repository's root: this crate sits two folders down.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}
