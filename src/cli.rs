//! The command line: `smpc simulate`, `smpc scenario`, `smpc bench`.

use crate::console::{check_duration, progress_bar, say, SolveOnArg};
use crate::controllers::{pol_settings, ControllerKind, Departure, Departures, Method, Runs};
use crate::error::{Error, Result};
use crate::output::write_run;
use crate::paths::PathKind;
use crate::plant::Profile;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::sim::{simulate, SimOptions};
use crate::solvers::record::ModelRecorder;
use clap::{Args, Parser, Subcommand};
use smpc_formulations::controller::Controller;
use smpc_formulations::milp::{EnumeratedSettings, Formulation, LinearisedSettings, MilpSettings};
use smpc_formulations::model::RobotPreset;
use smpc_formulations::modes::{ModeLibrary, ModePreset};
use smpc_formulations::spec::ControllerSpec;
use std::path::PathBuf;
use std::sync::Arc;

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
    Ablation(crate::ablation::AblationArgs),
    /// Serve the optimiser over HTTP (see api/openapi.yaml).
    Serve(ServeArgs),
    /// Benchmark the HTTP service: round trip vs solve, and many fleets at 30 Hz.
    BenchHttp(crate::bench_http::BenchHttpArgs),
    /// Benchmark replicas behind HAProxy: fleets served at p99 <= 33 ms per replica core.
    BenchReplicas(crate::bench_replicas::BenchReplicasArgs),
    /// Solve the models a run recorded (`simulate --record-models`) again with every backend.
    Solvers(crate::solvers::SolversArgs),
}

/// Which scenario: generated from a path and seed, or loaded from a file.
#[derive(Debug, Args, Clone)]
pub struct ScenarioSource {
    /// Reference path.
    #[arg(long, value_enum, default_value = "ellipse")]
    pub path: PathKind,
    /// Scenario seed (obstacles and starts).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Load this scenario JSON instead of generating one (path and seed are then ignored).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// A large fleet of this many robots: tiles of the paper's scene, five robots and a path
    /// of their own each (as `smpc bench` grows its fleets); default the paper's one scene.
    #[arg(long)]
    pub robots: Option<usize>,
    /// Replace the scenario's mode library with a preset.
    #[arg(long)]
    pub modes: Option<ModePreset>,
    /// Replace the scenario's robot (`robotarium-2.1`: the Robotarium's simulator 2.1.0,
    /// wheel base 0.11 m) and rebuild its modes for it.
    #[arg(long)]
    pub robot: Option<RobotPreset>,
    /// Replace the scenario's reference epsilon (m).
    #[arg(long)]
    pub epsilon_m: Option<f64>,
    /// A generated scenario's reference points this far apart along the path (m; default
    /// 0.2).
    #[arg(long)]
    pub reference_spacing_m: Option<f64>,
}

impl ScenarioSource {
    /// Generates or loads the scenario.
    pub fn load(&self) -> Result<Scenario> {
        let mut generator = GeneratorSettings::default();
        if let Some(spacing) = self.reference_spacing_m {
            if self.scenario.is_some() {
                return Err(Error::invalid(
                    "reference_spacing_m",
                    "applies to a generated scenario, not to a loaded --scenario",
                ));
            }
            generator.reference_spacing_m = spacing;
        }
        let mut s = match (&self.scenario, self.robots) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "robots",
                    "generates a tiled fleet; it does not apply to a loaded --scenario",
                ))
            }
            (Some(file), None) => Scenario::load(file)?,
            (None, Some(n)) => Scenario::tiled(self.path, self.seed, n, &generator)?,
            (None, None) => Scenario::generate(self.path, self.seed, &generator)?,
        };
        if let Some(robot) = self.robot {
            s = s.with_robot(robot, self.modes);
        }
        if let Some(preset) = self.modes {
            s.modes = ModeLibrary::preset(preset, &s.robot);
        }
        if let Some(eps) = self.epsilon_m {
            s.reference.epsilon_m = eps;
        }
        s.validate()?;
        Ok(s)
    }
}

