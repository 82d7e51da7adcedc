//! The recorder of a run's metrics: costs, call times, contacts with obstacles, walls, robots
//! and moving agents along the motion between sub-steps, and each robot's progress.

use super::{percentile, Metrics, RunInfo};
use smpc_formulations::Point;
use smpc_formulations::SolveReport;
use smpc_formulations::{
    moving_points_min_distance, segment_point_distance, Arena, Circle, Polygon,
};
use std::collections::BTreeMap;

/// How much closer to its reference a robot must come for that to count as progress (m).
pub const PROGRESS_M: f64 = 0.005;

/// One robot's progress towards its references.
#[derive(Debug, Clone, PartialEq)]
struct Progress {
    reference: Option<Point>,
    best_m: f64,
    last_progress: usize,
    last_reached: usize,
}

/// Accumulates the metrics of a run.
#[derive(Debug, Clone)]
pub struct Recorder {
    radius_m: f64,
    obstacles: Vec<Circle>,
    polygons: Vec<Polygon>,
    contact_polygon: Vec<Vec<bool>>,
    arena: Arena,
    /// (robot, agent id) pairs in contact now.
    contact_agent: std::collections::BTreeSet<(usize, u64)>,
    agent_contacts: u64,
    agent_at_fault: u64,
    min_agent: Option<f64>,
    costs: Vec<f64>,
    call_s: Vec<f64>,
    build_s: f64,
    lp_s: f64,
    statuses: BTreeMap<String, u64>,
    contact_obstacle: Vec<Vec<bool>>,
    contact_robot: Vec<Vec<bool>>,
    outside: Vec<bool>,
    collisions_obstacle: u64,
    collisions_robot: u64,
    boundary: u64,
    min_obs: f64,
    min_rob: f64,
    min_wall: f64,
    travelled: Vec<f64>,
    pair_footprint: Option<smpc_formulations::Footprint>,
    pairs_too_close: u64,
    progress: Vec<Progress>,
    longest_wait: usize,
    longest_stall: usize,
}

impl Recorder {
    /// A recorder for `robots` robots of true radius `radius_m`.
    pub fn new(robots: usize, radius_m: f64, obstacles: &[Circle], arena: Arena) -> Self {
        Self {
            radius_m,
            obstacles: obstacles.to_vec(),
            polygons: Vec::new(),
            contact_polygon: vec![Vec::new(); robots],
            arena,
            contact_agent: std::collections::BTreeSet::new(),
            agent_contacts: 0,
            agent_at_fault: 0,
            min_agent: None,
            costs: Vec::new(),
            call_s: Vec::new(),
            build_s: 0.0,
            lp_s: 0.0,
            statuses: BTreeMap::new(),
            contact_obstacle: vec![vec![false; obstacles.len()]; robots],
            contact_robot: vec![vec![false; robots]; robots],
            outside: vec![false; robots],
            collisions_obstacle: 0,
            collisions_robot: 0,
            boundary: 0,
            min_obs: f64::INFINITY,
            min_rob: f64::INFINITY,
            min_wall: f64::INFINITY,
            travelled: vec![0.0; robots],
            pair_footprint: None,
            pairs_too_close: 0,
            progress: vec![
                Progress {
                    reference: None,
                    best_m: f64::INFINITY,
                    last_progress: 0,
                    last_reached: 0,
                };
                robots
            ],
            longest_wait: 0,
            longest_stall: 0,
        }
    }

    /// The recorder that also checks the robots against these polygonal obstacles (their
    /// contacts counted with the obstacles').
    pub fn with_polygons(mut self, polygons: &[Polygon]) -> Self {
        self.polygons = polygons.to_vec();
        self.contact_polygon = vec![vec![false; polygons.len()]; self.contact_polygon.len()];
        self
    }

