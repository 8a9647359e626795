//! Skin weights by geodesic voxel binding (after Dionne & de Lasa 2013,
//! *Geodesic voxel binding for production character meshes*).
//!
//! A vertex should follow the bones it is close to *through the body*, not
//! through the air: a thigh vertex is near the other thigh in straight-line
//! distance, far from it inside the solid. So:
//!
//! 1. **Voxelise** the mesh (all pieces together) on a coarse grid laid out in
//!    its principal frame: every voxel a triangle passes through is solid, the
//!    outside is flood-filled from the grid border (6-connected), and what the
//!    flood does not reach is solid too. Armour shells, eyes and separate limb
//!    segments become one solid with the body they sit on.
//! 2. **Seed** each bone (a segment from a joint to one of its children; the
//!    joint owns it, and tips own none) into the solid voxels along it, each
//!    with its exact distance to the segment.
//! 3. **Propagate** each joint's distance through the solid with Dijkstra on the
//!    26-connected grid (steps of 1, √2, √3 voxels), never into the voxels
//!    nearest to a limb on another branch of the skeleton (two legs pressed
//!    together, a hand on a thigh), save for a blending band at a branch's root.
//! 4. **Read** each vertex's distance to every joint by trilinear interpolation
//!    of the voxel centres around it (solid ones only), so the weights vary
//!    smoothly inside a voxel.
//! 5. **Weigh** `w_j ∝ (d_min / d_j)^k` (k = 4 by default), keep the best four,
//!    subtract the fifth (so a joint leaves a vertex's top four with a weight
//!    of zero instead of a jump), and normalise.
//!
//! The cost does not grow with the mesh beyond rasterising its triangles and
//! reading each vertex: the grid is fixed (96 voxels along the longest side
//! by default), and one Dijkstra per joint runs over a few ten thousand solid
//! voxels. See `docs/skinning.md` for measurements and weaknesses.
//!
//! ```
//! use isorig_core::mannequin::{self, Pose, PoseName};
//! use isorig_core::skin::{skin_weights, Rig, SkinOptions};
//! let m = mannequin::build(&Pose::named(PoseName::T), 0.03);
//! let rig = Rig::canonical(&m.joints);
//! let skin = skin_weights(&m.mesh, &rig, &SkinOptions::default()).unwrap();
//! assert_eq!(skin.weights.len(), m.mesh.positions.len());
//! assert!(skin.weights.iter().all(|w| (w.iter().sum::<f32>() - 1.0).abs() < 1e-5));
//! ```

pub use crate::options::{SkinOptions, MAX_INFLUENCES};
use crate::skeleton::{JOINT_NAMES, JOINT_PARENTS};
use crate::voxel::{self, Grid, MAX_VOXELS};
use crate::{Error, TriMesh};
use glam::{Mat3, Vec3};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A joint's field enters a voxel that belongs to another branch of the
/// skeleton only near that branch's root (within this fraction of its first
/// bone) and where its own bones are at most `BRANCH_MARGIN` times as far as
/// the nearest bone (plus a voxel): the blending band between two limbs.
const BRANCH_ROOT: f32 = 0.3;
const BRANCH_MARGIN: f32 = 1.3;

/// One joint of a rig to bind to.
#[derive(Debug, Clone, PartialEq)]
pub struct RigJoint {
    pub name: String,
    /// Index of the parent in [`Rig::joints`]; always smaller than the joint's own.
    pub parent: Option<usize>,
    /// Bind-pose position, in the mesh's frame and units.
    pub position: Vec3,
}

/// A skeleton to bind a mesh to: joints, parents first. Each joint owns the
/// bones from it to its children; a joint without children (a tip) owns none
/// and gets no weight.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rig {
    pub joints: Vec<RigJoint>,
}

impl Rig {
    /// The 22 canonical joints ([`JOINT_NAMES`], their names and parents) at
    /// `positions`.
    pub fn canonical(positions: &[Vec3; 22]) -> Rig {
        let joints = JOINT_NAMES
            .iter()
            .zip(JOINT_PARENTS.iter())
            .zip(positions.iter())
            .map(|((name, parent), p)| RigJoint {
                name: name.to_string(),
                parent: parent.and_then(|n| JOINT_NAMES.iter().position(|m| *m == n)),
                position: *p,
            })
            .collect();
        Rig { joints }
    }

