//! Flat pieces larger than the figure (a ground quad under it, a backdrop
//! behind it) are left out of the mesh the stages see: ranked by area they
//! would be the main piece, and the figure a piece apart from them.

use crate::mesh::{sheets, TriMesh};
use glam::Vec3;

/// What was left out of the mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LeftOut {
    /// How many flat pieces.
    pub pieces: usize,
    /// Their share of the welded mesh's area.
    pub share: f32,
    /// The input vertices they hold (their normals come from their own
    /// triangles in the export).
    pub input_vertices: Vec<u32>,
}

/// The mesh without the sheets that are larger than its largest piece with
/// a thickness (`component` and `area` rank the pieces by area, largest
/// first), `welded_from_input` mapped to it, and what was left out; `None`
/// when no sheet outranks a solid piece, or there is none. The input
/// vertices left out map to the kept vertex nearest the kept pieces' centre,
/// so a rig binds them with the trunk.
pub(super) fn without_large_sheets(
    mesh: &TriMesh,
    component: &[u32],
    area: &[f32],
    welded_from_input: &mut [u32],
) -> Option<(TriMesh, LeftOut)> {
    let flat = sheets(&mesh.positions, component, area.len());
    let first_solid = flat.iter().position(|&f| !f)?;
    if first_solid == 0 {
        return None;
    }
    // Pieces are ranked by area: those before the first solid are the sheets
    // larger than it.
    let dropped = |v: usize| (component[v] as usize) < first_solid;
    let mut kept_as = vec![u32::MAX; mesh.positions.len()];
    let mut out = TriMesh::default();
    for (v, p) in mesh.positions.iter().enumerate() {
        if !dropped(v) {
            kept_as[v] = out.positions.len() as u32;
            out.positions.push(*p);
        }
    }
    out.triangles = mesh
        .triangles
        .iter()
        .filter(|t| !dropped(t[0] as usize))
        .map(|t| t.map(|v| kept_as[v as usize]))
        .collect();
    let centre = out.positions.iter().copied().sum::<Vec3>() / out.positions.len().max(1) as f32;
    let nearest = out
        .positions
        .iter()
        .enumerate()
        .min_by(|a, b| {
            a.1.distance_squared(centre)
                .total_cmp(&b.1.distance_squared(centre))
        })
        .map_or(0, |(i, _)| i as u32);
    let mut input_vertices = Vec::new();
    for (i, w) in welded_from_input.iter_mut().enumerate() {
        *w = match kept_as[*w as usize] {
            u32::MAX => {
                input_vertices.push(i as u32);
                nearest
            }
            k => k,
        };
    }
    let total: f32 = area.iter().sum();
    let share = area[..first_solid].iter().sum::<f32>() / total.max(f32::MIN_POSITIVE);
    Some((
        out,
        LeftOut {
            pieces: first_solid,
            share,
            input_vertices,
        },
    ))
}

impl LeftOut {
    /// The warning the skeleton carries.
    pub fn warning(&self) -> String {
        format!(
            "{:.0} % of the surface is {} flat piece{} larger than the figure (a ground or a backdrop?), not connected to it, and was left out",
            100.0 * self.share,
            self.pieces,
            if self.pieces == 1 { "" } else { "s" }
        )
    }
}
