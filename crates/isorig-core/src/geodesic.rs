//! Geodesic distance over a triangle mesh from one or several source vertices.
//!
//! Two solvers share one set-up ([`Geodesic::new`] builds the vertex adjacency
//! and the vertex-to-triangle table once; each solve reuses it):
//!
//! * [`GeodesicSolver::Dijkstra`], the paper's: shortest paths along edges. Paths
//!   are zig-zags, so distances come out 4–5 % long at any resolution.
//! * [`GeodesicSolver::Unfolding`], the default: the same Dijkstra ordering, but
//!   a vertex is also reached across a triangle whose other two corners are
//!   settled. Those two distances place a *virtual source* in the plane of the
//!   triangle (unfolded), and the distance is the straight line from it when the
//!   line enters through the opposite edge. Exact on flat regions; on curved
//!   surfaces the error stays well under 1 % (see the tests).

use crate::TriMesh;
use glam::{Vec2, Vec3};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Which geodesic distance solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeodesicSolver {
    /// Dijkstra on mesh edges (the paper's; 4-5 % long).
    Dijkstra,
    /// Dijkstra-ordered propagation with triangle unfolding (default; < 1 % error).
    Unfolding,
}

impl GeodesicSolver {
    pub const ALL: [GeodesicSolver; 2] = [GeodesicSolver::Unfolding, GeodesicSolver::Dijkstra];

    pub fn name(self) -> &'static str {
        match self {
            GeodesicSolver::Dijkstra => "dijkstra",
            GeodesicSolver::Unfolding => "unfolding",
        }
    }
}

/// Mesh connectivity prepared for repeated distance solves.
pub struct Geodesic {
    positions: Vec<Vec3>,
    /// CSR adjacency: neighbours of v are `neighbours[first_neighbour[v]..first_neighbour[v+1]]`.
    first_neighbour: Vec<u32>,
    neighbours: Vec<(u32, f32)>,
    /// CSR vertex → the other two corners of each incident triangle, in the
    /// triangle's order after it: what the unfolding step reads, kept per
    /// vertex so that it needs no lookup of the triangle.
    first_corner: Vec<u32>,
    corners: Vec<[u32; 2]>,
}

/// A vertex waiting in the queue, nearest first: its distance's bits above
/// its index, so one integer compare orders by distance, then index. (The
/// bits of a non-negative float order as the float does, and distances are
/// sums of edge lengths, never negative.)
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Entry(Reverse<u64>);

impl Entry {
    fn new(distance: f32, vertex: u32) -> Entry {
        Entry(Reverse(((distance.to_bits() as u64) << 32) | vertex as u64))
    }

    fn distance(self) -> f32 {
        f32::from_bits((self.0 .0 >> 32) as u32)
    }

    fn vertex(self) -> u32 {
        self.0 .0 as u32
    }
}

impl Geodesic {
    pub fn new(mesh: &TriMesh) -> Geodesic {
        Geodesic::with_bridges(mesh, &[])
    }

