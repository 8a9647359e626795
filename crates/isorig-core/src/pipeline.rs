//! Runs the stages in order and times each one.
//!
//! 1. **load**: parse, weld, clean ([`mesh`]).
//! 2. **surface**: choose the working surface. A mesh that is one closed piece
//!    (after dropping small inner parts such as eyes and teeth) is used as it is;
//!    anything else (armour shells, separate limb segments, open scans, very
//!    large meshes) is replaced by a watertight proxy of its solid ([`volume`]),
//!    built in the mesh's principal frame so that it turns with the input.
//!    Where a closed surface shows no human because a hand rests on the body
//!    (the arm closes a loop through it), the loop is cut open ([`contacts`])
//!    and the surface tried again.
//! 3. **geodesic**: the five extremities and their distance fields ([`features`]).
//! 4. **isolines**: limb regions and centrelines ([`isolines`], [`centreline`]).
//! 5. **joints**: limb joints ([`joints`]), then the whole named skeleton ([`skeleton`]).

use crate::centreline::{self, Centreline};
use crate::contacts;
use crate::features::{self, FeatureFields};
use crate::fused;
use crate::geodesic::Geodesic;
use crate::isolines;
use crate::joints::{self, Criterion, JointChoice};
use crate::mesh::{self, LoadLimits, LoadedMesh};
use crate::skeleton::{self, Skeleton};
use crate::{volume, Error, TriMesh};
use glam::Vec3;

/// Which method places the limb joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The default: the paper's centrelines and angle minima, with the cue that
    /// marks each joint best where the limb is straight (the narrowest section for
    /// wrists, proportion for elbows, circularity for knees). See [`joints`].
    Isorig,
    /// Hao et al. 2011: isolines from each limb end, angle minima, else circularity minima.
    Paper,
    /// Yu 2008: isolines from the head only, circularity minima.
    Circularity,
    /// Ju 2000: perimeter minima along the limb.
    Perimeter,
}

impl Method {
    pub const ALL: [Method; 4] = [
        Method::Isorig,
        Method::Paper,
        Method::Circularity,
        Method::Perimeter,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Isorig => "isorig",
            Method::Paper => "paper",
            Method::Circularity => "circularity",
            Method::Perimeter => "perimeter",
        }
    }

    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Which geodesic distance solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeodesicSolver {
    /// Dijkstra on mesh edges (the paper's; 4-5 % long).
    Dijkstra,
    /// Dijkstra-ordered propagation with triangle unfolding (default; < 1 % error).
    Unfolding,
}

impl GeodesicSolver {
    pub fn name(self) -> &'static str {
        match self {
            GeodesicSolver::Dijkstra => "dijkstra",
            GeodesicSolver::Unfolding => "unfolding",
        }
    }

    pub fn from_name(name: &str) -> Option<GeodesicSolver> {
        [GeodesicSolver::Dijkstra, GeodesicSolver::Unfolding]
            .into_iter()
            .find(|m| m.name() == name)
    }
}

/// How the working surface is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceMode {
    /// The input itself when it is one clean closed piece, else the solid proxy.
    Auto,
    /// Always the solid proxy.
    Proxy,
}

impl SurfaceMode {
    pub fn name(self) -> &'static str {
        match self {
            SurfaceMode::Auto => "auto",
            SurfaceMode::Proxy => "proxy",
        }
    }

    pub fn from_name(name: &str) -> Option<SurfaceMode> {
        [SurfaceMode::Auto, SurfaceMode::Proxy]
            .into_iter()
            .find(|m| m.name() == name)
    }
}

#[derive(Debug, Clone)]
pub struct Options {
    pub method: Method,
    pub solver: GeodesicSolver,
    /// Number of isoline levels between the head and the feet.
    pub levels: usize,
    /// Angle window, in levels.
    pub window: usize,
    /// Above this smallest centreline angle a joint counts as unbent (degrees).
    pub angle_threshold_deg: f32,
    pub surface: SurfaceMode,
    /// Proxy voxel size as a fraction of the diagonal of the box along the mesh's principal axes.
    pub proxy_cell: f32,
    /// Pieces closer than this (fraction of the principal-axes box diagonal) are joined
    /// by bridges on the bridged surface.
    pub bridge_radius: f32,
    /// Gaps up to twice this many voxels between pieces are closed in the proxy.
    pub proxy_close_voxels: usize,
    /// The proxy is simplified to one vertex per cell of this many voxels.
    pub proxy_cluster: f32,
    /// Inputs with more vertices than this go through the proxy, for speed.
    pub max_direct_vertices: usize,
    pub limits: LoadLimits,
    /// Keep the isolines and centrelines for inspection.
    pub keep_debug: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Isorig,
            solver: GeodesicSolver::Unfolding,
            levels: 150,
            window: 4,
            angle_threshold_deg: 160.0,
            surface: SurfaceMode::Auto,
            proxy_cell: 1.0 / 220.0,
            proxy_close_voxels: 1,
            bridge_radius: 0.004,
            proxy_cluster: 1.0,
            max_direct_vertices: 60_000,
            limits: LoadLimits::default(),
            keep_debug: false,
        }
    }
}

impl Options {
    fn validate(&self) -> Result<(), Error> {
        if !(20..=1000).contains(&self.levels) {
            return Err(Error::BadOption(format!(
                "levels must be between 20 and 1000, not {}",
                self.levels
            )));
        }
        if !(1..=50).contains(&self.window) {
            return Err(Error::BadOption(format!(
                "the angle window must be between 1 and 50, not {}",
                self.window
            )));
        }
        if !(90.0..=180.0).contains(&self.angle_threshold_deg) {
            return Err(Error::BadOption(format!(
                "the angle threshold must be between 90 and 180 degrees, not {}",
                self.angle_threshold_deg
            )));
        }
        if !(self.proxy_cell > 0.0005 && self.proxy_cell < 0.05) {
            return Err(Error::BadOption(format!(
                "proxy cell {} is out of range",
                self.proxy_cell
            )));
        }
        Ok(())
    }
}

/// What the pipeline saw on the way, for inspection and drawing (input frame).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct DebugData {
    /// Isolines from the head: (level index, closed polyline points).
    pub head_isolines: Vec<(usize, Vec<[f32; 3]>)>,
    /// Limb isolines, per limb (`arm_l`, `arm_r`, `leg_l`, `leg_r`: the character's sides).
    pub limb_isolines: Vec<(String, Vec<Vec<[f32; 3]>>)>,
    /// Centreline points per limb and for the torso.
    pub centrelines: Vec<(String, Vec<[f32; 3]>)>,
    /// Per limb and the torso: level, centreline angle (degrees), circularity and
    /// perimeter at each section.
    pub profiles: Vec<(String, Vec<[f32; 4]>)>,
    /// Per limb: its tip and its root (centre of the head isoline where it leaves the torso).
    pub limb_ends: Vec<(String, [f32; 3], [f32; 3])>,
    /// Per limb: the section index (row of `profiles`) of its distal and
    /// proximal joint, when a section was chosen: e.g. `("arm_l", [("wrist_l", 14), ("elbow_l", 32)])`.
    pub joint_rows: Vec<(String, Vec<(String, usize)>)>,
    pub body_length: f32,
    pub leg_separation: f32,
    /// Head-field levels at which each arm's region separates from the rest.
    pub arm_separation: [f32; 2],
    /// Whether the working surface was the input or the solid proxy, and its size.
    pub surface: String,
    /// The working surface itself (input frame), for colouring by distance.
    pub surface_positions: Vec<[f32; 3]>,
    pub surface_triangles: Vec<[u32; 3]>,
    /// Geodesic distance from the head top at each vertex of the working
    /// surface (infinite where a piece was not reached).
    pub from_head: Vec<f32>,
    /// Isoline spacing: level k lies at distance k × step from the head.
    pub step: f32,
}

