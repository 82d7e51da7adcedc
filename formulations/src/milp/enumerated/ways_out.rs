//! What a paired robot's shortlist keeps beyond its cheapest candidates: the moves that
//! need no other robot, or only a neighbour's own wish, to give way (`docs/decisions.md`,
//! "Ways out of a standoff").

use super::keep::Keep;
use super::model::Candidate;
use super::sample::Sample;
use crate::model::Point;

/// Per robot, the pair-disc centres along its cheapest candidate (its wish), when it has one.
pub(crate) fn wishes(
    sample: &Sample<'_>,
    candidates: &[Vec<Candidate>],
) -> Vec<Option<Vec<Point>>> {
    let robot = &sample.problem.scene.robot;
    candidates
        .iter()
        .map(|cands| {
            let best = cands.iter().min_by(|a, b| a.cost().total_cmp(&b.cost()))?;
            Some(best.poses.iter().map(|p| robot.pair_centre(p)).collect())
        })
        .collect()
}

/// Marks, among robot `i`'s candidates `all`, per first mode the cheapest that keeps clear
/// of every neighbour standing where it is, and per neighbour the cheapest that keeps clear
/// of that neighbour moving along its wish.
pub(crate) fn ways_out(
    sample: &Sample<'_>,
    keeps: &[Keep],
    i: usize,
    all: &[Candidate],
    wishes: &[Option<Vec<Point>>],
) -> Vec<bool> {
    let mut also = vec![false; all.len()];
    let order = super::start::in_cost_order(all);
    let neighbours: Vec<(usize, f64, &Keep)> = sample
        .pairs
        .iter()
        .zip(keeps)
        .filter_map(|(&(a, b), keep)| match (a == i, b == i) {
            (true, _) => Some((b, 1.0, keep)),
            (_, true) => Some((a, -1.0, keep)),
            _ => None,
        })
        .collect();
    let mut first_modes = std::collections::HashSet::new();
    for &k in &order {
        let first = all[k].sequence.first().copied();
        let standing_clear = || {
            neighbours
                .iter()
                .all(|&(j, sign, keep)| clears(sample, keep, sign, &all[k], |_| sample.now_pair[j]))
        };
        if !first_modes.contains(&first) && standing_clear() {
            first_modes.insert(first);
            also[k] = true;
        }
    }
    for &(j, sign, keep) in &neighbours {
        let Some(wish) = &wishes[j] else { continue };
        if let Some(&k) = order
            .iter()
            .find(|&&k| clears(sample, keep, sign, &all[k], |t| wish[t]))
        {
            also[k] = true;
        }
    }
    also
}

/// True when candidate `c` keeps what `keep` asks of its pair from the other robot's pair
/// disc at `other(t)` at every step (`sign`: 1 when the candidate's robot is the pair's
/// first, -1 when it is the second).
fn clears(
    sample: &Sample<'_>,
    keep: &Keep,
    sign: f64,
    c: &Candidate,
    other: impl Fn(usize) -> Point,
) -> bool {
    let normals = &sample.prepared.normals;
    let robot = &sample.problem.scene.robot;
    c.poses.iter().enumerate().all(|(t, p)| {
        let d = robot.pair_centre(p) - other(t);
        keep.holds(normals, t, d * sign)
    })
}
