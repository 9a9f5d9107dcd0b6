//! The coordinator's engine: one thread that owns every job, island and
//! worker, takes every scheduling decision, and is the only writer of the
//! job store.
//!
//! It runs each job exactly as `trivolve_evolve::Archipelago::run` does:
//! every island evolves `EpochDriver::next_len()` generations after
//! receiving its immigrants, returning `migrants` elites; when all islands of
//! the job have reported, `EpochDriver::finish_epoch` (in island order)
//! decides whether to stop and who receives which elites. Only *where* an
//! island runs differs, and that never reaches its numbers:
//!
//! - an island sticks to its worker, which keeps it in memory between epochs;
//! - an island without a worker (new job, lost worker, restarted
//!   coordinator, rebalancing) is started on another one from its last
//!   checkpoint (or fresh), and the epochs since are replayed from the
//!   stored inputs before the current one runs;
//! - results arriving for a superseded task are ignored.
//!
//! The decisions are pure and live elsewhere: where islands run in
//! [`crate::schedule`], how a job ends in [`crate::lifecycle`], what an
//! epoch's end, a lost worker or a joining one does to a running job in
//! [`crate::running`]. This module is the shell: it reads the clocks and the
//! channels, checks what workers send, and applies those decisions' effects
//! to the store, the workers' streams and the watchers.
//!
//! Everything an epoch changes is committed in one store transaction before
//! any client hears of it, so a restarted engine resumes every job from the
//! store alone. The workers already run the next epoch while that commit is
//! written: their answers count only for this engine, which holds in memory
//! what it commits. The engine never blocks on the network: it talks to gRPC
//! handlers through channels ([`Command`] in, worker messages and published
//! events out).
//!
//! A Pareto job runs the same way with `ParetoEpochDriver` deciding
//! (`running::Driver::Pareto`); its islands answer every epoch with their
//! checkpoint, which [`check_pareto_epoch`] restores to hold the reported
//! front and emigrants to, bit for bit.
//!
//! Nothing a worker sends is believed before [`check_epoch`]: meshes valid,
//! costs finite and equal, bit for bit, to the engine's own full evaluation
//! (`Job::problem`); a worker failing it is dropped and its islands move. A
//! worker blaming the job (`JOB_ERROR`) is believed only after the engine's
//! own check of what it sent, or a second worker agreeing.
//!
//! Seeded initial members (`JobSpec.initial`: greedy, the exact MWT) are
//! built once per job, when it leaves the queue, on a thread of their own
//! (`trivolve_baselines::island_members`, the function `trivolve optimize`
//! calls): the engine goes on meanwhile, the job holds a running slot, and
//! its members are stored with its start ([`Store::start_job`]) and sent to
//! workers in `LoadJob.initial`, so every fresh island starts as the local
//! run's does, and a restarted coordinator reads them back rather than
//! building them again. A build that fails (or panics) fails that job alone.
//!
//! Scheduling: every island of every running job is assigned to a worker
//! (fewest islands per threads' worth first: a claim counting at most
//! `max_worker_threads`, and at most what the worker's measured throughput
//! supports, see [`crate::placement`]); jobs beyond
//! `max_running_jobs` wait in submission order. A worker that joins gets
//! islands moved to it at epoch boundaries, right after they checkpoint.

use std::collections::{BTreeMap, BTreeSet, HashMap, VecDeque};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use tokio::sync::{broadcast, oneshot};
use trivolve_baselines::{island_members, SeedList};
use trivolve_evolve::pareto::{island_front, Criteria, ParetoCheckpoint, ParetoEpoch, ParetoIsland, ParetoMember};
use trivolve_evolve::{Checkpoint, EpochDriver, Individual, OwnedRegion};
use trivolve_geom::{PointSet, Triangulation};

use crate::client::error_chain;
use crate::config::CoordinatorConfig;
use crate::job::{EventKind, JobEvent, JobSpec, JobState, Stop};
use crate::lifecycle::{self, DropWhy, End, Outstanding, Overtime, Phase};
use crate::metrics::CoordinatorMetrics;
use crate::placement::Placement;
use crate::running::{Done, Driver, Job, Lost, ParetoDone, ParetoRun, Saved, Slot, Task};
use crate::schedule::Loads;
use crate::store::{format_job_id, Finish, JobId, NewJob, Store, StoreError, StoredBest};
use crate::task::{
    DropJob, DropReason, EpochInput, EpochReport, FromWorker, LoadJob, RawMember, Refusal, RunEpoch, Start, ToWorker,
};
use crate::wire::{self, BlobError, WorkerTx};

/// A worker session's number (a new one per connection).
pub type WorkerId = u64;

/// How often timeouts are checked.
const TICK: Duration = Duration::from_millis(100);

/// How often finished jobs past `retain_finished` are pruned.
const PRUNE_EVERY: Duration = Duration::from_secs(3600);

/// A validated job, ready to store.
pub(crate) struct Submission {
    pub name: String,
    /// The submitting client token's name.
    pub owner: String,
    /// Its points (duplicates merged) with their heights and check points, and its domain.
    pub region: OwnedRegion,
    pub spec: JobSpec,
}

/// Requests to the engine.
pub(crate) enum Command {
    /// Refused with RESOURCE_EXHAUSTED when the queue is full.
    Submit {
        job: Box<Submission>,
        reply: oneshot::Sender<Result<JobId, tonic::Status>>,
    },
    /// Not answered when the store fails (the coordinator stops; the caller
    /// hears that it is stopping).
    Cancel {
        id: JobId,
        reply: oneshot::Sender<Result<(), lifecycle::NotFound>>,
    },
    /// Removes a finished job; a queued or running one is FAILED_PRECONDITION.
    /// Not answered when the store fails, as `Cancel`.
    Delete {
        id: JobId,
        reply: oneshot::Sender<Result<(), tonic::Status>>,
    },
    Attached {
        worker: WorkerId,
        name: String,
        threads: u32,
        tx: WorkerTx,
    },
    FromWorker {
        worker: WorkerId,
        msg: FromWorker,
    },
    Detached {
        worker: WorkerId,
    },
    Snapshot {
        reply: oneshot::Sender<Snapshot>,
    },
    /// A job's seeded members are built (`(kind, mesh)` in order), or why not.
    Seeded {
        id: JobId,
        members: Result<Vec<(String, Triangulation)>, SeedsError>,
    },
    Stop,
}

/// An event as published to watchers (after it is stored).
#[derive(Debug)]
pub(crate) struct Published {
    pub job: JobId,
    pub seq: u64,
    pub event: JobEvent,
    pub terminal: bool,
}

/// What a job looks like right now, beyond what the store holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Live {
    pub islands_running: u32,
    pub workers: u32,
}

/// State shared between the engine and the gRPC handlers.
pub(crate) struct Shared {
    pub live: Mutex<HashMap<JobId, Live>>,
    pub events: broadcast::Sender<Arc<Published>>,
    pub metrics: CoordinatorMetrics,
}

/// The connected workers and what they host (for tests and operators).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    /// The connected workers, by id.
    pub workers: Vec<WorkerInfo>,
    /// The running jobs' ids (`job-<n>`).
    pub running_jobs: Vec<String>,
    /// The waiting jobs: those whose seeded members are being built, then
    /// the queue in submission order.
    pub queued_jobs: Vec<String>,
    /// Island epoch counts and times since the coordinator started.
    pub timings: EpochTimings,
    /// The owner (client token name) of every running job, by job id: who
    /// may see the islands `WorkerInfo::islands` names.
    pub job_owners: BTreeMap<String, String>,
}

/// Island epochs answered since the coordinator started, and their times.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EpochTimings {
    /// Island epochs answered.
    pub epochs: u64,
    /// From sending `RunEpoch` to receiving its `EpochDone`, summed.
    pub round_trip: Duration,
    /// What the workers reported evolving (`EpochDone.elapsed_us`), summed.
    pub compute: Duration,
    /// The largest round trip minus compute (network, queues, encoding).
    pub max_overhead: Duration,
    /// Encoded bytes of the `RunEpoch`s sent, summed.
    pub bytes_to_workers: u64,
    /// Encoded bytes of the `EpochDone`s received, summed.
    pub bytes_from_workers: u64,
    /// The part of `bytes_from_workers` that is checkpoints.
    pub checkpoint_bytes: u64,
    /// Job epochs committed to the store.
    pub commits: u64,
    /// The time those commits took, summed.
    pub commit_time: Duration,
    /// Job epoch boundaries.
    pub boundaries: u64,
    /// From the last island's answer to the next epoch sent (the
    /// coordinator's turnaround at the barrier), summed.
    pub turnaround: Duration,
    /// The largest such turnaround.
    pub max_turnaround: Duration,
}

