//! The `smpc` command, end to end.

use std::path::Path;
use std::process::Command;

fn smpc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smpc"))
}

const METRIC_KEYS: &[&str] = &[
    "path",
    "controller",
    "seed",
    "duration_s",
    "samples",
    "mean_cost",
    "mean_solve_ms",
    "p50_solve_ms",
    "p99_solve_ms",
    "max_solve_ms",
    "collisions_obstacle",
    "collisions_robot",
    "boundary_violations",
    "min_obstacle_clearance_m",
    "min_robot_clearance_m",
    "references_reached",
];

fn check_run_dir(dir: &Path, controller: &str, samples: u64) {
    for f in [
        "metrics.json",
        "trajectory.csv",
        "scenario.json",
        "trajectories.svg",
        "trajectories.png",
        "cost.svg",
        "cost.png",
    ] {
        let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(meta.len() > 100, "{f} is nearly empty");
    }
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).expect("metrics"))
            .expect("json");
    for k in METRIC_KEYS {
        assert!(metrics.get(k).is_some(), "metrics.json lacks {k}");
    }
    assert_eq!(metrics["controller"], controller);
    assert_eq!(metrics["samples"].as_u64(), Some(samples));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,robot,x_m,y_m,theta_rad,mode,ref_index,ref_x_m,ref_y_m")
    );
    assert_eq!(lines.count() as u64, samples * 5);
    let png = std::fs::read(dir.join("trajectories.png")).expect("png");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn simulate_writes_every_file_and_key() {
    let tmp = tempfile::tempdir().expect("tmp");
    for controller in ["greedy", "milp", "fixed-facet"] {
        let out = tmp.path().join(controller);
        let status = smpc()
            .args([
                "simulate",
                "--path",
                "ellipse",
                "--controller",
                controller,
                "--duration-s",
                "5",
                "--seed",
                "1",
                "--out",
            ])
            .arg(&out)
            .status()
            .expect("run smpc");
        assert!(status.success());
        check_run_dir(&out, controller, 152);
    }
}

#[test]
fn a_saved_scenario_runs_again() {
    let tmp = tempfile::tempdir().expect("tmp");
    let json = smpc()
        .args(["scenario", "--path", "star", "--seed", "7"])
        .output()
        .expect("scenario");
    assert!(json.status.success());
    let file = tmp.path().join("star.json");
    std::fs::write(&file, &json.stdout).expect("write");
    let out = tmp.path().join("run");
    let status = smpc()
        .args([
            "simulate",
            "--controller",
            "greedy",
            "--duration-s",
            "1",
            "--out",
        ])
        .arg(&out)
        .arg("--scenario")
        .arg(&file)
        .status()
        .expect("run");
    assert!(status.success());
    // scenario.json is exactly what was run
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("scenario.json")).expect("read"))
            .expect("json");
    let given: serde_json::Value = serde_json::from_slice(&json.stdout).expect("json");
    assert_eq!(written, given);
}

#[test]
fn bad_arguments_are_reported_not_panicked() {
    let out = smpc()
        .args(["simulate", "--duration-s=-3", "--out", "/tmp/never"])
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("duration_s"), "{err}");
    let out = smpc()
        .args([
            "simulate",
            "--horizon",
            "0",
            "--duration-s",
            "1",
            "--out",
            "/tmp/never",
        ])
        .output()
        .expect("run");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("settings.horizon"));
    // a peer runs in this process only: the service is never asked for one
    let out = smpc()
        .args([
            "simulate",
            "--controller",
            "cbf",
            "--server",
            "http://127.0.0.1:9",
            "--out",
            "/tmp/never",
        ])
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("`controller`") && err.contains("peer"),
        "{err}"
    );
}

#[test]
fn the_robotarium_21_robot_is_a_profile_and_the_experiments_default() {
    // by name: wheel base 0.11 m, and no mode's wheel at or past 0.2 m/s
    let out = smpc()
        .args(["scenario", "--path", "star", "--robot", "robotarium-2.1"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(sc["robot"]["inter_wheel_m"], 0.11);
    for m in sc["modes"]["modes"].as_array().expect("modes") {
        for w in ["right_mps", "left_mps"] {
            let v = m["wheels"][w].as_f64().expect("wheel").abs();
            assert!(v < 0.2, "{m}");
        }
    }
    // the experiment profile runs it unless told otherwise; the simulation profile does not
    let tmp = tempfile::tempdir().expect("tmp");
    for (profile, base) in [("experiment", 0.11), ("simulation", 0.105)] {
        let dir = tmp.path().join(profile);
        let status = smpc()
            .args(["simulate", "--controller", "greedy", "--duration-s", "0.1"])
            .args(["--profile", profile, "--out"])
            .arg(&dir)
            .status()
            .expect("run");
        assert!(status.success());
        let sc: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("scenario.json")).expect("scenario.json"),
        )
        .expect("json");
        assert_eq!(sc["robot"]["inter_wheel_m"], base, "{profile}");
    }
}

