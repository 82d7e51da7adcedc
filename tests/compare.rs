//! `smpc compare` and the paper's values.

use smpc::compare::{eta_pct, paper_tables};
use std::process::Command;

/// Runs `smpc compare` with `args` into a fresh folder; returns table.md, table.json and the
/// folder.
fn compare(args: &[&str]) -> (String, serde_json::Value, tempfile::TempDir) {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .arg("compare")
        .args(args)
        .arg("--out")
        .arg(tmp.path())
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(tmp.path().join("table.md")).expect("table.md");
    let json = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("table.json")).expect("json"),
    )
    .expect("parse");
    (md, json, tmp)
}

#[test]
fn the_papers_values_parse() {
    let t = paper_tables().expect("data/paper_tables.json parses");
    assert_eq!(t.table_1.rows.len(), 4);
    assert_eq!(t.table_2.rows.len(), 4);
    let ellipse = &t.table_1.rows[0];
    assert_eq!(
        (ellipse.path.as_str(), ellipse.j_dvz, ellipse.j_pol),
        ("ellipse", 1.23, 0.86)
    );
    // the file's eta agrees with the paper's definition, up to the paper's rounding
    for row in t.table_1.rows.iter().chain(&t.table_2.rows) {
        assert!(
            (eta_pct(row.j_dvz, row.j_pol) - row.eta_j_pct).abs() < 1.5,
            "{row:?}"
        );
    }
}

#[test]
fn eta_has_the_papers_sign() {
    assert!(
        eta_pct(1.23, 0.86) > 0.0,
        "a lower polytope cost is positive"
    );
    assert!(eta_pct(0.86, 0.96) < 0.0);
    assert!((eta_pct(0.0021, 0.00079) - 62.38).abs() < 0.1);
}

#[test]
fn compare_writes_both_tables_with_every_column() {
    let (md, json, tmp) = compare(&["--duration-s", "3", "--paths", "ellipse,star"]);
    for col in [
        "| Path |",
        "J~ dvz",
        "J~ pol",
        "J~ milp",
        "eta_J pol/dvz (%)",
        "eta_J milp/pol (%)",
        "t dvz (s)",
        "t pol (s)",
        "eta_t pol/dvz (%)",
        "eta_t milp/pol (%)",
        "paper J~ dvz",
        "paper eta_t",
        "reached/min",
        "longest stall (s)",
        "collisions obs/rob/wall",
        "| ellipse |",
        "| star |",
        "not ours",
        "- `pol`: the paper's method as published",
        "- `milp`: our method",
        "- `dvz`: the paper's DVZ baseline",
    ] {
        assert!(md.contains(col), "table.md lacks {col}:\n{md}");
    }
    let paths = json["paths"].as_array().expect("paths");
    assert_eq!(paths.len(), 2);
    for p in paths {
        assert_eq!(p["controllers"], serde_json::json!(["dvz", "pol", "milp"]));
        for k in ["mean_cost", "mean_time_s", "runs"] {
            assert_eq!(p[k].as_array().map(Vec::len), Some(3), "{k}");
        }
        // pol against dvz (the paper's Table I) and milp against pol
        let etas = p["eta"].as_array().expect("eta");
        let pairs: Vec<(&str, &str)> = etas
            .iter()
            .map(|e| {
                (
                    e["of"].as_str().unwrap_or(""),
                    e["against"].as_str().unwrap_or(""),
                )
            })
            .collect();
        assert_eq!(pairs, vec![("pol", "dvz"), ("milp", "pol")]);
        let j = |k: usize| p["mean_cost"][k].as_f64().unwrap_or(f64::NAN);
        let want = 100.0 * (j(0) - j(1)) / j(0);
        assert!((etas[0]["j_pct"].as_f64().unwrap_or(f64::NAN) - want).abs() < 1e-9);
        assert_eq!(p["runs"][1]["samples"], 91);
        for run in p["runs"].as_array().expect("runs") {
            for k in [
                "reached_per_min",
                "reached_per_min_min",
                "travelled_m",
                "longest_stall_s",
            ] {
                assert!(run[k].is_number(), "{k} in {run}");
            }
        }
    }
    // pol runs the paper's modes, milp ours
    let modes = |c: &str| -> usize {
        let s = std::fs::read_to_string(tmp.path().join("ellipse").join(c).join("scenario.json"))
            .expect("scenario.json");
        let v: serde_json::Value = serde_json::from_str(&s).expect("json");
        v["modes"]["modes"].as_array().map_or(0, Vec::len)
    };
    assert_eq!((modes("pol"), modes("dvz"), modes("milp")), (3, 3, 6));
    assert_eq!(json["paper"]["rows"].as_array().map(Vec::len), Some(4));
    for path in ["ellipse", "star"] {
        for f in [
            "trajectories.png",
            "trajectories.svg",
            "cost.png",
            "cost.svg",
        ] {
            assert!(tmp.path().join(path).join(f).exists(), "{path}/{f}");
        }
        assert!(tmp
            .path()
            .join(path)
            .join("dvz")
            .join("metrics.json")
            .exists());
    }
}

