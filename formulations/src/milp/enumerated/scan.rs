//! An exact branch-and-bound scan of the enumerated model: one candidate per robot, the
//! pairs' clash tables as the only shared rows, the sum of the candidates' costs as the
//! objective (`docs/formulation.md`, section 5, "The scan before the solver").

use super::model::SequenceModel;
use super::start::{in_cost_order, FEASIBLE};
use crate::deadline::Deadline;

/// The clock is read once every this many nodes.
const CLOCK_EVERY: u64 = 256;

/// What the scan found.
#[derive(Debug, Clone, PartialEq)]
pub struct Scanned {
    /// The best candidate of each robot found (the model's start when nothing beat it).
    pub chosen: Vec<usize>,
    /// Its objective, or `None` when no feasible point is known.
    pub objective: Option<f64>,
    /// True when the scan ran to its end: `chosen` is an optimum.
    pub proven: bool,
    /// Candidates tried.
    pub nodes: u64,
}

/// One robot's side of a proximal pair: the other robot and the clash table.
struct Partner {
    other: usize,
    pair: usize,
    first: bool,
}

/// The scan's fixed data: candidates in cost order, clash tables, the bound of what is left.
struct Scan<'a> {
    model: &'a SequenceModel,
    order: Vec<usize>,
    by_cost: Vec<Vec<usize>>,
    cost: Vec<Vec<f64>>,
    partners: Vec<Vec<Partner>>,
    /// Per pair, clash[a * |C_j| + b] for candidate a of its first robot and b of its second.
    clash: Vec<Vec<bool>>,
    /// Per depth, the sum of the cheapest costs of the robots placed from it on.
    rest_min: Vec<f64>,
}

/// The search's moving state.
struct State<'d> {
    choice: Vec<Option<usize>>,
    best: Option<(f64, Vec<usize>)>,
    nodes: u64,
    max_nodes: u64,
    stop_at: &'d Deadline,
    cut_off: bool,
}

impl State<'_> {
    /// Counts one node; true once the node limit or the clock ends the scan.
    fn spent(&mut self) -> bool {
        self.nodes += 1;
        if !self.cut_off
            && (self.nodes > self.max_nodes
                || self.nodes.is_multiple_of(CLOCK_EVERY) && self.stop_at.passed())
        {
            self.cut_off = true;
        }
        self.cut_off
    }
}

/// Scans `model` for its optimum, from its start, visiting at most `max_nodes` candidates
/// and stopping at `stop_at`.
pub fn scan(model: &SequenceModel, max_nodes: usize, stop_at: &Deadline) -> Scanned {
    let scan = Scan::new(model);
    let start = model.chosen(&model.start);
    // the start as the first best point only when it keeps the model's rows (its last resort
    // may not)
    let best = (model.lp.max_violation(&model.start) <= FEASIBLE)
        .then(|| (scan.total(&start), start.clone()));
    let mut state = State {
        choice: vec![None; model.robots],
        best,
        nodes: 0,
        max_nodes: max_nodes as u64,
        stop_at,
        cut_off: false,
    };
    scan.descend(0, 0.0, &mut state);
    let (objective, chosen) = match state.best {
        Some((cost, chosen)) => (Some(cost), chosen),
        None => (None, start),
    };
    Scanned {
        chosen,
        objective,
        proven: !state.cut_off,
        nodes: state.nodes,
    }
}

impl<'a> Scan<'a> {
    fn new(model: &'a SequenceModel) -> Self {
        let n = model.robots;
        let cost: Vec<Vec<f64>> = model
            .candidates
            .iter()
            .map(|cs| cs.iter().map(super::Candidate::cost).collect())
            .collect();
        let by_cost: Vec<Vec<usize>> = model.candidates.iter().map(|c| in_cost_order(c)).collect();
        let mut partners: Vec<Vec<Partner>> = (0..n).map(|_| Vec::new()).collect();
        let mut clash = Vec::with_capacity(model.clashes.len());
        for (pair, pc) in model.clashes.iter().enumerate() {
            let (i, j) = pc.robots;
            let width = model.candidates[j].len();
            let mut table = vec![false; model.candidates[i].len() * width];
            for (a, bs) in pc.of_first.iter().enumerate() {
                for &b in bs {
                    table[a * width + b] = true;
                }
            }
            clash.push(table);
            partners[i].push(Partner {
                other: j,
                pair,
                first: true,
            });
            partners[j].push(Partner {
                other: i,
                pair,
                first: false,
            });
        }
        // the most constrained robots first, so that clashes cut the tree early
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(partners[i].len()));
        let cheapest = |i: usize| by_cost[i].first().map_or(0.0, |&a| cost[i][a]);
        let mut rest_min = vec![0.0; n + 1];
        for d in (0..n).rev() {
            rest_min[d] = rest_min[d + 1] + cheapest(order[d]);
        }
        Self {
            model,
            order,
            by_cost,
            cost,
            partners,
            clash,
            rest_min,
        }
    }

    /// True when candidate `a` of robot `i` clashes with no placed robot.
    fn fits(&self, i: usize, a: usize, choice: &[Option<usize>]) -> bool {
        self.partners[i]
            .iter()
            .all(|p| choice[p.other].is_none_or(|b| !self.clashes(p, a, b)))
    }

    /// True when `a` of this robot and `b` of `p.other` clash.
    fn clashes(&self, p: &Partner, a: usize, b: usize) -> bool {
        let (first, second) = if p.first { (a, b) } else { (b, a) };
        let (_, j) = self.model.clashes[p.pair].robots;
        self.clash[p.pair][first * self.model.candidates[j].len() + second]
    }

    fn total(&self, chosen: &[usize]) -> f64 {
        chosen
            .iter()
            .enumerate()
            .map(|(i, &a)| self.cost[i][a])
            .sum()
    }

    /// Places the robot at `depth` and those after it, every candidate in cost order while
    /// the bound can still beat the best.
    fn descend(&self, depth: usize, partial: f64, state: &mut State<'_>) {
        if depth == self.order.len() {
            let chosen: Vec<usize> = state.choice.iter().map(|c| c.unwrap_or(0)).collect();
            state.best = Some((partial, chosen));
            return;
        }
        let i = self.order[depth];
        for &a in &self.by_cost[i] {
            let bound = partial + self.cost[i][a] + self.rest_min[depth + 1];
            if state.best.as_ref().is_some_and(|(b, _)| bound >= *b) {
                return;
            }
            if state.spent() {
                return;
            }
            if !self.fits(i, a, &state.choice) {
                continue;
            }
            state.choice[i] = Some(a);
            self.descend(depth + 1, partial + self.cost[i][a], state);
            state.choice[i] = None;
            if state.cut_off {
                return;
            }
        }
    }
}
