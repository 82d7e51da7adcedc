//! `smpc bench`: the MILP's per-sample build + solve time in closed loop, on the paper's
//! four paths and for growing horizons and fleets. A command that prints figures, not a test.

pub mod abuse;
pub mod http;
pub mod replicas;
pub mod tenants;

use crate::controllers::{make_controller, ControllerKind};
use crate::error::Result;
use crate::output::write_json;
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::sim::metrics::Metrics;
use crate::sim::plant::Profile;
use crate::sim::{simulate, SimOptions};
use clap::Args;
use serde::Serialize;
use smpc_formulations::MilpSettings;
use std::path::PathBuf;

/// `smpc bench` options.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 30.0)]
    pub duration_s: f64,
    /// Scenario seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Controller to time (milp or fixed-facet).
    #[arg(long, value_enum, default_value = "milp")]
    pub controller: ControllerKind,
    /// Horizons for the growth table.
    #[arg(long, value_delimiter = ',', default_value = "5,10,15")]
    pub horizons: Vec<usize>,
    /// Fleet sizes for the growth table: tiles of the paper's scene, five robots each.
    #[arg(long, value_delimiter = ',', default_value = "5,10,20,50,100,200,500")]
    pub robots: Vec<usize>,
    /// Threads a call solves its proximity groups on (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub group_threads: usize,
    /// Also write the figures as JSON here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seconds of the platform jitter probe run after the tables (0: none).
    #[arg(long, default_value_t = 10.0)]
    pub jitter_s: f64,
}

/// How long the same fixed piece of arithmetic takes, chunk after chunk, on this machine:
/// what the platform itself adds to any call's time (pre-emption, steal time, page faults).
#[derive(Debug, Clone, Serialize)]
pub struct Jitter {
    /// Chunks run.
    pub chunks: usize,
    /// Median chunk time (ms).
    pub p50_ms: f64,
    /// 99th percentile (ms).
    pub p99_ms: f64,
    /// 99.9th percentile (ms).
    pub p999_ms: f64,
    /// Longest chunk (ms).
    pub max_ms: f64,
    /// Chunks that took more than the median + 2 ms.
    pub over_2ms: usize,
}

/// Runs chunks of about 0.3 ms of arithmetic for `seconds` and times each one.
pub fn platform_jitter(seconds: f64) -> Jitter {
    use std::hint::black_box;
    use std::time::Instant;
    let work = |n: u64| {
        let mut x = 1.0f64;
        for k in 0..n {
            x = black_box(x * 1.000_000_1 + (k as f64) * 1e-12);
        }
        x
    };
    // calibrate to ~0.3 ms a chunk
    let mut n = 10_000u64;
    loop {
        let t = Instant::now();
        black_box(work(n));
        let dt = t.elapsed().as_secs_f64();
        if dt > 2e-4 || n > 1 << 30 {
            n = ((n as f64) * 3e-4 / dt.max(1e-9)) as u64;
            break;
        }
        n *= 4;
    }
    let start = Instant::now();
    let mut times = Vec::new();
    while start.elapsed().as_secs_f64() < seconds {
        let t = Instant::now();
        black_box(work(n));
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    let p50 = at(0.5);
    Jitter {
        chunks: times.len(),
        p50_ms: p50,
        p99_ms: at(0.99),
        p999_ms: at(0.999),
        max_ms: at(1.0),
        over_2ms: times.iter().filter(|&&t| t > p50 + 2.0).count(),
    }
}

/// One line of a bench table.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// What varies (path, N or robots).
    pub case: String,
    /// Robots.
    pub robots: usize,
    /// Horizon.
    pub horizon: usize,
    /// The run's metrics.
    pub metrics: Metrics,
}

fn row_line(r: &BenchRow) -> String {
    let m = &r.metrics;
    format!(
        "| {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.1}% | {:.1}% | {} | {:.1} | {:.1} |",
        r.case,
        r.robots,
        r.horizon,
        m.samples,
        m.mean_build_ms,
        m.mean_lp_solve_ms,
        m.p50_solve_ms,
        m.p99_solve_ms,
        m.p999_solve_ms,
        m.max_solve_ms,
        100.0 * m.optimal_share,
        100.0 * m.solved_share,
        m.collisions_obstacle + m.collisions_robot + m.boundary_violations,
        m.reached_per_min,
        m.reached_per_min_min,
    )
}

