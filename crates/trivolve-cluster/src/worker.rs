//! The worker process: dials the coordinator, holds one bidirectional
//! stream, and runs island epochs on a rayon pool of `threads` threads.
//!
//! The worker keeps each job's region (its points with their heights and
//! check points, and its domain, rebuilt and checked from `LoadJob.geometry`
//! as the coordinator did), spec, seeded members (built by the
//! coordinator; a fresh island starts with them) and problem (the objective
//! prepared against the region's Delaunay triangulation, built once) from `LoadJob`
//! until `DropJob`, and each of its islands in memory between epochs. A
//! `RunEpoch` runs as one pool task: (re)start the island if asked (fresh, or
//! restore a checkpoint and replay the listed epochs), receive the
//! immigrants, evolve, and answer with the elites, statistics, best and
//! checkpoint. Up to `threads` island epochs (of any jobs) run at once, the
//! others wait in arrival order; inside an island, the members of each
//! generation are evaluated in parallel on the same threads. None of
//! this reaches the numbers: an island is the same `trivolve_evolve::Island`
//! as in the local archipelago.
//!
//! `DropJob` stops the job's island epochs at once, wherever they are
//! (initialization, replay, a generation, waiting for a thread): every task
//! carries a [`StopFlag`] the drop raises, the island returns at its next
//! safe point, its result is discarded and nothing is answered. The thread
//! and the memory are free for the next epoch of any job.
//!
//! The worker holds no durable state. When its stream ends (coordinator
//! restart, network, or the coordinator dropping it), it forgets everything
//! and dials again with growing delays; the coordinator restarts its islands
//! elsewhere from their checkpoints.
//!
//! A Pareto job (`JobSpec.pareto`) runs `trivolve_evolve::pareto::ParetoIsland`s
//! the same way: its epoch is `ParetoIsland::run_epoch`, the function the
//! local `optimize_pareto` calls, and its answer carries the emigrants'
//! meshes, every generation's front and the island's checkpoint.

use std::collections::HashMap;
use std::future::Future;
use std::net::SocketAddr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use tokio::sync::{mpsc, oneshot, Notify};
use tonic::transport::Channel;
use trivolve_criteria::{Evaluator, Term};
use trivolve_evolve::pareto::{Criteria, ParetoIsland, ParetoMember, Selection};
use trivolve_evolve::{Island, OwnedRegion, RunSpec, StopFlag, StopReason};
use trivolve_geom::{DuplicatePolicy, Triangulation};
use trivolve_proto::v1::cluster_client::ClusterClient;
use trivolve_proto::v1::{self, coordinator_message, drop_job, run_epoch, task_failed, worker_message};
use trivolve_proto::{
    checkpoint_from_proto, checkpoint_to_proto, members_from_proto, members_to_proto, mesh_from_proto, meshes_to_proto,
    pareto_checkpoint_from_proto, pareto_checkpoint_to_proto, pareto_from_proto, pareto_generation_to_proto,
    region_from_proto, run_spec_from_job_spec, stats_to_proto, triangulations_from_proto, FieldError, MeshForm,
    PROTOCOL_VERSION,
};

use crate::auth::{AddToken, TokenError};
use crate::config::WorkerConfig;
#[cfg(feature = "fault-injection")]
use crate::fault::Fault;
use crate::metrics::{self, WorkerMetrics, WorkerSample};
use crate::tls::DialError;
use crate::ClusterError;

type Out = mpsc::UnboundedSender<v1::WorkerMessage>;

/// A job as a worker holds it.
struct JobCtx {
    /// The job's points (with heights and check points) and its domain.
    region: OwnedRegion,
    spec: RunSpec,
    /// The seeded members every fresh island starts with (`LoadJob.initial`).
    initial: Vec<Triangulation>,
    problem: OnceLock<Arc<Evaluator>>,
    /// A Pareto job's criteria and selection (`None`: one objective).
    pareto: Option<(Vec<Term>, Selection)>,
    /// Those criteria prepared against the Delaunay triangulation, built once.
    criteria: OnceLock<Result<Arc<Criteria>, String>>,
    /// Raised by `DropJob` of the whole job: its tasks stop and discard their results.
    stop: StopFlag,
}

impl JobCtx {
    fn problem(&self) -> Arc<Evaluator> {
        self.problem.get_or_init(|| Arc::new(self.spec.problem(&self.region.region().delaunay()))).clone()
    }

    /// A Pareto job's prepared criteria, as the coordinator prepares them.
    fn criteria(&self, terms: &[Term]) -> Result<Arc<Criteria>, TaskError> {
        self.criteria
            .get_or_init(|| {
                Criteria::new(terms.to_vec(), &self.region.region().delaunay()).map(Arc::new).map_err(|e| e.to_string())
            })
            .clone()
            .map_err(|e| job_error(format!("load_job.spec.pareto: {e}")))
    }
}

/// An island between epochs.
struct Held {
    island: Hosted,
    /// Epochs finished.
    epochs: u64,
}

