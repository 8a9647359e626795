//! Building one working surface of the table ([`super::attempts`]): the
//! input's main piece, its pieces joined by bridges, or a solid proxy.

use super::attempts::{SurfaceKind, FINE_PROXY, OPEN_VOXELS};
use crate::error::{Error, Refusal};
use crate::input::LoadedMesh;
use crate::mesh;
use crate::options::Options;
use crate::{volume, TriMesh};
use glam::{Mat3, Vec3};

/// The main piece's share of the input's area.
pub(crate) fn main_share(loaded: &LoadedMesh) -> f32 {
    let total_area: f32 = loaded.component_area.iter().sum();
    loaded.component_area.first().copied().unwrap_or(0.0) / total_area.max(f32::MIN_POSITIVE)
}

/// The main piece, with its small holes filled (see [`TriMesh::fill_holes`]),
/// how many were, and whether it is closed then: a scan with holes under
/// its feet is closed and used as it is.
pub(crate) fn main_piece(loaded: &LoadedMesh) -> &(TriMesh, usize, bool) {
    loaded.main_filled.get_or_init(|| {
        let main = loaded
            .mesh
            .filter_vertices(|v| loaded.component[v as usize] == 0);
        let longest = HOLE_FILL * frame_extent(&main).length();
        let (filled, holes, closed) = main.fill_holes(longest);
        (filled.unwrap_or(main), holes, closed)
    })
}

/// The vertices on the edges of a surface's open sheets. A border (a run of
/// edges on one triangle each) is a sheet's edge when it is long for the
/// piece it bounds, at least [`SHEET_OUTLINE`] times the square root of the
/// piece's area: the outline of a cape, a plate or a brim. The rim of a hole
/// in a closed piece, or a garment's openings, are short for theirs: a foot
/// open at its toes keeps its tip.
pub fn sheet_edges(mesh: &TriMesh) -> Vec<bool> {
    use crate::mesh::find_root;
    let n = mesh.positions.len();
    let border = mesh.border_edges();
    let mut on_edge = vec![false; n];
    if border.is_empty() {
        return on_edge;
    }
    let (piece, area) = mesh.components_by_area();
    // Each border's edges joined where they meet, and its length.
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for &(a, b) in &border {
        let (ra, rb) = (find_root(&mut parent, a), find_root(&mut parent, b));
        if ra != rb {
            parent[rb as usize] = ra;
        }
    }
    let mut length = vec![0.0f32; n];
    for &(a, b) in &border {
        let r = find_root(&mut parent, a) as usize;
        length[r] += mesh.positions[a as usize].distance(mesh.positions[b as usize]);
    }
    for &(a, b) in &border {
        let r = find_root(&mut parent, a) as usize;
        let bounds = area[piece[a as usize] as usize];
        if length[r] >= SHEET_OUTLINE * bounds.sqrt() {
            on_edge[a as usize] = true;
            on_edge[b as usize] = true;
        }
    }
    on_edge
}

/// A border at least this many times the square root of its piece's area
/// is a sheet's edge. A flat sheet's outline is at least 3.5 times it (a
/// disc's), a dome's 2.5. Measured on the bench's bind poses: the kaykit
/// capes 3.3-3.9, armour plates and shoulder pads 2.3-2.6 (the soldier's,
/// the knight's), clothes' openings 0.2-1.8 (the cartoon boy's shirt and
/// trousers, the avatar's); the mannequin's foot opened at the toes 0.2.
const SHEET_OUTLINE: f32 = 2.0;

/// The least area a solid proxy has, as a share of the input's. The mannequin
/// with its back open (a hole 1.2 m round) left 0.0000 and, closing gaps,
/// 0.037; figures come out at 0.56-1.0, 120 balls in a blob at 0.39, a chain
/// of 150 at 0.13.
const MIN_SOLID_AREA: f32 = 0.05;

/// The longest hole filled, as a share of the diagonal of the mesh's box
/// (principal axes): 0.5 m round on a standing figure, a hand's span across.
/// Only in a mesh of one piece (its main piece over 97 % of its area): a
/// character's clothes and armour are open on purpose, and a skirt's hem,
/// filled, would join its legs.
const HOLE_FILL: f32 = 0.25;

/// A surface for the later stages, the extra edges that join its pieces, and a note on what it is.
pub struct WorkingSurface {
    pub mesh: TriMesh,
    pub bridges: Vec<(u32, u32)>,
    pub note: String,
    /// Why the surface cannot be one figure, when its pieces lie apart.
    pub apart: Option<Refusal>,
}

