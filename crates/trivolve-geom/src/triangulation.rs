//! The triangulation data structure: flat arrays, O(1) flips, full validation.
//!
//! Triangle `t` has vertices `tris[t]` in counter-clockwise order and
//! `adj[t][i]`, the triangle across the edge *opposite corner* `i` (from
//! `tris[t][i+1]` to `tris[t][i+2]`), or [`NONE`] on the convex hull. An edge is
//! named by an [`EdgeRef`] (a triangle and a corner); an inner edge has two names,
//! one per side. Cloning is a `memcpy` of the two arrays; the points are shared.

use std::sync::Arc;

use crate::{Domain, PointSet};

/// The sentinel neighbour across a convex-hull edge.
pub const NONE: u32 = u32::MAX;

/// An edge, named from one of its triangles: the edge opposite `corner` of `tri`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EdgeRef {
    /// The triangle the edge is named from (an index into [`Triangulation::triangles`]).
    pub tri: u32,
    /// The corner of `tri` (0, 1 or 2) opposite the edge: the edge runs from
    /// `tris[tri][corner + 1]` to `tris[tri][corner + 2]`, counter-clockwise around `tri`.
    pub corner: u8,
}

impl EdgeRef {
    /// The edge opposite corner `corner` of triangle `tri`. Not checked: [`Triangulation::twin`]
    /// and the other accessors expect an edge of the triangulation at hand.
    pub const fn new(tri: u32, corner: u8) -> Self {
        EdgeRef { tri, corner }
    }

    /// A dense index of the half-edge, `3 * tri + corner`, for per-half-edge arrays.
    #[inline]
    pub fn index(self) -> usize {
        3 * self.tri as usize + self.corner as usize
    }
}

#[inline]
pub(crate) fn next(i: usize) -> usize {
    if i == 2 {
        0
    } else {
        i + 1
    }
}

#[inline]
pub(crate) fn prev(i: usize) -> usize {
    if i == 0 {
        2
    } else {
        i - 1
    }
}

/// Why an edge cannot be flipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FlipError {
    /// The triangle index is beyond the triangulation, or the corner is not 0, 1 or 2.
    #[error("edge {0:?} does not exist")]
    NoSuchEdge(EdgeRef),
    /// The edge has a triangle on one side only.
    #[error("edge {0:?} lies on the convex hull")]
    HullEdge(EdgeRef),
    /// The two triangles around the edge form a quadrilateral that is not strictly convex (a reflex
    /// or straight corner at `b` or `c`), so the other diagonal would leave it.
    #[error("the quadrilateral around edge {0:?} is not strictly convex")]
    NotConvex(EdgeRef),
    /// The edge is a constrained segment of the triangulation's domain: no
    /// operator may remove it.
    #[error("edge {0:?} is a constrained segment of the domain")]
    Constrained(EdgeRef),
}

/// The quadrilateral around an inner edge `b-c`, as `flip` would see it:
/// triangle `t = (a, b, c)` and triangle `u = (d, c, b)`, both counter-clockwise.
/// After the flip, `t = (a, b, d)` and `u = (d, c, a)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quad {
    /// The triangle on the left of `b -> c`, with corners `(a, b, c)`.
    pub t: u32,
    /// The triangle on the other side, with corners `(d, c, b)`.
    pub u: u32,
    /// The corner of `t` opposite the edge.
    pub a: u32,
    /// The edge's first endpoint (`t`'s corner after `a`).
    pub b: u32,
    /// The edge's second endpoint.
    pub c: u32,
    /// The corner of `u` opposite the edge.
    pub d: u32,
    /// The corner of `t` at `a` (the edge `b-c` is opposite it).
    pub ti: u8,
    /// The corner of `u` at `d`.
    pub uj: u8,
}

/// How [`Triangulation::walk_segment`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentWalk {
    /// The walk reached the far end.
    Completed,
    /// The visitor asked to stop.
    Stopped,
    /// The open segment passes through a vertex.
    ThroughVertex,
}

