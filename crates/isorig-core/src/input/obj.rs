//! OBJ parsing: vertices (read in double precision), texture coordinates and
//! faces, polygons triangulated as fans; for a rigged file also `mtllib`
//! and `usemtl` (which material each face uses, [`MaterialGroups`]); points,
//! lines, normals and the other statements are skipped. A pre-scan counts vertices and
//! triangles so the limits refuse a file before anything is allocated for it.
//!
//! The mesh comes out as the OBJ readers before it gave it (tobj, whose
//! order the tests check this against): each group (`o`, `g`) takes the
//! vertices its faces use, in the order they are first used, and the groups
//! follow each other.

use super::frame::{check_size, origin_for};
use super::lines::{coordinate, for_each_line, integer, number, Line};
use super::LoadLimits;
use crate::{Error, TriMesh};
use glam::DVec3;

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

/// The materials an OBJ names: the `mtllib` files and which faces use which
/// `usemtl` material. Names are kept as written (any bytes, read as UTF-8
/// with replacement characters); which file and material they mean is
/// [`super::mtl`]'s to resolve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MaterialGroups {
    /// Each `mtllib` statement's text after the keyword, in file order.
    pub libraries: Vec<String>,
    /// The `usemtl` names, in the order first used.
    pub names: Vec<String>,
    /// Runs of triangles (of the parsed mesh, same order): the first
    /// triangle of each run and its index in `names`, or [`NO_MATERIAL`]
    /// for faces before any `usemtl`, after an empty one or past
    /// [`MAX_MATERIALS`]. First triangles increase; empty when no `usemtl`
    /// names a material.
    pub runs: Vec<(u32, u32)>,
    /// Distinct `usemtl` names past [`MAX_MATERIALS`], whose faces have none.
    pub dropped: usize,
}

/// The run index of faces without a material.
pub const NO_MATERIAL: u32 = u32::MAX;

/// Distinct materials kept: each becomes a primitive of the rigged file. The
/// characters of the bench use at most a few dozen; a file naming thousands
/// is more likely one material per face, which a GLB should not mirror.
pub const MAX_MATERIALS: usize = 256;

impl MaterialGroups {
    /// The material of each of `count` triangles, run by run.
    pub fn per_triangle(&self, count: usize) -> impl Iterator<Item = u32> + '_ {
        let mut run = 0;
        (0..count).map(move |t| {
            while self
                .runs
                .get(run + 1)
                .is_some_and(|&(first, _)| first as usize <= t)
            {
                run += 1;
            }
            match self.runs.get(run) {
                Some(&(first, m)) if first as usize <= t => m,
                _ => NO_MATERIAL,
            }
        })
    }

    /// The material in use for triangles from `first` on.
    fn set(&mut self, first: usize, material: u32) {
        let current = self.runs.last().map_or(NO_MATERIAL, |r| r.1);
        if current == material {
            return;
        }
        if self.runs.last().is_some_and(|r| r.0 as usize == first) {
            self.runs.pop();
            if self.runs.last().map_or(NO_MATERIAL, |r| r.1) == material {
                return;
            }
        }
        self.runs.push((first as u32, material));
    }

    fn use_name(&mut self, first: usize, name: &[u8]) {
        if name.is_empty() {
            self.set(first, NO_MATERIAL);
            return;
        }
        let name = String::from_utf8_lossy(name);
        let index = match self.names.iter().position(|n| *n == name) {
            Some(i) => i as u32,
            None if self.names.len() < MAX_MATERIALS => {
                self.names.push(name.into_owned());
                (self.names.len() - 1) as u32
            }
            None => {
                self.dropped += 1;
                NO_MATERIAL
            }
        };
        self.set(first, index);
    }
}

/// Parse OBJ bytes. Polygons are triangulated; points and lines are ignored.
/// The positions are in the file's frame, rounded to single precision.
pub fn parse_obj(bytes: &[u8], limits: LoadLimits) -> Result<TriMesh, Error> {
    read_obj(bytes, limits, false).map(|obj| obj.in_file_frame().mesh)
}

