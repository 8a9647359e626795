//! Load and clean a triangle mesh: parse OBJ bytes with tobj, triangulate,
//! weld coincident vertices (UV seams split them), drop degenerate and duplicate
//! faces, and find connected components.
//!
//! The cleaned mesh keeps a map back to the loaded vertices, so later stages
//! (skin weights, export) can return per-vertex data in the input's order.

use crate::Error;
use glam::{DMat3, DVec3, Mat3, Vec3};
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

/// A small, fast hash for integer keys (grid cells, edges, triangles); the
/// standard SipHash guards against hostile keys, which are not a concern here.
#[derive(Default, Clone, Copy)]
pub struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_i32(&mut self, x: i32) {
        self.write_u64(x as u32 as u64);
    }
    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

pub type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;
pub type FastSet<K> = HashSet<K, BuildHasherDefault<FastHasher>>;

/// Root of `x` in a union-find forest stored as parent links, halving the path
/// on the way up.
pub(crate) fn find_root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Plain triangle mesh: positions and counter-clockwise triangles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Limits applied while loading, so a huge file fails with a message instead of
/// exhausting memory.
#[derive(Debug, Clone, Copy)]
pub struct LoadLimits {
    pub max_vertices: usize,
    pub max_faces: usize,
}

impl Default for LoadLimits {
    fn default() -> Self {
        // About 1.5 GB of working memory at the top end, well inside a browser tab's
        // 4 GB wasm32 address space.
        LoadLimits {
            max_vertices: 5_000_000,
            max_faces: 10_000_000,
        }
    }
}

/// The input as loaded, and its cleaned, welded version.
#[derive(Debug, Clone)]
pub struct LoadedMesh {
    /// Vertices as the loader returned them (all groups concatenated, in file order
    /// within each group).
    pub input_positions: Vec<Vec3>,
    /// Triangles over `input_positions` (after triangulation).
    pub input_triangles: Vec<[u32; 3]>,
    /// Welded, cleaned mesh.
    pub mesh: TriMesh,
    /// For each input vertex, its vertex in `mesh`.
    pub welded_from_input: Vec<u32>,
    /// Connected component of each welded vertex, 0 = the largest by area.
    pub component: Vec<u32>,
    /// Surface area of each component, largest first.
    pub component_area: Vec<f32>,
    /// The main piece with its small holes filled, once asked for (see
    /// `pipeline`): the search over surfaces asks more than once.
    pub main_filled: std::cell::OnceCell<(TriMesh, usize, bool)>,
    /// The whole mesh with its small holes filled, once a proxy of it came
    /// out empty (`None`: it had none to fill); each proxy tried asks.
    pub mesh_filled: std::cell::OnceCell<Option<TriMesh>>,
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

