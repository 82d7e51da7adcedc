//! The live view: the page, and `GET /v1/live` showing a key its own fleets only.

use axum::body::Body;
use axum::http::{Method, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use smpc_api::auth::ApiKeys;
use smpc_api::{app, AppState, ServiceSettings};
use std::time::Duration;
use tower::ServiceExt;

const KEY_A: &str = "key-a-0123456789abcdef";
const KEY_B: &str = "key-b-0123456789abcdef";

fn router(settings: ServiceSettings) -> axum::Router {
    let keys = ApiKeys::parse(&format!("{KEY_A}\n{KEY_B}\n")).expect("keys");
    app(AppState::with_keys(settings, keys).expect("state"))
}

fn request(method: Method, uri: &str, key: Option<&str>, body: Option<Value>) -> Request<Body> {
    let mut b = Request::builder()
        .method(method)
        .uri(uri)
        .header("content-type", "application/json");
    if let Some(k) = key {
        b = b.header("authorization", format!("Bearer {k}"));
    }
    b.body(body.map_or_else(Body::empty, |v| Body::from(v.to_string())))
        .expect("request")
}

async fn call(r: &axum::Router, req: Request<Body>) -> (StatusCode, Value) {
    let resp = r.clone().oneshot(req).await.expect("response");
    let status = resp.status();
    let bytes = resp.into_body().collect().await.expect("body").to_bytes();
    let v = serde_json::from_slice(&bytes)
        .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&bytes).into()));
    (status, v)
}

/// Two robots on an ellipse, their ids `prefix0` and `prefix1`.
fn fleet(prefix: &str) -> Value {
    let path: Vec<Value> = (0..24)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 24.0;
            json!({"x_m": 1.2 * a.cos(), "y_m": 0.7 * a.sin()})
        })
        .collect();
    json!({
        "obstacles": [{"x_m": 0.0, "y_m": 0.0, "radius_m": 0.1}],
        "path": path,
        "controller": {"kind": "greedy"},
        "robots": [
            {"id": format!("{prefix}0"), "x_m": -1.2, "y_m": -0.6, "theta_rad": 0.0},
            {"id": format!("{prefix}1"), "x_m": 1.2, "y_m": 0.6, "theta_rad": 3.1},
        ],
    })
}

async fn create(r: &axum::Router, key: &str, prefix: &str) -> String {
    let (s, v) = call(
        r,
        request(Method::POST, "/v1/fleets", Some(key), Some(fleet(prefix))),
    )
    .await;
    assert_eq!(s, StatusCode::CREATED, "{v}");
    v["id"].as_str().expect("id").to_string()
}

async fn step(r: &axum::Router, key: &str, id: &str, prefix: &str, k: u64) {
    let body = json!({"sample": k, "robots": fleet(prefix)["robots"]});
    let uri = format!("/v1/fleets/{id}/step");
    let (s, v) = call(r, request(Method::POST, &uri, Some(key), Some(body))).await;
    assert_eq!(s, StatusCode::OK, "{v}");
}

/// Reads server-sent events from `body` until `want` frames have come (or 5 s passed);
/// returns every event as (kind, data).
async fn events(body: &mut Body, want: usize) -> Vec<(String, Value)> {
    let mut text = String::new();
    let mut out = Vec::new();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(5);
    while out
        .iter()
        .filter(|(k, _): &&(String, Value)| k == "frame")
        .count()
        < want
    {
        let Ok(Some(Ok(frame))) = tokio::time::timeout_at(deadline, body.frame()).await else {
            break;
        };
        if let Ok(bytes) = frame.into_data() {
            text.push_str(&String::from_utf8_lossy(&bytes));
        }
        while let Some(end) = text.find("\n\n") {
            let block: String = text.drain(..end + 2).collect();
            let kind = block
                .lines()
                .find_map(|l| l.strip_prefix("event:"))
                .map(|k| k.trim().to_string());
            let data = block
                .lines()
                .find_map(|l| l.strip_prefix("data:"))
                .and_then(|d| serde_json::from_str(d.trim()).ok());
            if let (Some(k), Some(d)) = (kind, data) {
                out.push((k, d));
            }
        }
    }
    out
}

/// The property names the OpenAPI document gives schema `name`.
fn documented(name: &str) -> std::collections::BTreeSet<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
        .expect("openapi.yaml");
    let doc: serde_yaml::Value = serde_yaml::from_str(&text).expect("yaml");
    let props = &doc["components"]["schemas"][name]["properties"];
    props
        .as_mapping()
        .expect("properties")
        .keys()
        .map(|k| k.as_str().expect("name").to_string())
        .collect()
}

fn keys(v: &Value) -> std::collections::BTreeSet<String> {
    v.as_object().expect("object").keys().cloned().collect()
}

#[tokio::test]
async fn the_page_is_served_and_asks_for_the_key() {
    let r = router(ServiceSettings::default());
    let resp = r
        .clone()
        .oneshot(request(Method::GET, "/", None, None))
        .await
        .expect("page");
    assert_eq!(resp.status(), StatusCode::OK);
    let csp = resp.headers()["content-security-policy"]
        .to_str()
        .expect("csp")
        .to_string();
    assert!(csp.contains("connect-src 'self'"), "{csp}");
    let bytes = resp.into_body().collect().await.expect("body").to_bytes();
    let html = String::from_utf8_lossy(&bytes);
    assert!(html.contains("API key") && html.contains("/v1/live"));
}

