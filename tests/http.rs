//! A real server on a free loopback port, driven by the fleet client in closed loop.

use smpc::controllers::{controller_spec, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::service::client::{spawn_local_server, Http};
use smpc::service::remote::RemoteController;
use smpc::sim::plant::Profile;
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::MilpSettings;

fn server() -> String {
    spawn_local_server().expect("server")
}

#[test]
fn the_fleet_client_runs_a_closed_loop_over_http() {
    let url = server();
    let scenario =
        Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario");
    for kind in [ControllerKind::Milp, ControllerKind::Dvz] {
        let spec = controller_spec(kind, &MilpSettings::default()).expect("spec");
        let mut remote = RemoteController::new(&url, &scenario, &spec).expect("session");
        let run = simulate(
            &scenario,
            &mut remote,
            &SimOptions::new(Profile::Simulation, 3.0),
            None,
        )
        .expect("run");
        let m = &run.metrics;
        assert_eq!(m.samples, 91);
        assert_eq!(
            (
                m.collisions_obstacle,
                m.collisions_robot,
                m.boundary_violations
            ),
            (0, 0, 0)
        );
        assert!(m.controller.contains("(http)"));
        // the same run in process gives the same reference bookkeeping shape
        assert_eq!(m.references_reached_per_robot.len(), 5);
        remote.close().expect("delete");
    }
    let mut http = Http::connect(&url).expect("connect");
    let (status, health) = http.call("GET", "/healthz").expect("health");
    assert_eq!(
        (status, health["sessions"].as_u64()),
        (200, Some(0)),
        "sessions were deleted"
    );
}

#[test]
fn smpc_simulate_can_ask_a_server() {
    let url = server();
    let tmp = tempfile::tempdir().expect("tmp");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args([
            "simulate",
            "--path",
            "drop",
            "--duration-s",
            "2",
            "--controller",
            "greedy",
            "--server",
            &url,
            "--out",
        ])
        .arg(tmp.path())
        .status()
        .expect("run");
    assert!(status.success());
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("metrics.json")).expect("metrics"),
    )
    .expect("json");
    assert_eq!(m["controller"], "greedy (http)");
    assert_eq!(m["samples"], 61);
}

