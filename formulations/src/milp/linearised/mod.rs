//! The linearised switching-MPC MILP (`docs/formulation.md`, section 6): one-hot mode
//! binaries, heading exact, position linearised around the last trajectory, polygonal 2-norm
//! cost epigraph, big-M facet binaries for proximal obstacles and robot pairs, arena bounds,
//! reach-based pruning.
//!
//! [`build`] is a pure function from a [`Problem`] and the nominal (last) trajectory to a
//! [`LinearisedModel`]; solving is [`crate::solve`], the closed loop [`crate::milp::MilpController`].

mod assignments;
mod cost;
mod joint_scan;
mod model;
mod nominal;
mod prediction;
mod rows;
mod search;

pub use crate::milp::settings::MAX_ASSIGNMENTS;
pub use model::{Affine, Agent, LinearisedModel, Product, PrunedFacet};
pub(crate) use nominal::turn_then_drive;
pub use search::{search, FoundBy, Searched};

use crate::agents::MovingAgent;
use crate::deadline::Deadline;
use crate::error::{Error, Result};
use crate::lp::{LinearModel, RowKind};
use crate::milp::prepared::Prepared;
use crate::milp::settings::Formulation;
use crate::model::Point;
use crate::polygon::Polygon;
use crate::problem::Problem;
use crate::sequences::block_count;
use cost::{cost_rows, heading_rows, tie_break_rows, ways_round};
use prediction::{predict, Prediction};
use rows::{pair_radius_m, Builder, Separation};

/// Builds the MILP for one sample. `nominal[i]` is robot i's last trajectory (N modes): the
/// linearisation point and the MIP start.
pub fn build(
    problem: &Problem<'_>,
    nominal: &[Vec<usize>],
    prepared: &Prepared,
) -> Result<LinearisedModel> {
    build_until(problem, nominal, prepared, None)?
        .ok_or_else(|| Error::Internal("a build without a deadline ran out of time".into()))
}

/// [`build`] that gives up once `stop_at` has passed (checked between the robots of the
/// collision rows): `Ok(None)` then, and the caller falls back.
pub fn build_until(
    problem: &Problem<'_>,
    nominal: &[Vec<usize>],
    prepared: &Prepared,
    stop_at: Option<&Deadline>,
) -> Result<Option<LinearisedModel>> {
    let Formulation::Linearised(own) = &prepared.settings().formulation else {
        return Err(Error::invalid(
            "settings.formulation",
            "prepared for the enumerated formulation, not the linearised one",
        ));
    };
    problem.validate()?;
    let horizon = prepared.horizon();
    problem.check_plan("last_trajectory", Some(nominal), horizon)?;
    let (n, m) = (problem.robots(), problem.scene.modes.len());
    let block_of_step = &prepared.block_of_step;
    let blocks = block_count(block_of_step);
    let nominal = blocked_nominal(nominal, block_of_step);
    let preds: Vec<Prediction> = (0..n)
        .map(|i| predict(problem, i, &nominal[i], horizon, own.exact_products))
        .collect();
    let mut b = Builder {
        lp: LinearModel::default(),
        start: Vec::new(),
        pruned: Vec::new(),
        normals: &prepared.normals,
        strategy: prepared.facets(),
        modes: m,
        block_of_step,
        robot_columns: blocks * m,
        products: Vec::new(),
    };
    mode_columns(&mut b, &nominal, blocks);
    let products = product_columns(&mut b, &preds);
    let ways = ways_round(problem, prepared, &preds);
    cost_rows(&mut b, problem, prepared, &preds, &ways);
    heading_rows(&mut b, problem, prepared, &preds, &nominal, &ways);
    if own.tie_break {
        tie_break_rows(&mut b, n, horizon);
    }
    arena_rows(&mut b, problem, &preds);
    if !collision_rows(&mut b, problem, prepared, &preds, stop_at) {
        return Ok(None);
    }
    let positions = preds
        .iter()
        .enumerate()
        .map(|(i, p)| positions(&b, i, p))
        .collect();
    Ok(Some(LinearisedModel {
        lp: b.lp,
        robots: n,
        horizon,
        modes: m,
        positions,
        pruned: b.pruned,
        start: b.start,
        margin_m: prepared.margin_m,
        block_of_step: block_of_step.clone(),
        products,
    }))
}

