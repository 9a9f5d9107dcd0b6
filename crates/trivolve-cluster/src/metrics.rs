//! Prometheus metrics of a coordinator and of a worker, and the small HTTP
//! endpoint that serves them (`--metrics ADDR`):
//!
//! - `GET /metrics`: the Prometheus text format (version 0.0.4);
//! - `GET /healthz`: 200 while the process serves (a liveness probe);
//! - `GET /readyz`: 200 when the process can do its work (a coordinator:
//!   always; a worker: while it is attached to a coordinator), 503 otherwise.
//!
//! Two kinds of values: events counted where they happen (epochs answered
//! and their latency, migrants, bytes sent), by one-line hooks in the engine
//! and the worker that only touch atomics; and state read when scraped (jobs
//! by state from the store, workers and their islands from the engine, what a
//! worker holds), so nothing is kept twice. Metrics never reach a job's
//! numbers, and a failing scrape never disturbs the cluster.
//!
//! [`check_http`] is the other side of `/healthz` for `trivolve health`.

use std::convert::Infallible;
use std::fmt;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use http_body_util::{BodyExt, Empty, Full};
use hyper::body::{Bytes, Incoming};
use hyper::{Method, Request, Response, StatusCode};
use hyper_util::rt::{TokioIo, TokioTimer};
use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeMetric};
use prometheus_client::metrics::counter::{ConstCounter, Counter};
use prometheus_client::metrics::gauge::ConstGauge;
use prometheus_client::metrics::histogram::{exponential_buckets, Histogram};
use prometheus_client::metrics::MetricType;
use prometheus_client::registry::{Registry, Unit};
use trivolve_evolve::EpochOutcome;
use trivolve_proto::v1::{self, worker_message};

use crate::engine::Snapshot;
use crate::job::JobState;
use crate::ClusterError;

/// Epoch latency buckets: 1 ms doubling to about 9 minutes.
fn latency_buckets() -> impl Iterator<Item = f64> {
    exponential_buckets(0.001, 2.0, 20)
}

/// What the coordinator's engine counts as it goes.
#[derive(Debug)]
pub(crate) struct CoordinatorMetrics {
    island_epochs: Counter,
    epoch_seconds: Histogram,
    job_epochs: Counter,
    migrants: Counter,
    sent_bytes: Counter,
    received_bytes: Counter,
    received_checkpoint_bytes: Counter,
    workers_lost: Counter,
}

impl Default for CoordinatorMetrics {
    fn default() -> Self {
        CoordinatorMetrics {
            island_epochs: Counter::default(),
            epoch_seconds: Histogram::new(latency_buckets()),
            job_epochs: Counter::default(),
            migrants: Counter::default(),
            sent_bytes: Counter::default(),
            received_bytes: Counter::default(),
            received_checkpoint_bytes: Counter::default(),
            workers_lost: Counter::default(),
        }
    }
}

impl CoordinatorMetrics {
    /// An island epoch answered `round_trip` after it was sent, in a message
    /// of `bytes`, `checkpoint_bytes` of them the island's checkpoint.
    pub(crate) fn island_epoch(&self, round_trip: Duration, bytes: u64, checkpoint_bytes: u64) {
        self.island_epochs.inc();
        self.epoch_seconds.observe(round_trip.as_secs_f64());
        self.received_bytes.inc_by(bytes);
        self.received_checkpoint_bytes.inc_by(checkpoint_bytes);
    }

    /// A job epoch finished, with this outcome.
    pub(crate) fn job_epoch(&self, outcome: &EpochOutcome) {
        self.job_epochs.inc();
        if let EpochOutcome::Continue { immigrants } = outcome {
            self.migrants.inc_by(immigrants.iter().map(|picks| picks.len() as u64).sum());
        }
    }

    /// A message of `bytes` (encoded) went down a worker's stream.
    pub(crate) fn sent(&self, bytes: usize) {
        self.sent_bytes.inc_by(bytes as u64);
    }

