//! The named poses on or near the ground: kneeling, kneeling on one knee,
//! sitting on the floor, lying on the back and on the side. Each is built
//! from world-space bone directions on the figure's own rest joints, so it
//! holds for any proportions; where two contacts must both reach the ground
//! (the knee and the planted foot), the angles come from the figure's own
//! thigh and shin lengths.

use super::poses::PoseBuilder;
use super::{
    ANKLE_L, ANKLE_R, ELBOW_L, ELBOW_R, HIP_L, HIP_R, KNEE_L, KNEE_R, NECK, PELVIS, SHOULDER_L,
    SHOULDER_R, SPINE,
};
use glam::{Quat, Vec3};

/// Mirror a left-side direction to the right.
fn m(v: Vec3) -> Vec3 {
    v * Vec3::new(-1.0, 1.0, 1.0)
}

fn deg(d: f32) -> f32 {
    d.to_radians()
}

/// Both arms: upper arm and forearm directions of the left one (the right mirrors it), turned by `turn`.
fn arms(b: &mut PoseBuilder, turn: Quat, upper: Vec3, fore: Vec3) {
    b.aim(SHOULDER_L, turn * upper);
    b.aim(SHOULDER_R, turn * m(upper));
    b.aim(ELBOW_L, turn * fore);
    b.aim(ELBOW_R, turn * m(fore));
}

/// The instep-down foot of a shin lying flat behind its knee: the toes point
/// back and a little down, the sole faces up.
fn instep_down() -> Quat {
    Quat::from_rotation_x(deg(172.0))
}

pub(super) fn kneeling(b: &mut PoseBuilder) {
    arms(
        b,
        Quat::IDENTITY,
        Vec3::new(0.35, -0.93, 0.05),
        Vec3::new(0.2, -0.9, 0.35),
    );
    for (hip, knee, ankle, s) in [
        (HIP_L, KNEE_L, ANKLE_L, 1.0f32),
        (HIP_R, KNEE_R, ANKLE_R, -1.0),
    ] {
        b.aim(hip, Vec3::new(0.04 * s, -1.0, -0.05));
        b.aim(knee, Vec3::new(0.0, -0.02, -1.0));
        b.set_world(ankle, instep_down());
    }
}

/// The rest lengths of the left thigh and shin, and the ankle's height above
/// the sole (the rest pose stands on y = 0).
fn leg_lengths(rest: &[Vec3; 22]) -> (f32, f32, f32) {
    let thigh = rest[HIP_L].distance(rest[KNEE_L]);
    let shin = rest[KNEE_L].distance(rest[ANKLE_L]);
    (thigh, shin, rest[ANKLE_L].y.max(0.0))
}

pub(super) fn kneeling_one(b: &mut PoseBuilder) {
    let (thigh, shin, ankle_height) = leg_lengths(&b.rest);
    // The kneeling leg's knee rests on the ground about half an ankle height
    // below the joint (the knee's own thickness); the planted foot's sole is
    // an ankle height below the ankle. The hip drops the same to both.
    let knee_pad = 0.5 * ankle_height;
    let drop = (thigh + knee_pad).min(shin + ankle_height);
    let back = ((drop - knee_pad) / thigh).clamp(-1.0, 1.0).acos();
    let forward = ((drop - ankle_height) / shin).clamp(-1.0, 1.0).acos();
    arms(
        b,
        Quat::IDENTITY,
        Vec3::new(0.3, -0.9, 0.3),
        Vec3::new(0.1, -0.6, 0.8),
    );
    // Left: thigh forward and level, shin down (leaning forward if the thigh
    // is the shorter), foot flat.
    b.aim(HIP_L, Vec3::new(0.1, 0.0, 1.0));
    b.aim(KNEE_L, Vec3::new(0.0, -forward.cos(), forward.sin()));
    b.set_world(ANKLE_L, Quat::IDENTITY);
    // Right: thigh down (leaning back if it is the longer), shin flat behind.
    b.aim(HIP_R, Vec3::new(-0.06, -back.cos(), -back.sin()));
    b.aim(KNEE_R, Vec3::new(0.0, -0.02, -1.0));
    b.set_world(ANKLE_R, instep_down());
}

