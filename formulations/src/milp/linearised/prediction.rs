//! The linear prediction of one robot's positions around its last trajectory
//! (`docs/formulation.md`, section 6): heading exact; position first order in the heading,
//! with the product of the chosen mode's speed and the heading's deviation exact (through
//! product columns u_{t,k} = delta_{t,k} dtheta_t).

use crate::model::Point;
use crate::problem::Problem;

/// Linear prediction of one robot, dense over its own N*m mode columns (index t m + k)
/// followed by its N*m product columns (index N m + t m + k).
pub(crate) struct Prediction {
    /// Per step t = 1..N: (constant, coefficients) of x and y.
    pub x: Vec<(f64, Vec<f64>)>,
    pub y: Vec<(f64, Vec<f64>)>,
    /// Per step t = 0..N-1: the heading's deviation from the last trajectory when step t
    /// moves the robot, (constant, coefficients on the mode columns).
    pub dtheta: Vec<(f64, Vec<f64>)>,
    /// Per step t = 0..N-1: the bound on |dtheta_t| (rad); the product columns of step t are
    /// needed where it is positive.
    pub dtheta_max: Vec<f64>,
    /// Per step t = 0..N-1 and mode k: whether v_k differs from the last trajectory's speed
    /// (the product column u_{t,k} has a coefficient).
    pub product: Vec<bool>,
    /// Nominal (exact) positions after each step.
    pub nominal: Vec<Point>,
    /// Bound on |linearised - exact| for any mode choice, per step (m).
    pub slack: Vec<f64>,
    /// Bound on |p_t - p_k| in the linearised model, per step (m).
    pub reach: Vec<f64>,
}

pub(crate) fn predict(
    problem: &Problem<'_>,
    i: usize,
    nominal: &[usize],
    horizon: usize,
    exact_products: bool,
) -> Prediction {
    let scene = problem.scene;
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    let m = speeds.len();
    let dt = scene.sample_time_s;
    let w_min = speeds
        .iter()
        .map(|u| u.omega_radps)
        .fold(f64::INFINITY, f64::min);
    let w_max = speeds
        .iter()
        .map(|u| u.omega_radps)
        .fold(f64::NEG_INFINITY, f64::max);
    let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
    let pose = problem.poses[i];
    let width = horizon * m;

    let mut th_bar = pose.theta_rad;
    // theta_t - theta_bar_t = dth_c + dth . delta
    let mut dth_c = 0.0;
    let mut dth = vec![0.0; width];
    let (mut xc, mut yc) = (pose.x_m, pose.y_m);
    let (mut xa, mut ya) = (vec![0.0; 2 * width], vec![0.0; 2 * width]);
    let mut nominal_p = Point::new(pose.x_m, pose.y_m);
    let mut out = Prediction {
        x: Vec::with_capacity(horizon),
        y: Vec::with_capacity(horizon),
        dtheta: Vec::with_capacity(horizon),
        dtheta_max: Vec::with_capacity(horizon),
        product: vec![false; width],
        nominal: Vec::with_capacity(horizon),
        slack: Vec::with_capacity(horizon),
        reach: Vec::with_capacity(horizon),
    };
    let mut slack = 0.0;
    for t in 0..horizon {
        let sb = nominal[t].min(m - 1);
        let v_bar = speeds[sb].v_mps;
        let (s, c) = th_bar.sin_cos();
        // position update, using dth at step t (before this step's heading change)
        for (k, u) in speeds.iter().enumerate() {
            xa[t * m + k] += dt * u.v_mps * c;
            ya[t * m + k] += dt * u.v_mps * s;
        }
        if v_bar != 0.0 {
            xc += -dt * v_bar * s * dth_c;
            yc += dt * v_bar * c * dth_c;
            for k in 0..width {
                if dth[k] != 0.0 {
                    xa[k] += -dt * v_bar * s * dth[k];
                    ya[k] += dt * v_bar * c * dth[k];
                }
            }
        }
        // |dth_t| <= t T (w_max - w_min); the product (v - v_bar) dth_t exactly, through
        // u_{t,k} = delta_{t,k} dth_t
        let dth_max = (t as f64) * dt * (w_max - w_min);
        if exact_products && dth_max > 0.0 {
            for (k, u) in speeds.iter().enumerate() {
                let dv = u.v_mps - v_bar;
                if dv != 0.0 {
                    xa[width + t * m + k] += -dt * dv * s;
                    ya[width + t * m + k] += dt * dv * c;
                    out.product[t * m + k] = true;
                }
            }
        }
        out.dtheta.push((dth_c, dth.clone()));
        out.dtheta_max.push(dth_max);
        // with the products what is left is second order in the heading, |v| dth^2 / 2 per
        // step; without them the allowance of the first-order expansion, |v_bar| dth
        slack += if exact_products {
            dt * v_max * dth_max * dth_max / 2.0
        } else {
            dt * v_bar.abs() * dth_max
        };
        nominal_p = Point::new(
            nominal_p.x_m + dt * v_bar * c,
            nominal_p.y_m + dt * v_bar * s,
        );
        // heading update
        for (k, u) in speeds.iter().enumerate() {
            dth[t * m + k] += dt * u.omega_radps;
        }
        dth_c -= dt * speeds[sb].omega_radps;
        th_bar += dt * speeds[sb].omega_radps;

        out.x.push((xc, xa.clone()));
        out.y.push((yc, ya.clone()));
        out.nominal.push(nominal_p);
        out.slack.push(slack);
        out.reach.push((t + 1) as f64 * dt * v_max + slack);
    }
    out
}