    pub(crate) fn worker_lost(&self) {
        self.workers_lost.inc();
    }

    fn register(&self, r: &mut Registry) {
        r.register(
            "trivolve_coordinator_island_epochs",
            "Island epochs answered by workers",
            self.island_epochs.clone(),
        );
        r.register_with_unit(
            "trivolve_coordinator_island_epoch",
            "Time from sending an island epoch to receiving its answer (replays included)",
            Unit::Seconds,
            self.epoch_seconds.clone(),
        );
        r.register(
            "trivolve_coordinator_job_epochs",
            "Job epochs finished (every island reported)",
            self.job_epochs.clone(),
        );
        r.register(
            "trivolve_coordinator_migrants",
            "Elites sent to other islands at epoch boundaries",
            self.migrants.clone(),
        );
        r.register_with_unit(
            "trivolve_coordinator_sent",
            "Encoded bytes sent to workers",
            Unit::Bytes,
            self.sent_bytes.clone(),
        );
        r.register_with_unit(
            "trivolve_coordinator_received",
            "Encoded bytes of the epoch answers received from workers",
            Unit::Bytes,
            self.received_bytes.clone(),
        );
        r.register_with_unit(
            "trivolve_coordinator_received_checkpoints",
            "Encoded bytes of the island checkpoints in the epoch answers received (part of received)",
            Unit::Bytes,
            self.received_checkpoint_bytes.clone(),
        );
        r.register(
            "trivolve_coordinator_workers_lost",
            "Workers dropped (stream closed, silent, late)",
            self.workers_lost.clone(),
        );
    }
}

/// What a worker counts as it goes.
#[derive(Debug)]
pub(crate) struct WorkerMetrics {
    compute_seconds: Histogram,
    sent_bytes: Counter,
}

impl Default for WorkerMetrics {
    fn default() -> Self {
        WorkerMetrics { compute_seconds: Histogram::new(latency_buckets()), sent_bytes: Counter::default() }
    }
}

impl WorkerMetrics {
    /// A message about to go to the coordinator.
    pub(crate) fn sending(&self, msg: &v1::WorkerMessage) {
        use prost::Message;
        self.sent_bytes.inc_by(msg.encoded_len() as u64);
        if let Some(worker_message::Msg::EpochDone(done)) = &msg.msg {
            self.compute_seconds.observe(Duration::from_micros(done.elapsed_us).as_secs_f64());
        }
    }

    fn register(&self, r: &mut Registry) {
        r.register_with_unit(
            "trivolve_worker_epoch_compute",
            "Time an island epoch evolved on this worker (as reported to the coordinator)",
            Unit::Seconds,
            self.compute_seconds.clone(),
        );
        r.register_with_unit(
            "trivolve_worker_sent",
            "Encoded bytes of the epoch answers and failures sent to the coordinator",
            Unit::Bytes,
            self.sent_bytes.clone(),
        );
    }
}

/// A worker's state, read at scrape time.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WorkerSample {
    pub connected: bool,
    pub threads: usize,
    pub busy: u32,
    pub islands_held: usize,
    pub jobs_held: usize,
    pub sessions: u64,
    pub epochs: u64,
    pub restores: u64,
    pub replays: u64,
}

/// The coordinator's state, read at scrape time.
#[derive(Clone, Debug, Default)]
pub(crate) struct CoordinatorSample {
    /// Jobs per state, from the store (`None`: the store could not be read).
    pub jobs: Option<Vec<(JobState, u64)>>,
    pub engine: Snapshot,
}

type Sampler<T> = Box<dyn Fn() -> T + Send + Sync>;

/// Encodes a value read at scrape time.
struct Scraped<T>(Sampler<T>);

impl<T> fmt::Debug for Scraped<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Scraped")
    }
}

fn gauge(e: &mut DescriptorEncoder, name: &str, help: &str, v: i64) -> fmt::Result {
    ConstGauge::new(v).encode(e.encode_descriptor(name, help, None, MetricType::Gauge)?)
}

