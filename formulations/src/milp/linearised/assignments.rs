//! A linearised model read robot by robot (`docs/formulation.md`, section 6, "Assignments
//! searched before the solver"): once a robot's mode binaries are fixed, every column of its
//! own follows (its products are delta dtheta, a costed column bounded below by its rows
//! takes the least value they allow, a facet binary with no cost is 1 exactly where its
//! facet holds), so a robot's assignments can be set, completed, tested on the rows it
//! shares with others and ranked by their own cost.

use super::model::LinearisedModel;
use crate::deadline::Deadline;
use crate::lp::LinearModel;
use crate::solve::FEASIBLE;

/// Assignments evaluated between two looks at the clock.
const ASSIGNMENTS_PER_CLOCK_CHECK: usize = 16;

/// How a column that is not a mode binary or a product follows from those.
pub(super) enum Rule {
    /// A column with a positive cost that appears only in rows bounding it below, as their
    /// only free column: it takes the least value they and its own bound allow.
    Least(Vec<(usize, f64)>),
    /// A binary with no cost that tightens the rows it has a negative coefficient in (each
    /// with it as their only free column) and loosens the rows bounded below it has a
    /// positive one in: it is 1 wherever those first rows hold with it at 1.
    Indicator(Vec<usize>),
}

/// A free column with its rule and the robots its rows touch.
pub(super) struct Free {
    pub column: usize,
    pub rule: Rule,
    pub owners: Vec<usize>,
}

/// The model read robot by robot.
pub(super) struct Search<'m> {
    pub model: &'m LinearisedModel,
    /// The free columns, in column order.
    pub free: Vec<Free>,
    /// The robots every row touches, ascending.
    pub row_owners: Vec<Vec<usize>>,
    /// The robot of every mode binary and product column.
    pub fixed_owner: Vec<Option<usize>>,
    /// Per robot, its product columns (indices into `model.products`).
    products_of: Vec<Vec<usize>>,
    /// Per robot, its mode and product columns with a cost.
    costed_of: Vec<Vec<usize>>,
}

