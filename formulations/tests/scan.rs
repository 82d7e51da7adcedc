//! The enumerated formulation's scan returns points of the model, and where it says it
//! ran to its end, HiGHS (at gap 0) finds the same objective.

mod common;

use common::{
    bound_for_the_next, build_enumerated, case, converging_knot, enumerated, exact, scene, Lcg,
};
use smpc_formulations::milp::enumerated::{scan, SequenceModel};
use smpc_formulations::prelude::*;
use smpc_formulations::Deadline;
use smpc_formulations::{solve_highs, LpStatus};
use std::time::{Duration, Instant};

fn far_deadline() -> Deadline {
    Deadline::at(Instant::now() + Duration::from_secs(60))
}

/// The model of a knot of 2-4 robots by an obstacle, written with `pair_rows`, or `None`
/// when the start is in contact (escaped, not solved) or every robot's cheapest is jointly
/// feasible (nothing to scan).
fn knot(rng: &mut Lcg, robots: usize, pair_rows: PairRows) -> Option<SequenceModel> {
    let sc = scene(vec![Circle::new(
        rng.range(-0.5, 0.5),
        rng.range(-0.5, 0.5),
        0.12,
    )]);
    let (mut poses, _, _) = case(rng, robots);
    let refs = bound_for_the_next(rng, &mut poses);
    let now: Vec<Point> = poses.iter().map(Pose::point).collect();
    if !smpc_formulations::fleet_clearance(&sc, &now).is_safe() {
        return None;
    }
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let settings = enumerated(EnumeratedSettings {
        pair_rows,
        exact_circles: pair_rows == PairRows::Conflicts,
        ..Default::default()
    });
    let model =
        build_enumerated(&problem, None, &settings, FacetStrategy::Disjunctive).expect("model");
    (!model.bound_attained).then_some(model)
}

#[test]
fn the_scan_finds_points_of_the_model_and_the_solvers_optimum() {
    let mut rng = Lcg(11);
    let (mut checked, mut improved) = (0, 0);
    for k in 0..400 {
        let pair_rows = if k % 4 == 3 {
            PairRows::Facets
        } else {
            PairRows::Conflicts
        };
        let Some(model) = knot(&mut rng, 2 + k % 3, pair_rows) else {
            continue;
        };
        let found = scan(&model, usize::MAX, &far_deadline());
        assert!(found.proven, "case {k}: the scan did not end");
        let x = model.assignment(&found.chosen);
        let violation = model.lp.max_violation(&x);
        assert!(violation <= 1e-9, "case {k}: violation {violation}");
        let objective = found.objective.expect("a feasible point");
        assert!(
            (model.lp.objective(&x) - objective).abs() < 1e-9,
            "case {k}"
        );
        let highs = solve_highs(&model.lp, &exact(), Some(&model.start)).expect("solve");
        assert_eq!(highs.status, LpStatus::Optimal, "case {k}");
        let best = highs.objective.expect("objective");
        assert!(
            (objective - best).abs() <= 1e-6 * (1.0 + best.abs()),
            "case {k} {pair_rows:?}: scan {objective}, HiGHS {best}"
        );
        checked += 1;
        improved += usize::from(objective < model.lp.objective(&model.start) - 1e-9);
    }
    // the cases are knots: most need the scan, and it often beats the model's start
    assert!(checked >= 60 && improved >= 30, "{checked} {improved}");
}

#[test]
fn a_scan_cut_off_by_its_node_limit_says_so_and_keeps_a_feasible_point() {
    let mut rng = Lcg(5);
    let mut cut = 0;
    for k in 0..40 {
        let Some(model) = knot(&mut rng, 4, PairRows::Conflicts) else {
            continue;
        };
        let found = scan(&model, 3, &far_deadline());
        let whole = scan(&model, usize::MAX, &far_deadline());
        if whole.nodes > 3 {
            cut += 1;
            assert!(!found.proven, "case {k}: 3 of {} nodes proved", whole.nodes);
        }
        let x = model.assignment(&found.chosen);
        assert!(model.lp.max_violation(&x) <= 1e-9, "case {k}");
        // a limit of exactly the nodes the whole scan tries lets it end
        let exact = usize::try_from(whole.nodes).expect("nodes");
        assert!(scan(&model, exact, &far_deadline()).proven, "case {k}");
        // a deadline already passed ends it as surely, at the next look at the clock
        let late = scan(&model, usize::MAX, &Deadline::at(Instant::now()));
        assert!(late.nodes <= 256, "case {k}: {} nodes", late.nodes);
        assert_eq!(late.proven, whole.nodes < 256, "case {k}");
    }
    assert!(cut >= 10, "{cut}");
}

#[test]
fn the_controller_settles_a_knot_by_the_scan_with_the_solvers_objective() {
    let (sc, poses, refs) = converging_knot();
    let problem = Problem {
        agents: &[],
        scene: &sc,
        poses: &poses,
        references: &refs,
    };
    let plan_with = |scan_nodes: usize| {
        let settings = MilpSettings {
            mip_rel_gap: 0.0,
            ..enumerated(EnumeratedSettings {
                scan_nodes,
                ..Default::default()
            })
        };
        let mut mpc = MilpController::new(settings).expect("controller");
        mpc.plan(&problem).expect("plan")
    };
    let scanned = plan_with(100_000);
    let solved = plan_with(0);
    assert_eq!(scanned.report.status, SolveStatus::Optimal);
    assert_eq!(
        scanned.report.solver_status.as_deref(),
        Some("scan_optimal")
    );
    assert_eq!(scanned.report.solves, 0);
    assert!(solved.report.solves >= 1);
    let (a, b) = (scanned.report.objective, solved.report.objective);
    let (a, b) = (a.expect("objective"), b.expect("objective"));
    assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "{a} vs {b}");
}

#[test]
fn a_start_that_breaks_a_pair_is_not_taken_for_the_best_point() {
    // every robot's cheapest candidate: below the optimum, and clashing in these knots
    let mut rng = Lcg(23);
    let mut tried = 0;
    for k in 0..120 {
        let Some(mut model) = knot(&mut rng, 3, PairRows::Conflicts) else {
            continue;
        };
        let cheapest: Vec<usize> = model
            .candidates
            .iter()
            .map(|cs| {
                (0..cs.len())
                    .min_by(|&a, &b| cs[a].cost().total_cmp(&cs[b].cost()))
                    .expect("a candidate")
            })
            .collect();
        model.start = model.assignment(&cheapest);
        let found = scan(&model, usize::MAX, &far_deadline());
        let x = model.assignment(&found.chosen);
        assert!(
            model.lp.max_violation(&x) <= 1e-9,
            "case {k}: the clashing start kept"
        );
        tried += 1;
    }
    assert!(tried >= 10, "{tried}");
}
