//! The table of working surfaces to try, in order: which surface, which
//! inputs it is tried on, when in the search, and what it rescues.
//! `docs/working-surfaces.md` lists the same rows (a test checks it).

use super::build::{main_piece, main_share};
use crate::input::LoadedMesh;
use crate::options::{Options, SurfaceMode};

/// Which surface the later stages run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceKind {
    /// The input's main piece (small inner parts such as eyes dropped).
    Input,
    /// All pieces of the input, joined by short bridges where they touch,
    /// within `1 + wider` times [`Options::bridge_radius`].
    Bridged { wider: u8 },
    /// The same, with the bridges that close a loop between pieces (a hand
    /// resting on the head, hands clasped) cut: see [`crate::mesh::tree_of_pieces`];
    /// `ends_first` joins pieces at their ends before along their sides.
    BridgedTree { wider: u8, ends_first: bool },
    /// The solid proxy; `closes_gaps` closes gaps up to twice
    /// [`Options::proxy_close_voxels`] voxels; `fine` voxels are
    /// [`FINE_PROXY`] times the usual size, which keeps a hand that almost
    /// touches the body apart from it.
    Proxy { closes_gaps: bool, fine: bool },
    /// The fine proxy with its thin parts taken off (see
    /// [`crate::volume::opened_solid_proxy`], [`OPEN_VOXELS`]): where a hand
    /// rests on the body, the solid between them is often thinner than the
    /// hand and the arm, and the opening frees the arm. Fingers and thin
    /// armour go too, so it comes late, for a figure a proxy showed with a
    /// limb missing.
    OpenedProxy,
    /// The input's main piece, too large to be the first surface tried, cut
    /// open where hands or feet resting on it close loops (see
    /// [`crate::contacts`]): the last resort of a closed input the proxy
    /// cannot rig, since the proxy's loops cannot be counted.
    InputCut,
    /// The solid the proxy is made from, before its vertices are clustered
    /// (which leaves edges on one or three triangles): closed, so its loops
    /// can be counted and cut open where hands rest on the body, as on
    /// [`SurfaceKind::InputCut`]. The last resort of a mesh in pieces, or an
    /// open one, with a hand resting on it; about four times the proxy's
    /// vertices.
    SolidCut,
}

impl SurfaceKind {
    /// The variant's name, as `docs/working-surfaces.md` spells it.
    pub fn name(self) -> &'static str {
        match self {
            SurfaceKind::Input => "Input",
            SurfaceKind::Bridged { .. } => "Bridged",
            SurfaceKind::BridgedTree { .. } => "BridgedTree",
            SurfaceKind::Proxy { .. } => "Proxy",
            SurfaceKind::OpenedProxy => "OpenedProxy",
            SurfaceKind::InputCut => "InputCut",
            SurfaceKind::SolidCut => "SolidCut",
        }
    }

    /// Surfaces whose own refusal would say no more than a proxy's: they are
    /// only worth their time cut open.
    pub fn cut_only(self) -> bool {
        matches!(self, SurfaceKind::InputCut | SurfaceKind::SolidCut)
    }

    /// Surfaces made of the input's own triangles, whose borders are the
    /// input's: a cape's or a brim's edge. A proxy's clustered mesh has
    /// cracks of its own (edges on one triangle) that border nothing.
    pub fn has_input_borders(self) -> bool {
        matches!(
            self,
            SurfaceKind::Input | SurfaceKind::Bridged { .. } | SurfaceKind::BridgedTree { .. }
        )
    }
}

/// An input up to this many times [`Options::max_direct_vertices`] may still
/// be cut and rigged at full resolution ([`SurfaceKind::InputCut`]).
pub const MAX_CUT_INPUT: usize = 4;

/// After the proxy, bridges are tried this many times again, each time
/// reaching one [`Options::bridge_radius`] farther.
pub const WIDER_BRIDGES: u8 = 3;

/// Voxel size of the fine proxy, relative to [`Options::proxy_cell`].
pub const FINE_PROXY: f32 = 0.73;

/// The opened proxy ([`SurfaceKind::OpenedProxy`]) keeps what a cube of
/// `2 * OPEN_VOXELS + 1` fine voxels passes through: 3.5 cm on the soldier,
/// 1.8 m tall, under a wrist and over the neck of solid where its running
/// hand presses on its belt pouch. A cube of 3 fine voxels left
/// the hand joined; 7 made one arm half as long as the other.
pub const OPEN_VOXELS: usize = 2;

