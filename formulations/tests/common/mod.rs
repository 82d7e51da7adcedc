//! What the formulation tests share.

use smpc_formulations::milp::enumerated::{self, SequenceModel};
use smpc_formulations::prelude::*;

/// MILP settings with the enumerated formulation and its own settings `e`.
#[allow(dead_code)]
pub fn enumerated(e: EnumeratedSettings) -> MilpSettings {
    MilpSettings {
        formulation: Formulation::Enumerated(e),
        ..Default::default()
    }
}

/// MILP settings with the linearised formulation and its default settings.
#[allow(dead_code)]
pub fn linearised() -> MilpSettings {
    MilpSettings {
        formulation: Formulation::Linearised(LinearisedSettings::default()),
        ..Default::default()
    }
}

/// The linearised model of `problem` around `nominal` for `settings` and `facets`.
#[allow(dead_code)]
pub fn build_linearised(
    problem: &Problem<'_>,
    nominal: &[Vec<usize>],
    settings: &MilpSettings,
    facets: FacetStrategy,
) -> Result<smpc_formulations::milp::linearised::LinearisedModel> {
    let prepared = Prepared::new(settings, facets, problem.scene)?;
    smpc_formulations::milp::linearised::build(problem, nominal, &prepared)
}

/// The enumerated model of `problem` for `settings` and `facets`.
#[allow(dead_code)]
pub fn build_enumerated(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    settings: &MilpSettings,
    facets: FacetStrategy,
) -> Result<SequenceModel> {
    let prepared = Prepared::new(settings, facets, problem.scene)?;
    enumerated::build(problem, previous, &prepared)
}

/// The Robotarium robot with the `extended` modes in the default arena, with `obstacles`.
pub fn scene(obstacles: Vec<Circle>) -> Scene {
    Scene::robotarium(RobotParams::default(), obstacles)
}

/// Asserts what every plan a controller returns must satisfy: its whole horizon, rolled
/// through (7) from `poses`, keeps the exact check's tolerance on the true circles and walls
/// along the segments between steps (or gets no closer where the fleet already is closer),
/// and a plan of one group labelled `fallback_stop` stops every robot.
pub fn assert_plan_is_safe(sc: &Scene, poses: &[Pose], plan: &Plan) {
    use smpc_formulations::check::{rollout_fleet, CHECK_TOLERANCE_M};
    use smpc_formulations::problem::{fleet_clearance, rollout_clearance};
    let now = fleet_clearance(sc, &poses.iter().map(Pose::point).collect::<Vec<_>>());
    let rollouts = rollout_fleet(sc, poses, &plan.sequences);
    let along = rollout_clearance(sc, poses, &rollouts);
    assert!(
        along.keeps(&now, CHECK_TOLERANCE_M),
        "{:?} plan {:?} reaches {along:?} from {now:?}",
        plan.report.status,
        plan.sequences
    );
    // (with several groups the status is the worst group's, and only that group stops)
    if plan.report.status == SolveStatus::FallbackStop && plan.report.groups <= 1 {
        assert!(
            plan.sequences
                .iter()
                .all(|s| s.iter().all(|&m| m == smpc_formulations::modes::STOP)),
            "fallback_stop with moving sequences {:?}",
            plan.sequences
        );
    }
}

/// Runs the MILP with `settings` and `facets` in closed loop on model (7) for at most `samples` samples,
/// asserting [`assert_plan_is_safe`] for every plan and the exact clearance along every
/// applied step, and stops early once `done(poses)`; returns the statuses of the calls made.
#[allow(dead_code)]
pub fn closed_loop(
    sc: &Scene,
    poses: &mut [Pose],
    refs: &[Point],
    settings: MilpSettings,
    facets: FacetStrategy,
    samples: usize,
    done: impl Fn(&[Pose]) -> bool,
) -> Vec<SolveStatus> {
    let mut mpc = MilpController::with_facets(settings, facets).expect("controller");
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    let mut statuses = Vec::new();
    for _ in 0..samples {
        if done(poses) {
            break;
        }
        let plan = mpc
            .plan(&Problem {
                scene: sc,
                poses,
                references: refs,
            })
            .expect("plan");
        assert_plan_is_safe(sc, poses, &plan);
        statuses.push(plan.report.status);
        let next: Vec<Pose> = poses
            .iter()
            .enumerate()
            .map(|(i, p)| {
                smpc_formulations::model::euler_step(p, &speeds[plan.mode(i)], sc.sample_time_s)
            })
            .collect();
        let c = smpc_formulations::problem::rollout_clearance(
            sc,
            poses,
            &next.iter().map(|p| vec![*p]).collect::<Vec<_>>(),
        );
        assert!(c.is_safe(), "collision: {c:?}");
        poses.copy_from_slice(&next);
    }
    statuses
}
