//! The paper's method as published (`pol`) and its DVZ baseline as `smpc compare` runs them
//! track every path: in a short run every robot reaches references, without a collision.

use smpc::controllers::{pol_settings, ControllerKind, Departures, Method};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::sim::plant::Profile;
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::MilpSettings;

#[test]
fn pol_and_dvz_robots_reach_references_on_every_path() {
    // a solver budget no machine can miss, so that no sample depends on the machine's speed
    let milp = MilpSettings {
        time_limit_s: 1.0,
        ..MilpSettings::default()
    };
    for kind in [ControllerKind::Pol, ControllerKind::Dvz] {
        let method =
            Method::new(kind, &Departures::default(), &pol_settings(&milp), &milp).expect("method");
        for path in [
            PathKind::Ellipse,
            PathKind::Cardioid,
            PathKind::Drop,
            PathKind::Star,
        ] {
            let base = Scenario::generate(path, 1, &GeneratorSettings::default())
                .expect("scenario")
                .with_robot(Profile::Simulation.robot(), None);
            let scenario = method.scenario(&base);
            let mut controller = method.controller.build().expect("controller");
            let run = simulate(
                &scenario,
                controller.as_mut(),
                &SimOptions::new(Profile::Simulation, 30.0),
                None,
            )
            .expect("run");
            let m = &run.metrics;
            let what = format!("{} on {path:?}", method.label);
            assert_eq!(
                (
                    m.collisions_obstacle,
                    m.collisions_robot,
                    m.boundary_violations
                ),
                (0, 0, 0),
                "{what}"
            );
            assert!(
                m.references_reached_per_robot.iter().all(|&k| k >= 1),
                "{what}: references reached per robot {:?}",
                m.references_reached_per_robot
            );
        }
    }
}
