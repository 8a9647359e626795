//! Skin weights on the procedural mannequin: invariants of the weights, no
//! bleed between legs or from the forearm into the chest, pieces binding to
//! their own limb, a linear-blend-skinning check. Weights are computed
//! against the mannequin's exact joints, so these tests measure the binding,
//! not the skeleton extraction. Two measurements (ignored, not asserted):
//! reposing the bench models, and timing.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{bind, blend, j, repo_root, t_pose, weight_from};
use glam::{Mat4, Quat, Vec3};
use isorig_core::gltf;
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::skeleton::joint_index;
use isorig_core::skin::{skin_weights, Rig, SkinOptions, SkinWeights};
use std::fs;
use std::path::{Path, PathBuf};

#[test]
fn weights_are_normalised_sparse_and_finite() {
    for m in [
        t_pose(),
        mannequin::build_in_pieces(&Pose::named(PoseName::A), 0.02),
    ] {
        let skin = bind(&m);
        assert_eq!(skin.weights.len(), m.mesh.positions.len());
        assert_eq!(skin.unreached, 0);
        for (w, js) in skin.weights.iter().zip(&skin.joints) {
            assert!(w.iter().all(|x| x.is_finite() && *x >= 0.0), "{w:?}");
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{w:?}");
            // Unused slots are joint 0 with weight 0; used joints are distinct.
            for k in 0..4 {
                if w[k] == 0.0 {
                    assert_eq!(js[k], 0);
                }
                for l in 0..k {
                    assert!(w[k] == 0.0 || js[k] != js[l], "{js:?} {w:?}");
                }
            }
            // Tips own no bone.
            for tip in [
                "head_top",
                "hand_tip_l",
                "hand_tip_r",
                "toe_tip_l",
                "toe_tip_r",
            ] {
                assert!(!js
                    .iter()
                    .zip(w)
                    .any(|(jj, ww)| *jj as usize == j(tip) && *ww > 0.0));
            }
        }
    }
}

#[test]
fn a_shin_does_not_follow_the_other_leg() {
    for m in [
        t_pose(),
        mannequin::build(&Pose::named(PoseName::Stride), 0.02),
        mannequin::build_in_pieces(&Pose::named(PoseName::T), 0.02),
    ] {
        let skin = bind(&m);
        let (knee, ankle) = (m.joints[j("knee_l")], m.joints[j("ankle_l")]);
        let mut checked = 0;
        for (v, p) in m.mesh.positions.iter().enumerate() {
            // Closer to the left shin bone than to anything of the right leg.
            let on_shin = isorig_core::skin::segment_distance(*p, knee, ankle) < 0.08
                && p.y < knee.y - 0.05
                && p.y > ankle.y + 0.05
                && p.x > 0.03;
            if on_shin {
                checked += 1;
                let other = weight_from(&skin, v, &["hip_r", "knee_r", "ankle_r"]);
                assert!(other < 0.01, "{p}: {other} from the right leg");
            }
        }
        assert!(checked > 50, "{checked}");
    }
}

/// Thighs pressed together from the hips to the knees: the solid joins them,
/// and still the left thigh (away from the crotch, where the two sides
/// blend) follows the left leg only.
#[test]
fn legs_pressed_together_do_not_follow_each_other() {
    let m = mannequin::build(&Pose::legs_pressed_together(6.0), 0.015);
    let skin = bind(&m);
    let (hip, knee, ankle) = (
        m.joints[j("hip_l")],
        m.joints[j("knee_l")],
        m.joints[j("ankle_l")],
    );
    let (mut checked, mut worst) = (0, 0.0f32);
    for (v, p) in m.mesh.positions.iter().enumerate() {
        let near_leg = isorig_core::skin::segment_distance(*p, hip, knee)
            .min(isorig_core::skin::segment_distance(*p, knee, ankle))
            < 0.09;
        if near_leg && p.x > 0.01 && p.y < hip.y - 0.15 && p.y > ankle.y + 0.05 {
            checked += 1;
            worst = worst.max(weight_from(&skin, v, &["hip_r", "knee_r", "ankle_r"]));
        }
    }
    assert!(checked > 1000, "{checked}");
    assert!(
        worst < 0.02,
        "a left-leg vertex takes {worst} from the right leg"
    );
}

