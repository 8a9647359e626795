//! The rigged GLB of the whole pipeline on the mannequin: a round trip through
//! the GLB under every bone-name table, texture coordinates and their seams,
//! and the exported rig being the extracted skeleton.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::uv_obj::obj_text_with_uvs;
use common::{j, t_pose};
use glam::{Mat4, Vec3};
use isorig_core::gltf::{self, parse_glb, BoneNames};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::{Input, Options};

/// World matrix of every node from the glTF node tree (translations only here).
fn node_worlds(json: &serde_json::Value) -> Vec<Mat4> {
    let nodes = json["nodes"].as_array().unwrap();
    let mut parent = vec![None; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        for c in n["children"].as_array().into_iter().flatten() {
            parent[c.as_u64().unwrap() as usize] = Some(i);
        }
    }
    let local = |i: usize| {
        let t = &nodes[i]["translation"];
        if t.is_null() {
            return Mat4::IDENTITY;
        }
        let t: Vec<f32> = t
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        assert!(nodes[i]["rotation"].is_null() && nodes[i]["scale"].is_null());
        Mat4::from_translation(Vec3::new(t[0], t[1], t[2]))
    };
    (0..nodes.len())
        .map(|mut i| {
            let mut m = local(i);
            while let Some(p) = parent[i] {
                m = local(p) * m;
                i = p;
            }
            m
        })
        .collect()
}

fn accessor_f32(json: &serde_json::Value, bin: &[u8], index: usize) -> Vec<f32> {
    let a = &json["accessors"][index];
    assert_eq!(a["componentType"], 5126);
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    bin[start..start + len]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

#[test]
fn glb_round_trip() {
    let m = t_pose();
    for names in BoneNames::ALL {
        let options = Options {
            bones: names,
            ..Options::default()
        };
        let rigged = isorig_core::rig(Input::Obj(m.mesh.to_obj().as_bytes()), &options).unwrap();
        let (json, bin) = parse_glb(&rigged.glb).unwrap();
        let n = m.mesh.positions.len();
        let prim = &json["meshes"][0]["primitives"][0];
        for attr in ["POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"] {
            let a = prim["attributes"][attr].as_u64().unwrap() as usize;
            assert_eq!(
                json["accessors"][a]["count"].as_u64().unwrap() as usize,
                n,
                "{attr}"
            );
        }
        assert!(prim["attributes"]["TEXCOORD_0"].is_null());
        let idx = prim["indices"].as_u64().unwrap() as usize;
        assert_eq!(
            json["accessors"][idx]["count"].as_u64().unwrap() as usize,
            3 * m.mesh.triangles.len()
        );
        // Positions come back in the input's order.
        let pos = accessor_f32(
            &json,
            &bin,
            prim["attributes"]["POSITION"].as_u64().unwrap() as usize,
        );
        for (k, p) in m.mesh.positions.iter().enumerate().step_by(97) {
            assert!(Vec3::new(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]).distance(*p) < 1e-6);
        }
        // Inverse bind × world bind = identity for every joint.
        let skin = &json["skins"][0];
        let joints: Vec<usize> = skin["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(joints.len(), rigged.rig.joints.len());
        let ibm = accessor_f32(
            &json,
            &bin,
            skin["inverseBindMatrices"].as_u64().unwrap() as usize,
        );
        let worlds = node_worlds(&json);
        for (k, &node) in joints.iter().enumerate() {
            let inv = Mat4::from_cols_slice(&ibm[16 * k..16 * k + 16]);
            let product = inv * worlds[node];
            assert!(
                product.abs_diff_eq(Mat4::IDENTITY, 1e-5),
                "{names:?} joint {k}: {product}"
            );
            assert_eq!(
                json["nodes"][node]["name"],
                rigged.rig.joints[k].name.as_str()
            );
        }
        // The joint nodes' world positions are the rig's bind positions.
        for (k, &node) in joints.iter().enumerate() {
            let w = worlds[node].transform_point3(Vec3::ZERO);
            assert!(w.distance(rigged.rig.joints[k].position) < 1e-5);
        }
        // The mesh node is a root of the scene, with no transform.
        assert_eq!(json["scenes"][0]["nodes"][0], 0);
        assert!(json["nodes"][0]["translation"].is_null());
    }
}

#[test]
fn texture_coordinates_survive_and_split_seams() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.03);
    let text = obj_text_with_uvs(&m.mesh, m.height);
    let rigged = isorig_core::rig(Input::Obj(text.as_bytes()), &Options::default()).unwrap();
    let n = m.mesh.positions.len();
    assert!(rigged.mesh.positions.len() > n, "the seam splits vertices");
    assert_eq!(
        &rigged.mesh.source[..n],
        &(0..n as u32).collect::<Vec<_>>()[..]
    );
    let (json, _) = parse_glb(&rigged.glb).unwrap();
    let prim = &json["meshes"][0]["primitives"][0];
    let uv = prim["attributes"]["TEXCOORD_0"].as_u64().unwrap() as usize;
    assert_eq!(
        json["accessors"][uv]["count"].as_u64().unwrap() as usize,
        rigged.mesh.positions.len()
    );
    // A split copy has its source's weights.
    for (k, &s) in rigged.mesh.source.iter().enumerate().skip(n) {
        assert_eq!(rigged.skin.weights[k], rigged.skin.weights[s as usize]);
    }
}

#[test]
fn the_exported_rig_uses_the_extracted_skeleton() {
    // The GLB's joints are the skeleton the pipeline found, under the chosen names.
    let m = t_pose();
    let rigged =
        isorig_core::rig(Input::Obj(m.mesh.to_obj().as_bytes()), &Options::default()).unwrap();
    let rig = gltf::named_rig(&rigged.skeleton, BoneNames::Canonical).unwrap();
    assert_eq!(rig, rigged.rig);
    let error = m.joints[j("elbow_l")].distance(rig.joints[j("elbow_l")].position);
    assert!(error < 0.05 * m.height, "elbow off by {error}");
}