fn counter(e: &mut DescriptorEncoder, name: &str, help: &str, v: u64) -> fmt::Result {
    ConstCounter::new(v).encode(e.encode_descriptor(name, help, None, MetricType::Counter)?)
}

impl Collector for Scraped<WorkerSample> {
    fn encode(&self, mut e: DescriptorEncoder) -> fmt::Result {
        let s = (self.0)();
        gauge(&mut e, "trivolve_worker_connected", "1 while attached to a coordinator", i64::from(s.connected))?;
        gauge(&mut e, "trivolve_worker_threads", "Threads of the island pool", s.threads as i64)?;
        gauge(&mut e, "trivolve_worker_busy", "Island epochs running or waiting for a thread", i64::from(s.busy))?;
        gauge(&mut e, "trivolve_worker_islands_held", "Islands in memory between epochs", s.islands_held as i64)?;
        gauge(&mut e, "trivolve_worker_jobs_held", "Jobs whose points this worker holds", s.jobs_held as i64)?;
        counter(&mut e, "trivolve_worker_sessions", "Connections made to the coordinator", s.sessions)?;
        counter(&mut e, "trivolve_worker_island_epochs", "Island epochs answered (replays not counted)", s.epochs)?;
        counter(&mut e, "trivolve_worker_restores", "Islands restored from a checkpoint", s.restores)?;
        counter(&mut e, "trivolve_worker_replays", "Epochs replayed after a fresh start or a restore", s.replays)
    }
}

impl Collector for Scraped<CoordinatorSample> {
    fn encode(&self, mut e: DescriptorEncoder) -> fmt::Result {
        let s = (self.0)();
        if let Some(jobs) = &s.jobs {
            let mut m = e.encode_descriptor("trivolve_coordinator_jobs", "Jobs by state", None, MetricType::Gauge)?;
            // Labelled with the names `trivolve jobs` shows.
            for state in JobState::ALL {
                let label = state.name();
                let n = jobs.iter().find(|(st, _)| *st == state).map_or(0, |(_, n)| *n);
                ConstGauge::new(n as i64).encode(m.encode_family(&[("state", label)])?)?;
            }
        }
        let workers = &s.engine.workers;
        let islands: usize = workers.iter().map(|w| w.islands.len()).sum();
        gauge(&mut e, "trivolve_coordinator_workers_connected", "Workers attached now", workers.len() as i64)?;
        gauge(&mut e, "trivolve_coordinator_islands_running", "Islands assigned to a worker now", islands as i64)?;
        let mut m = e.encode_descriptor(
            "trivolve_coordinator_worker_islands",
            "Islands assigned to each attached worker, by its name",
            None,
            MetricType::Gauge,
        )?;
        for w in workers {
            let id = w.id.to_string();
            ConstGauge::new(w.islands.len() as i64)
                .encode(m.encode_family(&[("worker", w.name.as_str()), ("session", id.as_str())])?)?;
        }
        Ok(())
    }
}

/// What an endpoint serves.
struct Exposition {
    registry: Registry,
    ready: Sampler<bool>,
}

/// Serves a coordinator's metrics on `addr` (on `runtime`); returns the bound address.
pub(crate) fn serve_coordinator(
    runtime: &tokio::runtime::Handle,
    addr: SocketAddr,
    counted: &CoordinatorMetrics,
    sample: impl Fn() -> CoordinatorSample + Send + Sync + 'static,
) -> Result<SocketAddr, ClusterError> {
    let mut registry = Registry::default();
    counted.register(&mut registry);
    registry.register_collector(Box::new(Scraped(Box::new(sample))));
    serve(runtime, addr, Exposition { registry, ready: Box::new(|| true) })
}

