//! One controller call's solves: the enumerated model once, or the linearised model per
//! proximity group with re-linearisation; every accepted plan passes the exact check, and
//! what does not falls back.

use super::fallback::{fallback, Settled};
use super::groups::proximity_groups;
use super::linearised::turn_then_drive;
use super::prepared::Prepared;
use super::{enumerated, linearised};
use crate::check::{passes_exact_check, standing_clearance};
use crate::deadline::Deadline;
use crate::error::Result;
use crate::lp::LinearModel;
use crate::milp::settings::Formulation;
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::Problem;
use crate::report::{SolveReport, SolveStatus};
use crate::solve::{solve, LpOutcome, LpStatus, SolverOptions};
use std::time::{Duration, Instant};

/// A solve is not started with less than this left of the call's budget (s).
pub(crate) const MIN_SOLVE_S: f64 = 2e-4;

/// Budget kept back from HiGHS's time limit (s): HiGHS stops a little after its limit, and
/// the exact check follows the solve (`docs/decisions.md`, "HiGHS overrun reserve").
pub(crate) const SOLVER_OVERRUN_RESERVE_S: f64 = 1e-3;

/// Solves the enumerated model once: its positions are exact, so there is nothing to
/// re-linearise; a plan that fails the exact check (only robot pairs can, between samples)
/// falls back.
pub(crate) fn solve_enumerated(
    prepared: &Prepared,
    problem: &Problem<'_>,
    previous: Option<Vec<Vec<usize>>>,
    budget: &Deadline,
    report: &mut SolveReport,
) -> Result<Settled> {
    let horizon = prepared.horizon();
    let now = standing_clearance(problem);
    let tb = Instant::now();
    let built = enumerated::build_until(problem, previous.as_deref(), prepared, Some(budget))?;
    let Some(model) = built else {
        report.build_time_s += tb.elapsed().as_secs_f64();
        report.solver_status = Some("build_budget_spent".into());
        return Ok(fallback(problem, previous, &now, horizon));
    };
    add_size(report, &model.lp, model.sequence_binaries());
    let shortcut = matches!(&prepared.settings().formulation,
        Formulation::Enumerated(e) if e.bound_shortcut);
    if shortcut && model.bound_attained {
        report.build_time_s += tb.elapsed().as_secs_f64();
        report.solver_status = Some("bound_attained".into());
        report.gap = Some(0.0);
        let sequences = model.sequences(&model.start);
        if passes_exact_check(problem, &sequences, &now) {
            let objective = Some(model.lp.objective(&model.start));
            return Ok(accepted(sequences, SolveStatus::Optimal, objective));
        }
        return Ok(fallback(problem, previous, &now, horizon));
    }
    let left_s = left_of(budget);
    if left_s < MIN_SOLVE_S {
        report.build_time_s += tb.elapsed().as_secs_f64();
        report.solver_status = Some("call_budget_spent".into());
        return Ok(fallback(problem, previous, &now, horizon));
    }
    let solve = SolveCall {
        left_s,
        reserve_s: SOLVER_OVERRUN_RESERVE_S,
        lean: true,
        built_from: tb,
    };
    let outcome = run_solver(prepared, &model.lp, &model.start, &solve, report)?;
    report.gap = outcome.gap;
    if let Some(values) = outcome.values.as_ref() {
        let sequences = model.sequences(values);
        if passes_exact_check(problem, &sequences, &now) {
            let status = match outcome.status {
                LpStatus::Optimal => SolveStatus::Optimal,
                _ => SolveStatus::TimeLimited,
            };
            return Ok(accepted(sequences, status, outcome.objective));
        }
    }
    Ok(fallback(problem, previous, &now, horizon))
}

