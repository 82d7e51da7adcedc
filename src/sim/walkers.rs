//! Walkers: seeded people crossing the arena, entering at an edge and leaving at another,
//! either at constant velocity, blind to the robots, or reactive (ORCA among themselves, the
//! robots and the obstacles) (`docs/crowd.md`).

use crate::error::{Error, Result};
use crate::peers::orca::obstacle_polygon;
use dodgy_2d::{Agent, AvoidanceOptions, Obstacle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use smpc_formulations::{Arena, Circle, MovingAgent, Point, Polygon, Scene};
use std::borrow::Cow;

/// How walkers move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum WalkerKind {
    /// Straight on at constant velocity, ignoring the robots (the hard case).
    Cv,
    /// Towards their exit, avoiding robots, obstacles and each other (ORCA).
    Reactive,
}

impl WalkerKind {
    /// The name on the command line.
    pub fn as_str(&self) -> &'static str {
        match self {
            WalkerKind::Cv => "cv",
            WalkerKind::Reactive => "reactive",
        }
    }
}

/// The walkers of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkerSettings {
    /// How they move.
    pub kind: WalkerKind,
    /// How many are in the arena at any time.
    pub count: usize,
    /// Slowest and fastest walking speed (m/s).
    pub speed_mps: (f64, f64),
    /// Smallest and largest radius (m).
    pub radius_m: (f64, f64),
    /// The seed of their starts, exits and speeds.
    pub seed: u64,
}

impl WalkerSettings {
    /// `count` walkers of `kind`, 0.05-0.25 m/s, radii 0.05-0.12 m.
    pub fn new(kind: WalkerKind, count: usize, seed: u64) -> Self {
        Self {
            kind,
            count,
            speed_mps: (0.05, 0.25),
            radius_m: (0.05, 0.12),
            seed,
        }
    }
}

/// One walker: where it is, how fast it goes and where it leaves.
#[derive(Debug, Clone, PartialEq)]
struct Walker {
    position: Point,
    velocity: (f64, f64),
    speed_mps: f64,
    radius_m: f64,
    exit: Point,
}

/// The walkers of a run, stepped with the plant.
#[derive(Debug, Clone)]
pub struct Walkers {
    settings: WalkerSettings,
    arena: Arena,
    rng: ChaCha8Rng,
    walkers: Vec<Walker>,
    /// Times a walker entered (counts the first ones too): names it for its lifetime.
    entered: Vec<u64>,
    next_id: u64,
    /// The scene's circles and polygons, for ORCA.
    obstacles: Vec<Cow<'static, Obstacle>>,
    /// The same, for placing reactive walkers clear of them.
    circles: Vec<Circle>,
    polygons: Vec<Polygon>,
}

/// How much farther than touching a reactive walker keeps from a robot (m): people keep
/// their distance.
const REACTIVE_MARGIN_M: f64 = 0.05;

/// How much farther than touching a reactive walker keeps from an obstacle (m).
const OBSTACLE_MARGIN_M: f64 = 0.01;

/// How much smaller the obstacle margin is on ORCA's second try (m).
const RETRY_SHRINK_M: f64 = 0.001;

