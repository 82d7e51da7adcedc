//! The closed-loop simulator: measure, update references, call the controller, apply the
//! modes' wheel speeds to the plant, check safety along the motion, record.

pub mod metrics;
pub mod plant;
pub mod robotarium;
pub mod walkers;
pub mod watch;

use crate::error::Result;
use crate::scenario::tracks::tracks_of;
use crate::scenario::tracks::Tracks;
use crate::scenario::Scenario;
use crate::sim::metrics::{Metrics, Recorder, RunInfo};
use crate::sim::plant::{Dynamics, Plant, PlantSettings, Profile};
use crate::sim::walkers::{WalkerSettings, Walkers};
use crate::sim::watch::{Unwatched, Watch};
use indicatif::ProgressBar;
use smpc_api::live::{CallOutcome, LiveFrame, LiveScene};
use smpc_formulations::Controller;
use smpc_formulations::ModeLibrary;
use smpc_formulations::{Advance, ReferencePath};
use smpc_formulations::{Point, Pose, WheelSpeeds};
use smpc_formulations::{Problem, Scene};
use std::time::Instant;

/// Options of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Simulated time (s).
    pub duration_s: f64,
    /// Simulation or experiment profile.
    pub profile: Profile,
    /// The plant (derived from the profile unless set).
    pub plant: PlantSettings,
    /// Walkers crossing the arena (none unless set).
    pub walkers: Option<WalkerSettings>,
    /// End the run at the first sample where every robot has reached this many reference
    /// points (a run to goals: 1; a lap of a path: its points).
    pub stop_when_all_reached: Option<u64>,
    /// Hold every sample back until its time has come, T after the one before (a run a
    /// person watches goes at the robots' pace, not the solver's).
    pub realtime: bool,
}

impl SimOptions {
    /// Options for a profile and duration.
    pub fn new(profile: Profile, duration_s: f64) -> Self {
        Self {
            duration_s,
            profile,
            plant: PlantSettings::for_profile(profile),
            walkers: None,
            stop_when_all_reached: None,
            realtime: false,
        }
    }
}

/// One row of `trajectory.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryRow {
    /// Time (s).
    pub t_s: f64,
    /// Robot index.
    pub robot: usize,
    /// True pose.
    pub pose: Pose,
    /// Mode applied from this sample on (its name).
    pub mode: String,
    /// Reference index into the preprocessed path.
    pub ref_index: usize,
    /// Reference point.
    pub reference: Point,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct SimOutput {
    /// Metrics.
    pub metrics: Metrics,
    /// Trajectory rows, sample-major.
    pub rows: Vec<TrajectoryRow>,
    /// J_k per sample.
    pub costs: Vec<f64>,
    /// The preprocessed path used (the scenario's `path_points`).
    pub path: ReferencePath,
    /// The tracks' paths, preprocessed (a tiled fleet's other tiles).
    pub other_paths: Vec<ReferencePath>,
    /// The scenario run.
    pub scenario: Scenario,
    /// Every controller call's wall time (s).
    pub call_s: Vec<f64>,
    /// The moving agents (walkers) as measured at every sample; empty without walkers.
    pub agents: Vec<Vec<smpc_formulations::MovingAgent>>,
    /// Per sample, the wall time spent building its frame and handing it to the watchers
    /// (s); empty when nobody watched.
    pub watch_s: Vec<f64>,
    /// Per robot, the time of every reference point it reached (s).
    pub reached_s: Vec<Vec<f64>>,
}

/// The scene the controller sees under a profile: in `experiment`, the radius is the
/// diameter and the wheel speeds are halved (Section IV-C); a pair footprint's radius is
/// doubled too, so that keeping footprints apart still keeps the (doubled) bodies apart.
pub fn controller_scene(scenario: &Scenario, profile: Profile) -> Scene {
    let mut scene = scenario.scene();
    if profile == Profile::Experiment {
        scene.robot.radius_m *= 2.0;
        if let Some(f) = &mut scene.robot.pair_footprint {
            f.radius_m *= 2.0;
        }
        scene.robot.wheel_speed_max_mps *= 0.5;
        scene.modes = ModeLibrary {
            modes: scene
                .modes
                .modes
                .iter()
                .map(|m| smpc_formulations::Mode {
                    name: m.name.clone(),
                    wheels: m.wheels.scaled(0.5),
                })
                .collect(),
        };
    }
    scene
}

/// `scenario` as the controller sees it under `profile` (its robot and modes those of
/// [`controller_scene`]): what a fleet of the service is made from.
pub fn controller_scenario(scenario: &Scenario, profile: Profile) -> Scenario {
    let scene = controller_scene(scenario, profile);
    Scenario {
        robot: scene.robot,
        modes: scene.modes,
        ..scenario.clone()
    }
}

