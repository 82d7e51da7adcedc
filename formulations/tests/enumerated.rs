//! The enumerated-sequence MILP (the default dynamics) through the crate's public API.

mod common;
use common::{build_enumerated, closed_loop, converging_knot, enumerated, scene};

use nalgebra::Vector2;
use smpc_formulations::facet_normals;
use smpc_formulations::milp::enumerated::SequenceModel;
use smpc_formulations::prelude::*;
use smpc_formulations::robot_clearance;
use smpc_formulations::STOP;
use smpc_formulations::{solve_highs, SolverOptions};

fn solve_exactly(model: &SequenceModel) -> (Vec<f64>, f64) {
    let out = solve_highs(
        &model.lp,
        &SolverOptions {
            threads: 1,
            time_limit_s: 10.0,
            mip_rel_gap: 1e-9,
            presolve: false,
            lean: false,
            log: false,
        },
        Some(&model.start),
    )
    .expect("solve");
    let x = out.values.expect("a solution");
    let objective = out.objective.expect("an objective");
    (x, objective)
}

#[test]
fn candidates_are_exact_rollouts_and_clear_the_obstacles() {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.12)]);
    // close to the obstacle, facing it: some sequences must go
    let poses = [Pose::new(-0.19, 0.0, 0.0)];
    let refs = [Point::new(0.6, 0.1)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let settings = enumerated(EnumeratedSettings {
        candidates_per_robot: 4096,
        exact_circles: false,
        ..Default::default()
    });
    let model =
        build_enumerated(&problem, None, &settings, FacetStrategy::Disjunctive).expect("model");
    assert!(model.removed > 0, "driving straight on hits the obstacle");
    // a lone robot keeps its cheapest candidate only: every other one is dominated
    assert_eq!(model.candidates[0].len(), 1);
    assert_eq!(model.dominated + model.removed + 1, model.enumerated);
    assert!(model.enumerated > 216, "blocked and one-switch sequences");
    // with a second robot close by, both keep their whole (feasible) lists
    let poses = [Pose::new(-0.19, 0.0, 0.0), Pose::new(-0.19, 0.2, 0.0)];
    let refs = [Point::new(0.6, 0.1), Point::new(0.6, 0.3)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let model =
        build_enumerated(&problem, None, &settings, FacetStrategy::Disjunctive).expect("model");
    let normals = facet_normals(settings.n_pol);
    let r = sc.robot.radius_m;
    let margin = model.margin_m;
    for (i, cands) in model.candidates.iter().enumerate() {
        assert!(
            cands.iter().any(|c| c.sequence == vec![0; 5]),
            "all-stop kept"
        );
        for c in cands {
            let exact = sc.modes.rollout(
                &poses[i],
                &c.sequence,
                sc.robot.inter_wheel_m,
                sc.sample_time_s,
            );
            let mut stage = 0.0;
            for (p, q) in c.poses.iter().zip(&exact) {
                assert!((p.x_m - q.x_m).abs() < 1e-12 && (p.y_m - q.y_m).abs() < 1e-12);
                assert!((p.theta_rad - q.theta_rad).abs() < 1e-12);
                stage += q.point().distance(&refs[i]);
                // outside at least one facet of the obstacle's polygon (floored at now)
                let o = sc.obstacles[0];
                let now_best = normals
                    .iter()
                    .map(|h| h.x * (poses[i].x_m - o.x_m) + h.y * (poses[i].y_m - o.y_m))
                    .fold(f64::NEG_INFINITY, f64::max);
                let radius = (r + o.radius_m + margin).min(now_best);
                assert!(normals
                    .iter()
                    .any(|h| h.x * (q.x_m - o.x_m) + h.y * (q.y_m - o.y_m) >= radius - 1e-12));
                let mut at = vec![poses[0].point(), poses[1].point()];
                at[i] = q.point();
                assert!(robot_clearance(&sc, &at, i).obstacle_m > 0.0);
            }
            assert!((stage - c.stage_cost).abs() < 1e-9);
        }
    }
    // with the true circles (the default) every kept candidate clears the circle grown by
    // the margin, and no fewer candidates are kept than with the polygons round them
    let circles = enumerated(EnumeratedSettings {
        candidates_per_robot: 4096,
        ..Default::default()
    });
    let round =
        build_enumerated(&problem, None, &circles, FacetStrategy::Disjunctive).expect("model");
    assert!(
        round.removed <= model.removed,
        "{} vs {}",
        round.removed,
        model.removed
    );
    let o = sc.obstacles[0];
    for (i, cands) in round.candidates.iter().enumerate() {
        let floor = (r + o.radius_m + margin).min(poses[i].point().distance(&o.centre()));
        for c in cands {
            assert!(c
                .poses
                .iter()
                .all(|q| q.point().distance(&o.centre()) >= floor - 1e-12));
        }
    }
}

#[test]
fn conflict_rows_and_facet_binaries_give_the_same_safe_optimum() {
    let (sc, poses, refs) = converging_knot();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    for facets in [FacetStrategy::Disjunctive, FacetStrategy::Fixed] {
        let mut objectives = Vec::new();
        for pair_rows in [PairRows::Conflicts, PairRows::Facets] {
            // facet binaries always use the polygons: compare like with like
            let settings = enumerated(EnumeratedSettings {
                pair_rows,
                exact_circles: false,
                ..Default::default()
            });
            let model = build_enumerated(&problem, None, &settings, facets).expect("model");
            assert!(!model.bound_attained, "the cheapest plans collide");
            assert!(
                model.lp.max_violation(&model.start) < 1e-9,
                "the start is feasible"
            );
            let (x, objective) = solve_exactly(&model);
            assert!(model.lp.max_violation(&x) < 1e-6);
            // the chosen candidates keep every pair outside its polygon at every step
            let chosen = model.chosen(&x);
            for pc in &model.clashes {
                let (i, j) = pc.robots;
                assert!(
                    !pc.of_first[chosen[i]].contains(&chosen[j]),
                    "{facets:?} {pair_rows:?}: robots {i} and {j} clash"
                );
            }
            objectives.push(objective);
        }
        assert!(
            (objectives[0] - objectives[1]).abs() <= 1e-6 * objectives[0].abs().max(1.0),
            "{facets:?}: {objectives:?}"
        );
    }
}

#[test]
fn the_bound_shortcut_returns_the_solvers_optimum() {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.1)]);
    let poses = [Pose::new(-0.6, 0.0, 0.3), Pose::new(0.7, 0.4, 2.0)];
    let refs = [Point::new(-0.2, 0.4), Point::new(0.2, 0.6)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let model = build_enumerated(
        &problem,
        None,
        &MilpSettings::default(),
        FacetStrategy::Disjunctive,
    )
    .expect("model");
    assert!(model.bound_attained);
    let (_, objective) = solve_exactly(&model);
    let shortcut = model.lp.objective(&model.start);
    assert!(
        (objective - shortcut).abs() < 1e-9,
        "{objective} vs {shortcut}"
    );
    // and the controller reports it as optimal without running the solver
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let plan = mpc.plan(&problem).expect("plan");
    assert_eq!(plan.report.status, SolveStatus::Optimal);
    assert_eq!(plan.report.solver_status.as_deref(), Some("bound_attained"));
    assert_eq!(plan.report.solves, 0);
}

