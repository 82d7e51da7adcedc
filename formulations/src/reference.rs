//! Reference tracking: preprocessing (8), initial index (9) and the state-dependent index
//! update with epsilon, wrapping round a closed path.

use crate::error::{check_positive, Error, Result};
use crate::geometry::Circle;
use crate::model::Point;
use crate::polygon::Polygon;
use serde::{Deserialize, Serialize};

/// Settings of the reference logic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceSettings {
    /// epsilon: the index advances when the robot is closer than this to its reference (m).
    pub epsilon_m: f64,
    /// Extra inflation of the obstacles in preprocessing, on top of the robot radius (m).
    /// 0 is the paper's (8); the controllers set it to their safety margin so that every kept
    /// point is reachable by a robot that keeps the margin.
    pub inflation_m: f64,
    /// Deadlock rule: when the distance to the reference has not improved by
    /// `stall_progress_m` for this many samples, the robot moves on to the next point
    /// (0 turns the rule off). See the README's "Deadlock" section.
    pub stall_samples: u32,
    /// Improvement of the best distance that counts as progress (m).
    pub stall_progress_m: f64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self {
            epsilon_m: 0.1,
            inflation_m: 0.0,
            stall_samples: 90,
            stall_progress_m: 0.005,
        }
    }
}

impl ReferenceSettings {
    /// Checks every field.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_positive(&format!("{prefix}epsilon_m"), self.epsilon_m)?;
        crate::error::check_non_negative(&format!("{prefix}inflation_m"), self.inflation_m)?;
        crate::error::check_non_negative(
            &format!("{prefix}stall_progress_m"),
            self.stall_progress_m,
        )
    }
}

/// The preprocessed path X_rch: the reference points that lie outside every obstacle
/// inflated by the robot radius (8), in path order. The path is closed: after the last
/// point comes the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferencePath {
    /// The kept points, in path order.
    pub points: Vec<Point>,
    /// For each kept point, its index in the original path.
    pub source_index: Vec<usize>,
    /// The obstacles grown by the robot radius and the inflation: a straight line from a
    /// robot to a point is free when it stays outside all of them (the stall rule).
    #[serde(default)]
    pub grown_obstacles: Vec<Circle>,
    /// The polygonal obstacles; a line is free of one when it keeps `polygon_clearance_m`
    /// from it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<Polygon>,
    /// The robot radius and the inflation (m): how far a kept point and a free line keep
    /// from every polygon.
    #[serde(default)]
    pub polygon_clearance_m: f64,
    /// Two robot radii and the inflation: a straight line from a robot to a point is clear
    /// of another robot when it keeps this far from that robot's centre (m; the stall rule).
    #[serde(default)]
    pub robot_clearance_m: f64,
}

impl ReferencePath {
    /// (8): keeps the points p with ||p - c_j|| > r + r_obs_j + `inflation_m` for every j,
    /// and farther than r + `inflation_m` from every polygon.
    pub fn preprocess(
        points: &[Point],
        obstacles: &[Circle],
        polygons: &[Polygon],
        robot_radius_m: f64,
        inflation_m: f64,
    ) -> Result<Self> {
        let polygon_clearance_m = robot_radius_m + inflation_m;
        for (k, p) in points.iter().enumerate() {
            p.validate(&format!("path[{k}]."))?;
        }
        let mut kept = Vec::new();
        let mut source = Vec::new();
        for (k, p) in points.iter().enumerate() {
            let clear = obstacles
                .iter()
                .all(|o| p.distance(&o.centre()) > robot_radius_m + o.radius_m + inflation_m)
                && polygons
                    .iter()
                    .all(|g| g.signed_distance(p) > polygon_clearance_m);
            if clear {
                kept.push(*p);
                source.push(k);
            }
        }
        if kept.is_empty() {
            return Err(Error::invalid(
                "path",
                "every reference point lies inside an obstacle",
            ));
        }
        let (mut points, mut source_index) = (kept, source);
        points.shrink_to_fit();
        source_index.shrink_to_fit();
        let mut path = Self {
            points,
            source_index,
            grown_obstacles: Vec::new(),
            polygons: Vec::new(),
            polygon_clearance_m,
            robot_clearance_m: 2.0 * robot_radius_m + inflation_m,
        };
        path.see_obstacles(obstacles, polygons, robot_radius_m, inflation_m);
        Ok(path)
    }

