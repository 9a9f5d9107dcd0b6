//! The local archipelago: K islands on this machine's threads, synchronous
//! migration every `migration_interval` generations. Deterministic: the
//! result depends only on the points, the problem, the specs and the seed.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use trivolve_geom::PointSet;

use crate::island::{Epoch, GenerationStats, Individual, Island};
use crate::migration::{plan, Topology};

use crate::{EvolveSpec, Problem, SpecError, StopFlag, Termination};

/// How islands are arranged and exchange elites.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArchipelagoSpec {
    pub islands: usize,
    /// Generations per epoch (between migrations).
    pub migration_interval: u64,
    /// Elites each island receives per migration.
    pub migrants: usize,
    pub topology: Topology,
}

impl ArchipelagoSpec {
    /// One island, no migration: the paper.
    pub fn single() -> Self {
        ArchipelagoSpec { islands: 1, migration_interval: 1, migrants: 0, topology: Topology::Ring }
    }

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
    Generations,
    Stagnation,
    TimeLimit,
    Target,
    /// Stopped from outside through a [`StopFlag`] (a signal), keeping the best.
    Interrupted,
}

impl StopReason {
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
    pub generation: u64,
    pub total: u64,
    pub best_cost: f64,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub best: Individual,
    pub best_island: usize,
    pub generations: u64,
    pub stop: StopReason,
    /// Per island, per generation.
    pub stats: Vec<Vec<GenerationStats>>,
    /// The best member of the initial populations.
    pub initial_best: Individual,
    pub elapsed: Duration,
}

/// Islands plus a topology plus a migration policy.
pub struct Archipelago<P: Problem + ?Sized> {
    islands: Vec<Island<P>>,
    spec: ArchipelagoSpec,
    seed: u64,
}

impl<P: Problem + ?Sized> Archipelago<P> {
    pub fn new(points: &PointSet, problem: Arc<P>, evolve: EvolveSpec, spec: ArchipelagoSpec, seed: u64) -> Self {
        Self::new_until(points, problem, evolve, spec, seed, &StopFlag::new())
    }

    /// [`Archipelago::new`] with interruptible initial populations (see
    /// [`Island::new_until`]).
    pub fn new_until(
        points: &PointSet,
        problem: Arc<P>,
        evolve: EvolveSpec,
        spec: ArchipelagoSpec,
        seed: u64,
        stop: &StopFlag,
    ) -> Self {
        let islands = (0..spec.islands as u32)
            .into_par_iter()
            .map(|i| Island::new_until(points, problem.clone(), evolve.clone(), seed, i, stop))
            .collect();
        Archipelago { islands, spec, seed }
    }

    pub fn islands(&self) -> &[Island<P>] {
        &self.islands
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
        let started = Instant::now();
        let initial_best = self.best().1.clone();
        let k = self.islands.len();
        let mut stats: Vec<Vec<GenerationStats>> = vec![Vec::new(); k];
        let mut immigrants: Vec<Vec<Individual>> = vec![Vec::new(); k];
        let mut driver = EpochDriver::new(self.spec.clone(), termination.clone(), self.seed);
        let migrants = self.spec.migrants;
        let stop = loop {
            let len = driver.next_len();
            let epochs: Vec<Epoch> = self
                .islands
                .par_iter_mut()
                .zip(immigrants.par_iter())
                .map(|(island, imm)| island.evolve_until(len, imm, migrants, stop))
                .collect();
            for (s, e) in stats.iter_mut().zip(&epochs) {
                s.extend(e.stats.iter().cloned());
            }
            let epoch_stats: Vec<&[GenerationStats]> = epochs.iter().map(|e| e.stats.as_slice()).collect();
            let elite_costs: Vec<Vec<f64>> = epochs.iter().map(|e| e.elites.iter().map(|i| i.cost).collect()).collect();
            let outcome = driver.finish_epoch(&epoch_stats, &elite_costs, started.elapsed());
            progress(&Progress {
                generation: driver.generation(),
                total: termination.generations,
                best_cost: driver.best_cost(),
            });
            if let Some(reason) = stop.reason() {
                break reason;
            }
            match outcome {
                EpochOutcome::Stop(reason) => break reason,
                EpochOutcome::Continue { immigrants: plan } => {
                    immigrants = plan
                        .into_iter()
                        .map(|picks| picks.into_iter().map(|(s, r)| epochs[s].elites[r].clone()).collect())
                        .collect();
                }
            }
        };
        let (best_island, best) = self.best();
        RunResult {
            best: best.clone(),
            best_island,
            generations: driver.generation(),
            stop,
            stats,
            initial_best,
            elapsed: started.elapsed(),
        }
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
    Stop(StopReason),
    /// For each island, the `(source island, elite rank)` pairs it receives.
    Continue {
        immigrants: Vec<Vec<(usize, usize)>>,
    },
}

impl EpochDriver {
    pub fn new(spec: ArchipelagoSpec, termination: Termination, seed: u64) -> Self {
        EpochDriver { spec, termination, seed, generation: 0, epoch: 0, history: Vec::new() }
    }

    /// Generations evolved so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Epochs finished so far.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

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
