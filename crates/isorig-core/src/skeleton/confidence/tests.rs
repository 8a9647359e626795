//! The confidence model on exact, wrong and extracted skeletons (no bench files).

use super::*;
use crate::mannequin::{self, Pose, PoseName};

/// The mannequin's exact joints (the mesh, at the coarsest cell, is not used).
fn exact(pose: PoseName) -> [Vec3; 22] {
    mannequin::build(&Pose::named(pose), 0.2).joints
}

fn at(joints: &[Vec3; 22], name: &str) -> Vec3 {
    joints[joint_index(name).unwrap()]
}

fn set(joints: &mut [Vec3; 22], name: &str, p: Vec3) {
    joints[joint_index(name).unwrap()] = p;
}

fn assess_joints(joints: [Vec3; 22]) -> Assessment {
    assess(&Evidence::of_joints(joints))
}

fn in_unit_range(c: &Confidence) -> bool {
    (0.0..=1.0).contains(&c.skeleton) && c.joints.iter().all(|j| (0.0..=1.0).contains(j))
}

#[test]
fn a_bodys_exact_joints_raise_no_doubt_in_any_pose() {
    for pose in PoseName::ALL {
        let a = assess_joints(exact(pose));
        assert!(in_unit_range(&a.confidence), "{pose:?}: {a:?}");
        assert_eq!(a.confidence.skeleton, 1.0, "{pose:?}: {:?}", a.doubts);
        assert_eq!(a.warning(), None);
        // Joints are as sure as the way they are placed.
        let spine = joint_index("spine").unwrap();
        let knee = joint_index("knee_l").unwrap();
        assert_eq!(a.confidence.joints[spine], TRUNK_PROPORTION);
        assert_eq!(a.confidence.joints[knee], SURFACE_MARKED);
    }
}

#[test]
fn confidence_stays_in_0_1_however_wrong_the_joints() {
    let base = exact(PoseName::Stride);
    // Joints thrown about by a fixed pseudo-random walk, up to twice the
    // body's size, one joint at a time and all at once.
    let mut state = 12345u32;
    let mut random = || {
        state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    };
    for round in 0..200 {
        let mut joints = base;
        for (i, p) in joints.iter_mut().enumerate() {
            if round < 22 && i != round {
                continue;
            }
            *p += 3.6 * Vec3::new(random(), random(), random());
        }
        let a = assess_joints(joints);
        assert!(in_unit_range(&a.confidence), "round {round}: {a:?}");
    }
    // All joints in one place, or not numbers: no confidence at all.
    let a = assess_joints([Vec3::ONE; 22]);
    assert_eq!(a.confidence.skeleton, 0.0);
    let warning = a.warning().unwrap();
    assert!(
        warning.starts_with(
            "the skeleton is doubtful (confidence 0.00): some of its bones have no length; check"
        ),
        "{warning}"
    );
    let mut lost = base;
    set(&mut lost, "knee_r", Vec3::NAN);
    let a = assess_joints(lost);
    assert_eq!(a.confidence.skeleton, 0.0);
    assert!(a.confidence.joints.iter().all(|c| *c == 0.0));
    assert!(a.warning().is_some());
}

#[test]
fn a_head_taken_for_a_hand_is_doubted() {
    // The cartoon boy with a big head: the right "arm" runs up from the
    // shoulder into the head, and the "head" is the right hand.
    let mut joints = exact(PoseName::T);
    let truth = joints;
    for (a, b) in [
        ("head_top", "hand_tip_r"),
        ("head", "wrist_r"),
        ("neck", "elbow_r"),
    ] {
        set(&mut joints, a, at(&truth, b));
        set(&mut joints, b, at(&truth, a));
    }
    // The neck is now at the right elbow: the trunk leans towards it,
    // off the line between the hips and the shoulders (43°), and the
    // right arm, from the shoulder to the head, is 45 % longer.
    let a = assess_joints(joints);
    assert!(a.confidence.skeleton < DOUBTFUL, "{a:?}");
    assert!(a.confidence.joints.iter().all(|c| *c < DOUBTFUL));
    assert_eq!(a.doubts[0].cue, Cue::RootsOffTrunk);
    let warning = a.warning().expect("a doubtful skeleton says so");
    assert!(
        warning.starts_with("the skeleton is doubtful (confidence 0.2"),
        "{warning}"
    );
    assert!(
        warning.ends_with("check the head, the shoulders and hips and the arms (the head, hands and feet may have been taken for one another)"),
        "{warning}"
    );
    // Where a person marked the head, hands and feet, the doubt is the
    // same but does not blame their naming.
    let marked = Assessment {
        roles_marked: true,
        ..a
    };
    let warning = marked.warning().expect("a doubtful skeleton says so");
    assert!(
        warning.ends_with("check the head, the shoulders and hips and the arms"),
        "{warning}"
    );
}

