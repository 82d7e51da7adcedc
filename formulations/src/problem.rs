//! The typed problem: the scene (robot, modes, arena, obstacles, sample time) and one
//! sample's fleet state (measured poses and current references).

use crate::agents::{validate_agents, MovingAgent, MAX_AGENT_SPEED_MPS};
use crate::error::{check_between, Error, Result};
use crate::geometry::{Arena, Circle};
use crate::model::{Point, Pose, RobotParams};
use crate::modes::ModeLibrary;
use crate::polygon::Polygon;
use serde::{Deserialize, Serialize};

/// What stays fixed over a run: the robots, their modes, the arena and the obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Parameters shared by every robot of the fleet.
    pub robot: RobotParams,
    /// The motion modes.
    pub modes: ModeLibrary,
    /// Sample time T (s). Robotarium default 0.033.
    pub sample_time_s: f64,
    /// The arena.
    pub arena: Arena,
    /// Static circular obstacles.
    pub obstacles: Vec<Circle>,
    /// Static convex polygonal obstacles (walls, shelves).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<Polygon>,
    /// How fast a moving agent's predicted disc grows with the look-ahead (m/s): the
    /// uncertainty of its constant-velocity prediction.
    #[serde(default = "default_agent_growth_mps")]
    pub agent_growth_mps: f64,
}

/// The default growth of an agent's predicted disc (m/s).
pub const AGENT_GROWTH_MPS: f64 = 0.1;

fn default_agent_growth_mps() -> f64 {
    AGENT_GROWTH_MPS
}

/// Most polygonal obstacles a scene may have.
pub const MAX_POLYGONS: usize = 256;

/// The shortest sample time T a scene may have (s).
pub const SAMPLE_TIME_MIN_S: f64 = 1e-3;
/// The longest sample time T a scene may have (s).
pub const SAMPLE_TIME_MAX_S: f64 = 10.0;

impl Scene {
    /// The Robotarium's setting for `robot`: its `extended` modes, the sample time 0.033 s,
    /// the 3.2 m x 2 m arena, with `obstacles`.
    pub fn robotarium(robot: RobotParams, obstacles: Vec<Circle>) -> Self {
        Self {
            robot,
            modes: ModeLibrary::preset(crate::modes::ModePreset::Extended, &robot),
            sample_time_s: 0.033,
            arena: Arena::default(),
            obstacles,
            polygons: Vec::new(),
            agent_growth_mps: AGENT_GROWTH_MPS,
        }
    }

    /// The circular obstacles and each polygon's covering circles: what the heuristics that
    /// know circles only see (the safety rows and checks use the true polygons).
    pub fn round_obstacles(&self) -> std::borrow::Cow<'_, [Circle]> {
        if self.polygons.is_empty() {
            return std::borrow::Cow::Borrowed(&self.obstacles);
        }
        let mut all = self.obstacles.clone();
        all.extend(self.polygons.iter().flat_map(Polygon::covering_circles));
        std::borrow::Cow::Owned(all)
    }

    /// The obstacles as the way round sees them: each circle, and each polygon's covering
    /// circles, any of which in the way has the way go round the polygon's bounding circle.
    pub(crate) fn obstructions(&self) -> Vec<crate::way_around::Obstruction> {
        let mut all: Vec<crate::way_around::Obstruction> =
            self.obstacles.iter().map(|&c| c.into()).collect();
        for p in &self.polygons {
            let corners: std::sync::Arc<[Point]> = p.vertices.clone().into();
            all.extend(p.covering_circles().into_iter().map(|piece| {
                crate::way_around::Obstruction {
                    piece,
                    corners: Some(corners.clone()),
                }
            }));
        }
        all
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        self.robot.validate("robot.")?;
        self.modes.validate(&self.robot)?;
        check_between(
            "sample_time_s",
            self.sample_time_s,
            SAMPLE_TIME_MIN_S,
            SAMPLE_TIME_MAX_S,
        )?;
        self.arena.validate("arena.")?;
        for (j, o) in self.obstacles.iter().enumerate() {
            o.validate(&format!("obstacles[{j}]."))?;
        }
        if self.polygons.len() > MAX_POLYGONS {
            return Err(Error::invalid(
                "polygons",
                format!("holds {}, more than {MAX_POLYGONS}", self.polygons.len()),
            ));
        }
        for (j, p) in self.polygons.iter().enumerate() {
            p.validate(&format!("polygons[{j}]."))?;
        }
        check_between(
            "agent_growth_mps",
            self.agent_growth_mps,
            0.0,
            MAX_AGENT_SPEED_MPS,
        )
    }
}

