//! Who a request speaks for, and whether a state-changing request is the
//! person's own.
//!
//! The token comes from `Authorization: Bearer` (scripts, curl) or from the
//! `trivolve_token` cookie the login form sets (HttpOnly, SameSite=Strict,
//! Secure under TLS). Whether it is valid only the coordinator says: this
//! module never compares tokens.
//!
//! CSRF: every browser gets a random `trivolve_csrf` cookie (HttpOnly,
//! SameSite=Strict) whose value the pages embed in their forms; a POST
//! authenticated by cookie (and the login POST) must send the same value in
//! its `csrf` field, and its `Origin`, when sent, must be the dashboard's own.
//! A request authenticated by its `Authorization` header carries no ambient
//! credential, so it needs neither.

use http::header::{AUTHORIZATION, COOKIE, HOST, ORIGIN};
use http::HeaderMap;
use subtle::ConstantTimeEq;

pub(crate) const TOKEN_COOKIE: &str = "trivolve_token";
pub(crate) const CSRF_COOKIE: &str = "trivolve_csrf";

/// What a request carries.
#[derive(Clone, Debug)]
pub(crate) struct Caller {
    pub token: Option<String>,
    /// The token came from the `Authorization` header (a script).
    pub by_header: bool,
    /// The CSRF value of this browser (from its cookie, or new).
    pub csrf: String,
    /// `csrf` is new: the answer must set the cookie.
    pub new_csrf: bool,
    /// The client asked for HTML (a browser), so refusals show the login page.
    pub wants_html: bool,
}

impl Caller {
    pub(crate) fn from_headers(headers: &HeaderMap) -> Caller {
        let bearer = headers
            .get(AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer ").or_else(|| v.strip_prefix("bearer ")))
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty());
        let by_header = bearer.is_some();
        let token = bearer.or_else(|| cookie(headers, TOKEN_COOKIE).and_then(|v| decode_hex(&v)));
        let (csrf, new_csrf) = match cookie(headers, CSRF_COOKIE).filter(|v| is_csrf_value(v)) {
            Some(v) => (v, false),
            None => (new_csrf_value(), true),
        };
        let wants_html = !by_header
            && headers.get(http::header::ACCEPT).and_then(|v| v.to_str().ok()).is_some_and(|a| a.contains("text/html"));
        Caller { token, by_header, csrf, new_csrf, wants_html }
    }

    /// Why a state-changing request is refused as cross-site, if it is.
    pub(crate) fn csrf_refusal(&self, headers: &HeaderMap, form_csrf: &str) -> Option<&'static str> {
        if self.by_header {
            return None;
        }
        if let Some(origin) = headers.get(ORIGIN) {
            let host = headers.get(HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
            let origin = origin.to_str().unwrap_or("");
            let same = origin
                .strip_prefix("http://")
                .or_else(|| origin.strip_prefix("https://"))
                .is_some_and(|o| !host.is_empty() && o.eq_ignore_ascii_case(host));
            if !same {
                return Some("the request came from another site (Origin does not match)");
            }
        }
        if self.new_csrf || form_csrf.is_empty() || !bool::from(form_csrf.as_bytes().ct_eq(self.csrf.as_bytes())) {
            return Some("the form's CSRF token is missing or stale (reload the page and try again)");
        }
        None
    }
}

/// `name`'s value in the request's cookies.
pub(crate) fn cookie(headers: &HeaderMap, name: &str) -> Option<String> {
    headers
        .get_all(COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|kv| kv.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.trim().to_string())
}

/// A `Set-Cookie` value: HttpOnly, SameSite=Strict, path `/`, Secure under TLS.
/// `max_age` 0 deletes the cookie; `None` keeps it for the browser session.
pub(crate) fn set_cookie(name: &str, value: &str, secure: bool, max_age: Option<u64>) -> String {
    let mut c = format!("{name}={value}; Path=/; HttpOnly; SameSite=Strict");
    if secure {
        c.push_str("; Secure");
    }
    if let Some(age) = max_age {
        c.push_str(&format!("; Max-Age={age}"));
    }
    c
}

