//! The `greedy` baseline: one-step look-ahead over the modes with an exact circle check.

use crate::checked::{Checked, Settings};
use crate::controller::Controller;
use crate::error::Result;
use crate::model::{euler_step, wrap_angle, Point, Pose};
use crate::modes::STOP;
use crate::problem::{robot_clearance, swept_robot_clearance, Problem};
use crate::report::{Plan, SolveReport, SolveStatus};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of the greedy controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GreedySettings {
    /// Clearance every accepted step must keep on the true circles (m); `None` means T v_max.
    pub margin_m: Option<f64>,
    /// Weight of the heading error in the one-step score (m per rad), so that a robot facing
    /// away turns instead of standing still.
    pub heading_weight_m_per_rad: f64,
}

impl Default for GreedySettings {
    fn default() -> Self {
        Self {
            margin_m: None,
            heading_weight_m_per_rad: 0.02,
        }
    }
}

impl Settings for GreedySettings {
    /// Checks every field.
    fn validate(&self) -> Result<()> {
        if let Some(m) = self.margin_m {
            crate::error::check_non_negative("settings.margin_m", m)?;
        }
        crate::error::check_non_negative(
            "settings.heading_weight_m_per_rad",
            self.heading_weight_m_per_rad,
        )
    }
}

/// Robots decide one after the other: robot i checks its step against the steps already
/// chosen by robots before it and the current positions of the robots after it; a step is
/// admissible when its swept clearance stays above the margin (or, for a robot already in
/// contact, when it does not make contact worse). Stop is the last resort.
#[derive(Debug, Clone)]
pub struct GreedyController {
    settings: Checked<GreedySettings>,
}

impl GreedyController {
    /// A greedy controller with the settings checked (refused with the first bad field).
    pub fn new(settings: GreedySettings) -> Result<Self> {
        Ok(Self::from_checked(settings.checked()?))
    }

    /// A greedy controller with checked settings.
    pub fn from_checked(settings: Checked<GreedySettings>) -> Self {
        Self { settings }
    }
}

fn score(p: &Pose, target: &Point, heading_weight: f64) -> f64 {
    let d = p.point().distance(target);
    let bearing = (target.y_m - p.y_m).atan2(target.x_m - p.x_m);
    d + heading_weight * wrap_angle(bearing - p.theta_rad).abs()
}

impl Controller for GreedyController {
    fn name(&self) -> &str {
        "greedy"
    }

    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let scene = problem.scene;
        let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
        let margin = self
            .settings
            .margin_m
            .unwrap_or(scene.sample_time_s * scene.modes.max_speed_mps(scene.robot.inter_wheel_m));
        let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
        let mut next = now.clone();
        let mut sequences = Vec::with_capacity(now.len());
        let mut predicted = Vec::with_capacity(now.len());
        let mut in_contact = false;
        for (i, pose) in problem.poses.iter().enumerate() {
            let current = robot_clearance(scene, &now, i);
            let current_min = current.smallest();
            in_contact |= !current.is_safe();
            let mut best: Option<(f64, usize, Pose)> = None;
            for (s, u) in speeds.iter().enumerate() {
                let cand = euler_step(pose, u, scene.sample_time_s);
                let mut to = next.clone();
                to[i] = cand.point();
                let c_min = swept_robot_clearance(scene, &now, &to, i).smallest();
                let admissible = if current_min > margin {
                    c_min > margin
                } else {
                    c_min >= current_min
                };
                if !admissible && s != STOP {
                    continue;
                }
                let sc = score(
                    &cand,
                    &problem.references[i],
                    self.settings.heading_weight_m_per_rad,
                );
                let sc = if admissible { sc } else { f64::INFINITY };
                if best.as_ref().is_none_or(|b| sc < b.0) {
                    best = Some((sc, s, cand));
                }
            }
            let (_, s, cand) = best.unwrap_or((0.0, STOP, *pose));
            next[i] = cand.point();
            sequences.push(vec![s]);
            predicted.push(vec![cand]);
        }
        let cost = predicted
            .iter()
            .zip(problem.references)
            .map(|(p, r)| p[0].point().distance(r))
            .sum();
        let status = if in_contact {
            SolveStatus::InfeasibleStart
        } else {
            SolveStatus::Searched
        };
        Ok(Plan {
            sequences,
            predicted,
            report: SolveReport::searched(status, t0.elapsed().as_secs_f64(), cost),
            wheels: None,
        })
    }
}
