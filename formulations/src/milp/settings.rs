//! The MILP controller's settings: which formulation (enumerated sequences or the
//! linearised form), its facet strategy, the solver and its budget. Validated once, when a
//! controller is made.

use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use serde::{Deserialize, Serialize};

/// How the "outside at least one facet" condition is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FacetStrategy {
    /// One binary per candidate facet, at least one set, big-M rows (the product's MILP).
    #[default]
    Disjunctive,
    /// The paper's (13b)/(14b): the single facet with the largest rho at the last
    /// trajectory, kept as a plain linear row. Only mode binaries remain.
    Fixed,
}

/// How the MILP predicts the robots' positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Dynamics {
    /// One binary per robot and blocked mode sequence (m^blocks of them, see
    /// [`crate::enumerated`]): every candidate's rollout of (7) is exact, so positions, the
    /// true 2-norm cost and the cost-to-go are constants of the model. Needs move blocking
    /// with few blocks.
    #[default]
    Enumerated,
    /// One-hot mode binaries per robot and block, position linearised around the last
    /// trajectory, first order in mode and heading (`docs/formulation.md`, section 6): any horizon and
    /// blocking, approximate positions, polygonal cost.
    Linearised,
}

impl std::str::FromStr for Dynamics {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "enumerated" => Ok(Self::Enumerated),
            "linearised" => Ok(Self::Linearised),
            other => Err(Error::invalid(
                "dynamics",
                format!("unknown dynamics `{other}` (expected enumerated or linearised)"),
            )),
        }
    }
}

/// How the enumerated model keeps robot pairs apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PairRows {
    /// For every candidate a of robot i, lambda_{i,a} + sum of lambda_{j,b} over the
    /// candidates b of robot j whose positions break the pair's polygon (no facet cleared at
    /// some step) <= 1. The same feasible set as the facet binaries, decided per candidate
    /// pair when the model is built; a set-packing model with no facet binaries.
    #[default]
    Conflicts,
    /// Position columns tied to the lambdas and one big-M binary per facet and step, as in
    /// `docs/formulation.md` section 5.
    Facets,
}