#[test]
fn a_robot_facing_away_turns_and_reaches_its_reference() {
    // the cost-to-go keeps a robot from waiting: it turns round and drives in
    let sc = scene(vec![]);
    let mut pose = Pose::new(0.0, 0.0, std::f64::consts::PI);
    let reference = [Point::new(0.3, 0.1)];
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let mut reached = None;
    for k in 0..200 {
        let plan = mpc
            .plan(&Problem {
                agents: &[],
                scene: &sc,
                poses: &[pose],
                references: &reference,
            })
            .expect("plan");
        pose = smpc_formulations::euler_step(&pose, &speeds[plan.mode(0)], sc.sample_time_s);
        if pose.point().distance(&reference[0]) < 0.05 {
            reached = Some(k);
            break;
        }
    }
    let k = reached.expect("reached within 200 samples");
    // 1.65 s of turning and 1.3 s of driving at most: about 90 samples
    assert!(k < 120, "took {k} samples");
}

#[test]
fn a_robot_at_its_goal_stops() {
    // nothing left to gain: the robot must stand still, not spin on the spot for ever
    let sc = scene(vec![Circle::new(0.0, 0.02, 0.1)]);
    let mut poses = [Pose::new(-0.5, 0.0, 1.0)];
    let goal = [Point::new(0.5, 0.0)];
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let mut modes = Vec::new();
    for _ in 0..400 {
        let plan = mpc
            .plan(&Problem {
                agents: &[],
                scene: &sc,
                poses: &poses,
                references: &goal,
            })
            .expect("plan");
        modes.push(plan.mode(0));
        poses[0] =
            smpc_formulations::euler_step(&poses[0], &speeds[plan.mode(0)], sc.sample_time_s);
    }
    assert!(
        poses[0].point().distance(&goal[0]) < 0.01,
        "not there: {poses:?}"
    );
    let last = &modes[300..];
    assert!(
        last.iter().all(|&m| m == STOP),
        "still moving at the goal: {last:?}"
    );
}

