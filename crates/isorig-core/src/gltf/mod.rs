//! A rigged binary glTF 2.0 file (GLB), written by hand: the mesh, a skin and
//! the joint hierarchy, ready for Blender, three.js or a retargeting tool.
//!
//! The layout is the plainest that the Khronos validator passes without a
//! warning:
//!
//! - node 0 is the mesh (no transform, at the scene root, as glTF asks of a
//!   skinned mesh); nodes 1.. are the joints, parents first, each translated
//!   from its parent and rotated to its bone frame ([`frames`]: +Y along the
//!   bone, +X the bend axis), and each inverse bind matrix is the inverse of
//!   its joint's world transform, so the mesh in the bind pose is the input;
//! - a mesh that was re-centred because it lay far from its origin
//!   ([`ExportMesh::origin`]) keeps its vertices, joints and inverse bind
//!   matrices in the re-centred frame, in single precision, and the root
//!   joint's translation (JSON, double precision) carries the origin: the
//!   skinned mesh lands where the input had it, with no precision lost;
//! - one primitive with `POSITION` (with min/max), `NORMAL` (area-weighted,
//!   smooth across UV seams), `TEXCOORD_0` when the OBJ has `vt`, `JOINTS_0`
//!   (unsigned byte, or short past 256 joints), `WEIGHTS_0` (float) and
//!   indices (unsigned short below 65 535 vertices, else unsigned int); an
//!   OBJ with materials has one primitive per material over the same
//!   attributes, with its material, texture and image ([`materials`]);
//! - every buffer view starts on a 4-byte boundary; one buffer, the BIN chunk,
//!   laid out first and written from the mesh's arrays ([`Glb`]), so a large
//!   mesh streams to its file rather than being held a second time in memory.
//!
//! Vertices keep the input's order; a vertex that carries different texture
//! coordinates on different faces is split, its copies appended at the end.
//!
//! Bone names follow one of three conventions ([`BoneNames`]): the project's
//! canonical names, Mixamo's or VRM 1.0's humanoid names. Mixamo and VRM rigs
//! have a clavicle between the chest and each upper arm and Mixamo has one
//! more spine joint than the canonical skeleton; those joints are placed by
//! the proportions in [`CLAVICLE_TOWARDS_NECK`] and [`MIXAMO_SPINE`] (measured
//! on the Mixamo rigs of the bench) and take part in the skinning like any
//! other.
//!
//! The rig stage that extracts a skeleton, skins the mesh and calls this
//! writer is [`crate::rig`]; its entry points are re-exported here.

mod bones;
pub mod frames;
mod glb;
pub mod materials;
mod parse;
pub mod tpose;
pub mod vrm;

pub use bones::{named_rig, rig_from_positions, BoneNames, CLAVICLE_TOWARDS_NECK, MIXAMO_SPINE};
pub use glb::Glb;
pub use materials::{group_by_material, Primitive};
pub use parse::parse_glb;
pub use vrm::VrmMeta;

use crate::input::{LoadedMesh, Materials, TexCoords};
use crate::mesh::FastMap;
use crate::skin::{Rig, SkinWeights};
use crate::Error;
use glam::{DVec3, Mat4, Quat, Vec3};
use glb::{le, Bin, Data};
use serde_json::{json, Map, Value};

/// The mesh as exported: the input's vertices in the input's order, plus the
/// copies a UV seam needs.
#[derive(Debug, Clone, Default)]
pub struct ExportMesh {
    pub positions: Vec<Vec3>,
    /// Unit normals.
    pub normals: Vec<Vec3>,
    /// glTF texture coordinates (v grows downwards), when the input has any.
    pub uvs: Option<Vec<[f32; 2]>>,
    pub triangles: Vec<[u32; 3]>,
    /// The input vertex each exported vertex comes from (`i` for the first
    /// `input_positions.len()`).
    pub source: Vec<u32>,
    /// Where the input's frame has its origin in the frame of `positions`
    /// ([`LoadedMesh::origin`]): a position `p` here is `origin + p` in the
    /// input.
    pub origin: DVec3,
    /// Ranges of `triangles` by material ([`group_by_material`]); empty:
    /// one primitive, no material.
    pub primitives: Vec<Primitive>,
    /// The materials `primitives` name.
    pub materials: Materials,
}

