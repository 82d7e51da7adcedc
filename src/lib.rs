//! # smpc
//!
//! The smpc application: the paper's scenarios and paths, the closed-loop simulator and
//! plant, metrics, figures and the command line. The optimiser itself is the
//! `smpc-formulations` crate.
#![deny(missing_docs)]

pub mod ablation;
pub mod bench;
pub mod bench_abuse;
pub mod bench_http;
pub mod bench_replicas;
pub mod bench_tenants;
pub mod cli;
pub mod client;
pub mod compare;
pub mod console;
pub mod controllers;
pub mod error;
pub mod metrics;
pub mod output;
pub mod paths;
pub mod peers;
pub mod plant;
pub mod plot;
pub mod remote;
pub mod replicas;
pub mod robotarium;
pub mod scenario;
pub mod sim;
pub mod solvers;
pub mod tracks;

pub use error::{Error, Result};
