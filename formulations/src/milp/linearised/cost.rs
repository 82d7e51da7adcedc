//! The cost rows of the linearised model (`docs/formulation.md`, section 6): the polygonal
//! 2-norm epigraph per robot and step, the terminal cost-to-go along the way round obstacles
//! and robots (distance and heading), and the tie-break on the mode binaries.

use super::prediction::Prediction;
use super::rows::{cone_directions, pair_radius_m, Builder};
use crate::lp::RowKind;
use crate::milp::prepared::Prepared;
use crate::problem::Problem;
use crate::way_around::heading_cost_to_go_weight;

/// The polygonal 2-norm cost epigraph of every robot and step, the last step weighted by the
/// distance part of the cost-to-go (or, when the way is blocked, that part first order along
/// the way round).
pub(super) fn cost_rows(
    b: &mut Builder<'_>,
    problem: &Problem<'_>,
    prepared: &Prepared,
    preds: &[Prediction],
    ways: &[Way],
) {
    let scene = problem.scene;
    let (dt, horizon) = (scene.sample_time_s, prepared.horizon());
    let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
    let scale = prepared.settings().distance_scale();
    let cost_dirs = &prepared.cost_directions;
    let per_metre = |length_m: f64| {
        if v_max > 0.0 {
            scale * length_m / (v_max * dt)
        } else {
            0.0
        }
    };
    for (i, pred) in preds.iter().enumerate() {
        let rf = problem.references[i];
        let way = &ways[i];
        let terminal_weight = if way.blocked {
            0.0
        } else {
            per_metre(way.length_m)
        };
        for t in 0..horizon {
            // bounded above (by the farthest reachable distance, with slack) so that the LP
            // relaxation's feasible set is bounded (`docs/decisions.md`, "Bounded epigraph")
            let e_max = problem.poses[i].point().distance(&rf) + pred.reach[t] + 0.01;
            let weight = if t + 1 == horizon {
                1.0 + terminal_weight
            } else {
                1.0
            };
            let e = b.lp.add_column(0.0, e_max, false, weight);
            let p = &pred.nominal[t];
            let start_e = cost_dirs
                .iter()
                .map(|h| h.x * (p.x_m - rf.x_m) + h.y * (p.y_m - rf.y_m))
                .fold(0.0, f64::max);
            b.start.push(start_e);
            let (xc, xa) = &pred.x[t];
            let (yc, ya) = &pred.y[t];
            for h in cone_directions(cost_dirs, &problem.poses[i].point(), &rf, pred.reach[t]) {
                // e - h . a >= h . (c - ref)
                let mut terms = vec![(e, 1.0)];
                let dense: Vec<f64> = xa
                    .iter()
                    .zip(ya)
                    .map(|(ax, ay)| h.x * ax + h.y * ay)
                    .collect();
                b.global(i, &dense, -1.0, &mut terms);
                let lower = h.x * (xc - rf.x_m) + h.y * (yc - rf.y_m);
                b.lp.add_row(RowKind::CostEpigraph, terms, lower, f64::INFINITY);
            }
        }
        if way.blocked {
            way_round_cost(b, i, pred, per_metre(way.length_m), way.bearing_rad);
        }
    }
}

/// A robot's way to its reference from its last trajectory's end.
pub(super) struct Way {
    /// Its length (m).
    length_m: f64,
    /// The bearing of its first leg (rad).
    bearing_rad: f64,
    /// Something is in the straight line's way.
    blocked: bool,
}

/// Every robot's way to its reference from its last trajectory's end round the obstacles
/// (on the shorter side) and the group's other robots as they stand (on the right, each the
/// circle the pair rows keep), as the enumerated formulation's cost-to-go goes (section 3).
pub(super) fn ways_round(
    problem: &Problem<'_>,
    prepared: &Prepared,
    preds: &[Prediction],
) -> Vec<Way> {
    let scene = problem.scene;
    let rounding = prepared.rounding(scene);
    let robot_m = (pair_radius_m(scene, prepared.margin_m) - rounding.inflate_m).max(0.0);
    let now: Vec<crate::model::Point> = problem.poses.iter().map(|p| p.point()).collect();
    let round = scene.obstructions();
    let lookahead = prepared.settings().agent_lookahead_s;
    let walkers = crate::agents::path_discs(problem.agents, scene.agent_growth_mps, lookahead);
    preds
        .iter()
        .enumerate()
        .map(|(i, pred)| {
            let (end, rf) = (pred.nominal[pred.nominal.len() - 1], problem.references[i]);
            let robots = (0..now.len())
                .filter(|&j| j != i)
                .map(|j| crate::geometry::Circle::new(now[j].x_m, now[j].y_m, robot_m))
                .chain(walkers.iter().copied());
            let reach = pred.reach.last().copied().unwrap_or(0.0);
            let blockers = rounding.in_the_way(&now[i], &rf, reach, &round, robots);
            let (length_m, bearing_rad) = crate::way_around::way_round(&end, &rf, &blockers);
            Way {
                length_m,
                bearing_rad,
                blocked: length_m > end.distance(&rf) + 1e-9,
            }
        })
        .collect()
}

