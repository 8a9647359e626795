//! Cleaning a loaded mesh: welding coincident vertices, dropping degenerate
//! and duplicate faces and unused vertices, ranking the pieces by area.

use super::{FastMap, FastSet, LoadedMesh, TriMesh};
use crate::Error;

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

/// Weld and analyse a mesh given as arrays (the path for non-OBJ inputs).
pub fn clean(input: TriMesh) -> Result<LoadedMesh, Error> {
    input.validate()?;
    if input.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    let (lo, hi) = input.bounds();
    let diagonal = (hi - lo).length();
    if !(diagonal > 0.0) {
        return Err(Error::Degenerate("all vertices are at one point".into()));
    }
    // Seam duplicates are bit-identical or nearly so; 1e-6 of the size welds them
    // and leaves real, separate parts apart.
    let (welded, mut welded_from_input) = weld(&input, diagonal * 1e-6);
    if welded.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    // Vertices no triangle uses (left in many exported files) would each be a
    // piece of their own: they are dropped, and the input's map to the first.
    let mut used = vec![false; welded.positions.len()];
    for &v in welded.triangles.iter().flatten() {
        used[v as usize] = true;
    }
    let mesh = if used.iter().all(|&u| u) {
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
    };
    let (raw_component, count) = mesh.components();
    let mut area = vec![0.0f32; count];
    for t in &mesh.triangles {
        area[raw_component[t[0] as usize] as usize] += mesh.triangle_area(*t);
    }
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by(|&a, &b| area[b].total_cmp(&area[a]));
    let mut rank = vec![0u32; count];
    for (r, &c) in order.iter().enumerate() {
        rank[c] = r as u32;
    }
    let component = raw_component.iter().map(|&c| rank[c as usize]).collect();
    let component_area = order.iter().map(|&c| area[c]).collect();
    Ok(LoadedMesh {
        input_positions: input.positions,
        input_triangles: input.triangles,
        mesh,
        welded_from_input,
        component,
        component_area,
        main_filled: std::cell::OnceCell::new(),
        mesh_filled: std::cell::OnceCell::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn vertices_no_triangle_uses_are_dropped() {
        // A tetrahedron, with a stray vertex between its corners' indices.
        let mesh = TriMesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(5.0, 5.0, 5.0),
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
            ],
            triangles: vec![[0, 3, 2], [0, 2, 4], [0, 4, 3], [2, 3, 4]],
        };
        let loaded = clean(mesh.clone()).unwrap();
        assert_eq!(loaded.mesh.positions.len(), 4);
        assert_eq!(loaded.component_area.len(), 1, "one piece, not two");
        for (input, &welded) in loaded.welded_from_input.iter().enumerate() {
            let w = welded as usize;
            assert!(w < 4);
            if input != 1 {
                assert_eq!(loaded.mesh.positions[w], mesh.positions[input]);
            }
        }
    }
}
