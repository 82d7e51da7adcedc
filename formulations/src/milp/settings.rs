//! The MILP controller's settings: a common part (horizon, polygons, margin, cost-to-go,
//! solver and budget) and one [`Formulation`] with the settings only it reads. Validated
//! once, when a [`crate::milp::Prepared`] is made for a scene.

use crate::checked::Settings;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::problem::Scene;
use crate::sequences::{block_count, block_of_step, check_move_blocks, sequence_count};
pub use crate::sequences::{MAX_HORIZON, MAX_SEQUENCES};
use crate::solve::SolverKind;
use serde::{Deserialize, Serialize};

/// How the "outside at least one facet" condition is written. Picked by the controller kind
/// (`milp` or `fixed-facet`), not by the settings.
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

/// How the enumerated model keeps robot pairs apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PairRows {
    /// Per candidate of robot i, one set-packing row over the candidates of robot j it
    /// clashes with (`docs/formulation.md`, section 5).
    #[default]
    Conflicts,
    /// Position columns tied to the lambdas and one big-M binary per facet and step.
    Facets,
}

/// Settings only the enumerated formulation reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnumeratedSettings {
    /// Cheapest sequences kept for a robot in a proximal pair (a robot in no pair keeps its
    /// cheapest alone, which is exact).
    pub candidates_per_robot: usize,
    /// Skip the solver when every robot's cheapest sequence is jointly feasible (that point
    /// attains a lower bound, so it is the optimum).
    pub bound_shortcut: bool,
    /// How robot pairs are written: conflict rows or facet binaries.
    pub pair_rows: PairRows,
    /// Add every sequence that switches mode once ("act now, then stop" for every k).
    pub one_switch_sequences: bool,
    /// Test candidates against the true circles instead of their n_pol-gons (obstacles under
    /// both facet strategies, robot pairs under disjunctive facets).
    pub exact_circles: bool,
    /// Add the tie-break to every candidate's cost: acting now beats waiting, stopping beats
    /// moving for nothing (`docs/formulation.md`, section 5).
    pub tie_break: bool,
    /// Candidates an exact branch-and-bound scan of the model may try before the solver
    /// takes over from its best point; 0 sends every model to the solver.
    pub scan_nodes: usize,
    /// After every solve, let each robot in turn take its cheapest candidate that clashes
    /// with no other robot's choice, until none improves (`docs/formulation.md`, section 5).
    pub polish: bool,
    /// Stop is a mode the sequences may use; `false`: only sequences that never stop, the
    /// all-stop plan being the fallback of Remark 3.1 (the paper's m = 2).
    pub stop_in_sequences: bool,
    /// Cost (16) over t = k .. k+N-1 as the paper sums it (where the robot stands counts,
    /// p_{k+N} does not); `false`: over the predicted p_{k+1} .. p_{k+N}.
    pub cost_from_now: bool,
    /// Predict every step by its exact arc instead of forward Euler (7).
    pub exact_arcs: bool,
}

impl Default for EnumeratedSettings {
    fn default() -> Self {
        Self {
            candidates_per_robot: 16,
            bound_shortcut: true,
            pair_rows: PairRows::Conflicts,
            one_switch_sequences: true,
            exact_circles: true,
            tie_break: true,
            scan_nodes: SCAN_NODES,
            polish: true,
            stop_in_sequences: true,
            cost_from_now: false,
            exact_arcs: false,
        }
    }
}

/// The enumerated formulation's default node limit of its scan.
pub const SCAN_NODES: usize = 0;

/// The most assignments per robot the linearised formulation's search evaluates: as many as
/// the enumerated formulation's sequences (both m^blocks, `sequence_count`).
pub const MAX_ASSIGNMENTS: usize = MAX_SEQUENCES;

/// Settings only the linearised formulation reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinearisedSettings {
    /// Directions of the polygonal cost norm, n_cost.
    pub n_cost: usize,
    /// Re-linearise and solve again at most this many times when the exact check fails.
    pub relinearisations: u32,
    /// Model the product of the chosen mode's speed and the heading's deviation exactly
    /// (product columns and big-M rows; `docs/formulation.md`, section 6); `false` drops
    /// it, as a first-order expansion about the last trajectory does.
    pub exact_products: bool,
    /// A model with at most this many assignments of its mode binaries (modes^(robots x
    /// blocks)) is solved by evaluating it at every one (exact; a robot alone has 216 under
    /// the default modes and blocks); 0 sends every model to the MILP solver.
    pub max_assignments: usize,
    /// The tie-break of the enumerated formulation on the mode binaries (act now rather than
    /// wait; stop rather than move for nothing).
    pub tie_break: bool,
    /// A terminal heading within this many turning steps (the fastest mode's turn in one
    /// sample) of the way's bearing costs nothing; 0: the exact |theta_N - bearing|.
    pub heading_deadband_steps: f64,
}

