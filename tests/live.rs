//! The live view in Foxglove: a run streamed over Foxglove's WebSocket protocol and read by
//! a client of that protocol, a run recorded as MCAP and read back, and a server's fleets
//! bridged to Foxglove.
#![cfg(feature = "live")]

use foxglove::messages::SceneUpdate;
use foxglove::Decode;
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use smpc::live::bridge::fleet_prefix;
use smpc::live::{FoxgloveSink, RUN_PREFIX};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::sim::plant::Profile;
use smpc::sim::{plant_of, simulate_watched, SimOptions, SimOutput};
use smpc_formulations::{Controller, GreedyController, GreedySettings};
use std::collections::{BTreeMap, HashMap};
use std::time::Duration;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A client of Foxglove's protocol connected to `port`.
async fn connect(port: u16) -> Ws {
    let mut req = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .expect("request");
    req.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.sdk.v1".parse().expect("header"),
    );
    tokio_tungstenite::connect_async(req)
        .await
        .expect("connect")
        .0
}

/// Reads advertisements until `topic` is advertised (5 s at most); its channel id.
async fn channel_of(ws: &mut Ws, topic: &str, seen: &mut HashMap<String, Value>) -> u64 {
    let found = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            if let Some(c) = seen.get(topic) {
                return c["id"].as_u64().expect("id");
            }
            let Some(Ok(Message::Text(text))) = ws.next().await else {
                continue;
            };
            let v: Value = serde_json::from_str(&text).expect("json");
            if v["op"] == "advertise" {
                for c in v["channels"].as_array().expect("channels") {
                    let t = c["topic"].as_str().expect("topic").to_string();
                    seen.insert(t, c.clone());
                }
            }
        }
    })
    .await;
    found.expect("the topic was advertised")
}

/// Subscribes (subscription `sub`) to channel `id`.
async fn subscribe(ws: &mut Ws, sub: u32, id: u64) {
    let msg = json!({"op": "subscribe", "subscriptions": [{"id": sub, "channelId": id}]});
    ws.send(Message::Text(msg.to_string().into()))
        .await
        .expect("subscribe");
}

/// The next message on subscription `sub` (5 s at most), its payload.
async fn message_on(ws: &mut Ws, sub: u32) -> Option<Vec<u8>> {
    tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            match ws.next().await {
                Some(Ok(Message::Binary(b))) if b.len() > 13 && b[0] == 1 => {
                    let id = u32::from_le_bytes([b[1], b[2], b[3], b[4]]);
                    if id == sub {
                        return b[13..].to_vec();
                    }
                }
                Some(Ok(_)) => {}
                _ => std::future::pending::<()>().await,
            }
        }
    })
    .await
    .ok()
}

/// The robots' positions a `SceneUpdate` shows, by entity id.
fn robot_positions(update: &SceneUpdate) -> BTreeMap<String, (f64, f64)> {
    update
        .entities
        .iter()
        .filter(|e| e.id.starts_with("robot/"))
        .map(|e| {
            let p = e.cylinders[0]
                .pose
                .expect("pose")
                .position
                .expect("position");
            (e.id.clone(), (p.x, p.y))
        })
        .collect()
}

fn scenario() -> Scenario {
    Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario")
}

