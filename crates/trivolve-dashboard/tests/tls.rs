//! The dashboard behind TLS with the coordinator's own certificate, calling
//! a TLS coordinator: HTTPS works for a client trusting the CA (a wrong token
//! is still refused), and plain HTTP to the TLS port gets no page.

use std::io::{Read, Write};
use std::sync::Arc;
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_rustls::rustls::{self, pki_types::pem::PemObject, pki_types::CertificateDer, pki_types::ServerName};
use trivolve_cluster::auth::parse_token_file;
use trivolve_cluster::{Coordinator, CoordinatorConfig, TlsIdentity};
use trivolve_dashboard::{Dashboard, DashboardConfig, ServeTls};

/// A fresh CA and a certificate it signed for localhost and 127.0.0.1:
/// (CA PEM, certificate PEM, key PEM). Made at test time; nothing committed.
fn certificates() -> (String, String, String) {
    use rcgen::{BasicConstraints, CertificateParams, CertifiedIssuer, IsCa, KeyPair};
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).unwrap();
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    let ca = CertifiedIssuer::self_signed(ca_params, KeyPair::generate().unwrap()).unwrap();
    let key = KeyPair::generate().unwrap();
    let cert = CertificateParams::new(vec!["localhost".to_string(), "127.0.0.1".to_string()])
        .unwrap()
        .signed_by(&key, &ca)
        .unwrap();
    (ca.pem(), cert.pem(), key.serialize_pem())
}

async fn https_get(addr: std::net::SocketAddr, ca: &str, path: &str, token: &str) -> String {
    let mut roots = rustls::RootCertStore::empty();
    roots.add(CertificateDer::from_pem_slice(ca.as_bytes()).unwrap()).unwrap();
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .unwrap()
        .with_root_certificates(roots)
        .with_no_client_auth();
    let connector = tokio_rustls::TlsConnector::from(Arc::new(config));
    let tcp = tokio::net::TcpStream::connect(addr).await.unwrap();
    let mut tls = connector.connect(ServerName::try_from("localhost").unwrap(), tcp).await.unwrap();
    let req =
        format!("GET {path} HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer {token}\r\nConnection: close\r\n\r\n");
    tls.write_all(req.as_bytes()).await.unwrap();
    let mut out = Vec::new();
    // A server may close without close_notify; what was read is the answer.
    let _ = tls.read_to_end(&mut out).await;
    String::from_utf8_lossy(&out).into_owned()
}

#[test]
fn the_dashboard_serves_https_with_the_coordinators_certificate() {
    let dir = tempfile::tempdir().unwrap();
    let (ca, cert, key) = certificates();
    let mut cfg = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir.path());
    cfg.client_tokens = parse_token_file("alice:client-a\n").unwrap();
    cfg.worker_tokens = parse_token_file("worker-a").unwrap();
    cfg.tls = Some(TlsIdentity { cert_pem: cert.clone().into_bytes(), key_pem: key.clone().into_bytes() });
    let coordinator = Coordinator::start(cfg).unwrap();
    let mut ui = DashboardConfig::new("127.0.0.1:0".parse().unwrap(), coordinator.url());
    ui.tokens_required = true;
    ui.tls = Some(ServeTls { cert_pem: cert.into_bytes(), key_pem: key.into_bytes() });
    ui.coordinator_ca_pem = Some(ca.clone().into_bytes());
    let dashboard = Dashboard::start(ui).unwrap();
    assert!(dashboard.url().starts_with("https://127.0.0.1:"), "{}", dashboard.url());

    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let ok = rt.block_on(https_get(dashboard.addr(), &ca, "/jobs", "client-a"));
    assert!(ok.starts_with("HTTP/1.1 200"), "{ok}");
    assert!(ok.contains("No jobs."), "the coordinator answered over TLS: {ok}");
    let refused = rt.block_on(https_get(dashboard.addr(), &ca, "/jobs", "wrong"));
    assert!(refused.starts_with("HTTP/1.1 401"), "{refused}");

    // Plain HTTP to the TLS port: no HTTP answer.
    let mut plain = std::net::TcpStream::connect(dashboard.addr()).unwrap();
    plain.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    plain.write_all(b"GET /jobs HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").unwrap();
    let mut out = Vec::new();
    let _ = plain.read_to_end(&mut out);
    assert!(!String::from_utf8_lossy(&out).contains("HTTP/1.1 200"));
}