/// Build the exported mesh from a loaded OBJ (and its texture coordinates, as
/// [`crate::mesh::parse_obj_with_uvs`] gave them). Triangles that repeat a vertex are
/// dropped; normals come from the welded mesh, so they are smooth across seams.
pub fn export_mesh(loaded: &LoadedMesh, uvs: Option<&TexCoords>) -> ExportMesh {
    let n = loaded.input_positions.len();
    let uvs = uvs.filter(|t| t.triangles.len() == loaded.input_triangles.len());
    let mut out = ExportMesh {
        positions: loaded.input_positions.clone(),
        normals: Vec::new(),
        uvs: None,
        triangles: Vec::with_capacity(loaded.input_triangles.len()),
        source: (0..n as u32).collect(),
        origin: loaded.origin,
        primitives: Vec::new(),
        materials: Materials::default(),
    };
    match uvs {
        None => {
            out.triangles.extend(
                loaded
                    .input_triangles
                    .iter()
                    .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                    .copied(),
            );
        }
        Some(tex) => {
            // The first coordinates each vertex is seen with stay on it; other
            // coordinates get a copy of the vertex.
            let mut first: Vec<u32> = vec![u32::MAX; n];
            let mut copies: FastMap<(u32, u32), u32> = FastMap::default();
            let mut uv_of: Vec<[f32; 2]> = vec![[0.0, 0.0]; n];
            for (t, ut) in loaded.input_triangles.iter().zip(&tex.triangles) {
                if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                    continue;
                }
                let mut tri = [0u32; 3];
                for k in 0..3 {
                    let (v, u) = (t[k], ut[k]);
                    let uv = tex.uvs.get(u as usize).copied().unwrap_or([0.0, 0.0]);
                    let f = first[v as usize];
                    tri[k] = if f == u32::MAX {
                        first[v as usize] = u;
                        uv_of[v as usize] = uv;
                        v
                    } else if f == u || uv_of[v as usize] == uv {
                        v
                    } else {
                        *copies.entry((v, u)).or_insert_with(|| {
                            out.positions.push(loaded.input_positions[v as usize]);
                            out.source.push(v);
                            uv_of.push(uv);
                            (out.positions.len() - 1) as u32
                        })
                    };
                }
                out.triangles.push(tri);
            }
            out.uvs = Some(uv_of.iter().map(|&[u, v]| [u, 1.0 - v]).collect());
        }
    }
    // Smooth normals on the welded mesh, area-weighted.
    let welded = &loaded.mesh;
    let mut acc = vec![Vec3::ZERO; welded.positions.len()];
    for t in &welded.triangles {
        let [a, b, c] = t.map(|v| welded.positions[v as usize]);
        let n = (b - a).cross(c - a);
        for &v in t {
            acc[v as usize] += n;
        }
    }
    // Flat pieces left out of the welded mesh take their own triangles' normal.
    let mut own: FastMap<u32, Vec3> = FastMap::default();
    if let Some(left_out) = &loaded.left_out {
        own.extend(left_out.input_vertices.iter().map(|&v| (v, Vec3::ZERO)));
        for t in &loaded.input_triangles {
            if own.contains_key(&t[0]) {
                let [a, b, c] = t.map(|v| loaded.input_positions[v as usize]);
                let n = (b - a).cross(c - a);
                for v in t {
                    *own.entry(*v).or_default() += n;
                }
            }
        }
    }
    out.normals = out
        .source
        .iter()
        .map(|&s| {
            let w = loaded.welded_from_input[s as usize] as usize;
            own.get(&s)
                .or(acc.get(w))
                .and_then(|n| n.try_normalize())
                .unwrap_or(Vec3::Y)
        })
        .collect();
    out
}

const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Write the GLB: `mesh` bound to `rig` with `skin` (one entry per exported
/// vertex, joint indices into `rig.joints`). `name` names the mesh node.
pub fn write_glb(
    mesh: &ExportMesh,
    rig: &Rig,
    skin: &SkinWeights,
    name: &str,
) -> Result<Vec<u8>, Error> {
    lay_out(mesh, rig, skin, name, None)?.to_vec()
}

/// [`write_glb`] laid out but not written: [`Glb::write_to`] streams it.
pub fn lay_out_glb<'a>(
    mesh: &'a ExportMesh,
    rig: &Rig,
    skin: &'a SkinWeights,
    name: &str,
) -> Result<Glb<'a>, Error> {
    lay_out(mesh, rig, skin, name, None)
}

/// Write a VRM 1.0 file: the GLB of [`write_glb`] with the `VRMC_vrm`
/// extension (`meta`, and the human bones among `rig`'s VRM names). The mesh
/// and rig should already be placed as VRM asks ([`vrm::placement`]).
pub fn write_vrm(
    mesh: &ExportMesh,
    rig: &Rig,
    skin: &SkinWeights,
    name: &str,
    meta: &VrmMeta,
) -> Result<Vec<u8>, Error> {
    lay_out(mesh, rig, skin, name, Some(meta))?.to_vec()
}