const HEADER: &str = "| case | robots | N | samples | build ms (mean) | solve ms (mean) | call p50 ms | call p99 ms | call p99.9 ms | call max ms | optimal | solved | violations | reached /robot/min | slowest robot /min |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|";

fn run_one(
    case: String,
    scenario: &Scenario,
    args: &BenchArgs,
    horizon: usize,
    time_limit_s: f64,
) -> Result<BenchRow> {
    // longer horizons reach farther: r_prx grows with them (said in the table's caption)
    let base = MilpSettings {
        horizon,
        group_threads: args.group_threads,
        time_limit_s,
        ..MilpSettings::default()
    };
    let settings = MilpSettings {
        proximity_radius_m: base
            .proximity_radius_m
            .max(base.proximity_needed_m(&scenario.scene())),
        ..base
    };
    let mut controller = make_controller(args.controller, &settings)?;
    let pb = crate::console::progress_bar(&case);
    let run = simulate(
        scenario,
        controller.as_mut(),
        &SimOptions::new(Profile::Simulation, args.duration_s),
        Some(&pb),
    )?;
    pb.finish_and_clear();
    Ok(BenchRow {
        case,
        robots: scenario.starts.len(),
        horizon,
        metrics: run.metrics,
    })
}

/// Runs the benchmark and prints the tables.
pub fn run(args: &BenchArgs) -> Result<()> {
    crate::console::check_duration(args.duration_s)?;
    let g = GeneratorSettings::default();
    let d = MilpSettings::default();
    crate::console::say(&format!(
        "{} on {} group thread(s) of {} HiGHS thread each, time limit {} ms per call, {} s closed loop per row\n",
        args.controller.as_str(),
        MilpSettings { group_threads: args.group_threads, ..d.clone() }.group_workers(),
        d.threads,
        d.time_limit_s * 1e3,
        args.duration_s
    ))?;
    let mut rows = Vec::new();
    crate::console::say(&format!(
        "Per path (5 robots, 6 obstacles, N = 5):\n{HEADER}"
    ))?;
    for path in PathKind::ALL {
        let s = Scenario::generate(path, args.seed, &g)?;
        let r = run_one(path.to_string(), &s, args, 5, d.time_limit_s)?;
        crate::console::say(&row_line(&r))?;
        rows.push(r);
    }
    crate::console::say(&format!(
        "\nGrowth with N (ellipse, 5 robots; r_prx raised to cover the longer reach):\n{HEADER}"
    ))?;
    let ellipse = Scenario::generate(PathKind::Ellipse, args.seed, &g)?;
    for &n in &args.horizons {
        let r = run_one(format!("N={n}"), &ellipse, args, n, d.time_limit_s)?;
        crate::console::say(&row_line(&r))?;
        rows.push(r);
    }
    crate::console::say(&format!("\nGrowth with the fleet (tiles of the paper's ellipse scene, seeds 1, 2, ..., five robots and six obstacles each, a copy of the path of its own, joined wall to wall; N = 5; a call's budget is one sample, T):\n{HEADER}"))?;
    for &n in &args.robots {
        let s = Scenario::tiled(PathKind::Ellipse, args.seed, n, &g)?;
        let r = run_one(format!("robots={n}"), &s, args, 5, s.sample_time_s)?;
        crate::console::say(&row_line(&r))?;
        rows.push(r);
    }
    let jitter = (args.jitter_s > 0.0).then(|| platform_jitter(args.jitter_s));
    if let Some(j) = &jitter {
        crate::console::say(&format!(
            "\nPlatform jitter (the same ~{:.2} ms of arithmetic, {} times over {} s, no solver): p50 {:.3} ms, p99 {:.3} ms, p99.9 {:.3} ms, max {:.3} ms; {} chunks took over 2 ms longer than the median. A call's max cannot be kept below the machine's own stalls.",
            j.p50_ms, j.chunks, args.jitter_s, j.p50_ms, j.p99_ms, j.p999_ms, j.max_ms, j.over_2ms
        ))?;
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| crate::error::Error::io(format!("creating {}", dir.display()), e))?;
        write_json(&dir.join("bench.json"), &rows)?;
        crate::console::say(&format!("\nwrote {}", dir.join("bench.json").display()))?;
        if let Some(j) = &jitter {
            write_json(&dir.join("jitter.json"), j)?;
        }
    }
    Ok(())
}
