//! The MILP over enumerated mode sequences ([`crate::milp::Dynamics::Enumerated`]).
//!
//! Under move blocking (Remark 3.1's motion policy) a robot has m^blocks mode sequences over
//! the horizon (216 for the `extended` library and the default `[1, 1, N - 2]` blocks). The
//! model has one binary lambda_{i,s} per robot i and sequence s, with sum_s lambda_{i,s} = 1;
//! the per-step mode binaries of `docs/formulation.md` (section 5) are the sums delta_{i,t,sigma} =
//! sum_{s : s_t = sigma} lambda_{i,s}. Because every sequence's rollout of (7) is computed
//! exactly, the predicted position p_{i,t} = sum_s lambda_{i,s} p_{i,s,t} is exact for a
//! binary lambda (no linearisation), and the cost of a sequence (the true 2-norm of (10)
//! summed over the horizon, plus the terminal cost-to-go) is a constant objective coefficient.
//!
//! - Obstacles and walls: a sequence's positions are constants, so "outside the obstacle" is
//!   decided for every sequence when the model is built, and a sequence that breaks it (or the
//!   arena box, or the true circles along the segments between samples) gets no column: the
//!   feasible set of the big-M rows, without their binaries. With `exact_circles` (default)
//!   the test is the circle of radius r + r_obs + margin itself, for both facet strategies
//!   (the obstacle and the candidate's positions are constants: no binary and no guess is
//!   needed); without, the paper's n_pol-gon (12)-(13), or with [`FacetStrategy::Fixed`] the
//!   one facet (13b) chosen on the last trajectory.
//! - Robot pairs closer than r_prx (15): [`PairRows::Conflicts`] (default) writes one
//!   set-packing row per sequence of robot i over the sequences of robot j it clashes with;
//!   [`PairRows::Facets`] ties position columns to the lambdas and writes the pair polygon (14)
//!   with one big-M facet binary per facet and step, each with its own tight M.
//! - A robot in no proximal pair keeps only its cheapest feasible sequence: its lambdas
//!   appear in its own choice row and the objective alone, so every other one is dominated.
//!   A robot in a pair keeps a shortlist (`candidates_per_robot`).
//! - Every radius is floored at what standing still keeps, so that the all-stop sequence
//!   always has a column and the model is always feasible (Remark 3.1).

use crate::check::CHECK_TOLERANCE_M;
use crate::error::{Error, Result};
use crate::geometry::facet_normals;
use crate::geometry::segment_point_distance;
use crate::lp::{LinearModel, RowKind};
pub use crate::milp::settings::{sequence_count, MAX_SEQUENCES};
use crate::milp::settings::{FacetStrategy, MilpSettings, PairRows};
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::problem::{robot_clearance, Clearance, Problem};
use crate::way_around::CostToGo;
use serde::{Deserialize, Serialize};

/// What a candidate must keep from one proximal obstacle, or a robot from another, at every
/// step: a condition on d = p - c (obstacle centre c) or d = p_i - p_j (robot pair).
enum Keep {
    /// |d| >= this radius (the true circle, `exact_circles`).
    Circle(f64),
    /// h . d >= this radius for at least one facet of the polygon (12)-(14).
    AnyFacet(f64),
    /// Per step, h_k . d >= radius for the one facet k of (13b)/(14b) (`fixed-facet`).
    Facet(Vec<(usize, f64)>),
}

/// Which of the [`Keep`] conditions an obstacle or a robot pair gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum KeepRule {
    Circle,
    Polygon,
    FixedFacet,
}

impl KeepRule {
    /// The rule for obstacles. A candidate's positions and the obstacle are constants, so
    /// with `exact_circles` both variants test the true circle; without, `milp` the
    /// polygon and `fixed-facet` the one facet of (13b) on the last trajectory.
    fn obstacles(settings: &MilpSettings) -> Self {
        match (settings.exact_circles, settings.facets) {
            (true, _) => KeepRule::Circle,
            (false, FacetStrategy::Disjunctive) => KeepRule::Polygon,
            (false, FacetStrategy::Fixed) => KeepRule::FixedFacet,
        }
    }

    /// The rule for robot pairs: `fixed-facet` always takes the one facet of (14b) on the
    /// last trajectory (the other robot's positions are themselves a choice); `milp` the true
    /// circle with `exact_circles`, else the polygon.
    fn pairs(settings: &MilpSettings) -> Self {
        match (settings.exact_circles, settings.facets) {
            (_, FacetStrategy::Fixed) => KeepRule::FixedFacet,
            (true, FacetStrategy::Disjunctive) => KeepRule::Circle,
            (false, FacetStrategy::Disjunctive) => KeepRule::Polygon,
        }
    }
}

