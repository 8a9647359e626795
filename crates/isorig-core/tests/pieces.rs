//! Figures made of separate pieces (closed or not, overlapping), and a second
//! figure in the same file: a skeleton for the figure, moving with it.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{errors, extract, transformed, worst, LIMB};
use glam::{Mat3, Quat, Vec3};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::skeleton::JOINT_NAMES;
use isorig_core::{Error, Options, Refusal, TriMesh};

#[test]
fn a_figure_in_pieces_moves_with_a_rigid_motion_too() {
    let m = mannequin::build_in_pieces(&Pose::named(PoseName::Sitting), 0.02);
    let reference = extract(&m.mesh, &Options::default()).unwrap();
    let rotation = Mat3::from_quat(Quat::from_rotation_y(2.0) * Quat::from_rotation_x(-0.4));
    let (scale, offset) = (10.0, Vec3::new(-3.0, 8.0, 1.0));
    let transform = |p: Vec3| rotation * p * scale + offset;
    let moved = transformed(&m.mesh, &transform);
    let result = extract(&moved, &Options::default()).unwrap();
    for name in JOINT_NAMES {
        let expected = transform(reference.skeleton.joint(name).unwrap());
        let drift =
            expected.distance(result.skeleton.joint(name).unwrap()) / (m.height * scale) * 100.0;
        assert!(drift < 1.0, "{name} moved by {drift:.2} % of height");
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

/// `mesh` with copies of `other` added, each moved by one of `offsets`.
fn with_copies(mesh: &TriMesh, other: &TriMesh, offsets: &[Vec3]) -> TriMesh {
    let mut out = mesh.clone();
    for offset in offsets {
        let base = out.positions.len() as u32;
        out.positions
            .extend(other.positions.iter().map(|p| *p + *offset));
        out.triangles
            .extend(other.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    out
}

/// Two or three figures side by side in one file are refused: rigging one
/// would leave the others out, and which is meant is the user's to say.
#[test]
fn separate_figures_of_similar_size_are_refused() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let other = mannequin::build(&Pose::named(PoseName::T), 0.02);
    let seated = mannequin::build(&Pose::named(PoseName::Sitting), 0.02);
    let step = Vec3::new(2.5, 0.0, 0.0);
    for (offsets, count) in [(vec![step], 2), (vec![step, -step], 3)] {
        let mesh = with_copies(&m.mesh, &other.mesh, &offsets);
        let error = extract(&mesh, &Options::default()).unwrap_err();
        assert_eq!(
            error.to_string(),
            format!("the file holds {count} separate figures of similar size; rig one at a time")
        );
    }
    // Seated beside one in the T pose, the smallest of the poses beside the
    // largest.
    let mesh = with_copies(&other.mesh, &seated.mesh, &[Vec3::new(-2.5, 0.0, 0.0)]);
    assert!(matches!(
        extract(&mesh, &Options::default()),
        Err(Error::NotHuman(Refusal::SeparateFigures(2)))
    ));
    // Side by side in depth, nearer: boxes apart still.
    let mesh = with_copies(&m.mesh, &m.mesh, &[Vec3::new(0.0, 0.0, 1.0)]);
    assert!(matches!(
        extract(&mesh, &Options::default()),
        Err(Error::NotHuman(Refusal::SeparateFigures(2)))
    ));
}

/// A figure with props lying apart, or a much smaller figure beside it, is
/// rigged: only figures of similar size are refused.
#[test]
fn a_figure_with_small_things_apart_is_rigged() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let alone = extract(&m.mesh, &Options::default()).unwrap();
    let cube = |size: f32| {
        let mut c = TriMesh::default();
        for k in 0..8 {
            let bit = |b: u32| if k & (1 << b) == 0 { 0.0 } else { size };
            c.positions.push(Vec3::new(bit(0), bit(1), bit(2)));
        }
        for [a, b, c2, d] in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            c.triangles.push([a, b, c2]);
            c.triangles.push([a, c2, d]);
        }
        c
    };
    let props = with_copies(
        &with_copies(&m.mesh, &cube(0.3), &[Vec3::new(1.2, 0.0, 0.0)]),
        &cube(0.1),
        &[Vec3::new(-1.0, 0.0, 0.5)],
    );
    let result = extract(&props, &Options::default()).expect("props apart are rigged");
    for name in JOINT_NAMES {
        let moved = alone
            .skeleton
            .joint(name)
            .unwrap()
            .distance(result.skeleton.joint(name).unwrap());
        assert!(moved < 0.01 * m.height, "{name} moved by {moved}");
    }
    // A figure a third as tall (a ninth of the area) beside it.
    let small: TriMesh = TriMesh {
        positions: m.mesh.positions.iter().map(|p| *p / 3.0).collect(),
        triangles: m.mesh.triangles.clone(),
    };
    let both = with_copies(&m.mesh, &small, &[Vec3::new(1.5, 0.0, 0.0)]);
    let result = extract(&both, &Options::default()).expect("a small figure beside is not similar");
    let (name, limb) = worst(&errors(&m, &result, &|p| p, 1.0), &LIMB);
    assert!(limb < 3.0, "{name} is {limb:.2} % of height off");
}

/// The mannequin standing on a flat ground quad `side` times its height
/// across, `gap` below its lowest point (two triangles, facing up).
fn on_ground(m: &mannequin::Mannequin, side: f32, gap: f32) -> isorig_core::TriMesh {
    let mut mesh = m.mesh.clone();
    let (lo, hi) = mesh.bounds();
    let centre = (lo + hi) * 0.5;
    let half = 0.5 * side * m.height;
    let y = lo.y - gap;
    let base = mesh.positions.len() as u32;
    for (dx, dz) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        mesh.positions
            .push(Vec3::new(centre.x + dx * half, y, centre.z + dz * half));
    }
    mesh.triangles
        .extend([[0, 2, 1], [0, 3, 2]].map(|t| t.map(|v| v + base)));
    mesh
}

