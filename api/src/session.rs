//! Fleet sessions: the controller (with its warm start) and the reference trackers of one
//! fleet, kept between the samples a client polls; expired after an idle time.

use crate::error::{ApiError, Result};
use crate::live::LiveScene;
use crate::types::{
    check_agents, Effective, Fleet, FleetSpec, RequestLimits, RobotCommand, RobotPose, StepResponse,
};
use smpc_formulations::Controller;
use smpc_formulations::Deadline;
use smpc_formulations::MovingAgent;
use smpc_formulations::Plan;
use smpc_formulations::Point;
use smpc_formulations::Problem;
use smpc_formulations::Tracks;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// One fleet's state.
pub struct Session {
    /// The validated fleet.
    pub fleet: Arc<Fleet>,
    /// Every robot's reference index and point after the last step, readable while a step runs.
    pub refs: Arc<Mutex<Vec<(usize, Point)>>>,
    /// Its controller, warm between samples.
    pub controller: Box<dyn Controller>,
    /// The robots' reference trackers, each on its own path.
    pub trackers: Tracks,
    /// The scene in force: the fleet's, with its static obstacles as last replaced.
    pub scene: smpc_formulations::Scene,
    /// Steps served.
    pub steps: u64,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("controller", &self.controller.name())
            .field("robots", &self.fleet.ids)
            .field("steps", &self.steps)
            .finish()
    }
}

impl Session {
    /// A session from a spec: validates it against `limits`, builds the controller, sets the
    /// initial indices (9).
    pub fn new(spec: &FleetSpec, limits: &RequestLimits) -> Result<Self> {
        let fleet = spec.validate(limits)?;
        let poses = fleet.poses(&spec.robots)?;
        let controller = fleet.controller.build();
        let starts: Vec<Point> = poses.iter().map(|p| p.point()).collect();
        let trackers = match &spec.ref_indices {
            Some(idx) => fleet.tracks_at("ref_indices", idx)?,
            None => fleet.tracks(&starts),
        };
        let refs = trackers
            .indices()
            .into_iter()
            .zip(trackers.references())
            .collect();
        Ok(Self {
            scene: fleet.scene.clone(),
            fleet: Arc::new(fleet),
            refs: Arc::new(Mutex::new(refs)),
            controller,
            trackers,
            steps: 0,
        })
    }

    /// Puts in force `scene`, the fleet's scene with other static obstacles as
    /// [`Fleet::with_obstacles`] checked it: the controller plans round them from the next step
    /// on, and the stall rule sees them.
    pub fn replace_obstacles(&mut self, scene: smpc_formulations::Scene) {
        self.trackers.see_obstacles(
            &scene.obstacles,
            &scene.polygons,
            scene.robot.radius_m,
            self.fleet.reference.inflation_m,
        );
        self.scene = scene;
    }

    /// The settings in force.
    pub fn effective(&self) -> Effective {
        let s = &self.fleet.scene;
        Effective {
            robot: s.robot,
            modes: s.modes.clone(),
            sample_time_s: s.sample_time_s,
            arena: s.arena,
            reference: self.fleet.reference,
            controller: self.fleet.controller.clone().into_inner(),
            path_points_kept: self.fleet.paths.paths[0].len(),
            robots: self.fleet.ids.clone(),
        }
    }

    /// One sample: update the references from the measured poses, plan by `stop_at`, and
    /// answer.
    pub fn step(
        &mut self,
        sample: u64,
        robots: &[RobotPose],
        agents: &[MovingAgent],
        deadline: &Deadline,
    ) -> Result<StepResponse> {
        let poses = self.fleet.poses(robots)?;
        check_agents(agents)?;
        let positions: Vec<Point> = poses.iter().map(|p| p.point()).collect();
        self.trackers.update(&positions, &self.fleet.reference);
        let references = self.trackers.references();
        let plan = self.controller.plan_until(
            &Problem {
                agents,
                scene: &self.scene,
                poses: &poses,
                references: &references,
            },
            deadline,
        )?;
        self.steps += 1;
        let indices = self.trackers.indices();
        if let Ok(mut snap) = self.refs.lock() {
            *snap = indices
                .iter()
                .copied()
                .zip(references.iter().copied())
                .collect();
        }
        Ok(answer(
            &self.fleet,
            sample,
            &plan,
            &indices,
            &references,
            Reply::Planned,
        ))
    }
}

