//! Fleet sessions: the controller (with its warm start) and the reference trackers of one
//! fleet, kept between the samples a client polls; expired after an idle time.

use crate::error::{ApiError, Result};
use crate::types::{Effective, Fleet, FleetSpec, RobotCommand, RobotPose, StepResponse};
use smpc_formulations::controller::Controller;
use smpc_formulations::model::Point;
use smpc_formulations::problem::Problem;
use smpc_formulations::reference::ReferenceTracker;
use smpc_formulations::report::Plan;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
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
    /// One reference tracker per robot.
    pub trackers: Vec<ReferenceTracker>,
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
    /// A session from a spec: validates it, builds the controller, sets the initial indices (9).
    pub fn new(spec: &FleetSpec) -> Result<Self> {
        let fleet = spec.validate()?;
        let poses = fleet.poses(&spec.robots)?;
        let controller = fleet.controller.build()?;
        let trackers: Vec<ReferenceTracker> = poses
            .iter()
            .map(|p| ReferenceTracker::new(&fleet.path, &p.point()))
            .collect();
        let refs = trackers
            .iter()
            .map(|t| (t.index, *t.reference(&fleet.path)))
            .collect();
        Ok(Self {
            fleet: Arc::new(fleet),
            refs: Arc::new(Mutex::new(refs)),
            controller,
            trackers,
            steps: 0,
        })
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
            controller: self.fleet.controller.clone(),
            path_points_kept: self.fleet.path.len(),
            robots: self.fleet.ids.clone(),
        }
    }

    /// One sample: update the references from the measured poses, plan, and answer.
    pub fn step(&mut self, sample: u64, robots: &[RobotPose]) -> Result<StepResponse> {
        let poses = self.fleet.poses(robots)?;
        if self.steps > 0 {
            for (t, p) in self.trackers.iter_mut().zip(&poses) {
                t.update(&self.fleet.path, &p.point(), &self.fleet.reference);
            }
        }
        let references: Vec<Point> = self
            .trackers
            .iter()
            .map(|t| *t.reference(&self.fleet.path))
            .collect();
        let plan = self.controller.plan(&Problem {
            scene: &self.fleet.scene,
            poses: &poses,
            references: &references,
        })?;
        self.steps += 1;
        let indices: Vec<usize> = self.trackers.iter().map(|t| t.index).collect();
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
            false,
        ))
    }
}

/// The reply for a plan.
pub fn answer(
    fleet: &Fleet,
    sample: u64,
    plan: &Plan,
    indices: &[usize],
    references: &[Point],
    deadline_missed: bool,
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
        deadline_missed,
    }
}

struct Entry {
    handle: Handle,
    last_used: Instant,
}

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
}

/// All live sessions.
#[derive(Default)]
pub struct SessionStore {
    sessions: Mutex<HashMap<String, Entry>>,
    counter: AtomicU64,
}

impl std::fmt::Debug for SessionStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SessionStore")
            .field("live", &self.len())
            .finish()
    }
}

impl SessionStore {
    /// Stores a session and returns its new id.
    pub fn insert(&self, session: Session) -> String {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let salt = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos() as u64)
            .unwrap_or(0);
        let id = format!("f{:x}{:06x}", n + 1, salt & 0xff_ffff);
        if let Ok(mut map) = self.sessions.lock() {
            let handle = Handle {
                fleet: session.fleet.clone(),
                refs: session.refs.clone(),
                session: Arc::new(Mutex::new(session)),
            };
            map.insert(
                id.clone(),
                Entry {
                    handle,
                    last_used: Instant::now(),
                },
            );
        }
        id
    }

    /// The session with `id`, marking it used.
    pub fn get(&self, id: &str) -> Result<Handle> {
        let mut map = self
            .sessions
            .lock()
            .map_err(|_| ApiError::NotFound(id.into()))?;
        let e = map
            .get_mut(id)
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

    /// Removes `id`; false when there was none.
    pub fn remove(&self, id: &str) -> bool {
        self.sessions
            .lock()
            .map(|mut m| m.remove(id).is_some())
            .unwrap_or(false)
    }

    /// Drops every session idle for longer than `idle`; returns how many.
    pub fn expire(&self, idle: Duration) -> usize {
        self.sessions
            .lock()
            .map(|mut m| {
                let before = m.len();
                m.retain(|_, e| e.last_used.elapsed() <= idle);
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
