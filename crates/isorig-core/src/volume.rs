//! Implicit surfaces and a watertight "solid proxy" of many-piece meshes.
//!
//! The later stages (geodesics, isolines) need one closed, connected surface.
//! Real characters are often not that: armour shells, separate limb segments,
//! eyes and teeth inside the head, small gaps and holes in scans. This module
//! turns such a mesh into a volume and back into a single closed surface:
//!
//! 1. the triangles are rasterised into a voxel grid laid out along a given
//!    frame (so that the result turns with the input);
//! 2. a morphological *closing* (dilate, fill, erode) bridges gaps between the
//!    pieces and plugs small holes without making the body fatter;
//! 3. the outside is flood-filled from the grid border, and everything it does
//!    not reach is solid (inner pieces such as eyes disappear into the solid);
//! 4. the occupancy is blurred into a smooth scalar field and its 0.5 level set
//!    is meshed.
//!
//! The grid, the marking of triangles, the flood fill and the morphology are
//! [`crate::voxel`]'s, shared with the skin binding.
//!
//! The mesher is marching tetrahedra on the 6-tetrahedra (Kuhn / Freudenthal)
//! split of each grid cube. Every cube is split the same way (all tetrahedra
//! share the cube's main diagonal), so the split is consistent across cube faces
//! and the output is watertight and edge-manifold by construction: each grid
//! edge crossed by the surface carries exactly one vertex, shared by all the
//! triangles around it. Samples are classified as inside when strictly
//! negative, which is the "perturb zero to a tiny positive value" rule, so no
//! vertex ever sits on a sample and no case is ambiguous.
//!
//! Why not a crate: the isosurface crates on crates.io that build for wasm32
//! (naive surface nets, for one) can put four quads on one edge where a cube
//! face is ambiguous; the isoline tracer needs every edge shared by two
//! triangles, which this split guarantees in about a hundred lines.

use crate::voxel::{self, Grid};
use crate::{Error, TriMesh};
use glam::{Mat3, Vec3};

pub use crate::voxel::MAX_VOXELS;

/// The six tetrahedra of a cube, as cube corners (corner `k` is at offset
/// `(k & 1, (k >> 1) & 1, (k >> 2) & 1)`). Each is the monotone path
/// 0 → e_a → e_a + e_b → 7 for a permutation (a, b, c) of the axes, listed with
/// positive orientation: det(v1 - v0, v2 - v0, v3 - v0) > 0.
const TETS: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 5, 1, 7],
    [0, 3, 2, 7],
    [0, 6, 4, 7],
];

/// For each tetrahedron vertex `i`, an even permutation of (0, 1, 2, 3) that
/// starts with `i` (so it keeps the orientation).
const EVEN_FIRST: [[usize; 4]; 4] = [[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]];

/// For each pair of tetrahedron vertices, an even permutation starting with the pair.
const EVEN_PAIR: [[usize; 4]; 6] = [
    [0, 1, 2, 3],
    [0, 2, 3, 1],
    [0, 3, 1, 2],
    [1, 2, 0, 3],
    [1, 3, 2, 0],
    [2, 3, 0, 1],
];

/// Triangles of one tetrahedron for each of the 16 inside/outside masks, as
/// pairs of local vertices (the crossed edges); `count` triangles are used.
#[derive(Clone, Copy)]
struct TetCase {
    count: usize,
    tris: [[(usize, usize); 3]; 2],
}

