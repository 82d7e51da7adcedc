//! The safety path: every plan a controller returns passes the exact check, also where that
//! check binds; a fallback is what its status says.

mod common;
use common::{assert_plan_is_safe, closed_loop, linearised, scene};

use smpc_formulations::prelude::*;
use smpc_formulations::STOP;

/// Mode indices of the `extended` preset.
const SPIN_CCW: usize = 1;
const STRAIGHT: usize = 3;

/// Four robots whose straight ways cross beside an obstacle: two head-on along the x axis,
/// two across it, the obstacle just above the crossing.
fn crossing() -> (Scene, Vec<Pose>, Vec<Point>) {
    let sc = scene(vec![Circle::new(0.0, 0.2, 0.1)]);
    let poses = vec![
        Pose::new(-0.4, 0.0, 0.0),
        Pose::new(0.4, 0.02, std::f64::consts::PI),
        Pose::new(0.02, -0.4, std::f64::consts::FRAC_PI_2),
        Pose::new(-0.1, -0.35, 1.2),
    ];
    let refs = vec![
        Point::new(0.5, 0.0),
        Point::new(-0.5, 0.0),
        Point::new(0.2, 0.5),
        Point::new(0.15, 0.45),
    ];
    (sc, poses, refs)
}

/// Runs the crossing in closed loop with margin 0 (the check then binds on the segments
/// between steps); every plan is checked by [`closed_loop`].
fn crossing_statuses(
    settings: MilpSettings,
    facets: FacetStrategy,
    samples: usize,
) -> Vec<SolveStatus> {
    let (sc, mut poses, refs) = crossing();
    closed_loop(
        &sc,
        &mut poses,
        &refs,
        MilpSettings {
            margin_m: Some(0.0),
            ..settings
        },
        facets,
        samples,
        |_| false,
    )
}

fn is_fallback(s: &SolveStatus) -> bool {
    matches!(s, SolveStatus::FallbackPrevious | SolveStatus::FallbackStop)
}

#[test]
fn enumerated_pair_rows_keep_the_check_tolerance_between_samples() {
    // with margin 0 a pair radius of exactly two radii lets robot pairs dip closer than the
    // check's tolerance between samples, and the check rejected such plans (both facet
    // strategies fell back here); the pair rows now hold the clearance that keeps the
    // tolerance between samples too (`check::strict_pair_clearance_m`), so that none is
    for (facets, rejects) in [
        (FacetStrategy::Disjunctive, false),
        (FacetStrategy::Fixed, false),
    ] {
        let statuses = crossing_statuses(
            MilpSettings {
                time_limit_s: 0.5,
                ..Default::default()
            },
            facets,
            40,
        );
        assert_eq!(
            statuses.iter().any(is_fallback),
            rejects,
            "{facets:?}: {statuses:?}"
        );
    }
}

#[test]
fn linearised_plans_pass_the_exact_check_where_it_binds() {
    // every plan is checked by `closed_loop`; the first-order model (no product columns) is
    // wrong often enough here to be re-linearised, the exact-product model is not. The
    // solver alone (no assignment search, whose checked points would stand in for a
    // rejected plan) so that a rejection shows as a fallback; the exact terminal heading,
    // as when this crossing was set up
    for exact_products in [false, true] {
        let statuses = crossing_statuses(
            MilpSettings {
                horizon: 8,
                proximity_radius_m: 0.7,
                time_limit_s: 0.5,
                formulation: Formulation::Linearised(LinearisedSettings {
                    exact_products,
                    max_assignments: 0,
                    heading_deadband_steps: 0.0,
                    ..Default::default()
                }),
                ..Default::default()
            },
            FacetStrategy::Disjunctive,
            60,
        );
        if !exact_products {
            assert!(
                statuses.contains(&SolveStatus::Relinearised),
                "never re-linearised: {statuses:?}"
            );
        }
        assert!(
            statuses.iter().any(is_fallback),
            "exact products {exact_products}: the exact check never rejected a plan: {statuses:?}"
        );
    }
}

/// A robot 2 cm in front of an obstacle, facing it.
fn facing_an_obstacle() -> (Scene, Vec<Pose>, Vec<Point>) {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.1)]);
    (
        sc,
        vec![Pose::new(-0.175, 0.0, 0.0)],
        vec![Point::new(0.4, 0.0)],
    )
}

/// Both formulations, the enumerated one without its bound shortcut.
fn both_formulations() -> [Formulation; 2] {
    [
        Formulation::Enumerated(EnumeratedSettings {
            bound_shortcut: false,
            ..Default::default()
        }),
        Formulation::Linearised(LinearisedSettings::default()),
    ]
}

/// Settings under which every call is late: the budget is spent before any solve starts.
fn late(formulation: Formulation) -> MilpSettings {
    MilpSettings {
        formulation,
        time_limit_s: 1e-9,
        ..Default::default()
    }
}

#[test]
fn a_late_solve_never_falls_back_to_an_unsafe_previous_plan() {
    let (sc, poses, refs) = facing_an_obstacle();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    for formulation in both_formulations() {
        let name = formulation.name();
        let mut mpc = MilpController::new(late(formulation)).expect("controller");
        // the previous plan drives straight on: into the obstacle within the horizon
        mpc.set_warm_state(Some(vec![vec![STRAIGHT; 5]]));
        let plan = mpc.plan(&problem).expect("plan");
        assert_eq!(plan.report.status, SolveStatus::FallbackStop, "{name}");
        assert_eq!(plan.sequences, vec![vec![STOP; 5]], "{name}");
        assert_plan_is_safe(&sc, &poses, &plan);
    }
}

