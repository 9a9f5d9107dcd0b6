//! Conversions between the cluster's own types (`crate::job`, `crate::task`)
//! and their protobuf forms: the gRPC edge, used by the service handlers,
//! the worker session and the client, and by nothing that decides; and the
//! job store's blobs, which are `trivolve.v1` messages (envelope version 1,
//! see `crate::store::envelope`): the engine hands the store bytes made
//! here, so what is written never depends on the engine's own types.
//!
//! What a coordinator sends is checked here: a reply the client cannot use
//! is a [`FieldError`] naming the field (`job.state`, `result.mesh.triangles`).

use prost::Message;
use trivolve_evolve::pareto::ParetoCheckpoint;
use trivolve_evolve::{Checkpoint, GenerationStats, Individual, OwnedRegion};
use trivolve_geom::{DuplicatePolicy, Point, Triangulation};
use trivolve_proto::v1::{coordinator_message, drop_job, job_event, run_epoch, task_failed, worker_message};
use trivolve_proto::{v1, FieldError, MeshForm};

use crate::job::{
    CriterionValue, EventKind, Front, FrontMember, IslandMove, IslandProgress, JobEvent, JobPage, JobResult, JobSpec,
    JobState, JobView, NewJob, ParetoCriteria, Progress, Stop, WorkerView,
};
use crate::task::{DropReason, EpochInput, EpochReport, FromWorker, Refusal, Start, ToWorker};

/// A worker's stream, as the engine writes it (the session sends what arrives).
pub(crate) type WorkerTx = tokio::sync::mpsc::UnboundedSender<Result<v1::CoordinatorMessage, tonic::Status>>;

impl From<JobState> for v1::JobState {
    fn from(s: JobState) -> v1::JobState {
        // The codes are the wire's values (a test in `crate::job` holds them equal).
        v1::JobState::try_from(s.code()).unwrap_or(v1::JobState::Unspecified)
    }
}

/// A state as sent (`v1::JobState` as i32); `None` for UNSPECIFIED or a
/// value this build does not know.
pub(crate) fn state_from_wire(v: i32) -> Option<JobState> {
    JobState::from_code(v)
}

/// A state field as sent, which must be one this build knows.
fn known_state(field: &str, v: i32) -> Result<JobState, FieldError> {
    state_from_wire(v).ok_or_else(|| FieldError::new(field, format!("unknown job state {v}")))
}

/// A stop reason as sent; `None` for UNSPECIFIED (not stopped) and for a
/// reason this build does not know (a newer coordinator's), which is shown
/// as no reason rather than refused.
pub(crate) fn stop_from_wire(v: i32) -> Option<Stop> {
    if v == v1::StopReason::WallTimeLimit as i32 {
        return Some(Stop::WallTimeLimit);
    }
    trivolve_proto::stop_reason_from_proto(v).map(Stop::Run)
}

/// A stop reason as sent (`None`: UNSPECIFIED).
pub(crate) fn stop_to_wire(stop: Option<Stop>) -> i32 {
    match stop {
        None => v1::StopReason::Unspecified as i32,
        Some(Stop::WallTimeLimit) => v1::StopReason::WallTimeLimit as i32,
        Some(Stop::Run(r)) => trivolve_proto::stop_reason_to_proto(r) as i32,
    }
}

/// A job's spec in its canonical wire form (every field explicit).
pub(crate) fn spec_to_wire(spec: &JobSpec) -> v1::JobSpec {
    let mut wire = trivolve_proto::job_spec_from_run_and_initial(&spec.run, &spec.initial);
    wire.pareto = spec.pareto.as_ref().map(|p| trivolve_proto::pareto_to_proto(&p.terms, p.selection));
    wire
}

/// A job's spec as sent or stored, its Pareto part included (errors name
/// the field under the spec: `pareto.criteria[1]`).
pub(crate) fn spec_from_wire(wire: &v1::JobSpec) -> Result<JobSpec, FieldError> {
    let (run, initial) = trivolve_proto::run_and_initial_from_job_spec(wire)?;
    let pareto = wire
        .pareto
        .as_ref()
        .map(|p| trivolve_proto::pareto_from_proto(p).map_err(|e| e.under("pareto")))
        .transpose()?
        .map(|(terms, selection)| ParetoCriteria { terms, selection });
    Ok(JobSpec { run, initial, pareto })
}