impl Keep {
    /// The condition for a required radius `radius_m`, floored at what `now_d` (d as it stands)
    /// keeps so that standing still always satisfies it; `nominal_d(t)` is d on the last
    /// trajectory, where the fixed facets are chosen.
    fn new(
        rule: KeepRule,
        horizon: usize,
        normals: &[[f64; 2]],
        radius_m: f64,
        now_d: [f64; 2],
        nominal_d: impl Fn(usize) -> [f64; 2],
    ) -> Self {
        let dot = |h: &[f64; 2], d: &[f64; 2]| h[0] * d[0] + h[1] * d[1];
        match rule {
            KeepRule::Circle => Keep::Circle(radius_m.min(now_d[0].hypot(now_d[1]))),
            KeepRule::Polygon => {
                let best_now = normals
                    .iter()
                    .map(|h| dot(h, &now_d))
                    .fold(f64::NEG_INFINITY, f64::max);
                Keep::AnyFacet(radius_m.min(best_now))
            }
            KeepRule::FixedFacet => Keep::Facet(
                (0..horizon)
                    .map(|t| {
                        let d = nominal_d(t);
                        let k = (0..normals.len())
                            .max_by(|&a, &b| dot(&normals[a], &d).total_cmp(&dot(&normals[b], &d)))
                            .unwrap_or(0);
                        (k, radius_m.min(dot(&normals[k], &now_d)))
                    })
                    .collect(),
            ),
        }
    }

    /// The one facet of (13b)/(14b) at step `t` (0-based) and the radius it must clear, for
    /// [`Keep::Facet`].
    fn fixed_facet(&self, t: usize) -> Option<(usize, f64)> {
        match self {
            Keep::Facet(per_step) => per_step.get(t).copied(),
            Keep::Circle(_) | Keep::AnyFacet(_) => None,
        }
    }

    /// True when `d` at step `t` (0-based) meets the condition.
    fn holds(&self, normals: &[[f64; 2]], t: usize, d: [f64; 2]) -> bool {
        let dot = |h: &[f64; 2]| h[0] * d[0] + h[1] * d[1];
        match self {
            Keep::Circle(radius) => d[0].hypot(d[1]) >= *radius,
            Keep::AnyFacet(radius) => normals.iter().any(|h| dot(h) >= *radius),
            Keep::Facet(per_step) => per_step
                .get(t)
                .is_none_or(|&(k, radius)| dot(&normals[k]) >= radius),
        }
    }
}

/// p - q as a vector.
fn diff(p: &Point, q: &Point) -> [f64; 2] {
    [p.x_m - q.x_m, p.y_m - q.y_m]
}

/// Every sequence of `modes` modes over the steps of `block_of_step` that keeps one mode per
/// block, in lexicographic order of the blocks' modes (the all-stop sequence first).
pub fn blocked_sequences(modes: usize, block_of_step: &[usize]) -> Vec<Vec<usize>> {
    let blocks = block_of_step.last().map_or(0, |b| b + 1);
    let count = modes.pow(blocks as u32);
    (0..count)
        .map(|mut code| {
            let mut per_block = vec![0; blocks];
            for b in (0..blocks).rev() {
                per_block[b] = code % modes;
                code /= modes;
            }
            block_of_step.iter().map(|&b| per_block[b]).collect()
        })
        .collect()
}

/// Adds every sequence that holds one mode for k steps and another for the rest
/// (k = 1..N-1) that the blocks of `block_of_step` cannot say, i.e. whose switch falls inside
/// a block: "act now, then stop" for any k, which `[1, 1, N - 2]` blocking cannot say for
/// k > 2 (it has "wait, then act" instead, and a receding horizon that picks that at every
/// sample never acts).
pub fn add_one_switch_sequences(
    sequences: &mut Vec<Vec<usize>>,
    modes: usize,
    block_of_step: &[usize],
) {
    let horizon = block_of_step.len();
    for a in 0..modes {
        for b in (0..modes).filter(|&b| b != a) {
            for k in (1..horizon).filter(|&k| block_of_step[k - 1] == block_of_step[k]) {
                sequences.push((0..horizon).map(|t| if t < k { a } else { b }).collect());
            }
        }
    }
}

/// One robot's candidate: a sequence, its exact rollout and its cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Mode per step.
    pub sequence: Vec<usize>,
    /// Poses after each step, model (7).
    pub poses: Vec<Pose>,
    /// Stage cost: sum over steps of the true distance to the reference (m).
    pub stage_cost: f64,
    /// Terminal cost-to-go (m).
    pub cost_to_go: f64,
    /// [`idle_cost`]: breaks ties in favour of acting now (m).
    pub tie_break: f64,
}

