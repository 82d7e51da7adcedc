//! API keys: `Authorization: Bearer KEY` on every `/v1` route when the server has keys, and
//! the caller's key as the owner of the sessions it creates.

use crate::error::{ApiError, Result};
use crate::AppState;
use axum::extract::{Request, State};
use axum::http::header;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

/// Who created a session: the index of the API key it came with (`None` when the server
/// runs without keys). A session answers only to its owner, and a live stream shows only
/// its owner's fleets.
pub type Owner = Option<usize>;

/// The keys a server accepts; empty means no authentication.
#[derive(Clone, Default)]
pub struct ApiKeys(Vec<Vec<u8>>);

impl std::fmt::Debug for ApiKeys {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApiKeys")
            .field("count", &self.0.len())
            .finish()
    }
}

/// Shortest key accepted (characters): a key is a secret, not a name.
pub const MIN_KEY_CHARS: usize = 16;

impl ApiKeys {
    /// No keys: every request is let in, and every session has the same (no) owner.
    pub fn none() -> Self {
        Self(Vec::new())
    }

    /// Keys from a key file's text: one key a line; blank lines and lines starting with `#`
    /// are skipped. Each key has at least [`MIN_KEY_CHARS`] printable ASCII characters.
    pub fn parse(text: &str) -> Result<Self> {
        let mut keys = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let key = line.trim();
            if key.is_empty() || key.starts_with('#') {
                continue;
            }
            if key.len() < MIN_KEY_CHARS || !key.bytes().all(|b| b.is_ascii_graphic()) {
                return Err(ApiError::Invalid {
                    field: format!("api_key_file line {}", n + 1),
                    problem: format!(
                        "a key has at least {MIN_KEY_CHARS} printable ASCII characters and no spaces"
                    ),
                });
            }
            keys.push(key.as_bytes().to_vec());
        }
        if keys.is_empty() {
            return Err(ApiError::Invalid {
                field: "api_key_file".into(),
                problem: "holds no key".into(),
            });
        }
        Ok(Self(keys))
    }

    /// True when requests must carry a key.
    pub fn required(&self) -> bool {
        !self.0.is_empty()
    }

    /// The index of the key `given` is, comparing every key in time independent of where
    /// they differ.
    pub fn find(&self, given: &[u8]) -> Option<usize> {
        let mut found = None;
        for (k, key) in self.0.iter().enumerate() {
            if constant_time_eq(key, given) {
                found = Some(k);
            }
        }
        found
    }
}

/// Byte-wise equality whose time depends on the lengths only, not on the contents.
fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    let mut diff = a.len() ^ b.len();
    for (k, x) in a.iter().enumerate() {
        let y = b.get(k).copied().unwrap_or(0);
        diff |= usize::from(x ^ y);
    }
    diff == 0
}

/// The token of an `Authorization: Bearer TOKEN` value; the scheme's name is compared
/// case-insensitively (RFC 9110, section 11.1), one or more spaces after it.
fn bearer_token(value: &[u8]) -> Option<&[u8]> {
    let space = value.iter().position(|&b| b == b' ')?;
    let (scheme, rest) = value.split_at(space);
    if !scheme.eq_ignore_ascii_case(b"bearer") {
        return None;
    }
    let token = rest.trim_ascii_start();
    (!token.is_empty()).then_some(token)
}

/// The caller of a request, as the auth layer found it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Caller(pub Owner);

/// Middleware: lets a request in only with a valid key (when the server has keys) and
/// records its [`Caller`].
pub async fn require_key(State(state): State<AppState>, mut req: Request, next: Next) -> Response {
    let keys = state.keys();
    let caller = if keys.required() {
        let given = req
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| bearer_token(v.as_bytes()));
        match given.and_then(|g| keys.find(g)) {
            Some(k) => Caller(Some(k)),
            None => return ApiError::Unauthorized.into_response(),
        }
    } else {
        Caller(None)
    };
    req.extensions_mut().insert(caller);
    next.run(req).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_found_only_when_equal() {
        let keys = ApiKeys::parse("# fleet A\nkey-a-0123456789abcdef\n\nkey-b-0123456789abcdef\n")
            .expect("keys");
        assert_eq!(keys.find(b"key-a-0123456789abcdef"), Some(0));
        assert_eq!(keys.find(b"key-b-0123456789abcdef"), Some(1));
        assert_eq!(keys.find(b"key-b-0123456789abcdeF"), None);
        assert_eq!(keys.find(b"key-b-0123456789abcde"), None);
        assert_eq!(keys.find(b"key-b-0123456789abcdef0"), None);
        assert_eq!(keys.find(b""), None);
        assert!(ApiKeys::parse("short\n").is_err());
        assert!(ApiKeys::parse("# only a comment\n").is_err());
    }

    #[test]
    fn the_bearer_scheme_is_matched_in_any_case() {
        for value in ["Bearer k", "bearer k", "BEARER k", "bEaReR   k"] {
            assert_eq!(bearer_token(value.as_bytes()), Some(&b"k"[..]), "{value}");
        }
        for value in ["Basic k", "Bearerk", "Bearer ", "Bearer", "", "Bear k"] {
            assert_eq!(bearer_token(value.as_bytes()), None, "{value}");
        }
    }
}