    /// Checks one sub-step of the robots (`from` -> `to`) against the moving agents (each a
    /// disc moving linearly from `agents_from` to `agents_to`, `ids` naming them): counts
    /// contact onsets, each as the robot's fault when its motion came closer to the agent than
    /// standing still on that sub-step would have.
    pub fn agents(
        &mut self,
        from: &[Point],
        to: &[Point],
        agents_from: &[(Point, f64)],
        agents_to: &[(Point, f64)],
        ids: &[u64],
    ) {
        let r = self.radius_m;
        for i in 0..from.len() {
            for (k, ((a, ra), (b, _))) in agents_from.iter().zip(agents_to).enumerate() {
                let c = moving_points_min_distance(&from[i], &to[i], a, b) - r - ra;
                self.min_agent = Some(self.min_agent.map_or(c, |m| m.min(c)));
                let key = (i, ids[k]);
                if c >= 0.0 {
                    self.contact_agent.remove(&key);
                    continue;
                }
                if self.contact_agent.insert(key) {
                    self.agent_contacts += 1;
                    // the robot's fault when its motion came closer than standing still, by
                    // more than the exact check's tolerance for the plant's arcs
                    let standing = moving_points_min_distance(&from[i], &from[i], a, b) - r - ra;
                    if c < standing - smpc_formulations::CHECK_TOLERANCE_M {
                        self.agent_at_fault += 1;
                    }
                }
            }
        }
    }

    /// The recorder that also counts the pairs whose `footprint` discs meet.
    pub fn with_pair_footprint(mut self, footprint: Option<smpc_formulations::Footprint>) -> Self {
        self.pair_footprint = footprint;
        self
    }

    /// Counts the robot pairs whose pair discs meet at these poses (one sample).
    pub fn pair_discs(&mut self, poses: &[smpc_formulations::Pose]) {
        let Some(f) = self.pair_footprint else {
            return;
        };
        let centres: Vec<Point> = poses.iter().map(|p| f.centre(p)).collect();
        for i in 0..centres.len() {
            for j in (i + 1)..centres.len() {
                if centres[i].distance(&centres[j]) <= 2.0 * f.radius_m {
                    self.pairs_too_close += 1;
                }
            }
        }
    }

    /// Records every robot's progress at sample `k`: its position, its reference after the
    /// update and whether it reached one at this sample.
    pub fn progress(
        &mut self,
        k: usize,
        positions: &[Point],
        references: &[Point],
        reached: &[bool],
    ) {
        for (i, pr) in self.progress.iter_mut().enumerate() {
            let d = positions[i].distance(&references[i]);
            if reached[i] {
                pr.last_reached = k;
                pr.last_progress = k;
                pr.best_m = d;
            } else if pr.reference != Some(references[i]) {
                // a new reference without reaching the last one (the start, or the stall
                // rule): measured from here, and not progress
                pr.best_m = d;
            } else if d < pr.best_m - PROGRESS_M {
                pr.best_m = d;
                pr.last_progress = k;
            }
            pr.reference = Some(references[i]);
            self.longest_wait = self.longest_wait.max(k - pr.last_reached);
            self.longest_stall = self.longest_stall.max(k - pr.last_progress);
        }
    }

    /// Records J_k at one sample.
    pub fn cost(&mut self, positions: &[Point], references: &[Point]) -> f64 {
        let j: f64 = positions
            .iter()
            .zip(references)
            .map(|(p, r)| p.distance(r))
            .sum();
        self.costs.push(j);
        j
    }

    /// Records one controller call.
    pub fn call(&mut self, wall_s: f64, report: &SolveReport) {
        self.call_s.push(wall_s);
        self.build_s += report.build_time_s;
        self.lp_s += report.solve_time_s;
        *self
            .statuses
            .entry(report.status.as_str().to_string())
            .or_insert(0) += 1;
    }

