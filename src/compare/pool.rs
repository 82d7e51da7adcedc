//! The runs of a table on the machine's cores: one worker per core, each pinned to its own
//! core when there are enough, so that the call times of concurrent runs do not share one.

use crate::controllers::Method;
use crate::error::{Error, Result};
use crate::paths::PathKind;
use crate::plant::Profile;
use crate::scenario::Scenario;
use crate::sim::{simulate, SimOptions, SimOutput};
use indicatif::MultiProgress;
use std::collections::VecDeque;
use std::sync::{mpsc, Mutex};

/// One run of a table: a path's scenario with one method.
#[derive(Debug, Clone)]
pub struct Job {
    /// The path.
    pub path: PathKind,
    /// What runs on it.
    pub method: Method,
}

/// How the runs are timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Simulation or experiment profile.
    pub profile: Profile,
    /// Simulated time per run (s).
    pub duration_s: f64,
    /// Runs at once (default: one per core).
    pub workers: Option<usize>,
}

fn run_job(
    job: &Job,
    base: &Scenario,
    settings: &RunSettings,
    pb: &indicatif::ProgressBar,
) -> Result<SimOutput> {
    let scenario = job.method.scenario(base);
    let mut controller = job.method.controller.build()?;
    let options = SimOptions::new(settings.profile, settings.duration_s);
    let mut run = simulate(&scenario, controller.as_mut(), &options, Some(pb))?;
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
    let workers = settings
        .workers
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
