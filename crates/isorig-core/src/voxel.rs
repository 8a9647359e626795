//! Voxel grids, shared by the solid proxy ([`crate::volume`]) and the skin
//! binding ([`crate::skin`]): where a grid lies in a frame's local
//! coordinates ([`Grid`]), marking a mesh's triangles into it, the flood fill
//! that finds the outside, and the morphology (dilation, blur) the proxy
//! closes and smooths its solid with.
//!
//! A grid's voxels are bytes, x fastest. Marking sets the voxels triangles
//! pass through to 1; the flood fill reads 0 as empty and anything else as a
//! wall, and sets what it reaches to 2 (outside).

use glam::Vec3;

/// Upper bound on the number of grid samples / voxels (about 64 M), so that a
/// tiny cell on a large mesh fails with a message instead of exhausting memory.
pub const MAX_VOXELS: usize = 64 * 1024 * 1024;

/// Where a voxel grid lies: `dims` voxels along the axes of a frame, voxel
/// (x, y, z) the cube from `origin + cell * (x, y, z)` (in the frame's local
/// coordinates), stored at `x + dims[0] * (y + dims[1] * z)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub dims: [usize; 3],
    pub origin: Vec3,
    pub cell: f32,
}

impl Grid {
    /// A grid over the box `[lo, hi]` with `pad` empty voxels beyond it on
    /// every side, symmetric about the centre of the box, whose centre is a
    /// voxel centre: mirroring an axis of the frame (the sign of a principal
    /// axis is arbitrary) then maps the grid onto itself, so what is built on
    /// it does not depend on that sign. `Err` gives the number of voxels when
    /// it is above [`MAX_VOXELS`] (or not a number).
    pub fn centred(lo: Vec3, hi: Vec3, cell: f32, pad: usize) -> Result<Grid, f64> {
        let half = (hi - lo) / (2.0 * cell);
        let dims_f = [half.x, half.y, half.z]
            .map(|h| 2.0 * (h as f64 + 0.5).ceil() + 1.0 + 2.0 * pad as f64);
        let voxels = dims_f[0] * dims_f[1] * dims_f[2];
        if voxels.is_nan() || voxels > MAX_VOXELS as f64 {
            return Err(voxels);
        }
        let centre = 0.5 * (lo + hi);
        let origin =
            centre - Vec3::new(dims_f[0] as f32, dims_f[1] as f32, dims_f[2] as f32) * (0.5 * cell);
        Ok(Grid {
            dims: dims_f.map(|d| d as usize),
            origin,
            cell,
        })
    }

    /// A grid over the box `[lo, hi]` with at least one empty voxel on every
    /// side, so a flood from the border goes round everything: the box spans
    /// voxel coordinates [1.5, extent + 1.5], and [`Grid::voxel_index`] with a
    /// margin of 1 keeps marks off the border against rounding. `Err` gives
    /// the number of voxels when it is above [`MAX_VOXELS`].
    pub fn around(lo: Vec3, hi: Vec3, cell: f32) -> Result<Grid, usize> {
        let origin = lo - Vec3::splat(1.5 * cell);
        let ext = (hi - lo) / cell;
        let dims = [ext.x, ext.y, ext.z].map(|e| (e + 1.5).floor() as usize + 2);
        let total = dims[0] * dims[1] * dims[2];
        if total > MAX_VOXELS {
            return Err(total);
        }
        Ok(Grid { dims, origin, cell })
    }

    /// The number of voxels.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Whether the grid has no voxels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The voxel (x, y, z) of an index.
    pub fn coords(&self, g: usize) -> (usize, usize, usize) {
        let [nx, ny, _] = self.dims;
        (g % nx, (g / nx) % ny, g / (nx * ny))
    }

    /// The voxels that `triangles` (over `points`, in voxel units) pass
    /// through, as 1, the others 0: each triangle as a thin ("naive")
    /// digital plane ([`rasterise_triangle`]) and its corners, and with
    /// `edges` its edges sampled every half voxel, for the seams where
    /// neighbouring triangles' dominant axes differ. Marks are clamped to
    /// stay `margin` voxels inside the border.
    ///
    /// The thin layer already blocks 6-connected paths, and its centres lie
    /// on the surface on average (a thick conservative layer would make a
    /// solid fatter on slanted walls): the solid proxy uses it.
    pub fn mark_thin(
        &self,
        points: &[Vec3],
        triangles: &[[u32; 3]],
        edges: bool,
        margin: usize,
    ) -> Vec<u8> {
        let mut state = vec![0u8; self.len()];
        let index = self.voxel_index(margin);
        let mut mark = |g: Vec3| state[index(g)] = 1;
        let mut used = vec![false; points.len()];
        for t in triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        for (g, _) in points.iter().zip(&used).filter(|(_, &u)| u) {
            mark(*g);
        }
        for t in triangles {
            rasterise_triangle(t.map(|v| points[v as usize]), edges, &mut mark);
        }
        state
    }

