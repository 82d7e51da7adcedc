//! `smpc bench`: per-sample build + solve time of the MILP in closed loop.

use crate::error::Result;
use clap::Args;

/// `smpc bench` options.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 30.0)]
    pub duration_s: f64,
}

/// Runs the benchmark.
pub fn run(_args: &BenchArgs) -> Result<()> {
    Ok(())
}
