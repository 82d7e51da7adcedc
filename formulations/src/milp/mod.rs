//! The MILP switching MPC: its settings, what it prepares once per settings and scene, the
//! two formulations (enumerated sequences, linearised dynamics), the closed-loop controller
//! and its fallbacks (`docs/formulation.md`, sections 4-7).

mod controller;
mod engine;
pub mod enumerated;
mod fallback;
mod groups;
mod jams;
pub mod linearised;
mod paper;
mod parallel;
mod prepared;
mod settings;
mod solve_call;
mod solve_linearised;

pub use controller::MilpController;
pub use paper::PolSettings;
pub use prepared::Prepared;
pub use settings::{
    EnumeratedSettings, FacetStrategy, Formulation, LinearisedSettings, MilpSettings, PairRows,
    MAX_HORIZON, MAX_SEQUENCES,
};
