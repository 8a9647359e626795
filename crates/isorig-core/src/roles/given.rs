//! Roles a person gave: the head top, the two hand tips and the two toe tips
//! marked on the mesh (five clicks in the page, `--ends` on the command
//! line), for a figure the search names wrongly. They replace the search
//! over candidates: each mark goes to the nearest end of the working surface
//! within reach of it in space (else to its nearest vertex), and the one
//! assignment they make is traced and assembled like any other.

use super::{Candidates, Charges, Choice, Roles};
use crate::error::{Error, Refusal};
use crate::geodesic::{Geodesic, GeodesicSolver};
use glam::Vec3;

/// How far from a mark its tip is looked for, as a share of the body's
/// length (head mark to foot marks, over the surface): a click on a palm or
/// the middle of a foot reaches the finger or toe tip, about a tenth of the
/// height away on a chibi's stub foot.
const TIP_REACH: f32 = 0.1;

/// Ends less persistent than this share of the body's length are bumps (a
/// knuckle, a fold of cloth), not the tips a mark goes to: a finger stands
/// out about 0.05 of the height.
const BUMP: f32 = 0.02;

/// The five marks, in the working surface's frame: head top, hands, feet.
/// Hands and feet in either order; the body's sides are found later.
pub type Marks = [Vec3; 5];

/// The candidates and the one choice the `marks` make.
pub fn given(
    geodesic: &Geodesic,
    solver: GeodesicSolver,
    marks: &Marks,
) -> Result<(Candidates, Vec<Choice>), Error> {
    let n = geodesic.vertex_count();
    if n < 20 {
        return Err(Error::NotHuman(Refusal::TooFewVertices(n)));
    }
    let nearest = marks.map(|m| nearest_vertex(geodesic, m));
    if (0..5).any(|i| (0..i).any(|j| nearest[i] == nearest[j])) {
        return Err(Error::NotHuman(Refusal::MarksTogether));
    }
    let from_head = geodesic.distances(&[nearest[0]], GeodesicSolver::Dijkstra);
    if nearest.iter().any(|&v| !from_head[v as usize].is_finite()) {
        return Err(Error::NotHuman(Refusal::MarksApart));
    }
    let length = 0.5 * (from_head[nearest[3] as usize] + from_head[nearest[4] as usize]);
    // Each mark goes to the nearest end of the surface within reach of it in
    // space, nearest pairs first, one end a mark; bumps are not ends. In
    // space, not over the surface: where a hand resting on a hip was cut
    // free, its mark lies on the hand left on the hip and its forearm's end
    // lies just beside it, but far round over the body.
    let peaks = crate::features::ranked_peaks(geodesic).unwrap_or_default();
    let mut pairs: Vec<(f32, usize, u32)> = Vec::new();
    for (i, mark) in marks.iter().enumerate() {
        for &(peak, persistence) in &peaks {
            let apart = geodesic.position(peak).distance(*mark);
            if persistence >= BUMP * length && apart <= TIP_REACH * length {
                pairs.push((apart, i, peak));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut tip: [Option<u32>; 5] = [None; 5];
    for (_, i, peak) in pairs {
        if tip[i].is_none() && !tip.contains(&Some(peak)) {
            tip[i] = Some(peak);
        }
    }
    let tips: Vec<(u32, f32)> = (0..5)
        .map(|i| (tip[i].unwrap_or(nearest[i]), f32::INFINITY))
        .collect();
    if (0..5).any(|i| (0..i).any(|j| tips[i].0 == tips[j].0)) {
        return Err(Error::NotHuman(Refusal::MarksTogether));
    }
    let candidates = Candidates::new(geodesic, solver, &tips);
    // Hands and feet paired by side as the search pairs them: each hand with
    // the foot nearer it over the body.
    let pair = &candidates.pair;
    let feet = if pair[1][3] + pair[2][4] <= pair[1][4] + pair[2][3] {
        [3, 4]
    } else {
        [4, 3]
    };
    let choice = Choice {
        roles: Roles {
            head: 0,
            hands: [1, 2],
            feet,
        },
        charges: Charges::default(),
    };
    Ok((candidates, vec![choice]))
}

fn nearest_vertex(geodesic: &Geodesic, at: Vec3) -> u32 {
    (0..geodesic.vertex_count() as u32)
        .filter(|&v| !geodesic.neighbours(v).is_empty())
        .min_by(|&a, &b| {
            let da = geodesic.position(a).distance_squared(at);
            let db = geodesic.position(b).distance_squared(at);
            da.total_cmp(&db)
        })
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{self, Pose, PoseName};
    use crate::skeleton::joint_index;

    #[test]
    fn marks_near_the_tips_give_the_tips_and_pair_sides() {
        let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
        let geodesic = Geodesic::new(&m.mesh);
        let at = |name: &str| m.joints[joint_index(name).unwrap()];
        // Marks a little inside each end, as a click on a palm or a foot lands.
        let inward = |tip: &str, joint: &str| at(tip).lerp(at(joint), 0.4);
        let marks = [
            inward("head_top", "head"),
            inward("hand_tip_r", "wrist_r"),
            inward("hand_tip_l", "wrist_l"),
            inward("toe_tip_l", "ankle_l"),
            inward("toe_tip_r", "ankle_r"),
        ];
        let (candidates, choices) = given(&geodesic, GeodesicSolver::Dijkstra, &marks).unwrap();
        let height = m.height;
        let point = |i: usize| m.mesh.positions[candidates.points[i] as usize];
        assert!(point(0).distance(at("head_top")) < 0.03 * height);
        assert!(point(1).distance(at("hand_tip_r")) < 0.03 * height);
        assert!(point(3).distance(at("toe_tip_l")) < 0.05 * height);
        let roles = choices[0].roles;
        // The right hand (mark 1) goes with the right foot (mark 4).
        assert_eq!((roles.hands[0], roles.feet[0]), (1, 4));
    }

    #[test]
    fn two_marks_on_one_point_are_refused_in_words() {
        let m = mannequin::build(&Pose::named(PoseName::A), 0.02);
        let geodesic = Geodesic::new(&m.mesh);
        let at = |name: &str| m.joints[joint_index(name).unwrap()];
        let (head, hand, foot) = (at("head_top"), at("hand_tip_l"), at("toe_tip_l"));
        let marks = [head, hand, hand, foot, at("toe_tip_r")];
        let Err(err) = given(&geodesic, GeodesicSolver::Dijkstra, &marks) else {
            panic!("two marks on one hand were taken");
        };
        assert!(err.to_string().contains("same point"), "{err}");
    }
}