pub(super) fn sitting_floor(b: &mut PoseBuilder) {
    b.aim(SPINE, Vec3::new(0.0, deg(12.0).cos(), -deg(12.0).sin()));
    b.aim(NECK, Vec3::new(0.0, 1.0, 0.05));
    arms(
        b,
        Quat::IDENTITY,
        Vec3::new(0.35, -0.88, -0.3),
        Vec3::new(0.25, -0.92, -0.25),
    );
    // Toes up: the foot turned 80° back about the ankle.
    let foot = Quat::from_rotation_x(-deg(80.0));
    for (hip, knee, ankle, s) in [
        (HIP_L, KNEE_L, ANKLE_L, 1.0f32),
        (HIP_R, KNEE_R, ANKLE_R, -1.0),
    ] {
        b.aim(hip, Vec3::new(0.1 * s, -0.03, 1.0));
        b.aim(knee, Vec3::new(0.05 * s, -0.03, 1.0));
        b.set_world(ankle, foot);
    }
}

pub(super) fn lying_back(b: &mut PoseBuilder) {
    // Face up, the head towards -z.
    let turn = Quat::from_rotation_x(-deg(90.0));
    b.pose.local[PELVIS] = turn;
    arms(
        b,
        turn,
        Vec3::new(deg(35.0).sin(), -deg(35.0).cos(), 0.0),
        Vec3::new(deg(30.0).sin(), -deg(30.0).cos(), 0.1),
    );
    // The left knee raised, the foot flat on the ground (the sole faces the
    // body's back, which is down).
    b.aim(
        HIP_L,
        turn * Vec3::new(0.05, -deg(45.0).cos(), deg(45.0).sin()),
    );
    b.aim(
        KNEE_L,
        turn * Vec3::new(0.0, -deg(45.0).cos(), -deg(45.0).sin()),
    );
    b.set_world(ANKLE_L, turn * Quat::from_rotation_x(deg(90.0)));
    b.aim(HIP_R, turn * Vec3::new(-0.08, -1.0, 0.0));
    b.aim(KNEE_R, turn * Vec3::new(-0.08, -1.0, 0.0));
    b.set_world(ANKLE_R, turn);
}

pub(super) fn lying_side(b: &mut PoseBuilder) {
    // On the left side: the body's left (+x) points down, the head towards +x.
    let turn = Quat::from_rotation_z(-deg(90.0));
    b.pose.local[PELVIS] = turn;
    // Both arms in front, the lower one reaching forward past the head, the
    // upper one resting forward and down.
    b.aim(SHOULDER_L, turn * Vec3::new(0.25, 0.3, 0.92).normalize());
    b.aim(ELBOW_L, turn * Vec3::new(0.0, 0.55, 0.83).normalize());
    b.aim(SHOULDER_R, turn * Vec3::new(-0.2, -0.55, 0.8).normalize());
    b.aim(ELBOW_R, turn * Vec3::new(0.1, -0.35, 0.93).normalize());
    // The legs bent, the upper (right) one further forward than the lower.
    for (hip, knee, ankle, s, flex, shin) in [
        (HIP_L, KNEE_L, ANKLE_L, 1.0f32, 40.0f32, -20.0f32),
        (HIP_R, KNEE_R, ANKLE_R, -1.0, 65.0, 5.0),
    ] {
        b.aim(
            hip,
            turn * Vec3::new(0.05 * s, -deg(flex).cos(), deg(flex).sin()),
        );
        b.aim(
            knee,
            turn * Vec3::new(0.0, -deg(shin).cos(), deg(shin).sin()),
        );
        b.set_world(ankle, turn);
    }
}