/// Which inputs an attempt is tried on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applies {
    /// Every input.
    Always,
    /// A main piece that is closed once its small holes are filled, and no
    /// larger than [`Options::max_direct_vertices`]: used as it is, and
    /// then the only attempt.
    ClosedAndSmall,
    /// An input of several pieces, no larger than
    /// [`Options::max_direct_vertices`]: the later stages handle it quickly.
    InPieces,
    /// When the options close gaps in the proxy.
    ClosingGaps,
    /// An input of one piece (its main piece over 97 % of its area), up to
    /// [`MAX_CUT_INPUT`] times [`Options::max_direct_vertices`].
    OnePiece,
    /// The same, still open once its small holes are filled.
    OnePieceOpen,
}

/// When, in the search, an attempt is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// In its place in the table.
    InOrder,
    /// In its place, or next of all once a skeleton came out of human
    /// proportions: that mostly means a contact the trees of pieces cut
    /// (forearms crossed over the head, each hand on the other arm).
    FirstAfterDisproportion,
    /// In its place, but only once a proxy showed fewer than five limbs:
    /// cutting loops or opening the solid can free a fused limb and do
    /// nothing else (a blob of balls has loops too, and cutting them cost
    /// it a second).
    AfterMissingLimb,
}

/// One row of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    pub kind: SurfaceKind,
    pub applies: Applies,
    pub turn: Turn,
    /// What it rescues, in a few words.
    pub rescues: &'static str,
}

const fn row(kind: SurfaceKind, applies: Applies, turn: Turn, rescues: &'static str) -> Attempt {
    Attempt {
        kind,
        applies,
        turn,
        rescues,
    }
}

/// Every attempt, in the order they are tried.
///
/// Every bridged surface comes before the proxies: on a figure in pieces
/// it costs a tenth of a proxy or less (10-60 ms against 250-900 ms on the
/// bench's chibis, whose proxies have 36-100k vertices), and the farther
/// bridges rig the soldier better than the proxy does (measured 2026-12-21:
/// limb joints 2.26 -> 1.83 % of the height, trunk 3.97 -> 3.13, 7 of 17
/// poses better and none worse; xbot 1.41 -> 1.44; the other characters
/// and the varied mannequins the same but one, 2.46 -> 2.97). Armour plates
/// drift off an animated character's body, and the proxy fuses an arm
/// hanging by the body into the hip. The tree comes again only at the
/// farthest reach: at twice the reach, the tree of a mannequin in pieces
/// with its hands against its thighs kept the seam of a hand to its thigh
/// and dropped its wrist's. There, first the tree that joins pieces at
/// their ends before along their sides (xbot's forearms crossed over its
/// head: each hand lies across the other forearm), then the plain one (the
/// soldier's compact plates join each other first in the former, and hang
/// off the body in chains).
pub const ATTEMPTS: [Attempt; 15] = {
    use Applies::*;
    use SurfaceKind::*;
    use Turn::*;
    [
        row(
            Input,
            ClosedAndSmall,
            InOrder,
            "a clean closed figure, used as it is",
        ),
        row(
            Bridged { wider: 0 },
            InPieces,
            InOrder,
            "a figure in pieces that touch: armour, limb segments",
        ),
        row(
            BridgedTree {
                wider: 0,
                ends_first: false,
            },
            InPieces,
            FirstAfterDisproportion,
            "pieces whose bridges close a loop: a hand resting on the head, hands clasped",
        ),
        row(
            Bridged { wider: 1 },
            InPieces,
            InOrder,
            "armour plates drifted off the body",
        ),
        row(
            Bridged { wider: 2 },
            InPieces,
            InOrder,
            "armour plates drifted farther",
        ),
        row(
            Bridged { wider: 3 },
            InPieces,
            InOrder,
            "armour plates drifted farther still",
        ),
        row(
            BridgedTree {
                wider: 3,
                ends_first: true,
            },
            InPieces,
            FirstAfterDisproportion,
            "forearms crossed, each hand lying across the other arm",
        ),
        row(
            BridgedTree {
                wider: 3,
                ends_first: false,
            },
            InPieces,
            FirstAfterDisproportion,
            "small plates that chain off the body",
        ),
        row(
            Proxy {
                closes_gaps: false,
                fine: false,
            },
            Always,
            InOrder,
            "pieces that do not touch, open scans, large meshes",
        ),
        row(
            Proxy {
                closes_gaps: false,
                fine: true,
            },
            Always,
            InOrder,
            "a hand very near the body, kept apart by finer voxels",
        ),
        row(
            Proxy {
                closes_gaps: true,
                fine: false,
            },
            ClosingGaps,
            InOrder,
            "a scan with holes, whose open proxy leaks",
        ),
        row(
            InputCut,
            OnePiece,
            InOrder,
            "a closed input too large to be tried first, with a hand resting on it",
        ),
        row(
            SolidCut,
            Always,
            AfterMissingLimb,
            "a figure in pieces or open, with a hand resting on it",
        ),
        row(
            OpenedProxy,
            Always,
            AfterMissingLimb,
            "a hand pressed on the body by a thin neck of solid",
        ),
        row(
            Input,
            OnePieceOpen,
            InOrder,
            "a mesh of one piece open wide (its back gone), tried itself, open",
        ),
    ]
};

