//! Which way the head faces, read from the small pieces on it.
//!
//! Game and cartoon characters are often built of pieces, and the small ones
//! on the head are mostly its face: eyes, brows, a mouth, teeth. Measured on
//! the bench (2026-12-22, in each pose's true frame, with the pieces this
//! module keeps): their offsets from the head's middle, summed across the
//! body's up, point forward in every pose of the cartoon boy (11 of 11, by
//! 0.5-1.8 of the head's height), both chibis (24 of 24), the avatar, the
//! soldier and the mocap man, and on all 22 varied mannequins that have
//! eyes (by 0.56-0.67). Hair is larger than [`PIECE_SIZE`] (a cap, tails,
//! long hair) and is left out. The cue fails on the robot, whose head wears
//! a ring of two dozen bolts: which of them fall within [`NEAR_HEAD`]
//! changes with the pose, and the sum pointed backward in 3 of its 12 poses.
//! So the face only settles what the feet leave open, and where it points
//! against both readings of the feet the sides are doubted, not swapped
//! (see `super::assemble::left_of`).
//!
//! The sum moves with the head's middle as many times over as there are
//! pieces, so the middle must lie inside the head: the mean of the surface
//! nearer the head top than the neck (see `super::assemble`), not the point
//! halfway from the neck to the head top, which on the cartoon boy's bowed
//! head (its sad pose) is its face, and turned the sum round.

use crate::TriMesh;
use glam::Vec3;

/// One piece of the input: where its vertices' mean lies, and the largest
/// side of its box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub centre: Vec3,
    pub size: f32,
}

/// Pieces with more than this share of the mesh's vertices are body parts,
/// clothing or hair, not features of a face.
const SMALL_SHARE: f32 = 0.05;

/// The small pieces of a mesh (see [`SMALL_SHARE`]); none for a mesh of one
/// piece. `component` gives each vertex's piece.
pub fn small_pieces(mesh: &TriMesh, component: &[u32]) -> Vec<Piece> {
    let pieces = component.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    if pieces < 2 {
        return Vec::new();
    }
    let mut count = vec![0usize; pieces];
    let mut sum = vec![Vec3::ZERO; pieces];
    let mut low = vec![Vec3::splat(f32::INFINITY); pieces];
    let mut high = vec![Vec3::splat(f32::NEG_INFINITY); pieces];
    for (&c, &p) in component.iter().zip(&mesh.positions) {
        let c = c as usize;
        count[c] += 1;
        sum[c] += p;
        low[c] = low[c].min(p);
        high[c] = high[c].max(p);
    }
    let most = SMALL_SHARE * mesh.positions.len() as f32;
    (0..pieces)
        .filter(|&c| count[c] > 0 && count[c] as f32 <= most)
        .map(|c| Piece {
            centre: sum[c] / count[c] as f32,
            size: (high[c] - low[c]).max_element(),
        })
        .collect()
}

/// A piece of the face is at most this share of the head's height (from
/// the neck to the head top) across.
const PIECE_SIZE: f32 = 0.5;

/// A piece of the face has its centre within this share of the head's
/// height of the head's middle.
const NEAR_HEAD: f32 = 0.7;

/// The face's pull, as a share of the head's height, below which it says
/// nothing: the pieces of a face sum to 0.5 or more forward on the bench,
/// two eyes alone to 0.56.
const CLEAR: f32 = 0.3;

