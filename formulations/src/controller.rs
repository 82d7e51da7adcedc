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
    /// Forgets warm-start state (e.g. after the plant was reset).
    fn reset(&mut self) {}
}
