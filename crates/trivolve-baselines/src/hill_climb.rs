//! Flip hill-climbing from a start (Delaunay, for the scoreboard): the
//! simplest peer a user could write, "flip any edge whose flip lowers the
//! cost until none does". It is `trivolve_local`'s flip descent in its
//! first-improvement order (a seeded edge order), with no budget: it ends at
//! a flip-local optimum, whatever the objective.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use trivolve_criteria::{Evaluator, IncrementalCost};
use trivolve_geom::Triangulation;
use trivolve_local::{flip_descent, Descent, DescentOrder};

/// What [`hill_climb`] found.
#[derive(Clone, Debug)]
pub struct HillClimbResult {
    /// The flip-local optimum reached (the start when no flip improved it).
    pub triangulation: Triangulation,
    /// Its cost ([`Evaluator::cost`], a full evaluation); never above `start_cost`.
    pub cost: f64,
    /// The start's cost, for comparison.
    pub start_cost: f64,
    /// Improving flips made.
    pub flips: usize,
    /// Flips priced (each a [`IncrementalCost::delta_for_flip`]), taken or not.
    pub priced: usize,
}

/// Climbs from `start` under `eval`'s objective by improving flips, tried
/// in an order drawn from `seed`, until no flip improves the cost.
///
/// ```
/// use trivolve_baselines::hill_climb;
/// use trivolve_criteria::{Evaluator, Objective};
/// use trivolve_geom::{delaunay, generate, PointSet};
/// let set = PointSet::new(generate::uniform(200, 2)).unwrap().points;
/// let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &set);
/// let r = hill_climb(delaunay(&set), &eval, 1);
/// assert!(r.cost < r.start_cost && r.flips > 0);
/// ```
pub fn hill_climb(start: Triangulation, eval: &Evaluator, seed: u64) -> HillClimbResult {
    let start_cost = eval.cost(&start);
    let mut tri = start;
    let mut cost = IncrementalCost::new(eval, &tri);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let order = Descent { order: DescentOrder::FirstImprovement, max_flips: usize::MAX };
    let stats = flip_descent(&mut tri, &mut cost, None, &order, &mut rng);
    let cost = eval.cost(&tri);
    HillClimbResult { triangulation: tri, cost, start_cost, flips: stats.flips, priced: stats.priced }
}

/// [`hill_climb`] that asks `stop` before each chunk of at most `chunk`
/// flips and ends when it says so (then the result may not be a flip-local
/// optimum) or when a chunk ends before its budget. Each chunk draws a new
/// edge order from the generator, so the result is deterministic for a seed
/// and a chunk size, but not [`hill_climb`]'s.
#[cfg(feature = "exact")]
pub(crate) fn hill_climb_until(
    start: Triangulation,
    eval: &Evaluator,
    seed: u64,
    chunk: usize,
    stop: &dyn Fn() -> bool,
) -> HillClimbResult {
    let start_cost = eval.cost(&start);
    let mut tri = start;
    let mut cost = IncrementalCost::new(eval, &tri);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let order = Descent { order: DescentOrder::FirstImprovement, max_flips: chunk.max(1) };
    let (mut flips, mut priced) = (0, 0);
    while !stop() {
        let stats = flip_descent(&mut tri, &mut cost, None, &order, &mut rng);
        (flips, priced) = (flips + stats.flips, priced + stats.priced);
        if stats.flips < order.max_flips {
            break;
        }
    }
    let cost = eval.cost(&tri);
    HillClimbResult { triangulation: tri, cost, start_cost, flips, priced }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_criteria::Objective;
    use trivolve_geom::{delaunay, generate, PointSet};
    use trivolve_local::improves;

    #[test]
    fn hill_climb_ends_where_no_flip_improves_and_never_above_its_start() {
        for (objective, n) in
            [("mw", 150), ("0.33*mw + 0.33*mimas + 0.33*mamis", 120), ("mimaa", 80), ("mw*mimas*mamis", 60)]
        {
            let pts = PointSet::new(generate::uniform(n, 6)).unwrap().points;
            let eval = Evaluator::new(&Objective::parse(objective).unwrap(), &pts);
            let r = hill_climb(delaunay(&pts), &eval, 3);
            r.triangulation.validate().unwrap();
            assert!(r.cost <= r.start_cost, "{objective}");
            let state = IncrementalCost::new(&eval, &r.triangulation);
            for e in r.triangulation.inner_edges() {
                if let Ok(d) = state.delta_for_flip(&r.triangulation, e) {
                    assert!(!improves(d, r.cost), "{objective}: flipping {e:?} still improves by {d}");
                }
            }
        }
    }

    #[test]
    fn hill_climb_is_deterministic_for_a_seed() {
        let pts = PointSet::new(generate::uniform(200, 8)).unwrap().points;
        let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &pts);
        let a = hill_climb(delaunay(&pts), &eval, 5);
        let b = hill_climb(delaunay(&pts), &eval, 5);
        assert_eq!(a.triangulation.triangles(), b.triangulation.triangles());
        assert!(a.flips > 0);
    }
}
