//! Building a triangulation from an edge set (what the crossover produces).

use crate::predicates::angle_cmp;
use crate::{PointSet, Triangulation, ValidationError};

/// Why an edge set is not a triangulation.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FromEdgesError {
    /// An edge names a vertex index not below the number of points.
    #[error("edge {edge} names vertex {vertex}, but there are only {points} points")]
    VertexOutOfRange {
        /// The edge's position in the list.
        edge: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of points.
        points: usize,
    },
    /// An edge joins a vertex to itself.
    #[error("edge {edge} joins vertex {vertex} to itself")]
    SelfLoop {
        /// The edge's position in the list.
        edge: usize,
        /// The vertex at both ends.
        vertex: u32,
    },
    /// Two edges leave a vertex in the same direction (collinear, overlapping).
    #[error("edges {a}-{b} and {a}-{c} overlap (they leave {a} in the same direction)")]
    Overlap {
        /// The vertex they share.
        a: u32,
        /// The far end of one edge.
        b: u32,
        /// The far end of the other.
        c: u32,
    },
    /// Two edges cross at a point inside both; each is given as its `(a, b)` vertex pair.
    #[error("edges {0:?} and {1:?} cross")]
    Crossing((u32, u32), (u32, u32)),
    /// The edges leave a face that is not a triangle: too few edges for a triangulation.
    #[error("the edges are incomplete: a face with {} sides remains ({})", face.len(), fmt_face(face))]
    Incomplete {
        /// The face's vertices in order (the message shows the first twelve).
        face: Vec<u32>,
    },
    /// The edges are planar and bound only triangles, but the triangles fail
    /// [`Triangulation::validate`].
    #[error("the edges do not form a triangulation: {0}")]
    Invalid(ValidationError),
}

fn fmt_face(face: &[u32]) -> String {
    let shown: Vec<String> = face.iter().take(12).map(|v| v.to_string()).collect();
    let more = if face.len() > 12 { ", ..." } else { "" };
    format!("vertices {}{more}", shown.join(", "))
}

/// Edge sets up to this size get a brute-force search for the crossing pair
/// when validation fails, so the error can name it.
const CROSSING_SEARCH_LIMIT: usize = 20_000;