/// The request that submits `job`.
pub(crate) fn new_job_to_wire(job: &NewJob<'_>) -> v1::SubmitJobRequest {
    v1::SubmitJobRequest {
        points: Some(trivolve_proto::points_to_proto(job.points.points())),
        spec: Some(spec_to_wire(job.spec)),
        merge_duplicates: job.merge_duplicates,
        name: job.name.to_string(),
        geometry: trivolve_proto::geometry_of(job.points, job.domain),
    }
}

/// A job as a `GetJob` or `CancelJob` reply holds it.
pub(crate) fn job_from_wire(j: v1::Job) -> Result<JobView, FieldError> {
    job_at(j, "job")
}

/// A job, its errors naming fields under `at`.
fn job_at(j: v1::Job, at: &str) -> Result<JobView, FieldError> {
    let spec = j.spec.as_ref().map(|s| spec_from_wire(s).map_err(|e| e.under(&format!("{at}.spec")))).transpose()?;
    Ok(JobView {
        state: known_state(&format!("{at}.state"), j.state)?,
        stop: stop_from_wire(j.stop_reason),
        spec,
        id: j.job_id,
        name: j.name,
        points: j.points,
        epoch: j.epoch,
        generation: j.generation,
        total_generations: j.total_generations,
        best_cost: j.best_cost,
        islands_running: j.islands_running,
        workers: j.workers,
        error: j.error,
        created_unix_ms: j.created_unix_ms,
        started_unix_ms: j.started_unix_ms,
        finished_unix_ms: j.finished_unix_ms,
        owner: j.owner,
        has_geometry: j.has_geometry,
    })
}

/// A `ListJobs` reply.
pub(crate) fn page_from_wire(p: v1::ListJobsResponse) -> Result<JobPage, FieldError> {
    let jobs =
        p.jobs.into_iter().enumerate().map(|(k, j)| job_at(j, &format!("jobs[{k}]"))).collect::<Result<_, _>>()?;
    Ok(JobPage { jobs, next_page_token: p.next_page_token })
}

fn criteria_from_wire(c: Vec<v1::CriterionValue>) -> Vec<CriterionValue> {
    c.into_iter().map(|c| CriterionValue { criterion: c.criterion, value: c.value }).collect()
}

/// One event of a `WatchJob` stream.
pub(crate) fn event_from_wire(e: v1::JobEvent) -> Result<JobEvent, FieldError> {
    use v1::job_event::Event;
    let kind = match e.event {
        None => None,
        Some(Event::State(s)) => Some(EventKind::State {
            state: known_state("event.state.state", s.state)?,
            stop: stop_from_wire(s.stop_reason),
            error: s.error,
        }),
        Some(Event::Progress(p)) => Some(EventKind::Progress(Progress {
            epoch: p.epoch,
            generation: p.generation,
            total_generations: p.total_generations,
            best_cost: p.best_cost,
            best_criteria: criteria_from_wire(p.best_criteria),
            islands: p
                .islands
                .into_iter()
                .map(|i| IslandProgress {
                    island: i.island,
                    generation: i.generation,
                    best_ever: i.best_ever,
                    best: i.best,
                    mean: i.mean,
                    worst: i.worst,
                    worker: i.worker,
                })
                .collect(),
            islands_running: p.islands_running,
            workers: p.workers,
            front_size: p.front_size,
            hypervolume: p.hypervolume,
        })),
        Some(Event::WorkerLost(l)) => {
            Some(EventKind::WorkerLost { worker: l.worker, islands: l.islands, reason: l.reason })
        }
        Some(Event::IslandsMoved(m)) => Some(EventKind::IslandsMoved(
            m.moves
                .into_iter()
                .map(|m| IslandMove { island: m.island, from_worker: m.from_worker, to_worker: m.to_worker })
                .collect(),
        )),
        Some(Event::CoordinatorRestarted(r)) => {
            Some(EventKind::CoordinatorRestarted { resumed_epoch: r.resumed_epoch })
        }
    };
    Ok(JobEvent { job_id: e.job_id, sequence: e.sequence, unix_ms: e.unix_ms, kind })
}

