//! One controller call's solves: the fleet cut into proximity groups, each solved on its own
//! (on as many threads as the settings give), the enumerated model once or the linearised
//! model with re-linearisation; every accepted plan passes the exact check, and what does not
//! falls back, group by group (`docs/formulation.md`, section 11).

use super::fallback::{escape_plan, fallback, Settled};
use super::groups::{split, Group};
use super::linearised::turn_then_drive;
use super::parallel::run_parallel;
use super::prepared::Prepared;
use super::{enumerated, linearised};
use crate::check::{passes_exact_check, standing_clearance};
use crate::deadline::Deadline;
use crate::error::Result;
use crate::lp::LinearModel;
use crate::milp::settings::Formulation;
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::{fleet_clearance, Problem};
use crate::report::{ModelSize, SolveReport, SolveStatus};
use crate::solve::record::RecordedSolve;
use crate::solve::{solve, LpOutcome, LpStatus, SolverOptions};
use std::time::{Duration, Instant};

/// A call starts one more group thread for every this many robots: below it, starting a
/// thread costs more than it saves (`docs/decisions.md`, "Groups in parallel").
const ROBOTS_PER_THREAD: usize = 16;

/// A solve is not started with less than this left of the call's budget (s).
pub(crate) const MIN_SOLVE_S: f64 = 2e-4;

/// Budget kept back from HiGHS's time limit (s): HiGHS stops a little after its limit, and
/// the exact check follows the solve (`docs/decisions.md`, "HiGHS overrun reserve").
pub(crate) const SOLVER_OVERRUN_RESERVE_S: f64 = 1e-3;

