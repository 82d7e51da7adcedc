//! The search over a linearised model's assignments returns points of the model, and where
//! it says it found the optimum, HiGHS (at gap 0) finds the same objective.

mod common;

use common::{bound_for_the_next, build_linearised, case, exact, linearised, scene, Lcg};
use smpc_formulations::milp::linearised::{search, FoundBy, MAX_ASSIGNMENTS};
use smpc_formulations::prelude::*;
use smpc_formulations::{solve_highs, LpStatus};

#[test]
fn the_search_finds_points_of_the_model_and_the_solvers_optimum() {
    let mut rng = Lcg(7);
    let (mut optimal, mut in_turn, mut scanned) = ([0usize; 4], [0usize; 4], [0usize; 2]);
    for k in 0..150 {
        let robots = 1 + k % 3;
        let sc = scene(vec![Circle::new(
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            0.12,
        )]);
        let (mut poses, mut refs, nominal) = case(&mut rng, robots);
        if k % 2 == 1 && robots > 1 {
            refs = bound_for_the_next(&mut rng, &mut poses);
        }
        let problem = Problem {
            agents: &[],
            scene: &sc,
            poses: &poses,
            references: &refs,
        };
        let now: Vec<Point> = poses.iter().map(Pose::point).collect();
        if !smpc_formulations::fleet_clearance(&sc, &now).is_safe() {
            continue; // a start in contact is escaped, not solved
        }
        let model = build_linearised(
            &problem,
            &nominal,
            &linearised(),
            FacetStrategy::Disjunctive,
        )
        .expect("model");
        let found = search(&model, MAX_ASSIGNMENTS, None).expect("the search finds a point");
        let violation = model.lp.max_violation(&found.values);
        assert!(violation <= 1e-6, "case {k}: violation {violation}");
        assert!((model.lp.objective(&found.values) - found.objective).abs() < 1e-9);
        let highs = solve_highs(&model.lp, &exact(), Some(&model.start)).expect("solve");
        assert_eq!(highs.status, LpStatus::Optimal, "case {k}");
        let best = highs.objective.expect("objective");
        let tolerance = 1e-6 * (1.0 + best.abs());
        assert!(
            found.objective >= best - tolerance,
            "case {k}: search {} below the optimum {best}",
            found.objective
        );
        if let FoundBy::Scan { improved } = found.by {
            scanned[usize::from(improved)] += 1;
        }
        if found.optimal {
            optimal[robots] += 1;
            assert!(
                found.objective <= best + tolerance,
                "case {k}: search says optimal at {}, HiGHS finds {best}",
                found.objective
            );
        } else {
            in_turn[robots] += 1;
        }
    }
    // with no deadline every model is settled: a robot alone by its own optimum, a few
    // robots by their own optima jointly or else by the scan of their own costs
    assert_eq!(in_turn, [0, 0, 0, 0], "{optimal:?}");
    assert!(
        optimal[1] >= 40 && optimal[2] >= 40 && optimal[3] >= 25,
        "{optimal:?}"
    );
    // and the scan both proves in-turn points best and finds cheaper ones
    assert!(
        scanned[0] >= 1 && scanned[1] >= 3,
        "{scanned:?} {optimal:?}"
    );
}

#[test]
fn max_assignments_past_the_bound_names_the_field() {
    let settings = MilpSettings {
        formulation: Formulation::Linearised(LinearisedSettings {
            max_assignments: MAX_ASSIGNMENTS + 1,
            ..LinearisedSettings::default()
        }),
        ..MilpSettings::default()
    };
    let err = MilpController::new(settings).expect_err("refused");
    assert!(
        err.to_string()
            .contains("settings.formulation.max_assignments"),
        "{err}"
    );
}

#[test]
fn a_dense_fleet_with_many_assignments_is_searched_within_its_budget() {
    // 64 robots 0.14 m apart on a grid: one proximity group; blocks [1, 1, 1, 2] give each
    // robot 1296 assignments, some 0.1 s of evaluations to rank them: the search keeps to the
    // call's 50 ms and the call ends with a safe plan
    let sc = scene(vec![]);
    let poses: Vec<Pose> = (0..64)
        .map(|k| {
            Pose::new(
                -0.5 + 0.14 * (k % 8) as f64,
                -0.5 + 0.14 * (k / 8) as f64,
                0.0,
            )
        })
        .collect();
    let refs: Vec<Point> = poses.iter().map(|p| Point::new(-p.x_m, -p.y_m)).collect();
    let settings = MilpSettings {
        time_limit_s: 0.05,
        move_blocks: vec![1, 1, 1, 2],
        ..linearised()
    };
    let mut mpc = MilpController::new(settings).expect("controller");
    let t0 = std::time::Instant::now();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let plan = mpc.plan(&problem).expect("plan");
    let took = t0.elapsed().as_secs_f64();
    // (the whole search unbounded took 1.6 s here; 0.5 s leaves room for a loaded machine)
    assert!(took < 0.5, "{took} s, {:?}", plan.report.status);
    common::assert_plan_is_safe(&sc, &poses, &plan);
}
