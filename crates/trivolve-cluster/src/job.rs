//! The cluster's own model of a job, independent of protobuf: what the
//! engine decides on, the store keeps and the command line shows.
//!
//! Protobuf enums and messages are converted to these types at the gRPC
//! edge (the service handlers, the worker session, the client: see
//! `crate::wire`) and nowhere else; nothing here but the tests names
//! `trivolve_proto::v1`.

use std::fmt;

use trivolve_baselines::SeedList;
use trivolve_criteria::Term;
use trivolve_evolve::pareto::{ParetoSpec, Selection};
use trivolve_evolve::{GenerationStats, OwnedRegion, RunSpec, StopReason};
use trivolve_geom::{DomainSpec, PointSet, Triangulation};

/// Where a job is in its life: queued, running, then one of three ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JobState {
    /// Stored, waiting for a running slot (or for its seeded members).
    Queued,
    /// Its islands run on workers.
    Running,
    /// Stopped by its termination rule or a time limit, with a result.
    Succeeded,
    /// Stopped by an error (no result, or one that cannot be trusted).
    Failed,
    /// Stopped by a client.
    Cancelled,
}

impl JobState {
    /// Every state, in the order of a job's life.
    pub const ALL: [JobState; 5] =
        [JobState::Queued, JobState::Running, JobState::Succeeded, JobState::Failed, JobState::Cancelled];

    /// Whether the job has ended: it never changes state again.
    pub fn is_terminal(self) -> bool {
        matches!(self, JobState::Succeeded | JobState::Failed | JobState::Cancelled)
    }

    /// Its name as `trivolve jobs` and the metrics' labels show it.
    pub fn name(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Succeeded => "succeeded",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    /// The number the job store keeps for it. Stable: stored data depends on
    /// it (and it equals the `trivolve.v1.JobState` value, so the wire
    /// conversion is a lookup that cannot drift).
    pub fn code(self) -> i32 {
        match self {
            JobState::Queued => 1,
            JobState::Running => 2,
            JobState::Succeeded => 3,
            JobState::Failed => 4,
            JobState::Cancelled => 5,
        }
    }

    /// The state of a stored (or sent) number; `None` for any other.
    pub fn from_code(code: i32) -> Option<JobState> {
        JobState::ALL.into_iter().find(|s| s.code() == code)
    }
}

impl fmt::Display for JobState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a job stopped: one of a local run's reasons (its termination rule,
/// its own time limit, an interruption), or the coordinator's wall-time limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// What stops `trivolve optimize` too.
    Run(StopReason),
    /// The coordinator's limit on a job's wall time (`--max-job-seconds`).
    WallTimeLimit,
}

impl Stop {
    /// Its one spelling, as `trivolve optimize`'s summary and REPORT.json
    /// write it ([`StopReason::name`]), `wall-time-limit` for the coordinator's.
    pub fn name(self) -> &'static str {
        match self {
            Stop::Run(r) => r.name(),
            Stop::WallTimeLimit => "wall-time-limit",
        }
    }
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a job runs: the spec of `trivolve optimize` and the seeded members
/// its islands start with (empty: random initial populations only).
#[derive(Clone, Debug, PartialEq)]
pub struct JobSpec {
    /// Objective, evolution, archipelago, termination and seed.
    pub run: RunSpec,
    /// The `--initial` members (Delaunay, greedy, MWT) of every island.
    pub initial: SeedList,
    /// `Some`: a Pareto front of these criteria instead of one best under
    /// `run.objective` (`trivolve submit --pareto`).
    pub pareto: Option<ParetoCriteria>,
}

/// What makes a job a Pareto job: its criteria and how survival truncates a front.
#[derive(Clone, Debug, PartialEq)]
pub struct ParetoCriteria {
    /// 2 to 4 distinct unweighted terms, each an axis of the front.
    pub terms: Vec<Term>,
    /// Crowding distance (NSGA-II) or hypervolume contributions.
    pub selection: Selection,
}

impl JobSpec {
    /// The multi-objective run of a Pareto job (`None` for one objective):
    /// the spec `trivolve optimize --pareto` runs with the same options.
    pub fn pareto_spec(&self) -> Option<ParetoSpec> {
        self.pareto.as_ref().map(|p| ParetoSpec {
            evolve: self.run.evolve.clone(),
            archipelago: self.run.archipelago.clone(),
            generations: self.run.termination.generations,
            seed: self.run.seed,
            selection: p.selection,
        })
    }
}

/// A job to submit: its points, its spec and a label.
#[derive(Clone, Copy, Debug)]
pub struct NewJob<'a> {
    /// The points to triangulate, with their heights and check points when
    /// they have them (the terrain criteria read them).
    pub points: &'a PointSet,
    /// The domain (its segments index `points`), or `None` for their convex hull.
    pub domain: Option<&'a DomainSpec>,
    /// What to run.
    pub spec: &'a JobSpec,
    /// Merge duplicate points instead of refusing the job.
    pub merge_duplicates: bool,
    /// A label people see (`trivolve jobs`).
    pub name: &'a str,
}

