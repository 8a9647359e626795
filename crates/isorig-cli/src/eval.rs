//! `isorig eval`: run every pose of a bench folder through each method, score it
//! by the protocol ([`crate::score`]) and report it as text tables or one JSON
//! object.
//!
//! A bench folder holds one folder per model; each pose is `POSE.obj` with
//! `POSE.json` beside it (`height`, `has_ground_truth`, `canonical`, `vertices`).

use crate::args::{method_name, solver_name, EvalArgs};
use crate::files;
use crate::score::{self, Joints, PoseScore, RankingRow, Stats, GROUPS, TABLE1_JOINTS};
use crate::table::{num, Table};
use crate::Failure;
use glam::DVec3;
use isorig_core::options::{GivenEnds, Method, Options};
use isorig_core::skeleton::{confidence::DOUBTFUL, JOINT_NAMES};
use isorig_core::Input;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const DEFAULT_DIR: &str = "../shared/bench";

// ---------------------------------------------------------------- inputs

#[derive(Deserialize)]
struct PoseJson {
    height: Option<f64>,
    #[serde(default)]
    has_ground_truth: bool,
    canonical: Option<BTreeMap<String, CanonicalJoint>>,
    vertices: Option<usize>,
}

#[derive(Deserialize)]
struct CanonicalJoint {
    pos: Option<[f64; 3]>,
}

/// Ground truth of a pose: the model's rest height and the canonical joints.
struct Truth {
    height: f64,
    joints: Joints,
}

/// One pose to run.
struct Case {
    model: String,
    pose: String,
    obj: PathBuf,
    /// From the JSON, else counted from the OBJ once it is read.
    vertices: Option<usize>,
    truth: Option<Truth>,
    /// The pose's JSON could not be used: the pose is listed, not run.
    setup_error: Option<String>,
}

fn read_truth(json_path: &Path) -> Result<(Option<usize>, Option<Truth>), String> {
    let text = fs::read_to_string(json_path)
        .map_err(|e| format!("cannot read {}: {e}", json_path.display()))?;
    let j: PoseJson = serde_json::from_str(&text)
        .map_err(|e| format!("{} is not a pose description: {e}", json_path.display()))?;
    let canonical = match (j.has_ground_truth, j.canonical) {
        (true, Some(c)) if !c.is_empty() => c,
        _ => return Ok((j.vertices, None)),
    };
    let height = match j.height {
        Some(h) if h.is_finite() && h > 0.0 => h,
        _ => {
            return Err(format!(
                "{}: ground truth without a positive 'height'",
                json_path.display()
            ))
        }
    };
    let joints = canonical
        .into_iter()
        .filter_map(|(name, cj)| cj.pos.map(|p| (name, p)))
        .collect();
    Ok((j.vertices, Some(Truth { height, joints })))
}

/// Pose files of one model folder: `*.obj` with a `.json` beside, sorted by name.
fn poses_in(dir: &Path) -> Vec<(String, PathBuf)> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut poses: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj"))
                && p.with_extension("json").is_file()
        })
        .filter_map(|p| {
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            Some((stem, p))
        })
        .collect();
    poses.sort();
    poses
}

fn dir_name(p: &Path) -> String {
    p.canonicalize()
        .ok()
        .and_then(|c| c.file_name().map(|n| n.to_string_lossy().into_owned()))
        .or_else(|| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "model".into())
}

/// Every pose under `dir` (its model folders, or `dir` itself if it holds poses).
fn find_cases(dir: &Path, model: Option<&str>) -> Result<Vec<Case>, String> {
    let entries = fs::read_dir(dir).map_err(|e| format!("cannot list the folder: {e}"))?;
    let mut models: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .filter_map(|p| {
            let name = p.file_name()?.to_string_lossy().into_owned();
            (!name.starts_with('.')).then_some((name, p))
        })
        .collect();
    models.sort();
    if !poses_in(dir).is_empty() {
        models.insert(0, (dir_name(dir), dir.to_path_buf()));
    }
    let mut cases = Vec::new();
    for (name, path) in models {
        if model.is_some_and(|m| m != name) {
            continue;
        }
        for (pose, obj) in poses_in(&path) {
            let (vertices, truth, setup_error) = match read_truth(&obj.with_extension("json")) {
                Ok((v, t)) => (v, t, None),
                Err(e) => (None, None, Some(e)),
            };
            cases.push(Case {
                model: name.clone(),
                pose,
                obj,
                vertices,
                truth,
                setup_error,
            });
        }
    }
    Ok(cases)
}