/// The nominal with move blocking: each block keeps the mode of its first step, so that the
/// linearisation point is itself a sequence of the model.
fn blocked_nominal(nominal: &[Vec<usize>], block_of_step: &[usize]) -> Vec<Vec<usize>> {
    let first_step = first_steps(block_of_step);
    nominal
        .iter()
        .map(|seq| {
            block_of_step
                .iter()
                .map(|&bl| seq[first_step[bl]])
                .collect()
        })
        .collect()
}

/// The first step of every block.
fn first_steps(block_of_step: &[usize]) -> Vec<usize> {
    let blocks = block_count(block_of_step);
    (0..blocks)
        .map(|bl| block_of_step.iter().position(|&x| x == bl).unwrap_or(0))
        .collect()
}

/// The mode binaries, robot-major then block then mode, started at the nominal, and one
/// choice row per robot and block.
fn mode_columns(b: &mut Builder<'_>, nominal: &[Vec<usize>], blocks: usize) {
    let m = b.modes;
    let first_step = first_steps(b.block_of_step);
    for seq in nominal {
        for &t in &first_step {
            for s in 0..m {
                b.lp.add_binary();
                b.start.push(if seq[t] == s { 1.0 } else { 0.0 });
            }
        }
    }
    for i in 0..nominal.len() {
        for bl in 0..blocks {
            let terms = (0..m).map(|s| ((i * blocks + bl) * m + s, 1.0)).collect();
            b.lp.add_row(RowKind::ModeChoice, terms, 1.0, 1.0);
        }
    }
}

/// The product columns u_{t,k} = delta_{t,k} dtheta_t of every robot, each bounded by
/// |dtheta_t| <= M and tied to its binary and to dtheta_t by four big-M rows:
/// -M delta <= u <= M delta and dtheta - M (1 - delta) <= u <= dtheta + M (1 - delta).
fn product_columns(b: &mut Builder<'_>, preds: &[Prediction]) -> Vec<Product> {
    let m = b.modes;
    let mut out = Vec::new();
    for (i, pred) in preds.iter().enumerate() {
        let width = pred.product.len();
        let mut columns = vec![None; width];
        for (t, (&big_m, (c, a))) in pred.dtheta_max.iter().zip(&pred.dtheta).enumerate() {
            for k in (0..m).filter(|&k| pred.product[t * m + k]) {
                let u = b.lp.add_column(-big_m, big_m, false, 0.0);
                b.start.push(0.0);
                columns[t * m + k] = Some(u);
                let mut dtheta_terms = Vec::new();
                b.global(i, a, 1.0, &mut dtheta_terms);
                out.push(Product {
                    column: u,
                    robot: i,
                    step: t,
                    mode: k,
                    dtheta: Affine {
                        constant: *c,
                        terms: dtheta_terms,
                    },
                });
                let delta = |coef: f64| {
                    let mut dense = vec![0.0; width];
                    dense[t * m + k] = coef;
                    dense
                };
                let with = |b: &Builder<'_>, dense: &[f64]| {
                    let mut terms = vec![(u, 1.0)];
                    b.global(i, dense, 1.0, &mut terms);
                    terms
                };
                let minus_dtheta = |coef: f64| -> Vec<f64> {
                    let mut dense: Vec<f64> = a.iter().map(|x| -x).collect();
                    dense[t * m + k] += coef;
                    dense
                };
                let rows = [
                    (with(b, &delta(-big_m)), f64::NEG_INFINITY, 0.0),
                    (with(b, &delta(big_m)), 0.0, f64::INFINITY),
                    (with(b, &minus_dtheta(-big_m)), c - big_m, f64::INFINITY),
                    (with(b, &minus_dtheta(big_m)), f64::NEG_INFINITY, c + big_m),
                ];
                for (terms, lower, upper) in rows {
                    b.lp.add_row(RowKind::Product, terms, lower, upper);
                }
            }
        }
        b.products.push(columns);
    }
    out
}

