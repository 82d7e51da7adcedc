//! Several reference paths, each with the trackers of the robots that follow it: one path
//! for the paper's scene, one per tile of a tiled fleet (`docs/formulation.md`, section 11).

use crate::error::{Error, Result};
use crate::model::Point;
use crate::reference::{Advance, FleetTracker, ReferencePath, ReferenceSettings};
use serde::{Deserialize, Serialize};

/// A further reference path and the robots that follow it, by id: a fleet of several tiles
/// or lanes in one arena. A path of one point is a goal (the robot drives there and stays).
/// Scenario files, the service's fleets and the simulator all describe tracks this way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// The closed reference path, in order, before preprocessing.
    pub path: Vec<Point>,
    /// The ids of the robots that follow it (each on one track at most).
    pub robots: Vec<String>,
}

/// A fleet's reference paths preprocessed (8), and the path each robot follows.
#[derive(Debug, Clone)]
pub struct FleetPaths {
    /// Path 0 is the main one, path t + 1 is `tracks[t]`'s.
    pub paths: Vec<ReferencePath>,
    /// Every robot's path (an index into `paths`).
    pub path_of: Vec<usize>,
}

impl FleetPaths {
    /// The main path `path` and every track's, each preprocessed by `preprocess` (errors
    /// named by their field, `path[3].x_m` or `tracks[1].path[3].x_m`); robot `ids[i]` on
    /// the track that names it, else on the main path. An empty track, or a robot a track
    /// names that is not in `ids` or is on two tracks, is refused naming the field.
    pub fn new(
        path: &[Point],
        tracks: &[TrackSpec],
        ids: &[String],
        preprocess: impl Fn(&[Point]) -> Result<ReferencePath>,
    ) -> Result<Self> {
        let mut paths = Vec::with_capacity(tracks.len() + 1);
        paths.push(preprocess(path)?);
        let mut path_of: Vec<Option<usize>> = vec![None; ids.len()];
        for (t, track) in tracks.iter().enumerate() {
            let field = format!("tracks[{t}].path");
            if track.path.is_empty() {
                return Err(Error::invalid(field, "at least 1 point is needed"));
            }
            paths.push(preprocess(&track.path).map_err(|e| e.renamed("path", &field))?);
            for (k, id) in track.robots.iter().enumerate() {
                let field = format!("tracks[{t}].robots[{k}]");
                let i = ids.iter().position(|x| x == id).ok_or_else(|| {
                    Error::invalid(&field, format!("`{id}` is not one of the fleet's robots"))
                })?;
                if path_of[i].replace(t + 1).is_some() {
                    return Err(Error::invalid(field, format!("`{id}` is on two tracks")));
                }
            }
        }
        Ok(Self {
            paths,
            path_of: path_of.into_iter().map(|p| p.unwrap_or(0)).collect(),
        })
    }

    /// Every robot's tracker at its initial index (9) from `starts`.
    pub fn tracks(&self, starts: &[Point]) -> Tracks {
        Tracks::new(self.paths.clone(), &self.path_of, starts)
    }

    /// Every robot's tracker at `indices[i]` into its own path (a fleet created again goes
    /// on where it was).
    pub fn tracks_at(&self, indices: &[usize]) -> Tracks {
        Tracks::at(self.paths.clone(), &self.path_of, indices)
    }

    /// The path robot `i` follows.
    pub fn path_of_robot(&self, i: usize) -> &ReferencePath {
        &self.paths[self.path_of[i]]
    }
}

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
