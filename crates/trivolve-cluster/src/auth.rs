//! Bearer-token authentication: the coordinator's check and the header
//! clients and workers add, and the rule for when a coordinator may run
//! without tokens.
//!
//! The `Jobs` service accepts only client tokens, the `Cluster` service only
//! worker tokens (two `CheckToken`s, one per service), so a worker token
//! cannot submit or read jobs and a client token cannot attach as a worker.
//! The check runs as an interceptor, before tonic decodes the request body:
//! a refused call reaches no handler, so nothing of it is processed. Health
//! checking and reflection stay open (load balancers and grpcurl need them).
//!
//! Tokens have names ([`Token`]): the check passes the matched token's
//! name and admin mark to the handlers as an `Identity` in the request's
//! extensions, which is what job ownership is decided by. A name is shown
//! in `jobs` and logs; a token's secret never is.

use std::net::SocketAddr;
use std::sync::Arc;

use sha2::{Digest as _, Sha256};
use subtle::{Choice, ConditionallySelectable, ConstantTimeEq};
use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::Interceptor;
use tonic::{Request, Status};

/// One line of a token file: the secret a client or worker sends, the name
/// it is known by, and whether it may see every owner's jobs.
#[derive(Clone, PartialEq, Eq)]
pub struct Token {
    /// The name the token is known by: a client's jobs are owned by it, and `jobs` and logs show
    /// it.
    pub name: String,
    /// The secret sent as `authorization: Bearer <secret>`; checked by comparing SHA-256 digests in
    /// constant time, and never shown.
    pub secret: String,
    /// Client tokens only: sees, cancels and deletes every owner's jobs.
    pub admin: bool,
}

impl Token {
    /// A non-admin token.
    pub fn new(name: &str, secret: &str) -> Token {
        Token { name: name.into(), secret: secret.into(), admin: false }
    }
}

/// Never the secret.
impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Token").field("name", &self.name).field("admin", &self.admin).finish_non_exhaustive()
    }
}

/// Who made a request: the name of the token that matched and its admin
/// mark. Absent from a request when the service has no tokens.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Identity {
    pub name: String,
    pub admin: bool,
}

/// The coordinator side: accepts a request carrying one of the tokens
/// (every request when there are none) and tags it with its [`Identity`].
#[derive(Clone)]
pub(crate) struct CheckToken {
    tokens: Arc<Vec<Known>>,
    /// Which kind of token this service wants, for the refusal message.
    kind: &'static str,
}

/// A token with the SHA-256 digest of its secret, computed once.
struct Known {
    token: Token,
    digest: Digest,
}

type Digest = [u8; 32];

fn digest(secret: &str) -> Digest {
    Sha256::digest(secret.as_bytes()).into()
}

impl CheckToken {
    pub(crate) fn new(tokens: Vec<Token>, kind: &'static str) -> Self {
        let tokens = tokens.into_iter().map(|token| Known { digest: digest(&token.secret), token }).collect();
        CheckToken { tokens: Arc::new(tokens), kind }
    }
}

/// Whether `given` hashes to `expected`, in constant time. Comparing
/// digests rather than secrets makes every comparison 32 bytes long, so the
/// time says nothing about a secret's length either.
fn same(expected: &Digest, given: &Digest) -> Choice {
    expected.ct_eq(given)
}

/// The token `given` equals, if any. Every token is compared, with no
/// short circuit or branch on a comparison, so the time says nothing about
/// which one matched (secrets are distinct, see [`parse_token_file`]).
fn matching<'a>(tokens: &'a [Known], given: &str) -> Option<&'a Token> {
    let given = digest(given);
    let mut hit = 0u64;
    for (i, known) in (1u64..).zip(tokens) {
        hit.conditional_assign(&i, same(&known.digest, &given));
    }
    usize::try_from(hit).ok()?.checked_sub(1).and_then(|i| tokens.get(i)).map(|k| &k.token)
}

