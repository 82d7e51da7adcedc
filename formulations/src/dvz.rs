//! The deformable-virtual-zone (DVZ) baseline of the paper's Section IV-A: cost (10) plus
//! V_dvz = sum_i 1/2 I_i^2 from beams with saturated range readings, exact nonlinear
//! prediction, no polytope constraints, solved by enumerating mode sequences under a motion
//! policy.
//!
//! Motion policy (Remark 3.1: "only one robot can change its mode at each time instant"):
//! at every sample each robot holds a mode over the whole horizon, and at most one robot
//! changes its mode from the one it applied at the previous sample. That leaves
//! 1 + n (m - 1) candidate plans (26 for 5 robots and 6 modes), each rolled through the exact
//! model (7) and scored; the best is applied.

use crate::controller::Controller;
use crate::deadline::Deadline;
use crate::error::{check_non_negative, check_positive, check_range, Result};
use crate::geometry::{Arena, Circle};
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::Problem;
use crate::report::{Plan, SolveReport, SolveStatus};
use crate::way_around::CostToGo;
use serde::{Deserialize, Serialize};
use std::time::Instant;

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
    /// Scale of the terminal heading cost-to-go, the same term as the MILP's, so that the
    /// two controllers differ only in how they avoid collisions.
    pub terminal_heading_scale: f64,
    /// Scale of the distance part of the same cost-to-go (the MILP's enumerated default).
    pub terminal_distance_scale: f64,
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
        }
    }
}

impl DvzSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check_range(
            "settings.horizon",
            self.horizon,
            1,
            crate::milp::settings::MAX_HORIZON,
        )?;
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
        )
    }
}

/// Intrusion of a reading: (r_vz - r_s + r) / (r_s - r), 0 at the zone's edge, growing
/// without bound as the reading reaches the body. Readings at or inside the body count as
/// `CONTACT_INTRUSION`.
pub fn beam_intrusion(reading_m: f64, radius_m: f64, zone_m: f64) -> f64 {
    let gap = reading_m - radius_m;
    if gap <= zone_m * 1e-3 {
        CONTACT_INTRUSION
    } else {
        ((zone_m - gap) / gap).clamp(0.0, CONTACT_INTRUSION)
    }
}

/// The intrusion value of one beam whose reading touches the body.
pub const CONTACT_INTRUSION: f64 = 1e3;

/// Distance from `p` along the unit direction `u` to the boundary of the circle (`c`, `rho`):
/// 0 when `p` is inside, `None` when the ray misses.
fn ray_circle(p: &Point, u: (f64, f64), c: &Point, rho: f64) -> Option<f64> {
    let (dx, dy) = (c.x_m - p.x_m, c.y_m - p.y_m);
    let c2 = dx * dx + dy * dy - rho * rho;
    if c2 <= 0.0 {
        return Some(0.0);
    }
    let b = u.0 * dx + u.1 * dy;
    if b <= 0.0 {
        return None;
    }
    let disc = b * b - c2;
    (disc >= 0.0).then(|| b - disc.sqrt())
}

fn ray_box(p: &Point, u: (f64, f64), a: &Arena) -> f64 {
    let mut s = f64::INFINITY;
    if u.0 > 0.0 {
        s = s.min((a.x_max_m - p.x_m) / u.0);
    } else if u.0 < 0.0 {
        s = s.min((a.x_min_m - p.x_m) / u.0);
    }
    if u.1 > 0.0 {
        s = s.min((a.y_max_m - p.y_m) / u.1);
    } else if u.1 < 0.0 {
        s = s.min((a.y_min_m - p.y_m) / u.1);
    }
    s.max(0.0)
}