impl Candidate {
    /// The objective coefficient.
    pub fn cost(&self) -> f64 {
        self.stage_cost + self.cost_to_go + self.tie_break
    }
}

/// The index of the cheapest of `candidates` (0 when there are none).
fn cheapest_index(candidates: &[Candidate]) -> usize {
    (0..candidates.len())
        .min_by(|&a, &b| candidates[a].cost().total_cmp(&candidates[b].cost()))
        .unwrap_or(0)
}

/// Cost of one stop step at step t, times N - t (m): far below any distance the modes make
/// in a sample (6.6 mm), it only breaks ties.
pub const IDLE_COST_M: f64 = 1e-4;

/// A tie-break against waiting: [`IDLE_COST_M`] (N - t) for every stop at step t. Sequences
/// with the same end can differ only in when the robot stands still (stop then spin, spin
/// then stop); without it the receding horizon can choose "stop first" at every sample and
/// the robot never moves.
pub fn idle_cost(sequence: &[usize]) -> f64 {
    let n = sequence.len();
    sequence
        .iter()
        .enumerate()
        .filter(|(_, &m)| m == STOP)
        .map(|(t, _)| IDLE_COST_M * (n - t) as f64)
        .sum()
}

/// A (robot pair, step) whose polygon rows are in the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairStep {
    /// Robots i < j.
    pub robots: (usize, usize),
    /// Step t (1..=N).
    pub step: usize,
    /// Facets kept: (facet index, its binary column, or `None` for a plain row).
    pub facets: Vec<(usize, Option<usize>)>,
    /// The radius the facets must clear (m).
    pub radius_m: f64,
}

/// The clashing candidates of one proximal robot pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairClashes {
    /// Robots i < j.
    pub robots: (usize, usize),
    /// Per candidate a of robot i, the candidates b of robot j whose positions break the
    /// pair's polygon at some step.
    pub of_first: Vec<Vec<usize>>,
}

/// The enumerated model of one sample, with the maps to read a solution.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceModel {
    /// The model.
    pub lp: LinearModel,
    /// Number of robots n.
    pub robots: usize,
    /// Horizon N.
    pub horizon: usize,
    /// Per robot, the candidates that have a column.
    pub candidates: Vec<Vec<Candidate>>,
    /// Per robot, the column of each kept candidate.
    pub columns: Vec<Vec<usize>>,
    /// Per robot and step, the (x, y) columns of its position, for robots in a proximal pair.
    pub position_columns: Vec<Option<Vec<[usize; 2]>>>,
    /// The pair polygons in the model.
    pub pair_steps: Vec<PairStep>,
    /// Sequences enumerated per robot.
    pub enumerated: usize,
    /// Sequences removed by obstacles, walls or the fixed facets (summed over robots).
    pub removed: usize,
    /// Sequences dropped as dominated (robots in no proximal pair) or off the shortlist.
    pub dominated: usize,
    /// Clashing candidate pairs (written as conflict rows with [`PairRows::Conflicts`]).
    pub conflicts: usize,
    /// Which candidates of each proximal pair clash.
    pub clashes: Vec<PairClashes>,
    /// A feasible value for every column: the MIP start.
    pub start: Vec<f64>,
    /// True when the start is every robot's cheapest candidate: it attains the bound of the
    /// relaxation without the pair rows, so it is optimal and no solver is needed.
    pub bound_attained: bool,
    /// The margin in force (m).
    pub margin_m: f64,
    /// Facets of the polygons, n_pol.
    pub n_pol: usize,
}

impl SequenceModel {
    /// Number of sequence binaries.
    pub fn sequence_binaries(&self) -> usize {
        self.columns.iter().map(Vec::len).sum()
    }

    /// The chosen candidate of each robot: its largest lambda.
    pub fn chosen(&self, x: &[f64]) -> Vec<usize> {
        self.columns
            .iter()
            .map(|cols| {
                (0..cols.len())
                    .max_by(|&a, &b| x[cols[a]].total_cmp(&x[cols[b]]))
                    .unwrap_or(0)
            })
            .collect()
    }

    /// The mode sequences of a solution.
    pub fn sequences(&self, x: &[f64]) -> Vec<Vec<usize>> {
        self.chosen(x)
            .iter()
            .enumerate()
            .map(|(i, &c)| self.candidates[i][c].sequence.clone())
            .collect()
    }