/// Settings of the MILP controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MilpSettings {
    /// Horizon N (samples).
    pub horizon: usize,
    /// Facets of the collision polygons, n_pol.
    pub n_pol: usize,
    /// Directions of the polygonal cost norm, n_cost.
    pub n_cost: usize,
    /// r_prx of (15): agents farther than this from a robot are not considered (m).
    pub proximity_radius_m: f64,
    /// Safety margin added to every collision radius (m); `None` means T v_max.
    pub margin_m: Option<f64>,
    /// Disjunctive facets (MILP) or the paper's fixed facet.
    pub facets: FacetStrategy,
    /// How positions are predicted: enumerated exact sequences or the linearisation.
    pub dynamics: Dynamics,
    /// With enumerated dynamics, the cheapest sequences kept for a robot in a proximal pair
    /// (besides the cheapest of each first mode, all-stop and the previous plan); a robot in
    /// no pair keeps its cheapest alone, which is exact.
    pub candidates_per_robot: usize,
    /// With enumerated dynamics, skip the solver when every robot's cheapest sequence is
    /// jointly feasible: that point attains a lower bound (the model without its pair rows),
    /// so it is the optimum (status `optimal`, solver status `bound_attained`).
    pub bound_shortcut: bool,
    /// With enumerated dynamics, how robot pairs are written: conflict rows or facet binaries.
    pub pair_rows: PairRows,
    /// With enumerated dynamics, add to the blocked sequences every sequence that switches
    /// mode once (k steps of one mode, then another): "act now, then stop" for every k.
    pub one_switch_sequences: bool,
    /// With enumerated dynamics, test every candidate against the true circles (radius +
    /// margin, floored at the present distance) instead of their n_pol-gons: a candidate's
    /// positions are constants, so the disjunction needs no linear rows and its polygon would
    /// only keep the robots off the circle's corners. Obstacles under both facet strategies;
    /// robot pairs under disjunctive facets only (`fixed-facet` keeps its one facet (14b) per
    /// pair, and the facet binaries of `pair_rows: facets` use the polygons). With `false`,
    /// `fixed-facet` also takes the one facet (13b) per obstacle on the last trajectory.
    pub exact_circles: bool,
    /// The MILP backend.
    pub solver: crate::solve::SolverKind,
    /// HiGHS threads.
    pub threads: u32,
    /// HiGHS's own log on the console (a diagnostic; refused over HTTP).
    pub solver_log: bool,
    /// Time budget of one controller call, all solves together (s); each HiGHS solve gets
    /// what is left of it.
    pub time_limit_s: f64,
    /// Run HiGHS's presolve (off by default: on these small models it costs more than it saves).
    pub presolve: bool,
    /// HiGHS relative MIP gap.
    pub mip_rel_gap: f64,
    /// Re-linearise and solve again at most this many times when the exact check fails.
    pub relinearisations: u32,
    /// Give HiGHS the last trajectory as a MIP start.
    pub mip_start: bool,
    /// Scale of the distance part of the terminal cost-to-go (0 with `terminal_heading_scale`
    /// 0 gives the paper's pure stage cost (10)); `None` takes the dynamics' own: 0.5 with
    /// enumerated dynamics, 0 with the linearised ones (`docs/decisions.md`). The cost-to-go estimates the sum of the distances still to come if the
    /// robot turned on the spot to the bearing of the way to its reference and drove it at
    /// full speed: b L |theta_N - bearing| / (omega_max T) + a L^2 / (2 v_max T), b
    /// `terminal_heading_scale`, a this scale (1 is that estimate's value), L the length of
    /// the way round the obstacles (linearised: first order about the last trajectory's end).
    /// See `docs/formulation.md`, section 3.
    pub terminal_distance_scale: Option<f64>,
    /// Scale of the heading part of the terminal cost-to-go (b above).
    pub terminal_heading_scale: f64,
    /// Move blocking, a motion policy of Remark 3.1: the horizon is cut into blocks of these
    /// lengths and every robot keeps one mode through a block (fewer binaries). The lengths
    /// must add up to the horizon; all ones is one mode per step. Empty (the default) means
    /// `[1, 1, N - 2]` (one mode per step for N <= 3).
    pub move_blocks: Vec<usize>,
}

impl Default for MilpSettings {
    fn default() -> Self {
        Self {
            horizon: 5,
            n_pol: 8,
            n_cost: 16,
            proximity_radius_m: 0.5,
            margin_m: None,
            facets: FacetStrategy::Disjunctive,
            dynamics: Dynamics::Enumerated,
            candidates_per_robot: 16,
            bound_shortcut: true,
            pair_rows: PairRows::Conflicts,
            one_switch_sequences: true,
            exact_circles: true,
            solver: crate::solve::SolverKind::Highs,
            threads: 1,
            solver_log: false,
            time_limit_s: 0.008,
            presolve: false,
            mip_rel_gap: 0.02,
            relinearisations: 3,
            mip_start: true,
            terminal_distance_scale: None,
            terminal_heading_scale: 1.0,
            move_blocks: Vec::new(),
        }
    }
}

/// Largest horizon accepted.
pub const MAX_HORIZON: usize = 50;

impl MilpSettings {
    /// Checks every field; names in errors are prefixed with `settings.`.
    pub fn validate(&self) -> Result<()> {
        check_range("settings.horizon", self.horizon, 1, MAX_HORIZON)?;
        check_range("settings.n_pol", self.n_pol, 3, 64)?;
        check_range("settings.n_cost", self.n_cost, 3, 64)?;
        check_range(
            "settings.candidates_per_robot",
            self.candidates_per_robot,
            1,
            MAX_SEQUENCES,
        )?;
        check_positive("settings.proximity_radius_m", self.proximity_radius_m)?;
        if let Some(m) = self.margin_m {
            check_non_negative("settings.margin_m", m)?;
        }
        if !self.solver.is_available() {
            return Err(Error::invalid(
                "settings.solver",
                format!(
                    "`{}` is not in this build (enable its cargo feature)",
                    self.solver.as_str()
                ),
            ));
        }
        check_range("settings.threads", self.threads as usize, 1, 64)?;
        check_positive("settings.time_limit_s", self.time_limit_s)?;
        check_non_negative("settings.mip_rel_gap", self.mip_rel_gap)?;
        if self.mip_rel_gap >= 1.0 {
            return Err(Error::invalid("settings.mip_rel_gap", "must be below 1"));
        }
        if let Some(scale) = self.terminal_distance_scale {
            check_non_negative("settings.terminal_distance_scale", scale)?;
        }
        check_non_negative(
            "settings.terminal_heading_scale",
            self.terminal_heading_scale,
        )?;
        if !self.move_blocks.is_empty()
            && (self.move_blocks.contains(&0)
                || self.move_blocks.iter().sum::<usize>() != self.horizon)
        {
            return Err(Error::invalid(
                "settings.move_blocks",
                format!(
                    "block lengths must be >= 1 and add up to the horizon {}, got {:?}",
                    self.horizon, self.move_blocks
                ),
            ));
        }
        if self.relinearisations > 10 {
            return Err(Error::invalid(
                "settings.relinearisations",
                "must be at most 10",
            ));
        }
        Ok(())
    }

