//! `smpc bench-http`: the HTTP round trip of one fleet beside its bare solve time, then
//! throughput, refusals and deadline misses with many fleets at 30 Hz each, on loopback.
//! A command that prints figures, not a test.

use crate::console::SolveOnArg;
use crate::controllers::{controller_spec, ControllerKind};
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::service::client::{fleet_spec, robot_poses, spawn_local_server_with, Http};
use crate::sim::metrics::percentile;
use crate::sim::plant::{Plant, PlantSettings};
use clap::Args;
use smpc_api::types::{FleetSpec, StepRequest};
use smpc_formulations::MilpSettings;
use smpc_formulations::WheelSpeeds;
use std::time::{Duration, Instant};

/// `smpc bench-http` options.
#[derive(Debug, Args)]
pub struct BenchHttpArgs {
    /// Numbers of concurrent fleets to try (each 5 robots, at 30 Hz).
    #[arg(long, value_delimiter = ',', default_value = "1,10,50")]
    pub fleets: Vec<usize>,
    /// Seconds each load lasts.
    #[arg(long, default_value_t = 10.0)]
    pub duration_s: f64,
    /// Controller the fleets ask for.
    #[arg(long, value_enum, default_value = "milp")]
    pub controller: ControllerKind,
    /// Use this server instead of starting one in process.
    #[arg(long)]
    pub server: Option<String>,
    /// Which thread of the in-process server runs a solve.
    #[arg(long, value_enum, default_value = "request-thread")]
    pub solve_on: SolveOnArg,
    /// Abuse mode: K clients looping on the largest allowed problem and K more holding
    /// slow-loris and idle connections, beside `--good-fleets` well-behaved fleets, against
    /// a `smpc serve` child process (its peak memory is read from /proc).
    #[arg(long)]
    pub abusers: Option<usize>,
    /// Well-behaved fleets in abuse mode.
    #[arg(long, default_value_t = 30)]
    pub good_fleets: usize,
    /// Tenant mode: one 30-robot fleet under its own API key beside K clients of K other
    /// keys looping on the heaviest DVZ problem the service accepts.
    #[arg(long, conflicts_with = "abusers")]
    pub tenants: Option<usize>,
}

/// What one fleet saw.
#[derive(Debug, Default)]
pub(crate) struct FleetStats {
    pub(crate) round_trip_s: Vec<f64>,
    pub(crate) server_s: Vec<f64>,
    pub(crate) refused: u64,
    pub(crate) server_errors: u64,
    pub(crate) deadline_missed: u64,
    pub(crate) late: u64,
}

impl FleetStats {
    /// Adds another fleet's figures.
    pub(crate) fn absorb(&mut self, other: FleetStats) {
        self.round_trip_s.extend(other.round_trip_s);
        self.server_s.extend(other.server_s);
        self.refused += other.refused;
        self.server_errors += other.server_errors;
        self.deadline_missed += other.deadline_missed;
        self.late += other.late;
    }
}

/// One fleet at 30 Hz for `duration_s`: creates its session, steps the plant with the
/// replies (stop when refused), deletes the session.
pub(crate) fn drive(
    url: &str,
    scenario: &Scenario,
    spec: &FleetSpec,
    duration_s: f64,
) -> Result<FleetStats> {
    drive_as(Http::connect(url)?, scenario, spec, duration_s)
}

/// [`drive`] on the connection `http` (with its API key, if any).
pub(crate) fn drive_as(
    mut http: Http,
    scenario: &Scenario,
    spec: &FleetSpec,
    duration_s: f64,
) -> Result<FleetStats> {
    let (status, created) = http.request("POST", "/v1/fleets", Some(spec))?;
    if status != 201 {
        return Err(Error::invalid(
            "server",
            format!("creating a fleet: {status} {created}"),
        ));
    }
    let id = created["id"].as_str().unwrap_or_default().to_string();
    let dt = scenario.sample_time_s;
    let samples = (duration_s / dt) as usize;
    let mut plant = Plant::new(
        &scenario.starts,
        scenario.robot,
        PlantSettings::default(),
        scenario.seed,
    );
    let mut stats = FleetStats::default();
    let t0 = Instant::now();
    for k in 0..samples {
        let due = Duration::from_secs_f64(k as f64 * dt);
        if let Some(wait) = due.checked_sub(t0.elapsed()) {
            std::thread::sleep(wait);
        }
        let robots = robot_poses(&plant.measure());
        let ts = Instant::now();
        let (status, reply) = http.request(
            "POST",
            &format!("/v1/fleets/{id}/step"),
            Some(&StepRequest {
                sample: k as u64,
                robots,
                agents: Vec::new(),
            }),
        )?;
        let rt = ts.elapsed().as_secs_f64();
        let commands: Vec<WheelSpeeds> = if status == 200 {
            stats.round_trip_s.push(rt);
            stats
                .server_s
                .push(reply["report"]["total_time_s"].as_f64().unwrap_or(0.0));
            if reply["deadline_missed"] == true {
                stats.deadline_missed += 1;
            }
            if rt > dt {
                stats.late += 1;
            }
            reply["robots"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|c| {
                            WheelSpeeds::new(
                                c["right_mps"].as_f64().unwrap_or(0.0),
                                c["left_mps"].as_f64().unwrap_or(0.0),
                            )
                        })
                        .collect()
                })
                .unwrap_or_default()
        } else {
            if status >= 500 && status != 503 {
                stats.server_errors += 1;
            } else {
                stats.refused += 1;
            }
            vec![WheelSpeeds::default(); scenario.starts.len()]
        };
        plant.advance(commands, dt);
    }
    http.call("DELETE", &format!("/v1/fleets/{id}"))?;
    Ok(stats)
}