    /// The obstacles the stall rule's straight lines are tested against, from now on (the
    /// kept points stay as preprocessed).
    pub fn see_obstacles(
        &mut self,
        obstacles: &[Circle],
        polygons: &[Polygon],
        robot_radius_m: f64,
        inflation_m: f64,
    ) {
        self.grown_obstacles = obstacles
            .iter()
            .map(|o| Circle::new(o.x_m, o.y_m, o.radius_m + robot_radius_m + inflation_m))
            .collect();
        self.polygons = polygons.to_vec();
        self.polygon_clearance_m = robot_radius_m + inflation_m;
    }

    /// Number of kept points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when no point is kept (never true after `preprocess`).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// (9): the index of the kept point nearest to `p`.
    pub fn nearest_index(&self, p: &Point) -> usize {
        self.points
            .iter()
            .enumerate()
            .fold((0, f64::INFINITY), |best, (k, q)| {
                let d = q.distance(p);
                if d < best.1 {
                    (k, d)
                } else {
                    best
                }
            })
            .0
    }

    /// True when the straight line from `p` to point `index` clears every grown obstacle.
    pub fn visible(&self, p: &Point, index: usize) -> bool {
        let q = &self.points[index % self.points.len()];
        self.grown_obstacles
            .iter()
            .all(|o| crate::geometry::segment_point_distance(p, q, &o.centre()) > o.radius_m)
            && self
                .polygons
                .iter()
                .all(|g| g.segment_distance(p, q) > self.polygon_clearance_m)
    }

    /// True when the straight line from `crowd[me]` to point `index` keeps
    /// `robot_clearance_m` from every other robot of `crowd`.
    pub fn clear_of_robots(&self, crowd: &[Point], me: usize, index: usize) -> bool {
        let (p, q) = (&crowd[me], &self.points[index % self.points.len()]);
        crowd.iter().enumerate().all(|(j, r)| {
            j == me || crate::geometry::segment_point_distance(p, q, r) >= self.robot_clearance_m
        })
    }

    /// The index after `index`, wrapping round the closed path.
    pub fn next_index(&self, index: usize) -> usize {
        (index + 1) % self.points.len()
    }
}

/// The stall rule looks this many points ahead for one in plain sight.
pub const STALL_LOOKAHEAD: usize = 5;

/// How a tracker's index last moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Advance {
    /// The index did not move.
    Held,
    /// The robot came within epsilon of its reference.
    Reached,
    /// The stall rule moved the index on.
    Skipped,
}

/// One robot's reference index s, owned by a simulation or a service session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceTracker {
    /// Current index s into the preprocessed path.
    pub index: usize,
    /// Points reached within epsilon so far.
    pub reached: u64,
    /// Points passed over by the stall rule so far.
    pub skipped: u64,
    best_distance_m: f64,
    samples_without_progress: u32,
}

impl ReferenceTracker {
    /// Starts at the initial index (9) for a robot at `start`.
    pub fn new(path: &ReferencePath, start: &Point) -> Self {
        Self::at(path.nearest_index(start))
    }

    /// Starts at a given index (e.g. handed back by a stateless client).
    pub fn at(index: usize) -> Self {
        Self {
            index,
            reached: 0,
            skipped: 0,
            best_distance_m: f64::INFINITY,
            samples_without_progress: 0,
        }
    }

