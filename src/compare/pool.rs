//! The runs of a table on the machine's cores (`crate::workers`), on our plant or the
//! Robotarium's simulator.

use crate::controllers::Method;
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::Scenario;
use crate::service::remote::RemoteController;
use crate::sim::plant::Dynamics;
use crate::sim::plant::Profile;
use crate::sim::robotarium::RobotariumPlant;
use crate::sim::watch::{Unwatched, Watch};
use crate::sim::{controller_scenario, plant_of, simulate_watched, SimOptions, SimOutput};
use crate::watchers::mcap_recording;
use crate::workers::{run_on_workers, Placement};
use indicatif::MultiProgress;
use smpc_formulations::Controller;
use std::path::PathBuf;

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
    /// Every run recorded into this folder as MCAP, when set.
    pub mcap_dir: Option<PathBuf>,
}

fn run_job(
    job: &Job,
    base: &Scenario,
    settings: &RunSettings,
    pb: &indicatif::ProgressBar,
) -> Result<SimOutput> {
    let scenario = job.method.scenario(base);
    let options = SimOptions::new(settings.profile, settings.duration_s);
    let mut watch: Box<dyn Watch> = match &settings.mcap_dir {
        Some(dir) => {
            let name = format!("{}_{}.mcap", job.path, super::slug(&job.method.label));
            mcap_recording(&dir.join(name))?
        }
        None => Box::new(Unwatched),
    };
    let mut run_on = |controller: &mut dyn Controller, plant: &mut dyn Dynamics| {
        simulate_watched(
            &scenario,
            controller,
            plant,
            &options,
            Some(pb),
            watch.as_mut(),
        )
    };
    let mut run = match &settings.robotarium {
        None => {
            let mut controller = job.method.controller.build()?;
            run_on(controller.as_mut(), &mut plant_of(&scenario, &options))?
        }
        Some(r) => {
            let seen = controller_scenario(&scenario, settings.profile);
            let spec = job.method.controller.spec()?;
            let mut remote = RemoteController::new(&r.url, &seen, spec)?;
            let mut plant =
                RobotariumPlant::start(&r.python, &scenario.starts, scenario.robot, scenario.seed)?;
            let run = run_on(&mut remote, &mut plant)?;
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
    let on_robotarium = settings.robotarium.is_some();
    let asked = settings.workers.or(on_robotarium.then_some(1));
    let mut placement = Placement::for_jobs(jobs.len(), asked, !on_robotarium);
    if on_robotarium {
        placement.text = format!("{} run(s) at once, each the Robotarium simulator in python with the controller behind a local service, not pinned", placement.workers);
    }
    let multi = MultiProgress::new();
    if !crate::console::is_interactive() {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let outputs = run_on_workers(jobs, &placement, |job| {
        let Some((_, scenario)) = scenarios.iter().find(|(p, _)| *p == job.path) else {
            return Err(Error::invalid(
                "paths",
                format!("no scenario for {}", job.path),
            ));
        };
        let label = format!("{} {}", job.path, job.method.label);
        let pb = multi.add(crate::console::progress_bar(&label));
        let out = run_job(job, scenario, settings, &pb);
        pb.finish_and_clear();
        out
    })?;
    Ok((outputs, placement.text))
}