/// A `GetResult` reply: its mesh (or its front's meshes) rebuilt on its
/// points and geometry (a domain, heights, check points) and validated.
pub(crate) fn result_from_wire(r: v1::JobResult) -> Result<JobResult, FieldError> {
    let points = r.points.as_ref().ok_or_else(|| FieldError::new("result.points", "missing"))?;
    let region = trivolve_proto::region_from_proto(points, r.geometry.as_ref(), DuplicatePolicy::Refuse)
        .map_err(|e| e.under("result"))?;
    let front = front_from_wire(&region, &r)?;
    let mesh = match (&front, r.mesh.as_ref()) {
        (Some(f), _) => f.members[0].mesh.clone(),
        (None, Some(mesh)) => trivolve_proto::mesh_from_proto(&region, mesh).map_err(|e| e.under("result.mesh"))?,
        (None, None) => return Err(FieldError::new("result.mesh", "missing")),
    };
    Ok(JobResult {
        front,
        state: known_state("result.state", r.state)?,
        stop: stop_from_wire(r.stop_reason),
        mesh,
        region,
        criteria: criteria_from_wire(r.criteria),
        islands: r
            .islands
            .iter()
            .map(|i| i.generations.iter().map(trivolve_proto::stats_from_proto).collect())
            .collect(),
        job_id: r.job_id,
        complete: r.complete,
        epoch: r.epoch,
        generation: r.generation,
        cost: r.cost,
        island: r.island,
        objective: r.objective,
        seed: r.seed,
    })
}

/// A worker of a `ListWorkers` reply.
pub(crate) fn worker_from_wire(w: v1::WorkerInfo) -> WorkerView {
    WorkerView {
        name: w.name,
        threads: w.threads,
        islands_held: w.islands_held,
        islands: w.islands.into_iter().map(|i| (i.job_id, i.island)).collect(),
        epochs_done: w.epochs_done,
        last_heartbeat_unix_ms: w.last_heartbeat_unix_ms,
        attached_unix_ms: w.attached_unix_ms,
    }
}

/// One event as `WatchJob` sends it and the store keeps it.
pub(crate) fn event_to_wire(e: &JobEvent) -> v1::JobEvent {
    use job_event::Event;
    let criteria = |c: &[CriterionValue]| {
        c.iter().map(|c| v1::CriterionValue { criterion: c.criterion.clone(), value: c.value }).collect()
    };
    let event = e.kind.as_ref().map(|k| match k {
        EventKind::State { state, stop, error } => Event::State(v1::StateChange {
            state: v1::JobState::from(*state) as i32,
            stop_reason: stop_to_wire(*stop),
            error: error.clone(),
        }),
        EventKind::Progress(p) => Event::Progress(v1::Progress {
            epoch: p.epoch,
            generation: p.generation,
            total_generations: p.total_generations,
            best_cost: p.best_cost,
            best_criteria: criteria(&p.best_criteria),
            islands: p
                .islands
                .iter()
                .map(|i| v1::IslandProgress {
                    island: i.island,
                    generation: i.generation,
                    best_ever: i.best_ever,
                    best: i.best,
                    mean: i.mean,
                    worst: i.worst,
                    worker: i.worker.clone(),
                })
                .collect(),
            islands_running: p.islands_running,
            workers: p.workers,
            front_size: p.front_size,
            hypervolume: p.hypervolume,
        }),
        EventKind::WorkerLost { worker, islands, reason } => Event::WorkerLost(v1::WorkerLost {
            worker: worker.clone(),
            islands: islands.clone(),
            reason: reason.clone(),
        }),
        EventKind::IslandsMoved(moves) => Event::IslandsMoved(v1::IslandsMoved {
            moves: moves
                .iter()
                .map(|m| v1::IslandMove {
                    island: m.island,
                    from_worker: m.from_worker.clone(),
                    to_worker: m.to_worker.clone(),
                })
                .collect(),
        }),
        EventKind::CoordinatorRestarted { resumed_epoch } => {
            Event::CoordinatorRestarted(v1::CoordinatorRestarted { resumed_epoch: *resumed_epoch })
        }
    });
    v1::JobEvent { job_id: e.job_id.clone(), sequence: e.sequence, unix_ms: e.unix_ms, event }
}

