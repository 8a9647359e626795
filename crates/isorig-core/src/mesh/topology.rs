//! Edges, pieces, handles and borders of a surface.

use super::{find_root, TriMesh};
use glam::Vec3;

impl TriMesh {
    /// Unique undirected edges, each as (lower, higher) vertex index.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut edges = self.sides();
        edges.dedup();
        edges
    }

    /// The three sides of every triangle as (lower, higher) vertex index,
    /// sorted: an edge appears once per triangle on it.
    pub fn sides(&self) -> Vec<(u32, u32)> {
        let mut sides: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| edge(t[k], t[(k + 1) % 3])))
            .collect();
        sides.sort_unstable();
        sides
    }

    /// Connected components by shared vertices: component index per vertex and the count.
    /// Vertices used by no triangle get their own components.
    pub fn components(&self) -> (Vec<u32>, usize) {
        let n = self.positions.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for t in &self.triangles {
            let r0 = find_root(&mut parent, t[0]);
            for &v in &t[1..] {
                let r = find_root(&mut parent, v);
                if r != r0 {
                    parent[r as usize] = r0;
                }
            }
        }
        let mut label = vec![u32::MAX; n];
        let mut count = 0u32;
        let mut out = vec![0u32; n];
        for (v, slot) in out.iter_mut().enumerate() {
            let r = find_root(&mut parent, v as u32) as usize;
            if label[r] == u32::MAX {
                label[r] = count;
                count += 1;
            }
            *slot = label[r];
        }
        (out, count as usize)
    }

    /// Connected component of each vertex ranked by area (0 = the largest),
    /// and each component's area, largest first.
    pub fn components_by_area(&self) -> (Vec<u32>, Vec<f32>) {
        let (raw_component, count) = self.components();
        let mut area = vec![0.0f32; count];
        for t in &self.triangles {
            area[raw_component[t[0] as usize] as usize] += self.triangle_area(*t);
        }
        let mut order: Vec<usize> = (0..count).collect();
        order.sort_by(|&a, &b| area[b].total_cmp(&area[a]));
        let mut rank = vec![0u32; count];
        for (r, &c) in order.iter().enumerate() {
            rank[c] = r as u32;
        }
        let component = raw_component.iter().map(|&c| rank[c as usize]).collect();
        let component_area = order.iter().map(|&c| area[c]).collect();
        (component, component_area)
    }

    /// How many handles (loops through the solid, as a torus has one) the
    /// surface has, over all its pieces: see [`Topology`]. A hand resting on
    /// a hip closes one such loop.
    pub fn handles(&self) -> usize {
        Topology::new(self).count(|_| true).handles
    }

    /// The edges of the surface's border: those on one triangle only, as
    /// (lower, higher) vertex index, sorted.
    pub fn border_edges(&self) -> Vec<(u32, u32)> {
        self.sides()
            .chunk_by(|a, b| a == b)
            .filter(|run| run.len() == 1)
            .map(|run| run[0])
            .collect()
    }

    /// Which vertices lie on the surface's border: on an edge of one triangle only.
    pub fn border_vertices(&self) -> Vec<bool> {
        let mut border = vec![false; self.positions.len()];
        for (a, b) in self.border_edges() {
            border[a as usize] = true;
            border[b as usize] = true;
        }
        border
    }
}

/// An undirected edge as (lower, higher) vertex index.
pub(crate) fn edge(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// A surface's edges with the triangles on each, for counting the handles
/// and pieces of the surface, or of what is left of it when some triangles
/// are taken away, without copying it.
///
/// Handles (the genus) come from the Euler characteristic: V - E + F =
/// 2 pieces - 2 handles - holes, where a hole is a loop of border edges (on
/// one remaining triangle only). Vertices no remaining triangle uses do not
/// count.
pub struct Topology {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// (edge, triangle) for each side of each triangle, sorted by edge.
    sides: Vec<((u32, u32), u32)>,
}

/// What [`Topology::count`] finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    pub handles: usize,
    pub pieces: usize,
    /// Length of the longest loop of border edges (0 on a closed surface).
    pub longest_hole: f32,
}

impl Topology {
    pub fn new(mesh: &TriMesh) -> Topology {
        let mut sides: Vec<((u32, u32), u32)> = mesh
            .triangles
            .iter()
            .enumerate()
            .flat_map(|(i, t)| (0..3).map(move |k| (edge(t[k], t[(k + 1) % 3]), i as u32)))
            .collect();
        sides.sort_unstable();
        Topology {
            positions: mesh.positions.clone(),
            triangles: mesh.triangles.clone(),
            sides,
        }
    }

