//! Bearer-token authentication: the coordinator's check and the header
//! clients and workers add, and the rule for when a coordinator may run
//! without tokens.
//!
//! The `Jobs` service accepts only client tokens, the `Cluster` service only
//! worker tokens (two [`CheckToken`]s, one per service), so a worker token
//! cannot submit or read jobs and a client token cannot attach as a worker.
//! The check runs as an interceptor, before tonic decodes the request body:
//! a refused call reaches no handler, so nothing of it is processed. Health
//! checking and reflection stay open (load balancers and grpcurl need them).

use std::net::SocketAddr;
use std::sync::Arc;

use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::Interceptor;
use tonic::{Request, Status};

/// The coordinator side: accepts a request carrying one of the tokens
/// (every request when there are none).
#[derive(Clone)]
pub(crate) struct CheckToken {
    tokens: Arc<Vec<String>>,
    /// Which kind of token this service wants, for the refusal message.
    kind: &'static str,
}

impl CheckToken {
    pub(crate) fn new(tokens: Vec<String>, kind: &'static str) -> Self {
        CheckToken { tokens: Arc::new(tokens), kind }
    }
}

/// Equality whose time depends only on the lengths, never on where (or
/// whether) the bytes differ.
fn same(expected: &[u8], given: &[u8]) -> bool {
    // Walk the whole given string even when the lengths differ, so a length
    // mismatch is not an early exit either.
    let mut diff = (expected.len() ^ given.len()) as u64;
    for (i, &g) in given.iter().enumerate() {
        let e = if expected.is_empty() { 0 } else { expected[i % expected.len()] };
        diff |= u64::from(e ^ g);
    }
    diff == 0
}

/// True when `given` equals one of `tokens`. Every token is compared, with
/// no short circuit, so the time says nothing about which one matched.
fn any_matches(tokens: &[String], given: &str) -> bool {
    tokens.iter().fold(false, |found, t| found | std::hint::black_box(same(t.as_bytes(), given.as_bytes())))
}

impl Interceptor for CheckToken {
    fn call(&mut self, req: Request<()>) -> Result<Request<()>, Status> {
        if self.tokens.is_empty() {
            return Ok(req);
        }
        let given = req
            .metadata()
            .get("authorization")
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .map(str::trim);
        match given {
            Some(t) if any_matches(&self.tokens, t) => Ok(req),
            Some(_) => Err(Status::unauthenticated(format!("the bearer token is not a valid {} token", self.kind))),
            None => Err(Status::unauthenticated(format!(
                "a {} bearer token is required (authorization: Bearer <token>)",
                self.kind
            ))),
        }
    }
}

/// The client side: adds `authorization: Bearer <token>` when there is one.
#[derive(Clone, Debug, Default)]
pub struct AddToken(Option<MetadataValue<Ascii>>);

impl AddToken {
    /// `None` for no token; an error if the token cannot be a header value.
    pub fn new(token: Option<&str>) -> Result<Self, String> {
        match token {
            None => Ok(AddToken(None)),
            Some(t) => format!("Bearer {t}")
                .parse::<MetadataValue<Ascii>>()
                .map(|v| AddToken(Some(v)))
                .map_err(|_| "the token must be printable ASCII".to_string()),
        }
    }
}

impl Interceptor for AddToken {
    fn call(&mut self, mut req: Request<()>) -> Result<Request<()>, Status> {
        if let Some(v) = &self.0 {
            req.metadata_mut().insert("authorization", v.clone());
        }
        Ok(req)
    }
}

/// The tokens of a token file: one per line, surrounding blanks trimmed;
/// blank lines and lines starting with `#` are ignored. An error names the
/// first line that cannot be a token (not printable ASCII, or inner spaces).
pub fn parse_token_file(text: &str) -> Result<Vec<String>, String> {
    let mut tokens = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if !t.bytes().all(|b| b.is_ascii_graphic()) {
            return Err(format!("line {}: a token is printable ASCII without spaces (the line is not shown)", i + 1));
        }
        tokens.push(t.to_string());
    }
    if tokens.is_empty() {
        return Err("holds no token (blank lines and # comments are ignored)".into());
    }
    Ok(tokens)
}

