//! Request and response bodies, and their validation into a fleet.

use crate::error::{ApiError, Result};
use serde::{Deserialize, Serialize};
use smpc_formulations::ControllerSpec;
use smpc_formulations::MilpSettings;
use smpc_formulations::Scene;
use smpc_formulations::SolveReport;
pub use smpc_formulations::TrackSpec;
use smpc_formulations::{Arena, Circle, MovingAgent, Polygon, AGENT_GROWTH_MPS};
use smpc_formulations::{Checked, Settings};
use smpc_formulations::{FleetPaths, Tracks};
use smpc_formulations::{ModeLibrary, ModePreset};
use smpc_formulations::{Point, Pose, RobotParams};
use smpc_formulations::{ReferencePath, ReferenceSettings};

/// Most robots a fleet may hold: what one call on one thread answers within the request
/// deadline at p99 (`docs/decisions.md`, "The service's robot limit").
pub const MAX_ROBOTS: usize = 200;
/// Most obstacles (six for every five robots, as in the paper's scene).
pub const MAX_OBSTACLES: usize = 240;
/// Most polygonal obstacles a fleet may have.
pub const MAX_FLEET_POLYGONS: usize = 64;
/// Most moving agents one step may carry.
pub const MAX_STEP_AGENTS: usize = 64;
/// Most reference points (README "Security model": with `max_sessions` sessions it bounds
/// the memory sessions can take).
pub const MAX_PATH_POINTS: usize = 2_000;
/// Longest horizon the service accepts.
pub const MAX_HORIZON: usize = 30;
/// Most motion modes.
pub const MAX_MODES: usize = 12;

/// What a request may ask for on this server (from [`crate::ServiceSettings`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RequestLimits {
    /// Largest controller `time_limit_s`: the request deadline (s).
    pub time_limit_max_s: f64,
    /// Longest robot id (characters).
    pub max_id_chars: usize,
    /// Longest mode name (characters).
    pub max_mode_name_chars: usize,
}

impl Default for RequestLimits {
    fn default() -> Self {
        crate::ServiceSettings::default().request_limits()
    }
}

/// Checks a client's name for something (a robot id, a mode name): 1 to `max_chars`
/// printable ASCII characters, no spaces or control characters.
pub fn check_name(field: &str, name: &str, max_chars: usize) -> Result<()> {
    if name.is_empty() || name.len() > max_chars {
        return Err(invalid(
            field,
            format!("must be 1 to {max_chars} characters"),
        ));
    }
    if !name.bytes().all(|b| b.is_ascii_graphic()) {
        return Err(invalid(
            field,
            "may hold only printable ASCII characters (no spaces or control characters)",
        ));
    }
    Ok(())
}

/// The mode library: a preset's name or an explicit library. Read by its JSON type (a string
/// or an object), so that an error inside a library names its own field
/// (`modes.modes[0].colour`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModesSpec {
    /// `"paper"`, `"extended"` or `"agile"`.
    Preset(ModePreset),
    /// `{"modes": [{"name": ..., "wheels": {"right_mps": ..., "left_mps": ...}}, ...]}`.
    Library(ModeLibrary),
}

impl<'de> Deserialize<'de> for ModesSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(ModesVisitor)
    }
}

struct ModesVisitor;

impl<'de> serde::de::Visitor<'de> for ModesVisitor {
    type Value = ModesSpec;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(
            "a preset's name (`paper`, `extended` or `agile`) or a library `{\"modes\": [...]}`",
        )
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<ModesSpec, E> {
        let preset = ModePreset::deserialize(serde::de::value::StrDeserializer::<E>::new(v))?;
        Ok(ModesSpec::Preset(preset))
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        map: A,
    ) -> std::result::Result<ModesSpec, A::Error> {
        let library = ModeLibrary::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
        Ok(ModesSpec::Library(library))
    }
}

