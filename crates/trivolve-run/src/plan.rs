//! Running a resolved run: its seeded initial members, the islands on a
//! thread pool of the run's own size, and what stops it from outside.

use std::sync::mpsc;
use std::time::Duration;

use trivolve_baselines::{island_members_until, Seed, SeedList};
use trivolve_criteria::Evaluator;
use trivolve_evolve::{
    ArchipelagoCheckpoint, LocalRun, OwnedRegion, Progress, Region, RunResult, RunSpec, RunView, StopFlag, StopReason,
    VertexOrder,
};
use trivolve_geom::{PointSet, Triangulation};

use crate::{RunError, RunOptions};

/// A run ready to start: the spec resolved for its points and the seeded
/// members every island starts with.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The validated spec of the run.
    pub spec: RunSpec,
    /// The seeded members every island starts with (`--initial`), in member order.
    pub initial: SeedList,
}

const DOMAIN_ORDER: &str = "hilbert numbers the points of a convex hull; a domain keeps the input's numbering";

/// How a run starts.
pub enum Start<'a> {
    /// New islands; `warm` (a triangulation of the same region) becomes
    /// member 0 of island 0, so the result is never worse than it.
    Fresh {
        /// A triangulation to start from, or `None` for the seeded members alone.
        warm: Option<Triangulation>,
    },
    /// The islands of a checkpoint taken with the same region and spec.
    Resume(&'a ArchipelagoCheckpoint),
}

/// A finished (or stopped) run.
pub struct Outcome {
    /// The run's result: best member, statistics, stop reason.
    pub result: RunResult,
    /// The Delaunay triangulation of the points, or the domain's constrained
    /// one (the normalization reference).
    pub reference: Triangulation,
}

impl Plan {
    /// `options` resolved for `points` points ([`RunOptions::resolve_for`])
    /// with their seeded-member list ([`RunOptions::initial`]).
    pub fn new(options: &RunOptions, points: usize) -> Result<Plan, RunError> {
        let spec = options.resolve_for(points)?;
        let initial = options.initial_for(&spec.objective, points)?;
        Ok(Plan { spec, initial })
    }

    /// [`Plan::new`] for a domain (`options` resolved for its `points`
    /// points): the greedy and MWT members triangulate the convex hull, so
    /// `--initial` naming them is refused, and the default list keeps only
    /// Delaunay (each island's constrained Delaunay member).
    pub fn for_domain(options: &RunOptions, points: usize) -> Result<Plan, RunError> {
        let mut plan = Plan::new(options, points)?;
        if plan.initial.needs_building() {
            if options.initial.is_some() {
                return Err(RunError::option(
                    "--initial",
                    "greedy and mwt members triangulate the convex hull, not a domain: \
                     use delaunay (the constrained Delaunay triangulation) or none",
                ));
            }
            plan.initial = if plan.initial.contains(Seed::Delaunay) { SeedList::delaunay() } else { SeedList::none() };
        }
        if plan.spec.vertex_order != VertexOrder::Input {
            if options.vertex_order.is_some() {
                return Err(RunError::option("--vertex-order", DOMAIN_ORDER));
            }
            // A domain's constrained edges keep the input's numbering.
            plan.spec.vertex_order = VertexOrder::Input;
        }
        Ok(plan)
    }

