//! Which scenario a command runs: generated from a path and a seed, or loaded from a file.

use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use clap::Args;
use smpc_formulations::RobotPreset;
use smpc_formulations::{ModeLibrary, ModePreset};
use std::path::PathBuf;

/// Which scenario: generated from a path and seed, or loaded from a file.
#[derive(Debug, Args, Clone)]
pub struct ScenarioSource {
    /// Reference path.
    #[arg(long, value_enum, default_value = "ellipse")]
    pub path: PathKind,
    /// Scenario seed (obstacles and starts).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Load this scenario JSON instead of generating one (path and seed are then ignored).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// A large fleet of this many robots: tiles of the paper's scene, five robots and a path
    /// of their own each (as `smpc bench` grows its fleets); default the paper's one scene.
    #[arg(long)]
    pub robots: Option<usize>,
    /// Replace the scenario's mode library with a preset.
    #[arg(long)]
    pub modes: Option<ModePreset>,
    /// Replace the scenario's robot (`robotarium-2.1`: the Robotarium's simulator 2.1.0,
    /// wheel base 0.11 m) and rebuild its modes for it.
    #[arg(long)]
    pub robot: Option<RobotPreset>,
    /// Replace the scenario's reference epsilon (m).
    #[arg(long)]
    pub epsilon_m: Option<f64>,
    /// A generated scenario's reference points this far apart along the path (m; default
    /// 0.2).
    #[arg(long)]
    pub reference_spacing_m: Option<f64>,
}

impl ScenarioSource {
    /// Generates or loads the scenario.
    pub fn load(&self) -> Result<Scenario> {
        let mut generator = GeneratorSettings::default();
        if let Some(spacing) = self.reference_spacing_m {
            if self.scenario.is_some() {
                return Err(Error::invalid(
                    "reference_spacing_m",
                    "applies to a generated scenario, not to a loaded --scenario",
                ));
            }
            generator.reference_spacing_m = spacing;
        }
        let mut s = match (&self.scenario, self.robots) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    "robots",
                    "generates a tiled fleet; it does not apply to a loaded --scenario",
                ))
            }
            (Some(file), None) => Scenario::load(file)?,
            (None, Some(n)) => Scenario::tiled(self.path, self.seed, n, &generator)?,
            (None, None) => Scenario::generate(self.path, self.seed, &generator)?,
        };
        if let Some(robot) = self.robot {
            s = s.with_robot(robot, self.modes);
        }
        if let Some(preset) = self.modes {
            s.modes = ModeLibrary::preset(preset, &s.robot);
        }
        if let Some(eps) = self.epsilon_m {
            s.reference.epsilon_m = eps;
        }
        s.validate()?;
        Ok(s)
    }
}
