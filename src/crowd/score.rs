//! How a crowd episode went, and the summary of a controller's episodes (`crowd.json`).

use crate::crowd::episode::{Episode, Task};
use crate::sim::metrics::percentile;
use crate::sim::SimOutput;
use serde::{Deserialize, Serialize};

/// One controller's run of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeScore {
    /// The episode's seed.
    pub seed: u64,
    /// Every robot at its goal within twice its nominal time, with no contact.
    pub success: bool,
    /// Contacts of any kind (robot-robot, robot-obstacle, robot-agent).
    pub collisions: u64,
    /// Of them, robot-obstacle contacts (circles and polygons).
    pub obstacle_contacts: u64,
    /// Of them, robot-robot contacts.
    pub robot_contacts: u64,
    /// Of them, robot-agent contacts.
    pub agent_contacts: u64,
    /// Contacts that are the robots' doing: with an obstacle, another robot, or an agent
    /// the robot moved towards.
    pub robot_at_fault: u64,
    /// Some robot was not at its goal when the time ran out.
    pub timeout: bool,
    /// Every robot's time to its goal (s), for those that got there.
    pub times_to_goal_s: Vec<f64>,
    /// Smallest clearance of a robot from anything (obstacle, polygon, robot, agent) (m).
    pub min_separation_m: f64,
    /// Every controller call's time (ms).
    pub call_ms: Vec<f64>,
}

impl EpisodeScore {
    /// Scores `run` of `episode` (its seed `seed`).
    pub fn of(seed: u64, episode: &Episode, run: &SimOutput) -> Self {
        let m = &run.metrics;
        let robots = run.scenario.starts.len();
        let times: Vec<Option<f64>> = (0..robots).map(|i| time_to_goal(episode, run, i)).collect();
        let in_time = times
            .iter()
            .enumerate()
            .all(|(i, t)| t.is_some_and(|t| t <= 2.0 * episode.nominal_time_s(i)));
        let collisions = m.collisions_obstacle + m.collisions_robot + m.agent_contacts;
        let robot_at_fault =
            m.collisions_obstacle + m.collisions_robot + m.agent_contacts_robot_at_fault;
        let min_separation_m = m
            .min_obstacle_clearance_m
            .min(m.min_robot_clearance_m)
            .min(m.min_agent_clearance_m.unwrap_or(f64::INFINITY));
        Self {
            seed,
            success: in_time && collisions == 0 && m.boundary_violations == 0,
            collisions,
            obstacle_contacts: m.collisions_obstacle,
            robot_contacts: m.collisions_robot,
            agent_contacts: m.agent_contacts,
            robot_at_fault,
            timeout: !in_time,
            times_to_goal_s: times.into_iter().flatten().collect(),
            min_separation_m,
            call_ms: run.call_s.iter().map(|s| s * 1e3).collect(),
        }
    }
}

/// When robot `i` finished (s): first within the reference epsilon of its goal, or reached
/// it, as measured, at the sample that ended the run; on a lap, when it reached the lap's
/// last reference point.
fn time_to_goal(episode: &Episode, run: &SimOutput, i: usize) -> Option<f64> {
    match &episode.task {
        Task::Goals(goals) => {
            let epsilon = run.scenario.reference.epsilon_m;
            run.rows
                .iter()
                .filter(|r| r.robot == i)
                .find(|r| r.pose.point().distance(&goals[i]) < epsilon)
                .map(|r| r.t_s)
                .or_else(|| {
                    let m = &run.metrics;
                    let reached = m.references_reached_per_robot.get(i).copied();
                    (reached.unwrap_or(0) > 0)
                        .then_some(m.samples as f64 * run.scenario.sample_time_s)
                })
        }
        Task::Lap { references, .. } => {
            let last = usize::try_from(*references).ok()?.checked_sub(1)?;
            run.reached_s.get(i)?.get(last).copied()
        }
    }
}

/// A controller's episodes summed up: the object `crowd.json` holds per controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// Episodes run.
    pub episodes: usize,
    /// Share of episodes that succeeded.
    pub success_rate: f64,
    /// Contacts that are the robots' doing, over every episode.
    pub robot_at_fault_collisions: u64,
    /// Contacts of any kind, over every episode.
    pub collisions: u64,
    /// Episodes where some robot was not at its goal in time.
    pub timeouts: usize,
    /// Mean time to goal over the robots that got there (s); `None` when none did.
    pub mean_time_to_goal_s: Option<f64>,
    /// Smallest clearance of a robot from anything, over every episode (m).
    pub min_separation_m: f64,
    /// Median controller call (ms).
    pub p50_ms: f64,
    /// 99th percentile controller call (ms).
    pub p99_ms: f64,
    /// Share of calls with a fresh solution (the MILP controllers; 1 for the peers).
    pub solved_share: f64,
}

impl ControllerSummary {
    /// The summary of `scores`, with every call's time in `call_ms` and the share solved.
    pub fn of(scores: &[EpisodeScore], call_ms: &[f64], solved_share: f64) -> Self {
        let n = scores.len().max(1) as f64;
        let times: Vec<f64> = scores
            .iter()
            .flat_map(|s| s.times_to_goal_s.iter().copied())
            .collect();
        Self {
            episodes: scores.len(),
            success_rate: scores.iter().filter(|s| s.success).count() as f64 / n,
            robot_at_fault_collisions: scores.iter().map(|s| s.robot_at_fault).sum(),
            collisions: scores.iter().map(|s| s.collisions).sum(),
            timeouts: scores.iter().filter(|s| s.timeout).count(),
            mean_time_to_goal_s: (!times.is_empty())
                .then(|| times.iter().fold(0.0, |a, t| a + t) / times.len() as f64),
            min_separation_m: scores
                .iter()
                .map(|s| s.min_separation_m)
                .fold(f64::INFINITY, f64::min),
            p50_ms: percentile(call_ms, 50.0),
            p99_ms: percentile(call_ms, 99.0),
            solved_share,
        }
    }
}
