//! Runs the stages in order on the working surfaces the search tries, and
//! times each one.
//!
//! 1. **load**: parse, weld, clean ([`crate::mesh`]).
//! 2. **surface**: build a working surface ([`crate::surfaces`]); where a
//!    closed one shows no human because a hand rests on the body, the loop
//!    it closes is cut open ([`crate::contacts`]) and it is tried again.
//! 3. **geodesic**: the five extremities and their distance fields ([`crate::features`]).
//! 4. **isolines**: limb regions and centrelines ([`crate::limbs`], [`crate::centreline`]).
//! 5. **joints**: limb joints, then the whole named skeleton ([`crate::skeleton`]).

use crate::centreline::{self, Centreline};
use crate::contacts::{cut_at_contacts, loops_through};
use crate::debug::{debug_data, AttemptRecord, DebugData};
use crate::error::{Error, Refusal};
use crate::features::{self, FeatureFields};
use crate::geodesic::Geodesic;
use crate::input::LoadedMesh;
use crate::limbs::cut_ends::end_cut_limbs;
use crate::limbs::rules::{RoleRule, Rules};
use crate::limbs::{self, Limb};
use crate::roles::score::LimbOut;
use crate::skeleton::confidence::{self, Assessment, Evidence};
use crate::skeleton::{self, Skeleton};
use crate::surfaces::search::PLAUSIBLE;
use crate::surfaces::{self, Budget, Outcome, Search, SurfaceKind, WorkingSurface};
use crate::{mesh, Input, TriMesh};
use std::collections::BTreeMap;

use crate::options::Options;

/// The result of one extraction.
#[derive(Debug, Clone)]
pub struct Extraction {
    pub skeleton: Skeleton,
    /// Present when `Options::keep_debug` is set.
    pub debug: Option<DebugData>,
    /// Every working surface the search tried, in order: a slow figure is one
    /// that tried many. The CLI's dump and the page's debug data show them.
    pub attempts: Vec<AttemptRecord>,
}

/// Stage names reported to progress callbacks and in `timings_ms`.
pub const STAGES: [&str; 5] = ["load", "surface", "geodesic", "isolines", "joints"];

/// Clock that works natively and in wasm (where `std::time::Instant` panics):
/// the caller supplies it. Returns milliseconds.
pub type Clock<'a> = &'a dyn Fn() -> f64;

/// Load the input and extract its skeleton (see [`crate::extract_with`]).
pub(crate) fn extract(
    input: Input,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    extract_timed(options, clock, progress, || input.load(options.limits))
}

/// Extract from a mesh the caller has loaded and cleaned already (the rigging
/// path, which keeps the loaded mesh for the export). Its load time is the
/// caller's to report.
pub(crate) fn extract_from_loaded(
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
pub(crate) fn native_clock() -> impl Fn() -> f64 {
    let origin = std::time::Instant::now();
    move || origin.elapsed().as_secs_f64() * 1000.0
}

#[cfg(target_arch = "wasm32")]
pub(crate) fn native_clock() -> impl Fn() -> f64 {
    || 0.0
}

/// Time spent per stage: each lap adds the time since the last one to its
/// stage (stages that run again on another surface add up).
struct StageClock<'a> {
    clock: Clock<'a>,
    mark: f64,
    timings: BTreeMap<String, f64>,
}

