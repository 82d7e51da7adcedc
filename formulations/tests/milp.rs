//! The MILP formulation through the crate's public API.

mod common;
use common::{build_linearised, closed_loop, linearised, scene};

use proptest::prelude::*;
use smpc_formulations::fleet_clearance;
use smpc_formulations::milp::linearised::Agent;
use smpc_formulations::prelude::*;
use smpc_formulations::rollout_fleet;

#[test]
fn linearised_prediction_equals_exact_at_the_nominal_modes() {
    let sc = scene(vec![]);
    let poses = [Pose::new(0.1, -0.2, 0.4), Pose::new(-0.6, 0.3, -2.0)];
    let refs = [Point::new(0.8, 0.5), Point::new(-1.0, -0.5)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let nominal = vec![vec![3, 4, 1, 5, 3], vec![2, 2, 3, 4, 0]];
    let unblocked = MilpSettings {
        move_blocks: vec![1; 5],
        ..linearised()
    };
    let disjunctive = FacetStrategy::Disjunctive;
    let model = build_linearised(&problem, &nominal, &unblocked, disjunctive).expect("model");
    let x = model.assignment(&nominal);
    let exact = rollout_fleet(&sc, &poses, &nominal);
    for (i, robot) in exact.iter().enumerate() {
        for (t, pose) in robot.iter().enumerate() {
            let [px, py] = &model.positions[i][t];
            assert!((px.eval(&x) - pose.x_m).abs() < 1e-12, "robot {i} step {t}");
            assert!((py.eval(&x) - pose.y_m).abs() < 1e-12, "robot {i} step {t}");
        }
    }
    // and close, but not equal, for other modes: the speed-heading product is exact, so
    // what is left is the trigonometric remainder, T v_max M_t^2 / 2 per step, with
    // M_t = t T (omega_max - omega_min) the bound on the heading's deviation
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let w = |f: fn(f64, f64) -> f64, init: f64| speeds.iter().map(|u| u.omega_radps).fold(init, f);
    let (w_spread, v_max) = (w(f64::max, f64::MIN) - w(f64::min, f64::MAX), 0.2);
    let dt = sc.sample_time_s;
    let remainder = |t: usize| -> f64 {
        (0..=t)
            .map(|tau| dt * v_max * (tau as f64 * dt * w_spread).powi(2) / 2.0)
            .sum()
    };
    for other in [
        vec![vec![3, 3, 3, 3, 3], vec![1, 1, 1, 1, 1]],
        vec![vec![1, 1, 3, 3, 3], vec![2, 2, 4, 4, 4]],
        vec![vec![2, 4, 5, 3, 1], vec![1, 3, 2, 5, 4]],
    ] {
        let x = model.assignment(&other);
        let exact = rollout_fleet(&sc, &poses, &other);
        for (i, robot) in exact.iter().enumerate() {
            for (t, pose) in robot.iter().enumerate() {
                let [px, py] = &model.positions[i][t];
                let err = (px.eval(&x) - pose.x_m).hypot(py.eval(&x) - pose.y_m);
                assert!(
                    err <= remainder(t) * std::f64::consts::SQRT_2 + 1e-12,
                    "{other:?}: robot {i} step {t}: error {err} > {}",
                    remainder(t)
                );
            }
        }
    }
    // with move blocking (the default [1, 1, N - 2]) the same holds for block-wise sequences
    let blocked = vec![vec![3, 4, 1, 1, 1], vec![2, 0, 5, 5, 5]];
    let model = build_linearised(&problem, &blocked, &linearised(), disjunctive).expect("model");
    assert_eq!(model.mode_binaries(), 2 * 3 * 6);
    let x = model.assignment(&blocked);
    assert_eq!(model.sequences(&x), blocked);
    let exact = rollout_fleet(&sc, &poses, &blocked);
    for (i, robot) in exact.iter().enumerate() {
        for (t, pose) in robot.iter().enumerate() {
            assert!((model.positions[i][t][0].eval(&x) - pose.x_m).abs() < 1e-12);
            assert!((model.positions[i][t][1].eval(&x) - pose.y_m).abs() < 1e-12);
        }
    }
}

#[test]
fn the_chosen_plan_satisfies_every_kept_row() {
    let sc = scene(vec![
        Circle::new(0.0, 0.0, 0.15),
        Circle::new(0.5, 0.3, 0.1),
    ]);
    let poses = [
        Pose::new(-0.23, 0.0, 0.0),
        Pose::new(0.3, 0.1, 1.0),
        Pose::new(0.36, 0.15, 3.0),
    ];
    let refs = [
        Point::new(0.6, 0.0),
        Point::new(0.5, 0.6),
        Point::new(-0.5, 0.5),
    ];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    for facets in [FacetStrategy::Disjunctive, FacetStrategy::Fixed] {
        let settings = MilpSettings {
            time_limit_s: 1.0,
            ..linearised()
        };
        let nominal = vec![vec![0; 5]; 3];
        let model = build_linearised(&problem, &nominal, &settings, facets).expect("model");
        assert!(model
            .lp
            .rows
            .iter()
            .any(|r| r.kind == smpc_formulations::RowKind::Obstacle));
        let out = smpc_formulations::solve_highs(
            &model.lp,
            &smpc_formulations::SolverOptions {
                threads: 1,
                time_limit_s: 1.0,
                mip_rel_gap: 1e-6,
                presolve: false,
                lean: false,
                log: false,
            },
            Some(&model.start),
        )
        .expect("solve");
        let x = out.values.expect("a solution");
        assert!(
            model.lp.max_violation(&x) < 1e-6,
            "{facets:?}: violation {}",
            model.lp.max_violation(&x)
        );
        if facets == FacetStrategy::Fixed {
            assert_eq!(
                model.lp.integers(),
                model.mode_binaries(),
                "fixed-facet has only mode binaries"
            );
        }
    }
}

#[test]
fn all_stop_start_is_feasible_for_the_model() {
    // Remark 3.1: the all-stop plan satisfies every row (up to the cost epigraph's value).
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.15)]);
    let poses = [Pose::new(-0.212, 0.0, 0.0), Pose::new(-0.212, 0.115, 0.0)];
    let refs = [Point::new(0.6, 0.0), Point::new(0.6, 0.1)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let nominal = vec![vec![3; 5]; 2];
    let model = build_linearised(
        &problem,
        &nominal,
        &linearised(),
        FacetStrategy::Disjunctive,
    )
    .expect("model");
    let mut x = model.start.clone();
    let stop = model.assignment(&vec![vec![0; 5]; 2]);
    let modes = 2 * 5 * model.modes;
    x[..modes].copy_from_slice(&stop[..modes]);
    for r in model.lp.rows.iter().filter(|r| {
        !matches!(
            r.kind,
            smpc_formulations::RowKind::CostEpigraph | smpc_formulations::RowKind::Disjunction
        ) && !r.terms.iter().any(|&(c, _)| c >= modes)
    }) {
        assert!(r.violation(&x) < 1e-9, "{r:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn a_pruned_facet_holds_for_every_reachable_position(
        x in -0.6f64..0.6, y in -0.5f64..0.5, th in -3.2f64..3.2,
        nominal in proptest::collection::vec(0usize..6, 5),
        seqs in proptest::collection::vec(proptest::collection::vec(0usize..6, 5), 8),
    ) {
        let obstacle = Circle::new(0.0, 0.0, 0.12);
        prop_assume!(Point::new(x, y).distance(&obstacle.centre()) > 0.12 + 0.055);
        let sc = scene(vec![obstacle]);
        let poses = [Pose::new(x, y, th)];
        let refs = [Point::new(0.9, 0.0)];
        let problem = Problem { agents: &[], scene: &sc, poses: &poses, references: &refs };
        let model = build_linearised(&problem, &[nominal], &linearised(), FacetStrategy::Disjunctive).expect("model");
        for seq in &seqs {
            let roll = sc.modes.rollout(&poses[0], seq, sc.robot.inter_wheel_m, sc.sample_time_s);
            for f in &model.pruned {
                prop_assert_eq!(f.agent, Agent::Obstacle(0));
                let p = roll[f.step - 1];
                let h = f.normal;
                let rho = h[0] * (p.x_m - obstacle.x_m) + h[1] * (p.y_m - obstacle.y_m);
                prop_assert!(rho >= f.radius_m - 1e-12, "facet {} step {}: {} < {}", f.facet, f.step, rho, f.radius_m);
            }
        }
    }
}

#[test]
fn two_robots_head_on_pass_or_wait_without_collision() {
    let sc = scene(vec![]);
    for facets in [FacetStrategy::Disjunctive, FacetStrategy::Fixed] {
        let mut poses = [
            Pose::new(-0.4, 0.0, 0.0),
            Pose::new(0.4, 0.0, std::f64::consts::PI),
        ];
        let refs = [Point::new(0.6, 0.0), Point::new(-0.6, 0.0)];
        let settings = MilpSettings {
            time_limit_s: 0.05,
            ..Default::default()
        };
        let statuses = closed_loop(&sc, &mut poses, &refs, settings, facets, 250, |_| false);
        assert!(
            statuses.iter().filter(|s| s.is_solved()).count() > 200,
            "{facets:?}: {statuses:?}"
        );
        // they made progress towards their goals
        assert!(
            poses[0].x_m > -0.3 && poses[1].x_m < 0.3,
            "{facets:?}: {poses:?}"
        );
    }
}

#[test]
fn a_start_in_collision_is_a_status_and_the_robot_backs_off() {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.1)]);
    // robot 0 overlaps the obstacle, facing it; robot 1 is fine and near it (its proximity
    // group); robot 2 is fine and far away (a group of its own)
    let mut poses = [
        Pose::new(0.14, 0.0, std::f64::consts::PI),
        Pose::new(0.14, 0.35, 0.0),
        Pose::new(-0.8, 0.7, 0.0),
    ];
    let refs = [
        Point::new(-0.5, 0.0),
        Point::new(0.5, 0.35),
        Point::new(-0.4, 0.7),
    ];
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let start = fleet_clearance(&sc, &[poses[0].point()]).obstacle_m;
    assert!(start < 0.0);
    let mut escaped_after = None;
    for k in 0..150 {
        let plan = mpc
            .plan(&Problem {
                agents: &[],
                scene: &sc,
                poses: &poses,
                references: &refs,
            })
            .expect("no error");
        let before = fleet_clearance(&sc, &[poses[0].point()]).obstacle_m;
        if before < 0.0 {
            assert_eq!(plan.report.status, SolveStatus::InfeasibleStart);
            assert_eq!(
                plan.sequences[1],
                vec![0; 5],
                "the robot not in contact, in its group, stops"
            );
            assert_ne!(
                plan.sequences[2][0], 0,
                "the robot of another group goes on towards its reference"
            );
        }
        for (p, i) in poses.iter_mut().zip(0..) {
            *p = smpc_formulations::euler_step(p, &speeds[plan.mode(i)], sc.sample_time_s);
        }
        let after = fleet_clearance(&sc, &[poses[0].point()]).obstacle_m;
        if before < 0.0 {
            assert!(
                after >= before - 1e-12,
                "sample {k}: clearance fell {before} -> {after}"
            );
        } else if escaped_after.is_none() {
            escaped_after = Some(k);
        }
    }
    let k = escaped_after.expect("the robot got out of contact");
    assert!(k < 100, "took {k} samples");
}