/// [`parse_obj`], also returning the texture coordinates when the file has any
/// (`None` otherwise). The mesh is the same as [`parse_obj`]'s.
pub fn parse_obj_with_uvs(
    bytes: &[u8],
    limits: LoadLimits,
) -> Result<(TriMesh, Option<TexCoords>), Error> {
    read_obj(bytes, limits, true).map(|obj| {
        let obj = obj.in_file_frame();
        (obj.mesh, obj.uvs)
    })
}

/// A parsed OBJ: its mesh with the positions less `origin` (zero unless the
/// mesh lies far from the file's origin, see [`origin_for`]).
pub(super) struct Obj {
    pub mesh: TriMesh,
    pub uvs: Option<TexCoords>,
    /// Read with the texture coordinates only.
    pub materials: MaterialGroups,
    pub origin: DVec3,
}

impl Obj {
    fn in_file_frame(mut self) -> Obj {
        if self.origin != DVec3::ZERO {
            for p in &mut self.mesh.positions {
                *p = (p.as_dvec3() + self.origin).as_vec3();
            }
            self.origin = DVec3::ZERO;
        }
        self
    }
}

/// Parse `bytes` within `limits`, keeping texture coordinates if `want_uvs`.
pub(super) fn read_obj(bytes: &[u8], limits: LoadLimits, want_uvs: bool) -> Result<Obj, Error> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) || bytes == b"\xEF\xBB\xBF" {
        return Err(Error::EmptyInput);
    }
    if bytes.contains(&0) {
        let utf16 = bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF");
        return Err(Error::NotObj(if utf16 {
            "it is UTF-16 text; save it as UTF-8 or ASCII".into()
        } else {
            "it contains binary data".into()
        }));
    }
    let counts = Counts::of(bytes)?;
    counts.check(limits)?;
    let mut parsed = Parsed::with_room(&counts, want_uvs);
    for_each_line(bytes, |line| parsed.line(line))?;
    parsed.assemble()
}

/// What the pre-scan counts.
#[derive(Debug, Default, PartialEq)]
struct Counts {
    vertices: usize,
    texcoords: usize,
    /// A polygon of n corners is n - 2 triangles.
    triangles: usize,
}

impl Counts {
    fn of(bytes: &[u8]) -> Result<Counts, Error> {
        let mut counts = Counts::default();
        for_each_line(bytes, |line| {
            let mut words = line.words();
            match words.next() {
                Some(b"v") => counts.vertices += 1,
                Some(b"vt") => counts.texcoords += 1,
                Some(b"f") => counts.triangles += words.count().saturating_sub(2),
                _ => {}
            }
            Ok(())
        })?;
        Ok(counts)
    }

    fn check(&self, limits: LoadLimits) -> Result<(), Error> {
        if self.vertices == 0 {
            return Err(Error::NotObj("it has no vertex ('v') lines".into()));
        }
        // A UV seam gives a vertex a second pair of coordinates; twice the
        // vertex limit leaves room for every seam a mesh has.
        let limits = [
            ("vertices", self.vertices, limits.max_vertices),
            ("triangles", self.triangles, limits.max_faces),
            (
                "texture coordinates",
                self.texcoords,
                limits.max_vertices.saturating_mul(2),
            ),
        ];
        for (what, count, limit) in limits {
            if count > limit {
                return Err(Error::TooLarge { what, count, limit });
            }
        }
        if self.triangles == 0 {
            return Err(Error::NoFaces);
        }
        Ok(())
    }
}

/// A corner without texture coordinates.
const NO_UV: u32 = u32::MAX;

