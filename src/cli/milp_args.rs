//! The flags of the commands that run the MILP, and the settings they give.

use crate::error::Result;
use clap::Args;
use smpc_formulations::Settings;
use smpc_formulations::{EnumeratedSettings, Formulation, LinearisedSettings, MilpSettings};

/// Options shared by commands that run the MILP.
#[derive(Debug, Args, Clone)]
pub struct MilpArgs {
    /// Horizon N (samples).
    #[arg(long, default_value_t = 5)]
    pub horizon: usize,
    /// HiGHS time limit per solve (s).
    #[arg(long)]
    pub time_limit_s: Option<f64>,
    /// Polygon facets n_pol.
    #[arg(long)]
    pub n_pol: Option<usize>,
    /// r_prx (m): agents farther away are not considered; must cover the horizon's reach.
    #[arg(long)]
    pub proximity_radius_m: Option<f64>,
    /// Scale of the distance part of the terminal cost-to-go (0 and 0: the paper's cost).
    #[arg(long)]
    pub terminal_distance_scale: Option<f64>,
    /// Scale of the heading part of the terminal cost-to-go.
    #[arg(long)]
    pub terminal_heading_scale: Option<f64>,
    /// Safety margin added to every collision radius (m); default T v_max.
    #[arg(long)]
    pub margin_m: Option<f64>,
    /// Move blocks: lengths adding up to the horizon, e.g. `1,1,1,1,1` (one mode per step);
    /// default `1,1,N-2`.
    #[arg(long, value_delimiter = ',')]
    pub move_blocks: Option<Vec<usize>>,
    /// The MILP formulation: `enumerated` (exact rollouts of the blocked mode sequences, the
    /// default) or `linearised` (around the last trajectory).
    #[arg(long)]
    pub formulation: Option<Formulation>,
    /// Enumerated formulation: sequences kept per robot in a proximal pair.
    #[arg(long)]
    pub candidates_per_robot: Option<usize>,
    /// Enumerated formulation: test the true circles (`true`, default) or the n_pol-gons.
    #[arg(long)]
    pub exact_circles: Option<bool>,
    /// Enumerated formulation: add the sequences that switch mode once (default `true`).
    #[arg(long)]
    pub one_switch_sequences: Option<bool>,
    /// Enumerated formulation: candidates an exact scan may try before HiGHS takes over
    /// (0: HiGHS alone).
    #[arg(long)]
    pub scan_nodes: Option<usize>,
    /// Enumerated formulation: best responses after every solve (default `true`).
    #[arg(long)]
    pub polish: Option<bool>,
    /// Enumerated formulation, and `pol` and `dvz`: predict every step by its exact arc
    /// instead of forward Euler (7) (default `false`, the paper's).
    #[arg(long)]
    pub exact_arcs: Option<bool>,
    /// Linearised formulation: search a model's assignments first when a robot has at most
    /// this many (default 4096; 0: HiGHS alone).
    #[arg(long)]
    pub max_assignments: Option<usize>,
    /// Linearised formulation: a terminal heading within this many turning steps of the way's
    /// bearing costs nothing (default 1.5; 0: exact).
    #[arg(long)]
    pub heading_deadband_steps: Option<f64>,
    /// Show HiGHS's own log for every solve (a diagnostic).
    #[arg(long)]
    pub solver_log: bool,
    /// Run HiGHS's presolve (default off).
    #[arg(long)]
    pub presolve: Option<bool>,
    /// HiGHS's relative MIP gap (default 0.02).
    #[arg(long)]
    pub mip_rel_gap: Option<f64>,
}

impl MilpArgs {
    /// The MILP settings these options give.
    pub fn settings(&self) -> Result<MilpSettings> {
        let d = MilpSettings::default();
        let s = MilpSettings {
            horizon: self.horizon,
            time_limit_s: self.time_limit_s.unwrap_or(d.time_limit_s),
            n_pol: self.n_pol.unwrap_or(d.n_pol),
            proximity_radius_m: self.proximity_radius_m.unwrap_or(d.proximity_radius_m),
            terminal_distance_scale: self.terminal_distance_scale.or(d.terminal_distance_scale),
            terminal_heading_scale: self
                .terminal_heading_scale
                .unwrap_or(d.terminal_heading_scale),
            margin_m: self.margin_m.or(d.margin_m),
            move_blocks: self.move_blocks.clone().unwrap_or_default(),
            formulation: self.formulation()?,
            solver_log: self.solver_log,
            presolve: self.presolve.unwrap_or(d.presolve),
            mip_rel_gap: self.mip_rel_gap.unwrap_or(d.mip_rel_gap),
            ..d
        };
        s.validate()?;
        Ok(s)
    }

    /// The first flag given that only the linearised formulation reads.
    fn linearised_flag(&self) -> Option<&'static str> {
        [
            ("max_assignments", self.max_assignments.is_some()),
            (
                "heading_deadband_steps",
                self.heading_deadband_steps.is_some(),
            ),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The first flag given that only the enumerated formulation reads.
    fn enumerated_flag(&self) -> Option<&'static str> {
        [
            ("candidates_per_robot", self.candidates_per_robot.is_some()),
            ("exact_circles", self.exact_circles.is_some()),
            ("one_switch_sequences", self.one_switch_sequences.is_some()),
            ("scan_nodes", self.scan_nodes.is_some()),
            ("polish", self.polish.is_some()),
            ("exact_arcs", self.exact_arcs.is_some()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The formulation these options give; its own flags refused for the other one.
    fn formulation(&self) -> Result<Formulation> {
        match self.formulation.clone().unwrap_or_default() {
            Formulation::Enumerated(d) => match self.linearised_flag() {
                Some(flag) => Err(smpc_formulations::Error::invalid(
                    flag,
                    "applies to the linearised formulation only",
                )
                .into()),
                None => Ok(Formulation::Enumerated(EnumeratedSettings {
                    candidates_per_robot: self
                        .candidates_per_robot
                        .unwrap_or(d.candidates_per_robot),
                    exact_circles: self.exact_circles.unwrap_or(d.exact_circles),
                    one_switch_sequences: self
                        .one_switch_sequences
                        .unwrap_or(d.one_switch_sequences),
                    scan_nodes: self.scan_nodes.unwrap_or(d.scan_nodes),
                    polish: self.polish.unwrap_or(d.polish),
                    exact_arcs: self.exact_arcs.unwrap_or(d.exact_arcs),
                    ..d
                })),
            },
            Formulation::Linearised(d) => match self.enumerated_flag() {
                Some(flag) => Err(smpc_formulations::Error::invalid(
                    flag,
                    "applies to the enumerated formulation only",
                )
                .into()),
                None => Ok(Formulation::Linearised(LinearisedSettings {
                    max_assignments: self.max_assignments.unwrap_or(d.max_assignments),
                    heading_deadband_steps: self
                        .heading_deadband_steps
                        .unwrap_or(d.heading_deadband_steps),
                    ..d
                })),
            },
        }
    }
}
