//! Limbs that touch the body or each other: hands on the hips, hands on the
//! thighs, legs pressed together, on whole figures, in pieces and on inputs
//! too large to be tried as they are.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

mod common;

use common::{build, errors, extract, transformed, worst, LIMB, ROOTS};
use glam::{Mat3, Quat, Vec3};
use isorig_core::mannequin::{self, Mannequin, Pose};
use isorig_core::Error;
use isorig_core::Options;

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
        let moved = transformed(&m.mesh, &transform);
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
            // the cut took a little more than the hand, so the wrist goes on
            // past the cut; a wrist left at the cut is 2.31 off.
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
/// from the hip; the plain tree (and the proxy) leaves the arm joined to the
/// body, and the figure would be refused.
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
        let m = build(&Pose::hands_on_hips(true), 0.02, pieces);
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
    let debug = result.debug.as_ref().unwrap();
    assert!(debug.surface.contains("taken off"), "{}", debug.surface);
    // The extraction lists the attempts: the opened proxy rigged last, the
    // surfaces before it refused.
    let attempts = &result.attempts;
    let last = attempts.last().expect("the attempts are listed");
    assert_eq!(last.surface, "OpenedProxy", "{attempts:#?}");
    assert!(last.outcome.starts_with("rigged"), "{attempts:#?}");
    assert!(
        attempts.len() > 1
            && attempts
                .iter()
                .rev()
                .skip(1)
                .all(|a| !a.outcome.starts_with("rigged")),
        "{attempts:#?}"
    );
    let e = errors(&m, &result, &|p| p, 1.0);
    let (name, limb) = worst(&e, &LIMB);
    let (root_name, root) = worst(&e, &ROOTS);
    println!("worst limb joint {name} {limb:.2}, worst root {root_name} {root:.2}");
    assert!(limb < 3.0, "{name} is {limb:.2} % of height off");
    // Shoulders of arms hanging by the body go at the armpits, low: 4.8 %
    // here, 4.2-4.4 % on the plain proxy with the arms 2° higher.
    assert!(root < 5.5, "{root_name} is {root:.2} % of height off");
}

/// Arms hanging down with the hands against the thighs: the contact can make a
/// hand look like part of the leg. The tool may refuse such a body, but it must
/// never name a hand as the head or swap limbs. (At 48°, in pieces, a hand
/// can pass for the head, 60 % of the height off; a trunk far too short for
/// the legs is refused for that reason.)
#[test]
fn hands_resting_on_the_thighs_are_rigged_right_or_refused() {
    for extra_deg in [30.0f32, 38.0, 44.0, 48.0] {
        let pose = Pose::arms_lowered(extra_deg);
        for pieces in [false, true] {
            let m = build(&pose, 0.02, pieces);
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
        let m = build(&pose, 0.015, pieces);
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
