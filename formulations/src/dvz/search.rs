//! The DVZ search: every robot's candidate sequences rolled out exactly and priced on their
//! own (distance, cost-to-go, the intrusion of obstacles and walls), then best-response
//! rounds on the joint cost, robot-to-robot intrusion included (`docs/formulation.md`,
//! section 8).

use super::intrusion::{beam_intrusion, ray_box, ray_circle};
use super::DvzSettings;
use crate::checked::Checked;
use crate::deadline::Deadline;
use crate::error::Result;
use crate::geometry::Circle;
use crate::model::{Point, Pose, RobotParams};
use crate::problem::{Problem, Scene};
use crate::sequences::{candidate_sequences, rollout, stage_cost, ModeStep};
use crate::way_around::CostToGo;

/// The candidate sequences for one scene, prepared once.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Candidates {
    scene: Scene,
    sequences: Vec<Vec<usize>>,
    steps: Vec<ModeStep>,
    beams: Vec<(f64, f64)>,
}

impl Candidates {
    /// The candidates of `settings` for `scene`.
    pub(crate) fn new(settings: &Checked<DvzSettings>, scene: &Scene) -> Result<Self> {
        settings.fits(scene)?;
        let block_of_step = settings.block_of_step();
        let m = scene.modes.len();
        let sequences = candidate_sequences(
            m,
            &block_of_step,
            settings.one_switch_sequences,
            settings.stop_in_sequences,
        );
        Ok(Self {
            scene: scene.clone(),
            sequences,
            steps: ModeStep::of_modes(scene, settings.exact_arcs),
            beams: super::intrusion::beams(settings.n_beam),
        })
    }

    /// True when prepared for `scene`.
    pub(crate) fn fits(&self, scene: &Scene) -> bool {
        self.scene == *scene
    }
}

/// Why the rounds stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stopped {
    /// A full round changed nothing: no single robot can improve the joint cost.
    Converged,
    /// `max_rounds` rounds, still changing.
    RoundLimit,
    /// The budget ran out; the best joint choice so far.
    Budget,
}

impl Stopped {
    pub(crate) fn as_str(&self) -> &'static str {
        match self {
            Stopped::Converged => "converged",
            Stopped::RoundLimit => "round_limit",
            Stopped::Budget => "budget_spent",
        }
    }
}

/// What the search found.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub sequences: Vec<Vec<usize>>,
    pub predicted: Vec<Vec<Pose>>,
    pub objective: f64,
    pub rounds: u32,
    pub stopped: Stopped,
}

/// One robot's candidates in one sample: rollouts, own costs and static beam readings.
struct Robot {
    rollouts: Vec<Vec<Pose>>,
    /// Distance cost (10) over the horizon plus the cost-to-go, per candidate.
    own: Vec<f64>,
    /// Readings of the obstacles and walls per candidate, step and beam (flattened), or
    /// `None` when none is within the zone's reach.
    readings: Option<Vec<f64>>,
    /// The robots whose zones this robot can enter within the horizon, and the other way.
    neighbours: Vec<usize>,
}

/// The sample's shared data.
struct Sample<'a> {
    settings: &'a DvzSettings,
    candidates: &'a Candidates,
    robots: Vec<Robot>,
    /// The robot: its body (obstacles and walls) and its pair disc (other robots).
    robot: RobotParams,
    horizon: usize,
}

