//! The fleets live: what a viewer sees of a fleet (its scene, and a frame per step) and the
//! hub every step is published to. The service's page (`GET /`) and its event stream
//! (`GET /v1/live`) show a key its own fleets; an operator's bridge (the application's
//! Foxglove server) takes every fleet. Nothing is built when nobody watches.

pub(crate) mod stream;

use crate::auth::Owner;
use crate::types::{Fleet, RobotPose, StepResponse};
use serde::Serialize;
use smpc_formulations::{Arena, Circle, ModeLibrary, MovingAgent, Plan, Point, Polygon, Pose};
use smpc_formulations::{ReferencePath, Scene, SolveStatus};
use std::sync::Arc;
use tokio::sync::broadcast;

/// What stays put between steps: the arena, the static obstacles, the reference paths.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveScene {
    /// The fleet's id (or a run's name).
    pub fleet: String,
    /// Raised whenever the scene changes (its obstacles replaced).
    pub version: u64,
    /// The arena.
    pub arena: Arena,
    /// The robots' radius (m).
    pub robot_radius_m: f64,
    /// Circular obstacles.
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles.
    pub polygons: Vec<Polygon>,
    /// Every reference path's kept points (the main path first).
    pub paths: Vec<Vec<Point>>,
}

impl LiveScene {
    /// The scene of `fleet` as shown: `scene`'s arena and obstacles, `paths`' kept points.
    pub fn new(fleet: &str, version: u64, scene: &Scene, paths: &[ReferencePath]) -> Self {
        Self {
            fleet: fleet.to_string(),
            version,
            arena: scene.arena,
            robot_radius_m: scene.robot.radius_m,
            obstacles: scene.obstacles.clone(),
            polygons: scene.polygons.clone(),
            paths: paths.iter().map(|p| p.points.clone()).collect(),
        }
    }
}

/// One robot as a frame shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveRobot {
    /// Its id.
    pub id: String,
    /// Measured position (m).
    pub x_m: f64,
    /// Measured position (m).
    pub y_m: f64,
    /// Measured heading (rad).
    pub theta_rad: f64,
    /// The mode applied now (its name).
    pub mode: String,
    /// Its reference point now.
    pub reference: Point,
    /// The positions its plan predicts over the horizon.
    pub horizon: Vec<Point>,
}

/// One step of a fleet: the robots as measured, their references and plans, the moving
/// agents, how the call ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveFrame {
    /// The fleet's id (or a run's name).
    pub fleet: String,
    /// The sample index.
    pub sample: u64,
    /// Time of the sample from the run's start: sample x T (s).
    pub t_s: f64,
    /// How the call ended (`optimal`, `fallback_stop`, ...).
    pub status: String,
    /// The call ended with a plan of the controller's own, on time (not a fallback or a
    /// stop).
    pub solved: bool,
    /// The reply came past the deadline: every robot was told to stop.
    pub deadline_missed: bool,
    /// The previous step was still solving: every robot was told to stop.
    pub busy: bool,
    /// The controller's time for the call (ms).
    pub call_ms: f64,
    /// J_k: the sum of the robots' distances to their references (m).
    pub cost_m: f64,
    /// The robots, in the fleet's order.
    pub robots: Vec<LiveRobot>,
    /// The moving agents measured at this sample.
    pub agents: Vec<MovingAgent>,
}

/// The part of a frame that says how a call ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CallOutcome {
    /// How the call ended.
    pub status: SolveStatus,
    /// The controller's time for the call (s).
    pub call_s: f64,
    /// Past the deadline: all-stop.
    pub deadline_missed: bool,
    /// The previous step still solving: all-stop.
    pub busy: bool,
}