    /// The current reference point.
    pub fn reference<'a>(&self, path: &'a ReferencePath) -> &'a Point {
        &path.points[self.index % path.len()]
    }

    /// The state-dependent update at one sample for the robot at `crowd[me]` (`crowd`: every
    /// robot's position): advance (wrapping) when ||p - p_ref_s|| < epsilon, or when the
    /// stall rule fires.
    pub fn update(
        &mut self,
        path: &ReferencePath,
        crowd: &[Point],
        me: usize,
        settings: &ReferenceSettings,
    ) -> Advance {
        let p = &crowd[me];
        let d = p.distance(self.reference(path));
        if d < settings.epsilon_m {
            self.move_on(path);
            self.reached += 1;
            return Advance::Reached;
        }
        if d < self.best_distance_m - settings.stall_progress_m {
            self.best_distance_m = d;
            self.samples_without_progress = 0;
        } else {
            self.samples_without_progress += 1;
        }
        if settings.stall_samples > 0 && self.samples_without_progress >= settings.stall_samples {
            for _ in 0..self.stall_step(path, crowd, me) {
                self.move_on(path);
                self.skipped += 1;
            }
            return Advance::Skipped;
        }
        Advance::Held
    }

    /// How many points the stall rule moves on: to the first of the next points the robot
    /// sees in a straight line past obstacles and robots (a reference behind an obstacle or
    /// beyond a robot in its way is what stalls a short-horizon tracker), else to the first
    /// past obstacles, else to the next one.
    fn stall_step(&self, path: &ReferencePath, crowd: &[Point], me: usize) -> usize {
        let ahead: Vec<usize> = (1..=STALL_LOOKAHEAD.min(path.len().saturating_sub(1)))
            .filter(|&k| path.visible(&crowd[me], self.index + k))
            .collect();
        ahead
            .iter()
            .copied()
            .find(|&k| path.clear_of_robots(crowd, me, self.index + k))
            .or(ahead.first().copied())
            .unwrap_or(1)
    }

    fn move_on(&mut self, path: &ReferencePath) {
        self.index = path.next_index(self.index);
        self.best_distance_m = f64::INFINITY;
        self.samples_without_progress = 0;
    }
}

/// The reference trackers of a whole fleet, one per robot, as the simulator and a service
/// session both keep them: the initial indices (9) at the first sample, the update rule from
/// the second sample on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetTracker {
    /// One tracker per robot.
    pub robots: Vec<ReferenceTracker>,
    /// True once the first sample has been seen.
    pub started: bool,
}

impl FleetTracker {
    /// Trackers at the initial indices (9) of robots at `starts`.
    pub fn new(path: &ReferencePath, starts: &[Point]) -> Self {
        Self {
            robots: starts
                .iter()
                .map(|p| ReferenceTracker::new(path, p))
                .collect(),
            started: false,
        }
    }

    /// Trackers at given indices, past the first sample (a stateless client hands its
    /// indices back between samples).
    pub fn at(indices: &[usize]) -> Self {
        Self {
            robots: indices.iter().map(|&k| ReferenceTracker::at(k)).collect(),
            started: true,
        }
    }

    /// One sample: from the second sample on, every robot's index follows the update rule
    /// for its position now. Returns, per robot, how its index moved.
    #[cfg(test)]
    pub fn update(
        &mut self,
        path: &ReferencePath,
        positions: &[Point],
        settings: &ReferenceSettings,
    ) -> Vec<Advance> {
        let members: Vec<usize> = (0..positions.len()).collect();
        self.update_among(path, positions, &members, settings)
    }

    /// One sample for robots that share the arena with others: robot k of this tracker is
    /// `crowd[members[k]]`, and every robot of `crowd` may stand in its way.
    pub fn update_among(
        &mut self,
        path: &ReferencePath,
        crowd: &[Point],
        members: &[usize],
        settings: &ReferenceSettings,
    ) -> Vec<Advance> {
        if !std::mem::replace(&mut self.started, true) {
            return vec![Advance::Held; self.robots.len()];
        }
        self.robots
            .iter_mut()
            .zip(members)
            .map(|(t, &me)| t.update(path, crowd, me, settings))
            .collect()
    }

