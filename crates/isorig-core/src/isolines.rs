//! Isolines of a per-vertex scalar field (here geodesic distance), and the
//! regions the level sets cut the body into.
//!
//! * [`extract`] traces the level set `f = level` as polylines of points on mesh
//!   edges (marching triangles), chained into loops through shared edges.
//! * [`separation_levels`] answers the paper's loop-counting question ("at which
//!   level does the arm's loop split from the torso's?") topologically: sweeping
//!   the level down from the farthest point, it records the level at which the
//!   region beyond the level that holds one extremity first joins the region of
//!   another. Small bumps (a nose, a knuckle) make extra loops but never
//!   separate two extremities, so they cannot confuse it.

use crate::mesh::{find_root, FastMap};
use crate::TriMesh;
use glam::Vec3;

/// One connected piece of a level set.
#[derive(Debug, Clone, PartialEq)]
pub struct Isoline {
    pub points: Vec<Vec3>,
    /// False when the line ends on a mesh boundary (a hole).
    pub closed: bool,
}

impl Isoline {
    fn segments(&self) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
        let n = self.points.len();
        let count = if self.closed { n } else { n.saturating_sub(1) };
        (0..count).map(move |i| (self.points[i], self.points[(i + 1) % n]))
    }

    pub fn length(&self) -> f32 {
        self.segments().map(|(a, b)| a.distance(b)).sum()
    }

    /// Centre weighted by length (a dense cluster of points does not pull it).
    pub fn centre(&self) -> Vec3 {
        let (mut sum, mut total) = (Vec3::ZERO, 0.0);
        for (a, b) in self.segments() {
            let l = a.distance(b);
            sum += (a + b) * 0.5 * l;
            total += l;
        }
        if total > 0.0 {
            sum / total
        } else {
            self.points.iter().copied().sum::<Vec3>() / self.points.len().max(1) as f32
        }
    }

    /// Area enclosed, from the vector area of the closed polygon.
    pub fn area(&self) -> f32 {
        let c = self.centre();
        let mut vector_area = Vec3::ZERO;
        let n = self.points.len();
        for i in 0..n {
            vector_area += (self.points[i] - c).cross(self.points[(i + 1) % n] - c);
        }
        0.5 * vector_area.length()
    }

    /// 4πS/C²: 1 for a circle, lower for flattened sections.
    pub fn circularity(&self) -> f32 {
        let c = self.length();
        if c <= 0.0 {
            return 0.0;
        }
        4.0 * std::f32::consts::PI * self.area() / (c * c)
    }
}

/// Point where the level crosses edge (a, b); values equal to the level count as above it.
fn crossing(positions: &[Vec3], values: &[f32], a: u32, b: u32, level: f32) -> Vec3 {
    let (fa, fb) = (values[a as usize], values[b as usize]);
    let t = ((level - fa) / (fb - fa)).clamp(0.0, 1.0);
    positions[a as usize].lerp(positions[b as usize], t)
}

/// Trace `values = level` over the given triangles (indices into `mesh.triangles`).
pub fn extract(
    mesh: &TriMesh,
    values: &[f32],
    level: f32,
    triangles: impl IntoIterator<Item = usize>,
) -> Vec<Isoline> {
    let above = |v: u32| values[v as usize] >= level;
    // Each crossed triangle gives one segment between two crossed edges.
    let mut segments: Vec<[(u32, u32); 2]> = Vec::new();
    for i in triangles {
        let t = &mesh.triangles[i];
        if !t.iter().all(|&v| values[v as usize].is_finite()) {
            continue;
        }
        let flags = t.map(above);
        if flags[0] == flags[1] && flags[1] == flags[2] {
            continue;
        }
        let mut crossed = [(0u32, 0u32); 2];
        let mut k = 0;
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if flags[e] != flags[(e + 1) % 3] && k < 2 {
                crossed[k] = (a.min(b), a.max(b));
                k += 1;
            }
        }
        segments.push(crossed);
    }
    chain(&mesh.positions, values, level, &segments)
}