impl LiveFrame {
    /// The frame of `plan` at sample `sample` (T `sample_time_s`): robot i `ids[i]` at
    /// `poses[i]` with reference `references[i]`, the modes named from `modes`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fleet: &str,
        sample: u64,
        sample_time_s: f64,
        ids: &[String],
        poses: &[Pose],
        references: &[Point],
        plan: &Plan,
        modes: &ModeLibrary,
        agents: &[MovingAgent],
        outcome: CallOutcome,
    ) -> Self {
        let robots = (0..poses.len())
            .map(|i| LiveRobot {
                id: ids.get(i).cloned().unwrap_or_default(),
                x_m: poses[i].x_m,
                y_m: poses[i].y_m,
                theta_rad: poses[i].theta_rad,
                mode: plan.command_name(i, modes).to_string(),
                reference: references[i],
                horizon: plan
                    .predicted
                    .get(i)
                    .map(|p| p.iter().map(Pose::point).collect())
                    .unwrap_or_default(),
            })
            .collect();
        Self::of(fleet, sample, sample_time_s, robots, agents, outcome)
    }

    /// The frame of a step's reply `resp` to the measured `robots` (by id; the request's
    /// poses, which the step checked, in the fleet's order as the reply's commands are).
    pub fn of_reply(
        fleet_id: &str,
        fleet: &Fleet,
        robots: &[RobotPose],
        agents: &[MovingAgent],
        resp: &StepResponse,
    ) -> Self {
        let poses = fleet.poses(robots).unwrap_or_default();
        let robots = resp
            .robots
            .iter()
            .zip(&poses)
            .map(|(c, p)| LiveRobot {
                id: c.id.clone(),
                x_m: p.x_m,
                y_m: p.y_m,
                theta_rad: p.theta_rad,
                mode: c.mode_name.clone(),
                reference: c.reference,
                horizon: c.predicted.iter().map(Pose::point).collect(),
            })
            .collect();
        let outcome = CallOutcome {
            status: resp.report.status,
            call_s: resp.report.total_time_s,
            deadline_missed: resp.deadline_missed,
            busy: resp.busy,
        };
        let t = fleet.scene.sample_time_s;
        Self::of(fleet_id, resp.sample, t, robots, agents, outcome)
    }

    fn of(
        fleet: &str,
        sample: u64,
        sample_time_s: f64,
        robots: Vec<LiveRobot>,
        agents: &[MovingAgent],
        outcome: CallOutcome,
    ) -> Self {
        let cost_m = robots
            .iter()
            .map(|r| Point::new(r.x_m, r.y_m).distance(&r.reference))
            .sum();
        Self {
            fleet: fleet.to_string(),
            sample,
            t_s: sample as f64 * sample_time_s,
            status: outcome.status.as_str().to_string(),
            solved: !outcome.deadline_missed
                && !outcome.busy
                && (outcome.status.is_solved() || outcome.status == SolveStatus::Searched),
            deadline_missed: outcome.deadline_missed,
            busy: outcome.busy,
            call_ms: outcome.call_s * 1e3,
            cost_m,
            robots,
            agents: agents.to_vec(),
        }
    }
}

/// What the hub carries: a fleet's step with the scene it ran in, or a fleet gone.
#[derive(Debug, Clone)]
pub enum LiveEvent {
    /// A step.
    Step {
        /// Who owns the fleet.
        owner: Owner,
        /// The scene in force.
        scene: Arc<LiveScene>,
        /// The step.
        frame: Arc<LiveFrame>,
    },
    /// The fleet was deleted.
    Gone {
        /// Who owned it.
        owner: Owner,
        /// Its id.
        fleet: String,
    },
}

impl LiveEvent {
    /// Who owns the fleet the event is about.
    pub fn owner(&self) -> Owner {
        match self {
            LiveEvent::Step { owner, .. } | LiveEvent::Gone { owner, .. } => *owner,
        }
    }
}

/// How many events the hub holds for a slow viewer before it skips ahead.
pub const LIVE_BACKLOG: usize = 256;

/// The hub every fleet's steps are published to; a viewer subscribes.
#[derive(Debug)]
pub struct LiveHub {
    tx: broadcast::Sender<LiveEvent>,
}

impl Default for LiveHub {
    fn default() -> Self {
        Self {
            tx: broadcast::channel(LIVE_BACKLOG).0,
        }
    }
}

impl LiveHub {
    /// True when somebody watches: only then is a frame worth building.
    pub fn watched(&self) -> bool {
        self.tx.receiver_count() > 0
    }

    /// Publishes `event` to every viewer (none: dropped). Never waits.
    pub fn publish(&self, event: LiveEvent) {
        let _ = self.tx.send(event);
    }

    /// A viewer's receiver of every event from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<LiveEvent> {
        self.tx.subscribe()
    }
}
