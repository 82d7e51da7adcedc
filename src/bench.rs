//! `smpc bench`: the MILP's per-sample build + solve time in closed loop, on the paper's
//! four paths and for growing horizons and fleets. A command that prints figures, not a test.

use crate::controllers::{make_controller, ControllerKind};
use crate::error::Result;
use crate::metrics::Metrics;
use crate::output::write_json;
use crate::paths::PathKind;
use crate::plant::Profile;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::sim::{simulate, SimOptions};
use clap::Args;
use serde::Serialize;
use smpc_formulations::geometry::Arena;
use smpc_formulations::milp::MilpSettings;
use smpc_formulations::model::RobotParams;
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
    /// Fleet sizes for the growth table (the arena grows with the fleet).
    #[arg(long, value_delimiter = ',', default_value = "5,10,20")]
    pub robots: Vec<usize>,
    /// Also write the figures as JSON here.
    #[arg(long)]
    pub out: Option<PathBuf>,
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
        "| {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.1}% | {:.1}% | {} |",
        r.case,
        r.robots,
        r.horizon,
        m.samples,
        m.mean_build_ms,
        m.mean_lp_solve_ms,
        m.p50_solve_ms,
        m.p99_solve_ms,
        m.max_solve_ms,
        100.0 * m.optimal_share,
        100.0 * m.solved_share,
        m.collisions_obstacle + m.collisions_robot + m.boundary_violations,
    )
}

const HEADER: &str = "| case | robots | N | samples | build ms (mean) | solve ms (mean) | call p50 ms | call p99 ms | call max ms | optimal | solved | violations |\n|---|---|---|---|---|---|---|---|---|---|---|---|";

fn run_one(
    case: String,
    scenario: &Scenario,
    kind: ControllerKind,
    horizon: usize,
    duration_s: f64,
) -> Result<BenchRow> {
    // longer horizons reach farther: r_prx grows with them (said in the table's caption)
    let base = MilpSettings {
        horizon,
        ..MilpSettings::default()
    };
    let settings = MilpSettings {
        proximity_radius_m: base
            .proximity_radius_m
            .max(base.proximity_needed_m(&scenario.scene())),
        ..base
    };
    let mut controller = make_controller(kind, &settings)?;
    let pb = crate::cli::progress_bar(&case);
    let run = simulate(
        scenario,
        controller.as_mut(),
        &SimOptions::new(Profile::Simulation, duration_s),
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
    crate::cli::check_duration(args.duration_s)?;
    let g = GeneratorSettings::default();
    let d = MilpSettings::default();
    crate::cli::say(&format!(
        "{} on {} thread(s), time limit {} ms per call, {} s closed loop per row\n",
        args.controller.as_str(),
        d.threads,
        d.time_limit_s * 1e3,
        args.duration_s
    ))?;
    let mut rows = Vec::new();
    crate::cli::say(&format!(
        "Per path (5 robots, 6 obstacles, N = 5):\n{HEADER}"
    ))?;
    for path in PathKind::ALL {
        let s = Scenario::generate(path, args.seed, &g)?;
        let r = run_one(path.to_string(), &s, args.controller, 5, args.duration_s)?;
        crate::cli::say(&row_line(&r))?;
        rows.push(r);
    }
    crate::cli::say(&format!(
        "\nGrowth with N (ellipse, 5 robots; r_prx raised to cover the longer reach):\n{HEADER}"
    ))?;
    let ellipse = Scenario::generate(PathKind::Ellipse, args.seed, &g)?;
    for &n in &args.horizons {
        let r = run_one(
            format!("N={n}"),
            &ellipse,
            args.controller,
            n,
            args.duration_s,
        )?;
        crate::cli::say(&row_line(&r))?;
        rows.push(r);
    }
    crate::cli::say(&format!("\nGrowth with the fleet (ellipse, N = 5, arena and obstacles scaled with the fleet):\n{HEADER}"))?;
    for &n in &args.robots {
        let scale = (n as f64 / 5.0).sqrt();
        let a = Arena::default();
        let arena = Arena {
            x_min_m: a.x_min_m * scale,
            x_max_m: a.x_max_m * scale,
            y_min_m: a.y_min_m * scale,
            y_max_m: a.y_max_m * scale,
        };
        let settings = GeneratorSettings {
            robots: n,
            obstacles: (6 * n).div_ceil(5),
            ..g.clone()
        };
        let s = Scenario::generate_in(
            PathKind::Ellipse,
            args.seed,
            &settings,
            RobotParams::default(),
            arena,
        )?;
        let r = run_one(
            format!("robots={n}"),
            &s,
            args.controller,
            5,
            args.duration_s,
        )?;
        crate::cli::say(&row_line(&r))?;
        rows.push(r);
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| crate::error::Error::io(format!("creating {}", dir.display()), e))?;
        write_json(&dir.join("bench.json"), &rows)?;
        crate::cli::say(&format!("\nwrote {}", dir.join("bench.json").display()))?;
    }
    Ok(())
}
