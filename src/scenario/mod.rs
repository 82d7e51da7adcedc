//! Scenarios: a path, obstacles and robot starts, generated from a seed (ChaCha, the same on
//! every machine), saved to and loaded from JSON with validation naming the field.

pub(crate) mod generate;
pub mod paths;
pub mod tracks;

pub use generate::GeneratorSettings;

use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use serde::{Deserialize, Serialize};
use smpc_formulations::Scene;
use smpc_formulations::{Arena, Circle, Polygon, AGENT_GROWTH_MPS};
use smpc_formulations::{FleetPaths, ReferencePath, ReferenceSettings, TrackSpec};
use smpc_formulations::{ModeLibrary, ModePreset};
use smpc_formulations::{Point, Pose, RobotParams, RobotPreset};

/// Everything a run needs: what the controller knows (scene, path) and where robots start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Which path this is (for labels).
    pub path: PathKind,
    /// The seed it was generated from (for labels; loading does not regenerate).
    pub seed: u64,
    /// Robot parameters (Robotarium defaults).
    pub robot: RobotParams,
    /// Mode library.
    pub modes: ModeLibrary,
    /// Sample time T (s).
    pub sample_time_s: f64,
    /// Arena.
    pub arena: Arena,
    /// Obstacles.
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles (walls, shelves), vertices counter-clockwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<Polygon>,
    /// Start poses, one per robot.
    pub starts: Vec<Pose>,
    /// The reference path before preprocessing, closed, counter-clockwise.
    pub path_points: Vec<Point>,
    /// Reference logic (epsilon, stall rule).
    pub reference: ReferenceSettings,
    /// Further reference paths, each followed by the robots it names by id (robot i of
    /// `starts` is `r{i}`, see [`robot_id`]): a tiled fleet, or a goal per robot; the robots
    /// no track names follow `path_points`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tracks: Vec<TrackSpec>,
}

/// Largest number of robots a scenario may hold.
pub const MAX_ROBOTS: usize = 1000;

/// Robots per tile of a tiled scenario (the paper's scene).
pub const ROBOTS_PER_TILE: usize = 5;

/// The id of robot `i` of a scenario (its tracks name robots so, and so do its fleets in the
/// service).
pub fn robot_id(i: usize) -> String {
    format!("r{i}")
}

impl Scenario {
    /// The scenario with robot `preset`, its modes rebuilt for that robot (the `extended`
    /// preset, or `modes`).
    pub fn with_robot(mut self, preset: RobotPreset, modes: Option<ModePreset>) -> Self {
        self.robot = RobotParams::preset(preset);
        self.modes = ModeLibrary::preset(modes.unwrap_or_default(), &self.robot);
        self
    }

    /// Parses and validates a scenario from JSON.
    pub fn from_json(text: &str) -> Result<Self> {
        let mut de = serde_json::Deserializer::from_str(text);
        let s: Scenario = serde_path_to_error::deserialize(&mut de).map_err(|e| Error::Json {
            context: format!("scenario JSON at `{}`", e.path()),
            source: e.into_inner(),
        })?;
        s.validate()?;
        Ok(s)
    }