    /// [`Grid::mark_thin`]'s second mode: each triangle sampled densely
    /// ([`sample_triangle`]), which marks the voxels it passes through (all
    /// but some corners it only clips), where the thin plane marks one per
    /// column. Marks are clamped to stay `margin` voxels inside the border.
    ///
    /// The skin binding uses it, on a coarse grid (96 voxels along the body)
    /// where a layer a voxel thicker changes which parts of the body touch in
    /// the solid. Bound with the thin layer instead, the bench's models keep
    /// their repose errors (within 0.01 % of height) but single weights move
    /// by up to 0.87 (soldier: vertices of a right hand by the hip go from
    /// the wrist to the pelvis), 0.30 (kaykit knight) and 0.05 to 0.15 on the
    /// others.
    pub fn mark_dense(&self, points: &[Vec3], triangles: &[[u32; 3]], margin: usize) -> Vec<u8> {
        let index = self.voxel_index(margin);
        let mut state = vec![0u8; self.len()];
        for t in triangles {
            let [a, b, c] = t.map(|v| points[v as usize]);
            let (ia, ib, ic) = (index(a), index(b), index(c));
            if ia == ib && ib == ic {
                state[ia] = 1;
                continue;
            }
            sample_triangle([a, b, c], &mut |p| state[index(p)] = 1);
        }
        state
    }

    /// A function from a point in voxel units (`(p - origin) / cell`) to the
    /// index of the voxel holding it, clamped to stay `margin` voxels inside
    /// the border.
    pub fn voxel_index(&self, margin: usize) -> impl Fn(Vec3) -> usize {
        let [nx, ny, nz] = self.dims;
        let lo = Vec3::splat(margin as f32);
        let hi = Vec3::new(
            (nx - 1 - margin) as f32,
            (ny - 1 - margin) as f32,
            (nz - 1 - margin) as f32,
        );
        move |g: Vec3| {
            let v = g.floor().clamp(lo, hi);
            v.x as usize + nx * (v.y as usize + ny * v.z as usize)
        }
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

/// Call `mark` with points (in voxel units) on the triangle closer than 0.4
/// voxel to each other: no 6-connected path slips between their voxels.
fn sample_triangle(tri: [Vec3; 3], mark: &mut impl FnMut(Vec3)) {
    let [a, b, c] = tri;
    let longest_edge = a.distance(b).max(b.distance(c)).max(c.distance(a));
    let n = (longest_edge / 0.4).ceil().max(1.0) as usize;
    let inv = 1.0 / n as f32;
    for i in 0..=n {
        for j in 0..=(n - i) {
            mark(a + (b - a) * (i as f32 * inv) + (c - a) * (j as f32 * inv));
        }
    }
}

/// Mark (value 2) every voxel of value 0 that the grid's border reaches
/// through 6-connected voxels of value 0; other values are walls. Scanline
/// fill, whole x-runs at a time, started from each border voxel of value 0
/// not reached yet (with an empty border, the first start reaches them all).
pub fn flood_outside(state: &mut [u8], dims: [usize; 3]) {
    let [nx, ny, nz] = dims;
    let mut stack: Vec<(usize, usize, usize)> = Vec::new();
    for z in 0..nz {
        for y in 0..ny {
            let row = nx * (y + ny * z);
            let border_row = y == 0 || z == 0 || y == ny - 1 || z == nz - 1;
            // A row inside the border touches it at its two ends only.
            let step = if border_row { 1 } else { (nx - 1).max(1) };
            for x in (0..nx).step_by(step) {
                if state[row + x] == 0 {
                    stack.push((x, y, z));
                    fill_runs(state, dims, &mut stack);
                }
            }
        }
    }
}

/// Mark (value 2) every voxel of value 0 reachable from the voxels on
/// `stack` through 6-connected voxels of value 0, whole x-runs at a time.
fn fill_runs(state: &mut [u8], dims: [usize; 3], stack: &mut Vec<(usize, usize, usize)>) {
    let [nx, ny, nz] = dims;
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
            visit(y - 1, z, stack);
        }
        if y + 1 < ny {
            visit(y + 1, z, stack);
        }
        if z > 0 {
            visit(y, z - 1, stack);
        }
        if z + 1 < nz {
            visit(y, z + 1, stack);
        }
    }
}

