//! `trivolve worker`: hosts islands for a coordinator. Dials it (and again
//! whenever the connection drops), announces its threads, and runs the
//! island epochs it is sent on them. It holds no durable state: killing a
//! worker only costs the epochs its islands replay elsewhere.

use trivolve_cluster::{Worker, WorkerConfig};

use super::cluster::{init_logging, Credentials, LogFormat};
use crate::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The coordinator's URL, e.g. http://127.0.0.1:7070 (https:// with TLS).
    #[arg(long, env = "TRIVOLVE_COORDINATOR")]
    pub coordinator: String,
    /// Threads for islands (default: all cores). Never changes a result.
    #[arg(long)]
    pub threads: Option<usize>,
    /// The worker's name in logs and progress (default: the host name).
    #[arg(long)]
    pub name: Option<String>,
    #[command(flatten)]
    pub credentials: Credentials,
    /// Serve Prometheus metrics (GET /metrics), /healthz (alive) and /readyz
    /// (attached to the coordinator) over HTTP on this address.
    #[arg(long, value_name = "ADDR")]
    pub metrics: Option<std::net::SocketAddr>,
    /// How log lines on stderr look (their level: RUST_LOG, default info).
    #[arg(long, value_enum, default_value = "text")]
    pub log_format: LogFormat,
}

pub fn run(args: Args) -> Result<(), CliError> {
    init_logging(args.log_format);
    if args.threads == Some(0) {
        return Err(CliError::input("--threads: must be at least 1"));
    }
    let mut cfg = WorkerConfig::new(args.coordinator);
    cfg.threads = args.threads.unwrap_or(0);
    cfg.name = args
        .name
        .or_else(|| std::env::var("HOSTNAME").ok().filter(|h| !h.is_empty()))
        .unwrap_or_else(|| format!("worker-{}", std::process::id()));
    cfg.token = args.credentials.token()?;
    cfg.ca_pem = args.credentials.ca_pem()?;
    cfg.allow_plaintext = args.credentials.allow_plaintext;
    cfg.metrics = args.metrics;
    let worker = Worker::start(cfg).map_err(|e| CliError::input(crate::error::chain(&e)))?;
    worker.wait();
    Err(CliError::check("the worker stopped"))
}