/// Build one working surface.
pub fn working_surface(
    loaded: &LoadedMesh,
    kind: SurfaceKind,
    options: &Options,
) -> Result<WorkingSurface, Error> {
    match kind {
        SurfaceKind::Input | SurfaceKind::InputCut => Ok(input_surface(loaded)),
        SurfaceKind::Bridged { wider } => Ok(bridged_surface(loaded, wider, None, options)),
        SurfaceKind::BridgedTree { wider, ends_first } => {
            Ok(bridged_surface(loaded, wider, Some(ends_first), options))
        }
        SurfaceKind::Proxy { closes_gaps, fine } => {
            let close_voxels = if closes_gaps {
                options.proxy_close_voxels
            } else {
                0
            };
            proxy_surface(loaded, close_voxels, fine, 0, false, options)
        }
        SurfaceKind::OpenedProxy => proxy_surface(loaded, 0, true, OPEN_VOXELS, false, options),
        SurfaceKind::SolidCut => {
            proxy_surface(loaded, options.proxy_close_voxels, false, 0, true, options)
        }
    }
}

/// The input's main piece, its small holes filled.
fn input_surface(loaded: &LoadedMesh) -> WorkingSurface {
    let (main, filled, closed) = main_piece(loaded).clone();
    let open = if closed { "" } else { ", open" };
    let note = match filled {
        0 => format!("input surface{open} ({} vertices)", main.positions.len()),
        n => format!(
            "input surface{open} ({} vertices, {n} hole{} filled)",
            main.positions.len(),
            if n == 1 { "" } else { "s" }
        ),
    };
    WorkingSurface {
        mesh: main,
        bridges: Vec::new(),
        note,
        apart: None,
    }
}

/// All pieces of the input joined by bridges reaching `1 + wider` times
/// [`Options::bridge_radius`]; cut down to a tree of pieces when `tree` is
/// given (its value: ends first).
fn bridged_surface(
    loaded: &LoadedMesh,
    wider: u8,
    tree: Option<bool>,
    options: &Options,
) -> WorkingSurface {
    let mesh = &loaded.mesh;
    let first_radius = frame_extent(mesh).length() * options.bridge_radius;
    let radius = first_radius * f32::from(1 + wider);
    let seams = mesh::seams(mesh, &loaded.component, radius);
    let held = mesh::largest_group_share(&loaded.component, &loaded.component_area, &seams);
    let apart = (held < MIN_HELD).then_some(Refusal::PiecesApart {
        pieces: loaded.component_area.len(),
        held,
    });
    // Links to pieces apart reach as far at every reach: the search
    // grows with the cube of it (four times as far took 5 s on 56k
    // vertices of balls). A surface whose pieces lie apart is refused
    // and not linked at all.
    let far = (FAR_LINKS * first_radius).max(2.0 * radius);
    let mut bridges = Vec::new();
    if apart.is_none() {
        bridges = mesh::link_apart(mesh, &loaded.component, seams, radius, far);
        if let Some(ends_first) = tree {
            bridges =
                mesh::tree_of_pieces(&bridges, &loaded.component, &mesh.positions, ends_first);
        }
    }
    let note = format!(
        "input surface, {} pieces joined {}by {} bridges ({} vertices)",
        loaded.component_area.len(),
        match tree {
            Some(true) => "as a tree, ends first, ",
            Some(false) => "as a tree ",
            None => "",
        },
        bridges.len(),
        mesh.positions.len()
    );
    WorkingSurface {
        mesh: mesh.clone(),
        bridges,
        note,
        apart,
    }
}

/// The solid proxy: the input voxelised (voxels [`FINE_PROXY`] times the
/// usual size if `fine`), gaps up to twice `close_voxels` closed, parts under
/// `2 * open_voxels + 1` voxels across taken off, meshed and simplified to
/// about a vertex per voxel; or, for `unclustered`, the solid as meshed,
/// whose loops can be counted.
fn proxy_surface(
    loaded: &LoadedMesh,
    close_voxels: usize,
    fine: bool,
    open_voxels: usize,
    unclustered: bool,
    options: &Options,
) -> Result<WorkingSurface, Error> {
    let mesh = &loaded.mesh;
    let extent = frame_extent(mesh);
    if extent.min_element() <= extent.max_element() * 1e-4 {
        return Err(Error::Degenerate("it is flat".into()));
    }
    let cell = extent.length() * options.proxy_cell * if fine { FINE_PROXY } else { 1.0 };
    let frame = mesh.principal_frame();
    let solid = if open_voxels == 0 && close_voxels > 0 {
        closed_solid(loaded, extent, frame, cell, close_voxels)?
    } else {
        std::rc::Rc::new(voxel_solid(
            loaded,
            extent,
            frame,
            cell,
            close_voxels,
            open_voxels,
        )?)
    };
    if unclustered {
        let solid = std::rc::Rc::unwrap_or_clone(solid);
        let note = format!(
            "solid ({} vertices, voxel {cell:.4}, gaps closed up to {} voxels; the input has {} pieces)",
            solid.positions.len(),
            2 * close_voxels,
            loaded.component_area.len(),
        );
        return Ok(WorkingSurface {
            mesh: solid,
            bridges: Vec::new(),
            note,
            apart: None,
        });
    }
    // Marching tetrahedra leave several small triangles per voxel; about one
    // vertex per voxel is plenty for geodesics and isolines, and much faster.
    let proxy = mesh::cluster_vertices(&solid, cell * options.proxy_cluster, frame);
    let opened = if open_voxels > 0 {
        format!(
            ", parts under {} voxels across taken off",
            2 * open_voxels + 1
        )
    } else {
        String::new()
    };
    let note = format!(
        "solid proxy ({} vertices, voxel {cell:.4}, gaps closed up to {} voxels{opened}; the input has {} pieces)",
        proxy.positions.len(),
        2 * close_voxels,
        loaded.component_area.len(),
    );
    Ok(WorkingSurface {
        mesh: proxy,
        bridges: Vec::new(),
        note,
        apart: None,
    })
}

