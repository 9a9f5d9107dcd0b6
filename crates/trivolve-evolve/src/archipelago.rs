//! The local archipelago: K islands on this machine's threads, synchronous
//! migration every `migration_interval` generations. Deterministic: the
//! result depends only on the points, the problem, the specs and the seed.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use trivolve_geom::Triangulation;

use crate::island::{Checkpoint, CheckpointError, Epoch, GenerationStats, Individual, Island};
use crate::migration::{plan, Topology};

use crate::{EvolveSpec, Problem, Region, SpecError, StopFlag, Termination};

/// How islands are arranged and exchange elites.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArchipelagoSpec {
    /// Number of islands (at least 1), each with its own population and generator.
    pub islands: usize,
    /// Generations per epoch (between migrations).
    pub migration_interval: u64,
    /// Elites each island receives per migration.
    pub migrants: usize,
    /// Which islands send elites to which ([`Topology`]).
    pub topology: Topology,
}

impl ArchipelagoSpec {
    /// One island, no migration: the paper.
    pub fn single() -> Self {
        ArchipelagoSpec { islands: 1, migration_interval: 1, migrants: 0, topology: Topology::Ring }
    }

    /// Checks the spec against the islands' `population`: at least one island, an interval of at
    /// least one generation, and fewer migrants than members. The error names the field.
    pub fn validate(&self, population: usize) -> Result<(), SpecError> {
        if self.islands == 0 {
            return Err(SpecError::new("islands", "must be at least 1, got 0".into()));
        }
        if self.migration_interval == 0 {
            return Err(SpecError::new("migration_interval", "must be at least 1, got 0".into()));
        }
        if self.migrants >= population {
            return Err(SpecError::new(
                "migrants",
                format!("must be smaller than the population ({population}), got {}", self.migrants),
            ));
        }
        Ok(())
    }

    /// Generations in the epoch that starts at `generation`: the migration
    /// interval, or a single generation when there is one island (so the
    /// termination rules are checked every generation, as in the paper).
    pub fn epoch_length(&self, generation: u64, total: u64) -> u64 {
        let len = if self.islands == 1 { 1 } else { self.migration_interval };
        len.min(total - generation)
    }
}

impl Default for ArchipelagoSpec {
    fn default() -> Self {
        ArchipelagoSpec { islands: 4, migration_interval: 10, migrants: 2, topology: Topology::Ring }
    }
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The generation count ran out ([`Termination::generations`]).
    Generations,
    /// The best improved too little within the stagnation window ([`Termination::stagnation`]).
    Stagnation,
    /// The wall-time limit passed ([`Termination::time_limit`]; the only rule that is not
    /// reproducible).
    TimeLimit,
    /// The best cost reached [`Termination::target`].
    Target,
    /// Stopped from outside through a [`StopFlag`] (a signal), keeping the best.
    Interrupted,
}

impl StopReason {
    /// Every reason, in the order of [`StopReason::name`]'s match.
    pub const ALL: [StopReason; 5] = [
        StopReason::Generations,
        StopReason::Stagnation,
        StopReason::TimeLimit,
        StopReason::Target,
        StopReason::Interrupted,
    ];

    /// The reason's one spelling, wherever people or files see it: the
    /// summary of `trivolve optimize`, `watch` and `jobs` of the cluster, and
    /// REPORT.json's `"stop"` (it is the serde name).
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Generations => "generations",
            StopReason::Stagnation => "stagnation",
            StopReason::TimeLimit => "time-limit",
            StopReason::Target => "target",
            StopReason::Interrupted => "interrupted",
        }
    }
}

/// Progress after each epoch.
#[derive(Clone, Debug)]
pub struct Progress {
    /// Generations evolved so far, over all epochs.
    pub generation: u64,
    /// The generation count the run stops at ([`Termination::generations`]).
    pub total: u64,
    /// The best cost over all islands so far.
    pub best_cost: f64,
    /// Every island finished the epoch (false after an interrupted one), so
    /// [`Archipelago::checkpoint`] is available.
    pub at_boundary: bool,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The best member found, over all islands and generations.
    pub best: Individual,
    /// The island that found it.
    pub best_island: usize,
    /// Generations evolved.
    pub generations: u64,
    /// Which rule ended the run.
    pub stop: StopReason,
    /// Per island, per generation.
    pub stats: Vec<Vec<GenerationStats>>,
    /// The best member of the initial populations.
    pub initial_best: Individual,
    /// Wall time the run took (not reproducible; for reports only).
    pub elapsed: Duration,
}