impl Default for ModesSpec {
    fn default() -> Self {
        ModesSpec::Preset(ModePreset::Extended)
    }
}

/// A robot's measured pose, by id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotPose {
    /// The client's id of the robot.
    pub id: String,
    /// x (m).
    pub x_m: f64,
    /// y (m).
    pub y_m: f64,
    /// Heading (rad).
    pub theta_rad: f64,
}

/// `POST /v1/fleets`: everything a fleet session needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetSpec {
    /// Robot parameters shared by the fleet (Robotarium defaults).
    #[serde(default)]
    pub robot: RobotParams,
    /// Motion modes (default: the `extended` preset).
    #[serde(default)]
    pub modes: ModesSpec,
    /// Sample time T (s), default 0.033.
    #[serde(default = "default_sample_time")]
    pub sample_time_s: f64,
    /// Arena (default the Robotarium's).
    #[serde(default)]
    pub arena: Arena,
    /// Circular obstacles.
    #[serde(default)]
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles (walls, shelves), vertices counter-clockwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<Polygon>,
    /// How fast a moving agent's predicted disc grows with the look-ahead (m/s).
    #[serde(default = "default_agent_growth")]
    pub agent_growth_mps: f64,
    /// The closed reference path, in order.
    pub path: Vec<Point>,
    /// Reference logic (epsilon, stall rule).
    #[serde(default)]
    pub reference: ReferenceSettings,
    /// Controller and its settings (default `{"kind": "milp"}`).
    #[serde(default)]
    pub controller: ControllerSpec,
    /// The robots, with their poses now (for the initial reference index (9)).
    pub robots: Vec<RobotPose>,
    /// Reference indices to start from instead of (9), one per robot, each into its own
    /// path: a fleet created again (after the replica that held it was lost) goes on where
    /// it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ref_indices: Option<Vec<usize>>,
    /// Further reference paths, each with the robots that follow it (the others follow
    /// `path`): a fleet of several tiles or lanes in one arena.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tracks: Vec<TrackSpec>,
}

fn default_sample_time() -> f64 {
    0.033
}

fn default_agent_growth() -> f64 {
    AGENT_GROWTH_MPS
}

/// A validated fleet: the scene, the preprocessed paths, the robot ids, the controller spec.
#[derive(Debug, Clone)]
pub struct Fleet {
    /// The scene.
    pub scene: Scene,
    /// The preprocessed paths (8), `path` then every track's, and each robot's.
    pub paths: FleetPaths,
    /// Reference settings.
    pub reference: ReferenceSettings,
    /// Robot ids in order.
    pub ids: Vec<String>,
    /// The controller, checked, solving every call on one thread.
    pub controller: Checked<ControllerSpec>,
}

impl Fleet {
    /// The robots' reference trackers at their initial indices (9) from `starts`.
    pub fn tracks(&self, starts: &[Point]) -> Tracks {
        self.paths.tracks(starts)
    }

    /// The robots' reference trackers at `indices`, each into its own path, after checking
    /// them (`field` names them in an error).
    pub fn tracks_at(&self, field: &str, indices: &[usize]) -> Result<Tracks> {
        if indices.len() != self.ids.len() {
            return Err(invalid(
                field,
                format!(
                    "has {} entries for {} robots",
                    indices.len(),
                    self.ids.len()
                ),
            ));
        }
        for (i, &k) in indices.iter().enumerate() {
            let kept = self.paths.path_of_robot(i).len();
            if k >= kept {
                return Err(invalid(
                    format!("{field}[{i}]"),
                    format!("{k} is past the {kept} kept reference points of its path"),
                ));
            }
        }
        Ok(self.paths.tracks_at(indices))
    }

    /// Robot `i`'s reference point at index `k` of its path (taken round the path).
    pub fn reference_point(&self, i: usize, k: usize) -> Point {
        let path = self.paths.path_of_robot(i);
        path.points[k % path.len().max(1)]
    }

