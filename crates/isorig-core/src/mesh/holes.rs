//! Closing a surface's small holes.

use super::{edge, FastMap, FastSet, TriMesh};
use glam::Vec3;

impl TriMesh {
    /// The mesh with its small holes closed, how many were, and whether it is
    /// closed then: each loop of border edges (sides of one triangle only)
    /// shorter than `max_length` gets a fan of triangles from the centre of
    /// its vertices, facing the way the triangles round it do. A scan's holes
    /// (under a foot, in an armpit) let the outside into the voxel solid and
    /// keep the input from being used itself. A loop through a vertex with
    /// more than one border edge leaving it (where two holes touch) is left
    /// open.
    pub fn fill_holes(&self, max_length: f32) -> (Option<TriMesh>, usize, bool) {
        // Each side as its edge (lower, higher vertex) and, in the last bit,
        // whether the triangle runs it from the higher vertex; sorted, a
        // border edge is a run of one.
        let mut sides: Vec<u64> = self
            .triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let (lo, hi) = edge(a, b);
                    (u64::from(lo) << 33) | (u64::from(hi) << 1) | u64::from(a > b)
                })
            })
            .collect();
        sides.sort_unstable();
        let runs = sides.chunk_by(|a, b| a >> 1 == b >> 1);
        if runs.clone().all(|run| run.len() == 2) {
            return (None, 0, true);
        }
        let manifold = runs.clone().all(|run| run.len() <= 2);
        // The border half-edges, in the direction their triangle runs them.
        let mut next: FastMap<u32, u32> = FastMap::default();
        let mut forks = FastSet::default();
        for run in runs.filter(|run| run.len() == 1) {
            let (lo, hi) = ((run[0] >> 33) as u32, ((run[0] >> 1) & 0xffff_ffff) as u32);
            let (a, b) = if run[0] & 1 == 1 { (hi, lo) } else { (lo, hi) };
            if next.insert(a, b).is_some() {
                forks.insert(a);
            }
        }
        let mut filled: Option<TriMesh> = None;
        let mut count = 0;
        let mut open = 0;
        let mut done = FastSet::default();
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        for start in starts {
            if done.contains(&start) {
                continue;
            }
            let mut ring = vec![start];
            let mut v = start;
            let looped = loop {
                done.insert(v);
                let Some(&w) = next.get(&v) else { break false };
                if w == start {
                    break true;
                }
                if done.contains(&w) || ring.len() > next.len() {
                    break false;
                }
                ring.push(w);
                v = w;
            };
            let point = |v: u32| self.positions[v as usize];
            let length: f32 = (0..ring.len())
                .map(|i| point(ring[i]).distance(point(ring[(i + 1) % ring.len()])))
                .sum();
            let fillable = looped && ring.len() >= 3 && !ring.iter().any(|v| forks.contains(v));
            if !(fillable && length < max_length) {
                open += 1;
                continue;
            }
            let centre = ring.iter().map(|&v| point(v)).sum::<Vec3>() / ring.len() as f32;
            let filled = filled.get_or_insert_with(|| self.clone());
            let c = filled.positions.len() as u32;
            filled.positions.push(centre);
            for i in 0..ring.len() {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                filled.triangles.push([b, a, c]);
            }
            count += 1;
        }
        // Edges on three or more triangles leave it open too.
        (filled, count, open == 0 && manifold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::weld;

    #[test]
    fn small_holes_are_filled_facing_out() {
        use crate::volume::tests::{assert_closed, cube_shell, volume};
        // A unit cube of 4 × 4 quads a face, with a hole of 2 × 2 quads in
        // one face and of one quad in another.
        let holes = |face: usize, i: usize, j: usize| {
            (face == 1 && (1..3).contains(&i) && (1..3).contains(&j))
                || (face == 4 && i == 0 && j == 3)
        };
        let (mesh, _) = weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 4, &holes), 1e-6);
        assert!(!mesh.fill_holes(0.0).2, "open");
        let (filled, count, closed) = mesh.fill_holes(2.5);
        assert_eq!((count, closed), (2, true));
        let filled = filled.unwrap();
        assert_closed(&filled);
        assert!((volume(&filled) - 1.0).abs() < 1e-5, "{}", volume(&filled));
        // Holes 2 and 1 round; only the smaller is under 1.5.
        let (some, count, closed) = mesh.fill_holes(1.5);
        assert_eq!((count, closed), (1, false));
        let some = some.unwrap();
        assert_eq!(some.triangles.len(), mesh.triangles.len() + 4);
        // A closed mesh is left as it is.
        assert_eq!(filled.fill_holes(2.5), (None, 0, true));
    }
}
