//! `trivolve coordinator`: the cluster's coordinator. Keeps jobs in a SQLite
//! database under `--data-dir`, drives their islands on the workers that
//! attach, and serves the Jobs API, health checking and reflection on one
//! address. Stopped (Ctrl-C, SIGTERM, or killed), it loses no accepted job:
//! started again on the same directory, it resumes every running one.
//! With `--ui ADDR` it also serves the web dashboard (`trivolve-dashboard`),
//! which calls this coordinator's Jobs API with each person's own token.

use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

use trivolve_cluster::{Coordinator, CoordinatorConfig, TlsIdentity};
use trivolve_dashboard::{Dashboard, DashboardConfig, ServeTls};

use super::cluster::{init_logging, read_pem_file, read_token_file, seconds, LogFormat};
use crate::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address to serve on (port 0: any free port; the URL is printed).
    #[arg(long, default_value = "127.0.0.1:7070")]
    pub listen: SocketAddr,
    /// Directory of the job database (created if missing).
    #[arg(long)]
    pub data_dir: PathBuf,
    /// Start on an empty store when the one in --data-dir is damaged, or its
    /// database emptied or missing (refused otherwise). The old files are
    /// renamed aside (`trivolve.db.reset-<unix ms>`), not deleted.
    #[arg(long)]
    pub reset_store: bool,
    /// Islands send a checkpoint every this many epochs.
    #[arg(long, default_value_t = 5)]
    pub checkpoint_interval: u64,
    /// Seconds between worker heartbeats.
    #[arg(long, default_value_t = 2.0)]
    pub heartbeat_interval: f64,
    /// A worker silent this many seconds loses its islands.
    #[arg(long, default_value_t = 10.0)]
    pub heartbeat_timeout: f64,
    /// An island epoch unanswered this many seconds (scaled by replayed epochs
    /// and by the islands queued on its worker) loses the worker its islands.
    #[arg(long, default_value_t = 600.0)]
    pub epoch_deadline: f64,
    /// Days a finished job keeps its per-generation statistics, events and
    /// island bests; after that only its result, spec, points and final
    /// state remain (`result` still works, `--plot`/`--report` no longer).
    #[arg(long, default_value_t = 7.0, value_name = "DAYS")]
    pub retain_finished: f64,
    /// The most threads a worker is believed to have when islands are
    /// assigned (a worker claiming more counts as this many).
    #[arg(long, default_value_t = 256)]
    pub max_worker_threads: u32,
    /// Jobs running at once (the others wait in submission order).
    #[arg(long, default_value_t = 16)]
    pub max_running_jobs: usize,
    /// Refuse jobs with more distinct points.
    #[arg(long, default_value_t = 200_000)]
    pub max_points: usize,
    /// Refuse jobs with a larger population.
    #[arg(long, default_value_t = 1_000)]
    pub max_population: usize,
    /// Refuse jobs with more islands.
    #[arg(long, default_value_t = 1_024)]
    pub max_islands: usize,
    /// Refuse jobs with more generations.
    #[arg(long, default_value_t = 10_000_000)]
    pub max_generations: u64,
    /// Stop a job that runs longer than this many seconds (wall time); it
    /// ends with its best triangulation so far (stop reason: wall-time limit).
    #[arg(long, default_value_t = 86_400.0)]
    pub max_job_seconds: f64,
    /// Jobs that may wait for a running slot; more submissions are refused.
    #[arg(long, default_value_t = 1_000)]
    pub max_queued_jobs: usize,
    /// Open `watch` streams per job.
    #[arg(long, default_value_t = 64)]
    pub max_watchers_per_job: usize,
    /// Refuse jobs whose objective (text or structure) encodes to more bytes.
    #[arg(long, default_value_t = 64 << 10)]
    pub max_objective_bytes: usize,
    /// Refuse jobs whose objective has more terms.
    #[arg(long, default_value_t = 64)]
    pub max_objective_terms: usize,
    /// Refuse jobs whose objective's region polygons have more vertices in all.
    #[arg(long, default_value_t = 10_000)]
    pub max_region_vertices: usize,
    /// Largest gRPC message, in MiB (bounds checkpoints, hence points x population).
    #[arg(long, default_value_t = 256)]
    pub max_message_mib: usize,
    /// Bearer tokens the Jobs API (submit, watch, result, cancel, jobs)
    /// accepts: one per line, blank lines and # comments ignored.
    #[arg(long, value_name = "FILE", env = "TRIVOLVE_CLIENT_TOKENS")]
    pub client_tokens: Option<PathBuf>,
    /// Bearer tokens workers must present to attach (same format).
    #[arg(long, value_name = "FILE", env = "TRIVOLVE_WORKER_TOKENS")]
    pub worker_tokens: Option<PathBuf>,
    /// Serve a non-loopback address without client or worker tokens.
    #[arg(long)]
    pub insecure: bool,
    /// Serve TLS with this certificate chain (PEM); needs --tls-key.
    #[arg(long, value_name = "FILE", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// The private key (PEM) of --tls-cert.
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// Serve Prometheus metrics (GET /metrics, /healthz, /readyz) over HTTP on this address.
    #[arg(long, value_name = "ADDR")]
    pub metrics: Option<SocketAddr>,
    /// Serve the web dashboard (jobs, convergence, best mesh, workers) over
    /// HTTP on this address (HTTPS with --tls-cert). Without --client-tokens
    /// only a loopback address is accepted.
    #[arg(long, value_name = "ADDR")]
    pub ui: Option<SocketAddr>,
    /// The CA certificate (PEM) that signed --tls-cert, for the dashboard's
    /// own calls to this coordinator when the --tls-cert file holds no chain
    /// up to a trusted root (default: the --tls-cert file and the system's roots).
    #[arg(long, value_name = "FILE", requires = "ui")]
    pub ui_ca: Option<PathBuf>,
    /// The name the dashboard checks in --tls-cert when it calls this
    /// coordinator on a loopback address.
    #[arg(long, value_name = "NAME", default_value = "localhost", requires = "ui")]
    pub ui_tls_name: String,
    /// How log lines on stderr look (their level: RUST_LOG, default info).
    #[arg(long, value_enum, default_value = "text")]
    pub log_format: LogFormat,
}