/// The island a worker holds: one objective's, or a Pareto job's.
enum Hosted {
    Single(Box<Island<Evaluator>>),
    Pareto(Box<ParetoIsland>),
}

/// A task's key: job, island, task number.
type TaskKey = (String, u32, u64);

/// What one connection to the coordinator holds; a new session starts empty.
#[derive(Default)]
struct Session {
    jobs: Mutex<HashMap<String, Result<Arc<JobCtx>, FieldError>>>,
    /// Islands between epochs. `DropJob` takes this lock while it raises
    /// stop flags, so a task that saw no flag puts its island back before
    /// the drop removes it.
    islands: Mutex<HashMap<(String, u32), Held>>,
    /// The stop flag of every task received and not yet finished.
    tasks: Mutex<HashMap<TaskKey, StopFlag>>,
}

/// Island epochs on the pool, and those waiting for a thread.
#[derive(Default)]
struct TaskQueue {
    running: usize,
    waiting: std::collections::VecDeque<Task>,
}

/// State that outlives sessions.
struct Shared {
    cfg: WorkerConfig,
    pool: rayon::ThreadPool,
    threads: usize,
    busy: AtomicU32,
    sessions: AtomicU64,
    epochs_run: AtomicU64,
    restores: AtomicU64,
    replays: AtomicU64,
    /// Set by the test hook `Fault::GoSilent`: no heartbeats, no answers, until the next session.
    silent: AtomicBool,
    killed: AtomicBool,
    kill: Notify,
    /// A once-only test hook has fired.
    #[cfg(feature = "fault-injection")]
    fault_fired: AtomicBool,
    current: Mutex<Option<Arc<Session>>>,
    queue: Mutex<TaskQueue>,
    /// The runtime of the stream; taken (and shut down) when the worker dies.
    runtime: Mutex<Option<tokio::runtime::Runtime>>,
    dead: (Mutex<bool>, Condvar),
    metrics: WorkerMetrics,
}

impl Shared {
    /// Stops everything at once, as a crash would: the runtime goes, and
    /// with it the connection.
    fn die(&self) {
        self.killed.store(true, Ordering::SeqCst);
        self.kill.notify_waiters();
        let rt = self.runtime.lock().ok().and_then(|mut r| r.take());
        if let Some(rt) = rt {
            rt.shutdown_background();
        }
        let (m, cv) = &self.dead;
        if let Ok(mut d) = m.lock() {
            *d = true;
        }
        cv.notify_all();
    }
}

/// A running worker. Dropping it (or [`Worker::kill`]) stops it at once, as
/// a crash would.
pub struct Worker {
    shared: Arc<Shared>,
    metrics_addr: Option<SocketAddr>,
}

impl Worker {
    /// Starts the worker; it dials `cfg.coordinator` until it gets through
    /// and again whenever its stream ends.
    pub fn start(cfg: WorkerConfig) -> Result<Worker, ClusterError> {
        let threads =
            if cfg.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { cfg.threads };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("trivolve-island-{i}"))
            .build()
            .map_err(ClusterError::Pool)?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("trivolve-worker-io")
            .enable_all()
            .build()
            .map_err(ClusterError::Runtime)?;
        AddToken::new(cfg.token.as_deref())?;
        // A URL or CA that can never work is an error now, not a retry loop.
        crate::tls::endpoint(&cfg.coordinator, &cfg.dial())
            .map_err(|source| ClusterError::Connect { url: cfg.coordinator.clone(), source })?;
        let handle = runtime.handle().clone();
        let shared = Arc::new(Shared {
            cfg,
            pool,
            threads,
            busy: AtomicU32::new(0),
            sessions: AtomicU64::new(0),
            epochs_run: AtomicU64::new(0),
            restores: AtomicU64::new(0),
            replays: AtomicU64::new(0),
            silent: AtomicBool::new(false),
            killed: AtomicBool::new(false),
            kill: Notify::new(),
            #[cfg(feature = "fault-injection")]
            fault_fired: AtomicBool::new(false),
            current: Mutex::new(None),
            queue: Mutex::new(TaskQueue::default()),
            runtime: Mutex::new(Some(runtime)),
            dead: (Mutex::new(false), Condvar::new()),
            metrics: WorkerMetrics::default(),
        });
        let metrics_addr = shared.cfg.metrics.map(|a| metrics_endpoint(&handle, a, &shared)).transpose()?;
        handle.spawn(main_loop(shared.clone()));
        Ok(Worker { shared, metrics_addr })
    }

    /// Where the metrics are served (`cfg.metrics` with its port resolved).
    pub fn metrics_addr(&self) -> Option<SocketAddr> {
        self.metrics_addr
    }

    /// Connections made so far.
    pub fn sessions(&self) -> u64 {
        self.shared.sessions.load(Ordering::Relaxed)
    }

    /// Island epochs answered so far (replays not counted).
    pub fn epochs_run(&self) -> u64 {
        self.shared.epochs_run.load(Ordering::Relaxed)
    }

    /// Islands restored from a checkpoint so far.
    pub fn restores(&self) -> u64 {
        self.shared.restores.load(Ordering::Relaxed)
    }

    /// Epochs replayed so far (after a fresh start or a restore).
    pub fn replays(&self) -> u64 {
        self.shared.replays.load(Ordering::Relaxed)
    }

    /// Island epochs received and not yet finished (running or waiting for a thread).
    pub fn busy(&self) -> u32 {
        self.shared.busy.load(Ordering::Relaxed)
    }

    /// Islands in memory now.
    pub fn islands_held(&self) -> usize {
        let s = self.shared.current.lock().ok().and_then(|c| c.clone());
        s.map_or(0, |s| s.islands.lock().map_or(0, |m| m.len()))
    }

    /// Jobs whose points the worker holds now.
    pub fn jobs_held(&self) -> usize {
        let s = self.shared.current.lock().ok().and_then(|c| c.clone());
        s.map_or(0, |s| s.jobs.lock().map_or(0, |m| m.len()))
    }

    /// Whether the worker has stopped (killed, or dead by a test hook).
    pub fn is_dead(&self) -> bool {
        self.shared.killed.load(Ordering::SeqCst)
    }

    /// Blocks until the worker stops (it only stops by a fault or a kill).
    pub fn wait(self) {
        let (m, cv) = &self.shared.dead;
        if let Ok(mut d) = m.lock() {
            while !*d {
                d = match cv.wait(d) {
                    Ok(d) => d,
                    Err(_) => return,
                };
            }
        }
    }

    /// Stops at once: the stream closes, running epochs are abandoned.
    pub fn kill(self) {
        self.shared.die();
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.shared.die();
    }
}