    /// Connectivity with extra edges (`bridges`, pairs of vertices) that join
    /// separate pieces of the mesh where they touch; paths may cross them as
    /// straight segments.
    pub fn with_bridges(mesh: &TriMesh, bridges: &[(u32, u32)]) -> Geodesic {
        let n = mesh.positions.len();
        let mut edges = mesh.edges();
        edges.extend(
            bridges
                .iter()
                .filter(|(a, b)| a != b)
                .map(|&(a, b)| (a.min(b), a.max(b))),
        );
        edges.sort_unstable();
        edges.dedup();
        let mut degree = vec![0u32; n + 1];
        for &(a, b) in &edges {
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
        let first_neighbour = prefix_sum(&degree);
        let mut fill = first_neighbour.clone();
        let mut neighbours = vec![(0u32, 0.0f32); 2 * edges.len()];
        for &(a, b) in &edges {
            let length = mesh.positions[a as usize].distance(mesh.positions[b as usize]);
            neighbours[fill[a as usize] as usize] = (b, length);
            fill[a as usize] += 1;
            neighbours[fill[b as usize] as usize] = (a, length);
            fill[b as usize] += 1;
        }
        let mut count = vec![0u32; n + 1];
        for t in &mesh.triangles {
            for &v in t {
                count[v as usize] += 1;
            }
        }
        let first_corner = prefix_sum(&count);
        let mut fill = first_corner.clone();
        let mut corners = vec![[0u32; 2]; 3 * mesh.triangles.len()];
        for t in &mesh.triangles {
            for k in 0..3 {
                let v = t[k] as usize;
                corners[fill[v] as usize] = [t[(k + 1) % 3], t[(k + 2) % 3]];
                fill[v] += 1;
            }
        }
        Geodesic {
            positions: mesh.positions.clone(),
            first_neighbour,
            neighbours,
            first_corner,
            corners,
        }
    }

    /// Where vertex `v` is.
    pub fn position(&self, v: u32) -> Vec3 {
        self.positions[v as usize]
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Neighbours of `v` with edge lengths.
    pub fn neighbours(&self, v: u32) -> &[(u32, f32)] {
        &self.neighbours[self.first_neighbour[v as usize] as usize
            ..self.first_neighbour[v as usize + 1] as usize]
    }

    /// Distance from the nearest of `sources` to every vertex; `f32::INFINITY`
    /// where no path exists.
    pub fn distances(&self, sources: &[u32], solver: GeodesicSolver) -> Vec<f32> {
        let n = self.positions.len();
        let mut distance = vec![f32::INFINITY; n];
        let mut settled = vec![false; n];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            if (s as usize) < n {
                distance[s as usize] = 0.0;
                heap.push(Entry::new(0.0, s));
            }
        }
        while let Some(entry) = heap.pop() {
            let (d, v) = (entry.distance(), entry.vertex());
            if settled[v as usize] || d > distance[v as usize] {
                continue;
            }
            settled[v as usize] = true;
            for &(w, length) in self.neighbours(v) {
                let candidate = d + length;
                if candidate < distance[w as usize] {
                    distance[w as usize] = candidate;
                    heap.push(Entry::new(candidate, w));
                }
            }
            if solver == GeodesicSolver::Dijkstra {
                continue;
            }
            // Across each triangle (v, a, b): with v and a settled, reach b.
            let range =
                self.first_corner[v as usize] as usize..self.first_corner[v as usize + 1] as usize;
            for &[x, y] in &self.corners[range] {
                for (a, b) in [(x, y), (y, x)] {
                    if !settled[a as usize] || settled[b as usize] {
                        continue;
                    }
                    let candidate = self.unfold(v, d, a, distance[a as usize], b);
                    if candidate < distance[b as usize] {
                        distance[b as usize] = candidate;
                        heap.push(Entry::new(candidate, b));
                    }
                }
            }
        }
        distance
    }

    /// Distance at `c` from a virtual source consistent with distance `da` at `a`
    /// and `db` at `b`, unfolded into the plane of triangle (a, b, c); infinity when
    /// the straight path would not cross edge ab (the edge updates cover that case).
    fn unfold(&self, a: u32, da: f32, b: u32, db: f32, c: u32) -> f32 {
        let (pa, pb, pc) = (
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        );
        let ab = pb - pa;
        let length = ab.length();
        if length <= 0.0 {
            return f32::INFINITY;
        }
        let x_axis = ab / length;
        let ac = pc - pa;
        let cx = ac.dot(x_axis);
        let cy = (ac - cx * x_axis).length();
        if cy <= 0.0 {
            return f32::INFINITY;
        }
        // Virtual source s on the far side of ab: |s - a| = da, |s - b| = db.
        let sx = (da * da - db * db + length * length) / (2.0 * length);
        let sy2 = da * da - sx * sx;
        if sy2 < 0.0 {
            return f32::INFINITY;
        }
        let s = Vec2::new(sx, -sy2.sqrt());
        let c2 = Vec2::new(cx, cy);
        // Where the line s → c crosses the x axis (the edge ab).
        let t = -s.y / (c2.y - s.y);
        let cross_x = s.x + t * (c2.x - s.x);
        if !(0.0..=length).contains(&cross_x) {
            return f32::INFINITY;
        }
        s.distance(c2)
    }
}

fn prefix_sum(counts: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(counts.len());
    let mut total = 0;
    for &c in counts {
        out.push(total);
        total += c;
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A square grid in the xy plane with jittered interior vertices and
    /// alternating diagonals, so that edges do not line up with any direction.
    pub(crate) fn jittered_grid(n: usize) -> TriMesh {
        let mut mesh = TriMesh::default();
        let mut seed = 12345u32;
        let mut random = move || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for j in 0..=n {
            for i in 0..=n {
                let interior = i > 0 && j > 0 && i < n && j < n;
                let jitter = if interior {
                    Vec3::new(random(), random(), 0.0) * 0.4
                } else {
                    Vec3::ZERO
                };
                mesh.positions
                    .push((Vec3::new(i as f32, j as f32, 0.0) + jitter) / n as f32);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if (i + j) % 2 == 0 {
                    mesh.triangles.push([a, b, c]);
                    mesh.triangles.push([a, c, d]);
                } else {
                    mesh.triangles.push([a, b, d]);
                    mesh.triangles.push([b, c, d]);
                }
            }
        }
        mesh
    }

    /// A geodesic (subdivided icosahedron) sphere of radius 1.
    pub(crate) fn icosphere(subdivisions: usize) -> TriMesh {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let mut mesh = TriMesh {
            positions: [
                [-1.0, t, 0.0],
                [1.0, t, 0.0],
                [-1.0, -t, 0.0],
                [1.0, -t, 0.0],
                [0.0, -1.0, t],
                [0.0, 1.0, t],
                [0.0, -1.0, -t],
                [0.0, 1.0, -t],
                [t, 0.0, -1.0],
                [t, 0.0, 1.0],
                [-t, 0.0, -1.0],
                [-t, 0.0, 1.0],
            ]
            .iter()
            .map(|p| Vec3::from_array(*p).normalize())
            .collect(),
            triangles: vec![
                [0, 11, 5],
                [0, 5, 1],
                [0, 1, 7],
                [0, 7, 10],
                [0, 10, 11],
                [1, 5, 9],
                [5, 11, 4],
                [11, 10, 2],
                [10, 7, 6],
                [7, 1, 8],
                [3, 9, 4],
                [3, 4, 2],
                [3, 2, 6],
                [3, 6, 8],
                [3, 8, 9],
                [4, 9, 5],
                [2, 4, 11],
                [6, 2, 10],
                [8, 6, 7],
                [9, 8, 1],
            ],
        };
        for _ in 0..subdivisions {
            let mut midpoint = std::collections::HashMap::new();
            let mut triangles = Vec::new();
            for tri in mesh.triangles.clone() {
                let m = [0, 1, 2].map(|k| {
                    let (a, b) = (tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3]));
                    *midpoint.entry((a, b)).or_insert_with(|| {
                        let p =
                            (mesh.positions[a as usize] + mesh.positions[b as usize]).normalize();
                        mesh.positions.push(p);
                        (mesh.positions.len() - 1) as u32
                    })
                });
                triangles.push([tri[0], m[0], m[2]]);
                triangles.push([tri[1], m[1], m[0]]);
                triangles.push([tri[2], m[2], m[1]]);
                triangles.push(m);
            }
            mesh.triangles = triangles;
        }
        mesh
    }

