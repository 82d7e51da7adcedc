//! `smpc simulate`: one controller in closed loop on one scenario, its files and summary.

use crate::cli::milp_args::MilpArgs;
use crate::cli::source::ScenarioSource;
use crate::console::{check_duration, progress_bar, say};
use crate::controllers::{pol_settings, ControllerKind, Departure, Departures, Method, Runs};
use crate::error::{Error, Result};
use crate::output::write_run;
use crate::scenario::Scenario;
use crate::sim::metrics::percentile;
use crate::sim::plant::Profile;
use crate::sim::{plant_of, simulate_watched, SimOptions};
use crate::solvers::record::ModelRecorder;
use crate::watchers::LiveArgs;
use clap::Args;
use smpc_formulations::Controller;
use smpc_formulations::ControllerSpec;
use smpc_formulations::Settings;
use std::path::PathBuf;
use std::sync::Arc;

/// `smpc simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario.
    #[command(flatten)]
    pub source: ScenarioSource,
    /// Controller.
    #[arg(long, value_enum, default_value = "milp")]
    pub controller: ControllerKind,
    /// Simulated time (s).
    #[arg(long, default_value_t = 200.0)]
    pub duration_s: f64,
    /// Simulation (ideal plant) or experiment (Robotarium-like disturbances).
    #[arg(long, value_enum, default_value = "simulation")]
    pub profile: Profile,
    /// Output folder.
    #[arg(long, default_value = "out/simulate")]
    pub out: PathBuf,
    /// Ask a running `smpc serve` (http://host:port) instead of solving in process.
    #[arg(long)]
    pub server: Option<String>,
    /// With `--server`: a file whose first line is the API key to send.
    #[arg(long, requires = "server")]
    pub api_key_file: Option<PathBuf>,
    /// Departures from the paper's method for `pol` and `dvz` (`all`: every one; `dvz` then
    /// searches as `milp` does).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub departures: Vec<Departure>,
    /// MILP options.
    #[command(flatten)]
    pub milp: MilpArgs,
    /// The live view.
    #[command(flatten)]
    pub live: LiveArgs,
    /// `dvz`: r_vz, the depth of the virtual zone beyond the robot's body (m; default 0.05).
    #[arg(long)]
    pub zone_radius_m: Option<f64>,
    /// Write every model the MILP solver is given into this folder, as MPS files with an
    /// index of what the solver made of each (replay them with `smpc solvers`).
    #[arg(long)]
    pub record_models: Option<PathBuf>,
}

impl SimulateArgs {
    /// The method this run is, and the scenario it runs on.
    fn method(&self) -> Result<(Method, Scenario)> {
        let milp = self.milp.settings()?;
        let departures = Departures::of(&self.departures);
        let mut method = Method::new(self.controller, &departures, &pol_settings(&milp), &milp)?;
        if let Some(r_vz) = self.zone_radius_m {
            let Runs::Spec(ControllerSpec::Dvz(dvz)) = &mut method.controller else {
                return Err(Error::invalid("zone_radius_m", "applies to dvz only"));
            };
            dvz.zone_radius_m = r_vz;
            dvz.validate()?;
        }
        if method.modes.is_some() && self.source.modes.is_some() {
            return Err(Error::invalid(
                "modes",
                "pol and dvz take their modes from --departures (extended-modes)",
            ));
        }
        let mut base = self.source.load()?;
        if self.source.robot.is_none() && self.source.scenario.is_none() {
            // generated scenarios take the profile's robot
            base = base.with_robot(self.profile.robot(), self.source.modes);
        }
        let scenario = method.scenario(&base);
        Ok((method, scenario))
    }
}

/// The first key of an API key file (one key a line, `#` comments).
fn read_api_key(path: &std::path::Path) -> Result<String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .ok_or_else(|| Error::invalid("api_key_file", format!("{} holds no key", path.display())))
}