/// A short greedy run of `scenario` watched by `sink`.
fn run(scenario: &Scenario, sink: &mut FoxgloveSink, duration_s: f64) -> SimOutput {
    let mut controller: Box<dyn Controller> =
        Box::new(GreedyController::new(GreedySettings::default()).expect("greedy"));
    let options = SimOptions::new(Profile::Simulation, duration_s);
    let mut plant = plant_of(scenario, &options);
    simulate_watched(
        scenario,
        controller.as_mut(),
        &mut plant,
        &options,
        None,
        sink,
    )
    .expect("run")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_streamed_to_foxglove_shows_its_robots_where_they_are() {
    let mut sink = FoxgloveSink::new(Some("127.0.0.1:0"), None).expect("sink");
    sink.open(RUN_PREFIX);
    let port = sink.port().expect("port");
    let mut ws = connect(port).await;
    let mut seen = HashMap::new();
    let scene = channel_of(&mut ws, "/smpc/scene", &mut seen).await;
    for topic in [
        "/smpc/world",
        "/smpc/transforms",
        "/smpc/poses",
        "/smpc/stats",
        "/smpc/log",
    ] {
        channel_of(&mut ws, topic, &mut seen).await;
    }
    assert_eq!(seen["/smpc/scene"]["schemaName"], "foxglove.SceneUpdate");
    assert_eq!(
        seen["/smpc/transforms"]["schemaName"],
        "foxglove.FrameTransforms"
    );
    assert_eq!(seen["/smpc/poses"]["schemaName"], "foxglove.PosesInFrame");
    assert_eq!(seen["/smpc/log"]["schemaName"], "foxglove.Log");
    subscribe(&mut ws, 7, scene).await;
    assert!(sink.wait_for_subscriptions(1, Duration::from_secs(5)));
    let s = scenario();
    // the run finishes its watcher (every frame logged); the server serves until the sink
    // is dropped
    let (out, _sink) = tokio::task::spawn_blocking(move || (run(&s, &mut sink, 0.2), sink))
        .await
        .expect("run");
    let first = message_on(&mut ws, 7).await.expect("a scene update");
    let update = SceneUpdate::decode(first.as_slice()).expect("decodes");
    let shown = robot_positions(&update);
    assert_eq!(shown.len(), out.scenario.starts.len());
    // the first update is sample 0: every robot where the simulation had it
    for row in out.rows.iter().filter(|r| r.t_s == 0.0) {
        let (x, y) = shown[&format!("robot/r{}", row.robot)];
        assert_eq!((x, y), (row.pose.x_m, row.pose.y_m), "robot {}", row.robot);
    }
}

#[test]
fn a_run_recorded_as_mcap_has_a_message_per_sample_on_each_channel() {
    let dir = tempfile::tempdir().expect("dir");
    let path = dir.path().join("run.mcap");
    let mut sink = FoxgloveSink::new(None, Some(&path)).expect("sink");
    let s = scenario();
    // the run finishes its watcher: the file is complete when it returns
    let out = run(&s, &mut sink, 0.5);
    let samples = out.metrics.samples as usize;
    assert!(samples > 10);
    let bytes = std::fs::read(&path).expect("mcap");
    let mut per_topic: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut last_poses = None;
    for m in mcap::MessageStream::new(&bytes).expect("stream") {
        let m = m.expect("message");
        let schema = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        let entry = per_topic
            .entry(m.channel.topic.clone())
            .or_insert((0, schema));
        entry.0 += 1;
        if m.channel.topic == "/smpc/poses" {
            last_poses = Some(m.data.to_vec());
        }
    }
    for (topic, schema) in [
        ("/smpc/scene", "foxglove.SceneUpdate"),
        ("/smpc/transforms", "foxglove.FrameTransforms"),
        ("/smpc/poses", "foxglove.PosesInFrame"),
    ] {
        assert_eq!(per_topic[topic], (samples, schema.to_string()), "{topic}");
    }
    assert_eq!(per_topic["/smpc/stats"].0, samples);
    assert_eq!(
        per_topic["/smpc/world"].0, 1,
        "what stays put, once in half a second"
    );
    assert!(
        !per_topic.contains_key("/smpc/log"),
        "no fallback, no log line"
    );
    // every topic the repository's Foxglove layout shows is one the run recorded
    let layout = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/deploy/foxglove/smpc-layout.json"
    ))
    .expect("layout");
    let named: Vec<&str> = layout
        .split('"')
        .filter(|t| t.starts_with("/smpc/"))
        .map(|t| t.split('.').next().unwrap_or(t))
        .collect();
    assert!(named.len() >= 5, "{named:?}");
    for topic in named {
        assert!(
            per_topic.contains_key(topic) || topic == "/smpc/log",
            "{topic}"
        );
    }
    // the last poses are where the run's last sample had the robots
    let poses = foxglove::messages::PosesInFrame::decode(last_poses.expect("poses").as_slice())
        .expect("decodes");
    let last_t = out.rows.last().expect("rows").t_s;
    for row in out.rows.iter().filter(|r| r.t_s == last_t) {
        let p = poses.poses[row.robot].position.expect("position");
        assert_eq!((p.x, p.y), (row.pose.x_m, row.pose.y_m));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_servers_fleets_are_bridged_to_foxglove_a_prefix_per_fleet() {
    use axum::body::Body;
    use axum::http::Request;
    use tower::ServiceExt;
    let state = smpc_api::AppState::new(smpc_api::ServiceSettings::default()).expect("state");
    let port = smpc::live::bridge::start(&state, "127.0.0.1:0").expect("bridge");
    let router = smpc_api::app(state);
    let s = scenario();
    let spec = smpc::service::client::fleet_spec(
        &s,
        &smpc_formulations::ControllerSpec::Greedy(GreedySettings::default()),
    );
    let post = |uri: String, body: String| {
        let r = router.clone();
        async move {
            let req = Request::post(uri)
                .header("content-type", "application/json")
                .body(Body::from(body))
                .expect("request");
            let resp = r.oneshot(req).await.expect("response");
            let bytes = http_body_util::BodyExt::collect(resp.into_body())
                .await
                .expect("body");
            serde_json::from_slice::<Value>(&bytes.to_bytes()).expect("json")
        }
    };
    let created = post(
        "/v1/fleets".into(),
        serde_json::to_string(&spec).expect("spec"),
    )
    .await;
    let id = created["id"].as_str().expect("id").to_string();
    let step = |k: u64| {
        let body = json!({"sample": k, "robots": smpc::service::client::robot_poses(&s.starts)});
        post(format!("/v1/fleets/{id}/step"), body.to_string())
    };
    // the fleet's channels appear with its first step
    step(0).await;
    let mut ws = connect(port).await;
    let mut seen = HashMap::new();
    let topic = format!("{}/scene", fleet_prefix(&id));
    let channel = channel_of(&mut ws, &topic, &mut seen).await;
    subscribe(&mut ws, 3, channel).await;
    let mut update = None;
    for k in 1..50 {
        step(k).await;
        if let Some(b) = tokio::time::timeout(Duration::from_millis(200), message_on(&mut ws, 3))
            .await
            .ok()
            .flatten()
        {
            update = Some(b);
            break;
        }
    }
    let update = SceneUpdate::decode(update.expect("a scene update").as_slice()).expect("decodes");
    let shown = robot_positions(&update);
    assert_eq!(shown.len(), s.starts.len());
    for (i, p) in s.starts.iter().enumerate() {
        assert_eq!(shown[&format!("robot/r{i}")], (p.x_m, p.y_m));
    }
}