impl<'m> Search<'m> {
    /// The rules and owners of `model`, or `None` when a free column fits neither rule.
    pub fn of(model: &'m LinearisedModel) -> Option<Search<'m>> {
        let lp = &model.lp;
        let (fixed_owner, products_of) = fixed_owners(model);
        let mut row_owners = vec![Vec::new(); lp.rows.len()];
        let mut rows_of: Vec<Vec<(usize, f64)>> = vec![Vec::new(); lp.columns.len()];
        let mut free_in_row = vec![0usize; lp.rows.len()];
        for (r, row) in lp.rows.iter().enumerate() {
            for &(c, a) in &row.terms {
                match fixed_owner[c] {
                    Some(i) => row_owners[r].push(i),
                    None => {
                        rows_of[c].push((r, a));
                        free_in_row[r] += 1;
                    }
                }
            }
        }
        let mut free = Vec::new();
        for (column, rows) in rows_of.into_iter().enumerate() {
            if fixed_owner[column].is_none() {
                let all: Vec<usize> = rows.iter().map(|e| e.0).collect();
                free.push((
                    free_column(lp, column, rows, &free_in_row, &row_owners)?,
                    all,
                ));
            }
        }
        // a row's robots include those of its free columns (a disjunction over facets)
        for (f, rows) in &free {
            for &r in rows {
                row_owners[r].extend(f.owners.iter().copied());
            }
        }
        for owners in &mut row_owners {
            owners.sort_unstable();
            owners.dedup();
        }
        let mut costed_of = vec![Vec::new(); model.robots];
        for (c, owner) in fixed_owner.iter().enumerate() {
            if let (Some(i), true) = (owner, lp.columns[c].cost != 0.0) {
                costed_of[*i].push(c);
            }
        }
        Some(Search {
            model,
            free: free.into_iter().map(|(f, _)| f).collect(),
            row_owners,
            fixed_owner,
            products_of,
            costed_of,
        })
    }

    /// Robot `i`'s feasible assignments on its own rows, cheapest first (its own cost: the
    /// costed columns only it touches).
    /// `None` when `stop_at` passes first (looked at every [`ASSIGNMENTS_PER_CLOCK_CHECK`]).
    pub fn ranked(
        &self,
        i: usize,
        count: usize,
        stop_at: Option<&Deadline>,
    ) -> Option<Vec<(f64, usize)>> {
        let none = vec![false; self.model.robots];
        let mut x = vec![0.0; self.model.lp.columns.len()];
        let mut out = Vec::new();
        for k in 0..count {
            if k % ASSIGNMENTS_PER_CLOCK_CHECK == 0 && stop_at.is_some_and(Deadline::passed) {
                return None;
            }
            self.set(&mut x, i, k, &none);
            if self.rows_hold_with(&x, i, &none) {
                out.push((self.own_cost(&x, i), k));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Some(out)
    }

    /// The robots planned in turn, each taking its cheapest own assignment that keeps the
    /// rows it shares with those planned before it; a robot that finds none is moved to the
    /// front and the turn starts again (at most once per robot); then, or once `stop_at`
    /// passes, all-stop (feasible by the floors of section 6).
    pub fn in_turn(&self, own: &[Vec<(f64, usize)>], stop_at: Option<&Deadline>) -> Vec<f64> {
        let n = self.model.robots;
        let mut order: Vec<usize> = (0..n).collect();
        let late = || stop_at.is_some_and(Deadline::passed);
        for _ in 0..n {
            let mut x = vec![0.0; self.model.lp.columns.len()];
            let mut planned = vec![false; n];
            let mut tries = 0usize;
            let stuck = order.iter().position(|&i| {
                let fits = own[i].iter().any(|&(_, k)| {
                    tries += 1;
                    if tries.is_multiple_of(ASSIGNMENTS_PER_CLOCK_CHECK) && late() {
                        return false;
                    }
                    self.set(&mut x, i, k, &planned);
                    self.rows_hold_with(&x, i, &planned)
                });
                planned[i] = true;
                !fits
            });
            match stuck {
                None => return x,
                Some(_) if late() => break,
                Some(0) => break,
                Some(p) => {
                    let i = order.remove(p);
                    order.insert(0, i);
                }
            }
        }
        self.all_stop()
    }

    /// Every robot stopped, the free columns completed.
    fn all_stop(&self) -> Vec<f64> {
        let stop = self.all_stop_assignment();
        self.assigned(&vec![stop; self.model.robots])
    }

    /// The point of robot i at assignment `ks[i]` for every robot, every free column
    /// completed (each once the last of its robots is set).
    pub fn assigned(&self, ks: &[usize]) -> Vec<f64> {
        let mut x = vec![0.0; self.model.lp.columns.len()];
        let mut planned = vec![false; ks.len()];
        for (i, &k) in ks.iter().enumerate() {
            self.set(&mut x, i, k, &planned);
            planned[i] = true;
        }
        x
    }

    /// The assignment that stops in every block.
    fn all_stop_assignment(&self) -> usize {
        let m = self.model;
        (0..m.blocks()).fold(0, |k, _| k * m.modes + crate::modes::STOP)
    }

    /// Sets robot `i`'s mode binaries to assignment `k`, its products, and the free columns
    /// whose rows touch `i` and otherwise only `planned` robots.
    pub fn set(&self, x: &mut [f64], i: usize, k: usize, planned: &[bool]) {
        self.set_fixed(x, i, k);
        let lp = &self.model.lp;
        for f in self.free.iter().filter(|f| with(&f.owners, i, planned)) {
            x[f.column] = 0.0;
            match &f.rule {
                Rule::Least(rows) => {
                    x[f.column] = rows
                        .iter()
                        .map(|&(r, a)| (lp.rows[r].lower - lp.rows[r].activity(x)) / a)
                        .fold(lp.columns[f.column].lower, f64::max);
                }
                Rule::Indicator(rows) => {
                    x[f.column] = 1.0;
                    if !rows.iter().all(|&r| lp.rows[r].violation(x) <= FEASIBLE) {
                        x[f.column] = 0.0;
                    }
                }
            }
        }
    }

    /// Sets robot `i`'s mode binaries to assignment `k` and its products.
    pub fn set_fixed(&self, x: &mut [f64], i: usize, mut k: usize) {
        let m = self.model;
        let per_robot = m.blocks() * m.modes;
        let base = i * per_robot;
        x[base..base + per_robot].fill(0.0);
        for block in 0..m.blocks() {
            x[base + block * m.modes + k % m.modes] = 1.0;
            k /= m.modes;
        }
        for &p in &self.products_of[i] {
            let p = &m.products[p];
            x[p.column] = x[m.mode_column(p.robot, p.step, p.mode)] * p.dtheta.eval(x);
        }
    }

    /// The rows that touch robot `i` and otherwise only `planned` robots, and the bounds of
    /// the free columns set with them, hold at `x`.
    fn rows_hold_with(&self, x: &[f64], i: usize, planned: &[bool]) -> bool {
        let lp = &self.model.lp;
        let rows = lp
            .rows
            .iter()
            .zip(&self.row_owners)
            .filter(|(_, o)| with(o, i, planned))
            .all(|(row, _)| row.violation(x) <= FEASIBLE);
        rows && self
            .free
            .iter()
            .filter(|f| with(&f.owners, i, planned))
            .all(|f| x[f.column] <= lp.columns[f.column].upper + FEASIBLE)
    }

    /// The rows that touch two robots or more hold at `x`.
    pub fn shared_rows_hold(&self, x: &[f64]) -> bool {
        self.rows_hold(x, |o| o.len() > 1)
    }

    fn rows_hold(&self, x: &[f64], selected: impl Fn(&[usize]) -> bool) -> bool {
        let lp: &LinearModel = &self.model.lp;
        lp.rows
            .iter()
            .zip(&self.row_owners)
            .filter(|(_, o)| selected(o))
            .all(|(row, _)| row.violation(x) <= FEASIBLE)
    }

    /// The cost of robot `i`'s mode and product columns and of the free columns whose rows
    /// touch it alone.
    fn own_cost(&self, x: &[f64], i: usize) -> f64 {
        let lp = &self.model.lp;
        let free: f64 = self
            .free
            .iter()
            .filter(|f| f.owners == [i])
            .map(|f| lp.columns[f.column].cost * x[f.column])
            .sum();
        let fixed: f64 = self.costed_of[i]
            .iter()
            .map(|&c| lp.columns[c].cost * x[c])
            .sum();
        free + fixed
    }
}

/// The robot of every mode binary and product column, and each robot's products (indices
/// into `model.products`).
fn fixed_owners(model: &LinearisedModel) -> (Vec<Option<usize>>, Vec<Vec<usize>>) {
    let mut fixed_owner: Vec<Option<usize>> = vec![None; model.lp.columns.len()];
    let per_robot = (model.blocks() * model.modes).max(1);
    for (c, owner) in fixed_owner
        .iter_mut()
        .enumerate()
        .take(model.mode_binaries())
    {
        *owner = Some(c / per_robot);
    }
    let mut products_of = vec![Vec::new(); model.robots];
    for (k, p) in model.products.iter().enumerate() {
        fixed_owner[p.column] = Some(p.robot);
        products_of[p.robot].push(k);
    }
    (fixed_owner, products_of)
}

/// Free column `column` with its rule and the robots of the rows that decide it (their mode
/// and product columns, `row_owners`), or `None` when it fits no rule.
fn free_column(
    lp: &LinearModel,
    column: usize,
    rows: Vec<(usize, f64)>,
    free_in_row: &[usize],
    row_owners: &[Vec<usize>],
) -> Option<Free> {
    let rule = rule_of(lp, column, rows, free_in_row)?;
    let decided_by: Vec<usize> = match &rule {
        Rule::Least(rows) => rows.iter().map(|e| e.0).collect(),
        Rule::Indicator(rows) => rows.clone(),
    };
    let mut owners: Vec<usize> = decided_by
        .iter()
        .flat_map(|&r| row_owners[r].iter().copied())
        .collect();
    owners.sort_unstable();
    owners.dedup();
    Some(Free {
        column,
        rule,
        owners,
    })
}

/// True when `owners` has `i` and otherwise only `planned` robots.
fn with(owners: &[usize], i: usize, planned: &[bool]) -> bool {
    owners.contains(&i) && owners.iter().all(|&j| j == i || planned[j])
}

/// The rule of free column `column` with its `rows` ((row, coefficient) pairs), or `None`.
fn rule_of(
    lp: &LinearModel,
    column: usize,
    rows: Vec<(usize, f64)>,
    free_in_row: &[usize],
) -> Option<Rule> {
    let c = &lp.columns[column];
    let below = |&(r, a): &(usize, f64)| a > 0.0 && lp.rows[r].upper == f64::INFINITY;
    let alone = |&(r, _): &(usize, f64)| free_in_row[r] == 1;
    if !c.integer && c.cost > 0.0 {
        let ok = rows.iter().all(|e| below(e) && alone(e));
        return ok.then_some(Rule::Least(rows));
    }
    if c.integer && c.cost == 0.0 && c.lower == 0.0 && c.upper >= 1.0 {
        let (tight, loose): (Vec<_>, Vec<_>) = rows.iter().partition(|(_, a)| *a < 0.0);
        let ok = tight
            .iter()
            .all(|&e| alone(e) && lp.rows[e.0].upper == f64::INFINITY)
            && loose.iter().all(|e| below(e));
        return ok.then(|| Rule::Indicator(tight.iter().map(|e| e.0).collect()));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checked::Settings;
    use crate::milp::prepared::Prepared;
    use crate::milp::settings::{FacetStrategy, Formulation, LinearisedSettings, MilpSettings};
    use crate::model::{Point, Pose, RobotParams};
    use crate::problem::{Problem, Scene};
    use crate::sequences::sequence_count;

    /// The objective of every assignment of a one-robot model, its other columns completed.
    fn objectives(tie_break: bool) -> (Vec<f64>, Vec<Vec<usize>>) {
        let scene = Scene::robotarium(RobotParams::default(), Vec::new());
        let (poses, refs) = ([Pose::new(0.0, 0.0, 0.0)], [Point::new(-0.4, 0.2)]);
        let problem = Problem {
            agents: &[],
            scene: &scene,
            poses: &poses,
            references: &refs,
        };
        let settings = MilpSettings {
            formulation: Formulation::Linearised(LinearisedSettings {
                tie_break,
                ..LinearisedSettings::default()
            }),
            ..MilpSettings::default()
        };
        let prepared = Prepared::new(
            &settings.clone().checked().expect("valid"),
            FacetStrategy::Disjunctive,
            &scene,
        )
        .expect("ok");
        let model = super::super::build(&problem, &[vec![3; 5]], &prepared).expect("model");
        let s = Search::of(&model).expect("a searchable model");
        let mut x = vec![0.0; model.lp.columns.len()];
        (0..sequence_count(model.modes, model.blocks()).expect("216"))
            .map(|k| {
                s.set(&mut x, 0, k, &[false]);
                (model.lp.objective(&x), model.sequences(&x).remove(0))
            })
            .unzip()
    }

    #[test]
    fn the_tie_break_on_the_mode_binaries_is_the_sequences_tie_break() {
        let (with, sequences) = objectives(true);
        let (without, _) = objectives(false);
        for ((a, b), seq) in with.iter().zip(&without).zip(&sequences) {
            let want = crate::sequences::tie_break(seq);
            assert!(
                (a - b - want).abs() < 1e-12,
                "{seq:?}: {} against {want}",
                a - b
            );
        }
        assert!(sequences
            .iter()
            .any(|s| s[0] == crate::modes::STOP && s[4] != 0));
    }
}