#[test]
fn the_chest_by_the_shoulder_does_not_follow_the_forearm() {
    let m = t_pose();
    let skin = bind(&m);
    let shoulder = m.joints[j("shoulder_l")];
    let mut checked = 0;
    for (v, p) in m.mesh.positions.iter().enumerate() {
        let chest_front = p.x > 0.05
            && p.x < shoulder.x - 0.04
            && p.y > shoulder.y - 0.15
            && p.y < shoulder.y - 0.03
            && p.z > 0.05;
        if chest_front {
            checked += 1;
            let fore = weight_from(&skin, v, &["elbow_l", "wrist_l"]);
            assert!(fore < 0.05, "{p}: {fore} from the forearm and hand");
        }
    }
    assert!(checked > 10, "{checked}");
}

#[test]
fn pieces_bind_to_their_own_limb() {
    let m = mannequin::build_in_pieces(&Pose::named(PoseName::T), 0.02);
    let skin = bind(&m);
    let (components, count) = m.mesh.components();
    assert!(count >= 19, "{count} pieces");
    // The middle of each limb segment: all vertices there bind to its bone.
    let checks = [
        ("shoulder_l", "elbow_l", "shoulder_l"),
        ("elbow_l", "wrist_l", "elbow_l"),
        ("hip_r", "knee_r", "hip_r"),
        ("knee_r", "ankle_r", "knee_r"),
    ];
    for (a, b, owner) in checks {
        let (pa, pb) = (m.joints[j(a)], m.joints[j(b)]);
        let mid = pa.lerp(pb, 0.5);
        let half = pa.distance(pb) * 0.15;
        let mut n = 0;
        for (v, p) in m.mesh.positions.iter().enumerate() {
            let along = (*p - pa).dot((pb - pa).normalize());
            let centre = pa + (pb - pa).normalize() * along;
            if centre.distance(mid) < half && p.distance(centre) < 0.1 {
                n += 1;
                assert!(
                    skin.weight(v, j(owner)) > 0.9,
                    "{p} on {a}-{b}: {:?}",
                    skin.weights[v]
                );
            }
        }
        assert!(n > 10, "{a}-{b}: {n}");
    }
    // The eyes (small pieces inside the head) follow the head and neck.
    let mut size = vec![0usize; count];
    for &c in &components {
        size[c as usize] += 1;
    }
    let head = m.joints[j("head")];
    let mut eye_vertices = 0;
    for (v, p) in m.mesh.positions.iter().enumerate() {
        let c = components[v] as usize;
        if size[c] < size.iter().max().unwrap() / 6 && p.distance(head) < 0.15 {
            eye_vertices += 1;
            let w = weight_from(&skin, v, &["head", "neck"]);
            assert!(w > 0.9, "eye vertex {p}: {:?}", skin.weights[v]);
        }
    }
    assert!(eye_vertices > 0);
}

