//! The roles on figures with known ends: the procedural mannequin in every
//! pose, the same body with a head half its height (with ears and a hair
//! tuft), and shapes that are no figure at all.

use crate::error::Error;
use crate::features::{self, FeatureFields};
use crate::geodesic::{Geodesic, GeodesicSolver};
use crate::limbs::rules::RoleRule;
use crate::mannequin::{self, Pose, PoseName};
use crate::skeleton::joint_index;
use crate::volume::mesh_implicit;
use crate::{Input, Options, TriMesh};
use glam::Vec3;

/// The true tips: head top, hand tips (left, right), toe tips (left, right).
struct Tips {
    head: Vec3,
    hands: [Vec3; 2],
    feet: [Vec3; 2],
    height: f32,
}

impl Tips {
    fn of(joints: &[Vec3; 22], height: f32) -> Tips {
        let j = |name: &str| joints[joint_index(name).unwrap_or(0)];
        Tips {
            head: j("head_top"),
            hands: [j("hand_tip_l"), j("hand_tip_r")],
            feet: [j("toe_tip_l"), j("toe_tip_r")],
            height,
        }
    }
}

/// Every role within 15 % of the height of its true tip (the bench's role
/// error), the hands and the feet in either order, and each hand paired
/// with the foot of its side.
fn assert_roles(mesh: &TriMesh, f: &FeatureFields, tips: &Tips, what: &str) {
    let at = |v: u32| mesh.positions[v as usize];
    let e = f.extremities;
    let near = |p: Vec3, q: Vec3| p.distance(q) < 0.15 * tips.height;
    assert!(
        near(at(e.head), tips.head),
        "{what}: head at {} is {:.0} % of the height from the head top",
        at(e.head),
        100.0 * at(e.head).distance(tips.head) / tips.height
    );
    let side = |p: Vec3, pair: [Vec3; 2]| {
        if p.distance(pair[0]) <= p.distance(pair[1]) {
            0
        } else {
            1
        }
    };
    let hand_sides = e.hands.map(|h| side(at(h), tips.hands));
    let foot_sides = e.feet.map(|h| side(at(h), tips.feet));
    assert_ne!(
        hand_sides[0], hand_sides[1],
        "{what}: both hands on one side"
    );
    assert_eq!(
        hand_sides, foot_sides,
        "{what}: hands and feet paired across"
    );
    for (i, &h) in e.hands.iter().enumerate() {
        assert!(
            near(at(h), tips.hands[hand_sides[i]]),
            "{what}: hand {i} at {}",
            at(h)
        );
    }
    for (i, &h) in e.feet.iter().enumerate() {
        assert!(
            near(at(h), tips.feet[foot_sides[i]]),
            "{what}: foot {i} at {}",
            at(h)
        );
    }
}

/// The feature fields of the cheapest assignment of roles.
fn find(mesh: &TriMesh) -> Result<FeatureFields, Error> {
    let geodesic = Geodesic::new(mesh);
    let found = features::find_roles(
        &geodesic,
        GeodesicSolver::Unfolding,
        &RoleRule::Search {
            limb_out: Default::default(),
        },
        &[],
    )?;
    let cheapest = found
        .choices
        .first()
        .expect("a reading when none is refused");
    Ok(features::fields_for(&geodesic, &found, cheapest))
}

#[test]
fn the_mannequin_gets_its_roles_in_every_pose() {
    for name in PoseName::ALL {
        let m = mannequin::build(&Pose::named(name), 0.02);
        let f = find(&m.mesh).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_roles(&m.mesh, &f, &Tips::of(&m.joints, m.height), name.name());
        assert!(f.role_cost.is_finite(), "{name:?}: cost {}", f.role_cost);
    }
}

/// A ball of `radius` at `centre`, as a signed distance.
fn ball(p: Vec3, centre: Vec3, radius: f32) -> f32 {
    p.distance(centre) - radius
}

/// Polynomial smooth minimum, blending over `k`.
fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - 0.25 * k * h * h
}