/// The remote controller `--server` asks for, when it is given.
fn remote_of(
    a: &SimulateArgs,
    method: &Method,
    scenario: &Scenario,
) -> Result<Option<crate::service::remote::RemoteController>> {
    let Some(url) = &a.server else {
        return Ok(None);
    };
    if a.record_models.is_some() {
        return Err(Error::invalid(
            "record_models",
            "with --server the service solves the models: record them locally",
        ));
    }
    let spec = method.controller.spec()?;
    let mut http = crate::service::client::Http::connect(url)?;
    if let Some(file) = &a.api_key_file {
        http = http.with_api_key(&read_api_key(file)?);
    }
    // the fleet is made from the scene as the controller sees it under the profile
    let seen = crate::sim::controller_scenario(scenario, a.profile);
    Ok(Some(crate::service::remote::RemoteController::over(
        http, &seen, spec,
    )?))
}

/// `--record-models`: a recorder handed to `controller`, when asked for.
fn recorder_for(
    a: &SimulateArgs,
    controller: &mut dyn Controller,
) -> Result<Option<Arc<ModelRecorder>>> {
    let Some(dir) = &a.record_models else {
        return Ok(None);
    };
    let recorder = Arc::new(ModelRecorder::create(dir)?);
    if !controller.record_models(recorder.clone()) {
        return Err(Error::invalid(
            "record_models",
            format!("`{}` solves no MILP to record", controller.name()),
        ));
    }
    Ok(Some(recorder))
}

/// `smpc simulate`.
pub fn run(a: &SimulateArgs) -> Result<()> {
    check_duration(a.duration_s)?;
    let (method, scenario) = a.method()?;
    let mut remote = remote_of(a, &method, &scenario)?;
    let mut local = match remote {
        Some(_) => None,
        None => Some(method.controller.build()?),
    };
    let controller: &mut dyn Controller = match (remote.as_mut(), local.as_mut()) {
        (Some(r), _) => r,
        (None, Some(l)) => l.as_mut(),
        (None, None) => return Err(Error::invalid("controller", "none was made")),
    };
    let recorder = recorder_for(a, controller)?;
    let mut watch = a.live.watcher()?;
    let pb = progress_bar(&format!("{} {}", scenario.path, method.label));
    let mut options = SimOptions::new(a.profile, a.duration_s);
    options.realtime = a.live.realtime();
    let mut plant = plant_of(&scenario, &options);
    let mut run = simulate_watched(
        &scenario,
        controller,
        &mut plant,
        &options,
        Some(&pb),
        watch.as_mut(),
    )?;
    pb.finish_and_clear();
    run.metrics.controller = match &a.server {
        Some(_) => format!("{} (http)", method.label),
        None => method.label.clone(),
    };
    write_run(&a.out, &run)?;
    say_run(&run.metrics)?;
    if !run.watch_s.is_empty() {
        say(&format!(
            "live view: frames built and handed on in p50 {:.3} ms, p99 {:.3} ms per sample",
            1e3 * percentile(&run.watch_s, 50.0),
            1e3 * percentile(&run.watch_s, 99.0)
        ))?;
    }
    if let Some(r) = &remote {
        let o = r.outages();
        say(&format!(
            "service: fleet created again {} times, {} samples answered stop while no replica answered",
            o.recreated, o.stopped
        ))?;
    }
    if let (Some(r), Some(dir)) = (recorder, &a.record_models) {
        say(&format!(
            "recorded {} models in {}",
            r.finish()?,
            dir.display()
        ))?;
    }
    say(&format!("wrote {}", a.out.display()))
}

/// The one-line summary of a run and its statuses.
fn say_run(m: &crate::sim::metrics::Metrics) -> Result<()> {
    say(&format!(
        "{} {} seed {}: {} samples, J~ = {:.3} m, call p50 {:.3} ms p99 {:.3} ms max {:.3} ms, collisions obstacle {} robot {}, boundary {}, min clearance obstacle {:.4} m robot {:.4} m, references reached {} {:?}, {:.1} per robot per minute (slowest {:.1}), travelled {:.2} m per robot, longest stall {:.1} s",
        m.path, m.controller, m.seed, m.samples, m.mean_cost, m.p50_solve_ms, m.p99_solve_ms, m.max_solve_ms,
        m.collisions_obstacle, m.collisions_robot, m.boundary_violations, m.min_obstacle_clearance_m,
        m.min_robot_clearance_m, m.references_reached, m.references_reached_per_robot,
        m.reached_per_min, m.reached_per_min_min, m.travelled_m, m.longest_stall_s
    ))?;
    say(&format!("statuses {:?}", m.status_counts))
}
