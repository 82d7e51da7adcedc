//! The peers a reader compares our method with, beside the paper's baselines: what a
//! Robotarium user picks (`cbf`, a barrier-certificate safety filter) and what a fleet
//! engineer picks (`orca`, velocity obstacles). Both command wheel speeds directly, not
//! modes, and run in comparisons only, not in the service (docs/peers.md).

pub mod cbf;
pub mod orca;
pub mod unicycle;

pub use cbf::{CbfController, CbfSettings};
pub use orca::{OrcaController, OrcaSettings};

use crate::error::Result;
use smpc_formulations::Controller;

/// A peer and its settings.
#[derive(Debug, Clone, PartialEq)]
pub enum PeerSpec {
    /// The Robotarium's go-to-point controller with its barrier certificate.
    Cbf(CbfSettings),
    /// ORCA from `dodgy_2d`.
    Orca(OrcaSettings),
}

impl PeerSpec {
    /// The peer's name (`cbf`, `orca`).
    pub fn name(&self) -> &'static str {
        match self {
            PeerSpec::Cbf(_) => "cbf",
            PeerSpec::Orca(_) => "orca",
        }
    }

    /// Builds the controller.
    pub fn build(&self) -> Result<Box<dyn Controller>> {
        Ok(match self {
            PeerSpec::Cbf(s) => Box::new(CbfController::new(s.clone())?),
            PeerSpec::Orca(s) => Box::new(OrcaController::new(s.clone())?),
        })
    }
}
