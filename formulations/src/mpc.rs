//! The MILP switching MPC in closed loop: solve, exact check, re-linearise, fall back.

use crate::check::{passes_exact_check, predicted_cost, rollout_fleet, standing_clearance};
use crate::controller::Controller;
use crate::deadline::Deadline;
use crate::enumerated::build_enumerated_until;
use crate::error::Result;
use crate::milp::{build_until, Dynamics, FacetStrategy, MilpSettings};
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::{fleet_clearance, robot_clearance, Problem, Scene};
use crate::report::{ModelSize, Plan, SolveReport, SolveStatus};
use crate::solve::{solve, LpStatus, SolverOptions};
use std::time::{Duration, Instant};

/// The linearisation point for a robot with no moving last trajectory (`docs/formulation.md`, section 6):
/// spin on the spot towards the bearing of the way to its reference (round the obstacles)
/// for as many steps as that turn takes, then the most forward mode.
pub fn turn_then_drive(
    problem: &Problem<'_>,
    i: usize,
    horizon: usize,
    margin_m: f64,
    n_pol: usize,
) -> Vec<usize> {
    let scene = problem.scene;
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    let pose = problem.poses[i];
    let bearing = crate::way_around::bearing_around_obstacles(
        &pose.point(),
        &problem.references[i],
        &scene.obstacles,
        scene.robot.radius_m + margin_m,
        n_pol,
    );
    let err = crate::model::wrap_angle(bearing - pose.theta_rad);
    let spin = (0..speeds.len())
        .filter(|&k| speeds[k].v_mps == 0.0 && speeds[k].omega_radps * err > 0.0)
        .max_by(|&a, &b| {
            speeds[a]
                .omega_radps
                .abs()
                .total_cmp(&speeds[b].omega_radps.abs())
        });
    let forward = (0..speeds.len())
        .max_by(|&a, &b| {
            let score = |k: usize| speeds[k].v_mps - 0.01 * speeds[k].omega_radps.abs();
            score(a).total_cmp(&score(b))
        })
        .unwrap_or(STOP);
    let spin_steps = match spin {
        Some(k) => ((err.abs() / (speeds[k].omega_radps.abs() * scene.sample_time_s)).round()
            as usize)
            .min(horizon),
        None => 0,
    };
    (0..horizon)
        .map(|t| match spin {
            Some(k) if t < spin_steps => k,
            _ => forward,
        })
        .collect()
}

/// A solve is not started with less than this left of the call's budget (s).
pub const MIN_SOLVE_S: f64 = 2e-4;

/// Budget kept back from HiGHS's time limit (s): HiGHS stops a little after its limit, and
/// the exact check follows the solve (`docs/decisions.md`, "HiGHS overrun reserve").
pub const SOLVER_OVERRUN_RESERVE_S: f64 = 1e-3;

/// The MILP controller (`milp`, or `fixed-facet` with [`FacetStrategy::Fixed`]). It keeps the
/// last plan between calls: the linearisation point, the MIP start and the fallback.
#[derive(Debug, Clone)]
pub struct MilpController {
    settings: MilpSettings,
    last: Option<Vec<Vec<usize>>>,
}

/// The previous plan shifted by one sample, its last step repeated.
pub fn shift(sequences: &[Vec<usize>]) -> Vec<Vec<usize>> {
    sequences
        .iter()
        .map(|s| {
            let mut out: Vec<usize> = s.iter().skip(1).copied().collect();
            out.push(s.last().copied().unwrap_or(STOP));
            out
        })
        .collect()
}

/// Plan for a start in contact. Each robot in contact takes the two-mode sequence
/// (a, b, b, ...) whose rollout ends with the largest clearance, when that beats its present
/// clearance; when none does (e.g. it faces the obstacle and has no reverse mode) it spins on
/// the spot towards the way out, which leaves its position, and so every clearance, as it
/// is. Every other robot stops, so that the escape cannot run into it.
pub fn escape_plan(problem: &Problem<'_>, horizon: usize) -> Vec<Vec<usize>> {
    let scene = problem.scene;
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let m = scene.modes.len();
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    (0..problem.robots())
        .map(|i| {
            let current = robot_clearance(scene, &now, i);
            let stop = vec![STOP; horizon];
            if current.is_safe() {
                return stop;
            }
            let mut best: Option<(f64, Vec<usize>)> = None;
            for a in 0..m {
                for b in 0..m {
                    let mut seq = vec![b; horizon];
                    seq[0] = a;
                    let end = scene.modes.rollout(
                        &problem.poses[i],
                        &seq,
                        scene.robot.inter_wheel_m,
                        scene.sample_time_s,
                    );
                    let mut pts = now.clone();
                    if let Some(last) = end.last() {
                        pts[i] = last.point();
                    }
                    let c = robot_clearance(scene, &pts, i).smallest();
                    if c > current.smallest() && best.as_ref().is_none_or(|(bc, _)| c > *bc) {
                        best = Some((c, seq));
                    }
                }
            }
            if let Some((_, seq)) = best {
                return seq;
            }
            // spin towards the way out: away from whatever is closest
            let out = way_out(scene, &now, i);
            let err = crate::model::wrap_angle(out - problem.poses[i].theta_rad);
            let spin = (0..m)
                .filter(|&k| speeds[k].v_mps == 0.0 && speeds[k].omega_radps != 0.0)
                .max_by(|&a, &b| {
                    (speeds[a].omega_radps * err).total_cmp(&(speeds[b].omega_radps * err))
                });
            match spin {
                Some(k) if err.abs() > 0.1 => vec![k; horizon],
                _ => stop,
            }
        })
        .collect()
}