/// Our own plant for a run of `scenario` under `options`: the robots at their starts, the
/// scenario's seed for the disturbances.
pub fn plant_of(scenario: &Scenario, options: &SimOptions) -> Plant {
    Plant::new(
        &scenario.starts,
        scenario.robot,
        options.plant,
        scenario.seed,
    )
}

/// Runs `controller` on `scenario` in closed loop, on our own plant.
pub fn simulate(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &SimOptions,
    progress: Option<&ProgressBar>,
) -> Result<SimOutput> {
    let mut plant = plant_of(scenario, options);
    simulate_on(scenario, controller, &mut plant, options, progress)
}

/// Runs `controller` on `scenario` in closed loop, on `plant` (its `options.plant` unused).
pub fn simulate_on(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    plant: &mut dyn Dynamics,
    options: &SimOptions,
    progress: Option<&ProgressBar>,
) -> Result<SimOutput> {
    simulate_watched(
        scenario,
        controller,
        plant,
        options,
        progress,
        &mut Unwatched,
    )
}

/// [`simulate_on`], with `watch` shown the scene and every sample as it runs, and finished
/// (its recording completed) when the run ends.
pub fn simulate_watched(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    plant: &mut dyn Dynamics,
    options: &SimOptions,
    progress: Option<&ProgressBar>,
    watch: &mut dyn Watch,
) -> Result<SimOutput> {
    scenario.validate()?;
    let scene = controller_scene(scenario, options.profile);
    scene.validate()?;
    let mut tracks = tracks_of(scenario, scene.robot.radius_m)?;
    let n = scenario.starts.len();
    let dt = scenario.sample_time_s;
    let samples = (options.duration_s / dt).round().max(0.0) as usize;
    let mut rec = Recorder::new(
        n,
        scenario.robot.radius_m,
        &scenario.obstacles,
        scenario.arena,
    )
    .with_pair_footprint(scenario.robot.pair_footprint)
    .with_polygons(&scenario.polygons);
    let starts: Vec<Point> = scenario.starts.iter().map(Pose::point).collect();
    let mut walkers = match options.walkers {
        Some(w) => Some(Walkers::new(w, &scene, &starts)?),
        None => None,
    };
    let live = watch.wants_frames().then(|| live_scene(scenario, &tracks));
    let ids = scenario.robot_ids();
    let mut rows = Vec::with_capacity(samples * n);
    let mut seen_agents = Vec::new();
    let mut watch_s = Vec::new();
    let mut reached_s = vec![Vec::new(); n];
    let started = Instant::now();
    let mut ran = 0;
    controller.reset();
    if let Some(pb) = progress {
        pb.set_length(samples as u64);
        pb.set_position(0);
    }
    for k in 0..samples {
        let measured = plant.measure()?;
        let positions: Vec<Point> = measured.iter().map(Pose::point).collect();
        let moved = tracks.update(&positions, &scenario.reference);
        let reached: Vec<bool> = moved.iter().map(|a| *a == Advance::Reached).collect();
        for (times, _) in reached_s.iter_mut().zip(&reached).filter(|(_, r)| **r) {
            times.push(k as f64 * dt);
        }
        if options
            .stop_when_all_reached
            .is_some_and(|n| tracks.counts().0.iter().all(|&c| c >= n))
        {
            break;
        }
        ran = k + 1;
        let references = tracks.references();
        let truth: Vec<Point> = plant.truth().iter().map(Pose::point).collect();
        rec.cost(&truth, &references);
        rec.progress(k, &truth, &references, &reached);
        rec.pair_discs(plant.truth());
        let agents = walkers.as_ref().map(Walkers::agents).unwrap_or_default();
        if walkers.is_some() {
            seen_agents.push(agents.clone());
        }
        let problem = Problem {
            agents: &agents,
            scene: &scene,
            poses: &measured,
            references: &references,
        };
        let t0 = Instant::now();
        let plan = controller.plan(&problem)?;
        let wall = t0.elapsed().as_secs_f64();
        rec.call(wall, &plan.report);
        if plan.wheels.as_ref().is_some_and(|w| w.len() != n) {
            return Err(crate::error::Error::invalid(
                "plan.wheels",
                format!(
                    "{} gave wheel speeds for other than {n} robots",
                    controller.name()
                ),
            ));
        }
        if let Some(live) = &live {
            let sample = Sampled {
                k,
                ids: &ids,
                poses: plant.truth(),
                references: &references,
                plan: &plan,
                agents: &agents,
                call_s: wall,
            };
            watch_s.push(show(watch, live, &sample, dt, &scene.modes)?);
        }
        let commands: Vec<WheelSpeeds> = (0..n).map(|i| plan.wheels_of(i, &scene.modes)).collect();
        for (i, reference) in references.iter().enumerate() {
            rows.push(TrajectoryRow {
                t_s: k as f64 * dt,
                robot: i,
                pose: plant.truth()[i],
                mode: plan.command_name(i, &scene.modes).to_string(),
                ref_index: tracks.index(i),
                reference: *reference,
            });
        }
        let frames = plant.advance(commands, dt)?;
        follow_motion(
            truth,
            frames,
            dt,
            &mut rec,
            walkers.as_mut(),
            scenario.robot.radius_m,
        );
        if let Some(pb) = progress {
            pb.inc(1);
        }
        if options.realtime {
            wait_until(started + std::time::Duration::from_secs_f64((k + 1) as f64 * dt));
        }
    }
    let run = RunInfo {
        path: scenario.path.as_str(),
        controller: controller.name(),
        profile: options.profile.as_str(),
        seed: scenario.seed,
        duration_s: ran as f64 * dt,
        sample_time_s: dt,
    };
    let (reached, skipped) = tracks.counts();
    let mut metrics = rec.finish(&run, reached, skipped);
    metrics.plant_errors = plant.finish()?;
    watch.finish()?;
    Ok(SimOutput {
        metrics,
        costs: rec.costs().to_vec(),
        call_s: rec.call_times_s().to_vec(),
        rows,
        path: tracks.main_path().clone(),
        other_paths: tracks.other_paths().to_vec(),
        scenario: scenario.clone(),
        agents: seen_agents,
        watch_s,
        reached_s,
    })
}

