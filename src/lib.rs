//! # smpc
//!
//! The smpc application, a folder a job: `scenario/` (the paper's paths, seeded scenarios,
//! every robot's track), `sim/` (the closed loop, the plant, the Robotarium's simulator as a
//! plant, walkers crossing the arena, the run's metrics), `crowd/` (robots among walkers,
//! `smpc crowd`), `controllers` (what a run or a table can run, by name),
//! `peers/` (ORCA, CBF), `service/` (the HTTP client, the remote controller, replicas behind
//! HAProxy), `compare/` (the paper's tables, the ablation), `bench/`, `solvers/` (replay of
//! recorded models), `output/` (a run's files and figures), `workers` (jobs on the cores),
//! `console` (what every command prints: messages, progress bars, argument checks) and `cli/`
//! (one file a command).
//! The optimiser itself is the `smpc-formulations` crate.
#![deny(missing_docs)]

pub mod bench;
pub mod cli;
pub mod compare;
pub mod console;
pub mod controllers;
pub mod crowd;
pub mod error;
#[cfg(feature = "live")]
pub mod live;
pub mod output;
pub mod peers;
pub mod scenario;
pub mod service;
pub mod sim;
pub mod solvers;
pub mod watchers;
pub mod workers;

pub use error::{Error, Result};