impl Default for LinearisedSettings {
    fn default() -> Self {
        Self {
            n_cost: 16,
            relinearisations: 3,
            exact_products: true,
            max_assignments: MAX_ASSIGNMENTS,
            tie_break: true,
            heading_deadband_steps: 1.5,
        }
    }
}

/// Which MILP predicts the robots' positions, with its own settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Formulation {
    /// One binary per robot and blocked mode sequence, each rolled out exactly by (7)
    /// (`docs/formulation.md`, section 5).
    Enumerated(EnumeratedSettings),
    /// One-hot mode binaries per robot and block, positions linearised around the last
    /// trajectory (`docs/formulation.md`, section 6).
    Linearised(LinearisedSettings),
}

impl Default for Formulation {
    fn default() -> Self {
        Formulation::Enumerated(EnumeratedSettings::default())
    }
}

impl Formulation {
    /// The formulation's name (`enumerated`, `linearised`).
    pub fn name(&self) -> &'static str {
        match self {
            Formulation::Enumerated(_) => "enumerated",
            Formulation::Linearised(_) => "linearised",
        }
    }

    /// The enumerated formulation's own settings, when it is that one.
    pub fn enumerated(&self) -> Option<&EnumeratedSettings> {
        match self {
            Formulation::Enumerated(e) => Some(e),
            Formulation::Linearised(_) => None,
        }
    }
}

impl std::str::FromStr for Formulation {
    type Err = Error;
    /// The formulation by name, with its default settings.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "enumerated" => Ok(Formulation::Enumerated(EnumeratedSettings::default())),
            "linearised" => Ok(Formulation::Linearised(LinearisedSettings::default())),
            other => Err(Error::invalid(
                "formulation",
                format!("unknown formulation `{other}` (expected enumerated or linearised)"),
            )),
        }
    }
}

/// Settings of the MILP controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MilpSettings {
    /// Horizon N (samples).
    pub horizon: usize,
    /// Facets of the collision polygons, n_pol.
    pub n_pol: usize,
    /// r_prx of (15): agents farther than this from a robot are not considered (m).
    pub proximity_radius_m: f64,
    /// Safety margin added to every collision radius (m); `None` means T v_max.
    pub margin_m: Option<f64>,
    /// Move blocks: the horizon cut into blocks of these lengths, one mode per block; they
    /// add up to N. Empty means `[1, 1, N - 2]` (one mode per step for N <= 3).
    pub move_blocks: Vec<usize>,
    /// Scale a of the distance part of the terminal cost-to-go; `None` takes the
    /// formulation's own (0.5 enumerated, 0 linearised); see `docs/formulation.md`, section 3.
    pub terminal_distance_scale: Option<f64>,
    /// Scale b of the heading part of the terminal cost-to-go.
    pub terminal_heading_scale: f64,
    /// The MILP backend.
    pub solver: SolverKind,
    /// HiGHS threads per solve.
    pub threads: u32,
    /// Threads solving proximity groups side by side, each solve on `threads` HiGHS
    /// threads; 0: one per core of the machine (the service runs every call on one).
    pub group_threads: usize,
    /// HiGHS's own log on the console (a diagnostic; refused over HTTP).
    pub solver_log: bool,
    /// Time budget of one controller call, all solves together (s).
    pub time_limit_s: f64,
    /// Run HiGHS's presolve.
    pub presolve: bool,
    /// HiGHS relative MIP gap.
    pub mip_rel_gap: f64,
    /// Give HiGHS the start point (the last trajectory, or the start heuristic).
    pub mip_start: bool,
    /// The formulation and its own settings.
    pub formulation: Formulation,
    /// How far along a moving agent's predicted path a robot keeps clear at every step (s):
    /// the agent's disc is kept out from its position at the step to where it is this much
    /// later (the linearised formulation; the enumerated keeps the disc at the step).
    pub agent_lookahead_s: f64,
    /// Cost per metre by which a robot falls short of an agent's disc where standing still
    /// cannot keep it, at each step (the linearised formulation's soft rows).
    pub agent_cost_per_m: f64,
    /// How far ahead a robot at the end of a candidate looks at its two ways on, standing
    /// there or driving straight on, against the moving agents (s; the enumerated formulation).
    pub agent_escape_s: f64,
    /// Cost per metre by which the better of those two ways falls short of the agents (the
    /// enumerated formulation; 0: not priced).
    pub agent_escape_cost_per_m: f64,
    /// How fast a moving agent's disc grows per second of look-ahead in the enumerated
    /// formulation's prices (its path, the way round and the ways on; m/s); the steps a
    /// robot must keep clear grow by the scene's `agent_growth_mps`.
    pub agent_price_growth_mps: f64,
    /// How long two robots must have stood within `jam_radius_m` of each other, away from
    /// their references, before the later one backs away (s; 0: no jam rule).
    pub jam_after_s: f64,
    /// How long a robot in a jam backs away for (s of moving; turning on the spot towards
    /// its back-off point adds up to half a turn).
    pub jam_back_off_s: f64,
    /// How near two standing robots are a jam, and how far the later one's back-off point
    /// lies from where it stands (m).
    pub jam_radius_m: f64,
}