impl Interceptor for CheckToken {
    fn call(&mut self, mut req: Request<()>) -> Result<Request<()>, Status> {
        if self.tokens.is_empty() {
            return Ok(req);
        }
        let given = req
            .metadata()
            .get("authorization")
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .map(str::trim);
        match given.map(|t| matching(&self.tokens, t)) {
            Some(Some(t)) => {
                let who = Identity { name: t.name.clone(), admin: t.admin };
                req.extensions_mut().insert(who);
                Ok(req)
            }
            Some(None) => Err(Status::unauthenticated(format!("the bearer token is not a valid {} token", self.kind))),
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
    pub fn new(token: Option<&str>) -> Result<Self, TokenError> {
        match token {
            None => Ok(AddToken(None)),
            Some(t) => format!("Bearer {t}")
                .parse::<MetadataValue<Ascii>>()
                .map(|v| AddToken(Some(v)))
                .map_err(|_| TokenError::NotAscii),
        }
    }
}

/// A client's or worker's own token that cannot be sent.
#[derive(Debug, thiserror::Error)]
pub enum TokenError {
    /// The token holds a character outside printable ASCII, which an HTTP header cannot carry.
    #[error("the token must be printable ASCII")]
    NotAscii,
}

impl Interceptor for AddToken {
    fn call(&mut self, mut req: Request<()>) -> Result<Request<()>, Status> {
        if let Some(v) = &self.0 {
            req.metadata_mut().insert("authorization", v.clone());
        }
        Ok(req)
    }
}

/// The longest token name accepted.
pub const MAX_TOKEN_NAME: usize = 64;

/// The tokens of a token file, one per line, surrounding blanks trimmed;
/// blank lines and lines starting with `#` are ignored. A line is
///
/// - `TOKEN`: a token named `token-<line number>` (so a name never reveals
///   anything of the secret);
/// - `NAME:TOKEN`: a named token (the name: letters, digits, `.`, `_`, `-`,
///   at most [`MAX_TOKEN_NAME`]);
/// - `NAME:TOKEN:admin`: a named client token that sees every owner's jobs.
///
/// A secret therefore cannot contain `:`. Names and secrets must be
/// distinct. An error names the first bad line, never showing its secret.
pub fn parse_token_file(text: &str) -> Result<Vec<Token>, TokenFileError> {
    let mut tokens: Vec<Token> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let line = i + 1;
        if !t.bytes().all(|b| b.is_ascii_graphic()) {
            return Err(TokenFileError::NotPrintable { line });
        }
        let parts: Vec<&str> = t.split(':').collect();
        let token = match parts.as_slice() {
            [secret] => Token { name: format!("token-{line}"), secret: secret.to_string(), admin: false },
            [name, secret] => Token::new(name, secret),
            [name, secret, "admin"] => Token { admin: true, ..Token::new(name, secret) },
            _ => return Err(TokenFileError::Shape { line }),
        };
        let name_ok = !token.name.is_empty()
            && token.name.len() <= MAX_TOKEN_NAME
            && token.name.bytes().all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b));
        if !name_ok {
            return Err(TokenFileError::Name { line });
        }
        if token.secret.is_empty() {
            return Err(TokenFileError::Empty { line });
        }
        if let Some(other) = tokens.iter().find(|o| o.name == token.name) {
            return Err(TokenFileError::NameUsed { line, name: other.name.clone() });
        }
        if tokens.iter().any(|o| o.secret == token.secret) {
            return Err(TokenFileError::Repeated { line });
        }
        tokens.push(token);
    }
    if tokens.is_empty() {
        return Err(TokenFileError::NoToken);
    }
    Ok(tokens)
}

/// Why a token file is refused: the first bad line, never showing a secret.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TokenFileError {
    /// A character outside printable ASCII, or a space.
    #[error("line {line}: a token is printable ASCII without spaces (the line is not shown)")]
    NotPrintable {
        /// The line's number, from 1.
        line: usize,
    },
    /// Not one of the three forms.
    #[error(
        "line {line}: a line is TOKEN, NAME:TOKEN or NAME:TOKEN:admin (a token holds no ':'; the line is not shown)"
    )]
    Shape {
        /// The line's number, from 1.
        line: usize,
    },
    /// A name that is empty, too long or has other characters.
    #[error(
        "line {line}: a token name is 1 to {MAX_TOKEN_NAME} letters, digits, '.', '_' or '-' (the line is not shown)"
    )]
    Name {
        /// The line's number, from 1.
        line: usize,
    },
    /// `NAME:` with nothing after it.
    #[error("line {line}: the token is empty")]
    Empty {
        /// The line's number, from 1.
        line: usize,
    },
    /// A name an earlier line has.
    #[error("line {line}: the name '{name}' is already used by another token")]
    NameUsed {
        /// The line's number, from 1.
        line: usize,
        /// The name.
        name: String,
    },
    /// A secret an earlier line has.
    #[error("line {line}: the same token appears twice (the line is not shown)")]
    Repeated {
        /// The line's number, from 1.
        line: usize,
    },
    /// Only blank lines and comments.
    #[error("holds no token (blank lines and # comments are ignored)")]
    NoToken,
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
) -> Result<Option<String>, InsecureListen> {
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
        Err(InsecureListen { listen, missing })
    }
}

