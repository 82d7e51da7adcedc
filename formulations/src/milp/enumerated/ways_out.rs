//! What a paired robot's shortlist keeps beyond its cheapest candidates: the moves that
//! need no other robot, or only a neighbour's own wish, to give way (`docs/decisions.md`,
//! "Ways out of a standoff").

use super::keep::Keep;
use super::model::Candidate;
use super::sample::Sample;
use super::start::cheapest_index;
use crate::model::Point;

/// Per robot in a pair, the pair-disc centres along its cheapest candidate (its wish), when
/// it has one (only partners' wishes are read).
pub(crate) fn wishes(
    sample: &Sample<'_>,
    candidates: &[Vec<Candidate>],
) -> Vec<Option<Vec<Point>>> {
    let robot = &sample.problem.scene.robot;
    candidates
        .iter()
        .zip(&sample.paired)
        .map(|(cands, &paired)| {
            let best = cands.get(cheapest_index(cands)).filter(|_| paired)?;
            Some(best.poses.iter().map(|p| robot.pair_centre(p)).collect())
        })
        .collect()
}

/// Marks, among robot `i`'s candidates `sorted` (in cost order), per first mode the cheapest
/// that keeps clear of every neighbour standing where it is, and per neighbour the cheapest
/// that keeps clear of that neighbour moving along its wish.
pub(crate) fn ways_out(
    sample: &Sample<'_>,
    keeps: &[Keep],
    i: usize,
    sorted: &[Candidate],
    wishes: &[Option<Vec<Point>>],
) -> Vec<bool> {
    let mut also = vec![false; sorted.len()];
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
    // a few modes: short lists beat hashing
    let first_mode = |c: &Candidate| c.sequence.first().copied();
    let mut first_modes: Vec<Option<usize>> = Vec::new();
    for c in sorted {
        if !first_modes.contains(&first_mode(c)) {
            first_modes.push(first_mode(c));
        }
    }
    let mut cleared: Vec<Option<usize>> = Vec::new();
    for (k, c) in sorted.iter().enumerate() {
        if cleared.len() == first_modes.len() {
            break;
        }
        let standing_clear = || {
            neighbours
                .iter()
                .all(|&(j, sign, keep)| clears(sample, keep, sign, c, |_| sample.now_pair[j]))
        };
        if !cleared.contains(&first_mode(c)) && standing_clear() {
            cleared.push(first_mode(c));
            also[k] = true;
        }
    }
    for &(j, sign, keep) in &neighbours {
        let Some(wish) = &wishes[j] else { continue };
        if let Some(k) = sorted
            .iter()
            .position(|c| clears(sample, keep, sign, c, |t| wish[t]))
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
