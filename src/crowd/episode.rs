//! One crowd episode's scene, from its seed: the paper's arena with circular obstacles and
//! polygon walls, and the robots' course: each driving to the antipodal point of an ellipse
//! (the swap), or one lap of one of the paper's paths in its own scene (`docs/crowd.md`).

use crate::error::{Error, Result};
use crate::scenario::generate::{place, GeneratorSettings};
use crate::scenario::paths::PathKind;
use crate::scenario::{robot_id, Scenario};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use smpc_formulations::TrackSpec;
use smpc_formulations::{
    Arena, Circle, ModeLibrary, ModePreset, Point, Polygon, Pose, ReferenceSettings, RobotParams,
};

/// Most robots an episode holds (they stand 0.3 m apart on the ellipse at most).
pub const MAX_CROWD_ROBOTS: usize = 20;

/// Semi-axes of the ellipse the robots start on and cross (m).
const ELLIPSE_M: (f64, f64) = (1.3, 0.8);
/// Circular obstacles of an episode, and their radii (m).
const OBSTACLES: usize = 3;
const OBSTACLE_RADIUS_M: (f64, f64) = (0.05, 0.1);
/// Polygon walls of an episode, their lengths and thickness (m).
const WALLS: usize = 2;
const WALL_LENGTH_M: (f64, f64) = (0.3, 0.5);
const WALL_THICKNESS_M: f64 = 0.04;
/// Where a swap's walls are centred: within this of the centre (m), where the robots cross.
const SWAP_WALLS_WITHIN_M: (f64, f64) = (0.9, 0.55);
/// How far obstacles and walls keep from every start and goal (and a path's points), and
/// from each other (m).
const CLEAR_M: f64 = 0.2;

/// What the robots of an episode do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Course {
    /// Every robot from an ellipse to its antipodal point, through the middle.
    #[default]
    Swap,
    /// One lap of the paper's ellipse, in the paper's scene of it.
    Ellipse,
    /// One lap of the paper's cardioid.
    Cardioid,
    /// One lap of the paper's drop.
    Drop,
    /// One lap of the paper's star.
    Star,
}

impl Course {
    /// The lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self.path() {
            None => "swap",
            Some(path) => path.as_str(),
        }
    }

    /// The paper's path the robots follow, if they follow one.
    pub fn path(&self) -> Option<PathKind> {
        match self {
            Course::Swap => None,
            Course::Ellipse => Some(PathKind::Ellipse),
            Course::Cardioid => Some(PathKind::Cardioid),
            Course::Drop => Some(PathKind::Drop),
            Course::Star => Some(PathKind::Star),
        }
    }
}

/// What every robot of an episode must do to finish.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// Drive to its goal (one per robot) and stay.
    Goals(Vec<Point>),
    /// Reach this many of the path's reference points: one lap from where it joins it.
    Lap {
        /// Reference points in a lap.
        references: u64,
        /// The lap's length (m).
        length_m: f64,
    },
}

/// An episode: the scenario run and what its robots must do.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The scenario run.
    pub scenario: Scenario,
    /// What every robot must do.
    pub task: Task,
}

/// The episode of `seed` with `robots` robots on `course`, the robots moving in the mode
/// library `modes`.
pub fn episode(seed: u64, robots: usize, course: Course, modes: ModePreset) -> Result<Episode> {
    if robots == 0 || robots > MAX_CROWD_ROBOTS {
        return Err(Error::invalid(
            "robots",
            format!("1 to {MAX_CROWD_ROBOTS} robots, got {robots}"),
        ));
    }
    match course.path() {
        None => swap(seed, robots, modes),
        Some(path) => lap(seed, robots, path, modes),
    }
}

/// `count` walls (thin rectangles at any angle) centred within `within_m` (half-width,
/// half-height) of the arena's centre, more than [`CLEAR_M`] from every point of `clear_of`,
/// every obstacle and each other.
fn walls(
    rng: &mut ChaCha8Rng,
    count: usize,
    within_m: (f64, f64),
    clear_of: &[Point],
    obstacles: &[Circle],
) -> Result<Vec<Polygon>> {
    place(count, "polygons", |kept: &[Polygon]| {
        let half = rng.gen_range(WALL_LENGTH_M.0..WALL_LENGTH_M.1) / 2.0;
        let cx = rng.gen_range(-within_m.0..within_m.0);
        let cy = rng.gen_range(-within_m.1..within_m.1);
        let a = rng.gen_range(0.0..std::f64::consts::PI);
        let (dx, dy) = (half * a.cos(), half * a.sin());
        let wall = Polygon::wall(
            Point::new(cx - dx, cy - dy),
            Point::new(cx + dx, cy + dy),
            WALL_THICKNESS_M,
        );
        let apart = |p: &Point, r: f64| wall.signed_distance(p) > r + CLEAR_M;
        let clear = clear_of.iter().all(|p| apart(p, 0.0))
            && obstacles.iter().all(|o| apart(&o.centre(), o.radius_m))
            && kept
                .iter()
                .all(|k| k.vertices.iter().all(|v| apart(v, 0.0)));
        Ok(clear.then_some(wall))
    })
}