#[test]
fn bad_settings_and_input_name_the_field() {
    let sc = scene(vec![]);
    let poses = [Pose::new(0.0, 0.0, 0.0)];
    let refs = [Point::new(0.5, 0.0)];
    let cases: Vec<(MilpSettings, &str)> = vec![
        (
            MilpSettings {
                horizon: 0,
                ..Default::default()
            },
            "settings.horizon",
        ),
        (
            MilpSettings {
                horizon: 1000,
                ..Default::default()
            },
            "settings.horizon",
        ),
        (
            MilpSettings {
                n_pol: 2,
                ..Default::default()
            },
            "settings.n_pol",
        ),
        (
            MilpSettings {
                time_limit_s: f64::NAN,
                ..Default::default()
            },
            "settings.time_limit_s",
        ),
        (
            MilpSettings {
                proximity_radius_m: 0.1,
                ..Default::default()
            },
            "settings.proximity_radius_m",
        ),
        (
            MilpSettings {
                agent_price_growth_mps: -0.01,
                ..Default::default()
            },
            "settings.agent_price_growth_mps",
        ),
    ];
    for (s, field) in cases {
        let err = match MilpController::new(s.clone()) {
            Err(e) => e,
            Ok(mut c) => c
                .plan(&Problem {
                    agents: &[],
                    scene: &sc,
                    poses: &poses,
                    references: &refs,
                })
                .expect_err(field),
        };
        assert!(
            matches!(&err, Error::InvalidField { field: f, .. } if f == field),
            "{field}: {err}"
        );
    }
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    let nan = [Pose::new(f64::NAN, 0.0, 0.0)];
    let err = mpc
        .plan(&Problem {
            agents: &[],
            scene: &sc,
            poses: &nan,
            references: &refs,
        })
        .expect_err("nan");
    assert!(err.to_string().contains("robots[0].x_m"), "{err}");
    let mut bad = sc.clone();
    bad.robot.radius_m = -0.1;
    let err = bad.validate().expect_err("negative radius");
    assert!(err.to_string().contains("robot.radius_m"), "{err}");
    let err = mpc
        .plan(&Problem {
            agents: &[],
            scene: &sc,
            poses: &poses,
            references: &[],
        })
        .expect_err("count");
    assert!(err.to_string().contains("references"), "{err}");
}