#[test]
fn weights_change_smoothly_across_edges_and_blend_at_the_elbow() {
    let m = t_pose();
    let skin = bind(&m);
    let mut worst: f32 = 0.0;
    for (a, b) in m.mesh.edges() {
        let (a, b) = (a as usize, b as usize);
        for joint in 0..22 {
            worst = worst.max((skin.weight(a, joint) - skin.weight(b, joint)).abs());
        }
    }
    // Edges are about a voxel long here; a hard seam would jump by 1. The
    // sharpest blends are where a bone runs just under the skin (the front of
    // the ankle, the wrist).
    assert!(worst < 0.45, "largest jump across an edge: {worst}");
    // Across the elbow the weight goes from the upper arm to the forearm
    // through a band of mixed vertices (in 3 cm slices), monotonically on average.
    let elbow = m.joints[j("elbow_l")];
    let mut bands = [(0.0f32, 0usize); 7];
    for (v, p) in m.mesh.positions.iter().enumerate() {
        let offset = p.x - elbow.x;
        let band = ((offset + 0.105) / 0.03).floor();
        if (0.0..7.0).contains(&band) && (p.y - elbow.y).abs() < 0.06 && p.z.abs() < 0.06 {
            let b = &mut bands[band as usize];
            b.0 += skin.weight(v, j("elbow_l"));
            b.1 += 1;
        }
    }
    let means: Vec<f32> = bands.iter().map(|(s, n)| s / (*n).max(1) as f32).collect();
    println!("elbow_l weight in 3 cm slices across the elbow: {means:.2?}");
    assert!(means.windows(2).all(|w| w[1] >= w[0] - 0.02), "{means:?}");
    assert!(means[0] < 0.1 && means[6] > 0.9, "{means:?}");
    assert!(
        means[2..5].iter().all(|&x| x > 0.15 && x < 0.85),
        "a blend, not a step: {means:?}"
    );
}

#[test]
fn bending_the_elbow_moves_the_forearm_and_not_the_body() {
    let m = t_pose();
    let skin = bind(&m);
    let elbow = m.joints[j("elbow_l")];
    // Forearm swung 90° forwards (+x to +z).
    let turn = Mat4::from_translation(elbow)
        * Mat4::from_quat(Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2))
        * Mat4::from_translation(-elbow);
    let mut transforms = vec![Mat4::IDENTITY; 22];
    for name in ["elbow_l", "wrist_l", "hand_tip_l"] {
        transforms[j(name)] = turn;
    }
    let h = m.height;
    let forearm = elbow.distance(m.joints[j("wrist_l")]);
    let (wrist, shoulder) = (m.joints[j("wrist_l")], m.joints[j("shoulder_l")]);
    let (mut hand, mut upper, mut torso) = (0, 0, 0);
    for (v, p) in m.mesh.positions.iter().enumerate() {
        let moved = blend(*p, &skin.joints[v], &skin.weights[v], &transforms);
        let shift = moved.distance(*p);
        if p.x > wrist.x + 0.02 {
            hand += 1;
            let rigid = turn.transform_point3(*p);
            assert!(shift > forearm, "hand vertex {p} moved only {shift}");
            assert!(
                moved.distance(rigid) < 0.01 * h,
                "hand vertex {p} off by {}",
                moved.distance(rigid) / h
            );
        } else if p.x > shoulder.x - 0.02 && p.x < shoulder.x + 0.08 {
            upper += 1;
            assert!(
                shift < 0.003 * h,
                "upper-arm vertex {p} moved {} % of height",
                100.0 * shift / h
            );
        } else if p.x.abs() < 0.12 {
            torso += 1;
            assert!(
                shift < 0.001 * h,
                "torso vertex {p} moved {} % of height",
                100.0 * shift / h
            );
        }
    }
    assert!(
        hand > 20 && upper > 20 && torso > 200,
        "{hand} {upper} {torso}"
    );
}

// ------------------------------------------------ measurements (not asserted)