pub fn run(args: Args) -> Result<(), CliError> {
    init_logging(args.log_format);
    let mut cfg = CoordinatorConfig::new(args.listen, &args.data_dir);
    cfg.checkpoint_interval = args.checkpoint_interval.max(1);
    cfg.reset_store = args.reset_store;
    cfg.heartbeat_interval = seconds("--heartbeat-interval", args.heartbeat_interval)?;
    cfg.heartbeat_timeout = seconds("--heartbeat-timeout", args.heartbeat_timeout)?;
    cfg.epoch_deadline = seconds("--epoch-deadline", args.epoch_deadline)?;
    cfg.max_running_jobs = args.max_running_jobs.max(1);
    cfg.max_worker_threads = args.max_worker_threads.max(1);
    cfg.retain_finished = seconds("--retain-finished", args.retain_finished * 86_400.0)?;
    cfg.client_tokens = args.client_tokens.as_deref().map(read_token_file).transpose()?.unwrap_or_default();
    cfg.worker_tokens = args.worker_tokens.as_deref().map(read_token_file).transpose()?.unwrap_or_default();
    cfg.insecure = args.insecure;
    if let (Some(cert), Some(key)) = (&args.tls_cert, &args.tls_key) {
        cfg.tls = Some(TlsIdentity { cert_pem: read_pem_file(cert)?, key_pem: read_pem_file(key)? });
    }
    cfg.limits.max_points = args.max_points;
    cfg.limits.max_population = args.max_population;
    cfg.limits.max_islands = args.max_islands;
    cfg.limits.max_generations = args.max_generations;
    cfg.limits.max_job_time = Some(seconds("--max-job-seconds", args.max_job_seconds)?);
    cfg.limits.max_queued_jobs = args.max_queued_jobs;
    cfg.limits.max_watchers_per_job = args.max_watchers_per_job.max(1);
    cfg.limits.max_message_bytes = args.max_message_mib.clamp(1, 4095) << 20;
    cfg.limits.max_objective_bytes = args.max_objective_bytes;
    cfg.limits.max_objective_terms = args.max_objective_terms;
    cfg.limits.max_region_vertices = args.max_region_vertices;
    cfg.metrics = args.metrics;
    let ui = args.ui.map(|listen| dashboard_config(&args, &cfg, listen)).transpose()?;
    if let Some(ui) = &ui {
        // Before anything starts: a refused address is a flag error.
        ui.check().map_err(|e| CliError::input(e.to_string()))?;
    }
    let coordinator = Coordinator::start(cfg).map_err(|e| CliError::input(crate::error::chain(&e)))?;
    let _dashboard = match ui {
        Some(mut ui) => {
            ui.coordinator_url = dial_url(coordinator.addr(), &ui);
            let d = Dashboard::start(ui).map_err(|e| CliError::input(e.to_string()))?;
            eprintln!("dashboard: {}", d.url());
            Some(d)
        }
        None => None,
    };
    // The URL on stdout, so a script that asked for port 0 learns the port.
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{}", coordinator.url()).and_then(|()| out.flush());
    drop(out);
    coordinator.run_until_signal().map_err(|e| CliError::check(crate::error::chain(&e)))
}

/// The dashboard in front of this coordinator: the same TLS identity, tokens
/// required exactly when the coordinator has client tokens.
fn dashboard_config(args: &Args, cfg: &CoordinatorConfig, listen: SocketAddr) -> Result<DashboardConfig, CliError> {
    let mut ui = DashboardConfig::new(listen, String::new());
    ui.tokens_required = !cfg.client_tokens.is_empty();
    ui.max_message_bytes = cfg.limits.max_message_bytes;
    if let Some(tls) = &cfg.tls {
        ui.tls = Some(ServeTls { cert_pem: tls.cert_pem.clone(), key_pem: tls.key_pem.clone() });
        ui.coordinator_ca_pem = Some(match &args.ui_ca {
            Some(path) => read_pem_file(path)?,
            None => tls.cert_pem.clone(),
        });
        if cfg.listen.ip().is_loopback() || cfg.listen.ip().is_unspecified() {
            ui.coordinator_tls_domain = Some(args.ui_tls_name.clone());
        }
    }
    Ok(ui)
}

/// Where the dashboard dials the coordinator: its own address, over
/// loopback when it listens on every interface (checking `--ui-tls-name`
/// in its certificate there).
fn dial_url(addr: SocketAddr, ui: &DashboardConfig) -> String {
    let mut dial = addr;
    if addr.ip().is_unspecified() {
        dial.set_ip(if addr.is_ipv4() {
            std::net::Ipv4Addr::LOCALHOST.into()
        } else {
            std::net::Ipv6Addr::LOCALHOST.into()
        });
    }
    if ui.tls.is_some() {
        format!("https://{dial}")
    } else {
        format!("http://{dial}")
    }
}
