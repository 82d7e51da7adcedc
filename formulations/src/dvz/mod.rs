//! The deformable-virtual-zone (DVZ) baseline of the paper's Section IV-A: cost (10) plus
//! V_dvz = sum_i 1/2 I_i^2 from beams with saturated range readings, exact nonlinear
//! prediction, no polytope constraints (`docs/formulation.md`, section 8).
//!
//! It searches the same candidate sequences per robot as the MILP it is compared with
//! (`move_blocks`, `one_switch_sequences`), and chooses jointly by best-response rounds
//! ([`search`]): from every robot's own best, each robot in turn takes its best candidate
//! with the others held, until no robot changes (a point no single robot can improve), the
//! round limit, or the budget.

mod intrusion;
mod search;

use crate::checked::{Checked, Settings};
use crate::controller::Controller;
use crate::deadline::Deadline;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::modes::STOP;
use crate::problem::{Problem, Scene};
use crate::report::{Plan, SolveReport, SolveStatus};
use crate::sequences::{sequence_count, MAX_HORIZON};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Settings of the DVZ controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DvzSettings {
    /// Horizon N (samples).
    pub horizon: usize,
    /// Number of beams n_beam over the full turn.
    pub n_beam: usize,
    /// r_vz: depth of the virtual zone beyond the robot's body (m).
    pub zone_radius_m: f64,
    /// Weight of V_dvz against the distance cost (10).
    pub intrusion_weight: f64,
    /// Scale of the heading part of the terminal cost-to-go (the MILP's term; 0: none).
    pub terminal_heading_scale: f64,
    /// Scale of the distance part of the terminal cost-to-go (0: none).
    pub terminal_distance_scale: f64,
    /// Move blocks of the candidate sequences, as the MILP's (empty: `[1, 1, N - 2]`).
    pub move_blocks: Vec<usize>,
    /// Add the sequences that switch mode once, as the MILP's.
    pub one_switch_sequences: bool,
    /// Stop among the sequences' modes, as the MILP's (`false`: the all-stop fallback only).
    pub stop_in_sequences: bool,
    /// The distance cost over t = k .. k+N-1, as the MILP's.
    pub cost_from_now: bool,
    /// Exact arcs instead of forward Euler (7), as the MILP's.
    pub exact_arcs: bool,
    /// Most best-response rounds per call.
    pub max_rounds: u32,
    /// Time budget of one call (s).
    pub time_limit_s: f64,
}

impl Default for DvzSettings {
    fn default() -> Self {
        Self {
            horizon: 5,
            n_beam: 16,
            zone_radius_m: 0.05,
            intrusion_weight: 1.0,
            terminal_heading_scale: 1.0,
            terminal_distance_scale: 0.5,
            move_blocks: Vec::new(),
            one_switch_sequences: true,
            stop_in_sequences: true,
            cost_from_now: false,
            exact_arcs: false,
            max_rounds: 10,
            time_limit_s: 0.008,
        }
    }
}

impl Settings for DvzSettings {
    /// Checks every field.
    fn validate(&self) -> Result<()> {
        check_range("settings.horizon", self.horizon, 1, MAX_HORIZON)?;
        check_range("settings.n_beam", self.n_beam, 4, 360)?;
        check_positive("settings.zone_radius_m", self.zone_radius_m)?;
        check_non_negative("settings.intrusion_weight", self.intrusion_weight)?;
        check_non_negative(
            "settings.terminal_heading_scale",
            self.terminal_heading_scale,
        )?;
        check_non_negative(
            "settings.terminal_distance_scale",
            self.terminal_distance_scale,
        )?;
        check_range("settings.max_rounds", self.max_rounds as usize, 1, 1000)?;
        check_positive("settings.time_limit_s", self.time_limit_s)?;
        crate::sequences::check_move_blocks(&self.move_blocks, self.horizon)
    }

    /// The number of sequences per robot that the scene's modes give.
    fn fits(&self, scene: &Scene) -> Result<()> {
        let blocks = crate::sequences::block_count(&self.block_of_step());
        if sequence_count(scene.modes.len(), blocks).is_none() {
            return Err(Error::invalid(
                "settings.move_blocks",
                format!(
                    "{} modes over {blocks} blocks give too many sequences per robot",
                    scene.modes.len()
                ),
            ));
        }
        Ok(())
    }
}

impl DvzSettings {
    /// The move block of every step.
    pub fn block_of_step(&self) -> Vec<usize> {
        crate::sequences::block_of_step(self.horizon, &self.move_blocks)
    }
}

/// The DVZ controller. It keeps the candidates prepared for the scene and its last plan.
#[derive(Debug, Clone)]
pub struct DvzController {
    settings: Checked<DvzSettings>,
    prepared: Option<search::Candidates>,
    last: Option<Vec<Vec<usize>>>,
}

impl DvzController {
    /// A controller with the settings checked (refused with the first bad field).
    pub fn new(settings: DvzSettings) -> Result<Self> {
        Ok(Self::from_checked(settings.checked()?))
    }