/// One connected worker as a [`Snapshot`] shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkerInfo {
    /// The worker's id on this coordinator.
    pub id: WorkerId,
    /// The name it gave (host or pod name).
    pub name: String,
    /// Its claimed threads, capped by `max_worker_threads`.
    pub threads: u32,
    /// The threads' worth of islands it is given: `threads`, at most what
    /// its measured throughput supports (`crate::placement`).
    pub capacity: f64,
    /// `(job id, island)` assigned to the worker.
    pub islands: Vec<(String, u32)>,
    /// Island epochs it answered (and the engine accepted) since it attached.
    pub epochs_done: u64,
    /// When it last sent anything (Unix ms).
    pub last_heartbeat_unix_ms: i64,
    /// When it attached (Unix ms).
    pub attached_unix_ms: i64,
}

struct Worker {
    name: String,
    threads: u32,
    tx: WorkerTx,
    last_seen: Instant,
    /// `last_seen` and the attach time as Unix ms, for `ListWorkers`.
    last_seen_ms: i64,
    attached_ms: i64,
    /// Island epochs answered and accepted since it attached.
    epochs_done: u64,
    /// Jobs whose points and spec the worker has been sent.
    loaded: BTreeSet<JobId>,
}

/// Where a job's running time since it was loaded is read: the wall clock,
/// or the test's `JobClock` (feature `fault-injection`,
/// `CoordinatorConfig::job_clock`).
pub(crate) enum Since {
    Wall(Instant),
    #[cfg(feature = "fault-injection")]
    Test {
        clock: crate::fault::JobClock,
        at: Duration,
    },
}

impl Since {
    pub(crate) fn now(cfg: &CoordinatorConfig) -> Since {
        #[cfg(feature = "fault-injection")]
        if let Some(clock) = &cfg.job_clock {
            return Since::Test { clock: clock.clone(), at: clock.now() };
        }
        let _ = cfg;
        Since::Wall(Instant::now())
    }

    pub(crate) fn elapsed(&self) -> Duration {
        match self {
            Since::Wall(t) => t.elapsed(),
            #[cfg(feature = "fault-injection")]
            Since::Test { clock, at } => clock.now().saturating_sub(*at),
        }
    }
}

pub(crate) fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as i64)
}

pub(crate) struct Engine {
    store: Store,
    cfg: CoordinatorConfig,
    shared: Arc<Shared>,
    /// The engine's own command channel, for the threads that build seeds.
    commands: Sender<Command>,
    workers: BTreeMap<WorkerId, Worker>,
    jobs: BTreeMap<JobId, Job>,
    /// Jobs out of the queue whose seeded members are being built (still
    /// queued in the store; each holds a running slot).
    building: BTreeMap<JobId, Job>,
    queue: VecDeque<JobId>,
    next_task: u64,
    /// Workers whose stream turned out to be closed while sending.
    dead: Vec<WorkerId>,
    /// When finished jobs were last pruned (`None`: not yet).
    pruned: Option<Instant>,
    timings: EpochTimings,
    /// What each worker is measured to deliver; fed times since `origin`.
    placement: Placement,
    /// The engine's clock origin: the only place placement's times come from.
    origin: Instant,
}

impl Engine {
    pub(crate) fn new(store: Store, cfg: CoordinatorConfig, shared: Arc<Shared>, commands: Sender<Command>) -> Self {
        Engine {
            store,
            cfg,
            shared,
            commands,
            workers: BTreeMap::new(),
            jobs: BTreeMap::new(),
            building: BTreeMap::new(),
            queue: VecDeque::new(),
            next_task: 1,
            dead: Vec::new(),
            pruned: None,
            timings: EpochTimings::default(),
            placement: Placement::default(),
            origin: Instant::now(),
        }
    }

    /// Now, for [`Placement`] (the engine reads the clock; placement never does).
    fn clock(&self) -> Duration {
        self.origin.elapsed()
    }

    /// Resumes the stored jobs, then serves commands until `Stop`, the
    /// channel closes, or the store fails (which stops the coordinator: it
    /// cannot promise durability any more).
    pub(crate) fn run(mut self, rx: Receiver<Command>) -> Result<(), StoreError> {
        self.resume()?;
        self.admit()?;
        self.publish_live();
        let mut last_tick = Instant::now();
        loop {
            match rx.recv_timeout(TICK) {
                Ok(Command::Stop) | Err(RecvTimeoutError::Disconnected) => break,
                Ok(cmd) => self.handle(cmd)?,
                Err(RecvTimeoutError::Timeout) => {}
            }
            if last_tick.elapsed() >= TICK {
                last_tick = Instant::now();
                self.tick()?;
            }
            self.reap()?;
            self.publish_live();
        }
        Ok(())
    }

    fn handle(&mut self, cmd: Command) -> Result<(), StoreError> {
        match cmd {
            Command::Submit { job, reply } => {
                let max = self.cfg.limits.max_queued_jobs;
                if self.running() >= self.cfg.max_running_jobs.max(1) && self.queue.len() >= max {
                    let _ = reply.send(Err(tonic::Status::resource_exhausted(format!(
                        "jobs queued: {} jobs wait for one of {} running slots, this coordinator queues at most {max} \
                         (--max-queued-jobs; --max-running-jobs runs more at once)",
                        self.queue.len(),
                        self.cfg.max_running_jobs.max(1),
                    ))));
                    return Ok(());
                }
                let id = match self.submit(&job) {
                    Ok(id) => id,
                    Err(e) if e.caused_by_input() => {
                        // Rolled back whole: nothing of the job was stored.
                        let _ =
                            reply.send(Err(tonic::Status::resource_exhausted(format!("cannot store the job: {e}"))));
                        return Ok(());
                    }
                    Err(e) => return Err(e),
                };
                let _ = reply.send(Ok(id));
                self.admit()?;
            }
            Command::Cancel { id, reply } => {
                let r = self.cancel(id)?;
                let _ = reply.send(r);
            }
            Command::Delete { id, reply } => {
                if self.queue.contains(&id) || self.jobs.contains_key(&id) || self.building.contains_key(&id) {
                    let _ = reply.send(Err(tonic::Status::failed_precondition(format!(
                        "job_id: {} is queued or running; cancel it first (trivolve cancel)",
                        format_job_id(id)
                    ))));
                    return Ok(());
                }
                match self.store.delete_job(id) {
                    Ok(true) => {
                        tracing::info!(job = %format_job_id(id), "job deleted");
                        let _ = reply.send(Ok(()));
                    }
                    Ok(false) => {
                        let _ = reply.send(Err(tonic::Status::not_found(format!(
                            "job_id: there is no job {}",
                            format_job_id(id)
                        ))));
                    }
                    Err(e) => return Err(e),
                }
            }
            Command::Attached { worker, name, threads, tx } => {
                let claimed = threads;
                let threads = threads.clamp(1, self.cfg.max_worker_threads.max(1));
                tracing::info!(worker, %name, threads, claimed, "worker attached");
                let now = now_ms();
                let w = Worker {
                    name,
                    threads,
                    tx,
                    last_seen: Instant::now(),
                    last_seen_ms: now,
                    attached_ms: now,
                    epochs_done: 0,
                    loaded: BTreeSet::new(),
                };
                self.workers.insert(worker, w);
                self.placement.attach(worker, threads);
                self.assign_all();
                self.dispatch_all()?;
            }
            Command::FromWorker { worker, msg } => {
                let Some(w) = self.workers.get_mut(&worker) else { return Ok(()) };
                w.last_seen = Instant::now();
                w.last_seen_ms = now_ms();
                match msg {
                    FromWorker::EpochDone { job_id, island, task, report, bytes, checkpoint_bytes } => {
                        let Some((id, i)) = self.current_task(worker, &job_id, island, task) else {
                            tracing::debug!(job = %job_id, island, task, "stale epoch result ignored");
                            return Ok(());
                        };
                        self.on_epoch_done(worker, (id, i), task, report, (bytes, checkpoint_bytes))?;
                    }
                    FromWorker::TaskFailed { job_id, island, task, kind, reason } => {
                        let Some((id, i)) = self.current_task(worker, &job_id, island, task) else { return Ok(()) };
                        self.on_task_failed(worker, (id, i), task, kind, &reason)?;
                    }
                    FromWorker::Alive => {}
                }
            }
            Command::Detached { worker } => {
                if self.workers.contains_key(&worker) {
                    self.lose_worker(worker, "its stream closed")?;
                }
            }
            Command::Snapshot { reply } => {
                let _ = reply.send(self.snapshot());
            }
            Command::Seeded { id, members } => {
                // A job cancelled meanwhile is no longer here: its members are dropped.
                let Some(job) = self.building.remove(&id) else { return Ok(()) };
                match members {
                    Ok(members) => self.launch(job, members)?,
                    Err(reason) => {
                        let seq = self.store.last_event(id)? + 1;
                        self.fail_unloaded(id, seq, &format!("initial members: {}", error_chain(&reason)))?;
                    }
                }
                self.admit()?;
            }
            Command::Stop => {}
        }
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        let workers = self
            .workers
            .iter()
            .map(|(&id, w)| WorkerInfo {
                id,
                name: w.name.clone(),
                threads: w.threads,
                capacity: self.placement.capacity(id),
                islands: self
                    .jobs
                    .values()
                    .flat_map(|j| {
                        j.islands
                            .iter()
                            .enumerate()
                            .filter(move |(_, s)| s.worker == Some(id))
                            .map(move |(i, _)| (j.wire_id.clone(), i as u32))
                    })
                    .collect(),
                epochs_done: w.epochs_done,
                last_heartbeat_unix_ms: w.last_seen_ms,
                attached_unix_ms: w.attached_ms,
            })
            .collect();
        Snapshot {
            workers,
            running_jobs: self.jobs.values().map(|j| j.wire_id.clone()).collect(),
            queued_jobs: self.building.keys().chain(&self.queue).map(|&id| format_job_id(id)).collect(),
            timings: self.timings,
            job_owners: self.jobs.values().map(|j| (j.wire_id.clone(), j.owner.clone())).collect(),
        }
    }

