//! TLS for both services (rustls through tonic): the coordinator's identity
//! (certificate chain and key, PEM) and how clients and workers dial it
//! (`https://` URLs, trusting a given CA or, without one, the system's roots).
//!
//! One listener serves `Jobs`, `Cluster`, health and reflection, so one
//! identity covers them all. Certificates are read by the caller (the CLI
//! reads the files the operator names); this module only sees PEM bytes.

use tonic::transport::{Certificate, ClientTlsConfig, Endpoint, Identity, ServerTlsConfig};

/// The coordinator's certificate chain and private key, PEM.
#[derive(Clone)]
pub struct TlsIdentity {
    pub cert_pem: Vec<u8>,
    pub key_pem: Vec<u8>,
}

impl std::fmt::Debug for TlsIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never print the key.
        f.debug_struct("TlsIdentity").field("cert_pem", &format!("{} bytes", self.cert_pem.len())).finish()
    }
}

impl TlsIdentity {
    pub(crate) fn server_config(&self) -> ServerTlsConfig {
        ServerTlsConfig::new().identity(Identity::from_pem(&self.cert_pem, &self.key_pem))
    }
}

/// An endpoint for `url` with the settings clients and workers share: TLS
/// for `https://` (trusting `ca_pem`, or the system's roots without it),
/// large flow-control windows, no Nagle. `http://` with a CA is refused: the
/// caller asked for TLS and would not get it.
pub(crate) fn endpoint(url: &str, ca_pem: Option<&[u8]>) -> Result<Endpoint, String> {
    let endpoint = Endpoint::from_shared(url.to_string())
        .map_err(|e| e.to_string())?
        .tcp_nodelay(true)
        .initial_stream_window_size(crate::coordinator::STREAM_WINDOW)
        .initial_connection_window_size(crate::coordinator::CONNECTION_WINDOW);
    let https = url.starts_with("https://");
    match (https, ca_pem) {
        (false, None) => Ok(endpoint),
        (false, Some(_)) => Err("a CA certificate was given but the URL is not https://".into()),
        (true, ca) => {
            let tls = match ca {
                Some(pem) => ClientTlsConfig::new().ca_certificate(Certificate::from_pem(pem)),
                None => ClientTlsConfig::new().with_native_roots(),
            };
            endpoint.tls_config(tls).map_err(|e| crate::client::error_chain(&e))
        }
    }
}
