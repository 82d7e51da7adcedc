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
}

impl From<smpc_formulations::Error> for ApiError {
    fn from(e: smpc_formulations::Error) -> Self {
        match e {
            smpc_formulations::Error::InvalidField { field, problem } => {
                ApiError::Invalid { field, problem }
            }
            smpc_formulations::Error::Solver(problem) => ApiError::Invalid {
                field: "controller".into(),
                problem,
            },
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
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let (code, field, problem) = match &self {
            ApiError::Malformed { field, problem } => {
                ("malformed_json", field.as_deref(), problem.clone())
            }
            ApiError::Invalid { field, problem } => {
                ("invalid_field", Some(field.as_str()), problem.clone())
            }
            ApiError::TooLarge(_) => ("body_too_large", None, self.to_string()),
            ApiError::NotFound(_) => ("not_found", None, self.to_string()),
            ApiError::Saturated(_) => ("saturated", None, self.to_string()),
        };
        let body = serde_json::to_vec(&Body {
            error: Detail {
                code,
                field,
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
        if matches!(self, ApiError::Saturated(_)) {
            resp.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
        }
        resp
    }
}