    /// Index of the joint called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Check that there is exactly one root, parents come before their
    /// children, and every position is finite.
    pub fn validate(&self) -> Result<(), Error> {
        if self.joints.is_empty() {
            return Err(Error::BadOption("the rig has no joints".into()));
        }
        if self.joints.len() > u16::MAX as usize {
            return Err(Error::BadOption(format!(
                "the rig has {} joints, more than {}",
                self.joints.len(),
                u16::MAX
            )));
        }
        let roots = self.joints.iter().filter(|j| j.parent.is_none()).count();
        if roots != 1 || self.joints[0].parent.is_some() {
            return Err(Error::BadOption(format!(
                "the rig must have one root joint, first; it has {roots}"
            )));
        }
        for (i, j) in self.joints.iter().enumerate() {
            if j.parent.is_some_and(|p| p >= i) {
                return Err(Error::BadOption(format!(
                    "joint '{}' comes before its parent",
                    j.name
                )));
            }
            if !j.position.is_finite() {
                return Err(Error::BadOption(format!(
                    "joint '{}' has a NaN or infinite position",
                    j.name
                )));
            }
        }
        Ok(())
    }

    /// The bones: (owning joint, start, end), one per joint that has a parent.
    pub fn bones(&self) -> Vec<(usize, Vec3, Vec3)> {
        self.joints
            .iter()
            .filter_map(|j| j.parent.map(|p| (p, self.joints[p].position, j.position)))
            .collect()
    }
}

/// Per-vertex skin weights: up to four (joint, weight) pairs, heaviest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SkinWeights {
    /// Joint indices into [`Rig::joints`]; unused slots are 0 with weight 0.
    pub joints: Vec<[u16; 4]>,
    /// Non-negative, summing to 1 (in f32) for every vertex.
    pub weights: Vec<[f32; 4]>,
    /// Voxel grid size used.
    pub grid: [usize; 3],
    /// Solid voxels.
    pub solid_voxels: usize,
    /// Vertices that no joint's field reached (pieces apart from the body),
    /// bound by straight-line distance instead.
    pub unreached: usize,
}

impl SkinWeights {
    /// The weight vertex `v` takes from joint `joint` (0 if none).
    pub fn weight(&self, v: usize, joint: usize) -> f32 {
        self.joints[v]
            .iter()
            .zip(self.weights[v].iter())
            .filter(|(j, _)| **j as usize == joint)
            .map(|(_, w)| *w)
            .sum()
    }

    /// The same weights for a new vertex list whose vertex `i` is old vertex `source[i]`.
    pub fn remap(&self, source: &[u32]) -> SkinWeights {
        self.remap_each(source.iter().copied())
    }

    /// [`SkinWeights::remap`], the old vertices given one by one (no list
    /// of them is made: on a large mesh it is a fifth of the weights' size).
    pub fn remap_each(&self, source: impl ExactSizeIterator<Item = u32>) -> SkinWeights {
        let mut joints = Vec::with_capacity(source.len());
        let mut weights = Vec::with_capacity(source.len());
        for s in source {
            joints.push(self.joints[s as usize]);
            weights.push(self.weights[s as usize]);
        }
        SkinWeights {
            joints,
            weights,
            grid: self.grid,
            solid_voxels: self.solid_voxels,
            unreached: self.unreached,
        }
    }
}

/// The solid voxels of a mesh, in its principal frame.
struct Solid {
    frame: Mat3,
    grid: Grid,
    /// Grid index → solid index, or `u32::MAX` outside.
    solid_of: Vec<u32>,
    /// Solid index → grid index.
    cells: Vec<u32>,
}