    /// Checks the motion from `from` to `to` (one sub-step, each robot moving linearly):
    /// counts contact onsets and tracks minimum clearances. Contact is a negative clearance;
    /// a clearance of exactly 0 (touching) is not one. Mutation testing's `<` to `<=` on
    /// these three tests is an equivalent mutant but for that one float value.
    pub fn motion(&mut self, from: &[Point], to: &[Point]) {
        let r = self.radius_m;
        for i in 0..from.len() {
            self.travelled[i] += from[i].distance(&to[i]);
            for (j, o) in self.obstacles.iter().enumerate() {
                let c = segment_point_distance(&from[i], &to[i], &o.centre()) - r - o.radius_m;
                self.min_obs = self.min_obs.min(c);
                let now = c < 0.0;
                if now && !self.contact_obstacle[i][j] {
                    self.collisions_obstacle += 1;
                }
                self.contact_obstacle[i][j] = now;
            }
            for (j, g) in self.polygons.iter().enumerate() {
                let c = g.segment_distance(&from[i], &to[i]) - r;
                self.min_obs = self.min_obs.min(c);
                let now = c < 0.0;
                if now && !self.contact_polygon[i][j] {
                    self.collisions_obstacle += 1;
                }
                self.contact_polygon[i][j] = now;
            }
            for j in (i + 1)..from.len() {
                let c = moving_points_min_distance(&from[i], &to[i], &from[j], &to[j]) - 2.0 * r;
                self.min_rob = self.min_rob.min(c);
                let now = c < 0.0;
                if now && !self.contact_robot[i][j] {
                    self.collisions_robot += 1;
                }
                self.contact_robot[i][j] = now;
            }
            let w = self
                .arena
                .clearance(&from[i], r)
                .min(self.arena.clearance(&to[i], r));
            self.min_wall = self.min_wall.min(w);
            let now = w < 0.0;
            if now && !self.outside[i] {
                self.boundary += 1;
            }
            self.outside[i] = now;
        }
    }

    /// Every controller call's wall time so far (s).
    pub fn call_times_s(&self) -> &[f64] {
        &self.call_s
    }

    /// The J_k series recorded so far.
    pub fn costs(&self) -> &[f64] {
        &self.costs
    }

    /// Final metrics of a run of `run.duration_s` with samples `sample_time_s` apart.
    pub fn finish(&self, run: &RunInfo<'_>, reached: Vec<u64>, skipped: Vec<u64>) -> Metrics {
        let n = self.call_s.len().max(1) as f64;
        let minutes = (run.duration_s / 60.0).max(f64::MIN_POSITIVE);
        let per_min: Vec<f64> = reached.iter().map(|&r| r as f64 / minutes).collect();
        let robots = per_min.len().max(1) as f64;
        let ms: Vec<f64> = self.call_s.iter().map(|s| s * 1e3).collect();
        let count = |k: &str| self.statuses.get(k).copied().unwrap_or(0) as f64;
        Metrics {
            path: run.path.to_string(),
            controller: run.controller.to_string(),
            profile: run.profile.to_string(),
            seed: run.seed,
            duration_s: run.duration_s,
            samples: self.call_s.len(),
            mean_cost: self.costs.iter().sum::<f64>() / self.costs.len().max(1) as f64,
            mean_solve_ms: ms.iter().sum::<f64>() / n,
            p50_solve_ms: percentile(&ms, 50.0),
            p99_solve_ms: percentile(&ms, 99.0),
            p999_solve_ms: percentile(&ms, 99.9),
            max_solve_ms: ms.iter().copied().fold(0.0, f64::max),
            mean_build_ms: self.build_s * 1e3 / n,
            mean_lp_solve_ms: self.lp_s * 1e3 / n,
            collisions_obstacle: self.collisions_obstacle,
            collisions_robot: self.collisions_robot,
            boundary_violations: self.boundary,
            agent_contacts: self.agent_contacts,
            agent_contacts_robot_at_fault: self.agent_at_fault,
            min_agent_clearance_m: self.min_agent,
            min_obstacle_clearance_m: self.min_obs,
            min_robot_clearance_m: self.min_rob,
            min_wall_clearance_m: self.min_wall,
            pairs_too_close: self.pairs_too_close,
            references_reached: reached.iter().sum(),
            references_reached_per_robot: reached,
            references_skipped_per_robot: skipped,
            longest_wait_s: self.longest_wait as f64 * run.sample_time_s,
            reached_per_min: per_min.iter().sum::<f64>() / robots,
            reached_per_min_min: per_min.iter().copied().reduce(f64::min).unwrap_or(0.0),
            travelled_m: self.travelled.iter().sum::<f64>() / robots,
            travelled_per_robot_m: self.travelled.clone(),
            longest_stall_s: self.longest_stall as f64 * run.sample_time_s,
            status_counts: self.statuses.clone(),
            solved_share: (count("optimal") + count("time_limited") + count("relinearised")) / n,
            optimal_share: count("optimal") / n,
            plant_errors: BTreeMap::new(),
        }
    }
}
