//! A rigged binary glTF 2.0 file (GLB), written by hand: the mesh, a skin and
//! the joint hierarchy, ready for Blender, three.js or a retargeting tool.
//!
//! The layout is the plainest that the Khronos validator passes without a
//! warning:
//!
//! - node 0 is the mesh (no transform, at the scene root, as glTF asks of a
//!   skinned mesh); nodes 1.. are the joints, parents first, each translated
//!   from its parent and not rotated, so every joint's bind matrix is a pure
//!   translation and its inverse bind matrix is the opposite translation;
//! - one primitive with `POSITION` (with min/max), `NORMAL` (area-weighted,
//!   smooth across UV seams), `TEXCOORD_0` when the OBJ has `vt`, `JOINTS_0`
//!   (unsigned byte, or short past 256 joints), `WEIGHTS_0` (float) and
//!   indices (unsigned short below 65 535 vertices, else unsigned int);
//! - every buffer view starts on a 4-byte boundary; one buffer, the BIN chunk.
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

use crate::mesh::{self, FastMap, LoadedMesh, TexCoords};
use crate::pipeline::{self, Clock, Options};
use crate::skeleton::{joint_index, Skeleton, JOINT_NAMES};
use crate::skin::{self, Rig, RigJoint, SkinOptions, SkinWeights};
use crate::Error;
use glam::{Mat4, Vec3};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;

/// Naming convention of the exported joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoneNames {
    /// `pelvis`, `spine`, `elbow_l`, … exactly the 22 joints of [`JOINT_NAMES`].
    Canonical,
    /// `mixamorig:Hips`, `mixamorig:LeftForeArm`, … with `Spine` and the two
    /// `Shoulder` (clavicle) joints added: 25 joints.
    Mixamo,
    /// VRM 1.0 humanoid names (`hips`, `leftLowerArm`, …) with the optional
    /// `leftShoulder` / `rightShoulder`; the tips are `headEnd`, `leftHandEnd`,
    /// `leftFootEnd`, … (not humanoid bones). 24 joints.
    Vrm,
}

impl BoneNames {
    pub const ALL: [BoneNames; 3] = [BoneNames::Canonical, BoneNames::Mixamo, BoneNames::Vrm];