    // ---- jobs: submit, start, resume, cancel, fail ----

    fn submit(&mut self, s: &Submission) -> Result<JobId, StoreError> {
        let new = NewJob {
            name: s.name.clone(),
            owner: s.owner.clone(),
            spec: wire::spec_bytes(&s.spec),
            points: s.region.points().points().to_vec(),
            geometry: wire::geometry_bytes(&s.region),
            islands: s.spec.run.archipelago.islands as u32,
            total_generations: s.spec.run.termination.generations,
        };
        let mut first = None;
        let id = self.store.insert_job(&new, now_ms(), |id| {
            let ev = state_event(id, 1, JobState::Queued, None, "");
            let bytes = wire::event_bytes(&ev);
            first = Some(ev);
            bytes
        })?;
        tracing::info!(job = %format_job_id(id), owner = %s.owner, points = s.region.points().len(), "job accepted");
        if let Some(ev) = first {
            self.publish(id, 1, ev, false);
        }
        self.queue.push_back(id);
        Ok(id)
    }

    /// Jobs holding a running slot: running, or building their seeds.
    fn running(&self) -> usize {
        self.jobs.len() + self.building.len()
    }

    /// Starts queued jobs while there is room.
    fn admit(&mut self) -> Result<(), StoreError> {
        while self.running() < self.cfg.max_running_jobs.max(1) {
            let Some(id) = self.queue.pop_front() else { break };
            self.start(id)?;
        }
        Ok(())
    }

    /// Takes a job out of the queue: it runs at once, or once its seeded
    /// members are built (see the module docs).
    fn start(&mut self, id: JobId) -> Result<(), StoreError> {
        let Some(row) = self.store.job(id)? else { return Ok(()) };
        let job = match self.load_job(&row) {
            Ok(job) => job,
            Err(reason) => {
                let seq = self.store.last_event(id)? + 1;
                return self.fail_unloaded(id, seq, &error_chain(&reason));
            }
        };
        if !job.initial.needs_building() {
            return self.launch(job, Vec::new());
        }
        let (points, list, hook) = (job.region.points().clone(), job.initial.clone(), self.cfg.seeds_hook());
        let commands = self.commands.clone();
        let spawned = std::thread::Builder::new().name("trivolve-seeds".into()).spawn(move || {
            let members = build_seeds(&points, &list, hook);
            // A stopped engine no longer listens; the members are not needed.
            let _ = commands.send(Command::Seeded { id, members });
        });
        if let Err(e) = spawned {
            let seq = self.store.last_event(id)? + 1;
            return self.fail_unloaded(id, seq, &format!("initial members: cannot start a thread: {e}"));
        }
        tracing::info!(job = %job.wire_id, initial = %job.initial, "building the job's initial members");
        self.building.insert(id, job);
        Ok(())
    }

    /// Starts a loaded job with its built seeded members: stored with its
    /// start, then its first epoch sent.
    fn launch(&mut self, mut job: Job, seeds: Vec<(String, Triangulation)>) -> Result<(), StoreError> {
        let id = job.id;
        let stored: Vec<(String, Vec<u8>)> = seeds.iter().map(|(k, m)| (k.clone(), wire::mesh_bytes(m))).collect();
        job.set_seeds(seeds.into_iter().map(|(_, m)| m).collect());
        let len = job.driver.next_len();
        job.inputs =
            (0..job.islands.len()).map(|_| EpochInput { epoch: 0, generations: len, ..Default::default() }).collect();
        let inputs: Vec<(u32, u64, Vec<u8>)> =
            job.inputs.iter().enumerate().map(|(i, inp)| (i as u32, 0, wire::input_bytes(inp))).collect();
        let seq = job.next_seq;
        job.next_seq += 1;
        let ev = state_event(id, seq, JobState::Running, None, "");
        if let Err(e) = self.store.start_job(id, now_ms(), &stored, &inputs, (seq, wire::event_bytes(&ev))) {
            if !e.caused_by_input() {
                return Err(e);
            }
            return self.fail_unloaded(id, seq, &format!("cannot store the job's start: {e}"));
        }
        tracing::info!(job = %job.wire_id, islands = job.islands.len(), "job started");
        self.publish(id, seq, ev, false);
        self.jobs.insert(id, job);
        self.assign(id);
        self.dispatch(id)?;
        Ok(())
    }

    /// Rebuilds a job from its row, before its first epoch.
    fn load_job(&self, row: &crate::store::JobRow) -> Result<Job, LoadError> {
        let job_spec = wire::spec_from_bytes(&row.spec).map_err(LoadError::Spec)?;
        let points = self.store.points(row.id).map_err(LoadError::Store)?;
        let geometry = self.store.geometry(row.id).map_err(LoadError::Store)?;
        let stored = wire::region_from_stored(&points, geometry.as_deref()).map_err(LoadError::Region)?;
        // The job works in its spec's numbering: its workers get these
        // points, and every member stored is in it (`GetResult` maps the
        // best back to the numbering submitted).
        let (region, _) = stored.numbered(job_spec.run.vertex_order).map_err(LoadError::Numbering)?;
        let reference = region.region().delaunay();
        let k = job_spec.run.archipelago.islands;
        let driver = match (job_spec.pareto_spec(), &job_spec.pareto) {
            (Some(pareto), Some(p)) => {
                let criteria = Arc::new(Criteria::new(p.terms.clone(), &reference).map_err(LoadError::Criteria)?);
                Driver::Pareto(Box::new(ParetoRun {
                    // The islands' initial fronts are built on workers: the
                    // driver's history starts empty (nothing it decides reads it).
                    driver: trivolve_evolve::pareto::ParetoEpochDriver::new(&pareto, &[]),
                    spec: pareto,
                    references: vec![ParetoMember::new(reference.clone(), &criteria).values],
                    criteria,
                    populations: vec![Vec::new(); k],
                }))
            }
            _ => {
                let s = &job_spec.run;
                Driver::Single(EpochDriver::new(s.archipelago.clone(), s.termination.clone(), s.seed))
            }
        };
        let JobSpec { run: spec, initial, .. } = job_spec;
        Ok(Job {
            id: row.id,
            wire_id: format_job_id(row.id),
            owner: row.owner.clone(),
            problem: Arc::new(spec.problem(&reference)),
            region,
            spec,
            initial,
            seeds: Arc::from([]),
            driver,
            islands: (0..k).map(|_| Slot::default()).collect(),
            inputs: Vec::new(),
            bests: (0..k).map(|_| None).collect(),
            run_before: Duration::from_millis(row.run_ms),
            resumed: Since::now(&self.cfg),
            next_seq: self.store.last_event(row.id).map_err(LoadError::Store)? + 1,
        })
    }

    /// Loads every queued and running job after a (re)start.
    fn resume(&mut self) -> Result<(), StoreError> {
        for row in self.store.unfinished_jobs()? {
            match row.state {
                JobState::Queued => self.queue.push_back(row.id),
                _ => match self.resume_running(&row)? {
                    Ok(job) => {
                        tracing::info!(job = %job.wire_id, epoch = job.epoch(), "job resumed");
                        let resumed_epoch = job.epoch();
                        self.jobs.insert(row.id, job);
                        self.record_cluster_event(row.id, EventKind::CoordinatorRestarted { resumed_epoch })?;
                    }
                    Err(reason) => {
                        let seq = self.store.last_event(row.id)? + 1;
                        self.fail_unloaded(row.id, seq, &format!("cannot resume: {}", error_chain(&reason)))?;
                    }
                },
            }
        }
        Ok(())
    }