#[test]
fn a_controller_prepares_again_when_the_scene_changes() {
    // what the controller prepared (sequences, steps) belongs to one scene: a scene with
    // fewer modes must not be planned with the old scene's sequences
    let extended = scene(vec![]);
    let mut paper = extended.clone();
    paper.modes = ModeLibrary::preset(ModePreset::Paper, &paper.robot);
    let poses = [Pose::new(0.0, 0.0, 0.0)];
    let refs = [Point::new(0.5, 0.3)];
    let mut mpc = MilpController::new(MilpSettings::default()).expect("controller");
    for (sc, modes) in [(&extended, 6), (&paper, paper.modes.len()), (&extended, 6)] {
        let plan = mpc
            .plan(&Problem {
                agents: &[],
                scene: sc,
                poses: &poses,
                references: &refs,
            })
            .expect("plan");
        assert!(plan.report.status.is_solved(), "{:?}", plan.report.status);
        assert!(
            plan.sequences.iter().flatten().all(|&m| m < modes),
            "{modes} modes, plan {:?}",
            plan.sequences
        );
        mpc.reset();
    }
    // and one prepared for the other formulation is refused by the builder
    let prepared = Prepared::new(
        &linearised().checked().expect("valid"),
        FacetStrategy::Disjunctive,
        &extended,
    )
    .expect("prepared");
    let problem = Problem {
        agents: &[],
        scene: &extended,
        poses: &poses,
        references: &refs,
    };
    let err = smpc_formulations::milp::enumerated::build(&problem, None, &prepared).unwrap_err();
    assert!(err.to_string().contains("settings.formulation"), "{err}");
}