/// Runs `smpc crowd` with `args` into a fresh folder; returns crowd.json and the folder.
fn crowd(args: &[&str]) -> (serde_json::Value, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = smpc()
        .arg("crowd")
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("crowd.json")).expect("crowd.json");
    (serde_json::from_str(&text).expect("json"), dir)
}

#[test]
fn crowd_writes_its_summary_table_and_figure_and_refuses_bad_flags() {
    let (v, dir) = crowd(&[
        "--episodes",
        "1",
        "--robots",
        "2",
        "--walkers",
        "2",
        "--controllers",
        "milp,orca",
        "--time-limit-s",
        "1",
        "--seed",
        "3",
    ]);
    for name in ["milp", "orca"] {
        let c = &v["controllers"][name];
        for key in [
            "episodes",
            "success_rate",
            "robot_at_fault_collisions",
            "collisions",
            "timeouts",
            "mean_time_to_goal_s",
            "min_separation_m",
            "p50_ms",
            "p99_ms",
        ] {
            assert!(c.get(key).is_some(), "{name}: no {key} in {c}");
        }
        assert_eq!(c["episodes"], 1);
        assert!(v["episodes"][name][0]["call_ms"]
            .as_array()
            .is_some_and(|a| !a.is_empty()));
    }
    assert!(dir.path().join("crowd.md").exists() && dir.path().join("crowd_episode.svg").exists());
    assert_eq!(v["modes"], "agile");
    for (flag, value) in [
        ("--episodes", "0"),
        ("--robots", "21"),
        ("--walkers", "51"),
        ("--modes", "fast"),
    ] {
        let out = smpc()
            .args(["crowd", flag, value, "--out"])
            .arg(dir.path())
            .output()
            .expect("run");
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag.trim_start_matches("--")), "{flag}: {err}");
    }
}

#[test]
fn a_crowd_course_on_a_papers_path_is_one_lap_of_it() {
    let (v, dir) = crowd(&[
        "--course",
        "drop",
        "--episodes",
        "1",
        "--robots",
        "2",
        "--walkers",
        "0",
        "--controllers",
        "milp",
        "--time-limit-s",
        "1",
    ]);
    assert_eq!(v["course"], "drop");
    let episode = &v["episodes"]["milp"][0];
    let times: Vec<f64> = episode["times_to_goal_s"]
        .as_array()
        .expect("times")
        .iter()
        .filter_map(serde_json::Value::as_f64)
        .collect();
    // the drop's lap is about 5 m: 25 s at least at 0.2 m/s, whatever the first reference
    assert_eq!(times.len(), 2, "{episode}");
    assert!(times.iter().all(|&t| t > 25.0), "{times:?}");
    let out = smpc()
        .args(["crowd", "--course", "loop", "--out"])
        .arg(dir.path())
        .output()
        .expect("run");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--course"));
}

#[test]
fn robots_step_out_of_the_way_of_walkers_blind_to_them() {
    // seeds 5 and 24 of the swap among 5 constant-velocity walkers (docs/decisions.md,
    // "Ways out of a walker's way", "A way on that is open", "How fast a prediction grows"
    // and "Standing at a route's corner"; the `extended` modes they were measured in): a
    // robot was hit when its straight way on was followed through what stood ahead of it (a
    // robot, a wall), and without the escape cost
    for seed in ["5", "24"] {
        for episode in milp_among_walkers(seed, "cv", "extended") {
            assert_eq!(episode["agent_contacts"], 0, "{episode}");
            assert_eq!(episode["success"], true, "{episode}");
        }
    }
}

