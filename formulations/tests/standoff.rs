//! Standoffs in the enumerated formulation: robots whose cheapest moves all need another
//! robot to give way, replayed from closed-loop runs of the star path (seed 1) where they
//! stood still for seconds; and the polish of a solution the solver's gap let stand.

mod common;

use common::{build_enumerated, case, enumerated, exact, scene, Lcg};
use smpc_formulations::milp::enumerated::{polish, SequenceModel};
use smpc_formulations::model::RobotPreset;
use smpc_formulations::modes::STOP;
use smpc_formulations::prelude::*;
use smpc_formulations::solve::solve_highs;

/// The obstacles of the star path's scene, seed 1.
fn star_obstacles() -> Vec<Circle> {
    [
        (-0.812416, -0.570895, 0.173723),
        (-0.186652, -0.087575, 0.103191),
        (0.149469, 0.549301, 0.106356),
        (0.968391, 0.211982, 0.159658),
        (-0.229016, -0.559657, 0.115874),
        (-0.337622, 0.571367, 0.126002),
    ]
    .iter()
    .map(|&(x, y, r)| Circle::new(x, y, r))
    .collect()
}

/// The optimum (HiGHS at gap 0) of the enumerated model of `problem` with a shortlist of
/// `candidates_per_robot`.
fn optimum(problem: &Problem<'_>, candidates_per_robot: usize) -> f64 {
    let settings = enumerated(EnumeratedSettings {
        candidates_per_robot,
        ..Default::default()
    });
    let model =
        build_enumerated(problem, None, &settings, FacetStrategy::Disjunctive).expect("model");
    solve_highs(&model.lp, &exact(), None)
        .expect("solve")
        .objective
        .expect("an optimum")
}

/// The plan of the default MILP controller (with a time limit no machine reaches).
fn plan(sc: &Scene, poses: &[Pose], refs: &[Point]) -> Vec<Vec<usize>> {
    plan_with(MilpSettings::default(), sc, poses, refs)
}

/// The plan of the MILP controller with `settings` (with a time limit no machine reaches).
fn plan_with(
    settings: MilpSettings,
    sc: &Scene,
    poses: &[Pose],
    refs: &[Point],
) -> Vec<Vec<usize>> {
    let settings = MilpSettings {
        time_limit_s: 5.0,
        ..settings
    };
    let mut mpc = MilpController::new(settings).expect("controller");
    let plan = mpc
        .plan(&Problem {
            scene: sc,
            poses,
            references: refs,
        })
        .expect("plan");
    plan.sequences
}