impl Sample<'_> {
    /// Where robot `j`'s pair disc is at step `t` with candidate `c`.
    fn pair_centre(&self, j: usize, c: usize, t: usize) -> Point {
        self.robot.pair_centre(&self.robots[j].rollouts[c][t])
    }

    /// I of robot `i` at step `t` with candidate `a`, the other robots' pair discs centred at
    /// `others`. A beam's gap is the nearer of its body's gap to the obstacles and walls and
    /// its pair disc's gap to the other robots' discs, along the same direction
    /// (`docs/formulation.md`, section 8).
    fn intrusion(&self, i: usize, a: usize, t: usize, others: &[Point]) -> f64 {
        let beams = &self.candidates.beams;
        let nb = beams.len();
        let robot = &self.robots[i];
        let (body, pair) = (self.robot.radius_m, self.robot.pair_radius_m());
        let zone = self.settings.zone_radius_m;
        let q0 = self.pair_centre(i, a, t);
        let near: Vec<&Point> = others
            .iter()
            .filter(|q| q0.distance(q) - 2.0 * pair < zone)
            .collect();
        if robot.readings.is_none() && near.is_empty() {
            return 0.0;
        }
        let d_alpha = std::f64::consts::TAU / nb as f64;
        (0..nb)
            .map(|k| {
                let mut gap = match &robot.readings {
                    Some(r) => r[(a * self.horizon + t) * nb + k] - body,
                    None => zone,
                };
                for q in &near {
                    if let Some(s) = ray_circle(&q0, beams[k], q, pair) {
                        gap = gap.min(s - pair);
                    }
                }
                beam_intrusion(gap.min(zone) + body, body, zone) * d_alpha
            })
            .sum()
    }

    /// The part of the joint cost that depends on robot `i`'s candidate `a`, the others
    /// holding `choice`: its own cost and the intrusions of it and of its neighbours.
    fn local_cost(&self, i: usize, a: usize, choice: &[usize]) -> f64 {
        let w = 0.5 * self.settings.intrusion_weight;
        let robot = &self.robots[i];
        let mut total = robot.own[a];
        let at = |j: usize, t: usize| -> Point {
            let c = if j == i { a } else { choice[j] };
            self.pair_centre(j, c, t)
        };
        let mut others = Vec::with_capacity(robot.neighbours.len());
        for t in 0..self.horizon {
            others.clear();
            others.extend(robot.neighbours.iter().map(|&j| at(j, t)));
            let own = self.intrusion(i, a, t, &others);
            total += w * own * own;
            for &j in &robot.neighbours {
                others.clear();
                others.extend(self.robots[j].neighbours.iter().map(|&k| at(k, t)));
                let theirs = self.intrusion(j, choice[j], t, &others);
                total += w * theirs * theirs;
            }
        }
        total
    }
}

/// Beam readings of the obstacles and walls along every candidate of a robot starting at
/// `start`, or `None` when nothing is within the zone's reach of any of them.
fn static_readings(
    scene: &Scene,
    start: &Point,
    rollouts: &[Vec<Pose>],
    beams: &[(f64, f64)],
    saturation: f64,
) -> Option<Vec<f64>> {
    let reach = rollouts
        .iter()
        .flatten()
        .map(|p| p.point().distance(start))
        .fold(0.0, f64::max);
    let round = scene.round_obstacles();
    let near: Vec<&Circle> = round
        .iter()
        .filter(|o| start.distance(&o.centre()) - o.radius_m < saturation + reach)
        .collect();
    let near_wall = scene.arena.clearance(start, 0.0) < saturation + reach;
    if near.is_empty() && !near_wall {
        return None;
    }
    let mut out = Vec::with_capacity(rollouts.len() * rollouts[0].len() * beams.len());
    for pose in rollouts.iter().flatten() {
        let p = pose.point();
        for &u in beams {
            let mut r_s = saturation;
            for o in &near {
                if let Some(s) = ray_circle(&p, u, &o.centre(), o.radius_m) {
                    r_s = r_s.min(s);
                }
            }
            if near_wall {
                r_s = r_s.min(ray_box(&p, u, &scene.arena));
            }
            out.push(r_s);
        }
    }
    Some(out)
}

