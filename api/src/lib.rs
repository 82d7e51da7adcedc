//! # smpc-api
//!
//! The smpc optimiser as an HTTP service (axum). A fleet client creates a session
//! (`POST /v1/fleets`), then at every sample posts the measured poses
//! (`POST /v1/fleets/{id}/step`) and applies the modes it gets back; `POST /v1/solve` does
//! the same statelessly, everything in the body. Solves run off the async runtime (see
//! [`SolveOn`]), at most `max_concurrent_solves` at once (a busy service answers `503` with `Retry-After`),
//! each under a deadline shorter than the sample time; a missed deadline answers all-stop and
//! says so. Bad input is a `4xx` with a JSON body naming the field. `api/openapi.yaml`
//! describes the API.
#![deny(missing_docs)]

pub mod error;
pub mod metrics;
pub mod session;
pub mod types;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, FromRequest, MatchedPath, Path, Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
pub use error::{ApiError, Result};
use metrics::ServiceMetrics;
use serde::{Deserialize, Serialize};
use session::{answer, Handle, Session, SessionStore};
use smpc_formulations::model::Point;
use smpc_formulations::report::Plan;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::Semaphore;
use types::{
    FleetCreated, FleetSpec, FleetStatus, SolveRequest, SolveResponse, StepRequest, StepResponse,
};

/// Service settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServiceSettings {
    /// Solves allowed at once; a request that finds no free slot within `queue_wait_s`
    /// answers `503`.
    pub max_concurrent_solves: usize,
    /// How long a request may wait for a solver slot (s); at most the deadline.
    pub queue_wait_s: f64,
    /// A solve not done after this long answers all-stop (s); below the 0.033 s sample.
    pub request_deadline_s: f64,
    /// Sessions idle for longer are dropped (s).
    pub session_idle_s: f64,
    /// Largest request body (bytes).
    pub body_limit_bytes: usize,
    /// Which thread runs a solve.
    pub solve_on: SolveOn,
}

/// Which thread runs a solve. Either way the async runtime keeps serving other requests
/// while a solve runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveOn {
    /// The thread that read the request, after handing its runtime worker to a spare thread
    /// (`tokio::task::block_in_place`): no thread wake-up on the way in or out, about 0.2 ms
    /// less per round trip on a 2-core VM. A solve cannot be abandoned part way: the reply
    /// waits for it (the solver's own `time_limit_s` bounds it), and one that ends after the
    /// deadline answers all-stop with `deadline_missed`. A request that had to wait for its
    /// solver slot (a busy spell, part of its deadline spent) goes to the blocking pool
    /// instead, where the deadline holds. Needs a multi-thread runtime; on a current-thread
    /// runtime solves go to the blocking pool.
    #[default]
    RequestThread,
    /// tokio's blocking pool: the reply leaves at the deadline even when the solve is still
    /// running (the abandoned solve finishes in the background, and the fleet's next step
    /// answers all-stop at once until it has).
    BlockingPool,
}

impl Default for ServiceSettings {
    fn default() -> Self {
        Self {
            max_concurrent_solves: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(2),
            queue_wait_s: 0.02,
            request_deadline_s: 0.03,
            session_idle_s: 300.0,
            body_limit_bytes: 1 << 20,
            solve_on: SolveOn::default(),
        }
    }
}

impl ServiceSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, problem: &str| ApiError::Invalid {
            field: field.into(),
            problem: problem.into(),
        };
        if self.max_concurrent_solves == 0 || self.max_concurrent_solves > 1024 {
            return Err(bad("max_concurrent_solves", "must be in 1..=1024"));
        }
        if !(self.queue_wait_s.is_finite() && self.queue_wait_s >= 0.0) {
            return Err(bad("queue_wait_s", "must be >= 0"));
        }
        if !(self.request_deadline_s.is_finite() && self.request_deadline_s > 0.0) {
            return Err(bad("request_deadline_s", "must be > 0"));
        }
        if !(self.session_idle_s.is_finite() && self.session_idle_s > 0.0) {
            return Err(bad("session_idle_s", "must be > 0"));
        }
        if self.body_limit_bytes < 1024 {
            return Err(bad("body_limit_bytes", "must be at least 1024"));
        }
        Ok(())
    }
}

