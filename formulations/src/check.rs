//! The exact check every plan passes before it is sent (`docs/formulation.md`, section 7):
//! the sequences rolled through the model (7) keep a tolerance on the true circles, polygons
//! and walls along the segments between steps, and clear of the moving agents' predictions.

use crate::model::{Point, Pose};
use crate::problem::{fleet_clearance, rollout_clearance, Clearance, Problem, Scene};

/// The exact check of a plan keeps this much clearance on the true circles (m): it covers the
/// difference between the straight segments checked and the plant's arcs.
pub const CHECK_TOLERANCE_M: f64 = 1e-3;

/// How much more than `touching_m` two robots' centres keep at every sample so that the
/// exact check's tolerance holds on the segments between samples too, each robot moving at
/// most `step_m` in a step (m): the strict inequality (14a) read for a MILP. Two ends at
/// least `touching_m` + this apart keep a straight relative motion of at most 2 `step_m`
/// [`CHECK_TOLERANCE_M`] clear of touching all the way.
pub fn strict_pair_clearance_m(touching_m: f64, step_m: f64) -> f64 {
    (touching_m + CHECK_TOLERANCE_M).hypot(step_m) - touching_m
}

/// Rolls every robot's sequence through the model (7).
pub fn rollout_fleet(scene: &Scene, poses: &[Pose], sequences: &[Vec<usize>]) -> Vec<Vec<Pose>> {
    poses
        .iter()
        .zip(sequences)
        .map(|(p, s)| {
            scene
                .modes
                .rollout(p, s, scene.robot.inter_wheel_m, scene.sample_time_s)
        })
        .collect()
}

/// Sum over robots and steps of the true 2-norm distance to the reference.
pub fn predicted_cost(rollouts: &[Vec<Pose>], references: &[Point]) -> f64 {
    rollouts
        .iter()
        .zip(references)
        .map(|(r, p)| r.iter().map(|q| q.point().distance(p)).sum::<f64>())
        .sum()
}

/// The fleet's clearances as it stands, the robot pairs' footprint discs included: what the
/// exact check must not make worse.
pub fn standing_clearance(problem: &Problem<'_>) -> Clearance {
    let positions: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let mut now = fleet_clearance(problem.scene, &positions);
    now.robot_m = now.robot_m.min(crate::problem::footprint_clearance(
        problem.scene,
        problem.poses,
    ));
    now
}

/// The exact check: the sequences rolled through (7) keep [`CHECK_TOLERANCE_M`] on the true
/// circles and walls along the segments between steps, and between the robot pairs'
/// footprint discs at every step (or get no closer than `now`).
pub fn passes_exact_check(
    problem: &Problem<'_>,
    sequences: &[Vec<usize>],
    now: &Clearance,
) -> bool {
    let rollouts = rollout_fleet(problem.scene, problem.poses, sequences);
    rollout_clearance(problem.scene, problem.poses, &rollouts).keeps(now, CHECK_TOLERANCE_M)
        && rollouts_keep_agents(problem, &rollouts)
}

/// Every robot's rollout keeps clear of the moving agents' predicted discs
/// ([`crate::agents::keeps_agents`] with [`CHECK_TOLERANCE_M`]).
pub fn rollouts_keep_agents(problem: &Problem<'_>, rollouts: &[Vec<Pose>]) -> bool {
    let scene = problem.scene;
    problem.agents.is_empty()
        || problem.poses.iter().zip(rollouts).all(|(start, poses)| {
            let positions: Vec<Point> = poses.iter().map(Pose::point).collect();
            crate::agents::keeps_agents(
                problem.agents,
                scene.robot.radius_m,
                scene.agent_growth_mps,
                scene.sample_time_s,
                &start.point(),
                &positions,
                CHECK_TOLERANCE_M,
            )
        })
}
