//! One proximity group solved on the linearised model: build, search the assignments, the
//! solver for what the search leaves, the exact check, re-linearisation while it fails, then
//! the fallback (`docs/formulation.md`, sections 6 and 7).

use super::fallback::{fallback, Settled};
use super::linearised::{self, turn_then_drive};
use super::prepared::Prepared;
use super::solve_call::{
    accepted, add_size, left_of, run_solver, wider_gap, SolveCall, MIN_SOLVE_S,
};
use crate::check::{passes_exact_check, standing_clearance};
use crate::deadline::Deadline;
use crate::error::Result;
use crate::milp::settings::Formulation;
use crate::problem::Problem;
use crate::report::{SolveReport, SolveStatus};
use crate::solve::{LpOutcome, LpStatus};
use std::time::Instant;

/// The linearisation point of every robot of a group: its last trajectory when that moves,
/// else "turn towards the reference, then drive" (a trajectory that never moves gives a
/// linearisation in which turning cannot change the direction of travel).
pub(crate) fn nominal_of(
    prepared: &Prepared,
    sub: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
) -> Vec<Vec<usize>> {
    let scene = sub.scene;
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    let settings = prepared.settings();
    (0..sub.robots())
        .map(|k| match previous.map(|p| &p[k]) {
            Some(seq) if seq.iter().any(|&m| speeds[m].v_mps != 0.0) => seq.clone(),
            _ => turn_then_drive(sub, k, settings.horizon, prepared.margin_m, settings.n_pol),
        })
        .collect()
}

/// Solves one group of robots on the linearised model by `share`: solve, exact check,
/// re-linearise while it fails and time is left, then fall back to the previous plan or to
/// all-stop.
pub(crate) fn solve_linearised(
    prepared: &Prepared,
    problem: &Problem<'_>,
    mut nominal: Vec<Vec<usize>>,
    previous: Option<Vec<Vec<usize>>>,
    solve: &LinearisedSolve<'_>,
    report: &mut SolveReport,
) -> Result<Settled> {
    let share = solve.share;
    let (relinearisations, max_assignments) = match &prepared.settings().formulation {
        Formulation::Linearised(l) => (l.relinearisations, l.max_assignments),
        Formulation::Enumerated(_) => (0, 0),
    };
    let now = standing_clearance(problem);
    for iteration in 0..=relinearisations {
        let left_s = left_of(share);
        if left_s < MIN_SOLVE_S {
            report.solver_status = Some("call_budget_spent".into());
            break;
        }
        let tb = Instant::now();
        let Some(model) = linearised::build_until(problem, &nominal, prepared, Some(share))? else {
            report.build_time_s += tb.elapsed().as_secs_f64();
            report.solver_status = Some("build_budget_spent".into());
            break;
        };
        add_size(report, &model.lp, model.mode_binaries());
        let call = SolveCall {
            left_s,
            lean: false,
            built_from: tb,
        };
        let outcome = if solve.use_solver {
            search_then_solve(prepared, &model, max_assignments, &call, share, report)?
        } else {
            search_only(&model, max_assignments, &call, share, report)
        };
        let Some(values) = outcome.values.as_ref() else {
            break;
        };
        let sequences = model.sequences(values);
        if passes_exact_check(problem, &sequences, &now) {
            let status = match (iteration, outcome.status) {
                (0, LpStatus::Optimal) => SolveStatus::Optimal,
                (0, _) => SolveStatus::TimeLimited,
                _ => SolveStatus::Relinearised,
            };
            report.gap = wider_gap(report.gap, outcome.gap);
            return Ok(accepted(sequences, status, outcome.objective));
        }
        nominal = sequences;
    }
    Ok(fallback(problem, previous, &now, prepared.horizon()))
}

/// How one group's linearised solve may spend its time.
pub(crate) struct LinearisedSolve<'a> {
    /// The group's share of the call's budget.
    pub share: &'a Deadline,
    /// False: search the assignments only, no MILP solver.
    pub use_solver: bool,
}