/// Longest a jam rule time may be (s).
pub const MAX_JAM_S: f64 = 60.0;

/// The default look-ahead along a moving agent's path (s).
pub const AGENT_LOOKAHEAD_S: f64 = 1.5;
/// Most look-ahead along a moving agent's path (s).
pub const MAX_AGENT_LOOKAHEAD_S: f64 = 10.0;
/// The default growth of an agent's disc in the enumerated formulation's prices (m/s).
pub const AGENT_PRICE_GROWTH_MPS: f64 = 0.02;

impl Default for MilpSettings {
    fn default() -> Self {
        Self {
            horizon: 5,
            n_pol: 8,
            proximity_radius_m: 0.5,
            margin_m: None,
            move_blocks: Vec::new(),
            terminal_distance_scale: None,
            terminal_heading_scale: 1.0,
            solver: SolverKind::Highs,
            threads: 1,
            group_threads: 0,
            solver_log: false,
            time_limit_s: 0.008,
            presolve: false,
            mip_rel_gap: 0.02,
            mip_start: true,
            formulation: Formulation::default(),
            agent_lookahead_s: AGENT_LOOKAHEAD_S,
            agent_cost_per_m: 10.0,
            agent_escape_s: 3.0,
            agent_escape_cost_per_m: 1500.0,
            agent_price_growth_mps: AGENT_PRICE_GROWTH_MPS,
            jam_after_s: 1.0,
            jam_back_off_s: 0.66,
            jam_radius_m: 0.3,
        }
    }
}

/// Most threads a call may solve groups on.
pub const MAX_GROUP_THREADS: usize = 256;

impl Settings for MilpSettings {
    /// Checks every field that needs no scene; names in errors are prefixed with `settings.`.
    fn validate(&self) -> Result<()> {
        check_range("settings.horizon", self.horizon, 1, MAX_HORIZON)?;
        check_range("settings.n_pol", self.n_pol, 3, 64)?;
        check_positive("settings.proximity_radius_m", self.proximity_radius_m)?;
        if let Some(m) = self.margin_m {
            check_non_negative("settings.margin_m", m)?;
        }
        self.validate_solver()?;
        if let Some(scale) = self.terminal_distance_scale {
            check_non_negative("settings.terminal_distance_scale", scale)?;
        }
        check_non_negative(
            "settings.terminal_heading_scale",
            self.terminal_heading_scale,
        )?;
        crate::error::check_between(
            "settings.agent_lookahead_s",
            self.agent_lookahead_s,
            0.0,
            MAX_AGENT_LOOKAHEAD_S,
        )?;
        crate::error::check_between("settings.agent_cost_per_m", self.agent_cost_per_m, 0.0, 1e4)?;
        crate::error::check_between(
            "settings.agent_escape_s",
            self.agent_escape_s,
            0.0,
            MAX_AGENT_LOOKAHEAD_S,
        )?;
        crate::error::check_between(
            "settings.agent_escape_cost_per_m",
            self.agent_escape_cost_per_m,
            0.0,
            1e4,
        )?;
        crate::error::check_between(
            "settings.agent_price_growth_mps",
            self.agent_price_growth_mps,
            0.0,
            crate::agents::MAX_AGENT_SPEED_MPS,
        )?;
        crate::error::check_between("settings.jam_after_s", self.jam_after_s, 0.0, MAX_JAM_S)?;
        crate::error::check_between(
            "settings.jam_back_off_s",
            self.jam_back_off_s,
            0.0,
            MAX_JAM_S,
        )?;
        crate::error::check_between("settings.jam_radius_m", self.jam_radius_m, 0.0, 5.0)?;
        self.validate_blocks()?;
        self.validate_formulation()
    }