/// One sample's problem: the scene, every robot's measured pose and its current reference.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Measured poses x~_k, one per robot.
    pub poses: &'a [Pose],
    /// Current reference point p_ref_s of each robot.
    pub references: &'a [Point],
    /// The moving agents as measured this sample (none: `&[]`).
    pub agents: &'a [MovingAgent],
}

impl Problem<'_> {
    /// Number of robots n.
    pub fn robots(&self) -> usize {
        self.poses.len()
    }

    /// Checks counts and finiteness (the scene is validated once, by its owner).
    pub fn validate(&self) -> Result<()> {
        if self.poses.is_empty() {
            return Err(Error::invalid("robots", "at least one robot is needed"));
        }
        if self.references.len() != self.poses.len() {
            return Err(Error::invalid(
                "references",
                format!(
                    "has {} entries for {} robots",
                    self.references.len(),
                    self.poses.len()
                ),
            ));
        }
        for (i, p) in self.poses.iter().enumerate() {
            p.validate(&format!("robots[{i}]."))?;
        }
        for (i, r) in self.references.iter().enumerate() {
            r.validate(&format!("references[{i}]."))?;
        }
        validate_agents("agents", self.agents)
    }

    /// Checks a plan handed in (when there is one): a sequence of `horizon` modes of the
    /// scene per robot; `field` names it in the error.
    pub fn check_plan(
        &self,
        field: &str,
        plan: Option<&[Vec<usize>]>,
        horizon: usize,
    ) -> Result<()> {
        match plan {
            Some(p) => check_sequences(
                field,
                p,
                self.robots(),
                self.scene.modes.len(),
                Some(horizon),
            ),
            None => Ok(()),
        }
    }
}

/// Checks that `sequences` holds one sequence per robot (`robots`), of `horizon` steps when
/// that is given, each a mode index below `modes`; `field` names it in the error.
pub fn check_sequences(
    field: &str,
    sequences: &[Vec<usize>],
    robots: usize,
    modes: usize,
    horizon: Option<usize>,
) -> Result<()> {
    let long_enough = |s: &Vec<usize>| horizon.is_none_or(|h| s.len() == h);
    if sequences.len() == robots
        && sequences
            .iter()
            .all(|s| long_enough(s) && s.iter().all(|&k| k < modes))
    {
        return Ok(());
    }
    let steps = horizon.map_or(String::new(), |h| format!("{h} "));
    Err(Error::invalid(
        field,
        format!("needs {robots} sequences of {steps}mode indices below {modes}"),
    ))
}

/// Signed clearances of a fleet configuration on the true circles: negative means overlap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    /// Smallest robot-to-obstacle clearance (m), +inf without obstacles.
    pub obstacle_m: f64,
    /// Smallest robot-to-robot clearance (m), +inf with one robot.
    pub robot_m: f64,
    /// Smallest robot-to-wall clearance (m).
    pub arena_m: f64,
}

impl Clearance {
    /// Nothing in sight: every clearance +inf.
    pub const UNBOUNDED: Clearance = Clearance {
        obstacle_m: f64::INFINITY,
        robot_m: f64::INFINITY,
        arena_m: f64::INFINITY,
    };
    /// The component-wise minimum.
    pub fn min(self, other: Clearance) -> Clearance {
        Clearance {
            obstacle_m: self.obstacle_m.min(other.obstacle_m),
            robot_m: self.robot_m.min(other.robot_m),
            arena_m: self.arena_m.min(other.arena_m),
        }
    }
    /// The smallest of the three clearances.
    pub fn smallest(&self) -> f64 {
        self.obstacle_m.min(self.robot_m).min(self.arena_m)
    }
    /// True when a motion that reaches these clearances keeps `tolerance_m` from obstacles,
    /// robots and walls (or, where `now` is already closer, gets no closer).
    pub fn keeps(&self, now: &Clearance, tolerance_m: f64) -> bool {
        self.obstacle_m >= tolerance_m.min(now.obstacle_m)
            && self.robot_m >= tolerance_m.min(now.robot_m)
            && self.arena_m >= tolerance_m.min(now.arena_m)
    }
    /// True when nothing overlaps and every robot is inside the arena.
    pub fn is_safe(&self) -> bool {
        self.obstacle_m > 0.0 && self.robot_m > 0.0 && self.arena_m >= 0.0
    }
}

