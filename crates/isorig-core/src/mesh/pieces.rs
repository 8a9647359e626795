//! Joining the separate pieces of a mesh: the seams where pieces overlap,
//! links across small gaps, and the tree that cuts the loops pieces close.

use super::{find_root, frame::symmetric_eigenvectors, FastMap, FastSet, TriMesh};
use glam::{DMat3, DVec3, Vec3};

/// Edges that join separate pieces of a mesh (`component` labels each vertex's piece).
///
/// Where pieces touch or overlap (within `radius`), each vertex gets an edge to
/// the nearest vertex of every other piece in reach, so paths cross freely
/// there. Pieces still apart after that (an armour plate a little off the body)
/// are then linked, nearest pair first, to the nearest other group within
/// `far_radius`, like a minimum spanning tree over the groups; pieces farther
/// than that stay apart.
pub fn proximity_bridges(
    mesh: &TriMesh,
    component: &[u32],
    radius: f32,
    far_radius: f32,
) -> Vec<(u32, u32)> {
    link_apart(
        mesh,
        component,
        seams(mesh, component, radius),
        radius,
        far_radius,
    )
}

/// The second part of [`proximity_bridges`]: `bridges` (the [`seams`] within
/// `radius`), and links from the pieces they leave apart from the largest group.
pub fn link_apart(
    mesh: &TriMesh,
    component: &[u32],
    mut bridges: Vec<(u32, u32)>,
    radius: f32,
    far_radius: f32,
) -> Vec<(u32, u32)> {
    let pieces = piece_count(component);
    let mut parent = groups(component, &bridges);
    // Pieces not yet in the largest group look farther for a partner.
    let mut group_size = vec![0usize; pieces];
    for &c in component {
        group_size[find_root(&mut parent, c) as usize] += 1;
    }
    let largest = (0..pieces).max_by_key(|&g| group_size[g]).unwrap_or(0) as u32;
    let group: Vec<u32> = (0..pieces as u32)
        .map(|c| find_root(&mut parent, c))
        .collect();
    let apart = |v: u32| group[component[v as usize] as usize] != largest;
    if radius > 0.0 && far_radius > radius && (0..mesh.positions.len() as u32).any(apart) {
        let mut candidates: Vec<(f32, u32, u32)> =
            pairs_within(mesh, component, far_radius, false, &apart)
                .into_iter()
                .map(|(a, b)| {
                    (
                        mesh.positions[a as usize].distance(mesh.positions[b as usize]),
                        a,
                        b,
                    )
                })
                .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (_, a, b) in candidates {
            let (ra, rb) = (
                find_root(&mut parent, component[a as usize]),
                find_root(&mut parent, component[b as usize]),
            );
            if ra != rb {
                parent[ra as usize] = rb;
                bridges.push((a, b));
            }
        }
    }
    bridges
}

/// The bridges along seams, the first part of [`proximity_bridges`]: where
/// two pieces are within `radius` of each other over enough of the smaller
/// one, an edge from each vertex there to the nearest vertex of the other.
pub fn seams(mesh: &TriMesh, component: &[u32], radius: f32) -> Vec<(u32, u32)> {
    if !(radius > 0.0) {
        return Vec::new();
    }
    let near = pairs_within(mesh, component, radius, true, &|_| true);
    let pieces = piece_count(component);
    // Two pieces are joined where they overlap along a seam (a joint ring in a
    // limb, armour on a body), not where they merely touch at a few points (a
    // hand resting on a thigh or on the head): keep a pair of pieces only when
    // enough of the smaller one lies within reach of the other.
    let mut piece_size = vec![0usize; pieces];
    for &c in component {
        piece_size[c as usize] += 1;
    }
    let mut contact: FastMap<(u32, u32), FastSet<u32>> = FastMap::default();
    for &(a, b) in &near {
        let (ca, cb) = (component[a as usize], component[b as usize]);
        let key = (ca.min(cb), ca.max(cb));
        let entry = contact.entry(key).or_default();
        entry.insert(a);
        entry.insert(b);
    }
    let joined = |ca: u32, cb: u32| {
        let key = (ca.min(cb), ca.max(cb));
        let smaller = piece_size[ca as usize].min(piece_size[cb as usize]);
        contact
            .get(&key)
            .is_some_and(|v| v.len() >= 4.max(smaller / 20))
    };
    near.into_iter()
        .filter(|&(a, b)| joined(component[a as usize], component[b as usize]))
        .collect()
}

