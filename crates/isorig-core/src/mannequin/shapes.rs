//! The mannequin's body: round cones, ellipsoids and rounded boxes on the
//! bones, their signed distances, the smooth blend between them, and the
//! posed body meshed whole or one segment at a time.

use super::poses::{forward, Pose};
use super::{
    rest_joints, ANKLE_L, ANKLE_R, CHEST, ELBOW_L, ELBOW_R, FOOT_HALF, FOOT_ROUND, FOOT_Y, FOOT_Z,
    HAND_END, HAND_ROUND, HAND_START, HEAD, HIP_L, HIP_R, KNEE_L, KNEE_R, NECK, PELVIS, SHOULDER_L,
    SHOULDER_R, SPINE, WRIST_L, WRIST_R,
};
use crate::volume;
use crate::TriMesh;
use glam::{Mat3, Quat, Vec3};

#[derive(Debug, Clone, Copy)]
pub(super) enum Shape {
    /// Convex hull of two spheres.
    Cone {
        a: Vec3,
        b: Vec3,
        ra: f32,
        rb: f32,
    },
    Ellipsoid {
        centre: Vec3,
        radii: Vec3,
    },
    /// Box of half extents `half`, grown by `round`.
    RoundBox {
        centre: Vec3,
        half: Vec3,
        round: f32,
    },
}

/// Body segments: one closed piece each in `build_in_pieces`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Segment {
    Pelvis,
    Abdomen,
    Chest,
    Neck,
    Head,
    EyeL,
    EyeR,
    UpperArmL,
    ForearmL,
    HandL,
    UpperArmR,
    ForearmR,
    HandR,
    ThighL,
    ShinL,
    FootL,
    ThighR,
    ShinR,
    FootR,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Part {
    pub(super) shape: Shape,
    /// The joint whose bone carries it.
    pub(super) bone: usize,
    pub(super) segment: Segment,
    /// Blend radius with what comes before it.
    pub(super) blend: f32,
}

/// The rest-pose parts of the body (left side; the right mirrors it), in the
/// order they are blended: the torso and the head, then each side's arm and
/// leg.
pub(super) fn rest_parts() -> Vec<Part> {
    let j = rest_joints();
    let mut parts = Vec::new();
    torso_and_head(&mut parts);
    for (side, s) in [(0usize, 1.0f32), (1, -1.0)] {
        arm_and_leg(&mut parts, &j, side, s);
    }
    parts
}

fn ell(c: [f32; 3], r: [f32; 3]) -> Shape {
    Shape::Ellipsoid {
        centre: Vec3::from_array(c),
        radii: Vec3::from_array(r),
    }
}

fn cone(a: Vec3, b: Vec3, ra: f32, rb: f32) -> Shape {
    Shape::Cone { a, b, ra, rb }
}

/// The pelvis, abdomen, chest, neck and head.
fn torso_and_head(parts: &mut Vec<Part>) {
    use Segment as S;
    let mut add = |shape, bone, segment, blend| {
        parts.push(Part {
            shape,
            bone,
            segment,
            blend,
        })
    };
    // Torso.
    add(
        ell([0.0, 0.93, -0.01], [0.165, 0.115, 0.11]),
        PELVIS,
        S::Pelvis,
        0.0,
    );
    for s in [1.0f32, -1.0] {
        add(
            ell([0.07 * s, 0.895, -0.05], [0.085, 0.095, 0.075]),
            PELVIS,
            S::Pelvis,
            0.04,
        );
    }
    add(
        ell([0.0, 1.10, 0.0], [0.14, 0.14, 0.105]),
        SPINE,
        S::Abdomen,
        0.06,
    );
    add(
        ell([0.0, 1.30, 0.0], [0.165, 0.17, 0.115]),
        CHEST,
        S::Chest,
        0.06,
    );
    add(
        cone(
            Vec3::new(-0.14, 1.405, -0.02),
            Vec3::new(0.14, 1.405, -0.02),
            0.065,
            0.065,
        ),
        CHEST,
        S::Chest,
        0.05,
    );
    add(
        cone(
            Vec3::new(0.0, 1.43, -0.02),
            Vec3::new(0.0, 1.62, 0.0),
            0.056,
            0.05,
        ),
        NECK,
        S::Neck,
        0.04,
    );
    // Head: skull, jaw and chin, nose.
    add(
        ell([0.0, 1.655, -0.005], [0.078, 0.095, 0.095]),
        HEAD,
        S::Head,
        0.03,
    );
    add(
        ell([0.0, 1.598, 0.035], [0.058, 0.055, 0.06]),
        HEAD,
        S::Head,
        0.03,
    );
    add(
        ell([0.0, 1.64, 0.094], [0.014, 0.022, 0.018]),
        HEAD,
        S::Head,
        0.012,
    );
}