/// The first broken invariant found by [`Triangulation::validate`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ValidationError {
    /// A triangle names a vertex index not below the number of points.
    #[error("triangle {tri} names vertex {vertex}, but there are only {points} points")]
    VertexOutOfRange {
        /// The triangle's position in the list.
        tri: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of points in the set.
        points: usize,
    },
    /// A triangle has the same vertex at two corners.
    #[error("triangle {tri} repeats a vertex: {vertices:?}")]
    RepeatedVertex {
        /// The triangle's position in the list.
        tri: usize,
        /// Its three corners as given.
        vertices: [u32; 3],
    },
    /// A triangle's corners are clockwise or collinear (exact orientation test).
    #[error("triangle {tri} {vertices:?} is not counter-clockwise (or is degenerate)")]
    NotCounterClockwise {
        /// The triangle's position in the list.
        tri: usize,
        /// Its three corners as given.
        vertices: [u32; 3],
    },
    /// Triangle `tri` names a neighbour across the edge opposite `corner` that does not name it
    /// back across the same edge (or the two arrays differ in length).
    #[error("adjacency is not symmetric at triangle {tri}, corner {corner}")]
    AdjacencyAsymmetric {
        /// The triangle whose adjacency is wrong.
        tri: usize,
        /// The corner (0, 1 or 2) opposite the edge.
        corner: usize,
    },
    /// Three or more triangles share an edge, or two share it in the same direction.
    #[error("edge {a}-{b} belongs to more than two triangles")]
    EdgeOverused {
        /// The edge's smaller endpoint.
        a: u32,
        /// The edge's larger endpoint.
        b: u32,
    },
    /// The number of triangles is not Euler's `2 N - h - 2` for `N` points with `h` on the convex
    /// hull (collinear hull points included), so the triangles do not cover the hull exactly once.
    #[error("expected 2N - h - 2 = {expected} triangles (N = {points}, h = {hull}), found {found}")]
    WrongTriangleCount {
        /// `2 N - h - 2`.
        expected: usize,
        /// The number of triangles given.
        found: usize,
        /// `N`, the number of points.
        points: usize,
        /// `h`, the number of points on the convex hull.
        hull: usize,
    },
    /// A point is a corner of no triangle.
    #[error("point {point} is not a vertex of any triangle")]
    UnusedPoint {
        /// The unused point's index.
        point: u32,
    },
    /// The boundary edges of the triangles do not run along the convex hull (in order) at this
    /// vertex.
    #[error("the boundary does not match the convex hull at vertex {vertex}")]
    BoundaryNotHull {
        /// The first hull vertex where the boundary differs.
        vertex: u32,
    },
    /// Some triangle cannot be reached from triangle 0 through shared edges.
    #[error("the triangles are not connected (triangle {tri} cannot be reached)")]
    NotConnected {
        /// The first triangle not reached.
        tri: usize,
    },
    /// The triangles at a vertex form more than one fan (they touch there only at the point).
    #[error("the triangles around vertex {vertex} do not form one fan")]
    NonManifoldVertex {
        /// The vertex with several fans.
        vertex: u32,
    },
    /// The fan around an inner vertex winds around it more than once: some edges cross.
    #[error("edges cross: the triangles around vertex {vertex} wind {winding} times around it")]
    EdgesCross {
        /// The vertex whose fan was measured.
        vertex: u32,
        /// How many times the fan winds around it (1 for a valid mesh).
        winding: usize,
    },
    /// Two fans at a vertex of a domain's triangulation cover the same wedge around it (triangles
    /// overlap there).
    #[error("the triangles around boundary vertex {vertex} overlap")]
    FansOverlap {
        /// The vertex where the fans overlap.
        vertex: u32,
    },
    /// A constrained segment of the domain (split at the points on it) is not an edge of the mesh.
    #[error("constrained segment {a}-{b} is not an edge of the mesh")]
    MissingConstraint {
        /// The segment's smaller endpoint.
        a: u32,
        /// The segment's larger endpoint.
        b: u32,
    },
    /// An edge on the mesh's boundary is not a constrained segment: the mesh leaves its domain
    /// there.
    #[error("boundary edge {a}-{b} of the mesh is not a constrained segment (the mesh leaves its domain there)")]
    BoundaryNotConstrained {
        /// The edge's smaller endpoint.
        a: u32,
        /// The edge's larger endpoint.
        b: u32,
    },
    /// A triangle of a domain's triangulation contains a hole point, so it covers a region the
    /// domain removes.
    #[error("triangle {tri} {vertices:?} covers hole point {hole}")]
    TriangleInHole {
        /// The triangle's position in the list.
        tri: usize,
        /// Its three corners.
        vertices: [u32; 3],
        /// The hole point's position in [`Domain::holes`].
        hole: usize,
    },
    /// The mesh's Euler characteristic `V - E + T` differs from `2 C - L`, the value for `C`
    /// connected components with `L` boundary loops (one outer loop per component, one per hole):
    /// the triangles overlap or leave gaps.
    #[error(
        "Euler characteristic: V - E + T = {found}, but {components} component(s) with \
         {loops} boundary loop(s) need 2 C - L = {expected}"
    )]
    WrongEuler {
        /// `V - E + T` of the mesh.
        found: i64,
        /// `2 C - L`.
        expected: i64,
        /// `C`, the mesh's connected components.
        components: usize,
        /// `L`, its boundary loops.
        loops: usize,
    },
    /// A constrained segment of the domain names a vertex index not below the number of points.
    #[error("constrained segment {a}-{b} names a vertex beyond the {points} points")]
    SegmentOutOfRange {
        /// The segment's first endpoint.
        a: u32,
        /// The segment's second endpoint.
        b: u32,
        /// The number of points in the set.
        points: usize,
    },
    /// The triangle list is empty.
    #[error("the mesh has no triangle")]
    NoTriangles,
}