#[test]
fn too_many_sequences_or_no_candidates_name_the_field() {
    let sc = scene(vec![]);
    let poses = [Pose::new(0.0, 0.0, 0.0)];
    let refs = [Point::new(0.5, 0.0)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let unblocked = MilpSettings {
        move_blocks: vec![1; 5],
        ..Default::default()
    };
    let err = build_enumerated(&problem, None, &unblocked, FacetStrategy::Disjunctive).unwrap_err();
    assert!(err.to_string().contains("settings.move_blocks"), "{err}");
    let none = enumerated(EnumeratedSettings {
        candidates_per_robot: 0,
        ..Default::default()
    });
    let err = MilpController::new(none).unwrap_err();
    assert!(
        err.to_string()
            .contains("settings.formulation.candidates_per_robot"),
        "{err}"
    );
}

/// Drives `poses` in closed loop (at most `limit` samples) until every robot is within 5 cm
/// of its reference; the number of samples that took.
fn samples_to_reach(
    sc: &Scene,
    poses: &mut [Pose],
    refs: &[Point],
    settings: MilpSettings,
    facets: FacetStrategy,
    limit: usize,
) -> Option<usize> {
    let there = |p: &[Pose]| {
        p.iter()
            .zip(refs)
            .all(|(p, r)| p.point().distance(r) < 0.05)
    };
    let statuses = closed_loop(sc, poses, refs, settings, facets, limit, there);
    there(poses).then_some(statuses.len())
}

#[test]
fn fixed_facet_robots_pass_each_other_beside_an_obstacle() {
    // head on in the gap below an obstacle: with one facet per pair they must slide round
    // each other's polygon, and the way round leads them past its corners
    let sc = scene(vec![Circle::new(0.0, 0.22, 0.1)]);
    for facets in [FacetStrategy::Disjunctive, FacetStrategy::Fixed] {
        let mut poses = [
            Pose::new(-0.5, 0.0, 0.0),
            Pose::new(0.5, 0.02, std::f64::consts::PI),
        ];
        let refs = [Point::new(0.6, 0.0), Point::new(-0.6, 0.0)];
        let settings = MilpSettings {
            time_limit_s: 0.05,
            ..Default::default()
        };
        let k = samples_to_reach(&sc, &mut poses, &refs, settings, facets, 600);
        assert!(k.is_some(), "{facets:?}: not at the references: {poses:?}");
    }
}

#[test]
fn a_fixed_facet_cluster_by_an_obstacle_comes_apart() {
    // three robots pressed together under an obstacle, as a closed loop on the drop path once
    // left them for good: the middle one on the obstacle's polygon, the others below and
    // beside it, the middle one bound for the far side of the obstacle. With the obstacle's
    // true circle and the way round the pair polygons' corners they come apart.
    let sc = scene(vec![Circle::new(0.470, -0.263, 0.188)]);
    let mut poses = [
        Pose::new(0.570, -0.634, 6.64),
        Pose::new(0.429, -0.594, -0.61),
        Pose::new(0.543, -0.512, -6.26),
    ];
    let refs = [
        Point::new(0.863, -0.169),
        Point::new(0.75, -0.70),
        Point::new(0.590, 0.397),
    ];
    let settings = MilpSettings {
        time_limit_s: 0.05,
        ..Default::default()
    };
    let k = samples_to_reach(&sc, &mut poses, &refs, settings, FacetStrategy::Fixed, 900);
    assert!(k.is_some(), "still locked: {poses:?}");
}

#[test]
fn fixed_facet_obstacles_are_circles_by_default_and_one_facet_without() {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.12)]);
    // two robots beside the obstacle, close enough to be a pair, so both keep their lists
    let poses = [Pose::new(-0.19, -0.06, 0.9), Pose::new(-0.2, -0.25, 0.3)];
    let refs = [Point::new(0.3, 0.3), Point::new(0.4, -0.2)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let o = sc.obstacles[0];
    let normals = facet_normals(8);
    let dot = |h: &Vector2<f64>, p: &Point| h.x * (p.x_m - o.x_m) + h.y * (p.y_m - o.y_m);
    let base = EnumeratedSettings {
        candidates_per_robot: 4096,
        ..Default::default()
    };
    let fixed = FacetStrategy::Fixed;
    let round = build_enumerated(&problem, None, &enumerated(base.clone()), fixed).expect("model");
    let strict = enumerated(EnumeratedSettings {
        exact_circles: false,
        ..base
    });
    let strict = build_enumerated(&problem, None, &strict, fixed).expect("model");
    let radius = sc.robot.radius_m + o.radius_m + round.margin_m;
    for (i, pose) in poses.iter().enumerate() {
        let now = pose.point();
        let floor = radius.min(now.distance(&o.centre()));
        assert!(round.candidates[i].iter().all(|c| c
            .poses
            .iter()
            .all(|q| q.point().distance(&o.centre()) >= floor - 1e-12)));
        // without the circles: the one facet of (13b) at the pose (no last trajectory given)
        let k = (0..8)
            .max_by(|&a, &b| dot(&normals[a], &now).total_cmp(&dot(&normals[b], &now)))
            .expect("a facet");
        let floor = radius.min(dot(&normals[k], &now));
        assert!(strict.candidates[i].iter().all(|c| c
            .poses
            .iter()
            .all(|q| dot(&normals[k], &q.point()) >= floor - 1e-12)));
    }
    // the one facet is the stricter test here
    assert!(
        strict.removed > round.removed,
        "{} vs {}",
        strict.removed,
        round.removed
    );
}

