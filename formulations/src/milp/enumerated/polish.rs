//! Best responses after a solve: each robot in turn takes its cheapest candidate that clashes
//! with no other robot's choice, until none improves (`docs/decisions.md`, "Polish": a
//! solver stopped at its relative gap can leave a robot with a small gain standing).

use super::model::SequenceModel;
use super::start::{compatible, in_cost_order, FEASIBLE};

/// Rounds of best responses at most (each change lowers the objective, so the rounds end
/// by themselves; this bounds the time).
const MAX_ROUNDS: usize = 100;

/// Improves `chosen` (one candidate per robot, feasible) by best responses; returns true
/// when it changed. Every change lowers the objective and the result is feasible.
pub fn polish(model: &SequenceModel, chosen: &mut [usize]) -> bool {
    let by_cost: Vec<Vec<usize>> = model.candidates.iter().map(|c| in_cost_order(c)).collect();
    let before = chosen.to_vec();
    for _ in 0..MAX_ROUNDS {
        let mut improved = false;
        for i in 0..model.robots {
            if let Some(a) = best_response(model, chosen, &by_cost[i], i) {
                chosen[i] = a;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    if chosen == before.as_slice() {
        return false;
    }
    if model.lp.max_violation(&model.assignment(chosen)) > FEASIBLE {
        chosen.copy_from_slice(&before);
        return false;
    }
    true
}

/// Robot `i`'s cheapest candidate (of `by_cost`, its candidates cheapest first) that is
/// cheaper than its choice and clashes with no other robot's choice.
fn best_response(
    model: &SequenceModel,
    chosen: &[usize],
    by_cost: &[usize],
    i: usize,
) -> Option<usize> {
    let costs = &model.candidates[i];
    let current = costs[chosen[i]].cost();
    let others: Vec<Option<usize>> = chosen
        .iter()
        .enumerate()
        .map(|(j, &c)| (j != i).then_some(c))
        .collect();
    by_cost
        .iter()
        .copied()
        .take_while(|&a| costs[a].cost() < current)
        .find(|&a| compatible(model, &others, i, a))
}
