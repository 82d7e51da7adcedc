//! The connection loop: at most `max_connections` open connections, and at most
//! `max_connections_per_client` from one address, HTTP/1.1 with a
//! header-read timeout (which also closes idle keep-alive connections), every request stamped
//! with its arrival, and a graceful shutdown that is bounded in time.

use crate::app;
use crate::deadline::Arrival;
use crate::AppState;
use axum::extract::Request;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};
use tokio::net::TcpListener;
use tokio::sync::{watch, Semaphore};
use tower::Service;

/// How long in-flight requests get to finish after SIGINT or SIGTERM, past the deadline (s).
pub const SHUTDOWN_GRACE_S: f64 = 0.5;

/// Serves the app on `listener` until SIGINT or SIGTERM; then stops accepting, lets the
/// requests in flight finish for at most the request deadline plus `SHUTDOWN_GRACE_S`, and
/// returns. Idle sessions are dropped every few seconds meanwhile.
pub async fn serve(listener: TcpListener, state: AppState) -> std::io::Result<()> {
    serve_until(listener, state, shutdown_signal()).await
}

/// [`serve`] until `stop` completes.
pub async fn serve_until(
    listener: TcpListener,
    state: AppState,
    stop: impl std::future::Future<Output = ()>,
) -> std::io::Result<()> {
    let sweeper = tokio::spawn(sweep(state.clone()));
    let router = app(state.clone());
    let slots = Arc::new(Semaphore::new(state.settings().max_connections));
    let clients = ClientConnections::new(state.settings().max_connections_per_client);
    let (closing_tx, closing_rx) = watch::channel(false);
    tokio::pin!(stop);
    loop {
        let (stream, peer) = tokio::select! {
            _ = &mut stop => break,
            accepted = listener.accept() => match accepted {
                Ok(pair) => pair,
                // out of file descriptors and the like: wait a moment rather than spin
                Err(_) => {
                    tokio::time::sleep(Duration::from_millis(5)).await;
                    continue;
                }
            },
        };
        // over a limit (the client's or the server's): close at once, before reading a byte
        let (Some(client), Ok(permit)) =
            (clients.admit(peer.ip()), slots.clone().try_acquire_owned())
        else {
            state.metrics().connection_refused();
            drop(stream);
            continue;
        };
        let _ = stream.set_nodelay(true);
        let router = router.clone();
        let header_timeout = Duration::from_secs_f64(state.settings().header_read_timeout_s);
        let mut closing = closing_rx.clone();
        tokio::spawn(async move {
            let service = hyper::service::service_fn(move |mut req: Request<Incoming>| {
                req.extensions_mut().insert(Arrival(Instant::now()));
                router.clone().call(req)
            });
            let conn = hyper::server::conn::http1::Builder::new()
                .timer(TokioTimer::new())
                .header_read_timeout(header_timeout)
                .serve_connection(TokioIo::new(stream), service);
            tokio::pin!(conn);
            tokio::select! {
                _ = conn.as_mut() => {}
                _ = closing.changed() => {
                    conn.as_mut().graceful_shutdown();
                    let _ = conn.as_mut().await;
                }
            }
            drop(permit);
            drop(client);
        });
    }
    drop(listener);
    let _ = closing_tx.send(true);
    let grace = Duration::from_secs_f64(state.settings().request_deadline_s + SHUTDOWN_GRACE_S);
    let all = state.settings().max_connections as u32;
    let _ = tokio::time::timeout(grace, slots.acquire_many(all)).await;
    sweeper.abort();
    Ok(())
}

/// The open connections of every client address, each at most `limit`.
#[derive(Clone)]
struct ClientConnections {
    open: Arc<Mutex<HashMap<IpAddr, usize>>>,
    limit: usize,
}

/// One admitted connection of a client: counted until it is dropped.
struct ClientConnection {
    clients: ClientConnections,
    ip: IpAddr,
}

impl ClientConnections {
    fn new(limit: usize) -> Self {
        Self {
            open: Arc::new(Mutex::new(HashMap::new())),
            limit,
        }
    }

    /// A connection of `ip`, unless it already holds `limit`.
    fn admit(&self, ip: IpAddr) -> Option<ClientConnection> {
        let mut open = self.open.lock().unwrap_or_else(PoisonError::into_inner);
        let count = open.entry(ip).or_insert(0);
        if *count >= self.limit {
            return None;
        }
        *count += 1;
        Some(ClientConnection {
            clients: self.clone(),
            ip,
        })
    }
}

impl Drop for ClientConnection {
    fn drop(&mut self) {
        let mut open = self
            .clients
            .open
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        if let Some(count) = open.get_mut(&self.ip) {
            *count -= 1;
            if *count == 0 {
                open.remove(&self.ip);
            }
        }
    }
}

async fn sweep(state: AppState) {
    let mut tick = tokio::time::interval(Duration::from_secs(2));
    loop {
        tick.tick().await;
        state.expire_idle();
    }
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
