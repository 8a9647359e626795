//! Bodies of other proportions: the fixed figure's parts and joints, each
//! bone's parts scaled in the bone's own rest frame (lengthwise by the
//! bone's length factor, across by the girth), the head scaled whole, and
//! the figure brought back to 1.75 m. The joints follow the same maps, so
//! they stay exact: the tips (head top, hand and toe tips) are found on the
//! varied surface itself.
//!
//! Shares are of the rest (T-pose) height: `head` from the chin (the lowest
//! point of the head's own parts) to the top of the head, `legs` from the
//! ground to the hip joints, `arms` from the shoulder joint to the hand tip.

use super::poses::Pose;
use super::shapes::{rest_eyes, rest_parts, Body, Part, Segment, Shape};
use super::{
    rest_joints, ANKLE_L, ANKLE_R, CHEST, ELBOW_L, ELBOW_R, HAND_END, HAND_TIP_L, HAND_TIP_R, HEAD,
    HEAD_TOP, HIP_L, HIP_R, KNEE_L, KNEE_R, NECK, PARENT, PELVIS, SHOULDER_L, SHOULDER_R, SPINE,
    TOE_TIP_L, TOE_TIP_R, WRIST_L, WRIST_R,
};
use glam::Vec3;

/// The rest height of every figure, today's and the varied ones.
pub(super) const HEIGHT: f32 = 1.75;

/// A body's proportions. Shares are of the rest height (see the module
/// comment); the factors are relative to today's figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proportions {
    /// Chin to the top of the head: 1/8 (adult) to 1/2 (chibi).
    pub head: f32,
    /// Ground to the hip joints: 0.3 (chibi) to 0.55 (long-legged).
    pub legs: f32,
    /// Shoulder joint to the hand tip: 0.3 to 0.5.
    pub arms: f32,
    /// Width and depth of the trunk and the limbs: 0.65 (thin) to 1.6 (heavy).
    pub girth: f32,
    /// Hand length: 0.35 (a stub) to 1.4.
    pub hands: f32,
    /// Foot length: 0.4 (a stub) to 1.4.
    pub feet: f32,
    /// How much neck shows between the chin and the shoulders: 0.2 (the
    /// head almost on the shoulders) to 1.2; 1 is today's.
    pub neck: f32,
}

impl Proportions {
    /// Today's figure, as measured on it (the test `adult_is_measured` holds
    /// these to the figure).
    pub const ADULT: Proportions = Proportions {
        head: 0.118_285_7,
        legs: 0.52,
        arms: 0.417_142_9,
        girth: 1.0,
        hands: 1.0,
        feet: 1.0,
        neck: 1.0,
    };

    /// Proportions drawn from `rng`: the head from one of three bands
    /// (adult 1/8–1/5, cartoon 1/5–1/3, chibi 1/3–1/2) so that each is
    /// common, the legs within what the head leaves the trunk (a trunk, hip
    /// to chin, of 0.17 to 0.42 of the height), the arms no longer than
    /// what reaches the ground from the shoulder, the rest uniform.
    pub(super) fn draw(rng: &mut Rng) -> Proportions {
        let band = [(0.125, 0.2), (0.2, 1.0 / 3.0), (1.0 / 3.0, 0.5)][rng.below(3)];
        let head = rng.range(band.0, band.1);
        let legs = rng.range((0.58 - head).max(0.3), (0.83 - head).min(0.55));
        // The shoulder is about a tenth of the height below the chin.
        let shoulder = 1.0 - head - 0.06;
        let arms = rng.range(0.3, 0.5f32.min(0.95 * shoulder).max(0.31));
        Proportions {
            head,
            legs,
            arms,
            girth: rng.range(0.65, 1.6),
            hands: rng.range(0.35, 1.4),
            feet: rng.range(0.4, 1.4),
            neck: rng.range(0.2, 1.2),
        }
    }
}

/// splitmix64: small, seedable, the same everywhere.
#[derive(Debug, Clone)]
pub(super) struct Rng(u64);

impl Rng {
    pub(super) fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x5851_f42d_4c95_7f2d)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(super) fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }

    pub(super) fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n.
    pub(super) fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f32) as usize).min(n.saturating_sub(1))
    }
}

