//! The pipeline on the procedural mannequin in many poses, rotated, moved,
//! scaled and at several resolutions, scored against its exact joints
//! (errors in % of its height).

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{errors, extract, j, transformed, worst, LIMB, ROOTS};
use glam::{Mat3, Quat, Vec3};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::skeleton::JOINT_NAMES;
use isorig_core::Options;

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
    let moved = transformed(&m.mesh, &transform);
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

/// An upper arm hanging against the side, its forearm bent 70° forward: the
/// arm's isolines stop at the elbow, where it parts from the body, and the
/// elbow is placed on the forearm's line carried on, as far from the wrist
/// as from the shoulder. (Halfway along the straight line from the wrist to
/// the shoulder, it would be 8 % of the height off, in front of the arm.)
#[test]
fn an_elbow_the_isolines_stop_short_of_lies_on_the_forearms_line() {
    let mut pose = Pose::rest();
    pose.local[j("shoulder_l")] = Quat::from_rotation_z(-88f32.to_radians());
    pose.local[j("elbow_l")] = Quat::from_rotation_y(-70f32.to_radians());
    pose.local[j("shoulder_r")] = Quat::from_rotation_z(45f32.to_radians());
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

/// `cargo test --release -p isorig-core --test poses report -- --ignored --nocapture` prints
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