/// The paper's scene of `path` for `seed` (its obstacles, the robots' starts) with walls
/// clear of the path, every robot to drive one lap of it in the mode library `modes`.
fn lap(seed: u64, robots: usize, path: PathKind, modes: ModePreset) -> Result<Episode> {
    let settings = GeneratorSettings {
        robots,
        modes,
        ..GeneratorSettings::default()
    };
    let mut scenario = Scenario::generate(path, seed, &settings)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4c41_5053_2121_2121);
    let starts: Vec<Point> = scenario.starts.iter().map(Pose::point).collect();
    let clear_of: Vec<Point> = scenario
        .path_points
        .iter()
        .chain(&starts)
        .copied()
        .collect();
    // anywhere in the arena: the paper's paths fill its middle
    let a = &scenario.arena;
    let within_m = (
        (a.x_max_m - a.x_min_m) / 2.0 - CLEAR_M,
        (a.y_max_m - a.y_min_m) / 2.0 - CLEAR_M,
    );
    scenario.polygons = walls(&mut rng, WALLS, within_m, &clear_of, &scenario.obstacles)?;
    scenario.validate()?;
    let points = scenario.reference_path(scenario.robot.radius_m)?.points;
    let length_m = points
        .iter()
        .zip(points.iter().cycle().skip(1))
        .map(|(a, b)| a.distance(b))
        .sum();
    Ok(Episode {
        scenario,
        task: Task::Lap {
            references: points.len() as u64,
            length_m,
        },
    })
}

/// The swap of `seed` with `robots` robots moving in the mode library `modes`.
fn swap(seed: u64, robots: usize, modes: ModePreset) -> Result<Episode> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4352_4f57_4453_2121);
    let robot = RobotParams::default();
    let arena = Arena::default();
    let turn = std::f64::consts::TAU / robots as f64;
    let offset = rng.gen_range(0.0..turn);
    let on_ellipse = |a: f64| Point::new(ELLIPSE_M.0 * a.cos(), ELLIPSE_M.1 * a.sin());
    let angles: Vec<f64> = (0..robots).map(|i| offset + turn * i as f64).collect();
    let starts: Vec<Pose> = angles
        .iter()
        .map(|&a| {
            let p = on_ellipse(a);
            Pose::new(p.x_m, p.y_m, (-p.y_m).atan2(-p.x_m))
        })
        .collect();
    let goals: Vec<Point> = angles
        .iter()
        .map(|&a| on_ellipse(a + std::f64::consts::PI))
        .collect();
    let ends: Vec<Point> = starts
        .iter()
        .map(Pose::point)
        .chain(goals.clone())
        .collect();
    let obstacles = place(OBSTACLES, "obstacles", |kept: &[Circle]| {
        let r = rng.gen_range(OBSTACLE_RADIUS_M.0..OBSTACLE_RADIUS_M.1);
        let c = Circle::new(rng.gen_range(-0.9..0.9), rng.gen_range(-0.55..0.55), r);
        let clear = ends.iter().all(|p| p.distance(&c.centre()) > r + CLEAR_M)
            && kept
                .iter()
                .all(|o| o.centre().distance(&c.centre()) > o.radius_m + r + CLEAR_M);
        Ok(clear.then_some(c))
    })?;
    let polygons = walls(&mut rng, WALLS, SWAP_WALLS_WITHIN_M, &ends, &obstacles)?;
    let scenario = Scenario {
        path: PathKind::Ellipse,
        seed,
        robot,
        modes: ModeLibrary::preset(modes, &robot),
        sample_time_s: 0.033,
        arena,
        obstacles,
        polygons,
        starts,
        // every robot follows its own goal; the main path is the ring of goals
        path_points: goals.clone(),
        reference: ReferenceSettings {
            stall_samples: 0,
            ..ReferenceSettings::default()
        },
        tracks: goals
            .iter()
            .enumerate()
            .map(|(i, g)| TrackSpec {
                path: vec![*g],
                robots: vec![robot_id(i)],
            })
            .collect(),
    };
    scenario.validate()?;
    Ok(Episode {
        scenario,
        task: Task::Goals(goals),
    })
}

