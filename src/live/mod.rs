//! The live view in Foxglove (feature `live`): a run or a server's fleets as Foxglove's
//! standard messages (`messages`), streamed over Foxglove's WebSocket protocol and recorded
//! as MCAP (`sink`, on a fleet's `channels`); `smpc serve --foxglove` bridges every fleet of
//! the service (`bridge`).

pub mod bridge;
mod channels;
pub mod messages;
pub mod sink;

pub use sink::{ws_url, FoxgloveSink, RUN_PREFIX};
