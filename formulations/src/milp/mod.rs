//! The linearised switching-MPC MILP (`docs/formulation.md`, section 6): one-hot mode
//! binaries, heading exact, position linearised around the last trajectory, polygonal 2-norm
//! cost epigraph, big-M facet binaries for proximal obstacles and robot pairs, arena bounds,
//! reach-based pruning. The settings of both MILP formulations are in [`settings`].
//!
//! [`build`] is a pure function from a [`Problem`] and the nominal (last) trajectory to a
//! [`MilpModel`]; solving is [`crate::solve`], the closed loop is [`crate::mpc`].

pub mod settings;

use crate::error::{Error, Result};
use crate::geometry::facet_normals;
use crate::lp::{LinearModel, RowKind};
use crate::model::Point;
use crate::problem::Problem;
pub use crate::way_around::{
    bearing_around_obstacles, heading_cost_to_go_weight, way_around, way_around_obstacles, CostToGo,
};
use serde::{Deserialize, Serialize};
pub use settings::{Dynamics, FacetStrategy, MilpSettings, PairRows, MAX_HORIZON};

/// The other party of a collision constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Agent {
    /// Obstacle j.
    Obstacle(usize),
    /// Robot j.
    Robot(usize),
}

/// A facet found satisfied by every reachable position: its (robot, agent, step) needs no row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrunedFacet {
    /// Robot i.
    pub robot: usize,
    /// The obstacle or robot j.
    pub agent: Agent,
    /// Step t (1..=N).
    pub step: usize,
    /// Facet nu (0-based).
    pub facet: usize,
    /// The radius that facet is guaranteed to clear (m).
    pub radius_m: f64,
}

/// A predicted coordinate: constant + sum coef * mode column, linear in the mode binaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Affine {
    /// Constant part.
    pub constant: f64,
    /// (column, coefficient) pairs.
    pub terms: Vec<(usize, f64)>,
}

impl Affine {
    /// Value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(c, a)| a * x[c]).sum::<f64>()
    }
}

/// A built MILP with the maps needed to read a solution and to start the solver.
#[derive(Debug, Clone, PartialEq)]
pub struct MilpModel {
    /// The model.
    pub lp: LinearModel,
    /// Number of robots n.
    pub robots: usize,
    /// Horizon N.
    pub horizon: usize,
    /// Number of modes m.
    pub modes: usize,
    /// Linearised predicted positions `[x, y]` of robot i after step t + 1, `positions[i][t]`.
    pub positions: Vec<Vec<[Affine; 2]>>,
    /// Facets pruned as always satisfied.
    pub pruned: Vec<PrunedFacet>,
    /// A value for every column from the nominal trajectory (the MIP start).
    pub start: Vec<f64>,
    /// The margin in force (m).
    pub margin_m: f64,
    /// The move block of every step.
    pub block_of_step: Vec<usize>,
}

impl MilpModel {
    /// Number of move blocks per robot.
    pub fn blocks(&self) -> usize {
        self.block_of_step.last().map_or(0, |b| b + 1)
    }
    /// Number of mode binaries (robots x blocks x modes).
    pub fn mode_binaries(&self) -> usize {
        self.robots * self.blocks() * self.modes
    }
    /// Column of the binary delta_{i,t,sigma} (shared by the steps of a move block).
    pub fn mode_column(&self, robot: usize, step: usize, mode: usize) -> usize {
        (robot * self.blocks() + self.block_of_step[step]) * self.modes + mode
    }
    /// Reads the mode sequences from a solution: the largest binary per robot and step.
    pub fn sequences(&self, x: &[f64]) -> Vec<Vec<usize>> {
        (0..self.robots)
            .map(|i| {
                (0..self.horizon)
                    .map(|t| {
                        (0..self.modes)
                            .max_by(|&a, &b| {
                                x[self.mode_column(i, t, a)]
                                    .total_cmp(&x[self.mode_column(i, t, b)])
                            })
                            .unwrap_or(crate::modes::STOP)
                    })
                    .collect()
            })
            .collect()
    }
    /// The column values of a mode assignment (binaries only; other columns 0).
    pub fn assignment(&self, sequences: &[Vec<usize>]) -> Vec<f64> {
        let mut x = vec![0.0; self.lp.columns.len()];
        for (i, seq) in sequences.iter().enumerate() {
            for (t, &s) in seq.iter().enumerate() {
                x[self.mode_column(i, t, s)] = 1.0;
            }
        }
        x
    }
}

