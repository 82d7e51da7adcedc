//! Two replicas of `smpc serve` behind HAProxy on loopback: a replica is killed in the
//! middle of a run and started again; every fleet goes on, without a collision.

use smpc::controllers::{controller_spec, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::service::remote::{Outages, RemoteController};
use smpc::service::replicas::{haproxy_config, Cluster, Replica};
use smpc::sim::plant::Profile;
use smpc::sim::{simulate, SimOptions, SimOutput};
use smpc_formulations::Controller;
use smpc_formulations::ControllerSpec;
use smpc_formulations::MilpSettings;
use smpc_formulations::Plan;
use smpc_formulations::Problem;
use std::time::{Duration, Instant};

/// A remote controller paced like a fleet on the wire, that remembers the longest time
/// (wall clock) from a sample answered stop for want of a replica to the next planned one.
struct Paced {
    remote: RemoteController,
    pause: Duration,
    stopped_since: Option<Instant>,
    longest_outage: Duration,
}

impl Controller for Paced {
    fn name(&self) -> &str {
        self.remote.name()
    }
    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        std::thread::sleep(self.pause);
        let plan = self.remote.plan(problem)?;
        let unavailable = plan
            .report
            .solver_status
            .as_deref()
            .is_some_and(|s| s.starts_with("server_unavailable"));
        match (unavailable, self.stopped_since) {
            (true, None) => self.stopped_since = Some(Instant::now()),
            (false, Some(t)) => {
                self.longest_outage = self.longest_outage.max(t.elapsed());
                self.stopped_since = None;
            }
            _ => {}
        }
        Ok(plan)
    }
}

/// One fleet through `url` for 10 s of simulated time, paced at 5 ms a sample: its run, what
/// its client went through, and its longest outage.
fn run_paced(
    url: &str,
    scenario: &Scenario,
    spec: &ControllerSpec,
) -> (SimOutput, Outages, Duration) {
    let remote = RemoteController::new(url, scenario, spec).expect("fleet");
    let mut paced = Paced {
        remote,
        pause: Duration::from_millis(5),
        stopped_since: None,
        longest_outage: Duration::ZERO,
    };
    let options = SimOptions::new(Profile::Simulation, 10.0);
    let run = simulate(scenario, &mut paced, &options, None).expect("run");
    (run, paced.remote.outages(), paced.longest_outage)
}

#[test]
fn the_shipped_balancer_configuration_is_the_tested_one() {
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/deploy/haproxy.cfg"))
            .expect("deploy/haproxy.cfg");
    let replicas = [("r1", 8081), ("r2", 8082)].map(|(tag, port)| Replica {
        tag: tag.into(),
        port,
    });
    assert_eq!(shipped, haproxy_config(8080, &replicas));
}

#[test]
fn fleets_go_on_when_a_replica_is_killed_and_started_again() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut cluster =
        Cluster::start(env!("CARGO_BIN_EXE_smpc").as_ref(), 2, tmp.path()).expect("cluster");
    let scenario =
        Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default()).expect("scenario");
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let url = cluster.url.clone();
    let fleets = 4;
    let results: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..fleets)
            .map(|_| {
                let (url, scenario, spec) = (url.clone(), &scenario, &spec);
                s.spawn(move || run_paced(&url, scenario, spec))
            })
            .collect();
        std::thread::sleep(Duration::from_millis(500));
        cluster.kill_replica(0).expect("kill");
        std::thread::sleep(Duration::from_millis(400));
        cluster.start_replica(0).expect("restart");
        handles
            .into_iter()
            .map(|h| h.join().expect("fleet thread"))
            .collect()
    });
    let mut all = Outages::default();
    for (run, outages, longest) in &results {
        let m = &run.metrics;
        eprintln!(
            "fleet: {} samples, J~ {:.3}, travelled {:.2} m per robot, created again {} times, {} samples answered stop, longest outage {:?}, statuses {:?}",
            m.samples, m.mean_cost, m.travelled_m, outages.recreated, outages.stopped, longest, m.status_counts
        );
        assert_eq!(
            (
                m.collisions_obstacle,
                m.collisions_robot,
                m.boundary_violations
            ),
            (0, 0, 0)
        );
        assert!(m.travelled_m > 0.3, "a fleet stood still: {m:?}");
        assert!(*longest < Duration::from_secs(1), "stopped for {longest:?}");
        all.recreated += outages.recreated;
        all.stopped += outages.stopped;
    }
    // the fleets of the killed replica were created again on the other one
    assert!(
        all.recreated >= 1,
        "no fleet was on the killed replica? {all:?}"
    );
    eprintln!(
        "in all: fleets created again {} times, {} samples answered stop meanwhile",
        all.recreated, all.stopped
    );
}

#[test]
fn a_fleet_stops_while_its_only_replica_is_down_and_goes_on_after() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut cluster =
        Cluster::start(env!("CARGO_BIN_EXE_smpc").as_ref(), 1, tmp.path()).expect("cluster");
    let scenario =
        Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario");
    let spec = controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec");
    let url = cluster.url.clone();
    let down = Duration::from_millis(500);
    let (run, outages, longest) = std::thread::scope(|s| {
        let h = s.spawn(|| run_paced(&url, &scenario, &spec));
        std::thread::sleep(Duration::from_millis(400));
        cluster.kill_replica(0).expect("kill");
        std::thread::sleep(down);
        cluster.start_replica(0).expect("restart");
        h.join().expect("fleet thread")
    });
    let m = &run.metrics;
    eprintln!(
        "one replica: created again {} times, {} samples answered stop, longest outage {longest:?}",
        outages.recreated, outages.stopped
    );
    assert_eq!(
        (
            m.collisions_obstacle,
            m.collisions_robot,
            m.boundary_violations
        ),
        (0, 0, 0)
    );
    assert!(outages.stopped > 0 && outages.recreated >= 1, "{outages:?}");
    // moving again within 1 s of the restart
    assert!(
        longest < down + Duration::from_secs(1),
        "stopped for {longest:?}"
    );
    assert!(
        m.status_counts.get("optimal").copied().unwrap_or(0) > 100,
        "{:?}",
        m.status_counts
    );
}