#[test]
fn a_late_solve_keeps_a_safe_previous_plan_shifted() {
    let (sc, poses, refs) = facing_an_obstacle();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    for formulation in both_formulations() {
        let name = formulation.name();
        let mut mpc = MilpController::new(late(formulation)).expect("controller");
        // spinning on the spot is safe; the plan comes back shifted by one sample
        let previous = vec![STOP, SPIN_CCW, SPIN_CCW, SPIN_CCW, STOP];
        mpc.set_warm_state(Some(vec![previous]));
        let plan = mpc.plan(&problem).expect("plan");
        assert_eq!(plan.report.status, SolveStatus::FallbackPrevious, "{name}");
        assert_eq!(
            plan.sequences,
            vec![vec![SPIN_CCW, SPIN_CCW, SPIN_CCW, STOP, STOP]],
            "{name}"
        );
        assert_plan_is_safe(&sc, &poses, &plan);
    }
}

#[test]
fn a_plan_past_its_deadline_is_the_fallback_whatever_the_budget() {
    let (sc, poses, refs) = crossing();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let now = std::time::Instant::now();
    let past = Deadline::at(now);
    for formulation in [Formulation::default(), linearised().formulation] {
        let name = formulation.name();
        let mut mpc = MilpController::new(MilpSettings {
            formulation,
            time_limit_s: 10.0,
            ..Default::default()
        })
        .expect("controller");
        let plan = mpc.plan_until(&problem, &past).expect("plan");
        assert_eq!(plan.report.status, SolveStatus::FallbackStop, "{name}");
        let why = plan.report.solver_status.clone().unwrap_or_default();
        assert!(why.ends_with("budget_spent"), "{name}: {why}");
        assert_plan_is_safe(&sc, &poses, &plan);
        // the same call with time to spare plans
        let plan = mpc
            .plan_until(
                &problem,
                &Deadline::at(now + std::time::Duration::from_secs(10)),
            )
            .expect("plan");
        assert!(
            plan.report.status.is_solved(),
            "{name}: {:?}",
            plan.report.status
        );
    }
    // a budget no loaded machine runs out of: the second call must search to the end
    let mut dvz = DvzController::new(DvzSettings {
        time_limit_s: 10.0,
        ..Default::default()
    })
    .expect("dvz");
    let plan = dvz.plan_until(&problem, &past).expect("plan");
    assert_eq!(plan.report.status, SolveStatus::FallbackStop);
    assert!(plan.sequences.iter().all(|s| s.iter().all(|&m| m == STOP)));
    let plan = dvz.plan(&problem).expect("plan");
    assert_eq!(plan.report.status, SolveStatus::Searched);
}

#[test]
fn a_cancelled_call_gives_up_before_its_time() {
    let (sc, poses, refs) = crossing();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let later = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let cancelled = Deadline::cancellable(later, flag);
    let mut mpc = MilpController::new(MilpSettings {
        time_limit_s: 10.0,
        ..Default::default()
    })
    .expect("controller");
    let plan = mpc.plan_until(&problem, &cancelled).expect("plan");
    assert_eq!(plan.report.status, SolveStatus::FallbackStop);
    assert_eq!(
        plan.report.solver_status.as_deref(),
        Some("build_budget_spent")
    );
    assert!(!Deadline::at(later).passed());
}

#[test]
fn a_build_past_its_deadline_gives_up() {
    let (sc, poses, refs) = crossing();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    use smpc_formulations::milp::{enumerated, linearised as lin};
    let disjunctive = FacetStrategy::Disjunctive;
    let prepared = Prepared::new(
        &MilpSettings::default().checked().expect("valid"),
        disjunctive,
        &sc,
    )
    .expect("valid");
    let past = Deadline::at(std::time::Instant::now());
    let past = Some(&past);
    let built = enumerated::build_until(&problem, None, &prepared, past).expect("valid");
    assert!(built.is_none());
    let unbounded = enumerated::build_until(&problem, None, &prepared, None).expect("valid");
    assert!(unbounded.is_some());
    let prepared =
        Prepared::new(&linearised().checked().expect("valid"), disjunctive, &sc).expect("valid");
    let nominal = vec![vec![STOP; 5]; 4];
    let built = lin::build_until(&problem, &nominal, &prepared, past).expect("valid");
    assert!(built.is_none());
    let unbounded = lin::build_until(&problem, &nominal, &prepared, None).expect("valid");
    assert!(unbounded.is_some());
}

#[test]
fn the_exact_check_keeps_the_footprint_discs_apart() {
    use smpc_formulations::RobotPreset;
    use smpc_formulations::{passes_exact_check, standing_clearance};
    // head on, bodies 0.19 m apart, discs 0.14 m: three straight steps each leave the bodies
    // clear (0.15 m) and the discs 0.10 m apart, past the 0.135 m the Robotarium 2.1.0 counts
    let poses = [
        Pose::new(-0.095, 0.0, 0.0),
        Pose::new(0.095, 0.0, std::f64::consts::PI),
    ];
    let refs = [Point::new(0.5, 0.0), Point::new(-0.5, 0.0)];
    let plan = vec![vec![STRAIGHT, STRAIGHT, STRAIGHT, STOP, STOP]; 2];
    for (preset, passes) in [
        (RobotPreset::Snapshot, true),
        (RobotPreset::Robotarium21, false),
    ] {
        let robot = RobotParams::preset(preset);
        let sc = Scene {
            robot,
            modes: ModeLibrary::preset(ModePreset::Extended, &robot),
            ..scene(vec![])
        };
        let problem = Problem {
            agents: &[],
            scene: &sc,
            poses: &poses,
            references: &refs,
        };
        let now = standing_clearance(&problem);
        assert_eq!(
            passes_exact_check(&problem, &plan, &now),
            passes,
            "{preset:?}"
        );
    }
}
