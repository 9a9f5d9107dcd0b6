//! The LMT-skeleton (Dickerson & Montague): edges that are in every locally
//! minimal triangulation built from the candidate edges, hence in every
//! minimum weight triangulation.
//!
//! 1. Every *empty triangle* of the candidate graph is listed (three
//!    candidate edges, counter-clockwise, no point strictly inside; no point
//!    can lie on a side, since candidates hold no point).
//! 2. An edge `e` survives while some alive triangle on its left and some on
//!    its right make it *locally minimal*: their union is not a strictly
//!    convex quadrilateral, or `e` is not longer than the other diagonal
//!    (exact comparison). An edge with no such pair is in no locally minimal
//!    triangulation: it is marked impossible and its triangles die, which
//!    re-queues their other edges. Hull edges are kept from the start.
//! 3. A surviving edge that no surviving edge crosses is *certain*: every
//!    triangulation made of surviving edges contains it (it is a valid
//!    segment, so a triangulation without it has an edge crossing it).
//!
//! The minimum weight triangulation is locally minimal and made of candidate
//! edges, so its triangles stay alive and its edges survive; the certain
//! edges are in it. The surviving edges and alive triangles are also what the
//! exact face solvers build from.

use rayon::prelude::*;
use trivolve_geom::{convex_hull, PointSet};

use crate::exact::{orient_filter, Metric};
use crate::grid::Grid;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Status {
    Possible,
    Certain,
    Impossible,
}

/// The candidate graph with its empty triangles and the skeleton.
pub(crate) struct Lmt<'a> {
    pub ps: &'a PointSet,
    grid: &'a Grid,
    /// Candidate edges `(a, b)`, `a < b`, sorted.
    pub edges: Vec<(u32, u32)>,
    pub status: Vec<Status>,
    /// CSR adjacency: the neighbours of `v` (by increasing id) and their edge ids.
    adj_start: Vec<u32>,
    adj: Vec<(u32, u32)>,
    /// The empty triangles of the candidate graph, counter-clockwise.
    pub tris: Vec<[u32; 3]>,
    /// The edge ids of each triangle's sides: side `k` joins corners `k` and `k + 1`.
    pub tri_edges: Vec<[u32; 3]>,
    /// False once one of its edges is impossible.
    pub tri_alive: Vec<bool>,
    /// CSR per half-edge `2 e + side` (side 0: left of `a -> b`, 1: right):
    /// the triangles on that side.
    side_start: Vec<u32>,
    side: Vec<u32>,
}

