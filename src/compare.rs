//! `smpc compare`: every path with every controller (and every solver) on the same scenario,
//! in the layout of the paper's Table I (or Table II for the experiment profile), with its
//! figures, the paper's own values printed beside ours.

use crate::controllers::{make_controller, ControllerKind};
use crate::error::{Error, Result};
use crate::metrics::Metrics;
use crate::output::{write_json, write_run};
use crate::paths::PathKind;
use crate::plant::Profile;
use crate::plot;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::sim::{simulate, SimOptions, SimOutput};
use clap::Args;
use indicatif::MultiProgress;
use serde::{Deserialize, Serialize};
use smpc_formulations::milp::MilpSettings;
use smpc_formulations::solve::SolverKind;
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Mutex};

/// `smpc compare` options.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Output folder.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Paths to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "ellipse,cardioid,drop,star"
    )]
    pub paths: Vec<PathKind>,
    /// Controllers to run; the first is the reference of the eta columns (the paper's DVZ).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "dvz,milp")]
    pub controllers: Vec<ControllerKind>,
    /// MILP backends; every MILP controller runs once with each.
    #[arg(long, value_delimiter = ',', default_value = "highs")]
    pub solvers: Vec<SolverKind>,
    /// Scenario seed (the same obstacles and starts for every controller of a path).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated time per run (s).
    #[arg(long, default_value_t = 200.0)]
    pub duration_s: f64,
    /// Simulation (Table I) or the Robotarium-like experiment profile (Table II).
    #[arg(long, value_enum, default_value = "simulation")]
    pub profile: Profile,
    /// Runs at once (default: one per core, each pinned to its own core).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// One row of the paper's tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// Path.
    pub path: String,
    /// J-tilde of the DVZ SMPC.
    pub j_dvz: f64,
    /// J-tilde of the polytope SMPC.
    pub j_pol: f64,
    /// eta_J (%).
    pub eta_j_pct: f64,
    /// t of the DVZ SMPC (s).
    pub t_dvz_s: f64,
    /// t of the polytope SMPC (s).
    pub t_pol_s: f64,
    /// eta_t (%).
    pub eta_t_pct: f64,
}

/// One of the paper's tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperTable {
    /// Its caption.
    pub title: String,
    /// Its rows.
    pub rows: Vec<PaperRow>,
}

/// The paper's Tables I and II (`data/paper_tables.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperTables {
    /// Where the numbers come from.
    pub source: String,
    /// Table I, simulation.
    pub table_1: PaperTable,
    /// Table II, Robotarium.
    pub table_2: PaperTable,
}

/// The paper's values, kept in the repository.
pub const PAPER_TABLES_JSON: &str = include_str!("../data/paper_tables.json");

/// Parses the paper's values.
pub fn paper_tables() -> Result<PaperTables> {
    serde_json::from_str(PAPER_TABLES_JSON).map_err(|e| Error::Json {
        context: "data/paper_tables.json".into(),
        source: e,
    })
}

/// eta in percent with the paper's sign: positive when `other` is better (lower) than `reference`.
pub fn eta_pct(reference: f64, other: f64) -> f64 {
    if reference == 0.0 {
        0.0
    } else {
        100.0 * (reference - other) / reference
    }
}

#[derive(Debug, Clone)]
struct Job {
    path: PathKind,
    controller: ControllerKind,
    solver: SolverKind,
    label: String,
}

/// The numbers of one path in `table.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PathResult {
    /// Path.
    pub path: String,
    /// Controller labels, in column order.
    pub controllers: Vec<String>,
    /// J-tilde per controller.
    pub mean_cost: Vec<f64>,
    /// eta_J (%) of every controller against the first.
    pub eta_j_pct: Vec<f64>,
    /// Mean call time per controller (s).
    pub mean_time_s: Vec<f64>,
    /// eta_t (%) against the first.
    pub eta_t_pct: Vec<f64>,
    /// Each run's metrics.
    pub runs: Vec<Metrics>,
}

/// All of `table.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResult {
    /// `simulation` or `experiment`.
    pub profile: String,
    /// Scenario seed.
    pub seed: u64,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// How the runs were placed on cores.
    pub placement: String,
    /// Per path.
    pub paths: Vec<PathResult>,
    /// The paper's table for this profile, for reference.
    pub paper: PaperTable,
}

fn jobs_of(args: &CompareArgs) -> Vec<Job> {
    let mut jobs = Vec::new();
    for &path in &args.paths {
        for &controller in &args.controllers {
            if controller.is_milp() {
                for &solver in &args.solvers {
                    let label = if args.solvers.len() > 1 {
                        format!("{} ({})", controller.as_str(), solver.as_str())
                    } else {
                        controller.as_str().to_string()
                    };
                    jobs.push(Job {
                        path,
                        controller,
                        solver,
                        label,
                    });
                }
            } else {
                jobs.push(Job {
                    path,
                    controller,
                    solver: SolverKind::Highs,
                    label: controller.as_str().to_string(),
                });
            }
        }
    }
    jobs
}

