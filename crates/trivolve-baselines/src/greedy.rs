//! The greedy triangulation: repeatedly add the shortest segment between two
//! points that crosses no segment added before, until the triangulation is
//! complete.
//!
//! # How it stays fast without giving up exactness
//!
//! The pairs are not sorted up front (that is `N^2` pairs). Every point `p`
//! owns a *stream* of the points around it, found ring by ring in a bucket
//! grid; one global heap orders all pending pairs by length, together with
//! one "scan the next ring" event per stream, keyed by a lower bound on the
//! distance of anything the stream has not found yet. So pairs leave the
//! heap in exact increasing order of their (floating-point) length, and each
//! pair `{p, q}` is pushed once, by the stream of `min(p, q)`.
//!
//! A stream stops when its point is *enclosed*: the accepted edges around `p`
//! form a closed fan of triangles (for a hull point: a fan from one hull
//! neighbour to the other), and every point the stream has not found is
//! farther than the farthest fan vertex. Then any later segment from `p`
//! leaves the fan through one of its outer edges (or a vertex), so it crosses
//! an accepted edge and could never be accepted. No pair that could be added
//! is ever skipped, which is what makes the result the greedy triangulation
//! rather than an approximation of it; the algorithm stops as soon as
//! `3N - 3 - h` edges are in, and [`Triangulation::from_edges`] validates the
//! result.
//!
//! Crossings are decided with the exact predicates (`segments_cross`, and an
//! exact collinearity test for a point inside a segment) against the accepted
//! edges filed in the grid cells along the segment.
//!
//! **Ties and rounding.** Pairs are ordered by the floating-point squared
//! length `dx^2 + dy^2` (symmetric in the endpoints), ties broken by the
//! smaller and then the larger vertex index. Two segments whose true lengths
//! differ by less than the rounding of that expression may be taken in the
//! order of their rounded lengths; the result is then the greedy
//! triangulation for those rounded lengths. Every compatibility decision is
//! exact.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};

use trivolve_geom::{convex_hull, PointSet, Triangulation, NONE};

use crate::grid::Grid;
use crate::BaselineError;

/// The greedy triangulation of `points` (shortest compatible edge first).
///
/// ```
/// use trivolve_baselines::greedy;
/// use trivolve_geom::{generate, PointSet};
/// let set = PointSet::new(generate::uniform(2_000, 1)).unwrap().points;
/// let t = greedy(&set).unwrap();
/// t.validate().unwrap();
/// assert_eq!(t.num_edges(), 3 * 2_000 - 3 - t.hull_edge_count());
/// ```
pub fn greedy(points: &PointSet) -> Result<Triangulation, BaselineError> {
    greedy_until(points, &|| false)
}

/// [`greedy`], giving up with [`BaselineError::Cancelled`] soon after
/// `cancelled` returns true (it is polled every few thousand pairs, so a
/// million points stop within milliseconds).
pub fn greedy_until(points: &PointSet, cancelled: &(dyn Fn() -> bool + Sync)) -> Result<Triangulation, BaselineError> {
    // Large sets run on a spatially sorted copy (memory locality), extreme
    // coordinates on a rescaled one. Equal lengths are then ordered by the
    // copy's indices: still a greedy triangulation, possibly another one
    // where lengths tie exactly.
    let edges = match crate::spatial::working_copy(points) {
        Some(copy) => {
            let back = &copy.original;
            greedy_edges_until(&copy.points, &[], cancelled)?
                .into_iter()
                .map(|(a, b)| (back[a as usize], back[b as usize]))
                .collect()
        }
        None => greedy_edges_until(points, &[], cancelled)?,
    };
    Triangulation::from_edges(points.clone(), &edges)
        .map_err(|e| BaselineError::Internal { what: "greedy triangulation", detail: e.to_string() })
}