/// I_i: the intrusion integral over `beams` (unit directions) of a robot at `p`, with the
/// obstacles, the walls and the other robots (`others`, circles of the robot radius) in view.
pub fn intrusion(
    p: &Point,
    radius_m: f64,
    zone_m: f64,
    beams: &[(f64, f64)],
    obstacles: &[Circle],
    arena: &Arena,
    others: &[Point],
) -> f64 {
    let saturation = radius_m + zone_m;
    // nothing within reach of the zone: no beam can read below saturation
    let near = |c: &Point, rho: f64| p.distance(c) - rho < saturation;
    let close_obstacles: Vec<&Circle> = obstacles
        .iter()
        .filter(|o| near(&o.centre(), o.radius_m))
        .collect();
    let close_robots: Vec<&Point> = others.iter().filter(|q| near(q, radius_m)).collect();
    let near_wall = arena.clearance(p, 0.0) < saturation;
    if close_obstacles.is_empty() && close_robots.is_empty() && !near_wall {
        return 0.0;
    }
    let d_alpha = std::f64::consts::TAU / beams.len() as f64;
    beams
        .iter()
        .map(|&u| {
            let mut r_s = saturation;
            for o in &close_obstacles {
                if let Some(s) = ray_circle(p, u, &o.centre(), o.radius_m) {
                    r_s = r_s.min(s);
                }
            }
            for q in &close_robots {
                if let Some(s) = ray_circle(p, u, q, radius_m) {
                    r_s = r_s.min(s);
                }
            }
            if near_wall {
                r_s = r_s.min(ray_box(p, u, arena));
            }
            beam_intrusion(r_s, radius_m, zone_m) * d_alpha
        })
        .sum()
}

/// The DVZ controller.
#[derive(Debug, Clone)]
pub struct DvzController {
    settings: DvzSettings,
    beams: Vec<(f64, f64)>,
    last_modes: Option<Vec<usize>>,
}

impl DvzController {
    /// A controller with validated settings.
    pub fn new(settings: DvzSettings) -> Result<Self> {
        settings.validate()?;
        let beams = (0..settings.n_beam)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / settings.n_beam as f64;
                (a.cos(), a.sin())
            })
            .collect();
        Ok(Self {
            settings,
            beams,
            last_modes: None,
        })
    }
}

impl Controller for DvzController {
    fn name(&self) -> &str {
        "dvz"
    }

    fn reset(&mut self) {
        self.last_modes = None;
    }

    fn warm_state(&self) -> Option<Vec<Vec<usize>>> {
        self.last_modes
            .as_ref()
            .map(|m| m.iter().map(|&s| vec![s]).collect())
    }