    /// Every robot's reference point.
    #[cfg(test)]
    pub fn references(&self, path: &ReferencePath) -> Vec<Point> {
        self.robots.iter().map(|t| *t.reference(path)).collect()
    }

    /// Every robot's index s.
    #[cfg(test)]
    pub fn indices(&self) -> Vec<usize> {
        self.robots.iter().map(|t| t.index).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Point> {
        (0..8).map(|k| Point::new(k as f64 * 0.1, 0.0)).collect()
    }

    #[test]
    fn a_fleet_tracker_updates_from_the_second_sample_on() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let settings = ReferenceSettings::default();
        let on_first = [Point::new(0.0, 0.0)];
        let mut fleet = FleetTracker::new(&path, &on_first);
        assert_eq!(fleet.indices(), vec![0]);
        assert_eq!(
            fleet.update(&path, &on_first, &settings),
            vec![Advance::Held]
        );
        assert_eq!(
            fleet.update(&path, &on_first, &settings),
            vec![Advance::Reached]
        );
        assert_eq!(fleet.references(&path), vec![Point::new(0.1, 0.0)]);
        // handed back by a stateless client: past its first sample already
        let mut resumed = FleetTracker::at(&[1]);
        let at_second = [Point::new(0.1, 0.0)];
        assert_eq!(
            resumed.update(&path, &at_second, &settings),
            vec![Advance::Reached]
        );
    }