/// The ground outranks the figure by area; flat, it is not taken for the
/// main piece: the figure is rigged as if alone, and the ground left out with
/// a warning that says what it was.
#[test]
fn a_figure_on_a_large_ground_quad_is_rigged_and_the_ground_left_out() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let alone = extract(&m.mesh, &Options::default()).unwrap();
    for (side, gap) in [(6.0, 0.0), (6.0, 0.01), (20.0, 0.0)] {
        let mesh = on_ground(&m, side, gap);
        let result = extract(&mesh, &Options::default())
            .unwrap_or_else(|e| panic!("ground {side} x height, {gap} below: {e}"));
        for name in JOINT_NAMES {
            let moved = alone
                .skeleton
                .joint(name)
                .unwrap()
                .distance(result.skeleton.joint(name).unwrap());
            assert!(
                moved < 1e-4 * m.height,
                "on a ground {side} x height, {gap} below: {name} moved by {moved}"
            );
        }
        let warnings = &result.skeleton.warnings;
        assert!(
            warnings.iter().any(
                |w| w.contains("1 flat piece larger than the figure") && w.contains("left out")
            ),
            "{warnings:?}"
        );
        assert!(
            warnings.iter().all(|w| !w.contains("doubtful")),
            "{warnings:?}"
        );
    }
    // Rigged, the ground is exported with its own normal, facing up.
    let mesh = on_ground(&m, 6.0, 0.0);
    let positions: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let options = Options {
        skin: isorig_core::skin::SkinOptions {
            resolution: 48,
            ..Default::default()
        },
        ..Options::default()
    };
    let arrays = isorig_core::Input::Arrays {
        positions: &positions,
        indices: &indices,
    };
    let rigged = isorig_core::rig(arrays, &options).unwrap();
    let n = rigged.mesh.normals.len();
    assert!(rigged.mesh.normals[n - 4..].iter().all(|v| v.y > 0.999));
    // A flat piece smaller than the figure (a hair card, a badge) stays.
    let small = on_ground(&m, 0.2, 0.0);
    let result = extract(&small, &Options::default()).unwrap();
    assert!(result
        .skeleton
        .warnings
        .iter()
        .all(|w| !w.contains("flat piece")));
}

/// A tree of pieces that drops no bridge is the bridged surface again: the
/// search says so and does not rig it twice. The mannequin in pieces bent
/// over is tried on ten surfaces, one of them a tree that drops nothing.
#[test]
fn a_bridged_surface_is_rigged_once() {
    let m = mannequin::build_in_pieces(&Pose::named(PoseName::Bent), 0.02);
    let result = extract(&m.mesh, &Options::default());
    let attempts = match &result {
        Ok(extraction) => extraction.attempts.clone(),
        Err(e) => panic!("{e}"),
    };
    let same: Vec<&str> = attempts
        .iter()
        .filter_map(|a| a.outcome.strip_prefix("skipped: the same surface as "))
        .collect();
    assert!(!same.is_empty(), "{attempts:#?}");
    for earlier in same {
        assert!(
            attempts
                .iter()
                .any(|a| a.surface == earlier && !a.outcome.starts_with("skipped")),
            "{earlier} was not rigged: {attempts:#?}"
        );
    }
}