fn tet_cases() -> [TetCase; 16] {
    let empty = TetCase {
        count: 0,
        tris: [[(0, 0); 3]; 2],
    };
    let mut cases = [empty; 16];
    for (mask, case) in cases.iter_mut().enumerate() {
        let inside = mask.count_ones();
        match inside {
            1 | 3 => {
                // The lone vertex: inside for 1, outside for 3.
                let lone = (0..4)
                    .find(|&i| ((mask >> i) & 1 == 1) == (inside == 1))
                    .unwrap_or(0);
                let [i, j, k, l] = EVEN_FIRST[lone];
                // With a positive tetrahedron (i, j, k, l), the triangle
                // (ij, ik, il) faces away from i.
                case.count = 1;
                case.tris[0] = if inside == 1 {
                    [(i, j), (i, k), (i, l)]
                } else {
                    [(i, j), (i, l), (i, k)]
                };
            }
            2 => {
                let pair = EVEN_PAIR
                    .iter()
                    .find(|p| (mask >> p[0]) & 1 == 1 && (mask >> p[1]) & 1 == 1)
                    .copied()
                    .unwrap_or([0, 1, 2, 3]);
                let [a, b, c, d] = pair;
                // Inside {a, b}, outside {c, d}: the quad (ac, ad, bd, bc) faces
                // from the inside pair to the outside pair.
                case.count = 2;
                case.tris[0] = [(a, c), (a, d), (b, d)];
                case.tris[1] = [(a, c), (b, d), (b, c)];
            }
            _ => {}
        }
    }
    cases
}

fn positive(x: f32) -> bool {
    x.is_finite() && x > 0.0
}

/// Number of samples along an axis to cover `extent` with cells of `cell`.
fn samples_for(extent: f32, cell: f32) -> usize {
    let n = (extent / cell).ceil();
    if n.is_finite() && n > 0.0 {
        n as usize + 1
    } else {
        2
    }
}

fn grid_size(dims: [usize; 3]) -> Option<usize> {
    dims[0].checked_mul(dims[1])?.checked_mul(dims[2])
}

/// Mesh the zero level set of `field` (negative inside) over the box [lo, hi] with cubic cells of size `cell`.
/// Marching tetrahedra on a consistent 6-tetrahedra (Kuhn/Freudenthal) split of each cube: the output is
/// watertight and edge-manifold (perturb exact-zero samples to a tiny positive value), triangles counter-clockwise
/// seen from outside (outward normals), vertices shared between triangles (one vertex per crossed grid edge).
///
/// The box is treated as surrounded by outside: a shape that reaches the box is
/// capped there, so the result is closed in every case. Returns an empty mesh
/// for a non-positive cell, a non-finite box, or a grid above [`MAX_VOXELS`].
pub fn mesh_implicit(field: &dyn Fn(Vec3) -> f32, lo: Vec3, hi: Vec3, cell: f32) -> TriMesh {
    if !positive(cell) || !lo.is_finite() || !hi.is_finite() {
        return TriMesh::default();
    }
    let ext = (hi - lo).max(Vec3::ZERO);
    let dims = [
        samples_for(ext.x, cell),
        samples_for(ext.y, cell),
        samples_for(ext.z, cell),
    ];
    let Some(total) = grid_size(dims).filter(|&n| n <= MAX_VOXELS) else {
        return TriMesh::default();
    };
    let mut samples = Vec::with_capacity(total);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = lo + cell * Vec3::new(x as f32, y as f32, z as f32);
                samples.push(field(p));
            }
        }
    }
    mesh_grid(&samples, dims, lo, cell)
}

