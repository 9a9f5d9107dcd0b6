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
    /// The certificate chain (PEM), leaf first.
    pub cert_pem: Vec<u8>,
    /// The private key of the leaf certificate (PEM).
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

/// The environment variable that, set to `1`, lets a client or worker send
/// its token over plaintext `http://` to a non-loopback address (the CLI's
/// `--allow-plaintext`).
pub const ALLOW_PLAINTEXT_ENV: &str = "TRIVOLVE_ALLOW_PLAINTEXT";

/// How a client or worker dials the coordinator.
#[derive(Clone, Copy, Debug, Default)]
pub struct Dial<'a> {
    /// The CA certificate (PEM) to trust for `https://`; `None`: the system's roots.
    pub ca_pem: Option<&'a [u8]>,
    /// A bearer token will be sent.
    pub token: bool,
    /// Send it even over plaintext to a non-loopback address.
    pub allow_plaintext: bool,
}

/// `url` with its scheme checked and lowercased: only `http://` and
/// `https://` (any case); and whether it is TLS. A token is sent over
/// plaintext only to a loopback address, or when `dial.allow_plaintext`.
pub fn check_url(url: &str, dial: &Dial<'_>) -> Result<(String, bool), UrlError> {
    let shown: String = url.chars().take(200).collect();
    let Some((scheme, rest)) = url.split_once("://") else { return Err(UrlError::NotAUrl { url: shown }) };
    let https = match scheme.to_ascii_lowercase().as_str() {
        "http" => false,
        "https" => true,
        _ => {
            let scheme: String = scheme.chars().take(40).collect();
            return Err(UrlError::Scheme { url: shown, scheme });
        }
    };
    let normalized = format!("{}://{rest}", if https { "https" } else { "http" });
    if !https && dial.token && !dial.allow_plaintext {
        let uri: http::Uri = normalized.parse().map_err(|source| UrlError::Invalid { url: shown.clone(), source })?;
        let host = uri.host().unwrap_or("").trim_start_matches('[').trim_end_matches(']');
        let loopback =
            host.eq_ignore_ascii_case("localhost") || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback());
        if !loopback {
            return Err(UrlError::PlaintextToken { url: shown });
        }
    }
    Ok((normalized, https))
}

/// An endpoint for `url` with the settings clients and workers share: TLS
/// for `https://` (trusting `dial.ca_pem`, or the system's roots without
/// it), large flow-control windows, no Nagle. The URL is checked by
/// [`check_url`]; `http://` with a CA is refused: the caller asked for TLS
/// and would not get it.
pub(crate) fn endpoint(url: &str, dial: &Dial<'_>) -> Result<Endpoint, DialError> {
    let (url, https) = check_url(url, dial)?;
    let endpoint = Endpoint::from_shared(url)
        .map_err(DialError::Transport)?
        .tcp_nodelay(true)
        .initial_stream_window_size(crate::coordinator::STREAM_WINDOW)
        .initial_connection_window_size(crate::coordinator::CONNECTION_WINDOW);
    match (https, dial.ca_pem) {
        (false, None) => Ok(endpoint),
        (false, Some(_)) => Err(DialError::CaWithoutTls),
        (true, ca) => {
            let tls = match ca {
                Some(pem) => ClientTlsConfig::new().ca_certificate(Certificate::from_pem(pem)),
                None => ClientTlsConfig::new().with_native_roots(),
            };
            endpoint.tls_config(tls).map_err(DialError::Transport)
        }
    }
}

/// A coordinator URL refused before it is dialled ([`check_url`]).
#[derive(Debug, thiserror::Error)]
pub enum UrlError {
    /// The text does not parse as a URL.
    #[error("{url}: not a URL; a coordinator URL starts with http:// or https://, e.g. http://127.0.0.1:7070")]
    NotAUrl {
        /// The URL as given.
        url: String,
    },
    /// The URL's scheme is neither `http` nor `https`.
    #[error(
        "{url}: the scheme {scheme}:// is not accepted; a coordinator URL starts with http:// (plaintext) or \
         https:// (TLS)"
    )]
    Scheme {
        /// The URL as given.
        url: String,
        /// The scheme it has.
        scheme: String,
    },
    /// The URL parses but is not one tonic can dial.
    #[error("{url}: {source}")]
    Invalid {
        /// The URL as given.
        url: String,
        /// The parser's error.
        source: http::uri::InvalidUri,
    },
    /// A token would be sent in plaintext to a non-loopback address without `--allow-plaintext`.
    #[error(
        "{url}: the token would travel in plaintext to a non-loopback address; use https://, or \
         --allow-plaintext ({ALLOW_PLAINTEXT_ENV}=1) on a private network"
    )]
    PlaintextToken {
        /// The URL as given.
        url: String,
    },
}

/// Why a coordinator could not be reached (or asked whether it serves).
#[derive(Debug, thiserror::Error)]
pub enum DialError {
    /// The URL was refused before dialling.
    #[error(transparent)]
    Url(#[from] UrlError),
    /// A CA certificate was given for an `http://` URL.
    #[error("a CA certificate was given but the URL is not https://")]
    CaWithoutTls,
    /// tonic's own message is often just "transport error": its sources are
    /// shown too (the part of the chain that says something new).
    #[error("{}", crate::client::error_chain(.0))]
    Transport(#[source] tonic::transport::Error),
    /// The health check was refused (the status says why, e.g. a missing token).
    #[error("health check: {}", .0.message())]
    HealthCheck(#[source] tonic::Status),
    /// The coordinator answered the health check, but not SERVING (the status it gave).
    #[error("health: {0}")]
    NotServing(&'static str),
    /// No answer came within the timeout.
    #[error("no answer within {0:?}")]
    Timeout(std::time::Duration),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_http_and_https_urls_are_accepted_in_any_case() {
        let d = Dial::default();
        assert_eq!(check_url("HTTPS://example.org:7070", &d).unwrap(), ("https://example.org:7070".into(), true));
        assert_eq!(check_url("Http://10.0.0.1:1", &d).unwrap(), ("http://10.0.0.1:1".into(), false));
        for bad in ["grpcs://example.org:7070", "tls://example.org:1", "ftp://x:1", "example.org:7070"] {
            let e = check_url(bad, &d).unwrap_err().to_string();
            assert!(e.contains("http:// or https://") || e.contains("http:// (plaintext)"), "{bad}: {e}");
        }
    }

    #[test]
    fn a_token_goes_over_plaintext_only_to_loopback_unless_allowed() {
        let token = Dial { token: true, ..Dial::default() };
        for ok in ["http://127.0.0.1:7070", "http://localhost:1", "http://[::1]:7070", "https://10.1.2.3:1"] {
            assert!(check_url(ok, &token).is_ok(), "{ok}");
        }
        let e = check_url("http://10.1.2.3:7070", &token).unwrap_err().to_string();
        assert!(e.contains("--allow-plaintext") && e.contains(ALLOW_PLAINTEXT_ENV), "{e}");
        assert!(check_url("http://10.1.2.3:7070", &Dial { allow_plaintext: true, ..token }).is_ok());
        assert!(check_url("http://10.1.2.3:7070", &Dial::default()).is_ok(), "no token, nothing to protect");
    }
}