/// Islands plus a topology plus a migration policy.
pub struct Archipelago<P: Problem + ?Sized> {
    islands: Vec<Island<P>>,
    spec: ArchipelagoSpec,
    seed: u64,
    /// The run's state between epochs, from the first `run` on (or restored).
    run: Option<RunState>,
}

/// What a run keeps between epochs besides the islands.
struct RunState {
    driver: EpochDriver,
    stats: Vec<Vec<GenerationStats>>,
    /// What each island receives at the start of the next epoch.
    immigrants: Vec<Vec<Individual>>,
    initial_best: Individual,
    /// The driver ended the run for this reason (a raised flag is not
    /// recorded: a run stopped by it at a boundary can go on).
    stopped: Option<StopReason>,
    /// Every island is at the end of the driver's last epoch.
    at_boundary: bool,
}

/// A local run at an epoch boundary, as plain data: continue it with
/// [`Archipelago::restore`] and the same points and problem, and the run ends
/// bit-identical to one never stopped. No files here: the CLI stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArchipelagoCheckpoint {
    /// Per island, its checkpoint at the boundary.
    pub islands: Vec<Checkpoint>,
    /// The epoch driver: spec, termination, seed and best-ever history.
    pub driver: EpochDriver,
    /// Per island, the statistics of every generation so far.
    pub stats: Vec<Vec<GenerationStats>>,
    /// Per island, the immigrants it receives at the start of the next epoch.
    pub immigrants: Vec<Vec<(Vec<[u32; 3]>, f64)>>,
    /// The best member of the initial populations, as `(triangles, cost)`.
    pub initial_best: (Vec<[u32; 3]>, f64),
    /// Set when the run had already ended at this boundary.
    pub stopped: Option<StopReason>,
}

fn member(ind: &Individual) -> (Vec<[u32; 3]>, f64) {
    (ind.tri.triangles().to_vec(), ind.cost)
}

fn checkpoint_of<P: Problem + ?Sized>(islands: &[Island<P>], run: &RunState) -> Option<ArchipelagoCheckpoint> {
    if !run.at_boundary || run.driver.epoch() == 0 {
        return None;
    }
    Some(ArchipelagoCheckpoint {
        islands: islands.par_iter().map(Island::checkpoint).collect(),
        driver: run.driver.clone(),
        stats: run.stats.clone(),
        immigrants: run.immigrants.iter().map(|l| l.iter().map(member).collect()).collect(),
        initial_best: member(&run.initial_best),
        stopped: run.stopped,
    })
}

/// A run between two epochs, as [`Archipelago::run_observed`] shows it.
pub struct RunView<'a, P: Problem + ?Sized> {
    islands: &'a [Island<P>],
    run: &'a RunState,
}

impl<P: Problem + ?Sized> RunView<'_, P> {
    /// The run at this epoch boundary; `None` after an interrupted epoch
    /// (islands stopped at different generations).
    pub fn checkpoint(&self) -> Option<ArchipelagoCheckpoint> {
        checkpoint_of(self.islands, self.run)
    }

    /// The islands, in index order.
    pub fn islands(&self) -> &[Island<P>] {
        self.islands
    }
}