/// Every robot's candidates for this sample, priced on their own; `None` once `budget` has
/// passed (checked before every robot).
fn robots(
    settings: &DvzSettings,
    candidates: &Candidates,
    problem: &Problem<'_>,
    budget: &Deadline,
) -> Option<Vec<Robot>> {
    let scene = problem.scene;
    let iw = scene.robot.inter_wheel_m;
    let r = scene.robot.radius_m;
    let saturation = r + settings.zone_radius_m;
    let v_max = scene.modes.max_speed_mps(iw);
    let ctg = CostToGo {
        distance_scale: settings.terminal_distance_scale,
        heading_scale: settings.terminal_heading_scale,
        inflate_m: r + settings.zone_radius_m * 0.5,
        n_pol: 64,
        v_max_mps: v_max,
        w_max_radps: scene.modes.max_turn_radps(iw),
        sample_time_s: scene.sample_time_s,
    };
    let n = problem.robots();
    let reach = settings.horizon as f64 * scene.sample_time_s * v_max;
    // how far apart two centres can be with one robot's pair disc in the other's zone
    let offset = scene.robot.pair_footprint.map_or(0.0, |f| f.offset_m.abs());
    let zone_reach = 2.0 * (scene.robot.pair_radius_m() + offset) + settings.zone_radius_m;
    (0..n)
        .map(|i| {
            if budget.passed() {
                return None;
            }
            let start = problem.poses[i];
            let rf = problem.references[i];
            let robots = (0..n)
                .filter(|&j| j != i)
                .map(|j| Circle::new(problem.poses[j].x_m, problem.poses[j].y_m, r));
            let blockers = ctg.rounding().in_the_way(
                &start.point(),
                &rf,
                reach,
                &scene.obstructions(),
                robots,
            );
            let rollouts: Vec<Vec<Pose>> = candidates
                .sequences
                .iter()
                .map(|seq| {
                    let mut out = Vec::with_capacity(seq.len());
                    rollout(&start, seq, &candidates.steps, &mut out);
                    out
                })
                .collect();
            let own = rollouts
                .iter()
                .map(|roll| {
                    let distance = stage_cost(&start.point(), roll, &rf, settings.cost_from_now);
                    let end = roll.last().copied().unwrap_or(start);
                    distance + ctg.eval(&blockers, &end, &rf)
                })
                .collect();
            let readings = static_readings(
                scene,
                &start.point(),
                &rollouts,
                &candidates.beams,
                saturation,
            );
            let neighbours = (0..n)
                .filter(|&j| {
                    j != i
                        && start.point().distance(&problem.poses[j].point())
                            < 2.0 * reach + zone_reach
                })
                .collect();
            Some(Robot {
                rollouts,
                own,
                readings,
                neighbours,
            })
        })
        .collect()
}

/// The best-response search: start from every robot's own best candidate (its distance,
/// cost-to-go and static intrusion, other robots ignored), then in rounds let each robot with
/// neighbours take the candidate that lowers the joint cost most with the others held (a
/// strict improvement only, so the joint cost falls at every change and the rounds end).
/// `None` when `budget` passes before every robot has its own best (the clock is read
/// before every robot, and every [`CLOCK_EVERY`] candidates of a best response).
pub(crate) fn best_response(
    settings: &DvzSettings,
    candidates: &Candidates,
    problem: &Problem<'_>,
    budget: &Deadline,
) -> Result<Option<Found>> {
    let Some(robots) = robots(settings, candidates, problem, budget) else {
        return Ok(None);
    };
    let sample = Sample {
        settings,
        candidates,
        robots,
        robot: problem.scene.robot,
        horizon: settings.horizon,
    };
    let n = problem.robots();
    let count = candidates.sequences.len();
    let w = 0.5 * settings.intrusion_weight;
    let alone = |i: usize, a: usize| -> f64 {
        let static_part: f64 = (0..sample.horizon)
            .map(|t| sample.intrusion(i, a, t, &[]).powi(2))
            .sum();
        sample.robots[i].own[a] + w * static_part
    };
    let mut choice: Vec<usize> = Vec::with_capacity(n);
    for i in 0..n {
        if budget.passed() {
            return Ok(None);
        }
        let own: Vec<f64> = (0..count).map(|a| alone(i, a)).collect();
        let best = (0..count).min_by(|&a, &b| own[a].total_cmp(&own[b]));
        choice.push(best.unwrap_or(0));
    }
    let mut rounds = 0;
    let stopped = 'rounds: loop {
        if rounds >= settings.max_rounds {
            break Stopped::RoundLimit;
        }
        rounds += 1;
        let mut changed = false;
        for i in (0..n).filter(|&i| !sample.robots[i].neighbours.is_empty()) {
            if budget.passed() {
                break 'rounds Stopped::Budget;
            }
            let mut best = (sample.local_cost(i, choice[i], &choice), choice[i]);
            for a in 0..count {
                if a % CLOCK_EVERY == CLOCK_EVERY - 1 && budget.passed() {
                    break 'rounds Stopped::Budget;
                }
                let c = sample.local_cost(i, a, &choice);
                if c < best.0 - 1e-12 {
                    best = (c, a);
                }
            }
            if best.1 != choice[i] {
                choice[i] = best.1;
                changed = true;
            }
        }
        if !changed {
            break Stopped::Converged;
        }
    };
    let objective = joint_cost(&sample, &choice);
    Ok(Some(Found {
        sequences: choice
            .iter()
            .map(|&a| candidates.sequences[a].clone())
            .collect(),
        predicted: choice
            .iter()
            .enumerate()
            .map(|(i, &a)| sample.robots[i].rollouts[a].clone())
            .collect(),
        objective,
        rounds,
        stopped,
    }))
}