/// A triangulation of a [`PointSet`]: every point is a vertex and the
/// triangles cover its convex hull exactly.
///
/// ```
/// use trivolve_geom::{delaunay, Point, PointSet};
/// let set = PointSet::new(vec![
///     Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 1.0), Point::new(0.0, 1.0),
/// ]).unwrap().points;
/// let mut t = delaunay(&set);
/// assert_eq!(t.num_triangles(), 2);
/// let inner = t.inner_edges().next().unwrap();
/// t.flip(inner).unwrap();
/// t.validate().unwrap();
/// ```
#[derive(Clone, Debug)]
pub struct Triangulation {
    pub(crate) points: PointSet,
    tris: Vec<[u32; 3]>,
    adj: Vec<[u32; 3]>,
    /// The constrained segments and holes when this triangulates a domain
    /// (see [`crate::domain`]); `None` for the convex hull of a point set, so
    /// ordinary triangulations pay one null pointer and nothing else.
    domain: Option<Arc<Domain>>,
}

impl Triangulation {
    /// Assembles a triangulation from arrays the caller guarantees to be
    /// consistent (the builders of this crate). Not public: outside input goes
    /// through [`Triangulation::from_triangles`], which validates.
    /// The triangle and adjacency arrays, taken (the points and domain are dropped).
    pub(crate) fn into_arrays(self) -> (Vec<[u32; 3]>, Vec<[u32; 3]>) {
        (self.tris, self.adj)
    }

    pub(crate) fn from_parts(points: PointSet, tris: Vec<[u32; 3]>, adj: Vec<[u32; 3]>) -> Self {
        debug_assert_eq!(tris.len(), adj.len());
        Triangulation { points, tris, adj, domain: None }
    }

    /// Builds a triangulation from counter-clockwise triangles (vertex indices
    /// into `points`), computing the adjacency, and validates it.
    pub fn from_triangles(points: PointSet, tris: Vec<[u32; 3]>) -> Result<Self, ValidationError> {
        check_triangles(&points, &tris)?;
        let adj = build_adjacency(&tris)?;
        let t = Triangulation { points, tris, adj, domain: None };
        t.validate()?;
        Ok(t)
    }