    /// Column values for one candidate per robot: lambdas, positions and, per pair step,
    /// the binary of the facet with the largest clearance.
    pub fn assignment(&self, chosen: &[usize]) -> Vec<f64> {
        let mut x = vec![0.0; self.lp.columns.len()];
        for (i, &c) in chosen.iter().enumerate() {
            x[self.columns[i][c]] = 1.0;
            if let Some(cols) = &self.position_columns[i] {
                for (t, xy) in cols.iter().enumerate() {
                    let p = self.candidates[i][c].poses[t];
                    x[xy[0]] = p.x_m;
                    x[xy[1]] = p.y_m;
                }
            }
        }
        let normals = facet_normals(self.n_pol);
        for ps in &self.pair_steps {
            let (i, j) = ps.robots;
            let pi = self.candidates[i][chosen[i]].poses[ps.step - 1];
            let pj = self.candidates[j][chosen[j]].poses[ps.step - 1];
            let d = [pi.x_m - pj.x_m, pi.y_m - pj.y_m];
            let best = ps
                .facets
                .iter()
                .filter_map(|&(k, z)| z.map(|z| (z, normals[k][0] * d[0] + normals[k][1] * d[1])))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((z, _)) = best {
                x[z] = 1.0;
            }
        }
        x
    }
}

/// Builds the enumerated MILP for one sample. `previous` is the last plan shifted by one
/// sample (the fixed facets are chosen on its rollout, and it is the first MIP start tried).
pub fn build_enumerated(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    settings: &MilpSettings,
) -> Result<SequenceModel> {
    build_enumerated_until(problem, previous, settings, None)?
        .ok_or_else(|| Error::Solver("a build without a deadline ran out of time".into()))
}