    fn resume_running(&self, row: &crate::store::JobRow) -> Result<Result<Job, LoadError>, StoreError> {
        let mut job = match self.load_job(row) {
            Ok(j) => j,
            Err(e) => return Ok(Err(e)),
        };
        let stored = match &mut job.driver {
            Driver::Single(d) => self.store.driver(row.id, &job.spec).map(|s| s.map(|s| *d = s)),
            Driver::Pareto(p) => self.store.pareto_driver(row.id, &p.spec).map(|s| s.map(|s| p.driver = s)),
        };
        match stored {
            Ok(_) => {}
            Err(e @ StoreError::Envelope(_)) => return Ok(Err(LoadError::Store(e))),
            Err(e) => return Err(e),
        }
        let e = job.epoch();
        let mut seeds = Vec::new();
        for (k, (kind, bytes)) in self.store.seeds(row.id)?.into_iter().enumerate() {
            // Checked as when they were built: a damaged row fails the job, not a worker.
            match wire::mesh_from_bytes(&job.region, &bytes) {
                Ok(m) => seeds.push(m),
                Err(source) => return Ok(Err(LoadError::Seed { index: k, kind, source })),
            }
        }
        job.set_seeds(seeds.into());
        for (island, epoch) in self.store.checkpoint_epochs(row.id)? {
            if island as usize >= job.islands.len() {
                continue;
            }
            let saved = if let Some(p) = job.driver.pareto() {
                let Some((_, bytes)) = self.store.pareto_checkpoint(row.id, island)? else { continue };
                let cp = match wire::pareto_checkpoint_from_bytes(&bytes) {
                    Ok(cp) => cp,
                    Err(source) => return Ok(Err(LoadError::Checkpoint { island, source })),
                };
                // Its members are the island's at the boundary, for the front.
                let restored = ParetoIsland::restore(
                    &job.region,
                    p.criteria.clone(),
                    p.spec.evolve.clone(),
                    p.spec.selection,
                    &cp,
                );
                match restored {
                    Ok(isl) => {
                        if let Driver::Pareto(p) = &mut job.driver {
                            p.populations[island as usize] = isl.population().to_vec();
                        }
                    }
                    Err(source) => return Ok(Err(LoadError::ParetoCheckpoint { island, source })),
                }
                Saved::Pareto(Arc::new(cp))
            } else {
                let Some((_, bytes)) = self.store.checkpoint(row.id, island)? else { continue };
                match wire::checkpoint_from_bytes(&bytes) {
                    Ok(cp) => Saved::Single(Arc::new(cp)),
                    Err(source) => return Ok(Err(LoadError::Checkpoint { island, source })),
                }
            };
            let slot = &mut job.islands[island as usize];
            slot.checkpoint_epoch = epoch;
            slot.checkpoint = Some(saved);
        }
        for b in self.store.bests(row.id)? {
            let Some(slot) = job.bests.get_mut(b.island as usize) else { continue };
            match wire::member_from_bytes(&job.region, &b.member) {
                Ok(best) => *slot = Some(best),
                Err(source) => return Ok(Err(LoadError::Best { island: b.island, source })),
            }
        }
        let mut inputs = Vec::with_capacity(job.islands.len());
        for i in 0..job.islands.len() as u32 {
            let bytes = match self.store.inputs(row.id, i, e, e) {
                Ok(mut v) => v.pop().unwrap_or_default(),
                Err(err) => return Ok(Err(LoadError::Store(err))),
            };
            match wire::input_from_bytes(&bytes) {
                Ok(inp) => inputs.push(inp),
                Err(source) => return Ok(Err(LoadError::Input { island: i, source })),
            }
        }
        job.inputs = inputs;
        Ok(Ok(job))
    }

    fn cancel(&mut self, id: JobId) -> Result<Result<(), lifecycle::NotFound>, StoreError> {
        let phase = if self.building.remove(&id).is_some() {
            // Its members' thread finishes alone; what it sends is ignored.
            Phase::Building
        } else if let Some(pos) = self.queue.iter().position(|&q| q == id) {
            self.queue.remove(pos);
            Phase::Queued
        } else if self.jobs.contains_key(&id) {
            Phase::Running
        } else if self.store.job(id)?.is_some() {
            Phase::Ended
        } else {
            Phase::Unknown
        };
        match lifecycle::on_cancel(phase) {
            Ok(Some(end)) => self.apply_end(id, end)?,
            Ok(None) => {}
            Err(not_found) => return Ok(Err(not_found)),
        }
        Ok(Ok(()))
    }

    /// Fails a job that is not in memory (queued, or unloadable); its event is number `seq`.
    fn fail_unloaded(&mut self, id: JobId, seq: u64, reason: &str) -> Result<(), StoreError> {
        self.commit_end(id, seq, lifecycle::on_failure(Phase::Queued, reason))
    }

    /// Fails a running job: stored, then its islands dropped.
    fn fail_running(&mut self, id: JobId, reason: &str) -> Result<(), StoreError> {
        if !self.jobs.contains_key(&id) {
            return Ok(());
        }
        self.apply_end(id, lifecycle::on_failure(Phase::Running, reason))
    }

    /// Applies a job's [`End`] (see [`crate::lifecycle`]), its state event
    /// the job's next.
    fn apply_end(&mut self, id: JobId, end: End) -> Result<(), StoreError> {
        let seq = match self.jobs.get_mut(&id) {
            Some(job) => {
                let seq = job.next_seq;
                job.next_seq += 1;
                seq
            }
            None => self.store.last_event(id)? + 1,
        };
        self.commit_end(id, seq, end)
    }

    /// Commits the end with its state event (number `seq`) and the best so
    /// far as the result if asked; publishes the event; then drops the job
    /// from its workers and admits queued jobs, as `end` says.
    fn commit_end(&mut self, id: JobId, seq: u64, end: End) -> Result<(), StoreError> {
        let wire_id = format_job_id(id);
        if end.state == JobState::Failed {
            tracing::warn!(job = %wire_id, reason = end.error, "job failed");
        } else {
            tracing::info!(job = %wire_id, state = ?end.state, stop = ?end.stop, "job ended");
        }
        let job = self.jobs.get(&id);
        let result = match job.and_then(Job::best) {
            Some((island, best)) if end.with_result => {
                Some(StoredBest { island, cost: best.cost, member: wire::member_bytes(best) })
            }
            _ => None,
        };
        let front = match job.and_then(|j| j.driver.pareto()).and_then(ParetoRun::front) {
            Some(front) if end.with_result => Some(wire::front_bytes(&front)),
            _ => None,
        };
        let stop_reason = wire::stop_to_wire(end.stop);
        let ev = state_event(id, seq, end.state, end.stop, &end.error);
        let f = Finish { state: end.state, stop_reason, error: end.error, result, front };
        self.store.finish_job(id, &f, now_ms(), (seq, wire::event_bytes(&ev)))?;
        self.publish(id, seq, ev, true);
        if let Some(why) = end.drop {
            self.forget(
                id,
                match why {
                    DropWhy::Cancelled => DropReason::Cancelled,
                    DropWhy::Failed => DropReason::Failed,
                    DropWhy::TimeLimit => DropReason::TimeLimit,
                },
            );
        }
        if end.admit {
            self.admit()?;
        }
        Ok(())
    }

    /// Removes a finished job from memory and from every worker (which stops
    /// the job's epochs still running there).
    fn forget(&mut self, id: JobId, why: DropReason) {
        if let Some(job) = self.jobs.remove(&id) {
            for task in job.in_flight() {
                self.placement.dropped(task);
            }
        }
        self.shared.live.lock().map(|mut l| l.remove(&id)).ok();
        let wire = format_job_id(id);
        let holders: Vec<WorkerId> =
            self.workers.iter().filter(|(_, w)| w.loaded.contains(&id)).map(|(&k, _)| k).collect();
        for w in holders {
            if let Some(worker) = self.workers.get_mut(&w) {
                worker.loaded.remove(&id);
            }
            let drop = DropJob { job_id: wire.clone(), islands: vec![], reason: why };
            self.send(w, &ToWorker::Drop(drop));
        }
    }

    // ---- workers and islands ----

    /// Every worker's islands (over all jobs) and capacity, for [`crate::schedule`].
    fn loads(&self) -> Loads {
        let mut loads = Loads::new(self.workers.keys().map(|&w| (w, self.placement.capacity(w))));
        for job in self.jobs.values() {
            for w in job.islands.iter().filter_map(|s| s.worker) {
                loads.hold(w);
            }
        }
        loads
    }

    /// Places the job's islands that have no worker ([`Job::place`]).
    fn assign(&mut self, id: JobId) {
        let mut loads = self.loads();
        if let Some(job) = self.jobs.get_mut(&id) {
            job.place(&mut loads);
        }
    }

    fn assign_all(&mut self) {
        let ids: Vec<JobId> = self.jobs.keys().copied().collect();
        for id in ids {
            self.assign(id);
        }
    }

    fn dispatch_all(&mut self) -> Result<(), StoreError> {
        let ids: Vec<JobId> = self.jobs.keys().copied().collect();
        for id in ids {
            self.dispatch(id)?;
        }
        Ok(())
    }

    /// Sends the current epoch to every island of the job that needs it ([`Job::ready`]).
    fn dispatch(&mut self, id: JobId) -> Result<(), StoreError> {
        let ready = self.jobs.get(&id).map(Job::ready).unwrap_or_default();
        for i in ready {
            self.send_task(id, i)?;
        }
        Ok(())
    }

