//! Run metrics: J_k and J-tilde as in `docs/formulation.md` (section 9), controller time per call, and safety
//! checked on the plant's true circles at every sub-step, along the motion between them.

mod recorder;

pub use recorder::{Recorder, PROGRESS_M};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The metrics of one run (`metrics.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Path name.
    pub path: String,
    /// Controller name.
    pub controller: String,
    /// `simulation` or `experiment`.
    pub profile: String,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Number of samples (controller calls).
    pub samples: usize,
    /// J-tilde: mean over samples of J_k = sum_i ||p_k^i - p_ref_s^i|| (m).
    pub mean_cost: f64,
    /// Mean wall time of one controller call, build + solve (ms).
    pub mean_solve_ms: f64,
    /// Median call time (ms).
    pub p50_solve_ms: f64,
    /// 99th percentile call time (ms).
    pub p99_solve_ms: f64,
    /// 99.9th percentile of the controller call time (ms).
    pub p999_solve_ms: f64,
    /// Longest call (ms).
    pub max_solve_ms: f64,
    /// Mean model build time per call (ms), for model-based controllers.
    pub mean_build_ms: f64,
    /// Mean time inside the solver per call (ms).
    pub mean_lp_solve_ms: f64,
    /// Robot-obstacle contacts: times a robot's true circle starts to overlap an obstacle.
    pub collisions_obstacle: u64,
    /// Robot-robot contacts: times two robots' true circles start to overlap.
    pub collisions_robot: u64,
    /// Times a robot's circle starts to cross an arena wall.
    pub boundary_violations: u64,
    /// Robot-agent contacts (walkers): times a robot's true circle starts to overlap one.
    #[serde(default)]
    pub agent_contacts: u64,
    /// Those of [`Metrics::agent_contacts`] where the robot's motion came closer to the agent
    /// than standing still would have (the robot at fault); the others are agents running
    /// into a robot that stood or did no worse than standing.
    #[serde(default)]
    pub agent_contacts_robot_at_fault: u64,
    /// Smallest robot-agent clearance over the run (m); `None` without agents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_agent_clearance_m: Option<f64>,
    /// Smallest robot-obstacle clearance over the run (m), negative for overlap.
    pub min_obstacle_clearance_m: f64,
    /// Smallest robot-robot clearance over the run (m).
    pub min_robot_clearance_m: f64,
    /// Smallest robot-wall clearance over the run (m).
    pub min_wall_clearance_m: f64,
    /// Robot pairs and samples where the pair discs of a robot with a footprint overlap or
    /// touch, as the Robotarium's simulator 2.1.0 counts `robots_too_close`; 0 without one.
    #[serde(default)]
    pub pairs_too_close: u64,
    /// Reference points reached within epsilon, total over robots.
    pub references_reached: u64,
    /// Reference points reached, per robot.
    pub references_reached_per_robot: Vec<u64>,
    /// Reference points passed over by the stall rule, per robot.
    pub references_skipped_per_robot: Vec<u64>,
    /// Longest time any robot went without reaching a point (s).
    pub longest_wait_s: f64,
    /// References reached per robot per minute, mean over the robots.
    pub reached_per_min: f64,
    /// References reached per minute by the slowest robot.
    pub reached_per_min_min: f64,
    /// Distance travelled per robot, mean over the robots (m).
    pub travelled_m: f64,
    /// Distance travelled, per robot (m).
    pub travelled_per_robot_m: Vec<f64>,
    /// Longest time any robot made no progress (s): it neither reached its reference nor came
    /// [`PROGRESS_M`] closer to it than it had been; a reference skipped by the stall rule is
    /// not progress.
    pub longest_stall_s: f64,
    /// Controller call statuses and their counts.
    pub status_counts: BTreeMap<String, u64>,
    /// Share of calls with a fresh solution (optimal, time-limited or re-linearised).
    pub solved_share: f64,
    /// Share of calls solved to optimality at the first solve.
    pub optimal_share: f64,
    /// What the plant counted itself, by its own names (the Robotarium simulator's error
    /// counts); empty for our own plant.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub plant_errors: BTreeMap<String, u64>,
}

/// What a run was, for its metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunInfo<'a> {
    /// Path name.
    pub path: &'a str,
    /// Controller name.
    pub controller: &'a str,
    /// `simulation` or `experiment`.
    pub profile: &'a str,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Sample time T (s).
    pub sample_time_s: f64,
}

/// Percentile (nearest rank) of unsorted values; 0 for none.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((q / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

#[cfg(test)]
mod tests;
