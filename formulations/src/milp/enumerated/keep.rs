//! What a candidate must keep from a proximal obstacle, or a robot from another, at every
//! step: the circle, the polygon's "outside at least one facet", or the one facet of
//! (13b)/(14b) (`docs/formulation.md`, section 5).

use crate::geometry::{best_facet, polygon_value};
use crate::milp::settings::{EnumeratedSettings, FacetStrategy};
use nalgebra::Vector2;

/// A condition on d = p - c (obstacle centre c) or d = p_i - p_j (robot pair).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Keep {
    /// |d|^2 >= this squared radius (the true circle, `exact_circles`; squares spare a
    /// square root per test).
    CircleSquared(f64),
    /// h . d >= this radius for at least one facet of the polygon (12)-(14).
    AnyFacet(f64),
    /// Per step, h_k . d >= radius for the one facet k of (13b)/(14b) (`fixed-facet`).
    Facet(Vec<(usize, f64)>),
}

/// Which of the [`Keep`] conditions an obstacle or a robot pair gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum KeepRule {
    Circle,
    Polygon,
    FixedFacet,
}

impl KeepRule {
    /// The rule for obstacles: with `exact_circles` both variants test the true circle (the
    /// obstacle and a candidate's positions are constants); without, `milp` the polygon and
    /// `fixed-facet` the one facet of (13b) on the last trajectory.
    pub(crate) fn obstacles(settings: &EnumeratedSettings, facets: FacetStrategy) -> Self {
        match (settings.exact_circles, facets) {
            (true, _) => KeepRule::Circle,
            (false, FacetStrategy::Disjunctive) => KeepRule::Polygon,
            (false, FacetStrategy::Fixed) => KeepRule::FixedFacet,
        }
    }

    /// The rule for robot pairs: `fixed-facet` always the one facet of (14b) on the last
    /// trajectory (the other robot's positions are themselves a choice); `milp` the true
    /// circle with `exact_circles`, else the polygon.
    pub(crate) fn pairs(settings: &EnumeratedSettings, facets: FacetStrategy) -> Self {
        match (settings.exact_circles, facets) {
            (_, FacetStrategy::Fixed) => KeepRule::FixedFacet,
            (true, FacetStrategy::Disjunctive) => KeepRule::Circle,
            (false, FacetStrategy::Disjunctive) => KeepRule::Polygon,
        }
    }
}

impl Keep {
    /// The condition for a required radius `radius_m`, floored at what `now_d` (d as it stands)
    /// keeps so that standing still always satisfies it; `nominal_d(t)` is d on the last
    /// trajectory, where the fixed facets are chosen.
    pub(crate) fn new(
        rule: KeepRule,
        horizon: usize,
        normals: &[Vector2<f64>],
        radius_m: f64,
        now_d: Vector2<f64>,
        nominal_d: impl Fn(usize) -> Vector2<f64>,
    ) -> Self {
        match rule {
            KeepRule::Circle => {
                Keep::CircleSquared((radius_m * radius_m).min(now_d.norm_squared()))
            }
            KeepRule::Polygon => Keep::AnyFacet(radius_m.min(polygon_value(normals, &now_d))),
            KeepRule::FixedFacet => Keep::Facet(
                (0..horizon)
                    .map(|t| {
                        let (k, _) = best_facet(normals, &nominal_d(t));
                        (k, radius_m.min(normals[k].dot(&now_d)))
                    })
                    .collect(),
            ),
        }
    }

    /// The one facet of (13b)/(14b) at step `t` (0-based) and the radius it must clear, for
    /// [`Keep::Facet`].
    pub(crate) fn fixed_facet(&self, t: usize) -> Option<(usize, f64)> {
        match self {
            Keep::Facet(per_step) => per_step.get(t).copied(),
            Keep::CircleSquared(_) | Keep::AnyFacet(_) => None,
        }
    }

    /// True when `d` at step `t` (0-based) meets the condition.
    pub(crate) fn holds(&self, normals: &[Vector2<f64>], t: usize, d: Vector2<f64>) -> bool {
        match self {
            Keep::CircleSquared(squared) => d.norm_squared() >= *squared,
            Keep::AnyFacet(radius) => normals.iter().any(|h| h.dot(&d) >= *radius),
            Keep::Facet(per_step) => per_step
                .get(t)
                .is_none_or(|&(k, radius)| normals[k].dot(&d) >= radius),
        }
    }
}
