//! A running job as the engine holds it in memory, and the pure decisions
//! on it, in the way `EpochDriver`, [`crate::schedule`] and
//! [`crate::lifecycle`] are pure: the end of an epoch
//! ([`Job::finish_epoch`]: its outcome, the next inputs, the islands that
//! move, the events, what to commit, whether the job is done), a worker lost
//! ([`Job::lose_worker`]), islands placed on workers ([`Job::place`]: a new
//! job, a lost worker's islands, a joining worker), the islands to send the
//! current epoch to ([`Job::ready`]) and the tasks a tick times
//! ([`Job::outstanding`]).
//!
//! Reports, loads and times come in; effects go out, which the engine (the
//! shell) applies in the order they are listed: send (drops, then the next
//! epoch), commit, publish, forget and admit. Nothing here reads a clock, a
//! channel or the store, and nothing here decides what an island computes.
//!
//! A Pareto job ([`Driver::Pareto`]) is the same state machine with
//! `ParetoEpochDriver` deciding, as `optimize_pareto` drives it: every
//! island answers every epoch with its checkpoint (the coordinator restores
//! it to check it, and keeps its population: the front at any boundary is
//! [`final_front`] of them), immigrants are the emigrants its sources sent,
//! and the result is the front, not a best.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::{Duration, Instant};

use trivolve_baselines::SeedList;
use trivolve_criteria::{evaluate_all, Evaluator};
use trivolve_evolve::pareto::hypervolume::{hypervolume, reference_point};
use trivolve_evolve::pareto::{
    final_front, immigrants_of, Criteria, ParetoCheckpoint, ParetoEpoch, ParetoEpochDriver, ParetoEpochOutcome,
    ParetoMember, ParetoSpec,
};
use trivolve_evolve::{
    Checkpoint, EpochDriver, EpochOutcome, GenerationStats, Individual, OwnedRegion, RunSpec, StopReason,
};
use trivolve_geom::Triangulation;

use crate::engine::{Live, Since, WorkerId};
use crate::job::{
    CriterionValue, EventKind, Front, FrontMember, IslandMove, IslandProgress, JobEvent, JobState, Progress, Stop,
};
use crate::lifecycle::Outstanding;
use crate::schedule::{self, Loads, Placed, Rebalance};
use crate::store::{EpochCommit, Finish, JobId, StoredBest, StoredDriver};
use crate::task::{DropJob, DropReason, EpochInput, RawMember};
use crate::wire;

/// What an island reported for the current epoch, checked (`engine::check_epoch`).
pub(crate) struct Done {
    /// Best first, as they migrate.
    pub elites: Vec<RawMember>,
    pub costs: Vec<f64>,
    pub stats: Vec<GenerationStats>,
    pub best: Option<Individual>,
    pub checkpoint: Option<Checkpoint>,
    /// The name of the worker that ran it.
    pub worker: String,
    /// A Pareto island's epoch (the fields above are then empty).
    pub pareto: Option<ParetoDone>,
}

/// What a Pareto island reported, checked: its epoch (the emigrants as the
/// coordinator evaluated them) and its checkpoint, restored.
pub(crate) struct ParetoDone {
    pub epoch: ParetoEpoch,
    /// The island's members after the epoch, in population order.
    pub population: Vec<ParetoMember>,
    pub checkpoint: ParetoCheckpoint,
}

/// An island's latest checkpoint.
#[derive(Clone, Debug)]
pub(crate) enum Saved {
    Single(Arc<Checkpoint>),
    Pareto(Arc<ParetoCheckpoint>),
}

/// What decides between a job's epochs.
pub(crate) enum Driver {
    /// One objective: `EpochDriver`, as `Archipelago::run`.
    Single(EpochDriver),
    /// A front: `ParetoEpochDriver`, as `optimize_pareto`.
    Pareto(Box<ParetoRun>),
}

/// A Pareto job's state besides its islands.
pub(crate) struct ParetoRun {
    pub driver: ParetoEpochDriver,
    pub spec: ParetoSpec,
    /// The criteria prepared for the job's points, as a worker prepares them.
    pub criteria: Arc<Criteria>,
    /// The oriented values of the references of the hypervolume (Delaunay,
    /// then the seeded members), as `trivolve optimize --pareto` takes them.
    pub references: Vec<Vec<f64>>,
    /// Each island's members at the last boundary (empty before the first).
    pub populations: Vec<Vec<ParetoMember>>,
}

impl ParetoRun {
    /// The front of every island's population now (`None` before the first
    /// epoch): `optimize_pareto`'s result at this boundary.
    pub fn front(&self) -> Option<Front> {
        if self.populations.iter().any(Vec::is_empty) {
            return None;
        }
        let members = final_front(self.populations.iter().flatten())
            .into_iter()
            .map(|m| FrontMember { mesh: m.tri, values: m.raw })
            .collect();
        Some(Front { criteria: self.criteria.names(), members })
    }

    /// The hypervolume of the joint front now, against the reference point
    /// of that front and the references.
    fn hypervolume(&self) -> Option<f64> {
        let front = self.driver.history().last()?;
        let seen = front.iter().chain(&self.references).map(Vec::as_slice);
        Some(hypervolume(front, &reference_point(seen, self.criteria.len())))
    }
}

impl Driver {
    /// Epochs finished.
    pub fn epoch(&self) -> u64 {
        match self {
            Driver::Single(d) => d.epoch(),
            Driver::Pareto(p) => p.driver.epoch(),
        }
    }

    /// Generations finished (by every island).
    pub fn generation(&self) -> u64 {
        match self {
            Driver::Single(d) => d.generation(),
            Driver::Pareto(p) => p.driver.generation(),
        }
    }

    /// Generations in the next epoch.
    pub fn next_len(&self) -> u64 {
        match self {
            Driver::Single(d) => d.next_len(),
            Driver::Pareto(p) => p.driver.next_len(),
        }
    }

    /// The best cost so far (`None` for a front).
    pub fn best_cost(&self) -> Option<f64> {
        match self {
            Driver::Single(d) => Some(d.best_cost()),
            Driver::Pareto(_) => None,
        }
    }

    /// The driver as the store keeps it.
    fn stored(&self) -> StoredDriver {
        match self {
            Driver::Single(d) => StoredDriver::Single(d.clone()),
            Driver::Pareto(p) => StoredDriver::Pareto(p.driver.clone()),
        }
    }

