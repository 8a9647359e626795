//! The head, hands and feet as a person marks them (`Options::ends`): the
//! skeleton follows the marks, and marks that cannot be a figure's ends are
//! refused in words.

mod common;

use common::{errors, extract, j, LIMB};
use glam::DVec3;
use isorig_core::mannequin::{Figure, Mannequin, Pose, PoseName};
use isorig_core::{Error, GivenEnds, Options};

const TIPS: [&str; 5] = [
    "head_top",
    "hand_tip_l",
    "hand_tip_r",
    "toe_tip_l",
    "toe_tip_r",
];

/// Marks at the figure's true tips, given hand and foot in the order a
/// person might click them: right before left.
fn marks_at(joints: &[glam::Vec3; 22]) -> GivenEnds {
    let at = |name: &str| joints[j(name)].as_dvec3();
    GivenEnds {
        head: at("head_top"),
        hands: [at("hand_tip_r"), at("hand_tip_l")],
        feet: [at("toe_tip_l"), at("toe_tip_r")],
    }
}

/// A cartoon figure in a long coat (the varied bench's 25th), in its A
/// pose, meshed with cells of `cell` m.
fn coat(cell: f32) -> Mannequin {
    let figure = Figure::from_seed(25);
    let Some(pose) = figure.pose(PoseName::A) else {
        panic!("the A pose of the coat figure does not clear its body");
    };
    figure.build(&pose, cell)
}

#[test]
fn marks_name_the_ends_of_a_figure_the_search_misnames() {
    // The coat figure: the search alone took its right hand for its head
    // and its head for that hand.
    let m = coat(0.02);
    let options = Options {
        ends: Some(marks_at(&m.joints)),
        ..Options::default()
    };
    let result = extract(&m.mesh, &options).expect("the marked figure rigs");
    let errors = errors(&m, &result, &|p| p, 1.0);
    for tip in TIPS {
        let e = errors[j(tip)].1;
        assert!(e < 5.0, "{tip} {e:.1} % of the height from its mark");
    }
    let limb: Vec<f32> = errors
        .iter()
        .filter(|(name, _)| LIMB.iter().any(|l| name.starts_with(l)))
        .map(|e| e.1)
        .collect();
    let mean = limb.iter().sum::<f32>() / limb.len() as f32;
    assert!(mean < 5.0, "limb joints {mean:.1} % off on average");
}

#[test]
fn marks_on_one_point_or_apart_from_the_mesh_are_refused_in_words() {
    let m = coat(0.03);
    let mut ends = marks_at(&m.joints);
    ends.hands[1] = ends.hands[0];
    let options = Options {
        ends: Some(ends),
        ..Options::default()
    };
    let Err(Error::NotHuman(why)) = extract(&m.mesh, &options) else {
        panic!("two marks on one hand were taken");
    };
    assert!(why.to_string().contains("mark each tip once"), "{why}");
    let nowhere = Options {
        ends: Some(GivenEnds {
            head: DVec3::splat(f64::NAN),
            ..marks_at(&m.joints)
        }),
        ..Options::default()
    };
    let Err(Error::BadOption(why)) = extract(&m.mesh, &nowhere) else {
        panic!("a mark that is not a number was taken");
    };
    assert!(why.contains("finite"), "{why}");
}

#[test]
fn marks_on_hands_resting_on_the_hips_find_the_wrists() {
    // Both hands on the hips close two loops through the body; the search
    // cuts them open when the figure shows too few limbs, and the marks must
    // not keep it from doing so. The fingers are sunk in the hips: a person
    // clicks the hand where it shows, by the wrist.
    let m = common::build(&Pose::hands_on_hips(true), 0.02, false);
    let at = |name: &str| m.joints[j(name)].as_dvec3();
    let options = Options {
        ends: Some(GivenEnds {
            head: at("head_top"),
            hands: [at("wrist_l"), at("wrist_r")],
            feet: [at("toe_tip_l"), at("toe_tip_r")],
        }),
        ..Options::default()
    };
    let result = extract(&m.mesh, &options).expect("the marked figure rigs");
    let errors = errors(&m, &result, &|p| p, 1.0);
    for joint in ["wrist_l", "wrist_r", "elbow_l", "elbow_r"] {
        let e = errors[j(joint)].1;
        assert!(e < 5.0, "{joint} {e:.1} % of the height off");
    }
}

#[test]
fn marks_on_a_figure_whose_arms_differ_rig_it_doubted() {
    // The T pose with its left arm squashed to 0.3 of its length towards the
    // shoulder: the two arms differ past anything a search for the ends
    // would take (it refuses such a figure as misnamed ends), but marked,
    // the ends are known, so the figure is rigged and told doubtful.
    let m = common::t_pose();
    let shoulder = m.joints[j("shoulder_l")].x;
    let outward = (m.joints[j("hand_tip_l")].x - shoulder).signum();
    let squash = |p: glam::Vec3| {
        let out = (p.x - shoulder) * outward;
        if out > 0.0 {
            glam::Vec3::new(shoulder + 0.3 * (p.x - shoulder), p.y, p.z)
        } else {
            p
        }
    };
    let mesh = common::transformed(&m.mesh, &squash);
    let mut joints = m.joints;
    for joint in ["elbow_l", "wrist_l", "hand_tip_l"] {
        joints[j(joint)] = squash(joints[j(joint)]);
    }
    let options = Options {
        ends: Some(marks_at(&joints)),
        ..Options::default()
    };
    let result = extract(&mesh, &options).expect("the marked figure rigs");
    let skeleton = &result.skeleton;
    for tip in ["hand_tip_l", "hand_tip_r"] {
        let found = skeleton.joint(tip).expect("every joint is present");
        let off = found.distance(joints[j(tip)]) / m.height;
        assert!(
            off < 0.05,
            "{tip} {:.1} % of the height from its mark",
            100.0 * off
        );
    }
    assert!(
        skeleton.confidence.skeleton < 0.5,
        "trusted at {:.2}",
        skeleton.confidence.skeleton
    );
    let told = |words: &str| skeleton.warnings.iter().any(|w| w.contains(words));
    assert!(told("arms differ"), "{:?}", skeleton.warnings);
    assert!(told("rigged as marked, though"), "{:?}", skeleton.warnings);
}