#[test]
fn the_linearised_model_keeps_a_footprint_robot_in_the_circle_round_body_and_disc() {
    let mut sc = scene(vec![]);
    sc.robot.pair_footprint = Some(smpc_formulations::Footprint {
        offset_m: 0.025,
        radius_m: 0.0675,
    });
    assert!((sc.robot.enclosing_radius_m() - 0.0925).abs() < 1e-12);
    let poses = [Pose::new(-0.2, 0.0, 0.0), Pose::new(0.2, 0.0, 0.0)];
    let refs = [Point::new(-0.2, 0.5), Point::new(0.2, 0.5)];
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let settings = linearised();
    let margin = settings.margin_for(
        sc.sample_time_s,
        sc.modes.max_speed_mps(sc.robot.inter_wheel_m),
    );
    let model = build_linearised(
        &problem,
        &[vec![0; 5], vec![0; 5]],
        &settings,
        FacetStrategy::Disjunctive,
    )
    .expect("model");
    let pair: Vec<f64> = model
        .pruned
        .iter()
        .filter(|f| matches!(f.agent, Agent::Robot(_)))
        .map(|f| f.radius_m)
        .collect();
    assert!(!pair.is_empty());
    for r in pair {
        assert!((r - (2.0 * 0.0925 + margin)).abs() < 1e-9, "{r}");
    }
}

/// Runs the linearised formulation for `samples` and returns how far each robot ends from
/// its reference.
fn linearised_run(sc: &Scene, poses: &mut [Pose], refs: &[Point], samples: usize) -> Vec<f64> {
    let settings = MilpSettings {
        time_limit_s: 0.05,
        ..linearised()
    };
    closed_loop(
        sc,
        poses,
        refs,
        settings,
        FacetStrategy::Disjunctive,
        samples,
        |_| false,
    );
    poses
        .iter()
        .zip(refs)
        .map(|(p, r)| p.point().distance(r))
        .collect()
}

#[test]
fn a_linearised_robot_goes_round_a_robot_standing_in_its_way() {
    // robot 1 stands on the straight line to robot 0's reference (its own reference where
    // it is); the cost-to-go's way round it, not the straight distance, moves robot 0 on
    let sc = scene(vec![]);
    let mut poses = [Pose::new(-0.5, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0)];
    let refs = [Point::new(0.5, 0.0), Point::new(0.0, 0.0)];
    let left = linearised_run(&sc, &mut poses, &refs, 450);
    assert!(left[0] < 0.1, "robot 0 {left:?} {poses:?}");
}

#[test]
fn a_linearised_robot_at_an_obstacles_margin_turns_once_and_drives_on() {
    // seed 1's cardioid, 24.7 s: 0.0004 m outside the obstacle's keep-out, the reference
    // 0.52 m away past it; a straight drive needs three or four turning steps first, which
    // blocks [1, 1, 3] reach only by plans that turn back first ("spin_cw, then four
    // spin_ccw"), and with an exact terminal heading the robot rocked between two headings
    let sc = scene(vec![Circle::new(0.708352, -0.594094, 0.087285)]);
    let mut poses = [Pose::new(0.559258, -0.588981, 7.608905)];
    let refs = [Point::new(0.637572, -0.074157)];
    let before = poses[0].point().distance(&refs[0]);
    let left = linearised_run(&sc, &mut poses, &refs, 60);
    assert!(left[0] < before - 0.1, "{before} -> {left:?} {poses:?}");
}
