//! A varied figure: proportions, clothing and hair, drawn from a seed; its
//! named poses made valid for its proportions (no limb through another part
//! of the body); and the figure built in a pose, the clothing and hair as
//! separate shells skinned to the bones, the joints the body's.

use super::clothes;
use super::poses::Pose;
use super::shapes::{Body, Segment};
use super::varied::{Proportions, Rest, Rng, HEIGHT};
use super::{
    append, clean_cell, in_pieces, largest_component, Mannequin, PoseName, ELBOW_L, ELBOW_R, HIP_L,
    HIP_R, KNEE_L, KNEE_R, PARENT, SHOULDER_L, SHOULDER_R,
};
use glam::{Quat, Vec3};

/// A skirt or a long coat: one or three separate shells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Garment {
    /// From the waist to `hem` (0 at the knee, 1 at the ankle, negative
    /// above the knee, in shin lengths), widening `flare` metres per metre down.
    Skirt { hem: f32, flare: f32 },
    /// A body from under the arms to `hem` (as for the skirt), and a sleeve on each arm.
    Coat { hem: f32 },
}

/// Hair of its own shells, overlapping the head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hair {
    /// A cap over the skull and hair down the back, `length` metres below the skull's centre.
    Long { length: f32 },
    /// Two tails from the back of the head's sides, each `length` metres long.
    TwinTails { length: f32 },
}

/// A procedural figure of any proportions, with its clothing and hair.
#[derive(Debug, Clone)]
pub struct Figure {
    pub shape: Proportions,
    pub garment: Option<Garment>,
    pub hair: Option<Hair>,
    /// An animal tail from the small of the back, this many metres long.
    pub tail: Option<f32>,
    /// The body as separate closed segments, as [`super::build_in_pieces`] makes it.
    pub pieces: bool,
    pub(super) rest: Rest,
}

/// Each limb: its root joint, the joint at its end, its segments (root first).
const LIMBS: [(usize, usize, [Segment; 3]); 4] = [
    (
        SHOULDER_L,
        ELBOW_L,
        [Segment::UpperArmL, Segment::ForearmL, Segment::HandL],
    ),
    (
        SHOULDER_R,
        ELBOW_R,
        [Segment::UpperArmR, Segment::ForearmR, Segment::HandR],
    ),
    (
        HIP_L,
        KNEE_L,
        [Segment::ThighL, Segment::ShinL, Segment::FootL],
    ),
    (
        HIP_R,
        KNEE_R,
        [Segment::ThighR, Segment::ShinR, Segment::FootR],
    ),
];

const TRUNK: [Segment; 4] = [
    Segment::Pelvis,
    Segment::Abdomen,
    Segment::Chest,
    Segment::Neck,
];

/// The clearance a limb keeps from the parts of the body it is not joined
/// to, in metres (the mannequin's own poses keep 2 cm at their limb ends;
/// see `limbs_do_not_touch_the_body`).
const GAP: f32 = 0.015;
/// How far a limb is turned away at each step of [`Figure::pose`].
const STEP_DEG: f32 = 2.0;
const MAX_STEPS: usize = 200;

impl Figure {
    /// Today's figure, with nothing on.
    pub fn adult() -> Figure {
        Figure::new(Proportions::ADULT, None, None, None, false)
    }

    pub fn new(
        shape: Proportions,
        garment: Option<Garment>,
        hair: Option<Hair>,
        tail: Option<f32>,
        pieces: bool,
    ) -> Figure {
        Figure {
            shape,
            garment,
            hair,
            tail,
            pieces,
            rest: Rest::of(&shape),
        }
    }

    /// A figure drawn from `seed`: proportions (see [`Proportions`]), a
    /// skirt (1 in 4) or a coat (3 in 20), long hair or twin tails (3 in
    /// 10 each) as long as an arm, a tail (1 in 4), the body in pieces (1 in 4).
    pub fn from_seed(seed: u64) -> Figure {
        let mut rng = Rng::new(seed);
        let shape = Proportions::draw(&mut rng);
        let arm = shape.arms * HEIGHT;
        let garment = match rng.unit() {
            u if u < 0.25 => Some(Garment::Skirt {
                hem: rng.range(-0.35, 0.6),
                flare: rng.range(0.05, 0.35),
            }),
            u if u < 0.4 => Some(Garment::Coat {
                hem: rng.range(0.0, 0.6),
            }),
            _ => None,
        };
        let hair = match rng.unit() {
            u if u < 0.3 => Some(Hair::Long {
                length: arm * rng.range(0.6, 1.0),
            }),
            u if u < 0.6 => Some(Hair::TwinTails {
                length: arm * rng.range(0.8, 1.1),
            }),
            _ => None,
        };
        let tail = (rng.unit() < 0.25).then(|| shape.legs * HEIGHT * rng.range(0.6, 1.0));
        let pieces = rng.unit() < 0.25;
        Figure::new(shape, garment, hair, tail, pieces)
    }

