//! The `cbf` peer: the Robotarium's go-to-point controller with its unicycle barrier
//! certificate (robot pairs, circular obstacles, polygons, moving agents at their velocity, the
//! arena's walls) as one QP per sample,
//! solved with Clarabel (docs/peers.md, section 2).

use super::unicycle::{direct_plan, Projection, Vec2};
use crate::error::Result;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use serde::{Deserialize, Serialize};
use smpc_formulations::check_positive;
use smpc_formulations::Controller;
use smpc_formulations::Point;
use smpc_formulations::{ModelSize, Plan, SolveReport, SolveStatus};
use smpc_formulations::{Problem, Scene};
use std::time::Instant;

/// Settings of the `cbf` peer; defaults are the Robotarium's (simulator 2.1.0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CbfSettings {
    /// Distance the certificate keeps between robot centres (m), raised to the robots'
    /// diameter when that is larger. Robotarium default 0.12.
    pub safety_radius_m: f64,
    /// Barrier gain gamma (of h^3, h in m^2). Robotarium default 150.
    pub barrier_gain: f64,
    /// The walls' share of the barrier gain. Robotarium default 0.4.
    pub wall_gain_share: f64,
    /// How far ahead of the centre the controlled point is (m). Robotarium default 0.03.
    pub projection_distance_m: f64,
    /// Bound on each point's speed in the QP (an octagon, m/s). Robotarium default 0.2.
    pub magnitude_limit_mps: f64,
    /// Gain of the go-to-point controller (1/s). Robotarium default 0.8.
    pub position_gain_per_s: f64,
    /// Speed cap of the go-to-point controller (m/s). Robotarium default 0.15.
    pub nominal_speed_mps: f64,
}

impl Default for CbfSettings {
    fn default() -> Self {
        Self {
            safety_radius_m: 0.12,
            barrier_gain: 150.0,
            wall_gain_share: 0.4,
            projection_distance_m: 0.03,
            magnitude_limit_mps: 0.2,
            position_gain_per_s: 0.8,
            nominal_speed_mps: 0.15,
        }
    }
}

impl CbfSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("cbf.safety_radius_m", self.safety_radius_m),
            ("cbf.barrier_gain", self.barrier_gain),
            ("cbf.wall_gain_share", self.wall_gain_share),
            ("cbf.projection_distance_m", self.projection_distance_m),
            ("cbf.magnitude_limit_mps", self.magnitude_limit_mps),
            ("cbf.position_gain_per_s", self.position_gain_per_s),
            ("cbf.nominal_speed_mps", self.nominal_speed_mps),
        ] {
            check_positive(field, v)?;
        }
        Ok(())
    }
}

/// The barrier certificate's QP of one sample: min sum |u_i - u_nom_i|^2 over the points'
/// velocities u (2 columns per robot) subject to `a u <= b`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BarrierQp {
    /// Nominal velocity of every point.
    pub nominal: Vec<Vec2>,
    /// Row of every coefficient.
    pub rows: Vec<usize>,
    /// Column of every coefficient.
    pub columns: Vec<usize>,
    /// The coefficients.
    pub values: Vec<f64>,
    /// Right-hand side of every row.
    pub bounds: Vec<f64>,
}

impl BarrierQp {
    fn push(&mut self, terms: &[(usize, Vec2)], bound: f64) {
        let row = self.bounds.len();
        for &(robot, a) in terms {
            for (k, v) in [a.x, a.y].into_iter().enumerate() {
                self.rows.push(row);
                self.columns.push(2 * robot + k);
                self.values.push(v);
            }
        }
        self.bounds.push(bound);
    }
}

/// The `cbf` peer.
#[derive(Debug, Clone)]
pub struct CbfController {
    settings: CbfSettings,
}