    /// The enumerated model's sequence count, and r_prx covering every agent a robot can
    /// reach within the horizon.
    fn fits(&self, scene: &Scene) -> Result<()> {
        if let Formulation::Enumerated(_) = self.formulation {
            let blocks = self.blocks();
            let m = scene.modes.len();
            if sequence_count(m, blocks).is_none() {
                return Err(Error::invalid(
                    "settings.move_blocks",
                    format!(
                        "{m} modes over {blocks} blocks give more than {MAX_SEQUENCES} sequences per robot; use fewer blocks or the linearised formulation"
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
}

impl MilpSettings {
    fn validate_solver(&self) -> Result<()> {
        self.solver.check_built("settings.solver")?;
        check_range("settings.threads", self.threads as usize, 1, 64)?;
        check_range(
            "settings.group_threads",
            self.group_threads,
            0,
            MAX_GROUP_THREADS,
        )?;
        check_positive("settings.time_limit_s", self.time_limit_s)?;
        check_non_negative("settings.mip_rel_gap", self.mip_rel_gap)?;
        if self.mip_rel_gap >= 1.0 {
            return Err(Error::invalid("settings.mip_rel_gap", "must be below 1"));
        }
        Ok(())
    }

    fn validate_blocks(&self) -> Result<()> {
        check_move_blocks(&self.move_blocks, self.horizon)
    }

    fn validate_formulation(&self) -> Result<()> {
        match &self.formulation {
            Formulation::Enumerated(e) => check_range(
                "settings.formulation.candidates_per_robot",
                e.candidates_per_robot,
                1,
                MAX_SEQUENCES,
            ),
            Formulation::Linearised(l) => {
                check_range("settings.formulation.n_cost", l.n_cost, 3, 64)?;
                check_range(
                    "settings.formulation.max_assignments",
                    l.max_assignments,
                    0,
                    MAX_ASSIGNMENTS,
                )?;
                crate::error::check_non_negative(
                    "settings.formulation.heading_deadband_steps",
                    l.heading_deadband_steps,
                )?;
                if l.heading_deadband_steps > 10.0 {
                    return Err(Error::invalid(
                        "settings.formulation.heading_deadband_steps",
                        "must be at most 10",
                    ));
                }
                if l.relinearisations > 10 {
                    return Err(Error::invalid(
                        "settings.formulation.relinearisations",
                        "must be at most 10",
                    ));
                }
                Ok(())
            }
        }
    }

    /// The smallest r_prx that covers every agent a robot can reach within the horizon in
    /// `scene` (m).
    pub fn proximity_needed_m(&self, scene: &Scene) -> f64 {
        let r = scene.robot.radius_m;
        let v_max = scene.modes.max_speed_mps(scene.robot.inter_wheel_m);
        let margin = self.margin_for(scene.sample_time_s, v_max);
        let reach_max = 2.0 * (self.horizon as f64 * scene.sample_time_s * v_max) * 1.5;
        let widest = scene.obstacles.iter().map(|o| o.radius_m).fold(r, f64::max);
        crate::geometry::circumradius(r + widest + margin, self.n_pol) + reach_max
    }

    /// The threads a call solves its groups on: `group_threads`, or one per core.
    pub fn group_workers(&self) -> usize {
        match self.group_threads {
            0 => std::thread::available_parallelism().map_or(1, usize::from),
            k => k,
        }
    }

    /// The distance scale of the cost-to-go in force (see `terminal_distance_scale`).
    pub fn distance_scale(&self) -> f64 {
        self.terminal_distance_scale
            .unwrap_or(match self.formulation {
                Formulation::Enumerated(_) => 0.5,
                Formulation::Linearised(_) => 0.0,
            })
    }

    /// The margin in force for a scene: `margin_m`, or T v_max.
    pub fn margin_for(&self, sample_time_s: f64, v_max_mps: f64) -> f64 {
        self.margin_m.unwrap_or(sample_time_s * v_max_mps)
    }

    /// The move block of every step (each step its own block without blocking).
    pub fn block_of_step(&self) -> Vec<usize> {
        block_of_step(self.horizon, &self.move_blocks)
    }

    /// Number of move blocks.
    pub fn blocks(&self) -> usize {
        block_count(&self.block_of_step())
    }
}
