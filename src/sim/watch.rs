//! What watches a run as it goes: a frame every sample, with the scene in force (the live
//! view, a recording).

use crate::error::Result;
use smpc_api::live::{LiveFrame, LiveScene};

/// A watcher of a run.
pub trait Watch {
    /// True when frames are wanted: none is built for a run nobody watches.
    fn wants_frames(&self) -> bool {
        true
    }

    /// Every sample: the scene in force and the sample's frame.
    fn frame(&mut self, scene: &LiveScene, frame: LiveFrame) -> Result<()>;

    /// The run has ended: what is written is completed (a recording's file closed).
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}

/// Nobody watches.
#[derive(Debug, Default, Clone, Copy)]
pub struct Unwatched;

impl Watch for Unwatched {
    fn wants_frames(&self) -> bool {
        false
    }

    fn frame(&mut self, _: &LiveScene, _: LiveFrame) -> Result<()> {
        Ok(())
    }
}