// ---------------------------------------------------------------- runs

/// One method on one pose.
struct Run {
    case: usize,
    method: Method,
    outcome: Result<Prediction, String>,
    /// How long the run took, whether it rigged the pose or refused it
    /// (a refusal's cost counts as much as a skeleton's); none when the file
    /// could not be read.
    wall_ms: Option<f64>,
    /// Present when the pose has ground truth (also for a failed run: all misses).
    score: Option<PoseScore>,
}

struct Prediction {
    joints: Joints,
    complete: bool,
    pipeline_ms: Option<f64>,
    warnings: Vec<String>,
    /// The skeleton's confidence in itself, and in each joint.
    confidence: f64,
    joint_confidence: BTreeMap<String, f64>,
}

fn count_vertex_lines(bytes: &[u8]) -> usize {
    bytes
        .split(|&b| b == b'\n')
        .filter(|l| {
            let l = l.trim_ascii_start();
            l.starts_with(b"v ") || l.starts_with(b"v\t")
        })
        .count()
}

/// The skeleton of one pose, or why there is none, and how long either
/// took (in milliseconds, not counting writing the copy).
fn extract_one(
    bytes: &[u8],
    options: &Options,
    out_file: Option<&Path>,
) -> (Result<Prediction, String>, f64) {
    let start = Instant::now();
    let extraction = files::catch_panic(|| isorig_core::extract(Input::Obj(bytes), options))
        .and_then(|e| e.map_err(|e| e.to_string()));
    let wall_ms = start.elapsed().as_secs_f64() * 1000.0;
    (extraction.map(|e| predict(e, out_file)), wall_ms)
}

fn predict(extraction: isorig_core::Extraction, out_file: Option<&Path>) -> Prediction {
    let skeleton = extraction.skeleton;
    if let Some(path) = out_file {
        let mut json = skeleton.to_json();
        json.push('\n');
        // The run still counts if the copy cannot be written: say so and go on.
        if let Err(e) = files::write_file(path, json.as_bytes()) {
            eprintln!("isorig: eval: {e}");
        }
    }
    let joints: Joints = skeleton
        .joints
        .iter()
        .map(|j| (j.name.to_string(), j.position.map(f64::from)))
        .collect();
    Prediction {
        complete: score::is_complete(&joints, &JOINT_NAMES),
        joints,
        pipeline_ms: skeleton.timings_ms.get("total").copied(),
        confidence: skeleton.confidence.skeleton.into(),
        joint_confidence: JOINT_NAMES
            .iter()
            .zip(skeleton.confidence.joints)
            .map(|(n, c)| (n.to_string(), c.into()))
            .collect(),
        warnings: skeleton.warnings,
    }
}

/// The head top, hand tips and toe tips of a pose's ground truth, as marks.
fn true_ends(joints: &score::Joints) -> Option<GivenEnds> {
    let at = |name: &str| joints.get(name).map(|p| DVec3::from_array(*p));
    Some(GivenEnds {
        head: at("head_top")?,
        hands: [at("hand_tip_l")?, at("hand_tip_r")?],
        feet: [at("toe_tip_l")?, at("toe_tip_r")?],
    })
}

fn out_file(out_dir: Option<&Path>, method: Method, case: &Case) -> Option<PathBuf> {
    out_dir.map(|d| {
        d.join(method_name(method))
            .join(format!("{}__{}.skeleton.json", case.model, case.pose))
    })
}

// ---------------------------------------------------------------- report