/// [`build_enumerated`] that gives up once `stop_at` has passed (checked between robots,
/// between robot pairs): `Ok(None)` then, and the caller falls back. This bounds the build
/// of a large, crowded fleet by the call's budget.
pub fn build_enumerated_until(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    settings: &MilpSettings,
    stop_at: Option<&crate::deadline::Deadline>,
) -> Result<Option<SequenceModel>> {
    let out_of_time = || stop_at.is_some_and(crate::deadline::Deadline::passed);
    settings.validate_for(problem.scene)?;
    problem.validate()?;
    let scene = problem.scene;
    let n = problem.robots();
    let horizon = settings.horizon;
    let m = scene.modes.len();
    let block_of_step = settings.block_of_step();
    if let Some(prev) = previous {
        if prev.len() != n
            || prev
                .iter()
                .any(|s| s.len() != horizon || s.iter().any(|&k| k >= m))
        {
            return Err(Error::invalid(
                "last_trajectory",
                format!("needs {n} sequences of {horizon} mode indices below {m}"),
            ));
        }
    }
    let mut sequences = blocked_sequences(m, &block_of_step);
    if settings.one_switch_sequences {
        add_one_switch_sequences(&mut sequences, m, &block_of_step);
    }
    let r = scene.robot.radius_m;
    let dt = scene.sample_time_s;
    let iw = scene.robot.inter_wheel_m;
    let v_max = scene.modes.max_speed_mps(iw);
    let w_max = scene.modes.max_turn_radps(iw);
    let margin = settings.margin_for(dt, v_max);
    let normals = facet_normals(settings.n_pol);
    let dot = |h: &[f64; 2], a: &Point, b: &Point| h[0] * (a.x_m - b.x_m) + h[1] * (a.y_m - b.y_m);
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let previous_rollouts: Option<Vec<Vec<Pose>>> = previous.map(|prev| {
        prev.iter()
            .zip(problem.poses)
            .map(|(s, p)| scene.modes.rollout(p, s, iw, dt))
            .collect()
    });
    // where the fixed facets are chosen: the last trajectory, else standing still
    let nominal = |i: usize, t: usize| -> Point {
        previous_rollouts
            .as_ref()
            .map_or(now[i], |r| r[i][t].point())
    };
    let inflate = r + margin;

    // per mode: (T v, T omega, cos T omega, sin T omega), so that rollouts need no trigonometry
    let steps: Vec<[f64; 4]> = scene
        .modes
        .unicycles(iw)
        .iter()
        .map(|u| {
            let turn = dt * u.omega_radps;
            [dt * u.v_mps, turn, turn.cos(), turn.sin()]
        })
        .collect();
    // proximal robot pairs
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .filter(|&(i, j)| now[i].distance(&now[j]) < settings.proximity_radius_m)
        .collect();
    let mut paired = vec![false; n];
    for &(i, j) in &pairs {
        paired[i] = true;
        paired[j] = true;
    }
    let ctg = CostToGo {
        distance_scale: settings.distance_scale(),
        heading_scale: settings.terminal_heading_scale,
        inflate_m: inflate,
        n_pol: settings.n_pol,
        v_max_mps: v_max,
        w_max_radps: w_max,
        sample_time_s: dt,
    };
    let pair_radius = 2.0 * r + margin;
    let obstacle_rule = KeepRule::obstacles(settings);
    let pair_rule = KeepRule::pairs(settings);
    // The way round another robot: `way_around` grows the circle of radius
    // `pair_way_round_m + inflate` to its n_pol-gon's circumradius. For a pair kept by a
    // polygon (one fixed facet, or any facet) the circle is that polygon's circumradius, so
    // the berth is one corner factor wider still than the polygon's corners
    // (`docs/decisions.md`, "The berth round another robot").
    let pair_way_round_m = match pair_rule {
        KeepRule::Circle => pair_radius,
        KeepRule::Polygon | KeepRule::FixedFacet => {
            crate::geometry::circumradius(pair_radius, settings.n_pol)
        }
    } - inflate;
    let mut candidates: Vec<Vec<Candidate>> = Vec::with_capacity(n);
    let mut removed = 0;
    let mut unpaired_dominated = 0;
    let mut poses: Vec<Pose> = Vec::with_capacity(horizon);
    for i in 0..n {
        if out_of_time() {
            return Ok(None);
        }
        let pose = problem.poses[i];
        let rf = problem.references[i];
        let standing = robot_clearance(scene, &now, i);
        let proximal: Vec<usize> = (0..scene.obstacles.len())
            .filter(|&j| {
                now[i].distance(&scene.obstacles[j].centre()) < settings.proximity_radius_m
            })
            .collect();
        // what each proximal obstacle requires
        let keeps: Vec<(Point, Keep)> = proximal
            .iter()
            .map(|&j| {
                let o = &scene.obstacles[j];
                let c = o.centre();
                let keep = Keep::new(
                    obstacle_rule,
                    horizon,
                    &normals,
                    r + o.radius_m + margin,
                    diff(&now[i], &c),
                    |t| diff(&nominal(i, t), &c),
                );
                (c, keep)
            })
            .collect();
        // the way to the reference goes round the obstacles and the other robots as they
        // stand (see `pair_way_round_m`)
        let around: Vec<crate::geometry::Circle> = (0..n)
            .filter(|&j| j != i)
            .map(|j| crate::geometry::Circle::new(now[j].x_m, now[j].y_m, pair_way_round_m))
            .collect();
        let mut kept: Vec<Candidate> = Vec::new();
        let mut feasible = 0usize;
        for (k, seq) in sequences.iter().enumerate() {
            if k % 16 == 15 && out_of_time() {
                return Ok(None);
            }
            fast_rollout(&pose, seq, &steps, &mut poses);
            let clear = keeps.iter().all(|(c, keep)| {
                poses
                    .iter()
                    .enumerate()
                    .all(|(t, p)| keep.holds(&normals, t, diff(&p.point(), c)))
            });
            if !clear || !keeps_obstacles_and_walls(problem, i, &poses, &standing) {
                removed += 1;
                continue;
            }
            let stage_cost: f64 = poses.iter().map(|p| p.point().distance(&rf)).sum();
            let end = poses.last().copied().unwrap_or(pose);
            let cost_to_go = ctg.eval(&scene.obstacles, &around, &end, &rf);
            let tie_break = idle_cost(seq);
            feasible += 1;
            // a robot in no pair keeps its cheapest candidate alone (the others are dominated):
            // only an improvement is copied
            if !paired[i]
                && kept
                    .first()
                    .is_some_and(|b| b.cost() <= stage_cost + cost_to_go + tie_break)
            {
                continue;
            }
            let candidate = Candidate {
                sequence: seq.clone(),
                poses: poses.clone(),
                stage_cost,
                cost_to_go,
                tie_break,
            };
            if paired[i] {
                kept.push(candidate);
            } else {
                kept = vec![candidate];
            }
        }
        if !paired[i] {
            unpaired_dominated += feasible.saturating_sub(1);
        }
        candidates.push(kept);
    }

    let mut dominated = unpaired_dominated;
    let stop = vec![STOP; horizon];
    for i in 0..n {
        let before = candidates[i].len();
        let limit = if paired[i] {
            settings.candidates_per_robot
        } else {
            1
        };
        if before > limit {
            let previous_seq = previous.map(|p| p[i].as_slice());
            candidates[i] = shortlist(
                std::mem::take(&mut candidates[i]),
                limit,
                &stop,
                previous_seq,
            );
            dominated += before - candidates[i].len();
        }
    }

    let mut lp = LinearModel::default();
    let columns: Vec<Vec<usize>> = candidates
        .iter()
        .map(|cands| {
            cands
                .iter()
                .map(|c| lp.add_column(0.0, 1.0, true, c.cost()))
                .collect()
        })
        .collect();
    for cols in &columns {
        lp.add_row(
            RowKind::ModeChoice,
            cols.iter().map(|&c| (c, 1.0)).collect(),
            1.0,
            1.0,
        );
    }
    let mut position_columns: Vec<Option<Vec<[usize; 2]>>> = vec![None; n];
    let mut pair_steps = Vec::new();
    let mut conflicts = 0;
    // what each pair keeps, and per candidate a of robot i the candidates b of robot j it
    // clashes with
    let pair_keeps: Vec<Keep> = pairs
        .iter()
        .map(|&(i, j)| {
            Keep::new(
                pair_rule,
                horizon,
                &normals,
                pair_radius,
                diff(&now[i], &now[j]),
                |t| diff(&nominal(i, t), &nominal(j, t)),
            )
        })
        .collect();
    let mut clashes: Vec<PairClashes> = Vec::with_capacity(pairs.len());
    for (&(i, j), keep) in pairs.iter().zip(&pair_keeps) {
        if out_of_time() {
            return Ok(None);
        }
        let of_first: Vec<Vec<usize>> = candidates[i]
            .iter()
            .map(|ca| {
                (0..candidates[j].len())
                    .filter(|&b| {
                        let cb = &candidates[j][b];
                        ca.poses
                            .iter()
                            .zip(&cb.poses)
                            .enumerate()
                            .any(|(t, (pa, pb))| {
                                !keep.holds(&normals, t, diff(&pa.point(), &pb.point()))
                            })
                    })
                    .collect()
            })
            .collect();
        conflicts += of_first.iter().map(Vec::len).sum::<usize>();
        clashes.push(PairClashes {
            robots: (i, j),
            of_first,
        });
    }
    if out_of_time() {
        return Ok(None);
    }
    match settings.pair_rows {
        PairRows::Conflicts => {
            for pc in &clashes {
                let (i, j) = pc.robots;
                for (a, bs) in pc.of_first.iter().enumerate() {
                    if !bs.is_empty() {
                        let mut terms = vec![(columns[i][a], 1.0)];
                        terms.extend(bs.iter().map(|&b| (columns[j][b], 1.0)));
                        lp.add_row(RowKind::RobotPair, terms, f64::NEG_INFINITY, 1.0);
                    }
                }
            }
        }
        PairRows::Facets => {
            // positions of paired robots: p_{i,t} - sum_s lambda_{i,s} p_{i,s,t} = 0
            for i in (0..n).filter(|&i| paired[i]) {
                let mut cols = Vec::with_capacity(horizon);
                for t in 0..horizon {
                    let mut xy = [0; 2];
                    for (axis, slot) in xy.iter_mut().enumerate() {
                        let coord = |c: &Candidate| {
                            if axis == 0 {
                                c.poses[t].x_m
                            } else {
                                c.poses[t].y_m
                            }
                        };
                        let lo = candidates[i]
                            .iter()
                            .map(coord)
                            .fold(f64::INFINITY, f64::min);
                        let hi = candidates[i]
                            .iter()
                            .map(coord)
                            .fold(f64::NEG_INFINITY, f64::max);
                        let col = lp.add_column(lo, hi, false, 0.0);
                        let mut terms = vec![(col, 1.0)];
                        terms.extend(
                            candidates[i]
                                .iter()
                                .zip(&columns[i])
                                .map(|(c, &l)| (l, -coord(c))),
                        );
                        lp.add_row(RowKind::RobotPair, terms, 0.0, 0.0);
                        *slot = col;
                    }
                    cols.push(xy);
                }
                position_columns[i] = Some(cols);
            }
            for (&(i, j), keep) in pairs.iter().zip(&pair_keeps) {
                let (Some(ci), Some(cj)) = (&position_columns[i], &position_columns[j]) else {
                    continue;
                };
                let radius = pair_radius;
                for t in 0..horizon {
                    // extreme values of h . (p_i - p_j) over the candidates
                    let range = |h: &[f64; 2]| {
                        let proj = |c: &Candidate| h[0] * c.poses[t].x_m + h[1] * c.poses[t].y_m;
                        let (ilo, ihi) = extremes(candidates[i].iter().map(proj));
                        let (jlo, jhi) = extremes(candidates[j].iter().map(proj));
                        (ilo - jhi, ihi - jlo)
                    };
                    let best_now = normals
                        .iter()
                        .map(|h| dot(h, &now[i], &now[j]))
                        .fold(f64::NEG_INFINITY, f64::max);
                    let (facets, r_eff) = match settings.facets {
                        FacetStrategy::Disjunctive => {
                            let r_eff = radius.min(best_now);
                            if normals.iter().any(|h| range(h).0 >= r_eff) {
                                continue; // one facet holds for every pair of candidates
                            }
                            let f: Vec<usize> = (0..normals.len())
                                .filter(|&k| range(&normals[k]).1 >= r_eff)
                                .collect();
                            (f, r_eff)
                        }
                        FacetStrategy::Fixed => {
                            // the facet of (14b) the clash test used (`fixed-facet` pairs are
                            // always kept by their fixed facet)
                            let Some((k, r_eff)) = keep.fixed_facet(t) else {
                                continue;
                            };
                            if range(&normals[k]).0 >= r_eff {
                                continue;
                            }
                            (vec![k], r_eff)
                        }
                    };
                    let single = facets.len() == 1;
                    let mut kept = Vec::new();
                    let mut binaries = Vec::new();
                    for &k in &facets {
                        let h = normals[k];
                        let terms = vec![
                            (ci[t][0], h[0]),
                            (ci[t][1], h[1]),
                            (cj[t][0], -h[0]),
                            (cj[t][1], -h[1]),
                        ];
                        if single {
                            lp.add_row(RowKind::RobotPair, terms, r_eff, f64::INFINITY);
                            kept.push((k, None));
                        } else {
                            // h . d >= r_eff - M (1 - z), M = r_eff - (smallest h . d)
                            let big_m = r_eff - range(&h).0;
                            let z = lp.add_binary();
                            binaries.push((z, 1.0));
                            let mut terms = terms;
                            terms.push((z, -big_m));
                            lp.add_row(RowKind::RobotPair, terms, r_eff - big_m, f64::INFINITY);
                            kept.push((k, Some(z)));
                        }
                    }
                    if !single {
                        lp.add_row(RowKind::Disjunction, binaries, 1.0, f64::INFINITY);
                    }
                    pair_steps.push(PairStep {
                        robots: (i, j),
                        step: t + 1,
                        facets: kept,
                        radius_m: r_eff,
                    });
                }
            }
        }
    }
    let mut model = SequenceModel {
        lp,
        robots: n,
        horizon,
        candidates,
        columns,
        position_columns,
        pair_steps,
        enumerated: sequences.len(),
        conflicts,
        clashes,
        removed,
        dominated,
        start: Vec::new(),
        bound_attained: false,
        margin_m: margin,
        n_pol: settings.n_pol,
    };
    if out_of_time() {
        return Ok(None);
    }
    (model.start, model.bound_attained) = start_values(&model, previous);
    Ok(Some(model))
}

