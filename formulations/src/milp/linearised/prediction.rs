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
    let limits = Limits::of(
        &speeds,
        scene.modes.max_speed_mps(scene.robot.inter_wheel_m),
    );
    let mut e = Expansion::at(problem.poses[i], horizon * speeds.len());
    let mut out = Prediction::with_capacity(horizon, horizon * speeds.len());
    for (t, &mode) in nominal.iter().enumerate().take(horizon) {
        let step = Step {
            t,
            dt: scene.sample_time_s,
            speeds: &speeds,
            nominal: mode.min(speeds.len() - 1),
        };
        e.advance_position(&step);
        let dth_max = t as f64 * step.dt * (limits.w_max - limits.w_min);
        if exact_products && dth_max > 0.0 {
            e.add_products(&step, &mut out.product);
        }
        out.dtheta.push((e.dth_c, e.dth.clone()));
        out.dtheta_max.push(dth_max);
        e.add_slack(&step, &limits, dth_max, exact_products);
        e.advance_heading(&step);
        out.x.push((e.xc, e.xa.clone()));
        out.y.push((e.yc, e.ya.clone()));
        out.nominal.push(e.nominal_p);
        out.slack.push(e.slack);
        out.reach
            .push((t + 1) as f64 * step.dt * limits.v_max + e.slack);
    }
    out
}

impl Prediction {
    fn with_capacity(horizon: usize, width: usize) -> Self {
        Self {
            x: Vec::with_capacity(horizon),
            y: Vec::with_capacity(horizon),
            dtheta: Vec::with_capacity(horizon),
            dtheta_max: Vec::with_capacity(horizon),
            product: vec![false; width],
            nominal: Vec::with_capacity(horizon),
            slack: Vec::with_capacity(horizon),
            reach: Vec::with_capacity(horizon),
        }
    }
}

/// The modes' extreme turn rates (rad/s) and top speed (m/s).
struct Limits {
    w_min: f64,
    w_max: f64,
    v_max: f64,
}

impl Limits {
    fn of(speeds: &[crate::model::Unicycle], v_max: f64) -> Self {
        let turns = || speeds.iter().map(|u| u.omega_radps);
        Self {
            w_min: turns().fold(f64::INFINITY, f64::min),
            w_max: turns().fold(f64::NEG_INFINITY, f64::max),
            v_max,
        }
    }
}

/// One step of the expansion: its index, the sample time, the modes and the last
/// trajectory's mode at that step.
struct Step<'a> {
    t: usize,
    dt: f64,
    speeds: &'a [crate::model::Unicycle],
    nominal: usize,
}

impl Step<'_> {
    fn m(&self) -> usize {
        self.speeds.len()
    }

    fn v_bar(&self) -> f64 {
        self.speeds[self.nominal].v_mps
    }
}

/// The expansion so far: the nominal heading, the heading's deviation theta_t - theta_bar_t
/// = dth_c + dth . delta, the positions' constants and coefficients (mode columns, then
/// product columns), the nominal position and the slack.
struct Expansion {
    th_bar: f64,
    dth_c: f64,
    dth: Vec<f64>,
    xc: f64,
    yc: f64,
    xa: Vec<f64>,
    ya: Vec<f64>,
    nominal_p: Point,
    slack: f64,
}

impl Expansion {
    fn at(pose: crate::model::Pose, width: usize) -> Self {
        Self {
            th_bar: pose.theta_rad,
            dth_c: 0.0,
            dth: vec![0.0; width],
            xc: pose.x_m,
            yc: pose.y_m,
            xa: vec![0.0; 2 * width],
            ya: vec![0.0; 2 * width],
            nominal_p: Point::new(pose.x_m, pose.y_m),
            slack: 0.0,
        }
    }

    /// The position update of step t, with the heading's deviation before its turn.
    fn advance_position(&mut self, step: &Step<'_>) {
        let (t, m, dt, v_bar) = (step.t, step.m(), step.dt, step.v_bar());
        let (s, c) = self.th_bar.sin_cos();
        for (k, u) in step.speeds.iter().enumerate() {
            self.xa[t * m + k] += dt * u.v_mps * c;
            self.ya[t * m + k] += dt * u.v_mps * s;
        }
        if v_bar != 0.0 {
            self.xc += -dt * v_bar * s * self.dth_c;
            self.yc += dt * v_bar * c * self.dth_c;
            for k in 0..self.dth.len() {
                if self.dth[k] != 0.0 {
                    self.xa[k] += -dt * v_bar * s * self.dth[k];
                    self.ya[k] += dt * v_bar * c * self.dth[k];
                }
            }
        }
        self.nominal_p = Point::new(
            self.nominal_p.x_m + dt * v_bar * c,
            self.nominal_p.y_m + dt * v_bar * s,
        );
    }

    /// The product (v - v_bar) dth_t exactly, through u_{t,k} = delta_{t,k} dth_t
    /// (|dth_t| <= t T (w_max - w_min)); marks the product columns used.
    fn add_products(&mut self, step: &Step<'_>, used: &mut [bool]) {
        let (t, m, dt, v_bar) = (step.t, step.m(), step.dt, step.v_bar());
        let width = self.dth.len();
        let (s, c) = self.th_bar.sin_cos();
        for (k, u) in step.speeds.iter().enumerate() {
            let dv = u.v_mps - v_bar;
            if dv != 0.0 {
                self.xa[width + t * m + k] += -dt * dv * s;
                self.ya[width + t * m + k] += dt * dv * c;
                used[t * m + k] = true;
            }
        }
    }

    /// With the products what is left is second order in the heading, |v| dth^2 / 2 per
    /// step; without them the allowance of the first-order expansion, |v_bar| dth.
    fn add_slack(&mut self, step: &Step<'_>, limits: &Limits, dth_max: f64, exact_products: bool) {
        self.slack += if exact_products {
            step.dt * limits.v_max * dth_max * dth_max / 2.0
        } else {
            step.dt * step.v_bar().abs() * dth_max
        };
    }

    /// The heading update of step t.
    fn advance_heading(&mut self, step: &Step<'_>) {
        let (t, m, dt) = (step.t, step.m(), step.dt);
        for (k, u) in step.speeds.iter().enumerate() {
            self.dth[t * m + k] += dt * u.omega_radps;
        }
        let w_bar = step.speeds[step.nominal].omega_radps;
        self.dth_c -= dt * w_bar;
        self.th_bar += dt * w_bar;
    }
}