    /// Builds the adjacency of triangles that the caller has produced itself
    /// and trusts (a crossover child, a checkpoint written by this program):
    /// only the edge structure is checked, not the geometry. Use
    /// [`Triangulation::from_triangles`] for anything from outside, or call
    /// [`Triangulation::validate`] when in doubt. The triangles keep their order
    /// and rotation, so the same input always gives the same arrays.
    pub fn from_triangles_trusted(points: PointSet, tris: Vec<[u32; 3]>) -> Result<Self, ValidationError> {
        let n = points.len();
        for (t, tri) in tris.iter().enumerate() {
            if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
                return Err(ValidationError::VertexOutOfRange { tri: t, vertex: v, points: n });
            }
        }
        let adj = build_adjacency(&tris)?;
        Ok(Triangulation { points, tris, adj, domain: None })
    }

    /// A triangulation made of whole triangles of other triangulations of the
    /// same points and of new triangles, in that order: for each
    /// `(source, keep)` the source's triangles with `keep[t]` set, in source
    /// order, then `new` as given. The result has the arrays
    /// [`Triangulation::from_triangles_trusted`] would build from the same
    /// triangles, but adjacency between two kept triangles of one source is
    /// taken from that source; only the edges around the new triangles and
    /// the hull are matched. So a crossover child costs O(kept + new) simple
    /// steps, not a bucket sort of every half-edge. The caller guarantees
    /// what `from_triangles_trusted` trusts: the pieces tile one
    /// triangulation (a kept-kept edge of one source is never an edge of a
    /// new triangle); the edge structure around the new triangles is checked.
    pub fn splice_trusted(
        points: PointSet,
        kept: &[(&Triangulation, &[bool])],
        new: Vec<[u32; 3]>,
    ) -> Result<Self, ValidationError> {
        let n = points.len();
        let total = kept.iter().map(|(_, keep)| keep.iter().filter(|&&k| k).count()).sum::<usize>() + new.len();
        let mut tris: Vec<[u32; 3]> = Vec::with_capacity(total);
        let mut adj: Vec<[u32; 3]> = Vec::with_capacity(total);
        // Half-edges whose partner is not known from a source: (low vertex,
        // high vertex, triangle, corner).
        let mut open: Vec<(u32, u32, u32, u8)> = Vec::new();
        let mut index = Vec::new();
        for (source, keep) in kept {
            debug_assert_eq!(keep.len(), source.tris.len());
            index.clear();
            let mut next_index = tris.len() as u32;
            index.extend(keep.iter().map(|&k| {
                if k {
                    next_index += 1;
                    next_index - 1
                } else {
                    NONE
                }
            }));
            for ((&tri, src), _) in source.tris.iter().zip(&source.adj).zip(keep.iter()).filter(|(_, k)| **k) {
                let new_t = tris.len() as u32;
                // NONE (a hull edge) is out of range of `index` too.
                let a = src.map(|u| index.get(u as usize).copied().unwrap_or(NONE));
                for (i, &mapped) in a.iter().enumerate() {
                    if mapped == NONE {
                        // A hull edge, or one whose other side is not kept.
                        let (p, q) = (tri[next(i)], tri[prev(i)]);
                        open.push((p.min(q), p.max(q), new_t, i as u8));
                    }
                }
                tris.push(tri);
                adj.push(a);
            }
        }
        for tri in new {
            if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
                return Err(ValidationError::VertexOutOfRange { tri: tris.len(), vertex: v, points: n });
            }
            let new_t = tris.len() as u32;
            for i in 0..3 {
                let (p, q) = (tri[next(i)], tri[prev(i)]);
                open.push((p.min(q), p.max(q), new_t, i as u8));
            }
            tris.push(tri);
            adj.push([NONE; 3]);
        }
        open.sort_unstable();
        let mut k = 0;
        while k < open.len() {
            let (lo, hi, t1, i1) = open[k];
            let mut end = k + 1;
            while end < open.len() && (open[end].0, open[end].1) == (lo, hi) {
                end += 1;
            }
            match end - k {
                1 => {}
                2 => {
                    let (_, _, t2, i2) = open[k + 1];
                    let (t1, i1, t2, i2) = (t1 as usize, i1 as usize, t2 as usize, i2 as usize);
                    if tris[t1][next(i1)] == tris[t2][next(i2)] {
                        return Err(ValidationError::AdjacencyAsymmetric { tri: t2, corner: i2 });
                    }
                    adj[t1][i1] = t2 as u32;
                    adj[t2][i2] = t1 as u32;
                }
                _ => return Err(ValidationError::EdgeOverused { a: lo, b: hi }),
            }
            k = end;
        }
        Ok(Triangulation { points, tris, adj, domain: None })
    }

    /// For every vertex, one triangle that has it as a corner.
    pub fn vertex_triangles(&self) -> Vec<u32> {
        let mut vt = vec![NONE; self.points.len()];
        for (t, tri) in self.tris.iter().enumerate() {
            for &v in tri {
                vt[v as usize] = t as u32;
            }
        }
        vt
    }

    /// Walks along the segment from vertex `a` to vertex `b` and calls `visit`
    /// with every edge the segment crosses, as `(tri, corner)` with its two
    /// endpoints, in order from `a`; `visit` returns `false` to stop early.
    /// `vertex_tris` is [`Triangulation::vertex_triangles`]. Returns
    /// [`SegmentWalk::ThroughVertex`] if the open segment passes through a
    /// vertex (it can then be no edge of any triangulation), otherwise whether
    /// the walk completed or was stopped.
    pub fn walk_segment(
        &self,
        vertex_tris: &[u32],
        a: u32,
        b: u32,
        visit: impl FnMut(EdgeRef, u32, u32) -> bool,
    ) -> SegmentWalk {
        self.walk_segment_from(vertex_tris[a as usize], a, b, visit)
    }

    /// [`Triangulation::walk_segment`] from `start`, any triangle with corner
    /// `a` (no vertex-to-triangle map needed: the cost is a's degree plus the
    /// crossed edges, independent of the mesh size).
    pub fn walk_segment_from(
        &self,
        start: u32,
        a: u32,
        b: u32,
        mut visit: impl FnMut(EdgeRef, u32, u32) -> bool,
    ) -> SegmentWalk {
        let ps = &self.points;
        // Find the triangle of a's fan whose wedge holds the direction of b:
        // start from the clockwise-most triangle (any one for an inner vertex)
        // and sweep counter-clockwise.
        let corner_of = |t: u32| self.tris[t as usize].iter().position(|&x| x == a).unwrap_or(0);
        let first = start;
        let mut t = first;
        for _ in 0..self.tris.len() {
            let u = self.adj[t as usize][prev(corner_of(t))];
            if u == NONE || u == first {
                break;
            }
            t = u;
        }
        let mut found = None;
        for _ in 0..=self.tris.len() {
            let i = corner_of(t);
            let tri = self.tris[t as usize];
            let (p, q) = (tri[next(i)], tri[prev(i)]);
            if p == b || q == b {
                return SegmentWalk::Completed;
            }
            let op = ps.orient(a, p, b);
            let oq = ps.orient(a, q, b);
            if op >= 0.0 && oq <= 0.0 {
                if op == 0.0 || oq == 0.0 {
                    // b lies beyond p (or q) in the same direction.
                    return SegmentWalk::ThroughVertex;
                }
                found = Some((t, i));
                break;
            }
            let u = self.adj[t as usize][next(i)];
            if u == NONE {
                break;
            }
            t = u;
        }
        let Some((mut t, i)) = found else {
            // b is outside every wedge at a: impossible for a vertex of this
            // triangulation; report it as blocked.
            return SegmentWalk::ThroughVertex;
        };
        // The crossed edge is opposite corner i: p (right of a->b) to q (left).
        let mut corner = i;
        loop {
            let tri = self.tris[t as usize];
            let (p, q) = (tri[next(corner)], tri[prev(corner)]);
            if !visit(EdgeRef::new(t, corner as u8), p, q) {
                return SegmentWalk::Stopped;
            }
            let u = self.adj[t as usize][corner];
            if u == NONE {
                return SegmentWalk::ThroughVertex;
            }
            let ua = self.adj[u as usize];
            let j = ua.iter().position(|&x| x == t).unwrap_or(0);
            let r = self.tris[u as usize][j];
            if r == b {
                return SegmentWalk::Completed;
            }
            let o = ps.orient(a, b, r);
            if o == 0.0 {
                return SegmentWalk::ThroughVertex;
            }
            // u = (r, q, p) counter-clockwise. If r is left of a->b the segment
            // leaves through p-r (opposite q's corner), else through r-q.
            let uv = self.tris[u as usize];
            let target = if o > 0.0 { q } else { p };
            corner = uv.iter().position(|&x| x == target).unwrap_or(0);
            t = u;
        }
    }

    /// The point set this triangulates, shared (cheaply cloned) with every triangulation of it.
    pub fn points(&self) -> &PointSet {
        &self.points
    }

    /// The domain this triangulates (constrained segments and holes), or
    /// `None` for a triangulation of the convex hull.
    pub fn domain(&self) -> Option<&Arc<Domain>> {
        self.domain.as_ref()
    }

    /// Whether edge `e` is a constrained segment of the domain (always false
    /// without a domain). O(1) for the handful of segments at a vertex.
    #[inline]
    pub fn is_constrained(&self, e: EdgeRef) -> bool {
        match &self.domain {
            None => false,
            Some(d) => {
                let (a, b) = self.edge_vertices(e);
                d.is_constrained(a, b)
            }
        }
    }

    /// Attaches `domain` (or none) without checking it: for triangles the
    /// caller produced from triangulations of that domain and trusts, as
    /// [`Triangulation::from_triangles_trusted`] trusts them (a crossover
    /// child, the builders of this crate). Call [`Triangulation::validate`]
    /// when in doubt, or use [`Triangulation::from_triangles_in_domain`].
    pub fn with_domain_trusted(mut self, domain: Option<Arc<Domain>>) -> Self {
        self.domain = domain;
        self
    }

    /// Builds a triangulation of a domain from counter-clockwise triangles,
    /// computing the adjacency, and validates it against the domain (every
    /// segment an edge, every boundary edge a segment, no triangle over a hole
    /// point; see [`Triangulation::validate`]).
    pub fn from_triangles_in_domain(
        points: PointSet,
        tris: Vec<[u32; 3]>,
        domain: Arc<Domain>,
    ) -> Result<Self, ValidationError> {
        let n = points.len();
        if let Some(&[a, b]) = domain.segments().iter().find(|s| s[0].max(s[1]) as usize >= n) {
            return Err(ValidationError::SegmentOutOfRange { a, b, points: n });
        }
        check_triangles(&points, &tris)?;
        let adj = build_adjacency(&tris)?;
        let t = Triangulation { points, tris, adj, domain: Some(domain) };
        t.validate()?;
        Ok(t)
    }

    /// Triangles as counter-clockwise vertex triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.tris
    }

    /// `adjacency()[t][i]`: the triangle across the edge opposite corner `i`
    /// of triangle `t`, or [`NONE`].
    pub fn adjacency(&self) -> &[[u32; 3]] {
        &self.adj
    }

    /// Number of triangles, `2 N - h - 2` for the convex hull of `N` points with `h` on the hull.
    pub fn num_triangles(&self) -> usize {
        self.tris.len()
    }

    /// Number of edges, hull edges included: `(3 T + h) / 2`.
    pub fn num_edges(&self) -> usize {
        (3 * self.tris.len() + self.hull_edge_count()) / 2
    }

    /// Number of convex-hull edges (equal to the number of points on the hull,
    /// collinear ones included).
    pub fn hull_edge_count(&self) -> usize {
        self.adj.iter().flatten().filter(|&&n| n == NONE).count()
    }

    /// The endpoints `(from, to)` of edge `e`, counter-clockwise as seen from `e.tri`.
    #[inline]
    pub fn edge_vertices(&self, e: EdgeRef) -> (u32, u32) {
        let t = &self.tris[e.tri as usize];
        let i = e.corner as usize;
        (t[next(i)], t[prev(i)])
    }

    /// The vertex opposite edge `e` in `e.tri`.
    #[inline]
    pub fn apex(&self, e: EdgeRef) -> u32 {
        self.tris[e.tri as usize][e.corner as usize]
    }

    /// The same edge named from the other side, or `None` on the hull.
    #[inline]
    pub fn twin(&self, e: EdgeRef) -> Option<EdgeRef> {
        let u = self.adj[e.tri as usize][e.corner as usize];
        if u == NONE {
            return None;
        }
        let j = self.adj[u as usize].iter().position(|&x| x == e.tri)?;
        Some(EdgeRef::new(u, j as u8))
    }

    /// Every edge once (hull edges included), named from the lower-numbered
    /// triangle, in a deterministic order.
    pub fn edges(&self) -> impl Iterator<Item = EdgeRef> + '_ {
        self.adj.iter().enumerate().flat_map(|(t, a)| {
            (0..3u8).filter_map(move |i| {
                let u = a[i as usize];
                (u == NONE || (t as u32) < u).then_some(EdgeRef::new(t as u32, i))
            })
        })
    }

    /// Every inner (flippable in principle) edge once.
    pub fn inner_edges(&self) -> impl Iterator<Item = EdgeRef> + '_ {
        self.adj.iter().enumerate().flat_map(|(t, a)| {
            (0..3u8).filter_map(move |i| {
                let u = a[i as usize];
                (u != NONE && (t as u32) < u).then_some(EdgeRef::new(t as u32, i))
            })
        })
    }

    /// The quadrilateral around inner edge `e`, whether or not it is convex.
    pub fn quad(&self, e: EdgeRef) -> Result<Quad, FlipError> {
        let t = e.tri as usize;
        if t >= self.tris.len() || e.corner > 2 {
            return Err(FlipError::NoSuchEdge(e));
        }
        let i = e.corner as usize;
        let u = self.adj[t][i];
        if u == NONE {
            return Err(FlipError::HullEdge(e));
        }
        let ua = &self.adj[u as usize];
        let j = if ua[0] == e.tri {
            0
        } else if ua[1] == e.tri {
            1
        } else {
            2
        };
        let tv = &self.tris[t];
        Ok(Quad {
            t: e.tri,
            u,
            a: tv[i],
            b: tv[next(i)],
            c: tv[prev(i)],
            d: self.tris[u as usize][j],
            ti: i as u8,
            uj: j as u8,
        })
    }

    /// Whether `e` can be flipped: an inner edge that is not a constrained
    /// segment, with a strictly convex quadrilateral.
    pub fn is_flippable(&self, e: EdgeRef) -> bool {
        self.quad(e).is_ok_and(|q| self.quad_is_convex(&q) && !self.quad_is_constrained(&q))
    }

    /// Whether the diagonal `b-c` of `q` is a constrained segment.
    #[inline]
    fn quad_is_constrained(&self, q: &Quad) -> bool {
        self.domain.as_ref().is_some_and(|d| d.is_constrained(q.b, q.c))
    }

    #[inline]
    pub(crate) fn quad_is_convex(&self, q: &Quad) -> bool {
        self.points.orient(q.a, q.b, q.d) > 0.0 && self.points.orient(q.d, q.c, q.a) > 0.0
    }

    /// Replaces inner edge `e` (`b-c`) by the other diagonal `a-d` of its
    /// quadrilateral, in O(1). Refused unless the quadrilateral is strictly
    /// convex, and for a constrained segment of the domain (so no flip ever
    /// removes one; a flip never changes the region the two triangles cover,
    /// so no flip leaves the domain either). Returns the new edge, named from
    /// `e.tri`. The two triangles keep their slots, so per-triangle arrays
    /// only need slots `t` and `u` updated.
    pub fn flip(&mut self, e: EdgeRef) -> Result<EdgeRef, FlipError> {
        let q = self.quad(e)?;
        if !self.quad_is_convex(&q) {
            return Err(FlipError::NotConvex(e));
        }
        if self.quad_is_constrained(&q) {
            return Err(FlipError::Constrained(e));
        }
        Ok(self.flip_quad_unchecked(&q))
    }

    /// Performs the flip of a quadrilateral already known to be convex.
    pub(crate) fn flip_quad_unchecked(&mut self, q: &Quad) -> EdgeRef {
        let (t, u) = (q.t as usize, q.u as usize);
        let (i, j) = (q.ti as usize, q.uj as usize);
        let t_a = self.adj[t][next(i)]; // across c-a
        let t_b = self.adj[t][prev(i)]; // across a-b
        let u_a = self.adj[u][next(j)]; // across b-d
        let u_b = self.adj[u][prev(j)]; // across d-c
        self.tris[t] = [q.a, q.b, q.d];
        self.adj[t] = [u_a, q.u, t_b];
        self.tris[u] = [q.d, q.c, q.a];
        self.adj[u] = [t_a, q.t, u_b];
        if u_a != NONE {
            self.replace_neighbour(u_a, q.u, q.t);
        }
        if t_a != NONE {
            self.replace_neighbour(t_a, q.t, q.u);
        }
        EdgeRef::new(q.t, 1)
    }

    #[inline]
    fn replace_neighbour(&mut self, tri: u32, old: u32, new: u32) {
        let a = &mut self.adj[tri as usize];
        if a[0] == old {
            a[0] = new;
        } else if a[1] == old {
            a[1] = new;
        } else {
            a[2] = new;
        }
    }

    /// The triangles as a canonical, order-independent list (each rotated to
    /// start at its smallest vertex, then sorted): equal for equal triangulations.
    pub fn canonical_triangles(&self) -> Vec<[u32; 3]> {
        let mut v: Vec<[u32; 3]> = self.tris.iter().map(|&t| rotate_min_first(t)).collect();
        v.sort_unstable();
        v
    }

    /// Every edge as `(min, max)` vertex pairs, sorted.
    pub fn edge_list(&self) -> Vec<(u32, u32)> {
        let mut v: Vec<(u32, u32)> = self
            .edges()
            .map(|e| {
                let (a, b) = self.edge_vertices(e);
                (a.min(b), a.max(b))
            })
            .collect();
        v.sort_unstable();
        v
    }

    /// Checks every invariant and names the first one broken: vertex indices,
    /// counter-clockwise (non-degenerate) triangles, symmetric adjacency, every
    /// point used, Euler's count 2N - h - 2, the boundary equal to the convex
    /// hull, connectivity, one fan per vertex, and that each inner vertex's fan
    /// winds around it exactly once (which, with the rest, rules out crossing
    /// edges: the mesh is then an embedding of a disk onto the hull).
    /// O(N) apart from the hull computation.
    ///
    /// A triangulation of a [`Domain`] is checked against the domain instead:
    /// every segment an edge, every boundary edge a segment, no triangle over
    /// a hole point, Euler's `V - E + T = 2 C - L` (components, boundary
    /// loops) and non-overlapping fans at every vertex (holes may touch the
    /// boundary at a vertex). Two components stacked over each other without
    /// a shared vertex are not detected.
    pub fn validate(&self) -> Result<(), ValidationError> {
        if let Some(domain) = &self.domain {
            return crate::domain::validate_domain(self, domain);
        }
        let n = self.points.len();
        let ps = &self.points;
        for (t, tri) in self.tris.iter().enumerate() {
            for &v in tri {
                if v as usize >= n {
                    return Err(ValidationError::VertexOutOfRange { tri: t, vertex: v, points: n });
                }
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(ValidationError::RepeatedVertex { tri: t, vertices: *tri });
            }
            if ps.orient(tri[0], tri[1], tri[2]) <= 0.0 {
                return Err(ValidationError::NotCounterClockwise { tri: t, vertices: *tri });
            }
        }
        if self.adj.len() != self.tris.len() {
            return Err(ValidationError::AdjacencyAsymmetric { tri: self.adj.len().min(self.tris.len()), corner: 0 });
        }
        for t in 0..self.tris.len() {
            for i in 0..3 {
                let u = self.adj[t][i];
                if u == NONE {
                    continue;
                }
                let (a, b) = (self.tris[t][next(i)], self.tris[t][prev(i)]);
                let ok = (u as usize) < self.tris.len()
                    && u as usize != t
                    && (0..3).any(|j| {
                        self.adj[u as usize][j] == t as u32
                            && self.tris[u as usize][next(j)] == b
                            && self.tris[u as usize][prev(j)] == a
                    });
                if !ok {
                    return Err(ValidationError::AdjacencyAsymmetric { tri: t, corner: i });
                }
            }
        }
        // Every point is used; fans are single and wind once.
        let mut incident = vec![0u32; n];
        let mut some_tri = vec![NONE; n];
        for (t, tri) in self.tris.iter().enumerate() {
            for &v in tri {
                incident[v as usize] += 1;
                some_tri[v as usize] = t as u32;
            }
        }
        if let Some(p) = incident.iter().position(|&c| c == 0) {
            return Err(ValidationError::UnusedPoint { point: p as u32 });
        }
        let hull = crate::hull::convex_hull(ps);
        let h = hull.len();
        let expected = 2 * n - h - 2;
        if self.tris.len() != expected {
            return Err(ValidationError::WrongTriangleCount { expected, found: self.tris.len(), points: n, hull: h });
        }
        self.check_boundary(&hull)?;
        self.check_connected()?;
        let mut on_boundary = vec![false; n];
        for &v in &hull {
            on_boundary[v as usize] = true;
        }
        for v in 0..n as u32 {
            self.check_fan(v, some_tri[v as usize], incident[v as usize], on_boundary[v as usize])?;
        }
        Ok(())
    }

    /// The boundary edges must be exactly the hull edges, in order.
    fn check_boundary(&self, hull: &[u32]) -> Result<(), ValidationError> {
        let n = self.points.len();
        let mut succ = vec![NONE; n];
        for (t, a) in self.adj.iter().enumerate() {
            for (i, &neighbour) in a.iter().enumerate() {
                if neighbour == NONE {
                    let from = self.tris[t][next(i)];
                    let to = self.tris[t][prev(i)];
                    if succ[from as usize] != NONE {
                        return Err(ValidationError::BoundaryNotHull { vertex: from });
                    }
                    succ[from as usize] = to;
                }
            }
        }
        for k in 0..hull.len() {
            let (v, w) = (hull[k], hull[(k + 1) % hull.len()]);
            if succ[v as usize] != w {
                return Err(ValidationError::BoundaryNotHull { vertex: v });
            }
        }
        Ok(())
    }

    fn check_connected(&self) -> Result<(), ValidationError> {
        let mut seen = vec![false; self.tris.len()];
        let mut stack = vec![0usize];
        seen[0] = true;
        while let Some(t) = stack.pop() {
            for &u in &self.adj[t] {
                if u != NONE && !seen[u as usize] {
                    seen[u as usize] = true;
                    stack.push(u as usize);
                }
            }
        }
        match seen.iter().position(|&s| !s) {
            Some(tri) => Err(ValidationError::NotConnected { tri }),
            None => Ok(()),
        }
    }

    /// Walks the fan of `v` from `start` and checks it is one fan holding all
    /// `incident` triangles; for an inner vertex, that it winds around `v` once.
    pub(crate) fn check_fan(&self, v: u32, start: u32, incident: u32, boundary: bool) -> Result<(), ValidationError> {
        let corner_of = |t: u32| self.tris[t as usize].iter().position(|&x| x == v).unwrap_or(0);
        // Rotate counter-clockwise around v: across the edge from v to the
        // next vertex... the edge opposite corner prev(i) is (v, tris[next(i)]).
        let mut count = 0u32;
        let mut t = start;
        let mut crossings = 0usize;
        let o = self.points.pred(v);
        loop {
            count += 1;
            if count > incident {
                return Err(ValidationError::NonManifoldVertex { vertex: v });
            }
            let i = corner_of(t);
            let tri = self.tris[t as usize];
            // In a counter-clockwise triangle (v, p, q), the turn from p to q
            // around v is counter-clockwise; count how often it passes +x.
            let p = self.points.pred(tri[next(i)]);
            let q = self.points.pred(tri[prev(i)]);
            if crate::predicates::half_plane(o, p) == 1 && crate::predicates::half_plane(o, q) == 0 {
                crossings += 1;
            }
            // The next triangle counter-clockwise shares edge (v, q): opposite corner next(i).
            let u = self.adj[t as usize][next(i)];
            if u == NONE || u == start {
                if u == NONE && !boundary {
                    return Err(ValidationError::NonManifoldVertex { vertex: v });
                }
                break;
            }
            t = u;
        }
        if boundary {
            // Walk the other way to count the triangles on the far side of start.
            let mut t = start;
            loop {
                let i = corner_of(t);
                let u = self.adj[t as usize][prev(i)];
                if u == NONE {
                    break;
                }
                count += 1;
                if count > incident {
                    return Err(ValidationError::NonManifoldVertex { vertex: v });
                }
                t = u;
            }
        }
        if count != incident {
            return Err(ValidationError::NonManifoldVertex { vertex: v });
        }
        // A boundary vertex's fan lies inside the hull's angle at v (at most pi)
        // and every step turns less than pi, so it cannot wrap; an inner one must
        // wind exactly once.
        if !boundary && crossings != 1 {
            return Err(ValidationError::EdgesCross { vertex: v, winding: crossings });
        }
        Ok(())
    }
}