/// One side's arm and leg: `side` 0 is the left (`s` = 1), 1 the right
/// (`s` = -1, mirroring x).
fn arm_and_leg(parts: &mut Vec<Part>, j: &[Vec3; 22], side: usize, s: f32) {
    use Segment as S;
    let mut add = |shape, bone, segment, blend| {
        parts.push(Part {
            shape,
            bone,
            segment,
            blend,
        })
    };
    let mx = |v: Vec3| v * Vec3::new(s, 1.0, 1.0);
    let (sh, el, wr, hip, kn, an) = if side == 0 {
        (SHOULDER_L, ELBOW_L, WRIST_L, HIP_L, KNEE_L, ANKLE_L)
    } else {
        (SHOULDER_R, ELBOW_R, WRIST_R, HIP_R, KNEE_R, ANKLE_R)
    };
    let seg = |l: Segment, r: Segment| if side == 0 { l } else { r };
    // Arm: deltoid, upper arm, forearm with its muscle, hand paddle and thumb.
    add(
        ell([0.185 * s, 1.435, -0.01], [0.075, 0.066, 0.066]),
        sh,
        seg(S::UpperArmL, S::UpperArmR),
        0.04,
    );
    add(
        cone(j[sh], j[el], 0.052, 0.038),
        sh,
        seg(S::UpperArmL, S::UpperArmR),
        0.03,
    );
    add(
        cone(j[el], j[wr], 0.040, 0.026),
        el,
        seg(S::ForearmL, S::ForearmR),
        0.02,
    );
    add(
        ell([0.54 * s, 1.432, -0.012], [0.08, 0.042, 0.044]),
        el,
        seg(S::ForearmL, S::ForearmR),
        0.02,
    );
    let hand_half_x = 0.5 * (HAND_END - HAND_START) - HAND_ROUND;
    add(
        Shape::RoundBox {
            centre: Vec3::new(0.5 * (HAND_START + HAND_END) * s, 1.43, -0.01),
            half: Vec3::new(hand_half_x, 0.011, 0.036),
            round: HAND_ROUND,
        },
        wr,
        seg(S::HandL, S::HandR),
        0.015,
    );
    add(
        cone(
            mx(Vec3::new(0.74, 1.425, 0.02)),
            mx(Vec3::new(0.785, 1.422, 0.056)),
            0.017,
            0.014,
        ),
        wr,
        seg(S::HandL, S::HandR),
        0.025,
    );
    // Leg: thigh, shin with calf, foot.
    add(
        cone(j[hip], j[kn], 0.085, 0.052),
        hip,
        seg(S::ThighL, S::ThighR),
        0.03,
    );
    add(
        cone(j[kn], j[an], 0.05, 0.034),
        kn,
        seg(S::ShinL, S::ShinR),
        0.02,
    );
    add(
        ell([0.105 * s, 0.36, -0.028], [0.05, 0.10, 0.05]),
        kn,
        seg(S::ShinL, S::ShinR),
        0.03,
    );
    add(
        Shape::RoundBox {
            centre: Vec3::new(0.105 * s, FOOT_Y, FOOT_Z),
            half: FOOT_HALF,
            round: FOOT_ROUND,
        },
        an,
        seg(S::FootL, S::FootR),
        0.025,
    );
}