    /// Unique undirected edges, each as (lower, higher) vertex index.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut edges = self.sides();
        edges.dedup();
        edges
    }

    /// The three sides of every triangle as (lower, higher) vertex index,
    /// sorted: an edge appears once per triangle on it.
    pub fn sides(&self) -> Vec<(u32, u32)> {
        let mut sides: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| edge(t[k], t[(k + 1) % 3])))
            .collect();
        sides.sort_unstable();
        sides
    }

    /// Connected components by shared vertices: component index per vertex and the count.
    /// Vertices used by no triangle get their own components.
    pub fn components(&self) -> (Vec<u32>, usize) {
        let n = self.positions.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for t in &self.triangles {
            let r0 = find_root(&mut parent, t[0]);
            for &v in &t[1..] {
                let r = find_root(&mut parent, v);
                if r != r0 {
                    parent[r as usize] = r0;
                }
            }
        }
        let mut label = vec![u32::MAX; n];
        let mut count = 0u32;
        let mut out = vec![0u32; n];
        for (v, slot) in out.iter_mut().enumerate() {
            let r = find_root(&mut parent, v as u32) as usize;
            if label[r] == u32::MAX {
                label[r] = count;
                count += 1;
            }
            *slot = label[r];
        }
        (out, count as usize)
    }

    /// How many handles (loops through the solid, as a torus has one) the
    /// surface has, over all its pieces: see [`Topology`]. A hand resting on
    /// a hip closes one such loop.
    pub fn handles(&self) -> usize {
        Topology::new(self).count(|_| true).handles
    }

    /// The mesh with its small holes closed, how many were, and whether it is
    /// closed then: each loop of border edges (sides of one triangle only)
    /// shorter than `max_length` gets a fan of triangles from the centre of
    /// its vertices, facing the way the triangles round it do. A scan's holes
    /// (under a foot, in an armpit) let the outside into the voxel solid and
    /// keep the input from being used itself. A loop through a vertex with
    /// more than one border edge leaving it (where two holes touch) is left
    /// open.
    pub fn fill_holes(&self, max_length: f32) -> (Option<TriMesh>, usize, bool) {
        // Each side as its edge (lower, higher vertex) and, in the last bit,
        // whether the triangle runs it from the higher vertex; sorted, a
        // border edge is a run of one.
        let mut sides: Vec<u64> = self
            .triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let (lo, hi) = edge(a, b);
                    (u64::from(lo) << 33) | (u64::from(hi) << 1) | u64::from(a > b)
                })
            })
            .collect();
        sides.sort_unstable();
        let runs = sides.chunk_by(|a, b| a >> 1 == b >> 1);
        if runs.clone().all(|run| run.len() == 2) {
            return (None, 0, true);
        }
        let manifold = runs.clone().all(|run| run.len() <= 2);
        // The border half-edges, in the direction their triangle runs them.
        let mut next: FastMap<u32, u32> = FastMap::default();
        let mut forks = FastSet::default();
        for run in runs.filter(|run| run.len() == 1) {
            let (lo, hi) = ((run[0] >> 33) as u32, ((run[0] >> 1) & 0xffff_ffff) as u32);
            let (a, b) = if run[0] & 1 == 1 { (hi, lo) } else { (lo, hi) };
            if next.insert(a, b).is_some() {
                forks.insert(a);
            }
        }
        let mut filled: Option<TriMesh> = None;
        let mut count = 0;
        let mut open = 0;
        let mut done = FastSet::default();
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        for start in starts {
            if done.contains(&start) {
                continue;
            }
            let mut ring = vec![start];
            let mut v = start;
            let looped = loop {
                done.insert(v);
                let Some(&w) = next.get(&v) else { break false };
                if w == start {
                    break true;
                }
                if done.contains(&w) || ring.len() > next.len() {
                    break false;
                }
                ring.push(w);
                v = w;
            };
            let point = |v: u32| self.positions[v as usize];
            let length: f32 = (0..ring.len())
                .map(|i| point(ring[i]).distance(point(ring[(i + 1) % ring.len()])))
                .sum();
            let fillable = looped && ring.len() >= 3 && !ring.iter().any(|v| forks.contains(v));
            if !(fillable && length < max_length) {
                open += 1;
                continue;
            }
            let centre = ring.iter().map(|&v| point(v)).sum::<Vec3>() / ring.len() as f32;
            let filled = filled.get_or_insert_with(|| self.clone());
            let c = filled.positions.len() as u32;
            filled.positions.push(centre);
            for i in 0..ring.len() {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                filled.triangles.push([b, a, c]);
            }
            count += 1;
        }
        // Edges on three or more triangles leave it open too.
        (filled, count, open == 0 && manifold)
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

    /// Which vertices lie on the surface's border: on an edge of one triangle only.
    pub fn border_vertices(&self) -> Vec<bool> {
        let sides = self.sides();
        let mut border = vec![false; self.positions.len()];
        for run in sides.chunk_by(|a, b| a == b).filter(|run| run.len() == 1) {
            border[run[0].0 as usize] = true;
            border[run[0].1 as usize] = true;
        }
        border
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

    /// Principal axes of the surface (area-weighted covariance of the triangles),
    /// as the columns of a rotation, largest spread first. The frame turns with the
    /// mesh, so work done in it does not depend on how the input was oriented.
    pub fn principal_frame(&self) -> Mat3 {
        let mut total = 0.0f64;
        let mut mean = DVec3::ZERO;
        for t in &self.triangles {
            let a = self.triangle_area(*t) as f64;
            let c = t
                .iter()
                .map(|&v| self.positions[v as usize].as_dvec3())
                .sum::<DVec3>()
                / 3.0;
            mean += c * a;
            total += a;
        }
        if total <= 0.0 {
            return Mat3::IDENTITY;
        }
        mean /= total;
        // Exact second moment of each triangle: A/12 (Σ dᵢdᵢᵀ + (Σ dᵢ)(Σ dᵢ)ᵀ).
        let outer = |d: DVec3| DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        let mut cov = DMat3::ZERO;
        for t in &self.triangles {
            let a = self.triangle_area(*t) as f64;
            let d = t.map(|v| self.positions[v as usize].as_dvec3() - mean);
            let sum = d[0] + d[1] + d[2];
            cov += (outer(d[0]) + outer(d[1]) + outer(d[2]) + outer(sum)) * (a / 12.0);
        }
        let axes = symmetric_eigenvectors(cov / total);
        let x = axes.x_axis.normalize_or(DVec3::X);
        let y = (axes.y_axis - x * axes.y_axis.dot(x)).normalize_or(x.any_orthonormal_vector());
        // An eigenvector's sign is arbitrary: point each axis towards the
        // heavier tail of the surface along it (positive third moment), so the
        // frame turns with the mesh instead of depending on its coordinates.
        let skew = |axis: DVec3| {
            let mut m3 = 0.0;
            for t in &self.triangles {
                let a = self.triangle_area(*t) as f64;
                let c = t
                    .iter()
                    .map(|&v| self.positions[v as usize].as_dvec3())
                    .sum::<DVec3>()
                    / 3.0;
                m3 += a * (c - mean).dot(axis).powi(3);
            }
            m3
        };
        let x = if skew(x) < 0.0 { -x } else { x };
        let y = if skew(y) < 0.0 { -y } else { y };
        Mat3::from_cols(x.as_vec3(), y.as_vec3(), x.cross(y).as_vec3())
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

/// An undirected edge as (lower, higher) vertex index.
pub(crate) fn edge(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// A surface's edges with the triangles on each, for counting the handles
/// and pieces of the surface, or of what is left of it when some triangles
/// are taken away, without copying it.
///
/// Handles (the genus) come from the Euler characteristic: V - E + F =
/// 2 pieces - 2 handles - holes, where a hole is a loop of border edges (on
/// one remaining triangle only). Vertices no remaining triangle uses do not
/// count.
pub struct Topology {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// (edge, triangle) for each side of each triangle, sorted by edge.
    sides: Vec<((u32, u32), u32)>,
}

/// What [`Topology::count`] finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    pub handles: usize,
    pub pieces: usize,
    /// Length of the longest loop of border edges (0 on a closed surface).
    pub longest_hole: f32,
}

impl Topology {
    pub fn new(mesh: &TriMesh) -> Topology {
        let mut sides: Vec<((u32, u32), u32)> = mesh
            .triangles
            .iter()
            .enumerate()
            .flat_map(|(i, t)| (0..3).map(move |k| (edge(t[k], t[(k + 1) % 3]), i as u32)))
            .collect();
        sides.sort_unstable();
        Topology {
            positions: mesh.positions.clone(),
            triangles: mesh.triangles.clone(),
            sides,
        }
    }

    /// Each edge with two triangles on it, and the two, in order of the edge.
    pub fn two_sided_edges(&self) -> impl Iterator<Item = ((u32, u32), [u32; 2])> + '_ {
        self.sides
            .chunk_by(|a, b| a.0 == b.0)
            .filter_map(|run| match run {
                [(e, t), (_, u)] => Some((*e, [*t, *u])),
                _ => None,
            })
    }

    /// Handles and pieces of the triangles for which `kept` holds.
    pub fn count(&self, kept: impl Fn(usize) -> bool) -> Shape {
        let n = self.positions.len();
        let mut used = vec![false; n];
        let mut piece_of: Vec<u32> = (0..n as u32).collect();
        let mut faces = 0i64;
        for (i, t) in self.triangles.iter().enumerate() {
            if !kept(i) {
                continue;
            }
            faces += 1;
            let r0 = find_root(&mut piece_of, t[0]);
            for &v in t {
                used[v as usize] = true;
                let r = find_root(&mut piece_of, v);
                if r != r0 {
                    piece_of[r as usize] = r0;
                }
            }
        }
        let mut edges = 0i64;
        let mut loop_of: Vec<u32> = (0..n as u32).collect();
        let mut on_border = vec![false; n];
        let mut border = Vec::new();
        for run in self.sides.chunk_by(|a, b| a.0 == b.0) {
            let on = run.iter().filter(|(_, t)| kept(*t as usize)).count();
            if on == 0 {
                continue;
            }
            edges += 1;
            if on == 1 {
                let (a, b) = run[0].0;
                on_border[a as usize] = true;
                on_border[b as usize] = true;
                let (ra, rb) = (find_root(&mut loop_of, a), find_root(&mut loop_of, b));
                loop_of[ra as usize] = rb;
                border.push((a, b));
            }
        }
        let mut hole_length = vec![0.0f32; n];
        for (a, b) in border {
            let root = find_root(&mut loop_of, a);
            hole_length[root as usize] +=
                self.positions[a as usize].distance(self.positions[b as usize]);
        }
        let mut vertices = 0i64;
        let (mut pieces, mut holes) = (0i64, 0i64);
        for v in 0..n as u32 {
            if !used[v as usize] {
                continue;
            }
            vertices += 1;
            pieces += i64::from(find_root(&mut piece_of, v) == v);
            holes += i64::from(on_border[v as usize] && find_root(&mut loop_of, v) == v);
        }
        let euler = vertices - edges + faces;
        Shape {
            handles: ((2 * pieces - holes - euler) / 2).max(0) as usize,
            pieces: pieces as usize,
            longest_hole: hole_length.iter().copied().fold(0.0, f32::max),
        }
    }
}

/// Eigenvectors of a symmetric positive semi-definite 3×3 matrix, as columns
/// sorted by decreasing eigenvalue: power iteration, then again on the matrix
/// with the first direction removed; the third is their cross product.
fn symmetric_eigenvectors(m: DMat3) -> DMat3 {
    let dominant = |m: DMat3, avoid: Option<DVec3>| {
        // Start from the column of largest norm, which is rarely orthogonal
        // to the answer (a zero matrix gives X).
        let mut v = [m.x_axis, m.y_axis, m.z_axis]
            .into_iter()
            .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
            .unwrap_or(DVec3::X);
        for _ in 0..500 {
            if let Some(a) = avoid {
                v -= a * v.dot(a);
            }
            let next = m * v;
            if next.length_squared() < 1e-300 {
                break;
            }
            v = next.normalize();
        }
        v.normalize_or(DVec3::X)
    };
    let first = dominant(m, None);
    let lambda = first.dot(m * first);
    let rest = m - DMat3::from_cols(first * first.x, first * first.y, first * first.z) * lambda;
    let mut second = dominant(rest, Some(first));
    second = (second - first * second.dot(first)).normalize_or(first.any_orthonormal_vector());
    DMat3::from_cols(first, second, first.cross(second))
}

/// Texture coordinates of a parsed OBJ. OBJ indexes them apart from the
/// positions (`f v/vt`), so one vertex can carry different coordinates on
/// different faces (a UV seam): they are kept per triangle corner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TexCoords {
    /// The coordinates as in the file (`vt u v`; v grows upwards).
    pub uvs: Vec<[f32; 2]>,
    /// For each triangle of the parsed mesh (same order), the `uvs` index of
    /// each corner.
    pub triangles: Vec<[u32; 3]>,
}

