//! Scenario files: validation names the field.

use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};

fn base() -> serde_json::Value {
    let s = Scenario::generate(PathKind::Drop, 2, &GeneratorSettings::default()).expect("scenario");
    serde_json::from_str(&s.to_json().expect("json")).expect("value")
}

fn rejected(v: serde_json::Value) -> String {
    Scenario::from_json(&v.to_string())
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn bad_scenario_json_names_the_field() {
    let mut v = base();
    v["robot"]["radius_m"] = serde_json::json!(-0.1);
    assert!(rejected(v).contains("robot.radius_m"));

    let mut v = base();
    v["obstacles"][2]["radius_m"] = serde_json::json!(0.0);
    assert!(rejected(v).contains("obstacles[2].radius_m"));

    let mut v = base();
    v["colour"] = serde_json::json!("red");
    assert!(rejected(v).contains("colour"));

    let mut v = base();
    v["starts"][1] = v["starts"][0].clone();
    assert!(rejected(v).contains("starts[1]"));

    let mut v = base();
    v["starts"][0]["x_m"] = serde_json::json!(5.0);
    assert!(rejected(v).contains("starts[0]"));

    let mut v = base();
    v["sample_time_s"] = serde_json::json!(0.0);
    assert!(rejected(v).contains("sample_time_s"));

    let mut v = base();
    v["modes"]["modes"][1]["wheels"]["right_mps"] = serde_json::json!(0.5);
    assert!(rejected(v).contains("modes[1].wheels.right_mps"));

    let mut v = base();
    v["reference"]["epsilon_m"] = serde_json::json!(-1.0);
    assert!(rejected(v).contains("reference.epsilon_m"));

    let mut v = base();
    v["path"] = serde_json::json!("hexagon");
    assert!(rejected(v).contains("path"));
}

#[test]
fn obstacles_remove_the_path_points_they_cover() {
    let s =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let path = s.reference_path(s.robot.radius_m).expect("path");
    assert!(path.len() < s.path_points.len(), "some point is covered");
    for (k, p) in s.path_points.iter().enumerate() {
        let covered = s
            .obstacles
            .iter()
            .any(|o| p.distance(&o.centre()) <= s.robot.radius_m + o.radius_m);
        assert_eq!(covered, !path.source_index.contains(&k), "point {k}");
    }
}

#[test]
fn every_robot_of_a_tiled_fleet_follows_the_path_of_its_own_tile() {
    use smpc::controllers::{make_controller, ControllerKind};
    use smpc::sim::plant::Profile;
    use smpc::sim::{simulate, SimOptions};
    use smpc_formulations::MilpSettings;
    let s =
        Scenario::tiled(PathKind::Ellipse, 3, 20, &GeneratorSettings::default()).expect("tiles");
    let mut mpc = make_controller(ControllerKind::Milp, &MilpSettings::default()).expect("milp");
    let run = simulate(
        &s,
        mpc.as_mut(),
        &SimOptions::new(Profile::Simulation, 3.0),
        None,
    )
    .expect("run");
    assert_eq!(run.other_paths.len(), 3);
    let tile_of =
        |x: f64, y: f64| ((x + 1.6) / 3.2).floor() as i64 + 2 * ((y + 1.0) / 2.0).floor() as i64;
    for row in &run.rows {
        let (p, r) = (row.pose.point(), row.reference);
        assert_eq!(
            tile_of(p.x_m, p.y_m),
            tile_of(r.x_m, r.y_m),
            "robot {} at {:?} tracks {:?} in another tile",
            row.robot,
            p,
            r
        );
    }
    assert_eq!(
        run.metrics.collisions_obstacle + run.metrics.collisions_robot,
        0
    );
    assert!(run.metrics.references_reached > 0);
}

#[test]
fn generated_starts_are_far_enough_apart_for_the_robotariums_initialisation() {
    let settings = GeneratorSettings::default();
    for path in [
        PathKind::Ellipse,
        PathKind::Cardioid,
        PathKind::Drop,
        PathKind::Star,
    ] {
        for seed in 1..=10 {
            let s = Scenario::generate(path, seed, &settings).expect("scenario");
            for (i, a) in s.starts.iter().enumerate() {
                for b in &s.starts[i + 1..] {
                    let d = a.point().distance(&b.point());
                    assert!(d > settings.start_spacing_m, "{path:?} seed {seed}: {d} m");
                }
            }
        }
    }
}
