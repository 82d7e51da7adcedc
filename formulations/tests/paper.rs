//! The paper's method as published (`pol`) and its DVZ baseline on the same search move as the
//! paper's figures show: a robot that does not face its reference turns and drives to it.

use smpc_formulations::prelude::*;
use smpc_formulations::PolSettings;

/// The paper's scene for one robot: the `paper` modes, no obstacles.
fn paper_scene() -> Scene {
    let robot = RobotParams::default();
    Scene {
        modes: ModeLibrary::preset(ModePreset::Paper, &robot),
        ..Scene::robotarium(robot, Vec::new())
    }
}

/// Samples until the robot is within `epsilon_m` of `reference`, at most `limit`; `None`
/// when it never gets there. The plant is the model (7) itself.
fn samples_to_reach(
    controller: &mut dyn Controller,
    start: Pose,
    reference: Point,
    epsilon_m: f64,
    limit: usize,
) -> Option<usize> {
    let scene = paper_scene();
    let mut pose = start;
    for k in 0..limit {
        if pose.point().distance(&reference) < epsilon_m {
            return Some(k);
        }
        let poses = [pose];
        let references = [reference];
        let problem = Problem {
            agents: &[],
            scene: &scene,
            poses: &poses,
            references: &references,
        };
        let plan = controller.plan(&problem).expect("plan");
        pose = scene.modes.rollout(
            &pose,
            &[plan.mode(0)],
            scene.robot.inter_wheel_m,
            scene.sample_time_s,
        )[0];
    }
    None
}

/// `pol` with a solver budget no machine can miss.
fn pol(settings: PolSettings) -> MilpController {
    MilpController::pol(PolSettings {
        time_limit_s: 1.0,
        ..settings
    })
    .expect("pol")
}

/// The DVZ baseline on `pol`'s search.
fn dvz_on_pols_search() -> DvzController {
    let pol = PolSettings::default();
    DvzController::new(DvzSettings {
        horizon: pol.horizon,
        move_blocks: vec![1; pol.horizon],
        one_switch_sequences: false,
        stop_in_sequences: pol.stop_in_sequences,
        cost_from_now: pol.cost_from_now,
        exact_arcs: pol.exact_arcs,
        terminal_distance_scale: 0.0,
        terminal_heading_scale: 0.0,
        time_limit_s: 1.0,
        ..DvzSettings::default()
    })
    .expect("dvz")
}

#[test]
fn a_robot_facing_away_from_its_reference_turns_and_reaches_it() {
    // the reference 0.5 m behind: no sequence of N = 5 steps brings the robot closer, so
    // cost (10) ties spinning with standing; under the paper's two modes it must turn
    let start = Pose::new(0.0, 0.0, 0.0);
    let reference = Point::new(-0.5, 0.1);
    let eps = ReferenceSettings::default().epsilon_m;
    let limit = 600; // 20 s: a half turn takes 1.7 s, the drive 2.5 s
    let by_pol = samples_to_reach(
        &mut pol(PolSettings::default()),
        start,
        reference,
        eps,
        limit,
    );
    assert!(
        by_pol.is_some(),
        "pol never reached the reference behind it"
    );
    let by_dvz = samples_to_reach(&mut dvz_on_pols_search(), start, reference, eps, limit);
    assert!(
        by_dvz.is_some(),
        "dvz never reached the reference behind it"
    );
}

#[test]
fn with_stop_as_a_chosen_mode_the_robot_facing_away_stands_for_good() {
    // the reading the published method no longer takes: stop a third mode, ties to the
    // first sequence (all-stop): the robot never moves
    let start = Pose::new(0.0, 0.0, 0.0);
    let reference = Point::new(-0.5, 0.1);
    let stop_chosen = PolSettings {
        stop_in_sequences: true,
        ..PolSettings::default()
    };
    let eps = ReferenceSettings::default().epsilon_m;
    assert_eq!(
        samples_to_reach(&mut pol(stop_chosen), start, reference, eps, 300),
        None
    );
}

#[test]
fn two_robots_at_the_floor_of_their_pair_polygon_still_have_a_plan() {
    // a state of a closed-loop `pol` run (cardioid, seed 2): the pair inside its 8-gon by
    // 2e-5 m, so the pair rows are floored at what standing still keeps; the rounding of the
    // candidates' projections once dropped the one facet standing still clears, and HiGHS
    // answered infeasible, sample after sample
    let scene = paper_scene();
    let poses = [
        Pose::new(0.07857572191623545, 0.8195753831781585, 66.74485180157221),
        Pose::new(-0.007154266738750804, 0.8910589436835837, 67.04793274391933),
    ];
    let references = [
        Point::new(-0.08982116555687344, 0.7804505056454303),
        Point::new(0.10865018779966851, 0.7992921536210529),
    ];
    let problem = Problem {
        agents: &[],
        scene: &scene,
        poses: &poses,
        references: &references,
    };
    let mut controller = pol(PolSettings::default());
    controller.set_warm_state(Some(vec![vec![1; 5], vec![1; 5]]));
    let plan = controller.plan(&problem).expect("plan");
    assert_eq!(
        plan.report.status,
        SolveStatus::Optimal,
        "{:?}",
        plan.report
    );
}