/// Parse OBJ bytes. Polygons are triangulated; points and lines are ignored.
pub fn parse_obj(bytes: &[u8], limits: LoadLimits) -> Result<TriMesh, Error> {
    parse_obj_inner(bytes, limits, false).map(|(mesh, _)| mesh)
}

/// [`parse_obj`], also returning the texture coordinates when the file has any
/// (`None` otherwise). The mesh is the same as [`parse_obj`]'s.
pub fn parse_obj_with_uvs(
    bytes: &[u8],
    limits: LoadLimits,
) -> Result<(TriMesh, Option<TexCoords>), Error> {
    parse_obj_inner(bytes, limits, true)
}

fn parse_obj_inner(
    bytes: &[u8],
    limits: LoadLimits,
    want_uvs: bool,
) -> Result<(TriMesh, Option<TexCoords>), Error> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(Error::EmptyInput);
    }
    // A cheap pre-scan: refuse binary data and oversized files before the parser
    // allocates for them.
    if bytes.contains(&0) {
        return Err(Error::NotObj("it contains binary data".into()));
    }
    let (mut v_lines, mut f_lines) = (0usize, 0usize);
    for line in bytes.split(|&b| b == b'\n') {
        let line = line.trim_ascii_start();
        if line.starts_with(b"v ") || line.starts_with(b"v\t") {
            v_lines += 1;
        } else if line.starts_with(b"f ") || line.starts_with(b"f\t") {
            f_lines += 1;
        }
    }
    if v_lines == 0 {
        return Err(Error::NotObj("it has no vertex ('v') lines".into()));
    }
    if v_lines > limits.max_vertices {
        return Err(Error::TooLarge {
            what: "vertices",
            count: v_lines,
            limit: limits.max_vertices,
        });
    }
    if f_lines == 0 {
        return Err(Error::NoFaces);
    }
    if f_lines > limits.max_faces {
        return Err(Error::TooLarge {
            what: "faces",
            count: f_lines,
            limit: limits.max_faces,
        });
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| match e {
        tobj::LoadError::FaceVertexOutOfBounds => {
            Error::BadIndex("a face index is out of range".into())
        }
        tobj::LoadError::ReadError => Error::NotObj("it is not valid UTF-8 text".into()),
        other => Error::NotObj(other.to_string()),
    })?;
    let mut mesh = TriMesh::default();
    // tobj gives every group the file's texture coordinates when there are any,
    // or none to any group; a group whose corners do not line up gets (0, 0).
    let has_uvs = want_uvs && models.iter().any(|m| !m.mesh.texcoords.is_empty());
    let mut uvs = TexCoords::default();
    for model in &models {
        let base = mesh.positions.len() as u32;
        let m = &model.mesh;
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        mesh.triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|c| [c[0] + base, c[1] + base, c[2] + base]),
        );
        if has_uvs {
            let uv_base = uvs.uvs.len() as u32;
            let count = (m.texcoords.len() / 2) as u32;
            let corners_ok = m.texcoord_indices.len() == m.indices.len()
                && m.texcoord_indices.iter().all(|&i| i < count);
            if corners_ok {
                uvs.uvs
                    .extend(m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]));
                uvs.triangles.extend(
                    m.texcoord_indices
                        .chunks_exact(3)
                        .map(|c| [c[0] + uv_base, c[1] + uv_base, c[2] + uv_base]),
                );
            } else {
                uvs.uvs.push([0.0, 0.0]);
                uvs.triangles
                    .extend(m.indices.chunks_exact(3).map(|_| [uv_base; 3]));
            }
        }
    }
    mesh.validate()?;
    if mesh.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    Ok((mesh, has_uvs.then_some(uvs)))
}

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

