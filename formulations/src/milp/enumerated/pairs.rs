//! The robot pairs of the enumerated model: which candidates of a proximal pair clash, and
//! the rows that keep them apart (conflict rows, or position columns with facet binaries).

use super::keep::Keep;
use super::model::{Candidate, PairClashes, PairStep};
use super::sample::Sample;
use crate::geometry::polygon_value;
use crate::lp::{LinearModel, RowKind};
use crate::milp::settings::FacetStrategy;
use nalgebra::Vector2;

/// What each proximal pair keeps, in the order of `sample.pairs`.
pub(crate) fn pair_keeps(sample: &Sample<'_>) -> Vec<Keep> {
    sample
        .pairs
        .iter()
        .map(|&(i, j)| {
            Keep::new(
                sample.pair_rule,
                sample.horizon(),
                &sample.prepared.normals,
                sample.pair_radius_m,
                sample.now_pair[i] - sample.now_pair[j],
                |t| sample.nominal_pair(i, t) - sample.nominal_pair(j, t),
            )
        })
        .collect()
}

/// Per proximal pair, the candidates of robot j each candidate of robot i clashes with;
/// `None` out of time.
pub(crate) fn clashes(
    sample: &Sample<'_>,
    keeps: &[Keep],
    candidates: &[Vec<Candidate>],
    out_of_time: &dyn Fn() -> bool,
) -> Option<Vec<PairClashes>> {
    let normals = &sample.prepared.normals;
    let robot = &sample.problem.scene.robot;
    let mut out = Vec::with_capacity(sample.pairs.len());
    for (&(i, j), keep) in sample.pairs.iter().zip(keeps) {
        if out_of_time() {
            return None;
        }
        let clash = |ca: &Candidate, cb: &Candidate| {
            ca.poses
                .iter()
                .zip(&cb.poses)
                .enumerate()
                .any(|(t, (pa, pb))| {
                    !keep.holds(normals, t, robot.pair_centre(pa) - robot.pair_centre(pb))
                })
        };
        let mut of_first: Vec<Vec<usize>> = Vec::with_capacity(candidates[i].len());
        for (a, ca) in candidates[i].iter().enumerate() {
            if a % 16 == 15 && out_of_time() {
                return None;
            }
            of_first.push(
                (0..candidates[j].len())
                    .filter(|&b| clash(ca, &candidates[j][b]))
                    .collect(),
            );
        }
        out.push(PairClashes {
            robots: (i, j),
            of_first,
        });
    }
    Some(out)
}

/// One set-packing row per candidate a of robot i that clashes with some candidate of j:
/// lambda_{i,a} + sum of the clashing lambda_{j,b} <= 1.
pub(crate) fn conflict_rows(lp: &mut LinearModel, clashes: &[PairClashes], columns: &[Vec<usize>]) {
    for pc in clashes {
        let (i, j) = pc.robots;
        for (a, bs) in pc.of_first.iter().enumerate() {
            if !bs.is_empty() {
                let mut terms = vec![(columns[i][a], 1.0)];
                terms.extend(bs.iter().map(|&b| (columns[j][b], 1.0)));
                lp.add_row(RowKind::RobotPair, terms, f64::NEG_INFINITY, 1.0);
            }
        }
    }
}

/// Position columns of the paired robots (their pair discs' centres), p_{i,t} - sum_s
/// lambda_{i,s} p_{i,s,t} = 0, per robot and step (x, y); `None` for robots in no pair.
pub(crate) fn position_columns(
    lp: &mut LinearModel,
    sample: &Sample<'_>,
    candidates: &[Vec<Candidate>],
    columns: &[Vec<usize>],
) -> Vec<Option<Vec<[usize; 2]>>> {
    let n = sample.problem.robots();
    let robot = &sample.problem.scene.robot;
    let mut out: Vec<Option<Vec<[usize; 2]>>> = vec![None; n];
    for i in (0..n).filter(|&i| sample.paired[i]) {
        let cols = (0..sample.horizon())
            .map(|t| {
                [0, 1].map(|axis| {
                    let coord = |c: &Candidate| {
                        let q = robot.pair_centre(&c.poses[t]);
                        if axis == 0 {
                            q.x_m
                        } else {
                            q.y_m
                        }
                    };
                    let (lo, hi) = extremes(candidates[i].iter().map(coord));
                    let col = lp.add_column(lo, hi, false, 0.0);
                    let mut terms = vec![(col, 1.0)];
                    terms.extend(
                        candidates[i]
                            .iter()
                            .zip(&columns[i])
                            .map(|(c, &l)| (l, -coord(c))),
                    );
                    lp.add_row(RowKind::RobotPair, terms, 0.0, 0.0);
                    col
                })
            })
            .collect();
        out[i] = Some(cols);
    }
    out
}