    pub fn name(self) -> &'static str {
        match self {
            BoneNames::Canonical => "canonical",
            BoneNames::Mixamo => "mixamo",
            BoneNames::Vrm => "vrm",
        }
    }

    pub fn from_name(name: &str) -> Option<BoneNames> {
        BoneNames::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// A clavicle joint sits this fraction of the way from the upper-arm head to
/// the neck (Mixamo rigs of the bench: 0.30–0.33 of the shoulder's lateral
/// offset from the midline, at 0.1–0.9 of the way up to the neck).
pub const CLAVICLE_TOWARDS_NECK: f32 = 0.67;

/// Mixamo's `Spine` sits this fraction of the way from `Hips` to `Spine1`
/// (0.36–0.51 on the bench's Mixamo rigs).
pub const MIXAMO_SPINE: f32 = 0.45;

/// Where an exported joint is: at a canonical joint, or between two.
#[derive(Clone, Copy)]
enum At {
    Joint(&'static str),
    Between(&'static str, &'static str, f32),
}

/// One exported joint: name, parent's exported name, place.
type Entry = (String, Option<String>, At);

fn humanoid_entries(names: BoneNames) -> Vec<Entry> {
    let e = |n: &str, p: Option<&str>, at: At| (n.to_string(), p.map(str::to_string), at);
    let mut out: Vec<Entry> = Vec::new();
    match names {
        BoneNames::Canonical => {
            for (n, p) in JOINT_NAMES
                .iter()
                .zip(crate::skeleton::JOINT_PARENTS.iter())
            {
                out.push(e(n, *p, At::Joint(n)));
            }
        }
        BoneNames::Mixamo => {
            let m = |s: &str| format!("mixamorig:{s}");
            let em = |n: &str, p: Option<&str>, at: At| (m(n), p.map(m), at);
            out.push(em("Hips", None, At::Joint("pelvis")));
            out.push(em(
                "Spine",
                Some("Hips"),
                At::Between("pelvis", "spine", MIXAMO_SPINE),
            ));
            out.push(em("Spine1", Some("Spine"), At::Joint("spine")));
            out.push(em("Spine2", Some("Spine1"), At::Joint("chest")));
            out.push(em("Neck", Some("Spine2"), At::Joint("neck")));
            out.push(em("Head", Some("Neck"), At::Joint("head")));
            out.push(em("HeadTop_End", Some("Head"), At::Joint("head_top")));
            for (side, s) in [("Left", "l"), ("Right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(em(
                    &n("Shoulder"),
                    Some("Spine2"),
                    At::Between(j("shoulder"), "neck", CLAVICLE_TOWARDS_NECK),
                ));
                out.push(em(
                    &n("Arm"),
                    Some(&n("Shoulder")),
                    At::Joint(j("shoulder")),
                ));
                out.push(em(&n("ForeArm"), Some(&n("Arm")), At::Joint(j("elbow"))));
                out.push(em(&n("Hand"), Some(&n("ForeArm")), At::Joint(j("wrist"))));
                out.push(em(
                    &n("HandMiddle4"),
                    Some(&n("Hand")),
                    At::Joint(j("hand_tip")),
                ));
            }
            for (side, s) in [("Left", "l"), ("Right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(em(&n("UpLeg"), Some("Hips"), At::Joint(j("hip"))));
                out.push(em(&n("Leg"), Some(&n("UpLeg")), At::Joint(j("knee"))));
                out.push(em(&n("Foot"), Some(&n("Leg")), At::Joint(j("ankle"))));
                out.push(em(&n("Toe_End"), Some(&n("Foot")), At::Joint(j("toe_tip"))));
            }
        }
        BoneNames::Vrm => {
            out.push(e("hips", None, At::Joint("pelvis")));
            out.push(e("spine", Some("hips"), At::Joint("spine")));
            out.push(e("chest", Some("spine"), At::Joint("chest")));
            out.push(e("neck", Some("chest"), At::Joint("neck")));
            out.push(e("head", Some("neck"), At::Joint("head")));
            out.push(e("headEnd", Some("head"), At::Joint("head_top")));
            for (side, s) in [("left", "l"), ("right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(e(
                    &n("Shoulder"),
                    Some("chest"),
                    At::Between(j("shoulder"), "neck", CLAVICLE_TOWARDS_NECK),
                ));
                out.push(e(
                    &n("UpperArm"),
                    Some(&n("Shoulder")),
                    At::Joint(j("shoulder")),
                ));
                out.push(e(
                    &n("LowerArm"),
                    Some(&n("UpperArm")),
                    At::Joint(j("elbow")),
                ));
                out.push(e(&n("Hand"), Some(&n("LowerArm")), At::Joint(j("wrist"))));
                out.push(e(&n("HandEnd"), Some(&n("Hand")), At::Joint(j("hand_tip"))));
            }
            for (side, s) in [("left", "l"), ("right", "r")] {
                let j = |c: &str| -> &'static str { canonical_name(&format!("{c}_{s}")) };
                let n = |b: &str| format!("{side}{b}");
                out.push(e(&n("UpperLeg"), Some("hips"), At::Joint(j("hip"))));
                out.push(e(
                    &n("LowerLeg"),
                    Some(&n("UpperLeg")),
                    At::Joint(j("knee")),
                ));
                out.push(e(&n("Foot"), Some(&n("LowerLeg")), At::Joint(j("ankle"))));
                out.push(e(&n("FootEnd"), Some(&n("Foot")), At::Joint(j("toe_tip"))));
            }
        }
    }
    out
}

/// The `&'static` canonical name equal to `name` (`pelvis` if there is none,
/// which the fixed tables above never ask for).
fn canonical_name(name: &str) -> &'static str {
    JOINT_NAMES
        .iter()
        .find(|n| **n == name)
        .copied()
        .unwrap_or("pelvis")
}

