//! The paper's method as published (`pol`): the exact switched model (7) rolled per
//! sequence, one mode per step of its two modes with all-stop as the fallback, the polygons
//! (12) with the "outside at least one facet" condition (13)-(14) for obstacles and proximal
//! robots (15), cost (16) summed over t = k .. k+N-1 with nothing added
//! (`docs/formulation.md`, section 10). Only what the paper leaves open, its readings, and
//! the solver's budget are settings.

use super::settings::{EnumeratedSettings, Formulation, MilpSettings, PairRows};
use crate::checked::Settings;
use crate::error::Result;
use crate::problem::Scene;
use crate::sequences::MAX_SEQUENCES;
use crate::solve::SolverKind;
use serde::{Deserialize, Serialize};

/// Settings of `pol`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PolSettings {
    /// Horizon N (the paper's 5).
    pub horizon: usize,
    /// Facets of the polygons, n_pol (the paper leaves it open; 8).
    pub n_pol: usize,
    /// r_prx of (15) (m; the paper leaves it open).
    pub proximity_radius_m: f64,
    /// The MILP backend.
    pub solver: SolverKind,
    /// HiGHS threads per solve.
    pub threads: u32,
    /// Threads solving proximity groups side by side; 0: one per core.
    pub group_threads: usize,
    /// HiGHS's own log on the console (a diagnostic; refused over HTTP).
    pub solver_log: bool,
    /// Time budget of one controller call (s).
    pub time_limit_s: f64,
    /// HiGHS relative MIP gap.
    pub mip_rel_gap: f64,
    /// Stop as a third mode the search may choose (`true`), or only as the all-stop
    /// fallback of Remark 3.1 (`false`: the paper's two modes, m = 2).
    pub stop_in_sequences: bool,
    /// Cost (16) summed over t = k .. k+N-1 as written (`true`), or over k+1 .. k+N.
    pub cost_from_now: bool,
    /// Exact arcs instead of forward Euler (7) in the prediction.
    pub exact_arcs: bool,
}

impl Default for PolSettings {
    fn default() -> Self {
        let common = MilpSettings::default();
        Self {
            horizon: 5,
            n_pol: 8,
            proximity_radius_m: common.proximity_radius_m,
            solver: common.solver,
            threads: common.threads,
            group_threads: common.group_threads,
            solver_log: false,
            time_limit_s: common.time_limit_s,
            mip_rel_gap: common.mip_rel_gap,
            stop_in_sequences: false,
            cost_from_now: true,
            exact_arcs: false,
        }
    }
}

impl PolSettings {
    /// The MILP settings of the published method: one mode per step where m^N sequences fit
    /// (3^5 = 243 with the `paper` modes, 32 of them without stop), else as few equal blocks
    /// as fit ([`PolSettings::move_blocks`]); the polygons, the facet binaries for robot
    /// pairs, no margin, no cost-to-go, no tie-break, every feasible sequence kept, and the
    /// readings of the paper these settings hold.
    pub fn milp(&self, modes: usize) -> MilpSettings {
        MilpSettings {
            horizon: self.horizon,
            n_pol: self.n_pol,
            proximity_radius_m: self.proximity_radius_m,
            margin_m: Some(0.0),
            move_blocks: self.move_blocks(modes),
            terminal_distance_scale: Some(0.0),
            terminal_heading_scale: 0.0,
            solver: self.solver,
            threads: self.threads,
            group_threads: self.group_threads,
            solver_log: self.solver_log,
            time_limit_s: self.time_limit_s,
            mip_rel_gap: self.mip_rel_gap,
            formulation: Formulation::Enumerated(EnumeratedSettings {
                candidates_per_robot: MAX_SEQUENCES,
                bound_shortcut: true,
                pair_rows: PairRows::Facets,
                one_switch_sequences: false,
                exact_circles: false,
                tie_break: false,
                scan_nodes: 0,
                polish: false,
                stop_in_sequences: self.stop_in_sequences,
                cost_from_now: self.cost_from_now,
                exact_arcs: self.exact_arcs,
            }),
            // moving agents are the paper's future work: its method keeps their discs at its
            // steps and nothing more
            agent_lookahead_s: 0.0,
            agent_cost_per_m: 0.0,
            agent_escape_cost_per_m: 0.0,
            // a jam among robots is left as it is
            jam_after_s: 0.0,
            ..MilpSettings::default()
        }
    }

    /// One mode per step when `modes`^N sequences fit in [`MAX_SEQUENCES`]; else the
    /// largest number of blocks that fits, the steps shared out as evenly as they go (the
    /// longer blocks last).
    pub fn move_blocks(&self, modes: usize) -> Vec<usize> {
        let n = self.horizon.max(1);
        let blocks = (1..=n)
            .rev()
            .find(|&b| crate::sequences::sequence_count(modes, b).is_some())
            .unwrap_or(1);
        (0..blocks)
            .map(|b| n / blocks + usize::from(b >= blocks - n % blocks))
            .collect()
    }
}

impl Settings for PolSettings {
    /// Checks every field (through the MILP settings it gives).
    fn validate(&self) -> Result<()> {
        self.milp(3).validate()
    }

    /// The MILP settings it gives for the scene's modes fit the scene.
    fn fits(&self, scene: &Scene) -> Result<()> {
        self.milp(scene.modes.len()).fits(scene)
    }
}