/// [`write_vrm`] laid out but not written: [`Glb::write_to`] streams it.
pub fn lay_out_vrm<'a>(
    mesh: &'a ExportMesh,
    rig: &Rig,
    skin: &'a SkinWeights,
    name: &str,
    meta: &VrmMeta,
) -> Result<Glb<'a>, Error> {
    lay_out(mesh, rig, skin, name, Some(meta))
}

fn lay_out<'a>(
    mesh: &'a ExportMesh,
    rig: &Rig,
    skin: &'a SkinWeights,
    name: &str,
    vrm_meta: Option<&VrmMeta>,
) -> Result<Glb<'a>, Error> {
    check_inputs(mesh, rig, skin)?;
    let mut bin = Bin::new();
    let attributes = vertex_attributes(&mut bin, mesh, skin, rig.joints.len());
    let parts = materials::primitives(mesh);
    let (material_json, material_of) = materials::material_json(&mut bin, mesh, &parts);
    let primitives: Vec<Value> = parts
        .iter()
        .zip(material_of)
        .map(|(part, material)| {
            let triangles = &mesh.triangles[part.triangles.clone()];
            let indices = index_accessor(&mut bin, mesh.positions.len(), triangles);
            let mut p = json!({ "attributes": attributes, "indices": indices, "mode": 4 });
            if let (Some(m), Value::Object(p)) = (material, &mut p) {
                p.insert("material".into(), json!(m));
            }
            p
        })
        .collect();
    let frames = frames::bone_frames(rig);
    let inverse_bind = inverse_bind_accessor(&mut bin, rig, &frames);
    let nodes = nodes(rig, &frames, name, mesh.origin);
    let joint_count = rig.joints.len();
    let mut gltf = json!({
        "asset": {
            "version": "2.0",
            "generator": concat!("isorig ", env!("CARGO_PKG_VERSION")),
        },
        "scene": 0,
        "scenes": [{ "name": "isorig", "nodes": [0, 1] }],
        "nodes": nodes,
        "meshes": [{
            "name": name,
            "primitives": primitives,
        }],
        "skins": [{
            "name": "skeleton",
            "inverseBindMatrices": inverse_bind,
            "skeleton": 1,
            "joints": (1..=joint_count).collect::<Vec<usize>>(),
        }],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.len() }],
    });
    if let Value::Object(root) = &mut gltf {
        root.extend(material_json);
    }
    if let (Some(meta), Value::Object(root)) = (vrm_meta, &mut gltf) {
        root.insert("extensionsUsed".into(), json!(["VRMC_vrm"]));
        root.insert(
            "extensions".into(),
            json!({ "VRMC_vrm": vrm::vrmc_vrm(rig, meta) }),
        );
    }
    let json_text = serde_json::to_string(&gltf)
        .map_err(|e| Error::BadOption(format!("cannot encode the glTF JSON: {e}")))?;
    Ok(Glb::new(json_text, bin))
}

/// Refuse a rig, mesh and skin that do not fit together or do not fit a GLB.
fn check_inputs(mesh: &ExportMesh, rig: &Rig, skin: &SkinWeights) -> Result<(), Error> {
    rig.validate()?;
    let n = mesh.positions.len();
    if n == 0 || mesh.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    if mesh.normals.len() != n
        || skin.joints.len() != n
        || skin.weights.len() != n
        || mesh.uvs.as_ref().is_some_and(|u| u.len() != n)
    {
        return Err(Error::BadOption(
            "the exported mesh, its normals, UVs and skin weights differ in length".into(),
        ));
    }
    if mesh
        .primitives
        .iter()
        .any(|p| p.triangles.start > p.triangles.end || p.triangles.end > mesh.triangles.len())
    {
        return Err(Error::BadOption(
            "a primitive's triangles lie past the mesh's".into(),
        ));
    }
    if n > u32::MAX as usize - 1 {
        return Err(Error::TooLarge {
            what: "vertices",
            count: n,
            limit: u32::MAX as usize - 1,
        });
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|&v| v as usize >= n))
    {
        return Err(Error::BadIndex(format!(
            "triangle {t:?} but only {n} vertices"
        )));
    }
    let joint_count = rig.joints.len();
    if skin
        .joints
        .iter()
        .any(|j| j.iter().any(|&k| k as usize >= joint_count))
    {
        return Err(Error::BadOption(
            "a skin weight names a joint the rig lacks".into(),
        ));
    }
    Ok(())
}