/// Solves the linearised model group by group (robots farther apart than r_prx share no row:
/// the MILP is block-diagonal), each group by its share of what is left of `budget`, the
/// solver's overrun reserve taken once from the whole budget (not from every group's share).
/// Returns the fleet's plan and the number of groups.
pub(crate) fn solve_linearised(
    prepared: &Prepared,
    problem: &Problem<'_>,
    shifted: Option<Vec<Vec<usize>>>,
    budget: &Deadline,
    report: &mut SolveReport,
) -> Result<(Settled, usize)> {
    let t0 = Instant::now();
    let n = problem.robots();
    let horizon = prepared.horizon();
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let groups = proximity_groups(&now, prepared.settings().proximity_radius_m);
    let mut plan = accepted(
        vec![vec![STOP; horizon]; n],
        SolveStatus::Optimal,
        Some(0.0),
    );
    let deadline_s =
        budget.at.saturating_duration_since(t0).as_secs_f64() - SOLVER_OVERRUN_RESERVE_S;
    for (g, members) in groups.iter().enumerate() {
        let poses: Vec<Pose> = members.iter().map(|&i| problem.poses[i]).collect();
        let refs: Vec<Point> = members.iter().map(|&i| problem.references[i]).collect();
        let sub = Problem {
            scene: problem.scene,
            poses: &poses,
            references: &refs,
        };
        let prev: Option<Vec<Vec<usize>>> = shifted
            .as_ref()
            .map(|l| members.iter().map(|&i| l[i].clone()).collect());
        let nominal = nominal_of(prepared, &sub, prev.as_deref());
        let left_s = deadline_s - t0.elapsed().as_secs_f64();
        let share_end_s = t0.elapsed().as_secs_f64() + left_s / (groups.len() - g) as f64;
        let share = budget.sooner(t0 + Duration::from_secs_f64(share_end_s.max(0.0)));
        let group = solve_group(prepared, &sub, nominal, prev, &share, report)?;
        for (k, &i) in members.iter().enumerate() {
            plan.sequences[i] = group.sequences[k].clone();
        }
        plan.status = plan.status.max(group.status);
        plan.objective = plan.objective.zip(group.objective).map(|(a, b)| a + b);
    }
    plan.objective = plan.objective.filter(|_| plan.status.is_solved());
    Ok((plan, groups.len()))
}

/// The linearisation point of every robot of a group: its last trajectory when that moves,
/// else "turn towards the reference, then drive" (a trajectory that never moves gives a
/// linearisation in which turning cannot change the direction of travel).
fn nominal_of(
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

/// Solves one group of robots by `share`: solve, exact check, re-linearise while it fails and
/// time is left, then fall back to the previous plan or to all-stop.
fn solve_group(
    prepared: &Prepared,
    problem: &Problem<'_>,
    mut nominal: Vec<Vec<usize>>,
    previous: Option<Vec<Vec<usize>>>,
    share: &Deadline,
    report: &mut SolveReport,
) -> Result<Settled> {
    let relinearisations = match &prepared.settings().formulation {
        Formulation::Linearised(l) => l.relinearisations,
        Formulation::Enumerated(_) => 0,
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
        let solve = SolveCall {
            left_s,
            reserve_s: 0.0,
            lean: false,
            built_from: tb,
        };
        let outcome = run_solver(prepared, &model.lp, &model.start, &solve, report)?;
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
            report.gap = match (report.gap, outcome.gap) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            };
            return Ok(accepted(sequences, status, outcome.objective));
        }
        nominal = sequences;
    }
    Ok(fallback(problem, previous, &now, prepared.horizon()))
}

/// One hand-over to the solver.
struct SolveCall {
    /// What is left of the budget (s).
    left_s: f64,
    /// What the solver's time limit keeps back of it (s).
    reserve_s: f64,
    /// Symmetry detection and primal heuristics off.
    lean: bool,
    /// When the build started.
    built_from: Instant,
}

/// Hands a built model to the solver; books the build time (since the build started, the
/// solve excluded), the solve time and the solver's word.
fn run_solver(
    prepared: &Prepared,
    lp: &LinearModel,
    start: &[f64],
    call: &SolveCall,
    report: &mut SolveReport,
) -> Result<LpOutcome> {
    let settings = prepared.settings();
    let options = SolverOptions {
        threads: settings.threads,
        time_limit_s: (call.left_s - call.reserve_s).max(MIN_SOLVE_S),
        mip_rel_gap: settings.mip_rel_gap,
        presolve: settings.presolve,
        lean: call.lean,
        log: settings.solver_log,
    };
    let start = settings.mip_start.then_some(start);
    let outcome = solve(settings.solver, lp, &options, start)?;
    report.build_time_s += call.built_from.elapsed().as_secs_f64() - outcome.solve_time_s;
    report.solve_time_s += outcome.solve_time_s;
    report.solves += 1;
    report.solver_status = Some(outcome.status.as_str().to_string());
    Ok(outcome)
}

/// What is left of `budget` (s).
fn left_of(budget: &Deadline) -> f64 {
    budget
        .at
        .saturating_duration_since(Instant::now())
        .as_secs_f64()
}

/// An accepted solution.
fn accepted(sequences: Vec<Vec<usize>>, status: SolveStatus, objective: Option<f64>) -> Settled {
    Settled {
        sequences,
        status,
        objective,
    }
}

/// Adds a built model's sizes to the report.
fn add_size(report: &mut SolveReport, lp: &LinearModel, choice_binaries: usize) {
    let binaries = lp.integers();
    report.size.binaries += binaries;
    report.size.facet_binaries += binaries - choice_binaries;
    report.size.continuous += lp.columns.len() - binaries;
    report.size.rows += lp.rows.len();
}