    fn mean_relative_error(computed: &[f32], exact: &[f32], min_exact: f32) -> f32 {
        let pairs: Vec<(f32, f32)> = computed
            .iter()
            .zip(exact)
            .filter(|(_, e)| **e > min_exact)
            .map(|(c, e)| (*c, *e))
            .collect();
        pairs.iter().map(|(c, e)| (c - e).abs() / e).sum::<f32>() / pairs.len() as f32
    }

    #[test]
    fn flat_grid_matches_straight_lines() {
        let mesh = jittered_grid(40);
        let geodesic = Geodesic::new(&mesh);
        let source = 0u32; // a corner
        let exact: Vec<f32> = mesh
            .positions
            .iter()
            .map(|p| p.distance(mesh.positions[0]))
            .collect();
        let unfolded = geodesic.distances(&[source], GeodesicSolver::Unfolding);
        let dijkstra = geodesic.distances(&[source], GeodesicSolver::Dijkstra);
        let edge = mesh.mean_edge_length();
        for (u, e) in unfolded.iter().zip(&exact) {
            assert!((u - e).abs() < edge, "unfolded {u} vs exact {e}");
        }
        let error_unfolded = mean_relative_error(&unfolded, &exact, 0.1);
        let error_dijkstra = mean_relative_error(&dijkstra, &exact, 0.1);
        assert!(error_unfolded < 0.005, "unfolding error {error_unfolded}");
        assert!(
            error_dijkstra > 0.02,
            "edge Dijkstra should be several % long, got {error_dijkstra}"
        );
    }

