//! The coordinator process: the `Jobs` API for clients, the `Cluster` stream
//! for workers, gRPC health checking and server reflection, all on one
//! address, in front of the engine (module `engine`) and the [store](crate::store).
//!
//! The handlers here validate what arrives (every refusal an
//! INVALID_ARGUMENT naming the field; nothing is stored for a refused job),
//! read committed state from the store on their own connections, and hand
//! every change to the engine. They never decide anything about scheduling.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc as std_mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::{broadcast, mpsc, oneshot};
use tokio_stream::wrappers::{ReceiverStream, TcpListenerStream, UnboundedReceiverStream};
use tokio_stream::Stream;
use tonic::service::interceptor::InterceptedService;
use tonic::{Request, Response, Status, Streaming};
use trivolve_criteria::{evaluate_all, ObjectiveError};
use trivolve_evolve::VertexOrder;
use trivolve_geom::DuplicatePolicy;
use trivolve_proto::v1::cluster_server::{Cluster, ClusterServer};
use trivolve_proto::v1::jobs_server::{Jobs, JobsServer};
use trivolve_proto::v1::{self, coordinator_message, worker_message};
use trivolve_proto::{
    member_from_proto, points_to_proto, region_from_proto, run_spec_from_job_spec, FieldError, PROTOCOL_VERSION,
};

use crate::auth::{open_access, CheckToken, Identity};
use crate::config::{CoordinatorConfig, Limits};
use crate::engine::{Command, Engine, Live, Shared, Snapshot, Submission, WorkerId};
use crate::job::{JobSpec, JobState};
use crate::lifecycle::NotFound;
use crate::metrics::{self, CoordinatorSample};
use crate::store::{format_job_id, parse_job_id, JobId, JobRow, Store, StoreError};
use crate::ClusterError;

/// HTTP/2 flow-control windows: large enough that a checkpoint (megabytes)
/// crosses in one go instead of 64 KiB at a time.
pub(crate) const STREAM_WINDOW: u32 = 8 << 20;
pub(crate) const CONNECTION_WINDOW: u32 = 16 << 20;

/// At most this much of a client's input is echoed in an error reply.
const ECHO_CHARS: usize = 64;

/// The longest worker name accepted (`Hello.name`).
pub const MAX_WORKER_NAME_BYTES: usize = 128;

/// The longest job name accepted.
const MAX_NAME_CHARS: usize = 256;

/// A running coordinator. Dropping it (or [`Coordinator::shutdown`]) stops
/// it abruptly, as a crash would: every job is resumed from the store by the
/// next coordinator on the same data directory.
pub struct Coordinator {
    addr: SocketAddr,
    metrics_addr: Option<SocketAddr>,
    /// `https` with TLS, else `http`.
    scheme: &'static str,
    engine_tx: std_mpsc::Sender<Command>,
    engine: Option<std::thread::JoinHandle<Result<(), StoreError>>>,
    engine_done: Option<oneshot::Receiver<()>>,
    runtime: Option<tokio::runtime::Runtime>,
}

impl Coordinator {
    /// Opens the store in `cfg.data_dir`, resumes its unfinished jobs, and
    /// serves on `cfg.listen` (port 0: an ephemeral port, see [`Coordinator::addr`]).
    pub fn start(cfg: CoordinatorConfig) -> Result<Coordinator, ClusterError> {
        let open = open_access(cfg.listen, !cfg.client_tokens.is_empty(), !cfg.worker_tokens.is_empty(), cfg.insecure)?;
        if let Some(warning) = open {
            tracing::warn!("{warning}");
        }
        // A bad certificate or key is refused before anything else is done.
        let builder = match &cfg.tls {
            Some(identity) => {
                tonic::transport::Server::builder().tls_config(identity.server_config()).map_err(ClusterError::Tls)?
            }
            None => tonic::transport::Server::builder(),
        };
        let scheme = if cfg.tls.is_some() { "https" } else { "http" };
        let store = Store::open_checked(&cfg.data_dir, cfg.reset_store, crate::engine::now_ms())?;
        if let Some(bytes) = cfg.store_max_value_bytes {
            store.limit_value_bytes(bytes)?;
        }
        let reader =
            Arc::new(ReadPool { dir: cfg.data_dir.clone(), idle: Mutex::new(vec![Store::open(&cfg.data_dir)?]) });
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("trivolve-coordinator")
            .enable_all()
            .build()
            .map_err(ClusterError::Runtime)?;
        let listener = runtime
            .block_on(tokio::net::TcpListener::bind(cfg.listen))
            .map_err(|source| ClusterError::Listen { addr: cfg.listen, source })?;
        let addr = listener.local_addr().map_err(|source| ClusterError::Listen { addr: cfg.listen, source })?;
        let shared = Arc::new(Shared {
            live: Mutex::new(Default::default()),
            events: broadcast::channel(4096).0,
            metrics: Default::default(),
        });
        let (engine_tx, engine_rx) = std_mpsc::channel();
        let (done_tx, done_rx) = oneshot::channel();
        let (stop_tx, stop_rx) = oneshot::channel::<()>();
        let engine = {
            let (cfg, shared, commands) = (cfg.clone(), shared.clone(), engine_tx.clone());
            std::thread::Builder::new()
                .name("trivolve-engine".into())
                .spawn(move || {
                    let r = Engine::new(store, cfg, shared, commands).run(engine_rx);
                    if let Err(e) = &r {
                        tracing::error!(error = %e, "the job store failed; the coordinator stops");
                    }
                    let _ = done_tx.send(());
                    let _ = stop_tx.send(());
                    r
                })
                .map_err(ClusterError::Runtime)?
        };
        let metrics_addr =
            cfg.metrics.map(|a| metrics_endpoint(&runtime, a, &shared, &engine_tx, &reader)).transpose()?;
        let jobs = JobsApi {
            engine: engine_tx.clone(),
            shared: shared.clone(),
            reader,
            limits: cfg.limits.clone(),
            watchers: Arc::default(),
        };
        let cluster = ClusterApi {
            engine: engine_tx.clone(),
            next_worker: Arc::new(AtomicU64::new(1)),
            heartbeat: cfg.heartbeat_interval,
        };
        let check_client = CheckToken::new(cfg.client_tokens.clone(), "client");
        let check_worker = CheckToken::new(cfg.worker_tokens.clone(), "worker");
        let max = cfg.limits.max_message_bytes;
        let jobs = JobsServer::new(jobs).max_decoding_message_size(max).max_encoding_message_size(max);
        let cluster = ClusterServer::new(cluster).max_decoding_message_size(max).max_encoding_message_size(max);
        let reflection = tonic_reflection::server::Builder::configure()
            .register_encoded_file_descriptor_set(trivolve_proto::FILE_DESCRIPTOR_SET)
            .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
            .build_v1()
            .map_err(ClusterError::Reflection)?;
        let reflection_alpha = tonic_reflection::server::Builder::configure()
            .register_encoded_file_descriptor_set(trivolve_proto::FILE_DESCRIPTOR_SET)
            .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
            .build_v1alpha()
            .map_err(ClusterError::Reflection)?;
        let _server = runtime.spawn(async move {
            let (reporter, health) = tonic_health::server::health_reporter();
            reporter.set_serving::<JobsServer<JobsApi>>().await;
            reporter.set_serving::<ClusterServer<ClusterApi>>().await;
            let served = builder
                .layer(tower::util::MapResponseLayer::new(move |r: http::Response<tonic::body::Body>| {
                    name_the_message_limit(r, max)
                }))
                .tcp_nodelay(true)
                .initial_stream_window_size(STREAM_WINDOW)
                .initial_connection_window_size(CONNECTION_WINDOW)
                .http2_keepalive_interval(Some(Duration::from_secs(20)))
                .add_service(health)
                .add_service(reflection)
                .add_service(reflection_alpha)
                .add_service(InterceptedService::new(jobs, check_client))
                .add_service(InterceptedService::new(cluster, check_worker))
                .serve_with_incoming_shutdown(TcpListenerStream::new(listener), async {
                    let _ = stop_rx.await;
                })
                .await;
            if let Err(e) = served {
                tracing::error!(error = %e, "the gRPC server failed");
            }
        });
        tracing::info!(%addr, data_dir = %cfg.data_dir.display(), "coordinator listening");
        Ok(Coordinator {
            addr,
            metrics_addr,
            scheme,
            engine_tx,
            engine: Some(engine),
            engine_done: Some(done_rx),
            runtime: Some(runtime),
        })
    }