impl Solid {
    fn build(mesh: &TriMesh, resolution: usize) -> Result<Solid, Error> {
        let frame = mesh.principal_frame();
        let to_local = frame.transpose();
        let local: Vec<Vec3> = mesh.positions.iter().map(|&p| to_local * p).collect();
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &local {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let longest = (hi - lo).max_element();
        if !(longest > 0.0) || !longest.is_finite() {
            return Err(Error::Degenerate("all vertices are at one point".into()));
        }
        let cell = longest / resolution as f32;
        let grid = Grid::around(lo, hi, cell).map_err(|total| {
            Error::BadOption(format!(
                "a skinning grid of {resolution} voxels along this mesh needs {} M voxels, more than {} M",
                total >> 20,
                MAX_VOXELS >> 20
            ))
        })?;
        // Every voxel a triangle passes through is a wall (see
        // `Grid::mark_dense` for why this marking); marks are kept one
        // voxel off the border, so the flood goes round everything.
        // 0 unknown, 1 surface, 2 outside.
        let points: Vec<Vec3> = local.iter().map(|&p| (p - grid.origin) / cell).collect();
        let mut state = grid.mark_dense(&points, &mesh.triangles, 1);
        voxel::flood_outside(&mut state, grid.dims);
        let mut solid_of = vec![u32::MAX; grid.len()];
        let mut cells = Vec::new();
        for (g, s) in state.iter().enumerate() {
            if *s != 2 {
                solid_of[g] = cells.len() as u32;
                cells.push(g as u32);
            }
        }
        Ok(Solid {
            frame,
            grid,
            solid_of,
            cells,
        })
    }

    /// World position of a voxel centre.
    fn centre(&self, g: usize) -> Vec3 {
        let (x, y, z) = self.grid.coords(g);
        let Grid { origin, cell, .. } = self.grid;
        self.frame * (origin + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * cell)
    }

    /// The 26 neighbour offsets in grid index and their lengths in voxels.
    fn neighbours(&self) -> Vec<(isize, f32)> {
        let [nx, ny, _] = self.grid.dims;
        let mut out = Vec::with_capacity(26);
        for dz in -1isize..=1 {
            for dy in -1isize..=1 {
                for dx in -1isize..=1 {
                    if dx == 0 && dy == 0 && dz == 0 {
                        continue;
                    }
                    let len = ((dx * dx + dy * dy + dz * dz) as f32).sqrt();
                    out.push((dx + nx as isize * (dy + ny as isize * dz), len));
                }
            }
        }
        out
    }

    /// Distance through the solid from the bones in `segments`, per solid voxel
    /// (infinite where not reached), in the mesh's units.
    fn distance_field(
        &self,
        segments: &[(Vec3, Vec3)],
        offsets: &[(isize, f32)],
        allowed: &dyn Fn(u32, f32) -> bool,
    ) -> Vec<f32> {
        let n = self.cells.len();
        let mut dist = vec![f32::INFINITY; n];
        if segments.is_empty() || n == 0 {
            return dist;
        }
        // Seed the voxels along the bones with their exact distance. A bone
        // that leaves the solid (a joint placed outside) is seeded at the
        // voxels nearest to it, so it still has a field.
        let exact: Vec<f32> = self
            .cells
            .iter()
            .map(|&g| {
                let c = self.centre(g as usize);
                segments
                    .iter()
                    .map(|&(a, b)| segment_distance(c, a, b))
                    .fold(f32::INFINITY, f32::min)
            })
            .collect();
        let nearest = exact.iter().copied().fold(f32::INFINITY, f32::min);
        let reach = nearest + 0.9 * self.grid.cell;
        let mut heap = BinaryHeap::new();
        for (s, &d) in exact.iter().enumerate() {
            if d <= reach {
                dist[s] = d;
                heap.push(Reverse((d.to_bits(), s as u32)));
            }
        }
        let steps: Vec<(isize, f32)> = offsets
            .iter()
            .map(|&(o, len)| (o, len * self.grid.cell))
            .collect();
        while let Some(Reverse((bits, s))) = heap.pop() {
            let d = f32::from_bits(bits);
            if d > dist[s as usize] {
                continue;
            }
            let g = self.cells[s as usize] as isize;
            for &(o, len) in &steps {
                // Solid voxels never touch the grid border (the padding is
                // outside), so every neighbour index is in range.
                let t = self.solid_of[(g + o) as usize];
                if t == u32::MAX || !allowed(t, exact[t as usize]) {
                    continue;
                }
                let nd = d + len;
                if nd < dist[t as usize] {
                    dist[t as usize] = nd;
                    heap.push(Reverse((nd.to_bits(), t)));
                }
            }
        }
        dist
    }

    /// The solid voxel centres around `p` and their trilinear weights.
    fn corners(&self, p: Vec3) -> ([(u32, f32); 8], usize) {
        let g = (self.frame.transpose() * p - self.grid.origin) / self.grid.cell - 0.5;
        let base = g.floor();
        let f = g - base;
        let [nx, ny, nz] = self.grid.dims;
        let mut out = [(0u32, 0.0f32); 8];
        let mut count = 0;
        for k in 0..8 {
            let (dx, dy, dz) = (k & 1, (k >> 1) & 1, (k >> 2) & 1);
            let x = base.x as isize + dx as isize;
            let y = base.y as isize + dy as isize;
            let z = base.z as isize + dz as isize;
            if x < 0 || y < 0 || z < 0 || x >= nx as isize || y >= ny as isize || z >= nz as isize {
                continue;
            }
            let s = self.solid_of[x as usize + nx * (y as usize + ny * z as usize)];
            if s == u32::MAX {
                continue;
            }
            let w = if dx == 1 { f.x } else { 1.0 - f.x }
                * if dy == 1 { f.y } else { 1.0 - f.y }
                * if dz == 1 { f.z } else { 1.0 - f.z };
            out[count] = (s, w.max(1e-6));
            count += 1;
        }
        (out, count)
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// Skin weights of every vertex of `mesh` (unused vertices included) to the
/// joints of `rig`, by geodesic voxel binding (see the module notes).
pub fn skin_weights(
    mesh: &TriMesh,
    rig: &Rig,
    options: &SkinOptions,
) -> Result<SkinWeights, Error> {
    options.validate()?;
    rig.validate()?;
    mesh.validate()?;
    if mesh.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    let solid = Solid::build(mesh, options.resolution)?;

    // Each joint's bones, and its distance field.
    let bones = rig.bones();
    let owners: Vec<usize> = {
        let mut o: Vec<usize> = bones.iter().map(|b| b.0).collect();
        o.sort_unstable();
        o.dedup();
        o
    };
    let fields = joint_fields(&solid, rig, &bones, &owners);

    let tiny = 0.05 * solid.grid.cell;
    let soft2 = (options.softness_voxels * solid.grid.cell).powi(2);
    let keep = options.max_influences;
    let mut out = SkinWeights {
        joints: Vec::with_capacity(mesh.positions.len()),
        weights: Vec::with_capacity(mesh.positions.len()),
        grid: solid.grid.dims,
        solid_voxels: solid.cells.len(),
        unreached: 0,
    };
    let mut dist = vec![0.0f32; owners.len()];
    let mut ranked: Vec<(f32, usize)> = Vec::with_capacity(owners.len());
    for &p in &mesh.positions {
        let (corners, count) = solid.corners(p);
        let mut reached = false;
        for (d, field) in dist.iter_mut().zip(&fields) {
            let (mut sum, mut wsum) = (0.0f32, 0.0f32);
            for &(s, w) in &corners[..count] {
                let v = field[s as usize];
                if v.is_finite() {
                    sum += v * w;
                    wsum += w;
                }
            }
            *d = if wsum > 0.0 {
                reached = true;
                sum / wsum
            } else {
                f32::INFINITY
            };
        }
        if !reached {
            // A piece apart from everything the bones pass through.
            out.unreached += 1;
            for (d, &j) in dist.iter_mut().zip(&owners) {
                *d = bones
                    .iter()
                    .filter(|b| b.0 == j)
                    .map(|b| segment_distance(p, b.1, b.2))
                    .fold(f32::INFINITY, f32::min);
            }
        }
        for d in dist.iter_mut() {
            *d = (*d * *d + soft2).sqrt().max(tiny);
        }
        let nearest = dist.iter().copied().fold(f32::INFINITY, f32::min);
        ranked.clear();
        for (k, &d) in dist.iter().enumerate() {
            if d.is_finite() {
                let w = (nearest / d).powf(options.falloff);
                ranked.push((w, owners[k]));
            }
        }
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (joints, weights) = normalise_top(&ranked, keep);
        out.joints.push(joints);
        out.weights.push(weights);
    }
    Ok(out)
}

/// Each joint's distance field through `solid` from its bones (`owners`
/// lists the joints that own any of `bones`, in order).
fn joint_fields(
    solid: &Solid,
    rig: &Rig,
    bones: &[(usize, Vec3, Vec3)],
    owners: &[usize],
) -> Vec<Vec<f32>> {
    let offsets = solid.neighbours();
    // Each solid voxel belongs to the bone nearest to it in a straight line.
    // A joint's field never enters the voxels of a joint on another branch of
    // the skeleton (neither its ancestor nor its descendant): where two limbs
    // touch (thighs pressed together, a hand resting on a thigh), the solid
    // joins them, and without this the one would take weight from the other.
    // Only near the root of a branch (the top 30 % of each thigh, by the
    // crotch) may a field reach in where its own bones are nearly as near,
    // so the two sides blend there instead of meeting at a hard seam.
    struct Nearest {
        owner: usize,
        distance: f32,
        /// Where along the bone, 0 at its joint.
        along: f32,
        /// The joint the bone's owner hangs from.
        parent: Option<usize>,
    }
    let nearest: Vec<Nearest> = solid
        .cells
        .iter()
        .map(|&g| {
            let c = solid.centre(g as usize);
            bones
                .iter()
                .map(|&(owner, a, b)| {
                    let ab = b - a;
                    let along = ((c - a).dot(ab) / ab.length_squared().max(f32::MIN_POSITIVE))
                        .clamp(0.0, 1.0);
                    Nearest {
                        owner: owners.binary_search(&owner).unwrap_or(0),
                        distance: c.distance(a + ab * along),
                        along,
                        parent: rig.joints[owner].parent,
                    }
                })
                .min_by(|a, b| a.distance.total_cmp(&b.distance))
                .unwrap_or(Nearest {
                    owner: 0,
                    distance: f32::INFINITY,
                    along: 0.0,
                    parent: None,
                })
        })
        .collect();
    let is_ancestor = |a: usize, mut b: usize| {
        while let Some(p) = rig.joints[b].parent {
            if p == a {
                return true;
            }
            b = p;
        }
        false
    };
    let related: Vec<Vec<bool>> = owners
        .iter()
        .map(|&a| {
            owners
                .iter()
                .map(|&b| a == b || is_ancestor(a, b) || is_ancestor(b, a))
                .collect()
        })
        .collect();
    owners
        .iter()
        .enumerate()
        .map(|(k, &j)| {
            let segments: Vec<(Vec3, Vec3)> = bones
                .iter()
                .filter(|b| b.0 == j)
                .map(|b| (b.1, b.2))
                .collect();
            let allowed = |voxel: u32, own: f32| {
                let n = &nearest[voxel as usize];
                related[k][n.owner]
                    || (n.along < BRANCH_ROOT
                        && n.parent.is_some_and(|p| p == j || is_ancestor(p, j))
                        && own <= BRANCH_MARGIN * n.distance + solid.grid.cell)
            };
            solid.distance_field(&segments, &offsets, &allowed)
        })
        .collect()
}

/// Keep the `keep` heaviest of `ranked` (sorted heaviest first), less the next
/// one's weight so a joint enters or leaves with weight zero, and normalise so
/// the weights sum to 1 in f32.
fn normalise_top(ranked: &[(f32, usize)], keep: usize) -> ([u16; 4], [f32; 4]) {
    let mut joints = [0u16; 4];
    let mut weights = [0.0f32; 4];
    if ranked.is_empty() {
        weights[0] = 1.0;
        return (joints, weights);
    }
    let next = ranked.get(keep).map_or(0.0, |r| r.0);
    let n = ranked.len().min(keep);
    let mut total = 0.0f32;
    for k in 0..n {
        let w = (ranked[k].0 - next).max(0.0);
        joints[k] = ranked[k].1 as u16;
        weights[k] = w;
        total += w;
    }
    if !(total > 0.0) {
        // Several joints tied at the top: share equally.
        let tied = ranked
            .iter()
            .take(n)
            .filter(|r| r.0 >= ranked[0].0)
            .count()
            .max(1);
        for (k, w) in weights.iter_mut().enumerate() {
            *w = if k < tied { 1.0 } else { 0.0 };
        }
        total = tied as f32;
    }
    for w in weights.iter_mut() {
        *w /= total;
    }
    // Tiny weights are dropped (and their slot cleared, as glTF asks of unused
    // slots), and the heaviest takes up the rounding so the sum is 1 in f32.
    for k in 1..4 {
        if weights[k] < 1e-4 {
            weights[k] = 0.0;
            joints[k] = 0;
        }
    }
    let rest: f32 = weights[1..].iter().sum();
    weights[0] = 1.0 - rest;
    (joints, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed square bar of `n` unit cubes along x, with a ring of vertices
    /// at each integer x.
    fn bar(n: usize) -> TriMesh {
        let mut m = TriMesh::default();
        let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
        for i in 0..=n {
            for (y, z) in corners {
                m.positions.push(Vec3::new(i as f32, y, z));
            }
        }
        for i in 0..n as u32 {
            for k in 0..4u32 {
                let (a, b) = (4 * i + k, 4 * i + (k + 1) % 4);
                m.triangles.push([a, a + 4, b + 4]);
                m.triangles.push([a, b + 4, b]);
            }
        }
        let last = 4 * n as u32;
        m.triangles.push([0, 2, 1]);
        m.triangles.push([0, 3, 2]);
        m.triangles.push([last, last + 1, last + 2]);
        m.triangles.push([last, last + 2, last + 3]);
        m
    }

    fn chain(points: &[Vec3]) -> Rig {
        Rig {
            joints: points
                .iter()
                .enumerate()
                .map(|(i, p)| RigJoint {
                    name: format!("j{i}"),
                    parent: i.checked_sub(1),
                    position: *p,
                })
                .collect(),
        }
    }

    #[test]
    fn weights_follow_the_nearer_bone_along_a_bar() {
        let mesh = bar(8);
        let rig = chain(&[
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(8.0, 0.0, 0.0),
        ]);
        let options = SkinOptions {
            resolution: 32,
            ..SkinOptions::default()
        };
        let skin = skin_weights(&mesh, &rig, &options).unwrap();
        assert_eq!(skin.unreached, 0);
        for (v, p) in mesh.positions.iter().enumerate() {
            let total: f32 = skin.weights[v].iter().sum();
            assert!((total - 1.0).abs() < 1e-6);
            // The tip joint j2 owns no bone.
            assert_eq!(skin.weight(v, 2), 0.0);
            if (p.x - 4.0).abs() > 1.5 {
                let expected = if p.x < 4.0 { 0 } else { 1 };
                assert!(skin.weight(v, expected) > 0.95, "{p} {:?}", skin.weights[v]);
            }
            if p.x == 4.0 {
                assert!(
                    (skin.weight(v, 0) - 0.5).abs() < 0.1,
                    "{p} {:?}",
                    skin.weights[v]
                );
            }
        }
    }

    #[test]
    fn a_piece_apart_is_bound_by_straight_distance() {
        let mut mesh = bar(4);
        let far = bar(1);
        let base = mesh.positions.len() as u32;
        mesh.positions
            .extend(far.positions.iter().map(|p| *p + Vec3::new(0.0, 5.0, 0.0)));
        mesh.triangles
            .extend(far.triangles.iter().map(|t| t.map(|v| v + base)));
        let rig = chain(&[
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 0.0),
        ]);
        let skin = skin_weights(&mesh, &rig, &SkinOptions::default()).unwrap();
        assert_eq!(skin.unreached, 8);
        let v = mesh.positions.len() - 8;
        assert!(skin.weight(v, 0) > skin.weight(v, 1));
    }

    #[test]
    fn top_four_leave_smoothly() {
        let ranked = [(1.0, 3), (0.5, 1), (0.3, 2), (0.2, 7), (0.2, 5)];
        let (j, w) = normalise_top(&ranked, 4);
        assert_eq!(j[0], 3);
        // The fourth equals the fifth: it enters with weight zero, slot cleared.
        assert_eq!((j[3], w[3]), (0, 0.0));
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-7);
        let (j, w) = normalise_top(&[(1.0, 2), (1.0, 4)], 1);
        assert_eq!((j[0], w[0]), (2, 1.0));
    }

    #[test]
    fn bad_rigs_and_options_are_refused() {
        let mesh = bar(2);
        let mut rig = chain(&[Vec3::ZERO, Vec3::X]);
        rig.joints[0].parent = Some(1);
        assert!(skin_weights(&mesh, &rig, &SkinOptions::default()).is_err());
        let rig = chain(&[Vec3::ZERO, Vec3::X]);
        let options = SkinOptions {
            max_influences: 5,
            ..SkinOptions::default()
        };
        assert!(skin_weights(&mesh, &rig, &options).is_err());
    }
}
