//! Simulated annealing over random flips: the second "peer" the optimizer is
//! scored against (the first is flip hill-climbing from Delaunay).
//!
//! A state is a triangulation; a move is the flip of an inner edge drawn
//! uniformly (a random half-edge slot; hull edges and non-convex
//! quadrilaterals are drawn, refused and counted like any other attempt);
//! each attempt is priced incrementally by
//! [`IncrementalCost::delta_for_flip`], never by a full evaluation. A flip
//! that does not raise the cost is always taken, one that raises it by
//! `delta` with probability `exp(-delta / T)`.
//!
//! **Schedule** (geometric cooling, the standard one): the temperature falls
//! from `T0` to `T1` by the same factor at every attempt. Both are set from
//! the objective's own scale: `samples` random flips of the start are
//! priced, and with `u` the mean of their uphill deltas, `T0` accepts `u` with
//! probability `start_acceptance` and `T1` with `end_acceptance`
//! (`T = -u / ln p`). When no sampled flip goes uphill, `u` is the mean size
//! of the sampled changes (a fan, which every flip improves, still gets a
//! temperature); when none changes the cost (a plateau), `T = 0`: only flips
//! that do not raise the cost.
//!
//! **Tuning** (2,000 attempts per point from Delaunay; uniform, clusters and
//! circle N = 200 and uniform N = 1,000, seeds 11 and 12; objectives `mw`,
//! figure 16's `0.33*mw + 0.33*mimas + 0.33*mamis` and figure 14's
//! `0.5*mw + 0.5*msr`; the end acceptance swept over 1e-3, 1e-6, 1e-12,
//! 1e-30, 1e-60, 1e-120, 1e-200, 1e-300 and the start over 0.2, 0.5, 0.8):
//! the start acceptance changes little; the colder the end, the better, up
//! to 1e-120 (`T0 / T1` about 400): mean gap of `mw` to its exact MWT
//! 0.56 % at 1e-12, 0.27 % at 1e-30, 0.13 % at 1e-120, 0.17-0.18 % at
//! 1e-200 and 1e-300 (the circle set dominates: 2.1 %, 1.0 %, 0.45 %, 0.65 %);
//! on the mixtures 1e-120 is the best or within 0.03 points of it on every
//! set. With 8,000 attempts per point the order holds (`mw`: 0.20 % at
//! 1e-30, 0.13 % at 1e-120, 0.13 % at 1e-200). Hence `start_acceptance` 0.5,
//! `end_acceptance` 1e-120.
//!
//! **Budget and determinism.** The budget is a count of flip attempts, never a
//! clock: the result is a function of the start, the objective, the options
//! and the seed. A caller with a wall-time budget converts it into attempts
//! by a measured rate (the CLI does).
//!
//! The best state ever visited is returned, so the result is never worse than
//! the start: it is tracked without cloning the mesh at every improvement, by
//! a lagging copy and the log of the flips since (replayed every few `N`
//! flips, so the work stays O(1) per attempt amortized).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trivolve_criteria::{Evaluator, IncrementalCost};
use trivolve_geom::{EdgeRef, Triangulation};

use crate::BaselineError;

/// The schedule and budget of [`anneal`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnnealOptions {
    /// Flip attempts (random edges proposed and priced): the whole budget.
    pub flips: u64,
    /// The generator's seed (ChaCha8).
    pub seed: u64,
    /// Probability of taking the mean sampled uphill flip at the start.
    pub start_acceptance: f64,
    /// The same probability at the end of the budget.
    pub end_acceptance: f64,
    /// Random flips of the start priced to measure the uphill deltas.
    pub samples: usize,
}

impl AnnealOptions {
    /// The tuned schedule (see the module documentation) with `flips` attempts.
    pub fn new(flips: u64, seed: u64) -> AnnealOptions {
        AnnealOptions { flips, seed, start_acceptance: 0.5, end_acceptance: 1e-120, samples: 1000 }
    }

    fn check(&self) -> Result<(), BaselineError> {
        let open = |p: f64| p > 0.0 && p < 1.0;
        if !(open(self.start_acceptance) && open(self.end_acceptance) && self.end_acceptance <= self.start_acceptance) {
            return Err(BaselineError::BadOption(format!(
                "anneal acceptances must satisfy 0 < end ({}) <= start ({}) < 1",
                self.end_acceptance, self.start_acceptance
            )));
        }
        Ok(())
    }
}

/// What [`anneal`] found.
#[derive(Clone, Debug)]
pub struct AnnealResult {
    /// The best triangulation visited (the start when nothing beat it).
    pub triangulation: Triangulation,
    /// Its cost ([`Evaluator::cost`], a full evaluation).
    pub cost: f64,
    /// The start's cost ([`Evaluator::cost`]); never below `cost`.
    pub start_cost: f64,
    /// Attempts made (equal to the budget).
    pub attempts: u64,
    /// Flips taken.
    pub accepted: u64,
    /// The schedule's first temperature `T0` (accepts the mean sampled uphill delta with
    /// probability `start_acceptance`).
    pub start_temperature: f64,
    /// Its last temperature `T1` (accepts that delta with probability `end_acceptance`); both
    /// are 0 on a plateau, where no sampled flip changes the cost.
    pub end_temperature: f64,
}

