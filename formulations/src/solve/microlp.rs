//! The microlp backend (pure Rust, through good_lp; cargo feature `microlp`).

use super::{load, LpOutcome, LpStatus, SolverOptions};
use crate::error::{Error, Result};
use crate::lp::LinearModel;
use good_lp::SolverModel;
use std::time::Instant;

/// Solves `lp` with microlp through good_lp; `start` is its warm start.
pub fn solve_microlp(
    lp: &LinearModel,
    options: &SolverOptions,
    start: Option<&[f64]>,
) -> Result<LpOutcome> {
    use good_lp::solvers::{Solution, SolutionStatus, WithMipGap, WithTimeLimit};
    use good_lp::WithInitialSolution;
    let t0 = Instant::now();
    let (problem, cols) = load(lp, good_lp::microlp);
    let mut problem = problem
        .with_time_limit(options.time_limit_s)
        .with_mip_gap(options.mip_rel_gap as f32)
        .map_err(|e| Error::Solver(format!("microlp gap: {e}")))?;
    if let Some(x) = start.filter(|x| x.len() == cols.len()) {
        problem = problem.with_initial_solution(cols.iter().copied().zip(x.iter().copied()));
    }
    let load_time_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let result = problem.solve();
    let solve_time_s = t1.elapsed().as_secs_f64();
    Ok(match result {
        Ok(sol) => {
            let values: Vec<f64> = cols.iter().map(|&v| sol.value(v)).collect();
            let status = match sol.status() {
                SolutionStatus::Optimal | SolutionStatus::GapLimit => LpStatus::Optimal,
                SolutionStatus::TimeLimit => LpStatus::TimeLimitWithIncumbent,
            };
            LpOutcome {
                status,
                objective: Some(lp.objective(&values)),
                values: Some(values),
                gap: None,
                load_time_s,
                solve_time_s,
            }
        }
        Err(e) => LpOutcome {
            status: match e {
                good_lp::ResolutionError::Infeasible => LpStatus::Infeasible,
                good_lp::ResolutionError::Other(_) => LpStatus::TimeLimitWithoutIncumbent,
                _ => LpStatus::Failed,
            },
            values: None,
            objective: None,
            gap: None,
            load_time_s,
            solve_time_s,
        },
    })
}