impl CbfController {
    /// A `cbf` peer with validated settings.
    pub fn new(settings: CbfSettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self { settings })
    }

    fn projection(&self) -> Projection {
        Projection {
            distance_m: self.settings.projection_distance_m,
        }
    }

    /// The go-to-point velocity of a point toward its reference.
    fn nominal(&self, point: &Vec2, reference: &Point) -> Vec2 {
        let s = &self.settings;
        let v = (Vec2::new(reference.x_m, reference.y_m) - point) * s.position_gain_per_s;
        let norm = v.norm();
        if norm > s.nominal_speed_mps {
            v * (s.nominal_speed_mps / norm)
        } else {
            v
        }
    }

    /// The QP of one sample (a pure function of the scene, the poses and the references).
    pub fn barrier_qp(&self, problem: &Problem<'_>) -> BarrierQp {
        let (scene, poses, references) = (problem.scene, problem.poses, problem.references);
        let s = &self.settings;
        let d = s.projection_distance_m;
        let projection = self.projection();
        let points: Vec<Vec2> = poses.iter().map(|p| projection.point(p)).collect();
        let safety = s.safety_radius_m.max(2.0 * scene.robot.radius_m);
        let kept = safety + 2.0 * d;
        let mut qp = BarrierQp {
            nominal: points
                .iter()
                .zip(references)
                .map(|(p, r)| self.nominal(p, r))
                .collect(),
            ..BarrierQp::default()
        };
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                let diff = points[i] - points[j];
                let h = diff.norm_squared() - kept * kept;
                qp.push(
                    &[(i, -2.0 * diff), (j, 2.0 * diff)],
                    s.barrier_gain * h.powi(3),
                );
            }
        }
        for (i, p) in points.iter().enumerate() {
            for o in &scene.obstacles {
                let diff = p - Vec2::new(o.x_m, o.y_m);
                let r = o.radius_m + 0.5 * kept;
                let h = diff.norm_squared() - r * r;
                qp.push(&[(i, -2.0 * diff)], s.barrier_gain * h.powi(3));
            }
            polygon_barriers(&mut qp, scene, p, i, 0.5 * kept, s.barrier_gain);
            // a moving agent keeps its velocity: h' = 2 (p - q) . (u - v) >= -gamma h^3
            for a in problem.agents {
                let diff = p - Vec2::new(a.x_m, a.y_m);
                let r = a.radius_m + 0.5 * kept;
                let h = diff.norm_squared() - r * r;
                let v = Vec2::new(a.vx_mps, a.vy_mps);
                qp.push(
                    &[(i, -2.0 * diff)],
                    s.barrier_gain * h.powi(3) - 2.0 * diff.dot(&v),
                );
            }
            let a = &scene.arena;
            let g = s.wall_gain_share * s.barrier_gain;
            let half = 0.5 * kept;
            for (normal, room) in [
                (Vec2::new(0.0, 1.0), a.y_max_m - half - p.y),
                (Vec2::new(0.0, -1.0), p.y - a.y_min_m - half),
                (Vec2::new(1.0, 0.0), a.x_max_m - half - p.x),
                (Vec2::new(-1.0, 0.0), p.x - a.x_min_m - half),
            ] {
                qp.push(&[(i, normal)], g * room.powi(3));
            }
            let cap = s.magnitude_limit_mps * (std::f64::consts::PI / 8.0).cos();
            for k in 0..8 {
                let (sin, cos) = (k as f64 * std::f64::consts::FRAC_PI_4).sin_cos();
                qp.push(&[(i, Vec2::new(cos, sin))], cap);
            }
        }
        qp
    }
}

/// The barrier of every polygon for point `i` at `p`, as the circles' in m^2: h = d^2 -
/// `keep_m`^2 with d the distance to the polygon (at least 1 mm), gradient 2 d n along the
/// outward direction n from the polygon's nearest point (from its centre when inside).
fn polygon_barriers(qp: &mut BarrierQp, scene: &Scene, p: &Vec2, i: usize, keep_m: f64, gain: f64) {
    let at = Point::new(p.x, p.y);
    for g in &scene.polygons {
        let d = g.signed_distance(&at);
        let from = if d > 0.0 {
            g.nearest_point(&at)
        } else {
            g.centre()
        };
        let away = Vec2::new(p.x - from.x_m, p.y - from.y_m);
        if away.norm() < 1e-12 {
            continue;
        }
        let (n, d) = (away / away.norm(), d.max(1e-3));
        let h = d * d - keep_m * keep_m;
        qp.push(&[(i, -2.0 * d * n)], gain * h.powi(3));
    }
}

/// Solves `qp` with Clarabel: the points' velocities and the solver's word, or `None` for
/// the velocities when it found no solution.
pub fn solve_barrier_qp(
    qp: &BarrierQp,
) -> smpc_formulations::Result<(Option<Vec<Vec2>>, SolverStatus)> {
    use smpc_formulations::Error::Solver;
    let n = 2 * qp.nominal.len();
    let m = qp.bounds.len();
    let p = CscMatrix::new_from_triplets(n, n, (0..n).collect(), (0..n).collect(), vec![2.0; n]);
    let q: Vec<f64> = qp
        .nominal
        .iter()
        .flat_map(|u| [-2.0 * u.x, -2.0 * u.y])
        .collect();
    let a =
        CscMatrix::new_from_triplets(m, n, qp.rows.clone(), qp.columns.clone(), qp.values.clone());
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| Solver(format!("Clarabel settings: {e:?}")))?;
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &qp.bounds, &cones, settings)
        .map_err(|e| Solver(format!("Clarabel refused the QP: {e:?}")))?;
    solver.solve();
    let status = solver.solution.status;
    let x = &solver.solution.x;
    let solved = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    let u = solved.then(|| {
        (0..n / 2)
            .map(|i| Vec2::new(x[2 * i], x[2 * i + 1]))
            .collect()
    });
    Ok((u, status))
}

impl Controller for CbfController {
    fn name(&self) -> &str {
        "cbf"
    }

    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let qp = self.barrier_qp(problem);
        let built_s = t0.elapsed().as_secs_f64();
        let (velocities, status) = solve_barrier_qp(&qp)?;
        // a solution with a number that is not finite is none (Clarabel can report one)
        let velocities =
            velocities.filter(|v| v.iter().all(|u| u.x.is_finite() && u.y.is_finite()));
        let Some(velocities) = velocities else {
            let mut plan = Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64());
            plan.report.solver_status = Some(format!("{status:?}"));
            return Ok(plan);
        };
        let total_s = t0.elapsed().as_secs_f64();
        Ok(direct_plan(
            problem,
            &self.projection(),
            &velocities,
            |cost| SolveReport {
                solver_status: Some(format!("{status:?}")),
                build_time_s: built_s,
                solve_time_s: total_s - built_s,
                solves: 1,
                size: ModelSize {
                    continuous: 2 * velocities.len(),
                    rows: qp.bounds.len(),
                    ..ModelSize::default()
                },
                groups: 1,
                ..SolveReport::searched(SolveStatus::Optimal, total_s, cost)
            },
        ))
    }
}
