//! What the simulator and the metrics must get right for a table to mean anything: the plant
//! moves as the model says, a collision is counted, J~ is the mean of J_k, and a run makes
//! progress.

use smpc::controllers::{controller_spec, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::sim::metrics::Recorder;
use smpc::sim::plant::{Plant, PlantSettings, Profile};
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::prelude::*;
use smpc_formulations::MilpSettings;
use smpc_formulations::RobotPreset;

const T: f64 = 0.033;

/// One sample of the plant from `start` under `wheels`, the robot of the defaults.
fn one_plant_step(start: Pose, wheels: WheelSpeeds) -> Pose {
    let mut plant = Plant::new(
        &[start],
        RobotParams::default(),
        PlantSettings::default(),
        1,
    );
    let (frames, applied) = plant.advance(vec![wheels], T);
    assert_eq!(applied, vec![wheels]);
    assert_eq!(frames.len(), PlantSettings::default().substeps as usize);
    plant.poses[0]
}

fn assert_pose_near(got: Pose, want: Pose, what: &str) {
    let err = (got.x_m - want.x_m)
        .abs()
        .max((got.y_m - want.y_m).abs())
        .max((got.theta_rad - want.theta_rad).abs());
    assert!(err < 1e-12, "{what}: got {got:?}, want {want:?}");
}

#[test]
fn the_plant_drives_a_straight_line_exactly() {
    let start = Pose::new(0.1, 0.2, 0.3);
    let got = one_plant_step(start, WheelSpeeds::new(0.2, 0.2));
    let want = Pose::new(
        0.1 + 0.2 * T * 0.3f64.cos(),
        0.2 + 0.2 * T * 0.3f64.sin(),
        0.3,
    );
    assert_pose_near(got, want, "straight");
    // a command above the wheel limit is saturated to it, not passed on
    let capped = one_plant_step(start, WheelSpeeds::new(0.5, 0.5));
    assert_pose_near(capped, want, "saturated straight");
}

#[test]
fn the_plant_drives_a_known_arc_exactly() {
    // right 0.2, left 0.15 m/s on a 0.105 m base: v = 0.175 m/s, omega = 0.05 / 0.105 rad/s,
    // counter-clockwise about a centre v / omega to the robot's left.
    let (v, w) = (0.175, 0.05 / 0.105);
    let th = 0.3f64;
    let start = Pose::new(0.1, 0.2, th);
    let got = one_plant_step(start, WheelSpeeds::new(0.2, 0.15));
    let r = v / w;
    let want = Pose::new(
        0.1 + r * ((th + w * T).sin() - th.sin()),
        0.2 - r * ((th + w * T).cos() - th.cos()),
        th + w * T,
    );
    assert_pose_near(got, want, "arc");
    assert!(got.theta_rad > th, "a faster right wheel turns left");
    // spinning on the spot: position fixed, heading turns clockwise for a faster left wheel
    let spin = one_plant_step(start, WheelSpeeds::new(-0.1, 0.1));
    assert_pose_near(spin, Pose::new(0.1, 0.2, th - 0.2 / 0.105 * T), "spin");
}

/// A controller that drives every robot straight on, whatever is ahead.
#[derive(Debug)]
struct Ram;

impl Controller for Ram {
    fn name(&self) -> &str {
        "ram"
    }
    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        let mut plan = Plan::all_stop(problem.poses, 0.0);
        let straight = 3;
        for s in &mut plan.sequences {
            s.iter_mut().for_each(|m| *m = straight);
        }
        Ok(plan)
    }
}

#[test]
fn a_controller_that_rams_an_obstacle_is_caught() {
    let mut scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    // one robot, facing an obstacle 0.1 m ahead of its front
    scenario.starts = vec![Pose::new(-0.5, 0.0, 0.0)];
    scenario.obstacles = vec![Circle::new(-0.2, 0.0, 0.145)];
    let run = simulate(
        &scenario,
        &mut Ram,
        &SimOptions::new(Profile::Simulation, 1.5),
        None,
    )
    .expect("run");
    let m = &run.metrics;
    assert_eq!(m.collisions_obstacle, 1, "one contact onset: {m:?}");
    assert!(
        m.min_obstacle_clearance_m < -0.05,
        "it drove well into the obstacle: {}",
        m.min_obstacle_clearance_m
    );
    assert!(m.min_wall_clearance_m > 0.0);
}

