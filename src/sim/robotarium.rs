//! The Robotarium's Python simulator as the plant of the closed loop
//! (`smpc compare --plant robotarium`): a child process speaking JSON lines
//! (`scripts/robotarium_plant.py`, built into the binary), driven sample by sample.

use crate::error::{Error, Result};
use crate::sim::plant::Dynamics;
use serde::Deserialize;
use smpc_formulations::{Pose, RobotParams, WheelSpeeds};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

/// The bridge script, run with `python -c` once the homing is put in its place.
const BRIDGE: &str = include_str!("../../scripts/robotarium_plant.py");
/// The Robotarium client, which holds the homing both run (it is submitted alone).
const CLIENT: &str = include_str!("../../examples/robotarium_client.py");
/// Where the bridge takes the homing, and the client's marks round it.
const HOMING_SLOT: &str = "# <homing>\n";
const HOMING_START: &str = "# >>> homing\n";
const HOMING_END: &str = "# <<< homing\n";

/// The bridge with the client's homing block in its place.
fn bridge_source() -> Result<String> {
    let block = CLIENT
        .split_once(HOMING_START)
        .and_then(|(_, rest)| rest.split_once(HOMING_END))
        .map(|(block, _)| block)
        .ok_or_else(|| Error::invalid("plant", "the client's homing block is not marked"))?;
    if !BRIDGE.contains(HOMING_SLOT) {
        return Err(Error::invalid(
            "plant",
            "the bridge has no place for the homing",
        ));
    }
    Ok(BRIDGE.replacen(HOMING_SLOT, block, 1))
}
/// How long the simulator may take to drive the robots from its chargers to the starts.
pub const INIT_TIMEOUT: Duration = Duration::from_secs(120);
/// How long one step may take.
pub const STEP_TIMEOUT: Duration = Duration::from_secs(10);

/// A reply of the bridge.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Reply {
    Poses { poses: Vec<[f64; 3]> },
    Report { errors: BTreeMap<String, u64> },
}

/// The Robotarium simulator in a child process.
#[derive(Debug)]
pub struct RobotariumPlant {
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<std::io::Result<String>>,
    poses: Vec<Pose>,
    robot: RobotParams,
}

impl RobotariumPlant {
    /// Starts the simulator with `python` (one that imports `rps`) and the robots at
    /// `starts`; waits for it to drive them there. `robot` turns wheel speeds into v, omega;
    /// `seed` seeds the simulator's random draws (its way to the starts, its noise), so that
    /// a run can be repeated.
    pub fn start(python: &Path, starts: &[Pose], robot: RobotParams, seed: u64) -> Result<Self> {
        let mut child = Command::new(python)
            .args(["-c", &bridge_source()?])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Error::io(format!("starting {}", python.display()), e))?;
        let stdout = child
            .stdout
            .take()
            .ok_or_else(|| Error::invalid("plant", "the simulator has no stdout"))?;
        let (tx, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let stdin = child.stdin.take();
        let mut plant = Self {
            child,
            stdin,
            lines,
            poses: starts.to_vec(),
            robot,
        };
        let initial: Vec<Vec<f64>> = vec![
            starts.iter().map(|p| p.x_m).collect(),
            starts.iter().map(|p| p.y_m).collect(),
            starts.iter().map(|p| p.theta_rad).collect(),
        ];
        plant.send(&serde_json::json!({ "initial": initial, "seed": seed }))?;
        plant.read_poses(INIT_TIMEOUT).map_err(|e| match e {
            Error::Invalid { problem, .. } => Error::invalid(
                "plant",
                format!(
                    "{problem}: the simulator's own initialisation (its barrier keeps the points 0.05 m ahead of the robots 0.25 m apart) did not bring the robots to the starts, whose closest two are {:.3} m apart; the Robotarium rejects an experiment whose starts it cannot reach",
                    closest_pair_m(starts)
                ),
            ),
            other => other,
        })?;
        Ok(plant)
    }

    fn send(&mut self, msg: &serde_json::Value) -> Result<()> {
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| Error::invalid("plant", "the simulator's input is closed"))?;
        writeln!(stdin, "{msg}")
            .and_then(|_| stdin.flush())
            .map_err(|e| Error::io("writing to the simulator", e))
    }

    fn read(&mut self, timeout: Duration) -> Result<Reply> {
        let line = match self.lines.recv_timeout(timeout) {
            Ok(line) => line.map_err(|e| Error::io("reading the simulator", e))?,
            Err(RecvTimeoutError::Timeout) => {
                return Err(Error::invalid(
                    "plant",
                    format!(
                        "the Robotarium simulator did not answer within {} s",
                        timeout.as_secs()
                    ),
                ))
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(Error::invalid(
                    "plant",
                    "the Robotarium simulator ended (does the python import rps?)",
                ))
            }
        };
        serde_json::from_str(&line).map_err(|e| Error::json("the simulator's reply", e))
    }

    fn read_poses(&mut self, timeout: Duration) -> Result<()> {
        match self.read(timeout)? {
            Reply::Poses { poses } if poses.len() == self.poses.len() => {
                self.poses = poses.iter().map(|p| Pose::new(p[0], p[1], p[2])).collect();
                Ok(())
            }
            other => Err(Error::invalid(
                "plant",
                format!("unexpected reply {other:?}"),
            )),
        }
    }
}

/// The distance between the two closest starts (m; +inf for one robot).
fn closest_pair_m(starts: &[Pose]) -> f64 {
    let mut d = f64::INFINITY;
    for (i, a) in starts.iter().enumerate() {
        for b in &starts[i + 1..] {
            d = d.min(a.point().distance(&b.point()));
        }
    }
    d
}

impl Dynamics for RobotariumPlant {
    fn measure(&mut self) -> Result<Vec<Pose>> {
        Ok(self.poses.clone())
    }

    fn truth(&self) -> &[Pose] {
        &self.poses
    }

    fn advance(
        &mut self,
        commands: Vec<WheelSpeeds>,
        _sample_time_s: f64,
    ) -> Result<Vec<Vec<Pose>>> {
        let u: Vec<_> = commands
            .iter()
            .map(|w| w.to_unicycle(self.robot.inter_wheel_m))
            .collect();
        let v: Vec<f64> = u.iter().map(|u| u.v_mps).collect();
        let omega: Vec<f64> = u.iter().map(|u| u.omega_radps).collect();
        self.send(&serde_json::json!({ "v": v, "omega": omega }))?;
        self.read_poses(STEP_TIMEOUT)?;
        Ok(vec![self.poses.clone()])
    }

    fn finish(&mut self) -> Result<BTreeMap<String, u64>> {
        self.send(&serde_json::json!({ "end": true }))?;
        match self.read(STEP_TIMEOUT)? {
            Reply::Report { errors } => Ok(errors),
            other => Err(Error::invalid(
                "plant",
                format!("unexpected reply {other:?}"),
            )),
        }
    }
}

impl Drop for RobotariumPlant {
    fn drop(&mut self) {
        drop(self.stdin.take());
        if !matches!(self.child.try_wait(), Ok(Some(_))) {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bridge_runs_the_clients_homing() {
        let source = bridge_source().expect("both files marked");
        assert!(!source.contains(HOMING_SLOT));
        for name in ["def homing_command(", "def home(", "HOME_STEPS = "] {
            assert_eq!(source.matches(name).count(), 1, "{name}");
        }
    }
}