/// Why a reply carries the plan it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reply {
    /// The controller's plan, on time.
    Planned,
    /// All-stop: the deadline passed first.
    DeadlineMissed,
    /// All-stop: the fleet's previous step was still solving.
    Busy,
}

/// The reply for a plan.
pub fn answer(
    fleet: &Fleet,
    sample: u64,
    plan: &Plan,
    indices: &[usize],
    references: &[Point],
    why: Reply,
) -> StepResponse {
    let scene = &fleet.scene;
    let robots = fleet
        .ids
        .iter()
        .enumerate()
        .map(|(i, id)| {
            let mode = plan.mode(i);
            let m = &scene.modes.modes[mode.min(scene.modes.len() - 1)];
            let u = m.wheels.to_unicycle(scene.robot.inter_wheel_m);
            let w = m.wheels.to_angular(scene.robot.wheel_radius_m);
            RobotCommand {
                id: id.clone(),
                mode,
                mode_name: m.name.clone(),
                right_mps: m.wheels.right_mps,
                left_mps: m.wheels.left_mps,
                v_mps: u.v_mps,
                omega_radps: u.omega_radps,
                right_radps: w.right_radps,
                left_radps: w.left_radps,
                ref_index: indices[i],
                reference: references[i],
                predicted: plan.predicted.get(i).cloned().unwrap_or_default(),
            }
        })
        .collect();
    StepResponse {
        sample,
        robots,
        report: plan.report.clone(),
        deadline_missed: why == Reply::DeadlineMissed,
        busy: why == Reply::Busy,
    }
}

struct Entry {
    handle: Handle,
    owner: Owner,
    last_used: Instant,
}

impl Entry {
    /// True when the session has been unused for longer than `idle`: it is gone.
    fn expired(&self, idle: Duration) -> bool {
        self.last_used.elapsed() > idle
    }
}

pub use crate::auth::Owner;

/// What a request needs of a session: the session itself (locked while a step runs) and the
/// parts a reply can read without the lock.
#[derive(Clone, Debug)]
pub struct Handle {
    /// The session.
    pub session: Arc<Mutex<Session>>,
    /// Its fleet.
    pub fleet: Arc<Fleet>,
    /// Its reference snapshot.
    pub refs: Arc<Mutex<Vec<(usize, Point)>>>,
    /// The cancel flag of the step solving now, raised when the session is deleted.
    pub inflight: Arc<Mutex<Option<Arc<AtomicBool>>>>,
    /// The scene as a viewer sees it, replaced with the obstacles.
    pub live_scene: Arc<Mutex<Arc<LiveScene>>>,
}

impl Handle {
    /// Marks `cancel` as the flag of the step now solving this session.
    pub fn solving(&self, cancel: &Arc<AtomicBool>) {
        if let Ok(mut slot) = self.inflight.lock() {
            *slot = Some(cancel.clone());
        }
    }

    /// The scene a viewer sees now.
    pub fn live_scene(&self) -> Option<Arc<LiveScene>> {
        self.live_scene.lock().ok().map(|s| s.clone())
    }

    /// A viewer sees `scene` from now on: the last one's obstacles replaced.
    pub fn show_scene(&self, scene: &smpc_formulations::Scene) {
        if let Ok(mut slot) = self.live_scene.lock() {
            let next = LiveScene::new(
                &slot.fleet,
                slot.version + 1,
                scene,
                &self.fleet.paths.paths,
            );
            *slot = Arc::new(next);
        }
    }

