//! Hands resting on the body.
//!
//! A hand on a hip, or two hands joined, sinks into what it touches: the
//! surface joins there, and the arm closes a loop through the body, a handle
//! like a torus's. The head's distance field then reaches the hand through
//! the hip, the arm has no free end, and the figure shows fewer than five
//! limb-like extremities. [`cut_loops`] cuts each such loop open again.
//!
//! Where to cut: the shortest paths from the head top go round a loop both
//! ways and meet somewhere on it. On an arm whose hand rests on a hip, the way
//! through the hip is the shorter to the hand, so they meet in a ring round
//! the forearm, near the contact; cut there, the arm is a limb again, ending
//! just short of its hand, and the hand is left as a small bump on the hip.
//!
//! Finding that ring: every edge off the tree of shortest paths closes a loop
//! with the two paths from its ends. Most such loops are not loops through
//! the body (two paths down the front and the back of a leg meet on its
//! side, and their loop is cut off by the body's own surface); the ones that
//! are, are the edges where the paths round a handle meet. Telling them apart
//! is topology (homology): with the tree of paths and a spanning tree of the
//! triangles that crosses none of its edges (tree–cotree), exactly two edges
//! per handle are left over, and an edge's loop goes through the body exactly
//! when it crosses between the two sides of some left-over edge's loop.

use crate::features;
use crate::geodesic::{Geodesic, GeodesicSolver};
use crate::mesh::{FastMap, FastSet, Topology};
use crate::TriMesh;

/// The surface with its loops through the body cut open, and how many were
/// cut; `None` when none could be, or when it has more than 32 (not a body
/// with its hands on it). `head` is a vertex at the top of the head: the
/// loops are cut where they are farthest from it. `geodesic` is set up on `mesh`.
pub fn cut_loops(mesh: &TriMesh, geodesic: &Geodesic, head: u32) -> Option<(TriMesh, usize)> {
    let topology = Topology::new(mesh);
    let handles = topology.count(|_| true).handles;
    if handles == 0 || handles > 32 || head as usize >= mesh.positions.len() {
        return None;
    }
    let distance = geodesic.distances(&[head], GeodesicSolver::Dijkstra);
    // The farthest any point is from the head: about the body's length.
    let reach = distance
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0f32, f32::max);
    let tree = PathTree::new(geodesic, &distance, head);
    let through = edges_through_handles(&topology, mesh.triangles.len(), &tree)?;

    // Edges of one class meet along one curve, or a stretch of one. Round a
    // handle there are two: a ring across the arm (where the paths by the
    // shoulder and by the hip meet), and the rim of the gap between arm and
    // body (where the paths down the front and the back meet); the ring is
    // the shorter, and where it crosses the rim its edges change class. Cut
    // the stretches shortest first, keeping each unless it splits the
    // surface, until no handle is left: the rings close before the rims do.
    let mut classes: FastMap<u64, Vec<[u32; 2]>> = FastMap::default();
    for (sides, class) in through {
        classes.entry(class).or_default().push(sides);
    }
    let mut stretches: Vec<(u64, Vec<[u32; 2]>)> = classes.into_iter().collect();
    stretches.sort_by_key(|(class, edges)| (edges.len(), *class));
    let mut removed = vec![false; mesh.triangles.len()];
    let mut best: Option<(Vec<bool>, usize)> = None;
    for (_, edges) in stretches {
        // Cut out the triangles on the stretch's edges.
        let mut trial = removed.clone();
        for t in edges.into_iter().flatten() {
            trial[t as usize] = true;
        }
        let shape = topology.count(|t| !trial[t]);
        // A cut across an arm or between two hands leaves rings about as
        // long as a limb is round; a slit along the rim of the gap between
        // arm and body leaves one about twice as long as the arm.
        if shape.pieces != 1 || shape.longest_hole > LONGEST_RING * reach {
            continue;
        }
        removed = trial;
        if shape.handles < best.as_ref().map_or(handles, |b| b.1) {
            best = Some((removed.clone(), shape.handles));
        }
        if shape.handles == 0 {
            break;
        }
    }
    let (gone, left) = best?;
    let cut = TriMesh {
        positions: mesh.positions.clone(),
        triangles: mesh
            .triangles
            .iter()
            .zip(&gone)
            .filter(|(_, gone)| !**gone)
            .map(|(t, _)| *t)
            .collect(),
    }
    .filter_vertices(|_| true);
    Some((cut, handles - left))
}