/// Tokens are any printable text; the cookie holds them hex-encoded, which
/// is always a valid cookie value.
pub(crate) fn encode_hex(s: &str) -> String {
    s.bytes().map(|b| format!("{b:02x}")).collect()
}

pub(crate) fn decode_hex(s: &str) -> Option<String> {
    if !s.len().is_multiple_of(2) || s.is_empty() {
        return None;
    }
    let bytes: Option<Vec<u8>> =
        (0..s.len()).step_by(2).map(|i| s.get(i..i + 2).and_then(|h| u8::from_str_radix(h, 16).ok())).collect();
    String::from_utf8(bytes?).ok()
}

fn new_csrf_value() -> String {
    let bytes: [u8; 16] = rand::random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn is_csrf_value(v: &str) -> bool {
    v.len() == 32 && v.bytes().all(|b| b.is_ascii_hexdigit())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.append(*k, v.parse().unwrap());
        }
        h
    }

    #[test]
    fn a_token_round_trips_through_its_cookie() {
        for t in ["client-a", "a;b=c d\"e", "ünï"] {
            assert_eq!(decode_hex(&encode_hex(t)).as_deref(), Some(t));
        }
        assert_eq!(decode_hex("zz"), None);
        assert_eq!(decode_hex("abc"), None);
    }

    #[test]
    fn the_header_token_wins_over_the_cookie_and_needs_no_csrf() {
        let cookie = format!("{TOKEN_COOKIE}={}", encode_hex("from-cookie"));
        let h = headers(&[("authorization", "Bearer from-header"), ("cookie", &cookie)]);
        let c = Caller::from_headers(&h);
        assert_eq!(c.token.as_deref(), Some("from-header"));
        assert!(c.by_header && !c.wants_html);
        assert_eq!(c.csrf_refusal(&h, ""), None);
    }

    #[test]
    fn a_cookie_post_needs_the_matching_csrf_value_and_its_own_origin() {
        let csrf = "0123456789abcdef0123456789abcdef";
        let cookies = format!("{CSRF_COOKIE}={csrf}; {TOKEN_COOKIE}={}", encode_hex("t"));
        let ok = headers(&[("cookie", &cookies), ("host", "127.0.0.1:8080"), ("origin", "http://127.0.0.1:8080")]);
        let c = Caller::from_headers(&ok);
        assert_eq!(c.token.as_deref(), Some("t"));
        assert_eq!(c.csrf_refusal(&ok, csrf), None);
        assert!(c.csrf_refusal(&ok, "").is_some_and(|e| e.contains("CSRF")));
        assert!(c.csrf_refusal(&ok, "ffffffffffffffffffffffffffffffff").is_some());
        let evil = headers(&[("cookie", &cookies), ("host", "127.0.0.1:8080"), ("origin", "http://evil.example")]);
        assert!(Caller::from_headers(&evil).csrf_refusal(&evil, csrf).is_some_and(|e| e.contains("Origin")));
        // No cookie yet: a fresh value is made, and nothing can match it.
        let fresh = headers(&[("host", "127.0.0.1:8080")]);
        let c = Caller::from_headers(&fresh);
        assert!(c.new_csrf && is_csrf_value(&c.csrf));
        assert!(c.csrf_refusal(&fresh, &c.csrf.clone()).is_some());
    }

    #[test]
    fn cookies_are_http_only_strict_and_secure_under_tls() {
        let c = set_cookie(TOKEN_COOKIE, "ab", true, None);
        assert!(c.contains("HttpOnly") && c.contains("SameSite=Strict") && c.contains("Secure"), "{c}");
        assert!(!set_cookie(TOKEN_COOKIE, "ab", false, Some(0)).contains("Secure"));
    }
}