/// The point a search of a built linearised model's assignments finds, as an outcome
/// (`optimal` when it attains the bound; no point when the search finds none).
fn search_only(
    model: &linearised::LinearisedModel,
    max_assignments: usize,
    call: &SolveCall,
    deadline: &Deadline,
    report: &mut SolveReport,
) -> LpOutcome {
    let ts = Instant::now();
    let searched = linearised::search(model, max_assignments, Some(deadline));
    let search_s = ts.elapsed().as_secs_f64();
    book_search(report, call, search_s, searched.as_ref());
    search_outcome(searched, search_s)
}

/// Books a search that ends a solve: the build (since it began, the search excluded), the
/// search's time as the solve's, one solve, the search's word.
fn book_search(
    report: &mut SolveReport,
    call: &SolveCall,
    search_s: f64,
    searched: Option<&linearised::Searched>,
) {
    report.build_time_s += call.built_from.elapsed().as_secs_f64() - search_s;
    report.solve_time_s += search_s;
    report.solves += 1;
    report.solver_status = Some(search_word(searched).into());
}

/// What a search found, as the outcome of a solve that took `search_s`.
fn search_outcome(searched: Option<linearised::Searched>, search_s: f64) -> LpOutcome {
    let status = match &searched {
        Some(s) if s.optimal => LpStatus::Optimal,
        Some(_) => LpStatus::TimeLimitWithIncumbent,
        None => LpStatus::TimeLimitWithoutIncumbent,
    };
    LpOutcome {
        status,
        objective: searched.as_ref().map(|s| s.objective),
        gap: searched.as_ref().filter(|s| s.optimal).map(|_| 0.0),
        values: searched.map(|s| s.values),
        load_time_s: 0.0,
        solve_time_s: search_s,
    }
}

/// The report's word for what a search found.
fn search_word(searched: Option<&linearised::Searched>) -> &'static str {
    match searched.map(|s| s.by) {
        Some(linearised::FoundBy::OwnOptima) => "assignments_own_optima",
        Some(linearised::FoundBy::Scan { .. }) => "assignments_scanned",
        Some(linearised::FoundBy::InTurn) => "assignments_in_turn",
        None => "assignments_none",
    }
}

/// Searches a built linearised model's assignments robot by robot; a point the search
/// proves optimal is the answer (no solver), else the solver starts from the point found (or
/// from the model's own start when the search found none) and, should it return nothing,
/// that point is the answer.
fn search_then_solve(
    prepared: &Prepared,
    model: &linearised::LinearisedModel,
    max_assignments: usize,
    call: &SolveCall,
    deadline: &Deadline,
    report: &mut SolveReport,
) -> Result<LpOutcome> {
    let ts = Instant::now();
    let searched = linearised::search(model, max_assignments, Some(deadline));
    let search_s = ts.elapsed().as_secs_f64();
    // an optimum found, or no time left to hand the model to the solver
    if searched.as_ref().is_some_and(|s| s.optimal) || call.left_s - search_s < MIN_SOLVE_S {
        book_search(report, call, search_s, searched.as_ref());
        return Ok(search_outcome(searched, search_s));
    }
    let call = SolveCall {
        left_s: call.left_s - search_s,
        ..*call
    };
    let start = searched
        .as_ref()
        .map_or(&model.start[..], |s| &s.values[..]);
    let outcome = run_solver(prepared, &model.lp, start, &call, report)?;
    report.build_time_s -= search_s;
    report.solve_time_s += search_s;
    match (&outcome.values, searched) {
        (None, Some(found)) => Ok(LpOutcome {
            status: LpStatus::TimeLimitWithIncumbent,
            values: Some(found.values),
            objective: Some(found.objective),
            ..outcome
        }),
        _ => Ok(outcome),
    }
}
