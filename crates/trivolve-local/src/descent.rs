//! Flip descent: improving edge flips until no flip improves the cost or a
//! budget of flips is spent.
//!
//! Two orders (see [`DescentOrder`]); both keep a work list of edges whose
//! flip may have become improving, so after the first pass a flip costs
//! O(1) pricings (its quadrilateral's four sides), never a sweep over the
//! mesh. For an objective whose cost change under a flip depends on the two
//! triangles alone (a sum of sum-criteria) the exhausted work list is a
//! flip-local optimum; for one with an extreme criterion or a product the
//! cost change of a far edge can change too (the extreme moved), so an
//! exhausted work list is confirmed by one sweep over every edge, which
//! refills it if anything improves.
//!
//! Measured (5 uniform sets of N = 1,000, seeds 0-4; mean final cost and
//! pricings; counts, not times):
//!
//! | objective, start | first-improvement | steepest |
//! |---|---|---|
//! | `mw`, random insertion | 113.803, 10,672 pricings | 113.707, 13,859 |
//! | `mw`, Delaunay | 113.681, 2,874 | 113.508, 3,232 |
//! | `0.33*mw + 0.33*mimas + 0.33*mamis`, random insertion | 43,378.8, 11,240 | 43,313.9, 13,250 |
//! | the same, Delaunay | 42,797.6, 2,658 | 42,794.0, 2,759 |
//!
//! Steepest descent ends lower on every row (0.01-0.15 %) for 4-30 % more
//! pricings, so it is the default ([`DescentOrder::default`]).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

use rand::seq::SliceRandom;
use rand::Rng;
use trivolve_criteria::{Combine, IncrementalCost, Kind};
use trivolve_geom::{EdgeRef, Quad, Triangulation, NONE};

use crate::decompose::Items;

/// Which improving flip is taken next.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DescentOrder {
    /// The next edge of a work list (all edges in a seeded random order, then
    /// the sides of each flip) whose flip improves.
    FirstImprovement,
    /// The most improving flip first (a priority queue, lazily re-priced;
    /// ties by edge name).
    #[default]
    Steepest,
}

/// How far a descent goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Descent {
    /// Which improving flip to take next.
    pub order: DescentOrder,
    /// At most this many flips.
    pub max_flips: usize,
}

impl Default for Descent {
    fn default() -> Self {
        Descent { order: DescentOrder::default(), max_flips: usize::MAX }
    }
}

/// What a descent did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DescentStats {
    /// Flips made.
    pub flips: usize,
    /// Flips priced (calls of `IncrementalCost::delta_for_quad`).
    pub priced: usize,
    /// The sum of the priced changes of the flips done, in order (the
    /// caller's running cost plus this is the new cost, to the incremental
    /// tolerance, reproducibly from the triangulation and the start cost).
    pub delta: f64,
    /// Ended at a flip-local optimum (no legal flip improves), not by the budget.
    pub local_optimum: bool,
}

/// Whether a cost change counts as an improvement at cost level `cost`: below
/// a relative `-1e-12`, so rounding noise never makes a descent cycle.
pub fn improves(delta: f64, cost: f64) -> bool {
    delta < -1e-12 * cost.abs().max(f64::MIN_POSITIVE)
}

/// Whether a flip's cost change depends only on its two triangles (so a work
/// list of the flipped quadrilaterals' sides is complete).
pub fn is_flip_local(cost: &IncrementalCost) -> bool {
    let o = cost.evaluator().objective();
    o.combine() == Combine::Sum
        && o.terms().iter().all(|t| t.weight == 0.0 || matches!(t.criterion.kind(), Kind::EdgeSum | Kind::TriangleSum))
}

/// The inner edges of `tri` in an order drawn from `rng`.
pub fn shuffled_edges<R: Rng + ?Sized>(tri: &Triangulation, rng: &mut R) -> Vec<EdgeRef> {
    let mut edges: Vec<EdgeRef> = tri.inner_edges().collect();
    edges.shuffle(rng);
    edges
}

/// The sides of the quadrilateral of the flip that just produced triangles
/// `t` (`[a, b, d]`) and `u` (`[d, c, a]`): corners 0 and 2 of each.
fn flip_sides(t: u32, u: u32) -> [EdgeRef; 4] {
    [EdgeRef::new(t, 0), EdgeRef::new(t, 2), EdgeRef::new(u, 0), EdgeRef::new(u, 2)]
}