/// The pair polygons (14) on the position columns: per pair and step, the facets that some
/// candidates can clear, each a big-M row with its own tight M and a binary (a plain row when
/// only one facet is left), and at least one binary set.
pub(crate) fn facet_rows(
    lp: &mut LinearModel,
    sample: &Sample<'_>,
    keeps: &[Keep],
    candidates: &[Vec<Candidate>],
    positions: &[Option<Vec<[usize; 2]>>],
) -> Vec<PairStep> {
    let mut pair_steps = Vec::new();
    let robot = &sample.problem.scene.robot;
    for (&(i, j), keep) in sample.pairs.iter().zip(keeps) {
        let (Some(ci), Some(cj)) = (&positions[i], &positions[j]) else {
            continue;
        };
        for t in 0..sample.horizon() {
            // extreme values of h . (p_i - p_j) over the candidates
            let range = |h: &Vector2<f64>| {
                let proj = |c: &Candidate| {
                    let q = robot.pair_centre(&c.poses[t]);
                    h.x * q.x_m + h.y * q.y_m
                };
                let (ilo, ihi) = extremes(candidates[i].iter().map(proj));
                let (jlo, jhi) = extremes(candidates[j].iter().map(proj));
                (ilo - jhi, ihi - jlo)
            };
            let Some((facets, r_eff)) = step_facets(sample, keep, i, j, t, &range) else {
                continue;
            };
            let kept = facet_step_rows(
                lp,
                &sample.prepared.normals,
                &facets,
                r_eff,
                &range,
                [ci[t], cj[t]],
            );
            pair_steps.push(PairStep {
                robots: (i, j),
                step: t + 1,
                facets: kept,
                radius_m: r_eff,
            });
        }
    }
    pair_steps
}

/// How far below what a pair keeps standing still its floored radius lies (m): far below any
/// distance that matters, far above the rounding of a projection.
const FLOOR_SLACK_M: f64 = 1e-9;

/// The facets pair (i, j) needs rows for at step `t` and the radius they must clear; `None`
/// when one facet holds for every pair of candidates.
fn step_facets(
    sample: &Sample<'_>,
    keep: &Keep,
    i: usize,
    j: usize,
    t: usize,
    range: &dyn Fn(&Vector2<f64>) -> (f64, f64),
) -> Option<(Vec<usize>, f64)> {
    let normals = &sample.prepared.normals;
    match sample.prepared.facets() {
        FacetStrategy::Disjunctive => {
            let best_now = polygon_value(normals, &(sample.now_pair[i] - sample.now_pair[j]));
            // the floor a hair below what standing still keeps, so that the rounding of the
            // candidates' projections cannot drop the facet that standing still clears
            let r_eff = sample.pair_radius_m.min(best_now - FLOOR_SLACK_M);
            if normals.iter().any(|h| range(h).0 >= r_eff) {
                return None;
            }
            let f: Vec<usize> = (0..normals.len())
                .filter(|&k| range(&normals[k]).1 >= r_eff)
                .collect();
            Some((f, r_eff))
        }
        FacetStrategy::Fixed => {
            // the facet of (14b) the clash test used
            let (k, r_eff) = keep.fixed_facet(t)?;
            (range(&normals[k]).0 < r_eff).then(|| (vec![k], r_eff))
        }
    }
}

/// The rows of one pair step over the position columns `[p_i, p_j]`; the facets kept, each
/// with its binary (or `None` for a plain row).
fn facet_step_rows(
    lp: &mut LinearModel,
    normals: &[Vector2<f64>],
    facets: &[usize],
    r_eff: f64,
    range: &dyn Fn(&Vector2<f64>) -> (f64, f64),
    [pi, pj]: [[usize; 2]; 2],
) -> Vec<(usize, Option<usize>)> {
    let single = facets.len() == 1;
    let mut kept = Vec::new();
    let mut binaries = Vec::new();
    for &k in facets {
        let h = normals[k];
        let terms = vec![(pi[0], h.x), (pi[1], h.y), (pj[0], -h.x), (pj[1], -h.y)];
        if single {
            lp.add_row(RowKind::RobotPair, terms, r_eff, f64::INFINITY);
            kept.push((k, None));
        } else {
            // h . d >= r_eff - M (1 - z), M = r_eff - (smallest h . d)
            let big_m = r_eff - range(&h).0;
            let z = lp.add_binary();
            binaries.push((z, 1.0));
            let mut terms = terms;
            terms.push((z, -big_m));
            lp.add_row(RowKind::RobotPair, terms, r_eff - big_m, f64::INFINITY);
            kept.push((k, Some(z)));
        }
    }
    if !single {
        lp.add_row(RowKind::Disjunction, binaries, 1.0, f64::INFINITY);
    }
    kept
}

/// The smallest and the largest of `values`.
pub(crate) fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}