#[test]
fn robots_do_not_wait_out_walkers_that_give_way() {
    // seeds 2 and 19 of the swap among 5 reactive walkers (docs/decisions.md, "How fast a
    // prediction grows" and "Turning to back off"; the `extended` modes): with the prices'
    // discs grown at the scene's 0.1 m/s, robots waited for walkers about to turn out of
    // their way and were late
    for seed in ["2", "19"] {
        for episode in milp_among_walkers(seed, "reactive", "extended") {
            assert_eq!(episode["success"], true, "{episode}");
        }
    }
}

#[test]
fn robots_that_turn_on_the_spot_at_the_wheels_full_speed_get_out_of_the_way() {
    // the crowd's default `agile` modes (docs/decisions.md, "Turning at the wheels' full
    // speed"): in the `extended` modes, whose spot rotations turn half as fast, a blind
    // walker ran into a robot in the swap of seed 9, and robots were late among reactive
    // walkers in seed 3
    for (seed, kind) in [("9", "cv"), ("3", "reactive")] {
        for episode in milp_among_walkers(seed, kind, "agile") {
            assert_eq!(episode["agent_contacts"], 0, "{episode}");
            assert_eq!(episode["success"], true, "{episode}");
        }
    }
}

#[test]
fn robots_that_stood_together_for_good_back_away_and_get_home() {
    // seeds 4 and 10 of the swap without walkers (docs/decisions.md, "Jams among robots"
    // and "Standing at a route's corner"): without the jam rule two and three robots stood
    // together in the middle for the rest of the run, every candidate of each dearer than
    // standing while the others stood
    for seed in ["4", "10"] {
        assert_swaps_alone_get_home(seed, "1");
    }
}

#[test]
fn a_robot_that_must_turn_to_back_off_is_given_the_time() {
    // seeds 257 and 304 of the swap without walkers (docs/decisions.md, "Turning to back
    // off"): with a back-off of 0.66 s however long the turn to it, a robot turned on the
    // spot to and fro for 12-18 s beside one that waited for it to clear the way
    for seed in ["257", "304"] {
        assert_swaps_alone_get_home(seed, "1");
    }
}

#[test]
fn robots_pass_a_route_corner_they_stand_beside() {
    // seeds 98 and 130 of the swap without walkers (docs/decisions.md, "Standing at a
    // route's corner"): with a corner counted as reached within R/4, a robot behind a circle
    // stood 1.7 cm from its route's first corner for the rest of the run, turning to and fro
    for seed in ["98", "130"] {
        assert_swaps_alone_get_home(seed, "1");
    }
}

#[test]
fn the_swaps_that_stood_at_a_gap_and_at_a_wall_get_every_robot_home() {
    // seeds 13 and 14 of the swap without walkers (docs/decisions.md, "Giving way on the
    // route"). 13: two robots' routes run through the gap between a circle and their way on
    // from its two ends; without giving way they stood in it face to face. 14: a robot at a
    // wall's end where the bearing of the way round jumps; with each candidate's heading
    // priced from its own end's bearing, every move cost more than standing, and it stood
    assert_swaps_alone_get_home("13", "2");
}

/// `milp` on `episodes` swaps without walkers from `seed` on (`--time-limit-s 1`, the
/// `extended` modes that the rules were measured with): every episode a success.
fn assert_swaps_alone_get_home(seed: &str, episodes: &str) {
    for episode in milp_swaps(seed, episodes, "0", "cv", "extended") {
        assert_eq!(episode["success"], true, "{episode}");
    }
}

/// `milp`'s episode of the swap of `seed` among 5 walkers of `kind` (`--time-limit-s 1`), the
/// robots in the mode library `modes`.
fn milp_among_walkers(seed: &str, kind: &str, modes: &str) -> Vec<serde_json::Value> {
    milp_swaps(seed, "1", "5", kind, modes)
}

/// `milp`'s `episodes` swaps from `seed` on among `walkers` walkers of `kind`
/// (`--time-limit-s 1`), the robots in the mode library `modes`.
fn milp_swaps(
    seed: &str,
    episodes: &str,
    walkers: &str,
    kind: &str,
    modes: &str,
) -> Vec<serde_json::Value> {
    let (v, _dir) = crowd(&[
        "--modes",
        modes,
        "--episodes",
        episodes,
        "--seed",
        seed,
        "--walkers",
        walkers,
        "--walker-kind",
        kind,
        "--controllers",
        "milp",
        "--time-limit-s",
        "1",
    ]);
    v["episodes"]["milp"].as_array().expect("episodes").to_vec()
}
