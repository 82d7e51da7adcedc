//! The service through `app().oneshot(...)`, its bad-input table, limits, expiry, and the
//! OpenAPI document kept true.

use axum::body::Body;
use axum::http::{Method, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use smpc_api::{app, AppState, ServiceSettings, SolveOn};
use tower::ServiceExt;

fn fleet(robots: usize, controller: Value) -> Value {
    let path: Vec<Value> = (0..40)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 40.0;
            json!({"x_m": 1.2 * a.cos(), "y_m": 0.7 * a.sin()})
        })
        .collect();
    let robots: Vec<Value> = (0..robots)
        .map(|i| json!({"id": format!("r{i}"), "x_m": -1.2 + 0.3 * i as f64, "y_m": -0.85, "theta_rad": 0.0}))
        .collect();
    json!({
        "obstacles": [{"x_m": 0.0, "y_m": 0.7, "radius_m": 0.1}],
        "path": path,
        "controller": controller,
        "robots": robots,
    })
}

/// A short closed lane of 12 points near the bottom wall, a second path for robot r1.
fn lane() -> Value {
    let points: Vec<Value> = (0..12)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            json!({"x_m": 1.0 + 0.3 * a.cos(), "y_m": -0.5 + 0.12 * a.sin()})
        })
        .collect();
    json!(points)
}

/// The two-robot fleet with robot r1 on [`lane`].
fn with_lane() -> Value {
    let mut v = fleet(2, json!({"kind": "milp"}));
    v["tracks"] = json!([{"path": lane(), "robots": ["r1"]}]);
    v
}

fn poses(n: usize, dx: f64) -> Value {
    let robots: Vec<Value> = (0..n)
        .map(|i| json!({"id": format!("r{i}"), "x_m": -1.2 + 0.3 * i as f64 + dx, "y_m": -0.85, "theta_rad": 0.0}))
        .collect();
    json!(robots)
}

async fn call(
    router: &axum::Router,
    method: Method,
    uri: &str,
    body: Option<String>,
) -> (StatusCode, Value, axum::http::HeaderMap) {
    let req = Request::builder()
        .method(method)
        .uri(uri)
        .header("content-type", "application/json")
        .body(body.map(Body::from).unwrap_or_else(Body::empty))
        .expect("request");
    let resp = router.clone().oneshot(req).await.expect("response");
    let status = resp.status();
    let headers = resp.headers().clone();
    let bytes = resp.into_body().collect().await.expect("body").to_bytes();
    let value = serde_json::from_slice(&bytes)
        .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&bytes).into()));
    (status, value, headers)
}

/// Steps fleet `id` with sample `k` of `robots`; the status and the reply.
async fn step(r: &axum::Router, id: &str, k: u64, robots: Value) -> (StatusCode, Value) {
    let body = json!({"sample": k, "robots": robots}).to_string();
    let (s, v, _) = call(
        r,
        Method::POST,
        &format!("/v1/fleets/{id}/step"),
        Some(body),
    )
    .await;
    (s, v)
}

/// Creates a fleet and returns its id.
async fn create(r: &axum::Router, spec: Value) -> String {
    let (s, created, _) = call(r, Method::POST, "/v1/fleets", Some(spec.to_string())).await;
    assert_eq!(s, StatusCode::CREATED, "{created}");
    created["id"].as_str().expect("id").to_string()
}

fn router(settings: ServiceSettings) -> axum::Router {
    app(AppState::new(settings).expect("state"))
}