#[derive(Serialize)]
struct OptionsJson {
    geodesic: &'static str,
    levels: usize,
    window: usize,
    angle_threshold_deg: f32,
    /// The ends were marked from the ground truth (`--ends-from-truth`).
    ends_from_truth: bool,
}

#[derive(Serialize)]
struct JointRow {
    joint: String,
    group: &'static str,
    #[serde(flatten)]
    stats: Stats,
}

#[derive(Serialize)]
struct GroupRow {
    group: String,
    #[serde(flatten)]
    stats: Stats,
}

#[derive(Serialize)]
struct Table1Row {
    joint: &'static str,
    /// Our mean over l and r, % of height.
    ours: Option<f64>,
    /// The published mean, layers (≈ % of height), where the paper has one.
    reference: Option<f64>,
}

#[derive(Serialize)]
struct MethodSummary {
    method: &'static str,
    joints: Vec<JointRow>,
    groups: Vec<GroupRow>,
    table1_source: Option<&'static str>,
    table1: Vec<Table1Row>,
}

#[derive(Serialize)]
struct ModelRow {
    method: &'static str,
    model: String,
    vertices: Option<usize>,
    poses: usize,
    failed: usize,
    limb: Stats,
    all: Stats,
    median_ms: Option<f64>,
    median_pipeline_ms: Option<f64>,
    /// The median time of the poses that failed (a refusal costs time too).
    median_failed_ms: Option<f64>,
}

#[derive(Serialize)]
struct PoseRow {
    method: &'static str,
    model: String,
    pose: String,
    vertices: Option<usize>,
    has_ground_truth: bool,
    ok: bool,
    error: Option<String>,
    complete: bool,
    ms: Option<f64>,
    pipeline_ms: Option<f64>,
    /// What the skeleton said of itself (a joint placed by proportion, limbs of unlike length).
    warnings: Vec<String>,
    /// The skeleton's confidence, and each joint's.
    confidence: Option<f64>,
    joint_confidence: Option<BTreeMap<String, f64>>,
    /// Per truth joint: % of height, null for a miss.
    errors: Option<PoseScore>,
}

#[derive(Serialize)]
struct FailureRow {
    method: &'static str,
    model: String,
    pose: String,
    error: String,
}

#[derive(Serialize)]
struct WorstRow {
    method: &'static str,
    pose: String,
    joint: String,
    error: f64,
}

#[derive(Serialize)]
struct Report {
    dir: String,
    methods: Vec<&'static str>,
    options: OptionsJson,
    models: usize,
    poses: usize,
    poses_with_ground_truth: usize,
    total_seconds: f64,
    summary: Vec<MethodSummary>,
    per_model: Vec<ModelRow>,
    /// How well confidence ranks errors, per model and over all.
    confidence: Vec<RankingRow>,
    poses_detail: Vec<PoseRow>,
    failures: Vec<FailureRow>,
    worst: Vec<WorstRow>,
}

