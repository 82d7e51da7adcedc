//! Several reference paths, each with the trackers of the robots that follow it: one path
//! for the paper's scene, one per tile of a tiled fleet (`docs/formulation.md`, section 11).

use crate::model::Point;
use crate::reference::{Advance, FleetTracker, ReferencePath, ReferenceSettings};

/// Every path with the trackers of the robots on it.
#[derive(Debug, Clone)]
pub struct Tracks {
    /// Path 0 is the main one.
    paths: Vec<ReferencePath>,
    /// The robots of each path, ascending.
    members: Vec<Vec<usize>>,
    trackers: Vec<FleetTracker>,
    /// Per robot: its path, and its place among that path's robots.
    place: Vec<(usize, usize)>,
}

impl Tracks {
    /// Robot i on path `path_of[i]` (an index into `paths`), at its initial index (9) from
    /// `starts[i]`.
    pub fn new(paths: Vec<ReferencePath>, path_of: &[usize], starts: &[Point]) -> Self {
        Self::build(paths, path_of, |path, robots| {
            let own: Vec<Point> = robots.iter().map(|&i| starts[i]).collect();
            FleetTracker::new(path, &own)
        })
    }

    /// Robot i on path `path_of[i]` at index `indices[i]` into it, past the first sample (a
    /// fleet created again goes on where it was).
    pub fn at(paths: Vec<ReferencePath>, path_of: &[usize], indices: &[usize]) -> Self {
        Self::build(paths, path_of, |_, robots| {
            let own: Vec<usize> = robots.iter().map(|&i| indices[i]).collect();
            FleetTracker::at(&own)
        })
    }

    /// Every path's stall rule sees these obstacles from now on (the kept points stay).
    pub fn see_obstacles(
        &mut self,
        obstacles: &[crate::geometry::Circle],
        polygons: &[crate::polygon::Polygon],
        robot_radius_m: f64,
        inflation_m: f64,
    ) {
        for path in &mut self.paths {
            path.see_obstacles(obstacles, polygons, robot_radius_m, inflation_m);
        }
    }

    fn build(
        paths: Vec<ReferencePath>,
        path_of: &[usize],
        tracker: impl Fn(&ReferencePath, &[usize]) -> FleetTracker,
    ) -> Self {
        let mut members = vec![Vec::new(); paths.len()];
        let mut place = Vec::with_capacity(path_of.len());
        for (i, &p) in path_of.iter().enumerate() {
            place.push((p, members[p].len()));
            members[p].push(i);
        }
        let trackers = paths
            .iter()
            .zip(&members)
            .map(|(path, robots)| tracker(path, robots))
            .collect();
        Self {
            paths,
            members,
            trackers,
            place,
        }
    }

    /// One sample: every robot's index follows the update rule on its own path. Returns, per
    /// robot, how its index moved.
    pub fn update(&mut self, positions: &[Point], settings: &ReferenceSettings) -> Vec<Advance> {
        let mut moved = vec![Advance::Held; positions.len()];
        for ((path, robots), tracker) in
            self.paths.iter().zip(&self.members).zip(&mut self.trackers)
        {
            let moves = tracker.update_among(path, positions, robots, settings);
            for (&i, advance) in robots.iter().zip(moves) {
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

    /// Every robot's index into its own path.
    pub fn indices(&self) -> Vec<usize> {
        (0..self.place.len()).map(|i| self.index(i)).collect()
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

    /// The main path (path 0).
    pub fn main_path(&self) -> &ReferencePath {
        &self.paths[0]
    }

    /// The further paths.
    pub fn other_paths(&self) -> &[ReferencePath] {
        &self.paths[1..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_of_another_path_can_stand_in_the_way_of_the_stall_rule() {
        // robot 0 follows points along y = 0 and stalls at (0, -0.3) with its reference at
        // 0.1; robot 1, on a path of its own, stands at (0.28, 0.02), in the straight lines
        // to the points at 0.2 to 0.4 but not to 0.5
        let line: Vec<Point> = (0..8).map(|k| Point::new(k as f64 * 0.1, 0.0)).collect();
        let far: Vec<Point> = (0..8).map(|k| Point::new(k as f64 * 0.1, 0.9)).collect();
        let path =
            |pts: &[Point]| ReferencePath::preprocess(pts, &[], &[], 0.055, 0.0).expect("path");
        let mut tracks = Tracks::at(vec![path(&line), path(&far)], &[0, 1], &[1, 0]);
        let crowd = [Point::new(0.0, -0.3), Point::new(0.28, 0.02)];
        let s = ReferenceSettings {
            stall_samples: 2,
            ..Default::default()
        };
        for _ in 0..3 {
            tracks.update(&crowd, &s);
        }
        assert_eq!(tracks.index(0), 5, "past the robot of the other path");
    }
}