impl<P: Problem + ?Sized> Archipelago<P> {
    /// A fresh archipelago: `spec.islands` islands of `evolve`'s operators
    /// over `region` (points, their convex hull, or a domain: [`Region`]),
    /// each with its initial population built from its own generator of
    /// `seed` ([`island_rng`](crate::island_rng)).
    pub fn new<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        evolve: EvolveSpec,
        spec: ArchipelagoSpec,
        seed: u64,
    ) -> Self {
        Self::new_until(region, problem, evolve, spec, seed, &StopFlag::new())
    }

    /// [`Archipelago::new`] with interruptible initial populations (see
    /// [`Island::new_until`]).
    pub fn new_until<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        evolve: EvolveSpec,
        spec: ArchipelagoSpec,
        seed: u64,
        stop: &StopFlag,
    ) -> Self {
        Self::seeded_until(region, problem, evolve, spec, seed, Vec::new(), stop)
    }

    /// [`Archipelago::new_until`] where island i starts with the members
    /// `seeded[i]` (see [`Island::seeded_until`]); islands without an entry
    /// get none.
    pub fn seeded_until<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        evolve: EvolveSpec,
        spec: ArchipelagoSpec,
        seed: u64,
        mut seeded: Vec<Vec<Triangulation>>,
        stop: &StopFlag,
    ) -> Self {
        let region = region.into();
        seeded.resize_with(spec.islands, Vec::new);
        let islands = seeded
            .into_par_iter()
            .take(spec.islands)
            .enumerate()
            .map(|(i, members)| {
                Island::seeded_until(region, problem.clone(), evolve.clone(), seed, i as u32, members, stop)
            })
            .collect();
        Archipelago { islands, spec, seed, run: None }
    }

    /// Rebuilds the archipelago of a checkpoint; [`Archipelago::run_until`]
    /// then continues the run. Every member is checked against `region`.
    pub fn restore<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        evolve: EvolveSpec,
        cp: &ArchipelagoCheckpoint,
    ) -> Result<Self, CheckpointError> {
        let region = region.into();
        let spec = cp.driver.spec.clone();
        let k = spec.islands;
        if cp.islands.len() != k || cp.stats.len() != k || cp.immigrants.len() != k {
            return Err(CheckpointError::Decode(format!(
                "the archipelago has {k} islands, the checkpoint holds {} islands, {} statistics, {} immigrant lists",
                cp.islands.len(),
                cp.stats.len(),
                cp.immigrants.len()
            )));
        }
        let islands = cp
            .islands
            .par_iter()
            .map(|c| Island::restore(region, problem.clone(), evolve.clone(), c))
            .collect::<Result<Vec<_>, _>>()?;
        let individual = |k: usize, (tris, cost): &(Vec<[u32; 3]>, f64)| {
            region
                .member(tris.clone())
                .map(|tri| Individual { tri, cost: *cost })
                .map_err(|e| CheckpointError::Member { member: k, reason: e.to_string() })
        };
        let immigrants = cp
            .immigrants
            .iter()
            .map(|list| list.iter().enumerate().map(|(r, m)| individual(r, m)).collect::<Result<Vec<_>, _>>())
            .collect::<Result<Vec<_>, _>>()?;
        let run = RunState {
            driver: cp.driver.clone(),
            stats: cp.stats.clone(),
            immigrants,
            initial_best: individual(0, &cp.initial_best)?,
            stopped: cp.stopped,
            at_boundary: true,
        };
        Ok(Archipelago { islands, spec, seed: cp.driver.seed, run: Some(run) })
    }

    /// The islands, in index order.
    pub fn islands(&self) -> &[Island<P>] {
        &self.islands
    }

    /// The run at its last epoch boundary, when every island is at one: after
    /// a run that was not interrupted (and see [`RunView::checkpoint`]).
    /// `None` before the first epoch and after an interrupted one.
    pub fn checkpoint(&self) -> Option<ArchipelagoCheckpoint> {
        checkpoint_of(&self.islands, self.run.as_ref()?)
    }

    /// Runs to termination, calling `progress` after every epoch.
    pub fn run(&mut self, termination: &Termination, progress: impl FnMut(&Progress)) -> RunResult {
        self.run_until(termination, &StopFlag::new(), progress)
    }

    /// [`Archipelago::run`], stopping at the next safe point once `stop` is
    /// raised (also when it was raised before the run), with the flag's
    /// reason as the stop reason. The best is the best of the generations
    /// completed.
    pub fn run_until(
        &mut self,
        termination: &Termination,
        stop: &StopFlag,
        mut progress: impl FnMut(&Progress),
    ) -> RunResult {
        self.run_observed(termination, stop, |_, p| progress(p))
    }

    /// [`Archipelago::run_until`] whose callback also sees the run after each
    /// epoch (to take a [`RunView::checkpoint`]). A restored archipelago
    /// continues its run, under `termination`; one whose run had ended returns
    /// its result at once.
    pub fn run_observed(
        &mut self,
        termination: &Termination,
        stop: &StopFlag,
        mut observe: impl FnMut(&RunView<'_, P>, &Progress),
    ) -> RunResult {
        let started = Instant::now();
        let k = self.islands.len();
        let mut run = match self.run.take() {
            Some(mut run) => {
                run.driver.termination = termination.clone();
                run
            }
            None => RunState {
                driver: EpochDriver::new(self.spec.clone(), termination.clone(), self.seed),
                stats: vec![Vec::new(); k],
                immigrants: vec![Vec::new(); k],
                initial_best: self.best().1.clone(),
                stopped: None,
                at_boundary: true,
            },
        };
        let migrants = self.spec.migrants;
        let mut flagged = None;
        while run.stopped.is_none() && flagged.is_none() {
            let len = run.driver.next_len();
            let epochs: Vec<Epoch> = self
                .islands
                .par_iter_mut()
                .zip(run.immigrants.par_iter())
                .map(|(island, imm)| island.evolve_until(len, imm, migrants, stop))
                .collect();
            for (s, e) in run.stats.iter_mut().zip(&epochs) {
                s.extend(e.stats.iter().cloned());
            }
            let epoch_stats: Vec<&[GenerationStats]> = epochs.iter().map(|e| e.stats.as_slice()).collect();
            let elite_costs: Vec<Vec<f64>> = epochs.iter().map(|e| e.elites.iter().map(|i| i.cost).collect()).collect();
            let outcome = run.driver.finish_epoch(&epoch_stats, &elite_costs, started.elapsed());
            run.at_boundary = epochs.iter().all(|e| !e.interrupted);
            match outcome {
                EpochOutcome::Stop(reason) => run.stopped = Some(reason),
                EpochOutcome::Continue { immigrants: plan } => {
                    run.immigrants = plan
                        .into_iter()
                        .map(|picks| picks.into_iter().map(|(s, r)| epochs[s].elites[r].clone()).collect())
                        .collect();
                }
            }
            flagged = stop.reason();
            let progress = Progress {
                generation: run.driver.generation(),
                total: termination.generations,
                best_cost: run.driver.best_cost(),
                at_boundary: run.at_boundary,
            };
            observe(&RunView { islands: &self.islands, run: &run }, &progress);
        }
        let (best_island, best) = self.best();
        let result = RunResult {
            best: best.clone(),
            best_island,
            generations: run.driver.generation(),
            stop: flagged.or(run.stopped).unwrap_or(StopReason::Generations),
            stats: run.stats.clone(),
            initial_best: run.initial_best.clone(),
            elapsed: started.elapsed(),
        };
        self.run = Some(run);
        result
    }

    /// The best individual of all islands (ties: lowest island index).
    pub fn best(&self) -> (usize, &Individual) {
        let mut best = (0, self.islands[0].best());
        for (i, island) in self.islands.iter().enumerate().skip(1) {
            if island.best().cost < best.1.cost {
                best = (i, island.best());
            }
        }
        best
    }
}