impl Triangulation {
    /// Builds the triangulation whose edges are exactly `edges` (vertex pairs
    /// in any order and direction; repeats are ignored). The set must be
    /// planar and complete: every bounded face a triangle, the hull covered.
    pub fn from_edges(points: PointSet, edges: &[(u32, u32)]) -> Result<Triangulation, FromEdgesError> {
        let n = points.len();
        let mut list: Vec<(u32, u32)> = Vec::with_capacity(edges.len());
        for (k, &(a, b)) in edges.iter().enumerate() {
            for v in [a, b] {
                if v as usize >= n {
                    return Err(FromEdgesError::VertexOutOfRange { edge: k, vertex: v, points: n });
                }
            }
            if a == b {
                return Err(FromEdgesError::SelfLoop { edge: k, vertex: a });
            }
            list.push((a.min(b), a.max(b)));
        }
        list.sort_unstable();
        list.dedup();

        // Neighbours of each vertex, in counter-clockwise angular order (CSR).
        let mut degree = vec![0u32; n + 1];
        for &(a, b) in &list {
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
        let mut start = vec![0usize; n + 1];
        for v in 0..n {
            start[v + 1] = start[v] + degree[v] as usize;
        }
        let mut fill = start.clone();
        let mut nbr = vec![0u32; start[n]];
        for &(a, b) in &list {
            nbr[fill[a as usize]] = b;
            fill[a as usize] += 1;
            nbr[fill[b as usize]] = a;
            fill[b as usize] += 1;
        }
        for v in 0..n {
            let o = points.pred(v as u32);
            let slice = &mut nbr[start[v]..start[v + 1]];
            slice.sort_unstable_by(|&a, &b| angle_cmp(o, points.pred(a), points.pred(b)));
            for w in slice.windows(2) {
                if angle_cmp(o, points.pred(w[0]), points.pred(w[1])).is_eq() {
                    return Err(FromEdgesError::Overlap { a: v as u32, b: w[0], c: w[1] });
                }
            }
        }
        // Position of u in v's angular list, through a per-vertex list sorted by id.
        let mut by_id: Vec<(u32, u32)> = Vec::with_capacity(nbr.len());
        for v in 0..n {
            let base = by_id.len();
            by_id.extend((start[v]..start[v + 1]).map(|h| (nbr[h], (h - start[v]) as u32)));
            by_id[base..].sort_unstable();
        }
        let position = |v: usize, u: u32| -> usize {
            let s = &by_id[start[v]..start[v + 1]];
            match s.binary_search_by_key(&u, |&(w, _)| w) {
                Ok(k) => s[k].1 as usize,
                Err(_) => 0,
            }
        };
        let origin: Vec<u32> = (0..n).flat_map(|v| std::iter::repeat_n(v as u32, degree[v] as usize)).collect();
        // Trace the faces: after u -> v, the face on the left continues with the
        // edge from v that comes just before u in counter-clockwise order.
        // The outer face: at the lexicographically smallest point every other
        // point lies in directions (-90, 90] degrees, so the outer face is the
        // gap that contains the direction of -x: it lies left of the edge to the
        // last neighbour in the upper half plane (or the last one, if none is).
        let p0 = (0..n)
            .min_by(|&a, &b| {
                let (pa, pb) = (points.point(a as u32), points.point(b as u32));
                pa.x.total_cmp(&pb.x).then(pa.y.total_cmp(&pb.y))
            })
            .unwrap_or(0);
        if degree[p0] == 0 {
            return Err(FromEdgesError::Invalid(ValidationError::UnusedPoint { point: p0 as u32 }));
        }
        let o = points.pred(p0 as u32);
        let upper = (start[p0]..start[p0 + 1]).rfind(|&h| crate::predicates::half_plane(o, points.pred(nbr[h])) == 0);
        let outer_h = upper.unwrap_or(start[p0 + 1] - 1);

        let mut used = vec![false; nbr.len()];
        let mut tris: Vec<[u32; 3]> = Vec::with_capacity(2 * n);
        let mut face: Vec<u32> = Vec::new();
        for h0 in 0..nbr.len() {
            if used[h0] {
                continue;
            }
            face.clear();
            let mut h = h0;
            let mut outer = false;
            while !used[h] {
                used[h] = true;
                outer |= h == outer_h;
                let (u, v) = (origin[h], nbr[h]);
                face.push(u);
                let k = position(v as usize, u);
                let deg = degree[v as usize] as usize;
                h = start[v as usize] + (k + deg - 1) % deg;
            }
            if outer {
                continue;
            }
            if face.len() == 3 && points.orient(face[0], face[1], face[2]) > 0.0 {
                tris.push([face[0], face[1], face[2]]);
            } else if face.len() > 3 && list.len() < 3 * n - 3 - crate::hull::convex_hull(&points).len() {
                return Err(FromEdgesError::Incomplete { face: face.clone() });
            } else {
                return Err(crossing_or(
                    &points,
                    &list,
                    ValidationError::NotCounterClockwise {
                        tri: tris.len(),
                        vertices: [face[0], face[1 % face.len()], face[2 % face.len()]],
                    },
                ));
            }
        }
        Triangulation::from_triangles(points.clone(), tris).map_err(|e| crossing_or(&points, &list, e))
    }
}

fn crossing_or(ps: &PointSet, list: &[(u32, u32)], e: ValidationError) -> FromEdgesError {
    if list.len() <= CROSSING_SEARCH_LIMIT {
        if let Some((p, q)) = find_crossing(ps, list) {
            return FromEdgesError::Crossing(p, q);
        }
    }
    FromEdgesError::Invalid(e)
}

fn find_crossing(ps: &PointSet, list: &[(u32, u32)]) -> Option<((u32, u32), (u32, u32))> {
    for (i, &(a, b)) in list.iter().enumerate() {
        for &(c, d) in &list[i + 1..] {
            if ps.segments_cross(a, b, c, d) {
                return Some(((a, b), (c, d)));
            }
        }
    }
    None
}
