//! The route handlers.

use crate::auth::Caller;
use crate::deadline::{solve_with_deadline, Arrival, Asker};
use crate::error::{ApiError, Result};
use crate::extract::ApiJson;
use crate::live::{LiveEvent, LiveFrame};
use crate::session::{answer, Handle, Owner, Reply, Session};
use crate::types::{
    check_agents, FleetCreated, FleetSpec, FleetStatus, ObstaclesSpec, SolveRequest, SolveResponse,
    StepRequest, StepResponse,
};
use crate::AppState;
use axum::extract::{MatchedPath, Path, Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::Serialize;
use smpc_formulations::Deadline;
use smpc_formulations::Plan;
use smpc_formulations::Point;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A request's cancel flag, raised when the request is dropped before it has answered (its
/// client went away): the solve it started then stops at its next check.
struct CancelOnDrop {
    flag: Arc<AtomicBool>,
    armed: bool,
}

impl CancelOnDrop {
    fn new() -> Self {
        Self {
            flag: Arc::new(AtomicBool::new(false)),
            armed: true,
        }
    }

    /// The request has answered: nothing to cancel.
    fn disarm(&mut self) {
        self.armed = false;
    }
}

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        if self.armed {
            self.flag.store(true, Ordering::Relaxed);
        }
    }
}

/// When the request arrived: as the connection loop stamped it, else now.
fn arrived(arrival: Option<Extension<Arrival>>) -> Instant {
    arrival.map_or_else(Instant::now, |a| a.0 .0)
}

/// Middleware: counts every request by route and status, with its latency.
pub(crate) async fn observe(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_else(|| "unmatched".into());
    let t0 = Instant::now();
    let resp = next.run(req).await;
    state
        .metrics()
        .request(&route, resp.status().as_u16(), t0.elapsed().as_secs_f64());
    resp
}

#[derive(Serialize)]
pub(crate) struct Health {
    status: &'static str,
    sessions: usize,
}

/// `GET /healthz`.
pub(crate) async fn healthz(State(state): State<AppState>) -> Json<Health> {
    Json(Health {
        status: "ok",
        sessions: state.sessions(),
    })
}

/// `GET /metrics`.
pub(crate) async fn metrics_text(State(state): State<AppState>) -> Response {
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        state.metrics().render(state.sessions()),
    )
        .into_response()
}

/// `POST /v1/fleets`.
pub(crate) async fn create_fleet(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    ApiJson(spec): ApiJson<FleetSpec>,
) -> Result<Response> {
    let session = Session::new(&spec, &state.request_limits())?;
    let effective = session.effective();
    let id = state.store().insert(session, caller.0)?;
    Ok((StatusCode::CREATED, Json(FleetCreated { id, effective })).into_response())
}