/// A piece is a sheet when its extent along its thinnest principal axis is
/// less than this share of its extent along its longest. The mannequin
/// standing, sitting or lying measures 0.1 to 0.2, a ground quad 0, a floor
/// slab 5 cm thick and six heights wide 0.005.
pub const SHEET_THICKNESS: f32 = 0.02;

/// Which of the `pieces` pieces (`component` labels each vertex's) are
/// sheets: flat, with no thickness to hold a skeleton (a ground, a backdrop).
pub fn sheets(positions: &[Vec3], component: &[u32], pieces: usize) -> Vec<bool> {
    let mut sum = vec![DVec3::ZERO; pieces];
    let mut count = vec![0usize; pieces];
    for (p, &c) in positions.iter().zip(component) {
        sum[c as usize] += p.as_dvec3();
        count[c as usize] += 1;
    }
    let centre: Vec<DVec3> = (0..pieces)
        .map(|k| sum[k] / count[k].max(1) as f64)
        .collect();
    let mut cov = vec![DMat3::ZERO; pieces];
    for (p, &c) in positions.iter().zip(component) {
        let d = p.as_dvec3() - centre[c as usize];
        cov[c as usize] += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let axes: Vec<DMat3> = cov.into_iter().map(symmetric_eigenvectors).collect();
    let mut lo = vec![DVec3::INFINITY; pieces];
    let mut hi = vec![DVec3::NEG_INFINITY; pieces];
    for (p, &c) in positions.iter().zip(component) {
        let k = c as usize;
        let t = axes[k].transpose() * (p.as_dvec3() - centre[k]);
        lo[k] = lo[k].min(t);
        hi[k] = hi[k].max(t);
    }
    (0..pieces)
        .map(|k| {
            let span = hi[k] - lo[k];
            span.max_element() > 0.0
                && span.min_element() < SHEET_THICKNESS as f64 * span.max_element()
        })
        .collect()
}

/// Groups of pieces whose boxes come within this share of the whole mesh's
/// box diagonal of each other are one figure: armour, clothes, eyes and hair
/// lie on or in the body's box; two figures side by side with a gap of a
/// quarter of their height between their boxes stay apart.
const FIGURE_MARGIN: f32 = 0.02;

/// A second group at least this share of the largest's area, and with a box
/// diagonal within [`SIMILAR_SIZE`] of its (either way), is a figure of similar size,
/// not a prop: a child beside an adult is about a third to a half of the
/// area, a sword or a hat under a tenth.
pub const SIMILAR_FIGURE: f32 = 0.5;

/// See [`SIMILAR_FIGURE`]. The mannequin's poses measure 0.65 (seated
/// against the T pose) to 1 of each other; a robot of the bench lying in
/// two halves 1.2 units apart, 0.56 (rigged as before: its larger half, with
/// the warning that half was left out).
pub const SIMILAR_SIZE: f32 = 0.6;

/// Pieces below this share of the area are left out of the grouping (crumbs
/// cannot make a figure, and they keep the pairwise test small).
const FIGURE_CRUMB: f32 = 1e-3;

/// How many separate groups of pieces (boxes apart, see [`FIGURE_MARGIN`])
/// are figures of similar size to the largest ([`SIMILAR_FIGURE`]),
/// counting it: 1 for a figure alone or with props lying apart.
pub fn similar_figures(mesh: &TriMesh, component: &[u32], piece_area: &[f32]) -> usize {
    let pieces = piece_area.len();
    let total: f32 = piece_area.iter().sum();
    let mut lo = vec![Vec3::INFINITY; pieces];
    let mut hi = vec![Vec3::NEG_INFINITY; pieces];
    for (p, &c) in mesh.positions.iter().zip(component) {
        lo[c as usize] = lo[c as usize].min(*p);
        hi[c as usize] = hi[c as usize].max(*p);
    }
    let (all_lo, all_hi) = mesh.bounds();
    let margin = FIGURE_MARGIN * (all_hi - all_lo).length();
    let big: Vec<usize> = (0..pieces)
        .filter(|&k| piece_area[k] >= FIGURE_CRUMB * total)
        .collect();
    let mut parent: Vec<u32> = (0..pieces as u32).collect();
    for (i, &a) in big.iter().enumerate() {
        for &b in &big[i + 1..] {
            let near = (lo[a] - margin).cmple(hi[b]).all() && (lo[b] - margin).cmple(hi[a]).all();
            if near {
                let (ra, rb) = (
                    find_root(&mut parent, a as u32),
                    find_root(&mut parent, b as u32),
                );
                parent[ra as usize] = rb;
            }
        }
    }
    let mut groups: FastMap<u32, (f32, Vec3, Vec3)> = FastMap::default();
    for &k in &big {
        let g = groups.entry(find_root(&mut parent, k as u32)).or_insert((
            0.0,
            Vec3::INFINITY,
            Vec3::NEG_INFINITY,
        ));
        g.0 += piece_area[k];
        g.1 = g.1.min(lo[k]);
        g.2 = g.2.max(hi[k]);
    }
    let groups: Vec<(f32, f32)> = groups
        .into_values()
        .map(|(area, lo, hi)| (area, (hi - lo).length()))
        .collect();
    let Some(&(area, size)) = groups.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
        return 0;
    };
    groups
        .iter()
        .filter(|(a, d)| *a >= SIMILAR_FIGURE * area && d.min(size) >= SIMILAR_SIZE * d.max(size))
        .count()
}

