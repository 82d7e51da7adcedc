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
    let prepared = Prepared::new(&settings.clone().checked()?, facets, problem.scene)?;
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
    let prepared = Prepared::new(&settings.clone().checked()?, facets, problem.scene)?;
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
    use smpc_formulations::{fleet_clearance, rollout_clearance};
    use smpc_formulations::{rollout_fleet, CHECK_TOLERANCE_M};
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
                .all(|s| s.iter().all(|&m| m == smpc_formulations::STOP)),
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
                agents: &[],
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
            .map(|(i, p)| smpc_formulations::euler_step(p, &speeds[plan.mode(i)], sc.sample_time_s))
            .collect();
        let c = smpc_formulations::rollout_clearance(
            sc,
            poses,
            &next.iter().map(|p| vec![*p]).collect::<Vec<_>>(),
        );
        assert!(c.is_safe(), "collision: {c:?}");
        poses.copy_from_slice(&next);
    }
    statuses
}

/// A small deterministic generator (no dependency, same cases every run).
#[allow(dead_code)]
pub struct Lcg(pub u64);

#[allow(dead_code)]
impl Lcg {
    /// The next draw in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// The next draw in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One robot, or a few 0.125-0.2 m from the first, next to an obstacle, each facing its
/// reference (beyond the next robot, so that their own optima often clash), with a nominal
/// of random modes.
#[allow(dead_code)]
pub fn case(rng: &mut Lcg, robots: usize) -> (Vec<Pose>, Vec<Point>, Vec<Vec<usize>>) {
    let (x0, y0) = (rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
    let at: Vec<Point> = (0..robots)
        .map(|i| {
            let (d, a) = (rng.range(0.125, 0.2), rng.range(-3.1, 3.1));
            let (dx, dy) = if i == 0 {
                (0.0, 0.0)
            } else {
                (d * a.cos(), d * a.sin())
            };
            Point::new(x0 + dx, y0 + dy)
        })
        .collect();
    let refs: Vec<Point> = (0..robots)
        .map(|i| {
            let (p, q) = (at[i], at[(i + 1) % robots]);
            let (jx, jy) = (rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
            if robots == 1 {
                Point::new(p.x_m + rng.range(-0.6, 0.6), p.y_m + rng.range(-0.6, 0.6))
            } else {
                Point::new(2.0 * q.x_m - p.x_m + jx, 2.0 * q.y_m - p.y_m + jy)
            }
        })
        .collect();
    let poses = at
        .iter()
        .zip(&refs)
        .map(|(p, r)| {
            let heading = (r.y_m - p.y_m).atan2(r.x_m - p.x_m) + rng.range(-0.3, 0.3);
            Pose::new(p.x_m, p.y_m, heading)
        })
        .collect();
    let nominal = (0..robots)
        .map(|_| (0..5).map(|_| (rng.next() * 6.0) as usize % 6).collect())
        .collect();
    (poses, refs, nominal)
}

/// HiGHS solving to optimality: one thread, gap 0, no presolve, 10 s.
#[allow(dead_code)]
pub fn exact() -> smpc_formulations::SolverOptions {
    smpc_formulations::SolverOptions {
        threads: 1,
        time_limit_s: 10.0,
        mip_rel_gap: 0.0,
        presolve: false,
        lean: false,
        log: false,
    }
}

/// Three robots converging on each other by an obstacle, each heading for where another
/// stands: their cheapest plans clash.
#[allow(dead_code)]
pub fn converging_knot() -> (Scene, [Pose; 3], [Point; 3]) {
    let sc = scene(vec![Circle::new(0.3, 0.25, 0.08)]);
    // three robots converging on each other, each heading for where another stands
    let poses = [
        Pose::new(-0.07, 0.0, 0.0),
        Pose::new(0.07, 0.0, std::f64::consts::PI),
        Pose::new(0.0, 0.14, -std::f64::consts::FRAC_PI_2),
    ];
    let refs = [
        Point::new(0.07, 0.0),
        Point::new(-0.07, 0.0),
        Point::new(0.0, -0.1),
    ];
    (sc, poses, refs)
}

/// References for robots `poses` each bound for where the next one stands (within 0.03 m),
/// each robot turned to face its own (within 0.3 rad): their cheapest plans meet.
#[allow(dead_code)]
pub fn bound_for_the_next(rng: &mut Lcg, poses: &mut [Pose]) -> Vec<Point> {
    let n = poses.len();
    let refs: Vec<Point> = (0..n)
        .map(|i| poses[(i + 1) % n].point())
        .map(|p| {
            Point::new(
                p.x_m + rng.range(-0.03, 0.03),
                p.y_m + rng.range(-0.03, 0.03),
            )
        })
        .collect();
    for (p, r) in poses.iter_mut().zip(&refs) {
        p.theta_rad = (r.y_m - p.y_m).atan2(r.x_m - p.x_m) + rng.range(-0.3, 0.3);
    }
    refs
}