    /// The address the gRPC server is bound to (the port resolved when the
    /// configured one was 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Where the metrics are served (`cfg.metrics` with its port resolved).
    pub fn metrics_addr(&self) -> Option<SocketAddr> {
        self.metrics_addr
    }

    /// `http://ADDR` (`https://` with TLS), what workers and clients dial.
    pub fn url(&self) -> String {
        format!("{}://{}", self.scheme, self.addr)
    }

    /// The connected workers and the islands they host.
    pub fn snapshot(&self) -> Snapshot {
        snapshot(&self.engine_tx)
    }

    /// Serves until Ctrl-C (or SIGTERM) or until the store fails.
    pub fn run_until_signal(mut self) -> Result<(), ClusterError> {
        let done = self.engine_done.take();
        if let (Some(rt), Some(done)) = (&self.runtime, done) {
            rt.block_on(async {
                tokio::select! {
                    _ = done => {}
                    _ = shutdown_signal() => tracing::info!("shutting down"),
                }
            });
        }
        self.stop()
    }

    /// Stops at once (no state is lost: every finished epoch is stored).
    pub fn shutdown(mut self) {
        let _ = self.stop();
    }

    fn stop(&mut self) -> Result<(), ClusterError> {
        let _ = self.engine_tx.send(Command::Stop);
        let result = match self.engine.take().map(|h| h.join()) {
            Some(Ok(r)) => r.map_err(ClusterError::Store),
            Some(Err(_)) => Err(ClusterError::EnginePanicked),
            None => Ok(()),
        };
        if let Some(rt) = self.runtime.take() {
            // Drops every connection and the listener before returning.
            rt.shutdown_timeout(Duration::from_secs(2));
        }
        result
    }
}

impl Drop for Coordinator {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// Asks the engine what it runs (blocks until it answers).
fn snapshot(engine: &std_mpsc::Sender<Command>) -> Snapshot {
    let (tx, rx) = oneshot::channel();
    if engine.send(Command::Snapshot { reply: tx }).is_err() {
        return Snapshot::default();
    }
    rx.blocking_recv().unwrap_or_default()
}

/// The metrics endpoint: what the engine counts, plus jobs by state from the
/// store and workers from the engine, read at each scrape.
fn metrics_endpoint(
    runtime: &tokio::runtime::Runtime,
    addr: SocketAddr,
    shared: &Shared,
    engine: &std_mpsc::Sender<Command>,
    reader: &Arc<ReadPool>,
) -> Result<SocketAddr, ClusterError> {
    let (engine, reader) = (engine.clone(), reader.clone());
    metrics::serve_coordinator(runtime.handle(), addr, &shared.metrics, move || CoordinatorSample {
        jobs: reader.with(Store::jobs_by_state).ok(),
        engine: snapshot(&engine),
    })
}

/// tonic refuses a request above `max_decoding_message_size` itself, before
/// any handler, with OUT_OF_RANGE naming only bytes; this rewrites that
/// answer to RESOURCE_EXHAUSTED naming the limit and the flag that raises it.
/// A request that is not valid protobuf, answered INTERNAL by tonic, is the
/// caller's fault: INVALID_ARGUMENT.
fn name_the_message_limit<B>(mut response: http::Response<B>, max: usize) -> http::Response<B> {
    let Some(status) = Status::from_header_map(response.headers()) else { return response };
    if status.code() == tonic::Code::Internal && status.message().starts_with("failed to decode Protobuf message") {
        let message: String = status.message().chars().take(300).collect();
        let _ = Status::invalid_argument(format!("malformed request: {message}")).add_header(response.headers_mut());
        return response;
    }
    if status.code() == tonic::Code::OutOfRange && status.message().contains("decoded message length too large") {
        let renamed = Status::resource_exhausted(format!(
            "message size: {}; this coordinator accepts messages up to {} MiB (--max-message-mib)",
            status.message(),
            max >> 20
        ));
        let _ = renamed.add_header(response.headers_mut());
    }
    response
}

async fn shutdown_signal() {
    #[cfg(unix)]
    {
        let mut term = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(s) => s,
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
                return;
            }
        };
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// Reader connections to the store, reused.
pub(crate) struct ReadPool {
    dir: PathBuf,
    idle: Mutex<Vec<Store>>,
}

impl ReadPool {
    fn with<T>(&self, f: impl FnOnce(&Store) -> Result<T, StoreError>) -> Result<T, StoreError> {
        let taken = self.idle.lock().ok().and_then(|mut v| v.pop());
        let store = match taken {
            Some(s) => s,
            None => Store::open(&self.dir)?,
        };
        let r = f(&store);
        if let Ok(mut v) = self.idle.lock() {
            if v.len() < 8 {
                v.push(store);
            }
        }
        r
    }
}

fn internal(e: impl std::fmt::Display) -> Status {
    Status::internal(e.to_string())
}

async fn read<T: Send + 'static>(
    pool: &Arc<ReadPool>,
    f: impl FnOnce(&Store) -> Result<T, StoreError> + Send + 'static,
) -> Result<T, Status> {
    let pool = pool.clone();
    tokio::task::spawn_blocking(move || pool.with(f)).await.map_err(internal)?.map_err(internal)
}

