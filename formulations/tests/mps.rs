//! Every model a controller records, written as MPS and read back, is the model it solved:
//! HiGHS finds the same optimum on it.

mod common;

use common::scene;
use smpc_formulations::prelude::*;
use smpc_formulations::LinearModel;
use smpc_formulations::{from_mps, to_mps};
use smpc_formulations::{solve, LpStatus, SolverOptions};
use smpc_formulations::{ModelSink, RecordedSolve};
use std::sync::{Arc, Mutex};

/// Keeps every recorded model with its status and objective.
#[derive(Debug, Default)]
struct Keep(Mutex<Vec<(LinearModel, LpStatus, Option<f64>)>>);

impl ModelSink for Keep {
    fn record(&self, s: &RecordedSolve<'_>) {
        if let Ok(mut v) = self.0.lock() {
            v.push((s.lp.clone(), s.outcome.status, s.outcome.objective));
        }
    }
}

/// Four robots crossing in a plus round an obstacle, `samples` samples of `settings`; the
/// models recorded.
fn record(settings: MilpSettings, samples: usize) -> Vec<(LinearModel, LpStatus, Option<f64>)> {
    let sc = scene(vec![Circle::new(0.0, 0.0, 0.08)]);
    let mut poses = vec![
        Pose::new(-0.45, 0.02, 0.0),
        Pose::new(0.45, -0.02, std::f64::consts::PI),
        Pose::new(0.02, -0.45, std::f64::consts::FRAC_PI_2),
        Pose::new(-0.02, 0.45, -std::f64::consts::FRAC_PI_2),
    ];
    let refs: Vec<Point> = poses.iter().map(|p| Point::new(-p.x_m, -p.y_m)).collect();
    let keep = Arc::new(Keep::default());
    let mut mpc = MilpController::new(settings).expect("controller");
    assert!(mpc.record_models(keep.clone()));
    let speeds = sc.modes.unicycles(sc.robot.inter_wheel_m);
    for _ in 0..samples {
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
    }
    let models = keep.0.lock().expect("models").clone();
    models
}

/// Each row's terms in column order, duplicates summed: the same model as MPS sees it.
fn normal(lp: &LinearModel) -> LinearModel {
    let mut lp = lp.clone();
    for row in &mut lp.rows {
        row.terms.sort_by_key(|&(j, _)| j);
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(row.terms.len());
        for &(j, a) in &row.terms {
            match merged.last_mut() {
                Some((k, v)) if *k == j => *v += a,
                _ => merged.push((j, a)),
            }
        }
        row.terms = merged;
    }
    lp
}

fn exact() -> SolverOptions {
    SolverOptions {
        threads: 1,
        time_limit_s: 10.0,
        mip_rel_gap: 0.0,
        presolve: true,
        lean: false,
        log: false,
    }
}

#[test]
fn recorded_models_read_back_to_the_same_optimum() {
    for formulation in [
        // every sample through the solver (not only those whose cheapest plans collide)
        Formulation::Enumerated(EnumeratedSettings {
            bound_shortcut: false,
            ..EnumeratedSettings::default()
        }),
        Formulation::Linearised(LinearisedSettings {
            max_assignments: 0,
            ..LinearisedSettings::default()
        }),
    ] {
        let settings = MilpSettings {
            formulation: formulation.clone(),
            mip_rel_gap: 0.0,
            time_limit_s: 1.0,
            ..MilpSettings::default()
        };
        let models = record(settings, 60);
        assert!(
            models.len() >= 5,
            "{formulation:?}: only {} models",
            models.len()
        );
        let mut compared = 0;
        for (k, (lp, status, objective)) in models.iter().enumerate() {
            let back = from_mps(&to_mps(lp, &format!("m{k}"))).expect("read back");
            assert_eq!(
                normal(&back),
                normal(lp),
                "model {k} is not the one recorded"
            );
            let again = solve(SolverKind::Highs, &back, &exact(), None).expect("solve");
            let (Some(z), LpStatus::Optimal) = (objective, status) else {
                continue;
            };
            assert_eq!(again.status, LpStatus::Optimal, "model {k}");
            let z_back = again.objective.expect("objective");
            assert!(
                (z_back - z).abs() <= 1e-6 * (1.0 + z.abs()),
                "{formulation:?} model {k}: {z_back} read back, {z} recorded"
            );
            compared += 1;
        }
        assert!(compared >= 5, "{formulation:?}: {compared} optimal models");
    }
}
