//! The tables of `smpc compare` (`table.json`, `table.md`): J~ and t in the layout of the
//! paper's Table I (or II) with the paper's values beside ours, eta of the pairs that compare
//! like with like, and progress and safety per run.

use super::paper::{eta_pct, PaperRow, PaperTable};
use crate::controllers::ControllerKind;
use crate::sim::metrics::Metrics;
use serde::Serialize;
use std::fmt::Write as _;

/// eta of one column against another, with the paper's sign (positive when better).
#[derive(Debug, Clone, Serialize)]
pub struct Eta {
    /// The column compared.
    pub of: String,
    /// The column it is compared with.
    pub against: String,
    /// eta_J (%).
    pub j_pct: f64,
    /// eta_t (%).
    pub t_pct: f64,
}

/// The numbers of one path in `table.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PathResult {
    /// Path.
    pub path: String,
    /// Column labels, in order.
    pub controllers: Vec<String>,
    /// J-tilde per column.
    pub mean_cost: Vec<f64>,
    /// Mean call time per column (s).
    pub mean_time_s: Vec<f64>,
    /// eta of every pair compared.
    pub eta: Vec<Eta>,
    /// Each run's metrics.
    pub runs: Vec<Metrics>,
}

/// All of `table.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResult {
    /// `simulation` or `experiment`.
    pub profile: String,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// How the runs were placed on cores.
    pub placement: String,
    /// What the runs drove: `ours` (our plant) or `robotarium` (the Robotarium's simulator,
    /// the controllers through a local service, t the round trip).
    pub plant: String,
    /// One line per column: what it runs.
    pub definitions: Vec<String>,
    /// Per path.
    pub paths: Vec<PathResult>,
    /// The paper's table for this profile, for reference.
    pub paper: PaperTable,
}

/// The column each column is compared with: `pol` with `dvz` (the paper's Table I), `milp`
/// with `pol` (what our departures buy), a peer with `milp`, anything else with the first
/// column.
pub fn reference_of(kinds: &[ControllerKind], k: usize) -> Option<usize> {
    let find = |want: ControllerKind| kinds.iter().position(|&c| c == want);
    let wanted = match kinds[k] {
        ControllerKind::Pol => find(ControllerKind::Dvz),
        ControllerKind::Milp | ControllerKind::FixedFacet => find(ControllerKind::Pol),
        ControllerKind::Cbf | ControllerKind::Orca => find(ControllerKind::Milp),
        _ => None,
    };
    wanted.or(Some(0)).filter(|&r| r != k)
}

/// One path's result from its runs, in column order.
pub fn path_result(path: &str, kinds: &[ControllerKind], runs: Vec<Metrics>) -> PathResult {
    let j: Vec<f64> = runs.iter().map(|r| r.mean_cost).collect();
    let t: Vec<f64> = runs.iter().map(|r| r.mean_solve_ms / 1e3).collect();
    let labels: Vec<String> = runs.iter().map(|r| r.controller.clone()).collect();
    let eta = (0..runs.len())
        .filter_map(|k| {
            let r = reference_of(kinds, k)?;
            Some(Eta {
                of: labels[k].clone(),
                against: labels[r].clone(),
                j_pct: eta_pct(j[r], j[k]),
                t_pct: eta_pct(t[r], t[k]),
            })
        })
        .collect();
    PathResult {
        path: path.to_string(),
        controllers: labels,
        mean_cost: j,
        mean_time_s: t,
        eta,
        runs,
    }
}

fn pct(x: f64) -> String {
    format!("{x:.1}%")
}

fn paper_cells(row: Option<&PaperRow>) -> Vec<String> {
    match row {
        Some(p) => vec![
            format!("{:.2}", p.j_dvz),
            format!("{:.2}", p.j_pol),
            pct(p.eta_j_pct),
            format!("{}", p.t_dvz_s),
            format!("{}", p.t_pol_s),
            pct(p.eta_t_pct),
        ],
        None => vec!["-".into(); 6],
    }
}