thread_local! {
    /// Set while [`quietly`] runs on this thread: its panics are not printed.
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `f()`, or `None` if it panicked, without the panic printed (other panics print as
/// before).
fn quietly<T>(f: impl FnOnce() -> T) -> Option<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let printing = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(std::cell::Cell::get) {
                printing(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    out.ok()
}

/// How far outside the arena a walker enters and leaves (m, beyond its radius).
const OUTSIDE_M: f64 = 0.02;

impl Walkers {
    /// `settings.count` walkers in `scene`'s arena, the first ones already inside, clear of
    /// `robots` and, reactive ones, of the obstacles.
    pub fn new(settings: WalkerSettings, scene: &Scene, robots: &[Point]) -> Result<Self> {
        let (lo, hi) = settings.speed_mps;
        if !(lo > 0.0 && hi >= lo && hi <= smpc_formulations::MAX_AGENT_SPEED_MPS) {
            return Err(Error::invalid(
                "walkers.speed_mps",
                "needs 0 < slowest <= fastest <= 5",
            ));
        }
        let (rlo, rhi) = settings.radius_m;
        if !(rlo > 0.0 && rhi >= rlo && rhi <= smpc_formulations::MAX_AGENT_RADIUS_M) {
            return Err(Error::invalid(
                "walkers.radius_m",
                "needs 0 < smallest <= largest <= 2",
            ));
        }
        let obstacles = scene
            .obstacles
            .iter()
            .map(|o| Cow::Owned(obstacle_polygon(o, 16)))
            .chain(scene.polygons.iter().map(|g| {
                Cow::Owned(Obstacle::Closed {
                    vertices: g
                        .vertices
                        .iter()
                        .map(|p| dodgy_2d::Vec2::new(p.x_m as f32, p.y_m as f32))
                        .collect(),
                })
            }))
            .collect();
        let mut out = Self {
            settings,
            arena: scene.arena,
            rng: ChaCha8Rng::seed_from_u64(settings.seed ^ 0x5741_4c4b_4552_5321),
            walkers: Vec::with_capacity(settings.count),
            entered: Vec::with_capacity(settings.count),
            next_id: 0,
            obstacles,
            circles: scene.obstacles.clone(),
            polygons: scene.polygons.clone(),
        };
        let clear_m = scene.robot.radius_m + settings.radius_m.1 + 0.15;
        for _ in 0..settings.count {
            let w = out.inside(robots, clear_m);
            out.walkers.push(w);
            out.entered.push(out.next_id);
            out.next_id += 1;
        }
        Ok(out)
    }

    /// A walker inside the arena, `clear_m` from every robot and, a reactive one, clear of
    /// the obstacles, heading for an exit.
    fn inside(&mut self, robots: &[Point], clear_m: f64) -> Walker {
        let a = self.arena;
        let mut at = Point::new(0.0, 0.0);
        for _ in 0..1000 {
            at = Point::new(
                self.rng.gen_range(a.x_min_m..a.x_max_m),
                self.rng.gen_range(a.y_min_m..a.y_max_m),
            );
            let clear_of_obstacles = self.settings.kind != WalkerKind::Reactive
                || self.obstacle_clearance_m(&at) > self.settings.radius_m.1 + OBSTACLE_MARGIN_M;
            if clear_of_obstacles && robots.iter().all(|r| r.distance(&at) > clear_m) {
                break;
            }
        }
        let exit = self.edge_point(None);
        self.walker_at(at, exit)
    }

    /// The distance from `p` to the nearest circle or polygon (m), negative inside one.
    fn obstacle_clearance_m(&self, p: &Point) -> f64 {
        self.circles
            .iter()
            .map(|c| p.distance(&c.centre()) - c.radius_m)
            .chain(self.polygons.iter().map(|g| g.signed_distance(p)))
            .fold(f64::INFINITY, f64::min)
    }

    /// A point just outside a random edge (not `not_edge`), and which edge.
    fn edge_point_on(&mut self, not_edge: Option<usize>) -> (Point, usize) {
        let a = self.arena;
        let pad = self.settings.radius_m.1 + OUTSIDE_M;
        let mut edge = self.rng.gen_range(0..4);
        if Some(edge) == not_edge {
            edge = (edge + 1 + self.rng.gen_range(0..3)) % 4;
        }
        let (x, y) = (
            self.rng.gen_range(a.x_min_m..a.x_max_m),
            self.rng.gen_range(a.y_min_m..a.y_max_m),
        );
        let p = match edge {
            0 => Point::new(a.x_min_m - pad, y),
            1 => Point::new(a.x_max_m + pad, y),
            2 => Point::new(x, a.y_min_m - pad),
            _ => Point::new(x, a.y_max_m + pad),
        };
        (p, edge)
    }

    fn edge_point(&mut self, not_edge: Option<usize>) -> Point {
        self.edge_point_on(not_edge).0
    }

    fn walker_at(&mut self, position: Point, exit: Point) -> Walker {
        let (lo, hi) = self.settings.speed_mps;
        let (rlo, rhi) = self.settings.radius_m;
        let speed_mps = if hi > lo {
            self.rng.gen_range(lo..hi)
        } else {
            lo
        };
        let radius_m = if rhi > rlo {
            self.rng.gen_range(rlo..rhi)
        } else {
            rlo
        };
        let d = exit - position;
        let n = d.norm().max(1e-9);
        Walker {
            position,
            velocity: (speed_mps * d.x / n, speed_mps * d.y / n),
            speed_mps,
            radius_m,
            exit,
        }
    }

    /// The walkers as the robots' sensors see them: position, velocity, radius.
    pub fn agents(&self) -> Vec<MovingAgent> {
        self.walkers
            .iter()
            .zip(&self.entered)
            .map(|(w, id)| MovingAgent {
                id: format!("w{id}"),
                x_m: w.position.x_m,
                y_m: w.position.y_m,
                vx_mps: w.velocity.0,
                vy_mps: w.velocity.1,
                radius_m: w.radius_m,
            })
            .collect()
    }

    /// Every walker's position and radius.
    pub fn discs(&self) -> Vec<(Point, f64)> {
        self.walkers
            .iter()
            .map(|w| (w.position, w.radius_m))
            .collect()
    }

    /// Each walker's lifetime id (a walker that left and one that entered in its place differ).
    pub fn ids(&self) -> &[u64] {
        &self.entered
    }

    /// Moves every walker `dt_s` on; reactive walkers first choose their velocity among the
    /// robots (at `robots`, moving at `robot_velocities`, radius `robot_radius_m`). A walker
    /// past its exit leaves, and another enters at an edge.
    pub fn step(
        &mut self,
        dt_s: f64,
        robots: &[Point],
        robot_velocities: &[(f64, f64)],
        robot_radius_m: f64,
    ) {
        if self.settings.kind == WalkerKind::Reactive {
            self.choose_velocities(dt_s, robots, robot_velocities, robot_radius_m);
        }
        for k in 0..self.walkers.len() {
            let w = &mut self.walkers[k];
            w.position = Point::new(
                w.position.x_m + w.velocity.0 * dt_s,
                w.position.y_m + w.velocity.1 * dt_s,
            );
            let left = w.position.distance(&w.exit) < w.speed_mps * dt_s
                || (self.arena.clearance(&w.position, -w.radius_m) < -OUTSIDE_M - 1e-9
                    && (w.exit - w.position)
                        .dot(&nalgebra::Vector2::new(w.velocity.0, w.velocity.1))
                        <= 0.0);
            if left {
                let (entry, edge) = self.edge_point_on(None);
                let exit = self.edge_point(Some(edge));
                self.walkers[k] = self.walker_at(entry, exit);
                self.entered[k] = self.next_id;
                self.next_id += 1;
            }
        }
    }

    /// ORCA for every walker: preferred velocity to its exit at its speed, the other walkers
    /// and the robots as agents, the obstacles as polygons.
    fn choose_velocities(
        &mut self,
        dt_s: f64,
        robots: &[Point],
        robot_velocities: &[(f64, f64)],
        robot_radius_m: f64,
    ) {
        let v2 = |x: f64, y: f64| dodgy_2d::Vec2::new(x as f32, y as f32);
        let agents: Vec<Agent> = self
            .walkers
            .iter()
            .map(|w| Agent {
                position: v2(w.position.x_m, w.position.y_m),
                velocity: v2(w.velocity.0, w.velocity.1),
                radius: w.radius_m as f32,
                avoidance_responsibility: 1.0,
            })
            .chain(
                robots
                    .iter()
                    .zip(robot_velocities)
                    .filter(|(p, v)| [p.x_m, p.y_m, v.0, v.1].iter().all(|x| x.is_finite()))
                    .map(|(p, v)| Agent {
                        position: v2(p.x_m, p.y_m),
                        velocity: v2(v.0, v.1),
                        radius: (robot_radius_m + REACTIVE_MARGIN_M) as f32,
                        avoidance_responsibility: 1.0,
                    }),
            )
            .collect();
        let chosen: Vec<(f64, f64)> = (0..self.walkers.len())
            .map(|k| self.avoiding_velocity(k, &agents, dt_s))
            .collect();
        for (w, v) in self.walkers.iter_mut().zip(chosen) {
            w.velocity = v;
        }
    }

    /// ORCA's velocity for walker `k` among `agents` (the walkers first, then the robots):
    /// towards its exit at its speed, clear of the others and of the obstacles; if ORCA
    /// fails, with the obstacle margin a millimetre smaller; if that fails too, standing.
    fn avoiding_velocity(&self, k: usize, agents: &[Agent], dt_s: f64) -> (f64, f64) {
        let w = &self.walkers[k];
        let to = w.exit - w.position;
        let preferred = to * (w.speed_mps / to.norm().max(1e-9));
        // ORCA divides by the distance to a neighbour: one on top of this walker (a walker run
        // into by a robot) is left out for this step
        let me = agents[k].position;
        let neighbours: Vec<Cow<'_, Agent>> = agents
            .iter()
            .enumerate()
            .filter(|&(j, a)| j != k && (a.position - me).length() > 1e-4)
            .map(|(_, a)| Cow::Borrowed(a))
            .collect();
        for shrink_m in [0.0, RETRY_SHRINK_M] {
            // dodgy_2d keeps an agent's centre `obstacle_margin` from an obstacle, so the
            // walker's radius is part of it
            let options = AvoidanceOptions {
                obstacle_margin: (w.radius_m + OBSTACLE_MARGIN_M - shrink_m) as f32,
                time_horizon: 2.0,
                obstacle_time_horizon: 1.0,
            };
            // dodgy_2d 0.5 panics (a NaN in its linear program) for a walker exactly at its
            // margin from a wall's corner
            let avoiding = quietly(|| {
                agents[k].compute_avoiding_velocity(
                    &neighbours,
                    &self.obstacles,
                    dodgy_2d::Vec2::new(preferred.x as f32, preferred.y as f32),
                    w.speed_mps as f32,
                    dt_s as f32,
                    &options,
                )
            });
            if let Some(v) = avoiding.filter(|v| v.x.is_finite() && v.y.is_finite()) {
                return (f64::from(v.x), f64::from(v.y));
            }
        }
        (0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use smpc_formulations::RobotParams;

    fn scene() -> Scene {
        Scene::robotarium(RobotParams::default(), Vec::new())
    }

    #[test]
    fn walkers_are_seeded_and_cross_the_arena() {
        let settings = WalkerSettings::new(WalkerKind::Cv, 5, 3);
        let run = || {
            let mut w = Walkers::new(settings, &scene(), &[Point::new(0.0, 0.0)]).expect("walkers");
            for _ in 0..3000 {
                w.step(0.033, &[], &[], 0.055);
            }
            (w.agents(), w.ids().to_vec())
        };
        let (a, ids) = run();
        assert_eq!(a, run().0, "the same seed, the same walkers");
        assert_eq!(a.len(), 5);
        // in 99 s at 0.05-0.25 m/s every first walker has left and others came in
        assert!(ids.iter().all(|&id| id >= 5), "{ids:?}");
        for x in &a {
            let v = x.vx_mps.hypot(x.vy_mps);
            assert!((0.05..=0.25).contains(&v) && (0.05..=0.12).contains(&x.radius_m));
        }
    }

    #[test]
    fn reactive_walkers_avoid_a_robot_that_constant_velocity_ones_walk_into() {
        // one walker heading straight for a standing robot
        let mut closest = Vec::new();
        for kind in [WalkerKind::Cv, WalkerKind::Reactive] {
            let mut w = Walkers::new(WalkerSettings::new(kind, 1, 1), &scene(), &[]).expect("w");
            w.walkers[0] = w.walker_at(Point::new(-1.0, 0.0), Point::new(1.7, 0.0));
            let robot = Point::new(0.0, 0.0);
            let mut near = f64::INFINITY;
            for _ in 0..400 {
                w.step(0.033, &[robot], &[(0.0, 0.0)], 0.055);
                let (p, r) = w.discs()[0];
                near = near.min(p.distance(&robot) - r - 0.055);
            }
            closest.push(near);
        }
        assert!(
            closest[0] < 0.0,
            "a blind walker walks into it: {closest:?}"
        );
        assert!(closest[1] > 0.0, "a reactive one goes round: {closest:?}");
    }

    #[test]
    fn reactive_walkers_keep_their_whole_disc_out_of_walls_and_circles() {
        // a wide walker heading straight across a wall, and one across a circle: ORCA keeps
        // a walker's centre its margin from an obstacle, so the radius must be in the margin
        let wall = Polygon::wall(Point::new(0.0, -0.6), Point::new(0.0, 0.6), 0.04);
        let circle = Circle::new(0.0, 0.0, 0.2);
        for (circles, polygons) in [(vec![], vec![wall]), (vec![circle], vec![])] {
            let mut scene = scene();
            scene.obstacles = circles;
            scene.polygons = polygons;
            let mut settings = WalkerSettings::new(WalkerKind::Reactive, 1, 1);
            settings.radius_m = (0.12, 0.12);
            settings.speed_mps = (0.2, 0.2);
            let mut w = Walkers::new(settings, &scene, &[]).expect("w");
            w.walkers[0] = w.walker_at(Point::new(-1.0, 0.05), Point::new(1.7, 0.05));
            let mut near = f64::INFINITY;
            for _ in 0..600 {
                w.step(0.033, &[], &[], 0.055);
                let (p, r) = w.discs()[0];
                near = near.min(w.obstacle_clearance_m(&p) - r);
            }
            assert!(near > 0.0, "the disc entered an obstacle by {:.3} m", -near);
        }
    }

    #[test]
    fn a_walker_at_its_margin_from_a_walls_corner_walks_on() {
        // seed 33 of the swap among reactive walkers with `cbf` robots: ORCA panics for this
        // walker at exactly its margin from the wall's corner, and it stood there for good
        let wall = Polygon::new(vec![
            Point::new(-0.845687085477372, 0.07778676447715434),
            Point::new(-0.7572996651011613, 0.5070055135006207),
            Point::new(-0.7964776068853604, 0.5150732813179241),
            Point::new(-0.8848650272615711, 0.08585453229445765),
        ]);
        let mut scene = scene();
        scene.polygons = vec![wall];
        let mut w =
            Walkers::new(WalkerSettings::new(WalkerKind::Reactive, 1, 1), &scene, &[]).expect("w");
        w.walkers[0] = Walker {
            position: Point::new(-0.8597061539798148, 0.009819377383448425),
            velocity: (0.007467144634574652, -0.00153768016025424),
            speed_mps: 0.08884302983721418,
            radius_m: 0.05939812969976435,
            exit: Point::new(1.74, -0.8672255830314688),
        };
        let before = w.discs()[0].0;
        w.step(0.033, &[], &[], 0.055);
        let after = w.discs()[0].0;
        assert!(after.distance(&before) > 1e-4, "it stood at {before:?}");
    }

    #[test]
    fn reactive_walkers_start_clear_of_the_obstacles() {
        let mut scene = scene();
        scene.obstacles = vec![Circle::new(0.0, 0.0, 0.6)];
        scene.polygons = vec![Polygon::wall(
            Point::new(-1.5, 0.8),
            Point::new(1.5, 0.8),
            0.1,
        )];
        for seed in 1..=20 {
            let settings = WalkerSettings::new(WalkerKind::Reactive, 5, seed);
            let w = Walkers::new(settings, &scene, &[]).expect("w");
            for (p, r) in w.discs() {
                assert!(w.obstacle_clearance_m(&p) > r, "seed {seed}: {p:?} ({r} m)");
            }
        }
    }
}