#[test]
fn mean_cost_is_the_mean_of_the_recorded_costs() {
    let mut rec = Recorder::new(2, 0.055, &[], Arena::default());
    let refs = [Point::new(0.0, 0.0), Point::new(1.0, 0.0)];
    // J_k = 0.5 + 0.5 = 1, then 3 + 0 = 3 (a 3-4-5 triangle), then 1 + 1 = 2
    for (a, b) in [
        (Point::new(0.5, 0.0), Point::new(1.0, 0.5)),
        (Point::new(1.8, 2.4), Point::new(1.0, 0.0)),
        (Point::new(0.0, -1.0), Point::new(2.0, 0.0)),
    ] {
        rec.cost(&[a, b], &refs);
    }
    let costs = rec.costs().to_vec();
    for (got, want) in costs.iter().zip([1.0, 3.0, 2.0]) {
        assert!((got - want).abs() < 1e-12, "J_k {got} != {want}");
    }
    let run = smpc::sim::metrics::RunInfo {
        path: "p",
        controller: "c",
        profile: "simulation",
        seed: 0,
        duration_s: 0.1,
        sample_time_s: 0.033,
    };
    let m = rec.finish(&run, vec![0, 0], vec![0, 0]);
    assert!((m.mean_cost - 2.0).abs() < 1e-12, "J~ {}", m.mean_cost);
}

#[test]
fn a_short_ellipse_run_tracks_and_reports_its_own_costs() {
    let scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let mut controller = spec.build().expect("controller");
    let run = simulate(
        &scenario,
        controller.as_mut(),
        &SimOptions::new(Profile::Simulation, 20.0),
        None,
    )
    .expect("run");
    let m = &run.metrics;
    let n = scenario.starts.len();
    // J_k recomputed from the trajectory rows (true pose and reference of every robot)
    assert_eq!(run.rows.len(), m.samples * n);
    assert_eq!(run.costs.len(), m.samples);
    for (k, rows) in run.rows.chunks(n).enumerate() {
        let j: f64 = rows
            .iter()
            .map(|r| r.pose.point().distance(&r.reference))
            .sum();
        assert!(
            (j - run.costs[k]).abs() < 1e-9,
            "J_{k}: {j} vs {}",
            run.costs[k]
        );
    }
    let mean = run.costs.iter().sum::<f64>() / run.costs.len() as f64;
    assert!((m.mean_cost - mean).abs() < 1e-12);
    // progress: measured 77 references in 20 s (seed 1); a plant or a controller that does
    // not follow the model gets almost none
    assert!(
        m.references_reached >= 40,
        "only {} references reached",
        m.references_reached
    );
    assert!(
        m.references_reached_per_robot.iter().all(|&r| r >= 4),
        "{:?}",
        m.references_reached_per_robot
    );
    assert_eq!(
        (
            m.collisions_obstacle,
            m.collisions_robot,
            m.boundary_violations
        ),
        (0, 0, 0)
    );
    assert!(m.min_robot_clearance_m > 0.0 && m.min_obstacle_clearance_m > 0.0);
}

#[test]
fn the_experiment_plant_delays_commands_and_adds_noise() {
    let sim = PlantSettings::for_profile(Profile::Simulation);
    assert_eq!(
        (
            sim.command_delay_samples,
            sim.position_noise_m,
            sim.heading_noise_rad
        ),
        (0, 0.0, 0.0)
    );
    let exp = PlantSettings::for_profile(Profile::Experiment);
    assert_eq!(
        (
            exp.command_delay_samples,
            exp.position_noise_m,
            exp.heading_noise_rad
        ),
        (1, 0.002, 0.01)
    );
    // one sample late: the first command applied is stop, the second the first sent
    let start = Pose::new(0.0, 0.0, 0.0);
    let mut plant = Plant::new(&[start], RobotParams::default(), exp, 7);
    let go = WheelSpeeds::new(0.2, 0.2);
    let (_, first) = plant.advance(vec![go], T);
    assert_eq!(first, vec![WheelSpeeds::default()]);
    assert_eq!(plant.poses[0], start, "nothing moves in the first sample");
    let (_, second) = plant.advance(vec![WheelSpeeds::default()], T);
    assert_eq!(second, vec![go]);
    assert!((plant.poses[0].x_m - 0.2 * T).abs() < 1e-12);
    // the measurement is the truth plus noise of about the stated size
    let errs: Vec<f64> = (0..400)
        .map(|_| plant.measure()[0].x_m - plant.poses[0].x_m)
        .collect();
    let sd = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    assert!((0.0015..0.0025).contains(&sd), "position noise sd {sd}");
}

