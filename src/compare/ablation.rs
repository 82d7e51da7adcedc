//! `smpc ablation`: from the paper's method (`pol`) to ours (`milp`) one departure at a time,
//! on the four paths: J~, progress, call time, collisions and the share solved to
//! optimality, as a table and a figure.

use crate::compare::pool::{self, Job, RunSettings};
use crate::compare::{scenarios, write_path, RunsArgs};
use crate::controllers::{pol_settings, ControllerKind, Departures, Method};
use crate::error::{Error, Result};
use crate::output::plot::{write_steps, Series};
use crate::output::write_json;
use crate::sim::metrics::Metrics;
use crate::sim::plant::Profile;
use clap::Args;
use serde::Serialize;
use smpc_formulations::MilpSettings;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `smpc ablation` options.
#[derive(Debug, Args)]
pub struct AblationArgs {
    /// Output folder.
    #[arg(long, default_value = "out/ablation")]
    pub out: PathBuf,
    /// The paths, seed, duration and parallel runs.
    #[command(flatten)]
    pub runs: RunsArgs,
}

/// `ablation.json`: per step (its label) and path, the run's metrics.
#[derive(Debug, Clone, Serialize)]
pub struct AblationResult {
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// The steps' labels, `pol` first, `milp` last.
    pub steps: Vec<String>,
    /// Per path, the metrics of every step.
    pub paths: Vec<(String, Vec<Metrics>)>,
}

/// The methods of the steps: `pol`, then one more departure at a time; the last is `milp`.
pub fn steps() -> Result<Vec<Method>> {
    let milp = MilpSettings::default();
    let all = Departures::all();
    Departures::steps()
        .iter()
        .map(|d| {
            let mut m = Method::new(ControllerKind::Pol, d, &pol_settings(&milp), &milp)?;
            if *d == all {
                m.label = format!("milp (= {})", m.label);
            }
            Ok(m)
        })
        .collect()
}

/// Runs the ablation and writes its files; returns the table as Markdown.
pub fn run(args: &AblationArgs) -> Result<String> {
    crate::console::check_duration(args.runs.duration_s)?;
    if args.runs.paths.is_empty() {
        return Err(Error::invalid("paths", "needs at least one entry"));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::io(format!("creating {}", args.out.display()), e))?;
    let methods = steps()?;
    let scenarios = scenarios(&args.runs.paths, args.runs.seed)?;
    let jobs: Vec<Job> = args
        .runs
        .paths
        .iter()
        .flat_map(|&path| {
            methods.iter().map(move |m| Job {
                path,
                method: m.clone(),
            })
        })
        .collect();
    let settings = RunSettings {
        profile: Profile::Simulation,
        duration_s: args.runs.duration_s,
        workers: args.runs.jobs,
        robotarium: None,
        mcap_dir: None,
    };
    let (outputs, placement) = pool::run_all(&jobs, &scenarios, &settings)?;
    let mut paths = Vec::new();
    for (p, &path) in args.runs.paths.iter().enumerate() {
        let runs: Vec<_> = outputs[p * methods.len()..(p + 1) * methods.len()]
            .iter()
            .collect();
        write_path(&args.out, path, &runs)?;
        paths.push((
            path.as_str().to_string(),
            runs.iter().map(|r| r.metrics.clone()).collect(),
        ));
    }
    let result = AblationResult {
        seed: args.runs.seed,
        duration_s: args.runs.duration_s,
        steps: methods.iter().map(|m| m.label.clone()).collect(),
        paths,
    };
    write_json(&args.out.join("ablation.json"), &result)?;
    write_figure(&args.out, &result)?;
    let md = markdown(&result, &placement);
    std::fs::write(args.out.join("ablation.md"), &md)
        .map_err(|e| Error::io("writing ablation.md", e))?;
    Ok(md)
}

fn write_figure(out: &std::path::Path, r: &AblationResult) -> Result<()> {
    let series = |f: fn(&Metrics) -> f64| -> Vec<Series> {
        r.paths
            .iter()
            .map(|(path, runs)| Series {
                name: path.clone(),
                values: runs.iter().map(f).collect(),
            })
            .collect()
    };
    write_steps(
        out,
        "ablation",
        &[
            ("J~", "J~ (m)", series(|m| m.mean_cost)),
            (
                "references reached",
                "per robot per minute",
                series(|m| m.reached_per_min),
            ),
            ("call time", "mean (ms)", series(|m| m.mean_solve_ms)),
        ],
    )
}

/// The Markdown of `ablation.md`.
pub fn markdown(r: &AblationResult, placement: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# smpc ablation: from pol to milp one departure at a time, seed {}, {} s per run ({placement})\n\nEach step adds one departure to the one before (step 0 is the paper's method as published, the last is ours). reached/min: reference points reached per robot per minute (mean, slowest robot); t: mean controller call.\n\n| Path | Step | J~ | reached/min | slowest | t (ms) | t p99 (ms) | collisions obs/rob/wall | optimal | fallback |\n|---|---|---|---|---|---|---|---|---|---|",
        r.seed, r.duration_s
    );
    for (path, runs) in &r.paths {
        for (k, m) in runs.iter().enumerate() {
            let calls = m.samples.max(1) as f64;
            let count = |x: &str| m.status_counts.get(x).copied().unwrap_or(0) as f64;
            let fallback = 100.0 * (count("fallback_previous") + count("fallback_stop")) / calls;
            let _ = writeln!(
                s,
                "| {path} | {k}: {} | {:.3} | {:.1} | {:.1} | {:.3} | {:.3} | {}/{}/{} | {:.1}% | {:.1}% |",
                r.steps[k],
                m.mean_cost,
                m.reached_per_min,
                m.reached_per_min_min,
                m.mean_solve_ms,
                m.p99_solve_ms,
                m.collisions_obstacle,
                m.collisions_robot,
                m.boundary_violations,
                100.0 * m.optimal_share,
                fallback
            );
        }
    }
    s
}
