//! The controllers the application can run, by name, and the methods a table compares: a
//! controller with the mode library and the reference logic it runs with. Our method
//! (`milp`) is the paper's (`pol`) with ten departures ([`Departures`]), each a switch.

use crate::error::{Error, Result};
use crate::peers::{CbfSettings, OrcaSettings, PeerSpec};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use smpc_formulations::Controller;
use smpc_formulations::ControllerSpec;
use smpc_formulations::DvzSettings;
use smpc_formulations::GreedySettings;
use smpc_formulations::ReferenceSettings;
use smpc_formulations::{EnumeratedSettings, Formulation, MilpSettings, PairRows, PolSettings};
use smpc_formulations::{ModeLibrary, ModePreset};

/// A controller name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's deformable-virtual-zone baseline, on the same search as `pol` (or as the
    /// departures given).
    Dvz,
    /// One-step look-ahead baseline.
    Greedy,
    /// The paper's method as published: exact model, its two modes (all-stop the fallback),
    /// one mode per step, polygons with facet binaries, cost (16) alone, no stall rule.
    Pol,
    /// Our method: the MILP switching MPC with every departure.
    Milp,
    /// Our method with the paper's one facet per robot pair (13b)/(14b).
    FixedFacet,
    /// Peer: the Robotarium's go-to-point controller with its barrier certificate (a QP per
    /// sample, Clarabel).
    Cbf,
    /// Peer: ORCA velocity obstacles (`dodgy_2d`).
    Orca,
}

impl ControllerKind {
    /// The name used on the command line and in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            ControllerKind::Dvz => "dvz",
            ControllerKind::Greedy => "greedy",
            ControllerKind::Pol => "pol",
            ControllerKind::Milp => "milp",
            ControllerKind::FixedFacet => "fixed-facet",
            ControllerKind::Cbf => "cbf",
            ControllerKind::Orca => "orca",
        }
    }

    /// True for the peers, which command wheel speeds and run only locally.
    pub fn is_peer(&self) -> bool {
        matches!(self, ControllerKind::Cbf | ControllerKind::Orca)
    }

    /// True for the controllers that solve a MILP (and so take a solver).
    pub fn is_milp(&self) -> bool {
        matches!(
            self,
            ControllerKind::Pol | ControllerKind::Milp | ControllerKind::FixedFacet
        )
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        <Self as clap::ValueEnum>::from_str(s, false).map_err(|_| {
            Error::invalid(
                "controller",
                format!(
                    "unknown controller `{s}` (expected dvz, greedy, pol, milp, fixed-facet, cbf or orca)"
                ),
            )
        })
    }
}

/// One departure of our method from the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Departure {
    /// Stop a mode the search may choose, not only the all-stop fallback of Remark 3.1.
    StopMode,
    /// Cost (16) over the predicted p_{k+1} .. p_{k+N} instead of p_k .. p_{k+N-1}.
    CostSteps,
    /// The true circles (11) instead of the polygons (12).
    Circles,
    /// The `extended` modes instead of the paper's two.
    ExtendedModes,
    /// Move blocks `[1, 1, N - 2]`, the one-switch sequences and a 16-candidate shortlist
    /// instead of one mode per step.
    Blocking,
    /// Robot pairs as conflict rows instead of facet binaries (the same feasible set).
    ConflictRows,
    /// A terminal cost-to-go and the tie-break added to cost (10).
    CostToGo,
    /// The reference logic's stall rule, and the jam rule among robots standing together.
    StallRule,
    /// A safety margin T v_max on every collision radius.
    Margin,
    /// Best responses after every solve (a robot's gain within the MIP gap not left standing).
    Polish,
    /// Moving agents' paths kept clear over a look-ahead, as a cost, beyond their discs at the
    /// steps (no effect without agents).
    AgentPaths,
    /// Every departure above.
    All,
}

/// Every departure, in the order the ablation adds them.
pub const DEPARTURES: [Departure; 11] = [
    Departure::StopMode,
    Departure::CostSteps,
    Departure::Circles,
    Departure::ExtendedModes,
    Departure::Blocking,
    Departure::ConflictRows,
    Departure::CostToGo,
    Departure::StallRule,
    Departure::Margin,
    Departure::Polish,
    Departure::AgentPaths,
];