    /// The Pareto job's state, if it is one.
    pub fn pareto(&self) -> Option<&ParetoRun> {
        match self {
            Driver::Single(_) => None,
            Driver::Pareto(p) => Some(p),
        }
    }
}

/// A `RunEpoch` awaiting its answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Task {
    pub id: u64,
    pub sent: Instant,
    /// Its encoded size.
    pub bytes: u64,
    /// Epochs it runs: the current one and the replayed ones.
    pub epochs: u32,
}

/// One island of a running job.
#[derive(Default)]
pub(crate) struct Slot {
    pub worker: Option<WorkerId>,
    /// The worker holds the island in memory after this many epochs.
    pub held: Option<u64>,
    /// The outstanding task.
    pub task: Option<Task>,
    pub done: Option<Done>,
    /// Epochs finished when the latest checkpoint was taken (0: none; start fresh).
    pub checkpoint_epoch: u64,
    /// That checkpoint (also in the store), so restarting an island never
    /// waits for, or races with, a commit.
    pub checkpoint: Option<Saved>,
    /// Ask for a checkpoint after the next epoch (so the island can move).
    pub want_checkpoint: bool,
    /// Times the current epoch was lost or refused.
    pub attempts: u32,
    /// Workers (by name) that refused the current epoch as the job's fault
    /// (`TaskFailed` JOB_ERROR), with their reasons: a second name fails the job.
    pub refused: Vec<(String, String)>,
}

/// A job out of the queue, in memory.
pub(crate) struct Job {
    pub id: JobId,
    pub wire_id: String,
    /// The submitting client token's name (who may see its islands).
    pub owner: String,
    pub spec: RunSpec,
    /// The seeded initial members the job's spec lists.
    pub initial: SeedList,
    /// Those the coordinator built (`LoadJob.initial`), once the job runs.
    pub seeds: Arc<[Triangulation]>,
    /// Its points (with their heights and check points) and, for a domain,
    /// its constrained Delaunay triangulation: what every member triangulates.
    pub region: OwnedRegion,
    /// The job's objective prepared for its points, as a worker prepares it:
    /// every cost a worker reports is recomputed with it.
    pub problem: Arc<Evaluator>,
    pub driver: Driver,
    pub islands: Vec<Slot>,
    /// Every island's input for the current epoch (`driver.epoch()`).
    pub inputs: Vec<EpochInput>,
    pub bests: Vec<Option<Individual>>,
    /// Its running time before it was loaded (stored), and since.
    pub run_before: Duration,
    pub resumed: Since,
    /// The sequence number of its next event.
    pub next_seq: u64,
}

/// What losing a worker does to one job ([`Job::lose_worker`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Lost {
    /// The islands the worker held (the job's `WorkerLost` event names them);
    /// they wait for another worker ([`Job::place`]).
    pub islands: Vec<u32>,
    /// The job fails with this reason: an island lost its worker more than
    /// `max_attempts` times in one epoch.
    pub failure: Option<String>,
}

/// Islands moved at an epoch boundary ([`Job::rebalance`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Moved {
    /// For the job's `IslandsMoved` event.
    pub moves: Vec<IslandMove>,
    /// What the workers they left are told: `islands` empty when the worker
    /// holds none of the job's islands any more (it forgets the job).
    pub drops: Vec<(WorkerId, DropJob)>,
}

/// The effects of an epoch's end ([`Job::finish_epoch`]), for the engine to
/// apply in this order.
pub(crate) struct EpochEnd {
    /// The driver's decision (for the metrics).
    pub outcome: EpochOutcome,
    /// 1. Send the drops of the islands that moved,
    pub drops: Vec<(WorkerId, DropJob)>,
    /// 2. then the next epoch to every island ([`Job::ready`]) when the job
    ///    goes on: the workers run it while this one is committed (their
    ///    answers count only for the engine, which holds what it commits;
    ///    clients hear of the epoch only after the commit).
    pub goes_on: bool,
    /// 3. Commit, in one transaction. When the store refuses it for what it
    ///    holds, the job's next event number goes back to `first_seq` (the
    ///    events were never stored) and the job fails.
    pub commit: EpochCommit,
    pub first_seq: u64,
    /// 4. Publish these events, in order (the last is terminal when the job is done).
    pub events: Vec<JobEvent>,
    /// 5. The job succeeded: its workers forget it, and queued jobs may start.
    pub done: bool,
}

/// An epoch ended with the job's termination rule and no island has a best
/// member (which cannot happen after a checked epoch: the store or the
/// engine is inconsistent).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("finished without a best member")]
pub(crate) struct NoBest;

impl Job {
    /// Epochs finished.
    pub fn epoch(&self) -> u64 {
        self.driver.epoch()
    }

    /// Its running time, stored and since it was loaded.
    pub fn elapsed(&self) -> Duration {
        self.run_before + self.resumed.elapsed()
    }

    pub fn live(&self) -> Live {
        let workers: BTreeSet<WorkerId> = self.islands.iter().filter_map(|s| s.worker).collect();
        Live {
            islands_running: self.islands.iter().filter(|s| s.worker.is_some()).count() as u32,
            workers: workers.len() as u32,
        }
    }

    /// The seeded members the coordinator built (or stored) for the job; a
    /// Pareto job's are references of its hypervolume too, after Delaunay.
    pub fn set_seeds(&mut self, seeds: Arc<[Triangulation]>) {
        if let Driver::Pareto(p) = &mut self.driver {
            p.references.truncate(1);
            p.references.extend(seeds.iter().map(|t| ParetoMember::new(t.clone(), &p.criteria).values));
        }
        self.seeds = seeds;
    }

    /// Whether an end now has a result: a best member, or a Pareto job's
    /// front (every island has finished an epoch).
    pub fn has_result(&self) -> bool {
        match self.driver.pareto() {
            Some(p) => p.populations.iter().all(|m| !m.is_empty()),
            None => self.best().is_some(),
        }
    }

    /// The best member of all islands (ties: the lowest island), as
    /// `Archipelago::best` picks it.
    pub fn best(&self) -> Option<(u32, &Individual)> {
        let mut best: Option<(u32, &Individual)> = None;
        for (i, b) in self.bests.iter().enumerate() {
            if let Some(b) = b {
                if best.is_none_or(|(_, cur)| b.cost < cur.cost) {
                    best = Some((i as u32, b));
                }
            }
        }
        best
    }

