//! The rows of the linearised model: a robot's coefficients on its mode columns, and one
//! separation requirement as big-M facet rows (or one plain row).

use super::model::{Agent, PrunedFacet};
use crate::lp::{LinearModel, RowKind};
use crate::milp::settings::FacetStrategy;
use crate::model::Point;
use nalgebra::{UnitComplex, Vector2};

/// The model under construction.
pub(crate) struct Builder<'p> {
    pub lp: LinearModel,
    pub start: Vec<f64>,
    pub pruned: Vec<PrunedFacet>,
    pub normals: &'p [Vector2<f64>],
    pub strategy: FacetStrategy,
    /// Modes m.
    pub modes: usize,
    /// Move block of every step.
    pub block_of_step: &'p [usize],
    /// Mode columns per robot (blocks x modes).
    pub robot_columns: usize,
    /// Per robot, the column of each product u_{t,k} (index t m + k), where there is one.
    pub products: Vec<Vec<Option<usize>>>,
}

/// One separation requirement h . d >= R for at least one facet, d = p_i,t - q.
pub(crate) struct Separation<'n> {
    /// The polygon's normals turned to face the robot ([`Builder::facing`]).
    pub normals: &'n [Vector2<f64>],
    pub robot: usize,
    pub agent: Agent,
    pub step: usize,
    /// d's constant part and (column, coef) terms, per axis.
    pub cx: f64,
    pub cy: f64,
    pub terms_x: Vec<(usize, f64)>,
    pub terms_y: Vec<(usize, f64)>,
    /// d as it stands and on the last trajectory.
    pub now: Vector2<f64>,
    pub nominal: Vector2<f64>,
    pub reach: f64,
    pub slack: f64,
    pub radius: f64,
    /// Per facet, how much farther than `radius` it lies from the reference point q (a
    /// polygon's own facets); `None`: none (a regular polygon about q).
    pub offsets: Option<&'n [f64]>,
    pub kind: RowKind,
    /// A soft requirement: one facet, its shortfall where standing still cannot keep it a
    /// slack column of this cost per metre (a moving agent's disc); `None`: hard.
    pub soft_cost_per_m: Option<f64>,
}

impl Builder<'_> {
    /// Maps a robot's dense step-by-mode coefficients onto its mode columns (summing the
    /// steps of a move block), appending (column, sign * coef) in column order.
    /// Dense entries past the N m mode columns are the robot's product columns.
    pub fn global(&self, robot: usize, dense: &[f64], sign: f64, out: &mut Vec<(usize, f64)>) {
        let base = robot * self.robot_columns;
        let width = self.block_of_step.len() * self.modes;
        let mut acc = vec![0.0; self.robot_columns];
        for (k, a) in dense.iter().enumerate().take(width) {
            if *a != 0.0 {
                acc[self.block_of_step[k / self.modes] * self.modes + k % self.modes] += a;
            }
        }
        out.extend(
            acc.iter()
                .enumerate()
                .filter(|(_, a)| **a != 0.0)
                .map(|(k, a)| (base + k, sign * a)),
        );
        let products = self.products.get(robot).map_or(&[][..], Vec::as_slice);
        for (k, a) in dense.iter().enumerate().skip(width) {
            if let (true, Some(Some(col))) = (*a != 0.0, products.get(k - width)) {
                out.push((*col, sign * a));
            }
        }
    }

    /// The polygon's normals turned so that the first points along `d` (the robot's bearing
    /// from the other party as they stand): the robot then faces the middle of a facet, not a
    /// corner, and may move along it.
    pub fn facing(&self, d: &Vector2<f64>) -> Vec<Vector2<f64>> {
        let Some(first) = self.normals.first() else {
            return Vec::new();
        };
        let turn = UnitComplex::new(d.y.atan2(d.x) - first.y.atan2(first.x));
        self.normals.iter().map(|h| turn * h).collect()
    }

    fn merged(x: &[(usize, f64)], y: &[(usize, f64)], hx: f64, hy: f64) -> Vec<(usize, f64)> {
        // both lists are built from dense vectors of the same layout; a column that appears
        // twice in the result (product columns follow another robot's mode columns) adds up
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(x.len().max(y.len()));
        let (mut a, mut b) = (0, 0);
        while a < x.len() || b < y.len() {
            match (x.get(a), y.get(b)) {
                (Some(&(ca, va)), Some(&(cb, vb))) if ca == cb => {
                    out.push((ca, hx * va + hy * vb));
                    a += 1;
                    b += 1;
                }
                (Some(&(ca, va)), Some(&(cb, _))) if ca < cb => {
                    out.push((ca, hx * va));
                    a += 1;
                }
                (Some(_), Some(&(cb, vb))) => {
                    out.push((cb, hy * vb));
                    b += 1;
                }
                (Some(&(ca, va)), None) => {
                    out.push((ca, hx * va));
                    a += 1;
                }
                (None, Some(&(cb, vb))) => {
                    out.push((cb, hy * vb));
                    b += 1;
                }
                (None, None) => break,
            }
        }
        out
    }

    pub fn separation(&mut self, s: Separation<'_>) {
        if let Some(cost) = s.soft_cost_per_m {
            return self.soft_separation(&s, cost);
        }
        let normals = s.normals;
        let radius = |k: usize| s.radius + s.offsets.map_or(0.0, |o| o[k]);
        let best_now = (0..normals.len())
            .map(|k| normals[k].dot(&s.now) - radius(k))
            .fold(f64::NEG_INFINITY, f64::max);
        // Lower every facet's radius by what the all-stop plan is short of it, so that
        // stopping stays feasible (Remark 3.1) even for a robot already inside the margin.
        let shift = (s.slack - best_now).max(0.0);
        let r_eff = |k: usize| radius(k) - shift;
        if let Some(facet) =
            (0..normals.len()).find(|&k| normals[k].dot(&s.now) - s.reach >= r_eff(k))
        {
            self.pruned.push(PrunedFacet {
                robot: s.robot,
                agent: s.agent,
                step: s.step,
                facet,
                normal: [normals[facet].x, normals[facet].y],
                radius_m: r_eff(facet),
            });
            return;
        }
        let candidates: Vec<usize> = (0..normals.len())
            .filter(|&k| normals[k].dot(&s.now) + s.reach >= r_eff(k))
            .collect();
        let on_nominal = |k: usize| normals[k].dot(&s.nominal) - radius(k);
        let by_nominal = candidates
            .iter()
            .copied()
            .max_by(|&a, &b| on_nominal(a).total_cmp(&on_nominal(b)));
        let Some(chosen) = by_nominal else {
            return; // unreachable: the best facet at `now` is always a candidate
        };
        let single = self.strategy == FacetStrategy::Fixed || candidates.len() == 1;
        let facets = if single { vec![chosen] } else { candidates };
        let mut binaries = Vec::new();
        for &k in &facets {
            let h = normals[k];
            let terms = Self::merged(&s.terms_x, &s.terms_y, h.x, h.y);
            let constant = h.x * s.cx + h.y * s.cy;
            let r_eff = r_eff(k);
            if single {
                self.lp
                    .add_row(s.kind, terms, r_eff - constant, f64::INFINITY);
            } else {
                let big_m = r_eff - (h.dot(&s.now) - s.reach);
                let z = self.lp.add_binary();
                self.start.push(if k == chosen { 1.0 } else { 0.0 });
                binaries.push((z, 1.0));
                let mut terms = terms;
                terms.push((z, -big_m));
                self.lp
                    .add_row(s.kind, terms, r_eff - big_m - constant, f64::INFINITY);
            }
        }
        if !single {
            self.lp
                .add_row(RowKind::Disjunction, binaries, 1.0, f64::INFINITY);
        }
    }
}