/// The rig to export for `skeleton` under a naming convention.
pub fn named_rig(skeleton: &Skeleton, names: BoneNames) -> Result<Rig, Error> {
    let mut positions = [Vec3::ZERO; 22];
    for (k, name) in JOINT_NAMES.iter().enumerate() {
        positions[k] = skeleton
            .joint(name)
            .ok_or_else(|| Error::BadOption(format!("the skeleton has no joint '{name}'")))?;
    }
    Ok(rig_from_positions(&positions, names))
}

/// The rig to export for canonical joint positions ([`JOINT_NAMES`] order).
pub fn rig_from_positions(positions: &[Vec3; 22], names: BoneNames) -> Rig {
    let at = |a: At| match a {
        At::Joint(n) => joint_index(n).map_or(Vec3::ZERO, |k| positions[k]),
        At::Between(a, b, t) => {
            let pa = joint_index(a).map_or(Vec3::ZERO, |k| positions[k]);
            let pb = joint_index(b).map_or(Vec3::ZERO, |k| positions[k]);
            pa.lerp(pb, t)
        }
    };
    let entries = humanoid_entries(names);
    let mut rig = Rig::default();
    for (name, parent, place) in &entries {
        let parent = parent
            .as_ref()
            .and_then(|p| rig.joints.iter().position(|j| &j.name == p));
        rig.joints.push(RigJoint {
            name: name.clone(),
            parent,
            position: at(*place),
        });
    }
    rig
}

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
}

/// Build the exported mesh from a loaded OBJ (and its texture coordinates, as
/// [`mesh::parse_obj_with_uvs`] gave them). Triangles that repeat a vertex are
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
    out.normals = out
        .source
        .iter()
        .map(|&s| {
            let w = loaded.welded_from_input[s as usize] as usize;
            acc.get(w)
                .and_then(|n| n.try_normalize())
                .unwrap_or(Vec3::Y)
        })
        .collect();
    out
}

/// Binary buffer under construction, with its views and accessors.
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

impl Bin {
    /// Append `bytes` as a new buffer view starting on a 4-byte boundary.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while self.data.len() % 4 != 0 {
            self.data.push(0);
        }
        let mut v = json!({
            "buffer": 0,
            "byteOffset": self.data.len(),
            "byteLength": bytes.len(),
        });
        if let (Some(t), Value::Object(m)) = (target, &mut v) {
            m.insert("target".into(), json!(t));
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A buffer view and an accessor over it.
    fn accessor(
        &mut self,
        bytes: &[u8],
        target: Option<u32>,
        component: u32,
        count: usize,
        kind: &str,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        let view = self.view(bytes, target);
        let mut a = Map::new();
        a.insert("bufferView".into(), json!(view));
        a.insert("componentType".into(), json!(component));
        a.insert("count".into(), json!(count));
        a.insert("type".into(), json!(kind));
        if let Some((lo, hi)) = bounds {
            a.insert("min".into(), json!(lo));
            a.insert("max".into(), json!(hi));
        }
        self.accessors.push(Value::Object(a));
        self.accessors.len() - 1
    }
}

fn f32_bytes(values: impl Iterator<Item = f32>) -> Vec<u8> {
    values.flat_map(f32::to_le_bytes).collect()
}

