//! `smpc simulate --record-models` and `smpc solvers`: a run's models, solved again by every
//! backend, agree with the best answer within the gap each was asked for.

use std::process::Command;

fn smpc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smpc"))
}

fn backends() -> &'static str {
    match (cfg!(feature = "microlp"), cfg!(feature = "cbc")) {
        (true, true) => "highs,microlp,cbc",
        (true, false) => "highs,microlp",
        (false, true) => "highs,cbc",
        (false, false) => "highs",
    }
}

#[test]
fn recorded_models_replay_on_every_backend() {
    let tmp = tempfile::tempdir().expect("tmp");
    let models = tmp.path().join("models");
    let out = smpc()
        .args([
            "simulate",
            "--path",
            "star",
            "--duration-s",
            "20",
            "--record-models",
        ])
        .arg(&models)
        .arg("--out")
        .arg(tmp.path().join("run"))
        .output()
        .expect("simulate");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8_lossy(&out.stdout);
    let index = std::fs::read_to_string(models.join("index.jsonl")).expect("index");
    let recorded = index.lines().count();
    assert!(recorded >= 5, "{said}");
    assert!(
        said.contains(&format!("recorded {recorded} models")),
        "{said}"
    );
    let out = smpc()
        .args(["solvers", "--models"])
        .arg(&models)
        .args(["--solvers", backends(), "--out"])
        .arg(tmp.path().join("solvers"))
        .output()
        .expect("solvers");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("solvers/solvers.json")).expect("json"),
    )
    .expect("parse");
    let rows = json["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), backends().split(',').count());
    for r in rows {
        assert_eq!(r["models"], recorded, "{r}");
        assert_eq!(r["solved"], recorded, "{r}");
        assert_eq!(r["infeasible_points"], 0, "{r}");
        assert_eq!(r["beyond_tolerance"], 0, "{r}");
        assert!(r["optimal"].as_u64() > Some(0), "{r}");
    }
    let md = String::from_utf8_lossy(&out.stdout);
    assert!(
        md.contains("Fastest at p50:") && md.contains("| highs |"),
        "{md}"
    );
}

#[test]
fn a_controller_without_a_milp_records_nothing_and_says_so() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = smpc()
        .args([
            "simulate",
            "--controller",
            "orca",
            "--duration-s",
            "1",
            "--record-models",
        ])
        .arg(tmp.path().join("m"))
        .arg("--out")
        .arg(tmp.path().join("run"))
        .output()
        .expect("simulate");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("record_models") && err.contains("orca"),
        "{err}"
    );
    let out = smpc()
        .args(["solvers", "--models"])
        .arg(tmp.path().join("nowhere"))
        .output()
        .expect("solvers");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("index.jsonl"));
}
