//! Tests of the run metrics and their recorder.

use super::*;
use smpc_formulations::SolveStatus;
use smpc_formulations::{Arena, Circle, Point, SolveReport};

#[test]
fn a_crossing_between_samples_is_caught() {
    // A robot jumps across a thin obstacle: both end points are clear, the motion is not.
    let obs = [Circle::new(0.0, 0.0, 0.02)];
    let mut rec = Recorder::new(1, 0.055, &obs, Arena::default());
    let from = [Point::new(-0.2, 0.0)];
    let to = [Point::new(0.2, 0.0)];
    let end_points_clear = [from[0], to[0]]
        .iter()
        .all(|p| p.distance(&obs[0].centre()) > 0.075);
    assert!(end_points_clear);
    rec.motion(&from, &to);
    let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
    assert_eq!(m.collisions_obstacle, 1);
    assert!(m.min_obstacle_clearance_m < 0.0);
}

#[test]
fn robots_swapping_places_collide() {
    let mut rec = Recorder::new(2, 0.055, &[], Arena::default());
    rec.motion(
        &[Point::new(-0.1, 0.0), Point::new(0.1, 0.0)],
        &[Point::new(0.1, 0.0), Point::new(-0.1, 0.0)],
    );
    let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
    assert_eq!(m.collisions_robot, 1);
}

fn report(status: SolveStatus, build_s: f64, solve_s: f64) -> SolveReport {
    SolveReport {
        build_time_s: build_s,
        solve_time_s: solve_s,
        ..SolveReport::searched(status, build_s + solve_s, 0.0)
    }
}

#[test]
fn call_times_and_shares_are_reported_exactly() {
    let mut rec = Recorder::new(1, 0.055, &[], Arena::default());
    let calls = [
        (0.001, SolveStatus::Optimal, 0.0002, 0.0004),
        (0.004, SolveStatus::TimeLimited, 0.0010, 0.0020),
        (0.002, SolveStatus::Relinearised, 0.0004, 0.0010),
        (0.003, SolveStatus::FallbackStop, 0.0008, 0.0002),
    ];
    for (wall, status, b, l) in calls {
        rec.call(wall, &report(status, b, l));
    }
    let m = rec.finish(&info(3, 0.132), vec![2], vec![1]);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert_eq!(m.samples, 4);
    assert!(close(m.mean_solve_ms, 2.5), "{}", m.mean_solve_ms);
    assert!(close(m.p50_solve_ms, 2.0) && close(m.p99_solve_ms, 4.0));
    assert!(close(m.p999_solve_ms, 4.0) && close(m.max_solve_ms, 4.0));
    assert!(close(m.mean_build_ms, 0.6), "{}", m.mean_build_ms);
    assert!(close(m.mean_lp_solve_ms, 0.9), "{}", m.mean_lp_solve_ms);
    assert!(close(m.solved_share, 0.75) && close(m.optimal_share, 0.25));
    assert_eq!(m.status_counts.get("fallback_stop"), Some(&1));
    assert_eq!(m.status_counts.values().sum::<u64>(), 4);
    assert_eq!((m.references_reached, m.seed), (2, 3));
    assert_eq!(m.references_skipped_per_robot, vec![1]);
    assert!(close(m.duration_s, 0.132));
}

#[test]
fn progress_is_reaching_or_closing_in_and_a_skip_is_not() {
    let mut rec = Recorder::new(1, 0.05, &[], Arena::default());
    let (a, b) = (Point::new(0.0, 0.0), Point::new(5.0, 0.0));
    // x per sample; the reference and whether it was reached at that sample
    let samples = [
        (1.0, a, false),   // the start: measured from here
        (0.998, a, false), // 2 mm closer: not progress
        (0.99, a, false),  // 10 mm closer than the start: progress at k = 2
        (0.99, a, false),
        (0.99, a, false),
        (0.99, a, false),
        (0.99, a, false),
        (0.99, b, false), // skipped to b by the stall rule: not progress
        (0.99, b, false),
        (4.96, b, true), // reached at k = 9
    ];
    for (k, (x, r, reached)) in samples.iter().enumerate() {
        rec.progress(k, &[Point::new(*x, 0.0)], &[*r], &[*reached]);
    }
    rec.motion(&[Point::new(0.0, 0.0)], &[Point::new(0.3, 0.4)]);
    let run = RunInfo {
        sample_time_s: 0.1,
        ..info(0, 30.0)
    };
    let m = rec.finish(&run, vec![3], vec![1]);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    // no progress from k = 3 to k = 8, nothing reached from k = 1 to k = 8
    assert!(close(m.longest_stall_s, 0.6), "{}", m.longest_stall_s);
    assert!(close(m.longest_wait_s, 0.8), "{}", m.longest_wait_s);
    assert!(close(m.reached_per_min, 6.0) && close(m.reached_per_min_min, 6.0));
    assert!(close(m.travelled_m, 0.5), "{}", m.travelled_m);
}

#[test]
fn pair_discs_are_counted_as_the_robotarium_counts_them() {
    use smpc_formulations::{Footprint, Pose};
    let footprint = Footprint {
        offset_m: 0.025,
        radius_m: 0.0675,
    };
    let mut rec =
        Recorder::new(2, 0.055, &[], Arena::default()).with_pair_footprint(Some(footprint));
    let facing = |gap: f64| {
        [
            Pose::new(-gap / 2.0, 0.0, 0.0),
            Pose::new(gap / 2.0, 0.0, std::f64::consts::PI),
        ]
    };
    rec.pair_discs(&facing(0.19)); // discs 0.14 m apart: clear
    rec.pair_discs(&facing(0.18)); // 0.13 m: too close
    rec.pair_discs(&facing(0.184)); // 0.134 m: too close
                                    // back to back the discs point away: 0.13 m between centres is 0.18 m between discs
    rec.pair_discs(&[
        Pose::new(-0.065, 0.0, std::f64::consts::PI),
        Pose::new(0.065, 0.0, 0.0),
    ]);
    let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
    assert_eq!(m.pairs_too_close, 2);
}

