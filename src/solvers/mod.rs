//! The solvers on identical instances: a run's models recorded as MPS files
//! ([`record`]) and solved again by every backend ([`replay`]), `smpc solvers`.

pub mod record;
pub mod replay;

use crate::console::say;
use crate::error::{Error, Result};
use crate::output::write_json;
use clap::Args;
use smpc_formulations::SolverKind;
use std::path::PathBuf;

/// `smpc solvers` options.
#[derive(Debug, Args)]
pub struct SolversArgs {
    /// The folder `smpc simulate --record-models` wrote.
    #[arg(long)]
    pub models: PathBuf,
    /// Backends to compare.
    #[arg(long, value_delimiter = ',', default_value = "highs")]
    pub solvers: Vec<SolverKind>,
    /// Time limit of every solve (s), the same for every backend.
    #[arg(long, default_value_t = 1.0)]
    pub time_limit_s: f64,
    /// Relative MIP gap of every solve (default: the gap each model was recorded with).
    #[arg(long)]
    pub mip_rel_gap: Option<f64>,
    /// Output folder (solvers.md, solvers.json).
    #[arg(long, default_value = "out/solvers")]
    pub out: PathBuf,
}

fn check(args: &SolversArgs) -> Result<()> {
    smpc_formulations::check_positive("time_limit_s", args.time_limit_s)?;
    if let Some(g) = args.mip_rel_gap {
        smpc_formulations::check_non_negative("mip_rel_gap", g)?;
    }
    if args.solvers.is_empty() {
        return Err(Error::invalid("solvers", "needs at least one backend"));
    }
    for s in &args.solvers {
        s.check_built("solvers")?;
    }
    Ok(())
}

/// Runs `smpc solvers`: prints the table, writes it and its JSON.
pub fn run(args: &SolversArgs) -> Result<()> {
    check(args)?;
    let pb = crate::console::progress_bar("models");
    let result = replay::replay(
        &args.models,
        &args.solvers,
        args.time_limit_s,
        args.mip_rel_gap,
        |done, all| {
            pb.set_length(all as u64);
            pb.set_position(done as u64);
        },
    )?;
    pb.finish_and_clear();
    let md = replay::markdown(&result);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::io(format!("creating {}", args.out.display()), e))?;
    std::fs::write(args.out.join("solvers.md"), &md)
        .map_err(|e| Error::io("writing solvers.md", e))?;
    write_json(&args.out.join("solvers.json"), &result)?;
    say(&md)?;
    say(&format!("wrote {}", args.out.join("solvers.md").display()))
}
