//! Every robot's feasible candidates: each sequence rolled out exactly, tested against the
//! proximal obstacles, the walls and the segments between samples, and priced.

use super::aim::{aim_of, Aim};
use super::keep::Keep;
use super::model::Candidate;
use super::open::Open;
use super::sample::Sample;
use super::start::shortlist;
use super::ways_out::{ways_out, wishes};
use crate::agents::{
    agents_within, escape_shortfall_m, keeps_agents, path_shortfall_m, MovingAgent, WaysOn,
};
use crate::check::CHECK_TOLERANCE_M;
use crate::geometry::{segment_point_distance, Circle};
use crate::milp::prepared::{place, Prepared};
use crate::model::{Point, Pose};
use crate::modes::STOP;
use crate::polygon::Polygon;
use crate::problem::{robot_clearance, Clearance, Problem};
use crate::sequences::{stage_cost, tie_break};

/// The candidates of every robot after the shortlist, with the counts of the sequences
/// removed (obstacles, walls, fixed facets) and dropped (dominated or off the shortlist).
pub(crate) struct Generated {
    pub candidates: Vec<Vec<Candidate>>,
    pub removed: usize,
    pub dominated: usize,
}

/// Every robot's candidates; `None` when `out_of_time` says so first. `keeps`: what each
/// proximal pair keeps, in the order of `sample.pairs`.
pub(crate) fn generate(
    sample: &Sample<'_>,
    keeps: &[Keep],
    previous: Option<&[Vec<usize>]>,
    out_of_time: &dyn Fn() -> bool,
) -> Option<Generated> {
    let n = sample.problem.robots();
    let mut out = Generated {
        candidates: Vec::with_capacity(n),
        removed: 0,
        dominated: 0,
    };
    for i in 0..n {
        if out_of_time() {
            return None;
        }
        let aim = aim_of(sample, i);
        let (kept, removed, dominated) = robot_candidates(sample, i, &aim, out_of_time)?;
        out.candidates.push(kept);
        out.removed += removed;
        out.dominated += dominated;
    }
    let stop = vec![STOP; sample.horizon()];
    let wishes = wishes(sample, &out.candidates);
    for i in 0..n {
        let before = out.candidates[i].len();
        let limit = if sample.paired[i] {
            sample.settings.candidates_per_robot
        } else {
            1
        };
        if before > limit {
            let previous_seq = previous.map(|p| p[i].as_slice());
            let mut all = std::mem::take(&mut out.candidates[i]);
            all.sort_unstable_by(|a, b| a.cost().total_cmp(&b.cost()));
            let also = ways_out(sample, keeps, i, &all, &wishes);
            out.candidates[i] = shortlist(all, &also, limit, &stop, previous_seq);
            out.dominated += before - out.candidates[i].len();
        }
    }
    Some(out)
}

/// What each obstacle within r_prx of robot `i` requires of it.
fn obstacle_keeps(sample: &Sample<'_>, i: usize) -> Vec<(Point, Keep)> {
    let scene = sample.problem.scene;
    let prepared = sample.prepared;
    let r = scene.robot.radius_m;
    let proximity = prepared.settings().proximity_radius_m;
    scene
        .obstacles
        .iter()
        .filter(|o| sample.now[i].distance(&o.centre()) < proximity)
        .map(|o| {
            let c = o.centre();
            let keep = Keep::new(
                sample.obstacle_rule,
                sample.horizon(),
                &prepared.normals,
                r + o.radius_m + prepared.margin_m,
                sample.now[i] - c,
                |t| sample.nominal(i, t) - c,
            );
            (c, keep)
        })
        .collect()
}