    /// Runs on `threads` threads (None: all cores; the result is the same
    /// for any number) until termination or `stop`. `evolving` is called
    /// once the islands are built, `epoch` after every epoch (with the view
    /// that can take a checkpoint).
    pub fn execute<'a>(
        &self,
        region: impl Into<Region<'a>>,
        start: Start<'_>,
        threads: Option<usize>,
        stop: &StopFlag,
        evolving: impl FnOnce() + Send,
        epoch: impl FnMut(&RunView<'_, Evaluator>, &Progress) + Send,
    ) -> Result<Outcome, RunError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| RunError::option("--threads", e.to_string()))?;
        let input = region.into();
        // The islands work in the spec's numbering; what they give back is
        // moved to the input's below.
        let (owned, renumbering) = match (self.spec.vertex_order, input) {
            (VertexOrder::Input, _) => (None, None),
            (VertexOrder::Hilbert, Region::Domain(_)) => {
                return Err(RunError::option("--vertex-order", DOMAIN_ORDER));
            }
            (VertexOrder::Hilbert, Region::Hull(points)) => {
                let (owned, renumbering) = OwnedRegion::hull(points.clone())
                    .numbered(VertexOrder::Hilbert)
                    .map_err(|e| RunError::option("--vertex-order", e.to_string()))?;
                (Some(owned), renumbering)
            }
        };
        let region = owned.as_ref().map_or(input, OwnedRegion::region);
        let outcome = pool.install(|| {
            let local = match start {
                Start::Fresh { warm } => {
                    // A stop (time limit, signal) while they are built keeps
                    // those finished; the islands then stop at once too.
                    let mut seeded =
                        seeded_members_until(region.points(), &self.initial, self.spec.archipelago.islands, stop)?;
                    let warm = match (&renumbering, warm) {
                        (Some(r), Some(w)) => Some(r.to_internal(w, region.points()).map_err(internal)?),
                        (_, w) => w,
                    };
                    if let (Some(warm), Some(first)) = (warm, seeded.first_mut()) {
                        // The warm start goes first, on island 0.
                        first.insert(0, warm);
                    }
                    LocalRun::fresh(region, &self.spec, seeded, stop)
                }
                Start::Resume(cp) => {
                    LocalRun::resume(region, &self.spec, cp).map_err(|e| RunError::Resume(e.to_string()))?
                }
            };
            evolving();
            let (result, reference) = local.run(stop, epoch);
            Ok::<_, RunError>(Outcome { result, reference })
        })?;
        match renumbering {
            None => Ok(outcome),
            Some(r) => {
                // In place: at a million points each mesh is 48 MB.
                let points = input.points();
                let Outcome { mut result, reference } = outcome;
                result.best.tri = r.to_input(result.best.tri, points).map_err(internal)?;
                result.initial_best.tri = r.to_input(result.initial_best.tri, points).map_err(internal)?;
                let reference = r.to_input(reference, points).map_err(internal)?;
                Ok(Outcome { result, reference })
            }
        }
    }
}

/// A renumbering refused a mesh of the run's own points: a bug, said as one.
fn internal(e: trivolve_geom::RenumberError) -> RunError {
    RunError::Internal(format!("moving a mesh between numberings: {e}"))
}

/// The members every island starts with besides its own
/// ([`trivolve_baselines::island_members`]: Delaunay is the spec's `seed_delaunay`), the same
/// on every island, as the coordinator hands them to a cluster job's islands.
pub fn seeded_members(points: &PointSet, list: &SeedList, islands: usize) -> Result<Vec<Vec<Triangulation>>, RunError> {
    seeded_members_until(points, list, islands, &StopFlag::new())
}

/// [`seeded_members`] that stops building once `stop` is raised, keeping
/// the members finished before ([`island_members_until`]).
pub fn seeded_members_until(
    points: &PointSet,
    list: &SeedList,
    islands: usize,
    stop: &StopFlag,
) -> Result<Vec<Vec<Triangulation>>, RunError> {
    let members: Vec<Triangulation> = island_members_until(points, list, &|| stop.is_raised())
        .map_err(|e| RunError::Seeds(e.to_string()))?
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    Ok(vec![members; islands])
}

/// The wall-time limit of a run: raises its stop flag with
/// [`StopReason::TimeLimit`] after the limit, from a thread of its own
/// (the optimizer never reads a clock). Dropping it disarms the timer and
/// ends the thread, so a finished run leaves nothing behind.
pub struct TimeLimit {
    _disarm: mpsc::Sender<()>,
}

impl TimeLimit {
    /// Starts the timer: `stop` is raised with [`StopReason::TimeLimit`] once `limit` has passed,
    /// unless the returned guard is dropped first.
    pub fn arm(stop: &StopFlag, limit: Duration) -> TimeLimit {
        let (disarm, disarmed) = mpsc::channel::<()>();
        let stop = stop.clone();
        std::thread::spawn(move || {
            // Nothing is ever sent: the wait ends at the limit, or early when
            // the sender is dropped (disconnected).
            if let Err(mpsc::RecvTimeoutError::Timeout) = disarmed.recv_timeout(limit) {
                stop.raise(StopReason::TimeLimit);
            }
        });
        TimeLimit { _disarm: disarm }
    }
}

