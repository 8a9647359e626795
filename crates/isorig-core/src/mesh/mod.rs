//! Triangle meshes and what is done to them once loaded: welding seams,
//! counting pieces and handles, filling small holes, the principal frame,
//! vertex clustering, and joining separate pieces (the loading itself is in
//! [`crate::input`]).
//!
//! The files, by topic: `clean` (welding, unused vertices), `topology`
//! (edges, pieces, handles, borders), `holes` (filling small holes), `frame`
//! (principal axes), `cluster` (vertex clustering), `pieces` (joining and
//! cutting separate pieces), and the `hash` and `union_find` helpers the
//! others share.

use crate::Error;
use glam::Vec3;

mod clean;
mod cluster;
mod frame;
mod hash;
mod holes;
mod pieces;
mod topology;
mod union_find;

pub(crate) use clean::drop_unused_vertices;
pub use clean::weld;
pub use cluster::cluster_vertices;
pub use hash::{FastHasher, FastMap, FastSet};
pub use pieces::{
    largest_group_share, link_apart, proximity_bridges, seams, sheets, similar_figures,
    tree_of_pieces, SHEET_THICKNESS, SIMILAR_FIGURE, SIMILAR_SIZE,
};
pub(crate) use topology::edge;
pub use topology::{Shape, Topology};
pub(crate) use union_find::find_root;

/// Plain triangle mesh: positions and counter-clockwise triangles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }

    pub fn triangle_area(&self, t: [u32; 3]) -> f32 {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        0.5 * (b - a).cross(c - a).length()
    }

    pub fn area(&self) -> f32 {
        self.triangles.iter().map(|t| self.triangle_area(*t)).sum()
    }

    /// Mean edge length over all triangle edges.
    pub fn mean_edge_length(&self) -> f32 {
        if self.triangles.is_empty() {
            return 0.0;
        }
        let mut sum = 0.0f64;
        for t in &self.triangles {
            for k in 0..3 {
                let a = self.positions[t[k] as usize];
                let b = self.positions[t[(k + 1) % 3] as usize];
                sum += a.distance(b) as f64;
            }
        }
        (sum / (3 * self.triangles.len()) as f64) as f32
    }

    /// The mesh as OBJ text: its vertices, then its triangles (1-based).
    pub fn to_obj(&self) -> String {
        use std::fmt::Write as _;
        let mut obj = String::new();
        for p in &self.positions {
            let _ = writeln!(obj, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &self.triangles {
            let _ = writeln!(obj, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        obj
    }

    /// The sub-mesh of the triangles whose vertices satisfy `keep`, compacted.
    pub fn filter_vertices(&self, keep: impl Fn(u32) -> bool) -> TriMesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = TriMesh::default();
        for t in &self.triangles {
            if !t.iter().all(|&v| keep(v)) {
                continue;
            }
            let nt = t.map(|v| {
                if remap[v as usize] == u32::MAX {
                    remap[v as usize] = out.positions.len() as u32;
                    out.positions.push(self.positions[v as usize]);
                }
                remap[v as usize]
            });
            out.triangles.push(nt);
        }
        out
    }

    /// Check that every coordinate is finite and every index is in range.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::NonFiniteVertex(i + 1));
        }
        let n = self.positions.len() as u32;
        if let Some(t) = self.triangles.iter().find(|t| t.iter().any(|&v| v >= n)) {
            return Err(Error::BadIndex(format!(
                "triangle {t:?} but only {n} vertices"
            )));
        }
        Ok(())
    }
}
