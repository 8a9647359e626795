//! The first stage, reading the input: OBJ bytes ([`load_obj`], parsed by
//! [`parse_obj`]) or arrays ([`load_arrays`]), both within the same
//! [`LoadLimits`]; then [`clean`] welds the mesh and ranks its pieces by area
//! (the steps are in [`crate::mesh`]). The loaded mesh keeps a map back to
//! the input's vertices, so later stages (skin weights, export) can return
//! per-vertex data in the input's order, and the point it was re-centred on
//! when it lay far from the origin ([`LoadedMesh::origin`]).

use crate::mesh::{drop_unused_vertices, weld, TriMesh};
use crate::Error;
use glam::{DVec3, Vec3};

mod frame;
mod lines;
pub mod mtl;
mod obj;
mod sheets;

pub use frame::{in_input_frame, in_mesh_frame, MAX_SIZE, MIN_SIZE};

pub use mtl::{
    given_materials, resolve_materials, Fetch, GivenMaterial, Material, Materials, Texture,
};
pub use obj::{
    parse_obj, parse_obj_with_uvs, MaterialGroups, TexCoords, MAX_MATERIALS, NO_MATERIAL,
};
pub use sheets::LeftOut;

/// What to rig: the bytes of an OBJ file, or a mesh as a renderer holds it.
#[derive(Debug, Clone, Copy)]
pub enum Input<'a> {
    Obj(&'a [u8]),
    /// Vertex positions (xyz) and triangle indices (three per triangle).
    Arrays {
        positions: &'a [f32],
        indices: &'a [u32],
    },
}

impl Input<'_> {
    /// The mesh, read and cleaned within `limits`.
    pub(crate) fn load(self, limits: LoadLimits) -> Result<LoadedMesh, Error> {
        match self {
            Input::Obj(bytes) => load_obj(bytes, limits),
            Input::Arrays { positions, indices } => load_arrays(positions, indices, limits),
        }
    }

    /// The mesh, and an OBJ's texture coordinates (kept in the rigged file).
    pub(crate) fn load_with_uvs(
        self,
        limits: LoadLimits,
    ) -> Result<(LoadedMesh, Option<TexCoords>), Error> {
        match self {
            Input::Obj(bytes) => {
                let obj = obj::read_obj(bytes, limits, true)?;
                Ok((clean_at(obj.mesh, obj.origin)?, obj.uvs))
            }
            Input::Arrays { positions, indices } => {
                Ok((load_arrays(positions, indices, limits)?, None))
            }
        }
    }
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
    /// The last solid voxelised closing gaps and left whole, with its gaps
    /// closed and its voxel's bits: the proxy that closes gaps is made of it,
    /// and [`crate::surfaces::SurfaceKind::SolidCut`] cuts it, so it is
    /// voxelised once.
    pub closed_solid: std::cell::RefCell<Option<(usize, u32, std::rc::Rc<TriMesh>)>>,
    /// The vertices of `mesh` on the edges of its open sheets, once asked
    /// for (see [`crate::surfaces::sheet_edges`]): every bridged surface is
    /// `mesh` with bridges, and each asks.
    pub sheet_edges: std::cell::OnceCell<Vec<bool>>,
    /// The small pieces of `mesh`, whose place on the head shows the face
    /// (see [`crate::skeleton::face`]), once asked for.
    pub small_pieces: std::cell::OnceCell<Vec<crate::skeleton::face::Piece>>,
    /// Where the input's frame has its origin in the frame of every position
    /// here (`input_positions`, `mesh`, and so whatever the stages make of
    /// them): zero, unless the input lay so far from its origin that single
    /// precision would have rounded it coarsely, in which case the positions
    /// are re-centred on its bounding box and a position `p` here is
    /// `origin + p` in the input.
    pub origin: DVec3,
    /// Flat pieces larger than the figure (a ground, a backdrop), left out of
    /// `mesh`: their input vertices map to one vertex of the figure.
    pub left_out: Option<LeftOut>,
}

impl LoadedMesh {
    /// Refuse a file that holds two or more separate figures of similar size
    /// (see [`crate::mesh::similar_figures`]): rigging the largest would
    /// leave the others out, and which one is meant is the user's to say.
    pub fn one_figure(&self) -> Result<(), Error> {
        match crate::mesh::similar_figures(&self.mesh, &self.component, &self.component_area) {
            n if n >= 2 => Err(Error::NotHuman(crate::Refusal::SeparateFigures(n))),
            _ => Ok(()),
        }
    }
}

/// Parse, weld and analyse a mesh.
pub fn load_obj(bytes: &[u8], limits: LoadLimits) -> Result<LoadedMesh, Error> {
    read_obj(bytes, limits)?.clean()
}

/// An OBJ file read but not yet welded: the caller can let the file's bytes
/// go before [`ReadObj::clean`], which holds the mesh twice while it welds.
pub struct ReadObj(obj::Obj);

/// Parse an OBJ file (see [`load_obj`], which also cleans it).
pub fn read_obj(bytes: &[u8], limits: LoadLimits) -> Result<ReadObj, Error> {
    obj::read_obj(bytes, limits, false).map(ReadObj)
}

/// [`read_obj`], keeping the texture coordinates (for a rigged file).
pub fn read_obj_with_uvs(bytes: &[u8], limits: LoadLimits) -> Result<ReadObj, Error> {
    obj::read_obj(bytes, limits, true).map(ReadObj)
}

impl ReadObj {
    /// The `mtllib` and `usemtl` statements (empty unless read with the
    /// texture coordinates), taken out before the mesh is cleaned.
    pub fn take_materials(&mut self) -> MaterialGroups {
        std::mem::take(&mut self.0.materials)
    }

