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
//! Embedding it: a scene, one sample's problem, a controller whose settings are checked once,
//! and a plan with its report.
//!
//! ```
//! use smpc_formulations::{
//!     Circle, Controller, FacetStrategy, MilpController, MilpSettings, Point, Pose, Problem,
//!     RobotParams, Scene, Settings, SolveStatus,
//! };
//! let scene = Scene::robotarium(RobotParams::default(), vec![Circle::new(0.0, 0.0, 0.1)]);
//! let settings = MilpSettings::default().checked()?; // refused here, naming a bad field
//! let mut mpc = MilpController::from_checked(settings, FacetStrategy::Disjunctive);
//! let (poses, refs) = ([Pose::new(-0.5, 0.0, 0.0)], [Point::new(0.5, 0.0)]);
//! let plan = mpc.plan(&Problem { scene: &scene, poses: &poses, references: &refs, agents: &[] })?;
//! assert_eq!(plan.report.status, SolveStatus::Optimal);
//! println!("mode {} of {}", plan.mode(0), scene.modes.len());
//! # Ok::<(), smpc_formulations::Error>(())
//! ```
#![deny(missing_docs)]
// every type a public signature reaches is named in the surface
#![warn(unnameable_types)]

pub(crate) mod agents;
pub(crate) mod check;
pub(crate) mod checked;
pub(crate) mod controller;
pub(crate) mod deadline;
pub(crate) mod dvz;
pub(crate) mod error;
pub(crate) mod geometry;
pub(crate) mod greedy;
pub(crate) mod lp;
pub mod milp;
pub(crate) mod model;
pub(crate) mod modes;
pub(crate) mod polygon;
pub(crate) mod problem;
pub(crate) mod reference;
pub(crate) mod report;
pub(crate) mod routes;
pub(crate) mod sequences;
pub(crate) mod solve;
pub(crate) mod spatial;
pub(crate) mod spec;
pub(crate) mod tracks;
pub(crate) mod way_around;

// The surface: what the service, the application and an embedder use, re-exported here; the
// modules above are the house's rooms (docs/architecture.md lists this surface).

// settings checked once
pub use checked::{Checked, Settings};
// the model: points, poses, the robot, its modes, one step of (7)
pub use model::{
    euler_step, exact_step, Footprint, Point, Pose, RobotParams, RobotPreset, Unicycle,
    WheelAngularSpeeds, WheelSpeeds,
};
pub use modes::{Mode, ModeLibrary, ModePreset, STOP};
// the scene and one sample's problem, with the clearances on the true circles
pub use geometry::{
    circumradius, facet_normals, moving_points_min_distance, segment_point_distance, Arena, Circle,
};
pub use problem::{
    check_sequences, fleet_clearance, polygons_clearance, robot_clearance, rollout_clearance,
    Clearance, Problem, Scene, AGENT_GROWTH_MPS, MAX_POLYGONS,
};
// the world that moves and the walls: moving agents, convex polygons
pub use agents::{
    keeps_agents, validate_agents, MovingAgent, MAX_AGENTS, MAX_AGENT_RADIUS_M, MAX_AGENT_SPEED_MPS,
};
pub use polygon::{Facet, Polygon, MAX_POLYGON_VERTICES};
// reference tracking: the path (8), the index (9), the epsilon update; several paths
pub use reference::{Advance, ReferencePath, ReferenceSettings, ReferenceTracker};
pub use tracks::{FleetPaths, TrackSpec, Tracks};
// the controllers, by name or by type, their settings, and what a call returns
pub use controller::Controller;
pub use deadline::Deadline;
pub use dvz::{DvzController, DvzSettings};
pub use greedy::{GreedyController, GreedySettings};
pub use milp::{
    EnumeratedSettings, FacetStrategy, Formulation, LinearisedSettings, MilpController,
    MilpSettings, PairRows, PolSettings, Prepared,
};
pub use report::{ModelSize, Plan, SolveReport, SolveStatus};
pub use spec::ControllerSpec;
// the exact check every accepted plan passes
pub use check::{
    passes_exact_check, rollout_fleet, rollouts_keep_agents, standing_clearance, CHECK_TOLERANCE_M,
};
// linear models, MPS files and the solver backends
pub use lp::mps::{from_mps, to_mps};
pub use lp::{Column, LinearModel, Row, RowKind};
pub use solve::record::{ModelSink, RecordedSolve};
pub use solve::{solve, solve_highs, LpOutcome, LpStatus, SolverKind, SolverOptions, FEASIBLE};
// errors, and the checks of a field that name it
pub use error::{check_non_negative, check_positive, check_range, Error, Result};

/// The names most users need.
pub mod prelude {
    pub use crate::agents::MovingAgent;
    pub use crate::checked::{Checked, Settings};
    pub use crate::controller::Controller;
    pub use crate::deadline::Deadline;
    pub use crate::dvz::{DvzController, DvzSettings};
    pub use crate::error::{Error, Result};
    pub use crate::geometry::{Arena, Circle};
    pub use crate::greedy::{GreedyController, GreedySettings};
    pub use crate::milp::{
        EnumeratedSettings, FacetStrategy, Formulation, LinearisedSettings, MilpController,
        MilpSettings, PairRows, PolSettings, Prepared,
    };
    pub use crate::model::{Footprint, Point, Pose, RobotParams, Unicycle, WheelSpeeds};
    pub use crate::modes::{Mode, ModeLibrary, ModePreset};
    pub use crate::polygon::Polygon;
    pub use crate::problem::{Problem, Scene};
    pub use crate::reference::{ReferencePath, ReferenceSettings, ReferenceTracker};
    pub use crate::report::{Plan, SolveReport, SolveStatus};
    pub use crate::solve::SolverKind;
    pub use crate::spec::ControllerSpec;
}