/// Edges that join separate pieces of a mesh (`component` labels each vertex's piece).
///
/// Where pieces touch or overlap (within `radius`), each vertex gets an edge to
/// the nearest vertex of every other piece in reach, so paths cross freely
/// there. Pieces still apart after that (an armour plate a little off the body)
/// are then linked, nearest pair first, to the nearest other group within
/// `far_radius`, like a minimum spanning tree over the groups; pieces farther
/// than that stay apart.
pub fn proximity_bridges(
    mesh: &TriMesh,
    component: &[u32],
    radius: f32,
    far_radius: f32,
) -> Vec<(u32, u32)> {
    link_apart(
        mesh,
        component,
        seams(mesh, component, radius),
        radius,
        far_radius,
    )
}

/// The second part of [`proximity_bridges`]: `bridges` (the [`seams`] within
/// `radius`), and links from the pieces they leave apart from the largest group.
pub fn link_apart(
    mesh: &TriMesh,
    component: &[u32],
    mut bridges: Vec<(u32, u32)>,
    radius: f32,
    far_radius: f32,
) -> Vec<(u32, u32)> {
    let pieces = piece_count(component);
    let mut parent = groups(component, &bridges);
    // Pieces not yet in the largest group look farther for a partner.
    let mut group_size = vec![0usize; pieces];
    for &c in component {
        group_size[find_root(&mut parent, c) as usize] += 1;
    }
    let largest = (0..pieces).max_by_key(|&g| group_size[g]).unwrap_or(0) as u32;
    let group: Vec<u32> = (0..pieces as u32)
        .map(|c| find_root(&mut parent, c))
        .collect();
    let apart = |v: u32| group[component[v as usize] as usize] != largest;
    if radius > 0.0 && far_radius > radius && (0..mesh.positions.len() as u32).any(apart) {
        let mut candidates: Vec<(f32, u32, u32)> =
            pairs_within(mesh, component, far_radius, false, &apart)
                .into_iter()
                .map(|(a, b)| {
                    (
                        mesh.positions[a as usize].distance(mesh.positions[b as usize]),
                        a,
                        b,
                    )
                })
                .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (_, a, b) in candidates {
            let (ra, rb) = (
                find_root(&mut parent, component[a as usize]),
                find_root(&mut parent, component[b as usize]),
            );
            if ra != rb {
                parent[ra as usize] = rb;
                bridges.push((a, b));
            }
        }
    }
    bridges
}

/// The bridges along seams, the first part of [`proximity_bridges`]: where
/// two pieces are within `radius` of each other over enough of the smaller
/// one, an edge from each vertex there to the nearest vertex of the other.
pub fn seams(mesh: &TriMesh, component: &[u32], radius: f32) -> Vec<(u32, u32)> {
    if !(radius > 0.0) {
        return Vec::new();
    }
    let near = pairs_within(mesh, component, radius, true, &|_| true);
    let pieces = piece_count(component);
    // Two pieces are joined where they overlap along a seam (a joint ring in a
    // limb, armour on a body), not where they merely touch at a few points (a
    // hand resting on a thigh or on the head): keep a pair of pieces only when
    // enough of the smaller one lies within reach of the other.
    let mut piece_size = vec![0usize; pieces];
    for &c in component {
        piece_size[c as usize] += 1;
    }
    let mut contact: FastMap<(u32, u32), FastSet<u32>> = FastMap::default();
    for &(a, b) in &near {
        let (ca, cb) = (component[a as usize], component[b as usize]);
        let key = (ca.min(cb), ca.max(cb));
        let entry = contact.entry(key).or_default();
        entry.insert(a);
        entry.insert(b);
    }
    let joined = |ca: u32, cb: u32| {
        let key = (ca.min(cb), ca.max(cb));
        let smaller = piece_size[ca as usize].min(piece_size[cb as usize]);
        contact
            .get(&key)
            .is_some_and(|v| v.len() >= 4.max(smaller / 20))
    };
    near.into_iter()
        .filter(|&(a, b)| joined(component[a as usize], component[b as usize]))
        .collect()
}