impl Departure {
    /// The name used on the command line and in labels.
    pub fn as_str(&self) -> &'static str {
        match self {
            Departure::StopMode => "stop-mode",
            Departure::CostSteps => "cost-steps",
            Departure::Circles => "circles",
            Departure::ExtendedModes => "extended-modes",
            Departure::Blocking => "blocking",
            Departure::ConflictRows => "conflict-rows",
            Departure::CostToGo => "cost-to-go",
            Departure::StallRule => "stall-rule",
            Departure::Margin => "margin",
            Departure::Polish => "polish",
            Departure::AgentPaths => "agent-paths",
            Departure::All => "all",
        }
    }
}

/// A set of departures from the paper's method.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Departures(Vec<Departure>);

impl Departures {
    /// The departures named (`all` standing for every one), in the ablation's order.
    pub fn of(named: &[Departure]) -> Self {
        let all = named.contains(&Departure::All);
        Departures(
            DEPARTURES
                .iter()
                .copied()
                .filter(|d| all || named.contains(d))
                .collect(),
        )
    }

    /// Every departure: our method.
    pub fn all() -> Self {
        Self::of(&[Departure::All])
    }

    /// True when `d` is one of them.
    pub fn has(&self, d: Departure) -> bool {
        self.0.contains(&d)
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The ablation's steps: none, then one more departure at a time, to all.
    pub fn steps() -> Vec<Departures> {
        (0..=DEPARTURES.len())
            .map(|k| Departures(DEPARTURES[..k].to_vec()))
            .collect()
    }

    /// `base` with the departures, e.g. `pol+circles+extended-modes`.
    pub fn label(&self, base: &str) -> String {
        let mut label = base.to_string();
        for d in &self.0 {
            label.push('+');
            label.push_str(d.as_str());
        }
        label
    }

    /// The mode library these departures run with.
    pub fn modes(&self) -> ModePreset {
        if self.has(Departure::ExtendedModes) {
            ModePreset::Extended
        } else {
            ModePreset::Paper
        }
    }

    /// The reference logic's stall rule: ours (90 samples) or none.
    pub fn stall_samples(&self) -> u32 {
        if self.has(Departure::StallRule) {
            ReferenceSettings::default().stall_samples
        } else {
            0
        }
    }

    /// The MILP settings: the paper's (`pol`'s common knobs, for `modes` modes) with these
    /// departures. With every departure they are `MilpSettings::default()` but for the knobs.
    pub fn milp_settings(&self, pol: &PolSettings, modes: usize) -> MilpSettings {
        let mut s = pol.milp(modes);
        let ours = MilpSettings::default();
        let Formulation::Enumerated(mut e) = s.formulation.clone() else {
            return s;
        };
        let our_e = EnumeratedSettings::default();
        if self.has(Departure::StopMode) {
            e.stop_in_sequences = our_e.stop_in_sequences;
        }
        if self.has(Departure::CostSteps) {
            e.cost_from_now = our_e.cost_from_now;
        }
        if self.has(Departure::Circles) {
            e.exact_circles = our_e.exact_circles;
        }
        if self.has(Departure::Blocking) {
            s.move_blocks = ours.move_blocks.clone();
            e.one_switch_sequences = our_e.one_switch_sequences;
            e.candidates_per_robot = our_e.candidates_per_robot;
        }
        if self.has(Departure::ConflictRows) {
            e.pair_rows = PairRows::Conflicts;
        }
        if self.has(Departure::CostToGo) {
            s.terminal_distance_scale = ours.terminal_distance_scale;
            s.terminal_heading_scale = ours.terminal_heading_scale;
            e.tie_break = our_e.tie_break;
        }
        if self.has(Departure::StallRule) {
            s.jam_after_s = ours.jam_after_s;
            s.jam_back_off_s = ours.jam_back_off_s;
            s.jam_radius_m = ours.jam_radius_m;
        }
        if self.has(Departure::Margin) {
            s.margin_m = ours.margin_m;
        }
        if self.has(Departure::Polish) {
            e.polish = our_e.polish;
        }
        if self.has(Departure::AgentPaths) {
            s.agent_lookahead_s = ours.agent_lookahead_s;
            s.agent_cost_per_m = ours.agent_cost_per_m;
            s.agent_escape_s = ours.agent_escape_s;
            s.agent_escape_cost_per_m = ours.agent_escape_cost_per_m;
            s.agent_price_growth_mps = ours.agent_price_growth_mps;
        }
        s.formulation = Formulation::Enumerated(e);
        s
    }

    /// DVZ on the same search as the MILP with these departures: the same modes, sequences,
    /// cost-to-go and reference logic (collision handling is what differs).
    pub fn dvz_settings(&self, pol: &PolSettings, modes: usize) -> DvzSettings {
        let milp = self.milp_settings(pol, modes);
        let ours = DvzSettings::default();
        let e = match &milp.formulation {
            Formulation::Enumerated(e) => e.clone(),
            Formulation::Linearised(_) => EnumeratedSettings::default(),
        };
        DvzSettings {
            horizon: milp.horizon,
            move_blocks: milp.move_blocks.clone(),
            one_switch_sequences: e.one_switch_sequences,
            stop_in_sequences: e.stop_in_sequences,
            cost_from_now: e.cost_from_now,
            exact_arcs: e.exact_arcs,
            terminal_distance_scale: milp.distance_scale(),
            terminal_heading_scale: milp.terminal_heading_scale,
            time_limit_s: milp.time_limit_s,
            ..ours
        }
    }
}

/// What a method runs: a controller of the formulation crate by its spec, or a peer.
#[derive(Debug, Clone, PartialEq)]
pub enum Runs {
    /// A controller of `smpc-formulations` (our method, the paper's, its baselines).
    Spec(ControllerSpec),
    /// A peer of the comparison (local only).
    Peer(PeerSpec),
}

impl Runs {
    /// The controller's spec, for what takes one (the service): a peer has none.
    pub fn spec(&self) -> Result<&ControllerSpec> {
        match self {
            Runs::Spec(s) => Ok(s),
            Runs::Peer(p) => Err(peer_is_local(p.name())),
        }
    }