/// Write the GLB: `mesh` bound to `rig` with `skin` (one entry per exported
/// vertex, joint indices into `rig.joints`). `name` names the mesh node.
pub fn write_glb(
    mesh: &ExportMesh,
    rig: &Rig,
    skin: &SkinWeights,
    name: &str,
) -> Result<Vec<u8>, Error> {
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

    let mut bin = Bin {
        data: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in &mesh.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let mut attributes = Map::new();
    let position = bin.accessor(
        &f32_bytes(mesh.positions.iter().flat_map(|p| p.to_array())),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC3",
        Some((lo.to_array().to_vec(), hi.to_array().to_vec())),
    );
    attributes.insert("POSITION".into(), json!(position));
    let normal = bin.accessor(
        &f32_bytes(mesh.normals.iter().flat_map(|p| p.to_array())),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC3",
        None,
    );
    attributes.insert("NORMAL".into(), json!(normal));
    if let Some(uvs) = &mesh.uvs {
        let uv = bin.accessor(
            &f32_bytes(uvs.iter().flatten().copied()),
            Some(ARRAY_BUFFER),
            FLOAT,
            n,
            "VEC2",
            None,
        );
        attributes.insert("TEXCOORD_0".into(), json!(uv));
    }
    let joints = if joint_count <= 256 {
        let bytes: Vec<u8> = skin.joints.iter().flatten().map(|&j| j as u8).collect();
        bin.accessor(&bytes, Some(ARRAY_BUFFER), UNSIGNED_BYTE, n, "VEC4", None)
    } else {
        let bytes: Vec<u8> = skin
            .joints
            .iter()
            .flatten()
            .flat_map(|j| j.to_le_bytes())
            .collect();
        bin.accessor(&bytes, Some(ARRAY_BUFFER), UNSIGNED_SHORT, n, "VEC4", None)
    };
    attributes.insert("JOINTS_0".into(), json!(joints));
    let weights = bin.accessor(
        &f32_bytes(skin.weights.iter().flatten().copied()),
        Some(ARRAY_BUFFER),
        FLOAT,
        n,
        "VEC4",
        None,
    );
    attributes.insert("WEIGHTS_0".into(), json!(weights));
    let index_count = mesh.triangles.len() * 3;
    // 65 535 is the primitive-restart value of unsigned short indices.
    let indices = if n <= 65_535 {
        let bytes: Vec<u8> = mesh
            .triangles
            .iter()
            .flatten()
            .flat_map(|&v| (v as u16).to_le_bytes())
            .collect();
        bin.accessor(
            &bytes,
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_SHORT,
            index_count,
            "SCALAR",
            None,
        )
    } else {
        let bytes: Vec<u8> = mesh
            .triangles
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        bin.accessor(
            &bytes,
            Some(ELEMENT_ARRAY_BUFFER),
            UNSIGNED_INT,
            index_count,
            "SCALAR",
            None,
        )
    };
    let inverse_bind = bin.accessor(
        &f32_bytes(
            rig.joints
                .iter()
                .flat_map(|j| Mat4::from_translation(-j.position).to_cols_array()),
        ),
        None,
        FLOAT,
        joint_count,
        "MAT4",
        None,
    );

    // Nodes: the mesh, then the joints (node 1 + joint index).
    let mut nodes = vec![json!({ "name": name, "mesh": 0, "skin": 0 })];
    for (k, j) in rig.joints.iter().enumerate() {
        let local = match j.parent {
            Some(p) => j.position - rig.joints[p].position,
            None => j.position,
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
        node.insert("translation".into(), json!(local.to_array()));
        if !children.is_empty() {
            node.insert("children".into(), json!(children));
        }
        nodes.push(Value::Object(node));
    }
    let gltf = json!({
        "asset": {
            "version": "2.0",
            "generator": concat!("isorig ", env!("CARGO_PKG_VERSION")),
        },
        "scene": 0,
        "scenes": [{ "name": "isorig", "nodes": [0, 1] }],
        "nodes": nodes,
        "meshes": [{
            "name": name,
            "primitives": [{ "attributes": attributes, "indices": indices, "mode": 4 }],
        }],
        "skins": [{
            "name": "skeleton",
            "inverseBindMatrices": inverse_bind,
            "skeleton": 1,
            "joints": (1..=joint_count).collect::<Vec<usize>>(),
        }],
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.data.len() }],
    });
    let json_text = serde_json::to_string(&gltf)
        .map_err(|e| Error::BadOption(format!("cannot encode the glTF JSON: {e}")))?;
    Ok(assemble_glb(json_text.into_bytes(), bin.data))
}

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

