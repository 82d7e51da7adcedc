//! `smpc compare --plant robotarium`: the Robotarium's own simulator as the plant, the
//! controllers through a local service. Needs the simulator's venv, which the test command
//! makes (`bash scripts/robotarium.sh --setup-only`).

use std::path::PathBuf;
use std::process::Command;

fn python() -> PathBuf {
    let venv =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/robotarium-2.1-venv/bin/python");
    assert!(
        venv.exists(),
        "{} is missing: run `bash scripts/robotarium.sh --setup-only` first (the test command does)",
        venv.display()
    );
    venv
}

#[test]
fn table_ii_runs_on_the_robotarium_simulator_through_the_service() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args([
            "compare",
            "--profile",
            "experiment",
            "--plant",
            "robotarium",
            "--paths",
            "ellipse",
            "--controllers",
            "dvz,pol,milp",
            "--duration-s",
            "2",
            "--python",
        ])
        .arg(python())
        .arg("--out")
        .arg(tmp.path())
        .output()
        .expect("compare");
    let md = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{md}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        md.contains("on the Robotarium's simulator") && md.contains("Robotarium setup"),
        "{md}"
    );
    assert!(md.contains("What the simulator counted"), "{md}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("table.json")).expect("table.json"),
    )
    .expect("parse");
    assert_eq!(json["plant"], "robotarium");
    let runs = json["paths"][0]["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 3);
    for r in runs {
        let errors = r["plant_errors"]
            .as_object()
            .expect("the simulator's counts");
        for key in [
            "robots_too_close",
            "robots_outside_boundaries",
            "exceeded_actuator_limits",
        ] {
            assert_eq!(errors[key], 0, "{key} in {r}");
        }
        assert_eq!(r["samples"], 61, "{r}");
        assert_eq!(r["collisions_robot"], 0, "{r}");
        assert!(r["controller"].as_str().is_some_and(|c| !c.is_empty()));
    }
    // a peer has no service to go through
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args([
            "compare",
            "--plant",
            "robotarium",
            "--paths",
            "ellipse",
            "--controllers",
            "cbf",
        ])
        .args(["--duration-s", "1", "--python"])
        .arg(python())
        .arg("--out")
        .arg(tmp.path().join("peer"))
        .output()
        .expect("compare");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("peer"));
}

#[test]
fn a_python_without_the_simulator_is_refused_by_name() {
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args([
            "compare",
            "--plant",
            "robotarium",
            "--python",
            "/nonexistent/python",
        ])
        .args(["--duration-s", "1", "--out", "/tmp/never"])
        .output()
        .expect("compare");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`python`") && err.contains("robotarium.sh --setup-only"),
        "{err}"
    );
}

#[test]
fn the_experiment_starts_where_the_scenario_says_on_simulator_2_1() {
    use smpc::scenario::{GeneratorSettings, Scenario};
    use smpc::sim::plant::Dynamics;
    use smpc_formulations::RobotPreset;
    // seed 2's ellipse: the simulator's own approach stops 0.02 m and up to 0.18 rad off
    let sc = Scenario::generate(
        smpc::scenario::paths::PathKind::Ellipse,
        2,
        &GeneratorSettings::default(),
    )
    .expect("scenario")
    .with_robot(RobotPreset::Robotarium21, None);
    let mut plant =
        smpc::sim::robotarium::RobotariumPlant::start(&python(), &sc.starts, sc.robot, 2)
            .expect("the simulator starts");
    for (k, (at, start)) in plant.truth().iter().zip(&sc.starts).enumerate() {
        let off_m = at.point().distance(&start.point());
        let off_rad = (at.theta_rad - start.theta_rad).sin().asin().abs();
        assert!(
            off_m <= 0.0021 && off_rad <= 0.0101,
            "robot {k}: {off_m} m, {off_rad} rad"
        );
    }
    let errors = plant.finish().expect("report");
    assert!(errors.values().all(|&v| v == 0), "{errors:?}");
}