    /// A measure of one step's work with `agents` moving agents: robots x horizon x
    /// (obstacles + polygons + agents + robots), what the candidate checks of every
    /// formulation grow with.
    pub fn work(&self, agents: usize) -> usize {
        let n = self.ids.len();
        let horizon = horizon_of(&self.controller).unwrap_or(1);
        n * horizon * (self.scene.obstacles.len() + self.scene.polygons.len() + agents + n)
    }
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> ApiError {
    ApiError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

/// A formulation error whose field starts with `from`, named by the request's `to` instead.
fn renamed<'a>(from: &'a str, to: &'a str) -> impl Fn(smpc_formulations::Error) -> ApiError + 'a {
    move |e| e.renamed(from, to).into()
}

/// A settings error, named as the request's `controller.` field.
fn controller_field(e: smpc_formulations::Error) -> ApiError {
    renamed("settings.", "controller.")(e)
}

fn horizon_of(spec: &ControllerSpec) -> Option<usize> {
    match spec {
        ControllerSpec::Dvz(s) => Some(s.horizon),
        other => other.milp_settings(0).map(|s| s.horizon),
    }
}

/// The controller's time budget per call, when it has one (s).
fn time_limit_of(spec: &ControllerSpec) -> Option<f64> {
    match spec {
        ControllerSpec::Dvz(s) => Some(s.time_limit_s),
        other => other.milp_settings(0).map(|s| s.time_limit_s),
    }
}

/// Checks how many obstacles and polygons a fleet has.
fn check_obstacle_counts(obstacles: &[Circle], polygons: &[Polygon]) -> Result<()> {
    if obstacles.len() > MAX_OBSTACLES {
        return Err(invalid(
            "obstacles",
            format!("at most {MAX_OBSTACLES}, got {}", obstacles.len()),
        ));
    }
    if polygons.len() > MAX_FLEET_POLYGONS {
        return Err(invalid(
            "polygons",
            format!("at most {MAX_FLEET_POLYGONS}, got {}", polygons.len()),
        ));
    }
    Ok(())
}

/// Checks a step's moving agents: at most [`MAX_STEP_AGENTS`], each valid (named
/// `agents[k].<field>`).
pub fn check_agents(agents: &[MovingAgent]) -> Result<()> {
    if agents.len() > MAX_STEP_AGENTS {
        return Err(invalid(
            "agents",
            format!("at most {MAX_STEP_AGENTS}, got {}", agents.len()),
        ));
    }
    Ok(smpc_formulations::validate_agents("agents", agents)?)
}

/// `PUT /v1/fleets/{id}/obstacles`: the fleet's static obstacles, replacing the ones it has.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesSpec {
    /// Circular obstacles.
    #[serde(default)]
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles, vertices counter-clockwise.
    #[serde(default)]
    pub polygons: Vec<Polygon>,
}

impl Fleet {
    /// The fleet's scene with `spec`'s obstacles, checked: the counts, every obstacle, and the
    /// controller's fit to the new scene.
    pub fn with_obstacles(&self, spec: &ObstaclesSpec) -> Result<Scene> {
        check_obstacle_counts(&spec.obstacles, &spec.polygons)?;
        let scene = Scene {
            obstacles: spec.obstacles.clone(),
            polygons: spec.polygons.clone(),
            ..self.scene.clone()
        };
        scene.validate()?;
        self.controller.fits(&scene).map_err(controller_field)?;
        Ok(scene)
    }
}

/// Checks the mode library's size and names.
fn check_modes(modes: &ModeLibrary, limits: &RequestLimits) -> Result<()> {
    if modes.len() > MAX_MODES {
        return Err(invalid(
            "modes.modes",
            format!("at most {MAX_MODES} modes, got {}", modes.len()),
        ));
    }
    for (k, m) in modes.modes.iter().enumerate() {
        check_name(
            &format!("modes.modes[{k}].name"),
            &m.name,
            limits.max_mode_name_chars,
        )?;
    }
    Ok(())
}

impl FleetSpec {
    /// Validates everything against `limits` and builds the fleet.
    pub fn validate(&self, limits: &RequestLimits) -> Result<Fleet> {
        if self.robots.is_empty() {
            return Err(invalid("robots", "at least one robot is needed"));
        }
        if self.robots.len() > MAX_ROBOTS {
            return Err(invalid(
                "robots",
                format!("at most {MAX_ROBOTS} robots, got {}", self.robots.len()),
            ));
        }
        check_obstacle_counts(&self.obstacles, &self.polygons)?;
        self.check_path_sizes()?;
        self.robot.validate("robot.")?;
        let modes = match &self.modes {
            ModesSpec::Preset(p) => ModeLibrary::preset(*p, &self.robot),
            ModesSpec::Library(l) => l.clone(),
        };
        check_modes(&modes, limits)?;
        let scene = Scene {
            robot: self.robot,
            modes,
            sample_time_s: self.sample_time_s,
            arena: self.arena,
            obstacles: self.obstacles.clone(),
            polygons: self.polygons.clone(),
            agent_growth_mps: self.agent_growth_mps,
        };
        // a library's modes are `modes.modes[k]` in the request
        scene.validate().map_err(renamed("modes", "modes.modes"))?;
        self.reference.validate("reference.")?;
        let controller = self.checked_controller(&scene, limits)?;
        let ids = self.checked_ids(limits)?;
        // a path's errors are named by its own field (`path[3].x_m`, `tracks[1].path[3].x_m`)
        let paths = FleetPaths::new(&self.path, &self.tracks, &ids, |points| {
            ReferencePath::preprocess(
                points,
                &self.obstacles,
                &self.polygons,
                self.robot.radius_m,
                self.reference.inflation_m,
            )
        })?;
        Ok(Fleet {
            scene,
            paths,
            reference: self.reference,
            ids,
            controller,
        })
    }