    fn send_task(&mut self, id: JobId, i: usize) -> Result<(), StoreError> {
        let Some(job) = self.jobs.get(&id) else { return Ok(()) };
        let slot = &job.islands[i];
        let Some(w) = slot.worker else { return Ok(()) };
        let e = job.epoch();
        let (start, replay) = if slot.held == Some(e) {
            (None, Vec::new())
        } else {
            let c = slot.checkpoint_epoch;
            let start = match (&slot.checkpoint, c) {
                (Some(Saved::Single(cp)), c) if c > 0 => Start::Checkpoint(cp.clone()),
                (Some(Saved::Pareto(cp)), c) if c > 0 => Start::ParetoCheckpoint(cp.clone()),
                (None, 0) => Start::Fresh,
                _ => return Err(StoreError::Corrupt(format!("{} island {i}: checkpoint missing", job.wire_id))),
            };
            let replay = if c < e {
                self.store
                    .inputs(id, i as u32, c, e - 1)?
                    .iter()
                    .map(|b| wire::input_from_bytes(b))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|err| StoreError::Corrupt(format!("{} island {i}: input: {err}", job.wire_id)))?
            } else {
                Vec::new()
            };
            (Some(start), replay)
        };
        let interval = self.cfg.checkpoint_interval.max(1);
        let task = self.next_task;
        self.next_task += 1;
        let pareto = job.driver.pareto().is_some();
        let run = RunEpoch {
            job_id: job.wire_id.clone(),
            island: i as u32,
            task,
            start,
            replay,
            current: job.inputs[i].clone(),
            emigrants: emigrants_asked(job) as u32,
            // A Pareto island answers with its checkpoint every epoch: the
            // coordinator checks it, and the front is made of them.
            checkpoint_after: pareto || (e + 1) % interval == 0 || slot.want_checkpoint,
            want_best: !pareto && job.bests[i].is_none(),
        };
        // Work in generations x population x points, about proportional to its cost.
        let generations: u64 = run.current.generations + run.replay.iter().map(|r| r.generations).sum::<u64>();
        let work = generations as f64 * job.spec.evolve.population as f64 * job.region.points().len() as f64;
        let epochs = 1 + run.replay.len() as u32;
        let needs_load = self.workers.get(&w).is_some_and(|wk| !wk.loaded.contains(&id));
        if needs_load {
            let load = LoadJob {
                job_id: job.wire_id.clone(),
                region: job.region.clone(),
                spec: JobSpec {
                    run: job.spec.clone(),
                    initial: job.initial.clone(),
                    pareto: job.driver.pareto().map(|p| crate::job::ParetoCriteria {
                        terms: p.criteria.terms().to_vec(),
                        selection: p.spec.selection,
                    }),
                },
                initial: job.seeds.clone(),
            };
            if let Some(wk) = self.workers.get_mut(&w) {
                wk.loaded.insert(id);
            }
            self.send(w, &ToWorker::Load(Box::new(load)));
        }
        let at = self.clock();
        self.placement.sent(w, task, at, work);
        let sent = Instant::now();
        let bytes = self.send(w, &ToWorker::Run(run)) as u64;
        if let Some(job) = self.jobs.get_mut(&id) {
            tracing::debug!(job = %job.wire_id, island = i, epoch = e, task, worker = w, "epoch sent");
            job.islands[i].task = Some(Task { id: task, sent, bytes, epochs });
        }
        Ok(())
    }

    /// Sends `msg` down the worker's stream; returns its encoded size.
    fn send(&mut self, w: WorkerId, msg: &ToWorker) -> usize {
        let (msg, len) = wire::to_worker_wire(msg);
        self.shared.metrics.sent(len);
        let ok = self.workers.get(&w).is_some_and(|wk| wk.tx.send(Ok(msg)).is_ok());
        if !ok && !self.dead.contains(&w) {
            self.dead.push(w);
        }
        len
    }

    fn reap(&mut self) -> Result<(), StoreError> {
        while let Some(w) = self.dead.pop() {
            if self.workers.contains_key(&w) {
                self.lose_worker(w, "its stream is closed")?;
            }
        }
        Ok(())
    }

    /// Forgets a worker (closing its stream) and moves its islands elsewhere.
    fn lose_worker(&mut self, w: WorkerId, why: &str) -> Result<(), StoreError> {
        let Some(worker) = self.workers.remove(&w) else { return Ok(()) };
        tracing::warn!(worker = w, name = %worker.name, why, "worker lost");
        self.placement.detach(w);
        self.shared.metrics.worker_lost();
        let name = worker.name.clone();
        drop(worker); // closes the stream
        let max_attempts = self.cfg.max_attempts;
        let lost: Vec<(JobId, Lost)> =
            self.jobs.values_mut().filter_map(|job| Some((job.id, job.lose_worker(w, max_attempts)?))).collect();
        for (id, l) in &lost {
            let event = EventKind::WorkerLost { worker: name.clone(), islands: l.islands.clone(), reason: why.into() };
            self.record_cluster_event(*id, event)?;
        }
        for (id, l) in lost {
            if let Some(reason) = l.failure {
                self.fail_running(id, &reason)?;
            }
        }
        self.assign_all();
        self.dispatch_all()
    }

    fn tick(&mut self) -> Result<(), StoreError> {
        let now = Instant::now();
        if self.pruned.is_none_or(|t| now.duration_since(t) >= PRUNE_EVERY) {
            self.pruned = Some(now);
            let before = now_ms().saturating_sub(self.cfg.retain_finished.as_millis() as i64);
            let removed = self.store.prune_finished(before)?;
            if removed > 0 {
                tracing::info!(rows = removed, "finished jobs' statistics and events pruned (--retain-finished)");
            }
        }
        let quiet = self.workers.iter().map(|(&k, w)| (k, now.duration_since(w.last_seen)));
        for w in lifecycle::silent_workers(quiet, self.cfg.heartbeat_timeout) {
            self.lose_worker(w, "its heartbeats stopped")?;
        }
        let tasks: Vec<Outstanding<WorkerId>> = self.jobs.values().flat_map(|job| job.outstanding(now)).collect();
        let threads: BTreeMap<WorkerId, u32> = self.workers.iter().map(|(&k, w)| (k, w.threads)).collect();
        let late = lifecycle::late_workers(&tasks, &threads, self.cfg.epoch_deadline);
        let overtime: Vec<(JobId, Overtime)> = self
            .jobs
            .values()
            .filter_map(|job| {
                let limits = (self.cfg.limits.max_job_time, job.spec.termination.time_limit);
                lifecycle::overtime(job.elapsed(), limits.0, limits.1).map(|o| (job.id, o))
            })
            .collect();
        for w in late {
            self.lose_worker(w, "an epoch overran its deadline")?;
        }
        for (id, which) in overtime {
            // Still running (losing a worker above may not end a job, but stay safe).
            if let Some(job) = self.jobs.get(&id) {
                tracing::info!(job = %job.wire_id, ?which, "job stopped at its time limit");
                let end = lifecycle::on_overtime(which, job.has_result());
                self.apply_end(id, end)?;
            }
        }
        Ok(())
    }

    // ---- epochs ----

    /// The outstanding task this message answers, if it is current.
    fn current_task(&self, w: WorkerId, job_id: &str, island: u32, task: u64) -> Option<(JobId, usize)> {
        let id = crate::store::parse_job_id(job_id)?;
        let job = self.jobs.get(&id)?;
        let slot = job.islands.get(island as usize)?;
        (slot.worker == Some(w) && slot.task.map(|t| t.id) == Some(task)).then_some((id, island as usize))
    }

    fn on_epoch_done(
        &mut self,
        w: WorkerId,
        (id, i): (JobId, usize),
        task: u64,
        report: Result<Box<EpochReport>, trivolve_proto::FieldError>,
        (bytes, checkpoint_bytes): (u64, u64),
    ) -> Result<(), StoreError> {
        let worker_name = self.workers.get(&w).map(|wk| wk.name.clone()).unwrap_or_default();
        if let Some(Task { sent, bytes: size, .. }) = self.jobs.get(&id).and_then(|j| j.islands[i].task) {
            let rtt = sent.elapsed();
            let elapsed_us = report.as_ref().map_or(0, |r| r.elapsed_us);
            let compute = Duration::from_micros(elapsed_us);
            tracing::debug!(job = %format_job_id(id), island = i, compute_us = elapsed_us, "epoch received");
            let t = &mut self.timings;
            t.epochs += 1;
            t.round_trip += rtt;
            t.compute += compute;
            t.max_overhead = t.max_overhead.max(rtt.saturating_sub(compute));
            t.bytes_to_workers += size;
            t.bytes_from_workers += bytes;
            t.checkpoint_bytes += checkpoint_bytes;
            self.shared.metrics.island_epoch(rtt, bytes, checkpoint_bytes);
        }
        let checked = self.jobs.get(&id).map(|job| match report {
            Ok(report) => check_epoch(job, i, *report, worker_name),
            Err(e) => Err(Unsound::from(e)),
        });
        match checked {
            Some(Ok(done)) => {
                let at = self.clock();
                self.placement.answered(task, at);
                if let Some(wk) = self.workers.get_mut(&w) {
                    wk.epochs_done += 1;
                }
                let Some(job) = self.jobs.get_mut(&id) else { return Ok(()) };
                let e = job.epoch();
                let slot = &mut job.islands[i];
                slot.task = None;
                slot.held = Some(e + 1);
                slot.attempts = 0;
                slot.refused.clear();
                slot.done = Some(done);
                if job.islands.iter().all(|s| s.done.is_some()) {
                    self.finish_epoch(id)?;
                }
                Ok(())
            }
            Some(Err(reason)) => {
                tracing::warn!(job = %format_job_id(id), island = i, reason = %reason, "invalid epoch result");
                self.lose_worker(w, "it sent an invalid epoch result")
            }
            None => Ok(()),
        }
    }

    fn on_task_failed(
        &mut self,
        w: WorkerId,
        (id, i): (JobId, usize),
        task: u64,
        kind: Refusal,
        reason: &str,
    ) -> Result<(), StoreError> {
        self.placement.dropped(task);
        match kind {
            Refusal::MissingState => {
                let too_many = self.jobs.get_mut(&id).is_some_and(|job| {
                    let s = &mut job.islands[i];
                    s.task = None;
                    s.held = None;
                    s.attempts += 1;
                    s.attempts > self.cfg.max_attempts
                });
                if too_many {
                    let reason = format!("island {i}: worker refused the epoch repeatedly: {reason}");
                    return self.fail_running(id, &reason);
                }
                self.dispatch(id)
            }
            Refusal::JobError => self.on_job_error(w, id, i, reason),
        }
    }

    /// A worker says the job is at fault. Believed only when the coordinator's
    /// own check of what it sent confirms it, or a second worker (another
    /// name) agrees; otherwise the island moves to a worker that has not
    /// refused it, or, with none, the refusing worker is dropped (its
    /// islands wait for another). Bounded by `max_attempts` like losses.
    fn on_job_error(&mut self, w: WorkerId, id: JobId, i: usize, reason: &str) -> Result<(), StoreError> {
        let reason: String = reason.chars().take(1000).collect();
        let name = self.workers.get(&w).map(|wk| wk.name.clone()).unwrap_or_default();
        let Some(job) = self.jobs.get_mut(&id) else { return Ok(()) };
        if let Err(why) = own_check(job, i) {
            return self.fail_running(id, &format!("island {i}: {why}"));
        }
        let e = job.epoch();
        let slot = &mut job.islands[i];
        slot.task = None;
        slot.held = None;
        slot.attempts += 1;
        tracing::warn!(job = %job.wire_id, island = i, worker = w, name = %crate::text::printable(&name, 128), reason = %crate::text::printable(&reason, 1000), "an epoch was refused as the job's fault");
        if let Some((other, earlier)) = slot.refused.iter().find(|(n, _)| *n != name) {
            let why = format!(
                "island {i}: two workers refused epoch {e}: {}: {earlier}; {}: {reason}",
                crate::text::printable(other, 128),
                crate::text::printable(&name, 128)
            );
            return self.fail_running(id, &why);
        }
        slot.refused.push((name, reason.clone()));
        if slot.attempts > self.cfg.max_attempts {
            let why = format!("island {i}: epoch {e} refused {} times: {reason}", slot.attempts);
            return self.fail_running(id, &why);
        }
        let refusers: Vec<String> = slot.refused.iter().map(|(n, _)| n.clone()).collect();
        let workers = &self.workers;
        let other = self.loads().roomiest(|w| workers.get(&w).is_some_and(|wk| !refusers.contains(&wk.name)));
        match other {
            Some(to) => {
                if let Some(job) = self.jobs.get_mut(&id) {
                    job.islands[i].worker = Some(to);
                }
                self.dispatch(id)
            }
            None => self.lose_worker(w, "it refused an epoch the coordinator found sound"),
        }
    }

    /// Applies the effects of the epoch's end ([`Job::finish_epoch`]) in
    /// their order: send, commit, publish, forget and admit.
    fn finish_epoch(&mut self, id: JobId) -> Result<(), StoreError> {
        let boundary = Instant::now();
        let loads = self.loads();
        let names: BTreeMap<WorkerId, String> = self.workers.iter().map(|(&k, w)| (k, w.name.clone())).collect();
        let Some(job) = self.jobs.get_mut(&id) else { return Ok(()) };
        let elapsed = job.elapsed();
        let end = job
            .finish_epoch(elapsed, loads, &names, now_ms())
            .map_err(|e| StoreError::Corrupt(format!("{}: {e}", job.wire_id)))?;
        self.shared.metrics.job_epoch(&end.outcome);
        let wire_id = format_job_id(id);
        for (from, drop) in end.drops {
            tracing::info!(job = %wire_id, islands = ?drop.islands, from, "islands moved");
            if drop.islands.is_empty() {
                if let Some(wk) = self.workers.get_mut(&from) {
                    wk.loaded.remove(&id);
                }
            }
            self.send(from, &ToWorker::Drop(drop));
        }
        if end.goes_on {
            self.dispatch(id)?;
            let t = &mut self.timings;
            t.boundaries += 1;
            t.turnaround += boundary.elapsed();
            t.max_turnaround = t.max_turnaround.max(boundary.elapsed());
        }
        let t = Instant::now();
        if let Err(err) = self.store.commit_epoch(&end.commit, now_ms()) {
            return self.input_failure(id, end.first_seq, err);
        }
        self.timings.commits += 1;
        self.timings.commit_time += t.elapsed();
        match &end.commit.finish {
            Some(f) => {
                tracing::info!(job = %wire_id, generations = end.commit.generation, cost = ?f.result.as_ref().map(|r| r.cost), stop = ?end.outcome, "job succeeded")
            }
            None => {
                tracing::debug!(job = %wire_id, epoch = end.commit.epoch, best = end.commit.best_cost, "epoch finished")
            }
        }
        for ev in end.events {
            let terminal = ev.is_terminal();
            self.publish(id, ev.sequence, ev, terminal);
        }
        if end.done {
            self.forget(id, DropReason::Finished);
            self.admit()?;
        }
        Ok(())
    }

    /// A failed epoch commit: the job fails when what it tried to store was
    /// at fault (the transaction was rolled back whole); any other store
    /// failure stops the coordinator.
    fn input_failure(&mut self, id: JobId, seq: u64, err: StoreError) -> Result<(), StoreError> {
        if !err.caused_by_input() {
            return Err(err);
        }
        if let Some(job) = self.jobs.get_mut(&id) {
            job.next_seq = seq; // the events of the rolled-back commit were never stored
        }
        self.fail_running(id, &format!("cannot store the epoch: {err}"))
    }

    /// Stores and publishes a cluster event of a running job (see
    /// [`JobEvent::is_cluster_event`]) under the job's next sequence number.
    fn record_cluster_event(&mut self, id: JobId, event: EventKind) -> Result<(), StoreError> {
        let Some(job) = self.jobs.get_mut(&id) else { return Ok(()) };
        let ev = job.next_event(now_ms(), event);
        let seq = ev.sequence;
        self.store.append_event(id, (seq, wire::event_bytes(&ev)))?;
        self.publish(id, seq, ev, false);
        Ok(())
    }

    fn publish(&self, job: JobId, seq: u64, event: JobEvent, terminal: bool) {
        let _ = self.shared.events.send(Arc::new(Published { job, seq, event, terminal }));
    }

    fn publish_live(&self) {
        if let Ok(mut live) = self.shared.live.lock() {
            live.clear();
            for (&id, job) in &self.jobs {
                live.insert(id, job.live());
            }
        }
    }
}

