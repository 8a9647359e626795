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

use crate::{Error, TriMesh};
use glam::{Mat3, Vec3};

/// Upper bound on the number of grid samples / voxels (about 64 M), so that a
/// tiny cell on a large mesh fails with a message instead of exhausting memory.
pub const MAX_VOXELS: usize = 64 * 1024 * 1024;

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

/// Box dilation (binary, radius `r` voxels, separable) of a u8 0/1 grid.
fn dilate(grid: &mut Vec<u8>, dims: [usize; 3], r: usize) {
    if r == 0 {
        return;
    }
    let [nx, ny, nz] = dims;
    let slab = nx * ny;
    let mut out = vec![0u8; grid.len()];
    // x: per row, distance to the last set voxel forwards and backwards.
    for (src, dst) in grid.chunks_exact(nx).zip(out.chunks_exact_mut(nx)) {
        let mut last: isize = isize::MIN / 2;
        for x in 0..nx {
            if src[x] != 0 {
                last = x as isize;
            }
            dst[x] = (x as isize - last <= r as isize) as u8;
        }
        let mut next: isize = isize::MAX / 2;
        for x in (0..nx).rev() {
            if src[x] != 0 {
                next = x as isize;
            }
            dst[x] |= (next - x as isize <= r as isize) as u8;
        }
    }
    std::mem::swap(grid, &mut out);
    // y and z: a sliding window count over whole rows / planes, which vectorises.
    let mut count = vec![0u16; slab];
    window_axis(grid, &mut out, nx, ny, nz, r, &mut count[..nx]);
    std::mem::swap(grid, &mut out);
    window_axis(grid, &mut out, slab, nz, 1, r, &mut count);
    std::mem::swap(grid, &mut out);
}

/// For each of `outer` blocks of `n` lines of `width` voxels, set a line of
/// `dst` where any of the lines within `r` of it in `src` is set.
fn window_axis(
    src: &[u8],
    dst: &mut [u8],
    width: usize,
    n: usize,
    outer: usize,
    r: usize,
    count: &mut [u16],
) {
    for o in 0..outer {
        let block = o * width * n;
        let line = |i: usize| block + i * width;
        count.iter_mut().for_each(|c| *c = 0);
        for i in 0..r.min(n - 1) + 1 {
            for (c, &s) in count.iter_mut().zip(&src[line(i)..line(i) + width]) {
                *c += s as u16;
            }
        }
        for i in 0..n {
            for (d, &c) in dst[line(i)..line(i) + width].iter_mut().zip(count.iter()) {
                *d = (c > 0) as u8;
            }
            if i + r + 1 < n {
                let add = line(i + r + 1);
                for (c, &s) in count.iter_mut().zip(&src[add..add + width]) {
                    *c += s as u16;
                }
            }
            if i >= r {
                let sub = line(i - r);
                for (c, &s) in count.iter_mut().zip(&src[sub..sub + width]) {
                    *c -= s as u16;
                }
            }
        }
    }
}

/// Mark (value 2) every voxel of value 0 reachable from voxel 0 through
/// 6-connected voxels of value 0. Scanline fill: whole x-runs at a time.
fn flood_outside(state: &mut [u8], dims: [usize; 3]) {
    let [nx, ny, nz] = dims;
    let mut stack: Vec<(usize, usize, usize)> = vec![(0, 0, 0)];
    while let Some((x, y, z)) = stack.pop() {
        let row = nx * (y + ny * z);
        if state[row + x] != 0 {
            continue;
        }
        let mut x0 = x;
        while x0 > 0 && state[row + x0 - 1] == 0 {
            x0 -= 1;
        }
        let mut x1 = x;
        while x1 + 1 < nx && state[row + x1 + 1] == 0 {
            x1 += 1;
        }
        state[row + x0..=row + x1].iter_mut().for_each(|s| *s = 2);
        let visit = |yy: usize, zz: usize, stack: &mut Vec<(usize, usize, usize)>| {
            let nrow = nx * (yy + ny * zz);
            let mut prev_open = false;
            for xx in x0..=x1 {
                let open = state[nrow + xx] == 0;
                if open && !prev_open {
                    stack.push((xx, yy, zz));
                }
                prev_open = open;
            }
        };
        if y > 0 {
            visit(y - 1, z, &mut stack);
        }
        if y + 1 < ny {
            visit(y + 1, z, &mut stack);
        }
        if z > 0 {
            visit(y, z - 1, &mut stack);
        }
        if z + 1 < nz {
            visit(y, z + 1, &mut stack);
        }
    }
}