/// Candidates of one best response between two readings of the clock.
const CLOCK_EVERY: usize = 16;

/// The joint cost of a choice: every robot's own cost and its intrusion by everything.
fn joint_cost(sample: &Sample<'_>, choice: &[usize]) -> f64 {
    let w = 0.5 * sample.settings.intrusion_weight;
    let mut total = 0.0;
    for (i, robot) in sample.robots.iter().enumerate() {
        total += robot.own[choice[i]];
        for t in 0..sample.horizon {
            let others: Vec<Point> = robot
                .neighbours
                .iter()
                .map(|&j| sample.pair_centre(j, choice[j], t))
                .collect();
            total += w * sample.intrusion(i, choice[i], t, &others).powi(2);
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checked::Settings;
    use crate::model::{Footprint, RobotParams};

    fn far_future() -> std::time::Instant {
        std::time::Instant::now() + std::time::Duration::from_secs(3600)
    }

    /// Robot 0's intrusion now by robot 1, two robots nose to nose `gap_m` apart (bodies).
    fn nose_to_nose(robot: RobotParams, gap_m: f64) -> f64 {
        let scene = Scene::robotarium(robot, Vec::new());
        let settings = DvzSettings {
            zone_radius_m: 0.15,
            ..DvzSettings::default()
        };
        let candidates = Candidates::new(&settings.clone().checked().expect("valid"), &scene)
            .expect("candidates");
        let x = 2.0 * robot.radius_m + gap_m;
        let poses = [
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(x, 0.0, std::f64::consts::PI),
        ];
        let refs = [Point::new(0.0, 0.5), Point::new(x, 0.5)];
        let problem = Problem {
            agents: &[],
            scene: &scene,
            poses: &poses,
            references: &refs,
        };
        let sample = Sample {
            settings: &settings,
            candidates: &candidates,
            robots: robots(
                &settings,
                &candidates,
                &problem,
                &Deadline::at(far_future()),
            )
            .expect("no deadline"),
            robot,
            horizon: settings.horizon,
        };
        let stop = candidates
            .sequences
            .iter()
            .position(|s| s.iter().all(|&m| m == crate::modes::STOP))
            .expect("all-stop");
        sample.intrusion(0, stop, 0, &[sample.pair_centre(1, stop, 0)])
    }

    #[test]
    fn robots_read_each_other_by_their_pair_discs() {
        let body = RobotParams::default();
        let disc = RobotParams {
            pair_footprint: Some(Footprint {
                offset_m: 0.025,
                radius_m: 0.0675,
            }),
            ..body
        };
        // bodies 0.16 m apart, beyond the 0.15 m zone; their discs 0.085 m apart, inside it
        assert_eq!(nose_to_nose(body, 0.16), 0.0);
        assert!(nose_to_nose(disc, 0.16) > 0.1);
        // nearer bodies intrude either way, the discs more
        let (b, d) = (nose_to_nose(body, 0.05), nose_to_nose(disc, 0.05));
        assert!(b > 0.0 && d > b, "{b} {d}");
    }
}
