//! Writing a run's files: metrics.json, trajectory.csv, scenario.json and the figures.

pub mod plot;

use crate::error::{Error, Result};
use crate::sim::SimOutput;
use std::io::Write;
use std::path::Path;

/// The trajectory.csv header.
pub const TRAJECTORY_HEADER: &str = "t_s,robot,x_m,y_m,theta_rad,mode,ref_index,ref_x_m,ref_y_m";

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(format!("writing {}", path.display()), e))
}

/// Writes a serialisable value as pretty JSON.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::Json {
        context: format!("serialising {}", path.display()),
        source: e,
    })?;
    write_file(path, &text)
}

/// Writes every file of one run into `dir` (created if missing).
pub fn write_run(dir: &Path, run: &SimOutput) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(format!("creating {}", dir.display()), e))?;
    write_json(&dir.join("metrics.json"), &run.metrics)?;
    write_file(&dir.join("scenario.json"), &run.scenario.to_json()?)?;
    let csv_path = dir.join("trajectory.csv");
    let file = std::fs::File::create(&csv_path)
        .map_err(|e| Error::io(format!("creating {}", csv_path.display()), e))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e| Error::io(format!("writing {}", csv_path.display()), e);
    writeln!(w, "{TRAJECTORY_HEADER}").map_err(io)?;
    for r in &run.rows {
        writeln!(
            w,
            "{:.3},{},{:.6},{:.6},{:.6},{},{},{:.6},{:.6}",
            r.t_s,
            r.robot,
            r.pose.x_m,
            r.pose.y_m,
            r.pose.theta_rad,
            r.mode,
            r.ref_index,
            r.reference.x_m,
            r.reference.y_m
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)?;
    plot::write_trajectories(dir, "trajectories", &[run])?;
    plot::write_costs(dir, "cost", &[run])?;
    Ok(())
}