fn assemble_glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    for word in [GLB_MAGIC, 2, total as u32, json.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json);
    for word in [bin.len() as u32, CHUNK_BIN] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&bin);
    out
}

/// Split a GLB into its JSON and its BIN chunk, checking the header, the
/// lengths and the chunk alignment. For round-trip tests and tools.
pub fn parse_glb(bytes: &[u8]) -> Result<(Value, Vec<u8>), String> {
    let word = |at: usize| -> Result<u32, String> {
        bytes
            .get(at..at + 4)
            .and_then(|b| b.try_into().ok())
            .map(u32::from_le_bytes)
            .ok_or_else(|| format!("the file ends at byte {} inside a header", bytes.len()))
    };
    if word(0)? != GLB_MAGIC {
        return Err("not a GLB file (bad magic)".into());
    }
    if word(4)? != 2 {
        return Err(format!("GLB version {} (expected 2)", word(4)?));
    }
    if word(8)? as usize != bytes.len() {
        return Err(format!(
            "the header says {} bytes, the file has {}",
            word(8)?,
            bytes.len()
        ));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = Vec::new();
    while at < bytes.len() {
        let (len, kind) = (word(at)? as usize, word(at + 4)?);
        if len % 4 != 0 {
            return Err(format!("chunk at {at} has unaligned length {len}"));
        }
        let body = bytes
            .get(at + 8..at + 8 + len)
            .ok_or_else(|| format!("chunk at {at} runs past the end"))?;
        match kind {
            CHUNK_JSON => {
                json = Some(
                    serde_json::from_slice::<Value>(body)
                        .map_err(|e| format!("the JSON chunk does not parse: {e}"))?,
                )
            }
            CHUNK_BIN => bin = body.to_vec(),
            other => return Err(format!("unknown chunk type {other:#x}")),
        }
        at += 8 + len;
    }
    Ok((json.ok_or("no JSON chunk")?, bin))
}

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
    use crate::mesh::{load_obj, parse_obj_with_uvs, LoadLimits};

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
        let loaded = crate::mesh::clean(input).unwrap();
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
        assert_eq!(json["nodes"][2]["translation"][0].as_f64().unwrap(), 1.0);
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

    #[test]
    fn every_convention_names_every_joint_once() {
        let joints = crate::mannequin::build(&crate::mannequin::Pose::rest(), 0.05).joints;
        for names in BoneNames::ALL {
            let rig = rig_from_positions(&joints, names);
            rig.validate().unwrap();
            let mut seen: Vec<&str> = rig.joints.iter().map(|j| j.name.as_str()).collect();
            seen.sort_unstable();
            seen.dedup();
            assert_eq!(seen.len(), rig.joints.len(), "{names:?}");
        }
        let vrm = rig_from_positions(&joints, BoneNames::Vrm);
        for required in [
            "hips",
            "spine",
            "head",
            "leftUpperArm",
            "leftLowerArm",
            "leftHand",
            "rightUpperArm",
            "rightLowerArm",
            "rightHand",
            "leftUpperLeg",
            "leftLowerLeg",
            "leftFoot",
            "rightUpperLeg",
            "rightLowerLeg",
            "rightFoot",
            "chest",
            "neck",
        ] {
            assert!(vrm.index(required).is_some(), "{required}");
        }
        let mixamo = rig_from_positions(&joints, BoneNames::Mixamo);
        let arm = mixamo.index("mixamorig:LeftArm").unwrap();
        let shoulder = mixamo.index("mixamorig:LeftShoulder").unwrap();
        assert_eq!(mixamo.joints[arm].parent, Some(shoulder));
        assert_eq!(mixamo.joints.len(), 25);
    }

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