    /// The controller, checked once: its own fields, what the service allows, its fit to the
    /// scene; set to solve every call on one thread.
    fn checked_controller(
        &self,
        scene: &Scene,
        limits: &RequestLimits,
    ) -> Result<Checked<ControllerSpec>> {
        if let Some(h) = horizon_of(&self.controller) {
            if h == 0 || h > MAX_HORIZON {
                return Err(invalid(
                    "controller.horizon",
                    format!("must be in 1..={MAX_HORIZON}, got {h}"),
                ));
            }
        }
        let controller = self
            .controller
            .clone()
            .checked()
            .map_err(controller_field)?;
        if let Some(m) = controller.milp_settings(scene.modes.len()) {
            check_service_solver(&m)?;
        }
        if let Some(t) = time_limit_of(&controller) {
            if t > limits.time_limit_max_s {
                return Err(invalid(
                    "controller.time_limit_s",
                    format!(
                        "{t} s is more than this server's request deadline allows (at most {} s)",
                        limits.time_limit_max_s
                    ),
                ));
            }
        }
        controller.fits(scene).map_err(controller_field)?;
        Ok(controller.on_one_thread())
    }

    /// The robots' ids, each a name within the limits and given once; their poses finite.
    fn checked_ids(&self, limits: &RequestLimits) -> Result<Vec<String>> {
        let mut ids: Vec<String> = Vec::with_capacity(self.robots.len());
        for (i, r) in self.robots.iter().enumerate() {
            check_name(&format!("robots[{i}].id"), &r.id, limits.max_id_chars)?;
            if ids.contains(&r.id) {
                return Err(invalid(
                    format!("robots[{i}].id"),
                    format!("`{}` is repeated", r.id),
                ));
            }
            pose_of(r, &format!("robots[{i}]."))?;
            ids.push(r.id.clone());
        }
        Ok(ids)
    }
}

/// What the service allows of a MILP solver: one HiGHS thread, one group thread, no log.
fn check_service_solver(m: &MilpSettings) -> Result<()> {
    if m.solver_log {
        return Err(invalid(
            "controller.solver_log",
            "the solver's log goes to the server's console and is not available over HTTP",
        ));
    }
    if m.threads != 1 {
        return Err(invalid(
            "controller.threads",
            format!(
                "the service runs every solve on one HiGHS thread (1), got {}",
                m.threads
            ),
        ));
    }
    if m.group_threads > 1 {
        return Err(invalid(
            "controller.group_threads",
            "the service solves every call on one thread (0 or 1)",
        ));
    }
    Ok(())
}

impl FleetSpec {
    /// `path` 2 to [`MAX_PATH_POINTS`] points long, a track's 1 (a goal) to that many, and
    /// all of them together at most that many; at most one track per robot.
    fn check_path_sizes(&self) -> Result<()> {
        let sized = |field: String, n: usize, least: usize| {
            if (least..=MAX_PATH_POINTS).contains(&n) {
                Ok(())
            } else {
                Err(invalid(
                    field,
                    format!("needs {least} to {MAX_PATH_POINTS} points, got {n}"),
                ))
            }
        };
        sized("path".into(), self.path.len(), 2)?;
        if self.tracks.len() > self.robots.len() {
            return Err(invalid(
                "tracks",
                format!(
                    "{} tracks for {} robots",
                    self.tracks.len(),
                    self.robots.len()
                ),
            ));
        }
        let mut total = self.path.len();
        for (t, track) in self.tracks.iter().enumerate() {
            sized(format!("tracks[{t}].path"), track.path.len(), 1)?;
            total += track.path.len();
            if total > MAX_PATH_POINTS {
                return Err(invalid(
                    format!("tracks[{t}].path"),
                    format!("the paths hold more than {MAX_PATH_POINTS} points in all"),
                ));
            }
        }
        Ok(())
    }
}

fn pose_of(r: &RobotPose, prefix: &str) -> Result<Pose> {
    let p = Pose::new(r.x_m, r.y_m, r.theta_rad);
    p.validate(prefix)?;
    Ok(p)
}

impl Fleet {
    /// Orders measured poses by the fleet's ids; every id exactly once.
    pub fn poses(&self, robots: &[RobotPose]) -> Result<Vec<Pose>> {
        if robots.len() != self.ids.len() {
            return Err(invalid(
                "robots",
                format!(
                    "has {} entries for a fleet of {} robots",
                    robots.len(),
                    self.ids.len()
                ),
            ));
        }
        let mut out = vec![None; self.ids.len()];
        for (k, r) in robots.iter().enumerate() {
            let i = self.ids.iter().position(|id| *id == r.id).ok_or_else(|| {
                invalid(
                    format!("robots[{k}].id"),
                    format!("unknown robot `{}`", r.id),
                )
            })?;
            if out[i].is_some() {
                return Err(invalid(
                    format!("robots[{k}].id"),
                    format!("`{}` is repeated", r.id),
                ));
            }
            out[i] = Some(pose_of(r, &format!("robots[{k}]."))?);
        }
        Ok(out.into_iter().flatten().collect())
    }
}

/// `201` answer to `POST /v1/fleets`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FleetCreated {
    /// The session id.
    pub id: String,
    /// The settings in force, defaults filled in.
    pub effective: Effective,
}

