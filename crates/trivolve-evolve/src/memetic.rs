//! The memetic part of a generation: a member's mutation priced by flip
//! deltas, then flip descent, exact window moves and, for extreme criteria,
//! edge insertion at the worst triangle (crate `trivolve-local`),
//! all on the member's own seeded generator.
//!
//! **Reproducibility.** A member's recorded cost is its start cost (a full
//! evaluation, or its parent's recorded cost) plus the priced changes of its
//! flips, and every decision is taken on those changes and that recorded
//! cost. For a sum objective a flip's priced change is a function of the
//! triangulation alone (never of an `IncrementalCost`'s running sums), so an
//! island restored from a checkpoint (which rebuilds the states) continues
//! bit-identically. A product's changes depend on the running values, so for
//! a product the state is rebuilt from the triangulation for every member
//! and the recorded cost is a full evaluation. The island re-prices its best
//! and its emigrants by a full evaluation at every epoch boundary, so what
//! leaves an island agrees bit for bit with a recomputation.

use rand::Rng;
use trivolve_criteria::{Combine, Evaluator, IncrementalCost, Kind};
use trivolve_geom::{EdgeRef, Triangulation};
use trivolve_local::{
    edge_insertion, flip_descent_at, vertex_window_move, window_move, Descent, WindowObjective, WindowStats,
};

use crate::LocalSearch;

/// Whether an objective's incremental state may be kept from parent to
/// child (see the module documentation).
pub(crate) fn keeps_state(eval: &Evaluator) -> bool {
    eval.objective().combine() == Combine::Sum
}

/// Runs the local operators on `tri` (bound to `state`, recorded cost
/// `cost`) with probability `spec.p_local` (always when `force`); `start`:
/// where the descent looks first (`None`: every edge). Returns the new
/// recorded cost.
pub(crate) fn improve<R: Rng + ?Sized>(
    spec: &LocalSearch,
    tri: &mut Triangulation,
    state: &mut IncrementalCost,
    mut cost: f64,
    start: Option<&[EdgeRef]>,
    force: bool,
    rng: &mut R,
) -> f64 {
    let go = rng.random::<f64>() < spec.p_local;
    if !(go || force) {
        return cost;
    }
    let descent = Descent { max_flips: spec.descent_flips as usize, ..Descent::default() };
    if spec.descent_flips > 0 && start.is_none_or(|s| !s.is_empty()) {
        cost += flip_descent_at(tri, state, cost, start, &descent, rng).delta;
    }
    // The first extreme term with a weight: where edge insertion starts.
    let extreme =
        state.evaluator().objective().terms().iter().position(|t| {
            t.weight != 0.0 && matches!(t.criterion.kind(), Kind::EdgeExtreme(_) | Kind::TriangleExtreme(_))
        });
    let insertions = if extreme.is_some() { spec.edge_insertions } else { 0 };
    if (spec.windows > 0 || spec.vertex_windows > 0 || insertions > 0) && tri.num_triangles() >= 2 {
        let points = tri.points().clone();
        let objective = WindowObjective::new(state, &points);
        let mut touched: Vec<EdgeRef> = Vec::new();
        let keep = |w: WindowStats, cost: &mut f64, touched: &mut Vec<EdgeRef>| {
            if w.changed {
                *cost += w.delta;
                touched.extend(w.patch.iter().flat_map(|&t| (0..3).map(move |c| EdgeRef::new(t, c))));
            }
            w.changed
        };
        for _ in 0..spec.windows {
            let seed = rng.random_range(0..tri.num_triangles() as u32);
            let k = rng.random_range(spec.window_min..=spec.window_max) as usize;
            let w = window_move(tri, state, &objective, cost, seed, k, rng);
            keep(w, &mut cost, &mut touched);
        }
        for _ in 0..spec.vertex_windows {
            let seed = rng.random_range(0..tri.num_triangles() as u32);
            let corner = rng.random_range(0..3usize);
            let k = rng.random_range(spec.window_min..=spec.vertex_window_max) as usize;
            let w = vertex_window_move(tri, state, &objective, cost, seed, corner, k, rng);
            keep(w, &mut cost, &mut touched);
        }
        if let Some(term) = extreme {
            for _ in 0..insertions {
                let Some(root) = state.extreme_triangle(term) else { break };
                let max = spec.window_max as usize;
                let w = edge_insertion(tri, state, &objective, cost, root, 2, max, rng);
                if !keep(w, &mut cost, &mut touched) {
                    break;
                }
            }
        }
        if spec.descent_flips > 0 && !touched.is_empty() {
            cost += flip_descent_at(tri, state, cost, Some(&touched), &descent, rng).delta;
        }
    }
    cost
}
