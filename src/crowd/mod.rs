//! `smpc crowd`: seeded episodes of robots crossing to their goals among walkers, every
//! controller on the identical episodes, summed up in `crowd.json`, a table and a figure of
//! one episode (`docs/crowd.md`).

pub mod episode;
pub mod score;

use crate::controllers::{make_controller, ControllerKind};
use crate::error::{Error, Result};
use crate::sim::plant::Profile;
use crate::sim::walkers::{WalkerKind, WalkerSettings};
use crate::sim::{simulate, SimOptions, SimOutput};
use crate::workers::{run_on_workers, Placement};
use clap::Args;
use episode::{episode, Course, Episode};
use score::{ControllerSummary, EpisodeScore};
use serde::{Deserialize, Serialize};
use smpc_formulations::{MilpSettings, ModePreset};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Most episodes one command runs.
pub const MAX_EPISODES: usize = 10_000;
/// Most walkers in an episode.
pub const MAX_WALKERS: usize = 50;

/// `smpc crowd` options.
#[derive(Debug, Args)]
pub struct CrowdArgs {
    /// Episodes, seeds `seed` .. `seed + episodes - 1`.
    #[arg(long, default_value_t = 20)]
    pub episodes: usize,
    /// What the robots do: `swap` (each to the antipode through the middle), or one lap of
    /// one of the paper's paths in its scene (`ellipse`, `cardioid`, `drop`, `star`).
    #[arg(long, value_enum, default_value = "swap")]
    pub course: Course,
    /// Robots per episode.
    #[arg(long, default_value_t = 5)]
    pub robots: usize,
    /// Walkers in the arena at any time.
    #[arg(long, default_value_t = 5)]
    pub walkers: usize,
    /// How walkers move: `cv` straight on, blind to the robots; `reactive` ORCA.
    #[arg(long, value_enum, default_value = "cv")]
    pub walker_kind: WalkerKind,
    /// Controllers, each on the identical episodes.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "milp,pol,orca,cbf"
    )]
    pub controllers: Vec<ControllerKind>,
    /// The first episode's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/crowd")]
    pub out: PathBuf,
    /// Runs at once (default: one per core, each pinned to its own core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// The robots' mode library (`agile`: spot rotations at the wheels' full speed;
    /// `extended`: at half of it; `paper`).
    #[arg(long, default_value = "agile")]
    pub modes: ModePreset,
}

/// What `crowd.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrowdResult {
    /// What the robots do.
    pub course: Course,
    /// Robots per episode.
    pub robots: usize,
    /// The robots' mode library.
    pub modes: ModePreset,
    /// Walkers per episode.
    pub walkers: usize,
    /// Their kind.
    pub walker_kind: WalkerKind,
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// How the runs were placed on the cores.
    pub placement: String,
    /// Per controller, its summary.
    pub controllers: BTreeMap<String, ControllerSummary>,
    /// Per controller, every episode's score.
    pub episodes: BTreeMap<String, Vec<EpisodeScore>>,
}

/// One run: a controller on an episode.
struct Job {
    kind: ControllerKind,
    seed: u64,
}

/// Checks the arguments, naming the flag.
fn check(args: &CrowdArgs) -> Result<()> {
    if args.episodes == 0 || args.episodes > MAX_EPISODES {
        return Err(Error::invalid("--episodes", format!("1 to {MAX_EPISODES}")));
    }
    if args.walkers > MAX_WALKERS {
        return Err(Error::invalid(
            "--walkers",
            format!("at most {MAX_WALKERS}"),
        ));
    }
    if args.controllers.is_empty() {
        return Err(Error::invalid("--controllers", "at least one"));
    }
    episode(args.seed, args.robots, args.course, args.modes).map(|_| ())
}

/// The options of one episode's run: up to twice its longest nominal time, ended once every
/// robot has finished (at its goal, or round its lap), among the walkers of its seed.
fn options(e: &Episode, args: &CrowdArgs, seed: u64) -> SimOptions {
    let mut options = SimOptions::new(Profile::Simulation, 2.0 * e.nominal_s());
    options.walkers = Some(WalkerSettings::new(args.walker_kind, args.walkers, seed));
    options.stop_when_all_reached = Some(e.references_to_reach());
    options
}

