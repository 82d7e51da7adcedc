//! The world that moves and the walls: a walker on a collision course is avoided, a polygon
//! wall across the way is driven round, never through.

mod common;

use common::scene;
use smpc_formulations::prelude::*;
use smpc_formulations::{exact_step, MovingAgent};

/// What the robot is told of a walker, given the walker.
type Told = fn(&MovingAgent) -> MovingAgent;

/// What a closed loop of a lone robot did.
struct Run {
    /// Smallest clearance from the walker (m), +inf without one.
    walker_m: f64,
    /// Smallest clearance from the scene's polygons (m).
    polygon_m: f64,
    /// Where it ended.
    end: Point,
    /// Smallest distance to the reference over the run (m).
    closest_m: f64,
}

/// Runs `controller` for `samples` on a robot from `start` to `goal` in `scene`, with a
/// walker moving at constant velocity (the robot is told `told`, which may lie about it).
fn run(
    controller: &mut dyn Controller,
    scene: &Scene,
    start: Pose,
    goal: Point,
    walker: Option<(MovingAgent, Told)>,
    samples: usize,
) -> Run {
    let (mut pose, mut walker) = (start, walker);
    let dt = scene.sample_time_s;
    let r = scene.robot.radius_m;
    let mut out = Run {
        walker_m: f64::INFINITY,
        polygon_m: f64::INFINITY,
        end: start.point(),
        closest_m: f64::INFINITY,
    };
    for _ in 0..samples {
        let agents: Vec<MovingAgent> = walker.iter().map(|(w, told)| told(w)).collect();
        let problem = Problem {
            scene,
            poses: &[pose],
            references: &[goal],
            agents: &agents,
        };
        let plan = controller.plan(&problem).expect("plan");
        let u = scene.modes.modes[plan.mode(0)]
            .wheels
            .to_unicycle(scene.robot.inter_wheel_m);
        // ten sub-steps, robot and walker together
        for _ in 0..10 {
            pose = exact_step(&pose, &u, dt / 10.0);
            if let Some((w, _)) = walker.as_mut() {
                w.x_m += w.vx_mps * dt / 10.0;
                w.y_m += w.vy_mps * dt / 10.0;
                let c = pose.point().distance(&w.position()) - r - w.radius_m;
                out.walker_m = out.walker_m.min(c);
            }
            for g in &scene.polygons {
                out.polygon_m = out.polygon_m.min(g.signed_distance(&pose.point()) - r);
            }
        }
        out.closest_m = out.closest_m.min(pose.point().distance(&goal));
    }
    out.end = pose.point();
    out
}

fn milp() -> MilpController {
    MilpController::new(MilpSettings::default()).expect("milp")
}

fn linearised() -> MilpController {
    MilpController::new(common::linearised()).expect("linearised")
}

fn walker_head_on() -> MovingAgent {
    MovingAgent {
        id: "walker".into(),
        x_m: 1.0,
        y_m: 0.0,
        vx_mps: -0.2,
        vy_mps: 0.0,
        radius_m: 0.1,
    }
}

fn truthful(w: &MovingAgent) -> MovingAgent {
    w.clone()
}

fn hidden_velocity(w: &MovingAgent) -> MovingAgent {
    MovingAgent {
        vx_mps: 0.0,
        vy_mps: 0.0,
        ..w.clone()
    }
}

#[test]
fn a_walker_on_a_collision_course_is_avoided() {
    let sc = scene(Vec::new());
    let (start, goal) = (Pose::new(-0.8, 0.0, 0.0), Point::new(1.2, 0.0));
    let walker = || Some((walker_head_on(), truthful as Told));
    let seen = run(&mut milp(), &sc, start, goal, walker(), 500);
    assert!(
        seen.walker_m > 0.0,
        "the robot met the walker: {}",
        seen.walker_m
    );
    assert!(
        seen.closest_m < 0.1,
        "and still reached its goal: {}",
        seen.closest_m
    );
    // the same walker, not told to the robot: a collision
    let unseen = run(
        &mut milp(),
        &sc,
        start,
        goal,
        Some((walker_head_on(), |_| MovingAgent {
            x_m: 50.0,
            ..walker_head_on()
        })),
        300,
    );
    assert!(
        unseen.walker_m < 0.0,
        "ignored, it is met: {}",
        unseen.walker_m
    );
    // told where it is but not where it goes: too late to get out of its way
    let still = run(
        &mut milp(),
        &sc,
        start,
        goal,
        Some((walker_head_on(), hidden_velocity)),
        500,
    );
    assert!(
        still.walker_m < seen.walker_m,
        "{} vs {}",
        still.walker_m,
        seen.walker_m
    );
}

