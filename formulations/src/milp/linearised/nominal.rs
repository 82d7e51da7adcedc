//! The linearisation point of a robot whose last trajectory does not move.

use crate::modes::STOP;
use crate::problem::Problem;

/// The linearisation point for a robot with no moving last trajectory (`docs/formulation.md`, section 6):
/// spin on the spot towards the bearing of the way to its reference (round the obstacles)
/// for as many steps as that turn takes, then the most forward mode.
pub(crate) fn turn_then_drive(
    problem: &Problem<'_>,
    i: usize,
    horizon: usize,
    margin_m: f64,
    n_pol: usize,
) -> Vec<usize> {
    let scene = problem.scene;
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    let pose = problem.poses[i];
    let bearing = crate::way_around::bearing_around(
        &pose.point(),
        &problem.references[i],
        &scene.obstructions(),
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
