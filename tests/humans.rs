//! The pipeline on the project's own test humans: the procedural mannequin in
//! many poses, rotated, scaled, at several resolutions and cut into pieces,
//! scored against its exact joints (errors in % of its height).

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

use glam::{Mat3, Quat, Vec3};
use isorig_core::mannequin::{self, Mannequin, Pose, PoseName};
use isorig_core::pipeline::{self, Extraction, Options};
use isorig_core::skeleton::{joint_index, JOINT_NAMES};
use isorig_core::{Error, TriMesh};

fn extract(mesh: &TriMesh, options: &Options) -> Result<Extraction, Error> {
    let positions: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    pipeline::extract_arrays(&positions, &indices, options, &|| 0.0, &mut |_| {})
}

/// Error of each joint in % of height, in JOINT_NAMES order.
fn errors(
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

fn worst(errors: &[(&'static str, f32)], names: &[&str]) -> (&'static str, f32) {
    errors
        .iter()
        .filter(|(n, _)| names.iter().any(|prefix| n.starts_with(prefix)))
        .copied()
        .fold(("", 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

const LIMB: [&str; 4] = ["elbow", "wrist", "knee", "ankle"];
const ROOTS: [&str; 2] = ["shoulder", "hip"];

fn check_pose(pose: PoseName, limb_max: f32, root_max: f32) {
    let m = mannequin::build(&Pose::named(pose), 0.02);
    let result =
        extract(&m.mesh, &Options::default()).unwrap_or_else(|e| panic!("{}: {e}", pose.name()));
    assert_eq!(result.skeleton.joints.len(), 22);
    let e = errors(&m, &result, &|p| p, 1.0);
    let (name, limb) = worst(&e, &LIMB);
    assert!(
        limb < limb_max,
        "{}: {name} is {limb:.2} % of height off (limit {limb_max})",
        pose.name()
    );
    let (name, root) = worst(&e, &ROOTS);
    assert!(
        root < root_max,
        "{}: {name} is {root:.2} % of height off (limit {root_max})",
        pose.name()
    );
    let (_, head_top) = worst(&e, &["head_top"]);
    assert!(
        head_top < 2.0,
        "{}: the head top is {head_top:.2} % of height off",
        pose.name()
    );
}

#[test]
fn t_pose() {
    check_pose(PoseName::T, 3.0, 4.0);
}

#[test]
fn a_pose() {
    check_pose(PoseName::A, 3.0, 4.0);
}

#[test]
fn arms_raised() {
    check_pose(PoseName::ArmsRaised, 3.0, 5.0);
}

#[test]
fn elbows_and_knees_bent() {
    check_pose(PoseName::Bent, 3.0, 5.0);
}

#[test]
fn sitting() {
    check_pose(PoseName::Sitting, 3.0, 5.0);
}

#[test]
fn crouching() {
    check_pose(PoseName::Crouching, 3.5, 6.0);
}

#[test]
fn walking_stride() {
    check_pose(PoseName::Stride, 3.0, 5.0);
}

/// Shoulders are moved from the trunk's proportions onto the upper arm's
/// axis: over the seven poses their mean error is 1.1 % of height (1.5 %
/// from the proportions alone).
#[test]
fn shoulders_lie_on_the_upper_arms() {
    let mut sum = 0.0;
    let mut count = 0.0;
    for pose in PoseName::ALL {
        let m = mannequin::build(&Pose::named(pose), 0.02);
        let result = extract(&m.mesh, &Options::default()).unwrap();
        for (name, e) in errors(&m, &result, &|p| p, 1.0) {
            if name.starts_with("shoulder") {
                sum += e;
                count += 1.0;
            }
        }
    }
    let mean = sum / count;
    assert!(
        mean < 1.3,
        "shoulders are {mean:.2} % of height off on average"
    );
}

#[test]
fn left_and_right_are_the_characters_own() {
    for pose in PoseName::ALL {
        let m = mannequin::build(&Pose::named(pose), 0.02);
        let result = extract(&m.mesh, &Options::default()).unwrap();
        for side in ["l", "r"] {
            for joint in ["elbow", "wrist", "knee", "ankle", "hand_tip", "toe_tip"] {
                let name = format!("{joint}_{side}");
                let other = format!("{joint}_{}", if side == "l" { "r" } else { "l" });
                let i = JOINT_NAMES.iter().position(|n| *n == name).unwrap();
                let predicted = result.skeleton.joint(&name).unwrap();
                let swapped = result.skeleton.joint(&other).unwrap();
                assert!(
                    predicted.distance(m.joints[i]) < swapped.distance(m.joints[i]),
                    "{}: {name} is nearer the character's other side",
                    pose.name()
                );
            }
        }
    }
}

#[test]
fn rotating_moving_and_scaling_the_input_moves_the_skeleton_with_it() {
    let m = mannequin::build(&Pose::named(PoseName::Stride), 0.02);
    let reference = extract(&m.mesh, &Options::default()).unwrap();
    // +Z up, in centimetres, somewhere else: the bench has such models.
    let rotation = Mat3::from_quat(
        Quat::from_rotation_x(std::f32::consts::FRAC_PI_2) * Quat::from_rotation_z(0.7),
    );
    let (scale, offset) = (100.0, Vec3::new(30.0, -500.0, 12.0));
    let transform = |p: Vec3| rotation * p * scale + offset;
    let moved = TriMesh {
        positions: m.mesh.positions.iter().map(|p| transform(*p)).collect(),
        triangles: m.mesh.triangles.clone(),
    };
    let result = extract(&moved, &Options::default()).unwrap();
    for name in JOINT_NAMES {
        let expected = transform(reference.skeleton.joint(name).unwrap());
        let got = result.skeleton.joint(name).unwrap();
        let drift = expected.distance(got) / (m.height * scale) * 100.0;
        assert!(
            drift < 1.0,
            "{name} moved by {drift:.2} % of height under a rigid motion and scaling"
        );
    }
}

#[test]
fn a_figure_in_pieces_moves_with_a_rigid_motion_too() {
    let m = mannequin::build_in_pieces(&Pose::named(PoseName::Sitting), 0.02);
    let reference = extract(&m.mesh, &Options::default()).unwrap();
    let rotation = Mat3::from_quat(Quat::from_rotation_y(2.0) * Quat::from_rotation_x(-0.4));
    let (scale, offset) = (10.0, Vec3::new(-3.0, 8.0, 1.0));
    let transform = |p: Vec3| rotation * p * scale + offset;
    let moved = TriMesh {
        positions: m.mesh.positions.iter().map(|p| transform(*p)).collect(),
        triangles: m.mesh.triangles.clone(),
    };
    let result = extract(&moved, &Options::default()).unwrap();
    for name in JOINT_NAMES {
        let expected = transform(reference.skeleton.joint(name).unwrap());
        let drift =
            expected.distance(result.skeleton.joint(name).unwrap()) / (m.height * scale) * 100.0;
        assert!(drift < 1.0, "{name} moved by {drift:.2} % of height");
    }
}

#[test]
fn coarse_and_fine_meshes_agree() {
    for cell in [0.03, 0.012] {
        let m = mannequin::build(&Pose::named(PoseName::A), cell);
        let result = extract(&m.mesh, &Options::default()).unwrap();
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, limb) = worst(&e, &LIMB);
        assert!(
            limb < 3.5,
            "cell {cell}: {name} is {limb:.2} % of height off"
        );
    }
}

#[test]
fn a_figure_made_of_separate_pieces_still_gets_a_skeleton() {
    for pose in [PoseName::T, PoseName::Stride, PoseName::Sitting] {
        let m = mannequin::build_in_pieces(&Pose::named(pose), 0.02);
        let result = extract(&m.mesh, &Options::default())
            .unwrap_or_else(|e| panic!("{}: {e}", pose.name()));
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, limb) = worst(&e, &LIMB);
        assert!(
            limb < 4.0,
            "{} in pieces: {name} is {limb:.2} % of height off",
            pose.name()
        );
    }
}

#[test]
fn shapes_that_are_not_human_are_refused() {
    let ball = isorig_core::volume::mesh_implicit(
        &|p: Vec3| p.length() - 1.0,
        Vec3::splat(-1.2),
        Vec3::splat(1.2),
        0.05,
    );
    let cube = isorig_core::volume::mesh_implicit(
        &|p: Vec3| (p.abs() - Vec3::splat(1.0)).max_element(),
        Vec3::splat(-1.2),
        Vec3::splat(1.2),
        0.05,
    );
    for (name, mesh) in [("sphere", ball), ("cube", cube)] {
        refusal(&mesh, &Options::default(), name);
    }
}

/// Forty balls a few centimetres apart, as an OBJ file: the links between
/// pieces apart string them into a tree whose ends passed for limbs, and
/// these very balls were rigged as a human; nothing touches, and the refusal
/// says so.
#[test]
fn pieces_lying_apart_are_not_a_figure() {
    let obj = balls_apart_obj();
    match pipeline::extract_obj(obj.as_bytes(), &Options::default()) {
        Err(Error::NotHuman(reason)) => {
            let reason = reason.to_string();
            assert!(reason.contains("40 pieces lie apart"), "{reason}")
        }
        other => panic!(
            "forty balls apart should be refused, got {:?}",
            other.map(|r| r.skeleton.joints.len())
        ),
    }
}

/// An 8 × 5 grid of balls 0.1 in radius, 0.25 apart, each 50 quads round and
/// 29 from pole to pole, written with 5 decimals (the file that was rigged).
fn balls_apart_obj() -> String {
    use std::f64::consts::PI;
    let (around, rings) = (50u32, 29u32);
    let (mut vertices, mut faces) = (String::new(), String::new());
    let mut base = 0u32;
    let mut vertex =
        |p: [f64; 3]| vertices.push_str(&format!("v {:.5} {:.5} {:.5}\n", p[0], p[1], p[2]));
    for i in 0..8 {
        for j in 0..5 {
            let (x, y) = (0.25 * f64::from(i), 0.25 * f64::from(j));
            vertex([x, y, 0.1]);
            for ring in 1..rings {
                let (sin_t, cos_t) = (PI * f64::from(ring) / f64::from(rings)).sin_cos();
                for k in 0..around {
                    let (sin_p, cos_p) = (2.0 * PI * f64::from(k) / f64::from(around)).sin_cos();
                    vertex([
                        x + 0.1 * sin_t * cos_p,
                        y + 0.1 * sin_t * sin_p,
                        0.1 * cos_t,
                    ]);
                }
            }
            vertex([x, y, -0.1]);
            // 1-based indices: the top pole, the rings, the bottom pole.
            let ring = |r: u32, k: u32| base + 2 + r * around + k % around;
            let bottom = base + 2 + (rings - 1) * around;
            for k in 0..around {
                faces += &format!("f {} {} {}\n", base + 1, ring(0, k), ring(0, k + 1));
                for r in 0..rings - 2 {
                    let (a, b) = (ring(r, k), ring(r, k + 1));
                    let (c, d) = (ring(r + 1, k), ring(r + 1, k + 1));
                    faces += &format!("f {a} {c} {b}\nf {b} {c} {d}\n");
                }
                faces += &format!(
                    "f {} {bottom} {}\n",
                    ring(rings - 2, k),
                    ring(rings - 2, k + 1)
                );
            }
            base = bottom;
        }
    }
    vertices + &faces
}

/// Why `mesh` was refused as not human; a test failure if it was not.
fn refusal(mesh: &TriMesh, options: &Options, what: &str) -> String {
    match extract(mesh, options) {
        Err(Error::NotHuman(reason)) => reason.to_string(),
        other => panic!(
            "{what} should be refused as not human, got {:?}",
            other.map(|r| r.skeleton.joints.len())
        ),
    }
}

/// A torus has a loop through it, as a body with a hand on its hip does, and
/// no limbs: the refusal says what it saw.
#[test]
fn a_refused_shape_with_loops_through_it_is_told_so() {
    let torus = isorig_core::volume::mesh_implicit(
        &|p: Vec3| (glam::Vec2::new(p.x, p.z).length() - 1.0).hypot(p.y) - 0.35,
        Vec3::splat(-1.5),
        Vec3::splat(1.5),
        0.05,
    );
    let reason = refusal(&torus, &Options::default(), "a torus");
    assert!(reason.contains("1 loop through the body"), "{reason}");
    // A plate with nine holes is no body with its hands on it.
    let plate = isorig_core::volume::mesh_implicit(
        &|p: Vec3| {
            let slab = (p.z.abs() - 0.1).max(p.x.abs() - 1.0).max(p.y.abs() - 1.0);
            let cell = 2.0 / 3.0;
            let q = ((glam::Vec2::new(p.x, p.y) + 1.0) / cell).fract() * cell - cell / 2.0;
            slab.max(0.3 * cell - q.length())
        },
        Vec3::splat(-1.2),
        Vec3::splat(1.2),
        0.04,
    );
    assert_eq!(plate.handles(), 9);
    let reason = refusal(&plate, &Options::default(), "a plate with holes");
    assert!(reason.contains("9 loops through itself"), "{reason}");
}

/// Hands on the hips sink into them, and each arm closes a loop through the
/// body. The loops are cut open next to the hands (see `contacts`), and the
/// arms are rigged from there, with a warning; turned and scaled, the same.
#[test]
fn hands_on_the_hips_are_rigged() {
    let rotation = Mat3::from_quat(Quat::from_rotation_y(2.4) * Quat::from_rotation_x(0.5));
    let (scale, offset) = (40.0, Vec3::new(5.0, -2.0, 9.0));
    let transform = |p: Vec3| rotation * p * scale + offset;
    for both in [true, false] {
        let m = mannequin::build(&Pose::hands_on_hips(both), 0.02);
        let moved = TriMesh {
            positions: m.mesh.positions.iter().map(|p| transform(*p)).collect(),
            triangles: m.mesh.triangles.clone(),
        };
        for (mesh, turned) in [(&m.mesh, false), (&moved, true)] {
            let what = format!("both {both}, turned {turned}");
            let result =
                extract(mesh, &Options::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
            let t = |p: Vec3| if turned { transform(p) } else { p };
            let e = errors(&m, &result, &t, if turned { scale } else { 1.0 });
            let mean = |prefix: &str| {
                let v: Vec<f32> = e
                    .iter()
                    .filter(|(n, _)| n.starts_with(prefix))
                    .map(|x| x.1)
                    .collect();
                v.iter().sum::<f32>() / v.len() as f32
            };
            println!(
                "{what}: elbows {:.2}, wrists {:.2}, shoulders {:.2}, hand tips {:.2}",
                mean("elbow"),
                mean("wrist"),
                mean("shoulder"),
                mean("hand_tip")
            );
            let (name, limb) = worst(&e, &LIMB);
            assert!(limb < 4.0, "{what}: {name} is {limb:.2} % of height off");
            let (name, root) = worst(&e, &ROOTS);
            assert!(root < 3.0, "{what}: {name} is {root:.2} % of height off");
            assert!(
                mean("elbow") < 2.0,
                "{what}: elbows {:.2} % off",
                mean("elbow")
            );
            let (name, tip) = worst(&e, &["hand_tip"]);
            assert!(tip < 6.0, "{what}: {name} is {tip:.2} % of height off");
            // 2.07-2.14 here. With one hand on the hip, the whole arm says
            // the cut took a little more than the hand: the wrist goes on
            // past the cut (2.31 when it stayed at the cut).
            assert!(
                mean("wrist") < 2.2,
                "{what}: wrists {:.2} % off",
                mean("wrist")
            );
            assert!(
                result
                    .skeleton
                    .warnings
                    .iter()
                    .any(|w| w.contains("rest on the body") || w.contains("rests on the body")),
                "{what}: no warning about the cut in {:?}",
                result.skeleton.warnings
            );
        }
    }
}

/// In pieces, a hand on a hip lies along the hip's side: the tree of pieces
/// that joins pieces at their ends first keeps the wrist and cuts the hand
/// from the hip, where the plain tree (and the proxy) left the arm joined to
/// the body and the figure was refused.
#[test]
fn hands_on_the_hips_of_a_figure_in_pieces_are_rigged() {
    for both in [true, false] {
        let m = mannequin::build_in_pieces(&Pose::hands_on_hips(both), 0.02);
        let what = format!("in pieces, both {both}");
        let result =
            extract(&m.mesh, &Options::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, limb) = worst(&e, &LIMB);
        let (root_name, root) = worst(&e, &ROOTS);
        println!("{what}: worst limb joint {name} {limb:.2}, worst root {root_name} {root:.2}");
        assert!(limb < 3.0, "{what}: {name} is {limb:.2} % of height off");
        // 3.6-3.7 % here; figures in pieces have hips up to 6 % off on the
        // mannequin bench.
        assert!(
            root < 5.0,
            "{what}: {root_name} is {root:.2} % of height off"
        );
    }
}

/// Options that make the mannequin `m` "large": the limit on inputs tried
/// as they are lowered to a `share`-th of its vertices (an input up to four
/// times the limit is still cut open on itself), with the debug data kept
/// to tell which surface was rigged.
fn as_if_large(m: &Mannequin, share: usize) -> Options {
    Options {
        max_direct_vertices: m.mesh.positions.len() / share,
        keep_debug: true,
        ..Options::default()
    }
}

/// A closed input too large to be tried first goes to the proxy, whose
/// loops cannot be counted; hands on the hips are then cut open on the input
/// itself. Here the limit is lowered to make the mannequin "large".
#[test]
fn hands_on_the_hips_of_a_large_input_are_cut_on_the_input() {
    let m = mannequin::build(&Pose::hands_on_hips(true), 0.02);
    let options = as_if_large(&m, 3);
    let result = extract(&m.mesh, &options).unwrap_or_else(|e| panic!("{e}"));
    let surface = &result.debug.as_ref().unwrap().surface;
    assert!(surface.starts_with("input surface"), "{surface}");
    let e = errors(&m, &result, &|p| p, 1.0);
    let (name, limb) = worst(&e, &LIMB);
    assert!(limb < 4.0, "{name} is {limb:.2} % of height off");
}

/// Hands resting on the hips of a figure too large to be cut on itself, or
/// in pieces too many to be bridged, are cut free on the solid the proxy is
/// made from, the last resort: the proxy alone fuses each hand into its hip,
/// and its loops cannot be counted. Here the limit is lowered to make the
/// mannequin "large".
#[test]
fn hands_on_the_hips_of_a_large_figure_are_cut_on_the_solid() {
    for pieces in [false, true] {
        let m = if pieces {
            mannequin::build_in_pieces(&Pose::hands_on_hips(true), 0.02)
        } else {
            mannequin::build(&Pose::hands_on_hips(true), 0.02)
        };
        let what = format!("in pieces {pieces}");
        let options = as_if_large(&m, 5);
        let result = extract(&m.mesh, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
        let surface = &result.debug.as_ref().unwrap().surface;
        assert!(surface.starts_with("solid ("), "{what}: {surface}");
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, limb) = worst(&e, &LIMB);
        println!("{what}: worst limb joint {name} {limb:.2}");
        assert!(limb < 4.0, "{what}: {name} is {limb:.2} % of height off");
    }
}

/// Arms lowered until the hands press on the thighs, in pieces: where a
/// hand's piece overlaps the thigh's, the solid between them is thinner than
/// the hand, and every surface before the last shows the figure with a limb
/// missing. The proxy with its thin parts taken off frees the arms. Here
/// the limit is lowered to make the mannequin "large", so it is not bridged.
#[test]
fn hands_pressed_on_the_thighs_of_a_figure_in_pieces_are_freed_by_the_opened_proxy() {
    let m = mannequin::build_in_pieces(&Pose::arms_lowered(40.0), 0.02);
    let options = as_if_large(&m, 5);
    let result = extract(&m.mesh, &options).unwrap_or_else(|e| panic!("{e}"));
    let surface = &result.debug.as_ref().unwrap().surface;
    assert!(surface.contains("taken off"), "{surface}");
    let e = errors(&m, &result, &|p| p, 1.0);
    let (name, limb) = worst(&e, &LIMB);
    let (root_name, root) = worst(&e, &ROOTS);
    println!("worst limb joint {name} {limb:.2}, worst root {root_name} {root:.2}");
    assert!(limb < 3.0, "{name} is {limb:.2} % of height off");
    // Shoulders of arms hanging by the body go at the armpits, low: 4.8 %
    // here, 4.2-4.4 % on the plain proxy with the arms 2° higher.
    assert!(root < 5.5, "{root_name} is {root:.2} % of height off");
}

/// A scan with holes (under the feet, at the top of the head, at a finger
/// tip) lets the outside into the voxel solid, and is not closed: its small
/// holes are filled and it is rigged on itself, as if whole. Open wide (its
/// back gone), every solid comes out empty, and it is rigged on itself, open.
#[test]
fn a_figure_with_holes_is_rigged_on_itself() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let without = |gone: &dyn Fn(Vec3) -> bool| TriMesh {
        positions: m.mesh.positions.clone(),
        triangles: m
            .mesh
            .triangles
            .iter()
            .copied()
            .filter(|t| {
                !gone(
                    t.iter()
                        .map(|&v| m.mesh.positions[v as usize])
                        .sum::<Vec3>()
                        / 3.0,
                )
            })
            .collect(),
    };
    let options = Options {
        keep_debug: true,
        ..Options::default()
    };
    // Holes 7 cm across round the toe tips, the head top and a hand tip.
    let tips = [17, 21, 5, 9].map(|j| m.joints[j]);
    let holed = without(&|c| tips.iter().any(|p| p.distance(c) < 0.02 * m.height));
    // The back open between the hips and the shoulders: 1.2 m round.
    let (hip, shoulder, chest) = (m.joints[14], m.joints[6], m.joints[2]);
    let open = without(&|c| c.y > hip.y && c.y < shoulder.y && c.x.abs() < 0.12 && c.z < chest.z);
    for (mesh, what, expected) in [
        (&holed, "with holes", "4 holes filled"),
        (&open, "open wide", ", open ("),
    ] {
        assert!(mesh.triangles.len() < m.mesh.triangles.len());
        let result = extract(mesh, &options).unwrap_or_else(|e| panic!("{what}: {e}"));
        let surface = &result.debug.as_ref().unwrap().surface;
        assert!(
            surface.starts_with("input surface") && surface.contains(expected),
            "{what}: {surface}"
        );
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, limb) = worst(&e, &LIMB);
        println!("{what}, {surface}: worst limb joint {name} {limb:.2}");
        assert!(limb < 3.0, "{what}: {name} is {limb:.2} % of height off");
    }
}

/// `cargo test --release --test humans report -- --ignored --nocapture` prints
/// every joint's error for every pose: the numbers behind the limits above.
#[test]
#[ignore]
fn report() {
    for pose in PoseName::ALL {
        let m = mannequin::build(&Pose::named(pose), 0.02);
        match extract(&m.mesh, &Options::default()) {
            Ok(result) => {
                let e = errors(&m, &result, &|p| p, 1.0);
                let line: Vec<String> = e.iter().map(|(n, x)| format!("{n} {x:.1}")).collect();
                println!("{:10} {}", pose.name(), line.join("  "));
            }
            Err(e) => println!("{:10} ERROR {e}", pose.name()),
        }
    }
}

/// Arms hanging down with the hands against the thighs: the contact can make a
/// hand look like part of the leg. The tool may refuse such a body, but it must
/// never name a hand as the head or swap limbs. (At 48°, in pieces, a hand
/// was named the head, 60 % of the height off, until a trunk far too short
/// for the legs was refused.)
#[test]
fn hands_resting_on_the_thighs_are_rigged_right_or_refused() {
    for extra_deg in [30.0f32, 38.0, 44.0, 48.0] {
        let pose = Pose::arms_lowered(extra_deg);
        for pieces in [false, true] {
            let m = if pieces {
                mannequin::build_in_pieces(&pose, 0.02)
            } else {
                mannequin::build(&pose, 0.02)
            };
            match extract(&m.mesh, &Options::default()) {
                Err(Error::NotHuman(_)) => println!("{extra_deg}° pieces {pieces}: refused"),
                Err(e) => panic!("unexpected error {e}"),
                Ok(result) => {
                    let e = errors(&m, &result, &|p| p, 1.0);
                    let (name, worst_tip) = worst(&e, &["head_top", "hand_tip", "toe_tip"]);
                    println!("{extra_deg}° pieces {pieces}: worst tip {name} {worst_tip:.1}");
                    assert!(worst_tip < 8.0, "{extra_deg}° pieces {pieces}: {name} is {worst_tip:.1} % off: a misnamed extremity");
                }
            }
        }
    }
}

/// An upper arm hanging against the side, its forearm bent 70° forward: the
/// arm's isolines stop at the elbow, where it parts from the body, and the
/// elbow is placed on the forearm's line carried on, as far from the wrist
/// as from the shoulder. (Halfway along the straight line from the wrist to
/// the shoulder, it was 8 % of the height off, in front of the arm.)
#[test]
fn an_elbow_the_isolines_stop_short_of_lies_on_the_forearms_line() {
    let mut pose = Pose::rest();
    let index = |name: &str| joint_index(name).unwrap();
    pose.local[index("shoulder_l")] = Quat::from_rotation_z(-88f32.to_radians());
    pose.local[index("elbow_l")] = Quat::from_rotation_y(-70f32.to_radians());
    pose.local[index("shoulder_r")] = Quat::from_rotation_z(45f32.to_radians());
    let m = mannequin::build(&pose, 0.02);
    let result = extract(&m.mesh, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        result
            .skeleton
            .warnings
            .iter()
            .any(|w| w.contains("left elbow was placed by proportion")),
        "{:?}",
        result.skeleton.warnings
    );
    let e = errors(&m, &result, &|p| p, 1.0);
    let elbow = e.iter().find(|(n, _)| *n == "elbow_l").unwrap().1;
    println!("elbow_l {elbow:.2}");
    assert!(elbow < 3.5, "the left elbow is {elbow:.2} % of height off");
}

/// Legs pressed together from the thighs to the knees: the surface joins
/// them, so the head's isolines see two legs only below the knees. The legs
/// must still be followed up to the crotch (knees and hips in place), on one
/// closed surface and on separate pieces.
#[test]
fn legs_pressed_together_keep_their_knees_and_hips() {
    // The legs touch from the thighs to the knees (at 7° the contact is so
    // broad that the knee, inside it, is placed 6 % off; at 8° the feet merge too).
    let pose = Pose::legs_pressed_together(6.0);
    for pieces in [false, true] {
        let m = if pieces {
            mannequin::build_in_pieces(&pose, 0.015)
        } else {
            mannequin::build(&pose, 0.015)
        };
        let result = extract(&m.mesh, &Options::default())
            .unwrap_or_else(|e| panic!("pieces {pieces}: {e}"));
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, legs) = worst(&e, &["knee", "hip"]);
        println!("pieces {pieces}: worst leg joint {name} {legs:.2} %");
        assert!(
            legs < 3.0,
            "pieces {pieces}: {name} is {legs:.2} % of height off"
        );
    }
}

/// Two figures in one file: the first is rigged, and the skeleton says that
/// half the surface was left out rather than dropping it silently.
#[test]
fn a_second_figure_in_the_file_is_left_out_with_a_warning() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let mut both = m.mesh.clone();
    let base = both.positions.len() as u32;
    both.positions.extend(
        m.mesh
            .positions
            .iter()
            .map(|p| *p + Vec3::new(2.5, 0.0, 0.0)),
    );
    both.triangles
        .extend(m.mesh.triangles.iter().map(|t| t.map(|v| v + base)));
    let result = extract(&both, &Options::default()).expect("one figure is rigged");
    let e = errors(&m, &result, &|p| p, 1.0);
    let (_, limbs) = worst(&e, &LIMB);
    let (_, other) = {
        let shifted = |p: Vec3| p + Vec3::new(2.5, 0.0, 0.0);
        worst(&errors(&m, &result, &shifted, 1.0), &LIMB)
    };
    assert!(
        limbs < 3.0 || other < 3.0,
        "one of the two figures is rigged"
    );
    assert!(
        result
            .skeleton
            .warnings
            .iter()
            .any(|w| w.contains("50 % of the surface is not connected")),
        "{:?}",
        result.skeleton.warnings
    );
    // One figure alone has no such warning.
    let alone = extract(&m.mesh, &Options::default()).unwrap();
    assert!(alone
        .skeleton
        .warnings
        .iter()
        .all(|w| !w.contains("not connected")));
}