/// The largest share of the area (`piece_area`: each piece's) that `bridges`
/// join into one group of pieces.
pub fn largest_group_share(component: &[u32], piece_area: &[f32], bridges: &[(u32, u32)]) -> f32 {
    let mut parent = groups(component, bridges);
    let mut area = vec![0.0f32; parent.len()];
    for (piece, &a) in piece_area.iter().enumerate().take(parent.len()) {
        area[find_root(&mut parent, piece as u32) as usize] += a;
    }
    let total: f32 = piece_area.iter().sum();
    area.iter().copied().fold(0.0, f32::max) / total.max(f32::MIN_POSITIVE)
}

fn piece_count(component: &[u32]) -> usize {
    component
        .iter()
        .copied()
        .max()
        .map_or(0, |m| m as usize + 1)
}

/// The groups of pieces that `bridges` join: a union-find forest over the pieces.
fn groups(component: &[u32], bridges: &[(u32, u32)]) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..piece_count(component) as u32).collect();
    for &(a, b) in bridges {
        let (ra, rb) = (
            find_root(&mut parent, component[a as usize]),
            find_root(&mut parent, component[b as usize]),
        );
        parent[ra as usize] = rb;
    }
    parent
}

/// The bridges that join the pieces as a tree, grown out from the largest
/// piece: pairs of pieces are taken in order of how near the largest piece
/// the nearer of the two is (in seams), the longest seams first among equals,
/// and a pair whose pieces are already joined through others is dropped. A
/// body's pieces join like its bones, in a tree out from the trunk; a hand
/// resting on the head, or two hands clasped together, adds a loop that closes
/// far out from the trunk, and this cuts it there (a seam between two hands
/// can be longer than either wrist's, so seam length alone would keep it).
/// With `ends_first`, seams along the side of a long piece come after all
/// others: a hand that lies across the other forearm (forearms crossed over
/// the head, into each other) is a piece nearer the trunk than its own wrist
/// is, by that forearm, and would be joined to it.
pub fn tree_of_pieces(
    bridges: &[(u32, u32)],
    component: &[u32],
    positions: &[Vec3],
    ends_first: bool,
) -> Vec<(u32, u32)> {
    let mut by_pair: FastMap<(u32, u32), Vec<(u32, u32)>> = FastMap::default();
    for &(a, b) in bridges {
        let (ca, cb) = (component[a as usize], component[b as usize]);
        by_pair
            .entry((ca.min(cb), ca.max(cb)))
            .or_default()
            .push((a, b));
    }
    let pairs: Vec<_> = by_pair.into_iter().collect();
    let pieces = piece_count(component);
    // How many seams from the largest piece (the trunk, on a body) each piece is.
    let mut next_to: Vec<Vec<u32>> = vec![Vec::new(); pieces];
    for ((a, b), _) in &pairs {
        next_to[*a as usize].push(*b);
        next_to[*b as usize].push(*a);
    }
    let mut hops = vec![u32::MAX; pieces];
    let mut queue = std::collections::VecDeque::new();
    if pieces > 0 {
        hops[0] = 0;
        queue.push_back(0u32);
    }
    while let Some(p) = queue.pop_front() {
        for &q in &next_to[p as usize] {
            if hops[q as usize] == u32::MAX {
                hops[q as usize] = hops[p as usize] + 1;
                queue.push_back(q);
            }
        }
    }
    let nearer_hops = |a: u32, b: u32| hops[a as usize].min(hops[b as usize]);
    // With `ends_first`, a seam along the side of a long piece (a hand lying
    // across a forearm, not at the forearm's end) waits until every seam at
    // the pieces' ends has been taken.
    let axes = if ends_first {
        piece_axes(positions, component, pieces)
    } else {
        Vec::new()
    };
    // Where the seam lies on `piece`: the centre of the bridges' ends there.
    let along_side = |piece: u32, edges: &[(u32, u32)]| {
        let (sum, count) = edges
            .iter()
            .flat_map(|&(x, y)| [x, y])
            .filter(|&v| component[v as usize] == piece)
            .fold((Vec3::ZERO, 0usize), |(s, n), v| {
                (s + positions[v as usize], n + 1)
            });
        axes[piece as usize].is_side(sum / count.max(1) as f32)
    };
    let mut pairs: Vec<PiecePair> = pairs
        .into_iter()
        .map(|((a, b), bridges)| PiecePair {
            along_side: ends_first && (along_side(a, &bridges) || along_side(b, &bridges)),
            hops: nearer_hops(a, b),
            pieces: (a, b),
            bridges,
        })
        .collect();
    pairs.sort_by(|x, y| {
        x.along_side
            .cmp(&y.along_side)
            .then(x.hops.cmp(&y.hops))
            .then(y.bridges.len().cmp(&x.bridges.len()))
            // Ties broken by the pieces' labels, so the result does not depend on hashing.
            .then(x.pieces.cmp(&y.pieces))
    });
    let mut parent: Vec<u32> = (0..pieces as u32).collect();
    let mut kept = Vec::new();
    for PiecePair {
        pieces: (ca, cb),
        bridges: edges,
        ..
    } in pairs
    {
        let (ra, rb) = (find_root(&mut parent, ca), find_root(&mut parent, cb));
        if ra != rb {
            parent[ra as usize] = rb;
            kept.extend(edges);
        }
    }
    kept
}

