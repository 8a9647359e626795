//! The rigged GLB of the whole pipeline on the mannequin: a round trip through
//! the GLB under every bone-name table, texture coordinates and their seams,
//! the exported rig being the extracted skeleton, and the bone frames: +Y
//! along every bone, mirrored left and right, the skinned mesh unchanged in
//! its bind pose.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::uv_obj::obj_text_with_uvs;
use common::{j, t_pose};
use glam::{Mat4, Quat, Vec3};
use isorig_core::gltf::{self, parse_glb, BoneNames};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::{Input, Options};

/// World matrix of every node from the glTF node tree (translation, rotation; no scale).
fn node_worlds(json: &serde_json::Value) -> Vec<Mat4> {
    let nodes = json["nodes"].as_array().unwrap();
    let mut parent = vec![None; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        for c in n["children"].as_array().into_iter().flatten() {
            parent[c.as_u64().unwrap() as usize] = Some(i);
        }
    }
    let numbers = |v: &serde_json::Value| -> Option<Vec<f32>> {
        v.as_array()
            .map(|a| a.iter().map(|x| x.as_f64().unwrap() as f32).collect())
    };
    let local = |i: usize| {
        assert!(nodes[i]["scale"].is_null() && nodes[i]["matrix"].is_null());
        let t =
            numbers(&nodes[i]["translation"]).map_or(Vec3::ZERO, |t| Vec3::new(t[0], t[1], t[2]));
        let r = numbers(&nodes[i]["rotation"]).map_or(Quat::IDENTITY, |r| {
            let q = Quat::from_xyzw(r[0], r[1], r[2], r[3]);
            assert!((q.length() - 1.0).abs() < 1e-6, "node {i}: {q}");
            q
        });
        Mat4::from_rotation_translation(r, t)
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

/// The bytes of accessor `index`'s buffer view.
fn accessor_bytes<'a>(json: &serde_json::Value, bin: &'a [u8], index: usize) -> &'a [u8] {
    let a = &json["accessors"][index];
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap() as usize;
    &bin[start..start + view["byteLength"].as_u64().unwrap() as usize]
}

/// A name's side as the three conventions spell it.
fn side(name: &str) -> Option<bool> {
    let n = name.trim_start_matches("mixamorig:").to_ascii_lowercase();
    if n.ends_with("_l") || n.starts_with("left") {
        Some(true)
    } else if n.ends_with("_r") || n.starts_with("right") {
        Some(false)
    } else {
        None
    }
}

