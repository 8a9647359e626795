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
}