/// A Pareto job's front as `GetResult` sends it (`None`: no
/// `front_criteria`, a single-objective result): every member a valid mesh
/// of the job's region (a domain's keeps every segment) with one finite
/// value per criterion, at least one member.
fn front_from_wire(region: &OwnedRegion, r: &v1::JobResult) -> Result<Option<Front>, FieldError> {
    if r.front_criteria.is_empty() {
        return Ok(None);
    }
    if r.front.is_empty() {
        return Err(FieldError::new("result.front", "a Pareto result without members"));
    }
    let m = r.front_criteria.len();
    let members = r
        .front
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let at = format!("result.front[{k}]");
            let mesh = f.mesh.as_ref().ok_or_else(|| FieldError::new(format!("{at}.mesh"), "missing"))?;
            let mesh = trivolve_proto::mesh_from_proto(region, mesh).map_err(|e| e.under(&format!("{at}.mesh")))?;
            if f.values.len() != m || f.values.iter().any(|v| !v.is_finite()) {
                return Err(FieldError::new(
                    format!("{at}.values"),
                    format!("{} values, expected {m} finite ones (one per criterion)", f.values.len()),
                ));
            }
            Ok(FrontMember { mesh, values: f.values.clone() })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Some(Front { criteria: r.front_criteria.clone(), members }))
}

/// A front as `GetResult` sends it.
pub(crate) fn front_to_wire(front: &Front) -> Vec<v1::FrontMember> {
    front
        .members
        .iter()
        .map(|m| v1::FrontMember { mesh: Some(trivolve_proto::mesh_to_proto(&m.mesh)), values: m.values.clone() })
        .collect()
}

// ---- the worker stream ----

fn input_to_wire(i: &EpochInput) -> v1::EpochInput {
    let immigrants = i.immigrants.iter().map(|(t, cost)| (t.as_slice(), *cost));
    v1::EpochInput {
        epoch: i.epoch,
        generations: i.generations,
        immigrants: trivolve_proto::members_to_proto(immigrants, None, MeshForm::Edits).0,
        pareto_immigrants: trivolve_proto::meshes_to_proto(
            i.pareto_immigrants.iter().map(Vec::as_slice),
            MeshForm::Edits,
        ),
    }
}

fn input_from_wire(i: &v1::EpochInput) -> Result<EpochInput, FieldError> {
    let (immigrants, _) = trivolve_proto::raw_members_from_proto("immigrants", &i.immigrants, None)?;
    let pareto_immigrants = trivolve_proto::meshes_from_proto("pareto_immigrants", &i.pareto_immigrants)?;
    Ok(EpochInput { epoch: i.epoch, generations: i.generations, immigrants, pareto_immigrants })
}