    /// The job's next event, numbered.
    pub fn next_event(&mut self, unix_ms: i64, kind: EventKind) -> JobEvent {
        let sequence = self.next_seq;
        self.next_seq += 1;
        JobEvent { job_id: self.wire_id.clone(), sequence, unix_ms, kind: Some(kind) }
    }

    /// The islands to send the current epoch to: placed, with no task
    /// outstanding and no answer yet.
    pub fn ready(&self) -> Vec<usize> {
        let ready = |s: &Slot| s.worker.is_some() && s.task.is_none() && s.done.is_none();
        self.islands.iter().enumerate().filter(|(_, s)| ready(s)).map(|(i, _)| i).collect()
    }

    /// Places the islands without a worker ([`schedule::place`]), counting
    /// them in `loads`: a new job's, a lost worker's, and any waiting for a
    /// worker to join. A placed island starts from its checkpoint.
    pub fn place(&mut self, loads: &mut Loads) {
        let islands: Vec<Option<WorkerId>> = self.islands.iter().map(|s| s.worker).collect();
        for (i, w) in schedule::place(loads, &islands) {
            self.islands[i].worker = Some(w);
            self.islands[i].held = None;
        }
    }

    /// Worker `w` is gone: its islands of this job lose it (and what it held
    /// in memory); an island whose epoch was outstanding there counts an
    /// attempt, and more than `max_attempts` in one epoch fail the job.
    /// `None` when it held none of them.
    pub fn lose_worker(&mut self, w: WorkerId, max_attempts: u32) -> Option<Lost> {
        let epoch = self.epoch();
        let mut lost = Lost { islands: Vec::new(), failure: None };
        for (i, s) in self.islands.iter_mut().enumerate() {
            if s.worker != Some(w) {
                continue;
            }
            lost.islands.push(i as u32);
            s.worker = None;
            s.held = None;
            if s.task.take().is_some() {
                s.attempts += 1;
                if s.attempts > max_attempts && lost.failure.is_none() {
                    lost.failure = Some(format!("island {i} lost its worker {} times in epoch {epoch}", s.attempts));
                }
            }
        }
        (!lost.islands.is_empty()).then_some(lost)
    }

    /// The numbers of the tasks outstanding: what an end of the job leaves
    /// unanswered (the workers drop them with the job).
    pub fn in_flight(&self) -> Vec<u64> {
        self.islands.iter().filter_map(|s| s.task.map(|t| t.id)).collect()
    }

