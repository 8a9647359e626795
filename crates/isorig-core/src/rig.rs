//! The rig stage: extract the skeleton, skin the mesh to it and export a
//! rigged GLB ([`crate::gltf`]), or bind a mesh to joints given by the caller.

use crate::gltf::{
    export_mesh, group_by_material, lay_out_glb, lay_out_vrm, rig_from_positions, tpose, vrm,
    BoneNames, ExportMesh, Glb, VrmMeta,
};
use crate::input::in_mesh_frame;
use crate::input::{resolve_materials, Fetch, LoadedMesh, Materials, TexCoords};
use crate::options::Options;
use crate::pipeline::{self, Clock};
use crate::skeleton::{Skeleton, JOINT_NAMES};
use crate::skin::{self, Rig, SkinOptions, SkinWeights};
use crate::{Error, Input};
use glam::{DVec3, Vec3};
use std::collections::BTreeMap;

/// A rigged mesh: the GLB bytes and what went into them.
#[derive(Debug, Clone)]
pub struct Rigged {
    pub glb: Vec<u8>,
    /// The extracted skeleton (canonical joints, input frame).
    pub skeleton: Skeleton,
    /// The exported joints, in the frame of `mesh` (the input's, less
    /// [`ExportMesh::origin`]).
    pub rig: Rig,
    pub mesh: ExportMesh,
    /// One entry per vertex of `mesh`.
    pub skin: SkinWeights,
    /// `load`, `extract` (the whole skeleton pipeline), `weights`, `export`, `total`.
    pub timings_ms: BTreeMap<String, f64>,
    pub warnings: Vec<String>,
}