/// Eyes, only in the pieces version: half sunk into the face.
pub(super) fn rest_eyes() -> [Part; 2] {
    [(1.0f32, Segment::EyeL), (-1.0, Segment::EyeR)].map(|(s, segment)| Part {
        shape: Shape::Ellipsoid {
            centre: Vec3::new(0.031 * s, 1.668, 0.071),
            radii: Vec3::splat(0.0135),
        },
        bone: HEAD,
        segment,
        blend: 0.0,
    })
}

/// A part placed in the world: the shape in its bone's rest frame, and the
/// world-to-rest transform of that bone.
#[derive(Debug, Clone, Copy)]
pub(super) struct Placed {
    shape: Shape,
    /// world → rest: rest = to_rest * (world - origin) + rest_origin.
    to_rest: Mat3,
    origin: Vec3,
    rest_origin: Vec3,
    blend: f32,
    pub(super) segment: Segment,
    pub(super) lo: Vec3,
    pub(super) hi: Vec3,
}

impl Placed {
    fn new(part: &Part, pos: &[Vec3; 22], rot: &[Quat; 22], rest: &[Vec3; 22]) -> Placed {
        let r = Mat3::from_quat(rot[part.bone]);
        let (origin, rest_origin) = (pos[part.bone], rest[part.bone]);
        let to_world = |p: Vec3| origin + r * (p - rest_origin);
        // World bounds, exact for cones and ellipsoids, conservative for boxes.
        let (lo, hi) = match part.shape {
            Shape::Cone { a, b, ra, rb } => {
                let (a, b) = (to_world(a), to_world(b));
                ((a - ra).min(b - rb), (a + ra).max(b + rb))
            }
            Shape::Ellipsoid { centre, radii } => {
                let ext = Vec3::new(
                    (r.row(0) * radii).length(),
                    (r.row(1) * radii).length(),
                    (r.row(2) * radii).length(),
                );
                let c = to_world(centre);
                (c - ext, c + ext)
            }
            Shape::RoundBox {
                centre,
                half,
                round,
            } => {
                let ext = Vec3::new(
                    r.row(0).abs().dot(half),
                    r.row(1).abs().dot(half),
                    r.row(2).abs().dot(half),
                ) + round;
                let c = to_world(centre);
                (c - ext, c + ext)
            }
        };
        Placed {
            shape: part.shape,
            to_rest: r.transpose(),
            origin,
            rest_origin,
            blend: part.blend,
            segment: part.segment,
            lo,
            hi,
        }
    }

    /// Points on the part's surface, in the world: what the poses'
    /// clearance checks sample.
    pub(super) fn samples(&self) -> Vec<Vec3> {
        let to_world = |p: Vec3| self.origin + self.to_rest.transpose() * (p - self.rest_origin);
        let mut out = Vec::new();
        // Unit directions: the 6 axes and the 8 diagonals.
        let mut dirs: Vec<Vec3> = vec![
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
        ];
        for i in 0..8 {
            let c = |bit: usize| if i & bit == 0 { 1.0 } else { -1.0 };
            dirs.push(Vec3::new(c(1), c(2), c(4)));
        }
        match self.shape {
            Shape::Cone { a, b, ra, rb } => {
                let axis = (b - a).normalize_or(Vec3::X);
                let u = axis.any_orthonormal_vector();
                let v = axis.cross(u);
                for k in 0..=5 {
                    let t = k as f32 / 5.0;
                    let (c, r) = (a.lerp(b, t), ra + (rb - ra) * t);
                    for i in 0..8 {
                        let phi = i as f32 * std::f32::consts::FRAC_PI_4;
                        out.push(to_world(c + r * (phi.cos() * u + phi.sin() * v)));
                    }
                }
                out.push(to_world(a - ra * axis));
                out.push(to_world(b + rb * axis));
            }
            Shape::Ellipsoid { centre, radii } => {
                for d in dirs {
                    let d = d.normalize();
                    out.push(to_world(centre + d * radii));
                }
            }
            Shape::RoundBox {
                centre,
                half,
                round,
            } => {
                for d in dirs {
                    let n = d.normalize();
                    out.push(to_world(centre + d * half + n * round));
                }
            }
        }
        out
    }