/// The metrics endpoint: what the worker counts, plus what it holds, read at each scrape.
fn metrics_endpoint(
    runtime: &tokio::runtime::Handle,
    addr: SocketAddr,
    shared: &Arc<Shared>,
) -> Result<SocketAddr, ClusterError> {
    // Weak: the endpoint lives on the worker's runtime, which `Shared` owns.
    let weak = Arc::downgrade(shared);
    metrics::serve_worker(runtime, addr, &shared.metrics, move || {
        let Some(s) = weak.upgrade() else { return WorkerSample::default() };
        let session = s.current.lock().ok().and_then(|c| c.clone());
        WorkerSample {
            connected: session.is_some(),
            threads: s.threads,
            busy: s.busy.load(Ordering::Relaxed),
            islands_held: session.as_ref().map_or(0, |c| c.islands.lock().map_or(0, |m| m.len())),
            jobs_held: session.as_ref().map_or(0, |c| c.jobs.lock().map_or(0, |m| m.len())),
            sessions: s.sessions.load(Ordering::Relaxed),
            epochs: s.epochs_run.load(Ordering::Relaxed),
            restores: s.restores.load(Ordering::Relaxed),
            replays: s.replays.load(Ordering::Relaxed),
        }
    })
}

async fn main_loop(shared: Arc<Shared>) {
    let mut delay = shared.cfg.reconnect_min;
    // The same failure again (the coordinator still unreachable) is said once.
    let mut last_error: Option<String> = None;
    loop {
        if shared.killed.load(Ordering::SeqCst) {
            return;
        }
        let started = Instant::now();
        let outcome = tokio::select! {
            r = session(shared.clone()) => r,
            _ = shared.kill.notified() => return,
        };
        if shared.killed.load(Ordering::SeqCst) {
            return;
        }
        // Failures are told apart by what they say.
        match outcome.map_err(|e| e.to_string()) {
            Ok(()) => {
                last_error = None;
                tracing::warn!(coordinator = %shared.cfg.coordinator, "stream to the coordinator ended");
            }
            Err(e) if last_error.as_ref() == Some(&e) => {
                tracing::debug!(error = %e, "still no stream to the coordinator")
            }
            Err(e) => {
                tracing::warn!(error = %e, "no stream to the coordinator; retrying");
                last_error = Some(e);
            }
        }
        if let Ok(mut c) = shared.current.lock() {
            *c = None;
        }
        if started.elapsed() > Duration::from_secs(10) {
            delay = shared.cfg.reconnect_min;
        }
        tokio::select! {
            _ = tokio::time::sleep(delay) => {}
            _ = shared.kill.notified() => return,
        }
        delay = (delay * 2).min(shared.cfg.reconnect_max);
    }
}

