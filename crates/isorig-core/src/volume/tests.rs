//! Tests of the mesher and the solid proxy, and the helpers other modules'
//! tests build closed meshes with.

use super::*;
use std::collections::HashMap;

/// Closed with consistent orientation: every directed edge once, its reverse once.
pub(crate) fn assert_closed(mesh: &TriMesh) {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        assert!(
            t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
            "degenerate {t:?}"
        );
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "directed edge {a}-{b} used {n} times");
        assert_eq!(
            directed.get(&(b, a)).copied().unwrap_or(0),
            1,
            "edge {a}-{b} has no opposite"
        );
    }
}

pub(crate) fn volume(mesh: &TriMesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Volume centroid.
fn centroid(mesh: &TriMesh) -> Vec3 {
    let mut sum = glam::DVec3::ZERO;
    let mut vol = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
        let v = a.dot(b.cross(c)) / 6.0;
        sum += v * (a + b + c) / 4.0;
        vol += v;
    }
    (sum / vol).as_vec3()
}

#[test]
fn tetrahedra_tile_the_cube_with_positive_orientation() {
    let corner = |k: usize| Vec3::new((k & 1) as f32, ((k >> 1) & 1) as f32, (k >> 2) as f32);
    let mut total = 0.0;
    for t in TETS {
        let [a, b, c, d] = t.map(corner);
        let det = (b - a).dot((c - a).cross(d - a));
        assert!(det > 0.0, "{t:?}");
        total += det / 6.0;
    }
    assert!((total - 1.0).abs() < 1e-6);
    for p in EVEN_FIRST.iter().chain(EVEN_PAIR.iter()) {
        let inversions = (0..4)
            .flat_map(|i| (i + 1..4).map(move |j| (i, j)))
            .filter(|&(i, j)| p[i] > p[j])
            .count();
        assert_eq!(inversions % 2, 0, "{p:?}");
    }
}

#[test]
fn sphere_is_closed_outward_and_accurate() {
    let r = 1.0f32;
    let sphere = |p: Vec3| p.length() - r;
    let mesh = mesh_implicit(&sphere, Vec3::splat(-1.3), Vec3::splat(1.3), 0.05);
    assert_closed(&mesh);
    let (_, count) = mesh.components();
    assert_eq!(count, 1);
    let area = mesh.area() as f64;
    let vol = volume(&mesh);
    let true_area = 4.0 * std::f64::consts::PI;
    let true_vol = true_area / 3.0;
    assert!((area / true_area - 1.0).abs() < 0.03, "area {area}");
    assert!(vol > 0.0, "normals point inwards");
    assert!((vol / true_vol - 1.0).abs() < 0.02, "volume {vol}");
    for p in &mesh.positions {
        assert!((p.length() - 1.0).abs() < 0.01);
    }
    // One vertex per crossed edge: no two vertices coincide.
    let mut keys: Vec<[i64; 3]> = mesh
        .positions
        .iter()
        .map(|p| (*p * 1e5).round().as_i64vec3().to_array())
        .collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), mesh.positions.len());
}

#[test]
fn shape_cut_by_the_box_is_capped_and_closed() {
    let sphere = |p: Vec3| p.length() - 1.0;
    let mesh = mesh_implicit(&sphere, Vec3::new(-1.2, -1.2, 0.0), Vec3::splat(1.2), 0.07);
    assert_closed(&mesh);
    let vol = volume(&mesh);
    let half = 2.0 / 3.0 * std::f64::consts::PI;
    assert!((vol / half - 1.0).abs() < 0.05, "{vol}");
}

#[test]
fn distance_field_mesher_matches_the_full_one() {
    let torus = |p: Vec3| {
        let q = glam::Vec2::new(glam::Vec2::new(p.x, p.z).length() - 0.7, p.y);
        q.length() - 0.25
    };
    let full = mesh_implicit(&torus, Vec3::splat(-1.1), Vec3::splat(1.1), 0.03);
    let banded = mesh_distance_field(&torus, Vec3::splat(-1.1), Vec3::splat(1.1), 0.03, 1.0);
    assert_eq!(full, banded);
    assert_closed(&full);
    assert_eq!(full.components().1, 1);
}

pub(crate) fn cube_shell(
    lo: Vec3,
    hi: Vec3,
    n: usize,
    skip: &dyn Fn(usize, usize, usize) -> bool,
) -> TriMesh {
    // Each face an n × n grid of quads, counter-clockwise from outside.
    let mut mesh = TriMesh::default();
    for axis in 0..3 {
        for side in 0..2 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = mesh.positions.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = Vec3::ZERO;
                    p[axis] = if side == 1 { hi[axis] } else { lo[axis] };
                    p[u] = lo[u] + (hi[u] - lo[u]) * i as f32 / n as f32;
                    p[v] = lo[v] + (hi[v] - lo[v]) * j as f32 / n as f32;
                    mesh.positions.push(p);
                }
            }
            let id = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
            for i in 0..n {
                for j in 0..n {
                    if skip(axis * 2 + side, i, j) {
                        continue;
                    }
                    let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    // u × v = axis direction: (a, b, c) is counter-clockwise seen from +axis.
                    if side == 1 {
                        mesh.triangles.push([a, b, c]);
                        mesh.triangles.push([a, c, d]);
                    } else {
                        mesh.triangles.push([a, c, b]);
                        mesh.triangles.push([a, d, c]);
                    }
                }
            }
        }
    }
    mesh
}