/// Like [`mesh_implicit`], for a field that is a distance bound: |f(p) - f(q)| ≤
/// `lipschitz` · |p - q| (a signed distance function or a smooth minimum of
/// them; pass 1.5 or 2 for approximate ones such as ellipsoids). The field is
/// first sampled at the centres of 4 × 4 × 4-sample blocks, and only blocks that
/// can hold a sign change near them are sampled in full; the others take the
/// block's value, whose sign is right and which no crossed edge uses. The
/// result is the same mesh as [`mesh_implicit`] gives, for a fraction of the
/// field evaluations.
pub fn mesh_distance_field(
    field: &dyn Fn(Vec3) -> f32,
    lo: Vec3,
    hi: Vec3,
    cell: f32,
    lipschitz: f32,
) -> TriMesh {
    if !positive(cell) || !lo.is_finite() || !hi.is_finite() {
        return TriMesh::default();
    }
    let ext = (hi - lo).max(Vec3::ZERO);
    let dims = [
        samples_for(ext.x, cell),
        samples_for(ext.y, cell),
        samples_for(ext.z, cell),
    ];
    let Some(total) = grid_size(dims).filter(|&n| n <= MAX_VOXELS) else {
        return TriMesh::default();
    };
    let lip = if lipschitz.is_finite() && lipschitz > 0.0 {
        lipschitz
    } else {
        1.0
    };
    const B: usize = 4;
    let mut samples = vec![0.0f32; total];
    let [nx, ny, nz] = dims;
    let sqrt3 = 3.0f32.sqrt();
    for bz in (0..nz).step_by(B) {
        for by in (0..ny).step_by(B) {
            for bx in (0..nx).step_by(B) {
                let x1 = (bx + B).min(nx);
                let y1 = (by + B).min(ny);
                let z1 = (bz + B).min(nz);
                // Centre of the block's samples and the distance to its farthest sample.
                let c_idx = Vec3::new(
                    (bx + x1 - 1) as f32 * 0.5,
                    (by + y1 - 1) as f32 * 0.5,
                    (bz + z1 - 1) as f32 * 0.5,
                );
                let centre = lo + cell * c_idx;
                let half = cell
                    * 0.5
                    * Vec3::new(
                        (x1 - bx - 1) as f32,
                        (y1 - by - 1) as f32,
                        (z1 - bz - 1) as f32,
                    )
                    .length();
                let v = field(centre);
                // Every sample of the block is farther than one cube diagonal from
                // the surface: no crossed edge touches it, only its sign matters.
                let far = v.is_finite() && v.abs() > lip * (half + sqrt3 * cell) + 1e-6;
                for z in bz..z1 {
                    for y in by..y1 {
                        let row = nx * (y + ny * z);
                        for x in bx..x1 {
                            samples[row + x] = if far {
                                v
                            } else {
                                field(lo + cell * Vec3::new(x as f32, y as f32, z as f32))
                            };
                        }
                    }
                }
            }
        }
    }
    mesh_grid(&samples, dims, lo, cell)
}

/// Same but from a sampled grid (dims = number of samples per axis, samples[x + dims.x*(y + dims.y*z)], sample i at origin + i*cell).
///
/// Samples on the grid's border that are inside are treated as just outside,
/// which caps the shape at the border and keeps the result closed. NaN counts
/// as outside. Returns an empty mesh if `samples` is shorter than the grid.
pub fn mesh_grid(samples: &[f32], dims: [usize; 3], origin: Vec3, cell: f32) -> TriMesh {
    let Some(total) = grid_size(dims) else {
        return TriMesh::default();
    };
    if samples.len() < total || dims.iter().any(|&d| d < 2) {
        return TriMesh::default();
    }
    let samples = &samples[..total];
    let [nx, ny, nz] = dims;
    let on_border = |i: usize| {
        let x = i % nx;
        let y = (i / nx) % ny;
        let z = i / (nx * ny);
        x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1
    };
    let needs_fix = samples
        .iter()
        .enumerate()
        .any(|(i, &v)| !v.is_finite() || (v < 0.0 && on_border(i)));
    if !needs_fix {
        return march(samples, dims, origin, cell);
    }
    let fixed: Vec<f32> = samples
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let v = if v.is_nan() {
                cell
            } else {
                v.clamp(-1e30, 1e30)
            };
            if v < 0.0 && on_border(i) {
                f32::MIN_POSITIVE
            } else {
                v
            }
        })
        .collect();
    march(&fixed, dims, origin, cell)
}

/// Per-march state: the vertex of each crossed grid edge for two z-layers of
/// grid vertices (edge = lower grid vertex and one of 7 directions, the three
/// axes, the three face diagonals and the body diagonal of the Kuhn split).
struct Marcher {
    nx: usize,
    slab: usize,
    origin: Vec3,
    cell: f32,
    edge_vertex: Vec<u32>,
    touched: [Vec<u32>; 2],
    positions: Vec<Vec3>,
}