#[test]
fn a_polygon_wall_across_the_way_is_driven_round_never_through() {
    // a wall 0.8 m long, 4 cm thick, across the straight line from start to goal
    let wall = Polygon::wall(Point::new(0.0, -0.4), Point::new(0.0, 0.4), 0.04);
    let mut sc = scene(Vec::new());
    sc.polygons = vec![wall.clone()];
    let (start, goal) = (Pose::new(-0.6, 0.05, 0.0), Point::new(0.6, 0.05));
    let seen = run(&mut milp(), &sc, start, goal, None, 900);
    assert!(seen.polygon_m > 0.0, "through the wall: {}", seen.polygon_m);
    assert!(
        seen.closest_m < 0.1,
        "round it to the goal: {} at {:?}",
        seen.closest_m,
        seen.end
    );
}

#[test]
fn a_goal_past_a_wall_closed_at_one_end_is_reached_round_the_other() {
    // a wall across the way, its upper end, the nearer, closed by a circle: the way round
    // the first obstacle in the way leads up into the gap between them, the route round the
    // lower end
    let wall = Polygon::wall(Point::new(0.0, -0.4), Point::new(0.0, 0.3), 0.04);
    let mut sc = scene(vec![Circle::new(0.0, 0.45, 0.1)]);
    sc.polygons = vec![wall];
    let (start, goal) = (Pose::new(-0.6, 0.2, 0.0), Point::new(0.6, 0.2));
    let seen = run(&mut milp(), &sc, start, goal, None, 900);
    assert!(seen.polygon_m > 0.0, "through the wall: {}", seen.polygon_m);
    assert!(
        seen.end.distance(&goal) < 0.1,
        "round the lower end to the goal: ended at {:?}",
        seen.end
    );
}

#[test]
fn a_corridor_between_two_walls_is_driven_through() {
    // two walls 0.6 m long, 0.26 m apart: their bounding circles (0.3 m) close the corridor
    let walls = [0.13, -0.13].map(|y| Polygon::wall(Point::new(-0.3, y), Point::new(0.3, y), 0.04));
    let c = walls[0].bounding_circle();
    assert!(c.radius_m > 0.13, "the bounding circles overlap");
    let mut sc = scene(Vec::new());
    sc.polygons = walls.to_vec();
    let (start, goal) = (Pose::new(-0.7, 0.0, 0.0), Point::new(0.7, 0.0));
    let seen = run(&mut milp(), &sc, start, goal, None, 450);
    assert!(seen.polygon_m > 0.0, "into a wall: {}", seen.polygon_m);
    assert!(
        seen.closest_m < 0.1,
        "to the goal: {} at {:?}",
        seen.closest_m,
        seen.end
    );
    // through the corridor: 1.4 m at most 0.19 m/s is 7.4 s; round the walls takes longer
    assert!(seen.end.distance(&goal) < 0.1, "{:?}", seen.end);
}

#[test]
fn the_linearised_formulation_keeps_walls_and_walkers_out_too() {
    let wall = Polygon::wall(Point::new(0.0, -0.4), Point::new(0.0, 0.4), 0.04);
    let mut sc = scene(Vec::new());
    sc.polygons = vec![wall];
    let (start, goal) = (Pose::new(-0.6, 0.05, 0.0), Point::new(0.6, 0.05));
    // never through it (with a goal straight behind the wall and no path to follow, the
    // linearised formulation stops at the wall: docs/decisions.md, "Polygons")
    let seen = run(&mut linearised(), &sc, start, goal, None, 900);
    assert!(seen.polygon_m > 0.0, "through the wall: {}", seen.polygon_m);
    let open = scene(Vec::new());
    let (start, goal) = (Pose::new(-0.8, 0.0, 0.0), Point::new(1.2, 0.0));
    let walker = Some((walker_head_on(), truthful as Told));
    let seen = run(&mut linearised(), &open, start, goal, walker, 500);
    assert!(
        seen.walker_m > 0.0,
        "the robot met the walker: {}",
        seen.walker_m
    );
}

#[test]
fn a_robot_along_a_circle_that_its_route_cuts_drives_on() {
    // seed 84 of the crowd's swap without walkers (docs/decisions.md, "Along an obstacle"):
    // a robot stands along the middle circle, inside its outline on the route map, facing
    // the route's first corner beside the lower circle; the straight line from the robot to
    // that corner cuts the middle circle. Priced against that line's heading, every move cost
    // more than standing, and it stood
    let mut sc = scene(vec![
        Circle::new(-0.334964, -0.290199, 0.053737),
        Circle::new(-0.318072, 0.305165, 0.070937),
        Circle::new(-0.006074, 0.040991, 0.092983),
    ]);
    sc.polygons = vec![
        Polygon::wall(
            Point::new(0.2917, -0.5665),
            Point::new(0.6639, -0.3443),
            0.04,
        ),
        Polygon::wall(Point::new(0.2957, 0.3346), Point::new(0.6060, 0.5355), 0.04),
    ];
    let start = Pose::new(0.039715, -0.106820, -3.021811);
    let goal = Point::new(-1.04, -0.48);
    let seen = run(&mut milp(), &sc, start, goal, None, 300);
    assert!(seen.closest_m < 0.1, "stood at {:?}", seen.end);
}