fn state_event(id: JobId, seq: u64, state: JobState, stop: Option<Stop>, error: &str) -> JobEvent {
    JobEvent {
        job_id: format_job_id(id),
        sequence: seq,
        unix_ms: now_ms(),
        kind: Some(EventKind::State { state, stop, error: error.to_string() }),
    }
}

/// Builds a job's seeded members off the engine thread (see the module
/// docs): `(kind, mesh)` in list order, or why not, a panic included.
/// `before` runs first, inside the panic guard (the test hook of
/// [`CoordinatorConfig::seeds_hook`]).
fn build_seeds(
    points: &PointSet,
    list: &SeedList,
    before: impl FnOnce(),
) -> Result<Vec<(String, Triangulation)>, SeedsError> {
    let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        before();
        island_members(points, list)
    }));
    match built {
        Ok(Ok(members)) => Ok(members.into_iter().map(|(kind, t)| (kind.to_string(), t)).collect()),
        Ok(Err(e)) => Err(SeedsError::Build(e)),
        Err(panic) => Err(SeedsError::Panicked(crate::worker::panic_message(panic.as_ref()))),
    }
}

/// Why a job's seeded members were not built (the job fails with it).
#[derive(Debug, thiserror::Error)]
pub(crate) enum SeedsError {
    /// The greedy triangulation or the MWT could not be built.
    #[error(transparent)]
    Build(trivolve_baselines::BaselineError),
    /// Building them panicked (the panic's message).
    #[error("building them panicked: {0}")]
    Panicked(String),
}