#[tokio::test]
async fn a_key_sees_its_own_fleets_live_and_never_another_keys() {
    let r = router(ServiceSettings::default());
    let a = create(&r, KEY_A, "a").await;
    let b = create(&r, KEY_B, "b").await;
    let (s, _) = call(&r, request(Method::GET, "/v1/live", None, None)).await;
    assert_eq!(s, StatusCode::UNAUTHORIZED, "no key, no stream");
    let resp = r
        .clone()
        .oneshot(request(Method::GET, "/v1/live", Some(KEY_A), None))
        .await
        .expect("stream");
    assert_eq!(resp.status(), StatusCode::OK);
    assert_eq!(resp.headers()["content-type"], "text/event-stream");
    let mut body = resp.into_body();
    for k in 0..3 {
        step(&r, KEY_B, &b, "b", k).await;
        step(&r, KEY_A, &a, "a", k).await;
    }
    let seen = events(&mut body, 3).await;
    let frames: Vec<&Value> = seen
        .iter()
        .filter(|(k, _)| k == "frame")
        .map(|(_, d)| d)
        .collect();
    assert_eq!(frames.len(), 3, "{seen:?}");
    let scenes = seen.iter().filter(|(k, _)| k == "scene").count();
    assert_eq!(scenes, 1, "the scene once per version: {seen:?}");
    for (_, d) in &seen {
        assert_eq!(d["fleet"], json!(a), "only A's fleet: {d}");
        assert!(!d.to_string().contains(&b), "nothing of B's fleet: {d}");
    }
    // the events are what the document says they are
    let scene = seen.iter().find(|(k, _)| k == "scene").expect("scene");
    assert_eq!(keys(&scene.1), documented("LiveScene"));
    assert_eq!(keys(frames[0]), documented("LiveFrame"));
    assert_eq!(keys(&frames[0]["robots"][0]), documented("LiveRobot"));
    // a frame is the step: the robots where they were measured, with references and plans
    let f = frames[2];
    assert_eq!(f["sample"], 2);
    assert_eq!(f["robots"][0]["id"], "a0");
    assert_eq!(f["robots"][0]["x_m"], -1.2);
    assert_eq!(f["robots"][1]["y_m"], 0.6);
    assert!(f["robots"][0]["reference"]["x_m"].is_f64(), "{f}");
    // replaced obstacles are a new scene; a deleted fleet is gone
    let put = json!({"obstacles": [{"x_m": 0.5, "y_m": 0.0, "radius_m": 0.05}]});
    let uri = format!("/v1/fleets/{a}/obstacles");
    let (s, v) = call(&r, request(Method::PUT, &uri, Some(KEY_A), Some(put))).await;
    assert_eq!(s, StatusCode::NO_CONTENT, "{v}");
    step(&r, KEY_A, &a, "a", 3).await;
    let seen = events(&mut body, 1).await;
    let scene = seen.iter().find(|(k, _)| k == "scene").expect("new scene");
    assert_eq!(scene.1["obstacles"][0]["x_m"], 0.5, "{seen:?}");
    let uri = format!("/v1/fleets/{a}");
    let (s, _) = call(&r, request(Method::DELETE, &uri, Some(KEY_A), None)).await;
    assert_eq!(s, StatusCode::NO_CONTENT);
    step(&r, KEY_B, &b, "b", 4).await;
    let mut text = String::new();
    if let Ok(Some(Ok(frame))) = tokio::time::timeout(Duration::from_secs(5), body.frame()).await {
        if let Ok(bytes) = frame.into_data() {
            text.push_str(&String::from_utf8_lossy(&bytes));
        }
    }
    assert!(
        text.contains("event: gone") && text.contains(&a) && !text.contains(&b),
        "{text}"
    );
}

#[tokio::test]
async fn live_streams_are_limited_per_key_and_in_all() {
    let r = router(ServiceSettings {
        max_live_streams: 3,
        max_live_streams_per_key: 2,
        ..Default::default()
    });
    let open = |key: &'static str| {
        let r = r.clone();
        async move {
            r.oneshot(request(Method::GET, "/v1/live", Some(key), None))
                .await
                .expect("response")
        }
    };
    let a1 = open(KEY_A).await;
    let a2 = open(KEY_A).await;
    assert_eq!((a1.status(), a2.status()), (StatusCode::OK, StatusCode::OK));
    let a3 = open(KEY_A).await;
    assert_eq!(a3.status(), StatusCode::TOO_MANY_REQUESTS);
    let b1 = open(KEY_B).await;
    assert_eq!(b1.status(), StatusCode::OK, "B has its own share");
    let b2 = open(KEY_B).await;
    assert_eq!(b2.status(), StatusCode::TOO_MANY_REQUESTS, "3 in all");
    drop(a1);
    let b3 = open(KEY_B).await;
    assert_eq!(
        b3.status(),
        StatusCode::OK,
        "a closed stream frees its place"
    );
}

#[tokio::test]
async fn a_stream_ends_after_its_time() {
    let r = router(ServiceSettings {
        live_stream_max_s: 0.2,
        ..Default::default()
    });
    let resp = r
        .oneshot(request(Method::GET, "/v1/live", Some(KEY_A), None))
        .await
        .expect("stream");
    let ended = tokio::time::timeout(Duration::from_secs(5), resp.into_body().collect()).await;
    assert!(ended.is_ok(), "the stream did not end");
}