/// The result of one extraction.
#[derive(Debug, Clone)]
pub struct Extraction {
    pub skeleton: Skeleton,
    /// Present when `Options::keep_debug` is set.
    pub debug: Option<DebugData>,
}

/// Stage names reported to progress callbacks and in `timings_ms`.
pub const STAGES: [&str; 5] = ["load", "surface", "geodesic", "isolines", "joints"];

/// Clock that works natively and in wasm (where `std::time::Instant` panics):
/// the caller supplies it. Returns milliseconds.
pub type Clock<'a> = &'a dyn Fn() -> f64;

/// Extract a skeleton from OBJ bytes.
pub fn extract_obj(bytes: &[u8], options: &Options) -> Result<Extraction, Error> {
    let clock = native_clock();
    extract_obj_with(bytes, options, &clock, &mut |_| {})
}

/// Extract from OBJ bytes with a caller's clock and a progress callback that is
/// told the name of each stage as it starts.
pub fn extract_obj_with(
    bytes: &[u8],
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    extract_timed(options, clock, progress, || {
        mesh::load_obj(bytes, options.limits)
    })
}

/// Extract from arrays (positions xyz, triangle indices), for non-OBJ inputs.
pub fn extract_arrays(
    positions: &[f32],
    indices: &[u32],
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    extract_timed(options, clock, progress, || {
        if positions.len() % 3 != 0 || indices.len() % 3 != 0 {
            return Err(Error::BadIndex(
                "positions and indices must come in threes".into(),
            ));
        }
        if positions.len() / 3 > options.limits.max_vertices {
            return Err(Error::TooLarge {
                what: "vertices",
                count: positions.len() / 3,
                limit: options.limits.max_vertices,
            });
        }
        mesh::clean(TriMesh {
            positions: positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
            triangles: indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        })
    })
}

/// Extract from a mesh the caller has loaded and cleaned already (the rigging
/// path, which keeps the loaded mesh for the export). Its load time is the
/// caller's to report.
pub fn extract_from_loaded(
    loaded: &LoadedMesh,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    options.validate()?;
    let start = clock();
    let mut extraction = extract_loaded(loaded, options, clock, progress)?;
    finish_timings(&mut extraction.skeleton, clock() - start);
    Ok(extraction)
}

/// Validate the options, load the mesh, run the stages, and time it all.
fn extract_timed(
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
    load: impl FnOnce() -> Result<LoadedMesh, Error>,
) -> Result<Extraction, Error> {
    options.validate()?;
    let start = clock();
    progress("load");
    let loaded = load()?;
    let mut extraction = extract_loaded(&loaded, options, clock, progress)?;
    let load_ms = extraction
        .skeleton
        .timings_ms
        .get("surface_start")
        .map_or(0.0, |t| t - start);
    extraction
        .skeleton
        .timings_ms
        .insert("load".into(), load_ms);
    finish_timings(&mut extraction.skeleton, clock() - start);
    Ok(extraction)
}

fn finish_timings(skeleton: &mut Skeleton, total: f64) {
    skeleton.timings_ms.remove("surface_start");
    skeleton.timings_ms.insert("total".into(), total);
}

#[cfg(not(target_arch = "wasm32"))]
fn native_clock() -> impl Fn() -> f64 {
    let origin = std::time::Instant::now();
    move || origin.elapsed().as_secs_f64() * 1000.0
}

#[cfg(target_arch = "wasm32")]
fn native_clock() -> impl Fn() -> f64 {
    || 0.0
}

/// Which surface the later stages run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceKind {
    /// The input's main piece (small inner parts such as eyes dropped).
    Input,
    /// All pieces of the input, joined by short bridges where they touch,
    /// within `1 + wider` times [`Options::bridge_radius`].
    Bridged { wider: u8 },
    /// The same, with the bridges that close a loop between pieces (a hand
    /// resting on the head, hands clasped) cut: see [`mesh::tree_of_pieces`];
    /// `ends_first` joins pieces at their ends before along their sides.
    BridgedTree { wider: u8, ends_first: bool },
    /// The solid proxy, closing gaps up to twice this many voxels; `fine`
    /// voxels are [`FINE_PROXY`] times the usual size, which keeps a hand
    /// that almost touches the body apart from it.
    Proxy { close_voxels: usize, fine: bool },
    /// The fine proxy with its thin parts taken off (see
    /// [`volume::opened_solid_proxy`], [`OPEN_VOXELS`]): where a hand rests
    /// on the body, the solid between them is often thinner than the hand
    /// and the arm, and the opening frees the arm. Fingers and thin armour
    /// go too, so it comes late, for a figure a proxy showed with a limb
    /// missing.
    OpenedProxy,
    /// The input's main piece, too large to be the first surface tried, cut
    /// open where hands or feet resting on it close loops (see
    /// [`contacts`]): the last resort of a closed input the proxy cannot
    /// rig, since the proxy's loops cannot be counted.
    InputCut,
    /// The solid the proxy is made from, before its vertices are clustered
    /// (which leaves edges on one or three triangles): closed, so its loops
    /// can be counted and cut open where hands rest on the body, as on
    /// [`SurfaceKind::InputCut`]. The last resort of a mesh in pieces, or an
    /// open one, with a hand resting on it; about four times the proxy's
    /// vertices.
    SolidCut,
}

/// An input up to this many times [`Options::max_direct_vertices`] may still
/// be cut and rigged at full resolution ([`SurfaceKind::InputCut`]).
const MAX_CUT_INPUT: usize = 4;

/// After the proxy, bridges are tried this many times again, each time
/// reaching one [`Options::bridge_radius`] farther.
const WIDER_BRIDGES: u8 = 3;

/// Voxel size of the fine proxy, relative to [`Options::proxy_cell`].
pub const FINE_PROXY: f32 = 0.73;

/// The opened proxy ([`SurfaceKind::OpenedProxy`]) keeps what a cube of
/// `2 * OPEN_VOXELS + 1` fine voxels passes through: 3.5 cm on the soldier,
/// 1.8 m tall, under a wrist and over the neck of solid where its running
/// hand presses on its belt pouch. A cube of 3 fine voxels left
/// the hand joined; 7 made one arm half as long as the other.
const OPEN_VOXELS: usize = 2;