impl<'a> Lmt<'a> {
    /// The candidate graph of `edges` with its empty triangles, found by
    /// merging the neighbour lists of each edge's ends (for a sparse graph:
    /// about the edges times the degree).
    pub(crate) fn new(ps: &'a PointSet, grid: &'a Grid, edges: Vec<(u32, u32)>) -> Lmt<'a> {
        let mut lmt = Lmt::graph(ps, grid, edges);
        let (tris, tri_edges) = lmt.find_triangles();
        lmt.set_triangles(tris, tri_edges);
        lmt
    }

    /// The candidate graph of every empty pair with every empty triangle
    /// (module `mwt::empty`, which lists them sorted as [`Lmt::new`] would);
    /// `None` if a triangle's side is not among the pairs (never, when both
    /// come from one enumeration).
    #[cfg(feature = "exact")]
    pub(crate) fn with_empty_triangles(
        ps: &'a PointSet,
        grid: &'a Grid,
        found: super::empty::EmptyTriangles,
    ) -> Option<Lmt<'a>> {
        let mut lmt = Lmt::graph(ps, grid, found.edges);
        let this = &lmt;
        let tri_edges: Option<Vec<[u32; 3]>> = found
            .tris
            .par_iter()
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| this.edge_id(t[k], t[(k + 1) % 3]));
                Some([a?, b?, c?])
            })
            .collect();
        lmt.set_triangles(found.tris, tri_edges?);
        Some(lmt)
    }

    /// The graph of `edges` (adjacency lists), without triangles yet.
    fn graph(ps: &'a PointSet, grid: &'a Grid, edges: Vec<(u32, u32)>) -> Lmt<'a> {
        let n = ps.len();
        let mut deg = vec![0u32; n + 1];
        for &(a, b) in &edges {
            deg[a as usize + 1] += 1;
            deg[b as usize + 1] += 1;
        }
        for v in 0..n {
            deg[v + 1] += deg[v];
        }
        let adj_start = deg;
        let mut fill = adj_start.clone();
        let mut adj = vec![(0u32, 0u32); 2 * edges.len()];
        for (id, &(a, b)) in edges.iter().enumerate() {
            adj[fill[a as usize] as usize] = (b, id as u32);
            fill[a as usize] += 1;
            adj[fill[b as usize] as usize] = (a, id as u32);
            fill[b as usize] += 1;
        }
        for v in 0..n {
            adj[adj_start[v] as usize..adj_start[v + 1] as usize].sort_unstable();
        }
        Lmt {
            ps,
            grid,
            status: vec![Status::Possible; edges.len()],
            edges,
            adj_start,
            adj,
            tris: Vec::new(),
            tri_edges: Vec::new(),
            tri_alive: Vec::new(),
            side_start: Vec::new(),
            side: Vec::new(),
        }
    }

    /// The neighbours of `v` in the candidate graph, by id, with edge ids.
    #[inline]
    pub(crate) fn neighbours(&self, v: u32) -> &[(u32, u32)] {
        &self.adj[self.adj_start[v as usize] as usize..self.adj_start[v as usize + 1] as usize]
    }

    /// The id of candidate edge `ab`, if it is one.
    #[inline]
    pub(crate) fn edge_id(&self, a: u32, b: u32) -> Option<u32> {
        let nb = self.neighbours(a);
        nb.binary_search_by_key(&b, |&(w, _)| w).ok().map(|k| nb[k].1)
    }

    /// The alive empty triangles on the left of directed `a -> b`, by their apex.
    pub(crate) fn apexes_left_of(&self, a: u32, b: u32) -> impl Iterator<Item = u32> + '_ {
        let found = self.edge_id(a, b).map(|e| 2 * e as usize + usize::from(a > b));
        let range = match found {
            Some(h) => self.side_start[h] as usize..self.side_start[h + 1] as usize,
            None => 0..0,
        };
        self.side[range].iter().filter(|&&t| self.tri_alive[t as usize]).map(move |&t| {
            let tv = self.tris[t as usize];
            tv.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
        })
    }

    /// The empty triangles of the graph with their sides' edge ids.
    fn find_triangles(&self) -> (Vec<[u32; 3]>, Vec<[u32; 3]>) {
        let ps = self.ps;
        let this = self;
        // Each triangle with the edge ids of its sides (in its own order).
        // Per block of edges (in order, so the result is deterministic).
        const BLOCK: usize = 2048;
        let blocks = this.edges.len().div_ceil(BLOCK);
        type Block = (Vec<[u32; 3]>, Vec<[u32; 3]>);
        let per_block: Vec<Block> = (0..blocks)
            .into_par_iter()
            .map(|blk| {
                let mut tv = Vec::new();
                let mut te = Vec::new();
                for id in blk * BLOCK..((blk + 1) * BLOCK).min(this.edges.len()) {
                    let (a, b) = this.edges[id];
                    let (na, nb) = (this.neighbours(a), this.neighbours(b));
                    // Common neighbours c > b, by merging the two sorted lists.
                    let (mut i, mut j) = (na.partition_point(|&(w, _)| w <= b), nb.partition_point(|&(w, _)| w <= b));
                    while i < na.len() && j < nb.len() {
                        let (x, y) = (na[i].0, nb[j].0);
                        if x < y {
                            i += 1;
                        } else if y < x {
                            j += 1;
                        } else {
                            let o = ps.orient(a, b, x);
                            if o != 0.0 {
                                let (eax, ebx, eab) = (na[i].1, nb[j].1, id as u32);
                                let (t, es) =
                                    if o > 0.0 { ([a, b, x], [eab, ebx, eax]) } else { ([a, x, b], [eax, ebx, eab]) };
                                if is_empty(ps, this.grid, t) {
                                    tv.push(t);
                                    te.push(es);
                                }
                            }
                            i += 1;
                            j += 1;
                        }
                    }
                }
                (tv, te)
            })
            .collect();
        let total: usize = per_block.iter().map(|b| b.0.len()).sum();
        let (mut tris, mut tri_edges) = (Vec::with_capacity(total), Vec::with_capacity(total));
        for (tv, te) in per_block {
            tris.extend_from_slice(&tv);
            tri_edges.extend_from_slice(&te);
        }
        (tris, tri_edges)
    }

    /// Stores the triangles (counter-clockwise, with their sides' edge ids)
    /// and their lists per edge side.
    fn set_triangles(&mut self, tris: Vec<[u32; 3]>, tri_edges: Vec<[u32; 3]>) {
        // Side lists.
        let halves = 2 * self.edges.len();
        // The half-edges a triangle is on: it is on the left of u -> w, its side k.
        let halves_of = |tv: &[u32; 3], es: &[u32; 3]| {
            std::array::from_fn::<usize, 3, _>(|k| 2 * es[k] as usize + usize::from(tv[k] > tv[(k + 1) % 3]))
        };
        let mut count = vec![0u32; halves + 1];
        for (tv, es) in tris.iter().zip(&tri_edges) {
            for h in halves_of(tv, es) {
                count[h + 1] += 1;
            }
        }
        for h in 0..halves {
            count[h + 1] += count[h];
        }
        let mut fill = count.clone();
        let mut side = vec![0u32; 3 * tris.len()];
        for (t, (tv, es)) in tris.iter().zip(&tri_edges).enumerate() {
            for h in halves_of(tv, es) {
                side[fill[h] as usize] = t as u32;
                fill[h] += 1;
            }
        }
        self.tri_edges = tri_edges;
        self.tri_alive = vec![true; tris.len()];
        self.tris = tris;
        self.side_start = count;
        self.side = side;
    }

    /// The triangles on side `s` of edge `e` (0: left of `a -> b`, 1: right).
    #[inline]
    pub(crate) fn side_tris(&self, e: u32, s: usize) -> &[u32] {
        let h = 2 * e as usize + s;
        &self.side[self.side_start[h] as usize..self.side_start[h + 1] as usize]
    }

    #[inline]
    fn apex(&self, t: u32, a: u32, b: u32) -> u32 {
        self.tris[t as usize].into_iter().find(|&v| v != a && v != b).unwrap_or(a)
    }

    /// Whether some alive pair of triangles makes edge `e` locally minimal.
    fn locally_minimal(&self, metric: &Metric, e: u32) -> bool {
        let (a, b) = self.edges[e as usize];
        let ps = self.ps;
        for &tl in self.side_tris(e, 0) {
            if !self.tri_alive[tl as usize] {
                continue;
            }
            let r = self.apex(tl, a, b);
            for &tr in self.side_tris(e, 1) {
                if !self.tri_alive[tr as usize] {
                    continue;
                }
                let s = self.apex(tr, a, b);
                // Quadrilateral a, s, b, r (counter-clockwise): strictly convex
                // when r-s crosses a-b properly.
                let convex = ps.orient(s, b, r) > 0.0 && ps.orient(r, a, s) > 0.0;
                if !convex || metric.cmp_sq_len(a, b, r, s).is_le() {
                    return true;
                }
            }
        }
        false
    }

    /// Runs the skeleton: removals to a fixed point, then certainty.
    ///
    /// Removal is monotone (a removal only takes triangles away), so its
    /// fixed point does not depend on the order of the checks; they run in
    /// rounds, each checking the queued edges in parallel against the state
    /// the round started with, and the result is the same as one at a time.
    pub(crate) fn run(&mut self) {
        let metric = Metric::new(self.ps);
        let hull = convex_hull(self.ps);
        for k in 0..hull.len() {
            let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
            if let Some(e) = self.edge_id(a, b) {
                self.status[e as usize] = Status::Certain;
            }
        }
        let m = self.edges.len();
        let mut queued = vec![false; m];
        let mut queue: Vec<u32> = (0..m as u32).filter(|&e| self.status[e as usize] == Status::Possible).collect();
        while !queue.is_empty() {
            let this = &*self;
            let removed: Vec<u32> = queue
                .par_iter()
                .with_min_len(256)
                .copied()
                .filter(|&e| this.status[e as usize] == Status::Possible && !this.locally_minimal(&metric, e))
                .collect();
            for &e in &queue {
                queued[e as usize] = false;
            }
            let mut next = Vec::new();
            for &e in &removed {
                self.status[e as usize] = Status::Impossible;
            }
            for &e in &removed {
                for s in 0..2 {
                    let h = 2 * e as usize + s;
                    for k in self.side_start[h] as usize..self.side_start[h + 1] as usize {
                        let t = self.side[k];
                        if !self.tri_alive[t as usize] {
                            continue;
                        }
                        self.tri_alive[t as usize] = false;
                        for f in self.tri_edges[t as usize] {
                            if self.status[f as usize] == Status::Possible && !queued[f as usize] {
                                queued[f as usize] = true;
                                next.push(f);
                            }
                        }
                    }
                }
            }
            next.sort_unstable();
            queue = next;
        }
        self.mark_certain();
    }

    /// Surviving edges crossed by no surviving edge become certain.
    fn mark_certain(&mut self) {
        let ps = self.ps;
        let grid = self.grid;
        let alive: Vec<u32> =
            (0..self.edges.len() as u32).filter(|&e| self.status[e as usize] != Status::Impossible).collect();
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); grid.num_cells()];
        for &e in &alive {
            let (a, b) = self.edges[e as usize];
            grid.for_segment_cells(ps.point(a), ps.point(b), |c| cells[c].push(e));
        }
        let this = &*self;
        let certain: Vec<u32> = alive
            .par_iter()
            .with_min_len(1024)
            .copied()
            .filter(|&e| {
                if this.status[e as usize] == Status::Certain {
                    return false;
                }
                let (a, b) = this.edges[e as usize];
                let (pa, pb) = (ps.point(a), ps.point(b));
                let (xmin, xmax, ymin, ymax) = (pa.x.min(pb.x), pa.x.max(pb.x), pa.y.min(pb.y), pa.y.max(pb.y));
                let mut crossed = false;
                grid.for_segment_cells(pa, pb, |c| {
                    if crossed {
                        return;
                    }
                    for &f in &cells[c] {
                        let (u, w) = this.edges[f as usize];
                        let (pu, pw) = (ps.point(u), ps.point(w));
                        if pu.x.max(pw.x) < xmin
                            || pu.x.min(pw.x) > xmax
                            || pu.y.max(pw.y) < ymin
                            || pu.y.min(pw.y) > ymax
                        {
                            continue;
                        }
                        if f != e && ps.segments_cross(a, b, u, w) {
                            crossed = true;
                            return;
                        }
                    }
                });
                !crossed
            })
            .collect();
        for e in certain {
            self.status[e as usize] = Status::Certain;
        }
    }
}

/// Whether no point lies strictly inside counter-clockwise triangle `t`.
fn is_empty(ps: &PointSet, grid: &Grid, t: [u32; 3]) -> bool {
    let [a, b, c] = t;
    let (pa, pb, pc) = (ps.point(a), ps.point(b), ps.point(c));
    let xmin = pa.x.min(pb.x).min(pc.x);
    let xmax = pa.x.max(pb.x).max(pc.x);
    let ymin = pa.y.min(pb.y).min(pc.y);
    let ymax = pa.y.max(pb.y).max(pc.y);
    !grid.any_point_in_box(xmin, ymin, xmax, ymax, |z, p| {
        // Strictly inside the triangle means strictly inside its box.
        if p.x <= xmin || p.x >= xmax || p.y <= ymin || p.y >= ymax || z == a || z == b || z == c {
            return false;
        }
        // Strictly left of each side: filtered, exact when the filter declines.
        let left = |u: u32, pu, w: u32, pw| match orient_filter(pu, pw, p) {
            Some(o) => o == std::cmp::Ordering::Greater,
            None => ps.orient(u, w, z) > 0.0,
        };
        left(a, pa, b, pb) && left(b, pb, c, pc) && left(c, pc, a, pa)
    })
}
