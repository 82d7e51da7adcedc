//! The plant: true differential-drive kinematics between samples (exact arcs over
//! sub-steps, saturated wheels) and the optional disturbances of the `experiment` profile.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr_lite::gaussian;
use serde::{Deserialize, Serialize};
use smpc_formulations::{exact_step, Pose, RobotParams, WheelSpeeds};

/// Which setting a run reproduces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum, Default)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// The paper's simulations (Section IV-B): ideal plant.
    #[default]
    Simulation,
    /// The Robotarium runs (Section IV-C): the controller takes the robot radius equal to
    /// the diameter and half the wheel speed; the plant adds a one-sample command delay and
    /// pose measurement noise.
    Experiment,
}

impl Profile {
    /// The robot a profile runs by default: the Robotarium's current one (simulator 2.1.0)
    /// for the experiment profile, the snapshot's for the simulation profile.
    pub fn robot(&self) -> smpc_formulations::RobotPreset {
        match self {
            Profile::Simulation => smpc_formulations::RobotPreset::Snapshot,
            Profile::Experiment => smpc_formulations::RobotPreset::Robotarium21,
        }
    }

    /// The lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Profile::Simulation => "simulation",
            Profile::Experiment => "experiment",
        }
    }
}

/// Which plant a table's runs drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PlantKind {
    /// Our own simulated fleet ([`Plant`]).
    #[default]
    Ours,
    /// The Robotarium's Python simulator, the controllers reached through the service.
    Robotarium,
}

/// Plant settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSettings {
    /// Exact-arc sub-steps per sample; safety is checked on every one.
    pub substeps: u32,
    /// Commands take effect this many samples late.
    pub command_delay_samples: u32,
    /// Standard deviation of the measured position noise (m).
    pub position_noise_m: f64,
    /// Standard deviation of the measured heading noise (rad).
    pub heading_noise_rad: f64,
}

impl Default for PlantSettings {
    fn default() -> Self {
        Self {
            substeps: 10,
            command_delay_samples: 0,
            position_noise_m: 0.0,
            heading_noise_rad: 0.0,
        }
    }
}

impl PlantSettings {
    /// The plant of a profile.
    pub fn for_profile(profile: Profile) -> Self {
        match profile {
            Profile::Simulation => Self::default(),
            Profile::Experiment => Self {
                command_delay_samples: 1,
                position_noise_m: 0.002,
                heading_noise_rad: 0.01,
                ..Self::default()
            },
        }
    }
}

/// Small, portable Gaussian sampling (Box-Muller) on our seeded RNG.
mod rand_distr_lite {
    use rand::Rng;
    /// One N(0, 1) sample.
    pub fn gaussian<R: Rng>(rng: &mut R) -> f64 {
        let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
        let u2: f64 = rng.gen_range(0.0..1.0);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// What the closed loop drives: measured poses out, wheel speeds in. Our own simulated fleet
/// ([`Plant`]) or the Robotarium's simulator (`crate::sim::robotarium::RobotariumPlant`).
pub trait Dynamics {
    /// The poses as measured now.
    fn measure(&mut self) -> crate::Result<Vec<Pose>>;
    /// The true poses now (what the metrics count).
    fn truth(&self) -> &[Pose];
    /// Applies one sample of `commands`; the true poses at every sub-step the plant has (the
    /// last is the new state).
    fn advance(
        &mut self,
        commands: Vec<WheelSpeeds>,
        sample_time_s: f64,
    ) -> crate::Result<Vec<Vec<Pose>>>;
    /// What the plant counted itself over the run (a simulator's error counts), once done.
    fn finish(&mut self) -> crate::Result<std::collections::BTreeMap<String, u64>> {
        Ok(Default::default())
    }
}

impl Dynamics for Plant {
    fn measure(&mut self) -> crate::Result<Vec<Pose>> {
        Ok(Plant::measure(self))
    }
    fn truth(&self) -> &[Pose] {
        &self.poses
    }
    fn advance(
        &mut self,
        commands: Vec<WheelSpeeds>,
        sample_time_s: f64,
    ) -> crate::Result<Vec<Vec<Pose>>> {
        Ok(Plant::advance(self, commands, sample_time_s).0)
    }
}

/// The simulated fleet.
#[derive(Debug, Clone)]
pub struct Plant {
    /// True poses.
    pub poses: Vec<Pose>,
    robot: RobotParams,
    settings: PlantSettings,
    pending: std::collections::VecDeque<Vec<WheelSpeeds>>,
    rng: ChaCha8Rng,
}

impl Plant {
    /// A plant at `starts`; `seed` drives the noise.
    pub fn new(starts: &[Pose], robot: RobotParams, settings: PlantSettings, seed: u64) -> Self {
        Self {
            poses: starts.to_vec(),
            robot,
            settings,
            pending: std::collections::VecDeque::new(),
            rng: ChaCha8Rng::seed_from_u64(seed.wrapping_add(0x5EED)),
        }
    }

    /// The measured poses: true poses plus noise.
    pub fn measure(&mut self) -> Vec<Pose> {
        let (sp, sh) = (
            self.settings.position_noise_m,
            self.settings.heading_noise_rad,
        );
        if sp == 0.0 && sh == 0.0 {
            return self.poses.clone();
        }
        let mut out = self.poses.clone();
        for p in &mut out {
            p.x_m += sp * gaussian(&mut self.rng);
            p.y_m += sp * gaussian(&mut self.rng);
            p.theta_rad += sh * gaussian(&mut self.rng);
        }
        out
    }

    /// Applies `commands` (after the configured delay) for one sample of `sample_time_s`;
    /// returns the poses at every sub-step (the last is the new state), and the wheel
    /// speeds that were applied.
    pub fn advance(
        &mut self,
        commands: Vec<WheelSpeeds>,
        sample_time_s: f64,
    ) -> (Vec<Vec<Pose>>, Vec<WheelSpeeds>) {
        self.pending.push_back(commands);
        let stop = vec![WheelSpeeds::default(); self.poses.len()];
        let applied = if self.pending.len() > self.settings.command_delay_samples as usize {
            self.pending.pop_front().unwrap_or(stop)
        } else {
            stop
        };
        let n_sub = self.settings.substeps.max(1);
        let dt = sample_time_s / n_sub as f64;
        let speeds: Vec<_> = applied
            .iter()
            .map(|w| {
                w.saturated(self.robot.wheel_speed_max_mps)
                    .to_unicycle(self.robot.inter_wheel_m)
            })
            .collect();
        let mut frames = Vec::with_capacity(n_sub as usize);
        for _ in 0..n_sub {
            for (p, u) in self.poses.iter_mut().zip(&speeds) {
                *p = exact_step(p, u, dt);
            }
            frames.push(self.poses.clone());
        }
        (frames, applied)
    }
}