/// The file's statements as read, before the groups take their vertices.
struct Parsed {
    want_uvs: bool,
    /// Every `v`, in file order.
    positions: Vec<DVec3>,
    /// Every `vt` when texture coordinates are wanted.
    uvs: Vec<[f32; 2]>,
    /// `vt` lines read so far (kept or not), for relative indices.
    uv_lines: usize,
    /// Triangles over file vertex numbers (0-based).
    triangles: Vec<[u32; 3]>,
    /// Texture coordinate numbers of each triangle's corners, or empty when
    /// no corner names one.
    uv_triangles: Vec<[u32; 3]>,
    groups: Vec<Group>,
    /// The largest vertex number a face uses, and its line.
    max_vertex: Option<(u32, usize)>,
    materials: MaterialGroups,
}

/// The triangles of one group end at `end`; `uv_lines` `vt` lines were read
/// by its end (the readers before gave a group coordinates only then).
struct Group {
    end: usize,
    uv_lines: usize,
}

impl Parsed {
    fn with_room(counts: &Counts, want_uvs: bool) -> Parsed {
        Parsed {
            want_uvs,
            positions: Vec::with_capacity(counts.vertices),
            uvs: Vec::with_capacity(if want_uvs { counts.texcoords } else { 0 }),
            uv_lines: 0,
            triangles: Vec::with_capacity(counts.triangles),
            uv_triangles: Vec::new(),
            groups: Vec::new(),
            max_vertex: None,
            materials: MaterialGroups::default(),
        }
    }

