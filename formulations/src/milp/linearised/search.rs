//! The search over a linearised model's mode assignments before the MILP solver
//! (`docs/formulation.md`, section 6, "Assignments searched before the solver").
//!
//! Each robot's assignments are evaluated on its own rows (modes^blocks, 216 under the
//! default modes and blocks) and ranked; the sum of the robots' own optima bounds the model
//! below, because the rows robot pairs share only take points away. When the robots' own
//! optima keep the shared rows that bound is attained: the model's optimum. Otherwise the
//! robots are planned in turn (a feasible point) and the joint scan looks for a cheaper one,
//! proving the best it ends with optimal unless the clock stops it.

use super::assignments::Search;
use super::joint_scan::best_joint;
use super::model::LinearisedModel;
use crate::deadline::Deadline;
use crate::sequences::sequence_count;
use crate::solve::FEASIBLE;

/// What the search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Searched {
    /// Every column's value at the point found.
    pub values: Vec<f64>,
    /// Its objective.
    pub objective: f64,
    /// True when it is the model's optimum.
    pub optimal: bool,
    /// How it was found.
    pub by: FoundBy,
}

/// How the search found its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FoundBy {
    /// The robots' own optima keep the shared rows: the bound is attained.
    OwnOptima,
    /// The robots planned in turn, then improved (or proved best) by the joint scan.
    Scan {
        /// The scan found a point cheaper than the robots planned in turn.
        improved: bool,
    },
    /// The robots planned in turn; the scan ran out of time (not known optimal).
    InTurn,
}

/// Searches `model` robot by robot when each robot has at most `max_assignments` and its
/// free columns follow the rules above; `None` when it cannot (too many assignments, another
/// shape), when some robot has no feasible assignment on its own rows, or when `stop_at`
/// passes before every robot's own assignments are ranked.
pub fn search(
    model: &LinearisedModel,
    max_assignments: usize,
    stop_at: Option<&Deadline>,
) -> Option<Searched> {
    let count = sequence_count(model.modes, model.blocks()).filter(|&c| c <= max_assignments)?;
    let late = || stop_at.is_some_and(Deadline::passed);
    if model.modes == 0 || late() {
        return None;
    }
    let s = Search::of(model)?;
    if late() {
        return None;
    }
    let own: Vec<Vec<(f64, usize)>> = (0..model.robots)
        .map(|i| s.ranked(i, count, stop_at))
        .collect::<Option<_>>()?;
    let cheapest: Vec<usize> = own
        .iter()
        .map(|r| r.first().map(|c| c.1))
        .collect::<Option<_>>()?;
    let mut x = s.assigned(&cheapest);
    let mut by = FoundBy::OwnOptima;
    if !s.shared_rows_hold(&x) {
        by = FoundBy::InTurn;
        x = s.in_turn(&own, stop_at);
        let scanned = best_joint(&s, &own, model.lp.objective(&x), stop_at);
        if let Some(best) = scanned {
            by = FoundBy::Scan {
                improved: best.is_some(),
            };
            if let Some(assignment) = best {
                x = s.assigned(&assignment);
            }
        }
    }
    let lp = &model.lp;
    lp.is_feasible(&x, FEASIBLE).then(|| Searched {
        objective: lp.objective(&x),
        values: x,
        optimal: by != FoundBy::InTurn,
        by,
    })
}