/// A sheet of `columns` by `rows` quads spanning `corner` to `corner + across + down`.
fn sheet(corner: Vec3, across: Vec3, down: Vec3, columns: u32, rows: u32) -> TriMesh {
    let mut s = TriMesh::default();
    for r in 0..=rows {
        for c in 0..=columns {
            s.positions.push(
                corner + across * (c as f32 / columns as f32) + down * (r as f32 / rows as f32),
            );
        }
    }
    let at = |r: u32, c: u32| r * (columns + 1) + c;
    for r in 0..rows {
        for c in 0..columns {
            s.triangles.push([at(r, c), at(r + 1, c), at(r + 1, c + 1)]);
            s.triangles.push([at(r, c), at(r + 1, c + 1), at(r, c + 1)]);
        }
    }
    s
}

/// A cape as game characters wear it: an open sheet of one layer, its top
/// sunk into the back between the shoulders, hanging to the knees. Its
/// corners are as far from the body's middle as a hand, but they lie on the
/// sheet's open edge, where no end of a body lies: the head, hands and feet
/// are still found where they are.
#[test]
fn a_cape_hanging_from_the_shoulders_is_not_taken_for_a_limb() {
    let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
    let joint = |name: &str| m.joints[common::j(name)];
    let (shoulder_l, shoulder_r) = (joint("shoulder_l"), joint("shoulder_r"));
    let (chest, knee) = (joint("chest"), joint("knee_l"));
    // The back: the body's rearmost point at the chest's height.
    let back = m
        .mesh
        .positions
        .iter()
        .filter(|p| (p.y - chest.y).abs() < 0.05 && p.x.abs() < 0.1)
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min);
    let width = (shoulder_l.x - shoulder_r.x).abs();
    let cape = sheet(
        Vec3::new(-0.5 * width, chest.y + 0.05, back + 0.02),
        Vec3::new(width, 0.0, 0.0),
        Vec3::new(0.0, knee.y - chest.y - 0.05, -0.12),
        12,
        24,
    );
    let caped = with_copies(&m.mesh, &cape, &[Vec3::ZERO]);
    let result = extract(&caped, &Options::default()).unwrap();
    let e = errors(&m, &result, &|p| p, 1.0);
    for end in ["head_top", "hand_tip", "toe_tip"] {
        let (name, off) = worst(&e, &[end]);
        assert!(off < 5.0, "with a cape, {name} is {off:.1} % of height off");
    }
    let (name, limb) = worst(&e, &LIMB);
    assert!(
        limb < 4.0,
        "with a cape, {name} is {limb:.2} % of height off"
    );
}

/// A figure whose feet are open at the toes (a hole where each toe tip
/// was, as a scan or a shoe can be): the rim of a hole is not a sheet's
/// edge, and the foot's end is still a candidate, whole or in pieces (in
/// pieces, with every border taken for a sheet's edge, a toe came out 11 %
/// of the height off and an ankle 13 %).
#[test]
fn feet_open_at_the_toes_are_still_found() {
    for pieces in [false, true] {
        let m = common::build(&Pose::named(PoseName::A), 0.02, pieces);
        let toes = [
            m.joints[common::j("toe_tip_l")],
            m.joints[common::j("toe_tip_r")],
        ];
        let mut mesh = m.mesh.clone();
        mesh.triangles.retain(|t| {
            !t.iter().any(|&v| {
                toes.iter()
                    .any(|q| mesh.positions[v as usize].distance(*q) < 0.04)
            })
        });
        let result = extract(&mesh, &Options::default()).unwrap();
        let e = errors(&m, &result, &|p| p, 1.0);
        let (name, off) = worst(&e, &["head_top", "hand_tip", "toe_tip"]);
        assert!(
            off < 5.0,
            "in pieces {pieces}: {name} is {off:.1} % of height off"
        );
        let (name, limb) = worst(&e, &LIMB);
        assert!(
            limb < 4.0,
            "in pieces {pieces}: {name} is {limb:.1} % of height off"
        );
    }
}
