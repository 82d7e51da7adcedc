//! How a controller call ended: status, times, sizes. A status, never an error.

use crate::model::{Pose, WheelSpeeds};
use crate::modes::ModeLibrary;
use serde::{Deserialize, Serialize};

/// How one controller call ended.
///
/// The order is from best to worst: a call made of several independent solves reports the
/// worst of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatus {
    /// Solved to optimality (within the relative gap) and the exact rollout is safe.
    Optimal,
    /// The time limit stopped the solver; its incumbent's exact rollout is safe.
    TimeLimited,
    /// The first plan failed the exact check; a re-linearised solve passed it.
    Relinearised,
    /// No safe new plan; the previous plan, shifted by one sample, is still safe and is used.
    FallbackPrevious,
    /// No safe plan at all: every robot stops (the feasible sequence of Remark 3.1); in a
    /// call of several proximity groups, every robot of the group that found none.
    FallbackStop,
    /// A measured pose already overlaps an obstacle, another robot or a wall: the robots in
    /// contact get the mode that most increases their clearance (or stop), the others stop.
    InfeasibleStart,
    /// A search-based controller (greedy, DVZ) evaluated its candidates and picked the best.
    Searched,
}

impl SolveStatus {
    /// Every status, for counters.
    pub const ALL: [SolveStatus; 7] = [
        SolveStatus::Optimal,
        SolveStatus::TimeLimited,
        SolveStatus::Relinearised,
        SolveStatus::FallbackPrevious,
        SolveStatus::FallbackStop,
        SolveStatus::InfeasibleStart,
        SolveStatus::Searched,
    ];

    /// The snake_case name used in JSON and metrics.
    pub fn as_str(&self) -> &'static str {
        match self {
            SolveStatus::Optimal => "optimal",
            SolveStatus::TimeLimited => "time_limited",
            SolveStatus::Relinearised => "relinearised",
            SolveStatus::FallbackPrevious => "fallback_previous",
            SolveStatus::FallbackStop => "fallback_stop",
            SolveStatus::InfeasibleStart => "infeasible_start",
            SolveStatus::Searched => "searched",
        }
    }

    /// True for the statuses where the plan is a fresh optimisation result.
    pub fn is_solved(&self) -> bool {
        matches!(
            self,
            SolveStatus::Optimal | SolveStatus::TimeLimited | SolveStatus::Relinearised
        )
    }
}

/// Sizes of one built model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ModelSize {
    /// Binary columns (mode and facet binaries).
    pub binaries: usize,
    /// Facet binaries alone.
    pub facet_binaries: usize,
    /// Continuous columns.
    pub continuous: usize,
    /// Rows.
    pub rows: usize,
}

impl std::ops::AddAssign for ModelSize {
    /// Adds another model's sizes (models of several groups or solves).
    fn add_assign(&mut self, other: Self) {
        self.binaries += other.binaries;
        self.facet_binaries += other.facet_binaries;
        self.continuous += other.continuous;
        self.rows += other.rows;
    }
}

/// The report of one controller call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// How it ended.
    pub status: SolveStatus,
    /// The solver's own word on the last solve (e.g. `optimal`, `infeasible`,
    /// `time_limit_without_incumbent`), when a solver ran.
    pub solver_status: Option<String>,
    /// Objective of the last accepted MILP solution (polygonal norm, m), when there is one.
    pub objective: Option<f64>,
    /// Relative MIP gap of that solution.
    pub gap: Option<f64>,
    /// Predicted cost of the returned plan, sum over steps and robots of the true 2-norm (m).
    pub predicted_cost: f64,
    /// Time spent building models (s).
    pub build_time_s: f64,
    /// Time spent in the solver (s).
    pub solve_time_s: f64,
    /// Whole call, build + solve + checks (s).
    pub total_time_s: f64,
    /// Number of solves (1 + re-linearisations).
    pub solves: u32,
    /// Sizes of the models built, summed over groups and re-linearisations.
    pub size: ModelSize,
    /// Independent groups of robots solved separately (robots farther apart than r_prx).
    pub groups: usize,
}

impl SolveReport {
    /// A report with only a status and a time, for controllers that build no model.
    pub fn searched(status: SolveStatus, total_time_s: f64, predicted_cost: f64) -> Self {
        Self {
            status,
            solver_status: None,
            objective: None,
            gap: None,
            predicted_cost,
            build_time_s: 0.0,
            solve_time_s: total_time_s,
            total_time_s,
            solves: 0,
            size: ModelSize::default(),
            groups: 0,
        }
    }
}

/// What a controller returns for one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Per robot, the mode sequence over the horizon; `sequences[i][0]` is applied now.
    pub sequences: Vec<Vec<usize>>,
    /// Per robot, the poses predicted by the model (7) after each step of its sequence.
    pub predicted: Vec<Vec<Pose>>,
    /// How the call ended.
    pub report: SolveReport,
    /// Per robot, the wheel speeds applied now, for a controller that commands them
    /// directly instead of by a mode (the peers of a comparison); `None`: the modes' own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheels: Option<Vec<WheelSpeeds>>,
}

impl Plan {
    /// Every robot stops, staying where it is: the safe answer when no plan could be had in
    /// time (Remark 3.1); the report says `fallback_stop`.
    pub fn all_stop(poses: &[Pose], elapsed_s: f64) -> Plan {
        Plan {
            sequences: vec![vec![crate::modes::STOP]; poses.len()],
            predicted: poses.iter().map(|p| vec![*p]).collect(),
            report: SolveReport::searched(SolveStatus::FallbackStop, elapsed_s, 0.0),
            wheels: None,
        }
    }

    /// The mode applied now by robot `i`.
    pub fn mode(&self, i: usize) -> usize {
        self.sequences[i]
            .first()
            .copied()
            .unwrap_or(crate::modes::STOP)
    }

    /// The wheel speeds robot `i` applies now: its own when the plan commands wheels
    /// directly, else those of its mode in `modes`.
    pub fn wheels_of(&self, i: usize, modes: &ModeLibrary) -> WheelSpeeds {
        match &self.wheels {
            Some(w) => w[i],
            None => modes.modes[self.mode(i)].wheels,
        }
    }

    /// What robot `i` applies now, by name: its mode's, or `direct` for wheel speeds.
    pub fn command_name<'m>(&self, i: usize, modes: &'m ModeLibrary) -> &'m str {
        match &self.wheels {
            Some(_) => "direct",
            None => &modes.modes[self.mode(i)].name,
        }
    }
}