/// The mannequin in `pose` with a head of `radius` on its neck (a chibi's:
/// 0.45 m on a body of 1.75 m puts the head top at 2.2 m, the head 40 % of
/// the height), two ears and a hair tuft sticking out of it.
fn big_headed(pose: &Pose, radius: f32) -> (TriMesh, Tips) {
    let m = mannequin::build(pose, 0.02);
    let body = mannequin::field(pose);
    let j = |name: &str| m.joints[joint_index(name).unwrap_or(0)];
    let (neck, head) = (j("neck"), j("head"));
    let up = (head - neck).normalize_or_zero();
    let centre = neck + up * (0.8 * radius);
    let side = (j("shoulder_l") - j("shoulder_r")).normalize_or_zero();
    let back = side.cross(up).normalize_or_zero();
    let ears = [centre + side * radius, centre - side * radius];
    let tuft = centre + (up * 0.6 - back * 0.8).normalize_or_zero() * radius;
    let field = move |p: Vec3| {
        let mut d = smooth_min(body(p), ball(p, centre, radius), 0.08);
        for ear in ears {
            d = smooth_min(d, ball(p, ear, 0.09), 0.04);
        }
        smooth_min(d, ball(p, tuft, 0.07), 0.04)
    };
    let (lo, hi) = m.mesh.bounds();
    let reach = Vec3::splat(radius + 0.2);
    let mesh = mesh_implicit(&field, lo.min(centre - reach), hi.max(centre + reach), 0.02);
    let top = centre + up * radius;
    let (low, high) = mesh.bounds();
    let mut tips = Tips::of(&m.joints, m.height);
    tips.head = top;
    tips.height = (high - low).dot(Vec3::Y).abs().max(m.height);
    (mesh, tips)
}

#[test]
fn a_figure_with_a_head_half_its_height_gets_its_roles() {
    for name in [
        PoseName::T,
        PoseName::A,
        PoseName::Stride,
        PoseName::Sitting,
    ] {
        let (mesh, tips) = big_headed(&Pose::named(name), 0.45);
        let f = find(&mesh).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        assert_roles(&mesh, &f, &tips, &format!("big head, {}", name.name()));
    }
}

/// Shapes made of balls: refused as no human, whole pipeline.
fn refused(field: &dyn Fn(Vec3) -> f32, lo: Vec3, hi: Vec3, what: &str) {
    let mesh = mesh_implicit(field, lo, hi, 0.04);
    let positions: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let input = Input::Arrays {
        positions: &positions,
        indices: &indices,
    };
    match crate::extract(input, &Options::default()) {
        Err(Error::NotHuman(_)) => {}
        other => panic!(
            "{what} should be refused as not human, got {:?}",
            other.map(|x| x.skeleton.features)
        ),
    }
}

#[test]
fn stars_chains_and_blobs_of_balls_are_refused() {
    // Six arms of balls from a middle one, 60° apart in a plane.
    let star = |p: Vec3| {
        (0..6)
            .flat_map(|k| {
                let a = k as f32 * std::f32::consts::PI / 3.0;
                let dir = Vec3::new(a.cos(), a.sin(), 0.0);
                (1..=4).map(move |i| ball(p, dir * (0.18 * i as f32), 0.12))
            })
            .fold(ball(p, Vec3::ZERO, 0.2), |d, b| smooth_min(d, b, 0.05))
    };
    refused(
        &star,
        Vec3::splat(-1.0),
        Vec3::splat(1.0),
        "a star of six arms",
    );
    // Ten balls in a line.
    let chain = |p: Vec3| {
        (0..10)
            .map(|i| ball(p, Vec3::new(0.2 * i as f32, 0.0, 0.0), 0.13))
            .fold(f32::INFINITY, |d, b| smooth_min(d, b, 0.05))
    };
    refused(
        &chain,
        Vec3::splat(-0.3),
        Vec3::new(2.1, 0.3, 0.3),
        "a chain of balls",
    );
    // A heap of a dozen balls, placed by a fixed sequence.
    let centres: Vec<Vec3> = (0..12)
        .map(|i| {
            let t = i as f32 * 2.399_963;
            let r = 0.12 * (i as f32).sqrt();
            Vec3::new(r * t.cos(), r * t.sin(), 0.1 * ((i * 7) % 5) as f32 - 0.2)
        })
        .collect();
    let blob = move |p: Vec3| {
        centres
            .iter()
            .map(|&c| ball(p, c, 0.15))
            .fold(f32::INFINITY, |d, b| smooth_min(d, b, 0.05))
    };
    refused(
        &blob,
        Vec3::splat(-0.8),
        Vec3::splat(0.8),
        "a blob of balls",
    );
}