/// How often (in attempts) [`anneal_observed`] reports.
pub const OBSERVE_EVERY: u64 = 1 << 12;

/// Anneals `start` under `eval`'s objective; see the module's documentation.
///
/// ```
/// use trivolve_baselines::{anneal, AnnealOptions};
/// use trivolve_criteria::{Evaluator, Objective};
/// use trivolve_geom::{delaunay, generate, PointSet};
/// let set = PointSet::new(generate::uniform(100, 2)).unwrap().points;
/// let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &set);
/// let r = anneal(delaunay(&set), &eval, &AnnealOptions::new(50_000, 1)).unwrap();
/// assert!(r.cost < r.start_cost);
/// ```
pub fn anneal(start: Triangulation, eval: &Evaluator, options: &AnnealOptions) -> Result<AnnealResult, BaselineError> {
    anneal_observed(start, eval, options, |_, _| {})
}

/// [`anneal`], calling `observe(attempts so far, best cost so far)` every
/// [`OBSERVE_EVERY`] attempts and at the end (the observer cannot change the
/// result: it sees numbers only). The running costs are the incremental
/// state's, the last one the full evaluation of the result (they agree to
/// the tolerance of [`IncrementalCost`]).
pub fn anneal_observed(
    start: Triangulation,
    eval: &Evaluator,
    options: &AnnealOptions,
    mut observe: impl FnMut(u64, f64),
) -> Result<AnnealResult, BaselineError> {
    options.check()?;
    let start_cost = eval.cost(&start);
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let slots = 3 * start.num_triangles();
    let draw = |rng: &mut ChaCha8Rng| {
        let s = rng.random_range(0..slots);
        EdgeRef::new((s / 3) as u32, (s % 3) as u8)
    };

    let mut current = start.clone();
    let mut state = IncrementalCost::new(eval, &current);

    // The temperatures, from the uphill deltas of random flips of the start.
    // A start where no sampled flip goes uphill (a fan, which every flip
    // improves) takes the mean size of the sampled changes instead.
    let (mut uphill, mut up, mut size, mut any) = (0.0f64, 0u32, 0.0f64, 0u32);
    for _ in 0..options.samples {
        if let Ok(d) = state.delta_for_flip(&current, draw(&mut rng)) {
            if d != 0.0 && d.is_finite() {
                size += d.abs();
                any += 1;
                if d > 0.0 {
                    uphill += d;
                    up += 1;
                }
            }
        }
    }
    let mean_uphill = match (up, any) {
        (0, 0) => 0.0,
        (0, _) => size / f64::from(any),
        _ => uphill / f64::from(up),
    };
    let t0 = -mean_uphill / options.start_acceptance.ln();
    let t1 = -mean_uphill / options.end_acceptance.ln();
    // The cooling factor per attempt (multiplied in place; its rounding drift
    // over 1e9 attempts is far below any schedule difference that matters).
    let factor = if options.flips > 0 && t0 > 0.0 { (t1 / t0).powf(1.0 / options.flips as f64) } else { 1.0 };

    let mut best = Lagging::new(start.clone(), current.num_triangles());
    let mut best_cost = state.cost();
    let mut temperature = t0;
    let mut accepted = 0u64;
    for k in 0..options.flips {
        if k % OBSERVE_EVERY == 0 && k > 0 {
            observe(k, best_cost);
        }
        let e = draw(&mut rng);
        let u: f64 = rng.random();
        temperature *= factor;
        let Ok(delta) = state.delta_for_flip(&current, e) else { continue };
        let take = delta <= 0.0 || (temperature > 0.0 && u < (-delta / temperature).exp());
        if !take {
            continue;
        }
        state
            .flip(&mut current, e)
            .map_err(|err| BaselineError::Internal { what: "anneal", detail: err.to_string() })?;
        accepted += 1;
        best.push(e)?;
        if state.cost() < best_cost {
            best_cost = state.cost();
            best.mark_best();
        }
    }
    let best_tri = best.finish()?;
    let cost = eval.cost(&best_tri);
    observe(options.flips, cost.min(start_cost));
    let (triangulation, cost) = if cost <= start_cost { (best_tri, cost) } else { (start, start_cost) };
    Ok(AnnealResult {
        triangulation,
        cost,
        start_cost,
        attempts: options.flips,
        accepted,
        start_temperature: t0,
        end_temperature: t0 * factor.powf(options.flips as f64),
    })
}

/// The best state of a walk, kept as a copy of an earlier state (`base`)
/// plus the flips made since (`log`); `best` is the materialized best when
/// it is older than `base`.
struct Lagging {
    base: Triangulation,
    log: Vec<EdgeRef>,
    /// The best state is `base` + `log[..k]`.
    pending: Option<usize>,
    /// The best state, when it is not `base` + a prefix of `log`.
    best: Triangulation,
    limit: usize,
}

