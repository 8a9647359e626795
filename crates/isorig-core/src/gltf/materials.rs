//! The rigged file's materials: one primitive per material over the same
//! vertices (one skin, one set of attributes, an index accessor each), and
//! the glTF materials, textures, images and sampler of an OBJ's MTL
//! ([`crate::input::mtl`]). Images are the PNG or JPEG bytes as read, each
//! in a buffer view of its own with its MIME type; nothing is decoded.
//!
//! OBJ materials are not metals: `metallicFactor` is 0 and
//! `roughnessFactor` 1, a matte surface, since MTL's specular terms have no
//! faithful glTF counterpart.

use super::{Bin, Data, ExportMesh};
use crate::input::{LoadedMesh, Materials, NO_MATERIAL};
use serde_json::{json, Map, Value};
use std::ops::Range;

/// The triangles of one primitive: `triangles` of [`ExportMesh::triangles`],
/// with material `material` of [`ExportMesh::materials`] (`None`: glTF's
/// default material).
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    pub material: Option<usize>,
    pub triangles: Range<usize>,
}

/// LINEAR and LINEAR_MIPMAP_LINEAR, REPEAT: what an OBJ viewer does.
const SAMPLER: (u32, u32, u32) = (9729, 9987, 10497);

/// Sort `mesh`'s triangles by the material each input triangle of `loaded`
/// uses ([`Materials::runs`]), and set its primitives. `mesh` must be
/// [`super::export_mesh`]'s for `loaded`: its triangles are the input's
/// less the ones that repeat a vertex, in order.
pub fn group_by_material(mesh: &mut ExportMesh, loaded: &LoadedMesh, materials: Materials) {
    if materials.is_empty() {
        return;
    }
    let groups = crate::input::MaterialGroups {
        runs: materials.runs.clone(),
        ..Default::default()
    };
    let kept = loaded
        .input_triangles
        .iter()
        .zip(groups.per_triangle(loaded.input_triangles.len()))
        .filter(|(t, _)| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .map(|(_, m)| m);
    let count = materials.materials.len();
    // Bucket `count` holds the triangles without a material, written last.
    let bucket_of = |m: u32| {
        if m == NO_MATERIAL {
            count
        } else {
            (m as usize).min(count)
        }
    };
    let of: Vec<u32> = kept.collect();
    if of.len() != mesh.triangles.len() {
        return;
    }
    let mut starts = vec![0usize; count + 2];
    for &m in &of {
        starts[bucket_of(m) + 1] += 1;
    }
    for b in 1..starts.len() {
        starts[b] += starts[b - 1];
    }
    let mut next = starts.clone();
    let mut sorted = vec![[0u32; 3]; mesh.triangles.len()];
    for (t, &m) in mesh.triangles.iter().zip(&of) {
        let b = bucket_of(m);
        sorted[next[b]] = *t;
        next[b] += 1;
    }
    mesh.triangles = sorted;
    mesh.primitives = (0..=count)
        .filter(|&b| starts[b + 1] > starts[b])
        .map(|b| Primitive {
            material: (b < count).then_some(b),
            triangles: starts[b]..starts[b + 1],
        })
        .collect();
    mesh.materials = materials;
}

/// The primitives to write: [`ExportMesh::primitives`], or one over every
/// triangle without a material.
pub(super) fn primitives(mesh: &ExportMesh) -> Vec<Primitive> {
    if mesh.primitives.is_empty() {
        vec![Primitive {
            material: None,
            triangles: 0..mesh.triangles.len(),
        }]
    } else {
        mesh.primitives.clone()
    }
}

/// The glTF `materials`, `textures`, `images` and `samplers` of the
/// materials `primitives` use (the images appended to `bin`), and each
/// primitive's material index among them. Textures are left out of a mesh
/// without texture coordinates.
pub(super) fn material_json<'a>(
    bin: &mut Bin<'a>,
    mesh: &'a ExportMesh,
    primitives: &[Primitive],
) -> (Map<String, Value>, Vec<Option<usize>>) {
    let source = &mesh.materials;
    let textured = mesh.uvs.is_some();
    let mut root = Map::new();
    let (mut materials, mut textures, mut images) = (Vec::new(), Vec::new(), Vec::new());
    let mut material_index = vec![None; source.materials.len()];
    let mut texture_index = vec![None; source.textures.len()];
    let mut index_of = Vec::with_capacity(primitives.len());
    for p in primitives {
        let Some(m) = p.material.filter(|&m| m < source.materials.len()) else {
            index_of.push(None);
            continue;
        };
        if material_index[m].is_none() {
            let material = &source.materials[m];
            let mut pbr = Map::new();
            pbr.insert("baseColorFactor".into(), json!(material.base_colour));
            if let Some(t) = material
                .texture
                .filter(|&t| textured && t < source.textures.len())
            {
                let index = *texture_index[t].get_or_insert_with(|| {
                    let image = &source.textures[t];
                    let view = bin.view(Data::each(&image.bytes, |&b| [b]), None);
                    images.push(json!({ "bufferView": view, "mimeType": image.mime }));
                    textures.push(json!({ "sampler": 0, "source": images.len() - 1 }));
                    textures.len() - 1
                });
                pbr.insert("baseColorTexture".into(), json!({ "index": index }));
            }
            pbr.insert("metallicFactor".into(), json!(0.0));
            pbr.insert("roughnessFactor".into(), json!(1.0));
            let mut entry = Map::new();
            entry.insert("name".into(), json!(material.name));
            entry.insert("pbrMetallicRoughness".into(), Value::Object(pbr));
            if material.base_colour[3] < 1.0 {
                entry.insert("alphaMode".into(), json!("BLEND"));
            }
            materials.push(Value::Object(entry));
            material_index[m] = Some(materials.len() - 1);
        }
        index_of.push(material_index[m]);
    }
    if !materials.is_empty() {
        root.insert("materials".into(), Value::Array(materials));
    }
    if !textures.is_empty() {
        let (mag, min, wrap) = SAMPLER;
        root.insert("textures".into(), Value::Array(textures));
        root.insert("images".into(), Value::Array(images));
        root.insert(
            "samplers".into(),
            json!([{ "magFilter": mag, "minFilter": min, "wrapS": wrap, "wrapT": wrap }]),
        );
    }
    (root, index_of)
}
