//! The exact optimum of a linearised model of a few robots: the robots' own feasible
//! assignments combined depth first in the order of their own costs, each robot tested on
//! the rows it shares with the robots placed before it, and a branch cut as soon as its own
//! costs plus the cheapest of the robots still to place reach the best found
//! (`docs/formulation.md`, section 6, "Assignments searched before the solver").
//!
//! The shared rows are facet rows (two robots' positions and one facet binary) and the
//! disjunctions over those binaries. A facet row's activity is one part per robot, so each
//! robot's part is tabled once per assignment and a pair is tested with a few additions.

use super::assignments::{Rule, Search};
use crate::deadline::Deadline;
use crate::solve::FEASIBLE;
use std::collections::HashMap;

/// Nodes visited between two looks at the clock.
const NODES_PER_CLOCK_CHECK: usize = 256;

/// A facet row shared by a pair: it holds with its binary at 1 when the two robots' parts
/// plus `coef` reach `lower`.
struct Facet {
    /// Index of its binary among the pair's binaries.
    binary: usize,
    row: usize,
    coef: f64,
    lower: f64,
}

/// A disjunction over a pair's binaries: sum of coef over the binaries at 1 >= lower.
struct Disjunction {
    terms: Vec<(usize, f64)>,
    lower: f64,
}

/// The rows robots `first` < `second` share.
struct Pair {
    first: usize,
    second: usize,
    facets: Vec<Facet>,
    disjunctions: Vec<Disjunction>,
    binaries: usize,
}

impl Pair {
    /// True when the rows hold for the parts `a` (of `first`) and `b` (of `second`), each
    /// binary at 1 where its rows allow; `at_one` is scratch.
    fn holds(&self, a: &[f64], b: &[f64], at_one: &mut Vec<bool>) -> bool {
        at_one.clear();
        at_one.resize(self.binaries, true);
        for (k, f) in self.facets.iter().enumerate() {
            if a[k] + b[k] + f.coef < f.lower - FEASIBLE {
                at_one[f.binary] = false;
            }
        }
        self.disjunctions.iter().all(|d| {
            let sum: f64 = d.terms.iter().filter(|t| at_one[t.0]).map(|t| t.1).sum();
            sum >= d.lower - FEASIBLE
        })
    }
}

/// The pairs of `s` with the rows they share, or `None` when a shared row is of another
/// form (or touches more than two robots).
fn pairs_of(s: &Search<'_>) -> Option<Vec<Pair>> {
    let lp = &s.model.lp;
    let mut pairs = Pairs::default();
    let mut binary_of: Vec<Option<(usize, usize)>> = vec![None; lp.columns.len()];
    let mut facet_row = vec![false; lp.rows.len()];
    for f in s.free.iter().filter(|f| f.owners.len() > 1) {
        let (Rule::Indicator(rows), [a, b]) = (&f.rule, f.owners.as_slice()) else {
            return None;
        };
        let p = pairs.index(*a, *b);
        let pair = &mut pairs.list[p];
        binary_of[f.column] = Some((p, pair.binaries));
        for &row in rows {
            let coef = lp.rows[row]
                .terms
                .iter()
                .find(|t| t.0 == f.column)
                .map_or(0.0, |t| t.1);
            pair.facets.push(Facet {
                binary: pair.binaries,
                row,
                coef,
                lower: lp.rows[row].lower,
            });
            facet_row[row] = true;
        }
        pair.binaries += 1;
    }
    for (r, row) in lp.rows.iter().enumerate() {
        if s.row_owners[r].len() < 2 || facet_row[r] {
            continue;
        }
        if row.terms.iter().all(|t| s.fixed_owner[t.0].is_some()) {
            // a facet the build kept alone (no binary): a binary that must be 1
            let [a, b] = s.row_owners[r].as_slice() else {
                return None;
            };
            if row.upper != f64::INFINITY {
                return None;
            }
            let p = pairs.index(*a, *b);
            let pair = &mut pairs.list[p];
            pair.facets.push(Facet {
                binary: pair.binaries,
                row: r,
                coef: 0.0,
                lower: row.lower,
            });
            pair.disjunctions.push(Disjunction {
                terms: vec![(pair.binaries, 1.0)],
                lower: 1.0,
            });
            pair.binaries += 1;
            continue;
        }
        let first = row.terms.first().and_then(|t| binary_of[t.0])?.0;
        let terms: Option<Vec<(usize, f64)>> = row
            .terms
            .iter()
            .map(|&(c, a)| match binary_of[c] {
                Some((p, b)) if p == first && a > 0.0 => Some((b, a)),
                _ => None,
            })
            .collect();
        pairs.list[first].disjunctions.push(Disjunction {
            terms: terms?,
            lower: row.lower,
        });
    }
    Some(pairs.list)
}

/// The pairs found so far, and where each is.
#[derive(Default)]
struct Pairs {
    list: Vec<Pair>,
    at: HashMap<(usize, usize), usize>,
}