/// Clearance of robot `i` alone (obstacles, other robots, walls), everyone standing still.
pub fn robot_clearance(scene: &Scene, positions: &[Point], i: usize) -> Clearance {
    swept_robot_clearance(scene, positions, positions, i)
}

/// Clearance of the whole fleet: the minimum over robots (the swept clearance of each robot).
pub fn fleet_clearance(scene: &Scene, positions: &[Point]) -> Clearance {
    swept_clearance(scene, positions, positions)
}

/// Clearance of robot `i` along a motion: every robot moves linearly from `from[k]` to
/// `to[k]` over the same interval; returns the smallest clearances robot `i` reaches during
/// it (a crossing between the two end points is caught).
pub fn swept_robot_clearance(scene: &Scene, from: &[Point], to: &[Point], i: usize) -> Clearance {
    use crate::geometry::{moving_points_min_distance, segment_point_distance};
    let r = scene.robot.radius_m;
    let (a, b) = (&from[i], &to[i]);
    let obstacle_m = scene
        .obstacles
        .iter()
        .map(|o| segment_point_distance(a, b, &o.centre()) - r - o.radius_m)
        .fold(polygons_clearance(scene, a, b), f64::min);
    let robot_m = (0..from.len())
        .filter(|&j| j != i)
        .map(|j| moving_points_min_distance(a, b, &from[j], &to[j]) - 2.0 * r)
        .fold(f64::INFINITY, f64::min);
    // the box is convex: a segment's extreme is at an end point
    let arena_m = scene.arena.clearance(a, r).min(scene.arena.clearance(b, r));
    Clearance {
        obstacle_m,
        robot_m,
        arena_m,
    }
}

/// The smallest clearance of a robot moving along the segment `a`-`b` from the scene's
/// polygons (m), +inf without polygons.
pub fn polygons_clearance(scene: &Scene, a: &Point, b: &Point) -> f64 {
    scene
        .polygons
        .iter()
        .map(|p| p.segment_distance(a, b) - scene.robot.radius_m)
        .fold(f64::INFINITY, f64::min)
}

/// Fleets of up to this many robots are checked pair by pair; larger ones on a grid.
const PAIRWISE_ROBOTS: usize = 32;

/// A large fleet's clearances are exact up to this (m) and reported as this beyond it: every
/// use compares a clearance with a few millimetres.
pub const FAR_CLEARANCE_M: f64 = 1.0;

/// Clearance of the whole fleet along a motion: the minimum of [`swept_robot_clearance`],
/// pair by pair for a small fleet; for a large one on grids of the robots and the obstacles,
/// in time that grows with what is near each robot, exact up to [`FAR_CLEARANCE_M`].
pub fn swept_clearance(scene: &Scene, from: &[Point], to: &[Point]) -> Clearance {
    Sweep::of(scene, from.len()).clearance(scene, from, to)
}

/// How a fleet's clearances are found: pair by pair, or on grids with the obstacles' grid
/// built once for every motion of the fleet.
enum Sweep {
    Pairwise,
    OnGrids(ObstacleGrid),
}

/// The scene's obstacle centres on a grid, and how far from a segment an obstacle can be
/// and still come within [`FAR_CLEARANCE_M`] of the robot.
struct ObstacleGrid {
    grid: crate::spatial::Grid,
    centres: Vec<Point>,
    pad_m: f64,
}

impl Sweep {
    /// The sweep for a fleet of `robots` in `scene`.
    fn of(scene: &Scene, robots: usize) -> Self {
        if robots <= PAIRWISE_ROBOTS {
            return Sweep::Pairwise;
        }
        let widest = scene
            .obstacles
            .iter()
            .map(|o| o.radius_m)
            .fold(0.0, f64::max);
        let pad_m = FAR_CLEARANCE_M + scene.robot.radius_m + widest;
        let centres: Vec<Point> = scene.obstacles.iter().map(|o| o.centre()).collect();
        Sweep::OnGrids(ObstacleGrid {
            grid: crate::spatial::Grid::new(&centres, pad_m),
            centres,
            pad_m,
        })
    }