/// Runs the benchmark with the MILP controllers on `milp`; returns the table it wrote.
pub fn run(args: &CrowdArgs, milp: &MilpSettings) -> Result<String> {
    check(args)?;
    let seeds: Vec<u64> = (0..args.episodes as u64).map(|k| args.seed + k).collect();
    let jobs: Vec<Job> = args
        .controllers
        .iter()
        .flat_map(|&kind| seeds.iter().map(move |&seed| Job { kind, seed }))
        .collect();
    let placement = Placement::for_jobs(jobs.len(), args.jobs, true);
    let bar = crate::console::progress_bar("crowd");
    bar.set_length(jobs.len() as u64);
    let runs = run_on_workers(&jobs, &placement, |job| {
        let e = episode(job.seed, args.robots, args.course, args.modes)?;
        let mut controller = make_controller(job.kind, milp)?;
        let run = simulate(
            &e.scenario,
            controller.as_mut(),
            &options(&e, args, job.seed),
            None,
        )?;
        bar.inc(1);
        Ok(Outcome {
            score: EpisodeScore::of(job.seed, &e, &run),
            solved_share: run.metrics.solved_share,
            run: (job.seed == args.seed).then_some(run),
        })
    })?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::io(format!("creating {}", args.out.display()), e))?;
    let mut result = CrowdResult {
        course: args.course,
        robots: args.robots,
        modes: args.modes,
        walkers: args.walkers,
        walker_kind: args.walker_kind,
        seeds: seeds.clone(),
        placement: placement.text.clone(),
        controllers: BTreeMap::new(),
        episodes: BTreeMap::new(),
    };
    let mut first_runs: Vec<SimOutput> = Vec::new();
    for (k, kind) in args.controllers.iter().enumerate() {
        let mine = &runs[k * seeds.len()..(k + 1) * seeds.len()];
        let scores: Vec<EpisodeScore> = mine.iter().map(|r| r.score.clone()).collect();
        let calls: Vec<f64> = scores
            .iter()
            .flat_map(|s| s.call_ms.iter().copied())
            .collect();
        let solved = mine.iter().map(|r| r.solved_share).sum::<f64>() / mine.len().max(1) as f64;
        result.controllers.insert(
            kind.as_str().to_string(),
            ControllerSummary::of(&scores, &calls, solved),
        );
        result.episodes.insert(kind.as_str().to_string(), scores);
        first_runs.extend(mine.first().and_then(|r| r.run.clone()));
    }
    crate::output::write_json(&args.out.join("crowd.json"), &result)?;
    let refs: Vec<&SimOutput> = first_runs.iter().collect();
    crate::output::plot::write_trajectories(&args.out, "crowd_episode", &refs)?;
    let table = markdown(&result, args);
    std::fs::write(args.out.join("crowd.md"), &table)
        .map_err(|e| Error::io("writing crowd.md", e))?;
    Ok(table)
}

/// One run's outcome; the run itself kept for the first episode (its figure).
struct Outcome {
    score: EpisodeScore,
    solved_share: f64,
    run: Option<SimOutput>,
}

/// The table of `result`.
pub fn markdown(result: &CrowdResult, args: &CrowdArgs) -> String {
    let mut out = format!(
        "{} episodes (seeds {}..={}), {}, {} robots ({} modes), {} {} walkers; {}\n\n",
        result.seeds.len(),
        result.seeds.first().copied().unwrap_or(0),
        result.seeds.last().copied().unwrap_or(0),
        result.course.as_str(),
        result.robots,
        result.modes.as_str(),
        result.walkers,
        result.walker_kind.as_str(),
        result.placement
    );
    out.push_str("| controller | success | robot-at-fault contacts | contacts | timeouts | mean time to goal (s) | min separation (m) | p50 call (ms) | p99 call (ms) | solved |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for kind in &args.controllers {
        let Some(c) = result.controllers.get(kind.as_str()) else {
            continue;
        };
        out.push_str(&format!(
            "| {} | {:.3} | {} | {} | {} | {} | {:.4} | {:.2} | {:.2} | {:.3} |\n",
            kind.as_str(),
            c.success_rate,
            c.robot_at_fault_collisions,
            c.collisions,
            c.timeouts,
            c.mean_time_to_goal_s
                .map_or_else(|| "-".to_string(), |t| format!("{t:.2}")),
            c.min_separation_m,
            c.p50_ms,
            c.p99_ms,
            c.solved_share
        ));
    }
    out
}