/// Linear prediction of one robot, dense over its own N*m mode columns.
struct Prediction {
    /// Per step t = 1..N: (constant, coefficients) of x and y.
    x: Vec<(f64, Vec<f64>)>,
    y: Vec<(f64, Vec<f64>)>,
    /// Nominal (exact) positions after each step.
    nominal: Vec<Point>,
    /// Bound on |linearised - exact| for any mode choice, per step (m).
    slack: Vec<f64>,
    /// Bound on |p_t - p_k| in the linearised model, per step (m).
    reach: Vec<f64>,
}

fn predict(problem: &Problem<'_>, i: usize, nominal: &[usize], horizon: usize) -> Prediction {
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
    let (mut xa, mut ya) = (vec![0.0; width], vec![0.0; width]);
    let mut nominal_p = Point::new(pose.x_m, pose.y_m);
    let mut out = Prediction {
        x: Vec::with_capacity(horizon),
        y: Vec::with_capacity(horizon),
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
        // |dth_t| <= t T (w_max - w_min)
        slack += dt * v_bar.abs() * (t as f64) * dt * (w_max - w_min);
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

struct Builder {
    lp: LinearModel,
    start: Vec<f64>,
    pruned: Vec<PrunedFacet>,
    normals: Vec<[f64; 2]>,
    strategy: FacetStrategy,
    /// Modes m.
    modes: usize,
    /// Move block of every step.
    block_of_step: Vec<usize>,
    /// Mode columns per robot (blocks x modes).
    robot_columns: usize,
}

/// One separation requirement h . d >= R for at least one facet, d = p_i,t - q.
struct Separation {
    robot: usize,
    agent: Agent,
    step: usize,
    /// d's constant part and (column, coef) terms, per axis.
    cx: f64,
    cy: f64,
    terms_x: Vec<(usize, f64)>,
    terms_y: Vec<(usize, f64)>,
    now: [f64; 2],
    nominal: [f64; 2],
    reach: f64,
    slack: f64,
    radius: f64,
    kind: RowKind,
}

impl Builder {
    /// Maps a robot's dense step-by-mode coefficients onto its mode columns (summing the
    /// steps of a move block), appending (column, sign * coef) in column order.
    fn global(&self, robot: usize, dense: &[f64], sign: f64, out: &mut Vec<(usize, f64)>) {
        let base = robot * self.robot_columns;
        let mut acc = vec![0.0; self.robot_columns];
        for (k, a) in dense.iter().enumerate() {
            if *a != 0.0 {
                acc[self.block_of_step[k / self.modes] * self.modes + k % self.modes] += a;
            }
        }
        out.extend(
            acc.iter()
                .enumerate()
                .filter(|(_, a)| **a != 0.0)
                .map(|(k, a)| (base + k, sign * a)),
        );
    }

    fn merged(x: &[(usize, f64)], y: &[(usize, f64)], hx: f64, hy: f64) -> Vec<(usize, f64)> {
        // both lists hold the same columns in the same order (built from the same dense vectors)
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(x.len().max(y.len()));
        let (mut a, mut b) = (0, 0);
        while a < x.len() || b < y.len() {
            match (x.get(a), y.get(b)) {
                (Some(&(ca, va)), Some(&(cb, vb))) if ca == cb => {
                    out.push((ca, hx * va + hy * vb));
                    a += 1;
                    b += 1;
                }
                (Some(&(ca, va)), Some(&(cb, _))) if ca < cb => {
                    out.push((ca, hx * va));
                    a += 1;
                }
                (Some(_), Some(&(cb, vb))) => {
                    out.push((cb, hy * vb));
                    b += 1;
                }
                (Some(&(ca, va)), None) => {
                    out.push((ca, hx * va));
                    a += 1;
                }
                (None, Some(&(cb, vb))) => {
                    out.push((cb, hy * vb));
                    b += 1;
                }
                (None, None) => break,
            }
        }
        out
    }

    fn separation(&mut self, s: Separation) {
        let dot = |h: &[f64; 2], d: &[f64; 2]| h[0] * d[0] + h[1] * d[1];
        let best_now = self
            .normals
            .iter()
            .map(|h| dot(h, &s.now))
            .fold(f64::NEG_INFINITY, f64::max);
        // Floor the radius at what the all-stop plan is guaranteed to keep, so that stopping
        // stays feasible (Remark 3.1) even for a robot already inside the margin.
        let r_eff = s.radius.min(best_now - s.slack);
        if let Some(facet) = self
            .normals
            .iter()
            .position(|h| dot(h, &s.now) - s.reach >= r_eff)
        {
            self.pruned.push(PrunedFacet {
                robot: s.robot,
                agent: s.agent,
                step: s.step,
                facet,
                radius_m: r_eff,
            });
            return;
        }
        let candidates: Vec<usize> = (0..self.normals.len())
            .filter(|&k| dot(&self.normals[k], &s.now) + s.reach >= r_eff)
            .collect();
        let by_nominal = candidates.iter().copied().max_by(|&a, &b| {
            dot(&self.normals[a], &s.nominal).total_cmp(&dot(&self.normals[b], &s.nominal))
        });
        let Some(chosen) = by_nominal else {
            return; // unreachable: the best facet at `now` is always a candidate
        };
        let single = self.strategy == FacetStrategy::Fixed || candidates.len() == 1;
        let facets = if single { vec![chosen] } else { candidates };
        let mut binaries = Vec::new();
        for &k in &facets {
            let h = self.normals[k];
            let terms = Self::merged(&s.terms_x, &s.terms_y, h[0], h[1]);
            let constant = h[0] * s.cx + h[1] * s.cy;
            if single {
                self.lp
                    .add_row(s.kind, terms, r_eff - constant, f64::INFINITY);
            } else {
                let big_m = r_eff - (dot(&h, &s.now) - s.reach);
                let z = self.lp.add_binary();
                self.start.push(if k == chosen { 1.0 } else { 0.0 });
                binaries.push((z, 1.0));
                let mut terms = terms;
                terms.push((z, -big_m));
                self.lp
                    .add_row(s.kind, terms, r_eff - big_m - constant, f64::INFINITY);
            }
        }
        if !single {
            self.lp
                .add_row(RowKind::Disjunction, binaries, 1.0, f64::INFINITY);
        }
    }
}

/// The cost directions that can be the active (largest) one for some reachable position.
///
/// The error p_t - p_ref lies within `reach` of p_k - p_ref, so its angle lies within
/// asin(reach / |p_k - p_ref|) of that vector's angle; the largest h_q . e is reached at the
/// direction nearest to e's angle, at most pi / n_cost away. Keeping the directions within
/// the sum of the two angles keeps the epigraph exact.
pub fn cone_directions<'d>(
    dirs: &'d [[f64; 2]],
    now: &Point,
    reference: &Point,
    reach: f64,
) -> impl Iterator<Item = &'d [f64; 2]> + 'd {
    let (ex, ey) = (now.x_m - reference.x_m, now.y_m - reference.y_m);
    let d = ex.hypot(ey);
    let half = if d > reach {
        (reach / d).asin() + std::f64::consts::PI / dirs.len() as f64 + 1e-9
    } else {
        std::f64::consts::PI + 1.0
    };
    let phi = ey.atan2(ex);
    dirs.iter().filter(move |h| {
        let a = h[1].atan2(h[0]);
        crate::model::wrap_angle(a - phi).abs() <= half
    })
}

/// Builds the MILP for one sample. Index loops mirror the paper's i, j, t, sigma. `nominal[i]` is robot i's last trajectory (N modes): the
/// linearisation point and the MIP start.
pub fn build(
    problem: &Problem<'_>,
    nominal: &[Vec<usize>],
    settings: &MilpSettings,
) -> Result<MilpModel> {
    build_until(problem, nominal, settings, None)?
        .ok_or_else(|| Error::Solver("a build without a deadline ran out of time".into()))
}

/// [`build`] that gives up once `stop_at` has passed (checked between the robots of the
/// collision rows): `Ok(None)` then, and the caller falls back.
#[allow(clippy::needless_range_loop)]
pub fn build_until(
    problem: &Problem<'_>,
    nominal: &[Vec<usize>],
    settings: &MilpSettings,
    stop_at: Option<&crate::deadline::Deadline>,
) -> Result<Option<MilpModel>> {
    settings.validate()?;
    problem.validate()?;
    let scene = problem.scene;
    let n = problem.robots();
    let horizon = settings.horizon;
    let m = scene.modes.len();
    if nominal.len() != n
        || nominal
            .iter()
            .any(|s| s.len() != horizon || s.iter().any(|&k| k >= m))
    {
        return Err(Error::invalid(
            "last_trajectory",
            format!("needs {n} sequences of {horizon} mode indices below {m}"),
        ));
    }
    let r = scene.robot.radius_m;
    let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
    let margin = settings.margin_for(scene.sample_time_s, v_max);
    let dt = scene.sample_time_s;
    settings.validate_for(scene)?;

    // with move blocking the nominal keeps the mode of each block's first step, so that the
    // linearisation point is itself a sequence of the model
    let block_of_step = settings.block_of_step();
    let blocks = block_of_step.last().map_or(0, |b| b + 1);
    let first_step: Vec<usize> = (0..blocks)
        .map(|bl| block_of_step.iter().position(|&x| x == bl).unwrap_or(0))
        .collect();
    let nominal: Vec<Vec<usize>> = nominal
        .iter()
        .map(|seq| {
            (0..horizon)
                .map(|t| seq[first_step[block_of_step[t]]])
                .collect()
        })
        .collect();
    let preds: Vec<Prediction> = (0..n)
        .map(|i| predict(problem, i, &nominal[i], horizon))
        .collect();
    let width = horizon * m;
    let mut b = Builder {
        lp: LinearModel::default(),
        start: Vec::new(),
        pruned: Vec::new(),
        normals: facet_normals(settings.n_pol),
        strategy: settings.facets,
        modes: m,
        block_of_step: block_of_step.clone(),
        robot_columns: blocks * m,
    };
    // mode binaries, laid out robot-major then block then mode
    for i in 0..n {
        for &t in &first_step {
            for s in 0..m {
                b.lp.add_binary();
                b.start.push(if nominal[i][t] == s { 1.0 } else { 0.0 });
            }
        }
    }
    for i in 0..n {
        for bl in 0..blocks {
            let terms = (0..m).map(|s| ((i * blocks + bl) * m + s, 1.0)).collect();
            b.lp.add_row(RowKind::ModeChoice, terms, 1.0, 1.0);
        }
    }
    // terminal cost-to-go weights, from the nominal end point's distance to the reference
    let w_abs_max = scene.modes.max_turn_radps(scene.robot.inter_wheel_m);
    let scale = settings.distance_scale();
    let end_distance: Vec<f64> = (0..n)
        .map(|i| preds[i].nominal[horizon - 1].distance(&problem.references[i]))
        .collect();
    let terminal_distance_weight: Vec<f64> = end_distance
        .iter()
        .map(|d| {
            if v_max > 0.0 {
                scale * d / (v_max * dt)
            } else {
                0.0
            }
        })
        .collect();
    // cost epigraph
    let cost_dirs = facet_normals(settings.n_cost);
    for i in 0..n {
        let rf = problem.references[i];
        for t in 0..horizon {
            // bounded above (by the farthest reachable distance, with slack) so that the LP
            // relaxation's feasible set is bounded: HiGHS computes its analytic centre at
            // the root without a time limit, and an unbounded set makes that run long
            let e_max = problem.poses[i].point().distance(&rf) + preds[i].reach[t] + 0.01;
            let weight = if t + 1 == horizon {
                1.0 + terminal_distance_weight[i]
            } else {
                1.0
            };
            let e = b.lp.add_column(0.0, e_max, false, weight);
            let p = &preds[i].nominal[t];
            let start_e = cost_dirs
                .iter()
                .map(|h| h[0] * (p.x_m - rf.x_m) + h[1] * (p.y_m - rf.y_m))
                .fold(0.0, f64::max);
            b.start.push(start_e);
            let (xc, xa) = &preds[i].x[t];
            let (yc, ya) = &preds[i].y[t];
            for h in cone_directions(
                &cost_dirs,
                &problem.poses[i].point(),
                &rf,
                preds[i].reach[t],
            ) {
                // e - h . a >= h . (c - ref)
                let mut terms = vec![(e, 1.0)];
                let dense: Vec<f64> = (0..width).map(|k| h[0] * xa[k] + h[1] * ya[k]).collect();
                b.global(i, &dense, -1.0, &mut terms);
                b.lp.add_row(
                    RowKind::CostEpigraph,
                    terms,
                    h[0] * (xc - rf.x_m) + h[1] * (yc - rf.y_m),
                    f64::INFINITY,
                );
            }
        }
    }
    // terminal heading cost-to-go: h_i >= |theta_N - bearing|, bearing taken at the nominal
    // end point and unwrapped next to the nominal heading (linear: heading is exact)
    let heading_scale = settings.terminal_heading_scale;
    if heading_scale > 0.0 && w_abs_max > 0.0 {
        let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
        for i in 0..n {
            let rf = problem.references[i];
            let end = preds[i].nominal[horizon - 1];
            let w_heading =
                heading_cost_to_go_weight(heading_scale, end_distance[i], w_abs_max, dt);
            if w_heading == 0.0 {
                continue;
            }
            let th0 = problem.poses[i].theta_rad;
            let th_bar_end = th0
                + nominal[i]
                    .iter()
                    .map(|&s| dt * speeds[s].omega_radps)
                    .sum::<f64>();
            let raw =
                bearing_around_obstacles(&end, &rf, &scene.obstacles, r + margin, settings.n_pol);
            let bearing = th_bar_end + crate::model::wrap_angle(raw - th_bar_end);
            let turn_max = horizon as f64 * dt * w_abs_max;
            let h_max = (th0 - bearing).abs() + turn_max + 0.1;
            let hcol = b.lp.add_column(0.0, h_max, false, w_heading);
            b.start.push((th_bar_end - bearing).abs());
            let dense: Vec<f64> = (0..width).map(|k| dt * speeds[k % m].omega_radps).collect();
            let mut turn = Vec::new();
            b.global(i, &dense, 1.0, &mut turn);
            // h - (th0 + turn - bearing) >= 0 and h + (th0 + turn - bearing) >= 0
            let mut minus = vec![(hcol, 1.0)];
            minus.extend(turn.iter().map(|&(c, a)| (c, -a)));
            b.lp.add_row(RowKind::CostEpigraph, minus, th0 - bearing, f64::INFINITY);
            let mut plus = vec![(hcol, 1.0)];
            plus.extend(turn.iter().copied());
            b.lp.add_row(RowKind::CostEpigraph, plus, bearing - th0, f64::INFINITY);
        }
    }
    // arena walls, shrunk by the radius
    let arena = scene.arena;
    let tol = crate::check::CHECK_TOLERANCE_M;
    for i in 0..n {
        let pose = problem.poses[i];
        for t in 0..horizon {
            let reach = preds[i].reach[t];
            let slack = preds[i].slack[t];
            for (axis, now, lo, hi) in [
                // the exact check keeps CHECK_TOLERANCE_M from the walls
                (
                    0,
                    pose.x_m,
                    arena.x_min_m + r + tol,
                    arena.x_max_m - r - tol,
                ),
                (
                    1,
                    pose.y_m,
                    arena.y_min_m + r + tol,
                    arena.y_max_m - r - tol,
                ),
            ] {
                let (c, a) = if axis == 0 {
                    &preds[i].x[t]
                } else {
                    &preds[i].y[t]
                };
                let mut terms = Vec::new();
                b.global(i, a, 1.0, &mut terms);
                let need_lo = now - reach < lo;
                let need_hi = now + reach > hi;
                if need_lo || need_hi {
                    let lower = if need_lo {
                        lo.min(now - slack) - c
                    } else {
                        f64::NEG_INFINITY
                    };
                    let upper = if need_hi {
                        hi.max(now + slack) - c
                    } else {
                        f64::INFINITY
                    };
                    b.lp.add_row(RowKind::Arena, terms, lower, upper);
                }
            }
        }
    }
    // obstacles (15) and robot pairs
    for i in 0..n {
        if stop_at.is_some_and(crate::deadline::Deadline::passed) {
            return Ok(None);
        }
        let pi = problem.poses[i].point();
        for (j, o) in scene.obstacles.iter().enumerate() {
            if pi.distance(&o.centre()) >= settings.proximity_radius_m {
                continue;
            }
            for t in 0..horizon {
                let mut tx = Vec::new();
                let mut ty = Vec::new();
                b.global(i, &preds[i].x[t].1, 1.0, &mut tx);
                b.global(i, &preds[i].y[t].1, 1.0, &mut ty);
                let nom = preds[i].nominal[t];
                b.separation(Separation {
                    robot: i,
                    agent: Agent::Obstacle(j),
                    step: t + 1,
                    cx: preds[i].x[t].0 - o.x_m,
                    cy: preds[i].y[t].0 - o.y_m,
                    terms_x: tx,
                    terms_y: ty,
                    now: [pi.x_m - o.x_m, pi.y_m - o.y_m],
                    nominal: [nom.x_m - o.x_m, nom.y_m - o.y_m],
                    reach: preds[i].reach[t],
                    slack: preds[i].slack[t],
                    radius: r + o.radius_m + margin,
                    kind: RowKind::Obstacle,
                });
            }
        }
        for j in (i + 1)..n {
            let pj = problem.poses[j].point();
            if pi.distance(&pj) >= settings.proximity_radius_m {
                continue;
            }
            for t in 0..horizon {
                let mut tx = Vec::new();
                let mut ty = Vec::new();
                b.global(i, &preds[i].x[t].1, 1.0, &mut tx);
                b.global(j, &preds[j].x[t].1, -1.0, &mut tx);
                b.global(i, &preds[i].y[t].1, 1.0, &mut ty);
                b.global(j, &preds[j].y[t].1, -1.0, &mut ty);
                let (ni, nj) = (preds[i].nominal[t], preds[j].nominal[t]);
                b.separation(Separation {
                    robot: i,
                    agent: Agent::Robot(j),
                    step: t + 1,
                    cx: preds[i].x[t].0 - preds[j].x[t].0,
                    cy: preds[i].y[t].0 - preds[j].y[t].0,
                    terms_x: tx,
                    terms_y: ty,
                    now: [pi.x_m - pj.x_m, pi.y_m - pj.y_m],
                    nominal: [ni.x_m - nj.x_m, ni.y_m - nj.y_m],
                    reach: preds[i].reach[t] + preds[j].reach[t],
                    slack: preds[i].slack[t] + preds[j].slack[t],
                    radius: 2.0 * r + margin,
                    kind: RowKind::RobotPair,
                });
            }
        }
    }
    let positions = preds
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (0..horizon)
                .map(|t| {
                    let mut tx = Vec::new();
                    let mut ty = Vec::new();
                    b.global(i, &p.x[t].1, 1.0, &mut tx);
                    b.global(i, &p.y[t].1, 1.0, &mut ty);
                    [
                        Affine {
                            constant: p.x[t].0,
                            terms: tx,
                        },
                        Affine {
                            constant: p.y[t].0,
                            terms: ty,
                        },
                    ]
                })
                .collect()
        })
        .collect();
    Ok(Some(MilpModel {
        lp: b.lp,
        robots: n,
        horizon,
        modes: m,
        positions,
        pruned: b.pruned,
        start: b.start,
        margin_m: margin,
        block_of_step,
    }))
}