    /// Builds the controller.
    pub fn build(&self) -> Result<Box<dyn Controller>> {
        match self {
            Runs::Spec(s) => Ok(s.build()?),
            Runs::Peer(p) => p.build(),
        }
    }
}

fn peer_is_local(name: &str) -> Error {
    Error::invalid(
        "controller",
        format!("`{name}` is a peer of the comparisons: it runs in this process only (simulate, compare, bench), not through the service"),
    )
}

/// What one column of a table runs: a controller, the mode library and the stall rule it
/// runs with, and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// The column's label.
    pub label: String,
    /// The controller.
    pub controller: Runs,
    /// The mode library, or `None` for the scenario's own.
    pub modes: Option<ModePreset>,
    /// The stall rule (samples; 0: none), or `None` for the scenario's own.
    pub stall_samples: Option<u32>,
}

impl Method {
    /// `kind` as a table runs it: `pol` and `dvz` with `departures` (the paper's when none),
    /// `milp` and `fixed-facet` with `milp` settings, `greedy` as it is.
    pub fn new(
        kind: ControllerKind,
        departures: &Departures,
        pol: &PolSettings,
        milp: &MilpSettings,
    ) -> Result<Method> {
        let modes = departures.modes();
        let m = ModeLibrary::preset(modes, &Default::default()).len();
        let paper_like = |label: String, spec: ControllerSpec| Method {
            label,
            controller: Runs::Spec(spec),
            modes: Some(modes),
            stall_samples: Some(departures.stall_samples()),
        };
        let ours = |controller: Runs| Method {
            label: kind.as_str().to_string(),
            controller,
            modes: None,
            stall_samples: None,
        };
        let refuse = || {
            Err(Error::invalid(
                "departures",
                format!("apply to pol and dvz, not to {}", kind.as_str()),
            ))
        };
        Ok(match kind {
            ControllerKind::Pol if departures.is_empty() => {
                paper_like("pol".into(), ControllerSpec::Pol(pol.clone()))
            }
            ControllerKind::Pol => paper_like(
                departures.label("pol"),
                ControllerSpec::Milp(departures.milp_settings(pol, m)),
            ),
            ControllerKind::Dvz => paper_like(
                departures.label("dvz"),
                ControllerSpec::Dvz(departures.dvz_settings(pol, m)),
            ),
            _ if !departures.is_empty() => return refuse(),
            other => ours(runs(other, milp)),
        })
    }

