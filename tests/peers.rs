//! The peers (`cbf`, `orca`) keep robots apart, off obstacles and inside the arena, and
//! still get them to their references.

use smpc::controllers::{make_controller, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::sim::plant::Profile;
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::euler_step;
use smpc_formulations::prelude::*;
use smpc_formulations::MilpSettings;

const PEERS: [ControllerKind; 2] = [ControllerKind::Cbf, ControllerKind::Orca];

fn scene(obstacles: Vec<Circle>) -> Scene {
    Scene::robotarium(RobotParams::default(), obstacles)
}

/// Drives `poses` toward fixed `references` with `kind` for `samples`, applying the wheel
/// speeds it commands; the smallest robot-robot and robot-obstacle clearances, the smallest
/// wall clearance and the final poses.
fn drive(
    kind: ControllerKind,
    scene: &Scene,
    poses: Vec<Pose>,
    references: &[Point],
    samples: usize,
) -> (f64, f64, f64, Vec<Pose>) {
    let mut controller = make_controller(kind, &MilpSettings::default()).expect("peer");
    drive_with(controller.as_mut(), kind, scene, poses, references, samples)
}

/// [`drive`] with a controller that may have seen other scenes.
fn drive_with(
    controller: &mut dyn Controller,
    kind: ControllerKind,
    scene: &Scene,
    mut poses: Vec<Pose>,
    references: &[Point],
    samples: usize,
) -> (f64, f64, f64, Vec<Pose>) {
    let r = scene.robot.radius_m;
    let (mut pair, mut obstacle, mut wall) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..samples {
        let problem = Problem {
            agents: &[],
            scene,
            poses: &poses,
            references,
        };
        let plan = controller.plan(&problem).expect("plan");
        assert_eq!(plan.report.status, SolveStatus::Optimal, "{kind:?}");
        for (i, p) in poses.iter_mut().enumerate() {
            let w = plan.wheels_of(i, &scene.modes);
            assert!(
                w.right_mps.abs().max(w.left_mps.abs()) <= scene.robot.wheel_speed_max_mps + 1e-12
            );
            *p = euler_step(
                p,
                &w.to_unicycle(scene.robot.inter_wheel_m),
                scene.sample_time_s,
            );
        }
        for i in 0..poses.len() {
            let pi = poses[i].point();
            wall = wall.min(scene.arena.clearance(&pi, r));
            for o in &scene.obstacles {
                obstacle = obstacle.min(pi.distance(&o.centre()) - r - o.radius_m);
            }
            for q in &poses[i + 1..] {
                pair = pair.min(pi.distance(&q.point()) - 2.0 * r);
            }
        }
    }
    (pair, obstacle, wall, poses)
}

#[test]
fn robots_head_on_pass_each_other_without_contact() {
    let sc = scene(Vec::new());
    let poses = vec![
        Pose::new(-0.5, 0.0, 0.0),
        Pose::new(0.5, 0.005, std::f64::consts::PI),
    ];
    let refs = [Point::new(0.5, 0.0), Point::new(-0.5, 0.0)];
    for kind in PEERS {
        let (pair, _, _, end) = drive(kind, &sc, poses.clone(), &refs, 600);
        assert!(
            pair > 0.0,
            "{kind:?}: robots came within {pair} m of contact"
        );
        for (p, r) in end.iter().zip(&refs) {
            assert!(
                p.point().distance(r) < 0.1,
                "{kind:?} ended at {p:?}, reference {r:?}"
            );
        }
    }
}

#[test]
fn an_obstacle_off_the_straight_line_is_gone_round() {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.15)]);
    let poses = vec![Pose::new(-0.6, 0.06, 0.0)];
    let refs = [Point::new(0.6, 0.0)];
    for kind in PEERS {
        let (_, obstacle, _, end) = drive(kind, &sc, poses.clone(), &refs, 900);
        assert!(
            obstacle > 0.0,
            "{kind:?}: within {obstacle} m of the obstacle"
        );
        assert!(
            end[0].point().distance(&refs[0]) < 0.1,
            "{kind:?} ended at {:?}",
            end[0]
        );
    }
}

#[test]
fn a_reference_beyond_a_wall_does_not_draw_the_robot_out() {
    let sc = scene(Vec::new());
    let poses = vec![Pose::new(1.3, 0.0, 0.0)];
    let refs = [Point::new(2.5, 0.0)];
    for kind in PEERS {
        let (_, _, wall, end) = drive(kind, &sc, poses.clone(), &refs, 300);
        assert!(
            wall > 0.0,
            "{kind:?}: {wall} m from the wall, ended at {:?}",
            end[0]
        );
        assert!(
            end[0].x_m > 1.4,
            "{kind:?} did not move toward the wall: {:?}",
            end[0]
        );
    }
}

#[test]
fn the_peers_run_the_papers_star_without_a_collision() {
    let scenario =
        Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario");
    for kind in PEERS {
        let mut controller = make_controller(kind, &MilpSettings::default()).expect("peer");
        let run = simulate(
            &scenario,
            controller.as_mut(),
            &SimOptions::new(Profile::Simulation, 20.0),
            None,
        )
        .expect("run");
        let m = &run.metrics;
        assert_eq!(
            (
                m.collisions_obstacle,
                m.collisions_robot,
                m.boundary_violations
            ),
            (0, 0, 0),
            "{kind:?}"
        );
        assert!(
            m.references_reached >= 10,
            "{kind:?}: {}",
            m.references_reached
        );
        assert!(run.rows.iter().all(|r| r.mode == "direct"));
    }
}

#[test]
fn a_peer_that_saw_another_scene_sees_the_new_obstacles() {
    // one sample on an empty scene, then an obstacle (just off the line) ahead: the peer must go round
    // it, not keep what it built for the first scene
    let start = vec![Pose::new(-0.6, 0.0, 0.0)];
    let goal = [Point::new(0.6, 0.0)];
    for kind in PEERS {
        let mut controller = make_controller(kind, &MilpSettings::default()).expect("peer");
        drive_with(
            controller.as_mut(),
            kind,
            &scene(vec![]),
            start.clone(),
            &goal,
            1,
        );
        let blocked = scene(vec![Circle::new(0.0, 0.04, 0.15)]);
        let (_, obstacle, _, end) = drive_with(
            controller.as_mut(),
            kind,
            &blocked,
            start.clone(),
            &goal,
            450,
        );
        assert!(obstacle > 0.0, "{kind:?}: obstacle clearance {obstacle}");
        assert!(end[0].x_m > 0.2, "{kind:?}: {end:?}");
    }
}
