//! # smpc-api
//!
//! The smpc optimiser as an HTTP service (axum). A fleet client creates a session
//! (`POST /v1/fleets`), then at every sample posts the measured poses
//! (`POST /v1/fleets/{id}/step`) and applies the modes it gets back; `POST /v1/solve` does
//! the same statelessly, everything in the body. Solves run off the async runtime (see
//! [`SolveOn`]), at most `max_concurrent_solves` at once (a busy service answers `503` with
//! `Retry-After`), each under a deadline counted from the request's arrival; a missed
//! deadline answers all-stop and says so. With API keys every `/v1` route needs one, and a
//! session answers only to the key that created it. Bad input is a `4xx` with a JSON body
//! naming the field. `api/openapi.yaml` describes the API.
#![deny(missing_docs)]

pub mod auth;
mod deadline;
pub mod error;
mod extract;
mod fair;
pub mod live;
pub mod metrics;
mod routes;
mod serve;
pub mod session;
pub mod settings;
pub mod types;

use auth::ApiKeys;
use axum::extract::DefaultBodyLimit;
use axum::middleware;
use axum::routing::{get, post, put};
use axum::Router;
pub use error::{ApiError, Result};
pub use extract::{parse_json, ApiJson};
use metrics::ServiceMetrics;
pub use serve::{serve, serve_until};
use session::{SessionLimits, SessionStore};
pub use settings::{ServiceSettings, SolveOn};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;
use types::RequestLimits;

struct Inner {
    settings: ServiceSettings,
    keys: ApiKeys,
    sessions: SessionStore,
    solves: SolverSlots,
    usage: fair::KeyUsage,
    metrics: ServiceMetrics,
    live: live::LiveHub,
    live_streams: Arc<live::stream::StreamCounts>,
}

/// The solver slots: a shared pool, and a few only light steps, and steps of the keys that
/// use the solvers least, may take.
pub(crate) struct SolverSlots {
    pub(crate) shared: Arc<Semaphore>,
    pub(crate) light: Arc<Semaphore>,
    /// Light steps waiting for a slot now: a heavy step gives way to them.
    pub(crate) light_waiting: std::sync::atomic::AtomicUsize,
}

impl SolverSlots {
    fn new(settings: &ServiceSettings) -> Self {
        let reserved = settings.light_only_solves();
        Self {
            shared: Arc::new(Semaphore::new(settings.max_concurrent_solves - reserved)),
            light: Arc::new(Semaphore::new(reserved)),
            light_waiting: std::sync::atomic::AtomicUsize::new(0),
        }
    }
}

/// Time kept back from a request's deadline for writing its answer (s).
pub const REPLY_RESERVE_S: f64 = 0.003;

/// The service's shared state.
#[derive(Clone)]
pub struct AppState(Arc<Inner>);

impl std::fmt::Debug for AppState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AppState")
            .field("settings", &self.0.settings)
            .field("keys", &self.0.keys)
            .field("sessions", &self.0.sessions)
            .finish()
    }
}

impl AppState {
    /// A state with validated settings and no API keys.
    pub fn new(settings: ServiceSettings) -> Result<Self> {
        Self::with_keys(settings, ApiKeys::none())
    }

    /// A state with validated settings whose `/v1` routes need one of `keys`.
    pub fn with_keys(settings: ServiceSettings, keys: ApiKeys) -> Result<Self> {
        settings.validate()?;
        let per_owner = if keys.required() {
            settings.max_sessions_per_key
        } else {
            settings.max_sessions
        };
        let limits = SessionLimits {
            total: settings.max_sessions,
            per_owner,
            idle: Duration::from_secs_f64(settings.session_idle_s),
            id_prefix: if settings.replica_tag.is_empty() {
                String::new()
            } else {
                format!("{}-", settings.replica_tag)
            },
        };
        Ok(Self(Arc::new(Inner {
            solves: SolverSlots::new(&settings),
            usage: fair::KeyUsage::default(),
            settings,
            keys,
            sessions: SessionStore::new(limits),
            metrics: ServiceMetrics::default(),
            live: live::LiveHub::default(),
            live_streams: Arc::default(),
        })))
    }

    /// The settings in force.
    pub fn settings(&self) -> &ServiceSettings {
        &self.0.settings
    }

    /// What a request may ask for.
    pub fn request_limits(&self) -> RequestLimits {
        self.0.settings.request_limits()
    }

    /// When a request that arrived at `arrived` must have its plan: the deadline, less
    /// [`REPLY_RESERVE_S`] for the answer.
    pub(crate) fn plan_by(&self, arrived: std::time::Instant) -> std::time::Instant {
        let left = (self.0.settings.request_deadline_s - REPLY_RESERVE_S).max(0.0);
        arrived + Duration::from_secs_f64(left)
    }

    pub(crate) fn keys(&self) -> &ApiKeys {
        &self.0.keys
    }

    pub(crate) fn store(&self) -> &SessionStore {
        &self.0.sessions
    }

    pub(crate) fn metrics(&self) -> &ServiceMetrics {
        &self.0.metrics
    }

    pub(crate) fn solver_slots(&self) -> &SolverSlots {
        &self.0.solves
    }

    pub(crate) fn usage(&self) -> &fair::KeyUsage {
        &self.0.usage
    }

    /// The hub every fleet's steps are published to: an operator's bridge subscribes here
    /// and sees the fleets of every key.
    pub fn live(&self) -> &live::LiveHub {
        &self.0.live
    }

    pub(crate) fn live_streams(&self) -> &Arc<live::stream::StreamCounts> {
        &self.0.live_streams
    }

    /// Live sessions.
    pub fn sessions(&self) -> usize {
        self.0.sessions.len()
    }

    /// Drops idle sessions; returns how many.
    pub fn expire_idle(&self) -> usize {
        self.0.sessions.expire()
    }
}

impl ServiceSettings {
    /// What a request may ask for under these settings.
    pub fn request_limits(&self) -> RequestLimits {
        RequestLimits {
            time_limit_max_s: self.request_deadline_s,
            max_id_chars: self.max_id_chars,
            max_mode_name_chars: self.max_mode_name_chars,
        }
    }
}

/// The router: the live page `/`, `/healthz` and `/metrics` open, the `/v1` routes behind
/// the API keys (when there are any), every route counted, bodies limited.
pub fn app(state: AppState) -> Router {
    let limit = state.0.settings.body_limit_bytes;
    let v1 = Router::new()
        .route("/v1/fleets", post(routes::create_fleet))
        .route(
            "/v1/fleets/{id}",
            get(routes::get_fleet).delete(routes::delete_fleet),
        )
        .route("/v1/fleets/{id}/step", post(routes::step_fleet))
        .route("/v1/fleets/{id}/obstacles", put(routes::put_obstacles))
        .route("/v1/solve", post(routes::solve_stateless))
        .route("/v1/live", get(live::stream::live_events))
        .route_layer(middleware::from_fn_with_state(
            state.clone(),
            auth::require_key,
        ));
    Router::new()
        .route("/", get(live::stream::page))
        .route("/healthz", get(routes::healthz))
        .route("/metrics", get(routes::metrics_text))
        .merge(v1)
        .layer(middleware::from_fn_with_state(
            state.clone(),
            routes::observe,
        ))
        .layer(DefaultBodyLimit::max(limit))
        .with_state(state)
}
