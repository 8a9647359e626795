//! Centrelines: the centres of successive isolines along a limb (or the torso).
//!
//! A limb is cut by the isolines of a distance field that is zero at its end and
//! grows towards the body (the paper uses the geodesic distance from the limb's
//! extremity, which cuts the limb nearly at right angles). Each level gives one
//! [`Section`]: the length-weighted centre of its loops, and the perimeter and
//! circularity of the largest loop. Joined in order, the centres are the centreline.

use crate::isolines::{self, Isoline};
use crate::TriMesh;
use glam::Vec3;

/// One cut across a limb.
#[derive(Debug, Clone)]
pub struct Section {
    /// Value of the field (distance from the tip) at this cut.
    pub level: f32,
    pub centre: Vec3,
    /// Length of the longest loop at this level.
    pub perimeter: f32,
    /// 4πS/C² of the largest loop.
    pub circularity: f32,
    /// The loops themselves, kept for drawing.
    pub loops: Vec<Isoline>,
}

/// Sections from the tip towards the root.
#[derive(Debug, Clone, Default)]
pub struct Centreline {
    pub sections: Vec<Section>,
}

impl Centreline {
    pub fn points(&self) -> Vec<Vec3> {
        self.sections.iter().map(|s| s.centre).collect()
    }

    /// Index of the section whose level is nearest to `level`.
    pub fn nearest(&self, level: f32) -> Option<usize> {
        (0..self.sections.len()).min_by(|&a, &b| {
            (self.sections[a].level - level)
                .abs()
                .total_cmp(&(self.sections[b].level - level).abs())
        })
    }
}

/// Cut the region `triangles` by `field = k * step`, k = 1, 2, … up to `max_level`.
/// Levels whose loops are mostly open (they run into the region's border, or
/// through a defect of the surface) are skipped, as are levels with no loop.
pub fn trace(
    mesh: &TriMesh,
    field: &[f32],
    triangles: &[usize],
    step: f32,
    max_level: f32,
) -> Centreline {
    let mut sections = Vec::new();
    if !(step > 0.0) {
        return Centreline { sections };
    }
    // Bucket triangles by the levels they cross so each level scans only its own.
    let field_max = triangles
        .iter()
        .flat_map(|&t| mesh.triangles[t].map(|v| field[v as usize]))
        .filter(|x| x.is_finite())
        .fold(0.0f32, f32::max);
    let levels = (max_level.min(field_max) / step).floor() as usize;
    let mut by_level: Vec<Vec<usize>> = vec![Vec::new(); levels + 1];
    for &t in triangles {
        let values = mesh.triangles[t].map(|v| field[v as usize]);
        if !values.iter().all(|x| x.is_finite()) {
            continue;
        }
        let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let first = (lo / step).floor().max(0.0) as usize + 1;
        let last = ((hi / step).floor() as usize).min(levels);
        for bucket in &mut by_level[first.min(last + 1)..=last] {
            bucket.push(t);
        }
    }
    for (k, tris) in by_level.iter().enumerate().skip(1) {
        let level = k as f32 * step;
        let mut loops = isolines::extract(mesh, field, level, tris.iter().copied());
        // Open pieces are where the level runs into the region's border (near the
        // limb's root) or through a defect of the surface (a non-manifold edge).
        let total: f32 = loops.iter().map(|l| l.length()).sum();
        let open: f32 = loops.iter().filter(|l| !l.closed).map(|l| l.length()).sum();
        if open > 0.25 * total {
            continue;
        }
        loops.retain(|l| l.closed);
        if loops.is_empty() {
            continue;
        }
        sections.push(section(level, loops));
    }
    Centreline { sections }
}

pub(crate) fn section(level: f32, loops: Vec<Isoline>) -> Section {
    let lengths: Vec<f32> = loops.iter().map(|l| l.length()).collect();
    let total: f32 = lengths.iter().sum();
    let centre = if total > 0.0 {
        loops
            .iter()
            .zip(&lengths)
            .map(|(l, w)| l.centre() * *w)
            .sum::<Vec3>()
            / total
    } else {
        loops[0].centre()
    };
    let largest = (0..loops.len())
        .max_by(|&a, &b| lengths[a].total_cmp(&lengths[b]))
        .unwrap_or(0);
    let circularity = loops[largest].circularity();
    // The longest loop's length: on a body of nested shells (armour, joint
    // rings) the inner loops would add their own perimeters.
    let perimeter = lengths[largest];
    Section {
        level,
        centre,
        perimeter,
        circularity,
        loops,
    }
}