/// The effective settings of a fleet.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Effective {
    /// Robot parameters.
    pub robot: RobotParams,
    /// The mode library.
    pub modes: ModeLibrary,
    /// Sample time (s).
    pub sample_time_s: f64,
    /// Arena.
    pub arena: Arena,
    /// Reference settings.
    pub reference: ReferenceSettings,
    /// Controller and settings.
    pub controller: ControllerSpec,
    /// Reference points kept by preprocessing (8).
    pub path_points_kept: usize,
    /// Robot ids, in the order of every reply.
    pub robots: Vec<String>,
}

/// The largest sample index: 2^53 - 1, the largest integer a JSON number holds exactly.
pub const MAX_SAMPLE: u64 = (1 << 53) - 1;

/// A sample index of at most [`MAX_SAMPLE`].
fn sample_index<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u64, D::Error> {
    let k = u64::deserialize(d)?;
    if k > MAX_SAMPLE {
        return Err(serde::de::Error::custom(format!(
            "must be at most {MAX_SAMPLE}, got {k}"
        )));
    }
    Ok(k)
}

/// `POST /v1/fleets/{id}/step`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepRequest {
    /// The client's sample index k (at most [`MAX_SAMPLE`]).
    #[serde(deserialize_with = "sample_index")]
    pub sample: u64,
    /// Every robot's measured pose.
    pub robots: Vec<RobotPose>,
    /// The moving agents (people, carts) measured this sample; they may differ from one
    /// step to the next.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub agents: Vec<MovingAgent>,
}