struct Inner {
    settings: ServiceSettings,
    sessions: SessionStore,
    solves: Arc<Semaphore>,
    metrics: ServiceMetrics,
}

/// The service's shared state.
#[derive(Clone)]
pub struct AppState(Arc<Inner>);

impl std::fmt::Debug for AppState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AppState")
            .field("settings", &self.0.settings)
            .field("sessions", &self.0.sessions)
            .finish()
    }
}

impl AppState {
    /// A state with validated settings.
    pub fn new(settings: ServiceSettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self(Arc::new(Inner {
            solves: Arc::new(Semaphore::new(settings.max_concurrent_solves)),
            settings,
            sessions: SessionStore::default(),
            metrics: ServiceMetrics::default(),
        })))
    }

    /// Live sessions.
    pub fn sessions(&self) -> usize {
        self.0.sessions.len()
    }

    /// Drops idle sessions; returns how many.
    pub fn expire_idle(&self) -> usize {
        self.0
            .sessions
            .expire(Duration::from_secs_f64(self.0.settings.session_idle_s))
    }
}

/// JSON body extractor whose errors name the field (`serde_path_to_error`) and say whether
/// the body was malformed (`400`), not what was expected (`422`) or too large (`413`).
#[derive(Debug)]
pub struct ApiJson<T>(pub T);

impl<S, T> FromRequest<S> for ApiJson<T>
where
    S: Send + Sync,
    T: serde::de::DeserializeOwned,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self> {
        let limit = req
            .extensions()
            .get::<BodyLimit>()
            .map(|b| b.0)
            .unwrap_or(0);
        let bytes = Bytes::from_request(req, state).await.map_err(|r| {
            if r.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::TooLarge(limit)
            } else {
                ApiError::Malformed {
                    field: None,
                    problem: r.body_text(),
                }
            }
        })?;
        parse_json(&bytes).map(ApiJson)
    }
}

#[derive(Debug, Clone, Copy)]
struct BodyLimit(usize);

/// Parses a JSON body; errors name the field.
pub fn parse_json<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T> {
    // the plain parser first (the usual case, about twice as fast); the path-tracking one
    // only to explain a failure
    if let Ok(value) = serde_json::from_slice(bytes) {
        return Ok(value);
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        match inner.classify() {
            serde_json::error::Category::Data => ApiError::Invalid {
                field: if path == "." { "body".into() } else { path },
                problem: inner.to_string(),
            },
            _ => ApiError::Malformed {
                field: (path != ".").then_some(path),
                problem: inner.to_string(),
            },
        }
    })?;
    de.end().map_err(|e| ApiError::Malformed {
        field: None,
        problem: e.to_string(),
    })?;
    Ok(value)
}

/// The router.
pub fn app(state: AppState) -> Router {
    let limit = state.0.settings.body_limit_bytes;
    Router::new()
        .route("/healthz", get(healthz))
        .route("/metrics", get(metrics_text))
        .route("/v1/fleets", post(create_fleet))
        .route("/v1/fleets/{id}", get(get_fleet).delete(delete_fleet))
        .route("/v1/fleets/{id}/step", post(step_fleet))
        .route("/v1/solve", post(solve_stateless))
        .layer(middleware::from_fn_with_state(state.clone(), observe))
        .layer(DefaultBodyLimit::max(limit))
        .layer(axum::Extension(BodyLimit(limit)))
        .with_state(state)
}

async fn observe(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_else(|| "unmatched".into());
    let t0 = Instant::now();
    let resp = next.run(req).await;
    state
        .0
        .metrics
        .request(&route, resp.status().as_u16(), t0.elapsed().as_secs_f64());
    resp
}

#[derive(Serialize)]
struct Health {
    status: &'static str,
    sessions: usize,
}

async fn healthz(State(state): State<AppState>) -> Json<Health> {
    Json(Health {
        status: "ok",
        sessions: state.sessions(),
    })
}

async fn metrics_text(State(state): State<AppState>) -> Response {
    state.expire_idle();
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        state.0.metrics.render(state.sessions()),
    )
        .into_response()
}

async fn create_fleet(
    State(state): State<AppState>,
    ApiJson(spec): ApiJson<FleetSpec>,
) -> Result<Response> {
    state.expire_idle();
    let session = Session::new(&spec)?;
    let effective = session.effective();
    let id = state.0.sessions.insert(session);
    Ok((StatusCode::CREATED, Json(FleetCreated { id, effective })).into_response())
}

