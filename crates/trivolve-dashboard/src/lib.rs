//! `trivolve-dashboard`: the web dashboard of a coordinator
//! (`trivolve coordinator --ui ADDR`). People look at their jobs (state,
//! progress, best cost), at one job's convergence and best mesh as it
//! improves, at which worker holds which island, and at the workers.
//!
//! The dashboard is a front of the coordinator's public gRPC API and nothing
//! more: every page and endpoint calls the coordinator through the
//! tonic-generated `Jobs` client, forwarding the person's own token as
//! `authorization: Bearer ...`. So who may see or cancel what is decided once,
//! by the coordinator (owner or admin); the dashboard holds no token of its
//! own and keeps no job data beyond a cache of each job's Delaunay criteria.
//!
//! # Modules
//!
//! - `serve`: the listener (plain HTTP or TLS with the coordinator's
//!   certificate) and the [`Dashboard`] handle.
//! - `routes`: the pages and endpoints (axum), and how gRPC statuses become
//!   HTTP answers.
//! - `session`: the token a request carries (cookie or `Authorization:
//!   Bearer`) and the CSRF rule for state-changing requests.
//! - `upstream`: the channel to the coordinator and the token as metadata.
//! - `html`: the server-rendered pages.
//! - [`export`]: the files a person downloads (BEST.json, SVG, REPORT.json),
//!   written by the same code as the CLI's `trivolve result`.
//!
//! **Architecture invariant:** the dashboard never decides access: a request
//! without a token the coordinator accepts gets nothing but the login page
//! (or 401), because every answer is built from a gRPC call made with that
//! request's token. It never fetches anything at run time: its HTML, CSS and
//! JavaScript are embedded in the binary.

pub mod export;
mod html;
mod routes;
mod serve;
mod session;
mod upstream;

pub use serve::Dashboard;

use std::net::SocketAddr;

/// What the dashboard serves on and whom it calls.
#[derive(Clone, Debug)]
pub struct DashboardConfig {
    /// Where to serve HTTP (port 0: any free port).
    pub listen: SocketAddr,
    /// The coordinator's URL as the dashboard dials it (`http://` or
    /// `https://`), normally its own listen address.
    pub coordinator_url: String,
    /// The certificates (PEM) to trust for an `https://` coordinator, besides
    /// the system's roots: its certificate chain, or the CA that signed it.
    pub coordinator_ca_pem: Option<Vec<u8>>,
    /// The name to check in the coordinator's certificate (default: the
    /// URL's host).
    pub coordinator_tls_domain: Option<String>,
    /// Serve HTTPS with this identity (the coordinator's `--tls-cert`/`--tls-key`).
    pub tls: Option<ServeTls>,
    /// The coordinator has client tokens: every page and endpoint needs one.
    /// Without them the dashboard serves loopback addresses only.
    pub tokens_required: bool,
    /// The largest gRPC message the dashboard accepts from the coordinator
    /// (a result of many points is large).
    pub max_message_bytes: usize,
}

impl DashboardConfig {
    /// A dashboard on `listen` in front of the coordinator at `coordinator_url`.
    pub fn new(listen: SocketAddr, coordinator_url: impl Into<String>) -> Self {
        DashboardConfig {
            listen,
            coordinator_url: coordinator_url.into(),
            coordinator_ca_pem: None,
            coordinator_tls_domain: None,
            tls: None,
            tokens_required: false,
            max_message_bytes: 256 << 20,
        }
    }

    /// Refuses a non-loopback address when the coordinator has no client
    /// tokens (anyone who reaches the port would see and cancel every job).
    pub fn check(&self) -> Result<(), DashboardError> {
        if !self.tokens_required && !self.listen.ip().is_loopback() {
            return Err(DashboardError::NotLoopback(self.listen));
        }
        Ok(())
    }
}

/// The certificate chain and private key (PEM) the dashboard serves HTTPS with.
#[derive(Clone)]
pub struct ServeTls {
    /// The certificate chain, PEM.
    pub cert_pem: Vec<u8>,
    /// Its private key, PEM.
    pub key_pem: Vec<u8>,
}

impl std::fmt::Debug for ServeTls {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never print the key.
        f.debug_struct("ServeTls").field("cert_pem", &format!("{} bytes", self.cert_pem.len())).finish()
    }
}

/// Why the dashboard could not start.
#[derive(Debug, thiserror::Error)]
pub enum DashboardError {
    /// A non-loopback address without client tokens.
    #[error(
        "--ui {0}: the dashboard serves a non-loopback address only when the coordinator has client tokens \
         (--client-tokens); use a loopback address such as 127.0.0.1:{port}",
        port = .0.port()
    )]
    NotLoopback(SocketAddr),
    /// The listener could not be bound.
    #[error("--ui {0}: cannot listen: {1}")]
    Listen(SocketAddr, std::io::Error),
    /// The runtime could not start.
    #[error("the dashboard: cannot start the runtime: {0}")]
    Runtime(std::io::Error),
    /// The serving certificate or key is unusable.
    #[error("the dashboard's TLS (--tls-cert/--tls-key): {0}")]
    Tls(String),
    /// The coordinator's URL or trust settings are unusable.
    #[error("the dashboard cannot dial the coordinator at {0}: {1}")]
    Coordinator(String, String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_client_tokens_only_loopback_is_served() {
        let cfg = |addr: &str, tokens| DashboardConfig {
            tokens_required: tokens,
            ..DashboardConfig::new(addr.parse().unwrap(), "http://127.0.0.1:7070")
        };
        assert!(cfg("127.0.0.1:8080", false).check().is_ok());
        assert!(cfg("[::1]:8080", false).check().is_ok());
        let e = cfg("0.0.0.0:8080", false).check().unwrap_err().to_string();
        assert!(e.contains("--ui 0.0.0.0:8080") && e.contains("--client-tokens"), "{e}");
        assert!(cfg("0.0.0.0:8080", true).check().is_ok());
    }
}
