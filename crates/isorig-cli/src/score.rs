//! Scoring by the bench protocol (`PROTOCOL.md`), as pure functions:
//! error = |predicted − true| / height × 100 (% of height) per canonical joint
//! in the truth; a joint the prediction lacks, or a failed pose, is a miss,
//! counted apart and never averaged in.

use serde::Serialize;
use std::collections::BTreeMap;

pub type Point = [f64; 3];

/// Joints by name.
pub type Joints = BTreeMap<String, Point>;

/// Per truth joint: the error in % of height, or `None` for a miss.
pub type PoseScore = BTreeMap<String, Option<f64>>;

/// The protocol's joint groups, in report order.
pub const GROUPS: [(&str, &[&str]); 4] = [
    (
        "limb joints",
        &[
            "elbow_l", "elbow_r", "wrist_l", "wrist_r", "knee_l", "knee_r", "ankle_l", "ankle_r",
        ],
    ),
    (
        "limb roots",
        &["shoulder_l", "shoulder_r", "hip_l", "hip_r"],
    ),
    ("trunk", &["pelvis", "spine", "chest", "neck", "head"]),
    (
        "extremities",
        &[
            "head_top",
            "hand_tip_l",
            "hand_tip_r",
            "toe_tip_l",
            "toe_tip_r",
        ],
    ),
];

/// The limb joints of the paper's Table 1, with each method's published mean
/// (layers; 1 layer ≈ 1 % of height), in the order wrist, elbow, ankle, knee.
pub const TABLE1_JOINTS: [&str; 4] = ["wrist", "elbow", "ankle", "knee"];

/// Published Table 1 figures for a method name, same order as [`TABLE1_JOINTS`].
pub fn table1_reference(method: &str) -> Option<(&'static str, [f64; 4])> {
    match method {
        "paper" => Some(("Hao et al. 2011", [1.15, 0.33, 1.39, 0.69])),
        "circularity" => Some(("Yu 2008", [1.99, 1.83, 1.38, 2.23])),
        "perimeter" => Some(("Ju 2000", [1.98, 3.93, 1.40, 2.80])),
        _ => None,
    }
}

/// The group a joint name belongs to, or `"other"`.
pub fn group_of(joint: &str) -> &'static str {
    GROUPS
        .iter()
        .find(|(_, joints)| joints.contains(&joint))
        .map(|(g, _)| *g)
        .unwrap_or("other")
}

fn is_finite(p: &Point) -> bool {
    p.iter().all(|c| c.is_finite())
}

/// Euclidean distance in % of `height`.
pub fn joint_error(pred: Point, truth: Point, height: f64) -> f64 {
    let d2: f64 = (0..3).map(|k| (pred[k] - truth[k]).powi(2)).sum();
    d2.sqrt() / height * 100.0
}

/// Score one pose. `pred` is `None` for a failed pose (every truth joint is a
/// miss); a joint absent from `pred`, or with a non-finite position, is a miss.
/// Truth joints with non-finite positions are not scored.
pub fn score_pose(pred: Option<&Joints>, truth: &Joints, height: f64) -> PoseScore {
    truth
        .iter()
        .filter(|(_, t)| is_finite(t))
        .map(|(name, t)| {
            let err = pred
                .and_then(|p| p.get(name))
                .filter(|p| is_finite(p))
                .map(|p| joint_error(*p, *t, height));
            (name.clone(), err)
        })
        .collect()
}

/// True if every one of `names` is present with a finite position.
pub fn is_complete(pred: &Joints, names: &[&str]) -> bool {
    names
        .iter()
        .all(|n| pred.get(*n).map(is_finite).unwrap_or(false))
}

/// Summary of a set of errors. `std` is the population standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Stats {
    /// Scored (non-missed) values.
    pub n: usize,
    pub mean: Option<f64>,
    pub std: Option<f64>,
    pub max: Option<f64>,
    pub misses: usize,
}

