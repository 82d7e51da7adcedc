//! What watches a run as it goes, as the command line asks for it: Foxglove live, an MCAP
//! recording, real-time pacing.

use crate::error::Result;
use crate::sim::watch::{Unwatched, Watch};
use clap::Args;
use std::path::PathBuf;

/// Foxglove's default address, as `--foxglove` alone takes it (`smpc simulate` and `smpc
/// serve`).
pub const DEFAULT_FOXGLOVE_ADDR: &str = "127.0.0.1:8765";

/// How a run is watched as it goes.
#[derive(Debug, Default, Clone, Args)]
pub struct LiveArgs {
    /// Stream the run to the Foxglove app over its WebSocket protocol on this address
    /// (alone: 127.0.0.1:8765), paced in real time.
    #[arg(long, num_args = 0..=1, default_missing_value = DEFAULT_FOXGLOVE_ADDR, value_name = "ADDR")]
    pub foxglove: Option<String>,
    /// Record the same messages into this MCAP file (Foxglove opens it).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Pace the run in real time (T per sample), also without Foxglove.
    #[arg(long)]
    pub realtime: bool,
}

impl LiveArgs {
    /// True when the run goes at the robots' pace: asked for, or streamed to Foxglove.
    pub fn realtime(&self) -> bool {
        self.realtime || self.foxglove.is_some()
    }

    /// The watcher these flags ask for (none: the run is not watched and builds no frame).
    pub fn watcher(&self) -> Result<Box<dyn Watch>> {
        if self.foxglove.is_some() || self.mcap.is_some() {
            self.foxglove_sink()
        } else {
            Ok(Box::new(Unwatched))
        }
    }

    #[cfg(feature = "live")]
    fn foxglove_sink(&self) -> Result<Box<dyn Watch>> {
        let mut sink =
            crate::live::FoxgloveSink::new(self.foxglove.as_deref(), self.mcap.as_deref())?;
        sink.open(crate::live::RUN_PREFIX);
        if let (Some(port), Some(addr)) = (sink.port(), &self.foxglove) {
            let url = crate::live::ws_url(addr, port);
            crate::console::say(&format!("Foxglove: open a connection to {url}"))?;
        }
        Ok(Box::new(sink))
    }

    #[cfg(not(feature = "live"))]
    fn foxglove_sink(&self) -> Result<Box<dyn Watch>> {
        Err(no_live_view(if self.foxglove.is_some() {
            "foxglove"
        } else {
            "mcap"
        }))
    }
}

/// A recording of a run into the MCAP file `path`, with no live stream.
pub fn mcap_recording(path: &std::path::Path) -> Result<Box<dyn Watch>> {
    LiveArgs {
        mcap: Some(path.to_path_buf()),
        ..LiveArgs::default()
    }
    .foxglove_sink()
}

/// The flag `field`'s error in a build without the feature `live`.
pub fn no_live_view(field: &str) -> crate::error::Error {
    crate::error::Error::invalid(
        field,
        "this build has no live view (build with the default feature `live`)",
    )
}