/// The direction (rad) that leads robot `i` away from the nearest thing it touches.
fn way_out(scene: &Scene, positions: &[Point], i: usize) -> f64 {
    let p = positions[i];
    let r = scene.robot.radius_m;
    let mut best = (f64::INFINITY, 0.0);
    for o in &scene.obstacles {
        let c = p.distance(&o.centre()) - r - o.radius_m;
        if c < best.0 {
            best = (c, (p.y_m - o.y_m).atan2(p.x_m - o.x_m));
        }
    }
    for (j, q) in positions.iter().enumerate() {
        let c = p.distance(q) - 2.0 * r;
        if j != i && c < best.0 {
            best = (c, (p.y_m - q.y_m).atan2(p.x_m - q.x_m));
        }
    }
    let a = scene.arena;
    for (c, dir) in [
        (p.x_m - a.x_min_m - r, 0.0),
        (a.x_max_m - p.x_m - r, std::f64::consts::PI),
        (p.y_m - a.y_min_m - r, std::f64::consts::FRAC_PI_2),
        (a.y_max_m - p.y_m - r, -std::f64::consts::FRAC_PI_2),
    ] {
        if c < best.0 {
            best = (c, dir);
        }
    }
    best.1
}

impl MilpController {
    /// A controller with validated settings.
    pub fn new(settings: MilpSettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            settings,
            last: None,
        })
    }

    /// The settings in force.
    pub fn settings(&self) -> &MilpSettings {
        &self.settings
    }

    /// The last plan (the next call's linearisation point after shifting).
    pub fn last_plan(&self) -> Option<&Vec<Vec<usize>>> {
        self.last.as_ref()
    }

    /// Sets the last plan, e.g. one handed back by a stateless client.
    pub fn set_last_plan(&mut self, plan: Option<Vec<Vec<usize>>>) {
        self.last = plan;
    }

    fn finish(
        &mut self,
        problem: &Problem<'_>,
        sequences: Vec<Vec<usize>>,
        mut report: SolveReport,
        t0: Instant,
    ) -> Plan {
        let predicted = rollout_fleet(problem.scene, problem.poses, &sequences);
        report.predicted_cost = predicted_cost(&predicted, problem.references);
        report.total_time_s = t0.elapsed().as_secs_f64();
        self.last = Some(sequences.clone());
        Plan {
            sequences,
            predicted,
            report,
        }
    }
}

impl Controller for MilpController {
    fn name(&self) -> &str {
        match self.settings.facets {
            FacetStrategy::Disjunctive => "milp",
            FacetStrategy::Fixed => "fixed-facet",
        }
    }

    fn reset(&mut self) {
        self.last = None;
    }

    fn warm_state(&self) -> Option<Vec<Vec<usize>>> {
        self.last.clone()
    }

    fn set_warm_state(&mut self, state: Option<Vec<Vec<usize>>>) {
        self.last = state;
    }

    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan> {
        self.plan_within(problem, None)
    }

    fn plan_until(&mut self, problem: &Problem<'_>, deadline: &Deadline) -> Result<Plan> {
        self.plan_within(problem, Some(deadline))
    }
}

