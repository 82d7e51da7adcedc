//! Solving a [`LinearModel`] with HiGHS, through good_lp's model construction.

use crate::error::{Error, Result};
use crate::lp::LinearModel;
use good_lp::{
    solvers::highs::highs, variable, Expression, ProblemVariables, SolverModel, Variable,
};
use highs::{HighsModelStatus, HighsSolutionStatus};
use serde::{Deserialize, Serialize};
use std::time::Instant;

fn set_option<V: highs::HighsOptionValue>(
    model: &mut highs::Model,
    key: &str,
    value: V,
) -> Result<()> {
    model
        .try_set_option(key, value)
        .map_err(|e| Error::Solver(format!("HiGHS option `{key}`: {e:?}")))
}

/// Solver options for one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// HiGHS threads.
    pub threads: u32,
    /// Time limit (s).
    pub time_limit_s: f64,
    /// Relative MIP gap.
    pub mip_rel_gap: f64,
    /// Run HiGHS's presolve.
    pub presolve: bool,
    /// Symmetry detection and primal heuristics off: for models whose MIP start is already
    /// good (the enumerated MILP).
    pub lean: bool,
    /// HiGHS's own log on the console, for diagnosing a slow or odd solve.
    pub log: bool,
}

/// How a solve ended, in the solver's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LpStatus {
    /// Optimal within the gap.
    Optimal,
    /// Time limit reached with an incumbent.
    TimeLimitWithIncumbent,
    /// Time limit reached without any feasible point.
    TimeLimitWithoutIncumbent,
    /// Proven infeasible.
    Infeasible,
    /// Anything else HiGHS reported (unbounded, solve error, ...).
    Failed,
}

impl LpStatus {
    /// The snake_case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            LpStatus::Optimal => "optimal",
            LpStatus::TimeLimitWithIncumbent => "time_limit_with_incumbent",
            LpStatus::TimeLimitWithoutIncumbent => "time_limit_without_incumbent",
            LpStatus::Infeasible => "infeasible",
            LpStatus::Failed => "failed",
        }
    }
}

/// The outcome of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct LpOutcome {
    /// How it ended.
    pub status: LpStatus,
    /// Column values, when a feasible point exists.
    pub values: Option<Vec<f64>>,
    /// Objective, when a feasible point exists.
    pub objective: Option<f64>,
    /// Relative MIP gap, when reported.
    pub gap: Option<f64>,
    /// Time to hand the model to HiGHS (s).
    pub load_time_s: f64,
    /// Time inside HiGHS (s).
    pub solve_time_s: f64,
}

/// Which MILP backend solves the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// HiGHS (always built).
    #[default]
    Highs,
    /// microlp, pure Rust, through good_lp (cargo feature `microlp`).
    Microlp,
}

impl SolverKind {
    /// The lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            SolverKind::Highs => "highs",
            SolverKind::Microlp => "microlp",
        }
    }
    /// True when this build can use it.
    pub fn is_available(&self) -> bool {
        match self {
            SolverKind::Highs => true,
            SolverKind::Microlp => cfg!(feature = "microlp"),
        }
    }
}

impl std::str::FromStr for SolverKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "highs" => Ok(Self::Highs),
            "microlp" => Ok(Self::Microlp),
            other => Err(Error::invalid(
                "solver",
                format!("unknown solver `{other}` (expected highs or microlp)"),
            )),
        }
    }
}

/// Solves `lp` with `kind`.
pub fn solve(
    kind: SolverKind,
    lp: &LinearModel,
    options: &SolverOptions,
    start: Option<&[f64]>,
) -> Result<LpOutcome> {
    match kind {
        SolverKind::Highs => solve_highs(lp, options, start),
        #[cfg(feature = "microlp")]
        SolverKind::Microlp => solve_microlp(lp, options, start),
        #[cfg(not(feature = "microlp"))]
        SolverKind::Microlp => Err(Error::invalid(
            "settings.solver",
            "this build has no microlp (cargo feature `microlp`)",
        )),
    }
}

/// Hands `lp` to a good_lp solver: its columns as variables, its rows as constraints.
fn load<S: good_lp::Solver>(lp: &LinearModel, solver: S) -> (S::Model, Vec<Variable>) {
    let mut vars = ProblemVariables::new();
    let cols: Vec<Variable> = lp
        .columns
        .iter()
        .map(|c| {
            let def = variable().min(c.lower).max(c.upper);
            vars.add(if c.integer { def.integer() } else { def })
        })
        .collect();
    let objective: Expression = lp
        .columns
        .iter()
        .zip(&cols)
        .filter(|(c, _)| c.cost != 0.0)
        .map(|(c, v)| c.cost * *v)
        .sum();
    let mut problem = vars.minimise(objective).using(solver);
    for row in &lp.rows {
        let mut e = Expression::with_capacity(row.terms.len());
        for &(c, a) in &row.terms {
            e.add_mul(a, cols[c]);
        }
        if row.lower == row.upper {
            problem.add_constraint(e.eq(row.lower));
        } else {
            if row.lower.is_finite() {
                problem.add_constraint(e.clone().geq(row.lower));
            }
            if row.upper.is_finite() {
                problem.add_constraint(e.leq(row.upper));
            }
        }
    }
    (problem, cols)
}

/// Solves `lp` with microlp through good_lp; `start` is its warm start.
#[cfg(feature = "microlp")]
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
    set_option(&mut model, "output_flag", options.log)?;
    set_option(&mut model, "log_to_console", options.log)?;
    set_option(&mut model, "threads", options.threads as i32)?;
    set_option(&mut model, "time_limit", options.time_limit_s)?;
    set_option(&mut model, "mip_rel_gap", options.mip_rel_gap)?;
    set_option(
        &mut model,
        "presolve",
        if options.presolve { "choose" } else { "off" },
    )?;
    // feasibility jump costs milliseconds of set-up on every solve and the MIP start
    // already gives an incumbent
    set_option(&mut model, "mip_heuristic_run_feasibility_jump", false)?;
    // without it every rounding heuristic with continuous columns presolves a fresh LP
    set_option(&mut model, "mip_root_presolve_only", true)?;
    // on the enumerated models symmetry detection and the primal heuristics cost more than
    // they find (every model comes with a good feasible MIP start); the linearised ones need
    // the heuristics (`docs/decisions.md`, "HiGHS options")
    if options.lean {
        set_option(&mut model, "mip_detect_symmetry", false)?;
        set_option(&mut model, "mip_heuristic_effort", 0.0)?;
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