    /// The figure's traits, as words for file names and report groups.
    pub fn traits(&self) -> Vec<&'static str> {
        let p = &self.shape;
        let mut t = vec![match p.head {
            h if h > 1.0 / 3.0 => "chibi",
            h if h > 0.2 => "cartoon",
            _ => "adult",
        }];
        if p.legs >= 0.5 {
            t.push("longlegs");
        }
        if p.girth >= 1.3 {
            t.push("heavy");
        } else if p.girth <= 0.8 {
            t.push("thin");
        }
        if p.hands.min(p.feet) < 0.6 {
            t.push("stubs");
        }
        match self.garment {
            Some(Garment::Skirt { .. }) => t.push("skirt"),
            Some(Garment::Coat { .. }) => t.push("coat"),
            None => {}
        }
        match self.hair {
            Some(Hair::Long { .. }) => t.push("hair"),
            Some(Hair::TwinTails { .. }) => t.push("twintails"),
            None => {}
        }
        if self.tail.is_some() {
            t.push("tail");
        }
        if self.pieces {
            t.push("pieces");
        }
        t
    }

    /// The rest (T-pose) joints.
    pub fn rest_joints(&self) -> [Vec3; 22] {
        self.rest.joints
    }

    /// The rest height: 1.75 m, as today's figure.
    pub fn height(&self) -> f32 {
        HEIGHT
    }

    /// The named pose on this figure, each limb then turned away, a step at
    /// a time, from any part of the body it is not joined to that it comes
    /// within 1.5 cm of (a big head in the way of raised arms, heavy thighs
    /// pressed together when seated, long arms reaching into the legs), and
    /// each arm raised while its hand reaches below the rest of the body (a
    /// chibi's arms are longer than its trunk: seated, they would lift it).
    /// Lying, the body is first tilted until both the head and the hips rest
    /// on the ground (a big head would hold the body up). `None` when that does not clear the body within 400°.
    pub fn pose(&self, name: PoseName) -> Option<Pose> {
        let mut pose = Pose::named_on(name, &self.rest.joints);
        let r = &self.rest;
        if name.kind() == "lying" {
            settle(&mut pose, r);
        }
        for _ in 0..MAX_STEPS {
            let body = Body::posed(&pose, &r.joints, &r.parts, &[]);
            let Some((limb, point, away)) = worst_contact(&body).or_else(|| hand_below(&body))
            else {
                return Some(pose);
            };
            let root = LIMBS[limb].0;
            let lever = point - body.joints[root];
            let axis = lever
                .cross(away)
                .try_normalize()
                .unwrap_or(lever.any_orthonormal_vector());
            let turn = Quat::from_axis_angle(axis, STEP_DEG.to_radians());
            pose.local[root] = body.rot[PARENT[root]].inverse() * turn * body.rot[root];
        }
        None
    }

    /// The figure in `pose` (cells as for [`super::build`]): the body whole
    /// or in pieces, then each piece of clothing and hair.
    pub fn build(&self, pose: &Pose, cell: f32) -> Mannequin {
        let cell = clean_cell(cell);
        let r = &self.rest;
        let body = Body::posed(pose, &r.joints, &r.parts, &r.eyes);
        let mut mesh = if self.pieces {
            in_pieces(&body, cell)
        } else {
            largest_component(Body::mesh(&body.parts, cell))
        };
        for piece in clothes::pieces(r, self.garment, self.hair, self.tail, cell) {
            append(&mut mesh, &piece.posed(&r.joints, &body));
        }
        Mannequin {
            mesh,
            joints: body.joints,
            height: HEIGHT,
        }
    }

    /// The exact joints in `pose` (as [`Figure::build`] gives them), without meshing.
    pub fn joints(&self, pose: &Pose) -> [Vec3; 22] {
        let r = &self.rest;
        Body::posed(pose, &r.joints, &r.parts, &[]).joints
    }

    /// The signed field of the body alone (no clothing or hair) in `pose`,
    /// negative inside, as [`super::field`].
    pub fn field(&self, pose: &Pose) -> impl Fn(Vec3) -> f32 {
        let r = &self.rest;
        let body = Body::posed(pose, &r.joints, &r.parts, &[]);
        move |p| body.field(p)
    }

    /// The head's share of the height as measured on the built rest figure.
    pub fn measured_head(&self) -> f32 {
        self.rest.measure().1
    }
}