/// The price of flipping `e`, when the flip is legal: the cost change and
/// the value the descent decides on (negative: improving). They are the
/// same except for a single extreme criterion, which decides on the
/// lexicographic order of the sorted item values (see [`lex_gain`]).
fn price(
    tri: &Triangulation,
    cost: &IncrementalCost,
    lex: Option<&Items>,
    e: EdgeRef,
    stats: &mut DescentStats,
) -> Option<(f64, f64)> {
    let q = tri.quad(e).ok()?;
    if !tri.is_flippable(e) {
        return None;
    }
    stats.priced += 1;
    let d = cost.delta_for_quad(tri, &q);
    Some(match lex {
        Some(items) if d <= 0.0 => (d, -lex_gain(items, &q)),
        Some(_) => (d, f64::INFINITY),
        None => (d, d),
    })
}

/// For a single extreme criterion (a bottleneck: its cost is the worst item
/// badness), how much a flip improves the items it replaces, compared from
/// the worst down: the first difference between the sorted badness of the
/// two old triangles and the old diagonal and that of the new ones
/// (positive: better). Every other item is unchanged, so a positive gain is
/// a strict improvement of the whole sorted vector of item values, which
/// never worsens the cost and is taken on a plateau where the worst item
/// cannot move (improving the second-worst item, and so on). Flip-local, so
/// the work list is complete.
fn lex_gain(items: &Items, q: &Quad) -> f64 {
    let key = |b: Option<f64>| b.unwrap_or(f64::NEG_INFINITY);
    let mut old = [
        key(items.tri_badness(q.a, q.b, q.c)),
        key(items.tri_badness(q.d, q.c, q.b)),
        key(items.edge_badness(q.b, q.c)),
    ];
    let mut new = [
        key(items.tri_badness(q.a, q.b, q.d)),
        key(items.tri_badness(q.d, q.c, q.a)),
        key(items.edge_badness(q.a, q.d)),
    ];
    old.sort_unstable_by(|x, y| y.total_cmp(x));
    new.sort_unstable_by(|x, y| y.total_cmp(x));
    for (o, n) in old.iter().zip(&new) {
        if o != n {
            return o - n;
        }
    }
    0.0
}

/// Flips `e` (known legal) and records it.
fn take(tri: &mut Triangulation, cost: &mut IncrementalCost, e: EdgeRef, d: f64, stats: &mut DescentStats) -> [u32; 2] {
    let u = tri.adjacency()[e.tri as usize][e.corner as usize];
    // `e` was priced as legal just now, so the flip cannot be refused.
    let _ = cost.flip(tri, e);
    stats.flips += 1;
    stats.delta += d;
    [e.tri, u]
}

/// Runs a flip descent on `tri`, whose state `cost` must be bound to it.
///
/// `start`: the edges to try first, in order (`None`: every inner edge, in
/// an order drawn from `rng`). With `start = None` and no budget cut, the
/// result is a flip-local optimum ([`DescentStats::local_optimum`]); with a
/// given start it is one only when the descent had to confirm by a sweep
/// (non-local objectives) or the start covered every edge.
pub fn flip_descent<R: Rng + ?Sized>(
    tri: &mut Triangulation,
    cost: &mut IncrementalCost,
    start: Option<&[EdgeRef]>,
    opts: &Descent,
    rng: &mut R,
) -> DescentStats {
    let level = cost.cost();
    flip_descent_at(tri, cost, level, start, opts, rng)
}

/// [`flip_descent`] with the cost level that scales the improvement
/// threshold ([`improves`]) given by the caller, so that every decision is a
/// function of the triangulation and `level` alone (an `IncrementalCost`'s
/// running sums depend on its history in the last bits; an island passes
/// its member's recorded cost, which a checkpoint restores).
pub fn flip_descent_at<R: Rng + ?Sized>(
    tri: &mut Triangulation,
    cost: &mut IncrementalCost,
    level: f64,
    start: Option<&[EdgeRef]>,
    opts: &Descent,
    rng: &mut R,
) -> DescentStats {
    let mut stats = DescentStats::default();
    let complete_start = start.is_none();
    let first: Vec<EdgeRef> = match start {
        Some(s) => s.to_vec(),
        None => shuffled_edges(tri, rng),
    };
    let points = tri.points().clone();
    let lex = Items::new(cost.evaluator(), points.points()).ok().filter(|i| i.bottleneck);
    let local = lex.is_some() || is_flip_local(cost);
    let run = Run { level, lex: lex.as_ref(), local, max_flips: opts.max_flips };
    let confirmed = match opts.order {
        DescentOrder::FirstImprovement => first_improvement(tri, cost, &run, first, &mut stats),
        DescentOrder::Steepest => steepest(tri, cost, &run, first, &mut stats),
    };
    stats.local_optimum = confirmed || (complete_start && local && stats.flips < opts.max_flips);
    stats
}

