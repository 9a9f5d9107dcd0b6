//! Every empty pair and every empty triangle of a point set, in time
//! proportional to their number after an angular sort around each point
//! (`O(N^2 log N + #triangles)`): the visibility-graph method of Dobkin,
//! Edelsbrunner and Overmars ("Searching for empty convex polygons", 1990).
//!
//! Each triangle is found once, from its lexicographically smallest corner
//! `p` (by `x`, then `y`). The points lexicographically after `p` lie in the
//! half-plane right of the vertical through `p` (its upper half included),
//! so their directions from `p` span less than 180 degrees and the exact
//! orientation sorts them counter-clockwise. Of several points on one ray
//! from `p` only the nearest is kept: the others are hidden behind it (the
//! segment from `p` holds it), and one of them is inside or on a side of a
//! triangle at `p` only if the nearest one is strictly inside it.
//!
//! With `q_1, ..., q_m` the kept points in that order, `p q_i q_j` (`i < j`)
//! is empty (no point inside or on a side but its corners) exactly when every
//! `q_k` with `i < k < j` lies strictly beyond `q_i q_j` as seen from `p`:
//! `q_i q_j` is an edge of the visibility graph of the star-shaped polygon
//! `p, q_1, ..., q_m`. The edges come from the procedure `PROCEED` of the
//! paper, which finds `q_k q_j` from `q_k q_i` and `q_i q_j` when `q_k, q_i,
//! q_j` turn left (then every point between `q_k` and `q_j` is beyond
//! `q_k q_j`: those before `q_i` because `q_k q_i` is an edge and `q_j` is
//! left of it, those after because `q_i q_j` is one and the line `q_k q_j`
//! separates `q_i` from `p`), testing the edges into `q_i` in the order they
//! were found and stopping at the first that does not turn left. Every test
//! either finds an edge or ends a scan, so the work per `p` is linear in its
//! triangles. Every decision is an exact orientation sign.
//!
//! The pairs `p q_i` are the pairs whose open segment holds no point, each
//! found once from its smaller end.

use std::collections::VecDeque;

use rayon::prelude::*;
use trivolve_geom::{Point, PointSet};

/// The empty pairs and the empty triangles of a point set.
pub(crate) struct EmptyTriangles {
    /// Every pair `(a, b)`, `a < b`, whose open segment holds no point, sorted.
    pub edges: Vec<(u32, u32)>,
    /// Every empty triangle, counter-clockwise from its smallest index,
    /// sorted by its sorted corner indices.
    pub tris: Vec<[u32; 3]>,
}

/// The empty pairs and triangles of `ps` (see the module doc); `None` when
/// `stop` said so (it is asked once per point, from several threads, and
/// before the final sort).
pub(crate) fn empty_triangles(ps: &PointSet, stop: &(dyn Fn() -> bool + Sync)) -> Option<EmptyTriangles> {
    let n = ps.len();
    let pts = ps.points();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| lex(pts[a as usize], pts[b as usize]));
    type PerPoint = (Vec<(u32, u32)>, Vec<[u32; 3]>);
    let per_point: Vec<Option<PerPoint>> = (0..n)
        .into_par_iter()
        .map(|r| if stop() { None } else { Some(from_corner(ps, order[r], &order[r + 1..])) })
        .collect();
    let (mut edges, mut tris) = (Vec::new(), Vec::new());
    for found in per_point {
        let (e, t) = found?;
        edges.extend(e);
        tris.extend(t);
    }
    if stop() {
        return None;
    }
    edges.par_sort_unstable();
    // Sorted corners, then counter-clockwise from the smallest.
    tris.par_sort_unstable();
    tris.par_iter_mut().for_each(|t| {
        if ps.orient(t[0], t[1], t[2]) < 0.0 {
            t.swap(1, 2);
        }
    });
    Some(EmptyTriangles { edges, tris })
}

/// The lexicographic order of points (by `x`, then `y`), as numbers: `-0.0`
/// and `0.0` are one coordinate, so that every point after `p` is right of
/// the vertical through `p` or above `p` on it.
fn lex(a: Point, b: Point) -> std::cmp::Ordering {
    (a.x, a.y).partial_cmp(&(b.x, b.y)).unwrap_or(std::cmp::Ordering::Equal)
}