/// `GET /v1/fleets/{id}`.
pub(crate) async fn get_fleet(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<Json<FleetStatus>> {
    let idle_s = state.store().idle_s(&id);
    let h = state.store().get(&id, caller.0)?;
    let s = h
        .session
        .lock()
        .map_err(|_| ApiError::Internal("a session's lock is poisoned".into()))?;
    Ok(Json(FleetStatus {
        idle_s,
        effective: s.effective(),
        steps: s.steps,
        ref_indices: s.trackers.indices(),
        references_reached: s.trackers.counts().0,
        id,
    }))
}

/// `DELETE /v1/fleets/{id}`.
pub(crate) async fn delete_fleet(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<StatusCode> {
    if state.store().remove(&id, caller.0)? {
        if state.live().watched() {
            let (owner, fleet) = (caller.0, id);
            state.live().publish(LiveEvent::Gone { owner, fleet });
        }
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(ApiError::NotFound(id))
    }
}

/// `PUT /v1/fleets/{id}/obstacles`: replaces the fleet's static obstacles (waits for a step
/// in flight).
pub(crate) async fn put_obstacles(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
    ApiJson(spec): ApiJson<ObstaclesSpec>,
) -> Result<StatusCode> {
    let h = state.store().get(&id, caller.0)?;
    // checked before the session's lock, so that a bad body never waits on a step
    let scene = h.fleet.with_obstacles(&spec)?;
    let mut s = h
        .session
        .lock()
        .map_err(|_| ApiError::Internal("a session's lock is poisoned".into()))?;
    h.show_scene(&scene);
    s.replace_obstacles(scene);
    Ok(StatusCode::NO_CONTENT)
}

/// The all-stop reply to a step, with the fleet's last references.
fn stop_reply(h: &Handle, req: &StepRequest, elapsed_s: f64, why: Reply) -> StepResponse {
    let poses = h.fleet.poses(&req.robots).unwrap_or_default();
    let (indices, refs): (Vec<usize>, Vec<Point>) = h
        .refs
        .lock()
        .map(|r| r.iter().copied().unzip())
        .unwrap_or_default();
    answer(
        &h.fleet,
        req.sample,
        &Plan::all_stop(&poses, elapsed_s),
        &indices,
        &refs,
        why,
    )
}

/// `POST /v1/fleets/{id}/step`.
pub(crate) async fn step_fleet(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    arrival: Option<Extension<Arrival>>,
    Path(id): Path<String>,
    ApiJson(req): ApiJson<StepRequest>,
) -> Result<Json<StepResponse>> {
    let arrived = arrived(arrival);
    let mut cancel = CancelOnDrop::new();
    let deadline = Deadline::cancellable(state.plan_by(arrived), cancel.flag.clone());
    let h = state.store().get(&id, caller.0)?;
    // validate the poses and agents before taking a solver slot
    h.fleet.poses(&req.robots)?;
    check_agents(&req.agents)?;
    // the previous step of this fleet is still solving: answer stop at once rather than
    // queue behind it
    if matches!(
        h.session.try_lock(),
        Err(std::sync::TryLockError::WouldBlock)
    ) {
        let resp = stop_reply(&h, &req, 0.0, Reply::Busy);
        state.metrics().busy();
        return Ok(Json(resp));
    }
    let work_h = h.clone();
    let work_req = req.clone();
    let asker = Asker {
        light: h.fleet.work(req.agents.len()) <= state.settings().light_work_max,
        owner: caller.0,
    };
    let ((resp, busy), missed) = solve_with_deadline(
        &state,
        arrived,
        asker,
        move || step_unless_busy(&work_h, &work_req, &deadline),
        |elapsed| (stop_reply(&h, &req, elapsed, Reply::DeadlineMissed), false),
    )
    .await?;
    cancel.disarm();
    if busy {
        state.metrics().busy();
    } else {
        state.metrics().solve(resp.report.status.as_str(), missed);
    }
    publish_step(&state, caller.0, &id, &h, &req, &resp);
    Ok(Json(resp))
}

/// Shows the step to whoever watches (nothing is built when nobody does).
fn publish_step(
    state: &AppState,
    owner: Owner,
    id: &str,
    h: &Handle,
    req: &StepRequest,
    resp: &StepResponse,
) {
    if !state.live().watched() {
        return;
    }
    let Some(scene) = h.live_scene() else {
        return;
    };
    let frame = LiveFrame::of_reply(id, &h.fleet, &req.robots, &req.agents, resp);
    state.live().publish(LiveEvent::Step {
        owner,
        scene,
        frame: Arc::new(frame),
    });
}

/// Steps the session, or answers all-stop with `busy` when another step of the same fleet
/// holds it (concurrent requests for one fleet do not queue behind each other).
fn step_unless_busy(
    h: &Handle,
    req: &StepRequest,
    deadline: &Deadline,
) -> Result<(StepResponse, bool)> {
    match h.session.try_lock() {
        Ok(mut s) => {
            if let Some(flag) = &deadline.cancel {
                h.solving(flag);
            }
            s.step(req.sample, &req.robots, &req.agents, deadline)
                .map(|r| (r, false))
        }
        Err(std::sync::TryLockError::WouldBlock) => {
            Ok((stop_reply(h, req, 0.0, Reply::Busy), true))
        }
        Err(std::sync::TryLockError::Poisoned(_)) => {
            Err(ApiError::Internal("a session's lock is poisoned".into()))
        }
    }
}

/// A stateless request's session: the fleet, its reference indices and its warm start as
/// the client handed them back.
fn stateless_session(req: &SolveRequest, state: &AppState) -> Result<Session> {
    let mut session =
        Session::new(&req.fleet, &state.request_limits()).map_err(|e| e.within("fleet"))?;
    let n = session.fleet.ids.len();
    if let Some(idx) = &req.ref_indices {
        // indices handed back: this is not the first sample, so the epsilon update applies
        session.trackers = session.fleet.tracks_at("ref_indices", idx)?;
    }
    if let Some(last) = &req.last_trajectory {
        let modes = session.fleet.scene.modes.len();
        smpc_formulations::check_sequences("last_trajectory", last, n, modes, None)?;
    }
    session
        .controller
        .set_warm_state(req.last_trajectory.clone());
    Ok(session)
}

/// `POST /v1/solve`.
pub(crate) async fn solve_stateless(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    arrival: Option<Extension<Arrival>>,
    ApiJson(req): ApiJson<SolveRequest>,
) -> Result<Json<SolveResponse>> {
    let arrived = arrived(arrival);
    let mut cancel = CancelOnDrop::new();
    let deadline = Deadline::cancellable(state.plan_by(arrived), cancel.flag.clone());
    let mut session = stateless_session(&req, &state)?;
    let fleet = session.fleet.clone();
    let n = fleet.ids.len();
    let robots = req.fleet.robots.clone();
    let agents = req.agents.clone();
    let sample = req.sample;
    let asker = Asker {
        light: fleet.work(req.agents.len()) <= state.settings().light_work_max,
        owner: caller.0,
    };
    let (resp, missed) = solve_with_deadline(
        &state,
        arrived,
        asker,
        move || {
            let step = session.step(sample, &robots, &agents, &deadline)?;
            Ok(SolveResponse {
                step,
                ref_indices: session.trackers.indices(),
                last_trajectory: session.controller.warm_state(),
            })
        },
        |elapsed| {
            let poses = fleet.poses(&req.fleet.robots).unwrap_or_default();
            let indices = req.ref_indices.clone().unwrap_or_else(|| vec![0; n]);
            let refs: Vec<Point> = indices
                .iter()
                .enumerate()
                .map(|(i, &k)| fleet.reference_point(i, k))
                .collect();
            SolveResponse {
                step: answer(
                    &fleet,
                    sample,
                    &Plan::all_stop(&poses, elapsed),
                    &indices,
                    &refs,
                    Reply::DeadlineMissed,
                ),
                ref_indices: indices,
                last_trajectory: None,
            }
        },
    )
    .await?;
    cancel.disarm();
    state
        .metrics()
        .solve(resp.step.report.status.as_str(), missed);
    Ok(Json(resp))
}