impl Builder<'_> {
    /// One facet of a soft requirement: the facet that best keeps the last trajectory,
    /// h . d + s >= R with the slack s in [0, what standing still falls short by] costed;
    /// no slack where standing still keeps R, no row where every reachable position does.
    fn soft_separation(&mut self, s: &Separation<'_>, cost_per_m: f64) {
        let normals = s.normals;
        let Some(k) = (0..normals.len()).max_by(|&a, &b| {
            normals[a]
                .dot(&s.nominal)
                .total_cmp(&normals[b].dot(&s.nominal))
        }) else {
            return;
        };
        let h = normals[k];
        if h.dot(&s.now) - s.reach >= s.radius {
            self.pruned.push(PrunedFacet {
                robot: s.robot,
                agent: s.agent,
                step: s.step,
                facet: k,
                normal: [h.x, h.y],
                radius_m: s.radius,
            });
            return;
        }
        let mut terms = Self::merged(&s.terms_x, &s.terms_y, h.x, h.y);
        let constant = h.x * s.cx + h.y * s.cy;
        let shortfall = s.radius - (h.dot(&s.now) - s.slack);
        if shortfall > 0.0 {
            let slack = self.lp.add_column(0.0, shortfall, false, cost_per_m);
            let on_nominal = s.radius - h.dot(&s.nominal);
            self.start.push(on_nominal.clamp(0.0, shortfall));
            terms.push((slack, 1.0));
        }
        self.lp
            .add_row(s.kind, terms, s.radius - constant, f64::INFINITY);
    }
}

/// The cost directions that can be the active (largest) one for some reachable position.
///
/// The error p_t - p_ref lies within `reach` of p_k - p_ref, so its angle lies within
/// asin(reach / |p_k - p_ref|) of that vector's angle; the largest h_q . e is reached at the
/// direction nearest to e's angle, at most pi / n_cost away. Keeping the directions within
/// the sum of the two angles keeps the epigraph exact.
pub(crate) fn cone_directions<'d>(
    dirs: &'d [Vector2<f64>],
    now: &Point,
    reference: &Point,
    reach: f64,
) -> impl Iterator<Item = &'d Vector2<f64>> + 'd {
    let (ex, ey) = (now.x_m - reference.x_m, now.y_m - reference.y_m);
    let d = ex.hypot(ey);
    let half = if d > reach {
        (reach / d).asin() + std::f64::consts::PI / dirs.len() as f64 + 1e-9
    } else {
        std::f64::consts::PI + 1.0
    };
    let phi = ey.atan2(ex);
    dirs.iter().filter(move |h| {
        let a = h.y.atan2(h.x);
        crate::model::wrap_angle(a - phi).abs() <= half
    })
}

/// The radius the pair rows keep between two robots' centres: twice the circle that holds
/// body and footprint disc at any heading, plus the margin (the linearised positions are the
/// centres', their headings only first order).
pub(crate) fn pair_radius_m(scene: &crate::problem::Scene, margin_m: f64) -> f64 {
    2.0 * scene.robot.enclosing_radius_m() + margin_m
}
