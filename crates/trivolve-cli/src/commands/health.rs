//! `trivolve health`: exit 0 if a coordinator's gRPC health service says
//! SERVING (`--grpc URL`), or if a worker's or coordinator's metrics endpoint
//! answers 200 (`--http URL`, e.g. http://127.0.0.1:9100/healthz); exit 1
//! with the reason otherwise. This is the container images' HEALTHCHECK: a
//! scratch image has no curl or grpc_health_probe.

use super::cluster::{read_pem_file, seconds};
use crate::CliError;

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["grpc", "http"])))]
pub struct Args {
    /// A coordinator's gRPC URL, e.g. http://127.0.0.1:7070 (no token needed).
    #[arg(long, env = "TRIVOLVE_HEALTH_GRPC")]
    pub grpc: Option<String>,
    /// An HTTP URL that must answer 200, e.g. http://127.0.0.1:9100/healthz.
    #[arg(long, env = "TRIVOLVE_HEALTH_HTTP")]
    pub http: Option<String>,
    /// With --grpc and an https:// URL: the CA certificate (PEM) to verify the coordinator with.
    #[arg(long, value_name = "FILE", env = "TRIVOLVE_HEALTH_CA", requires = "grpc")]
    pub ca: Option<std::path::PathBuf>,
    /// With --grpc: the service to ask about ("" is the whole server).
    #[arg(long, default_value = "", requires = "grpc")]
    pub service: String,
    /// Seconds to wait for an answer.
    #[arg(long, default_value_t = 5.0)]
    pub timeout: f64,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let timeout = seconds("--timeout", args.timeout)?;
    if let Some(url) = &args.grpc {
        let ca = args.ca.as_deref().map(read_pem_file).transpose()?;
        trivolve_cluster::check_health(url, ca.as_deref(), &args.service, timeout)
            .map_err(|e| CliError::check(e.to_string()))?;
    }
    if let Some(url) = &args.http {
        trivolve_cluster::metrics::check_http(url, timeout).map_err(|e| CliError::check(e.to_string()))?;
    }
    Ok(())
}