/// A stand-in server: `201` for the first request, then `503` for every step.
fn busy_server() -> String {
    use std::io::{BufRead, BufReader, Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let url = format!("http://{}", listener.local_addr().expect("addr"));
    std::thread::spawn(move || {
        let Ok((stream, _)) = listener.accept() else {
            return;
        };
        let mut reader = BufReader::new(stream.try_clone().expect("clone"));
        let mut writer = stream;
        for k in 0.. {
            let mut length = 0;
            let mut line = String::new();
            loop {
                line.clear();
                if reader.read_line(&mut line).unwrap_or(0) == 0 {
                    return;
                }
                if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                    length = v.trim().parse().unwrap_or(0);
                }
                if line == "\r\n" {
                    break;
                }
            }
            let mut body = vec![0; length];
            let _ = reader.read_exact(&mut body);
            let (status, reply) = if k == 0 {
                ("201 Created", r#"{"id":"busy"}"#)
            } else {
                (
                    "503 Service Unavailable",
                    r#"{"error":{"code":"saturated","field":null,"problem":"busy"}}"#,
                )
            };
            let msg = format!("HTTP/1.1 {status}\r\nContent-Type: application/json\r\nRetry-After: 1\r\nContent-Length: {}\r\n\r\n{reply}", reply.len());
            if writer.write_all(msg.as_bytes()).is_err() {
                return;
            }
        }
    });
    url
}

#[test]
fn a_busy_service_makes_the_client_stop() {
    use smpc_formulations::Controller;
    use smpc_formulations::Point;
    use smpc_formulations::Problem;
    let scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let mut remote = RemoteController::new(&busy_server(), &scenario, &spec).expect("session");
    let scene = scenario.scene();
    let refs: Vec<Point> = scenario.starts.iter().map(|p| p.point()).collect();
    let plan = remote
        .plan(&Problem {
            agents: &[],
            scene: &scene,
            poses: &scenario.starts,
            references: &refs,
        })
        .expect("a 503 is a stop, not an error");
    assert_eq!(
        plan.report.status,
        smpc_formulations::SolveStatus::FallbackStop
    );
    assert!((0..5).all(|i| plan.mode(i) == smpc_formulations::STOP));
}

/// Steps a fresh session of the star scenario once with its robots listed in `order`;
/// returns the reply's robots by id.
fn step_in_order(
    http: &mut smpc::service::client::Http,
    scenario: &Scenario,
    order: &[usize],
) -> std::collections::BTreeMap<String, serde_json::Value> {
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let body = smpc::service::client::fleet_spec(scenario, &spec);
    let (status, created) = http
        .request("POST", "/v1/fleets", Some(&body))
        .expect("create");
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    let poses = smpc::service::client::robot_poses(&scenario.starts);
    let robots: Vec<_> = order.iter().map(|&i| poses[i].clone()).collect();
    let step = serde_json::json!({"sample": 0, "robots": robots});
    let (status, reply) = http
        .request("POST", &format!("/v1/fleets/{id}/step"), Some(&step))
        .expect("step");
    assert_eq!(status, 200, "{reply}");
    reply["robots"]
        .as_array()
        .expect("robots")
        .iter()
        .map(|r| (r["id"].as_str().expect("id").to_string(), r.clone()))
        .collect()
}

#[test]
fn a_step_matches_robots_by_id_not_by_position() {
    let url = server();
    let mut http = smpc::service::client::Http::connect(&url).expect("connect");
    let scenario =
        Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario");
    let n = scenario.starts.len();
    let forward = step_in_order(&mut http, &scenario, &(0..n).collect::<Vec<_>>());
    let reversed = step_in_order(&mut http, &scenario, &(0..n).rev().collect::<Vec<_>>());
    assert_eq!(forward.len(), n);
    for (i, start) in scenario.starts.iter().enumerate() {
        let id = format!("r{i}");
        let (a, b) = (&forward[&id], &reversed[&id]);
        assert_eq!(a["mode"], b["mode"], "{id}: the order changed its command");
        assert_eq!(a["predicted"], b["predicted"], "{id}");
        // its plan starts where it stands, not where another robot does
        let first = &b["predicted"][0];
        let dx = first["x_m"].as_f64().expect("x") - start.x_m;
        let dy = first["y_m"].as_f64().expect("y") - start.y_m;
        assert!(
            dx.hypot(dy) < 0.01,
            "{id}: predicted {first} from {start:?}"
        );
    }
}

#[test]
fn a_repeated_robot_id_at_step_is_a_422_naming_it() {
    let url = server();
    let mut http = smpc::service::client::Http::connect(&url).expect("connect");
    let scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let (_, created) = http
        .request(
            "POST",
            "/v1/fleets",
            Some(&smpc::service::client::fleet_spec(&scenario, &spec)),
        )
        .expect("create");
    let id = created["id"].as_str().expect("id").to_string();
    let mut robots = smpc::service::client::robot_poses(&scenario.starts);
    robots[3] = robots[1].clone();
    let step = serde_json::json!({"sample": 0, "robots": robots});
    let (status, reply) = http
        .request("POST", &format!("/v1/fleets/{id}/step"), Some(&step))
        .expect("step");
    assert_eq!(status, 422, "{reply}");
    assert_eq!(reply["error"]["field"], "robots[3].id", "{reply}");
}

#[test]
fn a_tiled_fleet_over_http_follows_the_same_paths_as_in_process() {
    // ten robots on two tiles, each tile a path of its own: the server's sessions track
    // every robot on its own path, as the simulator does in process (greedy: no clock)
    let url = server();
    let run = |server: Option<&str>| -> serde_json::Value {
        let tmp = tempfile::tempdir().expect("tmp");
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_smpc"));
        cmd.args(["simulate", "--robots", "10", "--duration-s", "3"])
            .args(["--controller", "greedy", "--out"])
            .arg(tmp.path());
        if let Some(u) = server {
            cmd.args(["--server", u]);
        }
        assert!(cmd.status().expect("run").success());
        serde_json::from_str(
            &std::fs::read_to_string(tmp.path().join("metrics.json")).expect("metrics"),
        )
        .expect("json")
    };
    let (local, remote) = (run(None), run(Some(&url)));
    assert_eq!(remote["controller"], "greedy (http)");
    assert_eq!(local["mean_cost"], remote["mean_cost"], "{local} {remote}");
    assert_eq!(
        local["references_reached_per_robot"],
        remote["references_reached_per_robot"]
    );
}