/// Solves the enumerated model once: its positions are exact, so there is nothing to
/// re-linearise; a plan that fails the exact check (only robot pairs can, between samples)
/// falls back.
fn solve_enumerated(
    prepared: &Prepared,
    problem: &Problem<'_>,
    others: &[Point],
    previous: Option<Vec<Vec<usize>>>,
    budget: &Deadline,
    report: &mut SolveReport,
) -> Result<Settled> {
    let horizon = prepared.horizon();
    let now = standing_clearance(problem);
    let tb = Instant::now();
    let built = enumerated::build_group_until(
        problem,
        previous.as_deref(),
        prepared,
        Some(budget),
        others,
    )?;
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

/// Solves the fleet group by group (robots farther apart than r_prx share no row: the MILP
/// is block-diagonal) on the settings' group threads. The groups that need no solver time
/// go first (under the enumerated formulation a robot alone: its cheapest feasible sequence
/// is its optimum), then the others, largest first, each by its share of what is left of
/// `budget` when it starts, in proportion to its robots among those still to be solved by
/// every thread (the solver's overrun reserve taken once from the whole budget). Under the
/// linearised formulation every group's assignments are searched first, and only the groups
/// the search did not settle share the solver's time. A group that finds no safe plan falls
/// back on its own. Returns the fleet's plan and the number of groups.
pub(crate) fn solve_groups(
    prepared: &Prepared,
    problem: &Problem<'_>,
    shifted: Option<Vec<Vec<usize>>>,
    budget: &Deadline,
    report: &mut SolveReport,
) -> Result<(Settled, usize)> {
    let t0 = Instant::now();
    let robot_way_round_m = match &prepared.settings().formulation {
        Formulation::Enumerated(e) => {
            Some(enumerated::robot_way_round_m(problem.scene, prepared, e))
        }
        Formulation::Linearised(_) => None,
    };
    let mut groups = split(problem, prepared, robot_way_round_m);
    let searched_first = searches_first(prepared, problem);
    let shares_needed = |g: &Group| g.members.len() > 1 || !searched_first && !lone_free(prepared);
    groups.sort_by_key(|g| (shares_needed(g), std::cmp::Reverse(g.members.len())));
    let end = budget
        .at
        .checked_sub(Duration::from_secs_f64(SOLVER_OVERRUN_RESERVE_S));
    let round = Round {
        prepared,
        groups: &groups,
        shifted: shifted.as_ref(),
        budget: budget.sooner(end.unwrap_or(t0).max(t0)),
        workers: prepared
            .settings()
            .group_workers()
            .min(problem.robots().div_ceil(ROBOTS_PER_THREAD))
            .min(groups.len())
            .max(1),
    };
    let all: Vec<usize> = (0..groups.len()).collect();
    let solved = if searched_first {
        // a group's scan stops at its share, so that one knot does not starve the others
        let first = round.run(&all, |g| g.members.len() > 1, false);
        let unsettled: Vec<usize> = all
            .into_iter()
            .filter(|&k| matches!(&first[k], Ok((s, _)) if s.status != SolveStatus::Optimal))
            .collect();
        let mut second: Vec<Option<GroupOutcome>> = (0..groups.len()).map(|_| None).collect();
        for (k, outcome) in unsettled.iter().zip(round.run(&unsettled, |_| true, true)) {
            second[*k] = Some(outcome);
        }
        first
            .into_iter()
            .zip(second)
            .map(|(a, b)| match b {
                Some(b) => better_of(a, b),
                None => a,
            })
            .collect()
    } else {
        round.run(&all, shares_needed, true)
    };
    let mut plan = accepted(
        vec![vec![STOP; prepared.horizon()]; problem.robots()],
        SolveStatus::Optimal,
        Some(0.0),
    );
    for (group, outcome) in groups.iter().zip(solved) {
        let (settled, part) = outcome?;
        for (k, &i) in group.members.iter().enumerate() {
            plan.sequences[i] = settled.sequences[k].clone();
        }
        plan.status = plan.status.max(settled.status);
        plan.objective = plan.objective.zip(settled.objective).map(|(a, b)| a + b);
        merge_report(report, &part);
    }
    plan.objective = plan.objective.filter(|_| plan.status.is_solved());
    Ok((plan, groups.len()))
}

/// One group's plan and its report.
type GroupOutcome = Result<(Settled, SolveReport)>;

/// Of a group's first (searched) and second (solved) outcome, the second unless it ended
/// worse; both reports added up.
fn better_of(first: GroupOutcome, second: GroupOutcome) -> GroupOutcome {
    let (first, mut first_report) = first?;
    let (second, second_report) = second?;
    merge_report(&mut first_report, &second_report);
    let settled = if second.status <= first.status {
        second
    } else {
        first
    };
    Ok((settled, first_report))
}

/// True when the linearised formulation searches assignments before the solver.
fn searches_first(prepared: &Prepared, problem: &Problem<'_>) -> bool {
    match &prepared.settings().formulation {
        Formulation::Enumerated(_) => false,
        Formulation::Linearised(l) => lone_assignments(prepared, problem) <= l.max_assignments,
    }
}

/// A robot alone needs no solver time: under the enumerated formulation its cheapest
/// feasible sequence is its optimum.
fn lone_free(prepared: &Prepared) -> bool {
    matches!(prepared.settings().formulation, Formulation::Enumerated(_))
}

/// Assignments of one robot's mode binaries (modes^blocks), saturating.
fn lone_assignments(prepared: &Prepared, problem: &Problem<'_>) -> usize {
    let blocks = prepared.block_of_step.last().map_or(0, |b| b + 1);
    linearised::assignments_of(problem.scene.modes.len(), blocks)
}

/// What one round of group solves shares.
struct Round<'a> {
    prepared: &'a Prepared,
    groups: &'a [Group],
    shifted: Option<&'a Vec<Vec<usize>>>,
    /// The fleet's budget, the overrun reserve taken.
    budget: Deadline,
    workers: usize,
}

impl Round<'_> {
    /// Solves the groups `indices` (in that order) on the round's threads, those that
    /// `shares_needed` each by its share of what is left, the others by the whole; with
    /// `use_solver` false the linearised formulation only searches assignments.
    fn run(
        &self,
        indices: &[usize],
        shares_needed: impl Fn(&Group) -> bool + Sync,
        use_solver: bool,
    ) -> Vec<GroupOutcome> {
        // robots in the sharing groups from each group on: the share is by robots
        let mut robots_from: Vec<usize> = indices
            .iter()
            .map(|&k| &self.groups[k])
            .map(|g| if shares_needed(g) { g.members.len() } else { 0 })
            .collect();
        for k in (0..robots_from.len().saturating_sub(1)).rev() {
            robots_from[k] += robots_from[k + 1];
        }
        let workers = self.workers.min(indices.len()).max(1);
        run_parallel(indices.len(), workers, |n| {
            let group = &self.groups[indices[n]];
            let fraction = if shares_needed(group) {
                (group.members.len() * workers) as f64 / robots_from[n] as f64
            } else {
                1.0
            };
            let share = share_of(&self.budget, fraction.min(1.0));
            let previous = self
                .shifted
                .map(|l| group.members.iter().map(|&i| l[i].clone()).collect());
            let mut part = empty_report();
            let settled = solve_group(
                self.prepared,
                group,
                previous,
                &share,
                use_solver,
                &mut part,
            );
            settled.map(|s| (s, part))
        })
    }
}