/// The Markdown of `table.md`.
pub fn markdown(r: &CompareResult, source: &str) -> String {
    let mut s = String::new();
    let labels = r
        .paths
        .first()
        .map(|p| p.controllers.clone())
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "# smpc compare: {} profile, seed {}, {} s per run{}\n\nColumns ({}):\n",
        r.profile,
        r.seed,
        r.duration_s,
        if r.plant == "robotarium" {
            ", on the Robotarium's simulator (every controller through a local service: t is the round trip)"
        } else {
            ""
        },
        r.placement
    );
    for d in &r.definitions {
        let _ = writeln!(s, "- {d}");
    }
    let _ = writeln!(
        s,
        "\nJ~ in m (the mean over samples of J_k, the sum of the robots' distances to their references); t = mean controller call, build and search or solve, in s; eta = 100 (reference - ours) / reference, positive when better, as the paper's. The paper's values ({}, {source}) are beside ours, not ours.\n",
        r.paper.title
    );
    let etas: Vec<(String, String)> = r
        .paths
        .first()
        .map(|p| {
            p.eta
                .iter()
                .map(|e| (e.of.clone(), e.against.clone()))
                .collect()
        })
        .unwrap_or_default();
    let mut header = vec!["Path".to_string()];
    header.extend(labels.iter().map(|c| format!("J~ {c}")));
    header.extend(etas.iter().map(|(a, b)| format!("eta_J {a}/{b} (%)")));
    header.extend(labels.iter().map(|c| format!("t {c} (s)")));
    header.extend(etas.iter().map(|(a, b)| format!("eta_t {a}/{b} (%)")));
    header.extend(
        [
            "J~ dvz",
            "J~ pol",
            "eta_J",
            "t dvz (s)",
            "t pol (s)",
            "eta_t",
        ]
        .iter()
        .map(|c| format!("paper {c}")),
    );
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
    for p in &r.paths {
        let mut row = vec![p.path.clone()];
        row.extend(p.mean_cost.iter().map(|x| format!("{x:.3}")));
        row.extend(p.eta.iter().map(|e| pct(e.j_pct)));
        row.extend(p.mean_time_s.iter().map(|x| format!("{x:.5}")));
        row.extend(p.eta.iter().map(|e| pct(e.t_pct)));
        row.extend(paper_cells(r.paper.rows.iter().find(|q| q.path == p.path)));
        let _ = writeln!(s, "| {} |", row.join(" | "));
    }
    progress_table(&mut s, r);
    plant_errors_table(&mut s, r);
    s
}

/// What the plant counted itself (the Robotarium simulator's errors), a row per run, when
/// any run has such counts.
fn plant_errors_table(s: &mut String, r: &CompareResult) {
    let runs: Vec<(&str, &Metrics)> = r
        .paths
        .iter()
        .flat_map(|p| p.runs.iter().map(move |m| (p.path.as_str(), m)))
        .filter(|(_, m)| !m.plant_errors.is_empty())
        .collect();
    if runs.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\nWhat the simulator counted (its own names; any count above 0 means the Robotarium would not run the script):\n\n| Path | Column | counts |\n|---|---|---|"
    );
    for (path, m) in runs {
        let counts: Vec<String> = m
            .plant_errors
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let _ = writeln!(s, "| {path} | {} | {} |", m.controller, counts.join(", "));
    }
}

/// Progress and safety, a row per run: what J~ alone does not show.
fn progress_table(s: &mut String, r: &CompareResult) {
    let _ = writeln!(
        s,
        "\nProgress and safety (reached/min: reference points reached per robot per minute, mean and slowest robot; travelled: per robot; stall: the longest time a robot came no closer to its reference; optimal and fallback: shares of the calls):\n\n| Path | Column | J~ | reached/min | reached/min slowest | travelled (m) | longest stall (s) | t p50 / p99 (ms) | collisions obs/rob/wall | min clearance obs/rob (m) | optimal | fallback |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for p in &r.paths {
        for m in &p.runs {
            let count = |k: &str| m.status_counts.get(k).copied().unwrap_or(0) as f64;
            let calls = m.samples.max(1) as f64;
            let optimal = if m.status_counts.contains_key("searched") {
                "n/a (search)".to_string()
            } else {
                pct(100.0 * m.optimal_share)
            };
            let fallback = 100.0 * (count("fallback_previous") + count("fallback_stop")) / calls;
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {:.1} | {:.1} | {:.2} | {:.1} | {:.3} / {:.3} | {}/{}/{} | {:.4}/{:.4} | {} | {} |",
                p.path,
                m.controller,
                m.mean_cost,
                m.reached_per_min,
                m.reached_per_min_min,
                m.travelled_m,
                m.longest_stall_s,
                m.p50_solve_ms,
                m.p99_solve_ms,
                m.collisions_obstacle,
                m.collisions_robot,
                m.boundary_violations,
                m.min_obstacle_clearance_m,
                m.min_robot_clearance_m,
                optimal,
                pct(fallback)
            );
        }
    }
}