/// The lowest surface point of the parts of `segments`.
fn lowest(body: &Body, segments: &[Segment]) -> Option<Vec3> {
    body.parts
        .iter()
        .filter(|p| segments.contains(&p.segment))
        .flat_map(|p| p.samples())
        .min_by(|a, b| a.y.total_cmp(&b.y))
}

/// Turn the whole body about a level axis until the head's lowest point and
/// the hips' are on the ground together.
fn settle(pose: &mut Pose, r: &Rest) {
    use Segment as S;
    let hips = [S::Pelvis, S::ThighL, S::ThighR];
    for _ in 0..6 {
        let body = Body::posed(pose, &r.joints, &r.parts, &[]);
        let (Some(head), Some(seat)) = (lowest(&body, &[S::Head]), lowest(&body, &hips)) else {
            return;
        };
        let (rise, run) = (seat.y - head.y, (head - seat) * Vec3::new(1.0, 0.0, 1.0));
        if rise.abs() < 0.003 || run.length() < 1e-3 {
            return;
        }
        // Lower the hips towards the ground, the head the pivot.
        let axis = run.normalize().cross(Vec3::Y);
        let angle = (rise / run.length()).atan();
        pose.local[super::PELVIS] = Quat::from_axis_angle(axis, angle) * pose.local[super::PELVIS];
    }
}

/// An arm whose forearm or hand reaches below the lowest point of the rest
/// of the body, with its lowest point, and up as the way out.
fn hand_below(body: &Body) -> Option<(usize, Vec3, Vec3)> {
    let arms = &LIMBS[..2];
    let on_arm = |s: Segment| arms.iter().any(|l| l.2.contains(&s));
    let floor = body
        .parts
        .iter()
        .filter(|p| !on_arm(p.segment))
        .map(|p| p.lo.y)
        .fold(f32::INFINITY, f32::min);
    let mut lowest: Option<(f32, usize, Vec3)> = None;
    for (limb, (_, _, segments)) in arms.iter().enumerate() {
        for part in body
            .parts
            .iter()
            .filter(|p| segments[1..].contains(&p.segment))
        {
            for q in part.samples() {
                if q.y < floor - 0.005 && lowest.is_none_or(|l| q.y < l.0) {
                    lowest = Some((q.y, limb, q));
                }
            }
        }
    }
    lowest.map(|(_, limb, q)| (limb, q, Vec3::Y))
}

/// The deepest contact of a limb with a part it is not joined to: the limb,
/// the point, and the way out (the obstacles' field gradient). The root
/// segment (upper arm, thigh) is not checked where it joins the trunk: not
/// at all in its first 30 %, and not against the trunk in its first 60 %.
fn worst_contact(body: &Body) -> Option<(usize, Vec3, Vec3)> {
    let mut worst: Option<(f32, usize, Vec3, Vec3)> = None;
    for (limb, &(root, end, segments)) in LIMBS.iter().enumerate() {
        let (a, b) = (body.joints[root], body.joints[end]);
        let len2 = (b - a).length_squared().max(1e-12);
        for part in body.parts.iter().filter(|p| segments.contains(&p.segment)) {
            let is_root = part.segment == segments[0];
            for q in part.samples() {
                let along = ((q - a).dot(b - a) / len2).clamp(0.0, 1.0);
                if is_root && along < 0.3 {
                    continue;
                }
                let skip_trunk = is_root && along < 0.6;
                let obstacle = |o: &&super::shapes::Placed| {
                    !(segments.contains(&o.segment) || skip_trunk && TRUNK.contains(&o.segment))
                };
                let field = |p: Vec3| {
                    body.parts
                        .iter()
                        .filter(obstacle)
                        .map(|o| o.distance(p))
                        .fold(f32::INFINITY, f32::min)
                };
                let d = field(q);
                if d >= GAP || worst.is_some_and(|w| w.0 <= d) {
                    continue;
                }
                let e = 1e-3;
                let grad = Vec3::new(
                    field(q + Vec3::X * e) - field(q - Vec3::X * e),
                    field(q + Vec3::Y * e) - field(q - Vec3::Y * e),
                    field(q + Vec3::Z * e) - field(q - Vec3::Z * e),
                );
                worst = Some((d, limb, q, grad.normalize_or(Vec3::Y)));
            }
        }
    }
    worst.map(|(_, limb, q, away)| (limb, q, away))
}