    /// The scenario this method runs on: `base` with its modes and stall rule.
    pub fn scenario(&self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        if let Some(preset) = self.modes {
            s.modes = ModeLibrary::preset(preset, &s.robot);
        }
        if let Some(k) = self.stall_samples {
            s.reference.stall_samples = k;
        }
        s
    }
}

/// The `pol` settings that share `milp`'s common knobs (horizon, polygons, r_prx, solver,
/// budget), with the paper's reading of the rest.
pub fn pol_settings(milp: &MilpSettings) -> PolSettings {
    PolSettings {
        horizon: milp.horizon,
        n_pol: milp.n_pol,
        proximity_radius_m: milp.proximity_radius_m,
        solver: milp.solver,
        threads: milp.threads,
        group_threads: milp.group_threads,
        solver_log: milp.solver_log,
        time_limit_s: milp.time_limit_s,
        mip_rel_gap: milp.mip_rel_gap,
        exact_arcs: milp.formulation.enumerated().is_some_and(|e| e.exact_arcs),
        ..PolSettings::default()
    }
}

/// What a kind runs with the product's defaults elsewhere; `milp` settings apply to `milp`
/// and `fixed-facet`, their common knobs to `pol`, their horizon to `dvz`; the peers run
/// with their own defaults.
pub fn runs(kind: ControllerKind, milp: &MilpSettings) -> Runs {
    let spec = match kind {
        ControllerKind::Cbf => return Runs::Peer(PeerSpec::Cbf(CbfSettings::default())),
        ControllerKind::Orca => return Runs::Peer(PeerSpec::Orca(OrcaSettings::default())),
        ControllerKind::Dvz => ControllerSpec::Dvz(DvzSettings {
            horizon: milp.horizon,
            ..DvzSettings::default()
        }),
        ControllerKind::Greedy => ControllerSpec::Greedy(GreedySettings::default()),
        ControllerKind::Pol => ControllerSpec::Pol(pol_settings(milp)),
        ControllerKind::Milp => ControllerSpec::Milp(milp.clone()),
        ControllerKind::FixedFacet => ControllerSpec::FixedFacet(milp.clone()),
    };
    Runs::Spec(spec)
}

/// The controller spec of a kind (see [`runs`]); a peer has none (an error naming
/// `controller`).
pub fn controller_spec(kind: ControllerKind, milp: &MilpSettings) -> Result<ControllerSpec> {
    runs(kind, milp).spec().cloned()
}

/// Builds a controller (see [`runs`]).
pub fn make_controller(kind: ControllerKind, milp: &MilpSettings) -> Result<Box<dyn Controller>> {
    runs(kind, milp).build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_departure_is_our_method_and_none_is_the_papers() {
        let pol = PolSettings::default();
        assert_eq!(
            Departures::all().milp_settings(&pol, 6),
            MilpSettings::default()
        );
        assert_eq!(Departures::default().milp_settings(&pol, 3), pol.milp(3));
        let steps = Departures::steps();
        assert_eq!(steps.len(), DEPARTURES.len() + 1);
        assert!(steps[0].is_empty() && steps[DEPARTURES.len()] == Departures::all());
        // each step adds exactly one departure
        for w in steps.windows(2) {
            assert_eq!(w[1].0.len(), w[0].0.len() + 1);
            assert!(w[0].0.iter().all(|d| w[1].has(*d)));
        }
        let pol_method = Method::new(
            ControllerKind::Pol,
            &Departures::default(),
            &pol,
            &MilpSettings::default(),
        )
        .expect("pol");
        assert_eq!(pol_method.modes, Some(ModePreset::Paper));
        assert_eq!(pol_method.stall_samples, Some(0));
        assert_eq!(pol_method.controller.spec().expect("a spec").name(), "pol");
    }
}
