//! `smpc compare`: every path with every method (and every solver) on the same scenario,
//! in the layout of the paper's Table I (or Table II for the experiment profile), with its
//! figures, the paper's own values printed beside ours.

pub mod ablation;
mod paper;
pub mod pool;
pub mod table;

pub use paper::{eta_pct, paper_tables, PaperRow, PaperTable, PaperTables, PAPER_TABLES_JSON};
pub use table::{CompareResult, Eta, PathResult};

use crate::controllers::{pol_settings, ControllerKind, Departure, Departures, Method};
use crate::error::{Error, Result};
use crate::output::plot;
use crate::output::{write_json, write_run};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::sim::plant::{PlantKind, Profile};
use crate::sim::SimOutput;
use clap::Args;
use pool::{Job, RunSettings};
use smpc_formulations::MilpSettings;
use smpc_formulations::SolverKind;
use std::path::{Path, PathBuf};

/// `smpc compare` options.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Output folder.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// The paths, seed, duration and parallel runs.
    #[command(flatten)]
    pub runs: RunsArgs,
    /// Controllers to run: eta compares pol with dvz (Table I) and milp with pol, any other
    /// with the first.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "dvz,pol,milp"
    )]
    pub controllers: Vec<ControllerKind>,
    /// Departures from the paper's method for the `pol` and `dvz` columns (`all`: every one).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub departures: Vec<Departure>,
    /// MILP backends; every MILP controller runs once with each.
    #[arg(long, value_delimiter = ',', default_value = "highs")]
    pub solvers: Vec<SolverKind>,
    /// Simulation (Table I) or the Robotarium-like experiment profile (Table II).
    #[arg(long, value_enum, default_value = "simulation")]
    pub profile: Profile,
    /// The plant: ours, or the Robotarium's Python simulator with every controller reached
    /// through a local service (`robotarium`; one run at a time unless `--jobs` says).
    #[arg(long, value_enum, default_value = "ours")]
    pub plant: PlantKind,
    /// Record every run into this folder as an MCAP file for Foxglove
    /// (`<path>_<column>.mcap`).
    #[arg(long, value_name = "DIR")]
    pub mcap: Option<PathBuf>,
    /// With `--plant robotarium`: a python that imports the simulator (`rps`);
    /// `bash scripts/robotarium.sh --setup-only` makes this one with simulator 2.1.0.
    #[arg(long, default_value = "target/robotarium-2.1-venv/bin/python")]
    pub python: PathBuf,
}

/// The runs of `smpc compare` and `smpc ablation`: which paths, on which scenario seed, for
/// how long, how many at once.
#[derive(Debug, Args)]
pub struct RunsArgs {
    /// Paths to run.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "ellipse,cardioid,drop,star"
    )]
    pub paths: Vec<PathKind>,
    /// Scenario seed (the same obstacles and starts for every controller of a path).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated time per run (s).
    #[arg(long, default_value_t = 200.0)]
    pub duration_s: f64,
    /// Runs at once (default: one per core, each pinned to its own core).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// The one-line definition of a column.