    fn set_warm_state(&mut self, state: Option<Vec<Vec<usize>>>) {
        self.last_modes = state.map(|s| {
            s.iter()
                .map(|seq| seq.first().copied().unwrap_or(STOP))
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

impl DvzController {
    /// Searches the candidates; past `stop_at` (checked between candidates) every robot
    /// stops instead, and the report says `fallback_stop`.
    #[allow(clippy::needless_range_loop)] // t indexes every robot's rollout at once
    fn plan_within(&mut self, problem: &Problem<'_>, stop_at: Option<&Deadline>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let out_of_time = || stop_at.is_some_and(Deadline::passed);
        let give_up = || Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64());
        let scene = problem.scene;
        let n = problem.robots();
        let horizon = self.settings.horizon;
        let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
        let m = speeds.len();
        let dt = scene.sample_time_s;
        let r = scene.robot.radius_m;
        let zone = self.settings.zone_radius_m;
        let w_max = scene.modes.max_turn_radps(scene.robot.inter_wheel_m);
        let base: Vec<usize> = match &self.last_modes {
            Some(l) if l.len() == n => l.clone(),
            _ => vec![STOP; n],
        };
        // every robot's exact rollout under every held mode: rollouts[i][s][t]
        let rollouts: Vec<Vec<Vec<Pose>>> = problem
            .poses
            .iter()
            .map(|p0| {
                (0..m)
                    .map(|s| {
                        scene
                            .modes
                            .rollout(p0, &vec![s; horizon], scene.robot.inter_wheel_m, dt)
                    })
                    .collect()
            })
            .collect();
        // the same cost-to-go as the MILP's, so that the two differ only in collision handling
        let ctg = CostToGo {
            distance_scale: self.settings.terminal_distance_scale,
            heading_scale: self.settings.terminal_heading_scale,
            inflate_m: r + zone * 0.5,
            n_pol: 64,
            v_max_mps: scene.modes.max_speed_mps(scene.robot.inter_wheel_m),
            w_max_radps: w_max,
            sample_time_s: dt,
        };
        let others_now: Vec<Vec<crate::geometry::Circle>> = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| {
                        crate::geometry::Circle::new(problem.poses[j].x_m, problem.poses[j].y_m, r)
                    })
                    .collect()
            })
            .collect();
        // the parts of the score that depend on one robot's mode alone
        let own: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let rf = problem.references[i];
                (0..m)
                    .map(|s| {
                        let roll = &rollouts[i][s];
                        let distance: f64 = roll.iter().map(|q| q.point().distance(&rf)).sum();
                        let end = roll[horizon - 1];
                        distance + ctg.eval(&scene.obstacles, &others_now[i], &end, &rf)
                    })
                    .collect()
            })
            .collect();
        let mut candidate = base.clone();
        let mut others: Vec<Point> = Vec::with_capacity(n);
        let mut score_of = |modes: &[usize]| -> f64 {
            let mut total: f64 = (0..n).map(|i| own[i][modes[i]]).sum();
            for t in 0..horizon {
                for i in 0..n {
                    others.clear();
                    others.extend(
                        (0..n)
                            .filter(|&j| j != i)
                            .map(|j| rollouts[j][modes[j]][t].point()),
                    );
                    let p = rollouts[i][modes[i]][t].point();
                    let intr = intrusion(
                        &p,
                        r,
                        zone,
                        &self.beams,
                        &scene.obstacles,
                        &scene.arena,
                        &others,
                    );
                    total += self.settings.intrusion_weight * 0.5 * intr * intr;
                }
            }
            total
        };
        if out_of_time() {
            return Ok(give_up());
        }
        let mut best = (score_of(&base), base.clone());
        for i in 0..n {
            for s in 0..m {
                if s == base[i] {
                    continue;
                }
                if out_of_time() {
                    return Ok(give_up());
                }
                candidate[i] = s;
                let sc = score_of(&candidate);
                if sc < best.0 {
                    best = (sc, candidate.clone());
                }
                candidate[i] = base[i];
            }
        }
        let modes = best.1;
        self.last_modes = Some(modes.clone());
        let sequences: Vec<Vec<usize>> = modes.iter().map(|&s| vec![s; horizon]).collect();
        let predicted: Vec<Vec<Pose>> = (0..n).map(|i| rollouts[i][modes[i]].clone()).collect();
        let cost = crate::check::predicted_cost(&predicted, problem.references);
        Ok(Plan {
            sequences,
            predicted,
            report: SolveReport::searched(SolveStatus::Searched, t0.elapsed().as_secs_f64(), cost),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beams(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .collect()
    }

    #[test]
    fn no_intrusion_with_nothing_in_the_zone() {
        let p = Point::new(0.0, 0.0);
        let obs = [Circle::new(0.5, 0.0, 0.1)];
        assert_eq!(
            intrusion(
                &p,
                0.055,
                0.15,
                &beams(16),
                &obs,
                &Arena::default(),
                &[Point::new(-0.5, 0.2)]
            ),
            0.0
        );
    }

    #[test]
    fn intrusion_grows_monotonically_as_an_obstacle_approaches() {
        let p = Point::new(0.0, 0.0);
        let mut last = 0.0;
        let mut grew = 0;
        for k in 0..60 {
            let x = 0.4 - k as f64 * 0.004; // gap from 0.245 down to 0.009
            let obs = [Circle::new(x, 0.013, 0.1)];
            let i = intrusion(&p, 0.055, 0.15, &beams(32), &obs, &Arena::default(), &[]);
            assert!(i >= last, "step {k}: {i} < {last}");
            if i > last {
                grew += 1;
            }
            last = i;
        }
        assert!(grew > 30 && last > 10.0, "grew {grew} times, final {last}");
    }

    #[test]
    fn beam_intrusion_is_zero_at_the_edge_and_large_at_contact() {
        assert_eq!(beam_intrusion(0.055 + 0.15, 0.055, 0.15), 0.0);
        assert!(beam_intrusion(0.056, 0.055, 0.15) > 100.0);
        assert_eq!(beam_intrusion(0.05, 0.055, 0.15), CONTACT_INTRUSION);
    }
}