/// Surfaces to try, in order. A mesh that is one clean closed piece is used as
/// it is. A mesh of several pieces is tried with its pieces bridged, then with
/// the bridges cut down to a tree of pieces (a hand resting on the head closes
/// a loop). Then the proxy: first one that keeps gaps of a voxel open (a hand
/// resting near a thigh stays apart), then a finer one (for a hand nearer
/// still). Then bridges reaching farther, up to [`WIDER_BRIDGES`] times more,
/// and the tree of pieces at the farthest: an animated character's armour
/// plates drift off the body, plates joined at one far point make false
/// extremities and long detours, and the proxy fuses an arm hanging by the
/// body into the hip. Then, if nothing showed a human (a scan with holes
/// leaks), a proxy that closes small gaps. Then an input of one piece too
/// large to be tried first is tried itself, cut open where hands rest on it
/// (if it is closed). Then the same cut on the solid the proxy is made from,
/// then the fine proxy with its thin parts taken off. Last, an input of one
/// piece still open once its small holes are filled is tried itself, open.
pub fn surface_attempts(loaded: &LoadedMesh, options: &Options) -> Vec<SurfaceKind> {
    let main_share = main_share(loaded);
    let main_vertices = loaded.component.iter().filter(|&&c| c == 0).count();
    // Whether a mesh of one piece is closed, once its small holes are filled.
    let small = main_vertices <= MAX_CUT_INPUT * options.max_direct_vertices;
    let closed = (main_share > 0.97 && small).then(|| main_piece(loaded).2);
    let direct = options.surface == SurfaceMode::Auto
        && closed == Some(true)
        && main_vertices <= options.max_direct_vertices;
    if direct {
        return vec![SurfaceKind::Input];
    }
    // Bridges help only a mesh of several pieces, and only at a size the
    // later stages handle quickly; anything else goes straight to the proxy.
    let pieces = loaded.component_area.len();
    let bridged = options.surface == SurfaceMode::Auto
        && pieces > 1
        && loaded.mesh.positions.len() <= options.max_direct_vertices;
    let mut attempts = Vec::new();
    if bridged {
        attempts.push(SurfaceKind::Bridged { wider: 0 });
        attempts.push(SurfaceKind::BridgedTree {
            wider: 0,
            ends_first: false,
        });
    }
    for fine in [false, true] {
        attempts.push(SurfaceKind::Proxy {
            close_voxels: 0,
            fine,
        });
    }
    // Bridges reaching farther come after the proxy, which rigs most bodies
    // it is tried on, and before the proxy that closes gaps.
    if bridged {
        attempts.extend((1..=WIDER_BRIDGES).map(|wider| SurfaceKind::Bridged { wider }));
        // The tree again only at the farthest reach: at twice the reach, the
        // tree of a mannequin in pieces with its hands against its thighs
        // kept the seam of a hand to its thigh and dropped its wrist's.
        //
        // There, first the tree that joins pieces at their ends before along
        // their sides (xbot's forearms crossed over its head: each hand lies
        // across the other forearm), then, if that shows no human, the plain
        // one (the soldier's compact plates join each other first in the
        // former, and hang off the body in chains).
        for ends_first in [true, false] {
            attempts.push(SurfaceKind::BridgedTree {
                wider: WIDER_BRIDGES,
                ends_first,
            });
        }
    }
    if options.proxy_close_voxels > 0 {
        attempts.push(SurfaceKind::Proxy {
            close_voxels: options.proxy_close_voxels,
            fine: false,
        });
    }
    // Whether the input is closed is left to the attempt, which is rarely reached.
    let cut = options.surface == SurfaceMode::Auto
        && main_share > 0.97
        && main_vertices <= MAX_CUT_INPUT * options.max_direct_vertices;
    if cut {
        attempts.push(SurfaceKind::InputCut);
    }
    attempts.push(SurfaceKind::SolidCut);
    attempts.push(SurfaceKind::OpenedProxy);
    // A mesh of one piece open wide (its back gone) lets the outside into
    // every solid; the input itself, open, may still show a human.
    if cut && closed == Some(false) {
        attempts.push(SurfaceKind::Input);
    }
    attempts
}

/// The main piece's share of the input's area.
fn main_share(loaded: &LoadedMesh) -> f32 {
    let total_area: f32 = loaded.component_area.iter().sum();
    loaded.component_area.first().copied().unwrap_or(0.0) / total_area.max(f32::MIN_POSITIVE)
}

/// The main piece, with its small holes filled (see [`TriMesh::fill_holes`]),
/// how many were, and whether it is closed then: a scan with holes under
/// its feet is closed and used as it is.
fn main_piece(loaded: &LoadedMesh) -> &(TriMesh, usize, bool) {
    loaded.main_filled.get_or_init(|| {
        let main = loaded
            .mesh
            .filter_vertices(|v| loaded.component[v as usize] == 0);
        let longest = HOLE_FILL * frame_extent(&main).length();
        let (filled, holes, closed) = main.fill_holes(longest);
        (filled.unwrap_or(main), holes, closed)
    })
}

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
    pub apart: Option<String>,
}

