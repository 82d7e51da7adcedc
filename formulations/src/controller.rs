//! The controller interface shared by the simulator and the service.

use crate::deadline::Deadline;
use crate::error::Result;
use crate::problem::Problem;
use crate::report::Plan;
use crate::solve::record::ModelSink;
use std::sync::Arc;

/// A controller: one sample's problem in, one mode per robot (with its horizon plan and a
/// report) out. Implementations keep their warm-start state between calls.
pub trait Controller: Send {
    /// Short name (`greedy`, `milp`, `fixed-facet`, ...).
    fn name(&self) -> &str;
    /// Plans for one sample. Errors only for unusable input; a failed solve is a status.
    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan>;
    /// [`Controller::plan`], done by `deadline` (a service's request deadline, or a cancel):
    /// a controller that cannot finish in time answers its safe fallback and says so. By
    /// default the controller's own budget is all it keeps to.
    fn plan_until(&mut self, problem: &Problem<'_>, deadline: &Deadline) -> Result<Plan> {
        let _ = deadline;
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
    /// From now on hands every model this controller gives its solver, with the outcome,
    /// to `sink`; false for a controller that solves no model.
    fn record_models(&mut self, sink: Arc<dyn ModelSink>) -> bool {
        let _ = sink;
        false
    }
}
