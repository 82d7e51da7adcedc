//! The `orca` peer: optimal reciprocal collision avoidance (ORCA, from the `dodgy_2d` crate)
//! for the point ahead of each robot, its preferred velocity toward the robot's reference,
//! obstacles as polygons round their circles, the scene's own polygons, the moving agents as
//! agents that leave all of the avoidance to the robot, and the arena as a polygon that keeps
//! the robots in (docs/peers.md, section 3).

use super::unicycle::{direct_plan, Projection, Vec2};
use crate::error::Result;
use dodgy_2d::{Agent, AvoidanceOptions, Obstacle};
use serde::{Deserialize, Serialize};
use smpc_formulations::Controller;
use smpc_formulations::Unicycle;
use smpc_formulations::{check_non_negative, check_positive, check_range};
use smpc_formulations::{circumradius, Arena, Circle};
use smpc_formulations::{Plan, SolveReport, SolveStatus};
use smpc_formulations::{Problem, Scene};
use std::borrow::Cow;
use std::time::Instant;

/// Settings of the `orca` peer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaSettings {
    /// How far ahead of the centre the agent's point is (m).
    pub projection_distance_m: f64,
    /// Added to every agent's radius (robot radius plus the projection distance) (m).
    pub margin_m: f64,
    /// How far ahead agents look for each other (s).
    pub time_horizon_s: f64,
    /// How far ahead agents look for obstacles and walls (s).
    pub obstacle_time_horizon_s: f64,
    /// Sides of the polygon round each circular obstacle.
    pub obstacle_sides: usize,
    /// The agents' top speed (m/s); `None`: the largest point speed the wheels follow in
    /// every direction.
    pub max_speed_mps: Option<f64>,
}

impl Default for OrcaSettings {
    fn default() -> Self {
        Self {
            projection_distance_m: 0.03,
            margin_m: 0.005,
            time_horizon_s: 2.0,
            obstacle_time_horizon_s: 1.0,
            obstacle_sides: 16,
            max_speed_mps: None,
        }
    }
}

impl OrcaSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check_positive("orca.projection_distance_m", self.projection_distance_m)?;
        check_non_negative("orca.margin_m", self.margin_m)?;
        check_positive("orca.time_horizon_s", self.time_horizon_s)?;
        check_positive("orca.obstacle_time_horizon_s", self.obstacle_time_horizon_s)?;
        check_range("orca.obstacle_sides", self.obstacle_sides, 3, 1024)?;
        if let Some(v) = self.max_speed_mps {
            check_positive("orca.max_speed_mps", v)?;
        }
        Ok(())
    }
}

/// The `orca` peer; it keeps each robot's last command, the velocity ORCA starts from, and
/// the polygons of the scene it last saw.
#[derive(Debug, Clone)]
pub struct OrcaController {
    settings: OrcaSettings,
    last: Vec<Unicycle>,
    polygons: Option<ScenePolygons>,
}

/// A scene's obstacles and arena as ORCA's polygons, with what they were built from.
#[derive(Debug, Clone)]
struct ScenePolygons {
    circles: Vec<Circle>,
    walls: Vec<smpc_formulations::Polygon>,
    arena: Arena,
    polygons: Vec<Cow<'static, Obstacle>>,
}

fn v2(v: Vec2) -> dodgy_2d::Vec2 {
    dodgy_2d::Vec2::new(v.x as f32, v.y as f32)
}

/// A circle as a closed polygon of `sides` that holds it, counter-clockwise (solid inside).
pub fn obstacle_polygon(o: &Circle, sides: usize) -> Obstacle {
    let r = circumradius(o.radius_m, sides);
    let vertices = (0..sides)
        .map(|k| {
            let a = (k as f64 + 0.5) * std::f64::consts::TAU / sides as f64;
            v2(Vec2::new(o.x_m + r * a.cos(), o.y_m + r * a.sin()))
        })
        .collect();
    Obstacle::Closed { vertices }
}

/// The arena as a closed polygon, clockwise (solid outside: agents stay in).
pub fn arena_polygon(a: &Arena) -> Obstacle {
    let corners = [
        (a.x_min_m, a.y_min_m),
        (a.x_min_m, a.y_max_m),
        (a.x_max_m, a.y_max_m),
        (a.x_max_m, a.y_min_m),
    ];
    Obstacle::Closed {
        vertices: corners.iter().map(|&(x, y)| v2(Vec2::new(x, y))).collect(),
    }
}

