//! `trivolve-evolve`: the genetic optimizer of Kolingerová & Ferko's
//! "Multicriteria-optimized triangulations", section 3, as a library.
//!
//! | paper | here |
//! |---|---|
//! | individual | [`Individual`]: a `Triangulation` and its cost |
//! | initial population: random-order incremental insertion | [`Island::new`] via `trivolve_geom::random_insertion` |
//! | roulette-wheel selection, pop_size spins | [`selection`] |
//! | mutation: each inner edge flipped with p_m if legal | [`mutation::mutate`] |
//! | DeWall crossover, reduced and full | [`crossover::crossover`] |
//! | termination: generations, < 1 % within 0.75 x generations | [`Termination`] |
//! | best of all generations kept | [`Island::best`], [`RunResult::best`] |
//!
//! Islands ([`Island`]) are pure and deterministic: no I/O, no clocks; their
//! result depends only on the points, the problem, the spec and the seed, not
//! on the number of threads. The local [`Archipelago`] runs several islands
//! with synchronous migration; the cluster runs the same `Island` type.

pub mod archipelago;
pub mod crossover;
pub mod island;
mod memetic;
pub mod migration;
pub mod mutation;
pub mod pareto;
mod region;
mod run;
pub mod selection;
mod spec;
mod stop;

pub use archipelago::{
    check_termination, Archipelago, ArchipelagoCheckpoint, ArchipelagoSpec, EpochDriver, EpochOutcome, Progress,
    RunResult, RunView, StopReason,
};
pub use island::{island_rng, Checkpoint, CheckpointError, Epoch, GenerationStats, Individual, Island};
pub use migration::Topology;
pub use region::{OwnedRegion, Region, RegionError, DOMAIN_SHUFFLE_P, DOMAIN_SHUFFLE_PASSES};
pub use run::{optimize, optimize_until, LocalRun, RunSpec, VertexOrder};
pub use spec::{CrossoverKind, EvolveSpec, InitKind, LocalSearch, Selection, SpecError, Stagnation, Termination};
pub use stop::StopFlag;

use trivolve_criteria::Evaluator;
use trivolve_geom::Triangulation;

/// What an island minimizes: one scalar cost per triangulation (the problem,
/// in pagmo's terms). `trivolve_criteria::Objective` is the real one.
pub trait Problem: Send + Sync {
    /// The cost of `tri`, lower is better. A pure function of the triangulation: runs are
    /// reproducible only if the same mesh always costs the same bits.
    fn cost(&self, tri: &Triangulation) -> f64;

    /// The incremental path: an objective whose cost changes under flips can
    /// be priced without a full evaluation (`trivolve_criteria::IncrementalCost`),
    /// which the memetic operators ([`LocalSearch`]) need. `None` (the
    /// default, e.g. for a closure): full evaluations only, local search off.
    fn evaluator(&self) -> Option<&Evaluator> {
        None
    }
}

impl<F: Fn(&Triangulation) -> f64 + Send + Sync> Problem for F {
    fn cost(&self, tri: &Triangulation) -> f64 {
        self(tri)
    }
}