/// The primitive's attributes, each an accessor appended to `bin`:
/// `POSITION`, `NORMAL`, `TEXCOORD_0` when there are UVs, `JOINTS_0`,
/// `WEIGHTS_0`, in that order.
fn vertex_attributes<'a>(
    bin: &mut Bin<'a>,
    mesh: &'a ExportMesh,
    skin: &'a SkinWeights,
    joint_count: usize,
) -> Map<String, Value> {
    let n = mesh.positions.len();
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in &mesh.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let mut attributes = Map::new();
    let position = bin.accessor(
        Data::each(&mesh.positions, |p| {
            le::<12, 4>(p.to_array().map(f32::to_le_bytes))
        }),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC3",
        Some((lo.to_array().to_vec(), hi.to_array().to_vec())),
    );
    attributes.insert("POSITION".into(), json!(position));
    let normal = bin.accessor(
        Data::each(&mesh.normals, |n| {
            le::<12, 4>(n.to_array().map(f32::to_le_bytes))
        }),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC3",
        None,
    );
    attributes.insert("NORMAL".into(), json!(normal));
    if let Some(uvs) = &mesh.uvs {
        let uv = bin.accessor(
            Data::each(uvs, |uv| le::<8, 4>(uv.map(f32::to_le_bytes))),
            Some(ARRAY_BUFFER),
            FLOAT,
            n,
            "VEC2",
            None,
        );
        attributes.insert("TEXCOORD_0".into(), json!(uv));
    }
    let joints = if joint_count <= 256 {
        let bytes = Data::each(&skin.joints, |j| j.map(|k| k as u8));
        bin.accessor(bytes, Some(ARRAY_BUFFER), UNSIGNED_BYTE, n, "VEC4", None)
    } else {
        let bytes = Data::each(&skin.joints, |j| le::<8, 2>(j.map(u16::to_le_bytes)));
        bin.accessor(bytes, Some(ARRAY_BUFFER), UNSIGNED_SHORT, n, "VEC4", None)
    };
    attributes.insert("JOINTS_0".into(), json!(joints));
    let weights = bin.accessor(
        Data::each(&skin.weights, |w| le::<16, 4>(w.map(f32::to_le_bytes))),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC4",
        None,
    );
    attributes.insert("WEIGHTS_0".into(), json!(weights));
    attributes
}

/// The triangle indices' accessor: unsigned short below 65 535 vertices,
/// else unsigned int.
fn index_accessor<'a>(bin: &mut Bin<'a>, n: usize, triangles: &'a [[u32; 3]]) -> usize {
    let index_count = triangles.len() * 3;
    // 65 535 is the primitive-restart value of unsigned short indices.
    if n <= 65_535 {
        let bytes = Data::each(triangles, |t| {
            le::<6, 2>(t.map(|v| (v as u16).to_le_bytes()))
        });
        bin.accessor(
            bytes,
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_SHORT,
            index_count,
            "SCALAR",
            None,
        )
    } else {
        let bytes = Data::each(triangles, |t| le::<12, 4>(t.map(u32::to_le_bytes)));
        bin.accessor(
            bytes,
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_INT,
            index_count,
            "SCALAR",
            None,
        )
    }
}

/// The skin's inverse bind matrices: the inverse of each joint's world
/// transform (its position, its frame), written with an exact last row.
fn inverse_bind_accessor(bin: &mut Bin, rig: &Rig, frames: &[Quat]) -> usize {
    let matrices = rig.joints.iter().zip(frames).flat_map(|(j, q)| {
        let inverse = q.conjugate();
        Mat4::from_rotation_translation(inverse, -(inverse * j.position)).to_cols_array()
    });
    bin.accessor(
        Data::Held(matrices.flat_map(f32::to_le_bytes).collect()),
        None,
        FLOAT,
        rig.joints.len(),
        "MAT4",
        None,
    )
}

