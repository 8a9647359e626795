//! A figure that is not closed: small holes are filled, a wide opening is
//! rigged on the open surface itself.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{errors, extract, worst, LIMB};
use glam::Vec3;
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::Options;
use isorig_core::TriMesh;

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