#[tokio::test]
async fn every_endpoint_works() {
    let r = router(ServiceSettings::default());
    let (s, v, _) = call(&r, Method::GET, "/healthz", None).await;
    assert_eq!((s, v["status"].as_str()), (StatusCode::OK, Some("ok")));

    let (s, created, _) = call(
        &r,
        Method::POST,
        "/v1/fleets",
        Some(fleet(3, json!({"kind": "milp"})).to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::CREATED, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    assert_eq!(
        created["effective"]["controller"]["horizon"], 5,
        "defaults filled in"
    );
    assert_eq!(created["effective"]["robots"], json!(["r0", "r1", "r2"]));

    for k in 0..3 {
        let (s, v) = step(&r, &id, k, poses(3, 0.005 * k as f64)).await;
        assert_eq!(s, StatusCode::OK, "{v}");
        assert_eq!(v["sample"], k);
        let robots = v["robots"].as_array().expect("robots");
        assert_eq!(robots.len(), 3);
        for c in robots {
            let u = c["v_mps"].as_f64().expect("v");
            let (vr, vl) = (
                c["right_mps"].as_f64().expect("r"),
                c["left_mps"].as_f64().expect("l"),
            );
            assert!((u - 0.5 * (vr + vl)).abs() < 1e-12);
            assert!((c["right_radps"].as_f64().expect("w") - vr / 0.016).abs() < 1e-9);
            assert_eq!(c["predicted"].as_array().map(Vec::len), Some(5));
        }
        assert!(v["report"]["status"].is_string());
        assert_eq!(v["deadline_missed"], false);
    }
    let (s, v, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!((s, v["steps"].as_u64()), (StatusCode::OK, Some(3)));

    let (s, m, _) = call(&r, Method::GET, "/metrics", None).await;
    let text = m.as_str().expect("text").to_string();
    assert_eq!(s, StatusCode::OK);
    for k in [
        "smpc_http_requests_total{route=\"/v1/fleets/{id}/step\",code=\"200\"} 3",
        "smpc_http_request_duration_seconds_bucket",
        "smpc_solves_total{status=",
        "smpc_sessions 1",
    ] {
        assert!(text.contains(k), "metrics lack {k}:\n{text}");
    }

    let (s, _, _) = call(&r, Method::DELETE, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!(s, StatusCode::NO_CONTENT);
    let (s, v, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!(
        (s, v["error"]["code"].as_str()),
        (StatusCode::NOT_FOUND, Some("not_found"))
    );

    // stateless: hand back what the first call returns
    let body = json!({"fleet": fleet(2, json!({"kind": "dvz"}))}).to_string();
    let (s, v, _) = call(&r, Method::POST, "/v1/solve", Some(body)).await;
    assert_eq!(s, StatusCode::OK, "{v}");
    let body = json!({
        "fleet": fleet(2, json!({"kind": "dvz"})),
        "sample": 1,
        "ref_indices": v["ref_indices"],
        "last_trajectory": v["last_trajectory"],
    })
    .to_string();
    let (s, v2, _) = call(&r, Method::POST, "/v1/solve", Some(body)).await;
    assert_eq!(s, StatusCode::OK, "{v2}");
    assert_eq!(v2["robots"].as_array().map(Vec::len), Some(2));
}

#[tokio::test]
async fn bad_input_is_a_4xx_naming_the_field() {
    let r = router(ServiceSettings {
        body_limit_bytes: 64 * 1024,
        ..Default::default()
    });
    let id = create(&r, fleet(2, json!({"kind": "greedy"}))).await;
    let step = format!("/v1/fleets/{id}/step");
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = fleet(2, json!({"kind": "milp"}));
        f(&mut v);
        v.to_string()
    };
    let big_path: Vec<Value> = (0..5000)
        .map(|k| json!({"x_m": k as f64 * 1e-4, "y_m": 0.5}))
        .collect();
    let cases: Vec<(&str, &str, String, StatusCode, Option<&str>)> = vec![
        ("malformed JSON", "/v1/fleets", "{\"path\": [".into(), StatusCode::BAD_REQUEST, None),
        ("an array for the body", "/v1/fleets", "[]".into(), StatusCode::UNPROCESSABLE_ENTITY, Some("body")),
        ("a number for the body", &step, " 5".into(), StatusCode::UNPROCESSABLE_ENTITY, Some("body")),
        ("an array for an obstacle", "/v1/fleets", with(&|v| v["obstacles"] = json!([[0.0, 0.7, 0.1]])), StatusCode::UNPROCESSABLE_ENTITY, Some("obstacles[0]")),
        ("NaN", "/v1/fleets", with(&|_| {}).replace("-0.85", "NaN"), StatusCode::BAD_REQUEST, None),
        ("unknown field", "/v1/fleets", with(&|v| v["colour"] = json!("red")), StatusCode::UNPROCESSABLE_ENTITY, Some("colour")),
        ("infinite number", "/v1/fleets", with(&|_| {}).replace("-0.85", "1e999"), StatusCode::BAD_REQUEST, Some("robots[0].y_m")),
        ("negative radius", "/v1/fleets", with(&|v| v["robot"] = json!({"radius_m": -0.1})), StatusCode::UNPROCESSABLE_ENTITY, Some("robot.radius_m")),
        ("negative obstacle", "/v1/fleets", with(&|v| v["obstacles"][0]["radius_m"] = json!(-1.0)), StatusCode::UNPROCESSABLE_ENTITY, Some("obstacles[0].radius_m")),
        ("horizon 0", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "milp", "horizon": 0})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.horizon")),
        ("absurd horizon", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "dvz", "horizon": 100000})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.horizon")),
        ("proximity too small", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "milp", "horizon": 20})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.proximity_radius_m")),
        ("more than one thread", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "milp", "group_threads": 2})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.group_threads")),
        ("HiGHS threads", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "milp", "threads": 2})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.threads")),
        ("HiGHS threads of pol", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "pol", "threads": 64})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.threads")),
        ("a wheel base of 1e-300 m", "/v1/fleets", with(&|v| v["robot"] = json!({"inter_wheel_m": 1e-300})), StatusCode::UNPROCESSABLE_ENTITY, Some("robot.inter_wheel_m")),
        ("a sample time of 1e-300 s", "/v1/fleets", with(&|v| v["sample_time_s"] = json!(1e-300)), StatusCode::UNPROCESSABLE_ENTITY, Some("sample_time_s")),
        ("a sample time of a day", "/v1/fleets", with(&|v| v["sample_time_s"] = json!(86400.0)), StatusCode::UNPROCESSABLE_ENTITY, Some("sample_time_s")),
        ("a robot 100 m wide", "/v1/fleets", with(&|v| v["robot"] = json!({"radius_m": 100.0})), StatusCode::UNPROCESSABLE_ENTITY, Some("robot.radius_m")),
        ("unknown key in a mode", "/v1/fleets", with(&|v| v["modes"] = json!({"modes": [{"name": "stop", "wheels": {"right_mps": 0.0, "left_mps": 0.0}, "colour": "red"}]})), StatusCode::UNPROCESSABLE_ENTITY, Some("modes.modes[0].colour")),
        ("more sequences than the search holds", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "dvz", "move_blocks": [1, 1, 1, 1, 1]})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.move_blocks")),
        ("a mode faster than the wheels", "/v1/fleets", with(&|v| v["modes"] = json!({"modes": [{"name": "stop", "wheels": {"right_mps": 0.0, "left_mps": 0.0}}, {"name": "fast", "wheels": {"right_mps": 5.0, "left_mps": 5.0}}]})), StatusCode::UNPROCESSABLE_ENTITY, Some("modes.modes[1].wheels.right_mps")),
        ("unknown preset", "/v1/fleets", with(&|v| v["modes"] = json!("fast")), StatusCode::UNPROCESSABLE_ENTITY, Some("modes")),
        ("unknown controller", "/v1/fleets", with(&|v| v["controller"] = json!({"kind": "pid"})), StatusCode::UNPROCESSABLE_ENTITY, Some("controller.kind")),
        ("too many robots", "/v1/fleets", fleet(smpc_api::types::MAX_ROBOTS + 1, json!({"kind": "greedy"})).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("robots")),
        ("repeated id", "/v1/fleets", with(&|v| v["robots"][1]["id"] = json!("r0")), StatusCode::UNPROCESSABLE_ENTITY, Some("robots[1].id")),
        ("body too large", "/v1/fleets", with(&|v| v["path"] = json!(big_path)), StatusCode::PAYLOAD_TOO_LARGE, None),
        ("wrong robot count", &step, json!({"sample": 1, "robots": poses(1, 0.0)}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("robots")),
        ("unknown id", &step, json!({"sample": 1, "robots": [{"id": "zz", "x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0}, {"id": "r1", "x_m": 0.3, "y_m": 0.0, "theta_rad": 0.0}]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("robots[0].id")),
        ("missing field", &step, json!({"robots": poses(2, 0.0)}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("body")),
        ("unknown session", "/v1/fleets/nope/step", json!({"sample": 1, "robots": poses(2, 0.0)}).to_string(), StatusCode::NOT_FOUND, None),
        ("bad ref index", "/v1/solve", json!({"fleet": fleet(2, json!({"kind": "greedy"})), "ref_indices": [0, 999]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("ref_indices[1]")),
        ("track of an unknown robot", "/v1/fleets", with(&|v| v["tracks"] = json!([{"path": lane(), "robots": ["zz"]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("tracks[0].robots[0]")),
        ("robot on two tracks", "/v1/fleets", with(&|v| v["tracks"] = json!([{"path": lane(), "robots": ["r1"]}, {"path": lane(), "robots": ["r1"]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("tracks[1].robots[0]")),
        ("track of no point", "/v1/fleets", with(&|v| v["tracks"] = json!([{"path": [], "robots": ["r1"]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("tracks[0].path")),
        ("track point inside an obstacle", "/v1/fleets", with(&|v| { v["obstacles"] = json!([{"x_m": 1.0, "y_m": 0.9, "radius_m": 0.1}]); v["tracks"] = json!([{"path": [{"x_m": 1.0, "y_m": 0.9}], "robots": ["r1"]}]) }), StatusCode::UNPROCESSABLE_ENTITY, Some("tracks[0].path")),
        ("track point not finite", "/v1/fleets", with(&|v| v["tracks"] = json!([{"path": lane(), "robots": ["r1"]}])).replace("\"tracks\":[{\"path\":[{", "\"tracks\":[{\"path\":[{\"x_m\":1e999,\"y_m\":0.0},{"), StatusCode::BAD_REQUEST, None),
        ("a fleet's field in a stateless solve", "/v1/solve", json!({"fleet": with(&|v| v["robot"] = json!({"radius_m": -0.1})).parse::<Value>().expect("json")}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("fleet.robot.radius_m")),
        ("a clockwise polygon", "/v1/fleets", with(&|v| v["polygons"] = json!([{"vertices": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 0.0, "y_m": 0.2}, {"x_m": 0.2, "y_m": 0.2}, {"x_m": 0.2, "y_m": 0.0}]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("polygons[0].vertices[1]")),
        ("a polygon not convex", "/v1/fleets", with(&|v| v["polygons"] = json!([{"vertices": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 0.4, "y_m": 0.0}, {"x_m": 0.2, "y_m": 0.1}, {"x_m": 0.4, "y_m": 0.4}, {"x_m": 0.0, "y_m": 0.4}]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("polygons[0].vertices[2]")),
        ("a polygon of two vertices", "/v1/fleets", with(&|v| v["polygons"] = json!([{"vertices": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 0.4, "y_m": 0.0}]}])), StatusCode::UNPROCESSABLE_ENTITY, Some("polygons[0].vertices")),
        ("too many polygons", "/v1/fleets", with(&|v| v["polygons"] = json!(vec![json!({"vertices": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 0.1, "y_m": 0.0}, {"x_m": 0.0, "y_m": 0.1}]}); smpc_api::types::MAX_FLEET_POLYGONS + 1])), StatusCode::UNPROCESSABLE_ENTITY, Some("polygons")),
        ("an agent faster than a runner", &step, json!({"sample": 1, "robots": poses(2, 0.0), "agents": [{"x_m": 0.0, "y_m": 0.0, "vx_mps": 9.0, "vy_mps": 0.0, "radius_m": 0.1}]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("agents[0].vx_mps")),
        ("an agent of no size", &step, json!({"sample": 1, "robots": poses(2, 0.0), "agents": [{"x_m": 0.0, "y_m": 0.0, "vx_mps": 0.0, "vy_mps": 0.0, "radius_m": 0.0}]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("agents[0].radius_m")),
        ("too many agents", &step, json!({"sample": 1, "robots": poses(2, 0.0), "agents": vec![json!({"x_m": 0.0, "y_m": 0.0, "vx_mps": 0.0, "vy_mps": 0.0, "radius_m": 0.1}); smpc_api::types::MAX_STEP_AGENTS + 1]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("agents")),
        ("an unknown key in an agent", &step, json!({"sample": 1, "robots": poses(2, 0.0), "agents": [{"x_m": 0.0, "y_m": 0.0, "vx_mps": 0.0, "vy_mps": 0.0, "radius_m": 0.1, "mood": "hurried"}]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("agents[0].mood")),
        ("an agent in a stateless solve", "/v1/solve", json!({"fleet": fleet(2, json!({"kind": "greedy"})), "agents": [{"x_m": 0.0, "y_m": f64::MAX, "vx_mps": 0.0, "vy_mps": 0.0, "radius_m": 0.1}]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("agents[0].y_m")),
        ("ref index past a track", "/v1/solve", json!({"fleet": with_lane(), "ref_indices": [30, 30]}).to_string(), StatusCode::UNPROCESSABLE_ENTITY, Some("ref_indices[1]")),
    ];
    for (name, uri, body, want, field) in cases {
        let (s, v, _) = call(&r, Method::POST, uri, Some(body)).await;
        assert_eq!(s, want, "{name}: {v}");
        assert!(v["error"]["problem"].is_string(), "{name}: {v}");
        if let Some(f) = field {
            assert_eq!(v["error"]["field"].as_str(), Some(f), "{name}: {v}");
        }
    }
    // every field of the obstacles' body has a default: as an array it read as no obstacles
    let obstacles = format!("/v1/fleets/{id}/obstacles");
    let (s, v, _) = call(&r, Method::PUT, &obstacles, Some("[]".into())).await;
    assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{v}");
    assert_eq!(v["error"]["field"], "body", "{v}");
}

/// A lone robot at the origin heading +x towards a reference far ahead, and what its first
/// command is with `agents` (an agent body of the step).
async fn first_command(r: &axum::Router, id: &str, k: u64, agents: Value) -> Value {
    let body = json!({
        "sample": k,
        "robots": [{"id": "r0", "x_m": -0.6, "y_m": 0.0, "theta_rad": 0.0}],
        "agents": agents,
    });
    let (s, v, _) = call(
        r,
        Method::POST,
        &format!("/v1/fleets/{id}/step"),
        Some(body.to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::OK, "{v}");
    v["robots"][0].clone()
}

fn lone_robot() -> Value {
    let path: Vec<Value> = (0..12)
        .map(|k| json!({"x_m": -0.3 + 0.1 * k as f64, "y_m": 0.0}))
        .collect();
    json!({
        "path": path,
        "robots": [{"id": "r0", "x_m": -0.6, "y_m": 0.0, "theta_rad": 0.0}],
    })
}

#[tokio::test]
async fn a_step_plans_round_its_agents_and_the_obstacles_can_be_replaced() {
    let r = router(ServiceSettings::default());
    let id = create(&r, lone_robot()).await;
    let free = first_command(&r, &id, 0, json!([])).await;
    assert_eq!(free["mode_name"], "straight", "{free}");
    // a walker right ahead, coming at it: not straight on into it
    let walker = json!([{"id": "w", "x_m": -0.35, "y_m": 0.0, "vx_mps": -0.25, "vy_mps": 0.0, "radius_m": 0.1}]);
    let met = first_command(&r, &id, 1, walker.clone()).await;
    assert_ne!(met["mode_name"], "straight", "{met}");
    // the same walker walking away is no reason to stop
    let away = json!([{"id": "w", "x_m": -0.2, "y_m": 0.0, "vx_mps": 0.25, "vy_mps": 0.0, "radius_m": 0.1}]);
    let follows = first_command(&r, &id, 2, away).await;
    assert_eq!(follows["mode_name"], "straight", "{follows}");
    // a wall put across its way while it runs
    let uri = format!("/v1/fleets/{id}/obstacles");
    let wall = json!({"polygons": [{"vertices": [
        {"x_m": -0.5, "y_m": -0.3}, {"x_m": -0.46, "y_m": -0.3},
        {"x_m": -0.46, "y_m": 0.3}, {"x_m": -0.5, "y_m": 0.3}]}]});
    let (s, v, _) = call(&r, Method::PUT, &uri, Some(wall.to_string())).await;
    assert_eq!(s, StatusCode::NO_CONTENT, "{v}");
    let blocked = first_command(&r, &id, 3, json!([])).await;
    assert_ne!(blocked["mode_name"], "straight", "{blocked}");
    let bad = json!({"polygons": [{"vertices": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 0.0, "y_m": 0.1}, {"x_m": 0.1, "y_m": 0.0}]}]});
    let (s, v, _) = call(&r, Method::PUT, &uri, Some(bad.to_string())).await;
    assert_eq!(
        (s, v["error"]["field"].as_str()),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("polygons[0].vertices[1]")
        ),
        "{v}"
    );
    let (s, _, _) = call(
        &r,
        Method::PUT,
        "/v1/fleets/nope/obstacles",
        Some("{}".into()),
    )
    .await;
    assert_eq!(s, StatusCode::NOT_FOUND);
    // cleared again: forward
    let (s, _, _) = call(&r, Method::PUT, &uri, Some("{}".into())).await;
    assert_eq!(s, StatusCode::NO_CONTENT);
    let clear = first_command(&r, &id, 4, json!([])).await;
    assert_eq!(clear["mode_name"], "straight", "{clear}");
}

#[tokio::test]
async fn a_saturated_service_answers_503_with_retry_after() {
    let r = router(ServiceSettings {
        max_concurrent_solves: 1,
        queue_wait_s: 0.0,
        request_deadline_s: 5.0,
        ..Default::default()
    });
    // three fleets, one slot, a solve far longer than reading a request; steps of one fleet
    // would race its own session lock (a busy stop) against the slot
    let mut uris = Vec::new();
    for _ in 0..3 {
        let id = create(&r, slow_fleet(0.3)).await;
        uris.push(format!("/v1/fleets/{id}/step"));
    }
    let body = json!({"sample": 0, "robots": poses(5, 0.0)}).to_string();
    let (a, b, c) = tokio::join!(
        call(&r, Method::POST, &uris[0], Some(body.clone())),
        call(&r, Method::POST, &uris[1], Some(body.clone())),
        call(&r, Method::POST, &uris[2], Some(body.clone())),
    );
    let statuses = [a.0, b.0, c.0];
    assert!(statuses.contains(&StatusCode::OK), "{statuses:?}");
    let busy: Vec<_> = [a, b, c]
        .into_iter()
        .filter(|x| x.0 == StatusCode::SERVICE_UNAVAILABLE)
        .collect();
    assert!(!busy.is_empty(), "{statuses:?}");
    for (_, v, h) in busy {
        assert_eq!(
            h.get("retry-after").and_then(|v| v.to_str().ok()),
            Some("1")
        );
        assert_eq!(v["error"]["code"], "saturated");
    }
}

#[tokio::test]
async fn a_request_waits_a_little_for_a_slot() {
    // two fleets, one slot: the second waits for the first instead of being refused
    let r = router(ServiceSettings {
        max_concurrent_solves: 1,
        queue_wait_s: 0.5,
        request_deadline_s: 5.0,
        ..Default::default()
    });
    let a = create(&r, fleet(5, json!({"kind": "milp"}))).await;
    let b = create(&r, fleet(5, json!({"kind": "milp"}))).await;
    let body = json!({"sample": 0, "robots": poses(5, 0.0)}).to_string();
    let (ua, ub) = (
        format!("/v1/fleets/{a}/step"),
        format!("/v1/fleets/{b}/step"),
    );
    let (x, y) = tokio::join!(
        call(&r, Method::POST, &ua, Some(body.clone())),
        call(&r, Method::POST, &ub, Some(body.clone())),
    );
    assert_eq!(
        (x.0, y.0),
        (StatusCode::OK, StatusCode::OK),
        "{} {}",
        x.1,
        y.1
    );
    assert_eq!(x.1["deadline_missed"], false);
    assert_eq!(y.1["deadline_missed"], false);
}

#[tokio::test]
async fn idle_sessions_expire() {
    let r = router(ServiceSettings {
        session_idle_s: 0.05,
        ..Default::default()
    });
    let id = create(&r, fleet(2, json!({"kind": "greedy"}))).await;
    let (s, _, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!(s, StatusCode::OK);
    tokio::time::sleep(std::time::Duration::from_millis(120)).await;
    let (s, _, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!(s, StatusCode::NOT_FOUND);
    let (_, h, _) = call(&r, Method::GET, "/healthz", None).await;
    assert_eq!(h["sessions"], 0);
}

/// A fleet whose first step takes far longer than a millisecond: the linearised MILP with a
/// long horizon and a time limit of `time_limit_s`.
fn slow_fleet(time_limit_s: f64) -> Value {
    fleet(
        5,
        json!({"kind": "milp", "formulation": {"kind": "linearised"}, "horizon": 20, "time_limit_s": time_limit_s, "proximity_radius_m": 1.0}),
    )
}

async fn missed_deadline_answers_stop(solve_on: SolveOn) {
    // tokio's timer rounds the deadline up to a millisecond, far less than the slow solve
    let r = router(ServiceSettings {
        request_deadline_s: 1e-6,
        solve_on,
        ..Default::default()
    });
    let id = create(&r, slow_fleet(1e-6)).await;
    let body = json!({"sample": 0, "robots": poses(5, 0.0)}).to_string();
    let (s, v, _) = call(
        &r,
        Method::POST,
        &format!("/v1/fleets/{id}/step"),
        Some(body),
    )
    .await;
    assert_eq!(s, StatusCode::OK, "{v}");
    assert_eq!(v["deadline_missed"], true, "{solve_on:?}");
    assert_eq!(v["report"]["status"], "fallback_stop");
    for c in v["robots"].as_array().expect("robots") {
        assert_eq!(
            (c["v_mps"].as_f64(), c["omega_radps"].as_f64()),
            (Some(0.0), Some(0.0))
        );
    }
}

#[tokio::test]
async fn a_missed_deadline_answers_stop_and_says_so_from_the_pool() {
    missed_deadline_answers_stop(SolveOn::BlockingPool).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_missed_deadline_answers_stop_and_says_so_on_the_request_thread() {
    missed_deadline_answers_stop(SolveOn::RequestThread).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 1)]
async fn the_runtime_keeps_serving_while_a_solve_runs_on_the_request_thread() {
    // one worker: a solve that held it would hold every other request too
    let r = router(ServiceSettings {
        solve_on: SolveOn::RequestThread,
        request_deadline_s: 5.0,
        ..Default::default()
    });
    let id = create(&r, slow_fleet(0.5)).await;
    let body = json!({"sample": 0, "robots": poses(5, 0.0)}).to_string();
    let uri = format!("/v1/fleets/{id}/step");
    let solver = r.clone();
    let solve = tokio::spawn(async move {
        let out = call(&solver, Method::POST, &uri, Some(body)).await;
        (out, std::time::Instant::now())
    });
    // ask for /healthz again and again while the solve runs: every answer comes back at once
    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    let mut answered = Vec::new();
    while !solve.is_finished() && answered.len() < 20 {
        let health = r.clone();
        let (s, _, _) =
            tokio::spawn(async move { call(&health, Method::GET, "/healthz", None).await })
                .await
                .expect("health task");
        assert_eq!(s, StatusCode::OK);
        answered.push(std::time::Instant::now());
        tokio::time::sleep(std::time::Duration::from_millis(2)).await;
    }
    let ((s, v, _), solved_at) = solve.await.expect("solve task");
    assert_eq!(s, StatusCode::OK, "{v}");
    assert_eq!(v["deadline_missed"], false, "{v}");
    assert!(
        answered.first().is_some_and(|t| *t < solved_at),
        "no /healthz answer while the solve ran"
    );
}

/// Checks `value` against an OpenAPI schema: types, required properties, refs, arrays.
fn conforms(doc: &Value, schema: &Value, value: &Value, at: &str) -> Result<(), String> {
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        let name = r.trim_start_matches("#/components/schemas/");
        return conforms(doc, &doc["components"]["schemas"][name], value, at);
    }
    if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
        return if options.iter().any(|o| conforms(doc, o, value, at).is_ok()) {
            Ok(())
        } else {
            Err(format!("{at}: matches no oneOf option"))
        };
    }
    let types: Vec<&str> = match &schema["type"] {
        Value::String(t) => vec![t.as_str()],
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
        _ => vec![],
    };
    if !types.is_empty() {
        let ok = types.iter().any(|t| match *t {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "boolean" => value.is_boolean(),
            "null" => value.is_null(),
            _ => false,
        });
        if !ok {
            return Err(format!("{at}: {value} is not {types:?}"));
        }
    }
    if let Some(c) = schema.get("const") {
        if c != value {
            return Err(format!("{at}: {value} is not {c}"));
        }
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array) {
        if !allowed.contains(value) {
            return Err(format!("{at}: {value} is not one of {allowed:?}"));
        }
    }
    if let Some(x) = value.as_f64() {
        let bound = |key: &str| schema.get(key).and_then(Value::as_f64);
        let inside = bound("minimum").is_none_or(|b| x >= b)
            && bound("maximum").is_none_or(|b| x <= b)
            && bound("exclusiveMinimum").is_none_or(|b| x > b)
            && bound("exclusiveMaximum").is_none_or(|b| x < b);
        if !inside {
            return Err(format!("{at}: {x} is outside the schema's bounds"));
        }
    }
    if let (Some(req), Some(obj)) = (
        schema.get("required").and_then(Value::as_array),
        value.as_object(),
    ) {
        for k in req.iter().filter_map(Value::as_str) {
            if !obj.contains_key(k) {
                return Err(format!("{at}: lacks required `{k}`"));
            }
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(Value::as_object),
        value.as_object(),
    ) {
        for (k, v) in obj {
            if let Some(s) = props.get(k) {
                conforms(doc, s, v, &format!("{at}.{k}"))?;
            } else if schema.get("additionalProperties") == Some(&Value::Bool(false)) {
                return Err(format!("{at}: `{k}` is not in the schema"));
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), value.as_array()) {
        for (i, v) in arr.iter().enumerate() {
            conforms(doc, items, v, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}

#[tokio::test]
async fn the_openapi_document_is_true() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
        .expect("openapi.yaml");
    let yaml: serde_yaml::Value = serde_yaml::from_str(&text).expect("yaml");
    let doc: Value = serde_json::to_value(yaml).expect("as json");
    assert_eq!(doc["openapi"], "3.1.0");
    // a live stream (`GET /v1/live`) ends at once, so that calling every route ends
    let r = router(ServiceSettings {
        live_stream_max_s: 0.05,
        ..ServiceSettings::default()
    });
    let schema = |name: &str| json!({"$ref": format!("#/components/schemas/{name}")});

    // sample requests conform to the request schemas
    let spec = fleet(2, json!({"kind": "milp"}));
    conforms(&doc, &schema("FleetSpec"), &spec, "FleetSpec").expect("request");
    let step_req = json!({"sample": 0, "robots": poses(2, 0.0)});
    conforms(&doc, &schema("StepRequest"), &step_req, "StepRequest").expect("request");

    // every documented route answers, and what it answers conforms
    let (s, created, _) = call(&r, Method::POST, "/v1/fleets", Some(spec.to_string())).await;
    assert_eq!(s, StatusCode::CREATED);
    conforms(&doc, &schema("FleetCreated"), &created, "FleetCreated").expect("response");
    let id = created["id"].as_str().expect("id").to_string();
    let (s, v, _) = call(
        &r,
        Method::POST,
        &format!("/v1/fleets/{id}/step"),
        Some(step_req.to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::OK);
    conforms(&doc, &schema("StepResponse"), &v, "StepResponse").expect("response");
    let (_, v, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    conforms(&doc, &schema("FleetStatus"), &v, "FleetStatus").expect("response");
    let (_, v, _) = call(&r, Method::GET, "/healthz", None).await;
    conforms(&doc, &schema("Health"), &v, "Health").expect("response");
    let solve_req = json!({"fleet": spec});
    conforms(&doc, &schema("SolveRequest"), &solve_req, "SolveRequest").expect("request");
    let (_, v, _) = call(&r, Method::POST, "/v1/solve", Some(solve_req.to_string())).await;
    conforms(&doc, &schema("SolveResponse"), &v, "SolveResponse").expect("response");
    let (_, v, _) = call(
        &r,
        Method::POST,
        "/v1/fleets/nope/step",
        Some(step_req.to_string()),
    )
    .await;
    conforms(&doc, &schema("Error"), &v, "Error").expect("response");

    let paths = doc["paths"].as_object().expect("paths");
    for (path, item) in paths {
        for method in ["get", "post", "delete"] {
            if item.get(method).is_none() {
                continue;
            }
            let uri = path.replace("{id}", &id);
            let m = Method::from_bytes(method.to_uppercase().as_bytes()).expect("method");
            let body = (method == "post").then(|| "{}".to_string());
            let (s, _, _) = call(&r, m, &uri, body).await;
            assert!(
                s != StatusCode::METHOD_NOT_ALLOWED
                    && (s != StatusCode::NOT_FOUND || path.contains("{id}")),
                "{method} {path}: {s}"
            );
        }
    }
}

#[tokio::test]
async fn a_replica_tags_its_ids_and_a_fleet_made_again_goes_on_where_it_was() {
    let r = router(ServiceSettings {
        replica_tag: "r2".into(),
        ..ServiceSettings::default()
    });
    let id = create(&r, fleet(2, json!({"kind": "greedy"}))).await;
    assert!(id.starts_with("r2-f") && id.len() == 3 + 33, "{id}");
    // created again with the reference indices of the lost session
    let mut spec = fleet(2, json!({"kind": "greedy"}));
    spec["ref_indices"] = json!([7, 12]);
    let id = create(&r, spec.clone()).await;
    let (_, status, _) = call(&r, Method::GET, &format!("/v1/fleets/{id}"), None).await;
    assert_eq!(status["ref_indices"], json!([7, 12]));
    for (bad, field) in [
        (json!([7]), "ref_indices"),
        (json!([7, 40]), "ref_indices[1]"),
    ] {
        spec["ref_indices"] = bad;
        let (s, v, _) = call(&r, Method::POST, "/v1/fleets", Some(spec.to_string())).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{v}");
        assert_eq!(v["error"]["field"], field, "{v}");
    }
    for tag in ["R1", "r-1", "a-very-long-replica-tag"] {
        let bad = ServiceSettings {
            replica_tag: tag.into(),
            ..ServiceSettings::default()
        };
        assert!(AppState::new(bad).is_err(), "{tag}");
    }
}

#[tokio::test]
async fn a_robot_on_a_track_follows_its_own_path() {
    let r = router(ServiceSettings::default());
    let id = create(&r, with_lane()).await;
    let lane = lane();
    let on_lane = |p: &Value| {
        lane.as_array().expect("lane").iter().any(|q| {
            (q["x_m"].as_f64() == p["x_m"].as_f64()) && (q["y_m"].as_f64() == p["y_m"].as_f64())
        })
    };
    for k in 0..3 {
        let (s, v) = step(&r, &id, k, poses(2, 0.0)).await;
        assert_eq!(s, StatusCode::OK, "{v}");
        let refs: Vec<&Value> = v["robots"]
            .as_array()
            .expect("robots")
            .iter()
            .map(|c| &c["reference"])
            .collect();
        assert!(!on_lane(refs[0]) && on_lane(refs[1]), "{v}");
        assert!(
            v["robots"][1]["ref_index"].as_u64().expect("index") < 12,
            "{v}"
        );
    }
}

#[tokio::test]
async fn a_track_of_one_point_is_a_goal() {
    let r = router(ServiceSettings::default());
    let mut spec = fleet(2, json!({"kind": "milp"}));
    let goal = json!({"x_m": 0.6, "y_m": -0.4});
    spec["tracks"] = json!([{"path": [goal], "robots": ["r1"]}]);
    let id = create(&r, spec).await;
    for k in 0..3 {
        let (s, v) = step(&r, &id, k, poses(2, 0.0)).await;
        assert_eq!(s, StatusCode::OK, "{v}");
        assert_eq!(v["robots"][1]["reference"], goal, "{v}");
        assert_eq!(v["robots"][1]["ref_index"], json!(0), "{v}");
        assert_ne!(v["robots"][0]["reference"], goal, "{v}");
    }
}

#[tokio::test]
async fn the_examples_of_the_openapi_document_are_accepted() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
        .expect("openapi.yaml");
    let yaml: serde_yaml::Value = serde_yaml::from_str(&text).expect("yaml");
    let doc: Value = serde_json::to_value(yaml).expect("as json");
    let example = |path: &str| {
        doc["paths"][path]["post"]["requestBody"]["content"]["application/json"]["example"].clone()
    };
    let r = router(ServiceSettings::default());
    let (s, created, _) = call(
        &r,
        Method::POST,
        "/v1/fleets",
        Some(example("/v1/fleets").to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::CREATED, "{created}");
    let id = created["id"].as_str().expect("id");
    let (s, stepped, _) = call(
        &r,
        Method::POST,
        &format!("/v1/fleets/{id}/step"),
        Some(example("/v1/fleets/{id}/step").to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::OK, "{stepped}");
    let (s, solved, _) = call(
        &r,
        Method::POST,
        "/v1/solve",
        Some(example("/v1/solve").to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::OK, "{solved}");
    let put = doc["paths"]["/v1/fleets/{id}/obstacles"]["put"]["requestBody"]["content"]
        ["application/json"]["example"]
        .clone();
    let (s, replaced, _) = call(
        &r,
        Method::PUT,
        &format!("/v1/fleets/{id}/obstacles"),
        Some(put.to_string()),
    )
    .await;
    assert_eq!(s, StatusCode::NO_CONTENT, "{replaced}");
    // and every link of a created fleet names an operation of the document
    let links = &doc["paths"]["/v1/fleets"]["post"]["responses"]["201"]["links"];
    let operations: Vec<&Value> = doc["paths"]
        .as_object()
        .expect("paths")
        .values()
        .flat_map(|p| p.as_object().into_iter().flat_map(|o| o.values()))
        .filter_map(|op| op.get("operationId"))
        .collect();
    for (name, link) in links.as_object().expect("links") {
        assert!(
            operations.contains(&&link["operationId"]),
            "link {name} names no operation"
        );
    }
    assert_eq!(links.as_object().map(|l| l.len()), Some(4));
}

#[tokio::test]
async fn whole_numbers_written_with_a_point_are_integers() {
    // JSON has one number type: `5.0` is an integer to JSON Schema, so the server takes it
    // wherever a count goes; `5.5` is not one
    let r = router(ServiceSettings::default());
    let spec = fleet(2, json!({"kind": "milp", "horizon": 5.0}));
    let (s, created, _) = call(&r, Method::POST, "/v1/fleets", Some(spec.to_string())).await;
    assert_eq!(s, StatusCode::CREATED, "{created}");
    let id = created["id"].as_str().expect("id");
    let uri = format!("/v1/fleets/{id}/step");
    let body = json!({"sample": 3.0, "robots": poses(2, 0.0)}).to_string();
    let (s, v, _) = call(&r, Method::POST, &uri, Some(body)).await;
    assert_eq!(s, StatusCode::OK, "{v}");
    for sample in [json!(3.5), json!(9007199254740992u64), json!(3.7e21)] {
        let body = json!({"sample": sample, "robots": poses(2, 0.0)}).to_string();
        let (s, v, _) = call(&r, Method::POST, &uri, Some(body)).await;
        assert_eq!(
            (s, v["error"]["field"].as_str()),
            (StatusCode::UNPROCESSABLE_ENTITY, Some("sample")),
            "{sample}: {v}"
        );
    }
}
