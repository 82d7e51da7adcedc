//! What the commands share: printing, progress bars, argument checks, and the argument
//! types more than one command takes.

use crate::error::{Error, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// `--solve-on` values (named as the service's settings name them).
#[derive(Debug, Clone, Copy, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveOnArg {
    /// The thread that read the request.
    RequestThread,
    /// tokio's blocking pool.
    BlockingPool,
}

impl From<SolveOnArg> for smpc_api::SolveOn {
    fn from(a: SolveOnArg) -> Self {
        match a {
            SolveOnArg::RequestThread => Self::RequestThread,
            SolveOnArg::BlockingPool => Self::BlockingPool,
        }
    }
}

/// True when stdout and stderr are a terminal (progress bars show only then).
pub fn is_interactive() -> bool {
    std::io::stdout().is_terminal() && std::io::stderr().is_terminal()
}

/// A progress bar on a terminal, hidden otherwise.
pub fn progress_bar(label: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if !is_interactive() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    let style = ProgressStyle::with_template("{prefix:>22} [{bar:40}] {pos}/{len} samples ({eta})")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.set_prefix(label.to_string());
    pb
}

/// Prints a line on stdout; a closed pipe (`smpc ... | head`) ends the output quietly.
pub fn say(line: &str) -> Result<()> {
    use std::io::Write;
    match writeln!(std::io::stdout().lock(), "{line}") {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Error::io("writing to stdout", e))
        }
        _ => Ok(()),
    }
}

/// Checks a duration argument.
pub fn check_duration(duration_s: f64) -> Result<()> {
    if duration_s.is_finite() && duration_s > 0.0 && duration_s <= 3600.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "duration_s",
            format!("must be in (0, 3600] s, got {duration_s}"),
        ))
    }
}