/// The MIP start: the cheapest candidate of every robot when that is feasible (then it is the
/// optimum), else the shifted previous plan, else all-stop (always feasible).
fn start_values(model: &SequenceModel, previous: Option<&[Vec<usize>]>) -> (Vec<f64>, bool) {
    let cheapest: Vec<usize> = model.candidates.iter().map(|c| cheapest_index(c)).collect();
    let find = |i: usize, seq: &[usize]| model.candidates[i].iter().position(|c| c.sequence == seq);
    let previous_choice: Option<Vec<usize>> =
        previous.and_then(|p| p.iter().enumerate().map(|(i, s)| find(i, s)).collect());
    let stop: Option<Vec<usize>> = (0..model.robots)
        .map(|i| {
            if model.candidates[i].len() == 1 {
                Some(0)
            } else {
                find(i, &vec![STOP; model.horizon])
            }
        })
        .collect();
    let repaired = prioritised(model, &cheapest);
    for (k, choice) in [Some(cheapest), repaired, previous_choice, stop]
        .into_iter()
        .enumerate()
    {
        let Some(choice) = choice else { continue };
        let x = model.assignment(&choice);
        if model.lp.max_violation(&x) <= 1e-9 {
            return (x, k == 0);
        }
    }
    (model.assignment(&vec![0; model.robots]), false)
}