    #[inline]
    pub(super) fn distance(&self, world: Vec3) -> f32 {
        let p = self.to_rest * (world - self.origin) + self.rest_origin;
        match self.shape {
            Shape::Cone { a, b, ra, rb } => round_cone(p, a, b, ra, rb),
            Shape::Ellipsoid { centre, radii } => ellipsoid(p - centre, radii),
            Shape::RoundBox {
                centre,
                half,
                round,
            } => {
                let q = (p - centre).abs() - half;
                q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - round
            }
        }
    }
}

/// Signed distance to the convex hull of the spheres (a, ra) and (b, rb).
/// In the plane of the axis: the side line touches both circles with normal
/// (s, c), s = (ra - rb) / L; points project onto it between the tangent points
/// or else are nearest to one of the spheres.
#[inline]
pub(super) fn round_cone(p: Vec3, a: Vec3, b: Vec3, ra: f32, rb: f32) -> f32 {
    let ab = b - a;
    let len = ab.length();
    let pa = p - a;
    if len <= (ra - rb).abs() {
        return (pa.length() - ra).min((p - b).length() - rb);
    }
    let d = ab / len;
    let u = pa.dot(d);
    let v = (pa.length_squared() - u * u).max(0.0).sqrt();
    let s = (ra - rb) / len;
    let c = (1.0 - s * s).sqrt();
    let q = u * c - v * s;
    if q < 0.0 {
        pa.length() - ra
    } else if q > len * c {
        (p - b).length() - rb
    } else {
        u * s + v * c - ra
    }
}

/// Approximate signed distance to an ellipsoid centred at the origin (exact on
/// the surface, a close bound near it).
#[inline]
pub(super) fn ellipsoid(p: Vec3, radii: Vec3) -> f32 {
    let k0 = (p / radii).length();
    let k1 = (p / (radii * radii)).length();
    if k1 < 1e-9 {
        return -radii.min_element();
    }
    k0 * (k0 - 1.0) / k1
}

/// Polynomial smooth minimum with blend radius k (quadratic; at most k/4 below min).
#[inline]
pub(super) fn smin(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - 0.25 * k * h * h
}

/// The posed body: its parts in the world and the posed joints.
pub(super) struct Body {
    pub(super) parts: Vec<Placed>,
    pub(super) eyes: Vec<Placed>,
    pub(super) joints: [Vec3; 22],
    /// The joints' world rotations (as [`forward`] gives them).
    pub(super) rot: [Quat; 22],
}

impl Body {
    pub(super) fn new(pose: &Pose) -> Body {
        Body::posed(pose, &rest_joints(), &rest_parts(), &rest_eyes())
    }

    /// The body of the given rest joints and parts in `pose`.
    pub(super) fn posed(pose: &Pose, rest: &[Vec3; 22], parts: &[Part], eyes: &[Part]) -> Body {
        let (mut pos, rot) = forward(pose, rest);
        let place = |p: &Part| Placed::new(p, &pos, &rot, rest);
        let placed: Vec<Placed> = parts.iter().map(place).collect();
        // Put the lowest point on the ground.
        let ground = placed.iter().map(|p| p.lo.y).fold(f32::INFINITY, f32::min);
        let shift = Vec3::new(0.0, -ground, 0.0);
        pos.iter_mut().for_each(|p| *p += shift);
        let place = |p: &Part| Placed::new(p, &pos, &rot, rest);
        Body {
            parts: parts.iter().map(place).collect(),
            eyes: eyes.iter().map(place).collect(),
            joints: pos,
            rot,
        }
    }

    /// The blended field of the given parts.
    pub(super) fn field_of(parts: &[Placed], p: Vec3) -> f32 {
        let mut f = f32::INFINITY;
        for part in parts {
            f = smin(f, part.distance(p), part.blend);
        }
        f
    }

    pub(super) fn field(&self, p: Vec3) -> f32 {
        Body::field_of(&self.parts, p)
    }