/// Options shared by commands that run the MILP.
#[derive(Debug, Args, Clone)]
pub struct MilpArgs {
    /// Horizon N (samples).
    #[arg(long, default_value_t = 5)]
    pub horizon: usize,
    /// HiGHS time limit per solve (s).
    #[arg(long)]
    pub time_limit_s: Option<f64>,
    /// Polygon facets n_pol.
    #[arg(long)]
    pub n_pol: Option<usize>,
    /// r_prx (m): agents farther away are not considered; must cover the horizon's reach.
    #[arg(long)]
    pub proximity_radius_m: Option<f64>,
    /// Scale of the distance part of the terminal cost-to-go (0 and 0: the paper's cost).
    #[arg(long)]
    pub terminal_distance_scale: Option<f64>,
    /// Scale of the heading part of the terminal cost-to-go.
    #[arg(long)]
    pub terminal_heading_scale: Option<f64>,
    /// Safety margin added to every collision radius (m); default T v_max.
    #[arg(long)]
    pub margin_m: Option<f64>,
    /// Move blocks: lengths adding up to the horizon, e.g. `1,1,1,1,1` (one mode per step);
    /// default `1,1,N-2`.
    #[arg(long, value_delimiter = ',')]
    pub move_blocks: Option<Vec<usize>>,
    /// The MILP formulation: `enumerated` (exact rollouts of the blocked mode sequences, the
    /// default) or `linearised` (around the last trajectory).
    #[arg(long)]
    pub formulation: Option<Formulation>,
    /// Enumerated formulation: sequences kept per robot in a proximal pair.
    #[arg(long)]
    pub candidates_per_robot: Option<usize>,
    /// Enumerated formulation: test the true circles (`true`, default) or the n_pol-gons.
    #[arg(long)]
    pub exact_circles: Option<bool>,
    /// Enumerated formulation: add the sequences that switch mode once (default `true`).
    #[arg(long)]
    pub one_switch_sequences: Option<bool>,
    /// Enumerated formulation: candidates an exact scan may try before HiGHS takes over
    /// (0: HiGHS alone).
    #[arg(long)]
    pub scan_nodes: Option<usize>,
    /// Enumerated formulation: best responses after every solve (default `true`).
    #[arg(long)]
    pub polish: Option<bool>,
    /// Enumerated formulation, and `pol` and `dvz`: predict every step by its exact arc
    /// instead of forward Euler (7) (default `false`, the paper's).
    #[arg(long)]
    pub exact_arcs: Option<bool>,
    /// Linearised formulation: search a model's assignments first when a robot has at most
    /// this many (default 4096; 0: HiGHS alone).
    #[arg(long)]
    pub max_assignments: Option<usize>,
    /// Linearised formulation: a terminal heading within this many turning steps of the way's
    /// bearing costs nothing (default 1.5; 0: exact).
    #[arg(long)]
    pub heading_deadband_steps: Option<f64>,
    /// Show HiGHS's own log for every solve (a diagnostic).
    #[arg(long)]
    pub solver_log: bool,
    /// Run HiGHS's presolve (default off).
    #[arg(long)]
    pub presolve: Option<bool>,
    /// HiGHS's relative MIP gap (default 0.02).
    #[arg(long)]
    pub mip_rel_gap: Option<f64>,
}

impl MilpArgs {
    /// The MILP settings these options give.
    pub fn settings(&self) -> Result<MilpSettings> {
        let d = MilpSettings::default();
        let s = MilpSettings {
            horizon: self.horizon,
            time_limit_s: self.time_limit_s.unwrap_or(d.time_limit_s),
            n_pol: self.n_pol.unwrap_or(d.n_pol),
            proximity_radius_m: self.proximity_radius_m.unwrap_or(d.proximity_radius_m),
            terminal_distance_scale: self.terminal_distance_scale.or(d.terminal_distance_scale),
            terminal_heading_scale: self
                .terminal_heading_scale
                .unwrap_or(d.terminal_heading_scale),
            margin_m: self.margin_m.or(d.margin_m),
            move_blocks: self.move_blocks.clone().unwrap_or_default(),
            formulation: self.formulation()?,
            solver_log: self.solver_log,
            presolve: self.presolve.unwrap_or(d.presolve),
            mip_rel_gap: self.mip_rel_gap.unwrap_or(d.mip_rel_gap),
            ..d
        };
        s.validate()?;
        Ok(s)
    }