    #[test]
    fn a_robot_exactly_epsilon_away_has_not_reached_its_point() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let settings = ReferenceSettings {
            epsilon_m: 0.05,
            stall_samples: 0,
            ..Default::default()
        };
        let mut t = ReferenceTracker::at(0);
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 0.05)], 0, &settings),
            Advance::Held
        );
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 0.0499)], 0, &settings),
            Advance::Reached
        );
        assert_eq!(t.index, 1);
    }

    #[test]
    fn progress_of_exactly_the_stall_threshold_is_not_progress() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let settings = ReferenceSettings {
            epsilon_m: 0.01,
            stall_samples: 1,
            stall_progress_m: 0.5,
            ..Default::default()
        };
        // from 2.0 m to 1.5 m: an improvement of exactly 0.5 m, so it stalls
        let mut t = ReferenceTracker::at(0);
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 2.0)], 0, &settings),
            Advance::Held
        );
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 1.5)], 0, &settings),
            Advance::Skipped
        );
        // a little more is progress
        let mut t = ReferenceTracker::at(0);
        t.update(&path, &[Point::new(0.0, 2.0)], 0, &settings);
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 1.4)], 0, &settings),
            Advance::Held
        );
    }

    #[test]
    fn preprocessing_removes_exactly_the_covered_points() {
        // Obstacle at (0.35, 0) radius 0.1, robot radius 0.055: covers |x - 0.35| < 0.155,
        // i.e. the points at 0.2, 0.3, 0.4, 0.5 (0.2 is 0.15 away: covered; 0.5 is 0.15: covered).
        let obs = [Circle::new(0.35, 0.0, 0.1)];
        let path = ReferencePath::preprocess(&square(), &obs, &[], 0.055, 0.0).expect("path");
        assert_eq!(path.source_index, vec![0, 1, 6, 7]);
        // Boundary: a point exactly at r + r_obs is removed (8) needs strictly greater.
        let pts = [Point::new(0.155, 0.0), Point::new(0.1551, 0.0)];
        let path = ReferencePath::preprocess(&pts, &[Circle::new(0.0, 0.0, 0.1)], &[], 0.055, 0.0)
            .expect("path");
        assert_eq!(path.source_index, vec![1]);
    }

    #[test]
    fn everything_covered_is_an_error() {
        let err =
            ReferencePath::preprocess(&square(), &[Circle::new(0.35, 0.0, 1.0)], &[], 0.055, 0.0)
                .unwrap_err();
        assert!(err.to_string().contains("path"));
    }

    #[test]
    fn initial_index_is_the_nearest_kept_point() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        assert_eq!(
            ReferenceTracker::new(&path, &Point::new(0.33, 0.2)).index,
            3
        );
    }

    #[test]
    fn update_advances_and_wraps() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let s = ReferenceSettings::default();
        let mut t = ReferenceTracker::at(7);
        assert_eq!(
            t.update(&path, &[Point::new(0.0, 0.5)], 0, &s),
            Advance::Held
        );
        assert_eq!(t.index, 7);
        assert_eq!(
            t.update(&path, &[Point::new(0.69, 0.01)], 0, &s),
            Advance::Reached
        );
        assert_eq!(t.index, 0);
        assert_eq!(t.reached, 1);
    }

    #[test]
    fn stall_rule_moves_on_after_no_progress() {
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let s = ReferenceSettings {
            stall_samples: 3,
            ..Default::default()
        };
        let mut t = ReferenceTracker::at(2);
        let p = Point::new(0.2, 0.5);
        let got: Vec<Advance> = (0..4).map(|_| t.update(&path, &[p], 0, &s)).collect();
        assert_eq!(
            got,
            vec![
                Advance::Held,
                Advance::Held,
                Advance::Held,
                Advance::Skipped
            ]
        );
        assert_eq!((t.index, t.skipped), (3, 1));
    }

    #[test]
    fn the_stall_rule_moves_on_to_a_point_in_plain_sight() {
        // points along y = 0 from x = 0 to 0.7; an obstacle at (0.35, 0.15) hides the points
        // at 0.3 to 0.7 from a robot at (0.1, 0.3), not the first ones
        let obs = [Circle::new(0.35, 0.15, 0.08)];
        let path = ReferencePath::preprocess(&square(), &obs, &[], 0.055, 0.0).expect("path");
        assert_eq!(path.len(), 8, "no point is covered");
        let robot = Point::new(0.1, 0.3);
        assert!(path.visible(&robot, 1) && !path.visible(&robot, 3) && !path.visible(&robot, 4));
        let s = ReferenceSettings {
            stall_samples: 2,
            ..Default::default()
        };
        let mut t = ReferenceTracker::at(3);
        // the first update sets the best distance, two more without progress fire the rule
        for _ in 0..3 {
            t.update(&path, &[robot], 0, &s);
        }
        let ahead = (1..=STALL_LOOKAHEAD)
            .find(|&k| path.visible(&robot, 3 + k))
            .expect("one of the next points is in sight");
        assert!(ahead > 1, "the next point is hidden");
        assert_eq!(t.index, (3 + ahead) % path.len());
        assert_eq!(t.skipped as usize, ahead);
    }

    #[test]
    fn the_stall_rule_moves_on_past_a_robot_in_its_way() {
        // points along y = 0 from x = 0 to 0.7; the robot stalls at (0, -0.3) with its
        // reference at 0.1; another robot stands at (0.28, 0.02), in the straight lines to
        // the points at 0.2 to 0.4 but not to 0.5
        let path = ReferencePath::preprocess(&square(), &[], &[], 0.055, 0.0).expect("path");
        let crowd = [Point::new(0.0, -0.3), Point::new(0.28, 0.02)];
        assert!(
            (2..=5).all(|k| path.visible(&crowd[0], k)),
            "no obstacle hides them"
        );
        let clear: Vec<bool> = (2..=5)
            .map(|k| path.clear_of_robots(&crowd, 0, k))
            .collect();
        assert_eq!(clear, vec![false, false, false, true]);
        let s = ReferenceSettings {
            stall_samples: 2,
            ..Default::default()
        };
        let mut t = ReferenceTracker::at(1);
        for _ in 0..3 {
            t.update(&path, &crowd, 0, &s);
        }
        assert_eq!(t.index, 5, "on to the first point clear of the other robot");
        assert_eq!(t.skipped, 4);
    }
}
