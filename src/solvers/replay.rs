//! `smpc solvers`: every recorded model solved again by every backend on one thread with the
//! same time limit, and what each made of them beside the best answer (docs/solvers.md).

use super::record::{read_index, RecordedModel};
use crate::error::{Error, Result};
use crate::sim::metrics::percentile;
use serde::Serialize;
use smpc_formulations::from_mps;
use smpc_formulations::LinearModel;
use smpc_formulations::{solve, LpStatus, SolverKind, SolverOptions, FEASIBLE};
use std::path::Path;

/// The absolute slack of every gap check (HiGHS's default absolute MIP gap).
pub const ABS_GAP: f64 = 1e-6;

/// One backend's answer on one model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Answer {
    /// How it ended.
    pub status: LpStatus,
    /// Its objective, when its point is feasible.
    pub objective: Option<f64>,
    /// Load and solve (s).
    pub time_s: f64,
    /// It returned a point outside the model's rows or bounds.
    pub infeasible_point: bool,
}

/// Solves `lp` with `kind` on one thread, without a start.
pub fn answer(kind: SolverKind, lp: &LinearModel, options: &SolverOptions) -> Result<Answer> {
    let out = solve(kind, lp, options, None)?;
    let infeasible_point = out
        .values
        .as_ref()
        .is_some_and(|x| !lp.is_feasible(x, FEASIBLE));
    Ok(Answer {
        status: out.status,
        objective: out.objective.filter(|_| !infeasible_point),
        time_s: out.load_time_s + out.solve_time_s,
        infeasible_point,
    })
}

/// What one backend made of the models.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackendRow {
    /// The backend.
    pub solver: String,
    /// Models it was given.
    pub models: usize,
    /// Models it returned a feasible point for.
    pub solved: usize,
    /// Models it solved to optimality (within the gap).
    pub optimal: usize,
    /// Points it returned that break a row, a bound or integrality.
    pub infeasible_points: usize,
    /// Load and solve time, median (ms).
    pub p50_ms: f64,
    /// 99th percentile (ms).
    pub p99_ms: f64,
    /// Largest (ms).
    pub max_ms: f64,
    /// Over the models it solved to optimality, the largest relative excess of its objective
    /// over the best answer any backend (or the loop) had.
    pub largest_gap: Option<f64>,
    /// Of those, how many exceed the gap it was asked for (plus 1e-6).
    pub beyond_tolerance: usize,
}

/// The replay of a folder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replay {
    /// Models replayed.
    pub models: usize,
    /// Time limit of every solve (s).
    pub time_limit_s: f64,
    /// Per backend.
    pub rows: Vec<BackendRow>,
    /// The backend with the smallest median time.
    pub fastest_p50: String,
    /// The backend with the smallest 99th percentile.
    pub fastest_p99: String,
}

/// Replays every model in `dir` with `solvers`; `mip_rel_gap` replaces the recorded gap
/// when given.
pub fn replay(
    dir: &Path,
    solvers: &[SolverKind],
    time_limit_s: f64,
    mip_rel_gap: Option<f64>,
    mut progress: impl FnMut(usize, usize),
) -> Result<Replay> {
    let index = read_index(dir)?;
    if index.is_empty() {
        return Err(Error::invalid(
            "models",
            format!("{} records no model", dir.display()),
        ));
    }
    let mut answers: Vec<Vec<Answer>> = vec![Vec::new(); solvers.len()];
    let mut best = Vec::with_capacity(index.len());
    let mut gaps = Vec::with_capacity(index.len());
    for (k, rec) in index.iter().enumerate() {
        let lp = read_model(dir, rec)?;
        let gap = mip_rel_gap.unwrap_or(rec.mip_rel_gap);
        let options = SolverOptions {
            threads: 1,
            time_limit_s,
            mip_rel_gap: gap,
            presolve: rec.presolve,
            lean: false,
            log: false,
        };
        let mut lowest = rec.objective.unwrap_or(f64::INFINITY);
        for (s, &kind) in solvers.iter().enumerate() {
            let a = answer(kind, &lp, &options)?;
            lowest = lowest.min(a.objective.unwrap_or(f64::INFINITY));
            answers[s].push(a);
        }
        best.push(lowest);
        gaps.push(gap);
        progress(k + 1, index.len());
    }
    let rows: Vec<BackendRow> = solvers
        .iter()
        .zip(&answers)
        .map(|(kind, a)| backend_row(kind.as_str(), a, &best, &gaps))
        .collect();
    let fastest = |key: fn(&BackendRow) -> f64| {
        rows.iter()
            .min_by(|a, b| key(a).total_cmp(&key(b)))
            .map_or(String::new(), |r| r.solver.clone())
    };
    Ok(Replay {
        models: index.len(),
        time_limit_s,
        fastest_p50: fastest(|r| r.p50_ms),
        fastest_p99: fastest(|r| r.p99_ms),
        rows,
    })
}