#[test]
fn a_hand_taken_for_a_foot_is_doubted() {
    // The left "foot" goes straight on from the shin, as a hand goes on
    // from its forearm.
    let mut joints = exact(PoseName::A);
    let (knee, ankle) = (at(&joints, "knee_l"), at(&joints, "ankle_l"));
    let foot = at(&joints, "toe_tip_l").distance(ankle);
    set(
        &mut joints,
        "toe_tip_l",
        ankle + (ankle - knee).normalize() * foot,
    );
    let a = assess_joints(joints);
    assert!(a.confidence.skeleton < DOUBTFUL, "{a:?}");
    assert_eq!(a.doubts[0].cue, Cue::Ankle(Side::Left));
    let warning = a.warning().unwrap();
    assert!(
        warning.contains("the left foot runs on in line with its shin (180°"),
        "{warning}"
    );
    assert!(warning.ends_with("check the left leg"), "{warning}");
}

#[test]
fn limbs_of_unlike_length_or_on_the_wrong_sides_are_doubted() {
    // The right arm (and hand) three times the left: a hand found far
    // along a sleeve or a weapon.
    let mut long = exact(PoseName::T);
    let shoulder = at(&long, "shoulder_r");
    for name in ["elbow_r", "wrist_r", "hand_tip_r"] {
        let p = at(&long, name);
        set(&mut long, name, shoulder + 3.0 * (p - shoulder));
    }
    let a = assess_joints(long);
    assert!(a.confidence.skeleton < 0.05, "{a:?}");
    assert_eq!(a.doubts[0].cue, Cue::ArmsDiffer);
    assert!(a
        .warning()
        .unwrap()
        .contains("the two arms differ in length by 67 %"));
    // Twice as long is past the range right skeletons reach (0.42) by
    // less than a tolerance: less sure, not yet doubtful.
    let mut twice = exact(PoseName::T);
    for name in ["elbow_r", "wrist_r", "hand_tip_r"] {
        let p = at(&twice, name);
        set(&mut twice, name, shoulder + 2.0 * (p - shoulder));
    }
    let c = assess_joints(twice).confidence.skeleton;
    assert!(c > DOUBTFUL && c < 0.9, "{c}");
    // The arms' names crossed over: the shoulders face the other way from the hips.
    let mut crossed = exact(PoseName::Stride);
    let truth = crossed;
    for part in ["shoulder", "elbow", "wrist", "hand_tip"] {
        let (l, r) = (format!("{part}_l"), format!("{part}_r"));
        set(&mut crossed, &l, at(&truth, &r));
        set(&mut crossed, &r, at(&truth, &l));
    }
    let a = assess_joints(crossed);
    assert!(a.confidence.skeleton < 0.01, "{a:?}");
    assert!(a.warning().unwrap().contains("the shoulders are turned 1"));
}

#[test]
fn arms_of_unlike_girth_are_doubted() {
    let mut evidence = Evidence::of_joints(exact(PoseName::T));
    evidence.girths = [0.3, 0.31, 0.5, 0.52];
    assert_eq!(assess(&evidence).confidence.skeleton, 1.0);
    // A head taken for a hand is far wider than the other hand's arm.
    evidence.girths = [0.3, 0.65, 0.5, 0.52];
    let a = assess(&evidence);
    assert!(a.confidence.skeleton < DOUBTFUL, "{a:?}");
    assert!(a
        .warning()
        .unwrap()
        .contains("the two arms differ in girth by 54 %"));
}

