//! A real server on a free loopback port, driven by the fleet client in closed loop.

use smpc::client::{Http, RemoteController};
use smpc::controllers::{controller_spec, ControllerKind};
use smpc::paths::PathKind;
use smpc::plant::Profile;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::milp::MilpSettings;

fn server() -> String {
    let rt = tokio::runtime::Runtime::new().expect("runtime");
    let listener = rt
        .block_on(tokio::net::TcpListener::bind("127.0.0.1:0"))
        .expect("bind");
    let url = format!("http://{}", listener.local_addr().expect("addr"));
    let state = smpc_api::AppState::new(smpc_api::ServiceSettings::default()).expect("state");
    std::thread::spawn(move || rt.block_on(smpc_api::serve(listener, state)));
    url
}

#[test]
fn the_fleet_client_runs_a_closed_loop_over_http() {
    let url = server();
    let scenario =
        Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario");
    for kind in [ControllerKind::Milp, ControllerKind::Dvz] {
        let spec = controller_spec(kind, &MilpSettings::default());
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
    let (status, health) = http.request("GET", "/healthz", None).expect("health");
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