/// The torso's centreline from the head's distance field (`triangles`: the body
/// without the limbs). At each level it takes the centre of the longest closed
/// loop, as the paper does, unless that centre strays from the area-weighted
/// centroid of the surface in the band around the level by more than
/// `max_stray`: then the band centroid. On a clean closed surface the two agree;
/// on nested shells (armour over a body), open plates and non-manifold spots the
/// longest loop may circle a single plate, and the band centroid still sits
/// inside the trunk.
pub fn trace_torso(
    mesh: &TriMesh,
    from_head: &[f32],
    triangles: &[usize],
    step: f32,
    max_level: f32,
    max_stray: f32,
) -> Centreline {
    let levels = (max_level / step).floor() as usize;
    // Band k holds the surface with level in [(k - 0.5) step, (k + 0.5) step).
    let mut bands = vec![(Vec3::ZERO, 0.0f32); levels + 2];
    for &t in triangles {
        let tri = mesh.triangles[t];
        let f = tri.iter().map(|&v| from_head[v as usize]).sum::<f32>() / 3.0;
        if !f.is_finite() || f < 0.0 {
            continue;
        }
        let band = (f / step + 0.5) as usize;
        if band > levels + 1 {
            continue;
        }
        let area = mesh.triangle_area(tri);
        let centroid = tri
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .sum::<Vec3>()
            / 3.0;
        bands[band].0 += centroid * area;
        bands[band].1 += area;
    }
    let mut sections = Vec::new();
    for (k, &(sum, area)) in bands.iter().enumerate().take(levels + 1).skip(1) {
        let level = k as f32 * step;
        let band_centre = (area > 0.0).then(|| sum / area);
        let mut loops = isolines::extract(mesh, from_head, level, triangles.iter().copied());
        // Where the arms branch off, the cut runs into their regions: keep closed loops.
        loops.retain(|l| l.closed);
        loops.sort_by(|a, b| b.length().total_cmp(&a.length()));
        loops.truncate(1);
        let mut section = match (loops.is_empty(), band_centre) {
            (true, None) => continue,
            (true, Some(c)) => Section {
                level,
                centre: c,
                perimeter: 0.0,
                circularity: 0.0,
                loops,
            },
            (false, _) => section(level, loops),
        };
        if let Some(c) = band_centre {
            if section.centre.distance(c) > max_stray {
                section.centre = c;
            }
        }
        sections.push(section);
    }
    // Where an arm branches off, one level's centre can jump sideways. Each
    // centre is replaced by the medoid of its neighbourhood (the centre nearest
    // to all others within four levels): spikes drop out, and unlike a median
    // per coordinate it does not depend on how the input is oriented.
    let raw: Vec<Vec3> = sections.iter().map(|s| s.centre).collect();
    for (i, section) in sections.iter_mut().enumerate() {
        let window = &raw[i.saturating_sub(4)..(i + 5).min(raw.len())];
        let spread = |p: &Vec3| window.iter().map(|q| p.distance(*q)).sum::<f32>();
        if let Some(medoid) = window.iter().min_by(|a, b| spread(a).total_cmp(&spread(b))) {
            section.centre = *medoid;
        }
    }
    Centreline { sections }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume;

    #[test]
    fn a_capsule_has_a_straight_centreline_on_its_axis() {
        // Capsule along y from 0 to 1, radius 0.1; the field is the distance from its bottom tip.
        let capsule = |p: Vec3| {
            let y = p.y.clamp(0.0, 1.0);
            (p - Vec3::new(0.0, y, 0.0)).length() - 0.1
        };
        let mesh =
            volume::mesh_implicit(&capsule, Vec3::splat(-0.2), Vec3::new(0.2, 1.2, 0.2), 0.01);
        let tip = Vec3::new(0.0, -0.1, 0.0);
        let field: Vec<f32> = mesh.positions.iter().map(|p| p.distance(tip)).collect();
        let all: Vec<usize> = (0..mesh.triangles.len()).collect();
        let line = trace(&mesh, &field, &all, 0.05, 1.0);
        assert!(line.sections.len() >= 15);
        for s in &line.sections[4..] {
            assert!(
                Vec3::new(s.centre.x, 0.0, s.centre.z).length() < 0.01,
                "centre {:?}",
                s.centre
            );
            assert!(s.circularity > 0.9, "round section {}", s.circularity);
        }
    }
}