/// The distance part of the cost-to-go when the way is blocked: the way's length first order
/// about the last trajectory's end, `weight` times the advance of the end point against the
/// first leg's bearing, -(cos b, sin b) . p_N (a cost on the mode and product columns).
fn way_round_cost(b: &mut Builder<'_>, i: usize, pred: &Prediction, weight: f64, bearing: f64) {
    let Some(((_, xa), (_, ya))) = pred.x.last().zip(pred.y.last()) else {
        return;
    };
    let (sin, cos) = bearing.sin_cos();
    let dense: Vec<f64> = xa
        .iter()
        .zip(ya)
        .map(|(ax, ay)| -(cos * ax + sin * ay))
        .collect();
    let mut terms = Vec::new();
    b.global(i, &dense, weight, &mut terms);
    for (column, cost) in terms {
        b.lp.columns[column].cost += cost;
    }
}

/// The heading part of the cost-to-go: h_i >= |theta_N - bearing| - band, h_i >= 0, the
/// bearing of the way round from the nominal end point, unwrapped next to the nominal heading
/// (linear: heading is exact), the band `heading_deadband_steps` turning steps.
pub(super) fn heading_rows(
    b: &mut Builder<'_>,
    problem: &Problem<'_>,
    prepared: &Prepared,
    preds: &[Prediction],
    nominal: &[Vec<usize>],
    ways: &[Way],
) {
    let scene = problem.scene;
    let settings = prepared.settings();
    let (dt, horizon, m) = (scene.sample_time_s, prepared.horizon(), b.modes);
    let w_abs_max = scene.modes.max_turn_radps(scene.robot.inter_wheel_m);
    let heading_scale = settings.terminal_heading_scale;
    let deadband_steps = match &settings.formulation {
        crate::milp::settings::Formulation::Linearised(l) => l.heading_deadband_steps,
        crate::milp::settings::Formulation::Enumerated(_) => 0.0,
    };
    if heading_scale <= 0.0 || w_abs_max <= 0.0 {
        return;
    }
    let speeds = scene.modes.unicycles(scene.robot.inter_wheel_m);
    // the turn of every mode column over the horizon, the same for every robot
    let dense: Vec<f64> = (0..horizon * m)
        .map(|k| dt * speeds[k % m].omega_radps)
        .collect();
    for i in 0..preds.len() {
        let way = &ways[i];
        let w_heading = heading_cost_to_go_weight(heading_scale, way.length_m, w_abs_max, dt);
        if w_heading == 0.0 {
            continue;
        }
        let th0 = problem.poses[i].theta_rad;
        let th_bar_end = th0
            + nominal[i]
                .iter()
                .map(|&s| dt * speeds[s].omega_radps)
                .sum::<f64>();
        let bearing = th_bar_end + crate::model::wrap_angle(way.bearing_rad - th_bar_end);
        let turn_max = horizon as f64 * dt * w_abs_max;
        let h_max = (th0 - bearing).abs() + turn_max + 0.1;
        let band = dt * w_abs_max * deadband_steps;
        let hcol = b.lp.add_column(0.0, h_max, false, w_heading);
        b.start.push(((th_bar_end - bearing).abs() - band).max(0.0));
        let mut turn = Vec::new();
        b.global(i, &dense, 1.0, &mut turn);
        // h - (th0 + turn - bearing) >= 0 and h + (th0 + turn - bearing) >= 0
        let mut minus = vec![(hcol, 1.0)];
        minus.extend(turn.iter().map(|&(c, a)| (c, -a)));
        b.lp.add_row(
            RowKind::CostEpigraph,
            minus,
            th0 - bearing - band,
            f64::INFINITY,
        );
        let mut plus = vec![(hcol, 1.0)];
        plus.extend(turn.iter().copied());
        b.lp.add_row(
            RowKind::CostEpigraph,
            plus,
            bearing - th0 - band,
            f64::INFINITY,
        );
    }
}

/// The tie-break of section 5 on the mode binaries, exact on every assignment: the cost of
/// a moving step on every moving mode's binary, and the cost of a waiting step (a stop a
/// move follows) on a column w_b >= delta_{b,stop} - delta_{b',stop} for every later block
/// b', which takes the least value these rows allow.
pub(super) fn tie_break_rows(b: &mut Builder<'_>, robots: usize, horizon: usize) {
    use crate::modes::STOP;
    use crate::sequences::{IDLE_COST_M, MOTION_COST_M};
    let m = b.modes;
    let blocks = b.robot_columns / m.max(1);
    let column = |i: usize, bl: usize, k: usize| (i * blocks + bl) * m + k;
    for i in 0..robots {
        for bl in 0..blocks {
            let steps: Vec<usize> = (0..horizon).filter(|&t| b.block_of_step[t] == bl).collect();
            for k in (0..m).filter(|&k| k != STOP) {
                b.lp.columns[column(i, bl, k)].cost += MOTION_COST_M * steps.len() as f64;
            }
            if bl + 1 == blocks {
                continue;
            }
            let idle: f64 = steps
                .iter()
                .map(|&t| IDLE_COST_M * (horizon - t) as f64)
                .sum();
            let w = b.lp.add_column(0.0, 1.0, false, idle);
            let waits = (bl + 1..blocks)
                .map(|later| b.start[column(i, bl, STOP)] - b.start[column(i, later, STOP)])
                .fold(0.0, f64::max);
            b.start.push(waits);
            for later in bl + 1..blocks {
                let terms = vec![
                    (w, 1.0),
                    (column(i, bl, STOP), -1.0),
                    (column(i, later, STOP), 1.0),
                ];
                b.lp.add_row(RowKind::CostEpigraph, terms, 0.0, f64::INFINITY);
            }
        }
    }
}