fn job_id(s: &str) -> Result<JobId, Status> {
    parse_job_id(s).ok_or_else(|| {
        Status::invalid_argument(format!(
            "job_id: '{}' is not a job id (job-<n>)",
            crate::text::printable(s, ECHO_CHARS)
        ))
    })
}

fn not_found(id: JobId) -> Status {
    Status::not_found(format!("job_id: there is no job {}", format_job_id(id)))
}

/// A stored row as the API shows it.
fn job_message(row: &JobRow, live: Live, with_spec: bool) -> v1::Job {
    use prost::Message;
    let running = row.state == JobState::Running;
    v1::Job {
        job_id: format_job_id(row.id),
        name: row.name.clone(),
        state: v1::JobState::from(row.state) as i32,
        spec: if with_spec { v1::JobSpec::decode(row.spec.as_slice()).ok() } else { None },
        points: row.points,
        epoch: row.epoch,
        generation: row.generation,
        total_generations: row.total_generations,
        best_cost: row.best_cost,
        islands_running: if running { live.islands_running } else { 0 },
        workers: if running { live.workers } else { 0 },
        stop_reason: row.stop_reason,
        error: row.error.clone(),
        created_unix_ms: row.created_ms,
        started_unix_ms: row.started_ms,
        finished_unix_ms: row.finished_ms,
        owner: row.owner.clone(),
        has_geometry: row.has_geometry,
    }
}

/// Who sent `req`: the identity the token check attached; without client
/// tokens there is none, and every caller is the one owner `""`, who sees
/// every job.
fn caller<T>(req: &Request<T>) -> Identity {
    req.extensions().get::<Identity>().cloned().unwrap_or(Identity { name: String::new(), admin: true })
}

/// Whether `who` may see (and act on) `row`: its owner or an admin.
fn visible(who: &Identity, row: &JobRow) -> bool {
    may_see(who, &row.owner)
}

/// Whether `who` may see the jobs of `owner`: its own, or any as an admin.
fn may_see(who: &Identity, owner: &str) -> bool {
    who.admin || owner == who.name
}

/// `ListWorkers`' answer: every attached worker, sorted by name (then
/// session), naming only the islands of jobs `who` may see.
fn workers_message(snap: &Snapshot, who: &Identity) -> v1::ListWorkersResponse {
    let mut workers: Vec<(&str, WorkerId, v1::WorkerInfo)> = snap
        .workers
        .iter()
        .map(|w| {
            let islands = w
                .islands
                .iter()
                .filter(|(job, _)| snap.job_owners.get(job).is_some_and(|owner| may_see(who, owner)))
                .map(|(job, island)| v1::IslandRef { job_id: job.clone(), island: *island })
                .collect();
            let info = v1::WorkerInfo {
                name: w.name.clone(),
                threads: w.threads,
                islands_held: w.islands.len() as u32,
                islands,
                epochs_done: w.epochs_done,
                last_heartbeat_unix_ms: w.last_heartbeat_unix_ms,
                attached_unix_ms: w.attached_unix_ms,
            };
            (w.name.as_str(), w.id, info)
        })
        .collect();
    workers.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
    v1::ListWorkersResponse { workers: workers.into_iter().map(|(_, _, w)| w).collect() }
}

/// The stored per-epoch statistics joined into one `IslandStats` per island.
fn island_stats(stored: &[(u32, Vec<u8>)]) -> Result<Vec<v1::IslandStats>, Status> {
    use prost::Message;
    let mut out: Vec<v1::IslandStats> = Vec::new();
    for (island, bytes) in stored {
        let part = v1::IslandStats::decode(bytes.as_slice()).map_err(internal)?;
        match out.last_mut() {
            Some(last) if last.island == *island => last.generations.extend(part.generations),
            _ => out.push(v1::IslandStats { island: *island, generations: part.generations }),
        }
    }
    Ok(out)
}

/// The objective's encoded size, checked before it is parsed.
fn objective_bytes(req: &v1::SubmitJobRequest, limits: &Limits) -> Result<(), Status> {
    use prost::Message;
    let bytes = req.spec.as_ref().and_then(|s| s.objective.as_ref()).map_or(0, |o| o.encoded_len());
    if bytes > limits.max_objective_bytes {
        return Err(Status::resource_exhausted(format!(
            "spec.objective: {bytes} bytes; this coordinator accepts at most {} (--max-objective-bytes)",
            limits.max_objective_bytes
        )));
    }
    Ok(())
}

