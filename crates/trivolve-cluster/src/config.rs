//! What an operator sets: the coordinator's address, data directory, timings
//! and job limits, and a worker's coordinator, threads and identity.
//!
//! None of these changes a job's result: they decide where and when islands
//! run, never what they compute.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// The bounds every job and client must respect. A job outside them is
/// refused with INVALID_ARGUMENT naming the field, the limit and the
/// `trivolve coordinator` flag that raises it; a full queue or a job with too
/// many watchers is refused with RESOURCE_EXHAUSTED, named the same way.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Distinct points per job.
    pub max_points: usize,
    /// Members per island (`evolve.population`).
    pub max_population: usize,
    /// Islands per job (`archipelago.islands`).
    pub max_islands: usize,
    /// `termination.generations`.
    pub max_generations: u64,
    /// A job running longer than this (wall time) ends with its best member
    /// so far (SUCCEEDED, stop reason WALL_TIME_LIMIT); `None`: no bound.
    pub max_job_time: Option<Duration>,
    /// Jobs waiting for a running slot (`CoordinatorConfig::max_running_jobs`);
    /// a submission beyond it is refused.
    pub max_queued_jobs: usize,
    /// Concurrent `WatchJob` streams per job.
    pub max_watchers_per_job: usize,
    /// A job's objective (text or structure), encoded.
    pub max_objective_bytes: usize,
    /// Terms of a job's objective.
    pub max_objective_terms: usize,
    /// Vertices of all region polygons of a job's objective.
    pub max_region_vertices: usize,
    /// The largest gRPC message either side accepts. A job whose island
    /// checkpoint would not fit (estimated from points and population) is refused.
    pub max_message_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_points: 200_000,
            max_population: 1_000,
            max_islands: 1_024,
            max_generations: 10_000_000,
            max_job_time: Some(Duration::from_secs(24 * 3600)),
            max_queued_jobs: 1_000,
            max_watchers_per_job: 64,
            max_objective_bytes: 64 << 10,
            max_objective_terms: 64,
            max_region_vertices: 10_000,
            max_message_bytes: 256 << 20,
        }
    }
}

/// How a coordinator runs.
#[derive(Clone, Debug)]
pub struct CoordinatorConfig {
    /// Where to serve gRPC (port 0: any free port).
    pub listen: SocketAddr,
    /// Where the SQLite database (`trivolve.db`, WAL) lives; created if missing.
    pub data_dir: PathBuf,
    /// Start on an empty store when the one in `data_dir` is damaged or lost
    /// (its files are renamed aside); otherwise such a store is refused.
    pub reset_store: bool,
    /// How often workers send heartbeats (told to them in `Welcome`).
    pub heartbeat_interval: Duration,
    /// A worker silent for this long loses its islands.
    pub heartbeat_timeout: Duration,
    /// An island epoch not answered within this (times the epochs its task
    /// runs, replays included, times the turns it may wait for one of the
    /// worker's threads) loses the worker its islands.
    pub epoch_deadline: Duration,
    /// Islands return a checkpoint every this many epochs.
    pub checkpoint_interval: u64,
    /// Jobs running at once; the others wait in submission order.
    pub max_running_jobs: usize,
    /// Times an island's epoch may be lost with its worker (or refused by
    /// it) before the job fails; bounds the damage of a job that kills workers.
    pub max_attempts: u32,
    /// Finished jobs keep their bulky data (statistics, events, island
    /// bests) this long; then only their row, spec, points, result and final
    /// event (see `Store::prune_finished`).
    pub retain_finished: Duration,
    /// The most threads a worker is believed to have (`Hello.threads` above
    /// it counts as this many), so that a worker claiming more cannot attract
    /// every island; within it, a worker is given only the share its measured
    /// throughput supports (module `placement`).
    pub max_worker_threads: u32,
    /// The largest value (a checkpoint, a spec, a job's points, a row) the
    /// engine writes to the store: SQLite's `SQLITE_LIMIT_LENGTH`; `None`:
    /// SQLite's own (1e9 bytes), which only a `--max-message-mib` above it
    /// can reach. A job that needs a larger value fails (or its submission is
    /// refused with RESOURCE_EXHAUSTED); the coordinator goes on. Tests lower
    /// it to provoke exactly that.
    pub store_max_value_bytes: Option<u32>,
    /// Bearer tokens the `Jobs` service accepts; empty: no client authentication.
    pub client_tokens: Vec<crate::auth::Token>,
    /// Bearer tokens the `Cluster` service accepts; empty: no worker authentication.
    pub worker_tokens: Vec<crate::auth::Token>,
    /// Serve a non-loopback address without client or worker tokens (see
    /// [`crate::auth::open_access`]); without it such a coordinator refuses to start.
    pub insecure: bool,
    /// Serve TLS with this identity (clients and workers then dial `https://`).
    pub tls: Option<crate::TlsIdentity>,
    /// The bounds on what a client may submit (refused with INVALID_ARGUMENT beyond them).
    pub limits: Limits,
    /// Where to serve Prometheus metrics over HTTP (module `metrics`); `None`: nowhere.
    pub metrics: Option<SocketAddr>,
    /// A test hook for the building of jobs' seeded members; `None` in use.
    #[cfg(feature = "fault-injection")]
    pub seeds_fault: Option<crate::fault::SeedsFault>,
    /// Test hook: the clock jobs' running time is read from, for their
    /// time limits (`None`: the wall clock).
    #[cfg(feature = "fault-injection")]
    pub job_clock: Option<crate::fault::JobClock>,
}

