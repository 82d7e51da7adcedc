//! Motion modes: fixed wheel-speed pairs that make the fleet a switched system.

use crate::error::{check_finite, Error, Result};
use crate::model::{Pose, RobotParams, Unicycle, WheelSpeeds};
use serde::{Deserialize, Serialize};

/// One motion mode sigma: a fixed pair of wheel rim speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mode {
    /// Short name, e.g. `stop`, `spin_ccw`, `pivot_cw`.
    pub name: String,
    /// The wheel rim speeds (m/s).
    pub wheels: WheelSpeeds,
}

/// The built-in mode libraries (`docs/formulation.md`, section 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ModePreset {
    /// The paper's minimal library: stop, rotation on the spot, rototranslation about a
    /// fixed pivot. The spot rotation turns counter-clockwise and the pivot arc clockwise,
    /// so that the two modes together can steer both ways.
    Paper,
    /// Stop, spot rotation both ways, straight, arcs left and right.
    #[default]
    Extended,
    /// `extended` with its spot rotations at the wheels' full speed (twice as fast).
    Agile,
}

impl ModePreset {
    /// Every preset, in the order their names are listed.
    pub const ALL: [ModePreset; 3] = [Self::Paper, Self::Extended, Self::Agile];

    /// The preset's name, as it is parsed.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Extended => "extended",
            Self::Agile => "agile",
        }
    }
}

impl std::str::FromStr for ModePreset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|preset| preset.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<String> = Self::ALL
                    .iter()
                    .map(|p| format!("`{}`", p.as_str()))
                    .collect();
                Error::invalid(
                    "modes",
                    format!(
                        "unknown preset `{s}` (expected one of {})",
                        names.join(", ")
                    ),
                )
            })
    }
}

/// A mode library. Mode 0 is always `stop` (0, 0): the all-stop sequence is the feasible
/// fallback of Remark 3.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeLibrary {
    /// The modes; `modes[0]` is stop.
    pub modes: Vec<Mode>,
}

/// Index of the stop mode in every library.
pub const STOP: usize = 0;

fn mode(name: &str, right_mps: f64, left_mps: f64) -> Mode {
    Mode {
        name: name.to_string(),
        wheels: WheelSpeeds::new(right_mps, left_mps),
    }
}

impl ModeLibrary {
    /// A preset scaled to the robot's wheel speed limit `v_max` (the Robotarium's 0.2 m/s
    /// gives the values in parentheses).
    pub fn preset(preset: ModePreset, params: &RobotParams) -> Self {
        let v = params.wheel_speed_max_mps;
        let modes = match preset {
            ModePreset::Paper => vec![
                mode("stop", 0.0, 0.0),
                // rotation on the spot, counter-clockwise, (0.1, -0.1) m/s
                mode("spin_ccw", 0.5 * v, -0.5 * v),
                // rototranslation about a fixed pivot 1 m to the right, (0.18, 0.2) m/s
                mode("pivot_cw", 0.9 * v, v),
            ],
            ModePreset::Extended | ModePreset::Agile => {
                // spot rotations (0.1, -0.1) m/s, agile's (0.2, -0.2) m/s
                let spin = if preset == ModePreset::Agile {
                    v
                } else {
                    0.5 * v
                };
                vec![
                    mode("stop", 0.0, 0.0),
                    mode("spin_ccw", spin, -spin),
                    mode("spin_cw", -spin, spin),
                    mode("straight", v, v),
                    mode("arc_left", v, 0.75 * v),
                    mode("arc_right", 0.75 * v, v),
                ]
            }
        };
        Self { modes }
    }

    /// Number of modes m.
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// True when there are no modes (never true for a validated library).
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// Unicycle speeds of every mode for a robot with inter-wheel distance `inter_wheel_m`.
    pub fn unicycles(&self, inter_wheel_m: f64) -> Vec<Unicycle> {
        self.modes
            .iter()
            .map(|m| m.wheels.to_unicycle(inter_wheel_m))
            .collect()
    }

    /// Largest forward speed |v| over the modes (m/s).
    pub fn max_speed_mps(&self, inter_wheel_m: f64) -> f64 {
        self.unicycles(inter_wheel_m)
            .iter()
            .fold(0.0, |a, u| a.max(u.v_mps.abs()))
    }

    /// Largest turn rate |omega| over the modes (rad/s).
    pub fn max_turn_radps(&self, inter_wheel_m: f64) -> f64 {
        self.unicycles(inter_wheel_m)
            .iter()
            .fold(0.0, |a, u| a.max(u.omega_radps.abs()))
    }

    /// Checks that mode 0 is stop, every speed is finite and within the wheel limit, and
    /// names are unique.
    pub fn validate(&self, params: &RobotParams) -> Result<()> {
        let first = self
            .modes
            .first()
            .ok_or_else(|| Error::invalid("modes", "must hold at least the stop mode"))?;
        if first.wheels != WheelSpeeds::new(0.0, 0.0) {
            return Err(Error::invalid(
                "modes[0]",
                "must be stop, wheel speeds (0, 0)",
            ));
        }
        if self.modes.len() < 2 {
            return Err(Error::invalid(
                "modes",
                "needs at least one mode besides stop",
            ));
        }
        for (k, m) in self.modes.iter().enumerate() {
            for (side, s) in [
                ("right_mps", m.wheels.right_mps),
                ("left_mps", m.wheels.left_mps),
            ] {
                let field = format!("modes[{k}].wheels.{side}");
                check_finite(&field, s)?;
                if s.abs() > params.wheel_speed_max_mps + 1e-12 {
                    return Err(Error::invalid(
                        field,
                        format!(
                            "|{s}| exceeds the wheel speed limit {} m/s",
                            params.wheel_speed_max_mps
                        ),
                    ));
                }
            }
            if self.modes[..k].iter().any(|o| o.name == m.name) {
                return Err(Error::invalid(
                    format!("modes[{k}].name"),
                    format!("`{}` is repeated", m.name),
                ));
            }
        }
        Ok(())
    }