/// What the bone frames of a written GLB must satisfy, checked from the
/// file alone: skinning the bind pose with the file's inverse bind matrices
/// and node tree gives back every vertex (within 1e-5 of the height), and
/// every joint's +Y points to its child (the one without a side when there
/// are several: the spine, the neck). Returns the worst angle in degrees and
/// each skin joint's name and world rotation.
fn check_frames(glb: &[u8]) -> (f32, Vec<(String, Quat)>) {
    let (json, bin) = parse_glb(glb).unwrap();
    let prim = &json["meshes"][0]["primitives"][0];
    let attr = |n: &str| prim["attributes"][n].as_u64().unwrap() as usize;
    let pos = accessor_f32(&json, &bin, attr("POSITION"));
    let weights = accessor_f32(&json, &bin, attr("WEIGHTS_0"));
    assert_eq!(json["accessors"][attr("JOINTS_0")]["componentType"], 5121);
    let joints_of = accessor_bytes(&json, &bin, attr("JOINTS_0"));
    let skin = &json["skins"][0];
    let nodes: Vec<usize> = skin["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect();
    let ibm = accessor_f32(
        &json,
        &bin,
        skin["inverseBindMatrices"].as_u64().unwrap() as usize,
    );
    let worlds = node_worlds(&json);
    let skinning: Vec<Mat4> = nodes
        .iter()
        .enumerate()
        .map(|(k, &node)| worlds[node] * Mat4::from_cols_slice(&ibm[16 * k..16 * k + 16]))
        .collect();
    let points: Vec<Vec3> = pos.chunks_exact(3).map(Vec3::from_slice).collect();
    let (lo, hi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(a, b), p| (a.min(*p), b.max(*p)),
    );
    let height = (hi - lo).max_element();
    let mut worst_shift = 0.0f32;
    for (v, p) in points.iter().enumerate() {
        let skinned: Vec3 = (0..4)
            .map(|i| {
                skinning[joints_of[4 * v + i] as usize].transform_point3(*p) * weights[4 * v + i]
            })
            .sum();
        worst_shift = worst_shift.max(skinned.distance(*p) / height);
    }
    assert!(
        worst_shift < 1e-5,
        "the bind pose moves a vertex by {worst_shift} of the height"
    );
    eprintln!("bind pose: every vertex within {worst_shift:.1e} of the height");

    let name = |node: usize| json["nodes"][node]["name"].as_str().unwrap().to_string();
    let mut worst_angle = 0.0f32;
    for &node in &nodes {
        let children: Vec<usize> = json["nodes"][node]["children"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|c| c.as_u64().unwrap() as usize)
            .collect();
        let child = match children.as_slice() {
            [] => continue,
            [only] => *only,
            several => {
                let trunk: Vec<usize> = several
                    .iter()
                    .copied()
                    .filter(|&c| side(&name(c)).is_none())
                    .collect();
                assert_eq!(trunk.len(), 1, "{}: {several:?}", name(node));
                trunk[0]
            }
        };
        let at = |n: usize| worlds[n].transform_point3(Vec3::ZERO);
        let y = worlds[node].transform_vector3(Vec3::Y);
        let angle = y.angle_between(at(child) - at(node)).to_degrees();
        assert!(angle < 1.0, "{}: +Y is {angle}° off its bone", name(node));
        worst_angle = worst_angle.max(angle);
    }
    let rotations = nodes
        .iter()
        .map(|&n| {
            let (_, r, _) = worlds[n].to_scale_rotation_translation();
            (name(n), r)
        })
        .collect();
    (worst_angle, rotations)
}

#[test]
fn bone_frames_follow_the_bones_and_mirror() {
    // The mannequin's exact joints in symmetric poses: left and right frames
    // are mirror images across x = 0, with +X reversed (so that one turn about
    // +X is the same movement on both sides).
    let mirror = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
    for pose in [PoseName::T, PoseName::A] {
        let m = mannequin::build(&Pose::named(pose), 0.03);
        for names in BoneNames::ALL {
            let options = Options {
                bones: names,
                ..Options::default()
            };
            let bound = isorig_core::bind(
                Input::Obj(m.mesh.to_obj().as_bytes()),
                &m.joints.map(|p| p.as_dvec3()),
                &options,
            )
            .unwrap();
            let (worst, rotations) = check_frames(&bound.glb);
            eprintln!("{pose:?} {names:?}: +Y within {worst:.4}° of every bone");
            let mut pairs = 0;
            for (l, ql) in rotations.iter().filter(|(n, _)| side(n) == Some(true)) {
                let r = l
                    .replace("Left", "Right")
                    .replace("left", "right")
                    .replace("_l", "_r");
                let (_, qr) = rotations.iter().find(|(n, _)| *n == r).unwrap();
                for (axis, sign) in [(Vec3::X, -1.0), (Vec3::Y, 1.0), (Vec3::Z, 1.0)] {
                    let angle = (sign * mirror(*ql * axis))
                        .angle_between(*qr * axis)
                        .to_degrees();
                    assert!(angle < 1.0, "{pose:?} {l} / {r}: {angle}° from mirrored");
                }
                pairs += 1;
            }
            assert!(pairs >= 8, "{names:?}: {pairs} pairs");
            // Arms and legs bend about +X: the lateral axis on a straight leg.
            let knee = rotations
                .iter()
                .find(|(n, _)| {
                    side(n) == Some(true)
                        && (n.contains("knee") || n.ends_with("LeftLeg") || n.contains("LowerLeg"))
                })
                .unwrap();
            assert!(
                (knee.1 * Vec3::X).x.abs() > 0.95,
                "{}: {}",
                knee.0,
                knee.1 * Vec3::X
            );
        }
    }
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
        // A VRM is moved rigidly to VRM's placement (this one is in metres),
        // then its arms and legs are turned the few degrees from this T-pose
        // to VRM's: the vertices bound to the trunk alone stay rigid.
        let moved = names == BoneNames::Vrm;
        let on_trunk = |k: usize| {
            let (js, ws) = (rigged.skin.joints[k], rigged.skin.weights[k]);
            js.iter().zip(ws).all(|(&j, w)| {
                let name = &rigged.rig.joints[j as usize].name;
                w == 0.0
                    || !["Arm", "Hand", "Leg", "Foot"]
                        .iter()
                        .any(|l| name.contains(l))
            })
        };
        let reference = (0..n).find(|&k| on_trunk(k)).unwrap();
        let mut rigid = 0;
        for (k, p) in m.mesh.positions.iter().enumerate().step_by(97) {
            let written = Vec3::new(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]);
            assert!(written.distance(rigged.mesh.positions[k]) < 1e-6);
            if !moved {
                assert!(written.distance(*p) < 1e-6);
            } else if on_trunk(k) {
                let d = (written - rigged.mesh.positions[reference]).length()
                    - (*p - m.mesh.positions[reference]).length();
                assert!(d.abs() < 1e-5, "{d}");
                rigid += 1;
            }
        }
        assert!(!moved || rigid > 10, "{rigid} trunk vertices checked");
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
        let (worst, _) = check_frames(&rigged.glb);
        eprintln!("extracted T pose, {names:?}: +Y within {worst:.4}° of every bone");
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

#[test]
fn vrm_export_is_vrm_1_0_in_metres_facing_z_on_the_ground() {
    // The A-pose mannequin Z up, facing -Y, in centimetres.
    let m = mannequin::build(&Pose::named(PoseName::A), 0.03);
    let to_input = |p: Vec3| Vec3::new(p.x, -p.z, p.y) * 100.0 + Vec3::new(5.0, -20.0, 3.0);
    let mesh = common::transformed(&m.mesh, &to_input);
    let joints = m.joints.map(to_input);
    let options = Options {
        bones: BoneNames::Vrm,
        ..Options::default()
    };
    let bound = isorig_core::bind(
        Input::Obj(mesh.to_obj().as_bytes()),
        &joints.map(|p| p.as_dvec3()),
        &options,
    )
    .unwrap();
    if let Ok(dir) = std::env::var("ISORIG_KEEP_VRM") {
        std::fs::write(std::path::Path::new(&dir).join("a_pose.vrm"), &bound.glb).unwrap();
    }
    let (json, _) = parse_glb(&bound.glb).unwrap();
    assert_eq!(json["extensionsUsed"], serde_json::json!(["VRMC_vrm"]));
    let vrm = &json["extensions"]["VRMC_vrm"];
    assert_eq!(vrm["specVersion"], "1.0");
    for field in ["name", "licenseUrl", "avatarPermission", "commercialUsage"] {
        assert!(vrm["meta"][field].is_string(), "{field}");
    }
    assert!(!vrm["meta"]["authors"].as_array().unwrap().is_empty());
    let bones = vrm["humanoid"]["humanBones"].as_object().unwrap();
    let mut ours: Vec<&str> = bound
        .rig
        .joints
        .iter()
        .map(|j| j.name.as_str())
        .filter(|n| !n.ends_with("End"))
        .collect();
    ours.sort_unstable();
    let mut mapped: Vec<&str> = bones.keys().map(String::as_str).collect();
    mapped.sort_unstable();
    assert_eq!(mapped, ours, "every joint but the tips is a human bone");
    for (bone, entry) in bones {
        let node = entry["node"].as_u64().unwrap() as usize;
        assert_eq!(json["nodes"][node]["name"], bone.as_str());
    }
    // Metres, +Y up, facing +Z (the left hand on +X), feet on y = 0.
    let p = &bound.mesh.positions;
    let lo = p.iter().fold(Vec3::splat(f32::MAX), |a, b| a.min(*b));
    assert!(lo.y.abs() < 1e-4, "{lo}");
    // In metres: the figure's own height (1.75 m), to within what
    // straightening its legs to VRM's T-pose adds (a few millimetres here;
    // a unit off would be a factor of 100).
    let height = |ys: &mut dyn Iterator<Item = f32>| {
        let (lo, hi) = ys.fold((f32::MAX, f32::MIN), |(lo, hi), y| (lo.min(y), hi.max(y)));
        hi - lo
    };
    let own = height(&mut m.mesh.positions.iter().map(|q| q.y));
    let exported = height(&mut p.iter().map(|q| q.y));
    assert!((exported - own).abs() < 0.01 * own, "{exported} m, {own} m");
    let hand = bound.rig.joints[bound.rig.index("leftHand").unwrap()].position;
    assert!(hand.x > 0.3, "{hand}");
    let toe = bound.rig.joints[bound.rig.index("leftFootEnd").unwrap()].position;
    let ankle = bound.rig.joints[bound.rig.index("leftFoot").unwrap()].position;
    assert!(toe.z > ankle.z + 0.05, "the feet point to +Z");
    let hips = bound.rig.joints[0].position;
    assert!(hips.x.abs() < 1e-4 && hips.z.abs() < 1e-4);
    // Rigged in an A-pose, bound in VRM's T-pose: arms out along the X
    // axis, legs straight down; turned little enough to say nothing.
    let at = |name: &str| bound.rig.joints[bound.rig.index(name).unwrap()].position;
    for (a, b, towards) in [
        ("leftUpperArm", "leftLowerArm", Vec3::X),
        ("leftLowerArm", "leftHand", Vec3::X),
        ("rightUpperArm", "rightLowerArm", -Vec3::X),
        ("leftUpperLeg", "leftLowerLeg", -Vec3::Y),
        ("rightLowerLeg", "rightFoot", -Vec3::Y),
    ] {
        let off = (at(b) - at(a)).angle_between(towards).to_degrees();
        assert!(off < 1.0, "{a}: {off:.1}°");
    }
    assert!(
        !bound.warnings.iter().any(|w| w.contains("T-pose")),
        "{:?}",
        bound.warnings
    );
    let (worst, _) = check_frames(&bound.glb);
    assert!(worst < 1.0);
}