/// Build one working surface.
pub fn working_surface(
    loaded: &LoadedMesh,
    kind: SurfaceKind,
    options: &Options,
) -> Result<WorkingSurface, Error> {
    let mesh = &loaded.mesh;
    let (close_voxels, fine, open_voxels) = match kind {
        SurfaceKind::Input | SurfaceKind::InputCut => {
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
            return Ok(WorkingSurface {
                mesh: main,
                bridges: Vec::new(),
                note,
                apart: None,
            });
        }
        SurfaceKind::Bridged { wider } | SurfaceKind::BridgedTree { wider, .. } => {
            let (tree, ends_first) = match kind {
                SurfaceKind::BridgedTree { ends_first, .. } => (true, ends_first),
                _ => (false, false),
            };
            let first_radius = frame_extent(mesh).length() * options.bridge_radius;
            let radius = first_radius * f32::from(1 + wider);
            let seams = mesh::seams(mesh, &loaded.component, radius);
            let held = mesh::largest_group_share(&loaded.component, &loaded.component_area, &seams);
            let apart = (held < MIN_HELD).then(|| {
                format!(
                    "its {} pieces lie apart: the largest group of them that touch holds {:.0} % of its surface",
                    loaded.component_area.len(),
                    100.0 * held
                )
            });
            // Links to pieces apart reach as far at every reach: the search
            // grows with the cube of it (four times as far took 5 s on 56k
            // vertices of balls). A surface whose pieces lie apart is refused
            // and not linked at all.
            let far = (FAR_LINKS * first_radius).max(2.0 * radius);
            let mut bridges = Vec::new();
            if apart.is_none() {
                bridges = mesh::link_apart(mesh, &loaded.component, seams, radius, far);
                if tree {
                    bridges = mesh::tree_of_pieces(
                        &bridges,
                        &loaded.component,
                        &mesh.positions,
                        ends_first,
                    );
                }
            }
            let note = format!(
                "input surface, {} pieces joined {}by {} bridges ({} vertices)",
                loaded.component_area.len(),
                match (tree, ends_first) {
                    (true, true) => "as a tree, ends first, ",
                    (true, false) => "as a tree ",
                    _ => "",
                },
                bridges.len(),
                mesh.positions.len()
            );
            return Ok(WorkingSurface {
                mesh: mesh.clone(),
                bridges,
                note,
                apart,
            });
        }
        SurfaceKind::Proxy { close_voxels, fine } => (close_voxels, fine, 0),
        SurfaceKind::OpenedProxy => (0, true, OPEN_VOXELS),
        SurfaceKind::SolidCut => (options.proxy_close_voxels, false, 0),
    };
    let extent = frame_extent(mesh);
    if extent.min_element() <= extent.max_element() * 1e-4 {
        return Err(Error::Degenerate("it is flat".into()));
    }
    let cell = extent.length() * options.proxy_cell * if fine { FINE_PROXY } else { 1.0 };
    let frame = mesh.principal_frame();
    // The holes of a mesh let the outside in, and leave crumbs of a solid
    // (or none): a mesh of one piece is voxelised again with its small holes
    // filled (done only then: on a closed mesh of 950k vertices, finding
    // that it has no holes alone takes 0.3 s).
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
        Err(Error::Degenerate(_)) => Ok(None),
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
    let solid = solid
        .filter(|solid| !crumbs(solid))
        .ok_or_else(|| Error::Degenerate(volume::EMPTY_SOLID.into()))?;
    if kind == SurfaceKind::SolidCut {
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
fn frame_extent(mesh: &TriMesh) -> Vec3 {
    let to_local = mesh.principal_frame().transpose();
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &mesh.positions {
        let q = to_local * *p;
        lo = lo.min(q);
        hi = hi.max(q);
    }
    (hi - lo).max(Vec3::ZERO)
}

/// Every edge is shared by exactly two triangles.
fn is_closed(mesh: &TriMesh) -> bool {
    mesh.sides()
        .chunk_by(|a, b| a == b)
        .all(|run| run.len() == 2)
}

/// Pieces the head's distance never reaches (a second figure in the file, a
/// prop standing apart) are left out of the skeleton; say so when they are
/// more than a few percent of the working surface.
fn left_out_warning(surface: &TriMesh, from_head: &[f32]) -> Option<String> {
    let (mut total, mut apart) = (0.0f32, 0.0f32);
    for t in &surface.triangles {
        let area = surface.triangle_area(*t);
        total += area;
        if t.iter().any(|&v| !from_head[v as usize].is_finite()) {
            apart += area;
        }
    }
    let share = apart / total.max(f32::MIN_POSITIVE);
    (share > 0.05).then(|| {
        format!(
            "{:.0} % of the surface is not connected to the figure and was left out (another figure or a separate object?)",
            100.0 * share
        )
    })
}

/// The limbs, in the order used inside the pipeline: two arms then two legs,
/// same-side pairs at the same index (sides are decided at the end).
pub struct Limb {
    pub tip: u32,
    /// Where the limb's end is: the tip vertex, or, on a limb cut open where
    /// its hand or foot rests on the body, an estimate past the cut.
    pub tip_point: Vec3,
    /// The limb was cut free where its hand or foot rests on the body.
    pub ends_at_cut: bool,
    /// Distance from the limb's tip.
    pub from_tip: Vec<f32>,
    /// Vertices of the limb: beyond its separation level in the head's field.
    pub region: Vec<bool>,
    pub centreline: Centreline,
    /// Centre of the head isoline where the limb leaves the torso.
    pub root: Vec3,
    /// Distal joint (wrist, ankle) and proximal joint (elbow, knee).
    pub distal: JointChoice,
    pub proximal: JointChoice,
}

fn extract_loaded(
    loaded: &LoadedMesh,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    let mut timings = std::collections::BTreeMap::new();
    let mut mark = clock();
    timings.insert("surface_start".to_string(), mark);
    let mut lap = |name: &str, timings: &mut std::collections::BTreeMap<String, f64>| {
        let now = clock();
        // Stages that run again on a second surface add up.
        *timings.entry(name.to_string()).or_insert(0.0) += now - mark;
        mark = now;
    };

    // Rig the first surface that shows a human of human proportions; where
    // none does, the one nearest them (see `skeleton::disproportion`).
    let attempts = surface_attempts(loaded, options);
    // The best skeleton so far, and how far it is from human proportions.
    let mut found: Option<(f32, SurfaceRig)> = None;
    // If no surface shows a human, the reason given is the first one's: it is
    // found on the surface nearest the input (the later ones are fallbacks,
    // and a proxy's reason, such as a hand fused into the body, says less).
    let mut first_refusal = None;
    let mut loops_told = false;
    // Whether a proxy showed fewer than five limbs: only then may cutting the
    // solid's loops, or opening the proxy, free one (a non-human blob of
    // balls has loops too, and cutting them cost it a second).
    let mut proxy_lacks_limb = false;
    // The loops the solid closed through itself, when it was cut and still
    // showed no human: the refusal then says why a limb is missing.
    let mut solid_loops = 0;
    // Why a surface could not be built, if none could.
    let mut empty = None;
    let mut attempts = std::collections::VecDeque::from(attempts);
    while let Some(kind) = attempts.pop_front() {
        let last_resort = matches!(kind, SurfaceKind::SolidCut | SurfaceKind::OpenedProxy);
        if last_resort && !proxy_lacks_limb {
            continue;
        }
        progress("surface");
        // A surface that cannot be built (a proxy too large for memory) ends
        // the search, but not a skeleton already found.
        let built = working_surface(loaded, kind, options);
        let WorkingSurface {
            mesh: mut surface,
            bridges,
            mut note,
            apart,
        } = match built {
            Ok(built) => built,
            Err(_) if found.is_some() => {
                lap("surface", &mut timings);
                break;
            }
            // A proxy with nothing inside (a mesh open wide, or thinner
            // than a voxel): the next one may close the gaps.
            Err(Error::Degenerate(why)) if why == volume::EMPTY_SOLID => {
                lap("surface", &mut timings);
                empty.get_or_insert(why);
                continue;
            }
            Err(e) => return Err(e),
        };
        lap("surface", &mut timings);
        if let Some(why) = apart {
            first_refusal.get_or_insert(why);
            continue;
        }
        // The last resorts are only worth their time cut open; a refusal of
        // their own would say no more than the proxy's.
        let cut_only = matches!(kind, SurfaceKind::InputCut | SurfaceKind::SolidCut);
        let loops_counted = cut_only.then(|| loops_through(&surface, &bridges));
        if loops_counted == Some(0) {
            continue;
        }
        progress("geodesic");
        let geodesic = Geodesic::with_bridges(&surface, &bridges);
        let mut result = if cut_only {
            Err(Error::NotHuman("no loop could be cut".into()))
        } else {
            find_and_trace(&surface, &geodesic, &bridges, None, options, &mut |stage| {
                lap(stage, &mut timings);
                progress("isolines");
            })
        };
        // A hand resting on the body closes a loop through it: cut the loop
        // open where the head's paths round it meet, and look again.
        let loops = match result {
            Err(Error::NotHuman(_)) => {
                loops_counted.unwrap_or_else(|| loops_through(&surface, &bridges))
            }
            _ => 0,
        };
        if kind == SurfaceKind::SolidCut {
            solid_loops = loops;
        }
        if loops > 0 {
            let cut = cut_at_contacts(&surface, &geodesic);
            lap("surface", &mut timings);
            if let Some(cut) = cut {
                let cut_geodesic = Geodesic::new(&cut.mesh);
                let again = find_and_trace(
                    &cut.mesh,
                    &cut_geodesic,
                    &[],
                    Some(&cut.cuts),
                    options,
                    &mut |stage| lap(stage, &mut timings),
                );
                if again.is_ok() {
                    surface = cut.mesh;
                    note.push_str(&cut.note);
                    result = again;
                }
            }
        }
        lap("isolines", &mut timings);
        // Placing the joints can refuse the surface too (no torso between
        // the arms and the legs); the next one is tried then, as after any
        // refusal, and the progress reports run from "surface" again.
        let rigged = result.and_then(|(fields, limbs)| {
            progress("joints");
            let rigged = rig_on(surface, note, fields, limbs, options);
            lap("joints", &mut timings);
            rigged
        });
        // A skeleton no human could have is refused like a surface that
        // shows no human, and the search goes on.
        let rigged =
            rigged.and_then(
                |rigged| match skeleton::implausible(&rigged.assembled.joints) {
                    Some(why) => Err(Error::NotHuman(why)),
                    None => Ok(rigged),
                },
            );
        match rigged {
            Ok(rigged) => {
                let off = skeleton::disproportion(&rigged.assembled.joints);
                // The best so far is kept whole (its surface and fields too)
                // while the others are built: at most one more working
                // surface's worth of memory.
                if found.as_ref().is_none_or(|(best, _)| off < *best) {
                    found = Some((off, rigged));
                }
                // A skeleton of human proportions ends the search; one that
                // is not (armour taken for a hand) is kept while the other
                // surfaces are tried, and the best one is used.
                if off == 0.0 {
                    break;
                }
                // A skeleton out of proportion mostly means a contact the
                // trees of pieces cut (forearms crossed over the head, each
                // hand on the other arm), so the trees left are tried next:
                // xbot's crossed forearms 1050 -> 370 ms, and no isorig
                // skeleton of the bench or the mannequin bench changed.
                let (trees, others): (Vec<_>, Vec<_>) = attempts
                    .drain(..)
                    .partition(|k| matches!(k, SurfaceKind::BridgedTree { .. }));
                attempts.extend(trees);
                attempts.extend(others);
            }
            Err(Error::NotHuman(reason)) => {
                if matches!(kind, SurfaceKind::Proxy { .. })
                    && reason.contains(features::TOO_FEW_LIMBS)
                {
                    proxy_lacks_limb = true;
                }
                if first_refusal.is_none() {
                    first_refusal = Some(say_why_loops(reason, loops));
                    loops_told = loops > 0;
                }
            }
            Err(_) if found.is_some() => break,
            Err(e) => return Err(e),
        }
    }
    let Some((_, rigged)) = found else {
        if let (None, Some(why)) = (&first_refusal, empty) {
            return Err(Error::Degenerate(why));
        }
        let mut reason = first_refusal.unwrap_or_else(|| "no extremities were found".into());
        // A proxy's loops cannot be counted; the input's, when it is one
        // closed piece, can.
        if !loops_told && main_share(loaded) > 0.97 {
            reason = say_why_loops(reason, loops_through(&main_piece(loaded).0, &[]));
        } else if !loops_told {
            reason = say_why_loops(reason, solid_loops);
        }
        return Err(Error::NotHuman(reason));
    };
    let SurfaceRig {
        surface,
        note,
        fields,
        limbs,
        torso,
        mut assembled,
    } = rigged;
    let mut skeleton = Skeleton::from_positions(&assembled.joints, assembled.features);
    skeleton.warnings.append(&mut assembled.warnings);
    if let Some(warning) = left_out_warning(&surface, &fields.from_head) {
        skeleton.warnings.push(warning);
    }
    lap("joints", &mut timings);
    skeleton.timings_ms = timings;

    let debug = options.keep_debug.then(|| {
        let step = fields.body_length / options.levels as f32;
        debug_data(
            &surface,
            &fields,
            &limbs,
            assembled.limb_names,
            &torso,
            step,
            note,
        )
    });
    Ok(Extraction { skeleton, debug })
}

/// A skeleton on one working surface, and what it was made from.
struct SurfaceRig {
    surface: TriMesh,
    note: String,
    fields: FeatureFields,
    limbs: Vec<Limb>,
    torso: Centreline,
    assembled: skeleton::Assembled,
}

/// The trunk's centreline and the named joints, on a surface where the
/// extremities and limbs were found.
fn rig_on(
    surface: TriMesh,
    note: String,
    fields: FeatureFields,
    limbs: Vec<Limb>,
    options: &Options,
) -> Result<SurfaceRig, Error> {
    let step = fields.body_length / options.levels as f32;
    let torso_triangles: Vec<usize> = (0..surface.triangles.len())
        .filter(|&t| {
            surface.triangles[t]
                .iter()
                .all(|&v| !limbs.iter().any(|l| l.region[v as usize]))
        })
        .collect();
    let torso = centreline::trace_torso(
        &surface,
        &fields.from_head,
        &torso_triangles,
        step,
        fields.leg_separation,
        0.03 * fields.body_length,
    );
    let assembled = skeleton::assemble(&skeleton::BodyParts {
        positions: &surface.positions,
        head_top: surface.positions[fields.extremities.head as usize],
        from_head: &fields.from_head,
        limbs: &limbs,
        torso: &torso,
        body_length: fields.body_length,
        leg_separation: fields.leg_separation,
        arm_separation: fields.arm_separation,
        elbows_by_proportion: options.method == Method::Isorig,
    })?;
    Ok(SurfaceRig {
        surface,
        note,
        fields,
        limbs,
        torso,
        assembled,
    })
}

/// The five extremities on one surface, then the four limbs. `geodesic_done`
/// is told "geodesic" once the extremities are found. `cuts`: the vertices
/// where the surface was cut open, where a hand or foot rests on the body.
fn find_and_trace(
    surface: &TriMesh,
    geodesic: &Geodesic,
    bridges: &[(u32, u32)],
    cuts: Option<&[bool]>,
    options: &Options,
    geodesic_done: &mut dyn FnMut(&str),
) -> Result<(FeatureFields, Vec<Limb>), Error> {
    let result = features::find(geodesic, options.solver);
    geodesic_done("geodesic");
    let mut fields = result?;
    let one_piece = bridges.is_empty();
    let (mut limbs, crotch) = trace_limbs(surface, geodesic, &fields, one_piece, options)?;
    if let Some(cuts) = cuts {
        end_cut_limbs(surface, &fields, &mut limbs, cuts, options);
    }
    // Legs pressed together part lower than they join the trunk; from here on
    // the trunk ends where they join it.
    fields.leg_separation = crotch;
    Ok((fields, limbs))
}

/// A hand (or foot) resting on the body is cut off just short of it (see
/// [`contacts`]), and its limb ends at the cut. Its distances from the tip
/// then lack the hand's length, and its joints would be searched too near
/// the end: count them from where the hand's end would be, put the wrist at
/// the cut, and the hand's end a hand's length past it, along the forearm.
fn end_cut_limbs(
    surface: &TriMesh,
    fields: &FeatureFields,
    limbs: &mut [Limb],
    on_cut: &[bool],
    options: &Options,
) {
    let length = fields.body_length;
    // Where each limb ends at a cut: the centre of the cut's vertices near its tip.
    let ends: Vec<Option<Vec3>> = limbs
        .iter()
        .map(|limb| {
            let cut: Vec<Vec3> = (0..surface.positions.len())
                .filter(|&v| on_cut[v] && limb.from_tip[v] < CUT_NEAR_TIP * length)
                .map(|v| surface.positions[v])
                .collect();
            (!cut.is_empty()).then(|| cut.iter().sum::<Vec3>() / cut.len() as f32)
        })
        .collect();
    let spans: Vec<f32> = limbs.iter().map(limb_span).collect();
    for (i, limb) in limbs.iter_mut().enumerate() {
        let Some(end) = ends[i] else {
            continue;
        };
        let is_arm = i < 2;
        let whole = if is_arm { CUT_HAND } else { CUT_FOOT } * length;
        // How much the cut took off: the limb on the other side tells, if it
        // is whole; for an arm, else the legs do. A hand on a hip loses about
        // all of itself; two hands joined are cut between them, and keep most.
        let other = i ^ 1;
        let legs_whole = ends[2].is_none() && ends[3].is_none();
        let reference = if ends[other].is_none() {
            Some(spans[other])
        } else if is_arm && legs_whole {
            Some(ARM_TO_LEG * 0.5 * (spans[2] + spans[3]))
        } else {
            None
        };
        // It may have taken some of the forearm too (the ring lies where the
        // head's paths meet); up to the whole hand, the levels say where the
        // joints lie from the tip.
        let taken = reference.map_or(whole, |r| (r - spans[i]).clamp(0.0, MOST_TAKEN * whole));
        let missing = taken.min(whole);
        for section in &mut limb.centreline.sections {
            section.level += missing;
        }
        place_joints(limb, is_arm, length, options);
        if missing > 0.5 * whole {
            limb.distal = JointChoice {
                position: end,
                section: None,
                rule: joints::Rule::AtCut,
                angle_deg: 180.0,
            };
        }
        // The end goes on along the last stretch before the cut.
        let back = limb
            .centreline
            .sections
            .iter()
            .find(|s| s.level >= missing + CUT_DIRECTION * length)
            .map_or(limb.proximal.position, |s| s.centre);
        let along = (end - back).normalize_or_zero();
        // Past the whole hand, the wrist was cut off too: it goes on past
        // the cut by what the cut took beyond the hand.
        if taken > whole {
            limb.distal.position = end + along * (taken - whole);
        }
        limb.tip_point = end + along * taken;
        limb.ends_at_cut = true;
    }
}

/// A limb's length: the farthest its own region reaches from its tip.
fn limb_span(limb: &Limb) -> f32 {
    limb.region
        .iter()
        .zip(&limb.from_tip)
        .filter(|(inside, d)| **inside && d.is_finite())
        .fold(0.0f32, |m, (_, d)| m.max(*d))
}

/// A closed surface cut open where a hand or foot rests on the body (see
/// [`contacts`]), and its border: the cuts.
struct CutSurface {
    mesh: TriMesh,
    cuts: Vec<bool>,
    /// Said of the surface, after its own note.
    note: String,
}

/// The surface a refused closed one becomes with the loops that hands or
/// feet resting on the body close through it cut open; `None` where they
/// cannot be cut. (Pieces joined by bridges are not cut: the tree of pieces,
/// [`SurfaceKind::BridgedTree`], drops the seams that close loops.)
fn cut_at_contacts(surface: &TriMesh, geodesic: &Geodesic) -> Option<CutSurface> {
    let head = features::likely_head(geodesic)?;
    let (mesh, loops) = contacts::cut_loops(surface, geodesic, head)?;
    let cuts = mesh.border_vertices();
    let plural = if loops == 1 { "" } else { "s" };
    Some(CutSurface {
        mesh,
        cuts,
        note: format!(", {loops} loop{plural} through the body cut open"),
    })
}

/// How many loops a surface closes through itself, as far as it can tell:
/// one closed surface can, pieces joined by bridges and a proxy (see
/// [`contacts`]) cannot, and count none.
fn loops_through(surface: &TriMesh, bridges: &[(u32, u32)]) -> usize {
    if bridges.is_empty() && is_closed(surface) {
        surface.handles()
    } else {
        0
    }
}

/// How near a limb's tip (body lengths) a cut must be to be its end.
const CUT_NEAR_TIP: f32 = 0.05;
/// Tip to wrist and toe to ankle, in body lengths (the middle of the ranges
/// measured on artist rigs, see [`joint_rules`]).
const CUT_HAND: f32 = 0.12;
const CUT_FOOT: f32 = 0.13;
/// An arm's length over a leg's, as [`limb_span`] measures them (bench rigs
/// and the mannequin standing: 0.61–0.79).
const ARM_TO_LEG: f32 = 0.7;
/// The most a cut is taken to have cut off a limb, in hand (foot) lengths
/// ([`CUT_HAND`], [`CUT_FOOT`]). On the mannequin with one hand on its hip the
/// other arm says 1.04 (the wrist moves 1 cm past the cut, 2.3 -> 1.7 % off on
/// the fine figure); with both, the legs say 0.7-0.9.
const MOST_TAKEN: f32 = 2.0;
/// How far back from the cut the direction of the limb's end is taken.
const CUT_DIRECTION: f32 = 0.06;

/// A refusal of a surface that closes `loops` through itself says so: a hand
/// resting on a hip, or two hands joined, closes a loop through the body, and
/// the limb it belongs to then joins the trunk at its tip. That is the likely
/// reason, and the user can do something about it. Hands and feet resting on
/// a body close a few loops, one or two each; past [`MAX_BODY_LOOPS`], the
/// message does not blame the pose.
fn say_why_loops(reason: String, loops: usize) -> String {
    match loops {
        0 => reason,
        loops if loops > MAX_BODY_LOOPS => format!(
            "{reason}; its surface closes {loops} loops through itself, more than hands and feet resting on a body could"
        ),
        loops => format!(
            "{reason}; its surface closes {loops} loop{} through the body, as a hand resting on a hip or hands joined together do: pose the hands apart from the body",
            if loops == 1 { "" } else { "s" }
        ),
    }
}

/// See [`say_why_loops`].
const MAX_BODY_LOOPS: usize = 5;

/// The four limbs' regions, centrelines and joints, arms first. Refuses (as
/// not a human) a body whose two arms or two legs differ in length by more than
/// a person's do: on a surface where a hand touches the head or a hip the
/// extremities can be misnamed, and another surface may do better.
/// Also returns the head-field level of the crotch, where the legs join the trunk.
/// Legs pressed together are followed up through their contact only on a
/// surface of `one_piece`: on separate shells joined by bridges the isolines
/// are broken into plates and show no waist worth cutting.
fn trace_limbs(
    surface: &TriMesh,
    geodesic: &Geodesic,
    fields: &FeatureFields,
    one_piece: bool,
    options: &Options,
) -> Result<(Vec<Limb>, f32), Error> {
    let step = fields.body_length / options.levels as f32;
    let neighbours = |v: u32| geodesic.neighbours(v).iter().map(|e| e.0);
    let e = fields.extremities;
    let tips = [e.hands[0], e.hands[1], e.feet[0], e.feet[1]];
    let separations = [
        fields.arm_separation[0],
        fields.arm_separation[1],
        fields.leg_separation,
        fields.leg_separation,
    ];
    let mut limbs = Vec::with_capacity(4);
    for (i, (&tip, &separation)) in tips.iter().zip(&separations).enumerate() {
        let from_tip = if i < 2 {
            fields.from_hands[i].clone()
        } else {
            fields.from_feet[i - 2].clone()
        };
        // The region just beyond the separation: a hair above it, so the other
        // limb (legs join each other exactly there) is not included.
        let region =
            isolines::region_beyond(neighbours, &fields.from_head, tip, separation + 0.5 * step);
        let reach = if options.method == Method::Isorig {
            limb_reach(&region, &from_tip, neighbours)
        } else {
            region.clone()
        };
        limbs.push(trace_limb(
            surface, fields, tip, from_tip, region, &reach, separation, step, options,
        ));
    }
    let crotch = if one_piece {
        follow_fused_legs(surface, fields, &mut limbs[2..], step)
    } else {
        fields.leg_separation
    };
    for (i, limb) in limbs.iter_mut().enumerate() {
        place_joints(limb, i < 2, fields.body_length, options);
    }
    for (pair, name) in [([0, 1], "arms"), ([2, 3], "legs")] {
        let (a, b) = (limb_span(&limbs[pair[0]]), limb_span(&limbs[pair[1]]));
        if a.max(b) > 1.8 * a.min(b) {
            return Err(Error::NotHuman(format!(
                "its two {name} differ too much in length (a hand or foot may rest against the body)"
            )));
        }
    }
    Ok((limbs, crotch))
}

/// The part of the surface a limb's centreline may follow: its region, and
/// beyond it the upper arm up towards the armpit, or the thigh up towards
/// the crotch.
///
/// The head's isoline where a limb leaves the trunk runs across it at a
/// slant: from the armpit it climbs the arm's outer side, since the head's
/// field comes down over the shoulder (and from the crotch, the outer side of
/// a thigh that is spread or lifted). On an arm held out this cuts little;
/// on a raised arm, or under a shoulder pad, it leaves the region no upper
/// arm at all, and the centreline stops at the elbow. The limb's own field
/// cuts it square, so the region is grown, over vertices outside it, up to
/// the tip's distance that lies LIMB_REACH of the way from the nearest to the
/// farthest point of its border (the armpit, the crotch). Short of them,
/// since the tip's isolines there start to take in the trunk.
fn limb_reach<I: IntoIterator<Item = u32>>(
    region: &[bool],
    from_tip: &[f32],
    neighbours: impl Fn(u32) -> I,
) -> Vec<bool> {
    let mut reach = region.to_vec();
    let border: Vec<u32> = (0..region.len() as u32)
        .filter(|&v| region[v as usize] && neighbours(v).into_iter().any(|w| !region[w as usize]))
        .collect();
    let (nearest, farthest) = border
        .iter()
        .map(|&v| from_tip[v as usize])
        .filter(|d| d.is_finite())
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    if border.is_empty() || !nearest.is_finite() {
        return reach;
    }
    let limit = nearest + LIMB_REACH * (farthest - nearest);
    let mut stack = border;
    while let Some(v) = stack.pop() {
        for w in neighbours(v) {
            if !reach[w as usize] && from_tip[w as usize] <= limit {
                reach[w as usize] = true;
                stack.push(w);
            }
        }
    }
    reach
}

/// How far a limb's centreline may reach past its region, as a fraction of
/// the way from its border's nearest point to the tip to its farthest.
/// Measured on the bench and the mannequin (0.5 and 1.0 do a little worse).
const LIMB_REACH: f32 = 0.7;

#[allow(clippy::too_many_arguments)]
fn trace_limb(
    surface: &TriMesh,
    fields: &FeatureFields,
    tip: u32,
    from_tip: Vec<f32>,
    region: Vec<bool>,
    // Where the centreline may run: the region, or more (see [`limb_reach`]).
    reach: &[bool],
    separation: f32,
    step: f32,
    options: &Options,
) -> Limb {
    let within = |inside: &[bool]| -> Vec<usize> {
        (0..surface.triangles.len())
            .filter(|&t| surface.triangles[t].iter().all(|&v| inside[v as usize]))
            .collect()
    };
    let triangles = within(reach);
    let tip_head = fields.from_head[tip as usize];
    let centreline = match options.method {
        // Yu 2008 cuts the limbs with the head's isolines.
        Method::Circularity => {
            let towards_root: Vec<f32> = fields.from_head.iter().map(|f| tip_head - f).collect();
            centreline::trace(
                surface,
                &towards_root,
                &triangles,
                step,
                tip_head - separation,
            )
        }
        _ => centreline::trace(surface, &from_tip, &triangles, step, f32::INFINITY),
    };
    // Root: centre of the head isoline just beyond the separation, around this limb.
    let root_loops = isolines::extract(
        surface,
        &fields.from_head,
        separation + step,
        within(&region),
    );
    let root = root_loops
        .iter()
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .map(|l| l.centre())
        .or_else(|| centreline.sections.last().map(|s| s.centre))
        .unwrap_or(surface.positions[tip as usize]);
    let unplaced = JointChoice {
        position: root,
        section: None,
        rule: joints::Rule::Proportion,
        angle_deg: 180.0,
    };
    Limb {
        tip,
        tip_point: surface.positions[tip as usize],
        ends_at_cut: false,
        from_tip,
        region,
        centreline,
        root,
        distal: unplaced,
        proximal: unplaced,
    }
}

/// Choose the limb's distal and proximal joint on its centreline.
fn place_joints(limb: &mut Limb, is_arm: bool, body_length: f32, options: &Options) {
    let (distal_rule, proximal_rule) = joint_rules(options, is_arm);
    let scaled = |r: (f32, f32)| (r.0 * body_length, r.1 * body_length);
    limb.distal = joints::find_joint(
        &limb.centreline,
        scaled(distal_rule.0),
        options.window,
        distal_rule.1,
    );
    // A criterion that starts from the distal joint learns where it is.
    let mut proximal_criterion = proximal_rule.1;
    if let Criterion::TwoLinesThenAngle { from, .. } = &mut proximal_criterion {
        *from = limb.distal.section.unwrap_or(0);
    }
    limb.proximal = joints::find_joint(
        &limb.centreline,
        scaled(proximal_rule.0),
        options.window,
        proximal_criterion,
    );
}

/// Legs pressed together (thighs or knees touching) part, in the head's field,
/// only below the contact. Follow both up through it (see [`fused`]), add what
/// was climbed to their centrelines, and return the level where they really
/// join the trunk: the crotch.
fn follow_fused_legs(
    surface: &TriMesh,
    fields: &FeatureFields,
    legs: &mut [Limb],
    step: f32,
) -> f32 {
    let [a, b] = legs else {
        return fields.leg_separation;
    };
    let climb = fused::Climb {
        step,
        max_climb: FUSED_LEG_CLIMB * fields.body_length,
        max_jump: FUSED_LEG_JUMP * step,
        look_past_contacts: fields.leg_separation > FUSED_LOW_PARTING * fields.body_length,
    };
    let followed = fused::follow_pair(
        surface,
        &fields.from_head,
        fields.leg_separation,
        [a.root, b.root],
        &climb,
    );
    for (leg, climbed) in [a, b].into_iter().zip(followed.sections) {
        let Some(last) = leg.centreline.sections.last() else {
            continue;
        };
        // Climbed sections carry head-field levels; along the limb they continue
        // the distance from the tip one step per level.
        let base = last.level;
        for (k, mut s) in climbed.into_iter().enumerate() {
            s.level = base + (k + 1) as f32 * step;
            leg.centreline.sections.push(s);
        }
    }
    // Thighs always stay pinched for a little above the level where they part
    // (about 0.02 body lengths on every bench body, the same measure the
    // trunk's proportions were fitted to): only a longer climb moves the crotch.
    let normal = FUSED_NORMAL_CLIMB * fields.body_length;
    (followed.join_level + normal).min(fields.leg_separation)
}

/// How far above the level where pressed-together legs part they are followed
/// (body lengths: knee to crotch is about 0.2), and how far a leg's centre may
/// move from one level to the next (isoline steps).
const FUSED_LEG_CLIMB: f32 = 0.3;
const FUSED_LEG_JUMP: f32 = 4.0;
const FUSED_NORMAL_CLIMB: f32 = 0.02;
/// Legs that part farther than this from the head (body lengths) may be
/// pressed together over a broad stretch: only then is a contact with no
/// waist looked past, which costs a few isoline cuts. On the bench's bodies
/// the legs part at 0.49–0.59; knees pressed together part near 0.75.
const FUSED_LOW_PARTING: f32 = 0.62;

/// Search range (distance from the tip, in body lengths) and criterion for the
/// distal (wrist, ankle) and proximal (elbow, knee) joint of a limb.
///
/// The ranges are human proportions measured on artist rigs of several
/// characters in many poses (tip-to-wrist 0.10–0.14 of the head-to-foot
/// geodesic length, tip-to-elbow 0.22–0.29, toe-to-ankle 0.12–0.14,
/// toe-to-knee 0.30–0.35), widened by a margin.
type JointRule = ((f32, f32), Criterion);
fn joint_rules(options: &Options, is_arm: bool) -> (JointRule, JointRule) {
    let (mut distal_range, proximal_range) = if is_arm {
        ((0.085, 0.15), (0.20, 0.30))
    } else {
        ((0.10, 0.16), (0.27, 0.36))
    };
    let threshold_deg = options.angle_threshold_deg;
    let paper = Criterion::AngleThenCircularity { threshold_deg };
    let (distal, proximal) = match options.method {
        Method::Isorig => {
            // Straight-limb cues measured on the bench: the wrist is where the
            // flat hand turns into the round forearm (searched a little wider,
            // since the cue is sharp); an elbow is where the forearm's and the
            // upper arm's straight runs meet (armour plates make the angle at
            // one section zigzag), and a straight elbow shows nothing
            // reliable; a straight knee is least round. Ankles are always bent.
            let bent = Criterion::BendThenCircularity {
                threshold_deg: threshold_deg.max(170.0),
            };
            if is_arm {
                distal_range = (0.06, 0.17);
                (
                    Criterion::TurnsRound { threshold: 0.84 },
                    Criterion::TwoLinesThenAngle {
                        threshold_deg,
                        angle_threshold_deg: threshold_deg.max(170.0),
                        from: 0,
                    },
                )
            } else {
                (paper, bent)
            }
        }
        Method::Paper => (paper, paper),
        Method::Circularity => (Criterion::Circularity, Criterion::Circularity),
        Method::Perimeter => (Criterion::Perimeter, Criterion::Perimeter),
    };
    ((distal_range, distal), (proximal_range, proximal))
}

fn debug_data(
    surface: &TriMesh,
    fields: &FeatureFields,
    limbs: &[Limb],
    names: [&'static str; 4],
    torso: &Centreline,
    step: f32,
    surface_note: String,
) -> DebugData {
    let all = 0..surface.triangles.len();
    let mut head_isolines = Vec::new();
    let max = fields
        .from_head
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f32::max);
    let levels = (max / step) as usize;
    for k in 1..=levels {
        for line in isolines::extract(surface, &fields.from_head, k as f32 * step, all.clone()) {
            head_isolines.push((k, line.points.iter().map(|p| p.to_array()).collect()));
        }
    }
    let limb_isolines = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            let loops = l
                .centreline
                .sections
                .iter()
                .flat_map(|s| {
                    s.loops
                        .iter()
                        .map(|lp| lp.points.iter().map(|p| p.to_array()).collect())
                })
                .collect();
            (n.to_string(), loops)
        })
        .collect();
    let mut centrelines: Vec<(String, Vec<[f32; 3]>)> = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            (
                n.to_string(),
                l.centreline.points().iter().map(|p| p.to_array()).collect(),
            )
        })
        .collect();
    centrelines.push((
        "torso".into(),
        torso.points().iter().map(|p| p.to_array()).collect(),
    ));
    let profile = |line: &Centreline| {
        let angles = joints::angles_deg(line, 4);
        line.sections
            .iter()
            .zip(angles)
            .map(|(s, a)| [s.level, a, s.circularity, s.perimeter])
            .collect()
    };
    let mut profiles: Vec<(String, Vec<[f32; 4]>)> = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| (n.to_string(), profile(&l.centreline)))
        .collect();
    profiles.push(("torso".into(), profile(torso)));
    let limb_ends = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            (
                n.to_string(),
                surface.positions[l.tip as usize].to_array(),
                l.root.to_array(),
            )
        })
        .collect();
    let joint_rows = limbs
        .iter()
        .zip(names)
        .map(|(l, n)| {
            let side = &n[n.len() - 1..];
            let (distal, proximal) = if n.starts_with("arm") {
                ("wrist", "elbow")
            } else {
                ("ankle", "knee")
            };
            let rows = [(distal, l.distal.section), (proximal, l.proximal.section)]
                .into_iter()
                .filter_map(|(j, row)| row.map(|r| (format!("{j}_{side}"), r)))
                .collect();
            (n.to_string(), rows)
        })
        .collect();
    DebugData {
        joint_rows,
        head_isolines,
        limb_isolines,
        centrelines,
        profiles,
        limb_ends,
        body_length: fields.body_length,
        leg_separation: fields.leg_separation,
        arm_separation: fields.arm_separation,
        surface: surface_note,
        surface_positions: surface.positions.iter().map(|p| p.to_array()).collect(),
        surface_triangles: surface.triangles.clone(),
        from_head: fields.from_head.clone(),
        step,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{self, Pose, PoseName};

    #[test]
    fn an_arm_cut_at_a_slant_reaches_up_its_outer_side() {
        // A ladder: the outer side a0..a9 (vertices 0..9) and the inner side
        // b0..b9 (10..19), rungs between them; the hand's distance is the
        // index along. The region is cut at a slant: a0..a3 and b0..b6.
        let neighbours = |v: u32| {
            let (side, k) = (v / 10, v % 10);
            let mut n = vec![(1 - side) * 10 + k];
            if k > 0 {
                n.push(v - 1);
            }
            if k < 9 {
                n.push(v + 1);
            }
            n
        };
        let from_hand: Vec<f32> = (0..20).map(|v| (v % 10) as f32).collect();
        let region: Vec<bool> = (0..20)
            .map(|v| if v < 10 { v <= 3 } else { v - 10 <= 6 })
            .collect();
        let reach = limb_reach(&region, &from_hand, neighbours);
        // The border runs from a3 (3) to b6 (6): the reach ends at 3 + 0.7 * 3.
        let grown: Vec<u32> = (0..20)
            .filter(|&v| reach[v as usize] && !region[v as usize])
            .collect();
        assert_eq!(grown, vec![4, 5]);
    }

    fn arrays(mesh: &TriMesh) -> (Vec<f32>, Vec<u32>) {
        (
            mesh.positions.iter().flat_map(|p| p.to_array()).collect(),
            mesh.triangles.iter().flatten().copied().collect(),
        )
    }

    #[test]
    fn stages_are_reported_in_order_and_timed() {
        let m = mannequin::build(&Pose::named(PoseName::A), 0.03);
        let (positions, indices) = arrays(&m.mesh);
        let mut seen = Vec::new();
        let tick = std::cell::Cell::new(0.0);
        let clock = || {
            tick.set(tick.get() + 1.0);
            tick.get()
        };
        let result = extract_arrays(
            &positions,
            &indices,
            &Options::default(),
            &clock,
            &mut |s| seen.push(s.to_string()),
        )
        .unwrap();
        assert_eq!(seen, STAGES.to_vec());
        for stage in STAGES.iter().chain(["total"].iter()) {
            assert!(
                result
                    .skeleton
                    .timings_ms
                    .get(*stage)
                    .is_some_and(|t| *t > 0.0),
                "no time for {stage}"
            );
        }
    }

    #[test]
    fn options_out_of_range_are_refused() {
        let bad = [
            Options {
                levels: 5,
                ..Options::default()
            },
            Options {
                window: 0,
                ..Options::default()
            },
            Options {
                angle_threshold_deg: 200.0,
                ..Options::default()
            },
            Options {
                proxy_cell: f32::NAN,
                ..Options::default()
            },
        ];
        for options in bad {
            assert!(matches!(
                extract_obj(b"v 0 0 0\n", &options),
                Err(Error::BadOption(_))
            ));
        }
    }

    #[test]
    fn debug_data_holds_what_the_viewer_draws() {
        let m = mannequin::build(&Pose::named(PoseName::T), 0.03);
        let (positions, indices) = arrays(&m.mesh);
        let options = Options {
            keep_debug: true,
            ..Options::default()
        };
        let debug = extract_arrays(&positions, &indices, &options, &|| 0.0, &mut |_| {})
            .unwrap()
            .debug
            .unwrap();
        assert!(debug.head_isolines.len() > 50);
        assert_eq!(debug.centrelines.len(), 5, "four limbs and the torso");
        assert!(debug
            .centrelines
            .iter()
            .all(|(_, points)| points.len() > 10));
        assert_eq!(debug.profiles.len(), 5);
    }
}