/// The largest share of the area (`piece_area`: each piece's) that `bridges`
/// join into one group of pieces.
pub fn largest_group_share(component: &[u32], piece_area: &[f32], bridges: &[(u32, u32)]) -> f32 {
    let mut parent = groups(component, bridges);
    let mut area = vec![0.0f32; parent.len()];
    for (piece, &a) in piece_area.iter().enumerate().take(parent.len()) {
        area[find_root(&mut parent, piece as u32) as usize] += a;
    }
    let total: f32 = piece_area.iter().sum();
    area.iter().copied().fold(0.0, f32::max) / total.max(f32::MIN_POSITIVE)
}

fn piece_count(component: &[u32]) -> usize {
    component
        .iter()
        .copied()
        .max()
        .map_or(0, |m| m as usize + 1)
}

/// The groups of pieces that `bridges` join: a union-find forest over the pieces.
fn groups(component: &[u32], bridges: &[(u32, u32)]) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..piece_count(component) as u32).collect();
    for &(a, b) in bridges {
        let (ra, rb) = (
            find_root(&mut parent, component[a as usize]),
            find_root(&mut parent, component[b as usize]),
        );
        parent[ra as usize] = rb;
    }
    parent
}

/// The bridges that join the pieces as a tree, grown out from the largest
/// piece: pairs of pieces are taken in order of how near the largest piece
/// the nearer of the two is (in seams), the longest seams first among equals,
/// and a pair whose pieces are already joined through others is dropped. A
/// body's pieces join like its bones, in a tree out from the trunk; a hand
/// resting on the head, or two hands clasped together, adds a loop that closes
/// far out from the trunk, and this cuts it there (a seam between two hands
/// can be longer than either wrist's, so seam length alone would keep it).
/// With `ends_first`, seams along the side of a long piece come after all
/// others: a hand that lies across the other forearm (forearms crossed over
/// the head, into each other) is a piece nearer the trunk than its own wrist
/// is, by that forearm, and would be joined to it.
pub fn tree_of_pieces(
    bridges: &[(u32, u32)],
    component: &[u32],
    positions: &[Vec3],
    ends_first: bool,
) -> Vec<(u32, u32)> {
    let mut by_pair: FastMap<(u32, u32), Vec<(u32, u32)>> = FastMap::default();
    for &(a, b) in bridges {
        let (ca, cb) = (component[a as usize], component[b as usize]);
        by_pair
            .entry((ca.min(cb), ca.max(cb)))
            .or_default()
            .push((a, b));
    }
    let pairs: Vec<_> = by_pair.into_iter().collect();
    let pieces = piece_count(component);
    // How many seams from the largest piece (the trunk, on a body) each piece is.
    let mut next_to: Vec<Vec<u32>> = vec![Vec::new(); pieces];
    for ((a, b), _) in &pairs {
        next_to[*a as usize].push(*b);
        next_to[*b as usize].push(*a);
    }
    let mut hops = vec![u32::MAX; pieces];
    let mut queue = std::collections::VecDeque::new();
    if pieces > 0 {
        hops[0] = 0;
        queue.push_back(0u32);
    }
    while let Some(p) = queue.pop_front() {
        for &q in &next_to[p as usize] {
            if hops[q as usize] == u32::MAX {
                hops[q as usize] = hops[p as usize] + 1;
                queue.push_back(q);
            }
        }
    }
    let nearer_hops = |a: u32, b: u32| hops[a as usize].min(hops[b as usize]);
    // With `ends_first`, a seam along the side of a long piece (a hand lying
    // across a forearm, not at the forearm's end) waits until every seam at
    // the pieces' ends has been taken.
    let axes = if ends_first {
        piece_axes(positions, component, pieces)
    } else {
        Vec::new()
    };
    // Where the seam lies on `piece`: the centre of the bridges' ends there.
    let along_side = |piece: u32, edges: &[(u32, u32)]| {
        let (sum, count) = edges
            .iter()
            .flat_map(|&(x, y)| [x, y])
            .filter(|&v| component[v as usize] == piece)
            .fold((Vec3::ZERO, 0usize), |(s, n), v| {
                (s + positions[v as usize], n + 1)
            });
        axes[piece as usize].is_side(sum / count.max(1) as f32)
    };
    let mut pairs: Vec<PiecePair> = pairs
        .into_iter()
        .map(|((a, b), bridges)| PiecePair {
            along_side: ends_first && (along_side(a, &bridges) || along_side(b, &bridges)),
            hops: nearer_hops(a, b),
            pieces: (a, b),
            bridges,
        })
        .collect();
    pairs.sort_by(|x, y| {
        x.along_side
            .cmp(&y.along_side)
            .then(x.hops.cmp(&y.hops))
            .then(y.bridges.len().cmp(&x.bridges.len()))
            // Ties broken by the pieces' labels, so the result does not depend on hashing.
            .then(x.pieces.cmp(&y.pieces))
    });
    let mut parent: Vec<u32> = (0..pieces as u32).collect();
    let mut kept = Vec::new();
    for PiecePair {
        pieces: (ca, cb),
        bridges: edges,
        ..
    } in pairs
    {
        let (ra, rb) = (find_root(&mut parent, ca), find_root(&mut parent, cb));
        if ra != rb {
            parent[ra as usize] = rb;
            kept.extend(edges);
        }
    }
    kept
}

/// Two pieces that touch, as [`tree_of_pieces`] orders them.
struct PiecePair {
    along_side: bool,
    /// Seams from the largest piece to the nearer of the two.
    hops: u32,
    pieces: (u32, u32),
    bridges: Vec<(u32, u32)>,
}