    /// The fleet's clearances along the motion `from` -> `to`.
    fn clearance(&self, scene: &Scene, from: &[Point], to: &[Point]) -> Clearance {
        match self {
            Sweep::Pairwise => (0..from.len())
                .map(|i| swept_robot_clearance(scene, from, to, i))
                .fold(Clearance::UNBOUNDED, Clearance::min),
            Sweep::OnGrids(obstacles) => swept_clearance_on_grids(scene, obstacles, from, to),
        }
    }
}

/// [`swept_clearance`] of a large fleet: robot i meets only the robots and obstacles whose
/// grid cells its segment's box, grown by what can come within [`FAR_CLEARANCE_M`], overlaps.
fn swept_clearance_on_grids(
    scene: &Scene,
    obstacles: &ObstacleGrid,
    from: &[Point],
    to: &[Point],
) -> Clearance {
    use crate::geometry::{moving_points_min_distance, segment_point_distance};
    let r = scene.robot.radius_m;
    let step = from
        .iter()
        .zip(to)
        .map(|(a, b)| a.distance(b))
        .fold(0.0, f64::max);
    // a robot whose start lies beyond `robot_pad` of robot i's segment stays FAR_CLEARANCE_M
    // clear of it (it moves at most `step`); likewise an obstacle beyond the obstacles' pad
    let robot_pad = FAR_CLEARANCE_M + 2.0 * r + step;
    let robots = crate::spatial::Grid::new(from, robot_pad);
    let mut worst = Clearance {
        obstacle_m: FAR_CLEARANCE_M,
        robot_m: FAR_CLEARANCE_M,
        arena_m: f64::INFINITY,
    };
    for (i, (a, b)) in from.iter().zip(to).enumerate() {
        for k in obstacles.grid.near_segment(a, b, obstacles.pad_m) {
            let o = &scene.obstacles[k];
            let c = segment_point_distance(a, b, &obstacles.centres[k]) - r - o.radius_m;
            worst.obstacle_m = worst.obstacle_m.min(c);
        }
        worst.obstacle_m = worst.obstacle_m.min(polygons_clearance(scene, a, b));
        for j in robots.near_segment(a, b, robot_pad).filter(|&j| j != i) {
            let c = moving_points_min_distance(a, b, &from[j], &to[j]) - 2.0 * r;
            worst.robot_m = worst.robot_m.min(c);
        }
        // the box is convex: a segment's extreme is at an end point
        let arena = scene.arena.clearance(a, r).min(scene.arena.clearance(b, r));
        worst.arena_m = worst.arena_m.min(arena);
    }
    worst
}

/// Smallest clearances along a fleet rollout: `start` then the poses after each step,
/// `rollouts[i][t]`, checked on the segments between consecutive steps.
pub fn rollout_clearance(scene: &Scene, start: &[Pose], rollouts: &[Vec<Pose>]) -> Clearance {
    let steps = rollouts.iter().map(Vec::len).min().unwrap_or(0);
    let sweep = Sweep::of(scene, start.len());
    let mut prev: Vec<Point> = start.iter().map(Pose::point).collect();
    let mut worst = sweep.clearance(scene, &prev, &prev);
    worst.robot_m = worst.robot_m.min(footprint_clearance(scene, start));
    for t in 0..steps {
        let poses: Vec<Pose> = rollouts.iter().map(|r| r[t]).collect();
        let next: Vec<Point> = poses.iter().map(Pose::point).collect();
        worst = worst.min(sweep.clearance(scene, &prev, &next));
        worst.robot_m = worst.robot_m.min(footprint_clearance(scene, &poses));
        prev = next;
    }
    worst
}

