//! The microlp backend (pure Rust, through good_lp; cargo feature `microlp`).

use super::{load, run_good_lp, LpOutcome, LpStatus, SolverOptions};
use crate::error::{Error, Result};
use crate::lp::LinearModel;
use std::time::Instant;

/// Solves `lp` with microlp through good_lp; `start` is its warm start.
pub fn solve_microlp(
    lp: &LinearModel,
    options: &SolverOptions,
    start: Option<&[f64]>,
) -> Result<LpOutcome> {
    use good_lp::solvers::{WithMipGap, WithTimeLimit};
    let t0 = Instant::now();
    let (problem, cols) = load(lp, good_lp::microlp);
    let problem = problem
        .with_time_limit(options.time_limit_s)
        .with_mip_gap(options.mip_rel_gap as f32)
        .map_err(|e| Error::Solver(format!("microlp gap: {e}")))?;
    // microlp reports a time limit without a feasible point as `Other`
    let other = LpStatus::TimeLimitWithoutIncumbent;
    Ok(run_good_lp(lp, problem, &cols, start, t0, other))
}
