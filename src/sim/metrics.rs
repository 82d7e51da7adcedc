//! Run metrics: J_k and J-tilde as in `docs/formulation.md` (section 9), controller time per call, and safety
//! checked on the plant's true circles at every sub-step, along the motion between them.

use serde::{Deserialize, Serialize};
use smpc_formulations::Point;
use smpc_formulations::SolveReport;
use smpc_formulations::{
    moving_points_min_distance, segment_point_distance, Arena, Circle, Polygon,
};
use std::collections::BTreeMap;

/// The metrics of one run (`metrics.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Path name.
    pub path: String,
    /// Controller name.
    pub controller: String,
    /// `simulation` or `experiment`.
    pub profile: String,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Number of samples (controller calls).
    pub samples: usize,
    /// J-tilde: mean over samples of J_k = sum_i ||p_k^i - p_ref_s^i|| (m).
    pub mean_cost: f64,
    /// Mean wall time of one controller call, build + solve (ms).
    pub mean_solve_ms: f64,
    /// Median call time (ms).
    pub p50_solve_ms: f64,
    /// 99th percentile call time (ms).
    pub p99_solve_ms: f64,
    /// 99.9th percentile of the controller call time (ms).
    pub p999_solve_ms: f64,
    /// Longest call (ms).
    pub max_solve_ms: f64,
    /// Mean model build time per call (ms), for model-based controllers.
    pub mean_build_ms: f64,
    /// Mean time inside the solver per call (ms).
    pub mean_lp_solve_ms: f64,
    /// Robot-obstacle contacts: times a robot's true circle starts to overlap an obstacle.
    pub collisions_obstacle: u64,
    /// Robot-robot contacts: times two robots' true circles start to overlap.
    pub collisions_robot: u64,
    /// Times a robot's circle starts to cross an arena wall.
    pub boundary_violations: u64,
    /// Robot-agent contacts (walkers): times a robot's true circle starts to overlap one.
    #[serde(default)]
    pub agent_contacts: u64,
    /// Those of [`Metrics::agent_contacts`] where the robot's motion came closer to the agent
    /// than standing still would have (the robot at fault); the others are agents running
    /// into a robot that stood or did no worse than standing.
    #[serde(default)]
    pub agent_contacts_robot_at_fault: u64,
    /// Smallest robot-agent clearance over the run (m); `None` without agents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_agent_clearance_m: Option<f64>,
    /// Smallest robot-obstacle clearance over the run (m), negative for overlap.
    pub min_obstacle_clearance_m: f64,
    /// Smallest robot-robot clearance over the run (m).
    pub min_robot_clearance_m: f64,
    /// Smallest robot-wall clearance over the run (m).
    pub min_wall_clearance_m: f64,
    /// Robot pairs and samples where the pair discs of a robot with a footprint overlap or
    /// touch, as the Robotarium's simulator 2.1.0 counts `robots_too_close`; 0 without one.
    #[serde(default)]
    pub pairs_too_close: u64,
    /// Reference points reached within epsilon, total over robots.
    pub references_reached: u64,
    /// Reference points reached, per robot.
    pub references_reached_per_robot: Vec<u64>,
    /// Reference points passed over by the stall rule, per robot.
    pub references_skipped_per_robot: Vec<u64>,
    /// Longest time any robot went without reaching a point (s).
    pub longest_wait_s: f64,
    /// References reached per robot per minute, mean over the robots.
    pub reached_per_min: f64,
    /// References reached per minute by the slowest robot.
    pub reached_per_min_min: f64,
    /// Distance travelled per robot, mean over the robots (m).
    pub travelled_m: f64,
    /// Distance travelled, per robot (m).
    pub travelled_per_robot_m: Vec<f64>,
    /// Longest time any robot made no progress (s): it neither reached its reference nor came
    /// [`PROGRESS_M`] closer to it than it had been; a reference skipped by the stall rule is
    /// not progress.
    pub longest_stall_s: f64,
    /// Controller call statuses and their counts.
    pub status_counts: BTreeMap<String, u64>,
    /// Share of calls with a fresh solution (optimal, time-limited or re-linearised).
    pub solved_share: f64,
    /// Share of calls solved to optimality at the first solve.
    pub optimal_share: f64,
    /// What the plant counted itself, by its own names (the Robotarium simulator's error
    /// counts); empty for our own plant.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub plant_errors: BTreeMap<String, u64>,
}

/// What a run was, for its metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunInfo<'a> {
    /// Path name.
    pub path: &'a str,
    /// Controller name.
    pub controller: &'a str,
    /// `simulation` or `experiment`.
    pub profile: &'a str,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Sample time T (s).
    pub sample_time_s: f64,
}

