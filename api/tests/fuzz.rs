//! Property-based fuzz of request bodies: a valid body with one value replaced (by another
//! type, an extreme number, a long string, a nested value), removed, or an unknown key
//! added. Every answer is a success or a `4xx` whose JSON body says what is wrong (naming
//! the field for an invalid one), never a `5xx` or a panic.

use axum::body::Body;
use axum::http::{Method, Request};
use http_body_util::BodyExt;
use proptest::prelude::*;
use serde_json::{json, Value};
use smpc_api::{app, AppState, ServiceSettings};
use tower::ServiceExt;

fn fleet() -> Value {
    let path: Vec<Value> = (0..12)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            json!({"x_m": 1.2 * a.cos(), "y_m": 0.7 * a.sin()})
        })
        .collect();
    json!({
        "robot": {"radius_m": 0.055, "inter_wheel_m": 0.105, "wheel_speed_max_mps": 0.2, "wheel_radius_m": 0.016},
        "modes": "extended",
        "sample_time_s": 0.033,
        "arena": {"x_min_m": -1.6, "x_max_m": 1.6, "y_min_m": -1.0, "y_max_m": 1.0},
        "obstacles": [{"x_m": 0.0, "y_m": 0.7, "radius_m": 0.1}],
        "path": path,
        "reference": {},
        "controller": {"kind": "milp", "horizon": 5, "time_limit_s": 0.008},
        "robots": [
            {"id": "r0", "x_m": -1.2, "y_m": -0.85, "theta_rad": 0.0},
            {"id": "r1", "x_m": -0.9, "y_m": -0.85, "theta_rad": 0.5},
        ],
    })
}

/// Every JSON pointer in `v`.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        _ => {}
    }
}

fn arb_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(1e308),
            Just(-1e308),
            Just(1e-320),
            Just(1e160),
            Just(-3.0),
            Just(1e9),
            -10.0..10.0f64
        ]
        .prop_map(|x| json!(x)),
        "[a-z_]{0,12}".prop_map(Value::from),
        (1usize..5000).prop_map(|n| Value::from("x".repeat(n))),
        Just(Value::from("\u{0}")),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

#[derive(Debug, Clone)]
enum Mutation {
    Replace(usize, Value),
    Remove(usize),
    AddKey(usize, String, Value),
}

fn arb_mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), arb_value()).prop_map(|(k, v)| Mutation::Replace(k, v)),
        any::<usize>().prop_map(Mutation::Remove),
        (any::<usize>(), "[a-z_]{1,10}", arb_value())
            .prop_map(|(k, s, v)| Mutation::AddKey(k, s, v)),
    ]
}

/// `base` with `m` applied at one of its pointers.
fn mutate(base: &Value, m: &Mutation) -> Value {
    let mut v = base.clone();
    let mut all = Vec::new();
    pointers(base, String::new(), &mut all);
    let pick = |k: usize| all[k % all.len()].clone();
    match m {
        Mutation::Replace(k, x) => {
            let p = pick(*k);
            if p.is_empty() {
                v = x.clone();
            } else if let Some(slot) = v.pointer_mut(&p) {
                *slot = x.clone();
            }
        }
        Mutation::Remove(k) => {
            let p = pick(*k);
            if let Some((parent, key)) = p.rsplit_once('/') {
                match v.pointer_mut(parent) {
                    Some(Value::Object(o)) => {
                        o.remove(key);
                    }
                    Some(Value::Array(a)) => {
                        if let Ok(i) = key.parse::<usize>() {
                            if i < a.len() {
                                a.remove(i);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        Mutation::AddKey(k, key, x) => {
            if let Some(Value::Object(o)) = v.pointer_mut(&pick(*k)) {
                o.insert(key.clone(), x.clone());
            }
        }
    }
    v
}

async fn post(router: &axum::Router, uri: &str, body: &Value) -> (u16, Value) {
    let req = Request::builder()
        .method(Method::POST)
        .uri(uri)
        .header("content-type", "application/json")
        .body(Body::from(body.to_string()))
        .expect("request");
    let resp = router.clone().oneshot(req).await.expect("response");
    let status = resp.status().as_u16();
    let bytes = resp.into_body().collect().await.expect("body").to_bytes();
    (
        status,
        serde_json::from_slice(&bytes).unwrap_or(Value::Null),
    )
}

/// The property: a success, or a client error whose body says what is wrong.
fn assert_answer(what: &str, status: u16, body: &Value) -> Result<(), TestCaseError> {
    prop_assert!(status < 500, "{what}: {status} {body}");
    if status >= 400 {
        let code = body["error"]["code"].as_str();
        prop_assert!(code.is_some(), "{what}: {status} without a code: {body}");
        prop_assert!(body["error"]["problem"].is_string(), "{what}: {body}");
        if code == Some("invalid_field") {
            let field = body["error"]["field"].as_str().unwrap_or_default();
            prop_assert!(!field.is_empty(), "{what}: no field named: {body}");
        }
    }
    Ok(())
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("runtime")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_fleet_specs_are_answered_with_a_4xx_naming_the_field(m in arb_mutation()) {
        let rt = runtime();
        let router = app(AppState::new(ServiceSettings::default()).expect("state"));
        let body = mutate(&fleet(), &m);
        let (status, reply) = rt.block_on(post(&router, "/v1/fleets", &body));
        assert_answer("create", status, &reply)?;
    }

    #[test]
    fn mutated_steps_are_answered_with_a_4xx_naming_the_field(m in arb_mutation()) {
        let rt = runtime();
        let router = app(AppState::new(ServiceSettings::default()).expect("state"));
        let (status, created) = rt.block_on(post(&router, "/v1/fleets", &fleet()));
        prop_assert_eq!(status, 201);
        let id = created["id"].as_str().expect("id").to_string();
        let step = json!({"sample": 3, "robots": fleet()["robots"].clone()});
        let body = mutate(&step, &m);
        let (status, reply) = rt.block_on(post(&router, &format!("/v1/fleets/{id}/step"), &body));
        assert_answer("step", status, &reply)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn mutated_stateless_solves_are_answered_with_a_4xx_naming_the_field(m in arb_mutation()) {
        let rt = runtime();
        let router = app(AppState::new(ServiceSettings::default()).expect("state"));
        let body = mutate(&json!({"fleet": fleet(), "sample": 0}), &m);
        let (status, reply) = rt.block_on(post(&router, "/v1/solve", &body));
        assert_answer("solve", status, &reply)?;
    }
}