#[test]
fn robots_with_a_footprint_keep_their_discs_apart_not_only_their_bodies() {
    // the Robotarium 2.1.0 robot: pairs keep discs of radius 0.0675 m centred 0.025 m
    // ahead apart; two robots head on, their discs 0.14 m apart, bodies 0.19 m apart, each
    // bound for a point just past the other's centre line: they press towards each other
    let robot = RobotParams::preset(smpc_formulations::RobotPreset::Robotarium21);
    let sc = Scene {
        robot,
        modes: ModeLibrary::preset(ModePreset::Extended, &robot),
        ..scene(vec![])
    };
    let mut poses = [
        Pose::new(-0.095, 0.0, 0.0),
        Pose::new(0.095, 0.0, std::f64::consts::PI),
    ];
    let refs = [Point::new(0.05, 0.0), Point::new(-0.05, 0.0)];
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let disc = |p: &Pose| robot.pair_centre(p);
    let start = disc(&poses[0]).distance(&disc(&poses[1]));
    let mut closest = start;
    for _ in 0..150 {
        let plan = mpc
            .plan(&Problem {
                agents: &[],
                scene: &sc,
                poses: &poses,
                references: &refs,
            })
            .expect("plan");
        for (i, p) in poses.iter_mut().enumerate() {
            *p = smpc_formulations::euler_step(p, &speeds[plan.mode(i)], sc.sample_time_s);
        }
        closest = closest.min(disc(&poses[0]).distance(&disc(&poses[1])));
    }
    // never closer than they started (the radius is floored at what they keep now)
    assert!(
        closest >= start - 1e-9,
        "discs {closest} m apart, started {start} m"
    );
    assert!(closest > 0.135, "{closest}");
}