/// The parsed objective's terms and region vertices (every evaluation pays for them).
fn objective_size(objective: &trivolve_criteria::Objective, limits: &Limits) -> Result<(), Status> {
    let terms = objective.terms();
    if terms.len() > limits.max_objective_terms {
        return Err(Status::resource_exhausted(format!(
            "spec.objective: {} terms; this coordinator accepts at most {} (--max-objective-terms)",
            terms.len(),
            limits.max_objective_terms
        )));
    }
    let vertices: usize = terms
        .iter()
        .flat_map(|t| &t.region)
        .map(|r| match r {
            trivolve_criteria::Region::Polygon { vertices } => vertices.len(),
            _ => 0,
        })
        .sum();
    if vertices > limits.max_region_vertices {
        return Err(Status::resource_exhausted(format!(
            "spec.objective: {vertices} region polygon vertices; this coordinator accepts at most {} \
             (--max-region-vertices)",
            limits.max_region_vertices
        )));
    }
    Ok(())
}

/// Every check a job must pass before anything is stored; the error names
/// the field (`points.xy`, `spec.evolve.population`, `name`).
fn validate_submission(req: v1::SubmitJobRequest, limits: &Limits) -> Result<Submission, FieldError> {
    if req.name.chars().count() > MAX_NAME_CHARS {
        return Err(FieldError::new("name", format!("at most {MAX_NAME_CHARS} characters")));
    }
    let points = req.points.as_ref().ok_or_else(|| FieldError::new("points", "required"))?;
    // Before any work: a huge list is refused without deduplicating it.
    if points.xy.len() / 2 > limits.max_points.saturating_mul(4) {
        return Err(FieldError::new(
            "points.xy",
            format!(
                "{} points; this coordinator accepts at most {} (--max-points)",
                points.xy.len() / 2,
                limits.max_points
            ),
        ));
    }
    let policy = if req.merge_duplicates { DuplicatePolicy::Merge } else { DuplicatePolicy::Refuse };
    let wire_spec = req.spec.as_ref().ok_or_else(|| FieldError::new("spec", "required"))?;
    let JobSpec { run: spec, initial, pareto } = crate::wire::spec_from_wire(wire_spec).map_err(|e| e.under("spec"))?;
    if pareto.is_some() {
        // A front has no one best cost to watch or reach.
        let t = &spec.termination;
        if t.stagnation.is_some() {
            return Err(FieldError::new(
                "spec.termination.stagnation",
                "not with spec.pareto (it watches one best cost)",
            ));
        }
        if t.target.is_some() {
            return Err(FieldError::new("spec.termination.target", "not with spec.pareto (a target is one cost)"));
        }
    }
    // The checks `trivolve optimize` makes of the same inputs.
    let region = region_from_proto(points, req.geometry.as_ref(), policy)?;
    let n = region.points().len();
    if n > limits.max_points {
        return Err(FieldError::new(
            "points.xy",
            format!("{n} distinct points; this coordinator accepts at most {} (--max-points)", limits.max_points),
        ));
    }
    let too_big = |field: &str, what: &str, v: u64, max: u64| {
        FieldError::new(field, format!("{what} {v}; this coordinator accepts at most {max} (--max-{what})"))
    };
    let population = spec.evolve.population;
    if population > limits.max_population {
        return Err(too_big("spec.evolve.population", "population", population as u64, limits.max_population as u64));
    }
    if spec.archipelago.islands > limits.max_islands {
        return Err(too_big(
            "spec.archipelago.islands",
            "islands",
            spec.archipelago.islands as u64,
            limits.max_islands as u64,
        ));
    }
    if spec.termination.generations > limits.max_generations {
        return Err(too_big(
            "spec.termination.generations",
            "generations",
            spec.termination.generations,
            limits.max_generations,
        ));
    }
    if let (Some(max), Some(t)) = (limits.max_job_time, spec.termination.time_limit) {
        if t > max {
            return Err(FieldError::new(
                "spec.termination.time_limit_seconds",
                format!(
                    "{} s; this coordinator runs a job for at most {} s (--max-job-seconds)",
                    t.as_secs_f64(),
                    max.as_secs_f64()
                ),
            ));
        }
    }
    // A checkpoint holds the population's triangles: about 2n per member,
    // three varint indices of at most 4 bytes each, plus framing.
    let checkpoint = (population as u64 + 1) * (2 * n as u64 + 2) * 13;
    if checkpoint > limits.max_message_bytes as u64 {
        return Err(FieldError::new(
            "spec.evolve.population",
            format!(
                "an island checkpoint of {population} members of {n} points is about {} MiB, above this \
                 coordinator's message limit of {} MiB (--max-message-mib)",
                checkpoint >> 20,
                limits.max_message_bytes >> 20
            ),
        ));
    }
    // A terrain criterion (abn, area3d, ...) needs heights, ipe and maxipe check points.
    spec.objective.check_points(region.points()).map_err(|e| FieldError::new("spec.objective", e.to_string()))?;
    if let Some(p) = &pareto {
        // The same of a front's criteria (`Criteria::new` checks it on every path), by field.
        trivolve_evolve::pareto::check_measurable(&p.terms, region.points()).map_err(|e| match e {
            ObjectiveError::NeedsHeights { term, .. } | ObjectiveError::NeedsCheckPoints { term, .. } => {
                FieldError::new(format!("spec.pareto.criteria[{term}].criterion"), e.to_string())
            }
            _ => FieldError::new("spec.pareto.criteria", e.to_string()),
        })?;
    }
    if spec.vertex_order != VertexOrder::Input {
        // `trivolve optimize` refuses the same (`--vertex-order`).
        if region.domain().is_some() {
            return Err(FieldError::new(
                "spec.vertex_order",
                "HILBERT numbers the points of a convex hull; a job with geometry.domain keeps the numbering submitted",
            ));
        }
        if pareto.is_some() {
            return Err(FieldError::new(
                "spec.vertex_order",
                "not with spec.pareto (a front's islands work in the numbering submitted)",
            ));
        }
    }
    if region.domain().is_some() && initial.needs_building() {
        // As `trivolve optimize` on a domain (`Plan::for_domain`).
        return Err(FieldError::new(
            "spec.initial",
            "greedy and mwt members triangulate the convex hull, not a domain: \
             list DELAUNAY (the constrained Delaunay triangulation) or nothing",
        ));
    }
    Ok(Submission { name: req.name, owner: String::new(), spec: JobSpec { run: spec, initial, pareto }, region })
}