/// The smallest clearance between the robots' pair discs at these poses (m): +inf when the
/// robots have no pair footprint (their bodies are what `fleet_clearance` tests) or there is
/// one robot.
pub fn footprint_clearance(scene: &Scene, poses: &[Pose]) -> f64 {
    let robot = &scene.robot;
    if robot.pair_footprint.is_none() {
        return f64::INFINITY;
    }
    let centres: Vec<Point> = poses.iter().map(|p| robot.pair_centre(p)).collect();
    let reach = 2.0 * robot.pair_radius_m();
    let mut smallest = f64::INFINITY;
    for i in 0..centres.len() {
        for j in (i + 1)..centres.len() {
            smallest = smallest.min(centres[i].distance(&centres[j]) - reach);
        }
    }
    smallest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_fleet_on_grids_has_the_clearances_pair_by_pair_up_to_the_far_bound() {
        // a fixed pseudo-random sequence in [0, 1)
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move |lo: f64, hi: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let obstacles: Vec<Circle> = (0..60)
            .map(|_| Circle::new(uniform(-3.0, 3.0), uniform(-2.0, 2.0), uniform(0.01, 0.2)))
            .collect();
        let scene = Scene {
            arena: crate::geometry::Arena {
                x_min_m: -4.0,
                x_max_m: 4.0,
                y_min_m: -3.0,
                y_max_m: 3.0,
            },
            ..Scene::robotarium(crate::model::RobotParams::default(), obstacles)
        };
        for spread in [0.8, 2.0, 6.0] {
            let from: Vec<Point> = (0..120)
                .map(|_| {
                    Point::new(
                        uniform(-spread, spread),
                        uniform(-spread / 2.0, spread / 2.0),
                    )
                })
                .collect();
            let to: Vec<Point> = from
                .iter()
                .map(|p| Point::new(p.x_m + uniform(-0.05, 0.05), p.y_m + uniform(-0.05, 0.05)))
                .collect();
            let pairwise = (0..from.len())
                .map(|i| swept_robot_clearance(&scene, &from, &to, i))
                .fold(Clearance::UNBOUNDED, Clearance::min);
            let grids = swept_clearance(&scene, &from, &to);
            for (what, p, g) in [
                ("obstacle", pairwise.obstacle_m, grids.obstacle_m),
                ("robot", pairwise.robot_m, grids.robot_m),
                ("arena", pairwise.arena_m, grids.arena_m),
            ] {
                let exact = p < FAR_CLEARANCE_M || what == "arena";
                assert!(
                    if exact { g == p } else { g == FAR_CLEARANCE_M },
                    "{what}, spread {spread}: pair by pair {p}, on grids {g}"
                );
            }
        }
        // 36 robots 1.5 m apart and no obstacle: every clearance beyond the bound
        let empty = Scene {
            obstacles: Vec::new(),
            ..scene
        };
        let sparse: Vec<Point> = (0..36)
            .map(|k| Point::new(-3.9 + 1.5 * (k % 6) as f64, -3.9 + 1.5 * (k / 6) as f64))
            .collect();
        let far = swept_clearance(&empty, &sparse, &sparse);
        assert_eq!(
            (far.robot_m, far.obstacle_m),
            (FAR_CLEARANCE_M, FAR_CLEARANCE_M)
        );
    }

    #[test]
    fn touching_an_obstacle_or_a_robot_is_not_safe_touching_a_wall_is() {
        let clear = Clearance {
            obstacle_m: 0.01,
            robot_m: 0.01,
            arena_m: 0.01,
        };
        assert!(clear.is_safe());
        assert!(!Clearance {
            obstacle_m: 0.0,
            ..clear
        }
        .is_safe());
        assert!(!Clearance {
            robot_m: 0.0,
            ..clear
        }
        .is_safe());
        assert!(Clearance {
            arena_m: 0.0,
            ..clear
        }
        .is_safe());
        assert!(!Clearance {
            arena_m: -1e-12,
            ..clear
        }
        .is_safe());
    }

    #[test]
    fn keeps_holds_the_tolerance_or_what_is_already_closer() {
        let now = Clearance {
            obstacle_m: 0.0005,
            robot_m: 0.5,
            arena_m: 0.5,
        };
        let tol = 0.001;
        // closer than the tolerance already: getting no closer is enough
        assert!(Clearance {
            obstacle_m: 0.0005,
            ..now
        }
        .keeps(&now, tol));
        assert!(!Clearance {
            obstacle_m: 0.0004,
            ..now
        }
        .keeps(&now, tol));
        // farther: the tolerance holds
        assert!(Clearance {
            robot_m: 0.001,
            ..now
        }
        .keeps(&now, tol));
        assert!(!Clearance {
            robot_m: 0.0009,
            ..now
        }
        .keeps(&now, tol));
        assert!(!Clearance {
            arena_m: 0.0009,
            ..now
        }
        .keeps(&now, tol));
    }
}