    /// The tasks outstanding on workers, as a tick at `now` sees them.
    pub fn outstanding(&self, now: Instant) -> impl Iterator<Item = Outstanding<WorkerId>> + '_ {
        self.islands.iter().filter_map(move |s| {
            let (worker, t) = (s.worker?, s.task?);
            Some(Outstanding { worker, age: now.saturating_duration_since(t.sent), epochs: t.epochs })
        })
    }

    /// At an epoch boundary: moves islands from crowded workers to roomier
    /// ones as [`schedule::rebalance`] decides (how a worker that joined
    /// mid-run gets its share). An island moves only right after a
    /// checkpoint, so nothing is replayed; one that should move asks for a
    /// checkpoint after its next epoch instead. `names`: the workers' names,
    /// for the event.
    pub fn rebalance(&mut self, loads: &mut Loads, names: &BTreeMap<WorkerId, String>) -> Moved {
        let e = self.epoch();
        let islands: Vec<Placed> = self
            .islands
            .iter()
            .map(|s| Placed { worker: s.worker, fresh_checkpoint: s.checkpoint_epoch == e })
            .collect();
        let name = |w: WorkerId| names.get(&w).cloned().unwrap_or_default();
        let mut moved = Moved::default();
        for decision in schedule::rebalance(loads, &islands) {
            let (i, from, to) = match decision {
                Rebalance::WantCheckpoint { island } => {
                    self.islands[island].want_checkpoint = true;
                    continue;
                }
                Rebalance::Move { island, from, to } => (island, from, to),
            };
            let slot = &mut self.islands[i];
            slot.worker = Some(to);
            slot.held = None;
            let still_there = self.islands.iter().any(|s| s.worker == Some(from));
            moved.moves.push(IslandMove { island: i as u32, from_worker: name(from), to_worker: name(to) });
            let islands = if still_there { vec![i as u32] } else { vec![] };
            moved.drops.push((from, DropJob { job_id: self.wire_id.clone(), islands, reason: DropReason::Moved }));
        }
        moved
    }

    /// Every island has answered the current epoch: decides, exactly as
    /// `Archipelago::run` does (`EpochDriver::finish_epoch` in island order,
    /// `elapsed` the job's running time), what comes next, and returns the
    /// effects ([`EpochEnd`]). The job's memory is updated here (bests,
    /// checkpoints, the next inputs, islands moved by `loads`, the events'
    /// numbers); nothing else is.
    pub fn finish_epoch(
        &mut self,
        elapsed: Duration,
        mut loads: Loads,
        names: &BTreeMap<WorkerId, String>,
        now_ms: i64,
    ) -> Result<EpochEnd, NoBest> {
        if matches!(self.driver, Driver::Pareto(_)) {
            return self.finish_pareto_epoch(elapsed, loads, names, now_ms);
        }
        let e = self.epoch();
        let mut done: Vec<Done> = self.islands.iter_mut().filter_map(|s| s.done.take()).collect();
        let stats: Vec<&[GenerationStats]> = done.iter().map(|d| d.stats.as_slice()).collect();
        let costs: Vec<Vec<f64>> = done.iter().map(|d| d.costs.clone()).collect();
        let Driver::Single(driver) = &mut self.driver else { return Err(NoBest) };
        let outcome = driver.finish_epoch(&stats, &costs, elapsed);
        let (mut new_bests, mut new_checkpoints) = (Vec::new(), Vec::new());
        for (i, d) in done.iter_mut().enumerate() {
            if let Some(b) = d.best.take() {
                self.bests[i] = Some(b);
                new_bests.push(i);
            }
            if let Some(cp) = d.checkpoint.take() {
                let slot = &mut self.islands[i];
                slot.checkpoint = Some(Saved::Single(Arc::new(cp)));
                slot.checkpoint_epoch = e + 1;
                slot.want_checkpoint = false;
                new_checkpoints.push(i);
            }
        }
        let mut moved = Moved::default();
        if let EpochOutcome::Continue { immigrants } = &outcome {
            let len = self.driver.next_len();
            self.inputs = immigrants
                .iter()
                .map(|picks| EpochInput {
                    epoch: e + 1,
                    generations: len,
                    immigrants: picks
                        .iter()
                        .filter_map(|&(s, r)| done.get(s).and_then(|d| d.elites.get(r)).cloned())
                        .collect(),
                    pareto_immigrants: Vec::new(),
                })
                .collect();
            moved = self.rebalance(&mut loads, names);
        }

        let first_seq = self.next_seq;
        let mut events = self.boundary_events(moved.moves, &done, now_ms);
        let keep = crate::store::MAX_STATS_PER_JOB / (done.len().max(1) as u64);
        let mut commit = EpochCommit {
            job: self.id,
            epoch: self.driver.epoch(),
            generation: self.driver.generation(),
            best_cost: self.driver.best_cost(),
            driver: self.driver.stored(),
            run_ms: elapsed.as_millis() as u64,
            checkpoints: new_checkpoints
                .iter()
                .filter_map(|&i| match &self.islands[i].checkpoint {
                    Some(Saved::Single(cp)) => Some((i as u32, e + 1, wire::checkpoint_bytes(cp))),
                    _ => None,
                })
                .collect(),
            inputs: Vec::new(),
            bests: new_bests
                .iter()
                .filter_map(|&i| {
                    self.bests[i].as_ref().map(|b| StoredBest {
                        island: i as u32,
                        cost: b.cost,
                        member: wire::member_bytes(b),
                    })
                })
                .collect(),
            events: Vec::new(),
            stats: done
                .iter()
                .enumerate()
                .filter_map(|(i, d)| {
                    let kept: Vec<GenerationStats> = d.stats.iter().filter(|s| s.generation <= keep).cloned().collect();
                    (!kept.is_empty()).then(|| (i as u32, e, wire::stats_bytes(i as u32, &kept)))
                })
                .collect(),
            finish: None,
        };
        let finished = match outcome {
            EpochOutcome::Continue { .. } => {
                commit.inputs =
                    self.inputs.iter().enumerate().map(|(i, inp)| (i as u32, e + 1, wire::input_bytes(inp))).collect();
                false
            }
            EpochOutcome::Stop(reason) => {
                let (island, best) = self.best().ok_or(NoBest)?;
                let stop = Some(Stop::Run(reason));
                commit.finish = Some(Finish {
                    state: JobState::Succeeded,
                    stop_reason: wire::stop_to_wire(stop),
                    error: String::new(),
                    result: Some(StoredBest { island, cost: best.cost, member: wire::member_bytes(best) }),
                    front: None,
                });
                let end = EventKind::State { state: JobState::Succeeded, stop, error: String::new() };
                events.push(self.next_event(now_ms, end));
                true
            }
        };
        commit.events = events.iter().map(|ev| (ev.sequence, wire::event_bytes(ev))).collect();
        Ok(EpochEnd { goes_on: !finished, outcome, drops: moved.drops, commit, first_seq, events, done: finished })
    }

    /// [`Job::finish_epoch`] of a Pareto job: `ParetoEpochDriver::finish_epoch`
    /// in island order, the emigrants to their targets as `immigrants_of`
    /// says, every island's checkpoint and population kept, and at the end
    /// the front of all populations as the result.
    fn finish_pareto_epoch(
        &mut self,
        elapsed: Duration,
        mut loads: Loads,
        names: &BTreeMap<WorkerId, String>,
        now_ms: i64,
    ) -> Result<EpochEnd, NoBest> {
        let e = self.epoch();
        let done: Vec<Done> = self.islands.iter_mut().filter_map(|s| s.done.take()).collect();
        let Driver::Pareto(run) = &mut self.driver else { return Err(NoBest) };
        let mut epochs = Vec::with_capacity(done.len());
        let mut checkpoints = Vec::with_capacity(done.len());
        for (i, d) in done.iter().enumerate() {
            let Some(p) = &d.pareto else { continue };
            epochs.push(&p.epoch);
            run.populations[i] = p.population.clone();
            checkpoints.push((i as u32, e + 1, wire::pareto_checkpoint_bytes(&p.checkpoint)));
        }
        let outcome = run.driver.finish_epoch(&epochs);
        let incoming = immigrants_of(&outcome, &epochs);
        let len = run.driver.next_len();
        for (i, d) in done.iter().enumerate() {
            if let Some(p) = &d.pareto {
                let slot = &mut self.islands[i];
                slot.checkpoint = Some(Saved::Pareto(Arc::new(p.checkpoint.clone())));
                slot.checkpoint_epoch = e + 1;
                slot.want_checkpoint = false;
            }
        }
        let goes_on = matches!(outcome, ParetoEpochOutcome::Continue { .. });
        let mut moved = Moved::default();
        if goes_on {
            self.inputs = incoming
                .iter()
                .map(|members| EpochInput {
                    epoch: e + 1,
                    generations: len,
                    immigrants: Vec::new(),
                    pareto_immigrants: members.iter().map(|m| m.tri.triangles().to_vec()).collect(),
                })
                .collect();
            moved = self.rebalance(&mut loads, names);
        }
        let first_seq = self.next_seq;
        let mut events = self.boundary_events(moved.moves, &done, now_ms);
        let mut commit = EpochCommit {
            job: self.id,
            epoch: self.driver.epoch(),
            generation: self.driver.generation(),
            best_cost: None,
            driver: self.driver.stored(),
            run_ms: elapsed.as_millis() as u64,
            checkpoints,
            inputs: Vec::new(),
            bests: Vec::new(),
            events: Vec::new(),
            // Per-generation statistics are a single objective's (`IslandStats`).
            stats: Vec::new(),
            finish: None,
        };
        if goes_on {
            commit.inputs =
                self.inputs.iter().enumerate().map(|(i, inp)| (i as u32, e + 1, wire::input_bytes(inp))).collect();
        } else {
            // Finished; or Stopped, which a checked epoch never is (each
            // island reports every generation asked): its front is the same.
            let stop = Some(Stop::Run(StopReason::Generations));
            let front = self.driver.pareto().and_then(ParetoRun::front);
            commit.finish = Some(Finish {
                state: JobState::Succeeded,
                stop_reason: wire::stop_to_wire(stop),
                error: String::new(),
                result: None,
                front: front.as_ref().map(wire::front_bytes),
            });
            let end = EventKind::State { state: JobState::Succeeded, stop, error: String::new() };
            events.push(self.next_event(now_ms, end));
        }
        commit.events = events.iter().map(|ev| (ev.sequence, wire::event_bytes(ev))).collect();
        let outcome = match outcome {
            ParetoEpochOutcome::Continue { .. } => EpochOutcome::Continue { immigrants: Vec::new() },
            _ => EpochOutcome::Stop(StopReason::Generations),
        };
        Ok(EpochEnd { goes_on, outcome, drops: moved.drops, commit, first_seq, events, done: !goes_on })
    }

    /// An epoch boundary's events, numbered: the islands that changed worker
    /// (before the progress, when any did), then the progress.
    fn boundary_events(&mut self, moves: Vec<IslandMove>, done: &[Done], now_ms: i64) -> Vec<JobEvent> {
        let mut events = Vec::new();
        if !moves.is_empty() {
            events.push(self.next_event(now_ms, EventKind::IslandsMoved(moves)));
        }
        let progress = self.progress(done);
        events.push(self.next_event(now_ms, EventKind::Progress(progress)));
        events
    }

    /// The job after the epoch `done` reports (the islands' last statistics,
    /// the best mesh's criteria; a front's size and hypervolume).
    fn progress(&self, done: &[Done]) -> Progress {
        let live = self.live();
        let best_criteria = self
            .best()
            .map(|(_, b)| {
                evaluate_all(&b.tri)
                    .iter()
                    .map(|(c, v)| CriterionValue { criterion: c.code().to_string(), value: *v })
                    .collect()
            })
            .unwrap_or_default();
        Progress {
            epoch: self.driver.epoch(),
            generation: self.driver.generation(),
            total_generations: self.spec.termination.generations,
            // A front has no one best cost: 0.
            best_cost: self.driver.best_cost().unwrap_or(0.0),
            best_criteria,
            islands: done
                .iter()
                .enumerate()
                .map(|(i, d)| {
                    let last = d.stats.last().cloned().unwrap_or_default();
                    IslandProgress {
                        island: i as u32,
                        generation: last.generation,
                        best_ever: last.best_ever,
                        best: last.best,
                        mean: last.mean,
                        worst: last.worst,
                        worker: d.worker.clone(),
                    }
                })
                .collect(),
            islands_running: live.islands_running,
            workers: live.workers,
            front_size: self.driver.pareto().and_then(|p| p.driver.history().last()).map_or(0, |f| f.len() as u32),
            hypervolume: self.driver.pareto().and_then(ParetoRun::hypervolume),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lifecycle::{self, DropWhy, Overtime, Phase};
    use trivolve_criteria::Objective;
    use trivolve_evolve::pareto::ParetoIsland;
    use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, StopReason, Termination, Topology};
    use trivolve_geom::{delaunay, generate, PointSet};

    /// A job of `islands` islands running `generations` in epochs of
    /// `interval`, loaded and placed on nothing yet.
    fn job(islands: usize, generations: u64, interval: u64) -> Job {
        let points = PointSet::new(generate::uniform(20, 7)).unwrap().points;
        let spec = RunSpec {
            objective: Objective::parse("mw").unwrap(),
            evolve: EvolveSpec { population: 4, ..EvolveSpec::default() },
            archipelago: ArchipelagoSpec {
                islands,
                migration_interval: interval,
                migrants: 1,
                topology: Topology::Ring,
            },
            termination: Termination::generations(generations),
            seed: 3,
            vertex_order: trivolve_evolve::VertexOrder::Input,
        };
        let driver = EpochDriver::new(spec.archipelago.clone(), spec.termination.clone(), spec.seed);
        let len = driver.next_len();
        Job {
            id: 9,
            wire_id: "job-9".into(),
            owner: String::new(),
            problem: Arc::new(spec.problem(&delaunay(&points))),
            initial: SeedList::default(),
            seeds: Arc::from([]),
            region: OwnedRegion::hull(points),
            driver: Driver::Single(driver),
            islands: (0..islands).map(|_| Slot::default()).collect(),
            inputs: (0..islands)
                .map(|_| EpochInput { epoch: 0, generations: len, immigrants: vec![], pareto_immigrants: vec![] })
                .collect(),
            bests: (0..islands).map(|_| None).collect(),
            spec,
            run_before: Duration::ZERO,
            resumed: Since::Wall(Instant::now()),
            next_seq: 3,
        }
    }

    fn loads(workers: &[WorkerId], job: &Job) -> Loads {
        let mut l = Loads::new(workers.iter().map(|&w| (w, 1.0)));
        for w in job.islands.iter().filter_map(|s| s.worker) {
            l.hold(w);
        }
        l
    }

    fn names(workers: &[WorkerId]) -> BTreeMap<WorkerId, String> {
        workers.iter().map(|&w| (w, format!("w{w}"))).collect()
    }

    /// Sends the current epoch to every placed island (task `100 + i`).
    fn send_all(job: &mut Job, at: Instant) {
        for i in job.ready() {
            job.islands[i].task = Some(Task { id: 100 + i as u64, sent: at, bytes: 0, epochs: 1 });
        }
    }

    /// Island `i` answers the current epoch with the Delaunay mesh at `cost`
    /// (and a checkpoint when `checkpoint`).
    fn answer(job: &mut Job, i: usize, cost: f64, checkpoint: bool) {
        let tri = delaunay(job.region.points());
        let first = job.driver.generation() + 1;
        let stats = (first..first + job.inputs[i].generations)
            .map(|generation| GenerationStats {
                generation,
                best_ever: cost,
                best: cost,
                mean: cost,
                worst: cost,
                ..GenerationStats::default()
            })
            .collect();
        let checkpoint = checkpoint.then(|| Checkpoint {
            index: i as u32,
            generation: first,
            rng_seed: [0; 32],
            rng_stream: 0,
            rng_word_pos: 0,
            population: vec![],
            best: (tri.triangles().to_vec(), cost),
        });
        let held = Some(job.epoch() + 1);
        let slot = &mut job.islands[i];
        slot.task = None;
        slot.held = held;
        slot.done = Some(Done {
            elites: vec![(tri.triangles().to_vec(), cost)],
            costs: vec![cost],
            stats,
            best: Some(Individual { tri, cost }),
            checkpoint,
            worker: format!("w{:?}", slot.worker),
            pareto: None,
        });
    }

    fn kinds(events: &[JobEvent]) -> Vec<(u64, &'static str)> {
        let kind = |k: &Option<EventKind>| match k {
            Some(EventKind::State { .. }) => "state",
            Some(EventKind::Progress(_)) => "progress",
            Some(EventKind::IslandsMoved(_)) => "moved",
            Some(EventKind::WorkerLost { .. }) => "lost",
            Some(EventKind::CoordinatorRestarted { .. }) => "restarted",
            None => "none",
        };
        events.iter().map(|e| (e.sequence, kind(&e.kind))).collect()
    }

    #[test]
    fn an_epoch_end_sends_the_next_epoch_with_the_ring_immigrants_then_commits_and_publishes_progress() {
        let mut j = job(3, 9, 3);
        let mut l = loads(&[1], &j);
        j.place(&mut l);
        send_all(&mut j, Instant::now());
        for (i, cost) in [3.0, 1.0, 2.0].into_iter().enumerate() {
            answer(&mut j, i, cost, false);
        }
        let end = j.finish_epoch(Duration::from_secs(1), loads(&[1], &j), &names(&[1]), 77).unwrap();
        assert!(end.goes_on && !end.done && end.drops.is_empty());
        assert!(matches!(end.outcome, EpochOutcome::Continue { .. }));
        assert_eq!(kinds(&end.events), [(3, "progress")]);
        assert_eq!((end.first_seq, j.next_seq), (3, 4));
        let Some(EventKind::Progress(p)) = &end.events[0].kind else { unreachable!() };
        assert_eq!((p.epoch, p.generation, p.best_cost, p.islands.len()), (1, 3, 1.0, 3));
        assert!(!p.best_criteria.is_empty());
        // Every island's next input: epoch 1, its neighbour's elite in the ring.
        assert!(j.inputs.iter().all(|inp| inp.epoch == 1 && inp.generations == 3 && inp.immigrants.len() == 1));
        let c = &end.commit;
        assert_eq!((c.epoch, c.generation, c.best_cost, c.run_ms), (1, 3, Some(1.0), 1000));
        assert_eq!(c.inputs.iter().map(|(i, e, _)| (*i, *e)).collect::<Vec<_>>(), [(0, 1), (1, 1), (2, 1)]);
        let stored = wire::input_from_bytes(&c.inputs[0].2).unwrap();
        assert_eq!(stored, j.inputs[0], "what is committed is what the next epoch is sent");
        assert_eq!(c.bests.len(), 3, "every island's first best is stored");
        assert!(c.checkpoints.is_empty() && c.finish.is_none());
        assert_eq!(c.events.iter().map(|(s, _)| *s).collect::<Vec<_>>(), [3]);
        // Now every island is ready for epoch 1.
        assert_eq!(j.ready(), [0, 1, 2]);
    }

    #[test]
    fn the_last_epoch_commits_the_best_member_as_the_result_and_ends_the_job() {
        let mut j = job(2, 3, 3);
        let mut l = loads(&[1, 2], &j);
        j.place(&mut l);
        send_all(&mut j, Instant::now());
        answer(&mut j, 0, 2.0, false);
        answer(&mut j, 1, 1.5, false);
        let end = j.finish_epoch(Duration::ZERO, loads(&[1, 2], &j), &names(&[1, 2]), 0).unwrap();
        assert!(end.done && !end.goes_on);
        assert_eq!(end.outcome, EpochOutcome::Stop(StopReason::Generations));
        assert_eq!(kinds(&end.events), [(3, "progress"), (4, "state")]);
        assert!(end.events[1].is_terminal() && !end.events[0].is_terminal());
        let f = end.commit.finish.as_ref().unwrap();
        assert_eq!(
            (f.state, f.stop_reason),
            (JobState::Succeeded, wire::stop_to_wire(Some(Stop::Run(StopReason::Generations))))
        );
        let r = f.result.as_ref().unwrap();
        assert_eq!((r.island, r.cost), (1, 1.5), "the lowest cost, island 1");
        assert!(end.commit.inputs.is_empty(), "no next epoch");
    }

    #[test]
    fn a_jobs_time_limit_read_at_the_boundary_ends_it_with_the_best_so_far() {
        let mut j = job(1, 30, 3);
        j.spec.termination.time_limit = Some(Duration::from_secs(5));
        j.driver =
            Driver::Single(EpochDriver::new(j.spec.archipelago.clone(), j.spec.termination.clone(), j.spec.seed));
        let mut l = loads(&[1], &j);
        j.place(&mut l);
        send_all(&mut j, Instant::now());
        answer(&mut j, 0, 4.0, false);
        let end = j.finish_epoch(Duration::from_secs(6), loads(&[1], &j), &names(&[1]), 0).unwrap();
        assert_eq!(end.outcome, EpochOutcome::Stop(StopReason::TimeLimit));
        assert!(end.done);
        let Some(EventKind::State { state, stop, .. }) = &end.events[1].kind else { panic!("{:?}", end.events) };
        assert_eq!((*state, *stop), (JobState::Succeeded, Some(Stop::Run(StopReason::TimeLimit))));
        // Mid-epoch, the tick decides instead (crate::lifecycle): past the limit, the best so far is the result.
        let past = lifecycle::overtime(Duration::from_secs(6), None, j.spec.termination.time_limit);
        assert_eq!(past, Some(Overtime::Job(Duration::from_secs(5))));
        let end = lifecycle::on_overtime(Overtime::Job(Duration::from_secs(5)), j.best().is_some());
        assert_eq!((end.state, end.with_result, end.drop), (JobState::Succeeded, true, Some(DropWhy::TimeLimit)));
    }

    #[test]
    fn a_worker_lost_mid_epoch_leaves_its_islands_to_the_others_and_counts_an_attempt() {
        let mut j = job(3, 9, 3);
        let mut l = loads(&[1, 2], &j);
        j.place(&mut l);
        let on: Vec<Option<WorkerId>> = j.islands.iter().map(|s| s.worker).collect();
        assert_eq!(on, [Some(1), Some(2), Some(1)]);
        send_all(&mut j, Instant::now());
        answer(&mut j, 1, 1.0, false);
        // Worker 1 goes with islands 0 and 2 mid-epoch; island 1 has answered.
        let lost = j.lose_worker(1, 3).unwrap();
        assert_eq!(lost, Lost { islands: vec![0, 2], failure: None });
        assert!(j.islands[0].task.is_none() && j.islands[0].worker.is_none() && j.islands[0].held.is_none());
        assert_eq!((j.islands[0].attempts, j.islands[1].attempts), (1, 0));
        assert_eq!(j.in_flight(), Vec::<u64>::new(), "no task of the lost worker is awaited");
        assert_eq!(j.lose_worker(1, 3), None, "it held nothing more");
        // The others take them, from their checkpoints (nothing held), and only they are sent the epoch.
        let mut l = loads(&[2], &j);
        j.place(&mut l);
        assert!(j.islands.iter().all(|s| s.worker == Some(2)));
        assert_eq!(j.ready(), [0, 2], "island 1's answer still counts");
        // Losing them again past max_attempts fails the job, naming the island.
        send_all(&mut j, Instant::now());
        let lost = j.lose_worker(2, 1).unwrap();
        assert_eq!(lost.islands, [0, 1, 2]);
        assert_eq!(lost.failure.as_deref(), Some("island 0 lost its worker 2 times in epoch 0"));
    }

    #[test]
    fn a_joining_worker_gets_islands_at_the_boundary_after_their_checkpoint() {
        let mut j = job(4, 30, 3);
        let mut l = loads(&[1], &j);
        j.place(&mut l);
        // Worker 2 joins mid-epoch: nothing is left to place, nothing moves yet.
        let mut l = loads(&[1, 2], &j);
        j.place(&mut l);
        assert!(j.islands.iter().all(|s| s.worker == Some(1)));
        // Epoch 0 without checkpoints: moving would mean replaying, so the
        // islands ask for a checkpoint instead (each, as none has moved yet).
        send_all(&mut j, Instant::now());
        for i in 0..4 {
            answer(&mut j, i, 1.0 + i as f64, false);
        }
        let end = j.finish_epoch(Duration::ZERO, loads(&[1, 2], &j), &names(&[1, 2]), 0).unwrap();
        assert!(end.drops.is_empty());
        assert_eq!(kinds(&end.events), [(3, "progress")]);
        assert!(j.islands.iter().all(|s| s.want_checkpoint));
        // Epoch 1 brings the checkpoints: two islands move (2 + 2), worker 1 drops just those.
        send_all(&mut j, Instant::now());
        for i in 0..4 {
            answer(&mut j, i, 1.0 + i as f64, true);
        }
        let end = j.finish_epoch(Duration::ZERO, loads(&[1, 2], &j), &names(&[1, 2]), 0).unwrap();
        assert_eq!(kinds(&end.events), [(4, "moved"), (5, "progress")], "the move before the progress");
        let Some(EventKind::IslandsMoved(moves)) = &end.events[0].kind else { unreachable!() };
        assert_eq!(
            moves.iter().map(|m| (m.island, m.from_worker.as_str(), m.to_worker.as_str())).collect::<Vec<_>>(),
            [(0, "w1", "w2"), (1, "w1", "w2")]
        );
        let drops: Vec<(WorkerId, Vec<u32>, DropReason)> =
            end.drops.iter().map(|(w, d)| (*w, d.islands.clone(), d.reason)).collect();
        assert_eq!(drops, [(1, vec![0], DropReason::Moved), (1, vec![1], DropReason::Moved)]);
        assert_eq!(
            end.commit.checkpoints.iter().map(|c| (c.0, c.1)).collect::<Vec<_>>(),
            [(0, 2), (1, 2), (2, 2), (3, 2)]
        );
        let on: Vec<Option<WorkerId>> = j.islands.iter().map(|s| s.worker).collect();
        assert_eq!(on, [Some(2), Some(2), Some(1), Some(1)]);
        assert!(j.islands[..2].iter().all(|s| s.held.is_none() && !s.want_checkpoint), "restarted from the checkpoint");
        assert!(j.islands[2..].iter().all(|s| s.held == Some(2)), "the others stay in their worker's memory");
        let Some(EventKind::Progress(p)) = &end.events[1].kind else { unreachable!() };
        assert_eq!((p.islands_running, p.workers), (4, 2), "counted after the moves");
    }

    #[test]
    fn an_island_that_leaves_a_worker_empty_drops_the_whole_job_there() {
        let mut j = job(1, 30, 3);
        let mut l = loads(&[1], &j);
        j.place(&mut l);
        // A four-thread worker joins: the island moves (at epoch 0 it has
        // nothing to replay), and worker 1 forgets the job.
        let mut l = Loads::new([(1, 1.0), (2, 4.0)]);
        l.hold(1);
        let moved = j.rebalance(&mut l, &names(&[1, 2]));
        assert_eq!(moved.moves, [IslandMove { island: 0, from_worker: "w1".into(), to_worker: "w2".into() }]);
        assert_eq!(moved.drops, [(1, DropJob { job_id: "job-9".into(), islands: vec![], reason: DropReason::Moved })]);
        assert_eq!(j.islands[0].worker, Some(2));
    }

    #[test]
    fn a_cancel_during_an_epoch_ends_the_job_and_leaves_its_tasks_to_be_dropped() {
        let mut j = job(2, 30, 3);
        let mut l = loads(&[1, 2], &j);
        j.place(&mut l);
        send_all(&mut j, Instant::now());
        answer(&mut j, 0, 1.0, false);
        let end = lifecycle::on_cancel(Phase::Running).unwrap().unwrap();
        assert_eq!(
            (end.state, end.with_result, end.drop, end.admit),
            (JobState::Cancelled, false, Some(DropWhy::Cancelled), true)
        );
        assert_eq!(j.in_flight(), [101], "island 1's epoch is still running: its worker drops it with the job");
    }

    #[test]
    fn an_outstanding_task_is_timed_from_when_it_was_sent() {
        let mut j = job(2, 30, 3);
        let mut l = loads(&[1, 2], &j);
        j.place(&mut l);
        let t0 = Instant::now();
        send_all(&mut j, t0);
        let deadline = Duration::from_secs(10);
        let at = |j: &Job, secs| j.outstanding(t0 + Duration::from_secs(secs)).collect::<Vec<_>>();
        let threads: BTreeMap<WorkerId, u32> = [(1, 1), (2, 1)].into();
        assert!(lifecycle::late_workers(&at(&j, 10), &threads, deadline).is_empty());
        assert_eq!(lifecycle::late_workers(&at(&j, 11), &threads, deadline), BTreeSet::from([1, 2]));
        answer(&mut j, 0, 1.0, false);
        let late = lifecycle::late_workers(&at(&j, 11), &threads, deadline);
        assert_eq!(late, BTreeSet::from([2]), "only the unanswered");
    }

    /// [`job`] made a Pareto job of (mw, mamis), with its islands' real
    /// fresh members (population 4), and every island placed on worker 1.
    fn pareto_job(islands: usize, generations: u64, interval: u64) -> (Job, Vec<ParetoIsland>) {
        use trivolve_criteria::{Criterion, Term};
        let mut j = job(islands, generations, interval);
        let spec = ParetoSpec {
            evolve: j.spec.evolve.clone(),
            archipelago: j.spec.archipelago.clone(),
            generations,
            seed: j.spec.seed,
            selection: Default::default(),
        };
        let reference = delaunay(j.region.points());
        let terms = vec![Term::new(Criterion::Mw), Term::new(Criterion::Mamis)];
        let criteria = Arc::new(Criteria::new(terms, &reference).unwrap());
        let stop = trivolve_evolve::StopFlag::new();
        let isles = (0..islands)
            .map(|i| {
                let (c, e) = (criteria.clone(), spec.evolve.clone());
                ParetoIsland::new(&j.region, c, e, spec.seed, i as u32, vec![], &stop)
            })
            .collect();
        j.driver = Driver::Pareto(Box::new(ParetoRun {
            driver: ParetoEpochDriver::new(&spec, &[]),
            references: vec![ParetoMember::new(reference, &criteria).values],
            spec,
            criteria,
            populations: vec![Vec::new(); islands],
        }));
        let mut l = loads(&[1], &j);
        j.place(&mut l);
        (j, isles)
    }

    /// Every island runs the current epoch for real and answers it, as
    /// `engine::check_pareto_epoch` passes a checked answer on.
    fn answer_pareto(j: &mut Job, isles: &mut [ParetoIsland]) -> Vec<ParetoEpoch> {
        let stop = trivolve_evolve::StopFlag::new();
        let mut epochs = Vec::new();
        for (i, isle) in isles.iter_mut().enumerate() {
            let input = &j.inputs[i];
            let Driver::Pareto(run) = &j.driver else { unreachable!() };
            let immigrants: Vec<ParetoMember> = input
                .pareto_immigrants
                .iter()
                .map(|t| {
                    ParetoMember::new(
                        Triangulation::from_triangles(j.region.points().clone(), t.clone()).unwrap(),
                        &run.criteria,
                    )
                })
                .collect();
            let e = isle.run_epoch(&immigrants, input.generations, j.spec.archipelago.migrants, &stop);
            epochs.push(e.clone());
            let slot = &mut j.islands[i];
            slot.done = Some(Done {
                elites: vec![],
                costs: vec![],
                stats: vec![],
                best: None,
                checkpoint: None,
                worker: "w1".into(),
                pareto: Some(ParetoDone {
                    epoch: e,
                    population: isle.population().to_vec(),
                    checkpoint: isle.checkpoint(),
                }),
            });
        }
        epochs
    }

    #[test]
    fn a_pareto_epoch_end_forwards_emigrants_along_the_ring_keeps_every_checkpoint_and_ends_with_the_front() {
        let (mut j, mut isles) = pareto_job(3, 5, 3);
        assert!(!j.has_result(), "no front before the first epoch");
        let epochs = answer_pareto(&mut j, &mut isles);
        let end = j.finish_epoch(Duration::ZERO, loads(&[1], &j), &names(&[1]), 0).unwrap();
        assert!(end.goes_on && !end.done && end.commit.finish.is_none());
        assert!(matches!(end.commit.driver, StoredDriver::Pareto(_)) && end.commit.best_cost.is_none());
        assert_eq!(end.commit.checkpoints.iter().map(|c| (c.0, c.1)).collect::<Vec<_>>(), [(0, 1), (1, 1), (2, 1)]);
        assert!(j.has_result(), "every island's population is kept");
        // Each island receives its ring source's emigrants, as `immigrants_of` says.
        assert_eq!(j.inputs.iter().map(|i| (i.epoch, i.generations)).collect::<Vec<_>>(), [(1, 2); 3]);
        let expected = immigrants_of(
            &ParetoEpochOutcome::Continue {
                immigrants: (0..3).map(|t| trivolve_evolve::migration::sources(Topology::Ring, 3, t, 0, 3)).collect(),
            },
            &epochs.iter().collect::<Vec<_>>(),
        );
        for (input, members) in j.inputs.iter().zip(&expected) {
            let tris: Vec<Vec<[u32; 3]>> = members.iter().map(|m| m.tri.triangles().to_vec()).collect();
            assert!(!tris.is_empty());
            assert_eq!(input.pareto_immigrants, tris);
        }
        let Some(EventKind::Progress(p)) = &end.events[0].kind else { panic!("{:?}", end.events) };
        assert_eq!((p.generation, p.best_cost), (3, 0.0));
        assert!(p.front_size > 0 && p.hypervolume.is_some_and(|h| h > 0.0));
        assert!(j.islands.iter().all(|s| matches!(s.checkpoint, Some(Saved::Pareto(_))) && s.checkpoint_epoch == 1));
        // The last epoch (2 generations) ends the job with the front of every population.
        answer_pareto(&mut j, &mut isles);
        let end = j.finish_epoch(Duration::ZERO, loads(&[1], &j), &names(&[1]), 0).unwrap();
        assert!(end.done && !end.goes_on);
        let f = end.commit.finish.as_ref().unwrap();
        assert_eq!(f.state, JobState::Succeeded);
        let front = final_front(isles.iter().flat_map(|i| i.population()));
        let (criteria, stored) = wire::front_from_bytes(f.front.as_ref().unwrap()).unwrap();
        assert_eq!(criteria, ["mw", "mamis"]);
        assert_eq!(stored.len(), front.len());
        for (s, m) in stored.iter().zip(&front) {
            assert_eq!(s.values, m.raw);
            assert_eq!(
                s.mesh.as_ref().unwrap().triangles,
                m.tri.triangles().iter().flatten().copied().collect::<Vec<_>>()
            );
        }
        assert!(matches!(end.events.last().unwrap().kind, Some(EventKind::State { state: JobState::Succeeded, .. })));
    }
}