    /// The smallest r_prx that covers every agent a robot can reach within the horizon in
    /// `scene` (m).
    pub fn proximity_needed_m(&self, scene: &crate::problem::Scene) -> f64 {
        let r = scene.robot.radius_m;
        let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
        let margin = self.margin_for(scene.sample_time_s, v_max);
        let reach_max = 2.0 * (self.horizon as f64 * scene.sample_time_s * v_max) * 1.5;
        let widest = scene.obstacles.iter().map(|o| o.radius_m).fold(r, f64::max);
        crate::geometry::circumradius(r + widest + margin, self.n_pol) + reach_max
    }

    /// Checks the settings against a scene: r_prx must cover every agent a robot can reach
    /// within the horizon (the polygon's corner radius plus twice the reach, with slack for
    /// the linearisation).
    pub fn validate_for(&self, scene: &crate::problem::Scene) -> Result<()> {
        self.validate()?;
        if self.dynamics == Dynamics::Enumerated {
            let blocks = self.block_of_step().last().map_or(0, |b| b + 1);
            let m = scene.modes.len();
            if sequence_count(m, blocks).is_none() {
                return Err(Error::invalid(
                    "settings.move_blocks",
                    format!(
                        "{m} modes over {blocks} blocks give more than {} sequences per robot; use fewer blocks or `dynamics: linearised`",
                        MAX_SEQUENCES
                    ),
                ));
            }
        }
        let needed = self.proximity_needed_m(scene);
        if self.proximity_radius_m < needed {
            return Err(Error::invalid(
                "settings.proximity_radius_m",
                format!(
                    "{} m is too small for this scene and horizon: agents within reach could be missed; use at least {needed:.3} m",
                    self.proximity_radius_m
                ),
            ));
        }
        Ok(())
    }

    /// The distance scale of the cost-to-go in force (see `terminal_distance_scale`).
    pub fn distance_scale(&self) -> f64 {
        self.terminal_distance_scale.unwrap_or(match self.dynamics {
            Dynamics::Enumerated => 0.5,
            Dynamics::Linearised => 0.0,
        })
    }

    /// The margin in force for a scene: `margin_m`, or T v_max.
    pub fn margin_for(&self, sample_time_s: f64, v_max_mps: f64) -> f64 {
        self.margin_m.unwrap_or(sample_time_s * v_max_mps)
    }
}

impl MilpSettings {
    /// The move block of every step (each step its own block without blocking).
    pub fn block_of_step(&self) -> Vec<usize> {
        if self.move_blocks.is_empty() {
            return (0..self.horizon).map(|t| t.min(2)).collect();
        }
        self.move_blocks
            .iter()
            .enumerate()
            .flat_map(|(b, &len)| std::iter::repeat_n(b, len))
            .collect()
    }
}

/// Most sequences per robot the enumerated model accepts (m^blocks).
pub const MAX_SEQUENCES: usize = 4096;

/// Number of blocked sequences, or `None` when it passes [`MAX_SEQUENCES`].
pub fn sequence_count(modes: usize, blocks: usize) -> Option<usize> {
    let count = (modes as u128).checked_pow(blocks as u32)?;
    (count <= MAX_SEQUENCES as u128).then_some(count as usize)
}
