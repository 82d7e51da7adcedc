//! Circles, the arena, regular polygons (12) and the distance checks used for safety.

use crate::error::{check_coordinate, check_positive, Error, Result};
use crate::model::Point;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Circle {
    /// Centre x (m).
    pub x_m: f64,
    /// Centre y (m).
    pub y_m: f64,
    /// Radius (m).
    pub radius_m: f64,
}

impl Circle {
    /// A circle from centre and radius.
    pub const fn new(x_m: f64, y_m: f64, radius_m: f64) -> Self {
        Self { x_m, y_m, radius_m }
    }
    /// The centre.
    pub fn centre(&self) -> Point {
        Point::new(self.x_m, self.y_m)
    }
    /// Checks the centre is finite and the radius positive, each within the crate's
    /// magnitude limit.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_coordinate(&format!("{prefix}x_m"), self.x_m)?;
        check_coordinate(&format!("{prefix}y_m"), self.y_m)?;
        check_positive(&format!("{prefix}radius_m"), self.radius_m)?;
        check_coordinate(&format!("{prefix}radius_m"), self.radius_m)
    }
}

/// The rectangular arena. Default: the Robotarium's 3.2 m x 2 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    /// Left edge (m).
    pub x_min_m: f64,
    /// Right edge (m).
    pub x_max_m: f64,
    /// Bottom edge (m).
    pub y_min_m: f64,
    /// Top edge (m).
    pub y_max_m: f64,
}

impl Default for Arena {
    fn default() -> Self {
        Self {
            x_min_m: -1.6,
            x_max_m: 1.6,
            y_min_m: -1.0,
            y_max_m: 1.0,
        }
    }
}

impl Arena {
    /// Width (m).
    pub fn width_m(&self) -> f64 {
        self.x_max_m - self.x_min_m
    }
    /// Height (m).
    pub fn height_m(&self) -> f64 {
        self.y_max_m - self.y_min_m
    }
    /// Checks finiteness and that the box is not empty.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_coordinate(&format!("{prefix}x_min_m"), self.x_min_m)?;
        check_coordinate(&format!("{prefix}x_max_m"), self.x_max_m)?;
        check_coordinate(&format!("{prefix}y_min_m"), self.y_min_m)?;
        check_coordinate(&format!("{prefix}y_max_m"), self.y_max_m)?;
        if self.x_max_m <= self.x_min_m {
            return Err(Error::invalid(
                format!("{prefix}x_max_m"),
                "must be greater than x_min_m",
            ));
        }
        if self.y_max_m <= self.y_min_m {
            return Err(Error::invalid(
                format!("{prefix}y_max_m"),
                "must be greater than y_min_m",
            ));
        }
        Ok(())
    }
    /// Signed clearance of a disc of radius `radius_m` at `p` from the walls: the smallest
    /// distance from the disc's edge to a wall, negative when the disc crosses a wall.
    pub fn clearance(&self, p: &Point, radius_m: f64) -> f64 {
        let dx = (p.x_m - self.x_min_m).min(self.x_max_m - p.x_m);
        let dy = (p.y_m - self.y_min_m).min(self.y_max_m - p.y_m);
        dx.min(dy) - radius_m
    }
    /// True when the point lies inside the box (edges included).
    pub fn contains(&self, p: &Point) -> bool {
        p.x_m >= self.x_min_m
            && p.x_m <= self.x_max_m
            && p.y_m >= self.y_min_m
            && p.y_m <= self.y_max_m
    }
}

/// The facet normals h_nu of (12): `n_pol` unit vectors at angles 2 pi (nu - 1) / n_pol.
pub fn facet_normals(n_pol: usize) -> Vec<Vector2<f64>> {
    (0..n_pol)
        .map(|nu| {
            let a = std::f64::consts::TAU * nu as f64 / n_pol as f64;
            Vector2::new(a.cos(), a.sin())
        })
        .collect()
}

/// The circumradius of the regular `n_pol`-gon that circumscribes a circle of `radius_m`:
/// the distance of its corners (n_pol below 3 counts as 3).
pub fn circumradius(radius_m: f64, n_pol: usize) -> f64 {
    radius_m / (std::f64::consts::PI / n_pol.max(3) as f64).cos()
}

/// The largest h_nu . d over the facets: d lies outside the polygon of inradius R exactly
/// when this is >= R ((13)-(14), the "outside at least one facet" condition).
pub fn polygon_value(normals: &[Vector2<f64>], d: &Vector2<f64>) -> f64 {
    normals
        .iter()
        .map(|h| h.dot(d))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// (13b)/(14b): the facet whose normal has the largest h . d (the last of equals), and that
/// value.
pub fn best_facet(normals: &[Vector2<f64>], d: &Vector2<f64>) -> (usize, f64) {
    (0..normals.len())
        .max_by(|&a, &b| normals[a].dot(d).total_cmp(&normals[b].dot(d)))
        .map_or((0, f64::NEG_INFINITY), |k| (k, normals[k].dot(d)))
}

/// Smallest distance from `q` to the segment from `a` to `b`.
pub fn segment_point_distance(a: &Point, b: &Point, q: &Point) -> f64 {
    let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((q.x_m - a.x_m) * dx + (q.y_m - a.y_m) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Point::new(a.x_m + s * dx, a.y_m + s * dy).distance(q)
}

/// Smallest distance between two points that move linearly over the same interval, from
/// `a0` to `a1` and from `b0` to `b1`.
pub fn moving_points_min_distance(a0: &Point, a1: &Point, b0: &Point, b1: &Point) -> f64 {
    let r0 = Point::new(a0.x_m - b0.x_m, a0.y_m - b0.y_m);
    let r1 = Point::new(a1.x_m - b1.x_m, a1.y_m - b1.y_m);
    segment_point_distance(&r0, &r1, &Point::new(0.0, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_circumscribes_the_circle() {
        // A point outside one facet's half-plane is outside the circle.
        let n = facet_normals(8);
        let c = Point::new(0.3, -0.1);
        for k in 0..720 {
            let a = k as f64 * 0.01;
            for rr in [0.99, 1.0, 1.2] {
                let p = Point::new(c.x_m + 0.2 * rr * a.cos(), c.y_m + 0.2 * rr * a.sin());
                let (_, h_dot_d) = best_facet(&n, &(p - c));
                if h_dot_d - 0.2 > 0.0 {
                    assert!(p.distance(&c) > 0.2);
                }
            }
        }
    }

    #[test]
    fn moving_points_catch_a_crossing() {
        let d = moving_points_min_distance(
            &Point::new(-1.0, 0.0),
            &Point::new(1.0, 0.0),
            &Point::new(1.0, 0.0),
            &Point::new(-1.0, 0.0),
        );
        assert!(d < 1e-12);
    }
}
