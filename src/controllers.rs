//! The controllers the application can run, by name.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use smpc_formulations::controller::Controller;
use smpc_formulations::dvz::DvzSettings;
use smpc_formulations::greedy::GreedySettings;
use smpc_formulations::milp::MilpSettings;
use smpc_formulations::spec::ControllerSpec;

/// A controller name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's deformable-virtual-zone baseline.
    Dvz,
    /// One-step look-ahead baseline.
    Greedy,
    /// The MILP switching MPC with disjunctive facets.
    Milp,
    /// The paper's one-facet-per-pair variant of the MILP.
    FixedFacet,
}

impl ControllerKind {
    /// The name used on the command line and in files.
    pub fn as_str(&self) -> &'static str {
        match self {
            ControllerKind::Dvz => "dvz",
            ControllerKind::Greedy => "greedy",
            ControllerKind::Milp => "milp",
            ControllerKind::FixedFacet => "fixed-facet",
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "dvz" => Ok(Self::Dvz),
            "greedy" => Ok(Self::Greedy),
            "milp" => Ok(Self::Milp),
            "fixed-facet" => Ok(Self::FixedFacet),
            other => Err(Error::invalid(
                "controller",
                format!("unknown controller `{other}` (expected dvz, greedy, milp or fixed-facet)"),
            )),
        }
    }
}

impl ControllerKind {
    /// True for the controllers that solve a MILP (and so take a solver).
    pub fn is_milp(&self) -> bool {
        matches!(self, ControllerKind::Milp | ControllerKind::FixedFacet)
    }
}

/// The controller spec of a kind; `milp` settings apply to `milp` and `fixed-facet`, and
/// their horizon to `dvz` too.
pub fn controller_spec(kind: ControllerKind, milp: &MilpSettings) -> ControllerSpec {
    match kind {
        ControllerKind::Dvz => ControllerSpec::Dvz(DvzSettings {
            horizon: milp.horizon,
            ..DvzSettings::default()
        }),
        ControllerKind::Greedy => ControllerSpec::Greedy(GreedySettings::default()),
        ControllerKind::Milp => ControllerSpec::Milp(milp.clone()),
        ControllerKind::FixedFacet => ControllerSpec::FixedFacet(milp.clone()),
    }
}

/// Builds a controller (see [`controller_spec`]).
pub fn make_controller(kind: ControllerKind, milp: &MilpSettings) -> Result<Box<dyn Controller>> {
    Ok(controller_spec(kind, milp).build()?)
}