/// A message for a worker's stream, and its encoded size.
pub(crate) fn to_worker_wire(msg: &ToWorker) -> (v1::CoordinatorMessage, usize) {
    use coordinator_message::Msg;
    let msg = match msg {
        ToWorker::Load(l) => Msg::LoadJob(v1::LoadJob {
            job_id: l.job_id.clone(),
            points: Some(trivolve_proto::points_to_proto(l.region.points().points())),
            spec: Some(spec_to_wire(&l.spec)),
            geometry: trivolve_proto::geometry_to_proto(&l.region),
            initial: l.initial.iter().map(trivolve_proto::mesh_to_proto).collect(),
        }),
        ToWorker::Run(r) => Msg::RunEpoch(v1::RunEpoch {
            job_id: r.job_id.clone(),
            island: r.island,
            task: r.task,
            start: r.start.as_ref().map(|s| match s {
                Start::Fresh => run_epoch::Start::Fresh(true),
                Start::Checkpoint(cp) => {
                    run_epoch::Start::Checkpoint(trivolve_proto::checkpoint_to_proto(cp, MeshForm::Edits))
                }
                Start::ParetoCheckpoint(cp) => {
                    run_epoch::Start::ParetoCheckpoint(trivolve_proto::pareto_checkpoint_to_proto(cp, MeshForm::Edits))
                }
            }),
            replay: r.replay.iter().map(input_to_wire).collect(),
            current: Some(input_to_wire(&r.current)),
            emigrants: r.emigrants,
            checkpoint_after: r.checkpoint_after,
            want_best: r.want_best,
        }),
        ToWorker::Drop(d) => Msg::DropJob(v1::DropJob {
            job_id: d.job_id.clone(),
            islands: d.islands.clone(),
            reason: match d.reason {
                DropReason::Finished => drop_job::Reason::Finished,
                DropReason::Cancelled => drop_job::Reason::Cancelled,
                DropReason::Failed => drop_job::Reason::Failed,
                DropReason::TimeLimit => drop_job::Reason::TimeLimit,
                DropReason::Moved => drop_job::Reason::Moved,
            } as i32,
        }),
    };
    let msg = v1::CoordinatorMessage { msg: Some(msg) };
    let len = msg.encoded_len();
    (msg, len)
}

/// What a worker's message says, read as far as it can be without the job's
/// points (the engine checks the meshes, and everything else, itself).
pub(crate) fn from_worker_wire(msg: worker_message::Msg) -> FromWorker {
    use worker_message::Msg;
    match msg {
        Msg::EpochDone(d) => {
            let bytes = d.encoded_len() as u64;
            let checkpoint_bytes = d.checkpoint.as_ref().map_or(0, |c| c.encoded_len() as u64)
                + d.pareto_checkpoint.as_ref().map_or(0, |c| c.encoded_len() as u64);
            let report = report_from_wire(&d).map(Box::new);
            FromWorker::EpochDone { job_id: d.job_id, island: d.island, task: d.task, report, bytes, checkpoint_bytes }
        }
        Msg::TaskFailed(f) => FromWorker::TaskFailed {
            kind: match task_failed::Kind::try_from(f.kind) {
                Ok(task_failed::Kind::MissingState) => Refusal::MissingState,
                _ => Refusal::JobError,
            },
            job_id: f.job_id,
            island: f.island,
            task: f.task,
            reason: f.reason,
        },
        Msg::Heartbeat(_) | Msg::Hello(_) => FromWorker::Alive,
    }
}