pub fn definition(kind: ControllerKind, method: &Method, departures: &Departures) -> String {
    let with = if departures.is_empty() {
        String::new()
    } else {
        format!(
            " with the departures {}",
            departures.label("").trim_start_matches('+')
        )
    };
    let what = match kind {
        ControllerKind::Pol => format!("the paper's method as published{with}: the exact model (7) by forward Euler rolled per sequence, the paper's two modes (a spin on the spot and a pivot arc; their wheel speeds ours) with all-stop only as the fallback of Remark 3.1, one mode per step over N = 5 (32 sequences per robot), the 8-gons (12) with the \"outside at least one facet\" condition (13)-(14) for obstacles and proximal robots (15), cost (16) over t = k .. k+N-1 alone, no margin, no stall rule"),
        ControllerKind::Dvz => format!("the paper's DVZ baseline: cost (16) plus V_dvz (16 beams, r_vz 0.05 m, ours), no constraints, on the same candidate sequences, modes, prediction and reference logic as `pol`{with}; the joint choice by best-response rounds from every robot's own best until no robot improves (at most 10 rounds, the same 8 ms budget)"),
        ControllerKind::Milp => "our method: `pol` with every departure (stop a mode, cost over p_{k+1} .. p_{k+N}, true circles, the `extended` modes, move blocks [1, 1, N - 2] with one-switch sequences and a 16-candidate shortlist, conflict rows, the terminal cost-to-go and tie-break, the stall rule, a margin T v_max, the polish)".to_string(),
        ControllerKind::FixedFacet => "our method with the paper's one facet per robot pair (13b)/(14b)".to_string(),
        ControllerKind::Greedy => "a one-step look-ahead baseline (not in the paper)".to_string(),
        ControllerKind::Cbf => "peer (not in the paper): the Robotarium's go-to-point controller (gain 0.8, 0.15 m/s) with its unicycle barrier certificate (simulator 2.1.0's defaults: safety radius 0.12 m, gain 150, projection 0.03 m) for robot pairs, the circular obstacles and the walls as one QP per sample (Clarabel), wheel speeds scaled to their limit, our reference logic".to_string(),
        ControllerKind::Orca => "peer (not in the paper): ORCA (`dodgy_2d`) for the point 0.03 m ahead of each robot, preferred velocity toward its reference at the largest speed the wheels follow in every direction, obstacles as 16-gons round their circles and the arena as a polygon, horizons 2 s (robots) and 1 s (obstacles), our reference logic".to_string(),
    };
    format!("`{}`: {what}", method.label)
}

fn methods_of(args: &CompareArgs) -> Result<Vec<(ControllerKind, Method, String)>> {
    let departures = Departures::of(&args.departures);
    let mut out = Vec::new();
    for &kind in &args.controllers {
        let solvers: &[SolverKind] = if kind.is_milp() {
            &args.solvers
        } else {
            &[SolverKind::Highs]
        };
        for &solver in solvers {
            let milp = MilpSettings {
                solver,
                ..MilpSettings::default()
            };
            let own = if matches!(kind, ControllerKind::Pol | ControllerKind::Dvz) {
                departures.clone()
            } else {
                Departures::default()
            };
            let mut method = Method::new(kind, &own, &pol_settings(&milp), &milp)?;
            if kind.is_milp() && args.solvers.len() > 1 {
                method.label = format!("{} ({})", method.label, solver.as_str());
            }
            let def = definition(kind, &method, &own);
            out.push((kind, method, def));
        }
    }
    Ok(out)
}

/// A column's label as a file name.
pub(crate) fn slug(label: &str) -> String {
    label
        .replace([' ', '(', ')', '+'], "_")
        .replace("__", "_")
        .trim_matches('_')
        .to_string()
}

fn check_args(args: &CompareArgs) -> Result<()> {
    crate::console::check_duration(args.runs.duration_s)?;
    if args.runs.paths.is_empty() || args.controllers.is_empty() || args.solvers.is_empty() {
        return Err(Error::invalid(
            "paths/controllers/solvers",
            "each needs at least one entry",
        ));
    }
    for s in &args.solvers {
        s.check_built("solvers")?;
    }
    Ok(())
}

/// The robot of the runs: the profile's, or on the Robotarium's simulator its own (2.1.0's).
fn robot_of(args: &CompareArgs) -> smpc_formulations::RobotPreset {
    match args.plant {
        PlantKind::Ours => args.profile.robot(),
        PlantKind::Robotarium => smpc_formulations::RobotPreset::Robotarium21,
    }
}