#[test]
fn the_ablation_goes_from_pol_to_milp_one_departure_at_a_time() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args([
            "ablation",
            "--duration-s",
            "1",
            "--paths",
            "ellipse",
            "--out",
        ])
        .arg(tmp.path())
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("ablation.json")).expect("json"),
    )
    .expect("parse");
    let steps = json["steps"].as_array().expect("steps");
    assert_eq!(steps.len(), 12);
    assert_eq!(steps[0], "pol");
    assert_eq!(steps[1], "pol+stop-mode");
    assert_eq!(steps[3], "pol+stop-mode+cost-steps+circles");
    assert!(steps[11].as_str().unwrap_or("").starts_with("milp"));
    let runs = json["paths"][0][1].as_array().expect("runs");
    assert_eq!(runs.len(), 12);
    let md = std::fs::read_to_string(tmp.path().join("ablation.md")).expect("md");
    assert!(md.contains("| ellipse | 0: pol |"), "{md}");
    assert!(tmp.path().join("ablation.png").exists());
}

#[test]
fn the_experiment_profile_prints_table_ii() {
    let (md, json, _tmp) = compare(&[
        "--duration-s",
        "1",
        "--paths",
        "drop",
        "--profile",
        "experiment",
    ]);
    assert!(
        md.contains("experiment profile") && md.contains("Robotarium setup"),
        "{md}"
    );
    assert_eq!(json["paper"]["rows"][2]["j_pol"], 1.12);
}

#[cfg(feature = "microlp")]
#[test]
fn the_same_formulation_runs_on_two_backends() {
    let (md, json, _tmp) = compare(&[
        "--duration-s",
        "1",
        "--paths",
        "ellipse",
        "--controllers",
        "milp",
        "--solvers",
        "highs,microlp",
    ]);
    for col in [
        "J~ milp (highs)",
        "J~ milp (microlp)",
        "eta_t milp (microlp)/milp (highs) (%)",
        "| ellipse | milp (microlp) |",
    ] {
        assert!(md.contains(col), "table.md lacks {col}:\n{md}");
    }
    let runs = json["paths"][0]["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["collisions_obstacle"], 0);
        assert_eq!(r["collisions_robot"], 0);
    }
}

#[test]
fn the_peers_sit_beside_ours_compared_with_milp() {
    let (md, json, tmp) = compare(&[
        "--duration-s",
        "2",
        "--paths",
        "ellipse",
        "--controllers",
        "milp,cbf,orca",
    ]);
    for col in [
        "J~ cbf",
        "J~ orca",
        "eta_J cbf/milp (%)",
        "eta_t orca/milp (%)",
        "| ellipse | cbf |",
        "| ellipse | orca |",
        "`cbf`: peer (not in the paper)",
        "`orca`: peer (not in the paper)",
    ] {
        assert!(md.contains(col), "table.md lacks {col}:\n{md}");
    }
    let runs = json["paths"][0]["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 3);
    for r in runs {
        assert_eq!(r["collisions_robot"], 0, "{r}");
        assert!(r["mean_solve_ms"].as_f64().expect("t") > 0.0, "{r}");
    }
    let csv = std::fs::read_to_string(tmp.path().join("ellipse/orca/trajectory.csv")).expect("csv");
    assert!(
        csv.lines().nth(1).is_some_and(|l| l.contains(",direct,")),
        "{csv}"
    );
}