/// A job as the coordinator shows it: its state and progress.
#[derive(Clone, Debug, PartialEq)]
pub struct JobView {
    /// Its id (`job-7`).
    pub id: String,
    /// The label it was submitted with.
    pub name: String,
    /// Where it is in its life.
    pub state: JobState,
    /// What it runs; `None` in a listing (which leaves specs out).
    pub spec: Option<JobSpec>,
    /// Its number of points (after merging duplicates).
    pub points: u32,
    /// Epochs finished.
    pub epoch: u64,
    /// Generations finished (every island runs the same number).
    pub generation: u64,
    /// The generations its termination rule allows.
    pub total_generations: u64,
    /// The best cost so far; `None` before the first epoch.
    pub best_cost: Option<f64>,
    /// Islands running now.
    pub islands_running: u32,
    /// Workers holding its islands now.
    pub workers: u32,
    /// Why it stopped; `None` while it runs (and for a failed or cancelled job).
    pub stop: Option<Stop>,
    /// Why it failed (empty otherwise).
    pub error: String,
    /// When it was submitted, started and ended, in Unix milliseconds (0: not yet).
    pub created_unix_ms: i64,
    /// See [`JobView::created_unix_ms`].
    pub started_unix_ms: i64,
    /// See [`JobView::created_unix_ms`].
    pub finished_unix_ms: i64,
    /// The token name that submitted it (empty without tokens).
    pub owner: String,
    /// Whether it has a domain, heights or check points (false from a
    /// coordinator that does not know them).
    pub has_geometry: bool,
}

/// One page of a job listing, newest first.
#[derive(Clone, Debug, PartialEq)]
pub struct JobPage {
    /// The jobs, without their specs.
    pub jobs: Vec<JobView>,
    /// The token of the next page; empty on the last.
    pub next_page_token: String,
}

/// One event of a job's event sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct JobEvent {
    /// The job's id.
    pub job_id: String,
    /// Increases by one per event of the job, from 1 (cluster events count
    /// even when they are not sent, so a watcher may see gaps).
    pub sequence: u64,
    /// When it happened, in Unix milliseconds.
    pub unix_ms: i64,
    /// What happened; `None` for a kind of event this build does not know.
    pub kind: Option<EventKind>,
}

impl JobEvent {
    /// Whether it is one of the cluster's events (a worker lost, islands
    /// moved, a coordinator restarted), which `WatchJob` sends only when
    /// asked (`include_cluster_events`): a client built before they existed
    /// never receives an event it cannot decode.
    pub fn is_cluster_event(&self) -> bool {
        matches!(
            self.kind,
            Some(EventKind::WorkerLost { .. } | EventKind::IslandsMoved(_) | EventKind::CoordinatorRestarted { .. })
        )
    }

    /// Whether it is the job's last event: a change into an end state.
    pub fn is_terminal(&self) -> bool {
        matches!(&self.kind, Some(EventKind::State { state, .. }) if state.is_terminal())
    }
}

/// What a [`JobEvent`] says.
#[derive(Clone, Debug, PartialEq)]
pub enum EventKind {
    /// The job changed state.
    State {
        /// Its new state.
        state: JobState,
        /// Why it stopped, for an end.
        stop: Option<Stop>,
        /// Why it failed (empty otherwise).
        error: String,
    },
    /// An epoch ended.
    Progress(Progress),
    /// A worker holding some of its islands went away; they re-run elsewhere
    /// from their last checkpoint.
    WorkerLost {
        /// The worker's name.
        worker: String,
        /// The job's islands it held.
        islands: Vec<u32>,
        /// Why, in words ("missed heartbeats", "disconnected", ...).
        reason: String,
    },
    /// Islands changed worker at an epoch boundary.
    IslandsMoved(Vec<IslandMove>),
    /// The coordinator started again and resumed the job from its store.
    CoordinatorRestarted {
        /// The epoch it resumed from.
        resumed_epoch: u64,
    },
}

/// The job after an epoch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// Epochs finished.
    pub epoch: u64,
    /// Generations finished.
    pub generation: u64,
    /// The generations its termination rule allows.
    pub total_generations: u64,
    /// The best cost so far.
    pub best_cost: f64,
    /// The best mesh's criteria, by name.
    pub best_criteria: Vec<CriterionValue>,
    /// Every island, in island order.
    pub islands: Vec<IslandProgress>,
    /// Islands running now.
    pub islands_running: u32,
    /// Workers holding its islands now.
    pub workers: u32,
    /// A Pareto job's: the joint front's size after the epoch (0 otherwise),
    pub front_size: u32,
    /// and its hypervolume (against the reference point of the front so
    /// far and the references, as `trivolve optimize --pareto` measures it).
    pub hypervolume: Option<f64>,
}