/// `fleets` fleets, each on a thread of its own, driven at once by [`drive`]; their figures
/// together.
pub(crate) fn drive_fleets(
    url: &str,
    scenario: &Scenario,
    spec: &FleetSpec,
    fleets: usize,
    duration_s: f64,
) -> Result<FleetStats> {
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..fleets)
            .map(|_| s.spawn(|| drive(url, scenario, spec, duration_s)))
            .collect();
        joined(handles)
    })
}

/// The fleets' statistics together, once every fleet's thread has ended.
pub(crate) fn joined(
    handles: Vec<std::thread::ScopedJoinHandle<'_, Result<FleetStats>>>,
) -> Result<FleetStats> {
    let mut all = FleetStats::default();
    for h in handles {
        let stats = h
            .join()
            .unwrap_or_else(|_| Err(Error::invalid("bench", "a fleet thread panicked")))?;
        all.absorb(stats);
    }
    Ok(all)
}

/// Runs the benchmark and prints its table.
pub fn run(args: &BenchHttpArgs) -> Result<()> {
    crate::console::check_duration(args.duration_s)?;

    let url = match &args.server {
        Some(u) => u.clone(),
        None => spawn_local_server_with(smpc_api::ServiceSettings {
            solve_on: args.solve_on.into(),
            ..Default::default()
        })?,
    };
    let scenario = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())?;
    let spec = fleet_spec(
        &scenario,
        &controller_spec(args.controller, &MilpSettings::default())?,
    );
    crate::console::say(&format!(
        "{} fleets of 5 robots at 30 Hz on {url}, {} s each; {}\n",
        args.controller.as_str(),
        args.duration_s,
        match &args.server {
            Some(_) => "the server's own settings".to_string(),
            None => format!(
                "in-process server, slots = cores ({}), solves on the {}",
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1),
                match args.solve_on {
                    SolveOnArg::RequestThread => "request thread",
                    SolveOnArg::BlockingPool => "blocking pool",
                }
            ),
        }
    ))?;
    // the floor: the same keep-alive connection asking the cheapest route
    let mut http = Http::connect(&url)?;
    let mut floor = |count: usize, pause: Option<Duration>| -> Result<(f64, f64)> {
        let mut times = Vec::with_capacity(count);
        for _ in 0..count {
            if let Some(p) = pause {
                std::thread::sleep(p);
            }
            let t = Instant::now();
            http.call("GET", "/healthz")?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        Ok((percentile(&times, 50.0), percentile(&times, 99.0)))
    };
    let (hot50, hot99) = floor(300, None)?;
    let (paced50, paced99) = floor(90, Some(Duration::from_secs_f64(1.0 / 30.0)))?;
    crate::console::say(&format!(
        "Transport floor, GET /healthz on one keep-alive connection (no solve): back to back p50 {hot50:.3} ms, p99 {hot99:.3} ms; one every 33 ms (threads idle in between) p50 {paced50:.3} ms, p99 {paced99:.3} ms\n"
    ))?;
    crate::console::say("| fleets | steps answered | steps/s | refused (503) | deadline missed | round trip > 33 ms | round trip p50 ms | p99 ms | server call p50 ms | p99 ms | HTTP overhead p50 ms |\n|---|---|---|---|---|---|---|---|---|---|---|")?;
    let mut single = None;
    for &f in &args.fleets {
        let t0 = Instant::now();
        let all = drive_fleets(&url, &scenario, &spec, f, args.duration_s)?;
        let wall = t0.elapsed().as_secs_f64();
        let ms = |v: &[f64], q: f64| percentile(&v.iter().map(|x| x * 1e3).collect::<Vec<_>>(), q);
        let overhead: Vec<f64> = all
            .round_trip_s
            .iter()
            .zip(&all.server_s)
            .map(|(a, b)| a - b)
            .collect();
        crate::console::say(&format!(
            "| {f} | {} | {:.0} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            all.round_trip_s.len(),
            all.round_trip_s.len() as f64 / wall,
            all.refused,
            all.deadline_missed,
            all.late,
            ms(&all.round_trip_s, 50.0),
            ms(&all.round_trip_s, 99.0),
            ms(&all.server_s, 50.0),
            ms(&all.server_s, 99.0),
            ms(&overhead, 50.0),
        ))?;
        if f == 1 {
            single = Some(ms(&overhead, 50.0));
        }
    }
    if let Some(o) = single {
        crate::console::say(&format!(
            "\nOne fleet: the round trip adds {o:.3} ms at p50 to the solve (client serialising and parsing included); {paced50:.3} ms of it is the paced transport floor above, {:.3} ms the rest (JSON on both sides, routing, session, hand-offs)",
            o - paced50
        ))?;
    }
    Ok(())
}