fn info(seed: u64, duration_s: f64) -> RunInfo<'static> {
    RunInfo {
        path: "p",
        controller: "c",
        profile: "simulation",
        seed,
        duration_s,
        sample_time_s: 0.033,
    }
}

#[test]
fn obstacle_contacts_count_onsets_and_the_deepest_overlap() {
    let obs = [Circle::new(0.0, 0.0, 0.1)];
    let mut rec = Recorder::new(1, 0.05, &obs, Arena::default());
    // in (onset), still in twice, out, clear, in again (a second onset)
    let path = [-0.3, -0.12, -0.13, -0.125, -0.3, -0.35, -0.14];
    for w in path.windows(2) {
        rec.motion(&[Point::new(w[0], 0.0)], &[Point::new(w[1], 0.0)]);
    }
    let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
    assert_eq!(m.collisions_obstacle, 2);
    assert!(
        (m.min_obstacle_clearance_m - (-0.03)).abs() < 1e-12,
        "{}",
        m.min_obstacle_clearance_m
    );
    assert_eq!((m.collisions_robot, m.boundary_violations), (0, 0));
}

#[test]
fn robot_contacts_count_onsets_and_the_deepest_overlap() {
    let mut rec = Recorder::new(2, 0.05, &[], Arena::default());
    // the gap between the two centres: apart, overlapping three times in a row, apart, clear, again
    let gaps = [0.3, 0.09, 0.08, 0.085, 0.3, 0.35, 0.095];
    for w in gaps.windows(2) {
        rec.motion(
            &[Point::new(0.0, 0.0), Point::new(w[0], 0.0)],
            &[Point::new(0.0, 0.0), Point::new(w[1], 0.0)],
        );
    }
    let m = rec.finish(&info(0, 0.0), vec![0, 0], vec![0, 0]);
    assert_eq!(m.collisions_robot, 2);
    assert!(
        (m.min_robot_clearance_m - (-0.02)).abs() < 1e-12,
        "{}",
        m.min_robot_clearance_m
    );
}

#[test]
fn wall_crossings_count_onsets_and_the_deepest_crossing() {
    let mut rec = Recorder::new(1, 0.05, &[], Arena::default());
    // the default arena's right wall is at x = 1.6: out, further out, still out, back, clear, out again
    let xs = [1.5, 1.57, 1.58, 1.575, 1.5, 1.45, 1.56];
    for w in xs.windows(2) {
        rec.motion(&[Point::new(w[0], 0.0)], &[Point::new(w[1], 0.0)]);
    }
    let m = rec.finish(&info(0, 0.0), vec![0], vec![0]);
    assert_eq!(m.boundary_violations, 2);
    assert!(
        (m.min_wall_clearance_m - (-0.03)).abs() < 1e-12,
        "{}",
        m.min_wall_clearance_m
    );
}

#[test]
fn an_agent_running_into_a_standing_robot_is_not_its_fault_driving_into_one_is() {
    let rec = || Recorder::new(1, 0.05, &[], Arena::default());
    let standing = [Point::new(0.0, 0.0)];
    // a walker of radius 0.1 coming at a standing robot: a contact, not the robot's fault
    let mut hit = rec();
    let (w0, w1) = ((Point::new(0.2, 0.0), 0.1), (Point::new(0.14, 0.0), 0.1));
    hit.agents(&standing, &standing, &[w0], &[w1], &[7]);
    let m = hit.finish(&info(0, 1.0), vec![0], vec![0]);
    assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 0));
    // the robot driving into a standing walker: its fault
    let mut drove = rec();
    let w = (Point::new(0.2, 0.0), 0.1);
    drove.agents(&standing, &[Point::new(0.06, 0.0)], &[w], &[w], &[7]);
    let m = drove.finish(&info(0, 1.0), vec![0], vec![0]);
    assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 1));
    // the robot moving away from a walker that is faster: hit, not its fault
    let mut fled = rec();
    let fast = (Point::new(0.12, 0.0), 0.1);
    fled.agents(&standing, &[Point::new(-0.01, 0.0)], &[w0], &[fast], &[7]);
    let m = fled.finish(&info(0, 1.0), vec![0], vec![0]);
    assert_eq!((m.agent_contacts, m.agent_contacts_robot_at_fault), (1, 0));
    assert!(m.min_agent_clearance_m.is_some_and(|c| c < 0.0));
    // one contact counted once while it lasts, again after it ended
    let mut twice = rec();
    for (a, b) in [(w0, w1), (w1, w1), (w0, w0), (w0, w1)] {
        twice.agents(&standing, &standing, &[a], &[b], &[7]);
    }
    assert_eq!(
        twice.finish(&info(0, 1.0), vec![0], vec![0]).agent_contacts,
        2
    );
}

#[test]
fn percentiles() {
    let v: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(percentile(&v, 50.0), 50.0);
    assert_eq!(percentile(&v, 99.0), 99.0);
    assert_eq!(percentile(&[], 50.0), 0.0);
}
