//! The service's error type: every error is a JSON body naming the field and the problem.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// Everything a request can fail with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApiError {
    /// The body is not JSON (syntax, truncated, a number out of range); `field` is where the
    /// parser stopped, when inside a field.
    #[error("malformed JSON: {problem}")]
    Malformed {
        /// Dotted path of the field being read, if any.
        field: Option<String>,
        /// The parser's message.
        problem: String,
    },
    /// A field is missing, unknown, of the wrong type or has a value that cannot be used.
    #[error("invalid `{field}`: {problem}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// The body is larger than the limit.
    #[error("body larger than {0} bytes")]
    TooLarge(usize),
    /// No session with that id (never created, deleted or expired).
    #[error("no fleet session `{0}`")]
    NotFound(String),
    /// Every solver slot is busy.
    #[error("all {0} solver slots are busy; retry shortly")]
    Saturated(usize),
    /// No valid `Authorization: Bearer KEY` header on a route that needs one.
    #[error("a valid `Authorization: Bearer <key>` header is required")]
    Unauthorized,
    /// A JSON route got a body of another content type.
    #[error("the body must be `Content-Type: application/json`")]
    UnsupportedMediaType,
    /// The live-session limit is reached (in all, or for this key).
    #[error("at most {0} live sessions; delete one or retry later")]
    TooManySessions(usize),
    /// The live-view stream limit is reached (in all, or for this key).
    #[error("at most {0} live-view streams open; close one or retry later")]
    TooManyStreams(usize),
    /// The body did not arrive within the body-read timeout.
    #[error("the body did not arrive within {0} s")]
    BodyTimeout(f64),
    /// Our failure, not the client's: logged, answered `500`.
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<smpc_formulations::Error> for ApiError {
    fn from(e: smpc_formulations::Error) -> Self {
        match e {
            smpc_formulations::Error::InvalidField { field, problem } => {
                ApiError::Invalid { field, problem }
            }
            smpc_formulations::Error::Solver(problem)
            | smpc_formulations::Error::Unavailable(problem)
            | smpc_formulations::Error::Internal(problem) => ApiError::Internal(problem),
        }
    }
}

impl ApiError {
    /// The same error with its field named from `parent` down (`fleet.arena.x_max_m`), for a
    /// part of a body checked on its own.
    pub fn within(self, parent: &str) -> Self {
        match self {
            ApiError::Invalid { field, problem } => ApiError::Invalid {
                field: format!("{parent}.{field}"),
                problem,
            },
            other => other,
        }
    }
}

/// The service's result type.
pub type Result<T> = std::result::Result<T, ApiError>;

#[derive(Serialize)]
struct Body<'a> {
    error: Detail<'a>,
}

#[derive(Serialize)]
struct Detail<'a> {
    code: &'a str,
    field: Option<&'a str>,
    problem: String,
}

impl ApiError {
    /// The HTTP status of this error.
    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::Malformed { .. } => StatusCode::BAD_REQUEST,
            ApiError::Invalid { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::TooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Saturated(_) => StatusCode::SERVICE_UNAVAILABLE,
            ApiError::Unauthorized => StatusCode::UNAUTHORIZED,
            ApiError::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::TooManySessions(_) | ApiError::TooManyStreams(_) => {
                StatusCode::TOO_MANY_REQUESTS
            }
            ApiError::BodyTimeout(_) => StatusCode::REQUEST_TIMEOUT,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The machine-readable `code` of the JSON body.
    pub fn code(&self) -> &'static str {
        match self {
            ApiError::Malformed { .. } => "malformed_json",
            ApiError::Invalid { .. } => "invalid_field",
            ApiError::TooLarge(_) => "body_too_large",
            ApiError::NotFound(_) => "not_found",
            ApiError::Saturated(_) => "saturated",
            ApiError::Unauthorized => "unauthorized",
            ApiError::UnsupportedMediaType => "unsupported_media_type",
            ApiError::TooManySessions(_) => "too_many_sessions",
            ApiError::TooManyStreams(_) => "too_many_streams",
            ApiError::BodyTimeout(_) => "body_timeout",
            ApiError::Internal(_) => "internal",
        }
    }
}

/// Longest `field` or `problem` text echoed back (characters): a client's long key or value
/// is cut, not mirrored.
pub const MAX_ECHO_CHARS: usize = 200;

/// `text` cut to [`MAX_ECHO_CHARS`] characters.
fn clipped(text: &str) -> String {
    if text.chars().count() <= MAX_ECHO_CHARS {
        return text.to_string();
    }
    let mut out: String = text.chars().take(MAX_ECHO_CHARS).collect();
    out.push_str("...");
    out
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (field, problem) = match &self {
            ApiError::Malformed { field, problem } => {
                (field.as_deref().map(clipped), clipped(problem))
            }
            ApiError::Invalid { field, problem } => (Some(clipped(field)), clipped(problem)),
            ApiError::NotFound(_) => (None, "no such fleet session".to_string()),
            ApiError::Internal(why) => {
                eprintln!("smpc-api: internal error: {why}");
                (None, "internal error (logged by the server)".to_string())
            }
            other => (None, other.to_string()),
        };
        let body = serde_json::to_vec(&Body {
            error: Detail {
                code: self.code(),
                field: field.as_deref(),
                problem,
            },
        })
        .unwrap_or_default();
        let mut resp = (
            self.status(),
            [(header::CONTENT_TYPE, "application/json")],
            body,
        )
            .into_response();
        let headers = resp.headers_mut();
        match self {
            ApiError::Saturated(_) | ApiError::TooManySessions(_) | ApiError::TooManyStreams(_) => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
            }
            ApiError::Unauthorized => {
                headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
            }
            _ => {}
        }
        resp
    }
}
