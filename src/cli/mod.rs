//! The command line, one file a command: `simulate`, `serve`; the scenario source and the
//! MILP's flags that several commands share; the other commands' arguments live beside
//! their code (`bench/`, `compare/`, `solvers/`).

pub mod milp_args;
pub mod serve;
pub mod simulate;
pub mod source;

use crate::console::{check_duration, say};
use crate::error::Result;
use clap::{Args, Parser, Subcommand};
pub use milp_args::MilpArgs;
pub use serve::ServeArgs;
pub use simulate::SimulateArgs;
pub use source::ScenarioSource;

/// smpc: switching MPC for collision-free path tracking of differential-drive robot teams.
#[derive(Debug, Parser)]
#[command(name = "smpc", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The sub-commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one controller in closed loop on one scenario and write metrics, trajectory and figures.
    Simulate(SimulateArgs),
    /// Print a generated scenario as JSON (load it again with --scenario).
    Scenario(ScenarioArgs),
    /// Benchmark the MILP's per-sample time in closed loop and its growth with N and robots.
    Bench(crate::bench::BenchArgs),
    /// Run every path with every controller (the paper's Table I / II, Fig. 4 and 5).
    Compare(crate::compare::CompareArgs),
    /// From the paper's method to ours one departure at a time, on every path.
    Ablation(crate::compare::ablation::AblationArgs),
    /// Serve the optimiser over HTTP (see api/openapi.yaml).
    Serve(ServeArgs),
    /// Benchmark the HTTP service: round trip vs solve, and many fleets at 30 Hz.
    BenchHttp(crate::bench::http::BenchHttpArgs),
    /// Benchmark replicas behind HAProxy: fleets served at p99 <= 33 ms per replica core.
    BenchReplicas(crate::bench::replicas::BenchReplicasArgs),
    /// Robots crossing to their goals among walkers: seeded episodes, every controller.
    Crowd(CrowdCommand),
    /// Solve the models a run recorded (`simulate --record-models`) again with every backend.
    Solvers(crate::solvers::SolversArgs),
}

/// `smpc scenario`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// The scenario.
    #[command(flatten)]
    pub source: ScenarioSource,
}

/// `smpc crowd`: the benchmark's own options and the MILP's flags.
#[derive(Debug, Args)]
pub struct CrowdCommand {
    /// Episodes, walkers, controllers, output.
    #[command(flatten)]
    pub crowd: crate::crowd::CrowdArgs,
    /// The MILP controllers' settings.
    #[command(flatten)]
    pub milp: MilpArgs,
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(&a),
        Command::Scenario(a) => say(&a.source.load()?.to_json()?),
        Command::Bench(a) => crate::bench::run(&a),
        Command::Crowd(a) => say(&crate::crowd::run(&a.crowd, &a.milp.settings()?)?),
        Command::Serve(a) => serve::serve(&a),
        Command::BenchHttp(a) => match (a.abusers, a.tenants) {
            (Some(k), _) => {
                check_duration(a.duration_s)?;
                crate::bench::abuse::run(k, a.good_fleets, a.duration_s)
            }
            (None, Some(k)) => {
                check_duration(a.duration_s)?;
                crate::bench::tenants::run(k, a.duration_s)
            }
            (None, None) => crate::bench::http::run(&a),
        },
        Command::BenchReplicas(a) => crate::bench::replicas::run(&a),
        Command::Solvers(a) => crate::solvers::run(&a),
        Command::Ablation(a) => {
            say(&crate::compare::ablation::run(&a)?)?;
            say(&format!(
                "wrote {} {} {}",
                a.out.join("ablation.md").display(),
                a.out.join("ablation.json").display(),
                a.out.join("ablation.png").display()
            ))
        }
        Command::Compare(a) => {
            let md = crate::compare::run(&a)?;
            say(&md)?;
            for p in &a.runs.paths {
                let [t, c] = crate::compare::figures_of(&a.out, *p);
                say(&format!("figures: {} {}", t.display(), c.display()))?;
            }
            say(&format!(
                "tables: {} {}",
                a.out.join("table.md").display(),
                a.out.join("table.json").display()
            ))
        }
    }
}