#[test]
fn a_robot_that_can_turn_without_the_other_giving_way_turns() {
    // in the gap between two obstacles at the star's top, one robot on its way down,
    // another on its way up, 0.118 m apart: each robot's 16 cheapest sequences drive into
    // the other; only turning on the spot clears it, and it keeps the terminal heading's
    // cost falling (both stood still for 23 s)
    let sc = scene(star_obstacles());
    let poses = [
        Pose::new(-0.024, 0.553, 7.982),
        Pose::new(-0.136, 0.590, 11.08),
    ];
    let refs = [Point::new(-0.703, 0.071), Point::new(-0.399, -0.190)];
    let sequences = plan(&sc, &poses, &refs);
    let stop = vec![STOP; 5];
    assert!(
        sequences.iter().any(|s| *s != stop),
        "some robot moves: {sequences:?}"
    );
    let problem = Problem {
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let (default, full) = (optimum(&problem, 16), optimum(&problem, 4096));
    assert!(
        (default - full).abs() <= 1e-6 * full.abs(),
        "the shortlist keeps the optimum: {default} against {full}"
    );
}

#[test]
fn robots_that_can_move_only_together_are_offered_the_moves_that_fit() {
    // simulator 2.1.0's robot (its footprint 0.025 m ahead), three robots by the obstacle
    // at the star's top: the two below can only turn together, the moves that fit are no
    // robot's 16 cheapest (all three stood still for 13 s)
    let robot = RobotParams::preset(RobotPreset::Robotarium21);
    let sc = Scene::robotarium(robot, star_obstacles());
    let poses = [
        Pose::new(0.2901, 0.273, 2.524),
        Pose::new(0.2099, 0.390, 2.517),
        Pose::new(-0.131, 0.579, -2.48),
    ];
    let refs = [
        Point::new(-0.823, 0.190),
        Point::new(-0.823, 0.190),
        Point::new(-0.230, 0.246),
    ];
    let problem = Problem {
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let (default, full) = (optimum(&problem, 16), optimum(&problem, 4096));
    assert!(
        (default - full).abs() <= 1e-6 * full.abs(),
        "the shortlist keeps the optimum: {default} against {full}"
    );
    let stop = vec![STOP; 5];
    let sequences = plan(&sc, &poses, &refs);
    assert!(
        sequences[..2].iter().all(|s| *s != stop),
        "the two below move: {sequences:?}"
    );
}

#[test]
fn a_robot_the_solvers_gap_left_standing_drives_to_its_reference() {
    // five robots at the star's top; robot 3 is 0.075 m from its reference, straight ahead
    // and in nobody's way, but what it gains by driving is within HiGHS's 2 % gap of a
    // fleet objective of 105: without the polish it stood still
    let sc = scene(star_obstacles());
    let poses = [
        Pose::new(0.144986, 0.253395, 2.514375),
        Pose::new(-0.036866, 0.550349, 3.599356),
        Pose::new(-0.149348, 0.582925, 4.469988),
        Pose::new(-0.348935, 0.226041, 3.186955),
        Pose::new(0.013268, 0.442974, -5.855493),
    ];
    let refs = [
        Point::new(0.188850, 0.345949),
        Point::new(-0.703216, 0.070682),
        Point::new(-0.230418, 0.246008),
        Point::new(-0.424156, 0.222286),
        Point::new(-0.822877, 0.190321),
    ];
    let sequences = plan(&sc, &poses, &refs);
    assert_ne!(sequences[3][0], STOP, "robot 3 drives: {sequences:?}");
    let unpolished = enumerated(EnumeratedSettings {
        polish: false,
        ..Default::default()
    });
    let sequences = plan_with(unpolished, &sc, &poses, &refs);
    assert_eq!(sequences[3][0], STOP, "without the polish it stands");
}

/// Best responses on a model's start: feasible, no dearer, and no robot can do better alone.
fn check_polish(model: &SequenceModel) {
    let mut chosen = model.chosen(&model.start);
    let before = model.lp.objective(&model.start);
    polish(model, &mut chosen);
    let x = model.assignment(&chosen);
    assert!(model.lp.max_violation(&x) <= 1e-9, "feasible");
    let after = model.lp.objective(&x);
    assert!(after <= before + 1e-12, "no dearer: {after} > {before}");
    for i in 0..model.robots {
        for a in 0..model.candidates[i].len() {
            if model.candidates[i][a].cost() < model.candidates[i][chosen[i]].cost() {
                let mut other = chosen.clone();
                other[i] = a;
                let x = model.assignment(&other);
                assert!(
                    model.lp.max_violation(&x) > 1e-9,
                    "robot {i} could take its cheaper candidate {a} alone"
                );
            }
        }
    }
}

#[test]
fn the_polish_leaves_every_robot_at_a_feasible_best_response() {
    let mut rng = Lcg(23);
    let mut checked = 0;
    for k in 0..60 {
        let sc = scene(vec![Circle::new(
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            0.12,
        )]);
        let (poses, refs, _) = case(&mut rng, 2 + k % 4);
        let now: Vec<Point> = poses.iter().map(Pose::point).collect();
        if !smpc_formulations::problem::fleet_clearance(&sc, &now).is_safe() {
            continue;
        }
        let problem = Problem {
            scene: &sc,
            poses: &poses,
            references: &refs,
        };
        let settings = enumerated(EnumeratedSettings {
            pair_rows: PairRows::Conflicts,
            ..Default::default()
        });
        let model =
            build_enumerated(&problem, None, &settings, FacetStrategy::Disjunctive).expect("model");
        check_polish(&model);
        checked += 1;
    }
    assert!(checked >= 30, "only {checked} cases");
}