    /// The first flag given that only the linearised formulation reads.
    fn linearised_flag(&self) -> Option<&'static str> {
        [
            ("max_assignments", self.max_assignments.is_some()),
            (
                "heading_deadband_steps",
                self.heading_deadband_steps.is_some(),
            ),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The first flag given that only the enumerated formulation reads.
    fn enumerated_flag(&self) -> Option<&'static str> {
        [
            ("candidates_per_robot", self.candidates_per_robot.is_some()),
            ("exact_circles", self.exact_circles.is_some()),
            ("one_switch_sequences", self.one_switch_sequences.is_some()),
            ("scan_nodes", self.scan_nodes.is_some()),
            ("polish", self.polish.is_some()),
            ("exact_arcs", self.exact_arcs.is_some()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The formulation these options give; its own flags refused for the other one.
    fn formulation(&self) -> Result<Formulation> {
        match self.formulation.clone().unwrap_or_default() {
            Formulation::Enumerated(d) => match self.linearised_flag() {
                Some(flag) => Err(smpc_formulations::Error::invalid(
                    flag,
                    "applies to the linearised formulation only",
                )
                .into()),
                None => Ok(Formulation::Enumerated(EnumeratedSettings {
                    candidates_per_robot: self
                        .candidates_per_robot
                        .unwrap_or(d.candidates_per_robot),
                    exact_circles: self.exact_circles.unwrap_or(d.exact_circles),
                    one_switch_sequences: self
                        .one_switch_sequences
                        .unwrap_or(d.one_switch_sequences),
                    scan_nodes: self.scan_nodes.unwrap_or(d.scan_nodes),
                    polish: self.polish.unwrap_or(d.polish),
                    exact_arcs: self.exact_arcs.unwrap_or(d.exact_arcs),
                    ..d
                })),
            },
            Formulation::Linearised(d) => match self.enumerated_flag() {
                Some(flag) => Err(smpc_formulations::Error::invalid(
                    flag,
                    "applies to the enumerated formulation only",
                )
                .into()),
                None => Ok(Formulation::Linearised(LinearisedSettings {
                    max_assignments: self.max_assignments.unwrap_or(d.max_assignments),
                    heading_deadband_steps: self
                        .heading_deadband_steps
                        .unwrap_or(d.heading_deadband_steps),
                    ..d
                })),
            },
        }
    }
}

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

/// `smpc serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: String,
    /// Solves at once (default: one per core).
    #[arg(long)]
    pub max_concurrent_solves: Option<usize>,
    /// Per-request deadline (s).
    #[arg(long)]
    pub request_deadline_s: Option<f64>,
    /// How long a request may wait for a free solver slot before a 503 (s).
    #[arg(long)]
    pub queue_wait_s: Option<f64>,
    /// Idle time after which a session is dropped (s).
    #[arg(long)]
    pub session_idle_s: Option<f64>,
    /// Which thread runs a solve: the one that read the request (lower latency; the reply
    /// waits for the solve) or tokio's blocking pool (the reply leaves at the deadline).
    #[arg(long, value_enum, default_value = "request-thread")]
    pub solve_on: SolveOnArg,
    /// API keys, one a line: every `/v1` request then needs `Authorization: Bearer KEY`, and
    /// a session answers only to the key that created it.
    #[arg(long)]
    pub api_key_file: Option<PathBuf>,
    /// Allow serving without API keys on an address other than loopback.
    #[arg(long)]
    pub insecure_no_auth: bool,
    /// Live sessions in all (429 beyond).
    #[arg(long)]
    pub max_sessions: Option<usize>,
    /// Live sessions per API key (429 beyond).
    #[arg(long)]
    pub max_sessions_per_key: Option<usize>,
    /// Open connections at once; more are closed on arrival.
    #[arg(long)]
    pub max_connections: Option<usize>,
    /// Open connections from one client address at most (default 64).
    #[arg(long)]
    pub max_connections_per_client: Option<usize>,
    /// A connection must send a whole request head within this long of opening or of its
    /// previous reply (s): slow headers and idle keep-alive connections are closed.
    #[arg(long)]
    pub header_read_timeout_s: Option<f64>,
    /// A request body must arrive within this long of its head (s), else 408.
    #[arg(long)]
    pub body_read_timeout_s: Option<f64>,
    /// Largest request body (bytes).
    #[arg(long)]
    pub body_limit_bytes: Option<usize>,
    /// Longest robot id (characters).
    #[arg(long)]
    pub max_id_chars: Option<usize>,
    /// Longest mode name (characters).
    #[arg(long)]
    pub max_mode_name_chars: Option<usize>,
    /// Solver slots, of those beyond the first, that only light steps may take.
    #[arg(long)]
    pub reserved_light_solves: Option<usize>,
    /// A step is light when robots x horizon x (obstacles + robots) is at most this.
    #[arg(long)]
    pub light_work_max: Option<usize>,
    /// This replica's name, put before every session id (`r1-f...`) so that a load
    /// balancer can route a fleet to the replica that holds it (`deploy/haproxy.cfg`).
    #[arg(long)]
    pub replica_tag: Option<String>,
}

impl ServeArgs {
    /// The service settings these flags ask for, defaults elsewhere.
    fn settings(&self) -> smpc_api::ServiceSettings {
        let d = smpc_api::ServiceSettings::default();
        smpc_api::ServiceSettings {
            max_concurrent_solves: self
                .max_concurrent_solves
                .unwrap_or(d.max_concurrent_solves),
            request_deadline_s: self.request_deadline_s.unwrap_or(d.request_deadline_s),
            queue_wait_s: self.queue_wait_s.unwrap_or(d.queue_wait_s),
            session_idle_s: self.session_idle_s.unwrap_or(d.session_idle_s),
            solve_on: self.solve_on.into(),
            max_sessions: self.max_sessions.unwrap_or(d.max_sessions),
            max_sessions_per_key: self.max_sessions_per_key.unwrap_or(d.max_sessions_per_key),
            max_connections: self.max_connections.unwrap_or(d.max_connections),
            max_connections_per_client: self
                .max_connections_per_client
                .unwrap_or(d.max_connections_per_client),
            header_read_timeout_s: self
                .header_read_timeout_s
                .unwrap_or(d.header_read_timeout_s),
            body_read_timeout_s: self.body_read_timeout_s.unwrap_or(d.body_read_timeout_s),
            body_limit_bytes: self.body_limit_bytes.unwrap_or(d.body_limit_bytes),
            max_id_chars: self.max_id_chars.unwrap_or(d.max_id_chars),
            max_mode_name_chars: self.max_mode_name_chars.unwrap_or(d.max_mode_name_chars),
            reserved_light_solves: self
                .reserved_light_solves
                .unwrap_or(d.reserved_light_solves),
            light_work_max: self.light_work_max.unwrap_or(d.light_work_max),
            replica_tag: self.replica_tag.clone().unwrap_or(d.replica_tag),
        }
    }

    /// The API keys of `--api-key-file`, or none.
    fn keys(&self) -> Result<smpc_api::auth::ApiKeys> {
        let Some(path) = &self.api_key_file else {
            return Ok(smpc_api::auth::ApiKeys::none());
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
        smpc_api::auth::ApiKeys::parse(&text)
            .map_err(|e| Error::invalid("api_key_file", e.to_string()))
    }
}

/// Refuses an address that is not loopback: without API keys anyone who reaches the port
/// could read and steer every fleet.
fn require_loopback(addr: &str) -> Result<()> {
    use std::net::ToSocketAddrs;
    let resolved: Vec<std::net::SocketAddr> = addr
        .to_socket_addrs()
        .map_err(|e| Error::invalid("addr", format!("`{addr}`: {e}")))?
        .collect();
    if resolved.is_empty() || resolved.iter().any(|s| !s.ip().is_loopback()) {
        return Err(Error::invalid(
            "addr",
            format!("`{addr}` is not a loopback address: give --api-key-file, or --insecure-no-auth to serve without keys"),
        ));
    }
    Ok(())
}

/// Runs the HTTP service until SIGINT or SIGTERM; then in-flight requests get the request
/// deadline and a little more, and the process ends.
pub fn serve(a: &ServeArgs) -> Result<()> {
    let keys = a.keys()?;
    let open = !keys.required();
    let state = smpc_api::AppState::with_keys(a.settings(), keys)
        .map_err(|e| Error::invalid("serve", e.to_string()))?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| Error::io("starting the runtime", e))?;
    if open && !a.insecure_no_auth {
        require_loopback(&a.addr)?;
    }
    let out = rt.block_on(async {
        let listener = tokio::net::TcpListener::bind(&a.addr)
            .await
            .map_err(|e| Error::io(format!("binding {}", a.addr), e))?;
        let local = listener
            .local_addr()
            .map_err(|e| Error::io("reading the address", e))?;
        say(&format!("smpc serving on http://{local}"))?;
        smpc_api::serve(listener, state)
            .await
            .map_err(|e| Error::io("serving", e))
    });
    // a solve still running on the blocking pool is not waited for past this
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    out
}

/// `smpc scenario`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// The scenario.
    #[command(flatten)]
    pub source: ScenarioSource,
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
) -> Result<Option<crate::remote::RemoteController>> {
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
    let mut http = crate::client::Http::connect(url)?;
    if let Some(file) = &a.api_key_file {
        http = http.with_api_key(&read_api_key(file)?);
    }
    // the fleet is made from the scene as the controller sees it under the profile
    let seen = crate::sim::controller_scenario(scenario, a.profile);
    Ok(Some(crate::remote::RemoteController::over(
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
fn run_simulate(a: &SimulateArgs) -> Result<()> {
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
    let pb = progress_bar(&format!("{} {}", scenario.path, method.label));
    let mut run = simulate(
        &scenario,
        controller,
        &SimOptions::new(a.profile, a.duration_s),
        Some(&pb),
    )?;
    pb.finish_and_clear();
    run.metrics.controller = match &a.server {
        Some(_) => format!("{} (http)", method.label),
        None => method.label.clone(),
    };
    write_run(&a.out, &run)?;
    say_run(&run.metrics)?;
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
fn say_run(m: &crate::metrics::Metrics) -> Result<()> {
    say(&format!(
        "{} {} seed {}: {} samples, J~ = {:.3} m, call p50 {:.3} ms p99 {:.3} ms max {:.3} ms, collisions obstacle {} robot {}, boundary {}, min clearance obstacle {:.4} m robot {:.4} m, references reached {} {:?}, {:.1} per robot per minute (slowest {:.1}), travelled {:.2} m per robot, longest stall {:.1} s",
        m.path, m.controller, m.seed, m.samples, m.mean_cost, m.p50_solve_ms, m.p99_solve_ms, m.max_solve_ms,
        m.collisions_obstacle, m.collisions_robot, m.boundary_violations, m.min_obstacle_clearance_m,
        m.min_robot_clearance_m, m.references_reached, m.references_reached_per_robot,
        m.reached_per_min, m.reached_per_min_min, m.travelled_m, m.longest_stall_s
    ))?;
    say(&format!("statuses {:?}", m.status_counts))
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => run_simulate(&a),
        Command::Scenario(a) => say(&a.source.load()?.to_json()?),
        Command::Bench(a) => crate::bench::run(&a),
        Command::Serve(a) => serve(&a),
        Command::BenchHttp(a) => match (a.abusers, a.tenants) {
            (Some(k), _) => {
                check_duration(a.duration_s)?;
                crate::bench_abuse::run(k, a.good_fleets, a.duration_s)
            }
            (None, Some(k)) => {
                check_duration(a.duration_s)?;
                crate::bench_tenants::run(k, a.duration_s)
            }
            (None, None) => crate::bench_http::run(&a),
        },
        Command::BenchReplicas(a) => crate::bench_replicas::run(&a),
        Command::Solvers(a) => crate::solvers::run(&a),
        Command::Ablation(a) => {
            say(&crate::ablation::run(&a)?)?;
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
