//! Domains: a planar straight-line graph (required segments, an outer boundary
//! that need not be convex, holes) and its constrained Delaunay triangulation.
//!
//! A [`DomainSpec`] is what a user gives: segments between points of a
//! [`PointSet`], hole points (Triangle's convention: a hole eats the region
//! around its point up to the nearest segments) and whether the region is the
//! convex hull or only what the segments enclose. [`constrained_delaunay`]
//! turns it into a [`Triangulation`] that carries an `Arc<`[`Domain`]`>`: the
//! constrained edges (as split at the points lying on them) and the holes, so
//! operators can ask [`Triangulation::is_constrained`] in O(1) and
//! [`Triangulation::validate`] can check the mesh against its domain.
//!
//! The point set is the user's: no Steiner point is ever added. So two
//! segments that cross at a point interior to both are **refused**, naming
//! both, rather than split at their intersection (which would add a point
//! whose coordinates are not even representable in general). A point lying in
//! the interior of a segment splits it (the segment then passes through it).
//!
//! The triangulation itself is spade's `ConstrainedDelaunayTriangulation`:
//! spade decides with the adaptive exact predicates of crate `robust`
//! (`orient2d`, `incircle`), the same ones [`PointSet::orient`] uses, fed
//! with the coordinates scaled by the same exact power of two, so its
//! decisions are the ones ours would be. Removing the outside and the holes
//! (flood fill across unconstrained edges) and [`Triangulation::validate`] use our
//! own predicates.

use std::sync::Arc;

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};

use crate::triangulation::{build_adjacency, next, prev};
use crate::{Point, PointSet, Triangulation, ValidationError, NONE};

/// What a user asks for: the segments that must be edges and the holes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DomainSpec {
    /// Required edges, as pairs of point indices (into the [`PointSet`]).
    pub segments: Vec<[u32; 2]>,
    /// Hole points: the region around each, up to the nearest segments, is
    /// left out.
    pub holes: Vec<Point>,
    /// Which region the segments bound.
    pub fill: Fill,
}

/// Which region a [`DomainSpec`] covers (before its hole points are removed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Fill {
    /// Triangle's convention (its `.poly` without `-c`): what is reached from
    /// the convex hull without crossing a segment is outside.
    #[default]
    Enclosed,
    /// The whole convex hull: the segments are breaklines inside it (and the
    /// hull edges become constrained).
    ConvexHull,
    /// Polygons with holes (GeoJSON): the first `rings` segments are ring
    /// edges, the rest breaklines; a point is inside when a path to it from
    /// outside crosses ring edges an odd number of times (a ring edge given
    /// twice, shared by two polygons, is crossed twice). Hole points are
    /// derived for the removed regions enclosed by rings, so that
    /// [`Triangulation::validate`] can check them.
    EvenOdd {
        /// How many of [`DomainSpec::segments`], from the first, are ring edges.
        rings: usize,
    },
}

/// The constrained edges and holes of a triangulated domain, shared by every
/// triangulation of it. Segments are split at the points on them, stored as
/// `(min, max)` pairs, sorted; the per-vertex lists answer
/// [`Domain::is_constrained`] by scanning the few segments at one vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    segments: Vec<[u32; 2]>,
    holes: Vec<Point>,
    /// `neighbours[start[v]..start[v + 1]]`: the vertices joined to `v` by a segment.
    start: Vec<u32>,
    neighbours: Vec<u32>,
}