fn read_model(dir: &Path, rec: &RecordedModel) -> Result<LinearModel> {
    let path = dir.join(&rec.file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
    from_mps(&text).map_err(|e| Error::invalid(rec.file.clone(), e.to_string()))
}

/// The relative excess of `objective` over `best`.
pub fn excess(objective: f64, best: f64) -> f64 {
    (objective - best).max(0.0) / objective.abs().max(best.abs()).max(1e-9)
}

fn backend_row(solver: &str, answers: &[Answer], best: &[f64], gaps: &[f64]) -> BackendRow {
    let times_ms: Vec<f64> = answers.iter().map(|a| a.time_s * 1e3).collect();
    let optimal: Vec<(f64, f64, f64)> = answers
        .iter()
        .zip(best.iter().zip(gaps))
        .filter(|(a, _)| a.status == LpStatus::Optimal)
        .filter_map(|(a, (&b, &g))| a.objective.map(|z| (z, b, g)))
        .collect();
    BackendRow {
        solver: solver.to_string(),
        models: answers.len(),
        solved: answers.iter().filter(|a| a.objective.is_some()).count(),
        optimal: optimal.len(),
        infeasible_points: answers.iter().filter(|a| a.infeasible_point).count(),
        p50_ms: percentile(&times_ms, 50.0),
        p99_ms: percentile(&times_ms, 99.0),
        max_ms: times_ms.iter().copied().fold(0.0, f64::max),
        largest_gap: optimal
            .iter()
            .map(|&(z, b, _)| excess(z, b))
            .reduce(f64::max),
        beyond_tolerance: optimal
            .iter()
            .filter(|&&(z, b, g)| z - b > g * z.abs() + ABS_GAP)
            .count(),
    }
}

/// The replay as a Markdown table.
pub fn markdown(r: &Replay) -> String {
    let mut md = format!(
        "# smpc solvers: {} recorded models, each solved again by every backend (one thread, {} s time limit, no start)\n\n\
         gap: over the models a backend solved to optimality, the largest relative excess of its objective over the best answer on that model (any backend's or the loop's); beyond: how many exceed the gap it was asked for (+1e-6).\n\n\
         | backend | models | solved | optimal | infeasible points | t p50 (ms) | t p99 (ms) | t max (ms) | largest gap | beyond |\n|---|---|---|---|---|---|---|---|---|---|\n",
        r.models, r.time_limit_s
    );
    for b in &r.rows {
        let gap = b
            .largest_gap
            .map_or("n/a".to_string(), |g| format!("{g:.2e}"));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {gap} | {} |\n",
            b.solver,
            b.models,
            b.solved,
            b.optimal,
            b.infeasible_points,
            b.p50_ms,
            b.p99_ms,
            b.max_ms,
            b.beyond_tolerance
        ));
    }
    md.push_str(&format!(
        "\nFastest at p50: {}; at p99: {}.\n",
        r.fastest_p50, r.fastest_p99
    ));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optimal(z: f64, ms: f64) -> Answer {
        Answer {
            status: LpStatus::Optimal,
            objective: Some(z),
            time_s: ms / 1e3,
            infeasible_point: false,
        }
    }

    #[test]
    fn an_optimum_past_its_gap_is_counted_and_others_are_not() {
        let answers = [
            optimal(1.0, 1.0),
            optimal(1.019, 2.0),
            optimal(1.05, 3.0),
            Answer {
                status: LpStatus::TimeLimitWithIncumbent,
                objective: Some(9.0),
                time_s: 0.004,
                infeasible_point: false,
            },
            Answer {
                status: LpStatus::Failed,
                objective: None,
                time_s: 0.005,
                infeasible_point: true,
            },
        ];
        let best = [1.0; 5];
        let row = backend_row("x", &answers, &best, &[0.02; 5]);
        assert_eq!((row.models, row.solved, row.optimal), (5, 4, 3));
        assert_eq!((row.beyond_tolerance, row.infeasible_points), (1, 1));
        let largest = row.largest_gap.expect("gap");
        assert!((largest - 0.05 / 1.05).abs() < 1e-12, "{largest}");
        assert_eq!((row.p50_ms, row.max_ms), (3.0, 5.0));
    }
}