/// The rollout of (7), the heading's cosine and sine carried by rotation.
fn fast_rollout(start: &Pose, sequence: &[usize], steps: &[[f64; 4]], out: &mut Vec<Pose>) {
    let (mut x, mut y, mut th) = (start.x_m, start.y_m, start.theta_rad);
    let (mut s, mut c) = th.sin_cos();
    out.clear();
    out.extend(sequence.iter().map(|&k| {
        let [dv, dth, cw, sw] = steps[k];
        x += dv * c;
        y += dv * s;
        th += dth;
        (c, s) = (c * cw - s * sw, s * cw + c * sw);
        Pose::new(x, y, th)
    }));
}

/// The `limit` cheapest candidates, and for a robot in a pair (`limit` > 1) also the cheapest
/// of every first mode (so that every way of starting stays open), all-stop and the shifted
/// previous plan. In cost order.
fn shortlist(
    mut candidates: Vec<Candidate>,
    limit: usize,
    stop: &[usize],
    previous: Option<&[usize]>,
) -> Vec<Candidate> {
    if limit <= 1 {
        let best = cheapest_index(&candidates);
        candidates.swap(0, best);
        candidates.truncate(1);
        return candidates;
    }
    candidates.sort_unstable_by(|a, b| a.cost().total_cmp(&b.cost()));
    let mut first_modes_seen = std::collections::HashSet::new();
    let mut keep = Vec::with_capacity(limit + 8);
    for (k, c) in candidates.into_iter().enumerate() {
        let first = c.sequence.first().copied();
        let new_first_mode = first_modes_seen.insert(first);
        let wanted = k < limit
            || new_first_mode
            || c.sequence == stop
            || previous == Some(c.sequence.as_slice());
        if wanted {
            keep.push(c);
        }
    }
    keep
}

