//! The HiGHS backend, with its options typed.

use super::{load, LpOutcome, LpStatus, SolverOptions};
use crate::error::{Error, Result};
use crate::lp::LinearModel;
use good_lp::solvers::highs::highs;
use highs::{HighsModelStatus, HighsSolutionStatus};
use std::time::Instant;

/// One HiGHS option with its typed value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HighsOption {
    /// `output_flag`: any output at all.
    OutputFlag(bool),
    /// `log_to_console`.
    LogToConsole(bool),
    /// `threads`.
    Threads(u32),
    /// `time_limit` (s).
    TimeLimit(f64),
    /// `mip_rel_gap`.
    MipRelGap(f64),
    /// `presolve`: `choose` when true, `off` when false.
    Presolve(bool),
    /// `mip_heuristic_run_feasibility_jump`.
    FeasibilityJump(bool),
    /// `mip_root_presolve_only`.
    RootPresolveOnly(bool),
    /// `mip_detect_symmetry`.
    DetectSymmetry(bool),
    /// `mip_heuristic_effort` (0 to 1).
    HeuristicEffort(f64),
}

impl HighsOption {
    /// The options of one solve: the caller's (log, threads, limit, gap, presolve), the
    /// constant choices for these small models, and with `lean` no symmetry detection and no
    /// primal heuristics (`docs/decisions.md`, "HiGHS options").
    pub fn for_solve(options: &SolverOptions) -> Vec<HighsOption> {
        let mut out = vec![
            HighsOption::OutputFlag(options.log),
            HighsOption::LogToConsole(options.log),
            HighsOption::Threads(options.threads),
            HighsOption::TimeLimit(options.time_limit_s),
            HighsOption::MipRelGap(options.mip_rel_gap),
            HighsOption::Presolve(options.presolve),
            HighsOption::FeasibilityJump(false),
            HighsOption::RootPresolveOnly(true),
        ];
        if options.lean {
            out.push(HighsOption::DetectSymmetry(false));
            out.push(HighsOption::HeuristicEffort(0.0));
        }
        out
    }

    /// HiGHS's name of the option.
    pub fn key(&self) -> &'static str {
        match self {
            HighsOption::OutputFlag(_) => "output_flag",
            HighsOption::LogToConsole(_) => "log_to_console",
            HighsOption::Threads(_) => "threads",
            HighsOption::TimeLimit(_) => "time_limit",
            HighsOption::MipRelGap(_) => "mip_rel_gap",
            HighsOption::Presolve(_) => "presolve",
            HighsOption::FeasibilityJump(_) => "mip_heuristic_run_feasibility_jump",
            HighsOption::RootPresolveOnly(_) => "mip_root_presolve_only",
            HighsOption::DetectSymmetry(_) => "mip_detect_symmetry",
            HighsOption::HeuristicEffort(_) => "mip_heuristic_effort",
        }
    }

    /// Sets the option on `model`.
    pub fn apply(&self, model: &mut highs::Model) -> Result<()> {
        let key = self.key();
        let set = match *self {
            HighsOption::OutputFlag(v)
            | HighsOption::LogToConsole(v)
            | HighsOption::FeasibilityJump(v)
            | HighsOption::RootPresolveOnly(v)
            | HighsOption::DetectSymmetry(v) => model.try_set_option(key, v),
            HighsOption::Threads(v) => model.try_set_option(key, v.min(i32::MAX as u32) as i32),
            HighsOption::TimeLimit(v)
            | HighsOption::MipRelGap(v)
            | HighsOption::HeuristicEffort(v) => model.try_set_option(key, v),
            HighsOption::Presolve(on) => {
                model.try_set_option(key, if on { "choose" } else { "off" })
            }
        };
        set.map_err(|e| Error::Solver(format!("HiGHS option `{key}`: {e:?}")))
    }
}

/// Solves `lp` with HiGHS. `start` (every column's value) is passed as a MIP start.
pub fn solve_highs(
    lp: &LinearModel,
    options: &SolverOptions,
    start: Option<&[f64]>,
) -> Result<LpOutcome> {
    let t0 = Instant::now();
    let (problem, _) = load(lp, highs);
    let mut model = problem
        .try_into_inner()
        .map_err(|e| Error::Solver(format!("HiGHS rejected the model: {e}")))?;
    for option in HighsOption::for_solve(options) {
        option.apply(&mut model)?;
    }
    if let Some(x) = start {
        if x.len() == lp.columns.len() {
            model
                .try_set_solution(Some(x), None, None, None)
                .map_err(|e| Error::Solver(format!("HiGHS MIP start: {e:?}")))?;
        }
    }
    let load_time_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let solved = model
        .try_solve()
        .map_err(|e| Error::Solver(format!("HiGHS failed to run: {e:?}")))?;
    let solve_time_s = t1.elapsed().as_secs_f64();
    let feasible = solved.primal_solution_status() == HighsSolutionStatus::Feasible;
    let status = match solved.status() {
        HighsModelStatus::Optimal => LpStatus::Optimal,
        HighsModelStatus::ReachedTimeLimit
        | HighsModelStatus::ReachedIterationLimit
        | HighsModelStatus::ReachedSolutionLimit
        | HighsModelStatus::ReachedInterrupt => {
            if feasible {
                LpStatus::TimeLimitWithIncumbent
            } else {
                LpStatus::TimeLimitWithoutIncumbent
            }
        }
        HighsModelStatus::Infeasible | HighsModelStatus::UnboundedOrInfeasible => {
            LpStatus::Infeasible
        }
        _ => LpStatus::Failed,
    };
    let has_point =
        feasible && matches!(status, LpStatus::Optimal | LpStatus::TimeLimitWithIncumbent);
    let values = has_point.then(|| solved.get_solution().columns().to_vec());
    let objective = has_point.then(|| solved.objective_value());
    let gap = has_point
        .then(|| solved.mip_gap())
        .filter(|g| g.is_finite());
    Ok(LpOutcome {
        status,
        values,
        objective,
        gap,
        load_time_s,
        solve_time_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(lean: bool) -> SolverOptions {
        SolverOptions {
            threads: 1,
            time_limit_s: 0.01,
            mip_rel_gap: 0.02,
            presolve: false,
            lean,
            log: false,
        }
    }

    #[test]
    fn lean_solves_turn_symmetry_and_heuristics_off() {
        let plain = HighsOption::for_solve(&options(false));
        let lean = HighsOption::for_solve(&options(true));
        assert!(!plain.contains(&HighsOption::DetectSymmetry(false)));
        assert!(lean.contains(&HighsOption::DetectSymmetry(false)));
        assert!(lean.contains(&HighsOption::HeuristicEffort(0.0)));
        assert!(plain.contains(&HighsOption::TimeLimit(0.01)));
        // every option is one HiGHS knows, with the type it expects
        let mut model = highs::RowProblem::default().optimise(highs::Sense::Minimise);
        for option in lean.iter().chain(&plain) {
            assert!(option.apply(&mut model).is_ok(), "{}", option.key());
        }
    }
}
