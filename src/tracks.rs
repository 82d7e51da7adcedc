//! The reference paths of a scenario and every robot's tracker on its own path: one path
//! for the paper's scene, one per tile for a tiled fleet.

use crate::error::Result;
use crate::scenario::Scenario;
use smpc_formulations::model::Point;
use smpc_formulations::reference::{Advance, FleetTracker, ReferencePath, ReferenceSettings};

/// Every path of a scenario, preprocessed, with the trackers of the robots that follow it.
#[derive(Debug, Clone)]
pub struct Tracks {
    /// Path 0 is the scenario's `path_points`, path t + 1 its `tracks[t]`.
    paths: Vec<ReferencePath>,
    /// The robots of each path, ascending.
    members: Vec<Vec<usize>>,
    trackers: Vec<FleetTracker>,
    /// Per robot: its path, and its place among that path's robots.
    place: Vec<(usize, usize)>,
}

impl Tracks {
    /// The paths of `scenario` preprocessed for robots of `robot_radius_m`, and a tracker per
    /// robot at its initial index (9).
    pub fn new(scenario: &Scenario, robot_radius_m: f64) -> Result<Self> {
        let n = scenario.starts.len();
        let mut paths = vec![scenario.reference_path(robot_radius_m)?];
        let mut path_of = vec![0usize; n];
        for (t, track) in scenario.tracks.iter().enumerate() {
            paths.push(scenario.preprocess(&track.path_points, robot_radius_m)?);
            for &i in &track.robots {
                path_of[i] = t + 1;
            }
        }
        let mut members = vec![Vec::new(); paths.len()];
        let mut place = Vec::with_capacity(n);
        for (i, &p) in path_of.iter().enumerate() {
            place.push((p, members[p].len()));
            members[p].push(i);
        }
        let trackers = paths
            .iter()
            .zip(&members)
            .map(|(path, robots)| {
                let starts: Vec<Point> =
                    robots.iter().map(|&i| scenario.starts[i].point()).collect();
                FleetTracker::new(path, &starts)
            })
            .collect();
        Ok(Self {
            paths,
            members,
            trackers,
            place,
        })
    }

    /// One sample: every robot's index follows the update rule on its own path. Returns, per
    /// robot, how its index moved.
    pub fn update(&mut self, positions: &[Point], settings: &ReferenceSettings) -> Vec<Advance> {
        let mut moved = vec![Advance::Held; positions.len()];
        for ((path, robots), tracker) in
            self.paths.iter().zip(&self.members).zip(&mut self.trackers)
        {
            let own: Vec<Point> = robots.iter().map(|&i| positions[i]).collect();
            for (&i, advance) in robots.iter().zip(tracker.update(path, &own, settings)) {
                moved[i] = advance;
            }
        }
        moved
    }

    /// Every robot's reference point.
    pub fn references(&self) -> Vec<Point> {
        self.place
            .iter()
            .map(|&(p, k)| *self.trackers[p].robots[k].reference(&self.paths[p]))
            .collect()
    }

    /// Robot `i`'s index into its own path.
    pub fn index(&self, i: usize) -> usize {
        let (p, k) = self.place[i];
        self.trackers[p].robots[k].index
    }

    /// Per robot, the reference points reached and skipped so far.
    pub fn counts(&self) -> (Vec<u64>, Vec<u64>) {
        self.place
            .iter()
            .map(|&(p, k)| {
                let t = &self.trackers[p].robots[k];
                (t.reached, t.skipped)
            })
            .unzip()
    }

    /// The scenario's own path (`path_points`), preprocessed.
    pub fn main_path(&self) -> &ReferencePath {
        &self.paths[0]
    }

    /// The further paths (the tiles' own), preprocessed.
    pub fn other_paths(&self) -> &[ReferencePath] {
        &self.paths[1..]
    }
}