/// The fixed parameters of one descent.
struct Run<'a, 'p> {
    level: f64,
    lex: Option<&'a Items<'p>>,
    local: bool,
    max_flips: usize,
}

/// Returns whether a full sweep confirmed the optimum.
fn first_improvement(
    tri: &mut Triangulation,
    cost: &mut IncrementalCost,
    run: &Run,
    first: Vec<EdgeRef>,
    stats: &mut DescentStats,
) -> bool {
    let Run { level, lex, local, max_flips } = *run;
    let mut queue: VecDeque<EdgeRef> = first.into();
    loop {
        while let Some(e) = queue.pop_front() {
            if stats.flips >= max_flips {
                return false;
            }
            let Some((d, j)) = price(tri, cost, lex, e, stats) else { continue };
            if improves(j, level) {
                let [t, u] = take(tri, cost, e, d, stats);
                queue.extend(flip_sides(t, u));
            }
        }
        if local {
            return false;
        }
        // Non-local objective: confirm by a sweep, which refills the queue.
        let edges: Vec<EdgeRef> = tri.inner_edges().collect();
        for e in edges {
            if price(tri, cost, lex, e, stats).is_some_and(|(_, j)| improves(j, level)) {
                queue.push_back(e);
            }
        }
        if queue.is_empty() {
            return true;
        }
    }
}

/// A heap entry: the gain (`-delta`) of flipping `edge`, largest first, ties
/// by the smaller edge name (deterministic).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Gain {
    gain: f64,
    edge: EdgeRef,
}

impl Eq for Gain {}

impl Ord for Gain {
    fn cmp(&self, other: &Self) -> Ordering {
        self.gain.total_cmp(&other.gain).then_with(|| other.edge.cmp(&self.edge))
    }
}