/// A figure at rest (T-pose, standing on y = 0): its joints and body parts.
#[derive(Debug, Clone)]
pub(super) struct Rest {
    pub(super) joints: [Vec3; 22],
    pub(super) parts: Vec<Part>,
    pub(super) eyes: Vec<Part>,
}

/// Today's figure's lengths that the varied ones are built from.
struct Adult {
    joints: [Vec3; 22],
    /// Chin to the top of the head.
    head_span: f32,
    /// Head joint to the chin.
    head_below: f32,
    /// Hip joint to ankle, vertically.
    leg_span: f32,
    /// Hip joint to shoulder joint, vertically.
    trunk_span: f32,
    /// Shoulder joint below the neck joint.
    shoulder_below_neck: f32,
    /// Neck joint to head joint.
    neck_span: f32,
    /// Chin above the shoulder joint.
    clearance: f32,
    /// Shoulder to wrist, and wrist to hand tip.
    arm_span: f32,
    hand_span: f32,
}

impl Adult {
    fn new() -> Adult {
        let j = rest_joints();
        let chin = head_bottom(&rest_parts(), &j);
        Adult {
            joints: j,
            head_span: j[HEAD_TOP].y - chin,
            head_below: j[HEAD].y - chin,
            leg_span: j[HIP_L].y - j[ANKLE_L].y,
            trunk_span: j[SHOULDER_L].y - j[HIP_L].y,
            shoulder_below_neck: j[NECK].y - j[SHOULDER_L].y,
            neck_span: j[HEAD].y - j[NECK].y,
            clearance: chin - j[SHOULDER_L].y,
            arm_span: j[WRIST_L].x - j[SHOULDER_L].x,
            hand_span: HAND_END - j[WRIST_L].x,
        }
    }
}

/// The lowest point of the head's own parts (the chin), in the rest pose.
pub(super) fn head_bottom(parts: &[Part], joints: &[Vec3; 22]) -> f32 {
    let body = Body::posed(&Pose::rest(), joints, parts, &[]);
    let shift = body.joints[PELVIS].y - joints[PELVIS].y;
    body.parts
        .iter()
        .filter(|p| p.segment == Segment::Head)
        .map(|p| p.lo.y)
        .fold(f32::INFINITY, f32::min)
        - shift
}

/// Per-bone scales in the rest frame: `axes` scales positions relative to
/// the bone's joint (and the ellipsoids' radii and the boxes' half extents),
/// `radial` the radii of its cones and roundings.
struct Scales {
    axes: [Vec3; 22],
    radial: [f32; 22],
}

/// `part` with its positions mapped by `at` and its sizes scaled.
fn warp(part: &Part, at: impl Fn(Vec3) -> Vec3, axes: Vec3, radial: f32, blend: f32) -> Part {
    let shape = match part.shape {
        Shape::Cone { a, b, ra, rb } => Shape::Cone {
            a: at(a),
            b: at(b),
            ra: ra * radial,
            rb: rb * radial,
        },
        Shape::Ellipsoid { centre, radii } => Shape::Ellipsoid {
            centre: at(centre),
            radii: radii * axes,
        },
        Shape::RoundBox {
            centre,
            half,
            round,
        } => Shape::RoundBox {
            centre: at(centre),
            half: half * axes,
            round: round * radial,
        },
    };
    Part {
        shape,
        blend: part.blend * blend,
        ..*part
    }
}

impl Rest {
    pub(super) fn adult() -> Rest {
        Rest {
            joints: rest_joints(),
            parts: rest_parts(),
            eyes: rest_eyes().to_vec(),
        }
    }

    /// The figure of proportions `p`, `HEIGHT` tall. Its leg and trunk
    /// lengths are first set from today's figure's, then corrected a few
    /// times from the built figure's own hip and head heights (the feet and
    /// the roundings make the first guess a little off).
    pub(super) fn of(p: &Proportions) -> Rest {
        if *p == Proportions::ADULT {
            return Rest::adult();
        }
        let adult = Adult::new();
        let mut fix = [0.0; 3];
        let mut rest = Rest::build(p, &adult, fix);
        for _ in 0..6 {
            let j = &rest.joints;
            let hip_error = p.legs * HEIGHT - j[HIP_L].y;
            let top_error = HEIGHT - j[HEAD_TOP].y;
            let arm_error = p.arms * HEIGHT - j[SHOULDER_L].distance(j[HAND_TIP_L]);
            if hip_error.abs() < 1e-4 && top_error.abs() < 1e-4 && arm_error.abs() < 1e-4 {
                break;
            }
            fix[0] += hip_error / adult.leg_span;
            fix[1] += (top_error - hip_error) / adult.trunk_span;
            fix[2] += arm_error / adult.arm_span;
            rest = Rest::build(p, &adult, fix);
        }
        let k = HEIGHT / rest.joints[HEAD_TOP].y;
        rest.transformed(|q| q * k, k)
    }