    #[test]
    fn sphere_matches_great_circles() {
        let mesh = icosphere(4);
        let geodesic = Geodesic::new(&mesh);
        let source = 0u32;
        let exact: Vec<f32> = mesh
            .positions
            .iter()
            .map(|p| p.dot(mesh.positions[0]).clamp(-1.0, 1.0).acos())
            .collect();
        let unfolded = geodesic.distances(&[source], GeodesicSolver::Unfolding);
        let error = mean_relative_error(&unfolded, &exact, 0.2);
        assert!(error < 0.01, "mean relative error on the sphere {error}");
        let error_dijkstra = mean_relative_error(
            &geodesic.distances(&[source], GeodesicSolver::Dijkstra),
            &exact,
            0.2,
        );
        assert!(
            error < error_dijkstra / 3.0,
            "unfolding {error} vs dijkstra {error_dijkstra}"
        );
    }

    /// `cargo test -p isorig-core --release report_accuracy -- --ignored --nocapture`
    /// prints the mean relative error of both solvers against exact distances.
    #[test]
    #[ignore]
    fn report_accuracy() {
        for subdivisions in [3, 4, 5] {
            let mesh = icosphere(subdivisions);
            let exact: Vec<f32> = mesh
                .positions
                .iter()
                .map(|p| p.dot(mesh.positions[0]).clamp(-1.0, 1.0).acos())
                .collect();
            let g = Geodesic::new(&mesh);
            for solver in [GeodesicSolver::Dijkstra, GeodesicSolver::Unfolding] {
                let e = mean_relative_error(&g.distances(&[0], solver), &exact, 0.2);
                println!(
                    "sphere, {} vertices, {}: {:.2} %",
                    mesh.positions.len(),
                    solver.name(),
                    e * 100.0
                );
            }
        }
        for n in [20, 40, 80] {
            let mesh = jittered_grid(n);
            let exact: Vec<f32> = mesh
                .positions
                .iter()
                .map(|p| p.distance(mesh.positions[0]))
                .collect();
            let g = Geodesic::new(&mesh);
            for solver in [GeodesicSolver::Dijkstra, GeodesicSolver::Unfolding] {
                let e = mean_relative_error(&g.distances(&[0], solver), &exact, 0.1);
                println!(
                    "plane, {} vertices, {}: {:.2} %",
                    mesh.positions.len(),
                    solver.name(),
                    e * 100.0
                );
            }
        }
    }

    #[test]
    fn bridges_join_separate_pieces() {
        let mut mesh = jittered_grid(4);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend([
            Vec3::new(1.5, 0.0, 0.0),
            Vec3::new(2.5, 0.0, 0.0),
            Vec3::new(1.5, 1.0, 0.0),
        ]);
        mesh.triangles.push([base, base + 1, base + 2]);
        let corner = 4u32; // (1, 0, 0) on the grid
        let geodesic = Geodesic::with_bridges(&mesh, &[(corner, base)]);
        let d = geodesic.distances(&[0], GeodesicSolver::Unfolding);
        assert!(
            (d[base as usize] - 1.5).abs() < 1e-4,
            "across the bridge: {}",
            d[base as usize]
        );
        assert!((d[base as usize + 1] - 2.5).abs() < 1e-4);
    }

    #[test]
    fn several_sources_and_unreachable_parts() {
        let mut mesh = jittered_grid(4);
        // A separate triangle that no source reaches.
        let base = mesh.positions.len() as u32;
        mesh.positions.extend([
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
        ]);
        mesh.triangles.push([base, base + 1, base + 2]);
        let geodesic = Geodesic::new(&mesh);
        let last_grid_vertex = base - 1;
        let d = geodesic.distances(&[0, last_grid_vertex], GeodesicSolver::Unfolding);
        assert_eq!(d[0], 0.0);
        assert_eq!(d[last_grid_vertex as usize], 0.0);
        assert!(
            d[..base as usize]
                .iter()
                .all(|x| x.is_finite() && *x <= 1.0 + 1e-4),
            "the far corners are 1 away"
        );
        assert!(d[base as usize..].iter().all(|x| x.is_infinite()));
    }
}