/// `GetResult` of a Pareto job: its front once it has succeeded (the
/// members' meshes and raw values as the engine stored them), with the
/// job's geometry (a domain, heights) as stored, which the client needs to
/// rebuild the members.
fn pareto_result(
    id: JobId,
    row: &JobRow,
    front: Option<Vec<u8>>,
    points: Vec<trivolve_geom::Point>,
    geometry: Option<Vec<u8>>,
) -> Result<v1::JobResult, Status> {
    use prost::Message;
    let Some(front) = front else {
        return Err(Status::failed_precondition(format!(
            "job_id: {} is a Pareto job: its front is its result once it has succeeded \
             (trivolve watch shows the front's size and hypervolume meanwhile)",
            format_job_id(id)
        )));
    };
    let (front_criteria, front) = crate::wire::front_from_bytes(&front).map_err(internal)?;
    let spec = v1::JobSpec::decode(row.spec.as_slice()).map_err(internal)?;
    let run = run_spec_from_job_spec(&spec).map_err(internal)?;
    let geometry = geometry.map(|g| v1::JobGeometry::decode(g.as_slice())).transpose().map_err(internal)?;
    Ok(v1::JobResult { front_criteria, front, geometry, ..result_of(id, row, &points, run.seed) })
}

/// What every `GetResult` reply says besides its best or its front: the
/// job, its state and progress, its points, why it stopped and its seed.
fn result_of(id: JobId, row: &JobRow, points: &[trivolve_geom::Point], seed: u64) -> v1::JobResult {
    v1::JobResult {
        job_id: format_job_id(id),
        state: v1::JobState::from(row.state) as i32,
        complete: row.state == JobState::Succeeded,
        epoch: row.epoch,
        generation: row.generation,
        points: Some(points_to_proto(points)),
        stop_reason: row.stop_reason,
        seed,
        ..v1::JobResult::default()
    }
}

#[derive(Clone)]
struct JobsApi {
    engine: std_mpsc::Sender<Command>,
    shared: Arc<Shared>,
    reader: Arc<ReadPool>,
    limits: Limits,
    /// Open `WatchJob` streams per job.
    watchers: Arc<Mutex<HashMap<JobId, usize>>>,
}

/// One open `WatchJob` stream, counted until dropped (when the stream's task ends).
struct WatchSlot {
    watchers: Arc<Mutex<HashMap<JobId, usize>>>,
    job: JobId,
}

impl WatchSlot {
    fn take(watchers: &Arc<Mutex<HashMap<JobId, usize>>>, job: JobId, max: usize) -> Result<WatchSlot, Status> {
        let mut map = watchers.lock().map_err(|_| Status::internal("the watcher count is poisoned"))?;
        let n = map.entry(job).or_insert(0);
        if *n >= max {
            return Err(Status::resource_exhausted(format!(
                "watchers per job: {} already has {n} open watches, this coordinator allows {max} \
                 (--max-watchers-per-job)",
                format_job_id(job)
            )));
        }
        *n += 1;
        Ok(WatchSlot { watchers: watchers.clone(), job })
    }
}

impl Drop for WatchSlot {
    fn drop(&mut self) {
        if let Ok(mut map) = self.watchers.lock() {
            if let Some(n) = map.get_mut(&self.job) {
                *n -= 1;
                if *n == 0 {
                    map.remove(&self.job);
                }
            }
        }
    }
}

impl JobsApi {
    fn live(&self, id: JobId) -> Live {
        self.shared.live.lock().ok().and_then(|l| l.get(&id).copied()).unwrap_or_default()
    }

    /// The job's row if `who` may see it; another owner's job is NOT_FOUND,
    /// like one that does not exist, so ids say nothing of others' jobs.
    async fn row(&self, id: JobId, who: &Identity) -> Result<JobRow, Status> {
        let row = read(&self.reader, move |s| s.job(id)).await?.ok_or_else(|| not_found(id))?;
        if visible(who, &row) {
            Ok(row)
        } else {
            Err(not_found(id))
        }
    }

    async fn job(&self, id: JobId, who: &Identity) -> Result<v1::Job, Status> {
        let row = self.row(id, who).await?;
        Ok(job_message(&row, self.live(id), true))
    }

    fn command(&self, cmd: Command) -> Result<(), Status> {
        self.engine.send(cmd).map_err(|_| Status::unavailable("the coordinator is stopping"))
    }
}

type EventStream = Pin<Box<dyn Stream<Item = Result<v1::JobEvent, Status>> + Send>>;

#[tonic::async_trait]
impl Jobs for JobsApi {
    async fn submit_job(
        &self,
        request: Request<v1::SubmitJobRequest>,
    ) -> Result<Response<v1::SubmitJobResponse>, Status> {
        let limits = self.limits.clone();
        let who = caller(&request);
        let req = request.into_inner();
        objective_bytes(&req, &limits)?;
        let mut job =
            tokio::task::spawn_blocking(move || validate_submission(req, &limits)).await.map_err(internal)??;
        job.owner = who.name.clone();
        objective_size(&job.spec.run.objective, &self.limits)?;
        let (tx, rx) = oneshot::channel();
        self.command(Command::Submit { job: Box::new(job), reply: tx })?;
        let id = rx.await.map_err(|_| Status::unavailable("the coordinator stopped before storing the job"))??;
        let job = self.job(id, &who).await?;
        Ok(Response::new(v1::SubmitJobResponse { job_id: format_job_id(id), job: Some(job) }))
    }

    async fn get_job(&self, request: Request<v1::GetJobRequest>) -> Result<Response<v1::Job>, Status> {
        let id = job_id(&request.get_ref().job_id)?;
        Ok(Response::new(self.job(id, &caller(&request)).await?))
    }

    type WatchJobStream = EventStream;