    /// Every position mapped by `at` and every size scaled by `k` (a
    /// similarity: the field scales by `k`, the surface points stay on it).
    fn transformed(&self, at: impl Fn(Vec3) -> Vec3 + Copy, k: f32) -> Rest {
        let map = |p: &Part| warp(p, at, Vec3::splat(k), k, k);
        Rest {
            joints: self.joints.map(at),
            parts: self.parts.iter().map(map).collect(),
            eyes: self.eyes.iter().map(map).collect(),
        }
    }

    /// The figure from today's, its leg, trunk and arm length factors
    /// corrected by `fix`.
    fn build(p: &Proportions, adult: &Adult, fix: [f32; 3]) -> Rest {
        let [leg_fix, trunk_fix, arm_fix] = fix;
        let old = &adult.joints;
        let g = p.girth;
        let (limb, arm, neck_girth) = (g.powf(0.85), g.powf(0.75), g.powf(0.8));
        let head = p.head * HEIGHT / adult.head_span;
        // The sole is about 0.085 m below the ankle on today's figure.
        let ankle_height = 0.085 * limb;
        let leg = ((p.legs * HEIGHT - ankle_height) / adult.leg_span + leg_fix).max(0.15);
        // The chin clears the shoulders by the upper arm's thickness and as
        // much neck as is drawn.
        let clearance = adult.clearance * (0.7 * arm + 0.3 * p.neck);
        let trunk_height = (1.0 - p.head - p.legs) * HEIGHT - clearance;
        let trunk = (trunk_height / adult.trunk_span + trunk_fix).clamp(0.2, 1.8);
        let neck_span =
            (adult.head_below * head + clearance - adult.shoulder_below_neck * trunk).max(0.01);
        let neck = neck_span / adult.neck_span;
        let arm_len =
            ((p.arms * HEIGHT - adult.hand_span * p.hands) / adult.arm_span + arm_fix).max(0.2);
        let mut s = Scales {
            axes: [Vec3::ONE; 22],
            radial: [1.0; 22],
        };
        let mut set = |joints: &[usize], axes: Vec3, radial: f32| {
            for &j in joints {
                s.axes[j] = axes;
                s.radial[j] = radial;
            }
        };
        // A heavy body is deeper at the belly than at the chest.
        set(&[PELVIS, CHEST], Vec3::new(g, trunk, g), g);
        set(&[SPINE], Vec3::new(g, trunk, g.powf(1.2)), g);
        set(&[NECK], Vec3::new(neck_girth, neck, neck_girth), neck_girth);
        set(&[HEAD, HEAD_TOP], Vec3::splat(head), head);
        let arm_axes = Vec3::new(arm_len, arm, arm);
        set(&[SHOULDER_L, SHOULDER_R, ELBOW_L, ELBOW_R], arm_axes, arm);
        let hand = Vec3::new(p.hands, arm, arm);
        set(&[WRIST_L, WRIST_R], hand, arm.min(p.hands));
        set(
            &[HIP_L, HIP_R, KNEE_L, KNEE_R],
            Vec3::new(limb, leg, limb),
            limb,
        );
        let foot = Vec3::new(limb, limb, p.feet);
        set(&[ANKLE_L, ANKLE_R], foot, limb.min(p.feet));
        let mut joints = [Vec3::ZERO; 22];
        joints[PELVIS] = old[PELVIS];
        for j in 1..22 {
            let q = PARENT[j];
            joints[j] = joints[q] + s.axes[q] * (old[j] - old[q]);
        }
        let map = |part: &Part| {
            let b = part.bone;
            let at = |q: Vec3| joints[b] + s.axes[b] * (q - old[b]);
            // Blends grow with the part, but not past half again today's,
            // so a big head does not melt into the shoulders.
            let radial = s.radial[b];
            warp(part, at, s.axes[b], radial, radial.min(1.5))
        };
        let rest = Rest {
            joints,
            parts: rest_parts().iter().map(map).collect(),
            eyes: rest_eyes().iter().map(map).collect(),
        };
        rest.grounded().with_tips()
    }