/// The empty pairs and triangles whose lexicographically smallest point is
/// `p`; `after` holds the points after it in that order. Pairs and triangles
/// come with their corners sorted by index.
fn from_corner(ps: &PointSet, p: u32, after: &[u32]) -> (Vec<(u32, u32)>, Vec<[u32; 3]>) {
    let pts = ps.points();
    let mut q = after.to_vec();
    // Counter-clockwise around p; on one ray the nearest first, which is the
    // lexicographically smallest (the ray points into the half-plane after p).
    q.sort_unstable_by(|&a, &b| {
        let o = ps.orient(p, a, b);
        if o > 0.0 {
            std::cmp::Ordering::Less
        } else if o < 0.0 {
            std::cmp::Ordering::Greater
        } else {
            lex(pts[a as usize], pts[b as usize])
        }
    });
    q.dedup_by(|far, near| ps.orient(p, *near, *far) == 0.0);
    let sorted = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    let edges: Vec<(u32, u32)> = q.iter().map(|&v| sorted(p, v)).collect();
    let mut tris = Vec::new();
    let m = q.len();
    // Per point: the earlier points that see it, in the order found.
    let mut seen_by: Vec<VecDeque<u32>> = vec![VecDeque::new(); m];
    let mut stack: Vec<u32> = Vec::new();
    for j in 1..m {
        // PROCEED(j - 1, j), unrolled: every frame has the same `j`.
        stack.push(j as u32 - 1);
        while let Some(&i) = stack.last() {
            let i = i as usize;
            match seen_by[i].front() {
                Some(&k) if ps.orient(q[k as usize], q[i], q[j]) > 0.0 => stack.push(k),
                _ => {
                    let mut t = [p, q[i], q[j]];
                    t.sort_unstable();
                    tris.push(t);
                    seen_by[j].push_back(i as u32);
                    stack.pop();
                    if let Some(&parent) = stack.last() {
                        // `q_i` was the front of the parent's queue and sees `q_j` now.
                        seen_by[parent as usize].pop_front();
                    }
                }
            }
        }
    }
    (edges, tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::mwt::lmt::Lmt;
    use trivolve_geom::generate;

    /// The old enumeration: every candidate pair's common neighbours, each
    /// triple checked for a point inside.
    fn by_lmt(ps: &PointSet, edges: Vec<(u32, u32)>) -> Vec<[u32; 3]> {
        let grid = Grid::new(ps, 2.0);
        Lmt::new(ps, &grid, edges).tris
    }

    /// Every pair with no point on its open segment, by brute force.
    fn brute_pairs(ps: &PointSet) -> Vec<(u32, u32)> {
        let n = ps.len() as u32;
        let mut out = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if !(0..n).any(|z| z != a && z != b && ps.on_segment(a, b, z)) {
                    out.push((a, b));
                }
            }
        }
        out
    }

    #[test]
    fn the_enumeration_finds_exactly_the_empty_pairs_and_triangles() {
        let mut sets: Vec<Vec<Point>> = Vec::new();
        for (n, seed) in [(3, 1), (8, 2), (40, 3), (90, 4)] {
            sets.push(generate::uniform(n, seed));
        }
        // Degenerate: a grid (many collinear triples, rays with several
        // points), a grid with a jittered row, points on a line plus one off it.
        let grid: Vec<Point> = (0..7).flat_map(|i| (0..6).map(move |j| Point::new(i as f64, j as f64))).collect();
        sets.push(grid.clone());
        let mut jittered = grid;
        for p in jittered.iter_mut().filter(|p| p.y == 2.0) {
            p.y += 0.25 * p.x / 7.0;
        }
        sets.push(jittered);
        let mut line: Vec<Point> = (0..6).map(|i| Point::new(i as f64, 2.0 * i as f64)).collect();
        line.push(Point::new(1.0, 5.0));
        sets.push(line);
        // Signed zeros: (-0, 2) and (0, 1) are on one vertical.
        sets.push(vec![Point::new(-0.0, 2.0), Point::new(0.0, 1.0), Point::new(0.0, 3.0), Point::new(1.0, 2.0)]);
        for pts in sets {
            let ps = PointSet::new(pts).unwrap().points;
            let found = empty_triangles(&ps, &|| false).unwrap();
            let pairs = brute_pairs(&ps);
            assert_eq!(found.edges, pairs, "{} points", ps.len());
            assert_eq!(found.tris, by_lmt(&ps, pairs), "{} points", ps.len());
            assert!(found.tris.iter().all(|t| ps.orient(t[0], t[1], t[2]) > 0.0 && t[0] < t[1].min(t[2])));
        }
    }

    #[test]
    fn a_stop_ends_the_enumeration_with_nothing() {
        let ps = PointSet::new(generate::uniform(30, 1)).unwrap().points;
        assert!(empty_triangles(&ps, &|| true).is_none());
    }
}