pub fn stats(values: impl IntoIterator<Item = Option<f64>>) -> Stats {
    let mut scored = Vec::new();
    let mut misses = 0;
    for v in values {
        match v {
            Some(x) => scored.push(x),
            None => misses += 1,
        }
    }
    if scored.is_empty() {
        return Stats {
            misses,
            ..Stats::default()
        };
    }
    let n = scored.len() as f64;
    let mean = scored.iter().sum::<f64>() / n;
    let var = scored.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let max = scored.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Stats {
        n: scored.len(),
        mean: Some(mean),
        std: Some(var.sqrt()),
        max: Some(max),
        misses,
    }
}

/// Errors of the joints named `names` pooled over `poses` (a joint the truth
/// does not have is not counted at all).
pub fn pooled<'a>(
    poses: &'a [&'a PoseScore],
    names: &'a [&'a str],
) -> impl Iterator<Item = Option<f64>> + 'a {
    poses
        .iter()
        .flat_map(move |score| names.iter().filter_map(move |n| score.get(*n).copied()))
}

/// Median of finite values (mean of the middle two for an even count).
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    Some(if v.len() % 2 == 0 {
        (v[mid - 1] + v[mid]) / 2.0
    } else {
        v[mid]
    })
}

/// The `k` largest errors, largest first: (label, joint, error).
pub fn worst<'a>(
    scores: impl IntoIterator<Item = (&'a str, &'a PoseScore)>,
    k: usize,
) -> Vec<(String, String, f64)> {
    let mut all: Vec<(String, String, f64)> = scores
        .into_iter()
        .flat_map(|(label, score)| {
            score
                .iter()
                .filter_map(move |(j, e)| e.map(|e| (label.to_string(), j.clone(), e)))
        })
        .collect();
    all.sort_by(|a, b| {
        b.2.total_cmp(&a.2)
            .then_with(|| a.0.cmp(&b.0))
            .then_with(|| a.1.cmp(&b.1))
    });
    all.truncate(k);
    all
}

/// A joint more than this far off (% of height) should carry a low confidence.
pub const FAR_JOINT: f64 = 5.0;
/// A joint less than this far off should carry a high one.
pub const NEAR_JOINT: f64 = 2.0;
/// A skeleton whose limb joints are this far off on average should say so.
pub const FAR_SKELETON: f64 = 8.0;

/// One scored joint and the confidence the skeleton gave it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rated {
    pub error: f64,
    pub confidence: f64,
}

/// One skeleton: the mean error of its limb joints, its confidence, and
/// whether it carries a warning at all (a doubtful one carries one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatedSkeleton {
    pub limb_error: f64,
    pub confidence: f64,
    pub warned: bool,
}

/// How well confidence ranks errors (`PROTOCOL.md`): shares are `None` where
/// nothing was counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Ranking {
    pub joints: usize,
    /// Joints more than [`FAR_JOINT`] off, and the share of them with a confidence under `doubt`.
    pub far: usize,
    pub far_doubted: Option<f64>,
    /// Joints less than [`NEAR_JOINT`] off, and the share of them with a confidence over `doubt`.
    pub near: usize,
    pub near_trusted: Option<f64>,
    /// The chance that a joint more than [`FAR_JOINT`] off has a lower
    /// confidence than one that is not (ties count half): 0.5 is no ranking at all.
    pub auc: Option<f64>,
    pub skeletons: usize,
    /// Skeletons whose limb joints are over [`FAR_SKELETON`] off on average;
    /// of them, those with any warning, those that say they are doubtful,
    /// and the silent failures: those with no warning at all.
    pub far_skeletons: usize,
    pub far_warned: usize,
    pub far_doubtful: usize,
    pub silent: usize,
    /// Skeletons within [`FAR_SKELETON`] that say they are doubtful.
    pub near_doubtful: usize,
}