impl<'a> StageClock<'a> {
    fn start(clock: Clock<'a>) -> StageClock<'a> {
        let mark = clock();
        let timings = BTreeMap::from([("surface_start".to_string(), mark)]);
        StageClock {
            clock,
            mark,
            timings,
        }
    }

    fn lap(&mut self, stage: &str) {
        let now = (self.clock)();
        *self.timings.entry(stage.to_string()).or_insert(0.0) += now - self.mark;
        self.mark = now;
    }
}

/// Search the working surfaces for the one that shows a human, and make its
/// skeleton.
fn extract_loaded(
    loaded: &LoadedMesh,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    let mut stages = StageClock::start(clock);
    let mut rules = Rules::of(options, loaded.origin);
    let mut attempts = Vec::new();
    let mut search = |rules: &Rules, attempts: &mut Vec<AttemptRecord>| {
        search_surfaces(
            loaded,
            options,
            rules,
            clock,
            &mut stages,
            attempts,
            progress,
        )
    };
    let mut found = search(&rules, &mut attempts);
    // A figure every surface refuses for the shape of its ends, its ends
    // searched for, is looked for once more, on the input's own surfaces,
    // with hands and feet that barely stick out (a chibi's stub legs under
    // a robe): asked for only now, so that wherever a figure is found with
    // clear ends the search's path is the same. The refusal told is the
    // first search's.
    let refused_for_its_ends = matches!(
        &found,
        Err(Error::NotHuman(
            Refusal::MoreThanFive | Refusal::NoClearLimb(_) | Refusal::LimbsDiffer(_)
        ))
    );
    if refused_for_its_ends && matches!(rules.roles, RoleRule::Search { .. }) {
        rules.roles = RoleRule::Search {
            limb_out: LimbOut::Stubs,
        };
        if let Ok(stubs) = search(&rules, &mut attempts) {
            found = Ok(stubs);
        }
    }
    // Past here the rules ask for stub limbs only where that found the figure.
    let rigged = found?;
    // Checked once a figure is found: pieces that show none (balls apart)
    // are refused for that, not counted as figures.
    loaded.one_figure()?;
    let SurfaceRig {
        surface,
        note,
        traced:
            Traced {
                fields,
                limbs,
                step,
                ..
            },
        torso,
        mut assembled,
        assessment,
        role_share,
        odd,
        ..
    } = rigged;
    let mut skeleton =
        Skeleton::from_positions_at(&assembled.joints, assembled.features, loaded.origin);
    skeleton.warnings.append(&mut assembled.warnings);
    if let Some(warning) = left_out_warning(&surface, &fields.from_head) {
        skeleton.warnings.push(warning);
    }
    skeleton
        .warnings
        .extend(loaded.left_out.as_ref().map(|l| l.warning()));
    let mut assessment = assessment.with_rivals(role_share);
    if rules.stub_limbs() {
        assessment = assessment.with_stub_limbs();
    }
    if let Some(why) = odd {
        assessment = assessment.with_odd_shape(why);
    }
    assessment.roles_marked = rules.roles_marked();
    skeleton.confidence = assessment.confidence;
    skeleton.warnings.extend(assessment.warning());
    if options.swap_sides {
        skeleton.swap_sides();
    }
    stages.lap("joints");
    skeleton.timings_ms = stages.timings;
    let debug = options.keep_debug.then(|| {
        debug_data(
            &surface,
            &fields,
            &limbs,
            assembled.limb_names,
            &torso,
            step,
            note,
        )
        .in_input_frame(loaded.origin)
    });
    Ok(Extraction {
        skeleton,
        debug,
        attempts,
    })
}

/// The search over working surfaces with `rules`, each attempt recorded.
fn search_surfaces(
    loaded: &LoadedMesh,
    options: &Options,
    rules: &Rules,
    clock: Clock,
    stages: &mut StageClock,
    attempts: &mut Vec<AttemptRecord>,
    progress: &mut dyn FnMut(&str),
) -> Result<SurfaceRig, Error> {
    let budget = Budget::for_input(loaded.mesh.positions.len(), options.search_budget);
    let search = Search::new(surfaces::plan(loaded, options), budget);
    let mut rigged_bridges = RiggedBridges::new();
    // Stub limbs are looked for on the surfaces made of the input's own
    // triangles only: a proxy, voxelised, fuses a stub into the body (the
    // cartoon boy's four proxies show fewer than five ends), and of the
    // bench's nine figures refused before and found with stub limbs, eight
    // were found on the input's surfaces. The proxies cost 0.5-3 s more.
    let stubs = if rules.stub_limbs() {
        ", stub limbs"
    } else {
        ""
    };
    search.run(loaded, |kind, budget| {
        let start = clock();
        let outcome = if rules.stub_limbs() && !kind.has_input_borders() {
            Outcome::Skipped("stub limbs are looked for on the input's own triangles")
        } else {
            rig_surface(
                loaded,
                kind,
                options,
                rules,
                (budget, &mut rigged_bridges),
                stages,
                &mut *progress,
            )
        };
        attempts.push(AttemptRecord {
            surface: format!("{kind:?}{stubs}"),
            ms: clock() - start,
            outcome: outcome.summary(),
        });
        outcome
    })
}

/// A skeleton on one working surface, and what it was made from.
struct SurfaceRig {
    surface: TriMesh,
    note: String,
    traced: Traced,
    torso: Centreline,
    assembled: skeleton::Assembled,
    /// The skeleton's own doubts (see [`confidence::assess`]).
    assessment: Assessment,
    /// The chosen roles' share of the plausibility among their rivals (see
    /// [`Figure::share`]).
    role_share: f32,
    /// How implausible the figure is (see [`Figure::cost`]).
    cost: f32,
    /// Why the search would refuse it for its shape (see [`Figure::odd`]).
    odd: Option<Refusal>,
}

/// The extremities and limbs found on one surface.
struct Traced {
    fields: FeatureFields,
    limbs: Vec<Limb>,
    /// Isoline spacing on this surface: level k lies at k × step from the head.
    step: f32,
    /// Why the limbs are of a shape no search would take (two arms or two
    /// legs of unlike length), for ends a person marked: see [`Figure::odd`].
    odd: Option<Refusal>,
}

/// The bridged surfaces rigged so far: each one's bridges (each pair lower
/// vertex first, sorted, as the geodesic reads them), and which attempt it
/// was. They are all the input with bridges, so two with the same bridges
/// are the same surface, whatever reach made them.
type RiggedBridges = Vec<(Vec<(u32, u32)>, SurfaceKind)>;

/// The bridges of a bridged surface, each pair lower vertex first, sorted
/// and without repeats.
fn bridge_key(bridges: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let mut key: Vec<(u32, u32)> = bridges.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    key.sort_unstable();
    key.dedup();
    key
}

/// One attempt of the search: build the surface, find the figure on it
/// (cutting open the loops a hand resting on the body closes, where it can
/// count them), and assemble its skeleton, as far as the budget goes. A
/// bridged surface the same as one rigged before (a tree of pieces that
/// drops no bridge) is not rigged again.
fn rig_surface(
    loaded: &LoadedMesh,
    kind: SurfaceKind,
    options: &Options,
    rules: &Rules,
    (budget, rigged_bridges): (&mut Budget, &mut RiggedBridges),
    stages: &mut StageClock,
    progress: &mut dyn FnMut(&str),
) -> Outcome<SurfaceRig> {
    progress("surface");
    let built = surfaces::working_surface(loaded, kind, options);
    stages.lap("surface");
    let WorkingSurface {
        mesh: mut surface,
        bridges,
        mut note,
        apart,
    } = match built {
        Ok(built) => built,
        Err(Error::EmptySolid) => return Outcome::Empty,
        Err(e) => return Outcome::Failed(e),
    };
    if let Some(refusal) = apart {
        return Outcome::Apart(refusal);
    }
    let bridged = matches!(
        kind,
        SurfaceKind::Bridged { .. } | SurfaceKind::BridgedTree { .. }
    );
    let key = bridged.then(|| bridge_key(&bridges));
    if let Some(key) = &key {
        if let Some((_, same)) = rigged_bridges.iter().find(|(b, _)| b == key) {
            return Outcome::Same(*same);
        }
    }
    // Cutting a surface's loops and rigging it cut open cost about two
    // surfaces' work; a surface only worth trying cut open is weighed so
    // before its loops are counted.
    let vertices = surface.positions.len();
    let (fits, needs) = if kind.cut_only() {
        (budget.allows(2 * vertices), 2 * vertices)
    } else {
        (budget.take(vertices), vertices)
    };
    if !fits {
        return Outcome::OverBudget { vertices: needs };
    }
    if let Some(key) = key {
        rigged_bridges.push((key, kind));
    }
    let loops_counted = kind.cut_only().then(|| loops_through(&surface, &bridges));
    if loops_counted == Some(0) {
        return Outcome::Skipped("no loop to cut");
    }
    progress("geodesic");
    // A large proxy whose coarse copy shows no figure is not rigged whole.
    let coarse = coarse_refusal(&surface, kind, options, rules);
    stages.lap("geodesic");
    let geodesic = Geodesic::with_bridges(&surface, &bridges);
    // A bridged surface is the input's mesh with bridges: its sheets' edges
    // are found once for all of them.
    let input_edges;
    let open_edges: &[bool] = if bridged {
        loaded
            .sheet_edges
            .get_or_init(|| surfaces::sheet_edges(&loaded.mesh))
    } else if kind.has_input_borders() {
        input_edges = surfaces::sheet_edges(&surface);
        &input_edges
    } else {
        &[]
    };
    let small_pieces: &[skeleton::face::Piece] = if rules.reads_face {
        loaded
            .small_pieces
            .get_or_init(|| skeleton::face::small_pieces(&loaded.mesh, &loaded.component))
    } else {
        &[]
    };
    let result = if kind.cut_only() {
        Err(Error::NotHuman(Refusal::NoLoopCut))
    } else if let Some(refusal) = coarse {
        Err(Error::NotHuman(refusal))
    } else {
        rig_figure(
            &Shape {
                mesh: &surface,
                geodesic: &geodesic,
                bridges: &bridges,
                cuts: None,
                open_edges,
                small_pieces,
            },
            options,
            rules,
            &mut |stage| stages.lap(stage),
            &mut *progress,
        )
    };
    // A figure of an odd shape (marked ends only) counts as its refusal in
    // the search, and is kept aside in case no surface does better.
    let (mut result, whole_odd) = set_aside_odd(result);
    let mut odd = whole_odd.map(|f| surface_rig(f, surface.clone(), note.clone()));
    // A hand resting on the body closes a loop through it: cut the loop
    // open where the head's paths round it meet, and look again. The search
    // sees it as a figure short of a limb; marked ends trace one anyway,
    // through the hip, and it comes out implausible.
    let worth_cutting = match &result {
        Err(Error::NotHuman(_)) => true,
        Ok(figure) => rules.roles_marked() && figure.cost >= PLAUSIBLE,
        Err(_) => false,
    };
    let loops = if worth_cutting {
        loops_counted.unwrap_or_else(|| loops_through(&surface, &bridges))
    } else {
        0
    };
    if loops > 0 && budget.take(2 * vertices) {
        let cut = cut_at_contacts(&surface, &geodesic);
        stages.lap("surface");
        if let Some(cut) = cut {
            let cut_geodesic = Geodesic::new(&cut.mesh);
            let again = rig_figure(
                &Shape {
                    mesh: &cut.mesh,
                    geodesic: &cut_geodesic,
                    bridges: &[],
                    cuts: Some(&cut.cuts),
                    open_edges: &[],
                    small_pieces,
                },
                options,
                rules,
                &mut |stage| stages.lap(stage),
                &mut |_| {},
            );
            let (again, cut_odd) = set_aside_odd(again);
            if let Some(figure) = cut_odd {
                if odd.as_ref().is_none_or(|o| figure.cost < o.cost) {
                    let cut_note = format!("{note}{}", cut.note);
                    odd = Some(surface_rig(figure, cut.mesh.clone(), cut_note));
                }
            }
            let better = match (&again, &result) {
                (Ok(cut_open), Ok(whole)) => cut_open.cost < whole.cost,
                (Ok(_), Err(_)) => true,
                (Err(_), _) => false,
            };
            if better {
                surface = cut.mesh;
                note.push_str(&cut.note);
                result = again;
            }
        }
    }
    // How far out of proportion, how implausible, and how tied a figure is.
    let judged = |rig: &SurfaceRig| {
        let off = skeleton::disproportion(&rig.assembled.joints);
        (off, rig.cost, rig.role_share)
    };
    match result.map(|figure| surface_rig(figure, surface, note)) {
        Ok(rig) => {
            let (off, cost, share) = judged(&rig);
            Outcome::Rigged {
                rig,
                off,
                cost,
                share,
            }
        }
        Err(Error::NotHuman(refusal)) => match odd {
            Some(rig) => {
                let (off, cost, share) = judged(&rig);
                Outcome::OddShape {
                    rig,
                    off,
                    cost,
                    share,
                    refusal,
                    loops,
                }
            }
            None => Outcome::Refused { refusal, loops },
        },
        Err(e) => Outcome::Failed(e),
    }
}

/// A figure of an odd shape (see [`Figure::odd`]) as the refusal the search
/// sees, and the figure set aside; any other result as it is.
fn set_aside_odd(result: Result<Figure, Error>) -> (Result<Figure, Error>, Option<Figure>) {
    match result {
        Ok(figure) => match figure.odd.clone() {
            Some(why) => (Err(Error::NotHuman(why)), Some(figure)),
            None => (Ok(figure), None),
        },
        Err(e) => (Err(e), None),
    }
}

/// A figure with the surface it was found on.
fn surface_rig(figure: Figure, surface: TriMesh, note: String) -> SurfaceRig {
    SurfaceRig {
        surface,
        note,
        traced: figure.traced,
        torso: figure.torso,
        assembled: figure.assembled,
        assessment: figure.assessment,
        role_share: figure.share,
        cost: figure.cost,
        odd: figure.odd,
    }
}

/// A proxy of more than twice this many vertices is first looked at
/// clustered to about this many. A chibi's proxies have 36-126k vertices
/// whatever its own count (the robot's 1820), and rigging one whole costs
/// 0.3-1.4 s; where even the coarse copy shows no figure, the whole one is
/// not rigged. Measured 2026-12-21 (2-core machine): the bench's poses
/// refused or doubtful took 1511 ms (median) and 28 of 33 over a second,
/// and take 733 ms, 6 over a second; no skeleton of the bench moved, nor of
/// the marked bench. Of the 100 varied mannequins one moved, wrong before
/// (a cartoon kneeling, 37 % off, now refused). At 15k vertices nothing
/// moved either, and it saved less. Looking coarsely at the whole skeleton,
/// not only at the roles, saved a little more but refused a varied chibi
/// rigged right (3.4 %): not kept.
const SCREEN_VERTICES: usize = 10_000;

/// Why a large proxy shows no human, as a coarse copy of it shows (see
/// [`SCREEN_VERTICES`]); `None` when the copy shows one, or the surface is
/// not a proxy, or not large, or the roles are not searched for (marked
/// ends, and the paper's rule, are rigged whole).
fn coarse_refusal(
    surface: &TriMesh,
    kind: SurfaceKind,
    options: &Options,
    rules: &Rules,
) -> Option<Refusal> {
    let proxy = matches!(kind, SurfaceKind::Proxy { .. } | SurfaceKind::OpenedProxy);
    let vertices = surface.positions.len();
    let searched = matches!(rules.roles, RoleRule::Search { .. });
    if !proxy || !searched || vertices <= 2 * SCREEN_VERTICES {
        return None;
    }
    // Clustering keeps about one vertex per cell: cells this much wider
    // than the proxy's edges leave about SCREEN_VERTICES.
    let grow = (vertices as f32 / SCREEN_VERTICES as f32).sqrt();
    let cell = surface.mean_edge_length() * grow;
    let coarse = mesh::cluster_vertices(surface, cell, surface.principal_frame());
    let geodesic = Geodesic::new(&coarse);
    match features::find_roles(&geodesic, options.solver, &rules.roles, &[]) {
        Err(Error::NotHuman(refusal)) => Some(refusal),
        _ => None,
    }
}

/// A skeleton assembled for one assignment of roles, and how plausible it is.
struct Figure {
    traced: Traced,
    torso: Centreline,
    assembled: skeleton::Assembled,
    assessment: Assessment,
    /// The one score every assignment is compared by: the roles' charges
    /// (see [`crate::roles::score`]) plus the skeleton's own doubts (see
    /// [`confidence::Assessment::cost`]); 0 for a body that shows nothing a
    /// body would not.
    cost: f32,
    /// This figure's share of the plausibility, 2^-cost, summed over every
    /// assignment assembled on the surface: near 1 when no rival comes
    /// close, 1/2 when one ties.
    share: f32,
    /// Why the search would refuse this figure for its shape: two arms or
    /// two legs of unlike length, a trunk far too short for its legs. Only
    /// for ends a person marked, which are not misnamed: the figure is kept
    /// aside in case no surface shows one of a plausible shape, and rigged
    /// doubted rather than refused after the person marked it.
    odd: Option<Refusal>,
}

/// The trunk's centreline and the named joints, on a surface where the
/// extremities and limbs were found.
fn rig_on(
    shape: &Shape,
    traced: &Traced,
    rules: &Rules,
) -> Result<(Centreline, skeleton::Assembled), Error> {
    let surface = shape.mesh;
    let Traced {
        fields,
        limbs,
        step,
        ..
    } = traced;
    let torso_triangles: Vec<usize> = (0..surface.triangles.len())
        .filter(|&t| {
            surface.triangles[t]
                .iter()
                .all(|&v| !limbs.iter().any(|l| l.region[v as usize]))
        })
        .collect();
    let torso = centreline::trace_torso(
        surface,
        &fields.from_head,
        &torso_triangles,
        *step,
        fields.leg_separation,
        0.03 * fields.body_length,
    );
    let assembled = skeleton::assemble(&skeleton::BodyParts {
        positions: &surface.positions,
        head_top: surface.positions[fields.extremities.head as usize],
        from_head: &fields.from_head,
        limbs,
        torso: &torso,
        body_length: fields.body_length,
        leg_separation: fields.leg_separation,
        arm_separation: fields.arm_separation,
        elbows_by_proportion: rules.elbows_by_proportion,
        small_pieces: shape.small_pieces,
    })?;
    Ok((torso, assembled))
}

/// The figure on one surface: every assignment of roles worth assembling
/// (see [`features::find_roles`]) traced and assembled, and the most
/// plausible kept. An assignment whose limbs cannot be traced, or whose
/// skeleton no human could have, drops out; when all do, the cheapest one's
/// refusal is the surface's. `lap` is told each stage as it ends
/// ("geodesic", then "isolines" and "joints" for each assignment),
/// `progress` each as it starts, once.
fn rig_figure(
    shape: &Shape,
    options: &Options,
    rules: &Rules,
    lap: &mut dyn FnMut(&str),
    progress: &mut dyn FnMut(&str),
) -> Result<Figure, Error> {
    let found = features::find_roles(
        shape.geodesic,
        options.solver,
        &rules.roles,
        shape.open_edges,
    );
    lap("geodesic");
    let found = found?;
    let mut figures: Vec<Figure> = Vec::new();
    let mut first_refusal: Option<Error> = None;
    for (i, choice) in found.choices.iter().enumerate() {
        // Progress is told once per surface, in stage order: the rival
        // readings after the first go through the same stages again, timed
        // but not reported.
        let first = i == 0;
        if first {
            progress("isolines");
        }
        let fields = features::fields_for(shape.geodesic, &found, choice);
        let traced = trace(shape, fields, options, rules);
        lap("isolines");
        if first {
            progress("joints");
        }
        let figure = traced.and_then(|traced| assemble_figure(shape, traced, rules));
        lap("joints");
        match figure {
            Ok(figure) => figures.push(figure),
            Err(e) => {
                first_refusal.get_or_insert(e);
            }
        }
    }
    let Some(at) = (0..figures.len()).min_by(|&a, &b| figures[a].cost.total_cmp(&figures[b].cost))
    else {
        return Err(first_refusal.unwrap_or(Error::NotHuman(Refusal::MoreThanFive)));
    };
    let mut best = figures.swap_remove(at);
    // The rivals are the readings whose ends lie elsewhere; one that names
    // another tip of the same head (a second crown of hair) is the same.
    let plausibility = |f: &Figure| 2f32.powf(-f.cost);
    let length = best.traced.fields.body_length;
    let rivals: f32 = figures
        .iter()
        .filter(|f| !same_ends(&f.assembled.joints, &best.assembled.joints, length))
        .map(plausibility)
        .sum();
    let own = plausibility(&best);
    // Every figure infinitely implausible (joints that are not numbers): no
    // share to tell, and the confidence is 0 anyway.
    if own + rivals > 0.0 {
        best.share = own / (own + rivals);
    }
    Ok(best)
}

/// Two skeletons' ends (head top, hand tips, toe tips, either side for
/// either) within [`SAME_END`] of the body's `length` of each other.
fn same_ends(a: &[glam::Vec3; 22], b: &[glam::Vec3; 22], length: f32) -> bool {
    let at = |name: &str| skeleton::joint_index(name).unwrap_or(0);
    let near = |x: glam::Vec3, y: glam::Vec3| x.distance(y) <= SAME_END * length;
    let pair = |l: &str, r: &str| {
        let (al, ar, bl, br) = (a[at(l)], a[at(r)], b[at(l)], b[at(r)]);
        (near(al, bl) && near(ar, br)) || (near(al, br) && near(ar, bl))
    };
    near(a[at("head_top")], b[at("head_top")])
        && pair("hand_tip_l", "hand_tip_r")
        && pair("toe_tip_l", "toe_tip_r")
}

/// See [`same_ends`]: ends this share of the body's length apart are one end.
const SAME_END: f32 = 0.1;

/// The skeleton of one assignment of roles and its score. A skeleton no
/// human could have is refused like a surface that shows no human (for
/// marked ends, kept aside: see [`Figure::odd`]).
fn assemble_figure(shape: &Shape, traced: Traced, rules: &Rules) -> Result<Figure, Error> {
    let (torso, assembled) = rig_on(shape, &traced, rules)?;
    let odd = traced
        .odd
        .clone()
        .or_else(|| skeleton::implausible(&assembled.joints));
    refuse_odd(&odd, rules)?;
    let assessment = confidence::assess(&Evidence::of(&assembled, &traced.limbs));
    let cost = traced.fields.role_cost + assessment.cost();
    Ok(Figure {
        traced,
        torso,
        assembled,
        assessment,
        cost,
        share: 1.0,
        odd,
    })
}

/// A figure of an odd shape (see [`Figure::odd`]) refused, unless a person
/// marked its ends.
fn refuse_odd(odd: &Option<Refusal>, rules: &Rules) -> Result<(), Error> {
    match odd {
        Some(why) if !rules.roles_marked() => Err(Error::NotHuman(why.clone())),
        _ => Ok(()),
    }
}

/// A working surface as the figure is looked for on it.
struct Shape<'a> {
    mesh: &'a TriMesh,
    geodesic: &'a Geodesic,
    bridges: &'a [(u32, u32)],
    /// The vertices where the surface was cut open, where a hand or foot
    /// rests on the body.
    cuts: Option<&'a [bool]>,
    /// The vertices on the edges of the input's own open sheets, where no
    /// end of a body lies (see [`surfaces::sheet_edges`] and
    /// [`features::find_roles`]); empty on a proxy or a surface cut open,
    /// whose borders are its own.
    open_edges: &'a [bool],
    /// The input's small pieces (see [`skeleton::face`]): the same on every
    /// surface made of it; none where the rules do not read the face.
    small_pieces: &'a [skeleton::face::Piece],
}

