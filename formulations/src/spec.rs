//! A controller and its settings by name ([`ControllerSpec`]): what a scenario, a flag or an
//! HTTP request asks for, and the one place that builds every controller.

use crate::checked::{Checked, Settings};
use crate::controller::Controller;
use crate::error::Result;
use crate::problem::Scene;

/// A controller and its settings, by name: what a scenario, a CLI flag or an HTTP request
/// asks for. `{"kind": "milp", "horizon": 5, ...}`; every setting has its default.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControllerSpec {
    /// The paper's method as published.
    Pol(crate::milp::PolSettings),
    /// The MILP switching MPC (disjunctive facets), our method.
    Milp(crate::milp::MilpSettings),
    /// The paper's one-facet variant of the MILP.
    FixedFacet(crate::milp::MilpSettings),
    /// The DVZ baseline.
    Dvz(crate::dvz::DvzSettings),
    /// The one-step greedy baseline.
    Greedy(crate::greedy::GreedySettings),
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec::Milp(crate::milp::MilpSettings::default())
    }
}

impl ControllerSpec {
    /// The controller's name (`pol`, `milp`, `fixed-facet`, `dvz`, `greedy`).
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::Pol(_) => "pol",
            ControllerSpec::Milp(_) => "milp",
            ControllerSpec::FixedFacet(_) => "fixed-facet",
            ControllerSpec::Dvz(_) => "dvz",
            ControllerSpec::Greedy(_) => "greedy",
        }
    }

    /// The MILP settings in force for a scene of `modes` modes, for the MILP controllers.
    pub fn milp_settings(&self, modes: usize) -> Option<crate::milp::MilpSettings> {
        match self {
            ControllerSpec::Pol(s) => Some(s.milp(modes)),
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => Some(s.clone()),
            ControllerSpec::Dvz(_) | ControllerSpec::Greedy(_) => None,
        }
    }

    /// Builds the controller, the settings checked (refused with the first bad field).
    pub fn build(&self) -> Result<Box<dyn Controller>> {
        Ok(self.clone().checked()?.build())
    }
}

impl Settings for ControllerSpec {
    /// Checks the settings of the kind.
    fn validate(&self) -> Result<()> {
        match self {
            ControllerSpec::Pol(s) => s.validate(),
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => s.validate(),
            ControllerSpec::Dvz(s) => s.validate(),
            ControllerSpec::Greedy(s) => s.validate(),
        }
    }

    /// Checks what the kind's settings need of the scene.
    fn fits(&self, scene: &Scene) -> Result<()> {
        match self {
            ControllerSpec::Pol(s) => s.fits(scene),
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => s.fits(scene),
            ControllerSpec::Dvz(s) => s.fits(scene),
            ControllerSpec::Greedy(s) => s.fits(scene),
        }
    }
}

impl Checked<ControllerSpec> {
    /// The same controller solving every call on one thread (`group_threads` 1), as a
    /// service whose cores are shared by fleets runs it.
    pub fn on_one_thread(&self) -> Self {
        let mut spec = (**self).clone();
        match &mut spec {
            ControllerSpec::Pol(s) => s.group_threads = 1,
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => s.group_threads = 1,
            ControllerSpec::Dvz(_) | ControllerSpec::Greedy(_) => {}
        }
        Checked::derived(spec)
    }

    /// Builds the controller; its settings are not checked again.
    pub fn build(&self) -> Box<dyn Controller> {
        use crate::dvz::DvzController;
        use crate::greedy::GreedyController;
        use crate::milp::{FacetStrategy, MilpController};
        match (**self).clone() {
            ControllerSpec::Pol(s) => {
                Box::new(MilpController::pol_from_checked(Checked::derived(s)))
            }
            ControllerSpec::Milp(s) => Box::new(MilpController::from_checked(
                Checked::derived(s),
                FacetStrategy::Disjunctive,
            )),
            ControllerSpec::FixedFacet(s) => Box::new(MilpController::from_checked(
                Checked::derived(s),
                FacetStrategy::Fixed,
            )),
            ControllerSpec::Dvz(s) => Box::new(DvzController::from_checked(Checked::derived(s))),
            ControllerSpec::Greedy(s) => {
                Box::new(GreedyController::from_checked(Checked::derived(s)))
            }
        }
    }
}
