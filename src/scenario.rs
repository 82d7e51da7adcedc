//! Scenarios: a path, obstacles and robot starts, generated from a seed (ChaCha, the same on
//! every machine), saved to and loaded from JSON with validation naming the field.

use crate::error::{Error, Result};
use crate::paths::{sample_path, PathKind};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use smpc_formulations::geometry::{Arena, Circle};
use smpc_formulations::model::{Point, Pose, RobotParams, RobotPreset};
use smpc_formulations::modes::{ModeLibrary, ModePreset};
use smpc_formulations::problem::Scene;
use smpc_formulations::reference::{ReferencePath, ReferenceSettings};

/// Parameters of the scenario generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorSettings {
    /// Number of robots (paper: 5).
    pub robots: usize,
    /// Number of obstacles (paper: 6).
    pub obstacles: usize,
    /// Smallest obstacle radius (m).
    pub obstacle_radius_min_m: f64,
    /// Largest obstacle radius (m).
    pub obstacle_radius_max_m: f64,
    /// Free gap kept between two obstacles and between an obstacle and a wall (m), so that
    /// a robot fits through.
    pub obstacle_gap_m: f64,
    /// Distance between the path and the arena walls (m).
    pub path_margin_m: f64,
    /// Spacing of the reference points along the path (m).
    pub reference_spacing_m: f64,
    /// Clearance of a start from obstacles, walls and other robots (m).
    pub start_clearance_m: f64,
    /// Mode preset written into the scenario.
    pub modes: ModePreset,
}

impl Default for GeneratorSettings {
    fn default() -> Self {
        Self {
            robots: 5,
            obstacles: 6,
            obstacle_radius_min_m: 0.08,
            obstacle_radius_max_m: 0.2,
            obstacle_gap_m: 0.25,
            path_margin_m: 0.2,
            reference_spacing_m: 0.2,
            start_clearance_m: 0.1,
            modes: ModePreset::Extended,
        }
    }
}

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
    /// Start poses, one per robot.
    pub starts: Vec<Pose>,
    /// The reference path before preprocessing, closed, counter-clockwise.
    pub path_points: Vec<Point>,
    /// Reference logic (epsilon, stall rule).
    pub reference: ReferenceSettings,
}

/// Largest number of robots a scenario may hold.
pub const MAX_ROBOTS: usize = 100;

impl Scenario {
    /// The scenario with robot `preset`, its modes rebuilt for that robot (the `extended`
    /// preset, or `modes`).
    pub fn with_robot(mut self, preset: RobotPreset, modes: Option<ModePreset>) -> Self {
        self.robot = RobotParams::preset(preset);
        self.modes = ModeLibrary::preset(modes.unwrap_or_default(), &self.robot);
        self
    }

    /// Generates the scenario for `path` and `seed`.
    pub fn generate(path: PathKind, seed: u64, settings: &GeneratorSettings) -> Result<Self> {
        let robot = RobotParams::default();
        let arena = Arena::default();
        Self::generate_in(path, seed, settings, robot, arena)
    }

    /// Generates in a given arena (larger arenas for scaling runs).
    pub fn generate_in(
        path: PathKind,
        seed: u64,
        settings: &GeneratorSettings,
        robot: RobotParams,
        arena: Arena,
    ) -> Result<Self> {
        let path_points = sample_path(
            path,
            &arena,
            settings.path_margin_m,
            settings.reference_spacing_m,
        )?;
        // one stream per path and seed, so paths with the same seed differ
        let mut rng = ChaCha8Rng::seed_from_u64(
            seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(path as u64 + 1)),
        );
        let (r_lo, r_hi) = (
            settings.obstacle_radius_min_m,
            settings.obstacle_radius_max_m,
        );
        if !(r_lo > 0.0 && r_hi >= r_lo) {
            return Err(Error::invalid(
                "obstacle_radius_min_m",
                "needs 0 < min <= max",
            ));
        }
        let gap = settings.obstacle_gap_m;
        const TRIES: usize = 20_000;
        let mut obstacles: Vec<Circle> = Vec::new();
        let mut tries = 0;
        while obstacles.len() < settings.obstacles {
            tries += 1;
            if tries > TRIES {
                return Err(Error::invalid(
                    "obstacles",
                    format!("could not place {} obstacles", settings.obstacles),
                ));
            }
            let rad = rng.gen_range(r_lo..=r_hi);
            let lo_x = arena.x_min_m + rad + gap;
            let hi_x = arena.x_max_m - rad - gap;
            let lo_y = arena.y_min_m + rad + gap;
            let hi_y = arena.y_max_m - rad - gap;
            if lo_x >= hi_x || lo_y >= hi_y {
                return Err(Error::invalid(
                    "obstacle_radius_max_m",
                    "obstacles do not fit in the arena",
                ));
            }
            let c = Circle::new(rng.gen_range(lo_x..hi_x), rng.gen_range(lo_y..hi_y), rad);
            let apart = obstacles
                .iter()
                .all(|o| o.centre().distance(&c.centre()) > o.radius_m + c.radius_m + gap);
            // every obstacle should matter: keep it near the path so it covers or crowds it
            let near_path = path_points
                .iter()
                .any(|p| p.distance(&c.centre()) < c.radius_m + 2.0 * gap);
            if apart && near_path {
                obstacles.push(c);
            }
        }
        let clear = settings.start_clearance_m;
        let mut starts: Vec<Pose> = Vec::new();
        tries = 0;
        while starts.len() < settings.robots {
            tries += 1;
            if tries > TRIES {
                return Err(Error::invalid(
                    "robots",
                    format!("could not place {} robots", settings.robots),
                ));
            }
            let m = robot.radius_m + clear;
            let p = Pose::new(
                rng.gen_range(arena.x_min_m + m..arena.x_max_m - m),
                rng.gen_range(arena.y_min_m + m..arena.y_max_m - m),
                rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
            );
            let ok_obs = obstacles
                .iter()
                .all(|o| p.point().distance(&o.centre()) > o.radius_m + robot.radius_m + clear);
            let ok_rob = starts
                .iter()
                .all(|q| q.point().distance(&p.point()) > 2.0 * robot.radius_m + clear);
            if ok_obs && ok_rob {
                starts.push(p);
            }
        }
        let scenario = Self {
            path,
            seed,
            robot,
            modes: ModeLibrary::preset(settings.modes, &robot),
            sample_time_s: 0.033,
            arena,
            obstacles,
            starts,
            path_points,
            reference: ReferenceSettings::default(),
        };
        scenario.validate()?;
        Ok(scenario)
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
        }
    }

    /// The preprocessed path (8), obstacles inflated by the radius plus `inflation_m`.
    pub fn reference_path(&self, robot_radius_m: f64) -> Result<ReferencePath> {
        Ok(ReferencePath::preprocess(
            &self.path_points,
            &self.obstacles,
            robot_radius_m,
            self.reference.inflation_m,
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
        self.reference_path(r)?;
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
    fn json_round_trip() {
        let s =
            Scenario::generate(PathKind::Star, 3, &GeneratorSettings::default()).expect("scenario");
        let back = Scenario::from_json(&s.to_json().expect("json")).expect("parse");
        assert_eq!(s, back);
    }
}