/// The bookkeeping of a run between epochs: how long the next epoch is, the
/// best-ever history, when to stop and who migrates where. The local
/// archipelago and the cluster coordinator both drive their islands with it,
/// so their runs take the same decisions; it serializes so a coordinator can
/// persist it beside the island checkpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochDriver {
    spec: ArchipelagoSpec,
    termination: Termination,
    seed: u64,
    generation: u64,
    epoch: u64,
    /// Best-ever cost over all islands after each generation.
    history: Vec<f64>,
}

/// What to do after an epoch.
#[derive(Clone, Debug, PartialEq)]
pub enum EpochOutcome {
    /// End the run for this reason.
    Stop(StopReason),
    /// Run another epoch, after this migration.
    Continue {
        /// For each island, the `(source island, elite rank)` pairs it receives.
        immigrants: Vec<Vec<(usize, usize)>>,
    },
}

impl EpochDriver {
    /// A driver at generation 0 of a run of `spec` and `termination`, migrating with generators of
    /// `seed`.
    pub fn new(spec: ArchipelagoSpec, termination: Termination, seed: u64) -> Self {
        EpochDriver { spec, termination, seed, generation: 0, epoch: 0, history: Vec::new() }
    }

    /// The driver of `spec`, `termination` and `seed` after `epoch` epochs
    /// whose best-ever costs were `history` (one per generation): what
    /// [`EpochDriver::epoch`] and [`EpochDriver::history`] show, so a store
    /// can keep just those beside the run's spec and rebuild it bit for bit.
    pub fn resume(spec: ArchipelagoSpec, termination: Termination, seed: u64, epoch: u64, history: Vec<f64>) -> Self {
        EpochDriver { spec, termination, seed, generation: history.len() as u64, epoch, history }
    }