/// Two pieces that touch, as [`tree_of_pieces`] orders them.
struct PiecePair {
    along_side: bool,
    /// Seams from the largest piece to the nearer of the two.
    hops: u32,
    pieces: (u32, u32),
    bridges: Vec<(u32, u32)>,
}

/// A piece's long axis and its span along it, to tell a seam at its end (a
/// joint) from one along its side (a hand lying on an arm).
struct PieceAxis {
    centre: Vec3,
    axis: Vec3,
    span: (f32, f32),
    elongated: bool,
}

impl PieceAxis {
    /// Whether `point` lies along the piece's side: farther in from both
    /// ends of its span than [`SEAM_AT_END`] of its length, on a piece that
    /// is long and thin enough to have ends.
    fn is_side(&self, point: Vec3) -> bool {
        let t = (point - self.centre).dot(self.axis);
        let length = self.span.1 - self.span.0;
        let inside = (t - self.span.0).min(self.span.1 - t);
        self.elongated && inside > SEAM_AT_END * length
    }
}

/// See [`PieceAxis::is_side`]. On xbot, the seam of a hand lying across the
/// other forearm lies a quarter to a half of the forearm's length in from
/// its end; a joint's seam lies at the end.
const SEAM_AT_END: f32 = 0.2;

/// The long axis of each piece (`component` labels each vertex's piece):
/// the principal axis of its vertices, and their span along it.
fn piece_axes(positions: &[Vec3], component: &[u32], pieces: usize) -> Vec<PieceAxis> {
    let mut sum = vec![Vec3::ZERO; pieces];
    let mut count = vec![0usize; pieces];
    for (p, &c) in positions.iter().zip(component) {
        sum[c as usize] += *p;
        count[c as usize] += 1;
    }
    let centre: Vec<Vec3> = (0..pieces)
        .map(|k| sum[k] / count[k].max(1) as f32)
        .collect();
    let mut cov = vec![DMat3::ZERO; pieces];
    for (p, &c) in positions.iter().zip(component) {
        let d = (*p - centre[c as usize]).as_dvec3();
        cov[c as usize] += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let mut axes: Vec<PieceAxis> = (0..pieces)
        .map(|k| {
            let m = cov[k];
            let axis = symmetric_eigenvectors(m).x_axis;
            let largest = axis.dot(m * axis);
            let trace = m.x_axis.x + m.y_axis.y + m.z_axis.z;
            PieceAxis {
                centre: centre[k],
                axis: axis.as_vec3(),
                span: (f32::INFINITY, f32::NEG_INFINITY),
                // The variance along the axis over twice that across it (both
                // directions across summed): twice as long as wide, or more,
                // for a round section; a flat plate passes at about 1.4 to 1.
                elongated: largest > 2.0 * (trace - largest),
            }
        })
        .collect();
    for (p, &c) in positions.iter().zip(component) {
        let a = &mut axes[c as usize];
        let t = (*p - a.centre).dot(a.axis);
        a.span = (a.span.0.min(t), a.span.1.max(t));
    }
    axes
}

/// Vertex pairs of different pieces within `radius`: from each vertex, the
/// nearest vertex of each other piece (`all`), or only of the nearest other
/// piece. With `from` false for a vertex, it starts no pair of its own.
fn pairs_within(
    mesh: &TriMesh,
    component: &[u32],
    radius: f32,
    all: bool,
    from: &dyn Fn(u32) -> bool,
) -> Vec<(u32, u32)> {
    let key = |p: Vec3| {
        let q = (p / radius).floor();
        (q.x as i32, q.y as i32, q.z as i32)
    };
    let mut grid: FastMap<(i32, i32, i32), Vec<u32>> = FastMap::default();
    for (i, p) in mesh.positions.iter().enumerate() {
        grid.entry(key(*p)).or_default().push(i as u32);
    }
    let mut pairs = Vec::new();
    let mut nearest: Vec<(u32, u32, f32)> = Vec::new(); // (piece, vertex, distance)
    for (v, p) in mesh.positions.iter().enumerate() {
        if !from(v as u32) {
            continue;
        }
        let (kx, ky, kz) = key(*p);
        nearest.clear();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) else {
                        continue;
                    };
                    for &w in list {
                        let c = component[w as usize];
                        // Each pair once, unless only some vertices start pairs.
                        if c == component[v] || (all && (w as usize) < v) {
                            continue;
                        }
                        let d = p.distance(mesh.positions[w as usize]);
                        if d > radius {
                            continue;
                        }
                        match nearest.iter_mut().find(|e| e.0 == c) {
                            Some(e) if d < e.2 => *e = (c, w, d),
                            Some(_) => {}
                            None => nearest.push((c, w, d)),
                        }
                    }
                }
            }
        }
        if !all {
            if let Some(&best) = nearest.iter().min_by(|a, b| a.2.total_cmp(&b.2)) {
                nearest.clear();
                nearest.push(best);
            }
        }
        pairs.extend(nearest.iter().map(|&(_, w, _)| (v as u32, w)));
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seams_join_pieces_only_within_their_reach() {
        // Three balls of radius 1 in a row: the first two overlap, the third
        // has drifted 0.3 off the second.
        let ball = |c: f32| move |p: Vec3| (p - Vec3::new(c, 0.0, 0.0)).length() - 1.0;
        let mut mesh = TriMesh::default();
        for c in [0.0, 1.8, 4.1] {
            let piece = crate::volume::mesh_implicit(
                &ball(c),
                Vec3::new(c - 1.5, -1.5, -1.5),
                Vec3::new(c + 1.5, 1.5, 1.5),
                0.1,
            );
            let base = mesh.positions.len() as u32;
            mesh.positions.extend(&piece.positions);
            mesh.triangles
                .extend(piece.triangles.iter().map(|t| t.map(|v| v + base)));
        }
        let (component, pieces) = mesh.components();
        assert_eq!(pieces, 3);
        let mut area = vec![0.0f32; pieces];
        for t in &mesh.triangles {
            area[component[t[0] as usize] as usize] += mesh.triangle_area(*t);
        }
        let share = |radius: f32| {
            let seams = seams(&mesh, &component, radius);
            largest_group_share(&component, &area, &seams)
        };
        assert!((share(0.1) - 2.0 / 3.0).abs() < 0.01, "{}", share(0.1));
        // Reaching past the gap over enough of the ball (a twentieth of it).
        assert!((share(0.6) - 1.0).abs() < 1e-6, "{}", share(0.6));
        // The far links join the drifted ball at its one nearest point.
        let bridges = proximity_bridges(&mesh, &component, 0.1, 0.8);
        let third = component[mesh.positions.len() - 1];
        let to_third = bridges
            .iter()
            .filter(|&&(a, b)| (component[a as usize] == third) != (component[b as usize] == third))
            .count();
        assert_eq!(to_third, 1);
    }

    #[test]
    fn a_loop_of_pieces_is_cut_at_its_shortest_seam() {
        // Pieces 0 (torso), 1 (arm), 2 (hand), 3 (head), two vertices each:
        // vertex 2k and 2k+1 belong to piece k. Seams: torso–arm 5 bridges,
        // arm–hand 4, torso–head 6, and a hand resting on the head, 2.
        let component: Vec<u32> = (0..8).map(|v| v / 2).collect();
        let seam = |a: u32, b: u32, n: usize| vec![(2 * a, 2 * b); n];
        let bridges: Vec<(u32, u32)> =
            [seam(0, 1, 5), seam(1, 2, 4), seam(0, 3, 6), seam(2, 3, 2)].concat();
        let tree = tree_of_pieces(&bridges, &component, &[Vec3::ZERO; 10], false);
        assert_eq!(tree.len(), 15, "all but the hand–head contact are kept");
        assert!(!tree.contains(&(4, 6)));
        // Without a loop nothing is dropped.
        let chain: Vec<(u32, u32)> = [seam(0, 1, 5), seam(1, 2, 1)].concat();
        assert_eq!(
            tree_of_pieces(&chain, &component, &[Vec3::ZERO; 10], false).len(),
            6
        );
    }

    #[test]
    fn a_hand_across_the_other_forearm_is_joined_at_its_wrist_with_ends_first() {
        // Piece 0 a trunk along y; 1 and 2 forearms along x, both joined to
        // the trunk at their ends; 3 a hand beyond the end of forearm 1 that
        // lies across the middle of forearm 2, over a longer seam than its
        // wrist's.
        let line = |from: Vec3, to: Vec3| (0..5).map(move |i| from.lerp(to, i as f32 / 4.0));
        let positions: Vec<Vec3> = line(Vec3::ZERO, Vec3::Y)
            .chain(line(Vec3::Y, Vec3::new(1.0, 1.0, 0.0)))
            .chain(line(Vec3::new(0.6, 1.02, 0.0), Vec3::new(1.6, 1.02, 0.0)))
            .chain([1.05, 1.1, 1.08].map(|x| Vec3::new(x, 1.0, 0.01)))
            .collect();
        let component: Vec<u32> = (0..18).map(|v: u32| (v / 5).min(3)).collect();
        let (trunk_top, wrist, middle_of_2, hand) = (4, 9, 12, 15);
        let bridges: Vec<(u32, u32)> = [
            vec![(trunk_top, 5); 5],
            vec![(trunk_top, 10); 5],
            vec![(wrist, hand); 2],
            vec![(middle_of_2, hand); 6],
        ]
        .concat();
        let tree = tree_of_pieces(&bridges, &component, &positions, true);
        assert!(tree.contains(&(wrist, hand)), "the wrist is kept");
        assert!(!tree.contains(&(middle_of_2, hand)), "the contact is cut");
        // In the plain order the longer seam wins.
        let plain = tree_of_pieces(&bridges, &component, &positions, false);
        assert!(plain.contains(&(middle_of_2, hand)) && !plain.contains(&(wrist, hand)));
    }

    #[test]
    fn hands_clasped_together_are_parted_however_long_their_seam() {
        // Pieces 0 (torso), 1 and 2 (arms), 3 and 4 (their hands); the hands
        // hold each other over a seam longer than either wrist's.
        let component: Vec<u32> = (0..10).map(|v| v / 2).collect();
        let seam = |a: u32, b: u32, n: usize| vec![(2 * a, 2 * b); n];
        let bridges: Vec<(u32, u32)> = [
            seam(0, 1, 5),
            seam(0, 2, 5),
            seam(1, 3, 3),
            seam(2, 4, 3),
            seam(3, 4, 8),
        ]
        .concat();
        let tree = tree_of_pieces(&bridges, &component, &[Vec3::ZERO; 10], false);
        assert_eq!(tree.len(), 16, "both wrists kept");
        assert!(!tree.contains(&(6, 8)), "the hands' seam is cut");
    }
}