/// True when candidate `a` of robot `i` clashes with no robot's choice in `choice`
/// (robots marked `None` are not placed yet).
fn compatible(model: &SequenceModel, choice: &[Option<usize>], i: usize, a: usize) -> bool {
    model.clashes.iter().all(|pc| {
        let (p, q) = pc.robots;
        if p == i {
            choice[q].is_none_or(|b| !pc.of_first[a].contains(&b))
        } else if q == i {
            choice[p].is_none_or(|b| !pc.of_first[b].contains(&a))
        } else {
            true
        }
    })
}

/// Prioritised planning: robots in order of how much they lose by giving way (the gap
/// between their two cheapest candidates, largest first) each take their cheapest candidate
/// compatible with those placed before. A feasible MIP start, usually within a few percent
/// of the optimum; `None` when some robot finds nothing compatible.
fn prioritised(model: &SequenceModel, cheapest: &[usize]) -> Option<Vec<usize>> {
    let n = model.robots;
    let by_cost: Vec<Vec<usize>> = model
        .candidates
        .iter()
        .map(|c| {
            let mut idx: Vec<usize> = (0..c.len()).collect();
            idx.sort_unstable_by(|&a, &b| c[a].cost().total_cmp(&c[b].cost()));
            idx
        })
        .collect();
    let regret = |i: usize| -> f64 {
        let c = &model.candidates[i];
        match by_cost[i].as_slice() {
            [a, b, ..] => c[*b].cost() - c[*a].cost(),
            _ => f64::INFINITY,
        }
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| regret(b).total_cmp(&regret(a)));
    let mut choice: Vec<Option<usize>> = vec![None; n];
    for &i in &order {
        let first_fit = by_cost[i]
            .iter()
            .copied()
            .find(|&a| compatible(model, &choice, i, a))?;
        choice[i] = Some(first_fit);
    }
    let choice: Vec<usize> = choice.into_iter().map(|c| c.unwrap_or(0)).collect();
    (choice != cheapest).then_some(choice)
}

fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// True when robot `i` moving along `poses` keeps the exact check's clearances from the
/// obstacles' true circles (on the segments between samples) and the walls.
fn keeps_obstacles_and_walls(
    problem: &Problem<'_>,
    i: usize,
    poses: &[Pose],
    standing: &Clearance,
) -> bool {
    let scene = problem.scene;
    let r = scene.robot.radius_m;
    let need_obstacle = CHECK_TOLERANCE_M.min(standing.obstacle_m);
    let need_wall = CHECK_TOLERANCE_M.min(standing.arena_m);
    let start = problem.poses[i].point();
    let reach = poses
        .iter()
        .map(|p| p.point().distance(&start))
        .fold(0.0, f64::max);
    let near: Vec<&crate::geometry::Circle> = scene
        .obstacles
        .iter()
        .filter(|o| start.distance(&o.centre()) - r - o.radius_m - reach < need_obstacle)
        .collect();
    let mut prev = start;
    for p in poses {
        let q = p.point();
        if scene.arena.clearance(&q, r) < need_wall {
            return false;
        }
        if near.iter().any(|o| {
            segment_point_distance(&prev, &q, &o.centre()) - r - o.radius_m < need_obstacle
        }) {
            return false;
        }
        prev = q;
    }
    true
}