/// A coordinator refused to start: a non-loopback address, tokens
/// missing, and no `insecure`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "refusing to listen on {listen} without {missing}: give --client-tokens FILE and --worker-tokens FILE, \
     listen on a loopback address, or pass --insecure"
)]
pub struct InsecureListen {
    /// The address it was to listen on.
    pub listen: SocketAddr,
    /// Which tokens are missing ("client tokens", "worker tokens", or both).
    pub missing: &'static str,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn equal(expected: &str, given: &str) -> bool {
        bool::from(same(&digest(expected), &digest(given)))
    }

    fn known(tokens: &[Token]) -> Vec<Known> {
        tokens.iter().map(|t| Known { digest: digest(&t.secret), token: t.clone() }).collect()
    }

    #[test]
    fn same_is_equality() {
        assert!(equal("s3cret", "s3cret"));
        assert!(!equal("s3cret", "s3cre"));
        assert!(!equal("s3cret", "s3cret!"));
        assert!(!equal("s3cret", "s3creT"));
        assert!(!equal("s3cret", ""));
        assert!(!equal("", "x"));
        assert!(equal("", ""));
        // A given string that repeats the token is not the token.
        assert!(!equal("ab", "abab"));
    }

    #[test]
    fn any_token_of_the_set_is_accepted_and_the_matching_one_is_named() {
        let set = known(&[Token::new("a", "alpha"), Token::new("b", "beta")]);
        assert_eq!(matching(&set, "alpha").map(|t| t.name.as_str()), Some("a"));
        assert_eq!(matching(&set, "beta").map(|t| t.name.as_str()), Some("b"));
        assert!(matching(&set, "gamma").is_none());
        assert!(matching(&[], "alpha").is_none());
    }

    #[test]
    fn tokens_of_any_length_are_compared_as_digests_of_one_length() {
        let long = "x".repeat(10_000);
        let set = known(&[Token::new("short", "k"), Token::new("long", &long)]);
        assert_eq!(matching(&set, &long).map(|t| t.name.as_str()), Some("long"));
        assert_eq!(matching(&set, "k").map(|t| t.name.as_str()), Some("short"));
        // A prefix or an extension of a secret is not it.
        assert!(matching(&set, &long[..9_999]).is_none());
        assert!(matching(&set, "kk").is_none());
        assert_ne!(set[0].digest, set[1].digest);
    }

    #[test]
    fn token_lines_are_plain_named_or_admin_and_plain_ones_are_named_by_line() {
        let t = parse_token_file("# clients\nplainsecret\nalice:s3cret\nroot:r00t:admin\n").unwrap();
        assert_eq!(t[0], Token::new("token-2", "plainsecret"));
        assert_eq!(t[1], Token::new("alice", "s3cret"));
        assert_eq!(t[2], Token { admin: true, ..Token::new("root", "r00t") });
        assert!(!format!("{t:?}").contains("s3cret"), "Debug never shows a secret");
        for bad in ["a:b:c", "a:b:admin:x", ":secret", "bad name!:x", "a:", "a:x\na:y", "a:x\nb:x"] {
            let e = parse_token_file(bad).unwrap_err().to_string();
            assert!(e.starts_with("line "), "{bad}: {e}");
            assert!(!e.contains(":x") && !e.contains(":b"), "{bad}: the secret is not echoed: {e}");
        }
    }

    #[test]
    fn token_files_skip_blanks_and_comments_and_refuse_empty_ones() {
        let names: Vec<String> =
            parse_token_file("# clients\n\n  alpha \nbeta\n#gamma\n").unwrap().into_iter().map(|t| t.secret).collect();
        assert_eq!(names, vec!["alpha", "beta"]);
        assert_eq!(parse_token_file(""), Err(TokenFileError::NoToken));
        assert!(parse_token_file("# only a comment\n\n").unwrap_err().to_string().contains("no token"));
        assert_eq!(parse_token_file("ok\nnot ok\n"), Err(TokenFileError::NotPrintable { line: 2 }));
        let e = parse_token_file("ok\nnot ok\n").unwrap_err().to_string();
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
        assert_eq!(e, InsecureListen { listen: any, missing: "worker tokens" });
        let e = e.to_string();
        assert!(e.contains("--insecure") && e.contains("worker tokens"), "{e}");
        assert!(open_access(any, false, true, false).unwrap_err().to_string().contains("client tokens"));
        assert!(open_access(any, false, false, true).unwrap().unwrap().contains("--insecure"));
    }
}
