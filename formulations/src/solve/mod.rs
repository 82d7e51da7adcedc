//! Solving a [`LinearModel`]: the solver-neutral options and outcome, the backends behind
//! [`solve`] (one file each: [`highs`], `microlp` and `cbc` with their cargo features), and the hand-over
//! of a model to good_lp that they share.

#[cfg(feature = "cbc")]
pub mod cbc;
pub mod highs;
#[cfg(feature = "microlp")]
pub mod microlp;
pub mod record;

pub use self::highs::solve_highs;

use crate::error::{Error, Result};
use crate::lp::LinearModel;
use good_lp::{variable, Expression, ProblemVariables, SolverModel, Variable};
use serde::{Deserialize, Serialize};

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
    /// CBC (COIN-OR), through good_lp (cargo feature `cbc`).
    Cbc,
}

impl SolverKind {
    /// The lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            SolverKind::Highs => "highs",
            SolverKind::Microlp => "microlp",
            SolverKind::Cbc => "cbc",
        }
    }
    /// True when this build can use it.
    pub fn is_available(&self) -> bool {
        match self {
            SolverKind::Highs => true,
            SolverKind::Microlp => cfg!(feature = "microlp"),
            SolverKind::Cbc => cfg!(feature = "cbc"),
        }
    }
    /// Ok when this build has the backend; otherwise an error naming `field`.
    pub fn check_built(&self, field: &str) -> Result<()> {
        if self.is_available() {
            Ok(())
        } else {
            Err(unbuilt(*self, field))
        }
    }
}

impl std::str::FromStr for SolverKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "highs" => Ok(Self::Highs),
            "microlp" => Ok(Self::Microlp),
            "cbc" => Ok(Self::Cbc),
            other => Err(Error::invalid(
                "solver",
                format!("unknown solver `{other}` (expected highs, microlp or cbc)"),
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
        SolverKind::Highs => highs::solve_highs(lp, options, start),
        #[cfg(feature = "microlp")]
        SolverKind::Microlp => microlp::solve_microlp(lp, options, start),
        #[cfg(feature = "cbc")]
        SolverKind::Cbc => cbc::solve_cbc(lp, options, start),
        #[cfg(not(feature = "microlp"))]
        SolverKind::Microlp => Err(unbuilt(kind, "settings.solver")),
        #[cfg(not(feature = "cbc"))]
        SolverKind::Cbc => Err(unbuilt(kind, "settings.solver")),
    }
}

/// The error for a backend this build does not have, naming `field`.
fn unbuilt(kind: SolverKind, field: &str) -> Error {
    Error::invalid(
        field,
        format!(
            "`{0}` is not in this build (cargo feature `{0}`)",
            kind.as_str()
        ),
    )
}

/// How far a returned point may be outside a row or bound, or off an integer, and still
/// count as feasible (a backend can hand back a point at its time limit that is none).
pub const FEASIBLE: f64 = 1e-6;

/// Solves a model loaded with [`load`] from `start` and reads its answer back, for the
/// good_lp backends; `t0` is when loading began, `other` the status of a good_lp error that
/// is neither infeasibility nor unboundedness. A point that is not feasible counts as none.
#[cfg(any(feature = "microlp", feature = "cbc"))]
pub(crate) fn run_good_lp<M>(
    lp: &LinearModel,
    problem: M,
    cols: &[Variable],
    start: Option<&[f64]>,
    t0: std::time::Instant,
    other: LpStatus,
) -> LpOutcome
where
    M: SolverModel<Error = good_lp::ResolutionError> + good_lp::WithInitialSolution,
{
    use good_lp::solvers::{Solution, SolutionStatus};
    let problem = match start.filter(|x| x.len() == cols.len()) {
        Some(x) => problem.with_initial_solution(cols.iter().copied().zip(x.iter().copied())),
        None => problem,
    };
    let load_time_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let result = problem.solve();
    let solve_time_s = t1.elapsed().as_secs_f64();
    let none = |status| LpOutcome {
        status,
        values: None,
        objective: None,
        gap: None,
        load_time_s,
        solve_time_s,
    };
    match result {
        Ok(sol) => {
            let values: Vec<f64> = cols.iter().map(|&v| sol.value(v)).collect();
            if !lp.is_feasible(&values, FEASIBLE) {
                return none(LpStatus::TimeLimitWithoutIncumbent);
            }
            let status = match sol.status() {
                SolutionStatus::Optimal | SolutionStatus::GapLimit => LpStatus::Optimal,
                SolutionStatus::TimeLimit => LpStatus::TimeLimitWithIncumbent,
            };
            LpOutcome {
                objective: Some(lp.objective(&values)),
                values: Some(values),
                ..none(status)
            }
        }
        Err(good_lp::ResolutionError::Infeasible) => none(LpStatus::Infeasible),
        Err(good_lp::ResolutionError::Other(_)) => none(other),
        Err(_) => none(LpStatus::Failed),
    }
}

/// Hands `lp` to a good_lp solver: its columns as variables, its rows as constraints.
pub(crate) fn load<S: good_lp::Solver>(lp: &LinearModel, solver: S) -> (S::Model, Vec<Variable>) {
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