#[test]
fn a_head_thinner_than_a_limb_is_doubted() {
    let mut evidence = Evidence::of_joints(exact(PoseName::T));
    // An adult's: arms 0.25 m round at the middle of their sections, legs
    // 0.37 (thigh to ankle), the head 0.57 (the bench's adults: 1.23-3.5
    // times the thickest limb).
    evidence.girths = [0.25, 0.26, 0.36, 0.37];
    evidence.head_girth = 0.57;
    assert_eq!(assess(&evidence).confidence.skeleton, 1.0);
    // A foot taken for the head: a chibi knight seated, upside down, gave 0.35.
    evidence.head_girth = 0.13;
    let a = assess(&evidence);
    assert!(a.confidence.skeleton < 0.01, "{a:?}");
    let warning = a.warning().unwrap();
    assert!(
        warning.contains("the head is 35 % as thick as the thickest limb"),
        "{warning}"
    );
}

#[test]
fn a_joint_placed_by_proportion_alone_is_doubted_in_a_sound_skeleton() {
    let mut evidence = Evidence::of_joints(exact(PoseName::Bent));
    let elbow = joint_index("elbow_l").unwrap();
    evidence.by_proportion[elbow] = true;
    let a = assess(&evidence);
    assert_eq!(a.confidence.skeleton, 1.0);
    assert!(a.confidence.joints[elbow] < DOUBTFUL);
    let wrist = joint_index("wrist_l").unwrap();
    assert_eq!(a.confidence.joints[wrist], SURFACE_MARKED);
    // The joint's own warning says it ("placed by proportion"); the
    // skeleton is not doubtful.
    assert_eq!(a.warning(), None);
}

#[test]
fn a_clean_mannequin_is_trusted_and_its_file_says_so() {
    let m = mannequin::build(&Pose::named(PoseName::T), 0.02);
    let positions: Vec<f32> = m.mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
    let arrays = crate::Input::Arrays {
        positions: &positions,
        indices: &indices,
    };
    let result = crate::extract(arrays, &crate::Options::default()).unwrap();
    let skeleton = &result.skeleton;
    assert!(
        skeleton.confidence.skeleton > 0.9,
        "{:?}",
        skeleton.confidence
    );
    assert!(
        skeleton
            .confidence
            .joints
            .iter()
            .all(|c| *c > 0.8 && *c <= 1.0),
        "{:?}",
        skeleton.confidence
    );
    assert!(
        skeleton.warnings.iter().all(|w| !w.contains("doubtful")),
        "{:?}",
        skeleton.warnings
    );
    let file: serde_json::Value = serde_json::from_str(&skeleton.to_json()).unwrap();
    assert_eq!(file["version"], 2);
    let confidence = &file["confidence"];
    assert!(confidence["skeleton"].as_f64().is_some_and(|c| c > 0.9));
    let joints = confidence["joints"].as_object().unwrap();
    assert_eq!(joints.len(), 22);
    for name in JOINT_NAMES {
        let c = joints[name].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&c), "{name}: {c}");
    }
}

#[test]
fn a_chibis_trunk_joints_are_doubted_and_said_to_be_and_its_limbs_are_not() {
    use crate::mannequin::{Figure, Proportions};
    let chibi = Figure::new(
        Proportions {
            head: 0.4,
            legs: 0.3,
            arms: 0.3,
            ..Proportions::ADULT
        },
        None,
        None,
        None,
        false,
    );
    let joints = chibi.rest_joints();
    let a = assess_joints(joints);
    let of = |name: &str| a.confidence.joints[joint_index(name).unwrap()];
    for name in TRUNK_JOINTS {
        assert!(of(name) < DOUBTFUL, "{name}: {}", of(name));
    }
    for name in ["elbow_l", "wrist_r", "knee_l", "ankle_r", "hand_tip_l"] {
        assert_eq!(of(name), a.confidence.skeleton * SURFACE_MARKED, "{name}");
    }
    // The skeleton itself is not doubtful, but it says its trunk is.
    assert!(a.confidence.skeleton >= DOUBTFUL, "{:?}", a.doubts);
    let warning = a.warning().expect("a doubtful trunk says so");
    assert!(
        warning.starts_with("the trunk's joints are doubtful"),
        "{warning}"
    );
    // An adult's trunk keeps its confidence, and says nothing.
    let adult = assess_joints(Figure::adult().rest_joints());
    let pelvis = joint_index("pelvis").unwrap();
    assert_eq!(
        adult.confidence.joints[pelvis],
        adult.confidence.skeleton * TRUNK_PROPORTION
    );
    assert_eq!(adult.warning(), None);
}