/// One connection: hello, welcome, then work until the stream ends.
/// Why a session ended or never began (the worker dials again).
#[derive(Debug, thiserror::Error)]
enum SessionError {
    #[error("{url}: {source}")]
    Dial { url: String, source: DialError },
    /// The connection failed (`DialError::Transport`, tonic's chain shown once).
    #[error("cannot connect to {url}: {source}")]
    Connect { url: String, source: DialError },
    #[error(transparent)]
    Token(#[from] TokenError),
    #[error("attach refused: {}", .0.message())]
    Refused(#[source] tonic::Status),
    #[error("{}", .0.message())]
    Stream(#[source] tonic::Status),
    #[error("the coordinator did not welcome the worker")]
    NoWelcome,
}

async fn session(shared: Arc<Shared>) -> Result<(), SessionError> {
    let cfg = &shared.cfg;
    let url = || cfg.coordinator.clone();
    let channel: Channel = crate::tls::endpoint(&cfg.coordinator, &cfg.dial())
        .map_err(|source| SessionError::Dial { url: url(), source })?
        .connect_timeout(Duration::from_secs(5))
        .http2_keep_alive_interval(Duration::from_secs(20))
        .connect()
        .await
        .map_err(|e| SessionError::Connect { url: url(), source: DialError::Transport(e) })?;
    let token = AddToken::new(cfg.token.as_deref())?;
    let mut client = ClusterClient::with_interceptor(channel, token)
        .max_decoding_message_size(cfg.max_message_bytes)
        .max_encoding_message_size(cfg.max_message_bytes);
    let (out, out_rx) = mpsc::unbounded_channel::<v1::WorkerMessage>();
    // The stream to the coordinator ends with this session, even while
    // epochs still running on the pool hold senders.
    let (_session_alive, session_over) = oneshot::channel::<()>();
    let hello =
        v1::Hello { name: cfg.name.clone(), threads: shared.threads as u32, protocol_version: PROTOCOL_VERSION };
    let _ = out.send(v1::WorkerMessage { msg: Some(worker_message::Msg::Hello(hello)) });
    let mut inbound =
        client.attach(Outbound { rx: out_rx, over: session_over }).await.map_err(SessionError::Refused)?.into_inner();
    let welcome = match inbound.message().await.map_err(SessionError::Stream)? {
        Some(v1::CoordinatorMessage { msg: Some(coordinator_message::Msg::Welcome(w)) }) => w,
        _ => return Err(SessionError::NoWelcome),
    };
    shared.sessions.fetch_add(1, Ordering::Relaxed);
    shared.silent.store(false, Ordering::SeqCst);
    tracing::info!(worker_id = %welcome.worker_id, threads = shared.threads, "attached to the coordinator");
    let session = Arc::new(Session::default());
    if let Ok(mut c) = shared.current.lock() {
        *c = Some(session.clone());
    }
    let _beat = AbortOnDrop({
        let (out, shared) = (out.clone(), shared.clone());
        let every = Duration::from_millis(welcome.heartbeat_interval_ms.max(50));
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(every);
            loop {
                tick.tick().await;
                if shared.silent.load(Ordering::SeqCst) {
                    continue;
                }
                let hb = v1::Heartbeat { busy: shared.busy.load(Ordering::Relaxed) };
                if out.send(v1::WorkerMessage { msg: Some(worker_message::Msg::Heartbeat(hb)) }).is_err() {
                    return;
                }
            }
        })
    });
    let result = loop {
        let msg = match inbound.message().await {
            Ok(Some(m)) => m,
            Ok(None) => break Ok(()),
            Err(s) => break Err(SessionError::Stream(s)),
        };
        match msg.msg {
            Some(coordinator_message::Msg::LoadJob(load)) => {
                let ctx = load_job(&load);
                if let Err(e) = &ctx {
                    tracing::warn!(job = %load.job_id, error = %e, "job refused");
                }
                if let Ok(mut jobs) = session.jobs.lock() {
                    jobs.insert(load.job_id, ctx.map(Arc::new));
                }
            }
            Some(coordinator_message::Msg::RunEpoch(run)) => {
                let ctx = session.jobs.lock().ok().and_then(|j| j.get(&run.job_id).cloned());
                let stop = StopFlag::new();
                if let Ok(mut tasks) = session.tasks.lock() {
                    tasks.insert((run.job_id.clone(), run.island, run.task), stop.clone());
                }
                shared.busy.fetch_add(1, Ordering::Relaxed);
                submit(&shared, Task { session: session.clone(), ctx, run, stop, out: out.clone() });
            }
            Some(coordinator_message::Msg::DropJob(drop)) => forget(&session, &drop),
            Some(coordinator_message::Msg::Welcome(_)) | None => {}
        }
    };
    result
}

/// The worker's half of the stream: what the session sends, until the
/// session is over.
struct Outbound {
    rx: mpsc::UnboundedReceiver<v1::WorkerMessage>,
    over: oneshot::Receiver<()>,
}

impl tokio_stream::Stream for Outbound {
    type Item = v1::WorkerMessage;