/// Why a stored job cannot be loaded (the job fails with it): the part of
/// its stored data that is unusable, the cause as the source.
#[derive(Debug, thiserror::Error)]
pub(crate) enum LoadError {
    #[error("stored spec")]
    Spec(#[source] BlobError),
    #[error("stored points or geometry")]
    Region(#[source] BlobError),
    #[error("the spec's vertex order")]
    Numbering(#[source] trivolve_geom::RenumberError),
    #[error("stored initial member {index} ({kind})")]
    Seed {
        index: usize,
        kind: String,
        #[source]
        source: BlobError,
    },
    #[error("stored checkpoint of island {island}")]
    Checkpoint {
        island: u32,
        #[source]
        source: BlobError,
    },
    #[error("stored best of island {island}")]
    Best {
        island: u32,
        #[source]
        source: BlobError,
    },
    #[error("stored input of island {island}")]
    Input {
        island: u32,
        #[source]
        source: BlobError,
    },
    #[error("stored checkpoint of Pareto island {island}")]
    ParetoCheckpoint {
        island: u32,
        #[source]
        source: trivolve_evolve::CheckpointError,
    },
    #[error("the job's Pareto criteria")]
    Criteria(#[source] trivolve_evolve::pareto::ParetoError),
    /// Reading the job's rows failed, or its stored driver is unusable.
    #[error(transparent)]
    Store(StoreError),
}

/// What is wrong with a value a worker sent (or the store holds): the path
/// of the bad value in its message (`elites[1].cost`, empty for the message
/// as a whole) and why.
#[derive(Debug, thiserror::Error)]
#[error("{}{why}", if path.is_empty() { String::new() } else { format!("{path}: ") })]
pub(crate) struct Unsound {
    pub path: String,
    pub why: Why,
}

/// Why a value is [`Unsound`].
#[derive(Debug, thiserror::Error)]
pub(crate) enum Why {
    #[error("{0}")]
    Field(String),
    #[error("{0} is not finite")]
    NotFinite(f64),
    #[error("a cost is not finite")]
    StatNotFinite,
    #[error("{reported} reported, the mesh costs {recomputed}")]
    Cost { reported: f64, recomputed: f64 },
    #[error("{0}")]
    Restore(#[source] trivolve_evolve::CheckpointError),
    #[error("epoch {reported} reported, {asked} was asked")]
    Epoch { reported: u64, asked: u64 },
    #[error("{reported} statistics for {asked} generations")]
    Statistics { reported: usize, asked: u64 },
    #[error("{reported} elites, {asked} were asked")]
    Elites { reported: usize, asked: usize },
    #[error("elites are not best first")]
    ElitesOrder,
    #[error("the island's best was asked and not sent")]
    BestMissing,
    #[error("best costs {best} but the statistics say {stats}")]
    BestDisagrees { best: f64, stats: f64 },
    #[error("the checkpoint is not of this island")]
    NotThisIsland,
    #[error("a {reported} report for a {job} job's task")]
    WrongKind { reported: &'static str, job: &'static str },
    #[error("the island's checkpoint is required every epoch of a Pareto job and was not sent")]
    CheckpointMissing,
    #[error("generation {reported} reported, {expected} expected")]
    Generation { reported: u64, expected: u64 },
    #[error("{reported} values per member, the job has {expected} criteria")]
    Criteria { reported: usize, expected: usize },
    #[error("front_size {reported}, the front sent has {sent} members")]
    FrontSize { reported: usize, sent: usize },
    #[error("not the island's front after the epoch (its checkpoint's front differs)")]
    FrontDisagrees,
    #[error("not the island's emigrants: its checkpoint's {expected} least crowded non-dominated members differ")]
    Emigrants { expected: usize },
}

impl Unsound {
    fn new(path: impl Into<String>, why: Why) -> Unsound {
        Unsound { path: path.into(), why }
    }

    /// The same error inside the field `prefix` (`elites[1]` + `cost`).
    fn under(self, prefix: &str) -> Unsound {
        let path = if self.path.is_empty() { prefix.to_string() } else { format!("{prefix}.{}", self.path) };
        Unsound { path, why: self.why }
    }
}

impl From<trivolve_proto::FieldError> for Unsound {
    fn from(e: trivolve_proto::FieldError) -> Unsound {
        Unsound::new(e.field, Why::Field(e.reason))
    }
}

/// Why the coordinator's own check confirms a worker's `JOB_ERROR` ([`own_check`]).
#[derive(Debug, thiserror::Error)]
pub(crate) enum JobFault {
    #[error("the stored checkpoint is unsound: {0}")]
    Checkpoint(#[source] Unsound),
    #[error("immigrants[{0}] are unsound: {1}")]
    Immigrant(usize, #[source] Unsound),
}

/// A member from a worker: a valid mesh of the job's points whose cost is
/// finite and is, bit for bit, the cost the coordinator computes for it (a
/// full evaluation with the job's objective, as the worker's island prices it).
fn checked_member(job: &Job, (triangles, cost): &RawMember) -> Result<Individual, Unsound> {
    let tri = mesh_of(&job.region, triangles).map_err(|e| e.under("mesh"))?;
    check_cost(job, &tri, *cost)?;
    Ok(Individual { tri, cost: *cost })
}

/// The triangulation of the job's region a worker's triangles describe,
/// validated (the error as `trivolve_proto::mesh_from_proto` words it).
fn mesh_of(region: &OwnedRegion, triangles: &[[u32; 3]]) -> Result<Triangulation, Unsound> {
    let what = if region.domain().is_some() { "domain" } else { "points" };
    region
        .region()
        .member(triangles.to_vec())
        .map_err(|e| Unsound::new("triangles", Why::Field(format!("not a triangulation of the job's {what}: {e}"))))
}

fn check_cost(job: &Job, tri: &trivolve_geom::Triangulation, reported: f64) -> Result<(), Unsound> {
    if !reported.is_finite() {
        return Err(Unsound::new("cost", Why::NotFinite(reported)));
    }
    let recomputed = job.problem.cost(tri);
    if recomputed.to_bits() != reported.to_bits() {
        return Err(Unsound::new("cost", Why::Cost { reported, recomputed }));
    }
    Ok(())
}

/// Members inside an island carry costs priced by flip deltas (the memetic
/// operators' incremental path), which agree with a full evaluation to about
/// 1e-12 relative, not bit for bit; only the best and the emigrants are
/// re-priced at epoch boundaries. A checkpoint's members are therefore held
/// to this relative tolerance, which leaves a dishonest worker no room that
/// matters for selection.
const MEMBER_COST_TOLERANCE: f64 = 1e-9;

fn check_cost_close(job: &Job, tri: &trivolve_geom::Triangulation, reported: f64) -> Result<(), Unsound> {
    if !reported.is_finite() {
        return Err(Unsound::new("cost", Why::NotFinite(reported)));
    }
    let recomputed = job.problem.cost(tri);
    if (reported - recomputed).abs() > MEMBER_COST_TOLERANCE * recomputed.abs().max(1.0) {
        return Err(Unsound::new("cost", Why::Cost { reported, recomputed }));
    }
    Ok(())
}

/// A checkpoint as a worker would restore it (`Island::restore`: valid
/// meshes, the population size), every member's cost recomputed (within
/// [`MEMBER_COST_TOLERANCE`]) and the best's bit for bit: a poisoned checkpoint is the sender's fault, found now rather
/// than by the worker that restores it later.
fn check_checkpoint(job: &Job, cp: &Checkpoint) -> Result<(), Unsound> {
    use rayon::prelude::*;
    let island = trivolve_evolve::Island::restore(&job.region, job.problem.clone(), job.spec.evolve.clone(), cp)
        .map_err(|e| Unsound::new("checkpoint", Why::Restore(e)))?;
    island.population().par_iter().enumerate().try_for_each(|(k, m)| {
        check_cost_close(job, &m.tri, m.cost).map_err(|e| e.under(&format!("checkpoint.population[{k}]")))
    })?;
    check_cost(job, &island.best().tri, island.best().cost).map_err(|e| e.under("checkpoint.best"))
}

/// The coordinator's own check of what it sends island `i` (its checkpoint
/// and current immigrants), when a worker blames the job: `Err` confirms it.
fn own_check(job: &Job, i: usize) -> Result<(), JobFault> {
    match (&job.islands[i].checkpoint, job.driver.pareto()) {
        (Some(Saved::Single(cp)), _) => check_checkpoint(job, cp).map_err(JobFault::Checkpoint)?,
        (Some(Saved::Pareto(cp)), Some(p)) => {
            restore_pareto(job, p, cp).map_err(JobFault::Checkpoint)?;
        }
        _ => {}
    }
    for (k, m) in job.inputs[i].immigrants.iter().enumerate() {
        checked_member(job, m).map_err(|e| JobFault::Immigrant(k, e))?;
    }
    for (k, m) in job.inputs[i].pareto_immigrants.iter().enumerate() {
        mesh_of(&job.region, m).map_err(|e| JobFault::Immigrant(k, e))?;
    }
    Ok(())
}

/// The emigrants an island returns: `migrants`, but none from a Pareto
/// job's lone island (as `optimize_pareto` asks them).
fn emigrants_asked(job: &Job) -> usize {
    let a = &job.spec.archipelago;
    if job.driver.pareto().is_some() && a.islands <= 1 {
        0
    } else {
        a.migrants
    }
}

/// A Pareto checkpoint as a worker would restore it (`ParetoIsland::restore`:
/// valid meshes of the points, the population size), its values recomputed.
fn restore_pareto(job: &Job, p: &ParetoRun, cp: &ParetoCheckpoint) -> Result<ParetoIsland, Unsound> {
    ParetoIsland::restore(&job.region, p.criteria.clone(), p.spec.evolve.clone(), p.spec.selection, cp)
        .map_err(|e| Unsound::new("pareto_checkpoint", Why::Restore(e)))
}

/// Checks a Pareto island's report against what was asked, as
/// [`check_epoch`] does for one objective: the epoch, one generation per
/// generation asked (numbered on from the job's, its front's values one per
/// criterion, its size as sent), the checkpoint (of this island, after the
/// epoch's generations, restorable), and against that restored island, bit
/// for bit: the last generation's front and the emigrants.
fn check_pareto_epoch(job: &Job, p: &ParetoRun, i: usize, msg: EpochReport, worker: String) -> Result<Done, Unsound> {
    let whole = |why: Why| Unsound::new("", why);
    let e = job.epoch();
    if msg.epoch != e {
        return Err(whole(Why::Epoch { reported: msg.epoch, asked: e }));
    }
    if !msg.elites.is_empty() || !msg.stats.is_empty() || msg.best.is_some() || msg.checkpoint.is_some() {
        return Err(whole(Why::WrongKind { reported: "single-objective", job: "Pareto" }));
    }
    let generations = job.inputs[i].generations;
    if msg.pareto_generations.len() as u64 != generations {
        return Err(whole(Why::Statistics { reported: msg.pareto_generations.len(), asked: generations }));
    }
    let first = p.driver.generation() + 1;
    let m = p.criteria.len();
    for (k, (st, front)) in msg.pareto_generations.iter().enumerate() {
        let at = format!("pareto_generations[{k}]");
        if st.generation != first + k as u64 {
            let why = Why::Generation { reported: st.generation, expected: first + k as u64 };
            return Err(Unsound::new(format!("{at}.generation"), why));
        }
        if let Some(v) = front.iter().find(|v| v.len() != m) {
            return Err(Unsound::new(format!("{at}.front"), Why::Criteria { reported: v.len(), expected: m }));
        }
        if st.front_size != front.len() {
            return Err(Unsound::new(
                format!("{at}.front_size"),
                Why::FrontSize { reported: st.front_size, sent: front.len() },
            ));
        }
    }
    let cp = msg.pareto_checkpoint.ok_or_else(|| whole(Why::CheckpointMissing))?;
    if cp.index as usize != i || cp.population.len() != p.spec.evolve.population {
        return Err(whole(Why::NotThisIsland));
    }
    let expected = first - 1 + generations;
    if cp.generation != expected {
        return Err(Unsound::new(
            "pareto_checkpoint.generation",
            Why::Generation { reported: cp.generation, expected },
        ));
    }
    let island = restore_pareto(job, p, &cp)?;
    let bits =
        |f: &[Vec<f64>]| -> Vec<Vec<u64>> { f.iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect() };
    let last = msg.pareto_generations.last().map(|(_, f)| bits(f));
    if last.is_some_and(|f| f != bits(&island_front(&island))) {
        return Err(Unsound::new(format!("pareto_generations[{}].front", generations - 1), Why::FrontDisagrees));
    }
    let emigrants = island.emigrants(emigrants_asked(job));
    let sent: Vec<&[[u32; 3]]> = msg.pareto_emigrants.iter().map(Vec::as_slice).collect();
    let own: Vec<&[[u32; 3]]> = emigrants.iter().map(|m| m.tri.triangles()).collect();
    if sent != own {
        return Err(Unsound::new("pareto_emigrants", Why::Emigrants { expected: own.len() }));
    }
    let (stats, fronts) = msg.pareto_generations.into_iter().unzip();
    let epoch = ParetoEpoch { stats, fronts, emigrants };
    let population = island.population().to_vec();
    Ok(Done {
        elites: Vec::new(),
        costs: Vec::new(),
        stats: Vec::new(),
        best: None,
        checkpoint: None,
        worker,
        pareto: Some(ParetoDone { epoch, population, checkpoint: cp }),
    })
}

/// Checks an island's report against what was asked: the epoch, one
/// finite statistic per generation, `migrants` valid elites best first, and
/// the best and checkpoint when they were requested, every cost recomputed
/// (see [`checked_member`]). Nothing from the network is used before this.
fn check_epoch(job: &Job, i: usize, msg: EpochReport, worker: String) -> Result<Done, Unsound> {
    let whole = |why: Why| Unsound::new("", why);
    if let Some(p) = job.driver.pareto() {
        return check_pareto_epoch(job, p, i, msg, worker);
    }
    if !msg.pareto_emigrants.is_empty() || !msg.pareto_generations.is_empty() || msg.pareto_checkpoint.is_some() {
        return Err(whole(Why::WrongKind { reported: "Pareto", job: "single-objective" }));
    }
    let e = job.epoch();
    if msg.epoch != e {
        return Err(whole(Why::Epoch { reported: msg.epoch, asked: e }));
    }
    let generations = job.inputs[i].generations;
    if msg.stats.len() as u64 != generations {
        return Err(whole(Why::Statistics { reported: msg.stats.len(), asked: generations }));
    }
    for (k, st) in msg.stats.iter().enumerate() {
        if ![st.best_ever, st.best, st.mean, st.worst].iter().all(|v| v.is_finite()) {
            return Err(Unsound::new(format!("stats[{k}]"), Why::StatNotFinite));
        }
    }
    let migrants = job.spec.archipelago.migrants;
    if msg.elites.len() != migrants {
        return Err(whole(Why::Elites { reported: msg.elites.len(), asked: migrants }));
    }
    for (k, m) in msg.elites.iter().enumerate() {
        checked_member(job, m).map_err(|err| err.under(&format!("elites[{k}]")))?;
    }
    let costs: Vec<f64> = msg.elites.iter().map(|m| m.1).collect();
    if costs.windows(2).any(|w| w[0].total_cmp(&w[1]).is_gt()) {
        return Err(whole(Why::ElitesOrder));
    }
    let best = match &msg.best {
        Some(member) => Some(checked_member(job, member).map_err(|err| err.under("best"))?),
        None if job.bests[i].is_none() => return Err(whole(Why::BestMissing)),
        None => None,
    };
    if let (Some(b), Some(last)) = (&best, msg.stats.last()) {
        if b.cost.to_bits() != last.best_ever.to_bits() {
            return Err(whole(Why::BestDisagrees { best: b.cost, stats: last.best_ever }));
        }
    }
    if let Some(cp) = &msg.checkpoint {
        if cp.population.len() != job.spec.evolve.population || cp.index as usize != i {
            return Err(whole(Why::NotThisIsland));
        }
        check_checkpoint(job, cp)?;
    }
    Ok(Done { elites: msg.elites, costs, stats: msg.stats, best, checkpoint: msg.checkpoint, worker, pareto: None })
}

#[cfg(test)]
mod tests {
    use super::{Unsound, Why};

    #[test]
    fn an_unsound_value_is_named_by_its_path_in_the_message() {
        let e = Unsound::new("cost", Why::Cost { reported: 1.5, recomputed: 2.0 }).under("elites[1]");
        assert_eq!(e.to_string(), "elites[1].cost: 1.5 reported, the mesh costs 2");
        let field = trivolve_proto::FieldError::new("mesh.triangles", "3 indices, a multiple of 3 expected");
        let e = Unsound::from(field).under("checkpoint.population[4]");
        assert_eq!(e.to_string(), "checkpoint.population[4].mesh.triangles: 3 indices, a multiple of 3 expected");
        assert_eq!(Unsound::new("", Why::ElitesOrder).to_string(), "elites are not best first");
        assert_eq!(
            Unsound::new("", Why::BestMissing).under("best").to_string(),
            "best: the island's best was asked and not sent"
        );
    }
}