/// Where the face points, across `up` (not normalised): the small pieces
/// near the head's `middle` (and nearer it than to any of `hands`, which
/// may hold pieces of their own, fingers, when raised to the head), their
/// offsets from it summed across `up`, as shares of the head's `height`
/// (from the neck to the head top). `None` where they do not pull clearly
/// one way ([`CLEAR`]).
pub fn facing(
    pieces: &[Piece],
    middle: Vec3,
    height: f32,
    hands: &[Vec3],
    up: Vec3,
) -> Option<Vec3> {
    if !(height > 0.0) {
        return None;
    }
    let pull: Vec3 = pieces
        .iter()
        .filter(|p| p.size <= PIECE_SIZE * height)
        .filter(|p| {
            let near = p.centre.distance(middle);
            near <= NEAR_HEAD * height && hands.iter().all(|h| h.distance(p.centre) > near)
        })
        .map(|p| {
            let offset = p.centre - middle;
            offset - up * offset.dot(up)
        })
        .sum::<Vec3>()
        / height;
    (pull.length() >= CLEAR).then_some(pull)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The middle of a head of height 1, facing +Z.
    const MIDDLE: Vec3 = Vec3::new(0.0, 0.5, 0.0);

    /// An eye on that head's face.
    fn eye(x: f32) -> Piece {
        Piece {
            centre: Vec3::new(x, 0.6, 0.35),
            size: 0.1,
        }
    }

    #[test]
    fn two_eyes_point_the_way_the_head_faces() {
        let pull = facing(&[eye(-0.15), eye(0.15)], MIDDLE, 1.0, &[], Vec3::Y).unwrap();
        assert!(pull.normalize().dot(Vec3::Z) > 0.99, "{pull}");
    }

    #[test]
    fn hair_a_hand_and_far_pieces_are_not_the_face() {
        let hair = Piece {
            centre: Vec3::new(0.0, 0.5, -0.4),
            size: 0.9,
        };
        let button = Piece {
            centre: Vec3::new(0.0, -0.6, -0.3),
            size: 0.05,
        };
        // A finger beside the head, the hand's tip right by it.
        let finger = Piece {
            centre: Vec3::new(0.3, 0.5, -0.3),
            size: 0.05,
        };
        let hand = Vec3::new(0.35, 0.5, -0.35);
        let pieces = [eye(-0.15), eye(0.15), hair, button, finger];
        let pull = facing(&pieces, MIDDLE, 1.0, &[hand], Vec3::Y).unwrap();
        assert!(pull.normalize().dot(Vec3::Z) > 0.99, "{pull}");
        // Alone, the finger and the button say nothing.
        assert_eq!(facing(&[button], MIDDLE, 1.0, &[hand], Vec3::Y), None);
        assert_eq!(facing(&[finger], MIDDLE, 1.0, &[hand], Vec3::Y), None);
    }

    #[test]
    fn a_mesh_of_one_piece_has_no_small_pieces_and_a_big_piece_is_not_small() {
        let mesh = crate::geodesic::tests::icosphere(2);
        let one = vec![0u32; mesh.positions.len()];
        assert!(small_pieces(&mesh, &one).is_empty());
        // All but the last vertex in piece 0, the last alone: small.
        let mut two = one.clone();
        *two.last_mut().unwrap() = 1;
        let small = small_pieces(&mesh, &two);
        assert_eq!(small.len(), 1);
        assert_eq!(small[0].centre, *mesh.positions.last().unwrap());
        assert_eq!(small[0].size, 0.0);
    }

    #[test]
    fn the_mannequin_in_pieces_looks_the_way_its_toes_point() {
        use crate::mannequin::{build_in_pieces, Pose, PoseName};
        use crate::skeleton::joint_index;
        for name in [PoseName::A, PoseName::Sitting, PoseName::Crouching] {
            let figure = build_in_pieces(&Pose::named(name), 0.03);
            let (component, _) = figure.mesh.components_by_area();
            let pieces = small_pieces(&figure.mesh, &component);
            let at = |joint: &str| figure.joints[joint_index(joint).unwrap()];
            let up = (at("neck") - at("pelvis")).normalize();
            let flat = |v: Vec3| (v - up * v.dot(up)).normalize();
            let toes = flat(at("toe_tip_l") - at("ankle_l"));
            let (neck, top) = (at("neck"), at("head_top"));
            let pull = facing(&pieces, neck.lerp(top, 0.5), neck.distance(top), &[], up)
                .unwrap_or_else(|| panic!("{name:?}: its eyes show no face"));
            assert!(
                pull.normalize().dot(toes) > 0.9,
                "{name:?}: the face pulls {pull}, the toes point {toes}"
            );
        }
    }
}
