//! One hand-over of a built model to the MILP solver, and what every formulation's solve
//! books alike: the budget left, the sizes, the gap, an accepted plan.

use super::fallback::Settled;
use super::prepared::Prepared;
use crate::deadline::Deadline;
use crate::error::Result;
use crate::lp::LinearModel;
use crate::report::{ModelSize, SolveReport, SolveStatus};
use crate::solve::record::RecordedSolve;
use crate::solve::{solve, LpOutcome, SolverOptions};
use std::time::Instant;

/// A solve is not started with less than this left of the call's budget (s).
pub(crate) const MIN_SOLVE_S: f64 = 2e-4;

/// One hand-over to the solver.
#[derive(Clone, Copy)]
pub(crate) struct SolveCall {
    /// What is left of the budget (s).
    pub left_s: f64,
    /// Symmetry detection and primal heuristics off.
    pub lean: bool,
    /// When the build started.
    pub built_from: Instant,
}

/// Hands a built model to the solver; books the build time (since the build started, the
/// solve excluded), the solve time and the solver's word.
pub(crate) fn run_solver(
    prepared: &Prepared,
    lp: &LinearModel,
    start: &[f64],
    call: &SolveCall,
    report: &mut SolveReport,
) -> Result<LpOutcome> {
    let settings = prepared.settings();
    let options = SolverOptions {
        threads: settings.threads,
        time_limit_s: call.left_s.max(MIN_SOLVE_S),
        mip_rel_gap: settings.mip_rel_gap,
        presolve: settings.presolve,
        lean: call.lean,
        log: settings.solver_log,
    };
    let start = settings.mip_start.then_some(start);
    let outcome = solve(settings.solver, lp, &options, start)?;
    if let Some(sink) = &prepared.sink {
        sink.0.record(&RecordedSolve {
            lp,
            solver: settings.solver,
            options: &options,
            outcome: &outcome,
        });
    }
    report.build_time_s += call.built_from.elapsed().as_secs_f64() - outcome.solve_time_s;
    report.solve_time_s += outcome.solve_time_s;
    report.solves += 1;
    report.solver_status = Some(outcome.status.as_str().to_string());
    Ok(outcome)
}

/// What is left of `budget` (s).
pub(crate) fn left_of(budget: &Deadline) -> f64 {
    budget
        .at
        .saturating_duration_since(Instant::now())
        .as_secs_f64()
}

/// An accepted solution.
pub(crate) fn accepted(
    sequences: Vec<Vec<usize>>,
    status: SolveStatus,
    objective: Option<f64>,
) -> Settled {
    Settled {
        sequences,
        status,
        objective,
    }
}

/// Adds a built model's sizes to the report.
pub(crate) fn add_size(report: &mut SolveReport, lp: &LinearModel, choice_binaries: usize) {
    let binaries = lp.integers();
    report.size += ModelSize {
        binaries,
        facet_binaries: binaries - choice_binaries,
        continuous: lp.columns.len() - binaries,
        rows: lp.rows.len(),
    };
}

/// The larger of two gaps, either when only one is known.
pub(crate) fn wider_gap(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}
