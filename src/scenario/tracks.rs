//! The reference paths of a scenario and every robot's tracker on its own path: one path
//! for the paper's scene, one per tile for a tiled fleet, one per robot for goals.

use crate::error::Result;
use crate::scenario::Scenario;
pub use smpc_formulations::Tracks;

/// The paths of `scenario` preprocessed for robots of `robot_radius_m` (path 0 its
/// `path_points`, path t + 1 its `tracks[t]`), and a tracker per robot at its initial index
/// (9).
pub fn tracks_of(scenario: &Scenario, robot_radius_m: f64) -> Result<Tracks> {
    let starts: Vec<_> = scenario.starts.iter().map(|p| p.point()).collect();
    Ok(scenario.fleet_paths(robot_radius_m)?.tracks(&starts))
}