/// Best rotation taking the directions `from` to `to` (both lists of offsets):
/// the minimal arc for one, Kabsch (by Horn's quaternion method, via power
/// iteration) for several.
fn fit_rotation(from: &[Vec3], to: &[Vec3]) -> Quat {
    if from.len() == 1 {
        return Quat::from_rotation_arc(from[0].normalize(), to[0].normalize());
    }
    // Horn: the quaternion is the top eigenvector of a 4×4 symmetric matrix.
    let mut s = [[0.0f64; 3]; 3];
    for (a, b) in from.iter().zip(to) {
        let (a, b) = (a.normalize().as_dvec3(), b.normalize().as_dvec3());
        let (a, b) = ([a.x, a.y, a.z], [b.x, b.y, b.z]);
        for i in 0..3 {
            for k in 0..3 {
                s[i][k] += a[i] * b[k];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    // Shift to make it positive definite, then power iteration.
    let mut q = [1.0f64, 0.0, 0.0, 0.0];
    for _ in 0..200 {
        let mut next = [0.0f64; 4];
        for i in 0..4 {
            next[i] = 4.0 * q[i] + (0..4).map(|k| n[i][k] * q[k]).sum::<f64>();
        }
        let len = next.iter().map(|x| x * x).sum::<f64>().sqrt();
        q = next.map(|x| x / len);
    }
    Quat::from_xyzw(q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32).normalize()
}

/// The baseline the voxel binding is for: the same falloff on straight-line
/// distances to the bones (no solid, so legs and arms bleed into each other).
fn euclidean_weights(positions: &[Vec3], rig: &Rig) -> SkinWeights {
    let bones = rig.bones();
    let mut out = SkinWeights::default();
    for p in positions {
        let mut d = vec![f32::INFINITY; rig.joints.len()];
        for (owner, a, b) in &bones {
            d[*owner] = d[*owner].min(isorig_core::skin::segment_distance(*p, *a, *b).max(1e-6));
        }
        let mut ranked: Vec<(f32, usize)> = d
            .iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .map(|(k, x)| (x.powi(-4), k))
            .collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        let total: f32 = ranked.iter().take(4).map(|r| r.0).sum();
        let mut js = [0u16; 4];
        let mut ws = [0.0f32; 4];
        for (k, r) in ranked.iter().take(4).enumerate() {
            js[k] = r.1 as u16;
            ws[k] = r.0 / total;
        }
        out.joints.push(js);
        out.weights.push(ws);
    }
    out
}

fn bench_dir() -> Option<PathBuf> {
    let d = repo_root().join("../shared/bench");
    d.join("PROTOCOL.md").exists().then_some(d)
}

fn read_pose(path: &Path) -> (Vec<Vec3>, [Vec3; 22], f32) {
    let bytes = fs::read(path.with_extension("obj")).unwrap();
    let mesh = isorig_core::input::parse_obj(&bytes, Default::default()).unwrap();
    let json: serde_json::Value =
        serde_json::from_slice(&fs::read(path.with_extension("json")).unwrap()).unwrap();
    let mut joints = [Vec3::ZERO; 22];
    for (k, name) in isorig_core::skeleton::JOINT_NAMES.iter().enumerate() {
        let p = &json["canonical"][name]["pos"];
        joints[k] = Vec3::new(
            p[0].as_f64().unwrap() as f32,
            p[1].as_f64().unwrap() as f32,
            p[2].as_f64().unwrap() as f32,
        );
    }
    (
        mesh.positions,
        joints,
        json["height"].as_f64().unwrap() as f32,
    )
}

/// World skinning transforms that take the rest skeleton `ours` to a pose
/// whose bone directions are those of `posed_truth` relative to `rest_truth`.
fn pose_transforms(
    ours: &[Vec3; 22],
    rest_truth: &[Vec3; 22],
    posed_truth: &[Vec3; 22],
) -> Vec<Mat4> {
    let parents = isorig_core::skeleton::JOINT_PARENTS.map(|p| p.and_then(joint_index));
    let mut rot = [Quat::IDENTITY; 22];
    for jj in 0..22 {
        let children: Vec<usize> = (0..22).filter(|&c| parents[c] == Some(jj)).collect();
        if children.is_empty() {
            rot[jj] = parents[jj].map_or(Quat::IDENTITY, |p| rot[p]);
            continue;
        }
        let from: Vec<Vec3> = children
            .iter()
            .map(|&c| rest_truth[c] - rest_truth[jj])
            .collect();
        let to: Vec<Vec3> = children
            .iter()
            .map(|&c| posed_truth[c] - posed_truth[jj])
            .collect();
        rot[jj] = fit_rotation(&from, &to);
    }
    let mut posed = [Vec3::ZERO; 22];
    posed[0] = ours[0] + (posed_truth[0] - rest_truth[0]);
    for jj in 1..22 {
        let p = parents[jj].unwrap();
        posed[jj] = posed[p] + rot[p] * (ours[jj] - ours[p]);
    }
    (0..22)
        .map(|jj| {
            Mat4::from_translation(posed[jj])
                * Mat4::from_quat(rot[jj])
                * Mat4::from_translation(-ours[jj])
        })
        .collect()
}

/// `cargo test --release -p isorig-core --test weights -- --ignored repose --nocapture`:
/// repose each bench model's rest mesh to its other poses with our skeleton
/// and weights; mean and max vertex error in % of height.
#[test]
#[ignore]
fn repose_bench() {
    let Some(bench) = bench_dir() else {
        println!("no bench");
        return;
    };
    let models = [
        ("mannequin", "bind"),
        ("makehuman", "rest"),
        ("mocapguy", "bind"),
        ("xbot", "bind"),
        ("soldier", "bind"),
    ];
    let variants: Vec<(&str, SkinOptions)> = match std::env::var("ISORIG_REPOSE_SWEEP") {
        Ok(_) => {
            let mut v = Vec::new();
            for (label, soft, k) in [
                ("s0k4", 0.0, 4.0),
                ("s1k4", 1.0, 4.0),
                ("s2k4", 2.0, 4.0),
                ("s1k3", 1.0, 3.0),
                ("s1k6", 1.0, 6.0),
                ("s2k6", 2.0, 6.0),
            ] {
                v.push((
                    label,
                    SkinOptions {
                        softness_voxels: soft,
                        falloff: k,
                        ..SkinOptions::default()
                    },
                ));
            }
            v
        }
        Err(_) => vec![("default", SkinOptions::default())],
    };
    println!("| model | poses | ours: mean / p95 / max % | true joints: mean / p95 / max % | true joints, straight-line weights: mean / p95 / max % |");
    println!("|---|---|---|---|---|");
    for (model, rest_name) in models {
        let rest_path = bench.join(model).join(rest_name);
        let (rest_mesh, rest_truth, height) = read_pose(&rest_path);
        let bytes = fs::read(rest_path.with_extension("obj")).unwrap();
        let loaded = isorig_core::input::load_obj(&bytes, Default::default()).unwrap();
        let extraction = isorig_core::extract(isorig_core::Input::Obj(&bytes), &Default::default());
        let ours: Option<[Vec3; 22]> = extraction.ok().map(|e| {
            let mut o = [Vec3::ZERO; 22];
            for (k, name) in isorig_core::skeleton::JOINT_NAMES.iter().enumerate() {
                o[k] = e.skeleton.joint(name).unwrap();
            }
            o
        });
        let mut poses: Vec<PathBuf> = fs::read_dir(bench.join(model))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.extension().is_some_and(|x| x == "obj") && p.file_stem().unwrap() != rest_name
            })
            .collect();
        poses.sort();
        let posed: Vec<(Vec<Vec3>, [Vec3; 22])> = poses
            .iter()
            .map(|p| {
                let (m, j, _) = read_pose(p);
                (m, j)
            })
            .collect();
        for (label, options) in &variants {
            let mut row = Vec::new();
            for (skeleton, straight) in [
                (ours, false),
                (Some(rest_truth), false),
                (Some(rest_truth), true),
            ] {
                let Some(skeleton) = skeleton else {
                    row.push((f32::NAN, f32::NAN, f32::NAN));
                    continue;
                };
                let skin = if straight {
                    euclidean_weights(&loaded.mesh.positions, &Rig::canonical(&skeleton))
                } else {
                    skin_weights(&loaded.mesh, &Rig::canonical(&skeleton), options).unwrap()
                };
                let (mut sum, mut count, mut worst) = (0.0f64, 0usize, 0.0f32);
                let mut errors: Vec<f32> = Vec::new();
                let mut worst_at = (String::new(), Vec3::ZERO);
                for (mesh, truth) in &posed {
                    assert_eq!(mesh.len(), rest_mesh.len(), "{model}: vertex counts differ");
                    let transforms = pose_transforms(&skeleton, &rest_truth, truth);
                    for (v, p) in rest_mesh.iter().enumerate() {
                        let w = loaded.welded_from_input[v] as usize;
                        let moved = blend(*p, &skin.joints[w], &skin.weights[w], &transforms);
                        let e = moved.distance(mesh[v]) / height * 100.0;
                        sum += e as f64;
                        count += 1;
                        errors.push(e);
                        if e > worst {
                            worst = e;
                            let nearest = (0..22)
                                .min_by(|&a, &b| {
                                    rest_truth[a]
                                        .distance(*p)
                                        .total_cmp(&rest_truth[b].distance(*p))
                                })
                                .unwrap();
                            worst_at =
                                (isorig_core::skeleton::JOINT_NAMES[nearest].to_string(), *p);
                        }
                    }
                }
                errors.sort_by(f32::total_cmp);
                let p95 = errors[errors.len() * 95 / 100];
                if std::env::var("ISORIG_REPOSE_WHERE").is_ok() {
                    println!("  {model} straight={straight}: p95 {p95:.2}, worst {worst:.1} near {} at {}", worst_at.0, worst_at.1);
                }
                row.push(((sum / count as f64) as f32, p95, worst));
            }
            let cell = |r: (f32, f32, f32)| format!("{:.2} / {:.2} / {:.1}", r.0, r.1, r.2);
            let name = if variants.len() > 1 {
                format!("{model} {label}")
            } else {
                model.to_string()
            };
            println!(
                "| {name} | {} | {} | {} | {} |",
                posed.len(),
                cell(row[0]),
                cell(row[1]),
                cell(row[2])
            );
        }
    }
}

/// `cargo test --release -p isorig-core --test weights -- --ignored timing --nocapture`:
/// weights and export time against vertex count (median of 5 runs), on the
/// mannequin meshed finer and finer.
#[test]
#[ignore]
fn timing() {
    println!("| vertices | triangles | grid | weights ms | export ms | GLB MB |");
    println!("|---|---|---|---|---|---|");
    for cell in [0.025f32, 0.0125, 0.0063] {
        let m = mannequin::build(&Pose::named(PoseName::A), cell);
        let loaded = isorig_core::input::clean(m.mesh.clone()).unwrap();
        let rig = Rig::canonical(&m.joints);
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (mut weights_ms, mut export_ms) = (Vec::new(), Vec::new());
        let mut size = 0;
        let mut grid = [0; 3];
        for _ in 0..5 {
            let t = std::time::Instant::now();
            let skin = skin_weights(&loaded.mesh, &rig, &SkinOptions::default()).unwrap();
            weights_ms.push(t.elapsed().as_secs_f64() * 1000.0);
            grid = skin.grid;
            let t = std::time::Instant::now();
            let exported = gltf::export_mesh(&loaded, None);
            let source: Vec<u32> = exported
                .source
                .iter()
                .map(|&s| loaded.welded_from_input[s as usize])
                .collect();
            let glb = gltf::write_glb(&exported, &rig, &skin.remap(&source), "body").unwrap();
            export_ms.push(t.elapsed().as_secs_f64() * 1000.0);
            size = glb.len();
        }
        println!(
            "| {} | {} | {}×{}×{} | {:.0} | {:.0} | {:.1} |",
            m.mesh.positions.len(),
            m.mesh.triangles.len(),
            grid[0],
            grid[1],
            grid[2],
            median(weights_ms),
            median(export_ms),
            size as f64 / 1e6
        );
    }
}