/// Extract the skeleton, bind the mesh to it and write a GLB; `progress` is
/// told each stage as it starts: the skeleton's stages, then `weights`,
/// `export`. An OBJ's texture coordinates are kept.
pub fn rig(
    input: Input,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Rigged, Error> {
    let start = clock();
    progress("load");
    let (loaded, uvs) = input.load_with_uvs(options.limits)?;
    rig_loaded(&loaded, uvs.as_ref(), None, options, clock, progress, start)
}

/// Bind a mesh to given canonical joint positions (no extraction): an edited
/// or imported skeleton, in the input's frame. An OBJ's texture coordinates
/// are kept.
pub fn bind(input: Input, joints: &[DVec3; 22], options: &Options) -> Result<Bound, Error> {
    let (loaded, uvs) = input.load_with_uvs(options.limits)?;
    bind_loaded(&loaded, uvs.as_ref(), None, joints, options)
}

/// [`bind`] for OBJ bytes whose materials are kept: the MTL files and
/// textures it names are asked of `fetch` by their path relative to the
/// OBJ's folder ([`crate::input::mtl`]); what cannot be had is a warning.
pub fn bind_obj(
    bytes: &[u8],
    joints: &[DVec3; 22],
    options: &Options,
    fetch: Fetch,
) -> Result<Bound, Error> {
    let mut read = crate::input::read_obj_with_uvs(bytes, options.limits)?;
    let materials = resolve_materials(&read.take_materials(), fetch);
    let (loaded, uvs) = read.clean_with_uvs()?;
    bind_loaded(&loaded, uvs.as_ref(), Some(materials), joints, options)
}

/// [`bind`] for a mesh given as arrays with its looks, as a renderer holds a
/// glTF file: `uvs` two per vertex (v growing upwards, as in OBJ) and the
/// materials, one primitive each ([`crate::input::given_materials`]).
pub fn bind_arrays(
    positions: &[f32],
    indices: &[u32],
    uvs: Option<&[f32]>,
    materials: Materials,
    joints: &[DVec3; 22],
    options: &Options,
) -> Result<Bound, Error> {
    let loaded = crate::input::load_arrays(positions, indices, options.limits)?;
    let mut materials = materials;
    let uvs = match uvs {
        Some(uvs) if uvs.len() == positions.len() / 3 * 2 => Some(TexCoords {
            uvs: uvs.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            triangles: loaded.input_triangles.clone(),
        }),
        Some(_) => {
            materials
                .warnings
                .push("the texture coordinates do not match the vertices; left out".into());
            None
        }
        None => None,
    };
    bind_loaded(&loaded, uvs.as_ref(), Some(materials), joints, options)
}

/// Extract the skeleton of a loaded mesh, bind it and write the GLB; `start`
/// is when loading began, for the timings.
pub(crate) fn rig_loaded(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    materials: Option<Materials>,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
    start: f64,
) -> Result<Rigged, Error> {
    let unwritten = rig_loaded_unwritten(loaded, uvs, materials, options, clock, progress, start)?;
    progress("export");
    let export_start = clock();
    let glb = unwritten.binding.glb()?.to_vec()?;
    let end = clock();
    let mut timings_ms = unwritten.timings_ms;
    timings_ms.insert("export".to_string(), end - export_start);
    timings_ms.insert("total".to_string(), end - start);
    let Binding {
        rig, mesh, skin, ..
    } = unwritten.binding;
    Ok(Rigged {
        glb,
        skeleton: unwritten.skeleton,
        rig,
        mesh,
        skin,
        timings_ms,
        warnings: unwritten.warnings,
    })
}

/// A rigged mesh whose file is not written yet: [`Rigged`] but the bytes, so
/// a caller can stream the file ([`Binding::glb`], [`Glb::write_to`]) instead
/// of holding it in memory beside the mesh.
#[derive(Debug, Clone)]
pub struct Unwritten {
    /// The extracted skeleton (canonical joints, input frame).
    pub skeleton: Skeleton,
    pub binding: Binding,
    /// `load`, `extract` (the whole skeleton pipeline), `weights`, and
    /// `total` so far; writing is the caller's to time.
    pub timings_ms: BTreeMap<String, f64>,
    /// The skeleton's warnings, then the binding's.
    pub warnings: Vec<String>,
}

/// [`rig_loaded`] up to the file: extract the skeleton of a loaded mesh and
/// bind the mesh to it.
pub(crate) fn rig_loaded_unwritten(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    materials: Option<Materials>,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
    start: f64,
) -> Result<Unwritten, Error> {
    let loaded_at = clock();
    let extraction = pipeline::extract_from_loaded(loaded, options, clock, progress)?;
    let extracted_at = clock();
    progress("weights");
    let positions = skeleton_positions(&extraction.skeleton, loaded.origin)?;
    let binding = bind_unwritten(
        loaded,
        uvs,
        materials,
        &positions,
        options.bones,
        &options.skin,
    )?;
    let end = clock();
    let mut warnings = extraction.skeleton.warnings.clone();
    warnings.extend(binding.warnings.iter().cloned());
    let timings_ms = BTreeMap::from([
        ("load".to_string(), loaded_at - start),
        ("extract".to_string(), extracted_at - loaded_at),
        ("weights".to_string(), end - extracted_at),
        ("total".to_string(), end - start),
    ]);
    Ok(Unwritten {
        skeleton: extraction.skeleton,
        binding,
        timings_ms,
        warnings,
    })
}

/// The 22 canonical joint positions of a skeleton ([`JOINT_NAMES`] order), in
/// the frame of the mesh re-centred on `origin`.
fn skeleton_positions(skeleton: &Skeleton, origin: DVec3) -> Result<[Vec3; 22], Error> {
    let mut positions = [Vec3::ZERO; 22];
    for (k, name) in JOINT_NAMES.iter().enumerate() {
        positions[k] = skeleton
            .joint_at(name, origin)
            .ok_or_else(|| Error::BadOption(format!("the skeleton has no joint '{name}'")))?;
    }
    Ok(positions)
}

/// Canonical joint positions from 66 numbers (xyz per joint, [`JOINT_NAMES`]
/// order, the input's frame), as the page sends an edited skeleton.
pub fn joint_positions(flat: &[f64]) -> Result<[DVec3; 22], Error> {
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
    let mut out = [DVec3::ZERO; 22];
    for (k, c) in flat.chunks_exact(3).enumerate() {
        out[k] = DVec3::new(c[0], c[1], c[2]);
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

/// Bind a loaded mesh to canonical joint positions given in the input's
/// frame and write the GLB (see [`bind_unwritten`]).
fn bind_loaded(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    materials: Option<Materials>,
    joints: &[DVec3; 22],
    options: &Options,
) -> Result<Bound, Error> {
    let joints = joints.map(|p| in_mesh_frame(p, loaded.origin));
    let binding = bind_unwritten(
        loaded,
        uvs,
        materials,
        &joints,
        options.bones,
        &options.skin,
    )?;
    let clock = pipeline::native_clock();
    let export_start = clock();
    let glb = binding.glb()?.to_vec()?;
    let export_ms = clock() - export_start;
    Ok(Bound {
        glb,
        rig: binding.rig,
        mesh: binding.mesh,
        skin: binding.skin,
        warnings: binding.warnings,
        export_ms,
    })
}

/// A mesh bound to a rig, its file not written yet.
#[derive(Debug, Clone)]
pub struct Binding {
    /// The exported joints.
    pub rig: Rig,
    pub mesh: ExportMesh,
    /// One entry per vertex of `mesh`.
    pub skin: SkinWeights,
    pub warnings: Vec<String>,
    /// Written as a VRM 1.0 file.
    vrm: bool,
}

impl Binding {
    /// The file laid out: [`Glb::write_to`] streams it, [`Glb::to_vec`]
    /// gives its bytes.
    pub fn glb(&self) -> Result<Glb<'_>, Error> {
        if self.vrm {
            lay_out_vrm(
                &self.mesh,
                &self.rig,
                &self.skin,
                "body",
                &VrmMeta::default(),
            )
        } else {
            lay_out_glb(&self.mesh, &self.rig, &self.skin, "body")
        }
    }
}

/// Bind a loaded mesh to canonical joint positions (`joints`, [`JOINT_NAMES`]
/// order, the mesh's frame and units) under a naming convention. VRM names
/// make a VRM 1.0 file, its mesh and rig placed as VRM asks
/// ([`vrm::placement`]).
pub(crate) fn bind_unwritten(
    loaded: &LoadedMesh,
    uvs: Option<&TexCoords>,
    materials: Option<Materials>,
    joints: &[Vec3; 22],
    names: BoneNames,
    options: &SkinOptions,
) -> Result<Binding, Error> {
    let mut rig = rig_from_positions(joints, names);
    let welded_skin = skin::skin_weights(&loaded.mesh, &rig, options)?;
    let mut exported = export_mesh(loaded, uvs);
    let skin = welded_skin.remap_each(
        exported
            .source
            .iter()
            .map(|&s| loaded.welded_from_input[s as usize]),
    );
    let unreached = welded_skin.unreached;
    // As large as the skin on a large mesh.
    drop(welded_skin);
    let mut warnings = Vec::new();
    if let Some(mut materials) = materials {
        if exported.uvs.is_none() {
            materials.without_textures("the OBJ has no texture coordinates (vt)");
        }
        warnings.append(&mut materials.warnings);
        group_by_material(&mut exported, loaded, materials);
    }
    if names == BoneNames::Vrm {
        // VRM's rest rules: metres, +Y up, facing +Z, feet on y = 0. The
        // weights do not change under a similarity.
        let place = vrm::placement(joints, &exported.positions);
        let placed = joints.map(|p| place.transform.transform_point3(p));
        rig = rig_from_positions(&placed, names);
        for p in &mut exported.positions {
            *p = place.transform.transform_point3(*p);
        }
        for n in &mut exported.normals {
            *n = (place.rotation * *n).normalize_or(Vec3::Y);
        }
        if place.scale != 1.0 {
            warnings.push(format!("VRM export: the mesh was {}", place.note));
        }
        // VRM's rest pose is a T-pose: the arms and legs are turned to it
        // through the skin, and the file is bound in it.
        let posed = tpose::to_t_pose(
            &mut rig,
            &mut exported.positions,
            &mut exported.normals,
            &skin,
        );
        warnings.extend(posed.warnings);
    }
    if unreached > 0 {
        warnings.push(format!(
            "{unreached} vertices lie on pieces apart from the body and are bound by straight-line distance"
        ));
    }
    Ok(Binding {
        rig,
        mesh: exported,
        skin,
        warnings,
        vrm: names == BoneNames::Vrm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf::parse_glb;

    /// The default options with a coarse skinning grid (48 voxels): enough
    /// for these small figures, and quick.
    pub(super) fn coarse_skin() -> Options {
        Options {
            skin: SkinOptions {
                resolution: 48,
                ..SkinOptions::default()
            },
            ..Options::default()
        }
    }

    #[test]
    fn arrays_bind_to_given_joints_like_the_obj_path() {
        let m = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05);
        let positions: Vec<f32> = m.mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let indices: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
        let options = Options {
            bones: BoneNames::Mixamo,
            ..coarse_skin()
        };
        let arrays = Input::Arrays {
            positions: &positions,
            indices: &indices,
        };
        let joints = m.joints.map(|p| p.as_dvec3());
        let bound = bind(arrays, &joints, &options).unwrap();
        assert_eq!(bound.mesh.positions.len(), m.mesh.positions.len());
        assert_eq!(bound.rig.joints.len(), 25);
        for w in &bound.skin.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-3);
        }
        let (json, _) = parse_glb(&bound.glb).unwrap();
        assert_eq!(json["skins"][0]["joints"].as_array().unwrap().len(), 25);
        // The OBJ path with the same joints gives the same weights.
        let obj = m.mesh.to_obj();
        let from_obj = bind(Input::Obj(obj.as_bytes()), &joints, &options).unwrap();
        assert_eq!(from_obj.skin.joints, bound.skin.joints);
        let short = Input::Arrays {
            positions: &positions[..7],
            indices: &indices,
        };
        let bad = bind(
            short,
            &joints,
            &Options {
                bones: BoneNames::Canonical,
                ..options.clone()
            },
        );
        assert!(bad.is_err());
    }
}

#[cfg(test)]
mod material_tests {
    use super::tests::coarse_skin;
    use super::*;
    use crate::gltf::parse_glb;

    const PNG: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\0\x02\0\0\0\x02\x08\x06\0\0\0";

    /// The mannequin as an OBJ with planar texture coordinates, the faces
    /// above its waist in material `top`, the rest in `legs`, and the first
    /// ten before any `usemtl`.
    fn textured_obj() -> (String, usize, [DVec3; 22]) {
        let m = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05);
        let mut obj = String::from("mtllib look.mtl\n");
        for p in &m.mesh.positions {
            obj += &format!(
                "v {} {} {}\nvt {} {}\n",
                p.x,
                p.y,
                p.z,
                p.x + 0.5,
                p.y / 2.0
            );
        }
        let corner = |v: u32| format!("{0}/{0}", v + 1);
        let waist = m.joints[0].y;
        let mut current = "";
        for (k, t) in m.mesh.triangles.iter().enumerate() {
            let up = m.mesh.positions[t[0] as usize].y > waist;
            let material = if up { "top" } else { "legs" };
            if k >= 10 && material != current {
                obj += &format!("usemtl {material}\n");
                current = material;
            }
            obj += &format!("f {} {} {}\n", corner(t[0]), corner(t[1]), corner(t[2]));
        }
        (obj, m.mesh.triangles.len(), m.joints.map(|p| p.as_dvec3()))
    }

    #[test]
    fn an_obj_with_materials_gets_a_primitive_each_and_its_texture() {
        let (obj, triangles, joints) = textured_obj();
        let mtl =
            b"newmtl top\nKd 0.2 0.4 0.6\nmap_Kd skin.png\nnewmtl legs\nKd 0.1 0.2 0.3\nd 0.5\n";
        let mut asked = Vec::new();
        let options = coarse_skin();
        let bound = bind_obj(obj.as_bytes(), &joints, &options, &mut |path, _| {
            asked.push(path.to_string());
            match path {
                "look.mtl" => Ok(mtl.to_vec()),
                "skin.png" => Ok(PNG.to_vec()),
                _ => Err("not found".into()),
            }
        })
        .unwrap();
        assert_eq!(asked, ["look.mtl", "skin.png"]);
        assert!(bound.warnings.is_empty(), "{:?}", bound.warnings);
        let (json, bin) = parse_glb(&bound.glb).unwrap();
        let primitives = json["meshes"][0]["primitives"].as_array().unwrap();
        assert_eq!(
            primitives.len(),
            3,
            "top, legs, and the faces before usemtl"
        );
        let count = |p: &serde_json::Value| {
            json["accessors"][p["indices"].as_u64().unwrap() as usize]["count"]
                .as_u64()
                .unwrap() as usize
        };
        assert_eq!(primitives.iter().map(count).sum::<usize>(), 3 * triangles);
        assert_eq!(primitives[2].get("material"), None);
        for p in primitives {
            assert_eq!(
                p["attributes"], primitives[0]["attributes"],
                "one set of vertices"
            );
        }
        let named = |name: &str| {
            let p = primitives
                .iter()
                .find(|p| {
                    p.get("material").is_some_and(|m| {
                        json["materials"][m.as_u64().unwrap() as usize]["name"] == name
                    })
                })
                .unwrap();
            (
                p,
                &json["materials"][p["material"].as_u64().unwrap() as usize],
            )
        };
        let (top_primitive, top) = named("top");
        assert_eq!(
            top["pbrMetallicRoughness"]["baseColorFactor"],
            serde_json::json!([1.0, 1.0, 1.0, 1.0])
        );
        let (_, legs) = named("legs");
        assert_eq!(legs["alphaMode"], "BLEND");
        let texture = top["pbrMetallicRoughness"]["baseColorTexture"]["index"]
            .as_u64()
            .unwrap() as usize;
        let image = &json["images"][json["textures"][texture]["source"].as_u64().unwrap() as usize];
        assert_eq!(image["mimeType"], "image/png");
        let view = &json["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
        let at = view["byteOffset"].as_u64().unwrap() as usize;
        assert_eq!(&bin[at..at + PNG.len()], PNG);
        assert_eq!(view["byteLength"].as_u64().unwrap() as usize, PNG.len());
        let uv = &json["accessors"]
            [top_primitive["attributes"]["TEXCOORD_0"].as_u64().unwrap() as usize];
        assert_eq!(
            uv["count"].as_u64().unwrap() as usize,
            bound.mesh.positions.len()
        );
    }

    #[test]
    fn without_the_files_the_rig_is_written_plain() {
        let (obj, _, joints) = textured_obj();
        let options = coarse_skin();
        let bound = bind_obj(obj.as_bytes(), &joints, &options, &mut |_, _| {
            Err("not found".into())
        })
        .unwrap();
        assert_eq!(bound.warnings.len(), 1, "{:?}", bound.warnings);
        assert!(bound.warnings[0].contains("'look.mtl' not found"));
        let (json, _) = parse_glb(&bound.glb).unwrap();
        assert_eq!(json["meshes"][0]["primitives"].as_array().unwrap().len(), 3);
        assert!(json.get("images").is_none());
        // No usemtl at all: one primitive, no material, as before.
        let plain = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05);
        let bound = bind_obj(
            plain.mesh.to_obj().as_bytes(),
            &joints,
            &options,
            &mut |_, _| panic!("nothing to fetch"),
        )
        .unwrap();
        let (json, _) = parse_glb(&bound.glb).unwrap();
        assert_eq!(json["meshes"][0]["primitives"].as_array().unwrap().len(), 1);
        assert!(json.get("materials").is_none());
    }

    #[test]
    fn arrays_keep_the_materials_given_with_them() {
        use crate::input::{given_materials, GivenMaterial};
        let m = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05);
        let positions: Vec<f32> = m.mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let indices: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
        let uvs: Vec<f32> = m
            .mesh
            .positions
            .iter()
            .flat_map(|p| [p.x + 0.5, p.y / 2.0])
            .collect();
        let waist = m.joints[0].y;
        let per_triangle: Vec<u32> = m
            .mesh
            .triangles
            .iter()
            .map(|t| u32::from(m.mesh.positions[t[0] as usize].y <= waist))
            .collect();
        let given = vec![
            GivenMaterial {
                name: "shirt".into(),
                base_colour: [0.5, 0.5, 0.5, 1.0],
                image: Some(Ok(PNG.to_vec())),
            },
            GivenMaterial {
                name: "trousers".into(),
                base_colour: [0.1, 0.1, f32::NAN, 2.0],
                image: Some(Ok(b"RIFF....WEBP".to_vec())),
            },
        ];
        let options = coarse_skin();
        let joints = m.joints.map(|p| p.as_dvec3());
        let materials = given_materials(given, &per_triangle);
        let bound = bind_arrays(
            &positions,
            &indices,
            Some(&uvs),
            materials,
            &joints,
            &options,
        )
        .unwrap();
        assert_eq!(bound.warnings.len(), 1, "{:?}", bound.warnings);
        assert!(bound.warnings[0].contains("'trousers' is neither PNG nor JPEG"));
        let (json, _) = parse_glb(&bound.glb).unwrap();
        let primitives = json["meshes"][0]["primitives"].as_array().unwrap();
        assert_eq!(primitives.len(), 2);
        assert!(primitives[0]["attributes"]["TEXCOORD_0"].is_u64());
        assert_eq!(json["images"].as_array().unwrap().len(), 1);
        assert_eq!(
            json["materials"][1]["pbrMetallicRoughness"]["baseColorFactor"],
            serde_json::json!([0.1f32, 0.1f32, 1.0, 1.0])
        );
        // Coordinates that do not fit the vertices are left out, said so.
        let materials = given_materials(Vec::new(), &[]);
        let bound = bind_arrays(
            &positions,
            &indices,
            Some(&uvs[2..]),
            materials,
            &joints,
            &options,
        )
        .unwrap();
        assert!(
            bound.warnings[0].contains("do not match"),
            "{:?}",
            bound.warnings
        );
    }
}