    pub(super) fn bounds(parts: &[Placed]) -> (Vec3, Vec3) {
        parts.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p.lo), hi.max(p.hi)),
        )
    }

    pub(super) fn mesh(parts: &[Placed], cell: f32) -> TriMesh {
        let (lo, hi) = Body::bounds(parts);
        let cell = fitting_cell(hi - lo, cell);
        let margin = Vec3::splat(2.0 * cell + 0.01);
        let field = |p: Vec3| Body::field_of(parts, p);
        // The ellipsoid distance is approximate, and the smooth minimum of
        // distances is a distance bound; 1.5 leaves room for both.
        volume::mesh_distance_field(&field, lo - margin, hi + margin, cell, 1.5)
    }

    /// The parts grouped by segment, in order (eyes included).
    pub(super) fn segments(&self) -> Vec<(Segment, Vec<Placed>)> {
        let mut out: Vec<(Segment, Vec<Placed>)> = Vec::new();
        for p in self.parts.iter().chain(self.eyes.iter()) {
            match out.iter_mut().find(|(s, _)| *s == p.segment) {
                Some((_, list)) => list.push(*p),
                None => out.push((p.segment, vec![*p])),
            }
        }
        out
    }
}

/// `cell`, or, where a grid over a box of `size` (plus the meshing margins)
/// would pass the voxel limit, the cell just coarse enough to fit: a mesh a
/// little coarser than asked rather than no mesh at all.
fn fitting_cell(size: Vec3, cell: f32) -> f32 {
    let size = size + Vec3::splat(0.1);
    let finest = (size.x * size.y * size.z / (0.9 * volume::MAX_VOXELS as f32)).cbrt();
    cell.max(finest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::PoseName;

    /// Limb ends (forearms, hands, shins, feet) keep clear of the body parts
    /// they are not joined to, in every pose.
    #[test]
    fn limbs_do_not_touch_the_body() {
        use Segment as S;
        let neighbours = |a: Segment, b: Segment| {
            let pairs = [
                (S::ForearmL, S::UpperArmL),
                (S::ForearmL, S::HandL),
                (S::ForearmR, S::UpperArmR),
                (S::ForearmR, S::HandR),
                (S::ShinL, S::ThighL),
                (S::ShinL, S::FootL),
                (S::ShinR, S::ThighR),
                (S::ShinR, S::FootR),
            ];
            a == b || pairs.contains(&(a, b)) || pairs.contains(&(b, a))
        };
        let ends = [
            S::ForearmL,
            S::HandL,
            S::ForearmR,
            S::HandR,
            S::ShinL,
            S::FootL,
            S::ShinR,
            S::FootR,
        ];
        for name in PoseName::ALL {
            let body = Body::new(&Pose::named(name));
            let segments = body.segments();
            for (sa, pa) in segments.iter().filter(|(s, _)| ends.contains(s)) {
                let piece = Body::mesh(pa, 0.02);
                for (sb, pb) in segments.iter().filter(|(s, _)| !neighbours(*sa, *s)) {
                    let gap = piece
                        .positions
                        .iter()
                        .map(|&p| Body::field_of(pb, p))
                        .fold(f32::INFINITY, f32::min);
                    assert!(gap > 0.02, "{name:?}: {sa:?} is {gap} from {sb:?}");
                }
            }
        }
    }

    #[test]
    fn a_cell_too_fine_for_the_voxel_limit_is_made_to_fit() {
        let body = Body::new(&Pose::rest());
        let (lo, hi) = Body::bounds(&body.parts);
        let cell = fitting_cell(hi - lo, 0.002);
        assert!(cell > 0.002, "the finest cell is coarsened");
        let margin = Vec3::splat(2.0 * cell + 0.01);
        let size = hi - lo + 2.0 * margin;
        let voxels = (size / cell).ceil() + Vec3::ONE;
        assert!(
            (voxels.x * voxels.y * voxels.z) as usize <= volume::MAX_VOXELS,
            "{voxels:?}"
        );
        // Usual cells are left alone.
        assert_eq!(fitting_cell(hi - lo, 0.012), 0.012);
    }
}
