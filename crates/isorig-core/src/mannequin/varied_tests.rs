//! Tests of the varied figures: their joints inside their bodies, their
//! proportions as drawn, their clothing in separate shells, the same seed
//! giving the same figure, the named poses clear of the body and on the
//! ground, and today's figure unchanged.

use super::shapes::{Body, Segment};
use super::*;
use crate::skeleton::JOINT_NAMES;
use crate::volume::tests::assert_closed;

const TIPS: [usize; 5] = [HEAD_TOP, HAND_TIP_L, HAND_TIP_R, TOE_TIP_L, TOE_TIP_R];

/// Three poses of figure `seed`, in turn through every named pose.
fn poses_of(seed: u64) -> [PoseName; 3] {
    let every = PoseName::EVERY;
    [0, 4, 8].map(|i| every[(seed as usize + i) % every.len()])
}

#[test]
fn varied_joints_lie_inside_their_bodies() {
    for seed in 0..16u64 {
        let f = Figure::from_seed(seed);
        for name in poses_of(seed) {
            let pose = f.pose(name).expect("a pose that clears the body");
            let field = f.field(&pose);
            for (j, p) in f.joints(&pose).iter().enumerate() {
                let v = field(*p);
                let what = format!("{seed} {:?} {name:?} {}", f.traits(), JOINT_NAMES[j]);
                if TIPS.contains(&j) {
                    assert!(v.abs() < 1e-3, "{what} off the surface by {v}");
                } else {
                    assert!(v < -0.01, "{what} not inside ({v})");
                }
            }
        }
    }
}

#[test]
fn the_head_is_the_drawn_share_of_the_height() {
    let mut shares = Vec::new();
    for seed in 0..40u64 {
        let f = Figure::from_seed(seed);
        let head = f.measured_head();
        assert!(
            (head - f.shape.head).abs() < 0.005,
            "{seed}: head {head}, drawn {}",
            f.shape.head
        );
        shares.push(head);
    }
    // The draws reach both ends of the range.
    assert!(shares.iter().any(|&h| h < 0.16), "{shares:?}");
    assert!(shares.iter().any(|&h| h > 0.45), "{shares:?}");
    // On the mesh: the rest figure is as tall as it says, its top the head top.
    let f = Figure::new(Figure::from_seed(3).shape, None, None, None, false);
    let m = f.build(&Pose::rest(), 0.02);
    let (lo, hi) = m.mesh.bounds();
    assert!(lo.y.abs() < 0.005, "{}", lo.y);
    assert!((hi.y - m.height).abs() < 0.01, "{} vs {}", hi.y, m.height);
    assert!((m.joints[HEAD_TOP].y - m.height).abs() < 1e-3);
}

#[test]
fn clothing_and_hair_are_separate_closed_shells() {
    let shape = Figure::from_seed(6).shape;
    let bare = Figure::new(shape, None, None, None, false);
    let skirt = Garment::Skirt {
        hem: 0.2,
        flare: 0.2,
    };
    let cases = [
        // body, skirt, two tails, a tail
        (
            Some(skirt),
            Some(Hair::TwinTails { length: 0.6 }),
            Some(0.5),
            5,
        ),
        // body, the coat's body and two sleeves, hair
        (
            Some(Garment::Coat { hem: 0.3 }),
            Some(Hair::Long { length: 0.5 }),
            None,
            5,
        ),
    ];
    for (garment, hair, tail, shells) in cases {
        let f = Figure::new(shape, garment, hair, tail, false);
        let pose = f.pose(PoseName::Sitting).unwrap();
        let m = f.build(&pose, 0.025);
        assert_closed(&m.mesh);
        assert_eq!(m.mesh.components().1, shells, "{:?}", f.traits());
        // Clothing is not a joint: the joints are the bare body's.
        assert_eq!(m.joints, bare.joints(&pose));
    }
    let pieces = Figure::new(shape, Some(skirt), None, None, true);
    let m = pieces.build(&Pose::named(PoseName::A), 0.025);
    assert_eq!(m.mesh.components().1, 19 + 1);
}

