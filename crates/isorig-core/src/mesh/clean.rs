//! Cleaning steps of a loaded mesh: welding coincident vertices (dropping
//! the degenerate and duplicate faces that leaves) and dropping the vertices
//! no triangle uses. [`crate::input::clean`] runs them.

use super::{FastMap, FastSet, TriMesh};

/// Weld vertices closer than `tolerance`, drop degenerate and duplicate triangles.
/// Returns the welded mesh and, for each input vertex, its welded vertex.
pub fn weld(input: &TriMesh, tolerance: f32) -> (TriMesh, Vec<u32>) {
    // Cells twice the tolerance: a point within the tolerance of p lies in p's
    // cell or in the neighbour towards p's nearer face on each axis (8 cells).
    let cell = (2.0 * tolerance).max(f32::MIN_POSITIVE);
    let mut grid: FastMap<(i64, i64, i64), u32> = FastMap::default();
    grid.reserve(input.positions.len());
    let mut welded = TriMesh::default();
    let mut map = Vec::with_capacity(input.positions.len());
    for p in &input.positions {
        let q = *p / cell;
        let base = q.floor();
        let toward = (q - base)
            .to_array()
            .map(|f| if f < 0.5 { -1i64 } else { 1 });
        let (kx, ky, kz) = (base.x as i64, base.y as i64, base.z as i64);
        let mut found = None;
        'search: for dx in [0, toward[0]] {
            for dy in [0, toward[1]] {
                for dz in [0, toward[2]] {
                    if let Some(&w) = grid.get(&(kx + dx, ky + dy, kz + dz)) {
                        if welded.positions[w as usize].distance(*p) <= tolerance {
                            found = Some(w);
                            break 'search;
                        }
                    }
                }
            }
        }
        let w = found.unwrap_or_else(|| {
            let w = welded.positions.len() as u32;
            welded.positions.push(*p);
            // A second distinct vertex in an occupied cell keeps the first as the
            // cell's representative; it can still be found by its own position.
            grid.entry((kx, ky, kz)).or_insert(w);
            w
        });
        map.push(w);
    }
    let mut seen = FastSet::default();
    for t in &input.triangles {
        let wt = t.map(|v| map[v as usize]);
        if wt[0] == wt[1] || wt[1] == wt[2] || wt[0] == wt[2] {
            continue;
        }
        if welded.triangle_area(wt) <= 0.0 {
            continue;
        }
        let mut sorted = wt;
        sorted.sort_unstable();
        if seen.insert(sorted) {
            welded.triangles.push(wt);
        }
    }
    (welded, map)
}

/// `welded` without the vertices no triangle uses, with `welded_from_input`
/// (each input vertex's welded vertex) mapped to the vertices kept.
pub(crate) fn drop_unused_vertices(welded: TriMesh, welded_from_input: &mut [u32]) -> TriMesh {
    // Vertices no triangle uses (left in many exported files) would each be a
    // piece of their own: they are dropped, and the input's map to the first.
    let mut used = vec![false; welded.positions.len()];
    for &v in welded.triangles.iter().flatten() {
        used[v as usize] = true;
    }
    if used.iter().all(|&u| u) {
        welded
    } else {
        let mut kept_as = vec![0u32; used.len()];
        let mut positions = Vec::new();
        for (v, _) in used.iter().enumerate().filter(|(_, &u)| u) {
            kept_as[v] = positions.len() as u32;
            positions.push(welded.positions[v]);
        }
        for w in welded_from_input.iter_mut() {
            *w = kept_as[*w as usize];
        }
        TriMesh {
            positions,
            triangles: welded
                .triangles
                .iter()
                .map(|t| t.map(|v| kept_as[v as usize]))
                .collect(),
        }
    }
}