impl Domain {
    /// A domain of `points` vertices from edges that must be present (each
    /// a segment between two distinct vertices; duplicates are merged) and
    /// hole points. Checks only the indices; the geometry is checked when a
    /// triangulation is validated against it.
    pub fn new(points: usize, segments: &[[u32; 2]], holes: Vec<Point>) -> Result<Domain, DomainError> {
        let mut segs = Vec::with_capacity(segments.len());
        for (k, &[a, b]) in segments.iter().enumerate() {
            if let Some(&v) = [a, b].iter().find(|&&v| v as usize >= points) {
                return Err(DomainError::SegmentVertexOutOfRange { segment: k, vertex: v, points });
            }
            if a == b {
                return Err(DomainError::DegenerateSegment { segment: k, vertex: a });
            }
            segs.push([a.min(b), a.max(b)]);
        }
        segs.sort_unstable();
        segs.dedup();
        for (k, h) in holes.iter().enumerate() {
            if !h.x.is_finite() || !h.y.is_finite() {
                return Err(DomainError::HoleNotFinite { hole: k });
            }
        }
        let mut start = vec![0u32; points + 1];
        for &[a, b] in &segs {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for v in 0..points {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut neighbours = vec![0u32; 2 * segs.len()];
        for &[a, b] in &segs {
            neighbours[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            neighbours[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        Ok(Domain { segments: segs, holes, start, neighbours })
    }

    /// The constrained edges, `(min, max)`, sorted.
    pub fn segments(&self) -> &[[u32; 2]] {
        &self.segments
    }

    /// The hole points.
    pub fn holes(&self) -> &[Point] {
        &self.holes
    }

    /// Whether `a-b` (either order) is a constrained edge.
    #[inline]
    pub fn is_constrained(&self, a: u32, b: u32) -> bool {
        let a = a as usize;
        if a + 1 >= self.start.len() {
            return false;
        }
        self.neighbours[self.start[a] as usize..self.start[a + 1] as usize].contains(&b)
    }
}

/// Why a domain cannot be triangulated. Segment numbers are positions in
/// [`DomainSpec::segments`], vertex numbers are indices into the point set.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// A segment names a vertex index not below the number of points.
    #[error("segment {segment} names vertex {vertex}, but there are only {points} points")]
    SegmentVertexOutOfRange {
        /// The segment's position in [`DomainSpec::segments`].
        segment: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of points.
        points: usize,
    },
    /// A segment's two ends are the same vertex.
    #[error("segment {segment} joins vertex {vertex} to itself")]
    DegenerateSegment {
        /// The segment's position in [`DomainSpec::segments`].
        segment: usize,
        /// The vertex at both ends.
        vertex: u32,
    },
    /// Two segments cross at a point inside both; trivolve never adds a point to the user's set, so
    /// the crossing cannot become a vertex.
    #[error(
        "segment {first} ({}-{}) crosses segment {second} ({}-{}) at a point interior to both; \
         crossing segments are refused because no point is ever added to the user's point set",
        first_ends[0], first_ends[1], second_ends[0], second_ends[1]
    )]
    SegmentsCross {
        /// The first segment's position in [`DomainSpec::segments`].
        first: usize,
        /// Its two vertices.
        first_ends: [u32; 2],
        /// The second segment's position.
        second: usize,
        /// Its two vertices.
        second_ends: [u32; 2],
    },
    /// The constrained triangulation refused a segment as crossing an earlier one, though no
    /// earlier segment crosses it by the exact test (a near-crossing).
    #[error("segment {segment} ({}-{}) could not be inserted", ends[0], ends[1])]
    SegmentNotInserted {
        /// The segment's position in [`DomainSpec::segments`].
        segment: usize,
        /// Its two vertices.
        ends: [u32; 2],
    },
    /// A hole point's `x` or `y` is NaN or infinite.
    #[error("hole {hole} has a coordinate that is not a finite number")]
    HoleNotFinite {
        /// The hole's position in [`DomainSpec::holes`].
        hole: usize,
    },
    /// A hole point lies on a segment, so it marks no region on either side.
    #[error("hole {hole} ({x}, {y}) lies on segment {a}-{b}: it must lie inside the region it removes")]
    HoleOnSegment {
        /// The hole's position in [`DomainSpec::holes`].
        hole: usize,
        /// The hole point's `x`.
        x: f64,
        /// The hole point's `y`.
        y: f64,
        /// The segment's smaller endpoint (after splitting at the points on it).
        a: u32,
        /// The segment's larger endpoint.
        b: u32,
    },
    /// A hole point coincides with a point of the set.
    #[error("hole {hole} ({x}, {y}) lies on point {vertex}: it must lie inside the region it removes")]
    HoleOnVertex {
        /// The hole's position in [`DomainSpec::holes`].
        hole: usize,
        /// The hole point's `x`.
        x: f64,
        /// The hole point's `y`.
        y: f64,
        /// The point it lies on.
        vertex: u32,
    },
    /// A point of the set lies outside the region the domain keeps: every point must be a vertex of
    /// the mesh.
    #[error("point {point} ({x}, {y}) lies outside the domain (outside its boundary or inside a hole)")]
    PointOutsideDomain {
        /// The point's index.
        point: u32,
        /// Its `x`.
        x: f64,
        /// Its `y`.
        y: f64,
    },
    /// The domain keeps no region at all.
    #[error("no triangle is left: the segments enclose no region (or the holes remove all of it)")]
    Empty,
    /// A point has a coordinate whose magnitude the constrained triangulation (spade) refuses:
    /// nonzero but extremely close to zero, or enormous.
    #[error("point {point} has a coordinate too small or too large for the constrained triangulation")]
    CoordinateRange {
        /// The point's index.
        point: u32,
    },
    /// The constrained triangulation broke an invariant this crate relies on (a bug, not bad
    /// input); the text says which.
    #[error("internal error in the constrained triangulation: {0}")]
    Internal(String),
}

/// The constrained Delaunay triangulation of the domain `spec` over `points`:
/// every segment is an edge (split at the points on it), every other inner
/// edge is locally Delaunay, the region [`DomainSpec::fill`] leaves out and the
/// holes are removed. Every point must lie in the domain. Deterministic.
pub fn constrained_delaunay(points: &PointSet, spec: &DomainSpec) -> Result<Triangulation, DomainError> {
    let n = points.len();
    // Checks the indices before spade sees them.
    Domain::new(n, &spec.segments, spec.holes.clone())?;
    let vertices: Vec<Point2<f64>> = (0..n as u32)
        .map(|i| {
            let c = points.pred(i);
            Point2::new(c.x, c.y)
        })
        .collect();
    for (i, v) in vertices.iter().enumerate() {
        if spade::validate_vertex(v).is_err() {
            return Err(DomainError::CoordinateRange { point: i as u32 });
        }
    }
    let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::bulk_load_cdt(vertices, Vec::new())
            .map_err(|e| DomainError::Internal(format!("{e:?}")))?;
    if cdt.num_vertices() != n {
        return Err(DomainError::Internal("spade merged distinct points".into()));
    }
    let handles: Vec<_> = cdt.fixed_vertices().collect();
    for (k, &[a, b]) in spec.segments.iter().enumerate() {
        if a == b {
            continue;
        }
        let (ha, hb) = (handles[a as usize], handles[b as usize]);
        if cdt.exists_constraint(ha, hb) {
            continue;
        }
        if cdt.try_add_constraint(ha, hb).is_empty() {
            // Refused: it crosses a segment inserted before it. Name the first one.
            let partner = spec.segments[..k].iter().enumerate().find(|(_, s)| properly_cross(points, a, b, s[0], s[1]));
            return Err(match partner {
                Some((j, s)) => DomainError::SegmentsCross { first: j, first_ends: *s, second: k, second_ends: [a, b] },
                None => DomainError::SegmentNotInserted { segment: k, ends: [a, b] },
            });
        }
    }
    let mut tris = Vec::with_capacity(cdt.num_inner_faces());
    for face in cdt.inner_faces() {
        let [p, q, r] = face.vertices().map(|v| v.fix().index() as u32);
        if points.orient(p, q, r) <= 0.0 {
            return Err(DomainError::Internal(format!("face {p} {q} {r} is not counter-clockwise")));
        }
        tris.push([p, q, r]);
    }
    let mut constrained: Vec<[u32; 2]> = cdt
        .undirected_edges()
        .filter(|e| cdt.is_constraint_edge(e.fix()))
        .map(|e| {
            let [p, q] = e.vertices().map(|v| v.fix().index() as u32);
            [p.min(q), p.max(q)]
        })
        .collect();
    let adj = build_adjacency(&tris).map_err(|e| DomainError::Internal(e.to_string()))?;
    if spec.fill == Fill::ConvexHull {
        // The hull edges bound the region, so they are constrained too.
        for (t, a) in adj.iter().enumerate() {
            for i in 0..3 {
                if a[i] == NONE {
                    let (p, q) = (tris[t][next(i)], tris[t][prev(i)]);
                    constrained.push([p.min(q), p.max(q)]);
                }
            }
        }
    }
    let domain = Domain::new(n, &constrained, spec.holes.clone())?;

    // Flood fill across unconstrained edges: from the hull, and from each hole.
    let mut removed = vec![false; tris.len()];
    let mut stack = Vec::new();
    match spec.fill {
        Fill::ConvexHull => {}
        Fill::Enclosed => {
            for (t, a) in adj.iter().enumerate() {
                for i in 0..3 {
                    if a[i] == NONE && !domain.is_constrained(tris[t][next(i)], tris[t][prev(i)]) && !removed[t] {
                        removed[t] = true;
                        stack.push(t);
                    }
                }
            }
        }
        Fill::EvenOdd { rings } => {
            let outside =
                even_odd_outside(points, &tris, &adj, &domain, &spec.segments[..rings.min(spec.segments.len())]);
            removed.copy_from_slice(&outside);
        }
    }
    let mut holes = Vec::new();
    if let Fill::EvenOdd { .. } = spec.fill {
        holes = enclosed_hole_points(points, &tris, &adj, &domain, &removed)?;
    }
    for (h, &hole) in spec.holes.iter().enumerate() {
        if let Some(t) = locate_hole(points, &tris, &domain, h, hole)? {
            if !removed[t] {
                removed[t] = true;
                stack.push(t);
            }
        }
    }
    holes.extend_from_slice(&spec.holes);
    while let Some(t) = stack.pop() {
        for i in 0..3 {
            let u = adj[t][i];
            if u != NONE && !removed[u as usize] && !domain.is_constrained(tris[t][next(i)], tris[t][prev(i)]) {
                removed[u as usize] = true;
                stack.push(u as usize);
            }
        }
    }
    let kept: Vec<[u32; 3]> = tris.iter().zip(&removed).filter(|(_, &r)| !r).map(|(&t, _)| t).collect();
    if kept.is_empty() {
        return Err(DomainError::Empty);
    }
    let mut used = vec![false; n];
    for &v in kept.iter().flatten() {
        used[v as usize] = true;
    }
    if let Some(p) = used.iter().position(|&u| !u) {
        let pt = points.point(p as u32);
        return Err(DomainError::PointOutsideDomain { point: p as u32, x: pt.x, y: pt.y });
    }
    // Segments outside the region (a breakline in a hole) are dropped: they
    // bound nothing that is kept and are no edges of the mesh.
    let mut is_edge = std::collections::HashSet::new();
    for t in &kept {
        for i in 0..3 {
            let (p, q) = (t[next(i)], t[prev(i)]);
            is_edge.insert((p.min(q), p.max(q)));
        }
    }
    let constrained: Vec<[u32; 2]> =
        domain.segments().iter().copied().filter(|s| is_edge.contains(&(s[0], s[1]))).collect();
    let domain = Domain::new(n, &constrained, holes)?;
    let tri = Triangulation::from_triangles_trusted(points.clone(), kept)
        .map_err(|e| DomainError::Internal(e.to_string()))?
        .with_domain_trusted(Some(Arc::new(domain)));
    debug_assert_eq!(tri.validate(), Ok(()));
    Ok(tri)
}

/// The triangles outside polygons given by ring segments, by even-odd
/// parity: a breadth-first walk from a hull triangle, the parity flipping
/// across every constrained edge covered by an odd number of ring segments.
fn even_odd_outside(
    ps: &PointSet,
    tris: &[[u32; 3]],
    adj: &[[u32; 3]],
    domain: &Domain,
    rings: &[[u32; 2]],
) -> Vec<bool> {
    // Ring segments as the constrained pieces they were split into.
    let mut odd = std::collections::HashSet::new();
    for &[a, b] in rings {
        let mut cur = a;
        while cur != b {
            let nbrs = &domain.neighbours[domain.start[cur as usize] as usize..domain.start[cur as usize + 1] as usize];
            let step = nbrs.iter().copied().find(|&p| {
                p == b
                    || (ps.orient(a, b, p) == 0.0
                        && crate::predicates::strictly_between(ps.pred(cur), ps.pred(b), ps.pred(p)))
            });
            let Some(p) = step else { break };
            let key = (cur.min(p), cur.max(p));
            if !odd.remove(&key) {
                odd.insert(key);
            }
            cur = p;
        }
    }
    let mut outside = vec![true; tris.len()];
    let mut seen = vec![false; tris.len()];
    let mut queue = std::collections::VecDeque::new();
    for (t, a) in adj.iter().enumerate() {
        for i in 0..3 {
            if a[i] == NONE && !seen[t] {
                let (p, q) = (tris[t][next(i)], tris[t][prev(i)]);
                seen[t] = true;
                outside[t] = !odd.contains(&(p.min(q), p.max(q)));
                queue.push_back(t);
            }
        }
        if !queue.is_empty() {
            break;
        }
    }
    while let Some(t) = queue.pop_front() {
        for i in 0..3 {
            let u = adj[t][i];
            if u == NONE || seen[u as usize] {
                continue;
            }
            let (p, q) = (tris[t][next(i)], tris[t][prev(i)]);
            seen[u as usize] = true;
            outside[u as usize] = outside[t] ^ odd.contains(&(p.min(q), p.max(q)));
            queue.push_back(u as usize);
        }
    }
    outside
}

/// One point strictly inside each region of removed triangles (connected
/// across unconstrained edges) that is enclosed by segments, i.e. does not
/// reach the hull across an unconstrained edge: the holes a validator needs.
/// The point is a triangle's centroid, accepted only when the exact
/// orientation tests put it strictly inside.
fn enclosed_hole_points(
    ps: &PointSet,
    tris: &[[u32; 3]],
    adj: &[[u32; 3]],
    domain: &Domain,
    removed: &[bool],
) -> Result<Vec<Point>, DomainError> {
    let mut seen = vec![false; tris.len()];
    let mut holes = Vec::new();
    for s in 0..tris.len() {
        if !removed[s] || seen[s] {
            continue;
        }
        seen[s] = true;
        let mut stack = vec![s];
        let mut members = Vec::new();
        let mut reaches_hull = false;
        while let Some(t) = stack.pop() {
            members.push(t);
            for i in 0..3 {
                let u = adj[t][i];
                if domain.is_constrained(tris[t][next(i)], tris[t][prev(i)]) {
                    continue;
                }
                if u == NONE {
                    reaches_hull = true;
                } else if removed[u as usize] && !seen[u as usize] {
                    seen[u as usize] = true;
                    stack.push(u as usize);
                }
            }
        }
        if reaches_hull {
            continue;
        }
        let inside = members.iter().find_map(|&t| {
            let [a, b, c] = tris[t].map(|v| ps.point(v));
            let g = Point::new((a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0);
            let s = ps.pred_of(g);
            (0..3).all(|i| robust::orient2d(ps.pred(tris[t][next(i)]), ps.pred(tris[t][prev(i)]), s) > 0.0).then_some(g)
        });
        holes.push(inside.ok_or_else(|| DomainError::Internal("no interior point found for a hole".into()))?);
    }
    Ok(holes)
}

/// Whether `ab` and `cd` cross at a point interior to both (not at a shared
/// endpoint, not by collinear overlap, not with a point of one on the other:
/// those are split at the point, not refused).
fn properly_cross(ps: &PointSet, a: u32, b: u32, c: u32, d: u32) -> bool {
    let (o1, o2) = (ps.orient(a, b, c), ps.orient(a, b, d));
    let (o3, o4) = (ps.orient(c, d, a), ps.orient(c, d, b));
    o1 * o2 < 0.0 && o3 * o4 < 0.0
}

/// The triangle whose closure holds hole point `hole`, if any (`None` outside
/// the hull). A hole on a constrained segment or on a vertex is refused: it
/// would not say which side to remove.
fn locate_hole(
    ps: &PointSet,
    tris: &[[u32; 3]],
    domain: &Domain,
    h: usize,
    hole: Point,
) -> Result<Option<usize>, DomainError> {
    let s = ps.pred_of(hole);
    for (t, tri) in tris.iter().enumerate() {
        let o = [0, 1, 2].map(|i| robust::orient2d(ps.pred(tri[next(i)]), ps.pred(tri[prev(i)]), s));
        if o.iter().any(|&x| x < 0.0) {
            continue;
        }
        for i in 0..3 {
            let (p, q) = (tri[next(i)], tri[prev(i)]);
            let (cp, cq) = (ps.pred(p), ps.pred(q));
            if (cp.x == s.x && cp.y == s.y) || (cq.x == s.x && cq.y == s.y) {
                let v = if cp.x == s.x && cp.y == s.y { p } else { q };
                return Err(DomainError::HoleOnVertex { hole: h, x: hole.x, y: hole.y, vertex: v });
            }
            if o[i] == 0.0 && domain.is_constrained(p, q) {
                return Err(DomainError::HoleOnSegment { hole: h, x: hole.x, y: hole.y, a: p.min(q), b: p.max(q) });
            }
        }
        return Ok(Some(t));
    }
    Ok(None)
}

/// The counter-clockwise order of directions from `o`, starting at the
/// direction of `d0` (which comes first): exact, by half planes and orientation.
fn rel_cmp(
    o: robust::Coord<f64>,
    d0: robust::Coord<f64>,
    a: robust::Coord<f64>,
    b: robust::Coord<f64>,
) -> std::cmp::Ordering {
    let half = |p: robust::Coord<f64>| {
        let s = robust::orient2d(o, d0, p);
        if s > 0.0 {
            0u8
        } else if s < 0.0 {
            1
        } else {
            // On the line through d0: the same ray as d0 comes first, the
            // opposite one starts the second half. Decided by comparisons.
            let same = (p.x > o.x) == (d0.x > o.x)
                && (p.x < o.x) == (d0.x < o.x)
                && (p.y > o.y) == (d0.y > o.y)
                && (p.y < o.y) == (d0.y < o.y);
            if same {
                0
            } else {
                1
            }
        }
    };
    let (ha, hb) = (half(a), half(b));
    if ha != hb {
        return ha.cmp(&hb);
    }
    let s = robust::orient2d(o, a, b);
    if s > 0.0 {
        std::cmp::Ordering::Less
    } else if s < 0.0 {
        std::cmp::Ordering::Greater
    } else {
        std::cmp::Ordering::Equal
    }
}

/// Checks a triangulation of a domain (called by [`Triangulation::validate`]):
/// counter-clockwise triangles, symmetric adjacency, every point used, every
/// segment an edge, every boundary edge a segment, no triangle over a hole
/// point, the Euler characteristic `V - E + T = 2 C - L` (C components, L
/// boundary loops: each component a disk with holes), and at every vertex
/// fans that do not overlap (an inner vertex's fan winds once around it; the
/// fans at a boundary vertex, where a hole may touch the boundary, are
/// disjoint wedges). O(N + S + T * holes).
pub(crate) fn validate_domain(t: &Triangulation, domain: &Domain) -> Result<(), ValidationError> {
    let ps = t.points();
    let (tris, adj) = (t.triangles(), t.adjacency());
    let n = ps.len();
    if tris.is_empty() {
        return Err(ValidationError::NoTriangles);
    }
    for (k, tri) in tris.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
            return Err(ValidationError::VertexOutOfRange { tri: k, vertex: v, points: n });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(ValidationError::RepeatedVertex { tri: k, vertices: *tri });
        }
        if ps.orient(tri[0], tri[1], tri[2]) <= 0.0 {
            return Err(ValidationError::NotCounterClockwise { tri: k, vertices: *tri });
        }
    }
    if let Some(&[a, b]) = domain.segments().iter().find(|s| s[1] as usize >= n) {
        return Err(ValidationError::SegmentOutOfRange { a, b, points: n });
    }
    if adj.len() != tris.len() {
        return Err(ValidationError::AdjacencyAsymmetric { tri: adj.len().min(tris.len()), corner: 0 });
    }
    let mut boundary_out = vec![0u32; n];
    let mut half_edges = 0usize;
    let mut boundary = 0usize;
    let mut edges = std::collections::HashSet::with_capacity(2 * tris.len());
    for k in 0..tris.len() {
        for i in 0..3 {
            let (a, b) = (tris[k][next(i)], tris[k][prev(i)]);
            half_edges += 1;
            edges.insert((a.min(b), a.max(b)));
            let u = adj[k][i];
            if u == NONE {
                boundary += 1;
                boundary_out[a as usize] += 1;
                if !domain.is_constrained(a, b) {
                    return Err(ValidationError::BoundaryNotConstrained { a: a.min(b), b: a.max(b) });
                }
                continue;
            }
            let ok = (u as usize) < tris.len()
                && u as usize != k
                && (0..3).any(|j| {
                    adj[u as usize][j] == k as u32 && tris[u as usize][next(j)] == b && tris[u as usize][prev(j)] == a
                });
            if !ok {
                return Err(ValidationError::AdjacencyAsymmetric { tri: k, corner: i });
            }
        }
    }
    let num_edges = (half_edges + boundary) / 2;
    if edges.len() != num_edges {
        // Some vertex pair is the edge of triangles that are not adjacent.
        let mut seen = std::collections::HashSet::new();
        for tri in tris {
            for i in 0..3 {
                let (a, b) = (tri[next(i)], tri[prev(i)]);
                if !seen.insert((a, b)) {
                    return Err(ValidationError::EdgeOverused { a: a.min(b), b: a.max(b) });
                }
            }
        }
        return Err(ValidationError::EdgeOverused { a: 0, b: 0 });
    }
    for &[a, b] in domain.segments() {
        if !edges.contains(&(a, b)) {
            return Err(ValidationError::MissingConstraint { a, b });
        }
    }
    // Vertex -> incident triangles (counting sort).
    let mut start = vec![0u32; n + 1];
    for &v in tris.iter().flatten() {
        start[v as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut incident = vec![0u32; 3 * tris.len()];
    for (k, tri) in tris.iter().enumerate() {
        for &v in tri {
            incident[fill[v as usize] as usize] = k as u32;
            fill[v as usize] += 1;
        }
    }
    for v in 0..n {
        if start[v] == start[v + 1] {
            return Err(ValidationError::UnusedPoint { point: v as u32 });
        }
    }
    for v in 0..n as u32 {
        let around = &incident[start[v as usize] as usize..start[v as usize + 1] as usize];
        if boundary_out[v as usize] == 0 {
            t.check_fan(v, around[0], around.len() as u32, false)?;
        } else {
            check_boundary_fans(t, v, around)?;
        }
    }
    // No triangle covers a hole point (on its closure: a hole on an
    // unconstrained edge or a vertex would be inside the region too).
    for (h, &hole) in domain.holes().iter().enumerate() {
        let s = ps.pred_of(hole);
        for (k, tri) in tris.iter().enumerate() {
            if (0..3).all(|i| robust::orient2d(ps.pred(tri[next(i)]), ps.pred(tri[prev(i)]), s) >= 0.0) {
                return Err(ValidationError::TriangleInHole { tri: k, vertices: *tri, hole: h });
            }
        }
    }
    // Euler: components by adjacency, boundary loops by following each
    // boundary edge to the next one around its end vertex's fan.
    let mut comp = vec![false; tris.len()];
    let mut components = 0usize;
    for s in 0..tris.len() {
        if comp[s] {
            continue;
        }
        components += 1;
        comp[s] = true;
        let mut stack = vec![s];
        while let Some(k) = stack.pop() {
            for &u in &adj[k] {
                if u != NONE && !comp[u as usize] {
                    comp[u as usize] = true;
                    stack.push(u as usize);
                }
            }
        }
    }
    let loops = count_boundary_loops(t);
    let found = n as i64 - num_edges as i64 + tris.len() as i64;
    let expected = 2 * components as i64 - loops as i64;
    if found != expected {
        return Err(ValidationError::WrongEuler { found, expected, components, loops });
    }
    Ok(())
}

/// The corner of `tri` at vertex `v`.
fn corner(tris: &[[u32; 3]], tri: u32, v: u32) -> usize {
    tris[tri as usize].iter().position(|&x| x == v).unwrap_or(0)
}

/// At a vertex with boundary edges: its triangles form fans, each running
/// counter-clockwise from a boundary edge to a boundary edge; each fan must
/// turn monotonically (less than a full turn), the fans must hold every
/// triangle at `v`, and, in angular order, each fan must end before the next
/// one starts.
fn check_boundary_fans(t: &Triangulation, v: u32, around: &[u32]) -> Result<(), ValidationError> {
    let (tris, adj) = (t.triangles(), t.adjacency());
    let ps = t.points();
    let o = ps.pred(v);
    let overlap = Err(ValidationError::FansOverlap { vertex: v });
    // (start direction vertex, end direction vertex) per fan.
    let mut fans: Vec<(u32, u32)> = Vec::new();
    let mut count = 0usize;
    for &s in around {
        let i = corner(tris, s, v);
        // A fan starts where the clockwise side (v, tris[next(i)]) is on the boundary.
        if adj[s as usize][prev(i)] != NONE {
            continue;
        }
        let d0 = tris[s as usize][next(i)];
        let mut last = d0;
        let mut k = s;
        loop {
            count += 1;
            if count > around.len() {
                return Err(ValidationError::NonManifoldVertex { vertex: v });
            }
            let i = corner(tris, k, v);
            let q = tris[k as usize][prev(i)];
            if last != d0 && rel_cmp(o, ps.pred(d0), ps.pred(last), ps.pred(q)) != std::cmp::Ordering::Less {
                return overlap;
            }
            last = q;
            let u = adj[k as usize][next(i)];
            if u == NONE {
                break;
            }
            k = u;
        }
        fans.push((d0, last));
    }
    if count != around.len() {
        return Err(ValidationError::NonManifoldVertex { vertex: v });
    }
    if fans.len() > 1 {
        fans.sort_by(|x, y| crate::predicates::angle_cmp(o, ps.pred(x.0), ps.pred(y.0)));
        for w in 0..fans.len() {
            let (s0, e0) = fans[w];
            let (s1, _) = fans[(w + 1) % fans.len()];
            if rel_cmp(o, ps.pred(s0), ps.pred(e0), ps.pred(s1)) != std::cmp::Ordering::Less {
                return overlap;
            }
        }
    }
    Ok(())
}

/// The number of boundary loops: the boundaries of the bounded and unbounded
/// regions outside the mesh. Boundary half-edges (interior on their left)
/// are chained end to start; where several leave one vertex (a hole touching
/// the boundary or another hole there), the successor of `p -> q` is the one
/// reached first turning counter-clockwise from `q -> p`, through the outside,
/// so that each outside region gets its own loop.
fn count_boundary_loops(t: &Triangulation) -> usize {
    let (tris, adj) = (t.triangles(), t.adjacency());
    let ps = t.points();
    // Outgoing boundary half-edges per vertex, as (tri, corner).
    let mut out: std::collections::HashMap<u32, Vec<(u32, usize)>> = std::collections::HashMap::new();
    for k in 0..tris.len() {
        for i in 0..3 {
            if adj[k][i] == NONE {
                out.entry(tris[k][next(i)]).or_default().push((k as u32, i));
            }
        }
    }
    let mut visited = std::collections::HashSet::new();
    let mut loops = 0;
    for (k, a) in adj.iter().enumerate() {
        for (i, &u) in a.iter().enumerate() {
            if u != NONE || visited.contains(&(k as u32, i)) {
                continue;
            }
            loops += 1;
            let mut e = (k as u32, i);
            while visited.insert(e) {
                let (p, q) = (tris[e.0 as usize][next(e.1)], tris[e.0 as usize][prev(e.1)]);
                let Some(cands) = out.get(&q) else { break };
                let far = |c: &(u32, usize)| tris[c.0 as usize][prev(c.1)];
                let mut best = cands[0];
                for c in &cands[1..] {
                    if rel_cmp(ps.pred(q), ps.pred(p), ps.pred(far(c)), ps.pred(far(&best))) == std::cmp::Ordering::Less
                    {
                        best = *c;
                    }
                }
                e = best;
            }
        }
    }
    loops
}
