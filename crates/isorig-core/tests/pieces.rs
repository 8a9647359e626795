//! Figures made of separate pieces (closed or not, overlapping), and a second
//! figure in the same file: a skeleton for the figure, moving with it.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{errors, extract, transformed, worst, LIMB};
use glam::{Mat3, Quat, Vec3};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::skeleton::JOINT_NAMES;
use isorig_core::Options;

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