/// One sample as a viewer is shown it.
struct Sampled<'a> {
    k: usize,
    ids: &'a [String],
    poses: &'a [Pose],
    references: &'a [Point],
    plan: &'a smpc_formulations::Plan,
    agents: &'a [smpc_formulations::MovingAgent],
    call_s: f64,
}

/// Shows `sample` (T `dt`, modes named from `modes`) to `watch` in `live`; the time it took
/// (s).
fn show(
    watch: &mut dyn Watch,
    live: &LiveScene,
    sample: &Sampled<'_>,
    dt: f64,
    modes: &ModeLibrary,
) -> Result<f64> {
    let t0 = Instant::now();
    let outcome = CallOutcome {
        status: sample.plan.report.status,
        call_s: sample.call_s,
        deadline_missed: false,
        busy: false,
    };
    let frame = LiveFrame::new(
        live.fleet.as_str(),
        sample.k as u64,
        dt,
        sample.ids,
        sample.poses,
        sample.references,
        sample.plan,
        modes,
        sample.agents,
        outcome,
    );
    watch.frame(live, frame)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// Follows the plant's motion over one sample of `dt` from the true positions `from`, frame
/// by frame: safety along every segment, and the walkers stepped beside the robots (each
/// walker's contacts with them recorded).
fn follow_motion(
    from: Vec<Point>,
    frames: Vec<Vec<Pose>>,
    dt: f64,
    rec: &mut Recorder,
    mut walkers: Option<&mut Walkers>,
    radius_m: f64,
) {
    let sub_dt = dt / frames.len().max(1) as f64;
    let mut prev = from;
    for f in frames {
        let pts: Vec<Point> = f.iter().map(Pose::point).collect();
        rec.motion(&prev, &pts);
        if let Some(w) = walkers.as_deref_mut() {
            let before = w.discs();
            let velocities: Vec<(f64, f64)> = prev
                .iter()
                .zip(&pts)
                .map(|(a, b)| ((b.x_m - a.x_m) / sub_dt, (b.y_m - a.y_m) / sub_dt))
                .collect();
            let ids = w.ids().to_vec();
            w.step(sub_dt, &prev, &velocities, radius_m);
            // a walker that left and one that entered in its place are not one motion
            let after: Vec<(Point, f64)> = w
                .discs()
                .into_iter()
                .zip(before.iter().zip(w.ids().iter().zip(&ids)))
                .map(|(now, (was, (a, b)))| if a == b { now } else { *was })
                .collect();
            rec.agents(&prev, &pts, &before, &after, &ids);
        }
        prev = pts;
    }
}

/// Sleeps until `due` (not at all when it has passed).
fn wait_until(due: Instant) {
    if let Some(wait) = due.checked_duration_since(Instant::now()) {
        std::thread::sleep(wait);
    }
}

/// A run's scene as a viewer sees it: the scenario's true robot and obstacles, every path's
/// kept points.
fn live_scene(scenario: &Scenario, tracks: &Tracks) -> LiveScene {
    let mut paths = vec![tracks.main_path().clone()];
    paths.extend(tracks.other_paths().iter().cloned());
    let name = format!("{}-{}", scenario.path.as_str(), scenario.seed);
    LiveScene::new(&name, 0, &scenario.scene(), &paths)
}