impl CoordinatorConfig {
    /// Defaults for a coordinator on `listen` with its database in `data_dir`.
    pub fn new(listen: SocketAddr, data_dir: impl Into<PathBuf>) -> Self {
        CoordinatorConfig {
            listen,
            data_dir: data_dir.into(),
            reset_store: false,
            heartbeat_interval: Duration::from_secs(2),
            heartbeat_timeout: Duration::from_secs(10),
            epoch_deadline: Duration::from_secs(600),
            checkpoint_interval: 5,
            max_running_jobs: 16,
            max_attempts: 5,
            max_worker_threads: 256,
            retain_finished: Duration::from_secs(7 * 24 * 3600),
            store_max_value_bytes: None,
            client_tokens: Vec::new(),
            worker_tokens: Vec::new(),
            insecure: false,
            tls: None,
            limits: Limits::default(),
            metrics: None,
            #[cfg(feature = "fault-injection")]
            seeds_fault: None,
            #[cfg(feature = "fault-injection")]
            job_clock: None,
        }
    }
}

impl CoordinatorConfig {
    /// What the building of a job's seeded members runs first: the test
    /// hook `seeds_fault` when one is set (feature `fault-injection`),
    /// nothing otherwise.
    pub(crate) fn seeds_hook(&self) -> impl FnOnce() + Send + 'static {
        #[cfg(feature = "fault-injection")]
        let fault = self.seeds_fault.clone();
        move || {
            #[cfg(feature = "fault-injection")]
            if let Some(fault) = fault {
                fault.fire();
            }
        }
    }
}

/// How a worker runs.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// The coordinator's URL, e.g. `http://127.0.0.1:7070`.
    pub coordinator: String,
    /// Threads of the worker's pool (islands and members run on them); 0: all cores.
    pub threads: usize,
    /// For logs and progress (host name, pod name).
    pub name: String,
    /// The worker token sent to the coordinator (`None`: a coordinator without worker tokens).
    pub token: Option<String>,
    /// The CA certificate (PEM) to trust for an `https://` coordinator;
    /// `None`: the system's roots.
    pub ca_pem: Option<Vec<u8>>,
    /// Send the token over plaintext `http://` to a non-loopback address
    /// (a private network; see [`crate::tls::check_url`]).
    pub allow_plaintext: bool,
    /// The largest gRPC message the worker accepts or sends, in bytes (the coordinator's limit by
    /// default: 256 MiB).
    pub max_message_bytes: usize,
    /// Delays between reconnection attempts grow from `reconnect_min` to `reconnect_max`.
    pub reconnect_min: Duration,
    /// The longest delay between reconnection attempts.
    pub reconnect_max: Duration,
    /// A test hook: the worker misbehaves on purpose; `None` in use.
    #[cfg(feature = "fault-injection")]
    pub fault: Option<crate::fault::Fault>,
    /// Where to serve Prometheus metrics and `/healthz`, `/readyz` over HTTP; `None`: nowhere.
    pub metrics: Option<SocketAddr>,
}

impl WorkerConfig {
    pub(crate) fn dial(&self) -> crate::tls::Dial<'_> {
        crate::tls::Dial {
            ca_pem: self.ca_pem.as_deref(),
            token: self.token.is_some(),
            allow_plaintext: self.allow_plaintext,
        }
    }

    /// A worker of `coordinator` (its URL) with the defaults: all cores, no token, the system's
    /// roots, 256 MiB messages, reconnections from 100 ms up to 5 s apart.
    pub fn new(coordinator: impl Into<String>) -> Self {
        WorkerConfig {
            coordinator: coordinator.into(),
            threads: 0,
            name: String::from("worker"),
            token: None,
            ca_pem: None,
            allow_plaintext: false,
            max_message_bytes: Limits::default().max_message_bytes,
            reconnect_min: Duration::from_millis(100),
            reconnect_max: Duration::from_secs(5),
            #[cfg(feature = "fault-injection")]
            fault: None,
            metrics: None,
        }
    }
}