#[test]
fn limbs_far_longer_than_a_humans_for_the_legs_doubt_their_joints_not_their_ends() {
    use crate::mannequin::{Figure, Proportions};
    let figure = |arms: f32| {
        let joints = Figure::new(
            Proportions {
                head: 0.3,
                legs: 0.3,
                arms,
                ..Proportions::ADULT
            },
            None,
            None,
            None,
            false,
        )
        .rest_joints();
        (arms_to_legs(&joints), assess_joints(joints))
    };
    let (ratio, long) = figure(0.5);
    assert!(ratio > 1.3, "arms over legs {ratio}");
    // The figure itself is sound: the doubt is its limb joints' own.
    assert!(
        long.confidence.skeleton > 0.9,
        "{}",
        long.confidence.skeleton
    );
    let of = |a: &Assessment, name: &str| a.confidence.joints[joint_index(name).unwrap()];
    for name in LIMB_JOINTS {
        assert!(of(&long, name) < DOUBTFUL, "{name}: {}", of(&long, name));
    }
    // The ends are the roles' (not placed by the limb rules) and keep theirs.
    for name in ["hand_tip_l", "toe_tip_r"] {
        assert_eq!(of(&long, name), long.confidence.skeleton * SURFACE_MARKED);
    }
    // Less far out, less doubt.
    let (nearer_ratio, nearer) = figure(0.4);
    assert!(nearer_ratio < ratio);
    assert!(of(&nearer, "knee_l") > of(&long, "knee_l"));
    // An adult's limb joints keep the surface's share.
    let adult = assess_joints(Figure::adult().rest_joints());
    assert_eq!(
        of(&adult, "elbow_l"),
        adult.confidence.skeleton * SURFACE_MARKED
    );
}

#[test]
fn a_figure_found_only_on_stub_limbs_is_doubtful_and_says_why() {
    let sure = assess_joints(exact(PoseName::Stride));
    assert_eq!(sure.confidence.skeleton, 1.0);
    let stubs = sure.clone().with_stub_limbs();
    assert!(
        stubs.confidence.skeleton < DOUBTFUL,
        "{:?}",
        stubs.confidence
    );
    let knee = joint_index("knee_l").unwrap();
    assert!(stubs.confidence.joints[knee] < DOUBTFUL);
    let warning = stubs.warning().expect("a doubtful skeleton says so");
    assert!(
        warning.contains("its hands or feet barely stick out of the body"),
        "{warning}"
    );
    assert!(
        warning.ends_with("(the head, hands and feet may have been taken for one another)"),
        "{warning}"
    );
}

#[test]
fn a_figure_whose_cues_of_which_way_it_faces_disagree_doubts_its_sides() {
    let joints = exact(PoseName::T);
    let sure = assess_joints(joints);
    for (doubt, reason) in [
        (
            SidesDoubt::FeetDisagree,
            "read from their tips and from their toes",
        ),
        (
            SidesDoubt::FaceAgainstFeet,
            "its face (the small pieces on its head) and its feet point opposite ways",
        ),
    ] {
        let mut evidence = Evidence::of_joints(joints);
        evidence.sides_doubt = doubt;
        let unsure = assess(&evidence);
        assert!(
            unsure.confidence.skeleton < DOUBTFUL,
            "{:?}",
            unsure.confidence
        );
        // A swap moves every joint of a side; the trunk's stay where they are.
        for name in ["elbow_l", "knee_r", "hand_tip_l", "shoulder_r"] {
            let i = joint_index(name).unwrap();
            assert!(unsure.confidence.joints[i] < DOUBTFUL, "{name}");
        }
        for name in ["pelvis", "neck", "head_top"] {
            let i = joint_index(name).unwrap();
            assert_eq!(
                unsure.confidence.joints[i], sure.confidence.joints[i],
                "{name}"
            );
        }
        let warning = unsure.warning().expect("a doubtful skeleton says so");
        assert!(warning.contains(reason), "{warning}");
        assert!(
            warning.contains("its left and right may be swapped"),
            "{warning}"
        );
        assert!(warning.contains("Swap left and right"), "{warning}");
        // Nothing says the ends were taken for one another.
        assert!(!warning.contains("taken for one another"), "{warning}");
    }
}