    /// Moved up or down so that the lowest point is on y = 0.
    fn grounded(self) -> Rest {
        let body = Body::posed(&Pose::rest(), &self.joints, &self.parts, &[]);
        let shift = body.joints[PELVIS] - self.joints[PELVIS];
        self.transformed(|q| q + shift, 1.0)
    }

    /// The tips found on the surface: the head top straight above the
    /// skull's centre, each hand tip along the arm from the hand's centre,
    /// each toe tip forward from the foot's centre.
    fn with_tips(mut self) -> Rest {
        let body = Body::posed(&Pose::rest(), &self.joints, &self.parts, &[]);
        let field = |q: Vec3| body.field(q);
        let centre = |segment: Segment| {
            self.parts
                .iter()
                .find(|p| p.segment == segment)
                .map(|p| match p.shape {
                    Shape::Ellipsoid { centre, .. } | Shape::RoundBox { centre, .. } => centre,
                    Shape::Cone { a, b, .. } => 0.5 * (a + b),
                })
        };
        let tips = [
            (HEAD_TOP, Segment::Head, Vec3::Y),
            (HAND_TIP_L, Segment::HandL, Vec3::X),
            (HAND_TIP_R, Segment::HandR, Vec3::NEG_X),
            (TOE_TIP_L, Segment::FootL, Vec3::Z),
            (TOE_TIP_R, Segment::FootR, Vec3::Z),
        ];
        for (tip, segment, dir) in tips {
            if let Some(start) = centre(segment) {
                self.joints[tip] = surface_along(&field, start, dir);
            }
        }
        self
    }

    /// The figure's proportions as measured on it: height, head, legs and
    /// arms as defined in the module comment.
    pub(super) fn measure(&self) -> (f32, f32, f32, f32) {
        let j = &self.joints;
        let height = j[HEAD_TOP].y;
        let head = (height - head_bottom(&self.parts, j)) / height;
        let arms = j[SHOULDER_L].distance(j[HAND_TIP_L]) / height;
        (height, head, j[HIP_L].y / height, arms)
    }
}

/// The first point where `field` turns positive going from `start` (inside)
/// along `dir`, to about 1e-5 m.
pub(super) fn surface_along(field: &dyn Fn(Vec3) -> f32, start: Vec3, dir: Vec3) -> Vec3 {
    let step = 0.002;
    let (mut inside, mut outside) = (0.0f32, step);
    while field(start + dir * outside) < 0.0 && outside < 3.0 {
        inside = outside;
        outside += step;
    }
    for _ in 0..24 {
        let mid = 0.5 * (inside + outside);
        if field(start + dir * mid) < 0.0 {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    start + dir * (0.5 * (inside + outside))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adult_is_measured() {
        let (height, head, legs, arms) = Rest::adult().measure();
        assert_eq!(height, HEIGHT);
        let a = Proportions::ADULT;
        assert!((head - a.head).abs() < 1e-5, "{head}");
        assert!((legs - a.legs).abs() < 1e-5, "{legs}");
        assert!((arms - a.arms).abs() < 1e-5, "{arms}");
    }

    #[test]
    fn varied_bodies_have_the_drawn_proportions() {
        for seed in 0..40 {
            let p = Proportions::draw(&mut Rng::new(seed));
            let rest = Rest::of(&p);
            let (height, head, legs, arms) = rest.measure();
            assert!((height - HEIGHT).abs() < 1e-4, "{seed}: height {height}");
            assert!(
                (head - p.head).abs() < 0.005,
                "{seed}: head {head} vs {p:?}"
            );
            assert!(
                (legs - p.legs).abs() < 0.005,
                "{seed}: legs {legs} vs {p:?}"
            );
            assert!(
                (arms - p.arms).abs() < 0.005,
                "{seed}: arms {arms} vs {p:?}"
            );
        }
    }
}