/// The four limbs of one assignment of roles.
fn trace(
    shape: &Shape,
    mut fields: FeatureFields,
    options: &Options,
    rules: &Rules,
) -> Result<Traced, Error> {
    let Shape {
        mesh: surface,
        geodesic,
        bridges,
        cuts,
        ..
    } = *shape;
    let step = options.step(fields.body_length);
    let one_piece = bridges.is_empty();
    let (mut limbs, crotch) =
        limbs::trace_limbs(surface, geodesic, &fields, one_piece, step, rules)?;
    // Two arms or legs of unlike length mean misnamed ends, and another
    // surface may do better; ends a person marked are not misnamed, and
    // their figure is kept aside (see `Figure::odd`).
    let odd = limbs::unlike(&limbs).map(Refusal::LimbsDiffer);
    refuse_odd(&odd, rules)?;
    if let Some(cuts) = cuts {
        end_cut_limbs(surface, &fields, &mut limbs, cuts, rules);
    }
    // Legs pressed together part lower than they join the trunk; from here on
    // the trunk ends where they join it.
    fields.leg_separation = crotch;
    Ok(Traced {
        fields,
        limbs,
        step,
        odd,
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{self, Pose, PoseName};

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
        let arrays = Input::Arrays {
            positions: &positions,
            indices: &indices,
        };
        let result = crate::extract_with(arrays, &Options::default(), &clock, &mut |s| {
            seen.push(s.to_string())
        })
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
                crate::extract(Input::Obj(b"v 0 0 0\n"), &options),
                Err(Error::BadOption(_))
            ));
        }
    }

    /// A ball of more than twice [`SCREEN_VERTICES`] shows no figure even
    /// coarsely, so a proxy of it is refused without being rigged whole; as
    /// the input's own surface it is not screened.
    #[test]
    fn a_large_proxy_that_shows_no_figure_coarsely_is_refused_so() {
        let ball = crate::geodesic::tests::icosphere(6);
        assert!(ball.positions.len() > 2 * SCREEN_VERTICES);
        let rules = Rules::of(&Options::default(), glam::DVec3::ZERO);
        let proxy = SurfaceKind::Proxy {
            closes_gaps: false,
            fine: false,
        };
        assert!(coarse_refusal(&ball, proxy, &Options::default(), &rules).is_some());
        let input = SurfaceKind::Bridged { wider: 0 };
        assert!(coarse_refusal(&ball, input, &Options::default(), &rules).is_none());
    }

    /// A figure's proxy of more than twice [`SCREEN_VERTICES`] shows its
    /// five ends coarsely too, and is rigged whole.
    #[test]
    fn a_large_proxy_of_a_figure_passes_the_coarse_look() {
        let m = mannequin::build(&Pose::named(PoseName::A), 0.006);
        assert!(m.mesh.positions.len() > 2 * SCREEN_VERTICES);
        let rules = Rules::of(&Options::default(), glam::DVec3::ZERO);
        let proxy = SurfaceKind::Proxy {
            closes_gaps: false,
            fine: true,
        };
        let refusal = coarse_refusal(&m.mesh, proxy, &Options::default(), &rules);
        assert!(refusal.is_none(), "{refusal:?}");
    }
}