/// Completes a set of non-crossing edges (which must be valid triangulation
/// edges: no point inside any of them) greedily: the result holds `initial`
/// and every further edge in greedy order. Returns all edges; stops with
/// [`BaselineError::Cancelled`] once `cancelled` says so.
pub(crate) fn greedy_edges_until(
    points: &PointSet,
    initial: &[(u32, u32)],
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<(u32, u32)>, BaselineError> {
    let mut g = Greedy::new(points);
    for &(a, b) in initial {
        if a != b && !g.has_edge(a, b) {
            g.add_edge(a, b);
        }
    }
    g.run(cancelled)?;
    Ok(g.edges)
}

/// A fast hasher for the packed vertex pairs of the edge set (a
/// multiply-xorshift mix; the keys are not adversarial, and the set's
/// contents, not its order, are all that is used).
#[derive(Clone, Copy, Default)]
struct BuildPairHasher;

#[derive(Default)]
struct PairHasher(u64);

impl std::hash::BuildHasher for BuildPairHasher {
    type Hasher = PairHasher;
    fn build_hasher(&self) -> PairHasher {
        PairHasher(0)
    }
}

impl std::hash::Hasher for PairHasher {
    fn finish(&self) -> u64 {
        let mut x = self.0;
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^= x >> 33;
        x
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ b as u64;
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Entry {
    /// Bits of a non-negative float: ordered like the float.
    key: u64,
    /// 0: scan ring `b` of point `a` (before pairs of equal key); 1: pair `(a, b)`.
    kind: u8,
    a: u32,
    b: u32,
}

const RING: u8 = 0;
const PAIR: u8 = 1;

struct Greedy<'a> {
    ps: &'a PointSet,
    /// Points (about two per cell), and the accepted edges filed by cell.
    grid: Grid,
    cell_edges: Vec<Vec<u32>>,
    edges: Vec<(u32, u32)>,
    edge_set: HashSet<u64, BuildPairHasher>,
    /// Accepted neighbours of each point, in counter-clockwise order from +x.
    nbrs: Vec<Vec<u32>>,
    hull_next: Vec<u32>,
    hull_prev: Vec<u32>,
    target: usize,
    heap: BinaryHeap<Reverse<Entry>>,
    /// For an enclosed point, the squared radius of its closed fan (with a
    /// relative margin): every later pair from it that is longer is blocked.
    enclosed: Vec<f64>,
    /// Each stream's found, unqueued pairs `(key, q)`, shortest last.
    bufs: Vec<Vec<(u64, u32)>>,
    /// Each stream's next ring, and the key at which to scan it (`NO_RING`: none).
    next_ring: Vec<u32>,
    ring_key: Vec<u64>,
}

const NO_RING: u64 = u64::MAX;

/// Heap events between two polls of the cancellation check (a few
/// milliseconds of work).
const CANCEL_POLL: u32 = 1 << 14;

#[inline]
fn key(a: u32, b: u32) -> u64 {
    ((a.min(b) as u64) << 32) | a.max(b) as u64
}

impl<'a> Greedy<'a> {
    fn new(ps: &'a PointSet) -> Self {
        let n = ps.len();
        let grid = Grid::new(ps, 2.0);
        let hull = convex_hull(ps);
        let mut hull_next = vec![NONE; n];
        let mut hull_prev = vec![NONE; n];
        for k in 0..hull.len() {
            let (v, w) = (hull[k], hull[(k + 1) % hull.len()]);
            hull_next[v as usize] = w;
            hull_prev[w as usize] = v;
        }
        let target = 3 * n - 3 - hull.len();
        Greedy {
            ps,
            cell_edges: vec![Vec::new(); grid.num_cells()],
            grid,
            edges: Vec::with_capacity(target),
            edge_set: HashSet::with_capacity_and_hasher(target, BuildPairHasher),
            nbrs: vec![Vec::new(); n],
            hull_next,
            hull_prev,
            target,
            heap: BinaryHeap::new(),
            enclosed: vec![f64::INFINITY; n],
            bufs: vec![Vec::new(); n],
            next_ring: vec![0; n],
            ring_key: vec![0; n],
        }
    }

    #[inline]
    fn has_edge(&self, a: u32, b: u32) -> bool {
        self.edge_set.contains(&key(a, b))
    }

    #[inline]
    fn d2(&self, a: u32, b: u32) -> f64 {
        let (p, q) = (self.ps.point(a), self.ps.point(b));
        let (dx, dy) = (q.x - p.x, q.y - p.y);
        dx * dx + dy * dy
    }

    fn run(&mut self, cancelled: &(dyn Fn() -> bool + Sync)) -> Result<(), BaselineError> {
        let n = self.ps.len() as u32;
        for p in 0..n {
            self.heap.push(Reverse(Entry { key: 0, kind: RING, a: p, b: 0 }));
        }
        let mut events = 0u32;
        while self.edges.len() < self.target {
            events = events.wrapping_add(1);
            if events.is_multiple_of(CANCEL_POLL) && cancelled() {
                return Err(BaselineError::Cancelled);
            }
            let Some(Reverse(e)) = self.heap.pop() else {
                return Err(BaselineError::Internal {
                    what: "greedy triangulation",
                    detail: format!("ran out of pairs with {} of {} edges", self.edges.len(), self.target),
                });
            };
            if e.kind == RING {
                self.scan_ring(e.a, e.b as i64);
            } else {
                self.bufs[e.a as usize].pop();
                if !self.has_edge(e.a, e.b)
                    && !self.blocked_by_fan(e.a, e.key)
                    && !self.blocked_by_fan(e.b, e.key)
                    && self.compatible(e.a, e.b)
                {
                    self.accept(e.a, e.b);
                }
            }
            self.advance(e.a);
        }
        Ok(())
    }

    /// Adds edge `ab` and records the fans it may close: those of its ends
    /// and of the points it forms a triangle with.
    fn accept(&mut self, a: u32, b: u32) {
        self.add_edge(a, b);
        self.update_enclosed(a);
        self.update_enclosed(b);
        let common: Vec<u32> = self.nbrs[a as usize].iter().copied().filter(|&c| self.has_edge(b, c)).collect();
        for c in common {
            self.update_enclosed(c);
        }
    }

    /// Puts the next event of `p`'s stream into the heap: its shortest
    /// pending pair (dropping pairs known to be blocked or present), or its
    /// next ring scan when that comes first.
    fn advance(&mut self, p: u32) {
        let head = loop {
            let Some(&(k, q)) = self.bufs[p as usize].last() else { break None };
            if self.blocked_by_fan(p, k) || self.blocked_by_fan(q, k) || self.has_edge(p, q) {
                self.bufs[p as usize].pop();
                continue;
            }
            break Some((k, q));
        };
        let ring = self.ring_key[p as usize];
        match head {
            Some((k, _)) if ring != NO_RING && ring <= k => {}
            Some((k, q)) => {
                self.heap.push(Reverse(Entry { key: k, kind: PAIR, a: p, b: q }));
                return;
            }
            None if ring == NO_RING => return,
            None => {}
        }
        self.heap.push(Reverse(Entry { key: ring, kind: RING, a: p, b: self.next_ring[p as usize] }));
    }

    /// Whether a pair from `p` of squared length `key` (float bits) is
    /// blocked by `p`'s closed fan: it is longer than every fan vertex is far,
    /// so it leaves the fan through an outer edge.
    #[inline]
    fn blocked_by_fan(&self, p: u32, key: u64) -> bool {
        f64::from_bits(key) > self.enclosed[p as usize]
    }

    fn update_enclosed(&mut self, p: u32) {
        if self.enclosed[p as usize] == f64::INFINITY {
            if let Some(r2) = self.fan_radius2(p) {
                self.enclosed[p as usize] = r2 * (1.0 + 1e-9);
            }
        }
    }

    /// Scans ring `r` of `p`'s stream into its buffer, unless `p` is enclosed
    /// (then the stream ends).
    fn scan_ring(&mut self, p: u32, r: i64) {
        let cell = self.grid.cell;
        self.ring_key[p as usize] = NO_RING;
        if r >= 2 {
            // Everything not found yet lies in rings >= r: at least (r - 1) cells away.
            let reach = ((r - 1) as f64 * cell - self.grid.slack).max(0.0);
            self.update_enclosed(p);
            if self.enclosed[p as usize] < reach * reach * (1.0 - 1e-9) {
                return;
            }
        }
        let pc = self.grid.cell_of(self.ps.point(p));
        let mut buf = std::mem::take(&mut self.bufs[p as usize]);
        self.grid.for_ring(pc, r, |cx, cy| {
            for &q in self.grid.points_in(cx, cy) {
                if q > p {
                    let k = self.d2(p, q).to_bits();
                    // Pairs already blocked by a closed fan are never queued.
                    if !self.blocked_by_fan(p, k) && !self.blocked_by_fan(q, k) {
                        buf.push((k, q));
                    }
                }
            }
        });
        // Shortest last (ties: smaller index last, popped first).
        buf.sort_unstable_by(|x, y| y.cmp(x));
        self.bufs[p as usize] = buf;
        if self.grid.ring_in_grid(pc, r + 1) {
            // After ring r, anything unfound is at least r cells away; the
            // event fires half a cell early, a margin for rounding.
            let lower = if r == 0 { 0.0 } else { (r as f64 - 0.5) * cell };
            self.ring_key[p as usize] = (lower * lower).to_bits();
            self.next_ring[p as usize] = (r + 1) as u32;
        }
    }

    /// The largest squared distance from `p` to a fan vertex when the
    /// accepted edges around `p` close a fan of triangles (over the whole
    /// circle, or over the hull's wedge at a hull point); `None` otherwise.
    fn fan_radius2(&self, p: u32) -> Option<f64> {
        let nb = &self.nbrs[p as usize];
        let deg = nb.len();
        let ps = self.ps;
        let closes = |u: u32, w: u32| ps.orient(p, u, w) > 0.0 && self.has_edge(u, w);
        let mut far = 0.0f64;
        if self.hull_next[p as usize] != NONE {
            let (next, prev) = (self.hull_next[p as usize], self.hull_prev[p as usize]);
            let i0 = nb.iter().position(|&x| x == next)?;
            let mut i = i0;
            far = self.d2(p, next);
            loop {
                let u = nb[i];
                if u == prev {
                    return Some(far);
                }
                let j = (i + 1) % deg;
                if j == i0 || !closes(u, nb[j]) {
                    return None;
                }
                far = far.max(self.d2(p, nb[j]));
                i = j;
            }
        }
        if deg < 3 {
            return None;
        }
        for i in 0..deg {
            let (u, w) = (nb[i], nb[(i + 1) % deg]);
            if !closes(u, w) {
                return None;
            }
            far = far.max(self.d2(p, u));
        }
        Some(far)
    }

    /// Whether segment `ab` crosses no accepted edge and holds no point inside.
    fn compatible(&self, a: u32, b: u32) -> bool {
        let ps = self.ps;
        let (pa, pb) = (ps.point(a), ps.point(b));
        let (xmin, xmax, ymin, ymax) = (pa.x.min(pb.x), pa.x.max(pb.x), pa.y.min(pb.y), pa.y.max(pb.y));
        let mut ok = true;
        self.grid.for_segment_cells(pa, pb, |c| {
            if !ok {
                return;
            }
            for &e in &self.cell_edges[c] {
                let (u, w) = self.edges[e as usize];
                let (pu, pw) = (ps.point(u), ps.point(w));
                // Disjoint boxes: the closed segments cannot meet (exact comparisons).
                if pu.x.max(pw.x) < xmin || pu.x.min(pw.x) > xmax || pu.y.max(pw.y) < ymin || pu.y.min(pw.y) > ymax {
                    continue;
                }
                if ps.segments_cross(a, b, u, w) {
                    ok = false;
                    return;
                }
            }
            for &z in self.grid.points_at(c) {
                if z == a || z == b {
                    continue;
                }
                let pz = ps.point(z);
                if pz.x >= xmin && pz.x <= xmax && pz.y >= ymin && pz.y <= ymax && ps.orient(a, b, z) == 0.0 {
                    ok = false;
                    return;
                }
            }
        });
        ok
    }

    fn add_edge(&mut self, a: u32, b: u32) {
        let id = self.edges.len() as u32;
        self.edges.push((a, b));
        self.edge_set.insert(key(a, b));
        let (pa, pb) = (self.ps.point(a), self.ps.point(b));
        let cells = &mut self.cell_edges;
        self.grid.for_segment_cells(pa, pb, |c| cells[c].push(id));
        for (u, w) in [(a, b), (b, a)] {
            let ps = self.ps;
            let list = &mut self.nbrs[u as usize];
            let at = list.partition_point(|&x| ps.angle_cmp(u, x, w).is_lt());
            list.insert(at, w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_geom::{generate, Point};

    /// The greedy triangulation by definition: all pairs sorted, each added
    /// if it crosses nothing added before.
    fn brute_force(ps: &PointSet) -> Vec<(u32, u32)> {
        let n = ps.len() as u32;
        let mut pairs: Vec<(u64, u32, u32)> = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let (p, q) = (ps.point(a), ps.point(b));
                let (dx, dy) = (q.x - p.x, q.y - p.y);
                pairs.push(((dx * dx + dy * dy).to_bits(), a, b));
            }
        }
        pairs.sort_unstable();
        let mut out: Vec<(u32, u32)> = Vec::new();
        for (_, a, b) in pairs {
            let through = (0..n).any(|z| {
                z != a && z != b && ps.orient(a, b, z) == 0.0 && {
                    let (p, q, r) = (ps.point(a), ps.point(b), ps.point(z));
                    r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
                }
            });
            if !through && out.iter().all(|&(c, d)| !ps.segments_cross(a, b, c, d)) {
                out.push((a, b));
            }
        }
        out.iter_mut().for_each(|e| *e = (e.0.min(e.1), e.0.max(e.1)));
        out.sort_unstable();
        out
    }

    fn set(pts: Vec<Point>) -> PointSet {
        PointSet::new(pts).unwrap().points
    }

    #[test]
    fn greedy_equals_the_definition_on_random_and_degenerate_sets() {
        let mut sets: Vec<PointSet> = (0..20).map(|s| set(generate::uniform(60, s))).collect();
        sets.push(set(generate::grid(7, 6)));
        sets.push(set(generate::circle(30, 2)));
        sets.push(set(generate::clusters(80, 5)));
        sets.push(set(generate::gaussian(80, 5)));
        for (k, ps) in sets.iter().enumerate() {
            let t = greedy(ps).unwrap();
            t.validate().unwrap();
            assert_eq!(t.edge_list(), brute_force(ps), "set {k}");
        }
    }
}
