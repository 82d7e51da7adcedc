//! Proximity groups solved apart: each group's plan is the plan of that group alone, on one
//! thread or several, and the whole fleet's plan is safe.

mod common;

use common::scene;
use smpc_formulations::prelude::*;

/// Two pairs of robots crossing each other's way, 2 m apart, and a robot alone: three
/// groups.
fn fleet() -> (Vec<Pose>, Vec<Point>) {
    let down = -std::f64::consts::FRAC_PI_2;
    let poses = vec![
        Pose::new(-1.2, -0.5, 0.0),
        Pose::new(-1.05, -0.3, down),
        Pose::new(0.9, 0.5, 0.0),
        Pose::new(1.05, 0.7, down + 0.3),
        Pose::new(0.0, -0.6, 1.0),
    ];
    let refs = vec![
        Point::new(-0.6, -0.5),
        Point::new(-1.05, -0.9),
        Point::new(1.45, 0.5),
        Point::new(1.2, 0.1),
        Point::new(0.3, -0.2),
    ];
    (poses, refs)
}

fn settings(group_threads: usize) -> MilpSettings {
    MilpSettings {
        group_threads,
        // enough for every group to be solved to optimality, so that plans can be compared
        time_limit_s: 5.0,
        mip_rel_gap: 0.0,
        // every group goes to the solver
        formulation: Formulation::Enumerated(EnumeratedSettings {
            bound_shortcut: false,
            ..EnumeratedSettings::default()
        }),
        ..MilpSettings::default()
    }
}

fn plan(poses: &[Pose], refs: &[Point], group_threads: usize) -> Plan {
    let sc = scene(vec![
        Circle::new(0.0, 0.6, 0.1),
        Circle::new(-1.0, 0.5, 0.12),
    ]);
    let mut mpc = MilpController::new(settings(group_threads)).expect("controller");
    mpc.plan(&Problem {
        agents: &[],
        scene: &sc,
        poses,
        references: refs,
    })
    .expect("plan")
}

#[test]
fn each_group_gets_the_plan_it_would_get_alone_on_one_thread_or_several() {
    let (poses, refs) = fleet();
    let whole = plan(&poses, &refs, 1);
    assert_eq!(whole.report.groups, 3);
    assert_eq!(whole.report.status, SolveStatus::Optimal);
    assert_eq!(plan(&poses, &refs, 2).sequences, whole.sequences);
    assert_eq!(plan(&poses, &refs, 4).sequences, whole.sequences);
    for members in [vec![0, 1], vec![2, 3], vec![4]] {
        let p: Vec<Pose> = members.iter().map(|&i| poses[i]).collect();
        let r: Vec<Point> = members.iter().map(|&i| refs[i]).collect();
        let alone = plan(&p, &r, 1);
        for (k, &i) in members.iter().enumerate() {
            assert_eq!(alone.sequences[k], whole.sequences[i], "robot {i}");
        }
    }
    // robots 2 and 3 do not hold each other up: each takes the plan it takes on its own
    // (a group of one, which needs no mapping back into the fleet)
    for i in [2, 3] {
        let own = plan(&poses[i..=i], &refs[i..=i], 1);
        assert_eq!(own.sequences[0], whole.sequences[i], "robot {i}");
    }
    assert_ne!(whole.sequences[2], whole.sequences[3]);
    assert_eq!(
        whole.report.solves, 3,
        "one solve per group: {:?}",
        whole.report
    );
}

#[test]
fn a_fleet_of_many_groups_is_planned_on_several_threads_and_stays_apart() {
    // a 6 x 4 lattice of robots 0.6 m apart (each its own group at r_prx 0.5), each with a
    // reference 0.3 m to its right, and one robot among four of them (a group of five)
    let mut poses = Vec::new();
    let mut refs = Vec::new();
    for r in 0..4 {
        for c in 0..6 {
            let (x, y) = (-1.5 + 0.6 * c as f64, -0.9 + 0.6 * r as f64);
            poses.push(Pose::new(x, y, 0.5 * c as f64));
            refs.push(Point::new(x + 0.3, y));
        }
    }
    poses.push(Pose::new(-1.2, -0.675, 0.0));
    refs.push(Point::new(-1.5, -0.675));
    let sc = scene(vec![]);
    for threads in [1, 2] {
        let mut mpc = MilpController::new(MilpSettings {
            group_threads: threads,
            time_limit_s: 1.0,
            ..MilpSettings::default()
        })
        .expect("controller");
        let problem = Problem {
            agents: &[],
            scene: &sc,
            poses: &poses,
            references: &refs,
        };
        let plan = mpc.plan(&problem).expect("plan");
        assert!(plan.report.status.is_solved(), "{:?}", plan.report);
        assert_eq!(
            plan.report.groups, 21,
            "24 robots alone, less four joined by the 25th"
        );
        common::assert_plan_is_safe(&sc, &poses, &plan);
    }
}