/// Box dilation (binary, radius `r` voxels, separable) of a u8 0/1 grid.
pub fn dilate(grid: &mut Vec<u8>, dims: [usize; 3], r: usize) {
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

/// Separable [1 2 1] blur of an integer grid, not normalised (each pass
/// multiplies the scale by 4; edges clamped). Values must stay below 256.
pub fn blur_u8(field: &mut Vec<u8>, dims: [usize; 3]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A small xorshift, for random grids.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    /// The definition: a stack fill from every empty border voxel, one voxel
    /// at a time.
    fn reference_flood(state: &mut [u8], dims: [usize; 3]) {
        let [nx, ny, nz] = dims;
        let mut stack: Vec<usize> = Vec::new();
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    if x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1 {
                        let g = x + nx * (y + ny * z);
                        if state[g] == 0 {
                            state[g] = 2;
                            stack.push(g);
                        }
                    }
                }
            }
        }
        while let Some(g) = stack.pop() {
            let (x, y, z) = (g % nx, (g / nx) % ny, g / (nx * ny));
            let mut visit = |n: usize| {
                if state[n] == 0 {
                    state[n] = 2;
                    stack.push(n);
                }
            };
            if x > 0 {
                visit(g - 1);
            }
            if x + 1 < nx {
                visit(g + 1);
            }
            if y > 0 {
                visit(g - nx);
            }
            if y + 1 < ny {
                visit(g + nx);
            }
            if z > 0 {
                visit(g - nx * ny);
            }
            if z + 1 < nz {
                visit(g + nx * ny);
            }
        }
    }

    #[test]
    fn the_flood_reaches_what_the_border_reaches() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for round in 0..200 {
            let dims = [1, 2, 3].map(|_| 1 + (rng.next() % 9) as usize);
            let [nx, ny, nz] = dims;
            // Walls at a random density; every other round the border is
            // kept empty, as both grids in the crate keep it.
            let density = rng.next() % 70;
            let empty_border = round % 2 == 0;
            let mut state = vec![0u8; nx * ny * nz];
            for (g, s) in state.iter_mut().enumerate() {
                let (x, y, z) = (g % nx, (g / nx) % ny, g / (nx * ny));
                let border =
                    x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1;
                if !(border && empty_border) && rng.next() % 100 < density {
                    *s = 1;
                }
            }
            let mut expected = state.clone();
            reference_flood(&mut expected, dims);
            let mut got = state.clone();
            flood_outside(&mut got, dims);
            assert_eq!(got, expected, "{dims:?}");
            if empty_border {
                // From the first voxel alone, the same.
                let mut from_corner = state.clone();
                fill_runs(&mut from_corner, dims, &mut vec![(0, 0, 0)]);
                assert_eq!(from_corner, expected, "{dims:?}");
            }
        }
    }

    #[test]
    fn voxel_indices_are_clamped_inside_the_margin() {
        let grid = Grid {
            dims: [5, 6, 7],
            origin: Vec3::ZERO,
            cell: 1.0,
        };
        let index = grid.voxel_index(1);
        let [nx, ny, _] = grid.dims;
        let mut rng = Rng(12345);
        for _ in 0..1000 {
            let g = Vec3::new(
                (rng.next() % 2000) as f32 / 100.0 - 5.0,
                (rng.next() % 2000) as f32 / 100.0 - 5.0,
                (rng.next() % 2000) as f32 / 100.0 - 5.0,
            );
            // Truncation clamped to [1, dims - 2].
            let x = (g.x.max(1.0) as usize).min(grid.dims[0] - 2);
            let y = (g.y.max(1.0) as usize).min(grid.dims[1] - 2);
            let z = (g.z.max(1.0) as usize).min(grid.dims[2] - 2);
            assert_eq!(index(g), x + nx * (y + ny * z), "{g}");
        }
        assert_eq!(grid.voxel_index(0)(Vec3::new(-3.0, 0.5, 99.0)), nx * ny * 6);
    }

    #[test]
    fn a_closed_surface_keeps_its_inside_either_way_it_is_marked() {
        // A cube of 12 triangles, 6 voxels wide, in a grid with room round it.
        let grid = Grid::around(Vec3::ZERO, Vec3::splat(6.0), 1.0).unwrap();
        let points: Vec<Vec3> = (0..8)
            .map(|k| Vec3::new((k & 1) as f32, ((k >> 1) & 1) as f32, (k >> 2) as f32) * 6.0)
            .map(|p| (p - grid.origin) / grid.cell)
            .collect();
        let triangles = [
            [0, 2, 3],
            [0, 3, 1],
            [4, 5, 7],
            [4, 7, 6],
            [0, 1, 5],
            [0, 5, 4],
            [2, 6, 7],
            [2, 7, 3],
            [0, 4, 6],
            [0, 6, 2],
            [1, 3, 7],
            [1, 7, 5],
        ];
        for mut state in [
            grid.mark_thin(&points, &triangles, true, 1),
            grid.mark_dense(&points, &triangles, 1),
        ] {
            flood_outside(&mut state, grid.dims);
            let inside = state.iter().filter(|&&s| s == 0).count();
            // The voxels strictly inside the walls stay unreached.
            assert!((125..=216).contains(&inside), "{inside}");
            let centre = grid.voxel_index(0)((Vec3::splat(3.0) - grid.origin) / grid.cell);
            assert_eq!(state[centre], 0);
        }
    }
}