    async fn watch_job(&self, request: Request<v1::WatchJobRequest>) -> Result<Response<EventStream>, Status> {
        let id = job_id(&request.get_ref().job_id)?;
        let after = request.get_ref().after_sequence;
        let include_cluster = request.get_ref().include_cluster_events;
        // Subscribe before reading the store, so no event falls between the two.
        let mut live = self.shared.events.subscribe();
        self.row(id, &caller(&request)).await?;
        let slot = WatchSlot::take(&self.watchers, id, self.limits.max_watchers_per_job)?;
        let (tx, rx) = mpsc::channel::<Result<v1::JobEvent, Status>>(64);
        let reader = self.reader.clone();
        tokio::spawn(async move {
            let _slot = slot;
            let mut last = after;
            loop {
                // Stored events first (all of them, or everything a lagging subscription missed).
                let stored = match read(&reader, move |s| s.events_after(id, last, 256)).await {
                    Ok(v) => v,
                    Err(e) => {
                        let _ = tx.send(Err(e)).await;
                        return;
                    }
                };
                let more = stored.len() == 256;
                for (seq, bytes) in stored {
                    let Some(ev) = crate::wire::event_from_bytes(&bytes) else { continue };
                    if !include_cluster && ev.is_cluster_event() {
                        last = seq; // counted, not sent
                        continue;
                    }
                    let terminal = ev.is_terminal();
                    if tx.send(Ok(crate::wire::event_to_wire(&ev))).await.is_err() {
                        return;
                    }
                    last = seq;
                    if terminal {
                        return;
                    }
                }
                if more {
                    continue;
                }
                // A finished job whose events were all sent before `after`.
                match read(&reader, move |s| s.job(id)).await {
                    Ok(Some(row)) if row.state.is_terminal() => {
                        if read(&reader, move |s| s.last_event(id)).await.is_ok_and(|l| l <= last) {
                            return;
                        }
                        continue;
                    }
                    Ok(_) => {}
                    Err(e) => {
                        let _ = tx.send(Err(e)).await;
                        return;
                    }
                }
                loop {
                    // A client that went away frees its watcher slot now,
                    // not at the job's next event.
                    let next = tokio::select! {
                        r = live.recv() => r,
                        () = tx.closed() => return,
                    };
                    match next {
                        Ok(p) if p.job == id => {
                            if p.seq <= last {
                                continue;
                            }
                            if p.seq != last + 1 {
                                break; // a gap: read it from the store
                            }
                            if !include_cluster && p.event.is_cluster_event() {
                                last = p.seq; // counted, not sent
                                continue;
                            }
                            if tx.send(Ok(crate::wire::event_to_wire(&p.event))).await.is_err() {
                                return;
                            }
                            last = p.seq;
                            if p.terminal {
                                return;
                            }
                        }
                        Ok(_) => {}
                        Err(broadcast::error::RecvError::Lagged(_)) => break,
                        Err(broadcast::error::RecvError::Closed) => {
                            let _ = tx.send(Err(Status::unavailable("the coordinator is stopping"))).await;
                            return;
                        }
                    }
                }
            }
        });
        Ok(Response::new(Box::pin(ReceiverStream::new(rx))))
    }

    async fn get_result(&self, request: Request<v1::GetResultRequest>) -> Result<Response<v1::JobResult>, Status> {
        use prost::Message;
        let id = job_id(&request.get_ref().job_id)?;
        let include_stats = request.get_ref().include_stats;
        let who = caller(&request);
        let (row, best, points, geometry, stats) = read(&self.reader, move |s| {
            let Some(row) = s.job(id)?.filter(|row| visible(&who, row)) else { return Ok(None) };
            if v1::JobSpec::decode(row.spec.as_slice()).is_ok_and(|spec| spec.pareto.is_some()) {
                let front = s.front(id)?;
                return Ok(Some((row, None, s.points(id)?, s.geometry(id)?, Err(front))));
            }
            let best = match s.result(id)? {
                Some(r) => Some(r),
                None => {
                    // Best so far: the lowest cost over islands, ties to the lowest island.
                    let mut best: Option<crate::store::StoredBest> = None;
                    for b in s.bests(id)? {
                        if best.as_ref().is_none_or(|cur| b.cost < cur.cost) {
                            best = Some(b);
                        }
                    }
                    best
                }
            };
            let stats = if include_stats { s.stats(id)? } else { Vec::new() };
            Ok(Some((row, best, s.points(id)?, s.geometry(id)?, Ok(stats))))
        })
        .await?
        .ok_or_else(|| not_found(id))?;
        let stats = match stats {
            Ok(stats) => stats,
            Err(front) => return pareto_result(id, &row, front, points, geometry).map(Response::new),
        };
        let Some(best) = best else {
            return Err(Status::failed_precondition(format!(
                "job_id: {} has no result yet (no epoch has finished)",
                format_job_id(id)
            )));
        };
        let result = tokio::task::spawn_blocking(move || -> Result<v1::JobResult, Status> {
            let geometry = geometry.map(|g| v1::JobGeometry::decode(g.as_slice())).transpose().map_err(internal)?;
            let region = region_from_proto(&points_to_proto(&points), geometry.as_ref(), DuplicatePolicy::Refuse)
                .map_err(internal)?;
            let spec = v1::JobSpec::decode(row.spec.as_slice()).map_err(internal)?;
            let run = run_spec_from_job_spec(&spec).map_err(internal)?;
            // Stored members are in the numbering the job works in; the
            // reply is in the one submitted (its `points`).
            let (working, renumbering) = region.numbered(run.vertex_order).map_err(internal)?;
            let member = v1::Member::decode(best.member.as_slice()).map_err(internal)?;
            let mut individual = member_from_proto(&working, &member).map_err(internal)?;
            if let Some(r) = &renumbering {
                individual.tri = r.to_input(individual.tri, region.points()).map_err(internal)?;
            }
            Ok(v1::JobResult {
                cost: member.cost,
                island: best.island,
                mesh: Some(trivolve_proto::mesh_to_proto(&individual.tri)),
                mesh_domain: region.domain().and_then(trivolve_geom::Triangulation::domain).map(|d| v1::Domain {
                    segments: d.segments().iter().flatten().copied().collect(),
                    holes_xy: d.holes().iter().flat_map(|h| [h.x, h.y]).collect(),
                    ..v1::Domain::default()
                }),
                geometry,
                criteria: evaluate_all(&individual.tri)
                    .into_iter()
                    .map(|(c, value)| v1::CriterionValue { criterion: c.code().to_string(), value })
                    .collect(),
                objective: run.objective.to_string(),
                islands: island_stats(&stats)?,
                ..result_of(id, &row, &points, run.seed)
            })
        })
        .await
        .map_err(internal)??;
        Ok(Response::new(result))
    }