    /// Generations evolved so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// How the islands are arranged and how often they migrate.
    pub fn spec(&self) -> &ArchipelagoSpec {
        &self.spec
    }

    /// The run's stopping rules.
    pub fn termination(&self) -> &Termination {
        &self.termination
    }

    /// The job seed migrations and islands draw from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Epochs finished so far.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// The best-ever cost over all islands after each generation so far (never increases).
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// The best cost over all islands so far (infinite before the first epoch).
    pub fn best_cost(&self) -> f64 {
        self.history.last().copied().unwrap_or(f64::INFINITY)
    }

    /// Generations in the next epoch.
    pub fn next_len(&self) -> u64 {
        self.spec.epoch_length(self.generation, self.termination.generations)
    }

    /// Records an epoch: per island (in island order) its statistics and its
    /// elites' costs, best first. `elapsed` is the run's wall time so far.
    pub fn finish_epoch(
        &mut self,
        stats: &[&[GenerationStats]],
        elite_costs: &[Vec<f64>],
        elapsed: Duration,
    ) -> EpochOutcome {
        let len = stats.iter().map(|s| s.len()).min().unwrap_or(0);
        for g in 0..len {
            let best = stats.iter().map(|s| s[g].best_ever).fold(f64::INFINITY, f64::min);
            self.history.push(best);
        }
        self.generation += len as u64;
        let outcome = match check_termination(&self.termination, &self.history, elapsed) {
            Some(reason) => EpochOutcome::Stop(reason),
            None => EpochOutcome::Continue {
                immigrants: plan(self.spec.topology, elite_costs, self.spec.migrants, self.epoch, self.seed),
            },
        };
        self.epoch += 1;
        outcome
    }
}

/// The first rule that fires after a generation with best-ever history `history`.
pub fn check_termination(t: &Termination, history: &[f64], elapsed: Duration) -> Option<StopReason> {
    let g = history.len() as u64;
    let best = *history.last()?;
    if let Some(target) = t.target {
        if best <= target {
            return Some(StopReason::Target);
        }
    }
    if g >= t.generations {
        return Some(StopReason::Generations);
    }
    if let Some(s) = t.stagnation {
        let window = ((s.window * t.generations as f64).ceil() as u64).max(1);
        if g > window {
            let then = history[(g - window - 1) as usize];
            let improvement = then - best;
            if improvement < s.min_improvement * then.abs() {
                return Some(StopReason::Stagnation);
            }
        }
    }
    if let Some(limit) = t.time_limit {
        if elapsed >= limit {
            return Some(StopReason::TimeLimit);
        }
    }
    None
}

#[cfg(test)]
mod epoch_driver_tests {
    //! `EpochDriver` alone: synthetic statistics in, decisions out (no islands).

    use super::*;

    fn spec(islands: usize, interval: u64) -> ArchipelagoSpec {
        ArchipelagoSpec { islands, migration_interval: interval, migrants: 1, topology: Topology::Ring }
    }

    /// One island's statistics for `len` generations after `from`, its best-ever cost `best(g)`.
    fn stats(from: u64, len: u64, best: impl Fn(u64) -> f64) -> Vec<GenerationStats> {
        (from..from + len)
            .map(|g| GenerationStats { generation: g + 1, best_ever: best(g), best: best(g), ..Default::default() })
            .collect()
    }

    /// Runs an epoch in which island `i`'s best-ever cost is `best(i, g)`.
    fn epoch(d: &mut EpochDriver, islands: usize, best: impl Fn(usize, u64) -> f64, elapsed: Duration) -> EpochOutcome {
        let (from, len) = (d.generation(), d.next_len());
        let per: Vec<Vec<GenerationStats>> = (0..islands).map(|i| stats(from, len, |g| best(i, g))).collect();
        let refs: Vec<&[GenerationStats]> = per.iter().map(Vec::as_slice).collect();
        let elites: Vec<Vec<f64>> = (0..islands).map(|i| vec![best(i, from + len - 1)]).collect();
        d.finish_epoch(&refs, &elites, elapsed)
    }

