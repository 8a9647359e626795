//! A look at the bench, not a test: for each pose, on the first working
//! surface, what the candidate extremities are (the body part each lies on,
//! how far from that part's true tip), where the true tips rank among them,
//! what the paper's rule and the search name, and what the model measures of
//! the search's choice and of the true assignment. Run with
//! `ISORIG_BENCH=../shared/bench ISORIG_MODELS=cute_character,kaykit_mage
//! cargo test --release -p isorig-core --lib roles::diagnose -- --ignored --nocapture`;
//! `ISORIG_PIPELINE=1` adds what the whole pipeline names, and on which surface;
//! `ISORIG_PIECES=1` the piece each candidate lies on (its vertices, its
//! share of the area, its border edges), which finds capes, brims and
//! helmets among the candidates.

use super::score::{self, Roles, View};
use crate::features;
use crate::geodesic::{Geodesic, GeodesicSolver};
use crate::input::{load_obj, LoadLimits, LoadedMesh};
use crate::options::Options;
use crate::surfaces::{self, SurfaceKind};
use glam::Vec3;
use std::collections::BTreeMap;

/// The body parts, as bones of the canonical joints: the five ends first
/// (with the tip whose distance is reported), then the rest.
const PARTS: [(&str, &[(&str, &str)]); 11] = [
    ("H", &[("head_top", "head"), ("head", "neck")]),
    ("hl", &[("hand_tip_l", "wrist_l"), ("wrist_l", "elbow_l")]),
    ("hr", &[("hand_tip_r", "wrist_r"), ("wrist_r", "elbow_r")]),
    (
        "fl",
        &[
            ("toe_tip_l", "ankle_l"),
            ("ankle_l", "knee_l"),
            ("toe_tip_l", "knee_l"),
        ],
    ),
    (
        "fr",
        &[
            ("toe_tip_r", "ankle_r"),
            ("ankle_r", "knee_r"),
            ("toe_tip_r", "knee_r"),
        ],
    ),
    ("uarm_l", &[("elbow_l", "shoulder_l")]),
    ("uarm_r", &[("elbow_r", "shoulder_r")]),
    ("thigh_l", &[("knee_l", "hip_l")]),
    ("thigh_r", &[("knee_r", "hip_r")]),
    (
        "trunk",
        &[
            ("neck", "chest"),
            ("chest", "spine"),
            ("spine", "pelvis"),
            ("chest", "shoulder_l"),
            ("chest", "shoulder_r"),
        ],
    ),
    ("hips", &[("pelvis", "hip_l"), ("pelvis", "hip_r")]),
];
const ENDS: [&str; 5] = ["H", "hl", "hr", "fl", "fr"];

fn canonical(json: &serde_json::Value) -> BTreeMap<String, Vec3> {
    let mut out = BTreeMap::new();
    if let Some(map) = json["canonical"].as_object() {
        for (name, joint) in map {
            if let Some(p) = joint["pos"].as_array() {
                let c: Vec<f32> = p
                    .iter()
                    .filter_map(|x| x.as_f64())
                    .map(|x| x as f32)
                    .collect();
                if c.len() == 3 {
                    out.insert(name.clone(), Vec3::new(c[0], c[1], c[2]));
                }
            }
        }
    }
    out
}

fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
    p.distance(a + t * ab)
}

/// A candidate's body part (nearest bone), and how far it lies from that
/// part's true tip and from its bone, as shares of the height.
#[derive(Clone)]
struct Label {
    part: &'static str,
    tip: f32,
    bone: f32,
}