/// Whether a coordinator on `listen` may serve without some of its tokens.
///
/// Without client or worker tokens anyone who can reach the address can
/// submit jobs or attach as a worker, which is acceptable only when no one
/// else can reach it: a loopback address. Elsewhere it takes `insecure`.
/// Returns the warning to log, or the error to refuse to start with.
pub fn open_access(
    listen: SocketAddr,
    client_tokens: bool,
    worker_tokens: bool,
    insecure: bool,
) -> Result<Option<String>, String> {
    let missing = match (client_tokens, worker_tokens) {
        (true, true) => return Ok(None),
        (false, false) => "client and worker tokens",
        (false, true) => "client tokens",
        (true, false) => "worker tokens",
    };
    if listen.ip().is_loopback() {
        Ok(Some(format!("no {missing}: anyone on this machine can use the coordinator on {listen}")))
    } else if insecure {
        Ok(Some(format!(
            "no {missing} on the non-loopback address {listen} (--insecure): anyone who can reach it can use it"
        )))
    } else {
        Err(format!(
            "refusing to listen on {listen} without {missing}: give --client-tokens FILE and --worker-tokens FILE, \
             listen on a loopback address, or pass --insecure"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_is_equality() {
        assert!(same(b"s3cret", b"s3cret"));
        assert!(!same(b"s3cret", b"s3cre"));
        assert!(!same(b"s3cret", b"s3cret!"));
        assert!(!same(b"s3cret", b"s3creT"));
        assert!(!same(b"s3cret", b""));
        assert!(!same(b"", b"x"));
        assert!(same(b"", b""));
        // A given string that repeats the token is not the token.
        assert!(!same(b"ab", b"abab"));
    }

    #[test]
    fn any_token_of_the_set_is_accepted() {
        let set = vec!["alpha".to_string(), "beta".to_string()];
        assert!(any_matches(&set, "alpha"));
        assert!(any_matches(&set, "beta"));
        assert!(!any_matches(&set, "gamma"));
        assert!(!any_matches(&[], "alpha"));
    }

    #[test]
    fn token_files_skip_blanks_and_comments_and_refuse_empty_ones() {
        assert_eq!(parse_token_file("# clients\n\n  alpha \nbeta\n#gamma\n").unwrap(), vec!["alpha", "beta"]);
        assert!(parse_token_file("").unwrap_err().contains("no token"));
        assert!(parse_token_file("# only a comment\n\n").unwrap_err().contains("no token"));
        let e = parse_token_file("ok\nnot ok\n").unwrap_err();
        assert!(e.starts_with("line 2: "), "{e}");
        assert!(!e.contains("not ok"), "the secret-ish line is not echoed: {e}");
    }

    #[test]
    fn open_access_only_on_loopback_or_when_insecure() {
        let lo: SocketAddr = "127.0.0.1:7070".parse().unwrap();
        let lo6: SocketAddr = "[::1]:7070".parse().unwrap();
        let any: SocketAddr = "0.0.0.0:7070".parse().unwrap();
        assert_eq!(open_access(any, true, true, false), Ok(None));
        assert!(open_access(lo, false, false, false).unwrap().unwrap().contains("client and worker tokens"));
        assert!(open_access(lo6, true, false, false).unwrap().unwrap().contains("worker tokens"));
        let e = open_access(any, true, false, false).unwrap_err();
        assert!(e.contains("--insecure") && e.contains("worker tokens"), "{e}");
        assert!(open_access(any, false, true, false).unwrap_err().contains("client tokens"));
        assert!(open_access(any, false, false, true).unwrap().unwrap().contains("--insecure"));
    }
}
