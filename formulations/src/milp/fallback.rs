//! What the MILP controller answers when it has no accepted solution: the previous plan
//! shifted when it is still safe, else all-stop; and the escape from a start in contact.

use crate::check::passes_exact_check;
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::{robot_clearance, Clearance, Problem, Scene};
use crate::report::SolveStatus;

/// The previous plan shifted by one sample, its last step repeated.
pub(crate) fn shift(sequences: &[Vec<usize>]) -> Vec<Vec<usize>> {
    sequences
        .iter()
        .map(|s| {
            let mut out: Vec<usize> = s.iter().skip(1).copied().collect();
            out.push(s.last().copied().unwrap_or(STOP));
            out
        })
        .collect()
}

/// Plan for a start in contact. Each robot in contact takes the two-mode sequence
/// (a, b, b, ...) whose rollout ends with the largest clearance, when that beats its present
/// clearance; when none does (e.g. it faces the obstacle and has no reverse mode) it spins on
/// the spot towards the way out, which leaves its position, and so every clearance, as it
/// is. Every other robot stops, so that the escape cannot run into it.
pub(crate) fn escape_plan(problem: &Problem<'_>, horizon: usize) -> Vec<Vec<usize>> {
    let scene = problem.scene;
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let m = scene.modes.len();
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    (0..problem.robots())
        .map(|i| {
            let current = robot_clearance(scene, &now, i);
            let stop = vec![STOP; horizon];
            if current.is_safe() {
                return stop;
            }
            let mut best: Option<(f64, Vec<usize>)> = None;
            for a in 0..m {
                for b in 0..m {
                    let mut seq = vec![b; horizon];
                    seq[0] = a;
                    let end = scene.modes.rollout(
                        &problem.poses[i],
                        &seq,
                        scene.robot.inter_wheel_m,
                        scene.sample_time_s,
                    );
                    let mut pts = now.clone();
                    if let Some(last) = end.last() {
                        pts[i] = last.point();
                    }
                    let c = robot_clearance(scene, &pts, i).smallest();
                    if c > current.smallest() && best.as_ref().is_none_or(|(bc, _)| c > *bc) {
                        best = Some((c, seq));
                    }
                }
            }
            if let Some((_, seq)) = best {
                return seq;
            }
            // spin towards the way out: away from whatever is closest
            let out = way_out(scene, &now, i);
            let err = crate::model::wrap_angle(out - problem.poses[i].theta_rad);
            let spin = (0..m)
                .filter(|&k| speeds[k].v_mps == 0.0 && speeds[k].omega_radps != 0.0)
                .max_by(|&a, &b| {
                    (speeds[a].omega_radps * err).total_cmp(&(speeds[b].omega_radps * err))
                });
            match spin {
                Some(k) if err.abs() > 0.1 => vec![k; horizon],
                _ => stop,
            }
        })
        .collect()
}

/// The direction (rad) that leads robot `i` away from the nearest thing it touches.
fn way_out(scene: &Scene, positions: &[Point], i: usize) -> f64 {
    let p = positions[i];
    let r = scene.robot.radius_m;
    let mut best = (f64::INFINITY, 0.0);
    for o in scene.round_obstacles().iter() {
        let c = p.distance(&o.centre()) - r - o.radius_m;
        if c < best.0 {
            best = (c, (p.y_m - o.y_m).atan2(p.x_m - o.x_m));
        }
    }
    for (j, q) in positions.iter().enumerate() {
        let c = p.distance(q) - 2.0 * r;
        if j != i && c < best.0 {
            best = (c, (p.y_m - q.y_m).atan2(p.x_m - q.x_m));
        }
    }
    let a = scene.arena;
    for (c, dir) in [
        (p.x_m - a.x_min_m - r, 0.0),
        (a.x_max_m - p.x_m - r, std::f64::consts::PI),
        (p.y_m - a.y_min_m - r, std::f64::consts::FRAC_PI_2),
        (a.y_max_m - p.y_m - r, -std::f64::consts::FRAC_PI_2),
    ] {
        if c < best.0 {
            best = (c, dir);
        }
    }
    best.1
}

/// The plan a solve (or its fallback) settled on: the sequences, how it ended and the
/// objective of the accepted MILP solution (`None` for a fallback).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Settled {
    pub sequences: Vec<Vec<usize>>,
    pub status: SolveStatus,
    pub objective: Option<f64>,
}

/// The previous plan shifted, when its exact rollout is still safe, else all-stop.
pub(crate) fn fallback(
    problem: &Problem<'_>,
    previous: Option<Vec<Vec<usize>>>,
    now: &Clearance,
    horizon: usize,
) -> Settled {
    let (sequences, status) = match previous {
        Some(prev) if passes_exact_check(problem, &prev, now) => {
            (prev, SolveStatus::FallbackPrevious)
        }
        _ => (
            vec![vec![STOP; horizon]; problem.robots()],
            SolveStatus::FallbackStop,
        ),
    };
    Settled {
        sequences,
        status,
        objective: None,
    }
}
