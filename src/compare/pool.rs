//! The runs of a table on the machine's cores: one worker per core, each pinned to its own
//! core when there are enough, so that the call times of concurrent runs do not share one.

use crate::controllers::Method;
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::Scenario;
use crate::service::remote::RemoteController;
use crate::sim::plant::Profile;
use crate::sim::robotarium::RobotariumPlant;
use crate::sim::{controller_scenario, simulate, simulate_on, SimOptions, SimOutput};
use indicatif::MultiProgress;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{mpsc, Mutex};

/// One run of a table: a path's scenario with one method.
#[derive(Debug, Clone)]
pub struct Job {
    /// The path.
    pub path: PathKind,
    /// What runs on it.
    pub method: Method,
}

/// The Robotarium's simulator as the plant: the python that runs it and the service the
/// controllers are reached through.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotariumRuns {
    /// A python that imports the simulator (`rps`).
    pub python: PathBuf,
    /// The local service's address.
    pub url: String,
}

/// How the runs are timed, and on what.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Simulation or experiment profile.
    pub profile: Profile,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// Runs at once (default: one per core).
    pub workers: Option<usize>,
    /// The Robotarium's simulator instead of our plant, when set.
    pub robotarium: Option<RobotariumRuns>,
}

fn run_job(
    job: &Job,
    base: &Scenario,
    settings: &RunSettings,
    pb: &indicatif::ProgressBar,
) -> Result<SimOutput> {
    let scenario = job.method.scenario(base);
    let options = SimOptions::new(settings.profile, settings.duration_s);
    let mut run = match &settings.robotarium {
        None => {
            let mut controller = job.method.controller.build()?;
            simulate(&scenario, controller.as_mut(), &options, Some(pb))?
        }
        Some(r) => {
            let seen = controller_scenario(&scenario, settings.profile);
            let spec = job.method.controller.spec()?;
            let mut remote = RemoteController::new(&r.url, &seen, spec)?;
            let mut plant =
                RobotariumPlant::start(&r.python, &scenario.starts, scenario.robot, scenario.seed)?;
            let run = simulate_on(&scenario, &mut remote, &mut plant, &options, Some(pb))?;
            remote.close()?;
            run
        }
    };
    run.metrics.controller = job.method.label.clone();
    Ok(run)
}

/// Runs every job; the outputs in job order, and how the runs were placed on cores.
pub fn run_all(
    jobs: &[Job],
    scenarios: &[(PathKind, Scenario)],
    settings: &RunSettings,
) -> Result<(Vec<SimOutput>, String)> {
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let on_robotarium = settings.robotarium.is_some();
    let workers = settings
        .workers
        .unwrap_or(if on_robotarium { 1 } else { cores.len().max(1) })
        .clamp(1, jobs.len().max(1));
    // a pinned thread's child process would share its core
    let pinned = workers <= cores.len() && !on_robotarium;
    let placement = if on_robotarium {
        format!("{workers} run(s) at once, each the Robotarium simulator in python with the controller behind a local service, not pinned")
    } else if pinned {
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
            let (queue, multi) = (&queue, &multi);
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
                    let label = format!("{} {}", job.path, job.method.label);
                    let pb = multi.add(crate::console::progress_bar(&label));
                    let out = run_job(&job, scenario, settings, &pb);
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
    let outputs = outputs
        .into_iter()
        .enumerate()
        .map(|(k, o)| o.ok_or_else(|| Error::invalid("jobs", format!("run {k} did not finish"))))
        .collect::<Result<_>>()?;
    Ok((outputs, placement))
}