/// Robot `i`'s feasible candidates (only the cheapest for a robot in no pair: the others are
/// dominated), with how many were removed and dominated; `None` out of time.
fn robot_candidates(
    sample: &Sample<'_>,
    i: usize,
    aim: &Aim,
    out_of_time: &dyn Fn() -> bool,
) -> Option<(Vec<Candidate>, usize, usize)> {
    let problem = &sample.problem;
    let scene = problem.scene;
    let prepared = sample.prepared;
    let (pose, rf) = (problem.poses[i], problem.references[i]);
    let standing = robot_clearance(scene, &sample.now, i);
    let horizon_s = sample.horizon() as f64 * scene.sample_time_s;
    let near = Near::of(problem, i, prepared.reach_m, horizon_s, &standing);
    let keeps = obstacle_keeps(sample, i);
    let priced = priced_agents(sample, i);
    let open = Open::of(
        scene,
        &sample.now,
        sample.others,
        i,
        prepared.reach_m,
        ways_on_m(sample),
    );
    let mut kept: Vec<Candidate> = Vec::new();
    let (mut removed, mut feasible) = (0usize, 0usize);
    let mut poses: Vec<Pose> = Vec::with_capacity(sample.horizon());
    let turned = pose.theta_rad.sin_cos();
    // the positions along a candidate, for the moving agents' checks (none without agents)
    let mut positions: Vec<Point> = Vec::with_capacity(sample.horizon());
    for (k, seq) in prepared.sequences.iter().enumerate() {
        if k % 16 == 15 && out_of_time() {
            return None;
        }
        place(&pose, turned, &prepared.origin_rollouts[k], &mut poses);
        let clear = keeps.iter().all(|(c, keep)| {
            poses
                .iter()
                .enumerate()
                .all(|(t, p)| keep.holds(&prepared.normals, t, p.point() - *c))
        });
        positions.clear();
        if !problem.agents.is_empty() {
            positions.extend(poses.iter().map(Pose::point));
        }
        if !clear || !near.keeps_obstacles_and_walls(&poses) || !near.keeps_agents(&positions) {
            removed += 1;
            continue;
        }
        let mut stage_cost = stage_cost(&sample.now[i], &poses, &rf, sample.settings.cost_from_now);
        let tie_break = if sample.settings.tie_break {
            tie_break(seq)
        } else {
            0.0
        };
        feasible += 1;
        // a robot in no pair keeps its cheapest candidate alone: only an improvement is
        // copied, and a cost-to-go (never negative) cannot make a dearer one cheaper
        let paired = sample.paired[i];
        let beaten = |cost: f64| !paired && kept.first().is_some_and(|b| b.cost() <= cost);
        if beaten(stage_cost + tie_break) {
            continue;
        }
        stage_cost += agent_cost(problem, prepared, &priced, &open, &positions, &poses);
        if beaten(stage_cost + tie_break) {
            continue;
        }
        let end = poses.last().copied().unwrap_or(pose);
        let cost_to_go = sample.cost_to_go.eval_from(
            &aim.blockers,
            &end,
            &aim.target,
            aim.rest_m,
            aim.bearing_rad,
        );
        if beaten(stage_cost + cost_to_go + tie_break) {
            continue;
        }
        let candidate = Candidate {
            sequence: seq.clone(),
            poses: poses.clone(),
            stage_cost,
            cost_to_go,
            tie_break,
        };
        if paired {
            kept.push(candidate);
        } else {
            kept = vec![candidate];
        }
    }
    let dominated = if sample.paired[i] {
        0
    } else {
        feasible.saturating_sub(1)
    };
    Some((kept, removed, dominated))
}

/// How far the straight way on from a candidate's end runs at most: the robot's speed over
/// the horizon's reach kept for the ways' look-ahead (m; 0 with no agents or no escape price).
fn ways_on_m(sample: &Sample<'_>) -> f64 {
    let (problem, prepared) = (&sample.problem, sample.prepared);
    let s = prepared.settings();
    if problem.agents.is_empty() || s.agent_escape_cost_per_m <= 0.0 {
        return 0.0;
    }
    let horizon_s = sample.horizon() as f64 * problem.scene.sample_time_s;
    prepared.reach_m / horizon_s * s.agent_escape_s
}

/// The moving agents that can cost a robot anything ([`agent_cost`]), for each price.
struct Priced {
    /// Those the path price can see.
    path: Vec<MovingAgent>,
    /// Those the ways on can meet.
    escape: Vec<MovingAgent>,
}