async fn get_fleet(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<FleetStatus>> {
    state.expire_idle();
    let idle_s = state.0.sessions.idle_s(&id);
    let h = state.0.sessions.get(&id)?;
    let s = h
        .session
        .lock()
        .map_err(|_| ApiError::NotFound(id.clone()))?;
    Ok(Json(FleetStatus {
        idle_s,
        effective: s.effective(),
        steps: s.steps,
        ref_indices: s.trackers.iter().map(|t| t.index).collect(),
        references_reached: s.trackers.iter().map(|t| t.reached).collect(),
        id,
    }))
}

async fn delete_fleet(State(state): State<AppState>, Path(id): Path<String>) -> Result<StatusCode> {
    if state.0.sessions.remove(&id) {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(ApiError::NotFound(id))
    }
}

/// Runs `work` under a solver slot and the request deadline, on the thread `solve_on` says;
/// on a missed deadline answers `on_timeout()` instead.
async fn solve_with_deadline<T: Send + 'static>(
    state: &AppState,
    work: impl FnOnce() -> Result<T> + Send + 'static,
    on_timeout: impl FnOnce(f64) -> T,
) -> Result<(T, bool)> {
    let t0 = Instant::now();
    // wait a little for a slot (fleets polling on the same clock arrive together), then
    // refuse: a solve that starts later than this would miss the sample anyway
    let wait = Duration::from_secs_f64(
        state
            .0
            .settings
            .queue_wait_s
            .min(state.0.settings.request_deadline_s),
    );
    let saturated = || ApiError::Saturated(state.0.settings.max_concurrent_solves);
    let (permit, queued) = match state.0.solves.clone().try_acquire_owned() {
        Ok(permit) => (permit, false),
        Err(_) if wait.is_zero() => return Err(saturated()),
        Err(_) => match tokio::time::timeout(wait, state.0.solves.clone().acquire_owned()).await {
            Ok(Ok(permit)) => (permit, true),
            _ => return Err(saturated()),
        },
    };
    // the deadline counts from the request's arrival, the wait for a slot included
    let deadline_s = state.0.settings.request_deadline_s;
    let multi_thread = tokio::runtime::Handle::current().runtime_flavor()
        == tokio::runtime::RuntimeFlavor::MultiThread;
    // a request that had to queue for its slot is in a busy spell and has spent part of its
    // deadline: it goes to the pool, where the deadline is kept even if the solve runs late
    if state.0.settings.solve_on == SolveOn::RequestThread && multi_thread && !queued {
        // a panic in the solve is the same answer as on the pool, not a dropped connection
        let out = tokio::task::block_in_place(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(work))
        });
        drop(permit);
        let elapsed_s = t0.elapsed().as_secs_f64();
        return match out {
            Err(_) => Err(solve_failed("the solve panicked")),
            Ok(Ok(_)) if elapsed_s > deadline_s => Ok((on_timeout(elapsed_s), true)),
            Ok(out) => out.map(|v| (v, false)),
        };
    }
    let task = tokio::task::spawn_blocking(move || {
        let out = work();
        drop(permit);
        out
    });
    let deadline = Duration::from_secs_f64(deadline_s).saturating_sub(t0.elapsed());
    match tokio::time::timeout(deadline, task).await {
        Ok(Ok(out)) => out.map(|v| (v, false)),
        Ok(Err(join)) => Err(solve_failed(&join.to_string())),
        Err(_) => Ok((on_timeout(t0.elapsed().as_secs_f64()), true)),
    }
}

/// The answer to a solve that died: the controller could not handle this input.
fn solve_failed(why: &str) -> ApiError {
    ApiError::Invalid {
        field: "controller".into(),
        problem: format!("the solve failed: {why}"),
    }
}

fn stop_reply(h: &Handle, req: &StepRequest, elapsed_s: f64) -> StepResponse {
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
        true,
    )
}

