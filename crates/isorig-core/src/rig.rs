//! The rig stage: extract the skeleton, skin the mesh to it and export a
//! rigged GLB ([`crate::gltf`]), or bind a mesh to joints given by the caller.

use crate::gltf::{export_mesh, rig_from_positions, write_glb, BoneNames, ExportMesh};
use crate::mesh::{self, LoadedMesh, TexCoords};
use crate::pipeline::{self, Clock, Options};
use crate::skeleton::{Skeleton, JOINT_NAMES};
use crate::skin::{self, Rig, SkinOptions, SkinWeights};
use crate::Error;
use glam::Vec3;
use std::collections::BTreeMap;

/// Settings of [`rig_obj`].
#[derive(Debug, Clone)]
pub struct RigOptions {
    /// How the skeleton is extracted.
    pub extract: Options,
    pub skin: SkinOptions,
    pub names: BoneNames,
}

impl Default for RigOptions {
    fn default() -> Self {
        RigOptions {
            extract: Options::default(),
            skin: SkinOptions::default(),
            names: BoneNames::Canonical,
        }
    }
}

/// A rigged mesh: the GLB bytes and what went into them.
#[derive(Debug, Clone)]
pub struct Rigged {
    pub glb: Vec<u8>,
    /// The extracted skeleton (canonical joints, input frame).
    pub skeleton: Skeleton,
    /// The exported joints.
    pub rig: Rig,
    pub mesh: ExportMesh,
    /// One entry per vertex of `mesh`.
    pub skin: SkinWeights,
    /// `load`, `extract` (the whole skeleton pipeline), `weights`, `export`, `total`.
    pub timings_ms: BTreeMap<String, f64>,
    pub warnings: Vec<String>,
}

/// Extract the skeleton of an OBJ, bind the mesh to it and write a GLB.
pub fn rig_obj(bytes: &[u8], options: &RigOptions) -> Result<Rigged, Error> {
    let clock = native_clock();
    rig_obj_with(bytes, options, &clock, &mut |_| {})
}