pub(crate) fn rotate_min_first(t: [u32; 3]) -> [u32; 3] {
    if t[0] <= t[1] && t[0] <= t[2] {
        t
    } else if t[1] <= t[2] {
        [t[1], t[2], t[0]]
    } else {
        [t[2], t[0], t[1]]
    }
}

/// Each triangle's own checks, before any adjacency: corners in range,
/// distinct, counter-clockwise (a clockwise triangle would otherwise be
/// reported as an asymmetric neighbour).
fn check_triangles(points: &PointSet, tris: &[[u32; 3]]) -> Result<(), ValidationError> {
    let n = points.len();
    for (t, tri) in tris.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
            return Err(ValidationError::VertexOutOfRange { tri: t, vertex: v, points: n });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(ValidationError::RepeatedVertex { tri: t, vertices: *tri });
        }
        if points.orient(tri[0], tri[1], tri[2]) <= 0.0 {
            return Err(ValidationError::NotCounterClockwise { tri: t, vertices: *tri });
        }
    }
    Ok(())
}

/// Adjacency from triangles by matching each directed edge with its reverse.
/// Half-edges are bucketed by their smaller endpoint (a counting sort, O(n)),
/// and matched within each bucket, which holds about six entries.
pub(crate) fn build_adjacency(tris: &[[u32; 3]]) -> Result<Vec<[u32; 3]>, ValidationError> {
    let nv = tris.iter().flatten().copied().max().map_or(0, |m| m as usize + 1);
    let mut start = vec![0u32; nv + 1];
    for tri in tris {
        for i in 0..3 {
            let lo = tri[next(i)].min(tri[prev(i)]);
            start[lo as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    // (other endpoint, half-edge) per bucket.
    let mut bucket = vec![(0u32, 0u32); 3 * tris.len()];
    for (t, tri) in tris.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (tri[next(i)], tri[prev(i)]);
            let slot = &mut fill[a.min(b) as usize];
            bucket[*slot as usize] = (a.max(b), (3 * t + i) as u32);
            *slot += 1;
        }
    }
    let mut adj = vec![[NONE; 3]; tris.len()];
    for lo in 0..nv {
        let entries = &bucket[start[lo] as usize..start[lo + 1] as usize];
        for (k, &(hi, h1)) in entries.iter().enumerate() {
            let (t1, i1) = (h1 as usize / 3, h1 as usize % 3);
            let mut partner = None;
            for &(hi2, h2) in &entries[k + 1..] {
                if hi2 == hi {
                    if partner.is_some() {
                        return Err(ValidationError::EdgeOverused { a: lo as u32, b: hi });
                    }
                    partner = Some(h2);
                }
            }
            let Some(h2) = partner else { continue };
            let (t2, i2) = (h2 as usize / 3, h2 as usize % 3);
            if adj[t1][i1] != NONE {
                // Already matched from an earlier entry: a third use of the edge.
                return Err(ValidationError::EdgeOverused { a: lo as u32, b: hi });
            }
            // Opposite directions, or the two triangles overlap.
            if tris[t1][next(i1)] == tris[t2][next(i2)] {
                return Err(ValidationError::AdjacencyAsymmetric { tri: t2, corner: i2 });
            }
            adj[t1][i1] = t2 as u32;
            adj[t2][i2] = t1 as u32;
        }
    }
    Ok(adj)
}