/// Rank `joints` and `skeletons` with `doubt` the confidence under which a
/// joint or a skeleton is doubtful.
pub fn ranking(joints: &[Rated], skeletons: &[RatedSkeleton], doubt: f64) -> Ranking {
    let share = |hits: usize, of: usize| (of > 0).then(|| hits as f64 / of as f64);
    let far: Vec<f64> = joints
        .iter()
        .filter(|j| j.error > FAR_JOINT)
        .map(|j| j.confidence)
        .collect();
    let others: Vec<f64> = joints
        .iter()
        .filter(|j| j.error <= FAR_JOINT)
        .map(|j| j.confidence)
        .collect();
    let near: Vec<f64> = joints
        .iter()
        .filter(|j| j.error < NEAR_JOINT)
        .map(|j| j.confidence)
        .collect();
    let far_skeletons: Vec<&RatedSkeleton> = skeletons
        .iter()
        .filter(|s| s.limb_error > FAR_SKELETON)
        .collect();
    Ranking {
        joints: joints.len(),
        far: far.len(),
        far_doubted: share(far.iter().filter(|c| **c < doubt).count(), far.len()),
        near: near.len(),
        near_trusted: share(near.iter().filter(|c| **c > doubt).count(), near.len()),
        auc: auc(&far, &others),
        skeletons: skeletons.len(),
        far_skeletons: far_skeletons.len(),
        far_warned: far_skeletons.iter().filter(|s| s.warned).count(),
        far_doubtful: far_skeletons
            .iter()
            .filter(|s| s.confidence < doubt)
            .count(),
        silent: far_skeletons.iter().filter(|s| !s.warned).count(),
        near_doubtful: skeletons
            .iter()
            .filter(|s| s.limb_error <= FAR_SKELETON && s.confidence < doubt)
            .count(),
    }
}