/// The longest border loop a cut may leave, in the farthest distance from
/// the head (the body's length, about): a forearm is about 0.1 round, two
/// joined hands about 0.2, the rim of the gap between a bent arm and the
/// body 0.6 or more, and a slit along it twice that.
const LONGEST_RING: f32 = 0.35;

/// The edges off the tree whose loops go through a handle, as the two
/// triangles on each, with its loop's class: which left-over loops it
/// crosses, one bit each.
fn edges_through_handles(
    topology: &Topology,
    triangles: usize,
    tree: &PathTree,
) -> Option<Vec<([u32; 2], u64)>> {
    // A spanning tree of the triangles across edges off the path tree.
    let mut across: Vec<Vec<((u32, u32), u32)>> = vec![Vec::new(); triangles];
    for (e, [t, u]) in topology.two_sided_edges() {
        if !tree.is_edge(e.0, e.1) {
            across[t as usize].push((e, u));
            across[u as usize].push((e, t));
        }
    }
    let mut up: Vec<Option<(u32, u32)>> = vec![None; triangles];
    let mut seen = vec![false; triangles];
    let (mut enter, mut leave) = (vec![0u32; triangles], vec![0u32; triangles]);
    let mut clock = 0u32;
    let mut cotree = FastSet::default();
    // Depth first, iteratively, so each triangle's subtree is the interval
    // [enter, leave] of its visit times.
    let mut stack: Vec<(u32, usize)> = vec![(0, 0)];
    seen[0] = true;
    enter[0] = clock;
    while let Some(&mut (t, ref mut next)) = stack.last_mut() {
        if let Some(&(e, u)) = across[t as usize].get(*next) {
            *next += 1;
            if !seen[u as usize] {
                seen[u as usize] = true;
                up[u as usize] = Some(e);
                cotree.insert(e);
                clock += 1;
                enter[u as usize] = clock;
                stack.push((u, 0));
            }
        } else {
            leave[t as usize] = clock;
            stack.pop();
        }
    }
    if seen.iter().any(|s| !s) {
        return None;
    }
    // Left over: off both trees, two per handle.
    let left_over: Vec<[u32; 2]> = topology
        .two_sided_edges()
        .filter(|(e, _)| !tree.is_edge(e.0, e.1) && !cotree.contains(e))
        .map(|(_, sides)| sides)
        .collect();
    if left_over.is_empty() || left_over.len() > 64 {
        return None;
    }
    let inside = |t: u32, root: u32| {
        enter[root as usize] <= enter[t as usize] && enter[t as usize] <= leave[root as usize]
    };
    let mut through = Vec::new();
    for (e, [a, b]) in topology.two_sided_edges() {
        if tree.is_edge(e.0, e.1) {
            continue;
        }
        let class = match left_over.iter().position(|&l| l == [a, b]) {
            Some(i) => 1u64 << i,
            // Its loop bounds the triangles below it in the spanning tree;
            // it goes through the body where a left-over edge's two sides
            // are split by it.
            None => {
                let below = if up[a as usize] == Some(e) { a } else { b };
                left_over
                    .iter()
                    .enumerate()
                    .filter(|(_, &[x, y])| inside(x, below) != inside(y, below))
                    .fold(0u64, |class, (i, _)| class | 1 << i)
            }
        };
        if class != 0 {
            through.push(([a, b], class));
        }
    }
    Some(through)
}

/// The shortest-path tree of a Dijkstra field: each vertex's parent is the
/// neighbour its shortest path comes through.
struct PathTree {
    parent: Vec<u32>,
}

impl PathTree {
    fn new(geodesic: &Geodesic, distance: &[f32], root: u32) -> PathTree {
        let parent = (0..distance.len() as u32)
            .map(|v| {
                if v == root || !distance[v as usize].is_finite() {
                    return v;
                }
                geodesic
                    .neighbours(v)
                    .iter()
                    .filter(|(u, _)| distance[*u as usize] < distance[v as usize])
                    .min_by(|x, y| {
                        (distance[x.0 as usize] + x.1).total_cmp(&(distance[y.0 as usize] + y.1))
                    })
                    .map_or(v, |&(u, _)| u)
            })
            .collect();
        PathTree { parent }
    }

    fn is_edge(&self, a: u32, b: u32) -> bool {
        self.parent[a as usize] == b || self.parent[b as usize] == a
    }
}

/// A closed surface cut open where a hand or foot rests on the body (see
/// [`cut_loops`]), and its border: the cuts.
pub struct CutSurface {
    pub mesh: TriMesh,
    pub cuts: Vec<bool>,
    /// Said of the surface, after its own note.
    pub note: String,
}