impl Pairs {
    /// The index of pair (a, b), added when new.
    fn index(&mut self, a: usize, b: usize) -> usize {
        let list = &mut self.list;
        *self.at.entry((a, b)).or_insert_with(|| {
            list.push(Pair {
                first: a,
                second: b,
                facets: Vec::new(),
                disjunctions: Vec::new(),
                binaries: 0,
            });
            list.len() - 1
        })
    }
}

/// Robot `i`'s part of every facet row of `pair` at `x` (its mode and product columns set).
fn parts(s: &Search<'_>, pair: &Pair, i: usize, x: &[f64]) -> Vec<f64> {
    let lp = &s.model.lp;
    pair.facets
        .iter()
        .map(|f| {
            lp.rows[f.row]
                .terms
                .iter()
                .filter(|(c, _)| s.fixed_owner[*c] == Some(i))
                .map(|&(c, a)| a * x[c])
                .sum()
        })
        .collect()
}

/// The depth-first combination of the robots' own assignments.
struct Scan<'a> {
    own: &'a [Vec<(f64, usize)>],
    pairs: Vec<Pair>,
    /// parts[p][side][k]: robot `first` (side 0) or `second` (side 1) of pair p, at the
    /// k-th of its own assignments.
    parts: Vec<[Vec<Vec<f64>>; 2]>,
    /// The pairs whose second robot is r.
    closing: Vec<Vec<usize>>,
    /// The cheapest own costs of robots r.. summed.
    rest: Vec<f64>,
    stop_at: Option<&'a Deadline>,
    bound: f64,
    choice: Vec<usize>,
    best: Option<Vec<usize>>,
    nodes: usize,
    stopped: bool,
    at_one: Vec<bool>,
}

impl Scan<'_> {
    fn visit(&mut self, r: usize, cost: f64) {
        if r == self.own.len() {
            if cost < self.bound {
                self.bound = cost;
                self.best = Some(self.choice.clone());
            }
            return;
        }
        for k in 0..self.own[r].len() {
            if cost + self.own[r][k].0 + self.rest[r + 1] >= self.bound || self.stopped {
                return;
            }
            self.nodes += 1;
            if self.nodes.is_multiple_of(NODES_PER_CLOCK_CHECK)
                && self.stop_at.is_some_and(Deadline::passed)
            {
                self.stopped = true;
                return;
            }
            if self.fits(r, k) {
                self.choice[r] = k;
                self.visit(r + 1, cost + self.own[r][k].0);
            }
        }
    }

    /// Robot r at its k-th own assignment keeps the rows it shares with those placed.
    fn fits(&mut self, r: usize, k: usize) -> bool {
        for n in 0..self.closing[r].len() {
            let p = self.closing[r][n];
            let a = &self.parts[p][0][self.choice[self.pairs[p].first]];
            let b = &self.parts[p][1][k];
            if !self.pairs[p].holds(a, b, &mut self.at_one) {
                return false;
            }
        }
        true
    }
}

/// The cheapest combination of the robots' own feasible assignments (`own`, each cheapest
/// first) below `bound` that keeps every shared row, as one assignment per robot:
/// `Some(None)` when none beats `bound`, `None` when `stop_at` passed first or a shared row
/// is of another form.
pub(super) fn best_joint(
    s: &Search<'_>,
    own: &[Vec<(f64, usize)>],
    bound: f64,
    stop_at: Option<&Deadline>,
) -> Option<Option<Vec<usize>>> {
    let pairs = pairs_of(s)?;
    let n = own.len();
    let mut x = vec![0.0; s.model.lp.columns.len()];
    let mut tables: Vec<[Vec<Vec<f64>>; 2]> =
        pairs.iter().map(|_| [Vec::new(), Vec::new()]).collect();
    for (i, list) in own.iter().enumerate() {
        for (n, &(_, k)) in list.iter().enumerate() {
            if n % NODES_PER_CLOCK_CHECK == 0 && stop_at.is_some_and(Deadline::passed) {
                return None;
            }
            s.set_fixed(&mut x, i, k);
            for (p, pair) in pairs.iter().enumerate() {
                for (side, robot) in [pair.first, pair.second].into_iter().enumerate() {
                    if robot == i {
                        tables[p][side].push(parts(s, pair, i, &x));
                    }
                }
            }
        }
    }
    let mut closing = vec![Vec::new(); n];
    for (p, pair) in pairs.iter().enumerate() {
        closing[pair.second].push(p);
    }
    let mut rest = vec![0.0; n + 1];
    for r in (0..n).rev() {
        rest[r] = rest[r + 1] + own[r].first()?.0;
    }
    let mut scan = Scan {
        own,
        pairs,
        parts: tables,
        closing,
        rest,
        stop_at,
        bound,
        choice: vec![0; n],
        best: None,
        nodes: 0,
        stopped: false,
        at_one: Vec::new(),
    };
    scan.visit(0, 0.0);
    if scan.stopped {
        return None;
    }
    Some(
        scan.best
            .map(|c| c.iter().enumerate().map(|(i, &k)| own[i][k].1).collect()),
    )
}