async fn step_fleet(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiJson(req): ApiJson<StepRequest>,
) -> Result<Json<StepResponse>> {
    state.expire_idle();
    let h = state.0.sessions.get(&id)?;
    // validate the poses before taking a solver slot
    h.fleet.poses(&req.robots)?;
    // the previous step of this fleet is still solving (it missed its deadline): answer stop
    // at once rather than queue behind it
    if matches!(
        h.session.try_lock(),
        Err(std::sync::TryLockError::WouldBlock)
    ) {
        let resp = stop_reply(&h, &req, 0.0);
        state.0.metrics.solve(resp.report.status.as_str(), true);
        return Ok(Json(resp));
    }
    let work_h = h.clone();
    let work_req = req.clone();
    let (resp, missed) = solve_with_deadline(
        &state,
        move || {
            let mut s = work_h
                .session
                .lock()
                .map_err(|_| ApiError::NotFound("session lock poisoned".into()))?;
            s.step(work_req.sample, &work_req.robots)
        },
        |elapsed| stop_reply(&h, &req, elapsed),
    )
    .await?;
    state.0.metrics.solve(resp.report.status.as_str(), missed);
    Ok(Json(resp))
}

async fn solve_stateless(
    State(state): State<AppState>,
    ApiJson(req): ApiJson<SolveRequest>,
) -> Result<Json<SolveResponse>> {
    let mut session = Session::new(&req.fleet)?;
    let n = session.fleet.ids.len();
    if let Some(idx) = &req.ref_indices {
        if idx.len() != n {
            return Err(ApiError::Invalid {
                field: "ref_indices".into(),
                problem: format!("has {} entries for {n} robots", idx.len()),
            });
        }
        for (i, &k) in idx.iter().enumerate() {
            if k >= session.fleet.path.len() {
                return Err(ApiError::Invalid {
                    field: format!("ref_indices[{i}]"),
                    problem: format!(
                        "{k} is past the {} kept reference points",
                        session.fleet.path.len()
                    ),
                });
            }
            session.trackers[i] = smpc_formulations::reference::ReferenceTracker::at(k);
        }
        // indices handed back: this is not the first sample, so the epsilon update applies
        session.steps = 1;
    }
    if let Some(last) = &req.last_trajectory {
        if last.len() != n
            || last
                .iter()
                .flatten()
                .any(|&m| m >= session.fleet.scene.modes.len())
        {
            return Err(ApiError::Invalid {
                field: "last_trajectory".into(),
                problem: format!(
                    "needs {n} sequences of mode indices below {}",
                    session.fleet.scene.modes.len()
                ),
            });
        }
    }
    session
        .controller
        .set_warm_state(req.last_trajectory.clone());
    let fleet = session.fleet.clone();
    let robots = req.fleet.robots.clone();
    let sample = req.sample;
    let (resp, missed) = solve_with_deadline(
        &state,
        move || {
            let step = session.step(sample, &robots)?;
            Ok(SolveResponse {
                step,
                ref_indices: session.trackers.iter().map(|t| t.index).collect(),
                last_trajectory: session.controller.warm_state(),
            })
        },
        |elapsed| {
            let poses = fleet.poses(&req.fleet.robots).unwrap_or_default();
            let indices = req.ref_indices.clone().unwrap_or_else(|| vec![0; n]);
            let refs: Vec<Point> = indices
                .iter()
                .map(|&k| fleet.path.points[k % fleet.path.len()])
                .collect();
            SolveResponse {
                step: answer(
                    &fleet,
                    sample,
                    &Plan::all_stop(&poses, elapsed),
                    &indices,
                    &refs,
                    true,
                ),
                ref_indices: indices,
                last_trajectory: None,
            }
        },
    )
    .await?;
    state
        .0
        .metrics
        .solve(resp.step.report.status.as_str(), missed);
    Ok(Json(resp))
}

/// Serves `app` on `listener` until SIGINT or SIGTERM, dropping idle sessions meanwhile.
pub async fn serve(listener: tokio::net::TcpListener, state: AppState) -> std::io::Result<()> {
    let sweeper_state = state.clone();
    let sweeper = tokio::spawn(async move {
        let mut tick = tokio::time::interval(Duration::from_secs(5));
        loop {
            tick.tick().await;
            sweeper_state.expire_idle();
        }
    });
    let out = axum::serve(listener, app(state))
        .with_graceful_shutdown(shutdown_signal())
        .await;
    sweeper.abort();
    out
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}
