//! Clothing and hair: closed shells of their own, each an implicit surface
//! meshed at rest around the figure's own rest body (a skirt or coat just
//! outside its outer surface, hair over its skull and behind its back), then
//! moved with the bones by linear blend skinning, as a rigged character's
//! clothing is. They are not joints: the figure's joints stay the body's.

use super::figure::{Garment, Hair};
use super::poses::Pose;
use super::shapes::{ellipsoid, round_cone, smin, Body, Placed, Segment, Shape};
use super::varied::Rest;
use super::{
    largest_component, ANKLE_L, CHEST, ELBOW_L, ELBOW_R, HEAD, HIP_L, HIP_R, KNEE_L, NECK, PELVIS,
    SHOULDER_L, SHOULDER_R, SPINE, WRIST_L,
};
use crate::{volume, TriMesh};
use glam::Vec3;

/// Up to five bones and their weights, for one vertex.
type Weights = [(usize, f32); 5];

/// A piece meshed at rest, with its skin weights.
pub(super) struct Piece {
    mesh: TriMesh,
    weights: Vec<Weights>,
}

impl Piece {
    fn new(
        field: &dyn Fn(Vec3) -> f32,
        (lo, hi): (Vec3, Vec3),
        cell: f32,
        weigh: &dyn Fn(Vec3) -> Weights,
    ) -> Piece {
        let margin = Vec3::splat(2.0 * cell + 0.01);
        // Like the body's field, a bound on the distance, and a looser one
        // where radii change along the piece.
        let mesh = volume::mesh_distance_field(field, lo - margin, hi + margin, cell, 2.0);
        let mesh = largest_component(mesh);
        let weights = mesh.positions.iter().map(|&p| weigh(p)).collect();
        Piece { mesh, weights }
    }

    /// The piece moved with `body`'s bones from the rest joints `rest`.
    pub(super) fn posed(&self, rest: &[Vec3; 22], body: &Body) -> TriMesh {
        let positions = self
            .mesh
            .positions
            .iter()
            .zip(&self.weights)
            .map(|(&v, w)| {
                let total: f32 = w.iter().map(|&(_, x)| x).sum();
                let moved: Vec3 = w
                    .iter()
                    .map(|&(j, x)| x * (body.joints[j] + body.rot[j] * (v - rest[j])))
                    .sum();
                moved / total.max(1e-6)
            })
            .collect();
        TriMesh {
            positions,
            triangles: self.mesh.triangles.clone(),
        }
    }
}