/// [`rig_obj`] with a caller's clock (milliseconds) and a progress callback
/// told each stage as it starts: the skeleton's stages, then `weights`, `export`.
pub fn rig_obj_with(
    bytes: &[u8],
    options: &RigOptions,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Rigged, Error> {
    let start = clock();
    progress("load");
    let (input, uvs) = mesh::parse_obj_with_uvs(bytes, options.extract.limits)?;
    let loaded = mesh::clean(input)?;
    rig_loaded(&loaded, uvs.as_ref(), options, clock, progress, start)
}

/// Extract the skeleton of a loaded mesh, bind it and write the GLB; `start`
/// is when loading began, for the timings.
fn rig_loaded(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    options: &RigOptions,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
    start: f64,
) -> Result<Rigged, Error> {
    let loaded_at = clock();
    let extraction = pipeline::extract_from_loaded(loaded, &options.extract, clock, progress)?;
    let extracted_at = clock();
    progress("weights");
    let positions = skeleton_positions(&extraction.skeleton)?;
    let bound = bind_loaded(
        loaded,
        uvs,
        &positions,
        options.names,
        &options.skin,
        &mut |stage| progress(stage),
    )?;
    let end = clock();
    let mut warnings = extraction.skeleton.warnings.clone();
    warnings.extend(bound.warnings);
    let weighted_at = end - bound.export_ms;
    let timings_ms = BTreeMap::from([
        ("load".to_string(), loaded_at - start),
        ("extract".to_string(), extracted_at - loaded_at),
        ("weights".to_string(), weighted_at - extracted_at),
        ("export".to_string(), end - weighted_at),
        ("total".to_string(), end - start),
    ]);
    Ok(Rigged {
        glb: bound.glb,
        skeleton: extraction.skeleton,
        rig: bound.rig,
        mesh: bound.mesh,
        skin: bound.skin,
        timings_ms,
        warnings,
    })
}

/// The 22 canonical joint positions of a skeleton ([`JOINT_NAMES`] order).
fn skeleton_positions(skeleton: &Skeleton) -> Result<[Vec3; 22], Error> {
    let mut positions = [Vec3::ZERO; 22];
    for (k, name) in JOINT_NAMES.iter().enumerate() {
        positions[k] = skeleton
            .joint(name)
            .ok_or_else(|| Error::BadOption(format!("the skeleton has no joint '{name}'")))?;
    }
    Ok(positions)
}

/// Canonical joint positions from 66 numbers (xyz per joint, [`JOINT_NAMES`]
/// order), as the page sends an edited skeleton.
pub fn joint_positions(flat: &[f32]) -> Result<[Vec3; 22], Error> {
    if flat.len() != 66 {
        return Err(Error::BadOption(format!(
            "joints must hold 66 numbers (xyz of 22 joints), not {}",
            flat.len()
        )));
    }
    if !flat.iter().all(|x| x.is_finite()) {
        return Err(Error::BadOption(
            "a joint has a NaN or infinite coordinate".into(),
        ));
    }
    let mut out = [Vec3::ZERO; 22];
    for (k, c) in flat.chunks_exact(3).enumerate() {
        out[k] = Vec3::new(c[0], c[1], c[2]);
    }
    Ok(out)
}

/// A mesh bound to a rig that was given, not extracted: the GLB and what
/// went into it.
#[derive(Debug, Clone)]
pub struct Bound {
    pub glb: Vec<u8>,
    /// The exported joints.
    pub rig: Rig,
    pub mesh: ExportMesh,
    /// One entry per vertex of `mesh`.
    pub skin: SkinWeights,
    pub warnings: Vec<String>,
    /// Time spent writing the GLB (0 without a clock).
    pub export_ms: f64,
}

/// Bind a loaded mesh to canonical joint positions (`joints`, [`JOINT_NAMES`]
/// order, the mesh's frame and units) under a naming convention and write
/// the GLB. `progress` hears `export` before the file is written.
pub fn bind_loaded(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    joints: &[Vec3; 22],
    names: BoneNames,
    options: &SkinOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Bound, Error> {
    let rig = rig_from_positions(joints, names);
    let welded_skin = skin::skin_weights(&loaded.mesh, &rig, options)?;
    let exported = export_mesh(loaded, uvs);
    let welded_source: Vec<u32> = exported
        .source
        .iter()
        .map(|&s| loaded.welded_from_input[s as usize])
        .collect();
    let skin = welded_skin.remap(&welded_source);
    progress("export");
    let clock = native_clock();
    let export_start = clock();
    let glb = write_glb(&exported, &rig, &skin, "body")?;
    let export_ms = clock() - export_start;
    let mut warnings = Vec::new();
    if skin.unreached > 0 {
        warnings.push(format!(
            "{} vertices lie on pieces apart from the body and are bound by straight-line distance",
            welded_skin.unreached
        ));
    }
    Ok(Bound {
        glb,
        rig,
        mesh: exported,
        skin,
        warnings,
        export_ms,
    })
}

/// A mesh given as arrays (`positions` xyz per vertex, `indices` three per
/// triangle), checked against `limits`, welded and analysed.
pub fn load_arrays(
    positions: &[f32],
    indices: &[u32],
    limits: mesh::LoadLimits,
) -> Result<LoadedMesh, Error> {
    if positions.len() % 3 != 0 || indices.len() % 3 != 0 {
        return Err(Error::BadIndex(
            "positions and indices must come in threes".into(),
        ));
    }
    if positions.len() / 3 > limits.max_vertices {
        return Err(Error::TooLarge {
            what: "vertices",
            count: positions.len() / 3,
            limit: limits.max_vertices,
        });
    }
    if indices.len() / 3 > limits.max_faces {
        return Err(Error::TooLarge {
            what: "faces",
            count: indices.len() / 3,
            limit: limits.max_faces,
        });
    }
    mesh::clean(mesh::TriMesh {
        positions: positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
        triangles: indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    })
}

/// [`rig_obj_with`] for a mesh given as arrays (glTF, PLY, STL read by the
/// page): no texture coordinates, vertices in the given order.
pub fn rig_arrays(
    positions: &[f32],
    indices: &[u32],
    options: &RigOptions,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Rigged, Error> {
    let start = clock();
    progress("load");
    let loaded = load_arrays(positions, indices, options.extract.limits)?;
    rig_loaded(&loaded, None, options, clock, progress, start)
}

/// Bind an OBJ to given canonical joint positions (no extraction): an edited
/// or imported skeleton. UVs are kept as in [`rig_obj`].
pub fn rig_obj_with_joints(
    bytes: &[u8],
    joints: &[Vec3; 22],
    names: BoneNames,
    options: &SkinOptions,
    limits: mesh::LoadLimits,
) -> Result<Bound, Error> {
    let (input, uvs) = mesh::parse_obj_with_uvs(bytes, limits)?;
    let loaded = mesh::clean(input)?;
    bind_loaded(&loaded, uvs.as_ref(), joints, names, options, &mut |_| {})
}

/// Bind a mesh given as arrays to given canonical joint positions.
pub fn rig_arrays_with_joints(
    positions: &[f32],
    indices: &[u32],
    joints: &[Vec3; 22],
    names: BoneNames,
    options: &SkinOptions,
    limits: mesh::LoadLimits,
) -> Result<Bound, Error> {
    let loaded = load_arrays(positions, indices, limits)?;
    bind_loaded(&loaded, None, joints, names, options, &mut |_| {})
}

#[cfg(not(target_arch = "wasm32"))]
fn native_clock() -> impl Fn() -> f64 {
    let origin = std::time::Instant::now();
    move || origin.elapsed().as_secs_f64() * 1000.0
}

#[cfg(target_arch = "wasm32")]
fn native_clock() -> impl Fn() -> f64 {
    || 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf::parse_glb;
    use crate::mesh::LoadLimits;

    #[test]
    fn arrays_bind_to_given_joints_like_the_obj_path() {
        let m = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05);
        let positions: Vec<f32> = m.mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let indices: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
        let options = SkinOptions {
            resolution: 48,
            ..SkinOptions::default()
        };
        let bound = rig_arrays_with_joints(
            &positions,
            &indices,
            &m.joints,
            BoneNames::Mixamo,
            &options,
            LoadLimits::default(),
        )
        .unwrap();
        assert_eq!(bound.mesh.positions.len(), m.mesh.positions.len());
        assert_eq!(bound.rig.joints.len(), 25);
        for w in &bound.skin.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-3);
        }
        let (json, _) = parse_glb(&bound.glb).unwrap();
        assert_eq!(json["skins"][0]["joints"].as_array().unwrap().len(), 25);
        // The OBJ path with the same joints gives the same weights.
        let obj = m.mesh.to_obj();
        let from_obj = rig_obj_with_joints(
            obj.as_bytes(),
            &m.joints,
            BoneNames::Mixamo,
            &options,
            LoadLimits::default(),
        )
        .unwrap();
        assert_eq!(from_obj.skin.joints, bound.skin.joints);
        let bad = rig_arrays_with_joints(
            &positions[..7],
            &indices,
            &m.joints,
            BoneNames::Canonical,
            &options,
            LoadLimits::default(),
        );
        assert!(bad.is_err());
    }
}