/// Separable [1 2 1] blur of an integer grid, not normalised (each pass
/// multiplies the scale by 4; edges clamped). Values must stay below 256.
fn blur_u8(field: &mut Vec<u8>, dims: [usize; 3]) {
    let [nx, ny, nz] = dims;
    let slab = nx * ny;
    let mut out = vec![0u8; field.len()];
    for (src, dst) in field.chunks_exact(nx).zip(out.chunks_exact_mut(nx)) {
        for x in 0..nx {
            let a = src[x.saturating_sub(1)];
            let b = src[(x + 1).min(nx - 1)];
            dst[x] = a.wrapping_add(b).wrapping_add(src[x].wrapping_mul(2));
        }
    }
    std::mem::swap(field, &mut out);
    for (width, n, outer) in [(nx, ny, nz), (slab, nz, 1)] {
        for o in 0..outer {
            let block = o * width * n;
            for i in 0..n {
                let l = block + i.saturating_sub(1) * width;
                let c = block + i * width;
                let r = block + (i + 1).min(n - 1) * width;
                let (left, centre, right) = (
                    &field[l..l + width],
                    &field[c..c + width],
                    &field[r..r + width],
                );
                for (((d, &a), &m), &b) in out[c..c + width]
                    .iter_mut()
                    .zip(left)
                    .zip(centre)
                    .zip(right)
                {
                    *d = a.wrapping_add(b).wrapping_add(m.wrapping_mul(2));
                }
            }
        }
        std::mem::swap(field, &mut out);
    }
}

/// Call `mark` with points (in voxel units) whose voxels form a thin,
/// 6-separating digital version of the triangle: one point per voxel column
/// along the dominant axis of its normal, plus (if `edges`) the inside of its
/// edges sampled every half voxel; the corners are marked by the caller.
fn rasterise_triangle(tri: [Vec3; 3], edges: bool, mark: &mut impl FnMut(Vec3)) {
    let [a, b, c] = tri;
    if edges {
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let n = ((p.distance(q) * 2.0).ceil() as usize).clamp(1, 1 << 16);
            for i in 1..n {
                mark(p.lerp(q, i as f32 / n as f32));
            }
        }
    }
    let normal = (b - a).cross(c - a);
    let abs = normal.abs();
    let w = if abs.x >= abs.y && abs.x >= abs.z {
        0
    } else if abs.y >= abs.z {
        1
    } else {
        2
    };
    let (u, v) = ((w + 1) % 3, (w + 2) % 3);
    let nw = normal[w];
    if nw.is_nan() || nw.abs() <= 1e-12 {
        return;
    }
    // 2D edge functions in the (u, v) projection, oriented so inside is >= 0.
    let sign = if nw > 0.0 { 1.0 } else { -1.0 };
    let pts = [a, b, c].map(|p| glam::Vec2::new(p[u], p[v]));
    let edge = |p: glam::Vec2, q: glam::Vec2, r: glam::Vec2| sign * (q - p).perp_dot(r - p);
    let area2 = edge(pts[0], pts[1], pts[2]);
    let tol = -1e-5 * area2.abs().max(1e-12);
    let lo = pts[0].min(pts[1]).min(pts[2]);
    let hi = pts[0].max(pts[1]).max(pts[2]);
    // Voxel centres are at i + 0.5.
    let (u0, u1) = ((lo.x - 0.5).ceil(), (hi.x - 0.5).floor());
    let (v0, v1) = ((lo.y - 0.5).ceil(), (hi.y - 0.5).floor());
    if u1 < u0 || v1 < v0 || (u1 - u0 + 1.0) * (v1 - v0 + 1.0) > 1.0e8 {
        return;
    }
    let mut iv = v0;
    while iv <= v1 {
        let mut iu = u0;
        while iu <= u1 {
            let q = glam::Vec2::new(iu + 0.5, iv + 0.5);
            if edge(pts[0], pts[1], q) >= tol
                && edge(pts[1], pts[2], q) >= tol
                && edge(pts[2], pts[0], q) >= tol
            {
                let h = a[w] - (normal[u] * (q.x - a[u]) + normal[v] * (q.y - a[v])) / nw;
                let mut g = Vec3::ZERO;
                g[u] = q.x;
                g[v] = q.y;
                g[w] = h;
                mark(g);
            }
            iu += 1.0;
        }
        iv += 1.0;
    }
}

