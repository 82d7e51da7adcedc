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

pub use intrusion::{beam_intrusion, beams, intrusion, intrusion_of_readings, CONTACT_INTRUSION};

use crate::controller::Controller;
use crate::deadline::Deadline;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::milp::settings::{sequence_count, MAX_HORIZON};
use crate::modes::STOP;
use crate::problem::{Problem, Scene};
use crate::report::{Plan, SolveReport, SolveStatus};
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
            zone_radius_m: 0.15,
            intrusion_weight: 1.0,
            terminal_heading_scale: 1.0,
            terminal_distance_scale: 0.5,
            move_blocks: Vec::new(),
            one_switch_sequences: true,
            max_rounds: 10,
            time_limit_s: 0.008,
        }
    }
}

impl DvzSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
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
        crate::milp::settings::check_move_blocks(&self.move_blocks, self.horizon)
    }

    /// The move block of every step.
    pub fn block_of_step(&self) -> Vec<usize> {
        crate::milp::settings::block_of_step(self.horizon, &self.move_blocks)
    }

    /// Checks the settings against a scene: the number of sequences per robot.
    pub fn validate_for(&self, scene: &Scene) -> Result<()> {
        self.validate()?;
        let blocks = crate::milp::settings::block_count(&self.block_of_step());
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

/// The DVZ controller. It keeps the candidates prepared for the scene and its last plan.
#[derive(Debug, Clone)]
pub struct DvzController {
    settings: DvzSettings,
    prepared: Option<search::Candidates>,
    last: Option<Vec<Vec<usize>>>,
}

impl DvzController {
    /// A controller with validated settings.
    pub fn new(settings: DvzSettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            settings,
            prepared: None,
            last: None,
        })
    }

    /// Searches the candidates by `budget`; past it before the search starts every robot
    /// stops, and the report says `fallback_stop`.
    fn plan_within(&mut self, problem: &Problem<'_>, deadline: Option<&Deadline>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let by_settings = t0 + Duration::from_secs_f64(self.settings.time_limit_s);
        let budget = deadline.map_or(Deadline::at(by_settings), |d| d.sooner(by_settings));
        if budget.passed() {
            let mut plan = Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64());
            plan.report.solver_status = Some("call_budget_spent".into());
            return Ok(plan);
        }
        let candidates = match self.prepared.take() {
            Some(c) if c.fits(problem.scene) => c,
            _ => search::Candidates::new(&self.settings, problem.scene)?,
        };
        let found = search::best_response(&self.settings, &candidates, problem, &budget);
        self.prepared = Some(candidates);
        let outcome = found?;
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