/// The moving agents that can cost robot `i` anything, found once for all its candidates:
/// those whose discs, grown at the prices' rate over the horizon and a price's look-ahead,
/// come within reach of a robot that stays within the horizon's reach of where it stands
/// (and, for the ways on, then drives on for as far as they run). The others fall short of
/// nothing wherever the robot goes, so pricing these alone costs the same.
fn priced_agents(sample: &Sample<'_>, i: usize) -> Priced {
    let (problem, prepared) = (&sample.problem, sample.prepared);
    let s = prepared.settings();
    let horizon_s = sample.horizon() as f64 * problem.scene.sample_time_s;
    let within = |lookahead_s: f64, reach_m: f64| {
        agents_within(
            problem.agents,
            problem.scene.robot.radius_m + prepared.margin_m,
            s.agent_price_growth_mps,
            horizon_s + lookahead_s,
            &sample.now[i],
            reach_m,
            // a hair over nothing: an agent on the bound is priced, never dropped by rounding
            1e-9,
        )
    };
    if problem.agents.is_empty() {
        return Priced {
            path: Vec::new(),
            escape: Vec::new(),
        };
    }
    Priced {
        path: within(s.agent_lookahead_s, prepared.reach_m),
        // the ways' discs grow for at most the path's look-ahead
        escape: within(
            s.agent_escape_s.max(s.agent_lookahead_s),
            prepared.reach_m + ways_on_m(sample),
        ),
    }
}

/// What a robot at `positions`, ending at the last of `poses`, pays for standing in the way
/// of the moving agents (those `priced` keeps): the MILP settings' cost per metre times
/// [`path_shortfall_m`] over their look-ahead, and their escape cost per metre times
/// [`escape_shortfall_m`] at the end, its straight way on as far as `open` says.
fn agent_cost(
    problem: &Problem<'_>,
    prepared: &Prepared,
    priced: &Priced,
    open: &Open<'_>,
    positions: &[Point],
    poses: &[Pose],
) -> f64 {
    let s = prepared.settings();
    if priced.path.is_empty() && priced.escape.is_empty() {
        return 0.0;
    }
    let scene = problem.scene;
    let radius_m = scene.robot.radius_m + prepared.margin_m;
    let mut cost = 0.0;
    if s.agent_cost_per_m > 0.0 {
        cost += s.agent_cost_per_m
            * path_shortfall_m(
                &priced.path,
                radius_m,
                s.agent_price_growth_mps,
                scene.sample_time_s,
                s.agent_lookahead_s,
                positions,
            );
    }
    if let (Some(end), true) = (poses.last(), s.agent_escape_cost_per_m > 0.0) {
        let at_s = poses.len() as f64 * scene.sample_time_s;
        let ways = WaysOn {
            radius_m,
            growth_mps: s.agent_price_growth_mps,
            growth_for_s: s.agent_lookahead_s,
            at_s,
            ahead_s: s.agent_escape_s,
            speed_mps: prepared.reach_m / at_s,
        };
        cost += s.agent_escape_cost_per_m
            * escape_shortfall_m(&priced.escape, &ways, end, || open.ahead_m(end));
    }
    cost
}

/// What robot `i` could meet within its reach over the horizon, found once for all its
/// sequences: the circles and polygons it could come within the exact check's clearance of,
/// and the agents ([`agents_within`]). Testing these alone decides what testing everything
/// does.
struct Near<'a> {
    problem: &'a Problem<'a>,
    start: Point,
    circles: Vec<&'a Circle>,
    polygons: Vec<&'a Polygon>,
    agents: Vec<MovingAgent>,
    need_obstacle_m: f64,
    need_wall_m: f64,
}

impl<'a> Near<'a> {
    /// What robot `i`, standing at `standing` from everything and moving at most `reach_m`
    /// over `horizon_s`, could meet.
    fn of(
        problem: &'a Problem<'a>,
        i: usize,
        reach_m: f64,
        horizon_s: f64,
        standing: &Clearance,
    ) -> Self {
        let scene = problem.scene;
        let r = scene.robot.radius_m;
        let start = problem.poses[i].point();
        let need_obstacle_m = CHECK_TOLERANCE_M.min(standing.obstacle_m);
        Near {
            problem,
            start,
            circles: scene
                .obstacles
                .iter()
                .filter(|o| {
                    start.distance(&o.centre()) - r - o.radius_m - reach_m < need_obstacle_m
                })
                .collect(),
            polygons: scene
                .polygons
                .iter()
                .filter(|p| p.signed_distance(&start) - r - reach_m < need_obstacle_m)
                .collect(),
            agents: agents_within(
                problem.agents,
                r,
                scene.agent_growth_mps,
                horizon_s,
                &start,
                reach_m,
                CHECK_TOLERANCE_M,
            ),
            need_obstacle_m,
            need_wall_m: CHECK_TOLERANCE_M.min(standing.arena_m),
        }
    }