/// Why a solid proxy has nothing in it.
pub const EMPTY_SOLID: &str =
    "the solid proxy came out empty (the mesh is open wide enough to let the outside in, or thinner than a voxel)";

/// A single watertight surface enclosing the union of all the pieces of `mesh` (separate shells, armour, eyes
/// inside a head, small gaps, holes in scans), for meshes whose pieces are not connected.
/// `frame` is a rotation (orthonormal columns) giving the grid axes, so that the result rotates with the input;
/// `cell` is the voxel size in the mesh's units. Steps: transform positions into the frame; rasterise every triangle
/// into the voxels it touches (a conservative triangle–box test or dense sampling of the triangle at < cell/2 spacing);
/// dilate by `close_voxels` (closes gaps between pieces and small holes); flood-fill the outside from the grid border
/// (6-connected); solid = everything not outside; erode by `close_voxels` again so the body does not get fatter;
/// then a smooth scalar field (e.g. occupancy blurred by a small box/gaussian filter, iso 0.5) meshed with mesh_grid;
/// keep only the largest connected component of the result; map back to the input frame.
///
/// Here the triangles are sampled densely (spacing below cell / 2), the closing
/// uses a cube of radius `close_voxels`, and the blur is a separable [1 2 1] / 4
/// filter, whose 0.5 level lies on the voxel faces of a flat wall, so the
/// proxy is neither fatter nor thinner than the voxel solid. If `frame` is a
/// reflection (determinant −1) the triangles are flipped so they still face out.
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
    let pad = close_voxels + 2;
    let half = (hi - lo) / (2.0 * cell);
    // The grid is symmetric about the centre of the input's box, whose centre
    // is a voxel centre: mirroring an axis of `frame` (the sign of a principal
    // axis is arbitrary) then maps the grid onto itself, so the proxy does not
    // depend on it.
    let dims_f =
        [half.x, half.y, half.z].map(|h| 2.0 * (h as f64 + 0.5).ceil() + 1.0 + 2.0 * pad as f64);
    let voxels = dims_f[0] * dims_f[1] * dims_f[2];
    if voxels.is_nan() || voxels > MAX_VOXELS as f64 {
        return Err(Error::BadOption(format!(
            "a voxel size of {cell} gives a grid of {:.0} M voxels, more than the limit of {} M; use a larger voxel",
            voxels / 1e6,
            MAX_VOXELS >> 20
        )));
    }
    let dims = dims_f.map(|d| d as usize);
    let [nx, ny, nz] = dims;
    let total = nx * ny * nz;
    let centre = 0.5 * (lo + hi);
    let origin =
        centre - Vec3::new(dims_f[0] as f32, dims_f[1] as f32, dims_f[2] as f32) * (0.5 * cell);
    let inv_cell = 1.0 / cell;

    // 1. Rasterise each triangle as a thin ("naive") digital plane: along its
    // dominant axis, one voxel per column, the one whose centre is within half a
    // voxel of the triangle. That layer already blocks 6-connected paths, and
    // its centres lie on the surface on average (a thick conservative layer
    // would make the solid fatter on slanted walls). The edges and corners are
    // also sampled every half voxel, for the seams where the dominant axis changes.
    let mut grid = vec![0u8; total];
    let max_index = Vec3::new((nx - 1) as f32, (ny - 1) as f32, (nz - 1) as f32);
    let mut mark = |g: Vec3| {
        let v = g.floor().clamp(Vec3::ZERO, max_index);
        grid[v.x as usize + nx * (v.y as usize + ny * v.z as usize)] = 1;
    };
    let voxel: Vec<Vec3> = local.iter().map(|&p| (p - origin) * inv_cell).collect();
    drop(local);
    let mut used = vec![false; voxel.len()];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    for (g, _) in voxel.iter().zip(&used).filter(|(_, &u)| u) {
        mark(*g);
    }
    // Edge samples plug the seams where neighbouring triangles' dominant axes
    // differ; any closing (close_voxels >= 1) plugs those anyway.
    let edges = close_voxels == 0;
    for t in &mesh.triangles {
        rasterise_triangle(t.map(|v| voxel[v as usize]), edges, &mut mark);
    }

    // 2. Close: dilate, fill the outside, erode (= dilate the outside).
    dilate(&mut grid, dims, close_voxels);
    flood_outside(&mut grid, dims);
    for g in grid.iter_mut() {
        *g = (*g == 2) as u8;
    }
    dilate(&mut grid, dims, close_voxels);
    // Open: erode the solid (dilate the outside), then dilate it back.
    if open_voxels > 0 {
        dilate(&mut grid, dims, open_voxels);
        grid.iter_mut().for_each(|g| *g ^= 1);
        dilate(&mut grid, dims, open_voxels);
        grid.iter_mut().for_each(|g| *g ^= 1);
    }

    // 3. Smooth field, negative inside: 0.5 - blurred solid occupancy. The
    // voxels the surface passes through are all solid, though the surface runs
    // through them (on average through their centres): solid voxels on the
    // boundary count as half full, which puts the 0.5 level at their centres
    // instead of half a voxel outside the input.
    let mut occupancy = vec![0u8; total];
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
    blur_u8(&mut occupancy, dims);
    let field: Vec<f32> = occupancy
        .iter()
        .map(|&o| (64.0 - o as f32) * (1.0 / 128.0))
        .collect();
    drop(occupancy);
    let surface = march(&field, dims, origin + Vec3::splat(0.5 * cell), cell);
    drop(field);
    if surface.triangles.is_empty() {
        return Err(Error::Degenerate(EMPTY_SOLID.into()));
    }

    // 4. The largest piece by area, mapped back to the input frame.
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
        return Err(Error::Degenerate("the solid proxy is empty".into()));
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Closed with consistent orientation: every directed edge once, its reverse once.
    pub(crate) fn assert_closed(mesh: &TriMesh) {
        let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &mesh.triangles {
            assert!(
                t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
                "degenerate {t:?}"
            );
            for k in 0..3 {
                *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "directed edge {a}-{b} used {n} times");
            assert_eq!(
                directed.get(&(b, a)).copied().unwrap_or(0),
                1,
                "edge {a}-{b} has no opposite"
            );
        }
    }

    pub(crate) fn volume(mesh: &TriMesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Volume centroid.
    fn centroid(mesh: &TriMesh) -> Vec3 {
        let mut sum = glam::DVec3::ZERO;
        let mut vol = 0.0;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
            let v = a.dot(b.cross(c)) / 6.0;
            sum += v * (a + b + c) / 4.0;
            vol += v;
        }
        (sum / vol).as_vec3()
    }

    #[test]
    fn tetrahedra_tile_the_cube_with_positive_orientation() {
        let corner = |k: usize| Vec3::new((k & 1) as f32, ((k >> 1) & 1) as f32, (k >> 2) as f32);
        let mut total = 0.0;
        for t in TETS {
            let [a, b, c, d] = t.map(corner);
            let det = (b - a).dot((c - a).cross(d - a));
            assert!(det > 0.0, "{t:?}");
            total += det / 6.0;
        }
        assert!((total - 1.0).abs() < 1e-6);
        for p in EVEN_FIRST.iter().chain(EVEN_PAIR.iter()) {
            let inversions = (0..4)
                .flat_map(|i| (i + 1..4).map(move |j| (i, j)))
                .filter(|&(i, j)| p[i] > p[j])
                .count();
            assert_eq!(inversions % 2, 0, "{p:?}");
        }
    }

    #[test]
    fn sphere_is_closed_outward_and_accurate() {
        let r = 1.0f32;
        let sphere = |p: Vec3| p.length() - r;
        let mesh = mesh_implicit(&sphere, Vec3::splat(-1.3), Vec3::splat(1.3), 0.05);
        assert_closed(&mesh);
        let (_, count) = mesh.components();
        assert_eq!(count, 1);
        let area = mesh.area() as f64;
        let vol = volume(&mesh);
        let true_area = 4.0 * std::f64::consts::PI;
        let true_vol = true_area / 3.0;
        assert!((area / true_area - 1.0).abs() < 0.03, "area {area}");
        assert!(vol > 0.0, "normals point inwards");
        assert!((vol / true_vol - 1.0).abs() < 0.02, "volume {vol}");
        for p in &mesh.positions {
            assert!((p.length() - 1.0).abs() < 0.01);
        }
        // One vertex per crossed edge: no two vertices coincide.
        let mut keys: Vec<[i64; 3]> = mesh
            .positions
            .iter()
            .map(|p| (*p * 1e5).round().as_i64vec3().to_array())
            .collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), mesh.positions.len());
    }

    #[test]
    fn shape_cut_by_the_box_is_capped_and_closed() {
        let sphere = |p: Vec3| p.length() - 1.0;
        let mesh = mesh_implicit(&sphere, Vec3::new(-1.2, -1.2, 0.0), Vec3::splat(1.2), 0.07);
        assert_closed(&mesh);
        let vol = volume(&mesh);
        let half = 2.0 / 3.0 * std::f64::consts::PI;
        assert!((vol / half - 1.0).abs() < 0.05, "{vol}");
    }

    #[test]
    fn distance_field_mesher_matches_the_full_one() {
        let torus = |p: Vec3| {
            let q = glam::Vec2::new(glam::Vec2::new(p.x, p.z).length() - 0.7, p.y);
            q.length() - 0.25
        };
        let full = mesh_implicit(&torus, Vec3::splat(-1.1), Vec3::splat(1.1), 0.03);
        let banded = mesh_distance_field(&torus, Vec3::splat(-1.1), Vec3::splat(1.1), 0.03, 1.0);
        assert_eq!(full, banded);
        assert_closed(&full);
        assert_eq!(full.components().1, 1);
    }

    pub(crate) fn cube_shell(
        lo: Vec3,
        hi: Vec3,
        n: usize,
        skip: &dyn Fn(usize, usize, usize) -> bool,
    ) -> TriMesh {
        // Each face an n × n grid of quads, counter-clockwise from outside.
        let mut mesh = TriMesh::default();
        for axis in 0..3 {
            for side in 0..2 {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let base = mesh.positions.len() as u32;
                for i in 0..=n {
                    for j in 0..=n {
                        let mut p = Vec3::ZERO;
                        p[axis] = if side == 1 { hi[axis] } else { lo[axis] };
                        p[u] = lo[u] + (hi[u] - lo[u]) * i as f32 / n as f32;
                        p[v] = lo[v] + (hi[v] - lo[v]) * j as f32 / n as f32;
                        mesh.positions.push(p);
                    }
                }
                let id = |i: usize, j: usize| base + (i * (n + 1) + j) as u32;
                for i in 0..n {
                    for j in 0..n {
                        if skip(axis * 2 + side, i, j) {
                            continue;
                        }
                        let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                        // u × v = axis direction: (a, b, c) is counter-clockwise seen from +axis.
                        if side == 1 {
                            mesh.triangles.push([a, b, c]);
                            mesh.triangles.push([a, c, d]);
                        } else {
                            mesh.triangles.push([a, c, b]);
                            mesh.triangles.push([a, d, c]);
                        }
                    }
                }
            }
        }
        mesh
    }

    fn concat(parts: &[TriMesh]) -> TriMesh {
        let mut out = TriMesh::default();
        for p in parts {
            let base = out.positions.len() as u32;
            out.positions.extend_from_slice(&p.positions);
            out.triangles
                .extend(p.triangles.iter().map(|t| t.map(|v| v + base)));
        }
        out
    }

    fn two_cubes_and_an_inner_one() -> TriMesh {
        let none = |_: usize, _: usize, _: usize| false;
        let parts = [
            cube_shell(Vec3::ZERO, Vec3::ONE, 4, &none),
            cube_shell(Vec3::new(0.5, 0.3, 0.2), Vec3::new(1.5, 1.3, 1.2), 4, &none),
            cube_shell(Vec3::splat(0.1), Vec3::splat(0.3), 1, &none),
        ];
        concat(&parts.map(|p| crate::mesh::weld(&p, 1e-6).0))
    }

    #[test]
    fn cube_shell_helper_is_closed_and_outward() {
        let none = |_: usize, _: usize, _: usize| false;
        let (welded, _) = crate::mesh::weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 3, &none), 1e-6);
        assert_closed(&welded);
        assert!((volume(&welded) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn overlapping_shells_give_one_closed_solid() {
        let mesh = two_cubes_and_an_inner_one();
        assert_eq!(mesh.components().1, 3);
        let proxy = solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 2).unwrap();
        assert_closed(&proxy);
        assert_eq!(proxy.components().1, 1);
        let union = 2.0 - 0.5 * 0.7 * 0.8;
        let vol = volume(&proxy);
        assert!((vol / union - 1.0).abs() < 0.03, "volume {vol} vs {union}");
    }

    #[test]
    fn a_small_hole_is_closed() {
        // A unit cube of 10 × 10 quads per face with a 2 × 2-quad hole in the top.
        let hole = |face: usize, i: usize, j: usize| {
            face == 3 && (4..6).contains(&i) && (4..6).contains(&j)
        };
        let (mesh, _) = crate::mesh::weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 10, &hole), 1e-6);
        let proxy = solid_proxy(&mesh, Mat3::IDENTITY, 0.04, 3).unwrap();
        assert_closed(&proxy);
        assert_eq!(proxy.components().1, 1);
        let vol = volume(&proxy);
        assert!((vol - 1.0).abs() < 0.05, "volume {vol}");
    }

    /// Two cubes joined by a thick bar and by a thin one: one solid with a
    /// loop through it, as an arm with its hand pressed on a hip. Opened, the
    /// thin bar (3 voxels across) goes and the thick one (15) stays.
    #[test]
    fn an_opening_takes_off_a_thin_bar_and_keeps_a_thick_one() {
        let none = |_: usize, _: usize, _: usize| false;
        let parts = [
            cube_shell(Vec3::ZERO, Vec3::ONE, 4, &none),
            cube_shell(Vec3::new(1.5, 0.0, 0.0), Vec3::new(2.5, 1.0, 1.0), 4, &none),
            cube_shell(
                Vec3::new(0.9, 0.05, 0.35),
                Vec3::new(1.6, 0.35, 0.65),
                4,
                &none,
            ),
            cube_shell(
                Vec3::new(0.9, 0.8, 0.47),
                Vec3::new(1.6, 0.86, 0.53),
                4,
                &none,
            ),
        ];
        let mesh = concat(&parts.map(|p| crate::mesh::weld(&p, 1e-6).0));
        let handles = |m: &TriMesh| crate::mesh::Topology::new(m).count(|_| true).handles;
        let closed = solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 0).unwrap();
        assert_eq!(handles(&closed), 1);
        let opened = opened_solid_proxy(&mesh, Mat3::IDENTITY, 0.02, 0, 2).unwrap();
        assert_closed(&opened);
        assert_eq!(opened.components().1, 1);
        assert_eq!(handles(&opened), 0);
        // Two cubes and the thick bar between them (0.5 x 0.3 x 0.3).
        let kept = 2.0 + 0.5 * 0.3 * 0.3;
        let vol = volume(&opened);
        assert!((vol / kept - 1.0).abs() < 0.02, "volume {vol} vs {kept}");
    }

    #[test]
    fn rotating_the_input_and_frame_rotates_the_proxy() {
        let mesh = two_cubes_and_an_inner_one();
        let q = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 2.3);
        let rotated = TriMesh {
            positions: mesh.positions.iter().map(|&p| q * p).collect(),
            triangles: mesh.triangles.clone(),
        };
        let a = solid_proxy(&mesh, Mat3::IDENTITY, 0.03, 2).unwrap();
        let b = solid_proxy(&rotated, Mat3::from_quat(q), 0.03, 2).unwrap();
        assert_closed(&b);
        let (va, vb) = (volume(&a), volume(&b));
        assert!((va / vb - 1.0).abs() < 2e-3, "{va} {vb}");
        let (ca, cb) = (centroid(&a), centroid(&b));
        assert!((q * ca).distance(cb) < 2e-3, "{ca} {cb}");
        // A grid along the world axes instead gives a slightly different but equally good solid.
        let c = solid_proxy(&rotated, Mat3::IDENTITY, 0.03, 2).unwrap();
        assert_closed(&c);
        assert!((volume(&c) / va - 1.0).abs() < 0.05, "{} {va}", volume(&c));
    }

    #[test]
    fn bad_options_are_refused() {
        let mesh = two_cubes_and_an_inner_one();
        assert!(matches!(
            solid_proxy(&mesh, Mat3::IDENTITY, 0.0, 2),
            Err(Error::BadOption(_))
        ));
        assert!(matches!(
            solid_proxy(&mesh, Mat3::IDENTITY, 1e-4, 2),
            Err(Error::BadOption(_))
        ));
        assert!(matches!(
            solid_proxy(&mesh, Mat3::from_diagonal(Vec3::splat(2.0)), 0.05, 2),
            Err(Error::BadOption(_))
        ));
        assert_eq!(
            solid_proxy(&TriMesh::default(), Mat3::IDENTITY, 0.05, 2),
            Err(Error::NoFaces)
        );
    }
}