fn joint_order(cases: &[Case]) -> Vec<(String, &'static str)> {
    let mut order: Vec<(String, &'static str)> = GROUPS
        .iter()
        .flat_map(|(g, joints)| joints.iter().map(move |j| (j.to_string(), *g)))
        .collect();
    let mut others: Vec<String> = cases
        .iter()
        .filter_map(|c| c.truth.as_ref())
        .flat_map(|t| t.joints.keys())
        .filter(|j| score::group_of(j) == "other")
        .cloned()
        .collect();
    others.sort();
    others.dedup();
    order.extend(others.into_iter().map(|j| (j, "other")));
    order
}

fn summarise(method: Method, runs: &[&Run], order: &[(String, &'static str)]) -> MethodSummary {
    let scores: Vec<&PoseScore> = runs.iter().filter_map(|r| r.score.as_ref()).collect();
    let joints = order
        .iter()
        .map(|(j, g)| JointRow {
            joint: j.clone(),
            group: g,
            stats: score::stats(scores.iter().filter_map(|s| s.get(j).copied())),
        })
        .collect();
    let other: Vec<&str> = order
        .iter()
        .filter(|(_, g)| *g == "other")
        .map(|(j, _)| j.as_str())
        .collect();
    let all: Vec<&str> = order.iter().map(|(j, _)| j.as_str()).collect();
    let mut groups: Vec<GroupRow> = GROUPS
        .iter()
        .map(|(g, names)| GroupRow {
            group: g.to_string(),
            stats: score::stats(score::pooled(&scores, names)),
        })
        .collect();
    if !other.is_empty() {
        groups.push(GroupRow {
            group: "other".into(),
            stats: score::stats(score::pooled(&scores, &other)),
        });
    }
    groups.push(GroupRow {
        group: "all joints".into(),
        stats: score::stats(score::pooled(&scores, &all)),
    });
    let reference = score::table1_reference(method_name(method));
    // Our figures for every method; the published ones where the paper has them.
    let table1 = TABLE1_JOINTS
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let names = [format!("{j}_l"), format!("{j}_r")];
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            Table1Row {
                joint: j,
                ours: score::stats(score::pooled(&scores, &names)).mean,
                reference: reference.map(|(_, figures)| figures[i]),
            }
        })
        .collect();
    MethodSummary {
        method: method_name(method),
        joints,
        groups,
        table1_source: reference.map(|(s, _)| s),
        table1,
    }
}

fn model_rows(
    method: Method,
    runs: &[&Run],
    cases: &[Case],
    vertices: &[Option<usize>],
) -> Vec<ModelRow> {
    let mut names: Vec<&str> = Vec::new();
    for c in cases.iter().filter(|c| c.truth.is_some()) {
        if !names.contains(&c.model.as_str()) {
            names.push(&c.model);
        }
    }
    let limb = GROUPS[0].1;
    names
        .into_iter()
        .map(|model| {
            let mine: Vec<&&Run> = runs
                .iter()
                .filter(|r| cases[r.case].model == model && r.score.is_some())
                .collect();
            let scores: Vec<&PoseScore> = mine.iter().filter_map(|r| r.score.as_ref()).collect();
            let all_names: Vec<&str> = scores
                .iter()
                .flat_map(|s| s.keys().map(String::as_str))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            // The runs' times, of those that rigged or of those that failed.
            let wall_ms = |rigged: bool| -> Vec<f64> {
                mine.iter()
                    .filter(|r| r.outcome.is_ok() == rigged)
                    .filter_map(|r| r.wall_ms)
                    .collect()
            };
            let pipeline_ms: Vec<f64> = mine
                .iter()
                .filter_map(|r| r.outcome.as_ref().ok().and_then(|p| p.pipeline_ms))
                .collect();
            ModelRow {
                method: method_name(method),
                model: model.to_string(),
                vertices: mine.first().and_then(|r| vertices[r.case]),
                poses: mine.len(),
                failed: mine.iter().filter(|r| r.outcome.is_err()).count(),
                limb: score::stats(score::pooled(&scores, limb)),
                all: score::stats(score::pooled(&scores, &all_names)),
                median_ms: score::median(&wall_ms(true)),
                median_pipeline_ms: score::median(&pipeline_ms),
                median_failed_ms: score::median(&wall_ms(false)),
            }
        })
        .collect()
}

/// Each pose that came out and has ground truth, with the confidence its
/// skeleton gave itself, for [`score::ranking_rows`].
fn rated_poses<'a>(runs: &[&'a Run], cases: &'a [Case]) -> Vec<score::RatedPose<'a>> {
    runs.iter()
        .filter_map(|r| {
            let p = r.outcome.as_ref().ok()?;
            Some(score::RatedPose {
                model: &cases[r.case].model,
                score: r.score.as_ref()?,
                confidence: p.confidence,
                joints: &p.joint_confidence,
                warned: !p.warnings.is_empty(),
            })
        })
        .collect()
}

// ---------------------------------------------------------------- text