impl MilpController {
    /// Plans within `time_limit_s`, and by `deadline` when that comes first.
    fn plan_within(&mut self, problem: &Problem<'_>, deadline: Option<&Deadline>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let by_settings = t0 + Duration::from_secs_f64(self.settings.time_limit_s);
        let budget = deadline.map_or(Deadline::at(by_settings), |d| d.sooner(by_settings));
        let budget_end = budget.at;
        let scene = problem.scene;
        let n = problem.robots();
        let horizon = self.settings.horizon;
        let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
        let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
        let mut report = SolveReport {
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
        };
        let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
        if !fleet_clearance(scene, &now).is_safe() {
            report.status = SolveStatus::InfeasibleStart;
            let plan = escape_plan(problem, horizon);
            return Ok(self.finish(problem, plan, report, t0));
        }
        let shifted = self
            .last
            .as_ref()
            .filter(|l| l.len() == n && l.iter().all(|s| s.len() == horizon))
            .map(|l| shift(l));
        if self.settings.dynamics == Dynamics::Enumerated {
            let (sequences, status, objective) =
                self.solve_enumerated(problem, shifted, &budget, &mut report)?;
            report.status = status;
            report.objective = objective;
            report.groups = 1;
            return Ok(self.finish(problem, sequences, report, t0));
        }
        let margin = self.settings.margin_for(scene.sample_time_s, v_max);
        // Robots farther apart than r_prx share no row: the MILP is block-diagonal, and its
        // blocks are solved one by one (the same optimum, far smaller branch-and-bound trees).
        let groups = proximity_groups(&now, self.settings.proximity_radius_m);
        let mut sequences = vec![vec![STOP; horizon]; n];
        let deadline_s = budget_end.saturating_duration_since(t0).as_secs_f64();
        let mut objective = Some(0.0);
        let mut status = SolveStatus::Optimal;
        for (g, members) in groups.iter().enumerate() {
            let poses: Vec<Pose> = members.iter().map(|&i| problem.poses[i]).collect();
            let refs: Vec<Point> = members.iter().map(|&i| problem.references[i]).collect();
            let sub = Problem {
                scene,
                poses: &poses,
                references: &refs,
            };
            let prev: Option<Vec<Vec<usize>>> = shifted
                .as_ref()
                .map(|l| members.iter().map(|&i| l[i].clone()).collect());
            // A robot whose last trajectory never moves gives a linearisation in which
            // turning cannot change the direction of travel (the heading term is weighted by
            // the nominal speed); linearise it about "turn towards the reference, then drive".
            let nominal: Vec<Vec<usize>> = (0..members.len())
                .map(|k| match prev.as_ref().map(|p| &p[k]) {
                    Some(seq) if seq.iter().any(|&m| speeds[m].v_mps != 0.0) => seq.clone(),
                    _ => turn_then_drive(&sub, k, horizon, margin, self.settings.n_pol),
                })
                .collect();
            let left_s = deadline_s - t0.elapsed().as_secs_f64();
            let share_end_s = t0.elapsed().as_secs_f64() + left_s / (groups.len() - g) as f64;
            let share = budget.sooner(t0 + Duration::from_secs_f64(share_end_s.max(0.0)));
            let (seqs, group_status, group_objective) =
                self.solve_group(&sub, nominal, prev, &share, &mut report)?;
            for (k, &i) in members.iter().enumerate() {
                sequences[i] = seqs[k].clone();
            }
            status = status.max(group_status);
            objective = objective.zip(group_objective).map(|(a, b)| a + b);
        }
        report.status = status;
        report.objective = objective.filter(|_| status.is_solved());
        report.groups = groups.len();
        Ok(self.finish(problem, sequences, report, t0))
    }
}

