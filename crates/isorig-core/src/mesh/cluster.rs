//! Simplifying a surface by vertex clustering.

use super::{FastMap, FastSet, TriMesh};
use glam::{Mat3, Vec3};

/// Simplify by vertex clustering: all vertices in one cubic cell of size `cell`
/// (axes of `frame`) merge into their mean; triangles that collapse are dropped.
/// Fast and good enough for a working surface made of marching-tetrahedra
/// triangles, which are several per cell.
pub fn cluster_vertices(mesh: &TriMesh, cell: f32, frame: Mat3) -> TriMesh {
    let to_local = frame.transpose();
    // Cells are laid out from the centre of the mesh's box in the frame, so that
    // mirroring an axis of the frame maps them onto themselves.
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &mesh.positions {
        let q = to_local * *p;
        lo = lo.min(q);
        hi = hi.max(q);
    }
    let centre = if lo.is_finite() {
        0.5 * (lo + hi)
    } else {
        Vec3::ZERO
    };
    let mut cluster_of: FastMap<(i32, i32, i32), u32> = FastMap::default();
    let mut sums: Vec<(Vec3, u32)> = Vec::new();
    let map: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let q = ((to_local * *p - centre) / cell + 0.5).floor();
            let key = (q.x as i32, q.y as i32, q.z as i32);
            let id = *cluster_of.entry(key).or_insert_with(|| {
                sums.push((Vec3::ZERO, 0));
                (sums.len() - 1) as u32
            });
            sums[id as usize].0 += *p;
            sums[id as usize].1 += 1;
            id
        })
        .collect();
    let positions = sums.iter().map(|(s, n)| *s / *n as f32).collect();
    let mut out = TriMesh {
        positions,
        triangles: Vec::new(),
    };
    let mut seen = FastSet::default();
    for t in &mesh.triangles {
        let c = t.map(|v| map[v as usize]);
        if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] {
            continue;
        }
        let mut key = c;
        key.sort_unstable();
        if seen.insert(key) {
            out.triangles.push(c);
        }
    }
    out
}