/// Nodes: the mesh, then the joints (node 1 + joint index), each placed and
/// turned in its parent's frame; a joint that keeps its parent's frame has
/// no rotation. The root is placed from `origin`, in double precision.
fn nodes(rig: &Rig, frames: &[Quat], name: &str, origin: DVec3) -> Vec<Value> {
    let mut nodes = vec![json!({ "name": name, "mesh": 0, "skin": 0 })];
    for (k, j) in rig.joints.iter().enumerate() {
        let (local, turn) = match j.parent {
            Some(p) => {
                let inverse = frames[p].conjugate();
                (
                    inverse * (j.position - rig.joints[p].position),
                    (inverse * frames[k]).normalize(),
                )
            }
            None => (j.position, frames[k]),
        };
        let children: Vec<usize> = rig
            .joints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.parent == Some(k))
            .map(|(c, _)| c + 1)
            .collect();
        let mut node = Map::new();
        node.insert("name".into(), json!(j.name));
        let translation = match (j.parent, origin == DVec3::ZERO) {
            (None, false) => json!(crate::input::in_input_frame(local, origin)),
            _ => json!(local.to_array()),
        };
        node.insert("translation".into(), translation);
        if !turn.abs_diff_eq(Quat::IDENTITY, 1e-7) {
            node.insert("rotation".into(), json!(turn.to_array()));
        }
        if !children.is_empty() {
            node.insert("children".into(), json!(children));
        }
        nodes.push(Value::Object(node));
    }
    nodes
}

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{load_obj, parse_obj_with_uvs, LoadLimits};
    use crate::skin::RigJoint;

    /// A quad of two triangles whose shared edge carries two different UVs
    /// on one of its vertices.
    const SEAMED_QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n\
        f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n";

    fn two_joint_rig() -> Rig {
        Rig {
            joints: vec![
                RigJoint {
                    name: "root".into(),
                    parent: None,
                    position: Vec3::new(0.0, 0.5, 0.0),
                },
                RigJoint {
                    name: "tip".into(),
                    parent: Some(0),
                    position: Vec3::new(1.0, 0.5, 0.0),
                },
            ],
        }
    }

    fn one_bone_skin(n: usize) -> SkinWeights {
        SkinWeights {
            joints: vec![[0; 4]; n],
            weights: vec![[1.0, 0.0, 0.0, 0.0]; n],
            ..SkinWeights::default()
        }
    }

    #[test]
    fn a_uv_seam_splits_only_its_vertex() {
        let (input, uvs) =
            parse_obj_with_uvs(SEAMED_QUAD.as_bytes(), LoadLimits::default()).unwrap();
        let uvs = uvs.unwrap();
        assert_eq!(uvs.triangles.len(), input.triangles.len());
        let loaded = crate::input::clean(input).unwrap();
        let m = export_mesh(&loaded, Some(&uvs));
        assert_eq!(m.positions.len(), 5, "vertex 1 is split once");
        assert_eq!(m.source, vec![0, 1, 2, 3, 0]);
        let tex = m.uvs.as_ref().unwrap();
        // glTF flips v.
        assert_eq!(tex[2], [1.0, 0.0]);
        assert_eq!(tex[4], [0.5, 0.5]);
        assert!(m.normals.iter().all(|n| (n.z - 1.0).abs() < 1e-6));
    }

    #[test]
    fn glb_round_trip_keeps_layout_and_alignment() {
        let loaded = load_obj(SEAMED_QUAD.as_bytes(), LoadLimits::default()).unwrap();
        let m = export_mesh(&loaded, None);
        let glb = write_glb(
            &m,
            &two_joint_rig(),
            &one_bone_skin(m.positions.len()),
            "quad",
        )
        .unwrap();
        assert_eq!(glb.len() % 4, 0);
        let (json, bin) = parse_glb(&glb).unwrap();
        assert_eq!(json["asset"]["version"], "2.0");
        assert_eq!(
            json["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
            bin.len()
        );
        for view in json["bufferViews"].as_array().unwrap() {
            assert_eq!(view["byteOffset"].as_u64().unwrap() % 4, 0);
        }
        let prim = &json["meshes"][0]["primitives"][0];
        let pos = &json["accessors"][prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
        assert_eq!(pos["count"], 4);
        assert_eq!(pos["max"][0].as_f64().unwrap(), 1.0);
        // The tip lies one unit along its parent's +Y, the bone's direction.
        let tip = &json["nodes"][2]["translation"];
        assert!((tip[1].as_f64().unwrap() - 1.0).abs() < 1e-6, "{tip}");
        assert!(tip[0].as_f64().unwrap().abs() < 1e-6 && tip[2].as_f64().unwrap().abs() < 1e-6);
        assert!(json["nodes"][1]["rotation"].is_array());
        assert_eq!(json["nodes"][1]["children"], json!([2]));
    }

    #[test]
    fn inconsistent_inputs_are_refused() {
        let loaded = load_obj(SEAMED_QUAD.as_bytes(), LoadLimits::default()).unwrap();
        let m = export_mesh(&loaded, None);
        assert!(write_glb(&m, &two_joint_rig(), &one_bone_skin(3), "x").is_err());
        let mut skin = one_bone_skin(4);
        skin.joints[0][0] = 7;
        assert!(write_glb(&m, &two_joint_rig(), &skin, "x").is_err());
        assert!(parse_glb(b"glTF").is_err());
    }
}