    /// True when the robot moving along `poses` keeps the exact check's clearances from the
    /// obstacles' true circles and polygons (on the segments between samples) and the walls.
    fn keeps_obstacles_and_walls(&self, poses: &[Pose]) -> bool {
        let scene = self.problem.scene;
        let r = scene.robot.radius_m;
        let need = self.need_obstacle_m;
        let mut prev = self.start;
        for p in poses {
            let q = p.point();
            if scene.arena.clearance(&q, r) < self.need_wall_m
                || self
                    .circles
                    .iter()
                    .any(|o| segment_point_distance(&prev, &q, &o.centre()) - r - o.radius_m < need)
                || self
                    .polygons
                    .iter()
                    .any(|o| o.segment_nearer(&prev, &q, r, need))
            {
                return false;
            }
            prev = q;
        }
        true
    }

    /// True when the robot at `positions` keeps clear of the moving agents' predictions
    /// ([`keeps_agents`] with the exact check's tolerance).
    fn keeps_agents(&self, positions: &[Point]) -> bool {
        let scene = self.problem.scene;
        keeps_agents(
            &self.agents,
            scene.robot.radius_m,
            scene.agent_growth_mps,
            scene.sample_time_s,
            &self.start,
            positions,
            CHECK_TOLERANCE_M,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checked::Settings;
    use crate::milp::{FacetStrategy, MilpSettings};
    use crate::problem::polygons_clearance;

    /// The exact check's clearances tested against every circle, polygon and agent.
    fn keeps_everything(problem: &Problem<'_>, poses: &[Pose], standing: &Clearance) -> bool {
        let scene = problem.scene;
        let r = scene.robot.radius_m;
        let need_obstacle = CHECK_TOLERANCE_M.min(standing.obstacle_m);
        let start = problem.poses[0].point();
        let mut prev = start;
        for p in poses {
            let q = p.point();
            if scene.arena.clearance(&q, r) < CHECK_TOLERANCE_M.min(standing.arena_m)
                || scene.obstacles.iter().any(|o| {
                    segment_point_distance(&prev, &q, &o.centre()) - r - o.radius_m < need_obstacle
                })
                || polygons_clearance(scene, &prev, &q) < need_obstacle
            {
                return false;
            }
            prev = q;
        }
        let positions: Vec<Point> = poses.iter().map(Pose::point).collect();
        keeps_agents(
            problem.agents,
            r,
            scene.agent_growth_mps,
            scene.sample_time_s,
            &start,
            &positions,
            CHECK_TOLERANCE_M,
        )
    }

    fn walker(x_m: f64, y_m: f64, vx_mps: f64, vy_mps: f64) -> MovingAgent {
        MovingAgent {
            id: String::new(),
            x_m,
            y_m,
            vx_mps,
            vy_mps,
            radius_m: 0.08,
        }
    }

    /// Three walkers about the walled scene's middle, crossing it at different speeds.
    fn walkers() -> Vec<MovingAgent> {
        vec![
            walker(0.0, -0.2, 0.25, 0.0),
            walker(-0.8, 0.2, 0.0, -0.2),
            walker(0.8, -0.5, -0.1, 0.1),
        ]
    }

    /// The default settings prepared for `scene`.
    fn prepared_for(scene: &crate::problem::Scene) -> Prepared {
        Prepared::new(
            &MilpSettings::default().checked().expect("valid"),
            FacetStrategy::Disjunctive,
            scene,
        )
        .expect("prepared")
    }

    #[test]
    fn what_is_near_a_robot_decides_what_testing_everything_does() {
        let scene = super::super::walled_scene();
        let agents = walkers();
        let prepared = prepared_for(&scene);
        let horizon_s = prepared.sequences[0].len() as f64 * scene.sample_time_s;
        let (mut kept, mut removed, mut skipped) = (0usize, 0usize, 0usize);
        let mut poses = Vec::new();
        for step_x in 0..26 {
            for step_y in 0..20 {
                let (x, y) = (-0.9 + 0.07 * step_x as f64, -0.65 + 0.07 * step_y as f64);
                let theta = 0.9 * (step_x + 3 * step_y) as f64;
                let start = [Pose::new(x, y, theta)];
                let problem = Problem {
                    scene: &scene,
                    poses: &start,
                    references: &[Point::new(0.0, 0.0)],
                    agents: &agents,
                };
                let standing = robot_clearance(&scene, &[start[0].point()], 0);
                let near = Near::of(&problem, 0, prepared.reach_m, horizon_s, &standing);
                skipped += scene.obstacles.len() - near.circles.len() + scene.polygons.len()
                    - near.polygons.len()
                    + agents.len()
                    - near.agents.len();
                for origin in &prepared.origin_rollouts {
                    place(&start[0], start[0].theta_rad.sin_cos(), origin, &mut poses);
                    let positions: Vec<Point> = poses.iter().map(Pose::point).collect();
                    let by_near =
                        near.keeps_obstacles_and_walls(&poses) && near.keeps_agents(&positions);
                    assert_eq!(
                        by_near,
                        keeps_everything(&problem, &poses, &standing),
                        "from {:?} along {poses:?}",
                        start[0]
                    );
                    if by_near {
                        kept += 1;
                    } else {
                        removed += 1;
                    }
                }
            }
        }
        // the grid meets every kind of outcome, and leaves most things out of most robots' way
        assert!(
            kept > 1000 && removed > 1000,
            "{kept} kept, {removed} removed"
        );
        assert!(skipped > 1000, "{skipped} left out");
    }

    #[test]
    fn the_agents_priced_cost_what_all_of_them_cost() {
        let scene = super::super::walled_scene();
        // with two more, one far and slow, one fast from a corner
        let mut agents = walkers();
        agents.extend([walker(1.4, 0.8, -0.05, 0.0), walker(-1.4, -0.9, 0.5, 0.3)]);
        let settings = MilpSettings::default();
        let enumerated = settings.formulation.enumerated().expect("enumerated");
        let prepared = prepared_for(&scene);
        let (mut priced, mut left_out, mut costly) = (0usize, 0usize, 0usize);
        let mut poses = Vec::new();
        for step_x in 0..22 {
            for step_y in 0..14 {
                let (x, y) = (-1.4 + 0.13 * step_x as f64, -0.9 + 0.13 * step_y as f64);
                let start = [Pose::new(x, y, 0.7 * (step_x + 2 * step_y) as f64)];
                let problem = Problem {
                    scene: &scene,
                    poses: &start,
                    references: &[Point::new(0.0, 0.0)],
                    agents: &agents,
                };
                let sample = Sample::new(problem, None, &prepared, enumerated, &[]);
                let kept = priced_agents(&sample, 0);
                for list in [&kept.path, &kept.escape] {
                    (priced, left_out) =
                        (priced + list.len(), left_out + agents.len() - list.len());
                }
                let every = Priced {
                    path: agents.clone(),
                    escape: agents.clone(),
                };
                let open = Open::of(
                    &scene,
                    &sample.now,
                    &[],
                    0,
                    prepared.reach_m,
                    ways_on_m(&sample),
                );
                for origin in &prepared.origin_rollouts {
                    place(&start[0], start[0].theta_rad.sin_cos(), origin, &mut poses);
                    let positions: Vec<Point> = poses.iter().map(Pose::point).collect();
                    let all = agent_cost(&problem, &prepared, &every, &open, &positions, &poses);
                    let by_kept = agent_cost(&problem, &prepared, &kept, &open, &positions, &poses);
                    assert_eq!(by_kept, all, "from {:?} along {poses:?}", start[0]);
                    costly += usize::from(all > 0.0);
                }
            }
        }
        // many plans pay for the agents, and most agents are left out of most robots' prices
        assert!(costly > 5000, "{costly} plans priced");
        assert!(left_out > priced, "{priced} priced, {left_out} left out");
    }
}