fn run_job(
    job: &Job,
    scenario: &Scenario,
    args: &CompareArgs,
    pb: &indicatif::ProgressBar,
) -> Result<SimOutput> {
    let settings = MilpSettings {
        solver: job.solver,
        ..MilpSettings::default()
    };
    let mut controller = make_controller(job.controller, &settings)?;
    let mut run = simulate(
        scenario,
        controller.as_mut(),
        &SimOptions::new(args.profile, args.duration_s),
        Some(pb),
    )?;
    run.metrics.controller = job.label.clone();
    Ok(run)
}

fn slug(label: &str) -> String {
    label
        .replace([' ', '(', ')'], "_")
        .replace("__", "_")
        .trim_matches('_')
        .to_string()
}

/// Runs the comparison and writes its files; returns the table as Markdown.
pub fn run(args: &CompareArgs) -> Result<String> {
    crate::console::check_duration(args.duration_s)?;
    if args.paths.is_empty() || args.controllers.is_empty() || args.solvers.is_empty() {
        return Err(Error::invalid(
            "paths/controllers/solvers",
            "each needs at least one entry",
        ));
    }
    for s in &args.solvers {
        if !s.is_available() {
            return Err(Error::invalid(
                "solvers",
                format!(
                    "`{}` is not in this build (build with --features {})",
                    s.as_str(),
                    s.as_str()
                ),
            ));
        }
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::io(format!("creating {}", args.out.display()), e))?;
    let scenarios: Vec<(PathKind, Scenario)> = args
        .paths
        .iter()
        .map(|&p| Scenario::generate(p, args.seed, &GeneratorSettings::default()).map(|s| (p, s)))
        .collect::<Result<_>>()?;
    let jobs = jobs_of(args);
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let workers = args
        .jobs
        .unwrap_or(cores.len().max(1))
        .clamp(1, jobs.len().max(1));
    let pinned = workers <= cores.len();
    let placement = if pinned {
        format!(
            "{workers} run(s) at once, each worker thread pinned to its own core ({} cores)",
            cores.len()
        )
    } else {
        format!(
            "{workers} run(s) at once on {} core(s), not pinned: timings share cores",
            cores.len()
        )
    };
    let queue = Mutex::new(jobs.iter().cloned().enumerate().collect::<VecDeque<_>>());
    let multi = MultiProgress::new();
    if !crate::console::is_interactive() {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let (tx, rx) = mpsc::channel::<(usize, Result<SimOutput>)>();
    std::thread::scope(|scope| {
        for w in 0..workers {
            let tx = tx.clone();
            let queue = &queue;
            let scenarios = &scenarios;
            let multi = &multi;
            let core = if pinned { cores.get(w).copied() } else { None };
            scope.spawn(move || {
                if let Some(c) = core {
                    core_affinity::set_for_current(c);
                }
                loop {
                    let next = queue.lock().ok().and_then(|mut q| q.pop_front());
                    let Some((k, job)) = next else { break };
                    let Some((_, scenario)) = scenarios.iter().find(|(p, _)| *p == job.path) else {
                        break;
                    };
                    let pb = multi.add(crate::console::progress_bar(&format!(
                        "{} {}",
                        job.path, job.label
                    )));
                    let out = run_job(&job, scenario, args, &pb);
                    pb.finish_and_clear();
                    if tx.send((k, out)).is_err() {
                        break;
                    }
                }
            });
        }
    });
    drop(tx);
    let mut outputs: Vec<Option<SimOutput>> = (0..jobs.len()).map(|_| None).collect();
    for (k, out) in rx {
        outputs[k] = Some(out?);
    }
    let outputs: Vec<SimOutput> = outputs
        .into_iter()
        .enumerate()
        .map(|(k, o)| o.ok_or_else(|| Error::invalid("jobs", format!("run {k} did not finish"))))
        .collect::<Result<_>>()?;

    let paper = paper_tables()?;
    let paper_table = match args.profile {
        Profile::Simulation => paper.table_1.clone(),
        Profile::Experiment => paper.table_2.clone(),
    };
    let mut results = Vec::new();
    for &path in &args.paths {
        let runs: Vec<&SimOutput> = jobs
            .iter()
            .zip(&outputs)
            .filter(|(j, _)| j.path == path)
            .map(|(_, o)| o)
            .collect();
        let dir = args.out.join(path.as_str());
        for run in &runs {
            write_run(&dir.join(slug(&run.metrics.controller)), run)?;
        }
        plot::write_trajectories(&dir, "trajectories", &runs)?;
        plot::write_costs(&dir, "cost", &runs)?;
        let j: Vec<f64> = runs.iter().map(|r| r.metrics.mean_cost).collect();
        let t: Vec<f64> = runs.iter().map(|r| r.metrics.mean_solve_ms / 1e3).collect();
        results.push(PathResult {
            path: path.to_string(),
            controllers: runs.iter().map(|r| r.metrics.controller.clone()).collect(),
            eta_j_pct: j.iter().map(|&x| eta_pct(j[0], x)).collect(),
            eta_t_pct: t.iter().map(|&x| eta_pct(t[0], x)).collect(),
            mean_cost: j,
            mean_time_s: t,
            runs: runs.iter().map(|r| r.metrics.clone()).collect(),
        });
    }
    let result = CompareResult {
        profile: args.profile.as_str().to_string(),
        seed: args.seed,
        duration_s: args.duration_s,
        placement,
        paths: results,
        paper: paper_table,
    };
    write_json(&args.out.join("table.json"), &result)?;
    let md = table_markdown(&result, &paper.source);
    std::fs::write(args.out.join("table.md"), &md).map_err(|e| Error::io("writing table.md", e))?;
    Ok(md)
}

fn fmt_pct(x: f64) -> String {
    format!("{x:.1}%")
}

/// The Markdown of `table.md`: ours in the layout of the paper's table, then the paper's.
pub fn table_markdown(r: &CompareResult, source: &str) -> String {
    let mut s = String::new();
    let labels = r
        .paths
        .first()
        .map(|p| p.controllers.clone())
        .unwrap_or_default();
    let reference = labels.first().cloned().unwrap_or_default();
    let _ = writeln!(
        s,
        "# smpc compare: {} profile, seed {}, {} s per run\n\nOurs (J~ in m; t = mean controller call, build + solve, in s; eta against `{reference}`, positive when better; {}).\n",
        r.profile, r.seed, r.duration_s, r.placement
    );
    let mut header = vec!["Path".to_string()];
    header.extend(labels.iter().map(|c| format!("J~ {c}")));
    header.extend(labels.iter().skip(1).map(|c| format!("eta_J {c} (%)")));
    header.extend(labels.iter().map(|c| format!("t {c} (s)")));
    header.extend(labels.iter().skip(1).map(|c| format!("eta_t {c} (%)")));
    header.extend(
        labels
            .iter()
            .map(|c| format!("collisions obs/rob/wall {c}")),
    );
    header.extend(
        labels
            .iter()
            .map(|c| format!("min clearance obs/rob (m) {c}")),
    );
    header.extend(labels.iter().map(|c| format!("optimal {c}")));
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
    for p in &r.paths {
        let mut row = vec![p.path.clone()];
        row.extend(p.mean_cost.iter().map(|x| format!("{x:.3}")));
        row.extend(p.eta_j_pct.iter().skip(1).map(|x| fmt_pct(*x)));
        row.extend(p.mean_time_s.iter().map(|x| format!("{x:.5}")));
        row.extend(p.eta_t_pct.iter().skip(1).map(|x| fmt_pct(*x)));
        row.extend(p.runs.iter().map(|m| {
            format!(
                "{}/{}/{}",
                m.collisions_obstacle, m.collisions_robot, m.boundary_violations
            )
        }));
        row.extend(p.runs.iter().map(|m| {
            format!(
                "{:.4}/{:.4}",
                m.min_obstacle_clearance_m, m.min_robot_clearance_m
            )
        }));
        row.extend(p.runs.iter().map(|m| {
            if m.status_counts.contains_key("searched") {
                "n/a (search)".to_string()
            } else {
                fmt_pct(100.0 * m.optimal_share)
            }
        }));
        let _ = writeln!(s, "| {} |", row.join(" | "));
    }
    let _ = writeln!(
        s,
        "\nThe paper's values, {} ({}), for reference; not ours:\n\n| Path | J~ dvz | J~ pol | eta_J (%) | t dvz (s) | t pol (s) | eta_t (%) |\n|---|---|---|---|---|---|---|",
        r.paper.title, source
    );
    for p in &r.paper.rows {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {} | {} | {} | {} |",
            p.path,
            p.j_dvz,
            p.j_pol,
            fmt_pct(p.eta_j_pct),
            p.t_dvz_s,
            p.t_pol_s,
            fmt_pct(p.eta_t_pct)
        );
    }
    s
}

/// Where the figures of a path are.
pub fn figures_of(out: &Path, path: PathKind) -> [PathBuf; 2] {
    let d = out.join(path.as_str());
    [d.join("trajectories.png"), d.join("cost.png")]
}