    fn poll_next(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Self::Item>> {
        if Pin::new(&mut self.over).poll(cx).is_ready() {
            return Poll::Ready(None);
        }
        self.rx.poll_recv(cx)
    }
}

struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// One `RunEpoch` waiting for, or running on, the pool.
struct Task {
    session: Arc<Session>,
    ctx: Option<Result<Arc<JobCtx>, FieldError>>,
    run: v1::RunEpoch,
    /// Raised by `DropJob` (of the job, or of this island).
    stop: StopFlag,
    out: Out,
}

/// Runs `task` on the pool, at most `threads` island epochs at once (the
/// others wait their turn in arrival order). An island thus never starts
/// inside another island's wait for a stolen part of a generation, which
/// would hold that island up for a whole epoch; the members of each
/// generation still spread over every thread.
fn submit(shared: &Arc<Shared>, task: Task) {
    let start = {
        let Ok(mut q) = shared.queue.lock() else { return };
        if q.running < shared.threads {
            q.running += 1;
            true
        } else {
            q.waiting.push_back(task);
            return;
        }
    };
    if start {
        spawn_task(shared.clone(), task);
    }
}

fn spawn_task(shared: Arc<Shared>, task: Task) {
    let pool_shared = shared.clone();
    shared.pool.spawn(move || {
        let mut task = Some(task);
        while let Some(t) = task.take() {
            // An epoch of a session that has ended is abandoned.
            let current = pool_shared.current.lock().ok().and_then(|c| c.clone());
            if current.is_some_and(|c| Arc::ptr_eq(&c, &t.session)) {
                run_task(&pool_shared, &t.session, t.ctx, &t.run, &t.stop, &t.out);
            }
            if let Ok(mut tasks) = t.session.tasks.lock() {
                tasks.remove(&(t.run.job_id.clone(), t.run.island, t.run.task));
            }
            pool_shared.busy.fetch_sub(1, Ordering::Relaxed);
            // The next waiting epoch runs on this thread; otherwise free the slot.
            task = pool_shared.queue.lock().ok().and_then(|mut q| {
                let next = q.waiting.pop_front();
                if next.is_none() {
                    q.running -= 1;
                }
                next
            });
        }
    });
}

/// A job's context from its `LoadJob`; an error names the bad field's path
/// (`load_job.spec.evolve.population`), which the worker sends back.
fn load_job(load: &v1::LoadJob) -> Result<JobCtx, FieldError> {
    let required = |field: &str| FieldError::new(format!("load_job.{field}"), "required");
    let points = load.points.as_ref().ok_or_else(|| required("points"))?;
    let region =
        region_from_proto(points, load.geometry.as_ref(), DuplicatePolicy::Refuse).map_err(|e| e.under("load_job"))?;
    let spec = load.spec.as_ref().ok_or_else(|| required("spec"))?;
    let pareto =
        spec.pareto.as_ref().map(|p| pareto_from_proto(p).map_err(|e| e.under("load_job.spec.pareto"))).transpose()?;
    let spec = run_spec_from_job_spec(spec).map_err(|e| e.under("load_job.spec"))?;
    let initial = load
        .initial
        .iter()
        .enumerate()
        .map(|(k, m)| mesh_from_proto(&region, m).map_err(|e| e.under(&format!("load_job.initial[{k}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(JobCtx {
        region,
        spec,
        initial,
        problem: OnceLock::new(),
        pareto,
        criteria: OnceLock::new(),
        stop: StopFlag::new(),
    })
}

/// `DropJob`: stops the named islands' tasks (running or waiting), forgets
/// those islands and, for the whole job, its points and problem.
fn forget(session: &Session, drop: &v1::DropJob) {
    let named = |job: &str, i: u32| job == drop.job_id && (drop.islands.is_empty() || drop.islands.contains(&i));
    let Ok(mut islands) = session.islands.lock() else { return };
    let before = islands.len();
    islands.retain(|(job, i), _| !named(job, *i));
    let freed = before - islands.len();
    let mut stopped = 0;
    if let Ok(tasks) = session.tasks.lock() {
        for ((job, i, _), stop) in tasks.iter() {
            if named(job, *i) {
                stop.raise(StopReason::Interrupted);
                stopped += 1;
            }
        }
    }
    if drop.islands.is_empty() {
        if let Ok(mut jobs) = session.jobs.lock() {
            if let Some(Ok(ctx)) = jobs.remove(&drop.job_id) {
                ctx.stop.raise(StopReason::Interrupted);
            }
        }
    }
    drop_log(drop, freed, stopped);
}

fn drop_log(drop: &v1::DropJob, freed: usize, stopped: usize) {
    let why = match drop_job::Reason::try_from(drop.reason) {
        Ok(drop_job::Reason::Finished) => "finished",
        Ok(drop_job::Reason::Cancelled) => "cancelled",
        Ok(drop_job::Reason::Failed) => "failed",
        Ok(drop_job::Reason::TimeLimit) => "stopped at its time limit",
        Ok(drop_job::Reason::Moved) => "moved to another worker",
        Ok(drop_job::Reason::Unspecified) | Err(_) => "dropped",
    };
    let islands = if drop.islands.is_empty() { String::from("all") } else { format!("{:?}", drop.islands) };
    if stopped > 0 || matches!(drop_job::Reason::try_from(drop.reason), Ok(drop_job::Reason::Cancelled)) {
        tracing::info!(job = %drop.job_id, %islands, islands_freed = freed, epochs_stopped = stopped, "job {why}: its islands are dropped");
    } else {
        tracing::debug!(job = %drop.job_id, %islands, islands_freed = freed, "job {why}: its islands are dropped");
    }
}

fn failed(run: &v1::RunEpoch, kind: task_failed::Kind, reason: String) -> v1::WorkerMessage {
    v1::WorkerMessage {
        msg: Some(worker_message::Msg::TaskFailed(v1::TaskFailed {
            job_id: run.job_id.clone(),
            island: run.island,
            task: run.task,
            kind: kind as i32,
            reason,
        })),
    }
}

/// Runs one `RunEpoch` on the calling pool thread and sends the answer
/// (none when the task was stopped).
fn run_task(
    shared: &Shared,
    session: &Arc<Session>,
    ctx: Option<Result<Arc<JobCtx>, FieldError>>,
    run: &v1::RunEpoch,
    stop: &StopFlag,
    out: &Out,
) {
    let epoch_no = run.current.as_ref().map_or(0, |c| c.epoch);
    let stopped = || {
        tracing::info!(job = %run.job_id, island = run.island, epoch = epoch_no, "epoch stopped: the job was dropped");
    };
    let reply = match ctx {
        None => failed(run, task_failed::Kind::MissingState, format!("{} was never loaded", run.job_id)),
        Some(Err(e)) => failed(run, task_failed::Kind::JobError, e.to_string()),
        Some(Ok(ctx)) => {
            if stop.is_raised() || ctx.stop.is_raised() {
                return stopped();
            }
            // One flag for the island to read: the task's, raised also when the
            // whole job goes (`forget` raises both under the islands lock).
            let outcome = catch_unwind(AssertUnwindSafe(|| epoch(shared, session, &ctx, run, stop)));
            match outcome {
                Ok(Ok(Some(done))) => done,
                Ok(Ok(None)) => return stopped(),
                Ok(Err((kind, reason))) => failed(run, kind, reason),
                Err(panic) => {
                    let what = panic_message(panic.as_ref());
                    failed(run, task_failed::Kind::JobError, format!("the island panicked: {what}"))
                }
            }
        }
    };
    if shared.killed.load(Ordering::SeqCst) {
        return;
    }
    #[cfg(feature = "fault-injection")]
    let epoch = epoch_no;
    #[cfg(feature = "fault-injection")]
    match &shared.cfg.fault {
        Some(Fault::DieBeforeReporting { epoch: at }) if epoch >= *at => {
            if !shared.fault_fired.swap(true, Ordering::SeqCst) {
                tracing::warn!(job = %run.job_id, island = run.island, epoch, "fault: the worker dies");
                shared.die();
            }
            return;
        }
        Some(Fault::StallOnce { epoch: at }) if epoch >= *at && !shared.fault_fired.swap(true, Ordering::SeqCst) => {
            tracing::warn!(job = %run.job_id, island = run.island, epoch, "fault: the epoch is never reported");
            return;
        }
        Some(Fault::GoSilent { epoch: at }) if epoch >= *at && !shared.fault_fired.swap(true, Ordering::SeqCst) => {
            tracing::warn!(job = %run.job_id, island = run.island, epoch, "fault: the worker goes silent");
            shared.silent.store(true, Ordering::SeqCst);
        }
        Some(Fault::Hold { epoch: at, gate }) if epoch >= *at => gate.pass_until(stop),
        _ => {}
    }
    if stop.is_raised() {
        return stopped();
    }
    if shared.killed.load(Ordering::SeqCst) || shared.silent.load(Ordering::SeqCst) {
        return;
    }
    if matches!(reply.msg, Some(worker_message::Msg::EpochDone(_))) {
        shared.epochs_run.fetch_add(1, Ordering::Relaxed);
    }
    shared.metrics.sending(&reply);
    let _ = out.send(reply);
}

type TaskError = (task_failed::Kind, String);

/// What a caught panic said (its payload, when it is a string).
pub(crate) fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into())
}

fn job_error(reason: String) -> TaskError {
    (task_failed::Kind::JobError, reason)
}

/// The island's work for one `RunEpoch`; see the module docs. `None`: `stop`
/// was raised, the island is discarded.
fn epoch(
    shared: &Shared,
    session: &Session,
    ctx: &JobCtx,
    run: &v1::RunEpoch,
    stop: &StopFlag,
) -> Result<Option<v1::WorkerMessage>, TaskError> {
    let current = run.current.as_ref().ok_or_else(|| job_error("run_epoch.current: required".into()))?;
    let key = (run.job_id.clone(), run.island);
    let spec = &ctx.spec;
    if run.island as usize >= spec.archipelago.islands {
        return Err(job_error(format!("run_epoch.island: {} is not an island of the job", run.island)));
    }
    if let Some((terms, selection)) = &ctx.pareto {
        return pareto_epoch(shared, session, ctx, (terms, *selection), run, current, stop);
    }
    let problem = ctx.problem();
    let first_epoch = run.replay.first().map_or(current.epoch, |r| r.epoch);
    let (mut island, mut epochs) = match &run.start {
        Some(run_epoch::Start::Fresh(_)) => {
            let (evolve, seeded) = (spec.evolve.clone(), ctx.initial.clone());
            let island = Island::seeded_until(&ctx.region, problem, evolve, spec.seed, run.island, seeded, stop);
            if stop.is_raised() {
                return Ok(None);
            }
            (island, 0)
        }
        Some(run_epoch::Start::Checkpoint(cp)) => {
            let cp = checkpoint_from_proto(cp).map_err(|e| job_error(format!("run_epoch.checkpoint.{e}")))?;
            let island = Island::restore(&ctx.region, problem, spec.evolve.clone(), &cp)
                .map_err(|e| job_error(format!("run_epoch.checkpoint: {e}")))?;
            shared.restores.fetch_add(1, Ordering::Relaxed);
            (island, first_epoch)
        }
        Some(run_epoch::Start::ParetoCheckpoint(_)) => {
            return Err(job_error("run_epoch.pareto_checkpoint: the job has one objective, not a Pareto front".into()));
        }
        None => match take_held(session, &key, first_epoch)? {
            Held { island: Hosted::Single(island), epochs } => (*island, epochs),
            Held { island: Hosted::Pareto(_), .. } => {
                return Err(job_error(format!("island {}: held as a Pareto island", run.island)))
            }
        },
    };
    let emigrants = run.emigrants as usize;
    let immigrants = |input: &v1::EpochInput| -> Result<Vec<trivolve_evolve::Individual>, TaskError> {
        members_from_proto(&ctx.region, "immigrants", &input.immigrants)
            .map_err(|e| job_error(format!("epoch {} {e}", input.epoch)))
    };
    for input in &run.replay {
        if input.epoch != epochs {
            return Err(job_error(format!("replay of epoch {} after epoch {}", input.epoch, epochs)));
        }
        if island.evolve_until(input.generations, &immigrants(input)?, emigrants, stop).interrupted {
            return Ok(None);
        }
        epochs += 1;
        shared.replays.fetch_add(1, Ordering::Relaxed);
    }
    if current.epoch != epochs {
        return Err(job_error(format!("epoch {} after epoch {}", current.epoch, epochs)));
    }
    let before = island.best().cost.to_bits();
    let started = Instant::now();
    #[cfg(not(feature = "fault-injection"))]
    let result = island.evolve_until(current.generations, &immigrants(current)?, emigrants, stop);
    #[cfg(feature = "fault-injection")]
    let result = match &shared.cfg.fault {
        Some(Fault::HoldMidEpoch { epoch: at, gate })
            if current.epoch >= *at && current.generations > 1 && !shared.fault_fired.swap(true, Ordering::SeqCst) =>
        {
            // Exactly `evolve`: the rest of an epoch is an epoch without immigrants.
            let mut first = island.evolve_until(1, &immigrants(current)?, emigrants, stop);
            tracing::warn!(job = %run.job_id, island = run.island, epoch = current.epoch, "fault: the epoch is held");
            gate.pass_until(stop);
            let rest = island.evolve_until(current.generations - 1, &[], emigrants, stop);
            first.stats.extend(rest.stats);
            trivolve_evolve::Epoch { elites: rest.elites, stats: first.stats, interrupted: rest.interrupted }
        }
        _ => island.evolve_until(current.generations, &immigrants(current)?, emigrants, stop),
    };
    if result.interrupted {
        return Ok(None);
    }
    epochs += 1;
    let best = island.best();
    let send_best = run.want_best || best.cost.to_bits() != before;
    // The best is usually the first elite, or close to it: an edit of the elites.
    let (elites, best_sent) = members_to_proto(
        result.elites.iter().map(|m| (m.tri.triangles(), m.cost)),
        send_best.then(|| (best.tri.triangles(), best.cost)),
        MeshForm::Edits,
    );
    let done = v1::EpochDone {
        job_id: run.job_id.clone(),
        island: run.island,
        task: run.task,
        epoch: current.epoch,
        elites,
        stats: result.stats.iter().map(stats_to_proto).collect(),
        best: best_sent,
        checkpoint: run.checkpoint_after.then(|| checkpoint_to_proto(&island.checkpoint(), MeshForm::Edits)),
        elapsed_us: started.elapsed().as_micros() as u64,
        pareto_emigrants: Vec::new(),
        pareto_generations: Vec::new(),
        pareto_checkpoint: None,
    };
    keep_held(session, key, Held { island: Hosted::Single(Box::new(island)), epochs }, stop, done)
}

/// The island the worker holds after epoch `first_epoch - 1`, taken out of
/// the session (the coordinator sends a start when it is not there).
fn take_held(session: &Session, key: &(String, u32), first_epoch: u64) -> Result<Held, TaskError> {
    let held = session.islands.lock().ok().and_then(|mut m| m.remove(key));
    match held {
        Some(h) if h.epochs == first_epoch => Ok(h),
        Some(h) => Err((
            task_failed::Kind::MissingState,
            format!("island {} is at epoch {}, not {first_epoch}", key.1, h.epochs),
        )),
        None => Err((task_failed::Kind::MissingState, format!("island {} is not here", key.1))),
    }
}

/// Keeps the island for its next epoch, unless it was dropped meanwhile
/// (then nothing is answered), and answers `done`.
fn keep_held(
    session: &Session,
    key: (String, u32),
    held: Held,
    stop: &StopFlag,
    done: v1::EpochDone,
) -> Result<Option<v1::WorkerMessage>, TaskError> {
    if let Ok(mut m) = session.islands.lock() {
        if stop.is_raised() {
            return Ok(None);
        }
        m.insert(key, held);
    }
    Ok(Some(v1::WorkerMessage { msg: Some(worker_message::Msg::EpochDone(done)) }))
}

/// [`epoch`] of a Pareto job's island: started fresh (the seeded members,
/// Delaunay as the spec says, then built ones, as `optimize_pareto` builds
/// them) or from its checkpoint, the listed epochs replayed, then
/// `ParetoIsland::run_epoch` with the immigrants (meshes, evaluated here).
fn pareto_epoch(
    shared: &Shared,
    session: &Session,
    ctx: &JobCtx,
    (terms, selection): (&[Term], Selection),
    run: &v1::RunEpoch,
    current: &v1::EpochInput,
    stop: &StopFlag,
) -> Result<Option<v1::WorkerMessage>, TaskError> {
    let key = (run.job_id.clone(), run.island);
    let spec = &ctx.spec;
    let criteria = ctx.criteria(terms)?;
    let first_epoch = run.replay.first().map_or(current.epoch, |r| r.epoch);
    let (mut island, mut epochs) = match &run.start {
        Some(run_epoch::Start::Fresh(_)) => {
            let (evolve, seeded) = (spec.evolve.clone(), ctx.initial.clone());
            let island = ParetoIsland::new(&ctx.region, criteria.clone(), evolve, spec.seed, run.island, seeded, stop)
                .with_selection(selection);
            if stop.is_raised() {
                return Ok(None);
            }
            (island, 0)
        }
        Some(run_epoch::Start::ParetoCheckpoint(cp)) => {
            let cp =
                pareto_checkpoint_from_proto(cp).map_err(|e| job_error(format!("run_epoch.pareto_checkpoint.{e}")))?;
            let island = ParetoIsland::restore(&ctx.region, criteria.clone(), spec.evolve.clone(), selection, &cp)
                .map_err(|e| job_error(format!("run_epoch.pareto_checkpoint: {e}")))?;
            shared.restores.fetch_add(1, Ordering::Relaxed);
            (island, first_epoch)
        }
        Some(run_epoch::Start::Checkpoint(_)) => {
            return Err(job_error("run_epoch.checkpoint: the job is a Pareto front, not one objective".into()));
        }
        None => match take_held(session, &key, first_epoch)? {
            Held { island: Hosted::Pareto(island), epochs } => (*island, epochs),
            Held { island: Hosted::Single(_), .. } => {
                return Err(job_error(format!("island {}: held as a single-objective island", run.island)))
            }
        },
    };
    let emigrants = run.emigrants as usize;
    let immigrants = |input: &v1::EpochInput| -> Result<Vec<ParetoMember>, TaskError> {
        let meshes = triangulations_from_proto(&ctx.region, "pareto_immigrants", &input.pareto_immigrants)
            .map_err(|e| job_error(format!("epoch {} {e}", input.epoch)))?;
        Ok(meshes.into_iter().map(|tri| ParetoMember::new(tri, &criteria)).collect())
    };
    for input in &run.replay {
        if input.epoch != epochs {
            return Err(job_error(format!("replay of epoch {} after epoch {}", input.epoch, epochs)));
        }
        let replayed = island.run_epoch(&immigrants(input)?, input.generations, emigrants, stop);
        if (replayed.stats.len() as u64) < input.generations || stop.is_raised() {
            return Ok(None);
        }
        epochs += 1;
        shared.replays.fetch_add(1, Ordering::Relaxed);
    }
    if current.epoch != epochs {
        return Err(job_error(format!("epoch {} after epoch {}", current.epoch, epochs)));
    }
    let started = Instant::now();
    let result = island.run_epoch(&immigrants(current)?, current.generations, emigrants, stop);
    if (result.stats.len() as u64) < current.generations || stop.is_raised() {
        return Ok(None);
    }
    epochs += 1;
    let done = v1::EpochDone {
        job_id: run.job_id.clone(),
        island: run.island,
        task: run.task,
        epoch: current.epoch,
        elapsed_us: started.elapsed().as_micros() as u64,
        pareto_emigrants: meshes_to_proto(result.emigrants.iter().map(|m| m.tri.triangles()), MeshForm::Edits),
        pareto_generations: result
            .stats
            .iter()
            .zip(&result.fronts)
            .map(|(s, f)| pareto_generation_to_proto(s, f))
            .collect(),
        pareto_checkpoint: run
            .checkpoint_after
            .then(|| pareto_checkpoint_to_proto(&island.checkpoint(), MeshForm::Edits)),
        ..v1::EpochDone::default()
    };
    keep_held(session, key, Held { island: Hosted::Pareto(Box::new(island)), epochs }, stop, done)
}