    /// Each edge with two triangles on it, and the two, in order of the edge.
    pub fn two_sided_edges(&self) -> impl Iterator<Item = ((u32, u32), [u32; 2])> + '_ {
        self.sides
            .chunk_by(|a, b| a.0 == b.0)
            .filter_map(|run| match run {
                [(e, t), (_, u)] => Some((*e, [*t, *u])),
                _ => None,
            })
    }

    /// Handles and pieces of the triangles for which `kept` holds.
    pub fn count(&self, kept: impl Fn(usize) -> bool) -> Shape {
        let n = self.positions.len();
        let mut used = vec![false; n];
        let mut piece_of: Vec<u32> = (0..n as u32).collect();
        let mut faces = 0i64;
        for (i, t) in self.triangles.iter().enumerate() {
            if !kept(i) {
                continue;
            }
            faces += 1;
            let r0 = find_root(&mut piece_of, t[0]);
            for &v in t {
                used[v as usize] = true;
                let r = find_root(&mut piece_of, v);
                if r != r0 {
                    piece_of[r as usize] = r0;
                }
            }
        }
        let mut edges = 0i64;
        let mut loop_of: Vec<u32> = (0..n as u32).collect();
        let mut on_border = vec![false; n];
        let mut border = Vec::new();
        for run in self.sides.chunk_by(|a, b| a.0 == b.0) {
            let on = run.iter().filter(|(_, t)| kept(*t as usize)).count();
            if on == 0 {
                continue;
            }
            edges += 1;
            if on == 1 {
                let (a, b) = run[0].0;
                on_border[a as usize] = true;
                on_border[b as usize] = true;
                let (ra, rb) = (find_root(&mut loop_of, a), find_root(&mut loop_of, b));
                loop_of[ra as usize] = rb;
                border.push((a, b));
            }
        }
        let mut hole_length = vec![0.0f32; n];
        for (a, b) in border {
            let root = find_root(&mut loop_of, a);
            hole_length[root as usize] +=
                self.positions[a as usize].distance(self.positions[b as usize]);
        }
        let mut vertices = 0i64;
        let (mut pieces, mut holes) = (0i64, 0i64);
        for v in 0..n as u32 {
            if !used[v as usize] {
                continue;
            }
            vertices += 1;
            pieces += i64::from(find_root(&mut piece_of, v) == v);
            holes += i64::from(on_border[v as usize] && find_root(&mut loop_of, v) == v);
        }
        let euler = vertices - edges + faces;
        Shape {
            handles: ((2 * pieces - holes - euler) / 2).max(0) as usize,
            pieces: pieces as usize,
            longest_hole: hole_length.iter().copied().fold(0.0, f32::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_counted_per_loop_through_the_solid() {
        use glam::Vec2;
        let torus = |p: Vec3, centre: Vec3| {
            let q = p - centre;
            (Vec2::new(q.x, q.z).length() - 1.0).hypot(q.y) - 0.35
        };
        let ball = |p: Vec3| p.length() - 1.0;
        let mesh = |f: &dyn Fn(Vec3) -> f32, hi: f32| {
            crate::volume::mesh_implicit(f, Vec3::splat(-1.5), Vec3::new(hi, 1.5, 1.5), 0.1)
        };
        assert_eq!(mesh(&ball, 1.5).handles(), 0);
        assert_eq!(mesh(&|p| torus(p, Vec3::ZERO), 1.5).handles(), 1);
        // Two tori side by side, apart: two pieces, two handles.
        let two = |p: Vec3| torus(p, Vec3::ZERO).min(torus(p, Vec3::new(3.0, 0.0, 0.0)));
        assert_eq!(mesh(&two, 4.5).handles(), 2);
        // A torus cut through across its tube, and a ball with a hole: none.
        let torus = mesh(&|p| torus(p, Vec3::ZERO), 1.5);
        let cut = torus.filter_vertices(|v| torus.positions[v as usize].x < 0.5);
        assert_eq!(cut.handles(), 0);
        let ball = mesh(&ball, 1.5);
        let holed = ball.filter_vertices(|v| ball.positions[v as usize].z < 0.8);
        assert_eq!(holed.handles(), 0);
    }
}