impl Label {
    fn of(p: Vec3, joints: &BTreeMap<String, Vec3>, height: f32) -> Label {
        let (part, bone) = PARTS
            .iter()
            .map(|(part, bones)| {
                let d = bones
                    .iter()
                    .filter_map(|(a, b)| {
                        Some(segment_distance(p, *joints.get(*a)?, *joints.get(*b)?))
                    })
                    .fold(f32::INFINITY, f32::min);
                (*part, d)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or(("?", 0.0));
        let tip = PARTS
            .iter()
            .find(|(name, _)| *name == part)
            .filter(|_| ENDS.contains(&part))
            .and_then(|(_, bones)| joints.get(bones[0].0))
            .map_or(f32::NAN, |t| p.distance(*t));
        Label {
            part,
            tip: tip / height,
            bone: bone / height,
        }
    }

    fn short(&self) -> String {
        if self.tip.is_finite() {
            format!("{}@{:.0}", self.part, 100.0 * self.tip)
        } else {
            self.part.to_string()
        }
    }
}

fn show(r: &Roles, labels: &[Label]) -> String {
    [r.head, r.hands[0], r.hands[1], r.feet[0], r.feet[1]]
        .map(|i| labels[i].short())
        .join(",")
}

/// Whether an assignment's roles are right: the head on the head, the hands
/// on the hands and the feet on the feet, sides aside.
fn verdict(r: &Roles, labels: &[Label]) -> &'static str {
    let part = |i: usize| labels[i].part;
    let pair = |a: [usize; 2], x: &str, y: &str| {
        let p = [part(a[0]), part(a[1])];
        p == [x, y] || p == [y, x]
    };
    if part(r.head) == "H" && pair(r.hands, "hl", "hr") && pair(r.feet, "fl", "fr") {
        "RIGHT"
    } else {
        "WRONG"
    }
}

/// The true assignment: for each end, the candidate on that part nearest its tip.
fn truth(labels: &[Label]) -> Option<Roles> {
    truth_by(labels, |a, b| labels[a].tip.total_cmp(&labels[b].tip))
}

/// The true reading with, on each end's part, the most persistent candidate
/// (candidates are ranked by persistence: the first on the part).
fn truth_persistent(labels: &[Label]) -> Option<Roles> {
    truth_by(labels, |a, b| a.cmp(&b))
}

fn truth_by(labels: &[Label], order: impl Fn(usize, usize) -> std::cmp::Ordering) -> Option<Roles> {
    let best = |part: &str| {
        (0..labels.len())
            .filter(|&i| labels[i].part == part)
            .min_by(|&a, &b| order(a, b))
    };
    Some(Roles {
        head: best("H")?,
        hands: [best("hl")?, best("hr")?],
        feet: [best("fl")?, best("fr")?],
    })
}

fn measured(view: &View, roles: &Roles, labels: &[Label]) -> String {
    match score::check(view, roles, score::LimbOut::Clear) {
        Err(r) => format!("fails: {r}"),
        Ok(s) => {
            let m = score::measure(view, roles, &s);
            let c = m.charges();
            let left: Vec<String> = m
                .left_out
                .iter()
                .map(|(i, p)| {
                    let p = match p {
                        score::Place::Head { nearer } => format!("head{:+.2}", nearer),
                        score::Place::Limb => "limb".into(),
                        score::Place::Apart => "apart".into(),
                        score::Place::Body { out } => format!("BODY{out:.2}"),
                    };
                    format!("{}={p}", labels[*i].short())
                })
                .collect();
            format!(
                "{:.2} [sym {:.2} prop {:.2} unexpl {:.2} head {:.2}] out {:.3} diff {:?} a/l {:.2} head {:.2} sep a {:.2},{:.2} l {:.2} | {}",
                c.total(),
                c.symmetry,
                c.proportion,
                c.unexplained,
                c.head_end,
                m.outs.iter().copied().fold(f32::INFINITY, f32::min),
                m.differences.map(|x| (100.0 * x).round() / 100.0),
                m.arms_to_legs,
                m.head_share,
                s.limb[0] / s.length,
                s.limb[1] / s.length,
                s.legs() / s.length,
                left.join(" ")
            )
        }
    }
}

fn describe(
    kind: SurfaceKind,
    loaded: &LoadedMesh,
    joints: &BTreeMap<String, Vec3>,
    height: f32,
) -> String {
    let built = match surfaces::working_surface(loaded, kind, &Options::default()) {
        Ok(b) if b.apart.is_none() => b,
        _ => return format!("{}: no surface", kind.name()),
    };
    let geodesic = Geodesic::with_bridges(&built.mesh, &built.bridges);
    let mut peaks = match features::ranked_peaks(&geodesic) {
        Ok(p) => p,
        Err(e) => return format!("{}: {e}", kind.name()),
    };
    if kind.has_input_borders() {
        let border = surfaces::sheet_edges(&built.mesh);
        peaks.retain(|p| !border[p.0 as usize]);
    }
    let candidates = super::Candidates::new(&geodesic, GeodesicSolver::Unfolding, &peaks);
    let labels: Vec<Label> = candidates
        .points
        .iter()
        .map(|&p| Label::of(geodesic.position(p), joints, height))
        .collect();
    let shown: Vec<String> = labels
        .iter()
        .zip(&candidates.persistence)
        .map(|(l, p)| {
            let pers = if p.is_finite() {
                format!("{:.0}", 100.0 * p / height)
            } else {
                "∞".into()
            };
            format!("{}/{:.0}:{pers}", l.short(), 100.0 * l.bone)
        })
        .collect();
    let (mut total, mut reached) = (0.0f32, 0.0f32);
    for t in &built.mesh.triangles {
        let area = built.mesh.triangle_area(*t);
        total += area;
        if t.iter()
            .all(|&v| candidates.fields[0][v as usize].is_finite())
        {
            reached += area;
        }
    }
    let mut out = format!(
        "{:12} reached {:.0} % ({:.0} % by edges) | {}",
        kind.name(),
        100.0 * reached / total,
        100.0 * super::reached_share(&geodesic, &candidates.fields[0]),
        shown.join(" ")
    );
    if std::env::var("ISORIG_PIECES").is_ok() {
        out += &pieces_of(&built.mesh, &geodesic, &candidates, &labels);
    }
    // Each true tip: the nearest surface vertex, and the nearest persistent
    // maximum of all, with its rank and persistence.
    let tips: Vec<String> = [
        "head_top",
        "hand_tip_l",
        "hand_tip_r",
        "toe_tip_l",
        "toe_tip_r",
    ]
    .iter()
    .filter_map(|t| joints.get(*t).map(|p| (t, *p)))
    .map(|(t, p)| {
        let surface = built
            .mesh
            .positions
            .iter()
            .map(|q| q.distance(p))
            .fold(f32::INFINITY, f32::min);
        let (rank, peak) = peaks
            .iter()
            .enumerate()
            .min_by(|a, b| {
                geodesic
                    .position(a.1 .0)
                    .distance(p)
                    .total_cmp(&geodesic.position(b.1 .0).distance(p))
            })
            .map_or((0, (0, 0.0)), |(r, x)| (r, *x));
        format!(
            "{}: surf {:.0} peak #{rank} at {:.0} pers {:.0}",
            &t[..t.len().min(10)],
            100.0 * surface / height,
            100.0 * geodesic.position(peak.0).distance(p) / height,
            100.0 * peak.1 / height
        )
    })
    .collect();
    out += &format!("\n      tips   {}", tips.join("; "));
    if candidates.len() < 5 {
        return out;
    }
    let rule = super::paper_roles(&candidates);
    let joins = super::join_levels(&geodesic, &candidates);
    let view = |r: &Roles| candidates.view(&joins, r);
    out += &format!(
        "\n      rule   {} {}: {}",
        show(&rule, &labels),
        verdict(&rule, &labels),
        measured(&view(&rule), &rule, &labels)
    );
    match super::ranked(&geodesic, &candidates, score::LimbOut::Clear) {
        Ok(ranked) => {
            for c in ranked {
                out += &format!(
                    "\n      search {} {}: {}",
                    show(&c.roles, &labels),
                    verdict(&c.roles, &labels),
                    measured(&view(&c.roles), &c.roles, &labels)
                )
            }
        }
        Err(e) => out += &format!("\n      search refuses: {e}"),
    }
    let true_reading = truth(&labels);
    if let (Some(t), Some(u)) = (true_reading, truth_persistent(&labels)) {
        if t != u {
            out += &format!(
                "\n      truth' {}: {}",
                show(&u, &labels),
                measured(&view(&u), &u, &labels)
            );
        }
    }
    match true_reading {
        Some(t) => {
            out += &format!(
                "\n      truth  {}: {}",
                show(&t, &labels),
                measured(&view(&t), &t, &labels)
            )
        }
        None => {
            let missing: Vec<&str> = ENDS
                .iter()
                .copied()
                .filter(|e| !labels.iter().any(|l| l.part == *e))
                .collect();
            out += &format!("\n      truth  missing {}", missing.join(","));
        }
    }
    out
}

/// The piece of the surface each candidate lies on (0 the largest): its
/// vertices, its share of the surface's area and its border edges.
fn pieces_of(
    mesh: &crate::TriMesh,
    geodesic: &Geodesic,
    candidates: &super::Candidates,
    labels: &[Label],
) -> String {
    let (piece, area) = mesh.components_by_area();
    let pieces = area.len();
    let mut vertices = vec![0usize; pieces];
    let mut border = vec![0usize; pieces];
    for &p in &piece {
        vertices[p as usize] += 1;
    }
    for (a, _) in mesh.border_edges() {
        border[piece[a as usize] as usize] += 1;
    }
    let total: f32 = area.iter().sum();
    let sheet = surfaces::sheet_edges(mesh);
    let mut out = String::new();
    for (i, &c) in candidates.points.iter().enumerate() {
        let p = piece[c as usize] as usize;
        out += &format!(
            "\n      piece  {} at {:?}: piece {p} of {pieces}, {} vertices, {:.0} % of the area, {} border edges{}",
            labels[i].short(),
            geodesic.position(c),
            vertices[p],
            100.0 * area[p] / total.max(f32::MIN_POSITIVE),
            border[p],
            if sheet[c as usize] { ", on a sheet's edge" } else { "" }
        );
    }
    out
}

/// What the whole pipeline names, on which surface, or why it refuses.
fn pipeline_roles(bytes: &[u8], joints: &BTreeMap<String, Vec3>, height: f32) -> (String, String) {
    let options = Options {
        keep_debug: true,
        ..Options::default()
    };
    let start = std::time::Instant::now();
    let result = crate::extract(crate::Input::Obj(bytes), &options);
    let ms = start.elapsed().as_millis();
    match result {
        Err(e) => (format!("pipeline {ms} ms: {e}"), String::new()),
        Ok(x) => {
            let f = x.skeleton.features;
            let named: Vec<String> = [f.head, f.hand_l, f.hand_r, f.foot_l, f.foot_r]
                .iter()
                .map(|p| Label::of(glam::DVec3::from_array(*p).as_vec3(), joints, height).short())
                .collect();
            let note = x.debug.map(|d| d.surface).unwrap_or_default();
            (
                format!("pipeline {ms} ms: {} on {note}", named.join(",")),
                note,
            )
        }
    }
}

#[test]
#[ignore = "reads the bench"]
fn candidates_on_the_bench() {
    let Ok(bench) = std::env::var("ISORIG_BENCH") else {
        return;
    };
    let models = std::env::var("ISORIG_MODELS").unwrap_or_default();
    for model in models.split(',').filter(|m| !m.is_empty()) {
        let dir = std::path::Path::new(&bench).join(model);
        let mut poses: Vec<_> = std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "obj"))
            .collect();
        poses.sort();
        for obj in poses {
            let Some(json) = std::fs::read(obj.with_extension("json"))
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            else {
                continue;
            };
            if json["has_ground_truth"] != serde_json::Value::Bool(true) {
                continue;
            }
            let joints = canonical(&json);
            let height = json["height"].as_f64().unwrap_or(1.0) as f32;
            let Ok(bytes) = std::fs::read(&obj) else {
                continue;
            };
            let Ok(loaded) = load_obj(&bytes, LoadLimits::default()) else {
                continue;
            };
            let plan = surfaces::plan(&loaded, &Options::default());
            let pose = obj
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            println!("{model}/{pose}");
            let mut kind = plan[0].kind;
            if std::env::var("ISORIG_PIPELINE").is_ok() {
                let (line, note) = pipeline_roles(&bytes, &joints, height);
                println!("   {line}");
                // The surface the pipeline rigged, where the plan has it.
                let options = Options::default();
                let used = plan.iter().find(|a| {
                    !a.kind.cut_only()
                        && surfaces::working_surface(&loaded, a.kind, &options)
                            .is_ok_and(|b| note.starts_with(&b.note))
                });
                if let Some(a) = used {
                    kind = a.kind;
                }
            }
            println!("   {}", describe(kind, &loaded, &joints, height));
            if std::env::var("ISORIG_PROXY").is_ok() {
                let proxy = SurfaceKind::Proxy {
                    closes_gaps: false,
                    fine: false,
                };
                println!("   {}", describe(proxy, &loaded, &joints, height));
            }
        }
    }
}