impl Marcher {
    /// The vertex on the edge between cube corners `p` and `q` of the cube at
    /// (x, y, z), whose corner values are `c` (one inside, one not).
    #[inline]
    fn vertex(&mut self, x: usize, y: usize, z: usize, c: &[f32; 8], p: usize, q: usize) -> u32 {
        // Every edge of a Kuhn tetrahedron joins corners whose bits nest.
        let (lower, upper) = if p & q == p { (p, q) } else { (q, p) };
        let dir = lower ^ upper;
        let gx = x + (lower & 1);
        let gy = y + ((lower >> 1) & 1);
        let gz = z + ((lower >> 2) & 1);
        let layer = gz & 1;
        let slot = layer * self.slab * 8 + (gx + self.nx * gy) * 8 + dir;
        let existing = self.edge_vertex[slot];
        if existing != u32::MAX {
            return existing;
        }
        let (a, b) = (c[lower], c[upper]);
        let t = (a / (a - b)).clamp(1e-3, 1.0 - 1e-3);
        let t = if t.is_finite() { t } else { 0.5 };
        let step = Vec3::new(
            (dir & 1) as f32,
            ((dir >> 1) & 1) as f32,
            ((dir >> 2) & 1) as f32,
        );
        let g = Vec3::new(gx as f32, gy as f32, gz as f32) + t * step;
        let id = self.positions.len() as u32;
        self.positions.push(self.origin + self.cell * g);
        self.edge_vertex[slot] = id;
        self.touched[layer].push(slot as u32);
        id
    }
}

/// Marching tetrahedra over a grid whose border samples are all outside (or
/// where an open border is acceptable) and whose values are finite.
fn march(values: &[f32], dims: [usize; 3], origin: Vec3, cell: f32) -> TriMesh {
    let [nx, ny, nz] = dims;
    let slab = nx * ny;
    // Rows (fixed y, z) that are all inside (1), all outside (2) or mixed (3):
    // a row of cubes whose four corner rows agree and are not mixed is skipped.
    let mut row_state = vec![0u8; ny * nz];
    for (r, state) in row_state.iter_mut().enumerate() {
        let row = &values[r * nx..(r + 1) * nx];
        let inside = row.iter().filter(|&&v| v < 0.0).count();
        *state = match inside {
            0 => 2,
            n if n == nx => 1,
            _ => 3,
        };
    }
    let cases = tet_cases();
    let corner_offset = [0, 1, nx, nx + 1, slab, slab + 1, slab + nx, slab + nx + 1];
    let mut m = Marcher {
        nx,
        slab,
        origin,
        cell,
        edge_vertex: vec![u32::MAX; 2 * slab * 8],
        touched: [Vec::new(), Vec::new()],
        positions: Vec::new(),
    };
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for z in 0..nz - 1 {
        // The upper layer's slab last held layer z - 1: clear it.
        let up = (z + 1) & 1;
        let touched = std::mem::take(&mut m.touched[up]);
        for &slot in &touched {
            m.edge_vertex[slot as usize] = u32::MAX;
        }
        m.touched[up] = touched;
        m.touched[up].clear();
        for y in 0..ny - 1 {
            let rows = row_state[y + ny * z]
                | row_state[y + 1 + ny * z]
                | row_state[y + ny * (z + 1)]
                | row_state[y + 1 + ny * (z + 1)];
            if rows != 3 {
                continue;
            }
            let row_base = nx * (y + ny * z);
            for x in 0..nx - 1 {
                let base = row_base + x;
                let mut c = [0.0f32; 8];
                let mut mask = 0u32;
                for k in 0..8 {
                    c[k] = values[base + corner_offset[k]];
                    mask |= ((c[k] < 0.0) as u32) << k;
                }
                if mask == 0 || mask == 255 {
                    continue;
                }
                for tet in &TETS {
                    let tmask = ((mask >> tet[0]) & 1)
                        | (((mask >> tet[1]) & 1) << 1)
                        | (((mask >> tet[2]) & 1) << 2)
                        | (((mask >> tet[3]) & 1) << 3);
                    let case = &cases[tmask as usize];
                    for tri in &case.tris[..case.count] {
                        let v = tri.map(|(i, j)| m.vertex(x, y, z, &c, tet[i], tet[j]));
                        triangles.push(v);
                    }
                }
            }
        }
    }
    TriMesh {
        positions: m.positions,
        triangles,
    }
}