/// Percentile (nearest rank) of unsorted values; 0 for none.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((q / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use smpc_formulations::SolveStatus;

    #[test]
    fn a_crossing_between_samples_is_caught() {
        // A robot jumps across a thin obstacle: both end points are clear, the motion is not.
        let obs = [Circle::new(0.0, 0.0, 0.02)];
        let mut rec = Recorder::new(1, 0.055, &obs, Arena::default());
        let from = [Point::new(-0.2, 0.0)];
        let to = [Point::new(0.2, 0.0)];
        let end_points_clear = [from[0], to[0]]
            .iter()
            .all(|p| p.distance(&obs[0].centre()) > 0.075);
        assert!(end_points_clear);
        rec.motion(&from, &to);
        let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
        assert_eq!(m.collisions_obstacle, 1);
        assert!(m.min_obstacle_clearance_m < 0.0);
    }

    #[test]
    fn robots_swapping_places_collide() {
        let mut rec = Recorder::new(2, 0.055, &[], Arena::default());
        rec.motion(
            &[Point::new(-0.1, 0.0), Point::new(0.1, 0.0)],
            &[Point::new(0.1, 0.0), Point::new(-0.1, 0.0)],
        );
        let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
        assert_eq!(m.collisions_robot, 1);
    }

    fn report(status: SolveStatus, build_s: f64, solve_s: f64) -> SolveReport {
        SolveReport {
            build_time_s: build_s,
            solve_time_s: solve_s,
            ..SolveReport::searched(status, build_s + solve_s, 0.0)
        }
    }

    #[test]
    fn call_times_and_shares_are_reported_exactly() {
        let mut rec = Recorder::new(1, 0.055, &[], Arena::default());
        let calls = [
            (0.001, SolveStatus::Optimal, 0.0002, 0.0004),
            (0.004, SolveStatus::TimeLimited, 0.0010, 0.0020),
            (0.002, SolveStatus::Relinearised, 0.0004, 0.0010),
            (0.003, SolveStatus::FallbackStop, 0.0008, 0.0002),
        ];
        for (wall, status, b, l) in calls {
            rec.call(wall, &report(status, b, l));
        }
        let m = rec.finish(&info(3, 0.132), vec![2], vec![1]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert_eq!(m.samples, 4);
        assert!(close(m.mean_solve_ms, 2.5), "{}", m.mean_solve_ms);
        assert!(close(m.p50_solve_ms, 2.0) && close(m.p99_solve_ms, 4.0));
        assert!(close(m.p999_solve_ms, 4.0) && close(m.max_solve_ms, 4.0));
        assert!(close(m.mean_build_ms, 0.6), "{}", m.mean_build_ms);
        assert!(close(m.mean_lp_solve_ms, 0.9), "{}", m.mean_lp_solve_ms);
        assert!(close(m.solved_share, 0.75) && close(m.optimal_share, 0.25));
        assert_eq!(m.status_counts.get("fallback_stop"), Some(&1));
        assert_eq!(m.status_counts.values().sum::<u64>(), 4);
        assert_eq!((m.references_reached, m.seed), (2, 3));
        assert_eq!(m.references_skipped_per_robot, vec![1]);
        assert!(close(m.duration_s, 0.132));
    }

    #[test]
    fn progress_is_reaching_or_closing_in_and_a_skip_is_not() {
        let mut rec = Recorder::new(1, 0.05, &[], Arena::default());
        let (a, b) = (Point::new(0.0, 0.0), Point::new(5.0, 0.0));
        // x per sample; the reference and whether it was reached at that sample
        let samples = [
            (1.0, a, false),   // the start: measured from here
            (0.998, a, false), // 2 mm closer: not progress
            (0.99, a, false),  // 10 mm closer than the start: progress at k = 2
            (0.99, a, false),
            (0.99, a, false),
            (0.99, a, false),
            (0.99, a, false),
            (0.99, b, false), // skipped to b by the stall rule: not progress
            (0.99, b, false),
            (4.96, b, true), // reached at k = 9
        ];
        for (k, (x, r, reached)) in samples.iter().enumerate() {
            rec.progress(k, &[Point::new(*x, 0.0)], &[*r], &[*reached]);
        }
        rec.motion(&[Point::new(0.0, 0.0)], &[Point::new(0.3, 0.4)]);
        let run = RunInfo {
            sample_time_s: 0.1,
            ..info(0, 30.0)
        };
        let m = rec.finish(&run, vec![3], vec![1]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        // no progress from k = 3 to k = 8, nothing reached from k = 1 to k = 8
        assert!(close(m.longest_stall_s, 0.6), "{}", m.longest_stall_s);
        assert!(close(m.longest_wait_s, 0.8), "{}", m.longest_wait_s);
        assert!(close(m.reached_per_min, 6.0) && close(m.reached_per_min_min, 6.0));
        assert!(close(m.travelled_m, 0.5), "{}", m.travelled_m);
    }

    #[test]
    fn pair_discs_are_counted_as_the_robotarium_counts_them() {
        use smpc_formulations::{Footprint, Pose};
        let footprint = Footprint {
            offset_m: 0.025,
            radius_m: 0.0675,
        };
        let mut rec =
            Recorder::new(2, 0.055, &[], Arena::default()).with_pair_footprint(Some(footprint));
        let facing = |gap: f64| {
            [
                Pose::new(-gap / 2.0, 0.0, 0.0),
                Pose::new(gap / 2.0, 0.0, std::f64::consts::PI),
            ]
        };
        rec.pair_discs(&facing(0.19)); // discs 0.14 m apart: clear
        rec.pair_discs(&facing(0.18)); // 0.13 m: too close
        rec.pair_discs(&facing(0.184)); // 0.134 m: too close
                                        // back to back the discs point away: 0.13 m between centres is 0.18 m between discs
        rec.pair_discs(&[
            Pose::new(-0.065, 0.0, std::f64::consts::PI),
            Pose::new(0.065, 0.0, 0.0),
        ]);
        let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
        assert_eq!(m.pairs_too_close, 2);
    }

    fn info(seed: u64, duration_s: f64) -> RunInfo<'static> {
        RunInfo {
            path: "p",
            controller: "c",
            profile: "simulation",
            seed,
            duration_s,
            sample_time_s: 0.033,
        }
    }

    #[test]
    fn obstacle_contacts_count_onsets_and_the_deepest_overlap() {
        let obs = [Circle::new(0.0, 0.0, 0.1)];
        let mut rec = Recorder::new(1, 0.05, &obs, Arena::default());
        // in (onset), still in twice, out, clear, in again (a second onset)
        let path = [-0.3, -0.12, -0.13, -0.125, -0.3, -0.35, -0.14];
        for w in path.windows(2) {
            rec.motion(&[Point::new(w[0], 0.0)], &[Point::new(w[1], 0.0)]);
        }
        let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
        assert_eq!(m.collisions_obstacle, 2);
        assert!(
            (m.min_obstacle_clearance_m - (-0.03)).abs() < 1e-12,
            "{}",
            m.min_obstacle_clearance_m
        );
        assert_eq!((m.collisions_robot, m.boundary_violations), (0, 0));
    }

    #[test]
    fn robot_contacts_count_onsets_and_the_deepest_overlap() {
        let mut rec = Recorder::new(2, 0.05, &[], Arena::default());
        // the gap between the two centres: apart, overlapping three times in a row, apart, clear, again
        let gaps = [0.3, 0.09, 0.08, 0.085, 0.3, 0.35, 0.095];
        for w in gaps.windows(2) {
            rec.motion(
                &[Point::new(0.0, 0.0), Point::new(w[0], 0.0)],
                &[Point::new(0.0, 0.0), Point::new(w[1], 0.0)],
            );
        }
        let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
        assert_eq!(m.collisions_robot, 2);
        assert!(
            (m.min_robot_clearance_m - (-0.02)).abs() < 1e-12,
            "{}",
            m.min_robot_clearance_m
        );
    }

    #[test]
    fn wall_crossings_count_onsets_and_the_deepest_crossing() {
        let mut rec = Recorder::new(1, 0.05, &[], Arena::default());
        // the default arena's right wall is at x = 1.6: out, further out, still out, back, clear, out again
        let xs = [1.5, 1.57, 1.58, 1.575, 1.5, 1.45, 1.56];
        for w in xs.windows(2) {
            rec.motion(&[Point::new(w[0], 0.0)], &[Point::new(w[1], 0.0)]);
        }
        let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
        assert_eq!(m.boundary_violations, 2);
        assert!(
            (m.min_wall_clearance_m - (-0.03)).abs() < 1e-12,
            "{}",
            m.min_wall_clearance_m
        );
    }

    #[test]
    fn an_agent_running_into_a_standing_robot_is_not_its_fault_driving_into_one_is() {
        let rec = || Recorder::new(1, 0.05, &[], Arena::default());
        let standing = [Point::new(0.0, 0.0)];
        // a walker of radius 0.1 coming at a standing robot: a contact, not the robot's fault
        let mut hit = rec();
        let (w0, w1) = ((Point::new(0.2, 0.0), 0.1), (Point::new(0.14, 0.0), 0.1));
        hit.agents(&standing, &standing, &[w0], &[w1], &[7]);
        let m = hit.finish(&info(0, 1.0), vec![0], vec![0]);
        assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 0));
        // the robot driving into a standing walker: its fault
        let mut drove = rec();
        let w = (Point::new(0.2, 0.0), 0.1);
        drove.agents(&standing, &[Point::new(0.06, 0.0)], &[w], &[w], &[7]);
        let m = drove.finish(&info(0, 1.0), vec![0], vec![0]);
        assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 1));
        // the robot moving away from a walker that is faster: hit, not its fault
        let mut fled = rec();
        let fast = (Point::new(0.12, 0.0), 0.1);
        fled.agents(&standing, &[Point::new(-0.01, 0.0)], &[w0], &[fast], &[7]);
        let m = fled.finish(&info(0, 1.0), vec![0], vec![0]);
        assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 0));
        assert!(m.min_agent_clearance_m.is_some_and(|c| c < 0.0));
        // one contact counted once while it lasts, again after it ended
        let mut twice = rec();
        for (a, b) in [(w0, w1), (w1, w1), (w0, w0), (w0, w1)] {
            twice.agents(&standing, &standing, &[a], &[b], &[7]);
        }
        assert_eq!(
            twice.finish(&info(0, 1.0), vec![0], vec![0]).agent_contacts,
            2
        );
    }

    #[test]
    fn percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), 50.0);
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert_eq!(percentile(&[], 50.0), 0.0);
    }
}