    async fn cancel_job(&self, request: Request<v1::CancelJobRequest>) -> Result<Response<v1::Job>, Status> {
        let id = job_id(&request.get_ref().job_id)?;
        let who = caller(&request);
        self.row(id, &who).await?;
        let (tx, rx) = oneshot::channel();
        self.command(Command::Cancel { id, reply: tx })?;
        match rx.await.map_err(|_| Status::unavailable("the coordinator is stopping"))? {
            Ok(()) => {
                tracing::info!(job = %format_job_id(id), by = %who.name, "job cancelled");
                Ok(Response::new(self.job(id, &who).await?))
            }
            Err(NotFound) => Err(not_found(id)),
        }
    }

    async fn list_jobs(&self, request: Request<v1::ListJobsRequest>) -> Result<Response<v1::ListJobsResponse>, Status> {
        let who = caller(&request);
        let owner = (!who.admin).then_some(who.name);
        let req = request.into_inner();
        let size = match req.page_size {
            0 => 50,
            n => n.min(1000) as usize,
        };
        let before = match req.page_token.as_str() {
            "" => None,
            t => Some(parse_job_id(t).ok_or_else(|| {
                Status::invalid_argument(format!(
                    "page_token: '{}' is not a token this coordinator gave",
                    crate::text::printable(t, ECHO_CHARS)
                ))
            })?),
        };
        let state = match crate::wire::state_from_wire(req.state) {
            _ if req.state == 0 => None, // UNSPECIFIED: every state
            Some(s) => Some(s),
            None => return Err(Status::invalid_argument(format!("state: unknown enum value {}", req.state))),
        };
        let mut rows = read(&self.reader, move |s| s.list_jobs(before, size + 1, state, owner.as_deref())).await?;
        let next = if rows.len() > size {
            rows.truncate(size);
            rows.last().map(|r| r.id.to_string()).unwrap_or_default()
        } else {
            String::new()
        };
        let jobs = rows.iter().map(|r| job_message(r, self.live(r.id), false)).collect();
        Ok(Response::new(v1::ListJobsResponse { jobs, next_page_token: next }))
    }

    async fn delete_job(
        &self,
        request: Request<v1::DeleteJobRequest>,
    ) -> Result<Response<v1::DeleteJobResponse>, Status> {
        let id = job_id(&request.get_ref().job_id)?;
        let who = caller(&request);
        self.row(id, &who).await?;
        let (tx, rx) = oneshot::channel();
        self.command(Command::Delete { id, reply: tx })?;
        rx.await.map_err(|_| Status::unavailable("the coordinator is stopping"))??;
        tracing::info!(job = %format_job_id(id), by = %who.name, "job deleted by its owner or an admin");
        Ok(Response::new(v1::DeleteJobResponse { job_id: format_job_id(id) }))
    }

    async fn list_workers(
        &self,
        request: Request<v1::ListWorkersRequest>,
    ) -> Result<Response<v1::ListWorkersResponse>, Status> {
        let who = caller(&request);
        let (tx, rx) = oneshot::channel();
        self.command(Command::Snapshot { reply: tx })?;
        let snap = rx.await.map_err(|_| Status::unavailable("the coordinator is stopping"))?;
        Ok(Response::new(workers_message(&snap, &who)))
    }
}

#[derive(Clone)]
struct ClusterApi {
    engine: std_mpsc::Sender<Command>,
    next_worker: Arc<AtomicU64>,
    heartbeat: Duration,
}

type CoordinatorStream = UnboundedReceiverStream<Result<v1::CoordinatorMessage, Status>>;

#[tonic::async_trait]
impl Cluster for ClusterApi {
    type AttachStream = CoordinatorStream;