fn smoothstep(from: f32, to: f32, x: f32) -> f32 {
    let t = ((x - from) / (to - from)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// How much of a thigh's turn a garment's hem follows: all of it would wrap
/// the hem round a thigh lifted forward; cloth hangs partly from the hips.
const HEM_FOLLOWS: f32 = 0.7;

/// A garment's weights: the trunk's bones by height above the hips, the
/// thighs below (up to `HEM_FOLLOWS`), split left and right across the middle.
fn trunk_weights(j: &[Vec3; 22], p: Vec3) -> Weights {
    let thigh = j[HIP_L].distance(j[KNEE_L]);
    let leg = HEM_FOLLOWS * smoothstep(j[HIP_L].y + 0.03, j[HIP_L].y - 0.6 * thigh, p.y);
    let side = smoothstep(-1.2 * j[HIP_L].x, 1.2 * j[HIP_L].x, p.x);
    let spine = smoothstep(j[PELVIS].y, j[SPINE].y, p.y);
    let chest = smoothstep(j[SPINE].y, j[CHEST].y, p.y);
    let trunk = 1.0 - leg;
    [
        (PELVIS, trunk * (1.0 - spine)),
        (SPINE, trunk * (spine - chest)),
        (CHEST, trunk * chest),
        (HIP_L, leg * side),
        (HIP_R, leg * (1.0 - side)),
    ]
}

/// Hair's weights: the head above the neck, the chest and the spine below.
fn head_weights(j: &[Vec3; 22], p: Vec3) -> Weights {
    let head = smoothstep(j[NECK].y, j[HEAD].y, p.y);
    let chest = smoothstep(j[SPINE].y, j[CHEST].y, p.y);
    [
        (HEAD, head),
        (CHEST, (1.0 - head) * chest),
        (SPINE, (1.0 - head) * (1.0 - chest)),
        (PELVIS, 0.0),
        (PELVIS, 0.0),
    ]
}

/// How far out the surface of `field` is along `dir` from `origin`: the
/// outermost crossing, searched from 1.5 m in; 0 if there is none.
fn extent(field: &dyn Fn(Vec3) -> f32, origin: Vec3, dir: Vec3) -> f32 {
    let step = 0.004;
    let mut r = 1.5f32;
    while r > 0.0 && field(origin + dir * r) >= 0.0 {
        r -= step;
    }
    if r <= 0.0 {
        return 0.0;
    }
    let (mut inside, mut outside) = (r, r + step);
    for _ in 0..16 {
        let mid = 0.5 * (inside + outside);
        if field(origin + dir * mid) < 0.0 {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    outside
}

/// The rest body's parts (no eyes), optionally without the arms.
fn rest_body(rest: &Rest, arms: bool) -> Vec<Placed> {
    use Segment as S;
    let arm = [
        S::UpperArmL,
        S::ForearmL,
        S::HandL,
        S::UpperArmR,
        S::ForearmR,
        S::HandR,
    ];
    Body::posed(&Pose::rest(), &rest.joints, &rest.parts, &[])
        .parts
        .into_iter()
        .filter(|p| arms || !arm.contains(&p.segment))
        .collect()
}

/// Clearance between a garment and the body, and the garment's wall, in metres.
const GAP: f32 = 0.012;

fn wall(cell: f32) -> f32 {
    // At least two cells, so that the wall meshes as one closed shell.
    (2.2 * cell).max(0.018)
}

/// The pieces of the figure's clothing and hair, meshed at rest.
pub(super) fn pieces(
    rest: &Rest,
    garment: Option<Garment>,
    hair: Option<Hair>,
    tail: Option<f32>,
    cell: f32,
) -> Vec<Piece> {
    let j = &rest.joints;
    let mut out = Vec::new();
    let trunk = rest_body(rest, false);
    let field = |p: Vec3| Body::field_of(&trunk, p);
    let knee_ankle = j[KNEE_L].y - j[ANKLE_L].y;
    match garment {
        Some(Garment::Skirt { hem, flare }) => {
            let top = 0.5 * (j[PELVIS].y + j[SPINE].y);
            let bottom = j[KNEE_L].y - hem * knee_ankle;
            out.push(tube(rest, &field, top, bottom, flare, cell));
        }
        Some(Garment::Coat { hem }) => {
            let arm_parts = rest_body(rest, true);
            let underarm = arm_parts
                .iter()
                .filter(|p| p.segment == Segment::UpperArmL)
                .map(|p| p.lo.y)
                .fold(f32::INFINITY, f32::min);
            let bottom = j[KNEE_L].y - hem * knee_ankle;
            out.push(tube(rest, &field, underarm - GAP, bottom, 0.08, cell));
            for side in [1.0, -1.0] {
                out.push(sleeve(rest, &arm_parts, side, cell));
            }
        }
        None => {}
    }
    if let Some(hair) = hair {
        let skull = first_ellipsoid(rest, Segment::Head);
        match hair {
            Hair::Long { length } => out.push(long_hair(rest, &field, skull, length, cell)),
            Hair::TwinTails { length } => {
                for side in [1.0, -1.0] {
                    out.push(twin_tail(rest, &field, skull, length, side, cell));
                }
            }
        }
    }
    if let Some(length) = tail {
        out.push(animal_tail(rest, length, cell));
    }
    out
}

/// The centre and radii of the first ellipsoid of `segment` (the skull of the
/// head, the main ellipsoid of the pelvis).
fn first_ellipsoid(rest: &Rest, segment: Segment) -> (Vec3, Vec3) {
    rest.parts
        .iter()
        .filter(|p| p.segment == segment)
        .find_map(|p| match p.shape {
            Shape::Ellipsoid { centre, radii } => Some((centre, radii)),
            _ => None,
        })
        .unwrap_or((rest.joints[PELVIS], Vec3::splat(0.1)))
}

/// Radii at `levels` heights, interpolated linearly (the levels run down).
fn at_height(levels: &[(f32, [f32; 3])], y: f32) -> [f32; 3] {
    let first = levels[0];
    if y >= first.0 {
        return first.1;
    }
    for w in levels.windows(2) {
        let ((y0, a), (y1, b)) = (w[0], w[1]);
        if y <= y0 && y >= y1 {
            let t = (y0 - y) / (y0 - y1).max(1e-6);
            return [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]));
        }
    }
    levels[levels.len() - 1].1
}

/// A skirt or a coat's body: a wall around the trunk and the legs from `top`
/// down to `bottom`, just outside the body at each height and never
/// narrowing downward (widening by `flare` metres per metre), of elliptic
/// section (its half widths to the side, to the front and to the back).
fn tube(
    rest: &Rest,
    field: &dyn Fn(Vec3) -> f32,
    top: f32,
    bottom: f32,
    flare: f32,
    cell: f32,
) -> Piece {
    let w = wall(cell);
    let zc = rest.joints[PELVIS].z;
    let n = 16;
    let mut levels: Vec<(f32, [f32; 3])> = Vec::new();
    for i in 0..=n {
        let y = top + (bottom - top) * i as f32 / n as f32;
        let origin = Vec3::new(0.0, y, zc);
        let body =
            [Vec3::X, Vec3::Z, Vec3::NEG_Z].map(|d| extent(field, origin, d) + GAP + 0.5 * w);
        let r = match levels.last() {
            Some(&(y0, prev)) => [0, 1, 2].map(|k| body[k].max(prev[k] + flare * (y0 - y))),
            None => body,
        };
        levels.push((y, r));
    }
    let widest = levels
        .iter()
        .fold([0.0f32; 3], |m, (_, r)| [0, 1, 2].map(|k| m[k].max(r[k])));
    let shell = move |p: Vec3| {
        let [rx, rf, rb] = at_height(&levels, p.y);
        let dz = p.z - zc;
        let rz = if dz >= 0.0 { rf } else { rb };
        let q = ((p.x / rx).powi(2) + (dz / rz).powi(2)).sqrt();
        let d = (q - 1.0) * rx.min(rz);
        (d.abs() - 0.5 * w).max(p.y - top).max(bottom - p.y)
    };
    let lo = Vec3::new(-widest[0], bottom, zc - widest[2]) - 0.5 * w;
    let hi = Vec3::new(widest[0], top, zc + widest[1]) + 0.5 * w;
    let j = rest.joints;
    Piece::new(&shell, (lo, hi), cell, &|p| trunk_weights(&j, p))
}

/// A coat's sleeve on the left (`side` 1) or right (-1) arm: a round wall
/// from a third down the upper arm to just short of the wrist, just outside
/// the arm, never narrowing towards the shoulder.
fn sleeve(rest: &Rest, parts: &[Placed], side: f32, cell: f32) -> Piece {
    let j = &rest.joints;
    let w = wall(cell);
    let (shoulder, elbow) = if side > 0.0 {
        (SHOULDER_L, ELBOW_L)
    } else {
        (SHOULDER_R, ELBOW_R)
    };
    let arm: Vec<Placed> = parts
        .iter()
        .filter(|p| {
            let left = matches!(
                p.segment,
                Segment::UpperArmL | Segment::ForearmL | Segment::HandL
            );
            let right = matches!(
                p.segment,
                Segment::UpperArmR | Segment::ForearmR | Segment::HandR
            );
            (side > 0.0 && left) || (side < 0.0 && right)
        })
        .copied()
        .collect();
    let field = |p: Vec3| Body::field_of(&arm, p);
    let (ya, za) = (j[shoulder].y, j[shoulder].z);
    let x_shoulder = j[SHOULDER_L].x;
    let x_elbow = j[ELBOW_L].x;
    let start = x_shoulder + 0.35 * (x_elbow - x_shoulder);
    let end = j[WRIST_L].x - 0.02;
    let n = 10;
    let stations: Vec<f32> = (0..=n)
        .map(|i| start + (end - start) * i as f32 / n as f32)
        .collect();
    let reach: Vec<f32> = stations
        .iter()
        .map(|&x| {
            let origin = Vec3::new(side * x, ya, za);
            [Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z]
                .map(|d| extent(&field, origin, d))
                .into_iter()
                .fold(0.0, f32::max)
        })
        .collect();
    // The widest of what lies towards the wrist: the sleeve widens towards the shoulder.
    let mut radius = vec![0.0f32; stations.len()];
    let mut widest = 0.0f32;
    for i in (0..stations.len()).rev() {
        widest = widest.max(reach[i]);
        radius[i] = widest + GAP + 0.5 * w;
    }
    let r0 = radius[0];
    let shell = move |p: Vec3| {
        let x = side * p.x;
        let t = ((x - start) / (end - start) * n as f32).clamp(0.0, n as f32);
        let i = (t as usize).min(n - 1);
        let r = radius[i] + (t - i as f32) * (radius[i + 1] - radius[i]);
        let rho = ((p.y - ya).powi(2) + (p.z - za).powi(2)).sqrt();
        ((rho - r).abs() - 0.5 * w).max(start - x).max(x - end)
    };
    let reach = Vec3::new(0.0, r0, r0) + 0.5 * w;
    let (a, b) = (
        Vec3::new(side * start, ya, za),
        Vec3::new(side * end, ya, za),
    );
    let bounds = (a.min(b) - reach, a.max(b) + reach);
    let xe = x_elbow;
    let weigh = move |p: Vec3| {
        let e = smoothstep(xe - 0.04, xe + 0.04, side * p.x);
        [
            (shoulder, 1.0 - e),
            (elbow, e),
            (PELVIS, 0.0),
            (PELVIS, 0.0),
            (PELVIS, 0.0),
        ]
    };
    Piece::new(&shell, bounds, cell, &weigh)
}

/// The body's back surface (its least z) over the heights from `low` to `high`.
fn back_surface(rest: &Rest, field: &dyn Fn(Vec3) -> f32, low: f32, high: f32) -> f32 {
    let zc = rest.joints[PELVIS].z;
    (0..=8)
        .map(|i| {
            let y = low + (high - low) * i as f32 / 8.0;
            zc - extent(field, Vec3::new(0.0, y, zc), Vec3::NEG_Z)
        })
        .fold(zc, f32::min)
}

/// Long hair: a cap over the top and back of the skull (the face left
/// bare), joined to a sheet hanging behind the back, `length` below the
/// skull's centre.
fn long_hair(
    rest: &Rest,
    field: &dyn Fn(Vec3) -> f32,
    (c, skull): (Vec3, Vec3),
    length: f32,
    cell: f32,
) -> Piece {
    let j = rest.joints;
    let r = skull * 1.1 + Vec3::splat(0.01);
    let back = back_surface(rest, field, c.y - length, j[NECK].y);
    let thick = (0.35 * r.z).clamp(0.03, 0.1);
    let inner = (c.z - 0.5 * r.z).min(back - 0.015);
    let mid = inner - 0.5 * thick;
    let round = 0.01f32;
    let fall_c = Vec3::new(0.0, c.y - 0.5 * length, mid);
    let fall_h = Vec3::new(0.7 * r.x, 0.5 * length, 0.5 * thick) - Vec3::splat(round);
    let link_a = Vec3::new(0.0, c.y, c.z - 0.55 * r.z);
    let link_b = Vec3::new(0.0, c.y - 0.35 * length, mid);
    let (link_ra, link_rb) = (0.5 * r.x, 0.5 * thick + 0.005);
    let hair = move |p: Vec3| {
        // The cap stops at a slanted plane in front: further forward higher up.
        let front = ((p.z - c.z) - 0.15 * r.z - 0.8 * (p.y - c.y)) / 1.28;
        let cap = ellipsoid(p - c, r).max(front);
        let link = round_cone(p, link_a, link_b, link_ra, link_rb);
        let q = (p - fall_c).abs() - fall_h;
        let fall = q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - round;
        smin(smin(cap, link, 0.04), fall, 0.04)
    };
    let lo = (c - r).min(fall_c - fall_h - round);
    let hi = (c + r).max(fall_c + fall_h + round);
    Piece::new(&hair, (lo, hi), cell, &|p| head_weights(&j, p))
}

/// A chain of round cones through `points` with `radii`, and a ball at the first point.
fn chain(points: [Vec3; 4], radii: [f32; 4], ball: f32) -> impl Fn(Vec3) -> f32 {
    move |p: Vec3| {
        let mut f = (p - points[0]).length() - ball;
        for k in 0..3 {
            let cone = round_cone(p, points[k], points[k + 1], radii[k], radii[k + 1]);
            f = smin(f, cone, 0.015);
        }
        f
    }
}

fn chain_bounds(points: &[Vec3; 4], reach: f32) -> (Vec3, Vec3) {
    let lo = points.iter().fold(Vec3::INFINITY, |m, p| m.min(*p));
    let hi = points.iter().fold(Vec3::NEG_INFINITY, |m, p| m.max(*p));
    (lo - reach, hi + reach)
}

/// One of twin tails on the left (`side` 1) or right (-1): tied at the back
/// of the head's side, out past the head, then down behind the shoulders,
/// `length` long.
fn twin_tail(
    rest: &Rest,
    field: &dyn Fn(Vec3) -> f32,
    (c, skull): (Vec3, Vec3),
    length: f32,
    side: f32,
    cell: f32,
) -> Piece {
    let j = rest.joints;
    let r = skull * 1.1 + Vec3::splat(0.01);
    let thick = (0.22 * r.x).clamp(0.02, 0.07);
    let root = c + Vec3::new(side * 0.75 * r.x, 0.25 * r.y, -0.4 * r.z);
    let back = back_surface(rest, field, root.y - length, root.y);
    let z = (c.z - 0.5 * r.z).min(back - 0.02 - thick);
    let out = (0.9 * r.x).max(0.8 * j[SHOULDER_L].x);
    let points = [
        root,
        Vec3::new(
            side * (0.9 * r.x + thick),
            root.y - 0.12 * length,
            0.5 * (root.z + z),
        ),
        Vec3::new(side * out, root.y - 0.55 * length, z),
        Vec3::new(side * 0.95 * out, root.y - length, z + 0.02),
    ];
    let shape = chain(
        points,
        [thick, 1.1 * thick, 0.9 * thick, 0.25 * thick],
        1.4 * thick,
    );
    Piece::new(&shape, chain_bounds(&points, 1.5 * thick), cell, &|p| {
        head_weights(&j, p)
    })
}

/// An animal tail from the small of the back: back and down, then curling
/// up, `length` long, carried by the pelvis.
fn animal_tail(rest: &Rest, length: f32, cell: f32) -> Piece {
    let (c, pelvis) = first_ellipsoid(rest, Segment::Pelvis);
    let thick = (0.28 * pelvis.x).clamp(0.02, 0.07);
    let p0 = c + Vec3::new(0.0, -0.15 * pelvis.y, -0.55 * pelvis.z);
    let p1 = p0 + length * Vec3::new(0.0, -0.3, -0.32);
    let p2 = p1 + length * Vec3::new(0.0, -0.08, -0.34);
    let p3 = p2 + length * Vec3::new(0.0, 0.3, -0.2);
    let points = [p0, p1, p2, p3];
    let shape = chain(
        points,
        [thick, 0.75 * thick, 0.55 * thick, 0.2 * thick],
        thick,
    );
    let weigh = |_| {
        [
            (PELVIS, 1.0),
            (PELVIS, 0.0),
            (PELVIS, 0.0),
            (PELVIS, 0.0),
            (PELVIS, 0.0),
        ]
    };
    Piece::new(&shape, chain_bounds(&points, thick), cell, &weigh)
}