/// A piece's long axis and its span along it, to tell a seam at its end (a
/// joint) from one along its side (a hand lying on an arm).
struct PieceAxis {
    centre: Vec3,
    axis: Vec3,
    span: (f32, f32),
    elongated: bool,
}

impl PieceAxis {
    /// Whether `point` lies along the piece's side: farther in from both
    /// ends of its span than [`SEAM_AT_END`] of its length, on a piece that
    /// is long and thin enough to have ends.
    fn is_side(&self, point: Vec3) -> bool {
        let t = (point - self.centre).dot(self.axis);
        let length = self.span.1 - self.span.0;
        let inside = (t - self.span.0).min(self.span.1 - t);
        self.elongated && inside > SEAM_AT_END * length
    }
}

/// See [`PieceAxis::is_side`]. On xbot, the seam of a hand lying across the
/// other forearm lies a quarter to a half of the forearm's length in from
/// its end; a joint's seam lies at the end.
const SEAM_AT_END: f32 = 0.2;

/// The long axis of each piece (`component` labels each vertex's piece):
/// the principal axis of its vertices, and their span along it.
fn piece_axes(positions: &[Vec3], component: &[u32], pieces: usize) -> Vec<PieceAxis> {
    let mut sum = vec![Vec3::ZERO; pieces];
    let mut count = vec![0usize; pieces];
    for (p, &c) in positions.iter().zip(component) {
        sum[c as usize] += *p;
        count[c as usize] += 1;
    }
    let centre: Vec<Vec3> = (0..pieces)
        .map(|k| sum[k] / count[k].max(1) as f32)
        .collect();
    let mut cov = vec![DMat3::ZERO; pieces];
    for (p, &c) in positions.iter().zip(component) {
        let d = (*p - centre[c as usize]).as_dvec3();
        cov[c as usize] += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let mut axes: Vec<PieceAxis> = (0..pieces)
        .map(|k| {
            let m = cov[k];
            let axis = symmetric_eigenvectors(m).x_axis;
            let largest = axis.dot(m * axis);
            let trace = m.x_axis.x + m.y_axis.y + m.z_axis.z;
            PieceAxis {
                centre: centre[k],
                axis: axis.as_vec3(),
                span: (f32::INFINITY, f32::NEG_INFINITY),
                // The variance along the axis over twice that across it (both
                // directions across summed): twice as long as wide, or more,
                // for a round section; a flat plate passes at about 1.4 to 1.
                elongated: largest > 2.0 * (trace - largest),
            }
        })
        .collect();
    for (p, &c) in positions.iter().zip(component) {
        let a = &mut axes[c as usize];
        let t = (*p - a.centre).dot(a.axis);
        a.span = (a.span.0.min(t), a.span.1.max(t));
    }
    axes
}

/// Vertex pairs of different pieces within `radius`: from each vertex, the
/// nearest vertex of each other piece (`all`), or only of the nearest other
/// piece. With `from` false for a vertex, it starts no pair of its own.
fn pairs_within(
    mesh: &TriMesh,
    component: &[u32],
    radius: f32,
    all: bool,
    from: &dyn Fn(u32) -> bool,
) -> Vec<(u32, u32)> {
    let key = |p: Vec3| {
        let q = (p / radius).floor();
        (q.x as i32, q.y as i32, q.z as i32)
    };
    let mut grid: FastMap<(i32, i32, i32), Vec<u32>> = FastMap::default();
    for (i, p) in mesh.positions.iter().enumerate() {
        grid.entry(key(*p)).or_default().push(i as u32);
    }
    let mut pairs = Vec::new();
    let mut nearest: Vec<(u32, u32, f32)> = Vec::new(); // (piece, vertex, distance)
    for (v, p) in mesh.positions.iter().enumerate() {
        if !from(v as u32) {
            continue;
        }
        let (kx, ky, kz) = key(*p);
        nearest.clear();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) else {
                        continue;
                    };
                    for &w in list {
                        let c = component[w as usize];
                        // Each pair once, unless only some vertices start pairs.
                        if c == component[v] || (all && (w as usize) < v) {
                            continue;
                        }
                        let d = p.distance(mesh.positions[w as usize]);
                        if d > radius {
                            continue;
                        }
                        match nearest.iter_mut().find(|e| e.0 == c) {
                            Some(e) if d < e.2 => *e = (c, w, d),
                            Some(_) => {}
                            None => nearest.push((c, w, d)),
                        }
                    }
                }
            }
        }
        if !all {
            if let Some(&best) = nearest.iter().min_by(|a, b| a.2.total_cmp(&b.2)) {
                nearest.clear();
                nearest.push(best);
            }
        }
        pairs.extend(nearest.iter().map(|&(_, w, _)| (v as u32, w)));
    }
    pairs
}