#[cfg(test)]
mod tests {
    use trivolve_criteria::Objective;
    use trivolve_evolve::StopReason;
    use trivolve_geom::{delaunay, PointSet};

    use super::*;
    use crate::best_json;

    fn points() -> PointSet {
        PointSet::new(trivolve_geom::generate::uniform(30, 7)).unwrap().points
    }

    fn small() -> RunOptions {
        RunOptions {
            objective: "0.6*mw + 0.4*mamis".into(),
            population: Some(8),
            generations: 6,
            islands: Some(2),
            migration_interval: Some(3),
            seed: 5,
            ..RunOptions::default()
        }
    }

    fn run(options: &RunOptions, threads: usize, start: Start<'_>, stop: &StopFlag) -> Outcome {
        let points = points();
        let plan = Plan::new(options, points.len()).unwrap();
        plan.execute(&points, start, Some(threads), stop, || {}, |_, _| {}).unwrap()
    }

    #[test]
    fn the_same_options_give_the_same_best_json_on_any_number_of_threads() {
        let plan = Plan::new(&small(), 30).unwrap();
        let one = run(&small(), 1, Start::Fresh { warm: None }, &StopFlag::new());
        let two = run(&small(), 2, Start::Fresh { warm: None }, &StopFlag::new());
        assert_eq!(one.result.stop, StopReason::Generations);
        assert_eq!(one.result.generations, 6);
        assert_eq!(best_json(&one.result, &plan.spec), best_json(&two.result, &plan.spec));
        let other = run(&RunOptions { seed: 6, ..small() }, 1, Start::Fresh { warm: None }, &StopFlag::new());
        assert_ne!(best_json(&one.result, &plan.spec), best_json(&other.result, &plan.spec));
    }

    #[test]
    fn the_run_calls_back_once_evolving_and_after_every_epoch() {
        let points = points();
        let plan = Plan::new(&small(), points.len()).unwrap();
        let (mut evolving, mut epochs) = (0, Vec::new());
        let stop = StopFlag::new();
        plan.execute(
            &points,
            Start::Fresh { warm: None },
            Some(1),
            &stop,
            || evolving += 1,
            |_, p| epochs.push(p.generation),
        )
        .unwrap();
        assert_eq!((evolving, epochs), (1, vec![3, 6]));
    }

    #[test]
    fn a_warm_start_bounds_the_result_and_an_interrupted_run_says_so() {
        let stop = StopFlag::new();
        stop.raise(StopReason::Interrupted);
        let warm = delaunay(&points());
        let options = RunOptions { initial: Some("none".into()), ..small() };
        let out = run(&options, 1, Start::Fresh { warm: Some(warm.clone()) }, &stop);
        assert_eq!(out.result.stop, StopReason::Interrupted);
        let plan = Plan::new(&options, 30).unwrap();
        assert!(out.result.best.cost <= plan.spec.problem(&out.reference).cost(&warm));
        let text = best_json(&out.result, &plan.spec);
        assert!(text.contains("\n  \"stop\": \"interrupted\""), "{text}");
    }

    #[test]
    fn a_stop_before_the_seeds_are_built_leaves_them_out_and_the_run_still_ends_with_a_mesh() {
        let points = points();
        let list = SeedList::parse("delaunay,greedy,mwt", &Objective::parse("mw").unwrap()).unwrap();
        let stop = StopFlag::new();
        assert!(seeded_members_until(&points, &list, 2, &stop).unwrap().iter().all(|m| m.len() == 2));
        stop.raise(StopReason::TimeLimit);
        let seeded = seeded_members_until(&points, &list, 2, &stop).unwrap();
        assert!(seeded.len() == 2 && seeded.iter().all(Vec::is_empty));
        let out = run(&small(), 1, Start::Fresh { warm: None }, &stop);
        assert_eq!((out.result.stop, out.result.generations), (StopReason::TimeLimit, 0));
        out.result.best.tri.validate().unwrap();
    }

    fn hilbert() -> RunOptions {
        RunOptions { vertex_order: Some(crate::VertexOrderArg::Hilbert), ..small() }
    }

