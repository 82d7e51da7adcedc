//! The JSON body extractor: `Content-Type: application/json` required, the body read within
//! its timeout and size limit, and errors that name the field.

use crate::error::{ApiError, Result};
use crate::AppState;
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{header, StatusCode};
use std::time::Duration;

/// A JSON body; its errors say whether it was not JSON (`400`), not what was expected
/// (`422`, naming the field), too large (`413`), too slow (`408`) or not JSON by its
/// content type (`415`).
#[derive(Debug)]
pub struct ApiJson<T>(pub T);

/// True when the request says its body is JSON.
fn is_json(req: &Request) -> bool {
    req.headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|mime| mime.trim().eq_ignore_ascii_case("application/json"))
}

impl<T> FromRequest<AppState> for ApiJson<T>
where
    T: serde::de::DeserializeOwned + serde::Serialize,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self> {
        if !is_json(&req) {
            return Err(ApiError::UnsupportedMediaType);
        }
        let settings = state.settings();
        let limit = settings.body_limit_bytes;
        let timeout_s = settings.body_read_timeout_s;
        let read = Bytes::from_request(req, state);
        let bytes = tokio::time::timeout(Duration::from_secs_f64(timeout_s), read)
            .await
            .map_err(|_| ApiError::BodyTimeout(timeout_s))?
            .map_err(|r| {
                if r.status() == StatusCode::PAYLOAD_TOO_LARGE {
                    ApiError::TooLarge(limit)
                } else {
                    ApiError::Malformed {
                        field: None,
                        problem: r.body_text(),
                    }
                }
            })?;
        parse_json(&bytes).map(ApiJson)
    }
}

/// Parses a JSON body. A body that is not JSON at all is `Malformed` wherever its first type
/// error is; one that is JSON but not what was expected is `Invalid`, naming the field (`body`
/// for the whole), and so is an array where an object is expected (the derived decoders would
/// read it as the fields in order), at the top or within.
pub fn parse_json<T: serde::de::DeserializeOwned + serde::Serialize>(bytes: &[u8]) -> Result<T> {
    let value: T = decode(bytes)?;
    objects_as_objects(bytes, &value)?;
    Ok(value)
}

/// Decodes a JSON body into `T`, explaining a failure.
fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T> {
    // the plain parser first (the usual case, about twice as fast); the checks below only
    // to explain a failure
    if let Ok(value) = serde_json::from_slice(bytes) {
        return Ok(value);
    }
    if let Err(e) = serde_json::from_slice::<serde::de::IgnoredAny>(bytes) {
        return Err(malformed(e));
    }
    // JSON has one number type: `5.0` is an integer to JSON Schema, and so to every count
    if let Ok(json) = serde_json::from_slice::<serde_json::Value>(bytes) {
        if let Ok(value) = serde_json::from_value(integral_as_integers(json)) {
            return Ok(value);
        }
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        match inner.classify() {
            serde_json::error::Category::Data => ApiError::Invalid {
                field: if path == "." { "body".into() } else { path },
                problem: inner.to_string(),
            },
            _ => ApiError::Malformed {
                field: (path != ".").then_some(path),
                problem: inner.to_string(),
            },
        }
    })?;
    de.end().map_err(malformed)?;
    Ok(value)
}

/// A body that is not JSON.
fn malformed(e: serde_json::Error) -> ApiError {
    ApiError::Malformed {
        field: None,
        problem: e.to_string(),
    }
}

/// `Invalid`, naming the first field, where the body holds an array and `value` (the body as
/// decoded, written back) an object there.
fn objects_as_objects<T: serde::Serialize>(bytes: &[u8], value: &T) -> Result<()> {
    let given: serde_json::Value = serde_json::from_slice(bytes).map_err(malformed)?;
    let read = serde_json::to_value(value).map_err(|e| ApiError::Internal(e.to_string()))?;
    match array_for_object(&given, &read, String::new()) {
        Some(field) => Err(ApiError::Invalid {
            field: if field.is_empty() {
                "body".into()
            } else {
                field
            },
            problem: "is an array where an object is expected".into(),
        }),
        None => Ok(()),
    }
}

/// The path (as the decoders name fields: `a.b[2].c`) of the first place where `given` holds
/// an array and `read` an object.
fn array_for_object(
    given: &serde_json::Value,
    read: &serde_json::Value,
    at: String,
) -> Option<String> {
    use serde_json::Value;
    match (given, read) {
        (Value::Array(_), Value::Object(_)) => Some(at),
        (Value::Array(g), Value::Array(r)) => g
            .iter()
            .zip(r)
            .enumerate()
            .find_map(|(k, (g, r))| array_for_object(g, r, format!("{at}[{k}]"))),
        (Value::Object(g), Value::Object(r)) => g.iter().find_map(|(key, g)| {
            let r = r.get(key)?;
            let at = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            array_for_object(g, r, at)
        }),
        _ => None,
    }
}

/// `json` with every number that is a whole number within 2^53 written as an integer.
fn integral_as_integers(json: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53
    match json {
        Value::Number(n) => match n.as_f64() {
            Some(x) if !n.is_i64() && !n.is_u64() && x.fract() == 0.0 && x.abs() <= EXACT => {
                if x >= 0.0 {
                    Value::from(x as u64)
                } else {
                    Value::from(x as i64)
                }
            }
            _ => Value::Number(n),
        },
        Value::Array(items) => Value::Array(items.into_iter().map(integral_as_integers).collect()),
        Value::Object(map) => Value::Object(
            map.into_iter()
                .map(|(k, v)| (k, integral_as_integers(v)))
                .collect(),
        ),
        other => other,
    }
}