/// The chance that a value of `low` is under one of `high`, ties counting
/// half (the area under the ROC curve of `-value` as a detector of `low`):
/// by ranks, the Mann-Whitney statistic. None if either is empty.
pub fn auc(low: &[f64], high: &[f64]) -> Option<f64> {
    if low.is_empty() || high.is_empty() {
        return None;
    }
    let mut all: Vec<(f64, bool)> = low
        .iter()
        .map(|v| (*v, true))
        .chain(high.iter().map(|v| (*v, false)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Sum the 1-based ranks of `high`, tied values sharing their mean rank.
    let mut high_ranks = 0.0;
    let mut i = 0;
    while i < all.len() {
        let j = (i..all.len())
            .find(|&j| all[j].0.total_cmp(&all[i].0).is_ne())
            .unwrap_or(all.len());
        let rank = (i + j + 1) as f64 / 2.0;
        high_ranks += rank * all[i..j].iter().filter(|(_, is_low)| !is_low).count() as f64;
        i = j;
    }
    let (n_low, n_high) = (low.len() as f64, high.len() as f64);
    Some((high_ranks - n_high * (n_high + 1.0) / 2.0) / (n_low * n_high))
}

/// The scored joints of one pose among `names` that the skeleton gave a
/// confidence (a miss has neither).
pub fn rated_joints(
    score: &PoseScore,
    confidence: &BTreeMap<String, f64>,
    names: &[&str],
) -> Vec<Rated> {
    names
        .iter()
        .filter_map(|n| {
            let error = (*score.get(*n)?)?;
            let confidence = *confidence.get(*n)?;
            Some(Rated { error, confidence })
        })
        .collect()
}

/// The mean error of a pose's limb joints (the first of [`GROUPS`]) that were scored.
pub fn limb_error(score: &PoseScore) -> Option<f64> {
    stats(pooled(&[score], GROUPS[0].1)).mean
}

/// The ranking of one model's skeletons (or all of them), over all scored
/// joints and over the limb joints alone.
#[derive(Debug, Clone, Serialize)]
pub struct RankingRow {
    pub method: &'static str,
    /// A model's name, or `all`.
    pub model: String,
    pub all_joints: Ranking,
    pub limb_joints: Ranking,
}

/// One pose that came out, with the confidence its skeleton gave itself.
pub struct RatedPose<'a> {
    pub model: &'a str,
    pub score: &'a PoseScore,
    pub confidence: f64,
    pub joints: &'a BTreeMap<String, f64>,
    /// It carries a warning of any kind.
    pub warned: bool,
}

/// The ranking of each model's poses (in the order they come), then of all
/// of them where there are several models; `doubt` as in [`ranking`].
pub fn ranking_rows(method: &'static str, poses: &[RatedPose], doubt: f64) -> Vec<RankingRow> {
    let all: Vec<&str> = GROUPS.iter().flat_map(|(_, j)| j.iter().copied()).collect();
    let row = |model: &str, poses: &[&RatedPose]| {
        let skeletons: Vec<RatedSkeleton> = poses
            .iter()
            .filter_map(|p| {
                Some(RatedSkeleton {
                    limb_error: limb_error(p.score)?,
                    confidence: p.confidence,
                    warned: p.warned,
                })
            })
            .collect();
        let joints = |names: &[&str]| -> Vec<Rated> {
            poses
                .iter()
                .flat_map(|p| rated_joints(p.score, p.joints, names))
                .collect()
        };
        RankingRow {
            method,
            model: model.to_string(),
            all_joints: ranking(&joints(&all), &skeletons, doubt),
            limb_joints: ranking(&joints(GROUPS[0].1), &skeletons, doubt),
        }
    };
    let mut models: Vec<&str> = poses.iter().map(|p| p.model).collect();
    models.dedup();
    let mut rows: Vec<RankingRow> = models
        .iter()
        .map(|m| {
            let mine: Vec<&RatedPose> = poses.iter().filter(|p| p.model == *m).collect();
            row(m, &mine)
        })
        .collect();
    if models.len() > 1 {
        rows.push(row("all", &poses.iter().collect::<Vec<_>>()));
    }
    rows
}

/// The ranking rows as a text table, after a paragraph that says what its
/// columns count.
pub fn ranking_text(rows: &[RankingRow]) -> String {
    let pct = |v: Option<f64>| crate::table::num(v.map(|x| 100.0 * x), 0);
    let mut t = crate::table::Table::new(&["model"]);
    for _ in 0..2 {
        t.header
            .extend([">5%", "c<.5 %", "<2%", "c>.5 %", "AUC"].map(String::from));
    }
    t.header.extend(
        [
            "poses",
            ">8%",
            "warned",
            "doubtful",
            "silent",
            "false doubt",
        ]
        .map(String::from),
    );
    t.spans = vec![
        ("all joints".into(), 5),
        ("limb joints".into(), 5),
        ("skeletons".into(), 6),
    ];
    for r in rows {
        let mut cells = vec![r.model.clone()];
        for g in [&r.all_joints, &r.limb_joints] {
            cells.extend([
                g.far.to_string(),
                pct(g.far_doubted),
                g.near.to_string(),
                pct(g.near_trusted),
                crate::table::num(g.auc, 2),
            ]);
        }
        let g = &r.all_joints;
        cells.extend(
            [
                g.skeletons,
                g.far_skeletons,
                g.far_warned,
                g.far_doubtful,
                g.silent,
                g.near_doubtful,
            ]
            .map(|n| n.to_string()),
        );
        t.row(cells);
    }
    format!(
        "of the joints more than {FAR_JOINT} % of height off, the share with a\n\
         confidence under 0.5; of those under {NEAR_JOINT} % off, the share over 0.5; the AUC of\n\
         confidence against more than {FAR_JOINT} % off (0.5: no ranking). Skeletons whose limb\n\
         joints are over {FAR_SKELETON} % off on average: with any warning, doubtful (confidence\n\
         under 0.5), silent (no warning at all); and within {FAR_SKELETON} % but doubtful.\n{}",
        t.render()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joints(list: &[(&str, Point)]) -> Joints {
        list.iter().map(|(n, p)| (n.to_string(), *p)).collect()
    }

    #[test]
    fn error_is_in_percent_of_height() {
        // 3-4-5 triangle: distance 5 on a height of 200 is 2.5 %.
        assert!((joint_error([3.0, 4.0, 0.0], [0.0, 0.0, 0.0], 200.0) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn missing_and_non_finite_joints_are_misses() {
        let truth = joints(&[
            ("elbow_l", [0.0, 0.0, 0.0]),
            ("wrist_l", [1.0, 0.0, 0.0]),
            ("knee_l", [0.0, 1.0, 0.0]),
        ]);
        let pred = joints(&[
            ("elbow_l", [0.0, 0.0, 0.1]),
            ("knee_l", [f64::NAN, 1.0, 0.0]),
            ("head", [9.0, 9.0, 9.0]), // not in the truth: not scored
        ]);
        let s = score_pose(Some(&pred), &truth, 1.0);
        assert_eq!(s.len(), 3);
        assert!((s["elbow_l"].unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(s["wrist_l"], None);
        assert_eq!(s["knee_l"], None);
    }

    #[test]
    fn a_failed_pose_misses_every_truth_joint() {
        let truth = joints(&[("head", [0.0; 3]), ("neck", [0.0, 1.0, 0.0])]);
        let s = score_pose(None, &truth, 1.8);
        assert_eq!(s.values().filter(|e| e.is_none()).count(), 2);
    }

    #[test]
    fn stats_keep_misses_apart() {
        let s = stats([Some(1.0), Some(3.0), None, None]);
        assert_eq!(s.n, 2);
        assert_eq!(s.misses, 2);
        assert_eq!(s.mean, Some(2.0));
        assert_eq!(s.std, Some(1.0));
        assert_eq!(s.max, Some(3.0));
        let empty = stats([None]);
        assert_eq!((empty.n, empty.mean, empty.misses), (0, None, 1));
    }

    #[test]
    fn pooled_counts_only_named_truth_joints() {
        let a: PoseScore = [
            ("elbow_l".to_string(), Some(1.0)),
            ("head".to_string(), Some(9.0)),
        ]
        .into_iter()
        .collect();
        let b: PoseScore = [("elbow_l".to_string(), None)].into_iter().collect();
        let s = stats(pooled(&[&a, &b], GROUPS[0].1));
        assert_eq!((s.n, s.misses, s.mean), (1, 1, Some(1.0)));
    }

    #[test]
    fn groups_cover_the_22_joints_once() {
        let all: Vec<&str> = GROUPS.iter().flat_map(|(_, j)| j.iter().copied()).collect();
        assert_eq!(all.len(), 22);
        for name in isorig_core::skeleton::JOINT_NAMES {
            assert_eq!(all.iter().filter(|n| **n == name).count(), 1, "{name}");
        }
        assert_eq!(group_of("knee_r"), "limb joints");
        assert_eq!(group_of("tail"), "other");
    }

    #[test]
    fn median_worst_and_completeness() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
        let a: PoseScore = [("x".to_string(), Some(1.0)), ("y".to_string(), Some(5.0))]
            .into_iter()
            .collect();
        let b: PoseScore = [("x".to_string(), Some(3.0)), ("y".to_string(), None)]
            .into_iter()
            .collect();
        let w = worst([("a", &a), ("b", &b)], 2);
        assert_eq!(
            w,
            vec![("a".into(), "y".into(), 5.0), ("b".into(), "x".into(), 3.0)]
        );
        let p = joints(&[("head", [0.0; 3])]);
        assert!(is_complete(&p, &["head"]));
        assert!(!is_complete(&p, &["head", "neck"]));
    }

    #[test]
    fn auc_is_the_chance_a_far_joint_ranks_below_a_near_one() {
        // Perfectly apart, perfectly wrong, all tied.
        assert_eq!(auc(&[0.1, 0.2], &[0.8, 0.9, 0.7]), Some(1.0));
        assert_eq!(auc(&[0.8, 0.9], &[0.1, 0.2]), Some(0.0));
        assert_eq!(auc(&[0.5, 0.5], &[0.5]), Some(0.5));
        // 0.3 is under 0.4 and 0.9, over 0.2: 2 of 3; 0.6 is under 0.9 only.
        let a = auc(&[0.3, 0.6], &[0.2, 0.4, 0.9]).unwrap();
        assert!((a - 3.0 / 6.0).abs() < 1e-12, "{a}");
        assert_eq!(auc(&[], &[0.5]), None);
    }

    #[test]
    fn a_confidence_that_is_not_a_number_ends_the_ranking() {
        // NaN is not equal to itself: ties must be told by total order, or
        // the ranking never moves past it.
        let a = auc(&[f64::NAN, 0.1], &[0.9, f64::NAN]).unwrap();
        assert!((0.0..=1.0).contains(&a), "{a}");
    }

    #[test]
    fn a_constant_confidence_does_not_rank_well() {
        let joints: Vec<Rated> = [1.0, 1.5, 3.0, 6.0, 12.0]
            .iter()
            .map(|&error| Rated {
                error,
                confidence: 0.0,
            })
            .collect();
        let r = ranking(&joints, &[], 0.5);
        assert_eq!((r.far, r.near), (2, 2));
        assert_eq!(r.far_doubted, Some(1.0));
        assert_eq!(r.near_trusted, Some(0.0));
        assert_eq!(r.auc, Some(0.5));
        let skeleton = |limb_error: f64, warned: bool, doubtful: bool| RatedSkeleton {
            limb_error,
            confidence: if doubtful { 0.2 } else { 0.8 },
            warned,
        };
        let skeletons = [
            skeleton(20.0, false, false),
            skeleton(9.0, true, true),
            skeleton(30.0, true, false),
            skeleton(1.0, true, true),
        ];
        let r = ranking(&[], &skeletons, 0.5);
        assert_eq!(
            (
                r.far_skeletons,
                r.far_warned,
                r.far_doubtful,
                r.silent,
                r.near_doubtful
            ),
            (3, 2, 1, 1, 1)
        );
        assert_eq!((r.far_doubted, r.auc), (None, None));
    }

    #[test]
    fn ranking_rows_are_per_model_then_pooled() {
        let score = |error: f64| -> PoseScore {
            GROUPS[0]
                .1
                .iter()
                .map(|j| (j.to_string(), Some(error)))
                .chain([("head".to_string(), None)])
                .collect()
        };
        let confidence = |c: f64| -> BTreeMap<String, f64> {
            GROUPS[0].1.iter().map(|j| (j.to_string(), c)).collect()
        };
        let (near, far) = (score(1.0), score(20.0));
        let (sure, unsure) = (confidence(0.9), confidence(0.1));
        let pose = |model, score, joints, c: f64, warned| RatedPose {
            model,
            score,
            confidence: c,
            joints,
            warned,
        };
        let poses = [
            pose("a", &near, &sure, 0.9, false),
            pose("a", &far, &unsure, 0.1, true),
            pose("b", &far, &sure, 0.9, false),
        ];
        let rows = ranking_rows("isorig", &poses, 0.5);
        let names: Vec<&str> = rows.iter().map(|r| r.model.as_str()).collect();
        assert_eq!(names, ["a", "b", "all"]);
        // The head is a miss: not rated.
        assert_eq!(rows[2].all_joints.joints, 24);
        assert_eq!(rows[0].limb_joints.far_doubted, Some(1.0));
        assert_eq!(rows[1].limb_joints.far_doubted, Some(0.0));
        assert_eq!(
            (rows[1].all_joints.far_skeletons, rows[1].all_joints.silent),
            (1, 1)
        );
        assert_eq!(rows[2].all_joints.far_doubted, Some(0.5));
        assert!(ranking_text(&rows).contains("all"));
    }
}