fn stats_cells(s: &Stats) -> Vec<String> {
    vec![
        num(s.mean, 2),
        num(s.std, 2),
        num(s.max, 2),
        s.misses.to_string(),
    ]
}

fn method_spans(summaries: &[MethodSummary], width: usize) -> Vec<(String, usize)> {
    summaries
        .iter()
        .map(|s| (s.method.to_string(), width))
        .collect()
}

fn render_text(r: &Report, cases: &[Case]) -> String {
    let mut out = String::new();
    let o = &r.options;
    out.push_str(&format!(
        "isorig eval: {}: {} models, {} poses ({} with ground truth); geodesic {}, {} levels, window {}, angle threshold {} deg; {:.1} s\n\n",
        r.dir, r.models, r.poses, r.poses_with_ground_truth, o.geodesic, o.levels, o.window,
        o.angle_threshold_deg, r.total_seconds
    ));
    if o.ends_from_truth {
        out.push_str("Ends marked from the ground truth (--ends-from-truth): the head, hands and feet are given, not found; these figures score the joints' placement alone.\n\n");
    }

    // (1) per joint, per method.
    if r.poses_with_ground_truth > 0 {
        out.push_str("Error per joint, % of height (mean, std, max over scored poses; misses counted apart)\n");
        let mut t = Table::new(&["joint"]);
        for _ in &r.summary {
            t.header
                .extend(["mean", "std", "max", "miss"].map(String::from));
        }
        t.spans = method_spans(&r.summary, 4);
        let mut groups: Vec<&str> = GROUPS.iter().map(|(g, _)| *g).collect();
        if r.summary
            .first()
            .is_some_and(|s| s.groups.iter().any(|g| g.group == "other"))
        {
            groups.push("other");
        }
        for g in groups {
            t.title(format!("{g}:"));
            let first = match r.summary.first() {
                Some(s) => s,
                None => break,
            };
            for (i, row) in first
                .joints
                .iter()
                .enumerate()
                .filter(|(_, j)| j.group == g)
            {
                let mut cells = vec![format!("  {}", row.joint)];
                for s in &r.summary {
                    cells.extend(stats_cells(&s.joints[i].stats));
                }
                t.row(cells);
            }
            let mut cells = vec![format!("  = {g} mean")];
            for s in &r.summary {
                let stats = s
                    .groups
                    .iter()
                    .find(|x| x.group == g)
                    .map(|x| x.stats)
                    .unwrap_or_default();
                cells.extend(stats_cells(&stats));
            }
            t.row(cells);
        }
        let mut cells = vec!["all joints mean".to_string()];
        for s in &r.summary {
            let stats = s
                .groups
                .iter()
                .find(|x| x.group == "all joints")
                .map(|x| x.stats)
                .unwrap_or_default();
            cells.extend(stats_cells(&stats));
        }
        t.row(cells);
        out.push_str(&t.render());
        out.push('\n');

        // (2) the paper's Table 1 beside ours.
        out.push_str("Limb joints beside the published Table 1 (ours: mean 3-D error, % of height, l and r pooled;\n");
        out.push_str("published: mean layers along the centreline, 1 layer ~ 1 % of height, a looser measure)\n");
        let mut t = Table::new(&["joint"]);
        t.spans = r
            .summary
            .iter()
            .map(|s| {
                (
                    format!("{} / {}", s.method, s.table1_source.unwrap_or("-")),
                    2,
                )
            })
            .collect();
        for _ in &r.summary {
            t.header.extend(["ours", "published"].map(String::from));
        }
        for (i, j) in TABLE1_JOINTS.iter().enumerate() {
            let mut cells = vec![j.to_string()];
            for s in &r.summary {
                match s.table1.get(i) {
                    Some(row) => cells.extend([num(row.ours, 2), num(row.reference, 2)]),
                    None => cells.extend(["-".to_string(), "-".to_string()]),
                }
            }
            t.row(cells);
        }
        out.push_str(&t.render());
        out.push('\n');
    }

    // (3) per model, first method.
    let first = r.methods.first().copied().unwrap_or("-");
    let rows: Vec<&ModelRow> = r.per_model.iter().filter(|m| m.method == first).collect();
    if !rows.is_empty() {
        out.push_str(&format!(
            "Per model, method {first} (errors in % of height; misses over all joints)\n"
        ));
        let mut t = Table::new(&[
            "model",
            "vertices",
            "poses",
            "failed",
            "limb mean",
            "limb max",
            "all mean",
            "misses",
            "median ms",
            "pipeline ms",
            "failed ms",
        ]);
        for m in rows {
            t.row(vec![
                m.model.clone(),
                m.vertices
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "-".into()),
                m.poses.to_string(),
                m.failed.to_string(),
                num(m.limb.mean, 2),
                num(m.limb.max, 2),
                num(m.all.mean, 2),
                m.all.misses.to_string(),
                num(m.median_ms, 0),
                num(m.median_pipeline_ms, 0),
                num(m.median_failed_ms, 0),
            ]);
        }
        out.push_str(&t.render());
        out.push('\n');
    }

    // How well confidence ranks errors, first method.
    let rows: Vec<RankingRow> = r
        .confidence
        .iter()
        .filter(|c| c.method == first)
        .cloned()
        .collect();
    if !rows.is_empty() {
        out.push_str(&format!("Confidence against error, method {first}: "));
        out.push_str(&score::ranking_text(&rows));
        out.push('\n');
    }

    // (4) models without ground truth.
    let no_truth: Vec<&Case> = cases
        .iter()
        .filter(|c| c.truth.is_none() && c.setup_error.is_none())
        .collect();
    if !no_truth.is_empty() {
        out.push_str("Without ground truth: did a complete 22-joint skeleton come out?\n");
        let mut t = Table::new(&["model/pose", "vertices"]);
        t.spans = vec![(String::new(), 1)];
        for m in &r.methods {
            t.spans.push((m.to_string(), 2));
            t.header.extend(["complete", "ms"].map(String::from));
        }
        for c in no_truth {
            let mut cells = vec![format!("{}/{}", c.model, c.pose)];
            let vertices = r
                .poses_detail
                .iter()
                .find(|p| p.model == c.model && p.pose == c.pose)
                .and_then(|p| p.vertices);
            cells.push(
                vertices
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "-".into()),
            );
            for m in &r.methods {
                let row = r
                    .poses_detail
                    .iter()
                    .find(|p| p.method == *m && p.model == c.model && p.pose == c.pose);
                match row {
                    Some(p) if p.ok => {
                        cells.push(if p.complete {
                            "yes".into()
                        } else {
                            "no".into()
                        });
                        cells.push(num(p.ms, 0));
                    }
                    Some(_) => cells.extend(["FAILED".to_string(), "-".to_string()]),
                    None => cells.extend(["-".to_string(), "-".to_string()]),
                }
            }
            t.row(cells);
        }
        out.push_str(&t.render());
        out.push('\n');
    }

    // (5) failures (grouped by model and message) and the worst errors.
    if r.failures.is_empty() {
        out.push_str("Failures: none\n");
    } else {
        out.push_str(&format!(
            "Failures ({} runs; each listed in full by --json):\n",
            r.failures.len()
        ));
        for g in group_failures(&r.failures) {
            out.push_str(&format!("  {g}\n"));
        }
    }
    if !r.worst.is_empty() {
        out.push_str(&format!(
            "\nWorst {} errors, method {first} (% of height)\n",
            r.worst.len()
        ));
        let mut t = Table::new(&["pose", "joint", "error"]);
        t.text_columns = 2;
        for w in &r.worst {
            t.row(vec![w.pose.clone(), w.joint.clone(), num(Some(w.error), 2)]);
        }
        out.push_str(&t.render());
    }
    out
}

