//! Shapes that are not a human figure are refused, and the refusal says what
//! was seen (loops through the shape, pieces lying apart).

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::extract;
use glam::Vec3;
use isorig_core::{Error, TriMesh};
use isorig_core::{Input, Options};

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

/// Forty balls a few centimetres apart, as an OBJ file: links between pieces
/// lying apart would string them into a tree whose ends pass for limbs, and
/// rig the balls as a human; nothing touches, and the refusal says so.
#[test]
fn pieces_lying_apart_are_not_a_figure() {
    let obj = balls_apart_obj();
    match isorig_core::extract(Input::Obj(obj.as_bytes()), &Options::default()) {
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
/// 29 from pole to pole, written with 5 decimals (as in the file the case
/// comes from).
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