/// With `--plant robotarium`: the python to run the simulator with (checked to import it)
/// and a local service; one run at a time unless `--jobs` says.
fn robotarium_runs(args: &CompareArgs) -> Result<Option<pool::RobotariumRuns>> {
    if args.plant != PlantKind::Robotarium {
        return Ok(None);
    }
    let imports = std::process::Command::new(&args.python)
        .args(["-c", "import rps.robotarium"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !imports {
        return Err(Error::invalid(
            "python",
            format!(
                "{} does not import the Robotarium simulator (`bash scripts/robotarium.sh --setup-only` makes a venv that does)",
                args.python.display()
            ),
        ));
    }
    Ok(Some(pool::RobotariumRuns {
        python: args.python.clone(),
        url: crate::service::client::spawn_local_server()?,
    }))
}

/// The scenario of every path, for `seed`.
pub fn scenarios(paths: &[PathKind], seed: u64) -> Result<Vec<(PathKind, Scenario)>> {
    paths
        .iter()
        .map(|&p| Scenario::generate(p, seed, &GeneratorSettings::default()).map(|s| (p, s)))
        .collect()
}

/// Writes every run of `path` with its figures under `out/path`.
pub fn write_path(out: &Path, path: PathKind, runs: &[&SimOutput]) -> Result<()> {
    let dir = out.join(path.as_str());
    for run in runs {
        write_run(&dir.join(slug(&run.metrics.controller)), run)?;
    }
    plot::write_trajectories(&dir, "trajectories", runs)?;
    plot::write_costs(&dir, "cost", runs)
}

/// Runs the comparison and writes its files; returns the table as Markdown.
pub fn run(args: &CompareArgs) -> Result<String> {
    check_args(args)?;
    for dir in std::iter::once(&args.out).chain(&args.mcap) {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::io(format!("creating {}", dir.display()), e))?;
    }
    let scenarios: Vec<(PathKind, Scenario)> = scenarios(&args.runs.paths, args.runs.seed)?
        .into_iter()
        .map(|(p, s)| (p, s.with_robot(robot_of(args), None)))
        .collect();
    let methods = methods_of(args)?;
    let jobs: Vec<Job> = args
        .runs
        .paths
        .iter()
        .flat_map(|&path| {
            methods.iter().map(move |(_, method, _)| Job {
                path,
                method: method.clone(),
            })
        })
        .collect();
    let settings = RunSettings {
        profile: args.profile,
        duration_s: args.runs.duration_s,
        workers: args.runs.jobs,
        robotarium: robotarium_runs(args)?,
        mcap_dir: args.mcap.clone(),
    };
    let (outputs, placement) = pool::run_all(&jobs, &scenarios, &settings)?;
    let paper = paper_tables()?;
    let paper_table = match args.profile {
        Profile::Simulation => paper.table_1.clone(),
        Profile::Experiment => paper.table_2.clone(),
    };
    let kinds: Vec<ControllerKind> = methods.iter().map(|(k, _, _)| *k).collect();
    let mut results = Vec::new();
    for (p, &path) in args.runs.paths.iter().enumerate() {
        let runs: Vec<&SimOutput> = outputs[p * methods.len()..(p + 1) * methods.len()]
            .iter()
            .collect();
        write_path(&args.out, path, &runs)?;
        let metrics = runs.iter().map(|r| r.metrics.clone()).collect();
        results.push(table::path_result(path.as_str(), &kinds, metrics));
    }
    let result = CompareResult {
        profile: args.profile.as_str().to_string(),
        seed: args.runs.seed,
        duration_s: args.runs.duration_s,
        placement,
        plant: match args.plant {
            PlantKind::Ours => "ours",
            PlantKind::Robotarium => "robotarium",
        }
        .to_string(),
        definitions: methods.iter().map(|(_, _, d)| d.clone()).collect(),
        paths: results,
        paper: paper_table,
    };
    write_json(&args.out.join("table.json"), &result)?;
    let md = table::markdown(&result, &paper.source);
    std::fs::write(args.out.join("table.md"), &md).map_err(|e| Error::io("writing table.md", e))?;
    Ok(md)
}

/// Where the figures of a path are.
pub fn figures_of(out: &Path, path: PathKind) -> [PathBuf; 2] {
    let d = out.join(path.as_str());
    [d.join("trajectories.png"), d.join("cost.png")]
}