impl PartialOrd for Gain {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

fn steepest(
    tri: &mut Triangulation,
    cost: &mut IncrementalCost,
    run: &Run,
    first: Vec<EdgeRef>,
    stats: &mut DescentStats,
) -> bool {
    let Run { level, lex, local, max_flips } = *run;
    let mut heap = BinaryHeap::new();
    let push = |tri: &Triangulation, cost: &IncrementalCost, heap: &mut BinaryHeap<Gain>, e, stats: &mut _| {
        if let Some((_, j)) = price(tri, cost, lex, e, stats) {
            if improves(j, level) {
                heap.push(Gain { gain: -j, edge: e });
            }
        }
    };
    for e in first {
        push(tri, cost, &mut heap, e, stats);
    }
    loop {
        while let Some(g) = heap.pop() {
            if stats.flips >= max_flips {
                return false;
            }
            // Entries go stale as the mesh changes: re-price before taking.
            let Some((d, j)) = price(tri, cost, lex, g.edge, stats) else { continue };
            if !improves(j, level) {
                continue;
            }
            if -j < g.gain {
                heap.push(Gain { gain: -j, edge: g.edge });
                continue;
            }
            let [t, u] = take(tri, cost, g.edge, d, stats);
            for s in flip_sides(t, u) {
                if tri.adjacency()[s.tri as usize][s.corner as usize] != NONE {
                    push(tri, cost, &mut heap, s, stats);
                }
            }
        }
        if local {
            return false;
        }
        let edges: Vec<EdgeRef> = tri.inner_edges().collect();
        for e in edges {
            push(tri, cost, &mut heap, e, stats);
        }
        if heap.is_empty() {
            return true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use trivolve_criteria::{Criterion, Objective};
    use trivolve_geom::{generate, random_insertion, FlipPolicy, PointSet};

    fn start(n: usize, seed: u64) -> Triangulation {
        let set = PointSet::new(generate::uniform(n, seed)).unwrap().points;
        random_insertion(&set, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::None)
    }

    fn no_flip_improves(tri: &Triangulation, cost: &IncrementalCost) -> bool {
        tri.inner_edges().all(|e| cost.delta_for_flip(tri, e).map_or(true, |d| !improves(d, cost.cost())))
    }

    use crate::testing::objectives;

    #[test]
    fn both_orders_end_at_a_flip_local_optimum_for_every_objective() {
        for (k, o) in objectives().iter().enumerate() {
            for order in [DescentOrder::FirstImprovement, DescentOrder::Steepest] {
                let mut tri = start(120, k as u64);
                let eval = o.normalized_against(&tri);
                let before = eval.cost(&tri);
                let mut cost = IncrementalCost::new(&eval, &tri);
                let opts = Descent { order, ..Descent::default() };
                let s = flip_descent(&mut tri, &mut cost, None, &opts, &mut ChaCha8Rng::seed_from_u64(3));
                tri.validate().unwrap();
                assert!(s.local_optimum, "{o} {order:?}");
                assert!(no_flip_improves(&tri, &cost), "{o} {order:?}: an improving flip is left");
                let after = eval.cost(&tri);
                assert!(after <= before + 1e-9 * before.abs().max(1.0), "{o} {order:?}: {before} -> {after}");
                if o.combine() == Combine::Sum {
                    let tracked = before + s.delta;
                    assert!((tracked - after).abs() <= 1e-9 * after.abs().max(1.0), "{o}: {tracked} vs {after}");
                }
            }
        }
    }

    #[test]
    fn an_extreme_criterion_descends_lexicographically_past_a_plateau() {
        // From random insertion, max-min angle: after the descent no flip
        // improves the sorted item vector, and the descent took flips that
        // did not change the cost (the second-worst item and below).
        for c in [Criterion::Mamia, Criterion::Mimaa, Criterion::Maxe, Criterion::MinHeight] {
            let mut tri = start(200, 4);
            let eval = Objective::single(c).normalized_against(&tri);
            let mut cost = IncrementalCost::new(&eval, &tri);
            let before = cost.cost();
            let s = flip_descent(&mut tri, &mut cost, None, &Descent::default(), &mut ChaCha8Rng::seed_from_u64(2));
            assert!(s.local_optimum);
            assert!(eval.cost(&tri) <= before);
            let points = tri.points().clone();
            let items = Items::new(&eval, points.points()).unwrap();
            for e in tri.inner_edges().filter(|&e| tri.is_flippable(e)) {
                let q = tri.quad(e).unwrap();
                assert!(lex_gain(&items, &q) <= 1e-12 * before.abs(), "{c}: a lexicographic improvement is left");
            }
            // Many more flips than the handful that touch the worst item.
            assert!(s.flips > 50, "{c}: {} flips", s.flips);
        }
    }

    #[test]
    fn the_budget_bounds_the_flips_and_a_cut_descent_is_not_called_optimal() {
        let mut tri = start(300, 5);
        let eval = Objective::parse("mw").unwrap().normalized_against(&tri);
        let mut cost = IncrementalCost::new(&eval, &tri);
        let opts = Descent { max_flips: 7, ..Descent::default() };
        let s = flip_descent(&mut tri, &mut cost, None, &opts, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(s.flips, 7);
        assert!(!s.local_optimum);
    }

    #[test]
    fn a_seeded_descent_is_deterministic() {
        let run = || {
            let mut tri = start(200, 9);
            let eval = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap().normalized_against(&tri);
            let mut cost = IncrementalCost::new(&eval, &tri);
            let s = flip_descent(&mut tri, &mut cost, None, &Descent::default(), &mut ChaCha8Rng::seed_from_u64(4));
            (tri.triangles().to_vec(), s.flips, s.delta.to_bits())
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn a_descent_from_a_few_edges_prices_only_around_them() {
        // From a local optimum, one flip undone: the descent repairs it with
        // a handful of pricings, not a sweep.
        let mut tri = start(2000, 2);
        let eval = Objective::parse("mw").unwrap().normalized_against(&tri);
        let mut cost = IncrementalCost::new(&eval, &tri);
        flip_descent(&mut tri, &mut cost, None, &Descent::default(), &mut ChaCha8Rng::seed_from_u64(1));
        let e = tri.inner_edges().find(|&e| tri.is_flippable(e)).unwrap();
        let q = cost.flip(&mut tri, e).unwrap();
        let s = flip_descent(&mut tri, &mut cost, Some(&[q]), &Descent::default(), &mut ChaCha8Rng::seed_from_u64(1));
        assert!(s.priced <= 40, "{} pricings", s.priced);
        assert!(no_flip_improves(&tri, &cost));
    }
}