/// One line per (model, message): the poses (or their count) and the methods.
fn group_failures(failures: &[FailureRow]) -> Vec<String> {
    let mut groups: Vec<(&str, &str, Vec<&str>, Vec<&str>)> = Vec::new();
    for f in failures {
        let i = match groups.iter().position(|g| g.0 == f.model && g.1 == f.error) {
            Some(i) => i,
            None => {
                groups.push((&f.model, &f.error, Vec::new(), Vec::new()));
                groups.len() - 1
            }
        };
        let g = &mut groups[i];
        if !g.2.contains(&f.pose.as_str()) {
            g.2.push(&f.pose);
        }
        if !g.3.contains(&f.method) {
            g.3.push(f.method);
        }
    }
    groups
        .into_iter()
        .map(|(model, error, poses, methods)| {
            let poses = if poses.len() <= 3 {
                poses
                    .iter()
                    .map(|p| format!("{model}/{p}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            } else {
                format!("{model} ({} poses)", poses.len())
            };
            format!("{poses} [{}]: {error}", methods.join(", "))
        })
        .collect()
}

// ---------------------------------------------------------------- command

fn resolve_dir(a: &EvalArgs) -> Result<PathBuf, Failure> {
    match &a.dir {
        Some(d) => {
            if d.is_dir() {
                Ok(d.clone())
            } else {
                Err(Failure {
                    code: 1,
                    message: format!("{}: not a folder", d.display()),
                })
            }
        }
        None => {
            let d = PathBuf::from(DEFAULT_DIR);
            if d.is_dir() {
                Ok(d)
            } else {
                Err(Failure {
                    code: 2,
                    message: format!(
                        "eval: no bench folder at {DEFAULT_DIR}; give one: isorig eval DIR"
                    ),
                })
            }
        }
    }
}

pub fn run(a: &EvalArgs) -> Result<(), Failure> {
    let dir = resolve_dir(a)?;
    let label = dir.display().to_string();
    let fail = |why: String| Failure {
        code: 1,
        message: format!("{label}: {why}"),
    };
    let cases = find_cases(&dir, a.model.as_deref()).map_err(&fail)?;
    if cases.is_empty() {
        return Err(fail(match &a.model {
            Some(m) => format!(
                "no poses for a model named '{m}' (MODEL/POSE.obj with POSE.json beside it)"
            ),
            None => "no poses found (expected MODEL/POSE.obj with POSE.json beside it)".into(),
        }));
    }
    if let Some(out) = &a.out_dir {
        for m in &a.methods {
            let d = out.join(method_name(*m));
            fs::create_dir_all(&d).map_err(|e| Failure {
                code: 1,
                message: format!("{}: cannot create it: {e}", d.display()),
            })?;
        }
    }

    let started = Instant::now();
    let mut runs: Vec<Run> = Vec::new();
    let mut vertices: Vec<Option<usize>> = cases.iter().map(|c| c.vertices).collect();
    let mut failures: Vec<FailureRow> = Vec::new();
    for (ci, case) in cases.iter().enumerate() {
        let tag = format!("[{}/{}] {}/{}", ci + 1, cases.len(), case.model, case.pose);
        if let Some(e) = &case.setup_error {
            failures.push(FailureRow {
                method: "-",
                model: case.model.clone(),
                pose: case.pose.clone(),
                error: e.clone(),
            });
            if !a.quiet {
                eprintln!("isorig: eval: {tag}: skipped: {e}");
            }
            continue;
        }
        let bytes = files::read_input(&case.obj);
        if let Ok(b) = &bytes {
            if vertices[ci].is_none() {
                vertices[ci] = Some(count_vertex_lines(b));
            }
        }
        let mut progress = Vec::new();
        for &method in &a.methods {
            let options = Options {
                method,
                keep_debug: false,
                ends: if a.ends_from_truth {
                    case.truth.as_ref().and_then(|t| true_ends(&t.joints))
                } else {
                    a.options.ends
                },
                ..a.options.clone()
            };
            let (outcome, wall_ms) = match &bytes {
                Ok(b) => {
                    let (outcome, ms) = extract_one(
                        b,
                        &options,
                        out_file(a.out_dir.as_deref(), method, case).as_deref(),
                    );
                    (outcome, Some(ms))
                }
                Err(e) => (
                    Err(format!("cannot read {}: {e}", case.obj.display())),
                    None,
                ),
            };
            let took = wall_ms.map_or(String::new(), |ms| format!(" {ms:.0} ms"));
            progress.push(match &outcome {
                Ok(_) => format!("{}{took}", method_name(method)),
                Err(_) => format!("{} FAILED{took}", method_name(method)),
            });
            if let Err(e) = &outcome {
                failures.push(FailureRow {
                    method: method_name(method),
                    model: case.model.clone(),
                    pose: case.pose.clone(),
                    error: e.clone(),
                });
            }
            let score = case.truth.as_ref().map(|t| {
                score::score_pose(
                    outcome.as_ref().ok().map(|p| &p.joints),
                    &t.joints,
                    t.height,
                )
            });
            runs.push(Run {
                case: ci,
                method,
                outcome,
                wall_ms,
                score,
            });
        }
        if !a.quiet {
            eprintln!("isorig: eval: {tag}: {}", progress.join(", "));
        }
    }
    let total_seconds = started.elapsed().as_secs_f64();

    let order = joint_order(&cases);
    let mut summary = Vec::new();
    let mut per_model = Vec::new();
    let mut confidence = Vec::new();
    for &m in &a.methods {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.method == m).collect();
        summary.push(summarise(m, &mine, &order));
        per_model.extend(model_rows(m, &mine, &cases, &vertices));
        let poses = rated_poses(&mine, &cases);
        confidence.extend(score::ranking_rows(method_name(m), &poses, DOUBTFUL.into()));
    }
    let first = a.methods.first().copied().unwrap_or(Method::Paper);
    let labels: Vec<(String, &PoseScore)> = runs
        .iter()
        .filter(|r| r.method == first)
        .filter_map(|r| {
            let c = &cases[r.case];
            r.score
                .as_ref()
                .map(|s| (format!("{}/{}", c.model, c.pose), s))
        })
        .collect();
    let worst = score::worst(labels.iter().map(|(l, s)| (l.as_str(), *s)), 10)
        .into_iter()
        .map(|(pose, joint, error)| WorstRow {
            method: method_name(first),
            pose,
            joint,
            error,
        })
        .collect();
    let poses_detail = runs
        .iter()
        .map(|r| {
            let c = &cases[r.case];
            let ok = r.outcome.as_ref().ok();
            PoseRow {
                method: method_name(r.method),
                model: c.model.clone(),
                pose: c.pose.clone(),
                vertices: vertices[r.case],
                has_ground_truth: c.truth.is_some(),
                ok: ok.is_some(),
                error: r.outcome.as_ref().err().cloned(),
                complete: ok.is_some_and(|p| p.complete),
                ms: r.wall_ms,
                pipeline_ms: ok.and_then(|p| p.pipeline_ms),
                warnings: ok.map(|p| p.warnings.clone()).unwrap_or_default(),
                confidence: ok.map(|p| p.confidence),
                joint_confidence: ok.map(|p| p.joint_confidence.clone()),
                errors: r.score.clone(),
            }
        })
        .collect();
    let mut model_names: Vec<&str> = cases.iter().map(|c| c.model.as_str()).collect();
    model_names.dedup();
    let report = Report {
        dir: label.clone(),
        methods: a.methods.iter().map(|m| method_name(*m)).collect(),
        options: OptionsJson {
            geodesic: solver_name(a.options.solver),
            levels: a.options.levels,
            window: a.options.window,
            angle_threshold_deg: a.options.angle_threshold_deg,
            ends_from_truth: a.ends_from_truth,
        },
        models: model_names.len(),
        poses: cases.len(),
        poses_with_ground_truth: cases.iter().filter(|c| c.truth.is_some()).count(),
        total_seconds,
        summary,
        per_model,
        confidence,
        poses_detail,
        failures,
        worst,
    };
    if a.json {
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| fail(format!("cannot encode the report: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", render_text(&report, &cases));
    }
    Ok(())
}