/// A controller that keeps every robot where it is.
#[derive(Debug)]
struct Still;

impl Controller for Still {
    fn name(&self) -> &str {
        "still"
    }
    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        Ok(Plan::all_stop(problem.poses, 0.0))
    }
}

#[test]
fn references_advance_from_the_second_sample_and_waits_are_counted() {
    let mut scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let path = scenario
        .reference_path(scenario.robot.radius_m)
        .expect("path");
    // one robot standing exactly on a reference point, which is its first (9)
    let k = path.len() / 3;
    let on = path.points[k];
    scenario.starts = vec![Pose::new(on.x_m, on.y_m, 0.0)];
    let run = simulate(
        &scenario,
        &mut Still,
        &SimOptions::new(Profile::Simulation, 1.0),
        None,
    )
    .expect("run");
    // one row a sample, stamped with its time; the run's duration is its samples'
    let dt = scenario.sample_time_s;
    assert_eq!(run.rows.len(), run.metrics.samples);
    assert_eq!(run.metrics.samples, 30);
    assert!((run.metrics.duration_s - 30.0 * dt).abs() < 1e-12);
    for (j, row) in run.rows.iter().enumerate() {
        assert!(
            (row.t_s - j as f64 * dt).abs() < 1e-12,
            "row {j} at {} s",
            row.t_s
        );
    }
    // sample 0 tracks the initial point; the update (epsilon) applies from k = 1 on
    assert_eq!(run.rows[0].ref_index, k);
    assert_eq!(run.rows[1].ref_index, (k + 1) % path.len());
    assert_eq!(run.metrics.references_reached, 1);
    // it reached its point at sample 1 and nothing after: the wait is the rest of the run
    let want = (run.metrics.samples - 2) as f64 * dt;
    assert!(
        (run.metrics.longest_wait_s - want).abs() < 1e-9,
        "longest wait {} s, want {want} s",
        run.metrics.longest_wait_s
    );
}

#[test]
fn the_experiment_profile_doubles_the_pair_footprint_with_the_body() {
    let scenario = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())
        .expect("scenario")
        .with_robot(RobotPreset::Robotarium21, None);
    let seen = smpc::sim::controller_scene(&scenario, Profile::Experiment);
    let f = seen
        .robot
        .pair_footprint
        .expect("the 2.1 robot's footprint");
    // footprints kept apart keep the doubled bodies apart too
    assert!(
        f.radius_m - f.offset_m.abs() >= seen.robot.radius_m - 1e-12,
        "{f:?}"
    );
    // and the MILP, which keeps footprints apart, then passes the exact check, which tests
    // both: no sample falls back
    // a budget no solve reaches, so that only the exact check can make a sample fall back
    let settings = MilpSettings {
        time_limit_s: 1.0,
        ..MilpSettings::default()
    };
    let mut controller =
        smpc::controllers::make_controller(ControllerKind::Milp, &settings).expect("milp");
    let mut options = SimOptions::new(Profile::Experiment, 20.0);
    options.plant = PlantSettings::default();
    let run = simulate(&scenario, controller.as_mut(), &options, None).expect("run");
    let fell_back: u64 = ["fallback_previous", "fallback_stop"]
        .iter()
        .filter_map(|k| run.metrics.status_counts.get(*k))
        .sum();
    assert_eq!(fell_back, 0, "{:?}", run.metrics.status_counts);
}
