//! `GET /` (the page) and `GET /v1/live` (a key's fleets as server-sent events): a stream
//! carries only the events of the caller's own fleets, each fleet's scene once per version,
//! and ends after `live_stream_max_s`; streams are counted in all and per key.

use super::LiveEvent;
use crate::auth::{Caller, Owner};
use crate::error::{ApiError, Result};
use crate::AppState;
use axum::extract::State;
use axum::http::header;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::Extension;
use std::collections::{HashMap, VecDeque};
use std::convert::Infallible;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::broadcast::Receiver;

/// The page: it asks for the API key and draws the key's fleets from `GET /v1/live`.
const PAGE: &str = include_str!("page.html");

/// `GET /`.
pub(crate) async fn page() -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            // the page's own script only, and no frame around it
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; \
                 connect-src 'self'; frame-ancestors 'none'",
            ),
        ],
        PAGE,
    )
        .into_response()
}

/// The open live-view streams, in all and per owner.
#[derive(Debug, Default)]
pub(crate) struct StreamCounts {
    open: Mutex<HashMap<Owner, usize>>,
}

/// One open stream, counted until dropped.
pub(crate) struct StreamPermit {
    counts: Arc<StreamCounts>,
    owner: Owner,
}

impl Drop for StreamPermit {
    fn drop(&mut self) {
        if let Ok(mut open) = self.counts.open.lock() {
            if let Some(n) = open.get_mut(&self.owner) {
                *n = n.saturating_sub(1);
                if *n == 0 {
                    open.remove(&self.owner);
                }
            }
        }
    }
}

impl StreamCounts {
    /// A permit for one more stream of `owner`, or `429` past `total` or `per_owner`.
    pub(crate) fn admit(
        self: &Arc<Self>,
        owner: Owner,
        total: usize,
        per_owner: usize,
    ) -> Result<StreamPermit> {
        let mut open = self
            .open
            .lock()
            .map_err(|_| ApiError::Internal("the live-stream table's lock is poisoned".into()))?;
        if open.values().sum::<usize>() >= total {
            return Err(ApiError::TooManyStreams(total));
        }
        let mine = open.entry(owner).or_insert(0);
        if *mine >= per_owner {
            return Err(ApiError::TooManyStreams(per_owner));
        }
        *mine += 1;
        Ok(StreamPermit {
            counts: self.clone(),
            owner,
        })
    }
}

/// One viewer's stream: its receiver, what it has sent, when it ends.
struct Viewer {
    rx: Receiver<LiveEvent>,
    owner: Owner,
    /// Per fleet, the scene version sent last.
    scenes: HashMap<String, u64>,
    pending: VecDeque<Event>,
    until: Instant,
    _permit: StreamPermit,
}

impl Viewer {
    /// Queues what `event` shows this viewer: nothing for another owner's fleet.
    fn queue(&mut self, event: LiveEvent) {
        if event.owner() != self.owner {
            return;
        }
        match event {
            LiveEvent::Step { scene, frame, .. } => {
                if self.scenes.get(&scene.fleet) != Some(&scene.version) {
                    self.scenes.insert(scene.fleet.clone(), scene.version);
                    self.push("scene", &*scene);
                }
                self.push("frame", &*frame);
            }
            LiveEvent::Gone { fleet, .. } => {
                self.scenes.remove(&fleet);
                self.push("gone", &serde_json::json!({ "fleet": fleet }));
            }
        }
    }

    fn push(&mut self, kind: &str, data: &impl serde::Serialize) {
        if let Ok(e) = Event::default().event(kind).json_data(data) {
            self.pending.push_back(e);
        }
    }

    /// The next event to send, or `None` when the stream ends (its time is up, or the
    /// server's hub closed).
    async fn next(mut self) -> Option<(std::result::Result<Event, Infallible>, Self)> {
        loop {
            if let Some(e) = self.pending.pop_front() {
                return Some((Ok(e), self));
            }
            let left = self.until.saturating_duration_since(Instant::now());
            match tokio::time::timeout(left, self.rx.recv()).await {
                Err(_) | Ok(Err(RecvError::Closed)) => return None,
                // a slow viewer skips ahead: every frame is a whole picture
                Ok(Err(RecvError::Lagged(_))) => continue,
                Ok(Ok(event)) => self.queue(event),
            }
        }
    }
}

/// `GET /v1/live`: the caller's fleets as server-sent events (`scene`, `frame`, `gone`).
pub(crate) async fn live_events(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
) -> Result<Response> {
    let settings = state.settings();
    let permit = state.live_streams().admit(
        caller.0,
        settings.max_live_streams,
        settings.max_live_streams_per_key,
    )?;
    let viewer = Viewer {
        rx: state.live().subscribe(),
        owner: caller.0,
        scenes: HashMap::new(),
        // a comment first: the viewer knows at once that it is connected
        pending: VecDeque::from([Event::default().comment("smpc live")]),
        until: Instant::now() + Duration::from_secs_f64(settings.live_stream_max_s),
        _permit: permit,
    };
    let events = futures_util::stream::unfold(viewer, Viewer::next);
    Ok(Sse::new(events)
        .keep_alive(KeepAlive::new().interval(Duration::from_secs(10)))
        .into_response())
}