/// Join segments that share an edge into polylines.
fn chain(
    positions: &[Vec3],
    values: &[f32],
    level: f32,
    segments: &[[(u32, u32); 2]],
) -> Vec<Isoline> {
    let mut by_edge: FastMap<(u32, u32), Vec<u32>> = FastMap::default();
    for (i, s) in segments.iter().enumerate() {
        for e in s {
            by_edge.entry(*e).or_default().push(i as u32);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    let next_segment = |edge: (u32, u32), from: u32, used: &[bool]| -> Option<u32> {
        by_edge
            .get(&edge)?
            .iter()
            .copied()
            .find(|&s| s != from && !used[s as usize])
    };
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        // Walk forward from the segment's second edge, then backward from its first.
        let mut forward = vec![segments[start][0], segments[start][1]];
        let mut closed = false;
        for direction in 0..2 {
            let mut current = start as u32;
            loop {
                let edge = if direction == 0 {
                    *forward.last().unwrap_or(&segments[start][1])
                } else {
                    forward[0]
                };
                match next_segment(edge, current, &used) {
                    Some(s) => {
                        used[s as usize] = true;
                        let seg = segments[s as usize];
                        let other = if seg[0] == edge { seg[1] } else { seg[0] };
                        if direction == 0 && other == forward[0] {
                            closed = true;
                            break;
                        }
                        if direction == 0 {
                            forward.push(other);
                        } else {
                            forward.insert(0, other);
                        }
                        current = s;
                    }
                    None => break,
                }
            }
            if closed {
                break;
            }
        }
        let points = forward
            .iter()
            .map(|&(a, b)| crossing(positions, values, a, b, level))
            .collect();
        lines.push(Isoline { points, closed });
    }
    lines
}

/// Join open lines whose ends lie within `tolerance` of each other, end to
/// end, and close a line whose two ends meet. A surface with a non-manifold
/// spot or a pinhole breaks a loop there; this mends such breaks (it never
/// joins lines whose ends are farther apart).
pub fn join_open(lines: Vec<Isoline>, tolerance: f32) -> Vec<Isoline> {
    let (mut done, mut open): (Vec<Isoline>, Vec<Isoline>) = lines
        .into_iter()
        .partition(|l| l.closed || l.points.is_empty());
    while let Some(mut line) = open.pop() {
        while let (Some(&head), Some(&tail)) = (line.points.first(), line.points.last()) {
            // The nearest end of another open line to this line's tail.
            let best = open
                .iter()
                .enumerate()
                .flat_map(|(i, other)| {
                    let first = other.points.first().map(|p| (i, false, p.distance(tail)));
                    let last = other.points.last().map(|p| (i, true, p.distance(tail)));
                    first.into_iter().chain(last)
                })
                .min_by(|a, b| a.2.total_cmp(&b.2));
            let own = head.distance(tail);
            match best {
                Some((i, reversed, d)) if d <= tolerance && d < own => {
                    let mut other = open.swap_remove(i).points;
                    if reversed {
                        other.reverse();
                    }
                    line.points.extend(other);
                }
                _ => {
                    line.closed = own <= tolerance && line.points.len() >= 3;
                    break;
                }
            }
        }
        done.push(line);
    }
    done
}

/// Sweep the level down from the maximum, growing the superlevel regions
/// `{values > level}` one vertex at a time (union-find). `merge(v, kept,
/// absorbed)` is called when adding vertex `v` joins two regions, with their
/// roots, before `absorbed` is merged into `kept`. Returns the union-find
/// parents and which vertices were reached (finite values).
fn sweep_down<I: IntoIterator<Item = u32>>(
    neighbours: impl Fn(u32) -> I,
    values: &[f32],
    mut merge: impl FnMut(u32, u32, u32),
) -> (Vec<u32>, Vec<bool>) {
    let n = values.len();
    // Highest first, ties by index: one sort of plain integers (the value's
    // bits made to order as `total_cmp` does, flipped, above the index) is
    // several times faster than comparing values looked up by index.
    let mut keyed: Vec<u64> = (0..n as u32)
        .filter(|&v| values[v as usize].is_finite())
        .map(|v| (u64::from(!ordered_bits(values[v as usize])) << 32) | u64::from(v))
        .collect();
    keyed.sort_unstable();
    let order: Vec<u32> = keyed.into_iter().map(|k| k as u32).collect();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut added = vec![false; n];
    for &v in &order {
        added[v as usize] = true;
        for w in neighbours(v) {
            if !added[w as usize] {
                continue;
            }
            let (rv, rw) = (find_root(&mut parent, v), find_root(&mut parent, w));
            if rv != rw {
                merge(v, rv, rw);
                parent[rw as usize] = rv;
            }
        }
    }
    (parent, added)
}

/// A float's bits, made to order as [`f32::total_cmp`] orders the floats.
fn ordered_bits(x: f32) -> u32 {
    let bits = x.to_bits();
    if bits >> 31 == 1 {
        !bits
    } else {
        bits | 1 << 31
    }
}

/// For each of `marks` (vertices), the level at which its superlevel region
/// `{values > level}` first joins the region of another mark, sweeping the level
/// down from the maximum. A mark that never joins another gets `-inf`.
pub fn separation_levels<I: IntoIterator<Item = u32>>(
    neighbours: impl Fn(u32) -> I,
    values: &[f32],
    marks: &[u32],
) -> Vec<f32> {
    // Which marks each root's region holds (bitmask; at most 32 marks).
    let mut holds = vec![0u32; values.len()];
    for (i, &m) in marks.iter().enumerate() {
        holds[m as usize] |= 1 << i;
    }
    let mut separation = vec![f32::NEG_INFINITY; marks.len()];
    sweep_down(neighbours, values, |v, kept, absorbed| {
        let (hk, ha) = (holds[kept as usize], holds[absorbed as usize]);
        if hk != 0 && ha != 0 {
            for (i, s) in separation.iter_mut().enumerate() {
                if (hk | ha) & (1 << i) != 0 && *s == f32::NEG_INFINITY {
                    *s = values[v as usize];
                }
            }
        }
        holds[kept as usize] = hk | ha;
    });
    separation
}

/// For each pair of `marks` (vertices, at most 32), the level at which the
/// superlevel regions `{values > level}` holding them first join, sweeping
/// the level down from the maximum: `join[i][j]`, symmetric, `-inf` for marks
/// never joined (and on the diagonal). [`separation_levels`] is, for each
/// mark, the highest of its row.
pub fn join_levels<I: IntoIterator<Item = u32>>(
    neighbours: impl Fn(u32) -> I,
    values: &[f32],
    marks: &[u32],
) -> Vec<Vec<f32>> {
    let k = marks.len().min(32);
    let mut holds = vec![0u32; values.len()];
    for (i, &m) in marks.iter().take(k).enumerate() {
        holds[m as usize] |= 1 << i;
    }
    let mut join = vec![vec![f32::NEG_INFINITY; k]; k];
    sweep_down(neighbours, values, |v, kept, absorbed| {
        let (hk, ha) = (holds[kept as usize], holds[absorbed as usize]);
        if hk != 0 && ha != 0 {
            let level = values[v as usize];
            for i in (0..k).filter(|i| hk & (1 << i) != 0) {
                for j in (0..k).filter(|j| ha & (1 << j) != 0) {
                    join[i][j] = level;
                    join[j][i] = level;
                }
            }
        }
        holds[kept as usize] = hk | ha;
    });
    join
}

/// Local maxima of `values` with their persistence (peak value minus the level at
/// which the peak's region joins that of a higher peak), most persistent first.
/// The highest peak has infinite persistence.
pub fn persistent_maxima<I: IntoIterator<Item = u32>>(
    neighbours: impl Fn(u32) -> I,
    values: &[f32],
) -> Vec<(u32, f32)> {
    // Peak vertex of each root's region.
    let mut peak: Vec<u32> = (0..values.len() as u32).collect();
    let mut result = Vec::new();
    let (mut parent, added) = sweep_down(neighbours, values, |v, kept, absorbed| {
        let (pk, pa) = (peak[kept as usize], peak[absorbed as usize]);
        // The lower peak dies here (elder rule); v itself is not a peak once it joins.
        let (elder, younger) = if values[pk as usize] >= values[pa as usize] {
            (pk, pa)
        } else {
            (pa, pk)
        };
        if younger != v {
            result.push((younger, values[younger as usize] - values[v as usize]));
        }
        peak[kept as usize] = elder;
    });
    // Roots left are the highest peaks of their connected pieces.
    for v in 0..values.len() as u32 {
        if added[v as usize] && find_root(&mut parent, v) == v {
            result.push((peak[v as usize], f32::INFINITY));
        }
    }
    result.sort_by(|a, b| b.1.total_cmp(&a.1));
    result
}

/// Vertices of the region `{values > level}` connected to `seed`.
pub fn region_beyond<I: IntoIterator<Item = u32>>(
    neighbours: impl Fn(u32) -> I,
    values: &[f32],
    seed: u32,
    level: f32,
) -> Vec<bool> {
    let mut inside = vec![false; values.len()];
    if values[seed as usize] <= level {
        return inside;
    }
    let mut stack = vec![seed];
    inside[seed as usize] = true;
    while let Some(v) = stack.pop() {
        for w in neighbours(v) {
            if !inside[w as usize] && values[w as usize] > level {
                inside[w as usize] = true;
                stack.push(w);
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bits of floats order as the floats do, negative ones and infinities
    /// included: the sweep's one integer sort relies on it.
    #[test]
    fn ordered_bits_order_as_the_floats() {
        let values = [
            f32::NEG_INFINITY,
            -3.5,
            -1e-30,
            -0.0,
            0.0,
            1e-30,
            0.25,
            7.0,
            f32::INFINITY,
        ];
        for pair in values.windows(2) {
            assert!(
                ordered_bits(pair[0]) < ordered_bits(pair[1]),
                "{} before {}",
                pair[0],
                pair[1]
            );
        }
    }
    use crate::geodesic::tests::{icosphere, jittered_grid};

    #[test]
    fn level_of_height_on_a_sphere_is_one_closed_circle() {
        let mesh = icosphere(3);
        let values: Vec<f32> = mesh.positions.iter().map(|p| p.z).collect();
        let lines = extract(&mesh, &values, 0.3, 0..mesh.triangles.len());
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert!(line.closed);
        let radius = (1.0f32 - 0.09).sqrt();
        let circumference = 2.0 * std::f32::consts::PI * radius;
        assert!(
            (line.length() - circumference).abs() / circumference < 0.02,
            "{}",
            line.length()
        );
        assert!((line.centre() - Vec3::new(0.0, 0.0, 0.3)).length() < 0.02);
        assert!(
            line.circularity() > 0.97,
            "circle circularity {}",
            line.circularity()
        );
    }

    #[test]
    fn open_lines_end_on_the_boundary() {
        let mesh = jittered_grid(10);
        let values: Vec<f32> = mesh.positions.iter().map(|p| p.x).collect();
        let lines = extract(&mesh, &values, 0.55, 0..mesh.triangles.len());
        assert_eq!(lines.len(), 1);
        assert!(!lines[0].closed);
        assert!((lines[0].length() - 1.0).abs() < 0.1);
    }

    #[test]
    fn a_loop_broken_in_two_is_mended_and_distant_pieces_are_not() {
        let arc = |from: f32, to: f32| Isoline {
            points: (0..=20)
                .map(|k| {
                    let a = from + (to - from) * k as f32 / 20.0;
                    Vec3::new(a.cos(), a.sin(), 0.0)
                })
                .collect(),
            closed: false,
        };
        let pi = std::f32::consts::PI;
        // A circle in two halves with small gaps, one half running backwards,
        // and a far-away open line.
        let mut far = arc(0.0, 1.0);
        far.points.iter_mut().for_each(|p| *p += Vec3::splat(10.0));
        let lines = vec![arc(0.02, pi - 0.02), arc(-0.02, -pi + 0.02), far];
        let joined = join_open(lines, 0.05);
        assert_eq!(joined.len(), 2);
        let circle = joined
            .iter()
            .find(|l| l.closed)
            .expect("the circle is closed");
        assert!((circle.length() - 2.0 * pi).abs() < 0.1);
        assert!(joined.iter().any(|l| !l.closed && l.points[0].x > 5.0));
    }

    #[test]
    fn two_bumps_separate_below_their_saddle() {
        // A path graph with values 5 4 3 2 3 4 6: two peaks joined at value 2.
        let values = [5.0, 4.0, 3.0, 2.0, 3.0, 4.0, 6.0];
        let neighbours = |v: u32| {
            let mut out = Vec::new();
            if v > 0 {
                out.push(v - 1);
            }
            if v < 6 {
                out.push(v + 1);
            }
            out
        };
        let levels = separation_levels(neighbours, &values, &[0, 6]);
        assert_eq!(levels, vec![2.0, 2.0]);
        let join = join_levels(neighbours, &values, &[0, 6, 5]);
        assert_eq!(join[0][1], 2.0);
        assert_eq!(
            join[1][2], 4.0,
            "a mark on another's slope joins it at its own level"
        );
        assert_eq!(join[0][2], 2.0);
        let peaks = persistent_maxima(neighbours, &values);
        assert_eq!(peaks, vec![(6, f32::INFINITY), (0, 3.0)]);
        let region = region_beyond(neighbours, &values, 6, 3.5);
        assert_eq!(region, vec![false, false, false, false, false, true, true]);
    }
}