/// A single watertight surface enclosing the union of all the pieces of `mesh` (separate shells, armour, eyes
/// inside a head, small gaps, holes in scans), for meshes whose pieces are not connected.
/// `frame` is a rotation (orthonormal columns) giving the grid axes, so that the result rotates with the input;
/// `cell` is the voxel size in the mesh's units. Steps: transform positions into the frame; rasterise every triangle
/// into the voxels it passes through; dilate by `close_voxels` (closes gaps between pieces and small holes);
/// flood-fill the outside from the grid border (6-connected); solid = everything not outside; erode by
/// `close_voxels` again so the body does not get fatter; then a smooth scalar field (occupancy blurred, iso 0.5)
/// meshed by marching tetrahedra; keep only the largest connected component of the result; map back to the input
/// frame.
///
/// Here the triangles are rasterised as thin digital planes
/// ([`Grid::mark_thin`]), the closing uses a cube of radius
/// `close_voxels`, and the blur is a separable [1 2 1] / 4 filter, whose 0.5
/// level lies on the voxel faces of a flat wall, so the proxy is neither
/// fatter nor thinner than the voxel solid. If `frame` is a reflection
/// (determinant −1) the triangles are flipped so they still face out.
pub fn solid_proxy(
    mesh: &TriMesh,
    frame: Mat3,
    cell: f32,
    close_voxels: usize,
) -> Result<TriMesh, Error> {
    opened_solid_proxy(mesh, frame, cell, close_voxels, 0)
}

/// [`solid_proxy`], with the parts of the solid a cube of `2 * open_voxels + 1`
/// voxels cannot pass through taken off (a morphological *opening*, after
/// the closing): fingers, thin plates, and the neck of solid where a hand
/// pressed on the body joins it. What the opening cuts off from the body is
/// dropped with the other small pieces.
pub fn opened_solid_proxy(
    mesh: &TriMesh,
    frame: Mat3,
    cell: f32,
    close_voxels: usize,
    open_voxels: usize,
) -> Result<TriMesh, Error> {
    if !positive(cell) {
        return Err(Error::BadOption(format!(
            "the voxel size must be a positive number, not {cell}"
        )));
    }
    if !frame.is_finite() || (frame.determinant().abs() - 1.0).abs() > 1e-3 {
        return Err(Error::BadOption(
            "the proxy frame must be a rotation (orthonormal columns)".into(),
        ));
    }
    if mesh.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    mesh.validate()?;
    let to_local = frame.transpose();
    let local: Vec<Vec3> = mesh.positions.iter().map(|&p| to_local * p).collect();
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for t in &mesh.triangles {
        for &v in t {
            lo = lo.min(local[v as usize]);
            hi = hi.max(local[v as usize]);
        }
    }
    let grid = Grid::centred(lo, hi, cell, close_voxels + 2).map_err(|voxels| {
        Error::BadOption(format!(
            "a voxel size of {cell} gives a grid of {:.0} M voxels, more than the limit of {} M; use a larger voxel",
            voxels / 1e6,
            MAX_VOXELS >> 20
        ))
    })?;
    let mut state = mark_surface(mesh, local, &grid, close_voxels == 0);
    close_and_open(&mut state, grid.dims, close_voxels, open_voxels);
    let field = smooth_field(state, grid.dims);
    let surface = march(
        &field,
        grid.dims,
        grid.origin + Vec3::splat(0.5 * cell),
        cell,
    );
    drop(field);
    if surface.triangles.is_empty() {
        return Err(Error::EmptySolid);
    }
    largest_piece(surface, frame)
}

