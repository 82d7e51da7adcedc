//! The controller interface shared by the simulator and the service.

use crate::error::Result;
use crate::problem::Problem;
use crate::report::Plan;

/// A controller: one sample's problem in, one mode per robot (with its horizon plan and a
/// report) out. Implementations keep their warm-start state between calls.
pub trait Controller: Send {
    /// Short name (`greedy`, `milp`, `fixed-facet`, ...).
    fn name(&self) -> &str;
    /// Plans for one sample. Errors only for unusable input; a failed solve is a status.
    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan>;
    /// [`Controller::plan`], done by `stop_at` (a service's request deadline): a controller
    /// that cannot finish in time answers its safe fallback and says so. By default the
    /// controller's own budget is all it keeps to.
    fn plan_until(&mut self, problem: &Problem<'_>, stop_at: std::time::Instant) -> Result<Plan> {
        let _ = stop_at;
        self.plan(problem)
    }
    /// Forgets warm-start state (e.g. after the plant was reset).
    fn reset(&mut self) {}
    /// The warm-start state to hand a stateless client: the last plan's mode sequences.
    fn warm_state(&self) -> Option<Vec<Vec<usize>>> {
        None
    }
    /// Restores warm-start state handed back by a stateless client.
    fn set_warm_state(&mut self, _state: Option<Vec<Vec<usize>>>) {}
}

/// A controller and its settings, by name: what a scenario, a CLI flag or an HTTP request
/// asks for. `{"kind": "milp", "horizon": 5, ...}`; every setting has its default.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControllerSpec {
    /// The MILP switching MPC (disjunctive facets).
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
    /// The controller's name (`milp`, `fixed-facet`, `dvz`, `greedy`).
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::Milp(_) => "milp",
            ControllerSpec::FixedFacet(_) => "fixed-facet",
            ControllerSpec::Dvz(_) => "dvz",
            ControllerSpec::Greedy(_) => "greedy",
        }
    }

    /// The settings with the facet strategy the kind implies.
    pub fn normalised(&self) -> ControllerSpec {
        use crate::milp::FacetStrategy;
        match self {
            ControllerSpec::Milp(s) => ControllerSpec::Milp(crate::milp::MilpSettings {
                facets: FacetStrategy::Disjunctive,
                ..s.clone()
            }),
            ControllerSpec::FixedFacet(s) => {
                ControllerSpec::FixedFacet(crate::milp::MilpSettings {
                    facets: FacetStrategy::Fixed,
                    ..s.clone()
                })
            }
            other => other.clone(),
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        match self {
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => s.validate(),
            ControllerSpec::Dvz(s) => s.validate(),
            ControllerSpec::Greedy(s) => s.validate(),
        }
    }

    /// Builds the controller.
    pub fn build(&self) -> Result<Box<dyn Controller>> {
        Ok(match self.normalised() {
            ControllerSpec::Milp(s) | ControllerSpec::FixedFacet(s) => {
                Box::new(crate::mpc::MilpController::new(s)?)
            }
            ControllerSpec::Dvz(s) => Box::new(crate::dvz::DvzController::new(s)?),
            ControllerSpec::Greedy(s) => Box::new(crate::greedy::GreedyController::new(s)?),
        })
    }
}
