//! One controller call's solves: the fleet cut into proximity groups, each solved on its own
//! (on as many threads as the settings give), the enumerated model once here or the
//! linearised model with its search and re-linearisation (`solve_linearised.rs`); every
//! accepted plan passes the exact check, and what does not falls back, group by group
//! (`docs/formulation.md`, section 11).

use super::enumerated;
use super::fallback::{escape_plan, fallback, Settled};
use super::groups::{split, Group};
use super::parallel::run_parallel;
use super::prepared::Prepared;
use super::solve_call::{
    accepted, add_size, left_of, run_solver, wider_gap, SolveCall, MIN_SOLVE_S,
};
use super::solve_linearised::{nominal_of, solve_linearised, LinearisedSolve};
use crate::check::{passes_exact_check, standing_clearance};
use crate::deadline::Deadline;
use crate::error::Result;
use crate::milp::settings::Formulation;
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::{fleet_clearance, Problem};
use crate::report::{ModelSize, SolveReport, SolveStatus};
use crate::sequences::{block_count, sequence_count};
use crate::solve::LpStatus;
use std::time::{Duration, Instant};

/// A call starts one more group thread for every this many robots: below it, starting a
/// thread costs more than it saves (`docs/decisions.md`, "Groups in parallel").
const ROBOTS_PER_THREAD: usize = 16;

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
    let settings = prepared.settings().formulation.enumerated();
    let shortcut = settings.is_some_and(|e| e.bound_shortcut);
    if shortcut && model.bound_attained {
        report.build_time_s += tb.elapsed().as_secs_f64();
        report.solver_status = Some("bound_attained".into());
        report.gap = Some(0.0);
        return Ok(optimum_plan(&model, &model.start, problem, previous, &now));
    }
    let better_start = match scan_first(prepared, &model, budget, tb, report) {
        Scan::Settled(chosen) => {
            let x = model.assignment(&chosen);
            return Ok(optimum_plan(&model, &x, problem, previous, &now));
        }
        Scan::Unsettled(better_start) => better_start,
    };
    let start = better_start.as_deref().unwrap_or(&model.start);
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
    let outcome = run_solver(prepared, &model.lp, start, &solve, report)?;
    report.gap = outcome.gap;
    if let Some(values) = outcome.values.as_ref() {
        let mut chosen = model.chosen(values);
        let polish = settings.is_some_and(|e| e.polish);
        let objective = if polish && enumerated::polish(&model, &mut chosen) {
            Some(model.lp.objective(&model.assignment(&chosen)))
        } else {
            outcome.objective
        };
        let sequences = model.sequences_of(&chosen);
        if passes_exact_check(problem, &sequences, &now) {
            let status = match outcome.status {
                LpStatus::Optimal => SolveStatus::Optimal,
                _ => SolveStatus::TimeLimited,
            };
            return Ok(accepted(sequences, status, objective));
        }
    }
    Ok(fallback(problem, previous, &now, horizon))
}

/// The plan of an optimum `x` of `model`: accepted when it passes the exact check, else
/// the fallback.
fn optimum_plan(
    model: &enumerated::SequenceModel,
    x: &[f64],
    problem: &Problem<'_>,
    previous: Option<Vec<Vec<usize>>>,
    now: &crate::problem::Clearance,
) -> Settled {
    let sequences = model.sequences(x);
    if passes_exact_check(problem, &sequences, now) {
        let objective = Some(model.lp.objective(x));
        return accepted(sequences, SolveStatus::Optimal, objective);
    }
    fallback(problem, previous, now, model.horizon)
}

/// What the scan of an enumerated model left.
enum Scan {
    /// It ran to its end: the optimum's candidates.
    Settled(Vec<usize>),
    /// The solver's start when the scan found a point (else the model's own).
    Unsettled(Option<Vec<f64>>),
}

/// Scans `model` when its settings ask for a scan: its time is booked as solve time, not
/// as build time (the build, from `built_from`, is booked when it ends the call here and
/// by the solver's hand-over otherwise).
fn scan_first(
    prepared: &Prepared,
    model: &enumerated::SequenceModel,
    budget: &Deadline,
    built_from: Instant,
    report: &mut SolveReport,
) -> Scan {
    let scan_nodes = prepared
        .settings()
        .formulation
        .enumerated()
        .map_or(0, |e| e.scan_nodes);
    if scan_nodes == 0 {
        return Scan::Unsettled(None);
    }
    let ts = Instant::now();
    let scanned = enumerated::scan(model, scan_nodes, budget);
    let scan_s = ts.elapsed().as_secs_f64();
    report.solve_time_s += scan_s;
    report.build_time_s -= scan_s;
    if scanned.proven && scanned.objective.is_some() {
        report.build_time_s += built_from.elapsed().as_secs_f64();
        report.solver_status = Some("scan_optimal".into());
        report.gap = Some(0.0);
        return Scan::Settled(scanned.chosen);
    }
    Scan::Unsettled(scanned.objective.map(|_| model.assignment(&scanned.chosen)))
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
        // once the budget is spent the solver round has nothing to give: each group keeps
        // what its search settled on
        let unsettled: Vec<usize> = all
            .into_iter()
            .filter(|&k| matches!(&first[k], Ok((s, _)) if s.status != SolveStatus::Optimal))
            .filter(|_| !round.budget.passed())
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

/// True when the linearised formulation searches assignments before the solver: a robot's
/// m^blocks assignments are at most `max_assignments`.
fn searches_first(prepared: &Prepared, problem: &Problem<'_>) -> bool {
    let blocks = block_count(&prepared.block_of_step);
    match &prepared.settings().formulation {
        Formulation::Enumerated(_) => false,
        Formulation::Linearised(l) => sequence_count(problem.scene.modes.len(), blocks)
            .is_some_and(|c| c <= l.max_assignments),
    }
}

/// A robot alone needs no solver time: under the enumerated formulation its cheapest
/// feasible sequence is its optimum.
fn lone_free(prepared: &Prepared) -> bool {
    matches!(prepared.settings().formulation, Formulation::Enumerated(_))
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