/// The arena walls, shrunk by the radius and the exact check's tolerance, for the steps a
/// robot can reach them; floored at what standing still keeps.
fn arena_rows(b: &mut Builder<'_>, problem: &Problem<'_>, preds: &[Prediction]) {
    let scene = problem.scene;
    let (arena, r) = (scene.arena, scene.robot.radius_m);
    let tol = crate::check::CHECK_TOLERANCE_M;
    for (i, pred) in preds.iter().enumerate() {
        let pose = problem.poses[i];
        for t in 0..pred.reach.len() {
            let (reach, slack) = (pred.reach[t], pred.slack[t]);
            for (axis, now, lo, hi) in [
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
                let (c, a) = if axis == 0 { &pred.x[t] } else { &pred.y[t] };
                let (need_lo, need_hi) = (now - reach < lo, now + reach > hi);
                if !(need_lo || need_hi) {
                    continue;
                }
                let mut terms = Vec::new();
                b.global(i, a, 1.0, &mut terms);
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

/// The separations (13)-(15) from the proximal obstacles and robots; false when `stop_at`
/// passed first (checked between robots).
fn collision_rows(
    b: &mut Builder<'_>,
    problem: &Problem<'_>,
    prepared: &Prepared,
    preds: &[Prediction],
    stop_at: Option<&Deadline>,
) -> bool {
    let scene = problem.scene;
    let (r, margin) = (scene.robot.radius_m, prepared.margin_m);
    let proximity = prepared.settings().proximity_radius_m;
    let n = problem.robots();
    for i in 0..n {
        if stop_at.is_some_and(Deadline::passed) {
            return false;
        }
        let pi = problem.poses[i].point();
        for (j, o) in scene.obstacles.iter().enumerate() {
            if pi.distance(&o.centre()) >= proximity {
                continue;
            }
            let now = pi - o.centre();
            let normals = b.facing(&now);
            for t in 0..prepared.horizon() {
                keep_from_point(
                    b,
                    preds,
                    (i, t),
                    o.centre(),
                    FromPoint {
                        normals: &normals,
                        offsets: None,
                        agent: Agent::Obstacle(j),
                        now,
                        radius: r + o.radius_m + margin,
                        kind: RowKind::Obstacle,
                        soft_cost_per_m: None,
                    },
                );
            }
        }
        for (j, g) in scene.polygons.iter().enumerate() {
            if g.signed_distance(&pi) < proximity {
                polygon_rows(b, preds, i, j, g, pi, r + margin);
            }
        }
        for (j, a) in problem.agents.iter().enumerate() {
            agent_rows(b, problem, prepared, preds, i, j, a, r + margin);
        }
        for j in (i + 1)..n {
            let pj = problem.poses[j].point();
            if pi.distance(&pj) < proximity {
                pair_rows(b, preds, i, j, pi - pj, pair_radius_m(scene, margin));
            }
        }
    }
    true
}

/// Robot i outside polygon j at every step: outside at least one of its own facets and the
/// corner facets between them (`Polygon::rounded_facets`), each moved outwards by `radius`
/// (the robot's radius and the margin; a little conservative at the corners).
fn polygon_rows(
    b: &mut Builder<'_>,
    preds: &[Prediction],
    i: usize,
    j: usize,
    polygon: &Polygon,
    pi: Point,
    radius: f64,
) {
    let c = polygon.centre();
    let facets = polygon.rounded_facets();
    let normals: Vec<nalgebra::Vector2<f64>> = facets.iter().map(|f| f.normal).collect();
    let offsets: Vec<f64> = facets
        .iter()
        .map(|f| f.offset_m - f.normal.x * c.x_m - f.normal.y * c.y_m)
        .collect();
    for t in 0..preds[i].reach.len() {
        keep_from_point(
            b,
            preds,
            (i, t),
            c,
            FromPoint {
                normals: &normals,
                offsets: Some(&offsets),
                agent: Agent::Polygon(j),
                now: pi - c,
                radius,
                kind: RowKind::Obstacle,
                soft_cost_per_m: None,
            },
        );
    }
}

/// Robot i clear of moving agent j's predicted path at every step its look-ahead brings it
/// within r_prx: at step t + 1 the agent's discs from its position then to where it is
/// `agent_lookahead_s` later (constant velocity, grown by the scene's uncertainty), each one
/// soft facet, plus the robot's `radius` and what the agent moves in one sample.
#[allow(clippy::too_many_arguments)]
fn agent_rows(
    b: &mut Builder<'_>,
    problem: &Problem<'_>,
    prepared: &Prepared,
    preds: &[Prediction],
    i: usize,
    j: usize,
    agent: &MovingAgent,
    radius: f64,
) {
    let scene = problem.scene;
    let settings = prepared.settings();
    let dt = scene.sample_time_s;
    let speed = agent.vx_mps.hypot(agent.vy_mps);
    let per_sample = speed * dt;
    // discs along the path no farther apart than the agent's radius
    let ahead = settings.agent_lookahead_s;
    let discs = ((speed * ahead / agent.radius_m).ceil() as usize).min(MAX_AGENT_DISCS);
    let pi = problem.poses[i].point();
    for t in 0..preds[i].reach.len() {
        for k in 0..=discs {
            let lead = if discs == 0 {
                0.0
            } else {
                ahead * k as f64 / discs as f64
            };
            let q = agent.predicted((t + 1) as f64 * dt + lead, scene.agent_growth_mps);
            let now = pi - q.centre();
            let reach = preds[i].reach[t];
            if now.norm() - q.radius_m - reach >= settings.proximity_radius_m {
                continue;
            }
            let normals = b.facing(&now);
            keep_from_point(
                b,
                preds,
                (i, t),
                q.centre(),
                FromPoint {
                    normals: &normals,
                    offsets: None,
                    agent: Agent::Moving(j),
                    now,
                    radius: radius + q.radius_m + per_sample,
                    kind: RowKind::Agent,
                    soft_cost_per_m: Some(settings.agent_cost_per_m),
                },
            );
        }
    }
}

/// What keeps robot i from a fixed point q at one step: the polygon, its offsets, the other
/// party, d = p_i - q as it stands, the radius and the kind of row.
struct FromPoint<'n> {
    normals: &'n [nalgebra::Vector2<f64>],
    offsets: Option<&'n [f64]>,
    agent: Agent,
    now: nalgebra::Vector2<f64>,
    radius: f64,
    kind: RowKind,
    soft_cost_per_m: Option<f64>,
}

/// Robot i at step t + 1 (`(i, t)`) kept from the fixed point `q` as `keep` says: the
/// separation of d = p_i,t+1 - q.
fn keep_from_point(
    b: &mut Builder<'_>,
    preds: &[Prediction],
    (i, t): (usize, usize),
    q: Point,
    keep: FromPoint<'_>,
) {
    let (mut tx, mut ty) = (Vec::new(), Vec::new());
    b.global(i, &preds[i].x[t].1, 1.0, &mut tx);
    b.global(i, &preds[i].y[t].1, 1.0, &mut ty);
    b.separation(Separation {
        normals: keep.normals,
        robot: i,
        agent: keep.agent,
        step: t + 1,
        cx: preds[i].x[t].0 - q.x_m,
        cy: preds[i].y[t].0 - q.y_m,
        terms_x: tx,
        terms_y: ty,
        now: keep.now,
        nominal: preds[i].nominal[t] - q,
        reach: preds[i].reach[t],
        slack: preds[i].slack[t],
        radius: keep.radius,
        offsets: keep.offsets,
        kind: keep.kind,
        soft_cost_per_m: keep.soft_cost_per_m,
    });
}

/// Most discs along one agent's predicted path.
const MAX_AGENT_DISCS: usize = 16;

/// The separation of robots i and j at every step; `now` is p_i - p_j as they stand.
fn pair_rows(
    b: &mut Builder<'_>,
    preds: &[Prediction],
    i: usize,
    j: usize,
    now: nalgebra::Vector2<f64>,
    radius: f64,
) {
    let normals = b.facing(&now);
    for t in 0..preds[i].reach.len() {
        let (mut tx, mut ty) = (Vec::new(), Vec::new());
        b.global(i, &preds[i].x[t].1, 1.0, &mut tx);
        b.global(j, &preds[j].x[t].1, -1.0, &mut tx);
        b.global(i, &preds[i].y[t].1, 1.0, &mut ty);
        b.global(j, &preds[j].y[t].1, -1.0, &mut ty);
        b.separation(Separation {
            normals: &normals,
            robot: i,
            agent: Agent::Robot(j),
            step: t + 1,
            cx: preds[i].x[t].0 - preds[j].x[t].0,
            cy: preds[i].y[t].0 - preds[j].y[t].0,
            terms_x: tx,
            terms_y: ty,
            now,
            nominal: preds[i].nominal[t] - preds[j].nominal[t],
            reach: preds[i].reach[t] + preds[j].reach[t],
            slack: preds[i].slack[t] + preds[j].slack[t],
            radius,
            offsets: None,
            kind: RowKind::RobotPair,
            soft_cost_per_m: None,
        });
    }
}

/// Robot `i`'s predicted positions as affine functions of the mode columns.
fn positions(b: &Builder<'_>, i: usize, p: &Prediction) -> Vec<[Affine; 2]> {
    (0..p.reach.len())
        .map(|t| {
            let (mut tx, mut ty) = (Vec::new(), Vec::new());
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
}