/// The surface a refused closed one becomes with the loops that hands or
/// feet resting on the body close through it cut open; `None` where they
/// cannot be cut. (Pieces joined by bridges are not cut: the tree of pieces,
/// [`crate::surfaces::SurfaceKind::BridgedTree`], drops the seams that close loops.)
pub fn cut_at_contacts(surface: &TriMesh, geodesic: &Geodesic) -> Option<CutSurface> {
    let head = features::likely_head(geodesic)?;
    let (mesh, loops) = cut_loops(surface, geodesic, head)?;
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
/// [`cut_loops`]) cannot, and count none.
pub fn loops_through(surface: &TriMesh, bridges: &[(u32, u32)]) -> usize {
    if bridges.is_empty() && is_closed(surface) {
        surface.handles()
    } else {
        0
    }
}

/// Every edge is shared by exactly two triangles.
fn is_closed(mesh: &TriMesh) -> bool {
    mesh.sides()
        .chunk_by(|a, b| a == b)
        .all(|run| run.len() == 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin::{self, Pose};
    use glam::Vec3;

    #[test]
    fn hands_on_the_hips_are_cut_free_at_the_wrists() {
        let m = mannequin::build(&Pose::hands_on_hips(true), 0.02);
        let [head_top, wrist_l, wrist_r] = [5, 8, 12].map(|j| m.joints[j]);
        let head = nearest(&m.mesh, head_top);
        assert_eq!(m.mesh.handles(), 2, "each arm closes a loop");
        let (cut, loops) =
            cut_loops(&m.mesh, &Geodesic::new(&m.mesh), head).expect("the loops are cut");
        assert_eq!((loops, cut.handles(), cut.components().1), (2, 0, 1));
        // The cuts are rings round the arms next to the hands, not slits
        // along the body: every border vertex is near a wrist.
        let near_wrist = |p: Vec3| p.distance(wrist_l).min(p.distance(wrist_r)) / m.height;
        let border = cut.border_vertices();
        let far = (0..cut.positions.len())
            .filter(|&v| border[v])
            .map(|v| near_wrist(cut.positions[v]))
            .fold(0.0, f32::max);
        println!("farthest border vertex from a wrist: {far:.3} of height");
        assert!(
            far < 0.06,
            "a cut reaches {far:.3} of height from the wrists"
        );
        // A surface without loops is left alone.
        let t = mannequin::build(&Pose::named(mannequin::PoseName::T), 0.02);
        assert!(cut_loops(&t.mesh, &Geodesic::new(&t.mesh), 0).is_none());
    }

    #[test]
    fn joined_hands_are_cut_across_or_not_at_all() {
        // Round two joined hands the rim of the gap between the arms and the
        // body also takes a handle away when cut; a slit along it is no use.
        for front in [true, false] {
            let m = mannequin::build(&Pose::hands_joined(front), 0.015);
            assert_eq!(m.mesh.handles(), 1, "front {front}: one loop");
            let head_top = m.joints[5];
            let geodesic = Geodesic::new(&m.mesh);
            let guess = crate::features::likely_head(&geodesic);
            let near_head = guess.map(|g| m.mesh.positions[g as usize].distance(head_top));
            assert!(
                near_head.is_some_and(|d| d < 0.05 * m.height),
                "front {front}: the head is guessed {near_head:?} from the head top"
            );
            // From the head the paths meet between the hands; from a wrong
            // root, the joined hands, they meet on the rim, which must not be
            // cut: short rings, or nothing.
            let hands = (m.joints[9] + m.joints[13]) * 0.5;
            for (root, what) in [
                (nearest(&m.mesh, head_top), "head"),
                (nearest(&m.mesh, hands), "hands"),
            ] {
                if let Some((cut, _)) = cut_loops(&m.mesh, &geodesic, root) {
                    let longest = Topology::new(&cut).count(|_| true).longest_hole / m.height;
                    println!("front {front}, from the {what}: longest cut {longest:.2} of height");
                    assert!(
                        longest < 0.4,
                        "front {front}, from the {what}: a cut {longest:.2} of height long"
                    );
                }
            }
        }
    }

    fn nearest(mesh: &TriMesh, p: Vec3) -> u32 {
        (0..mesh.positions.len() as u32)
            .min_by(|&a, &b| {
                let d = |v: u32| mesh.positions[v as usize].distance(p);
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0)
    }
}