impl OrcaController {
    /// An `orca` peer with validated settings.
    pub fn new(settings: OrcaSettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            settings,
            last: Vec::new(),
            polygons: None,
        })
    }

    fn projection(&self) -> Projection {
        Projection {
            distance_m: self.settings.projection_distance_m,
        }
    }

    /// Every robot's new point velocity.
    fn velocities(&self, problem: &Problem<'_>, obstacles: &[Cow<'_, Obstacle>]) -> Vec<Vec2> {
        let scene = problem.scene;
        let projection = self.projection();
        let s = &self.settings;
        let top = s
            .max_speed_mps
            .unwrap_or_else(|| projection.top_speed_mps(&scene.robot));
        let agents: Vec<Agent> = problem
            .poses
            .iter()
            .zip(&self.last)
            .map(|(pose, u)| Agent {
                position: v2(projection.point(pose)),
                velocity: v2(projection.velocity(pose, u)),
                radius: (scene.robot.radius_m + s.projection_distance_m + s.margin_m) as f32,
                avoidance_responsibility: 1.0,
            })
            .collect();
        let options = AvoidanceOptions {
            obstacle_margin: agents.first().map_or(0.0, |a| a.radius),
            time_horizon: s.time_horizon_s as f32,
            obstacle_time_horizon: s.obstacle_time_horizon_s as f32,
        };
        // the moving agents are not ours to steer: the robot takes all of the avoidance
        let moving: Vec<Agent> = problem
            .agents
            .iter()
            .map(|a| Agent {
                position: v2(Vec2::new(a.x_m, a.y_m)),
                velocity: v2(Vec2::new(a.vx_mps, a.vy_mps)),
                radius: (a.radius_m + s.margin_m) as f32,
                avoidance_responsibility: 0.0,
            })
            .collect();
        let dt = scene.sample_time_s;
        (0..agents.len())
            .map(|i| {
                let point = projection.point(&problem.poses[i]);
                let r = &problem.references[i];
                let to = Vec2::new(r.x_m, r.y_m) - point;
                let preferred = to * (top.min(to.norm() / dt) / to.norm().max(1e-12));
                let neighbours: Vec<Cow<'_, Agent>> = agents
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, a)| Cow::Borrowed(a))
                    .chain(moving.iter().map(Cow::Borrowed))
                    .collect();
                let v = agents[i].compute_avoiding_velocity(
                    &neighbours,
                    obstacles,
                    v2(preferred),
                    top as f32,
                    dt as f32,
                    &options,
                );
                Vec2::new(f64::from(v.x), f64::from(v.y))
            })
            .collect()
    }
}

fn scene_obstacles(scene: &Scene, sides: usize) -> Vec<Cow<'static, Obstacle>> {
    scene
        .obstacles
        .iter()
        .map(|o| Cow::Owned(obstacle_polygon(o, sides)))
        .chain(scene.polygons.iter().map(|g| {
            Cow::Owned(Obstacle::Closed {
                vertices: g
                    .vertices
                    .iter()
                    .map(|p| v2(Vec2::new(p.x_m, p.y_m)))
                    .collect(),
            })
        }))
        .chain(std::iter::once(Cow::Owned(arena_polygon(&scene.arena))))
        .collect()
}

impl Controller for OrcaController {
    fn name(&self) -> &str {
        "orca"
    }

    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let scene = problem.scene;
        if self.last.len() != problem.robots() {
            self.last = vec![Unicycle::default(); problem.robots()];
        }
        let stale = self.polygons.as_ref().is_none_or(|p| {
            p.circles != scene.obstacles || p.arena != scene.arena || p.walls != scene.polygons
        });
        if stale {
            self.polygons = Some(ScenePolygons {
                circles: scene.obstacles.clone(),
                walls: scene.polygons.clone(),
                arena: scene.arena,
                polygons: scene_obstacles(scene, self.settings.obstacle_sides),
            });
        }
        let obstacles = self.polygons.as_ref().map_or(&[][..], |p| &p.polygons[..]);
        let velocities = self.velocities(problem, obstacles);
        let total_s = t0.elapsed().as_secs_f64();
        let plan = direct_plan(problem, &self.projection(), &velocities, |cost| {
            SolveReport {
                solver_status: Some("orca".to_string()),
                groups: 1,
                ..SolveReport::searched(SolveStatus::Optimal, total_s, cost)
            }
        });
        let iw = scene.robot.inter_wheel_m;
        self.last = plan
            .wheels
            .iter()
            .flatten()
            .map(|w| w.to_unicycle(iw))
            .collect();
        Ok(plan)
    }

    fn reset(&mut self) {
        self.last.clear();
        self.polygons = None;
    }
}
