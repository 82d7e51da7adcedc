//! The CBC backend (COIN-OR, through good_lp; cargo feature `cbc`), serial.

use super::{load, run_good_lp, LpOutcome, LpStatus, SolverOptions};
use crate::error::{Error, Result};
use crate::lp::LinearModel;
use std::time::Instant;

/// Solves `lp` with CBC through good_lp; `start` is its warm start.
pub fn solve_cbc(
    lp: &LinearModel,
    options: &SolverOptions,
    start: Option<&[f64]>,
) -> Result<LpOutcome> {
    use good_lp::solvers::WithMipGap;
    let t0 = Instant::now();
    let (problem, cols) = load(lp, good_lp::coin_cbc);
    let mut problem = problem
        .with_mip_gap(options.mip_rel_gap as f32)
        .map_err(|e| Error::Solver(format!("cbc gap: {e}")))?;
    // good_lp's own time limit rounds up to whole seconds
    problem.set_parameter("seconds", &options.time_limit_s.to_string());
    if options.threads > 1 {
        // CBC's serial mode is threads 0; threads 1 runs one worker beside a waiting master
        problem.set_parameter("threads", &options.threads.to_string());
    }
    problem.set_parameter("preprocess", if options.presolve { "on" } else { "off" });
    problem.set_log_level(i32::from(options.log));
    Ok(run_good_lp(lp, problem, &cols, start, t0, LpStatus::Failed))
}