    #[test]
    fn epochs_follow_the_migration_interval_and_stop_at_the_generation_budget() {
        let mut d = EpochDriver::new(spec(3, 3), Termination::generations(10), 7);
        let mut lens = Vec::new();
        let outcome = loop {
            lens.push(d.next_len());
            match epoch(&mut d, 3, |i, g| 100.0 - g as f64 - i as f64, Duration::ZERO) {
                EpochOutcome::Continue { .. } => {}
                stop => break stop,
            }
        };
        assert_eq!(lens, [3, 3, 3, 1], "the last epoch is what the budget leaves");
        assert_eq!(outcome, EpochOutcome::Stop(StopReason::Generations));
        assert_eq!((d.generation(), d.epoch()), (10, 4));
    }

    #[test]
    fn a_single_island_has_epochs_of_one_generation() {
        let d = EpochDriver::new(spec(1, 5), Termination::generations(10), 1);
        assert_eq!(d.next_len(), 1);
    }

    #[test]
    fn the_history_is_the_best_over_islands_of_each_generation() {
        let mut d = EpochDriver::new(spec(2, 2), Termination::generations(6), 3);
        assert_eq!(d.best_cost(), f64::INFINITY, "before the first epoch");
        // Island 1 is better at even generations, island 0 at odd ones.
        let best = |i: usize, g: u64| if g.is_multiple_of(2) == (i == 1) { 10.0 - g as f64 } else { 20.0 };
        epoch(&mut d, 2, best, Duration::ZERO);
        assert_eq!(d.history(), [10.0, 9.0]);
        assert_eq!(d.best_cost(), 9.0);
    }

    #[test]
    fn reaching_the_target_or_the_time_limit_stops_at_that_epoch() {
        let mut t = Termination::generations(100);
        t.target = Some(5.0);
        let mut d = EpochDriver::new(spec(2, 4), t, 1);
        assert!(matches!(epoch(&mut d, 2, |_, g| 10.0 - g as f64, Duration::ZERO), EpochOutcome::Continue { .. }));
        assert_eq!(epoch(&mut d, 2, |_, g| 10.0 - g as f64, Duration::ZERO), EpochOutcome::Stop(StopReason::Target));
        let mut t = Termination::generations(100);
        t.time_limit = Some(Duration::from_secs(2));
        let mut d = EpochDriver::new(spec(2, 4), t, 1);
        let same = |_: usize, _: u64| 1.0;
        assert!(matches!(epoch(&mut d, 2, same, Duration::from_secs(1)), EpochOutcome::Continue { .. }));
        assert_eq!(epoch(&mut d, 2, same, Duration::from_secs(2)), EpochOutcome::Stop(StopReason::TimeLimit));
    }

    #[test]
    fn migration_plans_are_the_topologys_and_the_same_for_the_same_seed() {
        let run = |seed: u64| {
            let mut d = EpochDriver::new(
                ArchipelagoSpec { islands: 4, migration_interval: 2, migrants: 2, topology: Topology::Random },
                Termination::generations(20),
                seed,
            );
            (0..5)
                .map(|_| match epoch(&mut d, 4, |i, g| 50.0 - g as f64 + i as f64, Duration::ZERO) {
                    EpochOutcome::Continue { immigrants } => immigrants,
                    stop => panic!("stopped early: {stop:?}"),
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(9), run(9));
        // Ring: island i receives island i - 1's elites, best first.
        let mut d = EpochDriver::new(spec(3, 2), Termination::generations(20), 9);
        match epoch(&mut d, 3, |_, _| 1.0, Duration::ZERO) {
            EpochOutcome::Continue { immigrants } => assert_eq!(immigrants, [vec![(2, 0)], vec![(0, 0)], vec![(1, 0)]]),
            stop => panic!("{stop:?}"),
        }
    }

    #[test]
    fn a_resumed_driver_equals_the_one_that_ran_and_decides_the_same() {
        let t = Termination::generations(12);
        let mut ran = EpochDriver::new(spec(3, 3), t.clone(), 5);
        let best = |i: usize, g: u64| 40.0 - g as f64 * 0.5 - i as f64;
        for _ in 0..2 {
            epoch(&mut ran, 3, best, Duration::ZERO);
        }
        let mut resumed = EpochDriver::resume(spec(3, 3), t, 5, ran.epoch(), ran.history().to_vec());
        assert_eq!(resumed, ran);
        assert_eq!(epoch(&mut resumed, 3, best, Duration::ZERO), epoch(&mut ran, 3, best, Duration::ZERO));
    }
}