    fn line(&mut self, line: &Line) -> Result<(), Error> {
        let mut words = line.words();
        match words.next() {
            Some(b"v") => self.vertex(line, words),
            Some(b"vt") => {
                self.uv_lines += 1;
                if self.want_uvs {
                    // Unreadable coordinates are 0: they only colour the
                    // rigged file, and the mesh is still worth rigging.
                    let mut uv = [0.0f32; 2];
                    for (c, word) in uv.iter_mut().zip(words) {
                        *c = number(word).map_or(0.0, |x| x as f32);
                        if !c.is_finite() {
                            *c = 0.0;
                        }
                    }
                    self.uvs.push(uv);
                }
                Ok(())
            }
            Some(b"f") => self.face(line, words),
            Some(b"o" | b"g") => {
                self.end_group();
                Ok(())
            }
            Some(b"usemtl") if self.want_uvs => {
                let first = self.triangles.len();
                self.materials.use_name(first, line.rest());
                Ok(())
            }
            Some(b"mtllib") if self.want_uvs => {
                let rest = line.rest();
                // A hostile file may repeat it endlessly; a few are plenty.
                if !rest.is_empty() && self.materials.libraries.len() < 16 {
                    let name = String::from_utf8_lossy(rest).into_owned();
                    if !self.materials.libraries.contains(&name) {
                        self.materials.libraries.push(name);
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn vertex<'a>(
        &mut self,
        line: &Line,
        mut words: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), Error> {
        let number_in_file = self.positions.len() + 1;
        let mut p = [0.0f64; 3];
        for (k, c) in p.iter_mut().enumerate() {
            let word = words.next().ok_or_else(|| {
                Error::NotObj(format!(
                    "line {}: vertex {number_in_file} has {k} coordinates, not three",
                    line.number
                ))
            })?;
            *c = coordinate(word).ok_or_else(|| {
                Error::NotObj(format!(
                    "line {}: vertex {number_in_file} has '{}' where a number should be",
                    line.number,
                    shown(word)
                ))
            })?;
        }
        let mut p = DVec3::from_array(p);
        // One more number is a weight to divide by; three more are a colour.
        if let (Some(w), None) = (words.next().and_then(number), words.next()) {
            if w == 0.0 {
                return Err(Error::NotObj(format!(
                    "line {}: vertex {number_in_file} has a weight of 0",
                    line.number
                )));
            }
            p /= w;
        }
        self.positions.push(p);
        Ok(())
    }

    fn face<'a>(
        &mut self,
        line: &Line,
        words: impl Iterator<Item = &'a [u8]>,
    ) -> Result<(), Error> {
        let (mut first, mut previous) = (None, None);
        for word in words {
            let corner = self.corner(line, word)?;
            match (first, previous) {
                (None, _) => first = Some(corner),
                (Some(_), None) => previous = Some(corner),
                (Some(a), Some(b)) => {
                    self.push_triangle([a, b, corner]);
                    previous = Some(corner);
                }
            }
        }
        Ok(())
    }

    fn push_triangle(&mut self, corners: [(u32, u32); 3]) {
        self.triangles.push(corners.map(|c| c.0));
        let uv = corners.map(|c| c.1);
        if uv != [NO_UV; 3] && self.uv_triangles.is_empty() {
            self.uv_triangles.reserve_exact(self.triangles.capacity());
            self.uv_triangles
                .resize(self.triangles.len() - 1, [NO_UV; 3]);
        }
        if !self.uv_triangles.is_empty() || uv != [NO_UV; 3] {
            self.uv_triangles.push(uv);
        }
    }

    /// One face corner, `v`, `v/vt`, `v//vn` or `v/vt/vn`: its vertex and
    /// texture coordinate numbers (0-based; negative numbers count back from
    /// the last one read).
    fn corner(&mut self, line: &Line, word: &[u8]) -> Result<(u32, u32), Error> {
        let not_corner = || {
            Error::NotObj(format!(
                "line {}: '{}' is not a face corner (v, v/vt, v//vn or v/vt/vn)",
                line.number,
                shown(word)
            ))
        };
        let mut parts = word.split(|&b| b == b'/');
        let v = parts
            .next()
            .filter(|p| !p.is_empty())
            .ok_or_else(not_corner)?;
        let v = resolve(
            integer(v).ok_or_else(not_corner)?,
            self.positions.len(),
            line,
        )?;
        let vt = match parts.next() {
            Some(vt) if !vt.is_empty() => {
                resolve(integer(vt).ok_or_else(not_corner)?, self.uv_lines, line)?
            }
            _ => NO_UV,
        };
        if parts.nth(1).is_some() {
            return Err(not_corner());
        }
        if self.max_vertex.is_none_or(|(max, _)| v > max) {
            self.max_vertex = Some((v, line.number));
        }
        Ok((v, vt))
    }

    fn end_group(&mut self) {
        let start = self.groups.last().map_or(0, |g| g.end);
        if self.triangles.len() > start {
            self.groups.push(Group {
                end: self.triangles.len(),
                uv_lines: self.uv_lines,
            });
        }
    }

    /// Give each group its vertices and coordinates, re-centre if the mesh
    /// lies far out, and round to single precision.
    fn assemble(mut self) -> Result<Obj, Error> {
        self.end_group();
        let n = self.positions.len();
        if let Some((max, line)) = self.max_vertex.filter(|&(max, _)| max as usize >= n) {
            return Err(Error::BadIndex(format!(
                "line {line}: a face uses vertex {}, but the file has {n}",
                max as u64 + 1
            )));
        }
        let uvs = if self.want_uvs {
            group_uvs(&self.groups, &self.uvs, &self.uv_triangles)
        } else {
            None
        };
        let used = self.take_vertices()?;
        if used.order.is_empty() {
            return Err(Error::NoFaces);
        }
        let origin = origin_for(used.lo, used.hi);
        check_size((used.hi - used.lo).length(), || used.farthest)?;
        let positions = used
            .order
            .iter()
            .map(|&i| (self.positions[i as usize] - origin).as_vec3())
            .collect();
        Ok(Obj {
            mesh: TriMesh {
                positions,
                triangles: self.triangles,
            },
            uvs,
            materials: self.materials,
            origin,
        })
    }

    /// Renumber the triangles over the vertices each group uses, in the order
    /// first used; refuse a used vertex that is not finite (named by its
    /// number in the file, the lowest if several are).
    fn take_vertices(&mut self) -> Result<Used, Error> {
        let n = self.positions.len();
        let mut new_number = vec![0u32; n];
        let mut group_of = vec![u32::MAX; n];
        let mut used = Used {
            order: Vec::with_capacity(n),
            lo: DVec3::INFINITY,
            hi: DVec3::NEG_INFINITY,
            farthest: (0, DVec3::ZERO),
        };
        let (mut far, mut bad) = (-1.0f64, None::<usize>);
        let mut start = 0;
        for (g, group) in self.groups.iter().enumerate() {
            for t in &mut self.triangles[start..group.end] {
                for v in t.iter_mut() {
                    let i = *v as usize;
                    if group_of[i] != g as u32 {
                        group_of[i] = g as u32;
                        new_number[i] = used.order.len() as u32;
                        used.order.push(i as u32);
                        let p = self.positions[i];
                        if !p.is_finite() {
                            bad = Some(bad.map_or(i, |b| b.min(i)));
                        } else if p.abs().max_element() > far {
                            far = p.abs().max_element();
                            used.farthest = (i + 1, p);
                        }
                        used.lo = used.lo.min(p);
                        used.hi = used.hi.max(p);
                    }
                    *v = new_number[i];
                }
            }
            start = group.end;
        }
        match bad {
            Some(i) => Err(Error::NonFiniteVertex(i + 1)),
            None => Ok(used),
        }
    }
}

/// The vertices the groups use, as file numbers (0-based) in their new
/// order; their bounds; and the one with the largest coordinate (its number
/// in the file and its position).
struct Used {
    order: Vec<u32>,
    lo: DVec3,
    hi: DVec3,
    farthest: (usize, DVec3),
}

/// A number in a face resolved to a 0-based index among `count` read so far.
fn resolve(index: i64, count: usize, line: &Line) -> Result<u32, Error> {
    let resolved = match index {
        0 => {
            return Err(Error::BadIndex(format!(
                "line {}: index 0 (OBJ counts from 1)",
                line.number
            )))
        }
        i if i > 0 => i - 1,
        i => count as i64 + i,
    };
    if resolved < 0 {
        return Err(Error::BadIndex(format!(
            "line {}: index {index} counts back past the first of {count}",
            line.number
        )));
    }
    u32::try_from(resolved)
        .ok()
        .filter(|&i| i != NO_UV)
        .ok_or_else(|| Error::BadIndex(format!("line {}: index {index}", line.number)))
}

/// Texture coordinates per group, as the readers before gave them: a group
/// keeps the coordinates its corners use, in the order first used; a corner
/// without one takes the previous corner's (the first coordinate for a
/// group's first corner). A group read before any `vt` line, or whose
/// corners name a coordinate the file does not have, gets (0, 0) throughout.
/// `None` when no group has coordinates.
fn group_uvs(groups: &[Group], uvs: &[[f32; 2]], corners: &[[u32; 3]]) -> Option<TexCoords> {
    let corner = |t: usize| corners.get(t).copied().unwrap_or([NO_UV; 3]);
    let mut out = TexCoords::default();
    let mut new_number = vec![0u32; uvs.len()];
    let mut group_of = vec![u32::MAX; uvs.len()];
    let mut any = false;
    let mut start = 0;
    for (g, group) in groups.iter().enumerate() {
        let range = start..group.end;
        start = group.end;
        let base = out.uvs.len() as u32;
        let usable = group.uv_lines > 0
            && range
                .clone()
                .flat_map(corner)
                .all(|c| c == NO_UV || (c as usize) < group.uv_lines);
        if !usable {
            out.uvs.push([0.0, 0.0]);
            out.triangles.extend(range.map(|_| [base; 3]));
            continue;
        }
        any = true;
        let mut last = 0;
        for t in range {
            let tri = corner(t).map(|c| {
                if c != NO_UV {
                    last = c as usize;
                }
                if group_of[last] != g as u32 {
                    group_of[last] = g as u32;
                    new_number[last] = out.uvs.len() as u32;
                    out.uvs.push(uvs[last]);
                }
                new_number[last]
            });
            out.triangles.push(tri);
        }
    }
    any.then_some(out)
}

/// A word for a message: lossy, and cut short.
fn shown(word: &[u8]) -> String {
    let text = String::from_utf8_lossy(word);
    match text.char_indices().nth(24) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.into_owned(),
    }
}

#[cfg(test)]
mod tests;