    /// Rolls a mode sequence through the discrete model (7) from `start`: returns the
    /// poses after each step (`sequence.len()` poses, the start excluded).
    pub fn rollout(
        &self,
        start: &Pose,
        sequence: &[usize],
        inter_wheel_m: f64,
        sample_time_s: f64,
    ) -> Vec<Pose> {
        let speeds = self.unicycles(inter_wheel_m);
        let mut pose = *start;
        sequence
            .iter()
            .map(|&s| {
                pose = crate::model::euler_step(
                    &pose,
                    &speeds[s.min(speeds.len() - 1)],
                    sample_time_s,
                );
                pose
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::euler_step;

    #[test]
    fn presets_validate_and_start_with_stop() {
        let p = RobotParams::default();
        for preset in ModePreset::ALL {
            let lib = ModeLibrary::preset(preset, &p);
            lib.validate(&p).expect("preset is valid");
            assert_eq!(lib.modes[STOP].wheels, WheelSpeeds::new(0.0, 0.0));
        }
    }

    #[test]
    fn agile_is_extended_with_its_spot_rotations_at_the_wheels_full_speed() {
        let p = RobotParams::default();
        let extended = ModeLibrary::preset(ModePreset::Extended, &p);
        let agile = ModeLibrary::preset(ModePreset::Agile, &p);
        let v = p.wheel_speed_max_mps;
        let full_turn_radps = 2.0 * v / p.inter_wheel_m;
        assert!((agile.max_turn_radps(p.inter_wheel_m) - full_turn_radps).abs() < 1e-12);
        assert_eq!(agile.max_speed_mps(p.inter_wheel_m), v);
        assert_eq!(agile.modes.len(), extended.modes.len());
        for (a, e) in agile.modes.iter().zip(&extended.modes) {
            assert_eq!(a.name, e.name);
            let scale = if a.name.starts_with("spin") { 2.0 } else { 1.0 };
            assert_eq!(a.wheels.right_mps, scale * e.wheels.right_mps, "{}", a.name);
            assert_eq!(a.wheels.left_mps, scale * e.wheels.left_mps, "{}", a.name);
        }
        let every = [ModePreset::Paper, ModePreset::Extended, ModePreset::Agile];
        assert_eq!(ModePreset::ALL, every);
        for preset in every {
            assert_eq!(preset.as_str().parse::<ModePreset>().ok(), Some(preset));
        }
    }

    #[test]
    fn every_mode_matches_a_hand_computed_step() {
        // T = 0.033 s, d_iw = 0.105 m, start (0.1, 0.2, 0.3 rad).
        let p = RobotParams::default();
        let t = 0.033;
        let start = Pose::new(0.1, 0.2, 0.3);
        let lib = ModeLibrary::preset(ModePreset::Extended, &p);
        for m in &lib.modes {
            let (vr, vl) = (m.wheels.right_mps, m.wheels.left_mps);
            let v = (vr + vl) / 2.0;
            let w = (vr - vl) / 0.105;
            let want = Pose::new(
                0.1 + t * v * 0.3f64.cos(),
                0.2 + t * v * 0.3f64.sin(),
                0.3 + t * w,
            );
            let got = euler_step(&start, &m.wheels.to_unicycle(p.inter_wheel_m), t);
            assert!((got.x_m - want.x_m).abs() < 1e-15, "{}", m.name);
            assert!((got.y_m - want.y_m).abs() < 1e-15, "{}", m.name);
            assert!((got.theta_rad - want.theta_rad).abs() < 1e-15, "{}", m.name);
        }
        // Paper presets, with numbers written out: spin (0.1, -0.1) turns 0.033*0.2/0.105 rad.
        let paper = ModeLibrary::preset(ModePreset::Paper, &p);
        let spin = euler_step(&start, &paper.modes[1].wheels.to_unicycle(0.105), t);
        assert_eq!((spin.x_m, spin.y_m), (0.1, 0.2));
        assert!((spin.theta_rad - (0.3 + 0.033 * 0.2 / 0.105)).abs() < 1e-12);
        let pivot = euler_step(&start, &paper.modes[2].wheels.to_unicycle(0.105), t);
        assert!((pivot.x_m - (0.1 + 0.033 * 0.19 * 0.3f64.cos())).abs() < 1e-12);
        assert!((pivot.theta_rad - (0.3 - 0.033 * 0.02 / 0.105)).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let p = RobotParams::default();
        let mut lib = ModeLibrary::preset(ModePreset::Paper, &p);
        lib.modes[2].wheels.left_mps = 0.5;
        let err = lib.validate(&p).unwrap_err();
        assert!(
            err.to_string().contains("modes[2].wheels.left_mps"),
            "{err}"
        );
        lib.modes.remove(0);
        assert!(lib
            .validate(&p)
            .unwrap_err()
            .to_string()
            .contains("modes[0]"));
    }
}