/// The part of `budget` one group may use: `fraction` of what is left.
fn share_of(budget: &Deadline, fraction: f64) -> Deadline {
    let now = Instant::now();
    let left_s = budget.at.saturating_duration_since(now).as_secs_f64();
    budget.sooner(now + Duration::from_secs_f64(left_s * fraction))
}

/// One group's plan: the escape when its start is in contact, else its formulation's solve.
fn solve_group(
    prepared: &Prepared,
    group: &Group,
    previous: Option<Vec<Vec<usize>>>,
    share: &Deadline,
    use_solver: bool,
    report: &mut SolveReport,
) -> Result<Settled> {
    let problem = group.problem();
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    if !fleet_clearance(problem.scene, &now).is_safe() {
        return Ok(Settled {
            sequences: escape_plan(&problem, prepared.horizon()),
            status: SolveStatus::InfeasibleStart,
            objective: None,
        });
    }
    match prepared.settings().formulation {
        Formulation::Enumerated(_) => {
            solve_enumerated(prepared, &problem, &group.others, previous, share, report)
        }
        Formulation::Linearised(_) => {
            let nominal = nominal_of(prepared, &problem, previous.as_deref());
            let solve = LinearisedSolve { share, use_solver };
            solve_linearised(prepared, &problem, nominal, previous, &solve, report)
        }
    }
}

/// Adds one group's report to the call's: times, solves and sizes summed, the largest gap,
/// the last solver word.
fn merge_report(into: &mut SolveReport, part: &SolveReport) {
    into.build_time_s += part.build_time_s;
    into.solve_time_s += part.solve_time_s;
    into.solves += part.solves;
    into.size += part.size;
    into.gap = wider_gap(into.gap, part.gap);
    if part.solver_status.is_some() {
        into.solver_status.clone_from(&part.solver_status);
    }
}

/// The larger of two gaps, either when only one is known.
fn wider_gap(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// A report before any solve: nothing built, nothing solved.
pub(crate) fn empty_report() -> SolveReport {
    SolveReport {
        status: SolveStatus::FallbackStop,
        solver_status: None,
        objective: None,
        gap: None,
        predicted_cost: 0.0,
        build_time_s: 0.0,
        solve_time_s: 0.0,
        total_time_s: 0.0,
        solves: 0,
        size: ModelSize::default(),
        groups: 0,
    }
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

/// Solves one group of robots on the linearised model by `share`: solve, exact check,
/// re-linearise while it fails and time is left, then fall back to the previous plan or to
/// all-stop.
fn solve_linearised(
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

/// One hand-over to the solver.
#[derive(Clone, Copy)]
struct SolveCall {
    /// What is left of the budget (s).
    left_s: f64,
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

/// How one group's linearised solve may spend its time.
struct LinearisedSolve<'a> {
    /// The group's share of the call's budget.
    share: &'a Deadline,
    /// False: search the assignments only, no MILP solver.
    use_solver: bool,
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
    report.build_time_s += call.built_from.elapsed().as_secs_f64() - search_s;
    report.solve_time_s += search_s;
    report.solves += 1;
    let status = match &searched {
        Some(s) if s.optimal => LpStatus::Optimal,
        Some(_) => LpStatus::TimeLimitWithIncumbent,
        None => LpStatus::TimeLimitWithoutIncumbent,
    };
    report.solver_status = Some(search_word(searched.as_ref()).into());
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

/// Searches a built linearised model's assignments robot by robot; an attained bound is
/// the optimum (`assignments_bound_attained`, no solver), else the solver starts from the
/// point found (or from the model's own start when the search found none) and, should it
/// return nothing, that point is the answer.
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
    if let Some(found) = searched.as_ref().filter(|s| s.optimal) {
        report.build_time_s += call.built_from.elapsed().as_secs_f64() - search_s;
        report.solve_time_s += search_s;
        report.solves += 1;
        report.solver_status = Some(search_word(Some(found)).into());
        return Ok(LpOutcome {
            status: LpStatus::Optimal,
            values: Some(found.values.clone()),
            objective: Some(found.objective),
            gap: Some(0.0),
            load_time_s: 0.0,
            solve_time_s: 0.0,
        });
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
    report.size += ModelSize {
        binaries,
        facet_binaries: binaries - choice_binaries,
        continuous: lp.columns.len() - binaries,
        rows: lp.rows.len(),
    };
}