    /// A controller with checked settings.
    pub fn from_checked(settings: Checked<DvzSettings>) -> Self {
        Self {
            settings,
            prepared: None,
            last: None,
        }
    }

    /// Searches the candidates by `budget`; past it before every robot has its own best
    /// candidate, every robot stops, and the report says `fallback_stop`.
    fn plan_within(&mut self, problem: &Problem<'_>, deadline: Option<&Deadline>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let by_settings = t0 + Duration::from_secs_f64(self.settings.time_limit_s);
        let budget = deadline.map_or(Deadline::at(by_settings), |d| d.sooner(by_settings));
        let spent = |t0: Instant| {
            let mut plan = Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64());
            plan.report.solver_status = Some("call_budget_spent".into());
            plan
        };
        if budget.passed() {
            return Ok(spent(t0));
        }
        let candidates = match self.prepared.take() {
            Some(c) if c.fits(problem.scene) => c,
            _ => search::Candidates::new(&self.settings, problem.scene)?,
        };
        let found = search::best_response(&self.settings, &candidates, problem, &budget);
        self.prepared = Some(candidates);
        let Some(outcome) = found? else {
            return Ok(spent(t0));
        };
        let status = match outcome.stopped {
            search::Stopped::Converged | search::Stopped::RoundLimit => SolveStatus::Searched,
            search::Stopped::Budget => SolveStatus::TimeLimited,
        };
        let cost = crate::check::predicted_cost(&outcome.predicted, problem.references);
        let mut report = SolveReport::searched(status, t0.elapsed().as_secs_f64(), cost);
        report.solver_status = Some(outcome.stopped.as_str().to_string());
        report.objective = Some(outcome.objective);
        report.solves = outcome.rounds;
        self.last = Some(outcome.sequences.clone());
        Ok(Plan {
            sequences: outcome.sequences,
            predicted: outcome.predicted,
            report,
            wheels: None,
        })
    }
}

impl Controller for DvzController {
    fn name(&self) -> &str {
        "dvz"
    }

    fn reset(&mut self) {
        self.last = None;
    }

    fn warm_state(&self) -> Option<Vec<Vec<usize>>> {
        self.last.clone()
    }

    fn set_warm_state(&mut self, state: Option<Vec<Vec<usize>>>) {
        self.last = state.map(|s| {
            s.into_iter()
                .map(|seq| if seq.is_empty() { vec![STOP] } else { seq })
                .collect()
        });
    }

    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan> {
        self.plan_within(problem, None)
    }

    fn plan_until(&mut self, problem: &Problem<'_>, deadline: &Deadline) -> Result<Plan> {
        self.plan_within(problem, Some(deadline))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Arena, Circle};
    use crate::model::{Point, Pose, RobotParams};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;

    #[test]
    fn a_call_cancelled_while_the_candidates_are_priced_stops_there() {
        // 200 robots among 240 obstacles: pricing every robot's candidates takes far longer
        // than the 2 ms after which the call is cancelled (its client hung up)
        let robot = RobotParams::default();
        let arena = Arena {
            x_min_m: 0.0,
            x_max_m: 10.0,
            y_min_m: 0.0,
            y_max_m: 10.0,
        };
        // `count` points 0.6 m apart, `per_row` a row, from (x0, y0)
        let grid = |count: usize, per_row: usize, x0: f64, y0: f64| -> Vec<Point> {
            (0..count)
                .map(|k| {
                    Point::new(
                        x0 + 0.6 * (k % per_row) as f64,
                        y0 + 0.6 * (k / per_row) as f64,
                    )
                })
                .collect()
        };
        let obstacles: Vec<Circle> = grid(240, 16, 0.25, 0.5)
            .iter()
            .map(|c| Circle::new(c.x_m, c.y_m, 0.05))
            .collect();
        let scene = Scene {
            arena,
            ..Scene::robotarium(robot, obstacles)
        };
        let poses: Vec<Pose> = grid(200, 15, 0.55, 0.2)
            .iter()
            .map(|p| Pose::new(p.x_m, p.y_m, 0.0))
            .collect();
        let references: Vec<Point> = poses
            .iter()
            .map(|p| Point::new(p.x_m, p.y_m + 0.3))
            .collect();
        let problem = Problem {
            agents: &[],
            scene: &scene,
            poses: &poses,
            references: &references,
        };
        let mut dvz = DvzController::new(DvzSettings {
            time_limit_s: 60.0,
            ..DvzSettings::default()
        })
        .expect("dvz");
        let cancel = Arc::new(AtomicBool::new(false));
        let raise = Arc::clone(&cancel);
        let hang_up = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(2));
            raise.store(true, Ordering::Relaxed);
        });
        let far = Instant::now() + Duration::from_secs(60);
        let plan = dvz
            .plan_until(&problem, &Deadline::cancellable(far, cancel))
            .expect("plan");
        hang_up.join().expect("join");
        assert_eq!(plan.report.status, SolveStatus::FallbackStop);
        assert_eq!(
            plan.report.solver_status.as_deref(),
            Some("call_budget_spent")
        );
    }
}