    async fn attach(
        &self,
        request: Request<Streaming<v1::WorkerMessage>>,
    ) -> Result<Response<CoordinatorStream>, Status> {
        let peer = request.remote_addr();
        let mut inbound = request.into_inner();
        let first = tokio::time::timeout(Duration::from_secs(30), inbound.message())
            .await
            .map_err(|_| Status::deadline_exceeded("hello: a worker must say hello first"))??;
        let hello = match first.and_then(|m| m.msg) {
            Some(worker_message::Msg::Hello(h)) => h,
            _ => return Err(Status::invalid_argument("hello: the first message must be a hello")),
        };
        if hello.protocol_version != PROTOCOL_VERSION {
            return Err(Status::failed_precondition(format!(
                "hello.protocol_version: this coordinator speaks version {PROTOCOL_VERSION}, the worker {}",
                hello.protocol_version
            )));
        }
        if hello.threads == 0 {
            return Err(Status::invalid_argument("hello.threads: must be at least 1"));
        }
        if hello.name.len() > MAX_WORKER_NAME_BYTES {
            return Err(Status::invalid_argument(format!(
                "hello.name: {} bytes, at most {MAX_WORKER_NAME_BYTES}",
                hello.name.len()
            )));
        }
        let worker = self.next_worker.fetch_add(1, Ordering::Relaxed);
        let (tx, rx) = mpsc::unbounded_channel();
        let welcome =
            v1::Welcome { worker_id: format!("w-{worker}"), heartbeat_interval_ms: self.heartbeat.as_millis() as u64 };
        let _ = tx.send(Ok(v1::CoordinatorMessage { msg: Some(coordinator_message::Msg::Welcome(welcome)) }));
        // Shown in logs, progress events and snapshots: made printable once, here.
        let name = if hello.name.is_empty() {
            peer.map_or_else(|| "worker".into(), |a| a.to_string())
        } else {
            crate::text::printable(&hello.name, MAX_WORKER_NAME_BYTES)
        };
        self.engine
            .send(Command::Attached { worker, name, threads: hello.threads, tx })
            .map_err(|_| Status::unavailable("the coordinator is stopping"))?;
        let engine = self.engine.clone();
        tokio::spawn(async move {
            loop {
                match inbound.message().await {
                    Ok(Some(v1::WorkerMessage { msg: Some(msg) })) => {
                        let msg = crate::wire::from_worker_wire(msg);
                        if engine.send(Command::FromWorker { worker, msg }).is_err() {
                            return;
                        }
                    }
                    Ok(Some(_)) => {}
                    Ok(None) | Err(_) => break,
                }
            }
            let _ = engine.send(Command::Detached { worker });
        });
        Ok(Response::new(UnboundedReceiverStream::new(rx)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_criteria::Objective;
    use trivolve_evolve::RunSpec;
    use trivolve_geom::generate;
    use trivolve_proto::job_spec_from_run_spec;

    fn answered(status: Status) -> Status {
        let mut response = http::Response::new(());
        status.add_header(response.headers_mut()).unwrap();
        Status::from_header_map(name_the_message_limit(response, 1 << 20).headers()).unwrap()
    }

    #[test]
    fn a_request_that_is_not_protobuf_is_answered_invalid_argument() {
        let s = answered(Status::internal("failed to decode Protobuf message: invalid wire type value: 7"));
        assert_eq!(s.code(), tonic::Code::InvalidArgument);
        assert!(s.message().starts_with("malformed request: failed to decode"), "{}", s.message());
        // Other internal errors stay what they are.
        assert_eq!(answered(Status::internal("the engine stopped")).code(), tonic::Code::Internal);
        let big = answered(Status::out_of_range("decoded message length too large: 9 > 1"));
        assert_eq!(big.code(), tonic::Code::ResourceExhausted);
        assert!(big.message().contains("--max-message-mib"));
    }

    #[test]
    fn an_error_reply_echoes_at_most_a_little_of_the_input() {
        let s = job_id(&"x".repeat(1 << 20)).unwrap_err();
        assert!(s.message().len() < 200, "{} bytes", s.message().len());
        assert!(s.message().starts_with("job_id: 'xxx"), "{}", s.message());
        let long: Status = FieldError::new("spec.objective", "y".repeat(1 << 20)).into();
        assert!(long.message().len() < 4100, "{} bytes", long.message().len());
    }

    fn request(n: usize) -> v1::SubmitJobRequest {
        let pts = generate::uniform(n, 3);
        v1::SubmitJobRequest {
            points: Some(points_to_proto(&pts)),
            spec: Some(job_spec_from_run_spec(&RunSpec::paper(Objective::parse("mw").unwrap(), 1))),
            merge_duplicates: false,
            name: String::new(),
            geometry: None,
        }
    }

    #[test]
    fn limits_are_refused_naming_the_field() {
        let limits =
            Limits { max_points: 10, max_population: 20, max_islands: 2, max_generations: 50, ..Limits::default() };
        let e = validate_submission(request(11), &limits).err().unwrap();
        assert_eq!(e.field, "points.xy");
        assert!(e.reason.ends_with("at most 10 (--max-points)"), "{}", e.reason);
        assert_eq!(validate_submission(request(10), &limits).err().unwrap().field, "spec.evolve.population");
        let mut r = request(10);
        r.spec.as_mut().unwrap().evolve.as_mut().unwrap().population = Some(20);
        assert_eq!(validate_submission(r.clone(), &limits).err().unwrap().field, "spec.termination.generations");
        r.spec.as_mut().unwrap().termination.as_mut().unwrap().generations = Some(50);
        validate_submission(r.clone(), &limits).unwrap();
        r.spec.as_mut().unwrap().archipelago.as_mut().unwrap().islands = Some(3);
        let e = validate_submission(r.clone(), &limits).err().unwrap();
        assert_eq!(e.field, "spec.archipelago.islands");
        assert!(e.reason.ends_with("at most 2 (--max-islands)"), "{}", e.reason);
        let small = Limits { max_message_bytes: 1000, ..Limits::default() };
        assert_eq!(validate_submission(request(100), &small).err().unwrap().field, "spec.evolve.population");
        let mut r = request(10);
        r.name = "x".repeat(300);
        assert_eq!(validate_submission(r, &Limits::default()).err().unwrap().field, "name");
    }

    #[test]
    fn a_pareto_job_is_checked_and_accepted_as_a_front_not_one_objective() {
        let term = |c: &str| v1::Term { criterion: c.into(), ..Default::default() };
        let with = |criteria: Vec<v1::Term>| {
            let mut r = request(10);
            r.spec.as_mut().unwrap().pareto = Some(v1::Pareto { criteria, selection: 2 });
            validate_submission(r, &Limits::default())
        };
        let e = with(vec![term("mw")]).err().unwrap();
        assert_eq!(e.field, "spec.pareto.criteria");
        assert!(e.reason.contains("2 to 4 criteria"), "{e}");
        let job = with(vec![term("mw"), term("mamis")]).ok().unwrap();
        let pareto = job.spec.pareto.expect("a Pareto job");
        assert_eq!(pareto.terms.iter().map(ToString::to_string).collect::<Vec<_>>(), ["mw", "mamis"]);
        assert_eq!(pareto.selection, trivolve_evolve::pareto::Selection::Hypervolume);
        // A rule on one best cost is refused by its field.
        let mut r = request(10);
        let spec = r.spec.as_mut().unwrap();
        spec.pareto = Some(v1::Pareto { criteria: vec![term("mw"), term("mamis")], selection: 0 });
        spec.termination.get_or_insert_with(Default::default).target = Some(1.0);
        let e = validate_submission(r, &Limits::default()).err().unwrap();
        assert_eq!(e.field, "spec.termination.target");
        // The same request without the field is a job of one objective, as before it existed.
        assert_eq!(validate_submission(request(10), &Limits::default()).ok().unwrap().spec.pareto, None);
    }
}