impl Episode {
    /// Robot `i`'s nominal time (s) at the fastest forward speed of its modes: to its goal
    /// in a straight line, or to the path's nearest point and one lap along it.
    pub fn nominal_time_s(&self, i: usize) -> f64 {
        let s = &self.scenario;
        let v = s
            .modes
            .unicycles(s.robot.inter_wheel_m)
            .iter()
            .map(|u| u.v_mps)
            .fold(0.0, f64::max)
            .max(1e-6);
        let start = s.starts[i].point();
        let distance_m = match &self.task {
            Task::Goals(goals) => start.distance(&goals[i]),
            Task::Lap { length_m, .. } => {
                let join = s
                    .path_points
                    .iter()
                    .map(|p| p.distance(&start))
                    .fold(f64::INFINITY, f64::min);
                join + length_m
            }
        };
        distance_m / v
    }

    /// The longest nominal time of its robots (s).
    pub fn nominal_s(&self) -> f64 {
        (0..self.scenario.starts.len())
            .map(|i| self.nominal_time_s(i))
            .fold(0.0, f64::max)
    }

    /// The reference points every robot must reach to finish: its goal, or a lap's.
    pub fn references_to_reach(&self) -> u64 {
        match &self.task {
            Task::Goals(_) => 1,
            Task::Lap { references, .. } => *references,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episodes_are_seeded_valid_and_cross_over() {
        let a = episode(4, 5, Course::Swap, ModePreset::Agile).expect("episode");
        assert_eq!(
            a,
            episode(4, 5, Course::Swap, ModePreset::Agile).expect("episode")
        );
        assert_ne!(
            a.scenario.obstacles,
            episode(5, 5, Course::Swap, ModePreset::Agile)
                .expect("e")
                .scenario
                .obstacles
        );
        assert_eq!(a.scenario.polygons.len(), WALLS);
        // the modes asked for, the rest of the episode the same
        let robot = &a.scenario.robot;
        assert_eq!(
            a.scenario.modes,
            ModeLibrary::preset(ModePreset::Agile, robot)
        );
        let mut extended = episode(4, 5, Course::Swap, ModePreset::Extended).expect("episode");
        assert_eq!(
            extended.scenario.modes,
            ModeLibrary::preset(ModePreset::Extended, robot)
        );
        extended.scenario.modes = a.scenario.modes.clone();
        assert_eq!(a, extended);
        let Task::Goals(goals) = &a.task else {
            panic!("a swap has goals: {:?}", a.task)
        };
        for (s, g) in a.scenario.starts.iter().zip(goals) {
            // the goal is the antipode: through the centre
            assert!((s.x_m + g.x_m).abs() < 1e-12 && (s.y_m + g.y_m).abs() < 1e-12);
        }
        assert!(a.nominal_s() > 8.0, "{}", a.nominal_s());
        assert_eq!(a.references_to_reach(), 1);
        assert!(
            episode(1, 20, Course::Swap, ModePreset::Agile).is_ok()
                && episode(1, 21, Course::Swap, ModePreset::Agile).is_err()
        );
    }

    #[test]
    fn a_lap_is_the_papers_scene_with_walls_clear_of_its_path() {
        let e = episode(3, 5, Course::Drop, ModePreset::Agile).expect("episode");
        assert_eq!(
            e,
            episode(3, 5, Course::Drop, ModePreset::Agile).expect("episode")
        );
        let paper = Scenario::generate(PathKind::Drop, 3, &GeneratorSettings::default())
            .expect("the paper's scene");
        assert_eq!(
            (
                &e.scenario.obstacles,
                &e.scenario.starts,
                &e.scenario.path_points
            ),
            (&paper.obstacles, &paper.starts, &paper.path_points)
        );
        assert_eq!(e.scenario.polygons.len(), WALLS);
        for wall in &e.scenario.polygons {
            for p in &e.scenario.path_points {
                assert!(wall.signed_distance(p) > CLEAR_M, "{p:?} by {wall:?}");
            }
        }
        let Task::Lap {
            references,
            length_m,
        } = e.task
        else {
            panic!("a lap: {:?}", e.task)
        };
        // a lap is every point the preprocessing keeps (those in an obstacle are dropped);
        // the drop's points are 0.2 m apart, a lap about 5 m
        let kept = e
            .scenario
            .reference_path(e.scenario.robot.radius_m)
            .expect("path");
        assert_eq!(references, kept.points.len() as u64);
        assert!(references <= e.scenario.path_points.len() as u64 && references > 10);
        assert!((4.0..8.0).contains(&length_m), "{length_m}");
        // one lap at 0.2 m/s at least, and the way to the path
        assert!(
            e.nominal_time_s(0) >= length_m / 0.2,
            "{}",
            e.nominal_time_s(0)
        );
        assert!(episode(1, 0, Course::Star, ModePreset::Agile).is_err());
        // every path's scene has room for its walls
        for course in [
            Course::Ellipse,
            Course::Cardioid,
            Course::Drop,
            Course::Star,
        ] {
            for seed in 1..=20 {
                assert!(
                    episode(seed, 5, course, ModePreset::Agile).is_ok(),
                    "{course:?} seed {seed}"
                );
            }
        }
    }
}
