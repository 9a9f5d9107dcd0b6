//! The dashboard's listener and its handle: HTTP/1.1 on its own small tokio
//! runtime, behind TLS (rustls with ring, as tonic's) when an identity is
//! given. One accept loop for both, so the routes never know which.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use hyper_util::rt::TokioIo;
use hyper_util::service::TowerToHyperService;
use tokio::sync::watch;
use tokio_rustls::rustls::{self, pki_types::pem::PemObject, pki_types::CertificateDer, pki_types::PrivateKeyDer};
use tokio_rustls::TlsAcceptor;

use crate::upstream::Upstream;
use crate::{routes, DashboardConfig, DashboardError, ServeTls};

/// A running dashboard; dropping it stops serving.
pub struct Dashboard {
    addr: SocketAddr,
    scheme: &'static str,
    stop: Option<watch::Sender<bool>>,
    runtime: Option<tokio::runtime::Runtime>,
}

impl std::fmt::Debug for Dashboard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dashboard").field("addr", &self.addr).field("scheme", &self.scheme).finish()
    }
}

impl Dashboard {
    /// Checks the address rule ([`DashboardConfig::check`]), binds, and serves
    /// in the background.
    pub fn start(cfg: DashboardConfig) -> Result<Dashboard, DashboardError> {
        cfg.check()?;
        let acceptor = cfg.tls.as_ref().map(tls_acceptor).transpose()?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("dashboard")
            .enable_all()
            .build()
            .map_err(DashboardError::Runtime)?;
        let std_listener =
            std::net::TcpListener::bind(cfg.listen).map_err(|e| DashboardError::Listen(cfg.listen, e))?;
        std_listener.set_nonblocking(true).map_err(|e| DashboardError::Listen(cfg.listen, e))?;
        let addr = std_listener.local_addr().map_err(|e| DashboardError::Listen(cfg.listen, e))?;
        let (stop, stopped) = watch::channel(false);
        {
            // The listener and the channel's tasks belong to this runtime.
            let _entered = runtime.enter();
            let listener =
                tokio::net::TcpListener::from_std(std_listener).map_err(|e| DashboardError::Listen(cfg.listen, e))?;
            let upstream = Upstream::new(&cfg)?;
            let app = routes::router(upstream, cfg.tokens_required, cfg.tls.is_some());
            runtime.spawn(accept_loop(listener, app, acceptor, stopped));
        }
        let scheme = if cfg.tls.is_some() { "https" } else { "http" };
        tracing::info!(url = %format!("{scheme}://{addr}"), "dashboard serving");
        Ok(Dashboard { addr, scheme, stop: Some(stop), runtime: Some(runtime) })
    }

    /// The address served (the port resolved).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// `http://ADDR/` (`https://` with TLS).
    pub fn url(&self) -> String {
        format!("{}://{}/", self.scheme, self.addr)
    }

    /// Stops serving (open connections are dropped).
    pub fn shutdown(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(true);
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(Duration::from_secs(2));
        }
    }
}

impl Drop for Dashboard {
    fn drop(&mut self) {
        self.stop();
    }
}

fn tls_acceptor(tls: &ServeTls) -> Result<TlsAcceptor, DashboardError> {
    let bad = |e: String| DashboardError::Tls(e);
    let certs: Vec<CertificateDer<'static>> = CertificateDer::pem_slice_iter(&tls.cert_pem)
        .collect::<Result<_, _>>()
        .map_err(|e| bad(format!("the certificate: {e}")))?;
    if certs.is_empty() {
        return Err(bad("the certificate file holds no certificate".into()));
    }
    let key = PrivateKeyDer::from_pem_slice(&tls.key_pem).map_err(|e| bad(format!("the key: {e}")))?;
    // ring, as tonic's `tls-ring` serves gRPC with (deprecated in rustls
    // 0.23.48 for lacking post-quantum key exchange; tonic uses it alike).
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let mut config = rustls::ServerConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| bad(e.to_string()))?
        .with_no_client_auth()
        .with_single_cert(certs, key)
        .map_err(|e| bad(e.to_string()))?;
    config.alpn_protocols = vec![b"http/1.1".to_vec()];
    Ok(TlsAcceptor::from(Arc::new(config)))
}

async fn accept_loop(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    acceptor: Option<TlsAcceptor>,
    mut stopped: watch::Receiver<bool>,
) {
    loop {
        let stream = tokio::select! {
            r = listener.accept() => match r {
                Ok((stream, _)) => stream,
                Err(e) => {
                    // Out of file descriptors and the like: wait, do not spin.
                    tracing::warn!(error = %e, "dashboard: accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            _ = stopped.changed() => return,
        };
        let _ = stream.set_nodelay(true);
        let service = TowerToHyperService::new(app.clone());
        let acceptor = acceptor.clone();
        tokio::spawn(async move {
            let http = hyper::server::conn::http1::Builder::new();
            let served = match acceptor {
                Some(acceptor) => match acceptor.accept(stream).await {
                    Ok(tls) => http.serve_connection(TokioIo::new(tls), service).await,
                    Err(e) => {
                        tracing::debug!(error = %e, "dashboard: TLS handshake failed");
                        return;
                    }
                },
                None => http.serve_connection(TokioIo::new(stream), service).await,
            };
            if let Err(e) = served {
                tracing::debug!(error = %e, "dashboard: connection ended");
            }
        });
    }
}
