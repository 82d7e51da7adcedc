//! One crowd episode's scene, from its seed: the paper's arena with circular obstacles and
//! polygon walls, the robots on an ellipse each driving to the antipodal point (`docs/crowd.md`).

use crate::error::{Error, Result};
use crate::scenario::generate::place;
use crate::scenario::paths::PathKind;
use crate::scenario::{robot_id, Scenario};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
/// How far obstacles and walls keep from every start and goal, and from each other (m).
const CLEAR_M: f64 = 0.2;

/// An episode: the scenario (each robot on a track of one point, its goal) and the goals.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The scenario run.
    pub scenario: Scenario,
    /// Every robot's goal.
    pub goals: Vec<Point>,
}

/// The episode of `seed` with `robots` robots.
pub fn episode(seed: u64, robots: usize) -> Result<Episode> {
    if robots == 0 || robots > MAX_CROWD_ROBOTS {
        return Err(Error::invalid(
            "robots",
            format!("1 to {MAX_CROWD_ROBOTS} robots, got {robots}"),
        ));
    }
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
    let polygons = place(WALLS, "polygons", |kept: &[Polygon]| {
        let half = rng.gen_range(WALL_LENGTH_M.0..WALL_LENGTH_M.1) / 2.0;
        let (cx, cy) = (rng.gen_range(-0.9..0.9), rng.gen_range(-0.55..0.55));
        let a = rng.gen_range(0.0..std::f64::consts::PI);
        let (dx, dy) = (half * a.cos(), half * a.sin());
        let wall = Polygon::wall(
            Point::new(cx - dx, cy - dy),
            Point::new(cx + dx, cy + dy),
            WALL_THICKNESS_M,
        );
        let apart = |p: &Point, r: f64| wall.signed_distance(p) > r + CLEAR_M;
        let clear = ends.iter().all(|p| apart(p, 0.0))
            && obstacles.iter().all(|o| apart(&o.centre(), o.radius_m))
            && kept
                .iter()
                .all(|k| k.vertices.iter().all(|v| apart(v, 0.0)));
        Ok(clear.then_some(wall))
    })?;
    let scenario = Scenario {
        path: PathKind::Ellipse,
        seed,
        robot,
        modes: ModeLibrary::preset(ModePreset::Extended, &robot),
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
    Ok(Episode { scenario, goals })
}

impl Episode {
    /// Robot `i`'s nominal time to its goal (s): the straight distance at the fastest forward
    /// speed of its modes.
    pub fn nominal_time_s(&self, i: usize) -> f64 {
        let s = &self.scenario;
        let v = s
            .modes
            .unicycles(s.robot.inter_wheel_m)
            .iter()
            .map(|u| u.v_mps)
            .fold(0.0, f64::max)
            .max(1e-6);
        s.starts[i].point().distance(&self.goals[i]) / v
    }

    /// The longest nominal time of its robots (s).
    pub fn nominal_s(&self) -> f64 {
        (0..self.goals.len())
            .map(|i| self.nominal_time_s(i))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episodes_are_seeded_valid_and_cross_over() {
        let a = episode(4, 5).expect("episode");
        assert_eq!(a, episode(4, 5).expect("episode"));
        assert_ne!(
            a.scenario.obstacles,
            episode(5, 5).expect("e").scenario.obstacles
        );
        assert_eq!(a.scenario.polygons.len(), WALLS);
        for (s, g) in a.scenario.starts.iter().zip(&a.goals) {
            // the goal is the antipode: through the centre
            assert!((s.x_m + g.x_m).abs() < 1e-12 && (s.y_m + g.y_m).abs() < 1e-12);
        }
        assert!(a.nominal_s() > 8.0, "{}", a.nominal_s());
        assert!(episode(1, 20).is_ok() && episode(1, 21).is_err());
    }
}
