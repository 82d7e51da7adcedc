//! # smpc-formulations
//!
//! The embeddable core of smpc, a switching model predictive controller (SMPC) for
//! collision-free path tracking by a team of differential-drive robots: the robot model and
//! its motion modes, polygon geometry, reference tracking, the typed problem, the two MILP
//! formulations (and the paper's fixed-facet variant) solved by HiGHS, the baselines, and the
//! solve reports. The layout is described in `docs/architecture.md`.
//!
//! No HTTP, no files, no plotting: those live in `smpc-api` and the `smpc` application.
//!
//! ```no_run
//! use smpc_formulations::prelude::*;
//! let scene = Scene::robotarium(RobotParams::default(), vec![Circle::new(0.0, 0.0, 0.1)]);
//! let poses = [Pose::new(-0.5, 0.0, 0.0)];
//! let refs = [Point::new(0.5, 0.0)];
//! let mut mpc = MilpController::new(MilpSettings::default()).unwrap();
//! let plan = mpc.plan(&Problem { scene: &scene, poses: &poses, references: &refs }).unwrap();
//! println!("mode {} ({:?})", plan.mode(0), plan.report.status);
//! ```
#![deny(missing_docs)]

pub mod check;
pub mod controller;
pub mod deadline;
pub mod dvz;
pub mod error;
pub mod geometry;
pub mod greedy;
pub mod lp;
pub mod milp;
pub mod model;
pub mod modes;
pub mod problem;
pub mod reference;
pub mod report;
pub(crate) mod sequences;
pub mod solve;
pub mod spatial;
pub mod spec;
pub mod tracks;
pub(crate) mod way_around;

pub use error::{Error, Result};

/// The names most users need.
pub mod prelude {
    pub use crate::controller::Controller;
    pub use crate::deadline::Deadline;
    pub use crate::dvz::{DvzController, DvzSettings};
    pub use crate::error::{Error, Result};
    pub use crate::geometry::{Arena, Circle};
    pub use crate::greedy::{GreedyController, GreedySettings};
    pub use crate::milp::{
        EnumeratedSettings, FacetStrategy, Formulation, LinearisedSettings, MilpController,
        MilpSettings, PairRows, Prepared,
    };
    pub use crate::model::{Point, Pose, RobotParams, Unicycle, WheelSpeeds};
    pub use crate::modes::{Mode, ModeLibrary, ModePreset};
    pub use crate::problem::{Problem, Scene};
    pub use crate::reference::{ReferencePath, ReferenceSettings, ReferenceTracker};
    pub use crate::report::{Plan, SolveReport, SolveStatus};
    pub use crate::solve::SolverKind;
    pub use crate::spec::ControllerSpec;
}