impl Lagging {
    fn new(start: Triangulation, triangles: usize) -> Lagging {
        Lagging { base: start.clone(), log: Vec::new(), pending: None, best: start, limit: (4 * triangles).max(1024) }
    }

    fn push(&mut self, e: EdgeRef) -> Result<(), BaselineError> {
        self.log.push(e);
        if self.log.len() >= self.limit {
            self.catch_up()?;
        }
        Ok(())
    }

    fn mark_best(&mut self) {
        self.pending = Some(self.log.len());
    }

    /// Replays the log on `base` (materializing the best on the way).
    fn catch_up(&mut self) -> Result<(), BaselineError> {
        let replay = |t: &mut Triangulation, es: &[EdgeRef]| -> Result<(), BaselineError> {
            for &e in es {
                t.flip(e).map_err(|err| BaselineError::Internal { what: "anneal replay", detail: err.to_string() })?;
            }
            Ok(())
        };
        let k = self.pending.take().unwrap_or(0);
        replay(&mut self.base, &self.log[..k])?;
        if k > 0 {
            self.best = self.base.clone();
        }
        replay(&mut self.base, &self.log[k..])?;
        self.log.clear();
        Ok(())
    }

    fn finish(mut self) -> Result<Triangulation, BaselineError> {
        if let Some(k) = self.pending {
            self.log.truncate(k);
            self.catch_up()?;
        }
        Ok(self.best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_criteria::Objective;
    use trivolve_geom::{delaunay, generate, PointSet};

    fn set(n: usize, seed: u64) -> PointSet {
        PointSet::new(generate::uniform(n, seed)).unwrap().points
    }

    #[test]
    fn anneal_is_deterministic_for_a_seed_and_budget() {
        let pts = set(80, 3);
        let eval = Evaluator::new(&Objective::parse("0.6*mw + 0.4*mamis").unwrap(), &pts);
        let run = |seed| anneal(delaunay(&pts), &eval, &AnnealOptions::new(20_000, seed)).unwrap();
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a.triangulation.triangles(), b.triangulation.triangles());
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        assert_eq!(a.accepted, b.accepted);
        assert_ne!(a.accepted, c.accepted, "another seed walks elsewhere");
    }

    #[test]
    fn anneal_is_never_worse_than_its_start_and_returns_a_valid_mesh() {
        for (objective, n) in [("mw", 60), ("mamia", 40), ("maxweight", 30), ("mw*mimas*mamis", 50)] {
            let pts = set(n, 5);
            let eval = Evaluator::new(&Objective::parse(objective).unwrap(), &pts);
            // Budgets from none to long: a short run at high temperature ends
            // far above its start, so only the best-visited rule saves it.
            for flips in [0, 50, 3_000, 30_000] {
                let r = anneal(delaunay(&pts), &eval, &AnnealOptions::new(flips, 1)).unwrap();
                r.triangulation.validate().unwrap();
                assert!(r.cost <= r.start_cost, "{objective} {flips}: {} > {}", r.cost, r.start_cost);
                assert_eq!(r.cost.to_bits(), eval.cost(&r.triangulation).to_bits());
            }
        }
    }

    #[test]
    fn anneal_improves_delaunay_on_weight_and_tracks_the_best_through_replays() {
        // 300 points: the log is replayed every 4 x 590 flips, many times over.
        let pts = set(300, 9);
        let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &pts);
        let r = anneal(delaunay(&pts), &eval, &AnnealOptions::new(200_000, 2)).unwrap();
        assert!(r.accepted > 10_000, "{}", r.accepted);
        assert!(r.cost < r.start_cost * 0.99, "{} vs {}", r.cost, r.start_cost);
        assert!(r.start_temperature > r.end_temperature && r.end_temperature > 0.0);
    }

    #[test]
    fn the_observer_sees_a_falling_best_and_the_final_cost() {
        let pts = set(100, 4);
        let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &pts);
        let mut seen = Vec::new();
        let r =
            anneal_observed(delaunay(&pts), &eval, &AnnealOptions::new(5 * OBSERVE_EVERY, 3), |k, c| seen.push((k, c)))
                .unwrap();
        assert_eq!(seen.len(), 5);
        // Running costs are incremental, the last a full evaluation: equal to 1e-9.
        assert!(seen.windows(2).all(|w| w[0].0 < w[1].0 && w[1].1 <= w[0].1 + 1e-9 * w[0].1.abs()), "{seen:?}");
        assert_eq!(seen.last().map(|s| s.1), Some(r.cost));
    }

    #[test]
    fn acceptances_outside_the_open_interval_are_refused() {
        let pts = set(10, 1);
        let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &pts);
        let bad = AnnealOptions { end_acceptance: 0.9, ..AnnealOptions::new(10, 1) };
        assert!(anneal(delaunay(&pts), &eval, &bad).is_err());
    }
}