fn concat(parts: &[TriMesh]) -> TriMesh {
    let mut out = TriMesh::default();
    for p in parts {
        let base = out.positions.len() as u32;
        out.positions.extend_from_slice(&p.positions);
        out.triangles
            .extend(p.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    out
}

fn two_cubes_and_an_inner_one() -> TriMesh {
    let none = |_: usize, _: usize, _: usize| false;
    let parts = [
        cube_shell(Vec3::ZERO, Vec3::ONE, 4, &none),
        cube_shell(Vec3::new(0.5, 0.3, 0.2), Vec3::new(1.5, 1.3, 1.2), 4, &none),
        cube_shell(Vec3::splat(0.1), Vec3::splat(0.3), 1, &none),
    ];
    concat(&parts.map(|p| crate::mesh::weld(&p, 1e-6).0))
}

#[test]
fn cube_shell_helper_is_closed_and_outward() {
    let none = |_: usize, _: usize, _: usize| false;
    let (welded, _) = crate::mesh::weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 3, &none), 1e-6);
    assert_closed(&welded);
    assert!((volume(&welded) - 1.0).abs() < 1e-5);
}

#[test]
fn overlapping_shells_give_one_closed_solid() {
    let mesh = two_cubes_and_an_inner_one();
    assert_eq!(mesh.components().1, 3);
    let proxy = solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 2).unwrap();
    assert_closed(&proxy);
    assert_eq!(proxy.components().1, 1);
    let union = 2.0 - 0.5 * 0.7 * 0.8;
    let vol = volume(&proxy);
    assert!((vol / union - 1.0).abs() < 0.03, "volume {vol} vs {union}");
}

#[test]
fn a_small_hole_is_closed() {
    // A unit cube of 10 × 10 quads per face with a 2 × 2-quad hole in the top.
    let hole =
        |face: usize, i: usize, j: usize| face == 3 && (4..6).contains(&i) && (4..6).contains(&j);
    let (mesh, _) = crate::mesh::weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 10, &hole), 1e-6);
    let proxy = solid_proxy(&mesh, Mat3::IDENTITY, 0.04, 3).unwrap();
    assert_closed(&proxy);
    assert_eq!(proxy.components().1, 1);
    let vol = volume(&proxy);
    assert!((vol - 1.0).abs() < 0.05, "volume {vol}");
}

/// Two cubes joined by a thick bar and by a thin one: one solid with a
/// loop through it, as an arm with its hand pressed on a hip. Opened, the
/// thin bar (3 voxels across) goes and the thick one (15) stays.
#[test]
fn an_opening_takes_off_a_thin_bar_and_keeps_a_thick_one() {
    let none = |_: usize, _: usize, _: usize| false;
    let parts = [
        cube_shell(Vec3::ZERO, Vec3::ONE, 4, &none),
        cube_shell(Vec3::new(1.5, 0.0, 0.0), Vec3::new(2.5, 1.0, 1.0), 4, &none),
        cube_shell(
            Vec3::new(0.9, 0.05, 0.35),
            Vec3::new(1.6, 0.35, 0.65),
            4,
            &none,
        ),
        cube_shell(
            Vec3::new(0.9, 0.8, 0.47),
            Vec3::new(1.6, 0.86, 0.53),
            4,
            &none,
        ),
    ];
    let mesh = concat(&parts.map(|p| crate::mesh::weld(&p, 1e-6).0));
    let handles = |m: &TriMesh| crate::mesh::Topology::new(m).count(|_| true).handles;
    let closed = solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 0).unwrap();
    assert_eq!(handles(&closed), 1);
    let opened = opened_solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 0, 2).unwrap();
    assert_closed(&opened);
    assert_eq!(opened.components().1, 1);
    assert_eq!(handles(&opened), 0);
    // Two cubes and the thick bar between them (0.5 x 0.3 x 0.3).
    let kept = 2.0 + 0.5 * 0.3 * 0.3;
    let vol = volume(&opened);
    assert!((vol / kept - 1.0).abs() < 0.02, "volume {vol} vs {kept}");
}

#[test]
fn rotating_the_input_and_frame_rotates_the_proxy() {
    let mesh = two_cubes_and_an_inner_one();
    let q = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 2.3);
    let rotated = TriMesh {
        positions: mesh.positions.iter().map(|&p| q * p).collect(),
        triangles: mesh.triangles.clone(),
    };
    let a = solid_proxy(&mesh, Mat3::IDENTITY, 0.03, 2).unwrap();
    let b = solid_proxy(&rotated, Mat3::from_quat(q), 0.03, 2).unwrap();
    assert_closed(&b);
    let (va, vb) = (volume(&a), volume(&b));
    assert!((va / vb - 1.0).abs() < 2e-3, "{va} {vb}");
    let (ca, cb) = (centroid(&a), centroid(&b));
    assert!((q * ca).distance(cb) < 2e-3, "{ca} {cb}");
    // A grid along the world axes instead gives a slightly different but equally good solid.
    let c = solid_proxy(&rotated, Mat3::IDENTITY, 0.03, 2).unwrap();
    assert_closed(&c);
    assert!((volume(&c) / va - 1.0).abs() < 0.05, "{} {va}", volume(&c));
}

#[test]
fn bad_options_are_refused() {
    let mesh = two_cubes_and_an_inner_one();
    assert!(matches!(
        solid_proxy(&mesh, Mat3::IDENTITY, 0.0, 2),
        Err(Error::BadOption(_))
    ));
    assert!(matches!(
        solid_proxy(&mesh, Mat3::IDENTITY, 1e-4, 2),
        Err(Error::BadOption(_))
    ));
    assert!(matches!(
        solid_proxy(&mesh, Mat3::from_diagonal(Vec3::splat(2.0)), 0.05, 2),
        Err(Error::BadOption(_))
    ));
    assert_eq!(
        solid_proxy(&TriMesh::default(), Mat3::IDENTITY, 0.05, 2),
        Err(Error::NoFaces)
    );
}