/// One criterion's value on a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionValue {
    /// Its name (`mw`).
    pub criterion: String,
    /// Its value.
    pub value: f64,
}

/// One island after an epoch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IslandProgress {
    /// Its index.
    pub island: u32,
    /// Its generation.
    pub generation: u64,
    /// The best cost it ever had, its population's best, mean and worst now.
    pub best_ever: f64,
    /// See [`IslandProgress::best_ever`].
    pub best: f64,
    /// See [`IslandProgress::best_ever`].
    pub mean: f64,
    /// See [`IslandProgress::best_ever`].
    pub worst: f64,
    /// The worker that ran its epoch.
    pub worker: String,
}

/// An island that changed worker.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IslandMove {
    /// Its index.
    pub island: u32,
    /// The worker it left; empty when it was not placed before.
    pub from_worker: String,
    /// The worker it went to.
    pub to_worker: String,
}

/// A job's best triangulation: final once the job has succeeded, the best
/// so far before.
#[derive(Clone, Debug)]
pub struct JobResult {
    /// The job's id.
    pub job_id: String,
    /// The job's state.
    pub state: JobState,
    /// Whether the job has succeeded and this is its result for good.
    pub complete: bool,
    /// The epoch and generation it is from.
    pub epoch: u64,
    /// See [`JobResult::epoch`].
    pub generation: u64,
    /// Its cost, bit for bit the coordinator's.
    pub cost: f64,
    /// The island that found it (ties: the lowest index).
    pub island: u32,
    /// The best mesh, of the job's points as stored (duplicates merged), validated.
    pub mesh: Triangulation,
    /// What the job triangulates: its points (with their heights and check
    /// points) and its domain (the normalization reference is its Delaunay).
    pub region: OwnedRegion,
    /// Its criteria, by name.
    pub criteria: Vec<CriterionValue>,
    /// Why the job stopped (`None` while it runs).
    pub stop: Option<Stop>,
    /// The objective as text.
    pub objective: String,
    /// The job's seed.
    pub seed: u64,
    /// Per island, in island order, its generation statistics as stored
    /// (only when asked for; bounded per job).
    pub islands: Vec<Vec<GenerationStats>>,
    /// A Pareto job's front (`mesh` is then its first member's, `cost` 0).
    pub front: Option<Front>,
}

/// A Pareto job's front: FRONT.json's members, in its order.
#[derive(Clone, Debug)]
pub struct Front {
    /// The criteria's names (`mw`, `mamis{x>=0}`), the axes' order.
    pub criteria: Vec<String>,
    /// The members, sorted by the first criterion (best first), then the next.
    pub members: Vec<FrontMember>,
}

/// One member of a front.
#[derive(Clone, Debug)]
pub struct FrontMember {
    /// Its mesh of the job's points, validated.
    pub mesh: Triangulation,
    /// Each criterion's raw value, bit for bit the coordinator's.
    pub values: Vec<f64>,
}

/// A worker attached to the coordinator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorkerView {
    /// Its name.
    pub name: String,
    /// Threads it claims (as capped by the coordinator).
    pub threads: u32,
    /// Islands it holds now, of every job.
    pub islands_held: u32,
    /// The islands it holds of jobs the caller may see: (job id, island).
    pub islands: Vec<(String, u32)>,
    /// Island-epochs it has answered since it attached.
    pub epochs_done: u64,
    /// Its last heartbeat and when it attached, in Unix milliseconds.
    pub last_heartbeat_unix_ms: i64,
    /// See [`WorkerView::last_heartbeat_unix_ms`].
    pub attached_unix_ms: i64,
}

#[cfg(test)]
mod tests {
    use super::JobState;
    use trivolve_proto::v1;

    #[test]
    fn only_the_three_ends_are_terminal() {
        let ends: Vec<JobState> = JobState::ALL.into_iter().filter(|s| s.is_terminal()).collect();
        assert_eq!(ends, [JobState::Succeeded, JobState::Failed, JobState::Cancelled]);
    }

    #[test]
    fn codes_round_trip_and_equal_the_wire_values() {
        for s in JobState::ALL {
            assert_eq!(JobState::from_code(s.code()), Some(s));
            let wire = v1::JobState::try_from(s.code()).map(|w| w.as_str_name().to_ascii_lowercase());
            assert_eq!(wire, Ok(format!("job_state_{}", s.name())));
        }
        assert_eq!(JobState::from_code(0), None, "UNSPECIFIED is no state");
        assert_eq!(JobState::from_code(6), None);
    }
}