    /// Cancels the step solving now, if any: its build stops at its next check.
    pub fn cancel_inflight(&self) {
        if let Ok(slot) = self.inflight.lock() {
            if let Some(flag) = slot.as_ref() {
                flag.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// How many sessions may live at once, and for how long unused.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionLimits {
    /// In all.
    pub total: usize,
    /// Per owner.
    pub per_owner: usize,
    /// A session unused for longer is gone.
    pub idle: Duration,
    /// Put before every id (the replica's tag and a dash, or nothing).
    pub id_prefix: String,
}

/// All live sessions.
pub struct SessionStore {
    sessions: Mutex<HashMap<String, Entry>>,
    limits: SessionLimits,
}

impl std::fmt::Debug for SessionStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SessionStore")
            .field("live", &self.len())
            .field("limits", &self.limits)
            .finish()
    }
}

/// A new session id: `prefix`, `f` and 128 bits from the operating system's random source,
/// in hex.
fn new_id(prefix: &str) -> Result<String> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes)
        .map_err(|e| ApiError::Internal(format!("the random source failed: {e}")))?;
    let mut id = String::with_capacity(prefix.len() + 33);
    id.push_str(prefix);
    id.push('f');
    for b in bytes {
        id.push_str(&format!("{b:02x}"));
    }
    Ok(id)
}

fn poisoned() -> ApiError {
    ApiError::Internal("the session table's lock is poisoned".into())
}

impl SessionStore {
    /// An empty store holding at most `limits` sessions.
    pub fn new(limits: SessionLimits) -> Self {
        Self {
            sessions: Mutex::new(HashMap::new()),
            limits,
        }
    }

    /// Stores a session for `owner` and returns its new id; `429` past the limits.
    pub fn insert(&self, session: Session, owner: Owner) -> Result<String> {
        let id = new_id(&self.limits.id_prefix)?;
        let mut map = self.sessions.lock().map_err(|_| poisoned())?;
        if map.len() >= self.limits.total {
            map.retain(|_, e| !e.expired(self.limits.idle));
        }
        if map.len() >= self.limits.total {
            return Err(ApiError::TooManySessions(self.limits.total));
        }
        let owned = map.values().filter(|e| e.owner == owner).count();
        if owned >= self.limits.per_owner {
            return Err(ApiError::TooManySessions(self.limits.per_owner));
        }
        let live_scene = LiveScene::new(&id, 0, &session.scene, &session.fleet.paths.paths);
        let handle = Handle {
            live_scene: Arc::new(Mutex::new(Arc::new(live_scene))),
            fleet: session.fleet.clone(),
            refs: session.refs.clone(),
            session: Arc::new(Mutex::new(session)),
            inflight: Arc::new(Mutex::new(None)),
        };
        map.insert(
            id.clone(),
            Entry {
                handle,
                owner,
                last_used: Instant::now(),
            },
        );
        Ok(id)
    }

    /// The session with `id` if `owner` created it, marking it used; `404` otherwise (so
    /// that another owner's session cannot be told from none).
    pub fn get(&self, id: &str, owner: Owner) -> Result<Handle> {
        let mut map = self.sessions.lock().map_err(|_| poisoned())?;
        if map.get(id).is_some_and(|e| e.expired(self.limits.idle)) {
            map.remove(id);
        }
        let e = map
            .get_mut(id)
            .filter(|e| e.owner == owner)
            .ok_or_else(|| ApiError::NotFound(id.into()))?;
        e.last_used = Instant::now();
        Ok(e.handle.clone())
    }

    /// Seconds since `id` was last used.
    pub fn idle_s(&self, id: &str) -> f64 {
        self.sessions
            .lock()
            .ok()
            .and_then(|m| m.get(id).map(|e| e.last_used.elapsed().as_secs_f64()))
            .unwrap_or(0.0)
    }

    /// Removes `id` if `owner` created it; false when there was none.
    pub fn remove(&self, id: &str, owner: Owner) -> Result<bool> {
        let mut map = self.sessions.lock().map_err(|_| poisoned())?;
        if map.get(id).is_none_or(|e| e.owner != owner) {
            return Ok(false);
        }
        if let Some(e) = map.remove(id) {
            e.handle.cancel_inflight();
        }
        Ok(true)
    }

    /// Drops every session idle for longer than the limit; returns how many.
    pub fn expire(&self) -> usize {
        self.sessions
            .lock()
            .map(|mut m| {
                let before = m.len();
                m.retain(|_, e| !e.expired(self.limits.idle));
                before - m.len()
            })
            .unwrap_or(0)
    }

    /// Live sessions.
    pub fn len(&self) -> usize {
        self.sessions.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// True with no session.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