/// The input's solid with gaps up to twice `close_voxels` closed, voxelised
/// once for the proxy that closes gaps and the cut solid (see
/// [`LoadedMesh::closed_solid`]).
fn closed_solid(
    loaded: &LoadedMesh,
    extent: Vec3,
    frame: Mat3,
    cell: f32,
    close_voxels: usize,
) -> Result<std::rc::Rc<TriMesh>, Error> {
    let key = (close_voxels, cell.to_bits());
    if let Some((closes, bits, solid)) = loaded.closed_solid.borrow().as_ref() {
        if (*closes, *bits) == key {
            return Ok(solid.clone());
        }
    }
    let solid = std::rc::Rc::new(voxel_solid(loaded, extent, frame, cell, close_voxels, 0)?);
    *loaded.closed_solid.borrow_mut() = Some((key.0, key.1, solid.clone()));
    Ok(solid)
}

/// The input's solid, meshed; [`Error::EmptySolid`] when it has nothing
/// inside (or only crumbs).
///
/// The holes of a mesh let the outside in, and leave crumbs of a solid (or
/// none): a mesh of one piece is voxelised again with its small holes filled
/// (done only then: on a closed mesh of 950k vertices, finding that it has
/// no holes alone takes 0.3 s).
fn voxel_solid(
    loaded: &LoadedMesh,
    extent: Vec3,
    frame: Mat3,
    cell: f32,
    close_voxels: usize,
    open_voxels: usize,
) -> Result<TriMesh, Error> {
    let mesh = &loaded.mesh;
    let input_area: f32 = loaded.component_area.iter().sum();
    let crumbs = |solid: &TriMesh| {
        let area: f32 = solid
            .triangles
            .iter()
            .map(|t| solid.triangle_area(*t))
            .sum();
        area < MIN_SOLID_AREA * input_area
    };
    // An empty solid is None; other errors (too large for memory) end here.
    let voxelised = |mesh: &TriMesh| match volume::opened_solid_proxy(
        mesh,
        frame,
        cell,
        close_voxels,
        open_voxels,
    ) {
        Ok(solid) => Ok(Some(solid)),
        Err(Error::EmptySolid) => Ok(None),
        Err(e) => Err(e),
    };
    let mut solid = voxelised(mesh)?;
    if solid.as_ref().is_none_or(crumbs) && main_share(loaded) > 0.97 {
        let filled = loaded
            .mesh_filled
            .get_or_init(|| mesh.fill_holes(HOLE_FILL * extent.length()).0);
        if let Some(filled) = filled {
            solid = voxelised(filled)?;
        }
    }
    solid
        .filter(|solid| !crumbs(solid))
        .ok_or(Error::EmptySolid)
}

/// How far, in [`Options::bridge_radius`], a piece still apart after the
/// seams looks for a partner (see [`mesh::link_apart`]).
const FAR_LINKS: f32 = 8.0;

/// A bridged surface is one figure only if seams (pieces touching or
/// overlapping, not the links between pieces apart) hold at least this share
/// of its area together. The soldier's armour, drifted a centimetre or two
/// off its body, holds a third (0.32–0.44) at the first reach; forty balls a
/// few centimetres apart, linked into a tree, hold a fortieth, and looked
/// like a human.
const MIN_HELD: f32 = 0.2;

/// Size of the box around the mesh along its principal axes: unlike the
/// axis-aligned box, it does not change when the input is rotated, so sizes
/// derived from it (voxels, bridge reach) do not either.
pub(crate) fn frame_extent(mesh: &TriMesh) -> Vec3 {
    let to_local = mesh.principal_frame().transpose();
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &mesh.positions {
        let q = to_local * *p;
        lo = lo.min(q);
        hi = hi.max(q);
    }
    (hi - lo).max(Vec3::ZERO)
}