fn report_from_wire(d: &v1::EpochDone) -> Result<EpochReport, FieldError> {
    let (elites, best) =
        trivolve_proto::raw_members_from_proto("elites", &d.elites, d.best.as_ref().map(|b| ("best", b)))?;
    let checkpoint = d
        .checkpoint
        .as_ref()
        .map(|c| trivolve_proto::checkpoint_from_proto(c).map_err(|e| e.under("checkpoint")))
        .transpose()?;
    let pareto_checkpoint = d
        .pareto_checkpoint
        .as_ref()
        .map(|c| trivolve_proto::pareto_checkpoint_from_proto(c).map_err(|e| e.under("pareto_checkpoint")))
        .transpose()?;
    // Each generation's values are read at the first's length; the engine
    // checks that it is the job's number of criteria.
    let criteria = d.pareto_generations.iter().find_map(|g| g.front.first()).map_or(0, |v| v.values.len());
    let pareto_generations = d
        .pareto_generations
        .iter()
        .enumerate()
        .map(|(k, g)| {
            trivolve_proto::pareto_generation_from_proto(g, criteria)
                .map_err(|e| e.under(&format!("pareto_generations[{k}]")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(EpochReport {
        epoch: d.epoch,
        elites,
        stats: d.stats.iter().map(trivolve_proto::stats_from_proto).collect(),
        best,
        checkpoint,
        elapsed_us: d.elapsed_us,
        pareto_emigrants: trivolve_proto::meshes_from_proto("pareto_emigrants", &d.pareto_emigrants)?,
        pareto_generations,
        pareto_checkpoint,
    })
}

// ---- the job store's blobs ----

/// Why a stored blob is unusable.
#[derive(Debug, thiserror::Error)]
pub(crate) enum BlobError {
    #[error(transparent)]
    Decode(#[from] prost::DecodeError),
    #[error(transparent)]
    Invalid(#[from] FieldError),
}

/// A job's spec as stored (its canonical wire form).
pub(crate) fn spec_bytes(spec: &JobSpec) -> Vec<u8> {
    spec_to_wire(spec).encode_to_vec()
}

pub(crate) fn spec_from_bytes(bytes: &[u8]) -> Result<JobSpec, BlobError> {
    Ok(spec_from_wire(&v1::JobSpec::decode(bytes)?)?)
}

pub(crate) fn mesh_bytes(t: &Triangulation) -> Vec<u8> {
    trivolve_proto::mesh_to_proto(t).encode_to_vec()
}

/// A stored mesh of `region`, rebuilt and validated.
pub(crate) fn mesh_from_bytes(region: &OwnedRegion, bytes: &[u8]) -> Result<Triangulation, BlobError> {
    Ok(trivolve_proto::mesh_from_proto(region, &v1::Mesh::decode(bytes)?)?)
}

/// A job's stored geometry (`JobGeometry`), `None` for bare points.
pub(crate) fn geometry_bytes(region: &OwnedRegion) -> Option<Vec<u8>> {
    trivolve_proto::geometry_to_proto(region).map(|g| g.encode_to_vec())
}

/// A job's region from its stored distinct points and geometry, rebuilt and
/// checked as at submission.
pub(crate) fn region_from_stored(points: &[Point], geometry: Option<&[u8]>) -> Result<OwnedRegion, BlobError> {
    let geometry = geometry.map(v1::JobGeometry::decode).transpose()?;
    let points = trivolve_proto::points_to_proto(points);
    Ok(trivolve_proto::region_from_proto(&points, geometry.as_ref(), DuplicatePolicy::Refuse)?)
}

pub(crate) fn member_bytes(m: &Individual) -> Vec<u8> {
    trivolve_proto::member_to_proto(m).encode_to_vec()
}

/// A stored member of `region`, its mesh rebuilt and validated, its cost as stored.
pub(crate) fn member_from_bytes(region: &OwnedRegion, bytes: &[u8]) -> Result<Individual, BlobError> {
    Ok(trivolve_proto::member_from_proto(region, &v1::Member::decode(bytes)?)?)
}

pub(crate) fn checkpoint_bytes(c: &Checkpoint) -> Vec<u8> {
    trivolve_proto::checkpoint_to_proto(c, MeshForm::Whole).encode_to_vec()
}

pub(crate) fn checkpoint_from_bytes(bytes: &[u8]) -> Result<Checkpoint, BlobError> {
    Ok(trivolve_proto::checkpoint_from_proto(&v1::IslandCheckpoint::decode(bytes)?)?)
}

pub(crate) fn pareto_checkpoint_bytes(c: &ParetoCheckpoint) -> Vec<u8> {
    trivolve_proto::pareto_checkpoint_to_proto(c, MeshForm::Whole).encode_to_vec()
}

pub(crate) fn pareto_checkpoint_from_bytes(bytes: &[u8]) -> Result<ParetoCheckpoint, BlobError> {
    Ok(trivolve_proto::pareto_checkpoint_from_proto(&v1::ParetoCheckpoint::decode(bytes)?)?)
}

/// A Pareto job's front as the store keeps it: a `trivolve.v1.JobResult`
/// holding only `front_criteria` and `front`.
pub(crate) fn front_bytes(front: &Front) -> Vec<u8> {
    v1::JobResult { front_criteria: front.criteria.clone(), front: front_to_wire(front), ..v1::JobResult::default() }
        .encode_to_vec()
}

/// [`front_bytes`] back, as sent (`front_criteria`, `front`): the handler
/// forwards it; a client checks it ([`front_from_wire`]).
pub(crate) fn front_from_bytes(bytes: &[u8]) -> Result<(Vec<String>, Vec<v1::FrontMember>), BlobError> {
    let r = v1::JobResult::decode(bytes)?;
    Ok((r.front_criteria, r.front))
}

pub(crate) fn input_bytes(i: &EpochInput) -> Vec<u8> {
    input_to_wire(i).encode_to_vec()
}

pub(crate) fn input_from_bytes(bytes: &[u8]) -> Result<EpochInput, BlobError> {
    Ok(input_from_wire(&v1::EpochInput::decode(bytes)?)?)
}

pub(crate) fn event_bytes(e: &JobEvent) -> Vec<u8> {
    event_to_wire(e).encode_to_vec()
}

/// A stored event; `None` when it does not decode (the watcher skips it).
pub(crate) fn event_from_bytes(bytes: &[u8]) -> Option<JobEvent> {
    v1::JobEvent::decode(bytes).ok().and_then(|e| event_from_wire(e).ok())
}

/// An island's statistics of one epoch, as stored.
pub(crate) fn stats_bytes(island: u32, stats: &[GenerationStats]) -> Vec<u8> {
    let generations = stats.iter().map(trivolve_proto::stats_to_proto).collect();
    v1::IslandStats { island, generations }.encode_to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_evolve::StopReason;

    #[test]
    fn every_stop_reason_comes_back_with_its_one_spelling() {
        for r in StopReason::ALL {
            let stop = stop_from_wire(trivolve_proto::stop_reason_to_proto(r) as i32);
            assert_eq!(stop, Some(Stop::Run(r)));
            assert_eq!(stop.map(Stop::name), Some(r.name()));
        }
        assert_eq!(stop_from_wire(v1::StopReason::WallTimeLimit as i32).map(Stop::name), Some("wall-time-limit"));
        assert_eq!(stop_from_wire(0), None, "UNSPECIFIED: not stopped");
        for stop in StopReason::ALL.map(Stop::Run).into_iter().chain([Stop::WallTimeLimit]) {
            assert_eq!(stop_from_wire(stop_to_wire(Some(stop))), Some(stop), "{stop}");
        }
        assert_eq!(stop_to_wire(None), 0);
        assert_eq!(stop_from_wire(99), None, "a newer coordinator's reason");
    }

    #[test]
    fn a_reply_the_client_cannot_use_names_the_field() {
        let e = job_from_wire(v1::Job { state: 0, ..v1::Job::default() }).unwrap_err();
        assert_eq!(e.field, "job.state");
        let page = v1::ListJobsResponse {
            jobs: vec![v1::Job { state: 2, ..v1::Job::default() }, v1::Job { state: 9, ..v1::Job::default() }],
            next_page_token: String::new(),
        };
        assert_eq!(page_from_wire(page).unwrap_err().field, "jobs[1].state");
        let triangle = v1::Points { xy: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0] };
        let result = |triangles: Vec<u32>| v1::JobResult {
            state: 3,
            points: Some(triangle.clone()),
            mesh: Some(v1::Mesh { triangles, edit: None }),
            ..v1::JobResult::default()
        };
        assert_eq!(result_from_wire(result(vec![0, 1])).unwrap_err().field, "result.mesh.triangles");
        assert_eq!(result_from_wire(result(vec![0, 1, 5])).unwrap_err().field, "result.mesh.triangles");
        let ok = result_from_wire(result(vec![0, 1, 2])).unwrap();
        assert_eq!(ok.mesh.triangles().len(), 1);
        assert_eq!(ok.state, JobState::Succeeded);
        let no_points = v1::JobResult { points: None, ..result(vec![0, 1, 2]) };
        assert_eq!(result_from_wire(no_points).unwrap_err().field, "result.points");
    }
}
