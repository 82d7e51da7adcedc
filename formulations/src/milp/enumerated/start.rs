//! The shortlist of a robot's candidates and the MIP start of the enumerated model: every
//! robot's cheapest, else prioritised planning, else the previous plan, else all-stop.

use super::model::{Candidate, SequenceModel};
use crate::modes::STOP;

/// The index of the cheapest of `candidates` (0 when there are none).
pub(crate) fn cheapest_index(candidates: &[Candidate]) -> usize {
    (0..candidates.len())
        .min_by(|&a, &b| candidates[a].cost().total_cmp(&candidates[b].cost()))
        .unwrap_or(0)
}

/// The largest row violation of a point taken as feasible.
pub(crate) const FEASIBLE: f64 = 1e-9;

/// The indices of `candidates`, cheapest first.
pub(crate) fn in_cost_order(candidates: &[Candidate]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..candidates.len()).collect();
    idx.sort_unstable_by(|&a, &b| candidates[a].cost().total_cmp(&candidates[b].cost()));
    idx
}

/// The MIP start: the cheapest candidate of every robot when that is feasible (then it is the
/// optimum), else the shifted previous plan, else all-stop (always feasible).
pub(crate) fn start_values(
    model: &SequenceModel,
    previous: Option<&[Vec<usize>]>,
) -> (Vec<f64>, bool) {
    let cheapest: Vec<usize> = model.candidates.iter().map(|c| cheapest_index(c)).collect();
    let find = |i: usize, seq: &[usize]| model.candidates[i].iter().position(|c| c.sequence == seq);
    let previous_choice: Option<Vec<usize>> =
        previous.and_then(|p| p.iter().enumerate().map(|(i, s)| find(i, s)).collect());
    let stop: Option<Vec<usize>> = (0..model.robots)
        .map(|i| {
            if model.candidates[i].len() == 1 {
                Some(0)
            } else {
                find(i, &vec![STOP; model.horizon])
            }
        })
        .collect();
    let repaired = prioritised(model, &cheapest);
    for (k, choice) in [Some(cheapest), repaired, previous_choice, stop]
        .into_iter()
        .enumerate()
    {
        let Some(choice) = choice else { continue };
        let x = model.assignment(&choice);
        if model.lp.max_violation(&x) <= FEASIBLE {
            return (x, k == 0);
        }
    }
    (model.assignment(&vec![0; model.robots]), false)
}

/// Of `sorted` (candidates in cost order), the `limit` cheapest, and for a robot in a pair
/// (`limit` > 1) also the cheapest of every first mode (so that every way of starting stays
/// open), those marked in `also`, all-stop and the shifted previous plan. In cost order.
pub(crate) fn shortlist(
    sorted: Vec<Candidate>,
    also: &[bool],
    limit: usize,
    stop: &[usize],
    previous: Option<&[usize]>,
) -> Vec<Candidate> {
    if limit <= 1 {
        return sorted.into_iter().take(1).collect();
    }
    // a few modes: a short list beats hashing
    let mut first_modes_seen: Vec<Option<usize>> = Vec::new();
    let mut keep = Vec::with_capacity(limit + 8);
    for (k, (c, &also)) in sorted.into_iter().zip(also).enumerate() {
        let first = c.sequence.first().copied();
        let new_first_mode = !first_modes_seen.contains(&first);
        if new_first_mode {
            first_modes_seen.push(first);
        }
        let wanted = k < limit
            || new_first_mode
            || also
            || c.sequence == stop
            || previous == Some(c.sequence.as_slice());
        if wanted {
            keep.push(c);
        }
    }
    keep
}

/// True when candidate `a` of robot `i` clashes with no robot's choice in `choice`
/// (robots marked `None` are not placed yet).
pub(crate) fn compatible(
    model: &SequenceModel,
    choice: &[Option<usize>],
    i: usize,
    a: usize,
) -> bool {
    model.clashes.iter().all(|pc| {
        let (p, q) = pc.robots;
        if p == i {
            choice[q].is_none_or(|b| !pc.of_first[a].contains(&b))
        } else if q == i {
            choice[p].is_none_or(|b| !pc.of_first[b].contains(&a))
        } else {
            true
        }
    })
}

/// Prioritised planning: robots in order of how much they lose by giving way (the gap
/// between their two cheapest candidates, largest first) each take their cheapest candidate
/// compatible with those placed before. A feasible MIP start, usually within a few percent
/// of the optimum; `None` when some robot finds nothing compatible.
fn prioritised(model: &SequenceModel, cheapest: &[usize]) -> Option<Vec<usize>> {
    let n = model.robots;
    let by_cost: Vec<Vec<usize>> = model.candidates.iter().map(|c| in_cost_order(c)).collect();
    let regret = |i: usize| -> f64 {
        let c = &model.candidates[i];
        match by_cost[i].as_slice() {
            [a, b, ..] => c[*b].cost() - c[*a].cost(),
            _ => f64::INFINITY,
        }
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| regret(b).total_cmp(&regret(a)));
    let mut choice: Vec<Option<usize>> = vec![None; n];
    for &i in &order {
        let first_fit = by_cost[i]
            .iter()
            .copied()
            .find(|&a| compatible(model, &choice, i, a))?;
        choice[i] = Some(first_fit);
    }
    let choice: Vec<usize> = choice.into_iter().map(|c| c.unwrap_or(0)).collect();
    (choice != cheapest).then_some(choice)
}
