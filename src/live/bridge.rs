//! `smpc serve --foxglove ADDR`: every fleet the service steps, of every API key, on the
//! operator's Foxglove server, a topic prefix per fleet (`/fleets/<id>`).

use super::sink::{now_ns, FoxgloveSink};
use crate::error::Result;
use smpc_api::live::LiveEvent;
use smpc_api::AppState;
use tokio::sync::broadcast::error::RecvError;

/// The topic prefix of fleet `id`.
pub fn fleet_prefix(id: &str) -> String {
    format!("/fleets/{id}")
}

/// Starts the bridge: a Foxglove server on `addr` fed, on a thread of its own, with every
/// step `state` publishes. Returns the port it listens on.
pub fn start(state: &AppState, addr: &str) -> Result<u16> {
    let mut sink = FoxgloveSink::new(Some(addr), None)?;
    let port = sink.port().unwrap_or_default();
    let mut rx = state.live().subscribe();
    std::thread::Builder::new()
        .name("foxglove-bridge".into())
        .spawn(move || loop {
            match rx.blocking_recv() {
                Ok(LiveEvent::Step { scene, frame, .. }) => {
                    sink.publish(&fleet_prefix(&frame.fleet), &scene, &frame, now_ns());
                }
                Ok(LiveEvent::Gone { .. }) | Err(RecvError::Lagged(_)) => {}
                Err(RecvError::Closed) => return,
            }
        })
        .map_err(|e| crate::error::Error::io("starting the Foxglove bridge", e))?;
    Ok(port)
}