/// Parse, weld and analyse a mesh.
pub fn load_obj(bytes: &[u8], limits: LoadLimits) -> Result<LoadedMesh, Error> {
    let input = parse_obj(bytes, limits)?;
    clean(input)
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

    #[test]
    fn small_holes_are_filled_facing_out() {
        use crate::volume::tests::{assert_closed, cube_shell, volume};
        // A unit cube of 4 × 4 quads a face, with a hole of 2 × 2 quads in
        // one face and of one quad in another.
        let holes = |face: usize, i: usize, j: usize| {
            (face == 1 && (1..3).contains(&i) && (1..3).contains(&j))
                || (face == 4 && i == 0 && j == 3)
        };
        let (mesh, _) = weld(&cube_shell(Vec3::ZERO, Vec3::ONE, 4, &holes), 1e-6);
        assert!(!mesh.fill_holes(0.0).2, "open");
        let (filled, count, closed) = mesh.fill_holes(2.5);
        assert_eq!((count, closed), (2, true));
        let filled = filled.unwrap();
        assert_closed(&filled);
        assert!((volume(&filled) - 1.0).abs() < 1e-5, "{}", volume(&filled));
        // Holes 2 and 1 round; only the smaller is under 1.5.
        let (some, count, closed) = mesh.fill_holes(1.5);
        assert_eq!((count, closed), (1, false));
        let some = some.unwrap();
        assert_eq!(some.triangles.len(), mesh.triangles.len() + 4);
        // A closed mesh is left as it is.
        assert_eq!(filled.fill_holes(2.5), (None, 0, true));
    }

    #[test]
    fn seams_join_pieces_only_within_their_reach() {
        // Three balls of radius 1 in a row: the first two overlap, the third
        // has drifted 0.3 off the second.
        let ball = |c: f32| move |p: Vec3| (p - Vec3::new(c, 0.0, 0.0)).length() - 1.0;
        let mut mesh = TriMesh::default();
        for c in [0.0, 1.8, 4.1] {
            let piece = crate::volume::mesh_implicit(
                &ball(c),
                Vec3::new(c - 1.5, -1.5, -1.5),
                Vec3::new(c + 1.5, 1.5, 1.5),
                0.1,
            );
            let base = mesh.positions.len() as u32;
            mesh.positions.extend(&piece.positions);
            mesh.triangles
                .extend(piece.triangles.iter().map(|t| t.map(|v| v + base)));
        }
        let (component, pieces) = mesh.components();
        assert_eq!(pieces, 3);
        let mut area = vec![0.0f32; pieces];
        for t in &mesh.triangles {
            area[component[t[0] as usize] as usize] += mesh.triangle_area(*t);
        }
        let share = |radius: f32| {
            let seams = seams(&mesh, &component, radius);
            largest_group_share(&component, &area, &seams)
        };
        assert!((share(0.1) - 2.0 / 3.0).abs() < 0.01, "{}", share(0.1));
        // Reaching past the gap over enough of the ball (a twentieth of it).
        assert!((share(0.6) - 1.0).abs() < 1e-6, "{}", share(0.6));
        // The far links join the drifted ball at its one nearest point.
        let bridges = proximity_bridges(&mesh, &component, 0.1, 0.8);
        let third = component[mesh.positions.len() - 1];
        let to_third = bridges
            .iter()
            .filter(|&&(a, b)| (component[a as usize] == third) != (component[b as usize] == third))
            .count();
        assert_eq!(to_third, 1);
    }

    #[test]
    fn handles_are_counted_per_loop_through_the_solid() {
        use glam::Vec2;
        let torus = |p: Vec3, centre: Vec3| {
            let q = p - centre;
            (Vec2::new(q.x, q.z).length() - 1.0).hypot(q.y) - 0.35
        };
        let ball = |p: Vec3| p.length() - 1.0;
        let mesh = |f: &dyn Fn(Vec3) -> f32, hi: f32| {
            crate::volume::mesh_implicit(f, Vec3::splat(-1.5), Vec3::new(hi, 1.5, 1.5), 0.1)
        };
        assert_eq!(mesh(&ball, 1.5).handles(), 0);
        assert_eq!(mesh(&|p| torus(p, Vec3::ZERO), 1.5).handles(), 1);
        // Two tori side by side, apart: two pieces, two handles.
        let two = |p: Vec3| torus(p, Vec3::ZERO).min(torus(p, Vec3::new(3.0, 0.0, 0.0)));
        assert_eq!(mesh(&two, 4.5).handles(), 2);
        // A torus cut through across its tube, and a ball with a hole: none.
        let torus = mesh(&|p| torus(p, Vec3::ZERO), 1.5);
        let cut = torus.filter_vertices(|v| torus.positions[v as usize].x < 0.5);
        assert_eq!(cut.handles(), 0);
        let ball = mesh(&ball, 1.5);
        let holed = ball.filter_vertices(|v| ball.positions[v as usize].z < 0.8);
        assert_eq!(holed.handles(), 0);
    }

    #[test]
    fn a_loop_of_pieces_is_cut_at_its_shortest_seam() {
        // Pieces 0 (torso), 1 (arm), 2 (hand), 3 (head), two vertices each:
        // vertex 2k and 2k+1 belong to piece k. Seams: torso–arm 5 bridges,
        // arm–hand 4, torso–head 6, and a hand resting on the head, 2.
        let component: Vec<u32> = (0..8).map(|v| v / 2).collect();
        let seam = |a: u32, b: u32, n: usize| vec![(2 * a, 2 * b); n];
        let bridges: Vec<(u32, u32)> =
            [seam(0, 1, 5), seam(1, 2, 4), seam(0, 3, 6), seam(2, 3, 2)].concat();
        let tree = tree_of_pieces(&bridges, &component, &[Vec3::ZERO; 10], false);
        assert_eq!(tree.len(), 15, "all but the hand–head contact are kept");
        assert!(!tree.contains(&(4, 6)));
        // Without a loop nothing is dropped.
        let chain: Vec<(u32, u32)> = [seam(0, 1, 5), seam(1, 2, 1)].concat();
        assert_eq!(
            tree_of_pieces(&chain, &component, &[Vec3::ZERO; 10], false).len(),
            6
        );
    }

    #[test]
    fn a_hand_across_the_other_forearm_is_joined_at_its_wrist_with_ends_first() {
        // Piece 0 a trunk along y; 1 and 2 forearms along x, both joined to
        // the trunk at their ends; 3 a hand beyond the end of forearm 1 that
        // lies across the middle of forearm 2, over a longer seam than its
        // wrist's.
        let line = |from: Vec3, to: Vec3| (0..5).map(move |i| from.lerp(to, i as f32 / 4.0));
        let positions: Vec<Vec3> = line(Vec3::ZERO, Vec3::Y)
            .chain(line(Vec3::Y, Vec3::new(1.0, 1.0, 0.0)))
            .chain(line(Vec3::new(0.6, 1.02, 0.0), Vec3::new(1.6, 1.02, 0.0)))
            .chain([1.05, 1.1, 1.08].map(|x| Vec3::new(x, 1.0, 0.01)))
            .collect();
        let component: Vec<u32> = (0..18).map(|v: u32| (v / 5).min(3)).collect();
        let (trunk_top, wrist, middle_of_2, hand) = (4, 9, 12, 15);
        let bridges: Vec<(u32, u32)> = [
            vec![(trunk_top, 5); 5],
            vec![(trunk_top, 10); 5],
            vec![(wrist, hand); 2],
            vec![(middle_of_2, hand); 6],
        ]
        .concat();
        let tree = tree_of_pieces(&bridges, &component, &positions, true);
        assert!(tree.contains(&(wrist, hand)), "the wrist is kept");
        assert!(!tree.contains(&(middle_of_2, hand)), "the contact is cut");
        // In the plain order the longer seam wins.
        let plain = tree_of_pieces(&bridges, &component, &positions, false);
        assert!(plain.contains(&(middle_of_2, hand)) && !plain.contains(&(wrist, hand)));
    }

    #[test]
    fn hands_clasped_together_are_parted_however_long_their_seam() {
        // Pieces 0 (torso), 1 and 2 (arms), 3 and 4 (their hands); the hands
        // hold each other over a seam longer than either wrist's.
        let component: Vec<u32> = (0..10).map(|v| v / 2).collect();
        let seam = |a: u32, b: u32, n: usize| vec![(2 * a, 2 * b); n];
        let bridges: Vec<(u32, u32)> = [
            seam(0, 1, 5),
            seam(0, 2, 5),
            seam(1, 3, 3),
            seam(2, 4, 3),
            seam(3, 4, 8),
        ]
        .concat();
        let tree = tree_of_pieces(&bridges, &component, &[Vec3::ZERO; 10], false);
        assert_eq!(tree.len(), 16, "both wrists kept");
        assert!(!tree.contains(&(6, 8)), "the hands' seam is cut");
    }

    const CUBE_WITH_SEAMS: &str =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
        v 0 0 0\n\
        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 9 5 8\nf 4 9 5 8\n";

    #[test]
    fn quads_are_triangulated_and_seams_welded() {
        let loaded = load_obj(CUBE_WITH_SEAMS.as_bytes(), LoadLimits::default()).unwrap();
        assert_eq!(loaded.input_positions.len(), 9);
        assert_eq!(loaded.mesh.positions.len(), 8);
        // 6 quads -> 12 triangles; the repeated face is dropped.
        assert_eq!(loaded.mesh.triangles.len(), 12);
        assert_eq!(loaded.welded_from_input[8], loaded.welded_from_input[0]);
        assert_eq!(loaded.component_area.len(), 1);
        assert!((loaded.mesh.area() - 6.0).abs() < 1e-5);
    }

    #[test]
    fn bad_inputs_get_their_own_errors() {
        let limits = LoadLimits::default();
        assert_eq!(parse_obj(b"", limits), Err(Error::EmptyInput));
        assert_eq!(parse_obj(b"  \n", limits), Err(Error::EmptyInput));
        assert!(matches!(
            parse_obj(b"hello world\n", limits),
            Err(Error::NotObj(_))
        ));
        assert!(matches!(
            parse_obj(&[0x89, b'P', b'N', b'G', 0, 1, 2], limits),
            Err(Error::NotObj(_))
        ));
        assert_eq!(
            parse_obj(b"v 0 0 0\nv 1 0 0\n", limits),
            Err(Error::NoFaces)
        );
        assert_eq!(
            parse_obj(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", limits),
            Err(Error::NonFiniteVertex(2))
        );
        assert_eq!(
            parse_obj(b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", limits),
            Err(Error::NonFiniteVertex(2))
        );
        assert!(matches!(
            parse_obj(b"v 0 0 0\nv 1 0 0\nf 1 2 7\n", limits),
            Err(Error::BadIndex(_))
        ));
        let small = LoadLimits {
            max_vertices: 2,
            max_faces: 10,
        };
        assert!(matches!(
            parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", small),
            Err(Error::TooLarge { .. })
        ));
    }

    #[test]
    fn degenerate_faces_are_dropped() {
        let loaded = load_obj(
            b"v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n",
            LoadLimits::default(),
        );
        assert!(matches!(loaded, Err(Error::Degenerate(_))));
        let loaded = load_obj(
            b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            LoadLimits::default(),
        );
        assert_eq!(loaded.err(), Some(Error::NoFaces));
    }

    #[test]
    fn principal_frame_follows_a_long_box() {
        // A box long along (1, 1, 0): its first principal axis is that diagonal.
        let mut obj = String::new();
        let axis = Vec3::new(1.0, 1.0, 0.0).normalize();
        let side = Vec3::new(-1.0, 1.0, 0.0).normalize();
        for i in 0..8 {
            let p = axis * if i & 1 == 0 { -2.0 } else { 2.0 }
                + side * if i & 2 == 0 { -0.5 } else { 0.5 }
                + Vec3::Z * if i & 4 == 0 { -0.2 } else { 0.2 };
            obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
        obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
        let mesh = load_obj(obj.as_bytes(), LoadLimits::default())
            .unwrap()
            .mesh;
        let frame = mesh.principal_frame();
        assert!(frame.x_axis.dot(axis).abs() > 0.999, "{:?}", frame);
        assert!(frame.y_axis.dot(side).abs() > 0.999, "{:?}", frame);
        assert!((frame.determinant() - 1.0).abs() < 1e-4);
    }

    #[test]
    fn components_are_ranked_by_area() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 9 0 0\nv 5 4 0\nf 1 2 3\nf 4 5 6\n";
        let loaded = load_obj(obj.as_bytes(), LoadLimits::default()).unwrap();
        assert_eq!(loaded.component_area.len(), 2);
        assert_eq!(loaded.component[3], 0, "the big triangle is component 0");
        assert_eq!(loaded.component[0], 1);
    }
}
