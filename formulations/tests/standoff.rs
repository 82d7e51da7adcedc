//! Standoffs in the enumerated formulation: robots whose cheapest moves all need another
//! robot to give way, replayed from closed-loop runs of the star path (seed 1) where they
//! stood still for seconds; and the polish of a solution the solver's gap let stand.

mod common;

use common::{build_enumerated, case, converging_knot, enumerated, exact, scene, Lcg};
use smpc_formulations::milp::enumerated::{polish, SequenceModel};
use smpc_formulations::prelude::*;
use smpc_formulations::solve_highs;
use smpc_formulations::RobotPreset;
use smpc_formulations::STOP;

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

/// The optima with the default shortlist and with every candidate.
fn default_and_full_optima(sc: &Scene, poses: &[Pose], refs: &[Point]) -> (f64, f64) {
    let problem = Problem {
        agents: &[],
        scene: sc,
        poses,
        references: refs,
    };
    (optimum(&problem, 16), optimum(&problem, 4096))
}

/// The plan of the default MILP controller (with a time limit no machine reaches).
fn plan(sc: &Scene, poses: &[Pose], refs: &[Point]) -> Vec<Vec<usize>> {
    plan_with(MilpSettings::default(), sc, poses, refs).sequences
}

/// The plan of the MILP controller with `settings` (with a time limit no machine reaches).
fn plan_with(settings: MilpSettings, sc: &Scene, poses: &[Pose], refs: &[Point]) -> Plan {
    let settings = MilpSettings {
        time_limit_s: 5.0,
        ..settings
    };
    let mut mpc = MilpController::new(settings).expect("controller");
    mpc.plan(&Problem {
        agents: &[],
        scene: sc,
        poses,
        references: refs,
    })
    .expect("plan")
}

#[test]
fn a_robot_that_can_turn_without_the_others_giving_way_turns() {
    // five robots at the star's top (a state of the closed loop, 22.2 s): robot 1, between
    // robot 2 and the obstacle on its right, has its 16 cheapest sequences all driving into
    // a neighbour; only turning on the spot clears them, and it lowers its cost-to-go; so
    // does robot 4's turn, then arc, below it
    let sc = scene(star_obstacles());
    let poses = [
        Pose::new(0.288033, 0.276153, 2.530089),
        Pose::new(-0.044041, 0.560526, 3.206499),
        Pose::new(-0.15259, 0.604664, 4.344274),
        Pose::new(-0.117425, 0.280595, 3.438384),
        Pose::new(-0.001899, 0.448975, -3.136922),
    ];
    let refs = [
        Point::new(0.18885, 0.345949),
        Point::new(-0.153612, 0.430672),
        Point::new(-0.230418, 0.246008),
        Point::new(-0.230418, 0.246008),
        Point::new(-0.153612, 0.430672),
    ];
    let sequences = plan(&sc, &poses, &refs);
    let stop = vec![STOP; 5];
    assert!(
        sequences[1] != stop && sequences[4] != stop,
        "robots 1 and 4 move: {sequences:?}"
    );
    let (default, full) = default_and_full_optima(&sc, &poses, &refs);
    assert!(
        (default - full).abs() <= 1e-6 * full.abs(),
        "the shortlist keeps the optimum: {default} against {full}"
    );
}

#[test]
fn robots_that_can_move_only_together_are_offered_the_moves_that_fit() {
    // simulator 2.1.0's robot (its footprint 0.025 m ahead), five robots at the star's top
    // (a state of the closed loop on the simulator, 73.3 s): robots 3 and 4, one behind the
    // other, can turn only together, and robot 4's turns that fit robot 3's own cheapest
    // turn are not among its 16 cheapest (without them robot 4 stood, at an objective 3.7 %
    // above the whole candidate list's optimum)
    let robot = RobotParams::preset(RobotPreset::Robotarium21);
    let sc = Scene::robotarium(robot, star_obstacles());
    let poses = [
        Pose::new(-0.018024, 0.481071, -2.684974),
        Pose::new(-0.149824, 0.587303, -1.493222),
        Pose::new(-0.468141, -0.131517, -0.701239),
        Pose::new(0.166204, 0.382133, 3.070777),
        Pose::new(0.274845, 0.286085, 2.898813),
    ];
    let refs = [
        Point::new(-0.153612, 0.430672),
        Point::new(-0.623516, 0.206304),
        Point::new(-0.399432, -0.189541),
        Point::new(-0.230418, 0.246008),
        Point::new(0.18885, 0.345949),
    ];
    let (default, full) = default_and_full_optima(&sc, &poses, &refs);
    assert!(
        default <= full * 1.01,
        "the shortlist keeps the optimum within 1 %: {default} against {full}"
    );
    let stop = vec![STOP; 5];
    let sequences = plan(&sc, &poses, &refs);
    assert!(
        sequences[3] != stop && sequences[4] != stop,
        "robots 3 and 4 move: {sequences:?}"
    );
}

#[test]
fn the_controller_polishes_what_the_solver_returns() {
    // a solver told to stop at a gap of 99 % returns its start; in this knot (robots bound
    // for where the next one stands) prioritised planning finds no start, so the start
    // stops every robot; the polish then moves robots, at a lower objective
    let (sc, poses, refs) = converging_knot();
    let objective = |polish: bool| {
        let settings = MilpSettings {
            mip_rel_gap: 0.99,
            ..enumerated(EnumeratedSettings {
                polish,
                ..Default::default()
            })
        };
        let plan = plan_with(settings, &sc, &poses, &refs);
        (plan.report.objective.expect("solved"), plan.sequences)
    };
    let ((polished, moves), (unpolished, stands)) = (objective(true), objective(false));
    let stop = vec![STOP; 5];
    assert!(stands.iter().all(|s| *s == stop), "unpolished: {stands:?}");
    assert!(moves.iter().any(|s| *s != stop), "polished: {moves:?}");
    assert!(polished < unpolished, "{polished} against {unpolished}");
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
        if !smpc_formulations::fleet_clearance(&sc, &now).is_safe() {
            continue;
        }
        let problem = Problem {
            agents: &[],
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