/// What the table's conditions read of an input.
struct InputFacts {
    /// The options let the search choose the surface ([`SurfaceMode::Auto`]).
    auto: bool,
    pieces: usize,
    vertices: usize,
    main_vertices: usize,
    /// The main piece holds over 97 % of the input's area.
    one_piece: bool,
    /// Whether a main piece of one piece, small enough to be cut, is closed
    /// once its small holes are filled.
    closed: Option<bool>,
}

impl InputFacts {
    fn of(loaded: &LoadedMesh, options: &Options) -> InputFacts {
        let one_piece = main_share(loaded) > 0.97;
        let main_vertices = loaded.component.iter().filter(|&&c| c == 0).count();
        let small = main_vertices <= MAX_CUT_INPUT * options.max_direct_vertices;
        InputFacts {
            auto: options.surface == SurfaceMode::Auto,
            pieces: loaded.component_area.len(),
            vertices: loaded.mesh.positions.len(),
            main_vertices,
            one_piece,
            closed: (one_piece && small).then(|| main_piece(loaded).2),
        }
    }

    fn allow(&self, applies: Applies, options: &Options) -> bool {
        let direct = options.max_direct_vertices;
        let one_piece = self.auto && self.one_piece && self.main_vertices <= MAX_CUT_INPUT * direct;
        match applies {
            Applies::Always => true,
            Applies::ClosedAndSmall => {
                self.auto && self.closed == Some(true) && self.main_vertices <= direct
            }
            Applies::InPieces => self.auto && self.pieces > 1 && self.vertices <= direct,
            Applies::ClosingGaps => options.proxy_close_voxels > 0,
            Applies::OnePiece => one_piece,
            Applies::OnePieceOpen => one_piece && self.closed == Some(false),
        }
    }
}

/// The attempts of [`ATTEMPTS`] that apply to this input, in order. A mesh
/// that is one clean closed piece is used as it is, and nothing else is tried.
pub fn plan(loaded: &LoadedMesh, options: &Options) -> Vec<Attempt> {
    let facts = InputFacts::of(loaded, options);
    let alone = ATTEMPTS
        .iter()
        .find(|a| a.applies == Applies::ClosedAndSmall && facts.allow(a.applies, options));
    if let Some(direct) = alone {
        return vec![*direct];
    }
    ATTEMPTS
        .iter()
        .filter(|a| facts.allow(a.applies, options))
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `docs/working-surfaces.md` has one row per attempt, in the table's
    /// order, each starting with the attempt's name in backticks.
    #[test]
    fn the_docs_list_the_attempts_in_order() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/working-surfaces.md"
        );
        let text = std::fs::read_to_string(path).expect("docs/working-surfaces.md");
        let names: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("| `"))
            .filter_map(|l| l.split('`').next())
            .collect();
        let expected: Vec<&str> = ATTEMPTS.iter().map(|a| a.kind.name()).collect();
        assert_eq!(names, expected, "the rows of docs/working-surfaces.md");
    }
}