/// Groups of robots linked, directly or through others, by being closer than `radius_m`.
pub fn proximity_groups(positions: &[Point], radius_m: f64) -> Vec<Vec<usize>> {
    let n = positions.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in (i + 1)..n {
            if positions[i].distance(&positions[j]) < radius_m {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut index_of_root = vec![usize::MAX; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[index_of_root[r]].push(i);
    }
    groups
}

impl MilpController {
    /// Solves one group of robots by `share`, its part of the call's budget: solve, exact
    /// check, re-linearise while it fails and time is left, then fall back to the previous plan or to all-stop. Returns the sequences,
    /// the status and the objective of the accepted MILP solution.
    fn solve_group(
        &self,
        problem: &Problem<'_>,
        mut nominal: Vec<Vec<usize>>,
        previous: Option<Vec<Vec<usize>>>,
        share: &Deadline,
        report: &mut SolveReport,
    ) -> Result<(Vec<Vec<usize>>, SolveStatus, Option<f64>)> {
        let horizon = self.settings.horizon;
        let now = standing_clearance(problem);
        for iteration in 0..=self.settings.relinearisations {
            let left_s = share
                .at
                .saturating_duration_since(Instant::now())
                .as_secs_f64();
            if left_s < MIN_SOLVE_S {
                report.solver_status = Some("call_budget_spent".into());
                break;
            }
            let tb = Instant::now();
            let Some(model) = build_until(problem, &nominal, &self.settings, Some(share))? else {
                report.build_time_s += tb.elapsed().as_secs_f64();
                report.solver_status = Some("build_budget_spent".into());
                break;
            };
            add_size(report, &model.lp, model.mode_binaries());
            let outcome = self.run_solver(&model.lp, &model.start, left_s, false, tb, report)?;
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
                return Ok((sequences, status, outcome.objective));
            }
            nominal = sequences;
        }
        Ok(fallback(problem, previous, &now, horizon))
    }

    /// Hands a built model to the solver with `left_s` of the budget; books the build time
    /// (since `built_from`, the solve excluded), the solve time and the solver's word.
    fn run_solver(
        &self,
        lp: &crate::lp::LinearModel,
        start: &[f64],
        left_s: f64,
        lean: bool,
        built_from: Instant,
        report: &mut SolveReport,
    ) -> Result<crate::solve::LpOutcome> {
        let options = SolverOptions {
            threads: self.settings.threads,
            time_limit_s: (left_s - SOLVER_OVERRUN_RESERVE_S).max(MIN_SOLVE_S),
            mip_rel_gap: self.settings.mip_rel_gap,
            presolve: self.settings.presolve,
            lean,
            log: self.settings.solver_log,
        };
        let start = self.settings.mip_start.then_some(start);
        let outcome = solve(self.settings.solver, lp, &options, start)?;
        report.build_time_s += built_from.elapsed().as_secs_f64() - outcome.solve_time_s;
        report.solve_time_s += outcome.solve_time_s;
        report.solves += 1;
        report.solver_status = Some(outcome.status.as_str().to_string());
        Ok(outcome)
    }

    /// Solves the enumerated model ([`Dynamics::Enumerated`]) once: its positions are
    /// exact, so there is nothing to re-linearise; a plan that fails the exact check (only
    /// robot pairs can, between samples) falls back.
    fn solve_enumerated(
        &self,
        problem: &Problem<'_>,
        previous: Option<Vec<Vec<usize>>>,
        budget: &Deadline,
        report: &mut SolveReport,
    ) -> Result<(Vec<Vec<usize>>, SolveStatus, Option<f64>)> {
        let horizon = self.settings.horizon;
        let now = standing_clearance(problem);
        let tb = Instant::now();
        let built =
            build_enumerated_until(problem, previous.as_deref(), &self.settings, Some(budget))?;
        let Some(model) = built else {
            report.build_time_s += tb.elapsed().as_secs_f64();
            report.solver_status = Some("build_budget_spent".into());
            return Ok(fallback(problem, previous, &now, horizon));
        };
        add_size(report, &model.lp, model.sequence_binaries());
        if self.settings.bound_shortcut && model.bound_attained {
            report.build_time_s += tb.elapsed().as_secs_f64();
            report.solver_status = Some("bound_attained".into());
            report.gap = Some(0.0);
            let sequences = model.sequences(&model.start);
            if passes_exact_check(problem, &sequences, &now) {
                return Ok((
                    sequences,
                    SolveStatus::Optimal,
                    Some(model.lp.objective(&model.start)),
                ));
            }
            return Ok(fallback(problem, previous, &now, horizon));
        }
        let left_s = budget
            .at
            .saturating_duration_since(Instant::now())
            .as_secs_f64();
        if left_s < MIN_SOLVE_S {
            report.build_time_s += tb.elapsed().as_secs_f64();
            report.solver_status = Some("call_budget_spent".into());
            return Ok(fallback(problem, previous, &now, horizon));
        }
        let outcome = self.run_solver(&model.lp, &model.start, left_s, true, tb, report)?;
        report.gap = outcome.gap;
        if let Some(values) = outcome.values.as_ref() {
            let sequences = model.sequences(values);
            if passes_exact_check(problem, &sequences, &now) {
                let status = match outcome.status {
                    LpStatus::Optimal => SolveStatus::Optimal,
                    _ => SolveStatus::TimeLimited,
                };
                return Ok((sequences, status, outcome.objective));
            }
        }
        Ok(fallback(problem, previous, &now, horizon))
    }
}

/// Adds a built model's sizes to the report.
fn add_size(report: &mut SolveReport, lp: &crate::lp::LinearModel, choice_binaries: usize) {
    let binaries = lp.integers();
    report.size.binaries += binaries;
    report.size.facet_binaries += binaries - choice_binaries;
    report.size.continuous += lp.columns.len() - binaries;
    report.size.rows += lp.rows.len();
}

/// The previous plan shifted, when its exact rollout is still safe, else all-stop.
fn fallback(
    problem: &Problem<'_>,
    previous: Option<Vec<Vec<usize>>>,
    now: &crate::problem::Clearance,
    horizon: usize,
) -> (Vec<Vec<usize>>, SolveStatus, Option<f64>) {
    if let Some(prev) = previous {
        if passes_exact_check(problem, &prev, now) {
            return (prev, SolveStatus::FallbackPrevious, None);
        }
    }
    (
        vec![vec![STOP; horizon]; problem.robots()],
        SolveStatus::FallbackStop,
        None,
    )
}