    /// Weld and analyse the mesh, as [`load_obj`] does.
    pub fn clean(self) -> Result<LoadedMesh, Error> {
        clean_at(self.0.mesh, self.0.origin)
    }

    /// [`ReadObj::clean`], and the texture coordinates when the file was
    /// read with them and has any.
    pub fn clean_with_uvs(self) -> Result<(LoadedMesh, Option<TexCoords>), Error> {
        Ok((clean_at(self.0.mesh, self.0.origin)?, self.0.uvs))
    }
}

/// A mesh given as arrays (`positions` xyz per vertex, `indices` three per
/// triangle: glTF, PLY, STL read by the page), checked against `limits` as
/// an OBJ file is, welded and analysed.
pub fn load_arrays(
    positions: &[f32],
    indices: &[u32],
    limits: LoadLimits,
) -> Result<LoadedMesh, Error> {
    if positions.len() % 3 != 0 || indices.len() % 3 != 0 {
        return Err(Error::BadIndex(
            "positions and indices must come in threes".into(),
        ));
    }
    if positions.len() / 3 > limits.max_vertices {
        return Err(Error::TooLarge {
            what: "vertices",
            count: positions.len() / 3,
            limit: limits.max_vertices,
        });
    }
    if indices.len() / 3 > limits.max_faces {
        return Err(Error::TooLarge {
            what: "triangles",
            count: indices.len() / 3,
            limit: limits.max_faces,
        });
    }
    clean(TriMesh {
        positions: positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
        triangles: indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    })
}

/// Weld and analyse a mesh given as a [`TriMesh`]: validate it, refuse a
/// size the stages cannot rig, re-centre it if it lies far from the origin,
/// weld its seams, drop the vertices no triangle uses and rank its pieces by
/// area.
pub fn clean(input: TriMesh) -> Result<LoadedMesh, Error> {
    clean_at(input, DVec3::ZERO)
}

/// [`clean`] for a mesh already re-centred on `origin`.
fn clean_at(mut input: TriMesh, origin: DVec3) -> Result<LoadedMesh, Error> {
    input.validate()?;
    if input.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    let (lo, hi) = input.bounds();
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    frame::check_size((hi - lo).length(), || farthest(&input.positions))?;
    let shift = frame::origin_for(lo, hi);
    if shift != DVec3::ZERO {
        for p in &mut input.positions {
            *p = (p.as_dvec3() - shift).as_vec3();
        }
    }
    let (lo, hi) = input.bounds();
    let diagonal = (hi - lo).length();
    if !(diagonal > 0.0) {
        return Err(Error::Degenerate("all vertices are at one point".into()));
    }
    // Seam duplicates are bit-identical or nearly so; 1e-6 of the size welds them
    // and leaves real, separate parts apart.
    let (welded, mut welded_from_input) = weld(&input, diagonal * frame::WELD_SHARE);
    if welded.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    let mut mesh = drop_unused_vertices(welded, &mut welded_from_input);
    let (mut component, mut component_area) = mesh.components_by_area();
    let left_out =
        sheets::without_large_sheets(&mesh, &component, &component_area, &mut welded_from_input)
            .map(|(figure, left_out)| {
                mesh = figure;
                (component, component_area) = mesh.components_by_area();
                left_out
            });
    Ok(LoadedMesh {
        input_positions: input.positions,
        input_triangles: input.triangles,
        mesh,
        welded_from_input,
        component,
        component_area,
        main_filled: std::cell::OnceCell::new(),
        mesh_filled: std::cell::OnceCell::new(),
        closed_solid: std::cell::RefCell::new(None),
        sheet_edges: std::cell::OnceCell::new(),
        small_pieces: std::cell::OnceCell::new(),
        origin: origin + shift,
        left_out,
    })
}

/// The vertex with the largest coordinate: its 1-based number and position.
fn farthest(positions: &[Vec3]) -> (usize, DVec3) {
    let far = positions
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().max_element().total_cmp(&b.1.abs().max_element()))
        .map_or(0, |(i, _)| i);
    (
        far + 1,
        positions.get(far).map_or(DVec3::ZERO, |p| p.as_dvec3()),
    )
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
    fn components_are_ranked_by_area() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 0 0\nv 9 0 0\nv 5 4 0\nf 1 2 3\nf 4 5 6\n";
        let loaded = load_obj(obj.as_bytes(), LoadLimits::default()).unwrap();
        assert_eq!(loaded.component_area.len(), 2);
        assert_eq!(loaded.component[3], 0, "the big triangle is component 0");
        assert_eq!(loaded.component[0], 1);
    }

    #[test]
    fn arrays_are_held_to_the_same_limits() {
        // The unit tetrahedron, as arrays.
        let positions = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let indices = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let loaded = load_arrays(&positions, &indices, LoadLimits::default()).unwrap();
        assert_eq!(loaded.mesh.triangles.len(), 4);
        assert!(matches!(
            load_arrays(&positions[..11], &indices, LoadLimits::default()),
            Err(Error::BadIndex(_))
        ));
        let few_vertices = LoadLimits {
            max_vertices: 3,
            max_faces: 10,
        };
        assert_eq!(
            load_arrays(&positions, &indices, few_vertices).err(),
            Some(Error::TooLarge {
                what: "vertices",
                count: 4,
                limit: 3
            })
        );
        let few_faces = LoadLimits {
            max_vertices: 10,
            max_faces: 3,
        };
        assert_eq!(
            load_arrays(&positions, &indices, few_faces).err(),
            Some(Error::TooLarge {
                what: "triangles",
                count: 4,
                limit: 3
            })
        );
    }
}