/// Step 1 of the proxy: the voxels of `grid` that `mesh`'s triangles (at
/// `local`, their positions in the grid's frame) pass through, as 1, the
/// others 0, as thin digital planes ([`Grid::mark_thin`]). Their edges are
/// sampled with `edges`; any closing (close_voxels >= 1) plugs the seams
/// between planes anyway.
fn mark_surface(mesh: &TriMesh, local: Vec<Vec3>, grid: &Grid, edges: bool) -> Vec<u8> {
    let inv_cell = 1.0 / grid.cell;
    let voxel: Vec<Vec3> = local
        .iter()
        .map(|&p| (p - grid.origin) * inv_cell)
        .collect();
    drop(local);
    grid.mark_thin(&voxel, &mesh.triangles, edges, 0)
}

/// Step 2 of the proxy: close (dilate, fill the outside, erode = dilate the
/// outside), then open (erode the solid = dilate the outside, then dilate it
/// back). `state` comes in as the marked surface (1) and leaves as the
/// outside (1) and the solid (0).
fn close_and_open(state: &mut Vec<u8>, dims: [usize; 3], close_voxels: usize, open_voxels: usize) {
    voxel::dilate(state, dims, close_voxels);
    voxel::flood_outside(state, dims);
    for g in state.iter_mut() {
        *g = (*g == 2) as u8;
    }
    voxel::dilate(state, dims, close_voxels);
    if open_voxels > 0 {
        voxel::dilate(state, dims, open_voxels);
        state.iter_mut().for_each(|g| *g ^= 1);
        voxel::dilate(state, dims, open_voxels);
        state.iter_mut().for_each(|g| *g ^= 1);
    }
}

/// Step 3 of the proxy: a smooth field, negative inside, from the outside
/// (1) and the solid (0): 0.5 - blurred solid occupancy. The voxels the
/// surface passes through are all solid, though the surface runs through
/// them (on average through their centres): solid voxels on the boundary
/// count as half full, which puts the 0.5 level at their centres instead of
/// half a voxel outside the input.
fn smooth_field(outside: Vec<u8>, dims: [usize; 3]) -> Vec<f32> {
    let [nx, ny, nz] = dims;
    let grid = outside;
    let mut occupancy = vec![0u8; grid.len()];
    let slab = nx * ny;
    for z in 1..nz - 1 {
        for y in 1..ny - 1 {
            let row = nx * (y + ny * z);
            for x in 1..nx - 1 {
                let i = row + x;
                // `grid` holds the (dilated) outside: 0 is solid.
                if grid[i] != 0 {
                    continue;
                }
                let boundary = grid[i - 1]
                    | grid[i + 1]
                    | grid[i - nx]
                    | grid[i + nx]
                    | grid[i - slab]
                    | grid[i + slab];
                occupancy[i] = if boundary != 0 { 1 } else { 2 };
            }
        }
    }
    drop(grid);
    // Occupancy in halves (0..=2), blurred by [1 2 1] along each axis in
    // integers: 2 * 4 * 4 * 4 = 128 at most, so the 0.5 level is 64.
    voxel::blur_u8(&mut occupancy, dims);
    occupancy
        .iter()
        .map(|&o| (64.0 - o as f32) * (1.0 / 128.0))
        .collect()
}

/// Step 4 of the proxy: the largest piece of `surface` by area, mapped back
/// from the grid's frame to the input's.
fn largest_piece(surface: TriMesh, frame: Mat3) -> Result<TriMesh, Error> {
    let (component, count) = surface.components();
    let mut area = vec![0.0f64; count];
    for t in &surface.triangles {
        area[component[t[0] as usize] as usize] += surface.triangle_area(*t) as f64;
    }
    let best = (0..count)
        .max_by(|&a, &b| area[a].total_cmp(&area[b]))
        .unwrap_or(0) as u32;
    let mut out = if count > 1 {
        surface.filter_vertices(|v| component[v as usize] == best)
    } else {
        surface
    };
    for p in out.positions.iter_mut() {
        *p = frame * *p;
    }
    if frame.determinant() < 0.0 {
        for t in out.triangles.iter_mut() {
            t.swap(1, 2);
        }
    }
    if out.triangles.is_empty() {
        return Err(Error::EmptySolid);
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests;