#[test]
fn a_seed_gives_one_figure() {
    let build = |seed| {
        let f = Figure::from_seed(seed);
        let pose = f.pose(PoseName::Stride).unwrap();
        f.build(&pose, 0.04)
    };
    let (a, b) = (build(4), build(4));
    assert!(a.mesh == b.mesh);
    assert_eq!(a.joints, b.joints);
    assert!(build(5).mesh != a.mesh);
}

#[test]
fn todays_figure_is_unchanged() {
    let adult = Figure::adult();
    assert_eq!(adult.traits(), ["adult", "longlegs"]);
    for name in PoseName::ALL {
        let pose = Pose::named(name);
        let cleared = adult.pose(name).unwrap();
        assert_eq!(cleared.local, pose.local, "{name:?}");
        let (m, today) = (adult.build(&pose, 0.04), build(&pose, 0.04));
        assert!(m.mesh == today.mesh, "{name:?}");
        assert_eq!(m.joints, today.joints);
        assert_eq!(m.height, today.height);
    }
}

/// The limb ends (forearms, hands, shins, feet) of varied figures, meshed,
/// keep clear of the segments they are not joined to in every named pose,
/// as today's figure's do (`limbs_do_not_touch_the_body`).
#[test]
fn named_poses_keep_the_limbs_clear_on_any_body() {
    use Segment as S;
    let chains = [
        [S::UpperArmL, S::ForearmL, S::HandL],
        [S::UpperArmR, S::ForearmR, S::HandR],
        [S::ThighL, S::ShinL, S::FootL],
        [S::ThighR, S::ShinR, S::FootR],
    ];
    for seed in 0..6u64 {
        let f = Figure::from_seed(seed);
        for name in PoseName::EVERY {
            let pose = f.pose(name).expect("a pose that clears the body");
            let r = &f.rest;
            let body = Body::posed(&pose, &r.joints, &r.parts, &[]);
            let segments = body.segments();
            for chain in chains {
                for (sa, pa) in segments.iter().filter(|(s, _)| chain[1..].contains(s)) {
                    let piece = Body::mesh(pa, 0.04);
                    for (sb, pb) in segments.iter().filter(|(s, _)| !chain.contains(s)) {
                        let gap = piece
                            .positions
                            .iter()
                            .map(|&p| Body::field_of(pb, p))
                            .fold(f32::INFINITY, f32::min);
                        assert!(gap > 0.005, "{seed} {name:?}: {sa:?} is {gap} from {sb:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn ground_poses_rest_on_the_ground() {
    for seed in 0..12u64 {
        let f = Figure::from_seed(seed);
        let h = f.height();
        let joints = |name| f.joints(&f.pose(name).unwrap());
        let what = format!("{seed} {:?}", f.traits());
        let j = joints(PoseName::Kneeling);
        for knee in [KNEE_L, KNEE_R] {
            assert!(
                j[knee].y < 0.08 * h,
                "{what}: kneeling knee at {}",
                j[knee].y
            );
        }
        let j = joints(PoseName::KneelingOne);
        assert!(
            j[KNEE_R].y < 0.08 * h,
            "{what}: the knee down at {}",
            j[KNEE_R].y
        );
        assert!(
            j[ANKLE_L].y < 0.08 * h,
            "{what}: the planted foot at {}",
            j[ANKLE_L].y
        );
        assert!(
            j[KNEE_L].y > j[HIP_L].y - 0.1 * h,
            "{what}: the raised thigh"
        );
        let j = joints(PoseName::SittingFloor);
        assert!(
            j[PELVIS].y < 0.15 * h,
            "{what}: seated pelvis at {}",
            j[PELVIS].y
        );
        // Lying: the trunk low (a heavy hip on its side is a quarter of the
        // height wide) and level.
        for name in [PoseName::LyingBack, PoseName::LyingSide] {
            let j = joints(name);
            for joint in [PELVIS, CHEST, NECK] {
                let y = j[joint].y;
                assert!(
                    y < 0.25 * h,
                    "{what} {name:?}: {} at {y}",
                    JOINT_NAMES[joint]
                );
            }
            let tilt = (j[PELVIS].y - j[NECK].y).abs();
            assert!(tilt < 0.1 * h, "{what} {name:?}: the trunk tilted {tilt}");
        }
    }
}