/// One robot's command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotCommand {
    /// The robot's id.
    pub id: String,
    /// Mode index in the library.
    pub mode: usize,
    /// Mode name.
    pub mode_name: String,
    /// Right wheel rim speed (m/s).
    pub right_mps: f64,
    /// Left wheel rim speed (m/s).
    pub left_mps: f64,
    /// Unicycle forward speed (m/s), for Robotarium's `set_velocities`.
    pub v_mps: f64,
    /// Unicycle turn rate (rad/s).
    pub omega_radps: f64,
    /// Right wheel angular speed (rad/s).
    pub right_radps: f64,
    /// Left wheel angular speed (rad/s).
    pub left_radps: f64,
    /// Current reference index (into the preprocessed path).
    pub ref_index: usize,
    /// Current reference point.
    pub reference: Point,
    /// Predicted poses over the horizon.
    pub predicted: Vec<Pose>,
}

/// The answer to a step or a solve.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StepResponse {
    /// The sample index echoed.
    pub sample: u64,
    /// One command per robot, in the fleet's order.
    pub robots: Vec<RobotCommand>,
    /// How the solve ended.
    pub report: SolveReport,
    /// The solve ran past the request deadline: every robot was told to stop.
    pub deadline_missed: bool,
    /// The fleet's previous step was still solving: every robot was told to stop at once
    /// (not a missed deadline).
    #[serde(default)]
    pub busy: bool,
}

/// `POST /v1/solve`: a stateless solve, everything in the body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveRequest {
    /// The fleet, its `robots` being the measured poses now.
    pub fleet: FleetSpec,
    /// The sample index (at most [`MAX_SAMPLE`]).
    #[serde(default, deserialize_with = "sample_index")]
    pub sample: u64,
    /// Every robot's current reference index, as handed back last time (default: (9)).
    #[serde(default)]
    pub ref_indices: Option<Vec<usize>>,
    /// The last trajectory handed back last time (warm start).
    #[serde(default)]
    pub last_trajectory: Option<Vec<Vec<usize>>>,
    /// The moving agents measured this sample.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub agents: Vec<MovingAgent>,
}

/// The answer to `POST /v1/solve`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SolveResponse {
    /// Commands and report.
    #[serde(flatten)]
    pub step: StepResponse,
    /// Reference indices to send next time.
    pub ref_indices: Vec<usize>,
    /// Warm start to send next time.
    pub last_trajectory: Option<Vec<Vec<usize>>>,
}

/// `GET /v1/fleets/{id}`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FleetStatus {
    /// The session id.
    pub id: String,
    /// Settings in force.
    pub effective: Effective,
    /// Steps served.
    pub steps: u64,
    /// Reference indices now.
    pub ref_indices: Vec<usize>,
    /// Points reached per robot.
    pub references_reached: Vec<u64>,
    /// Seconds since the last request.
    pub idle_s: f64,
}