/// Serves a worker's metrics on `addr` (on `runtime`); returns the bound address.
pub(crate) fn serve_worker(
    runtime: &tokio::runtime::Handle,
    addr: SocketAddr,
    counted: &WorkerMetrics,
    sample: impl Fn() -> WorkerSample + Send + Sync + 'static,
) -> Result<SocketAddr, ClusterError> {
    let sample: Arc<dyn Fn() -> WorkerSample + Send + Sync> = Arc::new(sample);
    let mut registry = Registry::default();
    counted.register(&mut registry);
    let for_registry = sample.clone();
    registry.register_collector(Box::new(Scraped(Box::new(move || for_registry()))));
    let ready = Box::new(move || sample().connected);
    serve(runtime, addr, Exposition { registry, ready })
}

fn serve(runtime: &tokio::runtime::Handle, addr: SocketAddr, e: Exposition) -> Result<SocketAddr, ClusterError> {
    let listener = runtime
        .block_on(tokio::net::TcpListener::bind(addr))
        .map_err(|source| ClusterError::Listen { addr, source })?;
    let bound = listener.local_addr().map_err(|source| ClusterError::Listen { addr, source })?;
    let e = Arc::new(e);
    runtime.spawn(async move {
        loop {
            let stream = match listener.accept().await {
                Ok((s, _)) => s,
                Err(err) => {
                    // Out of file descriptors and the like: wait instead of spinning.
                    tracing::warn!(error = %err, "metrics endpoint: accept failed");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            };
            let e = e.clone();
            tokio::spawn(async move {
                let service = hyper::service::service_fn(move |req| answer(e.clone(), req));
                let _ = hyper::server::conn::http1::Builder::new()
                    .timer(TokioTimer::new())
                    .header_read_timeout(Duration::from_secs(10))
                    .serve_connection(TokioIo::new(stream), service)
                    .await;
            });
        }
    });
    tracing::info!(addr = %bound, "metrics on http://{bound}/metrics");
    Ok(bound)
}

fn text(status: StatusCode, content_type: &str, body: String) -> Response<Full<Bytes>> {
    let mut r = Response::new(Full::new(Bytes::from(body)));
    *r.status_mut() = status;
    if let Ok(v) = hyper::header::HeaderValue::from_str(content_type) {
        r.headers_mut().insert(hyper::header::CONTENT_TYPE, v);
    }
    r
}

async fn answer(e: Arc<Exposition>, req: Request<Incoming>) -> Result<Response<Full<Bytes>>, Infallible> {
    const PLAIN: &str = "text/plain; charset=utf-8";
    if req.method() != Method::GET {
        return Ok(text(StatusCode::METHOD_NOT_ALLOWED, PLAIN, "only GET\n".into()));
    }
    let r = match req.uri().path() {
        "/metrics" => {
            // Sampling reads the store and waits for the engine: off the async threads.
            let encoded = tokio::task::spawn_blocking(move || {
                let mut s = String::new();
                prometheus_client::encoding::prometheus_text::encode(&mut s, &e.registry).map(|()| s)
            })
            .await;
            match encoded {
                Ok(Ok(body)) => text(StatusCode::OK, prometheus_client::encoding::prometheus_text::CONTENT_TYPE, body),
                _ => text(StatusCode::INTERNAL_SERVER_ERROR, PLAIN, "the metrics could not be encoded\n".into()),
            }
        }
        "/healthz" => text(StatusCode::OK, PLAIN, "ok\n".into()),
        "/readyz" => {
            let ready = tokio::task::spawn_blocking(move || (e.ready)()).await.unwrap_or(false);
            if ready {
                text(StatusCode::OK, PLAIN, "ready\n".into())
            } else {
                text(StatusCode::SERVICE_UNAVAILABLE, PLAIN, "not ready\n".into())
            }
        }
        _ => text(StatusCode::NOT_FOUND, PLAIN, "GET /metrics, /healthz or /readyz\n".into()),
    };
    Ok(r)
}

/// GETs `url` (`http://HOST:PORT/PATH`) and returns the body if the status is
/// 200; the error says what went wrong. For `trivolve health` and tests.
pub fn check_http(url: &str, timeout: Duration) -> Result<String, HttpCheckError> {
    let at = || url.to_string();
    let uri: hyper::Uri = url.parse().map_err(|source| HttpCheckError::NotAUrl { url: at(), source })?;
    if uri.scheme_str() != Some("http") {
        return Err(HttpCheckError::NotHttp { url: at() });
    }
    let host = uri.host().ok_or_else(|| HttpCheckError::NoHost { url: at() })?.to_string();
    let port = uri.port_u16().unwrap_or(80);
    let path = uri.path_and_query().map_or("/", |p| p.as_str()).to_string();
    let runtime =
        tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(HttpCheckError::Runtime)?;
    let fetch = async {
        let stream = tokio::net::TcpStream::connect((host.as_str(), port))
            .await
            .map_err(|source| HttpCheckError::Connect { url: at(), source })?;
        let (mut sender, conn) = hyper::client::conn::http1::handshake(TokioIo::new(stream))
            .await
            .map_err(|source| HttpCheckError::Http { url: at(), source })?;
        tokio::spawn(conn);
        let req = Request::get(path)
            .header(hyper::header::HOST, format!("{host}:{port}"))
            .body(Empty::<Bytes>::new())
            .map_err(|source| HttpCheckError::Request { url: at(), source })?;
        let resp = sender.send_request(req).await.map_err(|source| HttpCheckError::Http { url: at(), source })?;
        let status = resp.status();
        let body =
            resp.into_body().collect().await.map_err(|source| HttpCheckError::Http { url: at(), source })?.to_bytes();
        let body = String::from_utf8_lossy(&body).into_owned();
        if status == StatusCode::OK {
            Ok(body)
        } else {
            Err(HttpCheckError::Status { url: at(), status, body: body.trim().to_string() })
        }
    };
    runtime.block_on(async {
        tokio::time::timeout(timeout, fetch).await.map_err(|_| HttpCheckError::Timeout { url: at(), timeout })?
    })
}

/// Why [`check_http`] got no 200 answer.
#[derive(Debug, thiserror::Error)]
pub enum HttpCheckError {
    /// The text does not parse as a URL.
    #[error("{url}: not a URL: {source}")]
    NotAUrl {
        /// The URL as given.
        url: String,
        /// The parser's error.
        source: hyper::http::uri::InvalidUri,
    },
    /// The URL is not `http://` (the probe speaks plain HTTP only).
    #[error("{url}: only http:// URLs")]
    NotHttp {
        /// The URL as given.
        url: String,
    },
    /// The URL names no host.
    #[error("{url}: no host")]
    NoHost {
        /// The URL as given.
        url: String,
    },
    /// The probe's runtime could not start.
    #[error("cannot start the runtime: {0}")]
    Runtime(#[source] std::io::Error),
    /// No TCP connection could be made.
    #[error("{url}: cannot connect: {source}")]
    Connect {
        /// The URL as given.
        url: String,
        /// The socket's error.
        source: std::io::Error,
    },
    /// The HTTP exchange failed.
    #[error("{url}: {source}")]
    Http {
        /// The URL as given.
        url: String,
        /// hyper's error.
        source: hyper::Error,
    },
    /// The request could not be built.
    #[error("{url}: {source}")]
    Request {
        /// The URL as given.
        url: String,
        /// The builder's error.
        source: hyper::http::Error,
    },
    /// An answer other than 200 (`status`), with its body.
    #[error("{url}: {status}: {body}")]
    Status {
        /// The URL as given.
        url: String,
        /// The status answered.
        status: StatusCode,
        /// The answer's body, trimmed.
        body: String,
    },
    /// No answer came within the timeout.
    #[error("{url}: no answer within {timeout:?}")]
    Timeout {
        /// The URL as given.
        url: String,
        /// How long the probe waited.
        timeout: Duration,
    },
}