    #[test]
    fn a_renumbered_run_gives_its_best_in_the_input_numbering_at_the_cost_it_reports() {
        let points = points();
        let plan = Plan::new(&hilbert(), points.len()).unwrap();
        assert_eq!(plan.spec.vertex_order, VertexOrder::Hilbert);
        let one = run(&hilbert(), 1, Start::Fresh { warm: None }, &StopFlag::new());
        let two = run(&hilbert(), 2, Start::Fresh { warm: None }, &StopFlag::new());
        assert_eq!(best_json(&one.result, &plan.spec), best_json(&two.result, &plan.spec));
        for t in [&one.result.best.tri, &one.result.initial_best.tri, &one.reference] {
            t.validate().unwrap();
            assert_eq!(t.points().points(), points.points(), "over the input's points, in their order");
        }
        let problem = plan.spec.problem(&one.reference);
        assert_eq!(problem.cost(&one.result.best.tri).to_bits(), one.result.best.cost.to_bits());
        assert_eq!(problem.cost(&one.result.initial_best.tri).to_bits(), one.result.initial_best.cost.to_bits());
        // The islands did work in another numbering: their history is not the input-order run's.
        let input = run(&small(), 1, Start::Fresh { warm: None }, &StopFlag::new());
        assert_ne!(one.result.stats, input.result.stats);
    }

    #[test]
    fn a_renumbered_run_takes_a_warm_start_in_the_input_numbering_and_resumes_to_the_same_bytes() {
        let points = points();
        let warm = delaunay(&points);
        let plan = Plan::new(&hilbert(), points.len()).unwrap();
        let fresh = || Start::Fresh { warm: Some(warm.clone()) };
        let mut checkpoint = None;
        let whole = plan
            .execute(
                &points,
                fresh(),
                Some(1),
                &StopFlag::new(),
                || {},
                |view, p| {
                    if p.generation == 3 {
                        checkpoint = view.checkpoint();
                    }
                },
            )
            .unwrap();
        assert!(whole.result.best.cost <= plan.spec.problem(&whole.reference).cost(&warm));
        let cp = checkpoint.expect("a checkpoint at the first epoch's boundary");
        let resumed = plan.execute(&points, Start::Resume(&cp), Some(1), &StopFlag::new(), || {}, |_, _| {}).unwrap();
        assert_eq!(best_json(&resumed.result, &plan.spec), best_json(&whole.result, &plan.spec));
    }

    #[test]
    fn the_vertex_order_follows_the_size_rule_and_a_domain_keeps_the_input_numbering() {
        let auto = RunOptions::default();
        assert_eq!(auto.resolve_for(crate::HILBERT_FROM_POINTS - 1).unwrap().vertex_order, VertexOrder::Input);
        assert_eq!(auto.resolve_for(crate::HILBERT_FROM_POINTS).unwrap().vertex_order, VertexOrder::Hilbert);
        let paper = RunOptions { preset: crate::Preset::Paper, ..RunOptions::default() };
        assert_eq!(paper.resolve_for(1_000_000).unwrap().vertex_order, VertexOrder::Input);
        let input = RunOptions { vertex_order: Some(crate::VertexOrderArg::Input), ..RunOptions::default() };
        assert_eq!(input.resolve_for(1_000_000).unwrap().vertex_order, VertexOrder::Input);
        assert_eq!(hilbert().resolve_for(5).unwrap().vertex_order, VertexOrder::Hilbert);
        // On a domain the rule gives way; asked for, it is refused naming the flag.
        let plan = Plan::for_domain(&auto, crate::HILBERT_FROM_POINTS).unwrap();
        assert_eq!(plan.spec.vertex_order, VertexOrder::Input);
        let e = Plan::for_domain(&hilbert(), 30).unwrap_err();
        assert_eq!(e.option_name().as_deref(), Some("vertex_order"));
        assert!(e.to_string().contains("a domain keeps the input's numbering"), "{e}");
    }

    #[test]
    fn a_time_limit_raises_the_stop_flag_with_its_reason() {
        let stop = StopFlag::new();
        let _limit = TimeLimit::arm(&stop, Duration::ZERO);
        // Bounded only as a guard against a hang: the timer fires at once.
        for _ in 0..10_000 {
            if stop.is_raised() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(stop.reason(), Some(StopReason::TimeLimit));
    }
}
