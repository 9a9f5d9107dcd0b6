//! What the engine and a worker say to each other, in the cluster's own
//! types: the engine decides on these and keeps them in its state; the
//! worker session converts them to and from the protobuf stream
//! (`crate::wire`), and nothing else does.
//!
//! Members cross as raw triangle arrays with their costs ([`RawMember`], as
//! `trivolve_evolve::Checkpoint` holds its population): the engine rebuilds
//! and checks a worker's meshes against the job's points itself, and never
//! rebuilds the immigrants it only forwards.

use std::sync::Arc;

use trivolve_evolve::pareto::{ParetoCheckpoint, ParetoGenerationStats};
use trivolve_evolve::{Checkpoint, GenerationStats, OwnedRegion};
use trivolve_geom::Triangulation;
use trivolve_proto::FieldError;

use crate::job::JobSpec;

/// A member as it crosses the network: its triangles and its cost.
pub(crate) type RawMember = (Vec<[u32; 3]>, f64);

/// A mesh as it crosses the network: its triangles (a Pareto member's
/// values follow from it, so none are sent).
pub(crate) type RawMesh = Vec<[u32; 3]>;

/// What an island evolves in one epoch: how many generations, after
/// receiving which immigrants (best first, as the sender chose them).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct EpochInput {
    /// The job epoch it belongs to (0 first).
    pub epoch: u64,
    pub generations: u64,
    pub immigrants: Vec<RawMember>,
    /// A Pareto job's: the non-dominated members received, in the order
    /// their sources sent them.
    pub pareto_immigrants: Vec<RawMesh>,
}

/// How an island the worker does not hold starts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Start {
    /// A fresh island (its seeded members, then random ones).
    Fresh,
    /// From its latest checkpoint.
    Checkpoint(Arc<Checkpoint>),
    /// A Pareto island from its latest checkpoint.
    ParetoCheckpoint(Arc<ParetoCheckpoint>),
}

/// One island epoch for a worker to run.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RunEpoch {
    pub job_id: String,
    pub island: u32,
    /// The engine's number of this request, which the answer repeats.
    pub task: u64,
    /// `None`: the worker holds the island in memory.
    pub start: Option<Start>,
    /// The inputs of the epochs since the start, replayed before `current`.
    pub replay: Vec<EpochInput>,
    pub current: EpochInput,
    /// Elites to return.
    pub emigrants: u32,
    /// Return a checkpoint after this epoch.
    pub checkpoint_after: bool,
    /// Return the island's best member (the engine holds none for it yet).
    pub want_best: bool,
}

/// A job's points, spec and seeded members, sent before its first epoch on a worker.
#[derive(Clone, Debug)]
pub(crate) struct LoadJob {
    pub job_id: String,
    /// The job's points (with heights and check points) and its domain.
    pub region: OwnedRegion,
    pub spec: JobSpec,
    pub initial: Arc<[Triangulation]>,
}

/// Why a worker drops a job or some of its islands (it only logs it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DropReason {
    Finished,
    Cancelled,
    Failed,
    TimeLimit,
    /// Its islands run elsewhere from now on.
    Moved,
}

/// A worker forgets islands of a job (`islands` empty: the whole job).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct DropJob {
    pub job_id: String,
    pub islands: Vec<u32>,
    pub reason: DropReason,
}

/// A message from the engine to a worker.
#[derive(Clone, Debug)]
pub(crate) enum ToWorker {
    Load(Box<LoadJob>),
    Run(RunEpoch),
    Drop(DropJob),
}

/// An island's answer to a [`RunEpoch`], as sent: nothing in it is believed
/// before the engine's checks (`engine::check_epoch`).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct EpochReport {
    pub epoch: u64,
    /// Best first.
    pub elites: Vec<RawMember>,
    /// One per generation evolved.
    pub stats: Vec<GenerationStats>,
    pub best: Option<RawMember>,
    pub checkpoint: Option<Checkpoint>,
    /// What the worker spent evolving.
    pub elapsed_us: u64,
    /// A Pareto island's: its emigrants (least crowded non-dominated members),
    pub pareto_emigrants: Vec<RawMesh>,
    /// one entry per generation (its statistics and its front's oriented values),
    pub pareto_generations: Vec<(ParetoGenerationStats, Vec<Vec<f64>>)>,
    /// and its checkpoint after the epoch.
    pub pareto_checkpoint: Option<ParetoCheckpoint>,
}

/// Why a worker did not run a task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Refusal {
    /// It no longer holds what the task needs (restart the island).
    MissingState,
    /// It blames the job (a kind this build does not know counts as this).
    JobError,
}

/// A message from a worker to the engine.
#[derive(Debug)]
pub(crate) enum FromWorker {
    /// The answer to task `task`; `report` is `Err` when the message cannot
    /// be read as one (the field named), which drops the worker.
    EpochDone {
        job_id: String,
        island: u32,
        task: u64,
        report: Result<Box<EpochReport>, FieldError>,
        /// The message's encoded size, and its checkpoint's.
        bytes: u64,
        checkpoint_bytes: u64,
    },
    TaskFailed {
        job_id: String,
        island: u32,
        task: u64,
        kind: Refusal,
        reason: String,
    },
    /// A heartbeat (or a repeated hello): the worker is alive.
    Alive,
}