    /// Reads a scenario file.
    pub fn load(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
        Self::from_json(&text)
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Json {
            context: "writing scenario".into(),
            source: e,
        })
    }

    /// The controller's scene.
    pub fn scene(&self) -> Scene {
        Scene {
            robot: self.robot,
            modes: self.modes.clone(),
            sample_time_s: self.sample_time_s,
            arena: self.arena,
            obstacles: self.obstacles.clone(),
            polygons: self.polygons.clone(),
            agent_growth_mps: AGENT_GROWTH_MPS,
        }
    }

    /// The preprocessed path (8), obstacles inflated by the radius plus `inflation_m`.
    pub fn reference_path(&self, robot_radius_m: f64) -> Result<ReferencePath> {
        Ok(self.preprocess(&self.path_points, robot_radius_m)?)
    }

    /// The path `points` preprocessed by (8) in this scenario: the points inside the
    /// obstacles, inflated by the radius plus `inflation_m`, dropped.
    pub fn preprocess(
        &self,
        points: &[Point],
        robot_radius_m: f64,
    ) -> smpc_formulations::Result<ReferencePath> {
        ReferencePath::preprocess(
            points,
            &self.obstacles,
            &self.polygons,
            robot_radius_m,
            self.reference.inflation_m,
        )
    }

    /// The ids of the robots, `r0` to `r{n-1}` in the order of `starts`.
    pub fn robot_ids(&self) -> Vec<String> {
        (0..self.starts.len()).map(robot_id).collect()
    }

    /// Every path preprocessed for robots of `robot_radius_m` (path 0 `path_points`, path
    /// t + 1 `tracks[t].path`) and the path each robot follows, checked as the service
    /// checks a fleet's.
    pub fn fleet_paths(&self, robot_radius_m: f64) -> Result<FleetPaths> {
        Ok(FleetPaths::new(
            &self.path_points,
            &self.tracks,
            &self.robot_ids(),
            |points| self.preprocess(points, robot_radius_m),
        )?)
    }

    /// Checks every field: the scene, the reference settings, robots inside the arena,
    /// apart from each other and from obstacles, obstacles inside the arena, the path.
    pub fn validate(&self) -> Result<()> {
        self.scene().validate()?;
        self.reference.validate("reference.")?;
        if self.starts.is_empty() {
            return Err(Error::invalid("starts", "at least one robot is needed"));
        }
        if self.starts.len() > MAX_ROBOTS {
            return Err(Error::invalid(
                "starts",
                format!("at most {MAX_ROBOTS} robots"),
            ));
        }
        let r = self.robot.radius_m;
        for (j, o) in self.obstacles.iter().enumerate() {
            if !self.arena.contains(&o.centre()) {
                return Err(Error::invalid(
                    format!("obstacles[{j}]"),
                    "centre lies outside the arena",
                ));
            }
        }
        for (i, p) in self.starts.iter().enumerate() {
            p.validate(&format!("starts[{i}]."))?;
            if self.arena.clearance(&p.point(), r) < 0.0 {
                return Err(Error::invalid(
                    format!("starts[{i}]"),
                    "robot does not fit inside the arena",
                ));
            }
            for (j, o) in self.obstacles.iter().enumerate() {
                if p.point().distance(&o.centre()) <= r + o.radius_m {
                    return Err(Error::invalid(
                        format!("starts[{i}]"),
                        format!("robot overlaps obstacles[{j}]"),
                    ));
                }
            }
            for (j, g) in self.polygons.iter().enumerate() {
                if g.signed_distance(&p.point()) <= r {
                    return Err(Error::invalid(
                        format!("starts[{i}]"),
                        format!("robot overlaps polygons[{j}]"),
                    ));
                }
            }
            for (k, q) in self.starts[..i].iter().enumerate() {
                if p.point().distance(&q.point()) <= 2.0 * r {
                    return Err(Error::invalid(
                        format!("starts[{i}]"),
                        format!("robot overlaps starts[{k}]"),
                    ));
                }
            }
        }
        if self.path_points.len() < 2 {
            return Err(Error::invalid(
                "path_points",
                "at least 2 points are needed",
            ));
        }
        self.fleet_paths(r)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generator_is_deterministic_and_valid() {
        let g = GeneratorSettings::default();
        for path in PathKind::ALL {
            let a = Scenario::generate(path, 7, &g).expect("scenario");
            let b = Scenario::generate(path, 7, &g).expect("scenario");
            assert_eq!(a, b);
            a.validate().expect("valid");
            assert_eq!((a.obstacles.len(), a.starts.len()), (6, 5));
            let c = Scenario::generate(path, 8, &g).expect("scenario");
            assert_ne!(a.obstacles, c.obstacles);
        }
    }

    #[test]
    fn generator_output_is_pinned() {
        // The same seed must give the same scenario on every machine: ChaCha8 and rand's
        // uniform sampling are portable, and these numbers pin them.
        let s = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())
            .expect("scenario");
        let o = s.obstacles[0];
        assert_eq!(
            format!("{:.9} {:.9} {:.9}", o.x_m, o.y_m, o.radius_m),
            "0.340271391 -0.376334493 0.082825292"
        );
        let p = s.starts[4];
        assert_eq!(
            format!("{:.9} {:.9} {:.9}", p.x_m, p.y_m, p.theta_rad),
            "-0.077254048 -0.752719090 3.068082693"
        );
    }

    #[test]
    fn a_tiled_fleet_has_a_path_per_tile_and_keeps_the_paper_density() {
        let g = GeneratorSettings::default();
        let s = Scenario::tiled(PathKind::Drop, 1, 23, &g).expect("tiled");
        assert_eq!(s.starts.len(), 23);
        // five tiles: the first on `path_points`, four more tracks, the last with 3 robots
        assert_eq!(s.tracks.len(), 4);
        assert_eq!(s.tracks[3].robots, ["r20", "r21", "r22"]);
        let back = Scenario::from_json(&s.to_json().expect("json")).expect("parse");
        assert_eq!(back, s);
        assert_eq!(s.obstacles.len(), 5 * 6);
        let a = Arena::default();
        let tile_area = (a.x_max_m - a.x_min_m) * (a.y_max_m - a.y_min_m);
        let area = (s.arena.x_max_m - s.arena.x_min_m) * (s.arena.y_max_m - s.arena.y_min_m);
        assert!(
            (area / tile_area - 6.0).abs() < 1e-9,
            "3 x 2 tiles, one empty"
        );
        // the same tile as the paper's scene where it is one
        let one = Scenario::tiled(PathKind::Ellipse, 1, 5, &g).expect("one tile");
        assert_eq!(
            one,
            Scenario::generate(PathKind::Ellipse, 1, &g).expect("scene")
        );
        // a robot on two tracks, or on none that exists, is named
        let mut bad = s.clone();
        bad.tracks[1].robots.push(robot_id(20));
        let e = bad.validate().expect_err("robot 20 twice").to_string();
        assert!(
            e.contains("tracks[3].robots[0]") && e.contains("two tracks"),
            "{e}"
        );
        bad.tracks[1].robots[5] = robot_id(99);
        let e = bad.validate().expect_err("no robot 99").to_string();
        assert!(
            e.contains("tracks[1].robots[5]") && e.contains("`r99` is not one of"),
            "{e}"
        );
    }

    #[test]
    fn json_round_trip() {
        let s =
            Scenario::generate(PathKind::Star, 3, &GeneratorSettings::default()).expect("scenario");
        let back = Scenario::from_json(&s.to_json().expect("json")).expect("parse");
        assert_eq!(s, back);
    }
}
