//! Convex polygonal obstacles (walls, shelves): vertices counter-clockwise, their facets, and
//! the signed distances the safety checks use (`docs/formulation.md`, section 12).

use crate::error::{Error, Result};
use crate::geometry::{segment_point_distance, Circle};
use crate::model::Point;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Facets [`Polygon::rounded_facets`] adds at every corner.
pub const CORNER_FACETS: usize = 3;

/// Most circles [`Polygon::covering_circles`] gives a polygon.
pub const MAX_COVERING_CIRCLES: usize = 16;

/// Most vertices a polygon may have.
pub const MAX_POLYGON_VERTICES: usize = 64;

/// A polygon's sides must be at least this long, and its area this (m, m^2 scale): a
/// degenerate polygon has no facet normal to keep a robot out with.
const DEGENERATE_M: f64 = 1e-6;

/// A convex polygonal obstacle, its vertices counter-clockwise (a wall is a thin rectangle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polygon {
    /// The corners, counter-clockwise, at least 3, no vertex repeated.
    pub vertices: Vec<Point>,
}

/// One side of a polygon: the points x with `normal . x <= offset_m` lie on its inner side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet {
    /// The outward unit normal.
    pub normal: Vector2<f64>,
    /// The facet's offset along the normal (m).
    pub offset_m: f64,
}

impl Polygon {
    /// A polygon from its counter-clockwise vertices (checked by [`Polygon::validate`]).
    pub fn new(vertices: Vec<Point>) -> Self {
        Self { vertices }
    }

    /// The axis-aligned rectangle of centre (`x_m`, `y_m`), width and height.
    pub fn rectangle(x_m: f64, y_m: f64, width_m: f64, height_m: f64) -> Self {
        let (hw, hh) = (width_m / 2.0, height_m / 2.0);
        Self::new(vec![
            Point::new(x_m - hw, y_m - hh),
            Point::new(x_m + hw, y_m - hh),
            Point::new(x_m + hw, y_m + hh),
            Point::new(x_m - hw, y_m + hh),
        ])
    }

    /// A wall: the rectangle of `thickness_m` whose middle line runs from `from` to `to`.
    pub fn wall(from: Point, to: Point, thickness_m: f64) -> Self {
        let along = to - from;
        let len = along.norm().max(f64::MIN_POSITIVE);
        let side = Vector2::new(-along.y, along.x) * (thickness_m / 2.0 / len);
        let at = |p: Point, s: f64| Point::new(p.x_m + s * side.x, p.y_m + s * side.y);
        Self::new(vec![
            at(from, -1.0),
            at(to, -1.0),
            at(to, 1.0),
            at(from, 1.0),
        ])
    }

    /// Checks the vertices: 3 to [`MAX_POLYGON_VERTICES`], each within the crate's
    /// magnitude limit, every side of positive length, every turn to the left (convex and
    /// counter-clockwise), a positive area; the error names the field and the vertex.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let v = &self.vertices;
        let field = format!("{prefix}vertices");
        if v.len() < 3 || v.len() > MAX_POLYGON_VERTICES {
            return Err(Error::invalid(
                field,
                format!(
                    "needs 3 to {MAX_POLYGON_VERTICES} vertices, got {}",
                    v.len()
                ),
            ));
        }
        for (k, p) in v.iter().enumerate() {
            p.validate(&format!("{field}[{k}]."))?;
        }
        let n = v.len();
        for k in 0..n {
            if v[k].distance(&v[(k + 1) % n]) < DEGENERATE_M {
                return Err(Error::invalid(
                    format!("{field}[{}]", (k + 1) % n),
                    "repeats the vertex before it (a side of zero length)",
                ));
            }
        }
        for k in 0..n {
            let (a, b, c) = (v[k], v[(k + 1) % n], v[(k + 2) % n]);
            let turn = cross(b - a, c - b);
            if turn <= DEGENERATE_M * DEGENERATE_M {
                return Err(Error::invalid(
                    format!("{field}[{}]", (k + 1) % n),
                    "the sides do not turn left here: the vertices must be convex and \
                     counter-clockwise, with no three in a line",
                ));
            }
        }
        // every turn to the left, yet winding more than once round: a star, not convex
        if self.area_m2() <= DEGENERATE_M || self.winding_turns() > 1 {
            return Err(Error::invalid(
                field,
                "winds round more than once: the polygon is not convex",
            ));
        }
        Ok(())
    }

    /// The area (m^2; positive for counter-clockwise vertices).
    pub fn area_m2(&self) -> f64 {
        let v = &self.vertices;
        (0..v.len())
            .map(|k| {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                a.x_m * b.y_m - b.x_m * a.y_m
            })
            .sum::<f64>()
            / 2.0
    }

    /// How many times the sides' directions turn round (1 for a convex polygon).
    fn winding_turns(&self) -> usize {
        let v = &self.vertices;
        let n = v.len();
        let total: f64 = (0..n)
            .map(|k| {
                let (a, b, c) = (v[k], v[(k + 1) % n], v[(k + 2) % n]);
                let (u, w) = (b - a, c - b);
                cross(u, w).atan2(u.dot(&w))
            })
            .sum();
        (total / std::f64::consts::TAU).round() as usize
    }

    /// The facets, side k running from vertex k to vertex k + 1.
    pub fn facets(&self) -> Vec<Facet> {
        let v = &self.vertices;
        (0..v.len())
            .map(|k| {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                let side = b - a;
                let normal = Vector2::new(side.y, -side.x) / side.norm();
                Facet {
                    normal,
                    offset_m: normal.x * a.x_m + normal.y * a.y_m,
                }
            })
            .collect()
    }

    /// The facets with 3 more at every corner (`CORNER_FACETS`), their normals between the two
    /// sides' and each touching the corner, in counter-clockwise order of normal: moved out
    /// by r, the region outside at least one of them keeps r from the polygon and cuts its
    /// corners nearly as a circle of r round each does.
    pub fn rounded_facets(&self) -> Vec<Facet> {
        let sides = self.facets();
        let n = sides.len();
        let mut out = Vec::with_capacity(n * (CORNER_FACETS + 1));
        for k in 0..n {
            out.push(sides[k]);
            // the corner at the end of side k, between its normal and the next side's
            let (a, b) = (sides[k].normal, sides[(k + 1) % n].normal);
            let v = self.vertices[(k + 1) % n];
            let turn = cross(a, b).atan2(a.dot(&b));
            for c in 1..=CORNER_FACETS {
                let angle = turn * c as f64 / (CORNER_FACETS + 1) as f64;
                let normal = nalgebra::UnitComplex::new(angle) * a;
                out.push(Facet {
                    normal,
                    offset_m: normal.x * v.x_m + normal.y * v.y_m,
                });
            }
        }
        out
    }

    /// The corners of the region inside every one of `facets` (counter-clockwise, as
    /// [`Polygon::rounded_facets`] gives them) moved out by `grown_m`: where each meets the
    /// next.
    pub fn grown_corners(facets: &[Facet], grown_m: f64) -> Vec<Point> {
        let n = facets.len();
        (0..n)
            .filter_map(|k| {
                let (f, g) = (facets[k], facets[(k + 1) % n]);
                let det = f.normal.x * g.normal.y - f.normal.y * g.normal.x;
                if det.abs() < 1e-12 {
                    return None;
                }
                let (c1, c2) = (f.offset_m + grown_m, g.offset_m + grown_m);
                Some(Point::new(
                    (c1 * g.normal.y - c2 * f.normal.y) / det,
                    (f.normal.x * c2 - g.normal.x * c1) / det,
                ))
            })
            .collect()
    }

    /// The mean of the vertices (inside a convex polygon).
    pub fn centre(&self) -> Point {
        let n = self.vertices.len().max(1) as f64;
        let (sx, sy) = self
            .vertices
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p.x_m, y + p.y_m));
        Point::new(sx / n, sy / n)
    }

    /// The smallest circle about [`Polygon::centre`] that holds the polygon: what the
    /// heuristics that know circles only (the way round, the DVZ's readings) go round.
    pub fn bounding_circle(&self) -> Circle {
        let c = self.centre();
        let r = self
            .vertices
            .iter()
            .map(|p| p.distance(&c))
            .fold(0.0, f64::max);
        Circle::new(c.x_m, c.y_m, r)
    }

    /// Circles that together hold the polygon, for the heuristics that know circles only (the
    /// way round, the DVZ's readings): the rectangle about its longest diagonal cut into at most
    /// `MAX_COVERING_CIRCLES` near-square pieces, a circle round each. A thin wall is a row
    /// of small circles, not one large one; a square shelf is its bounding circle.
    pub fn covering_circles(&self) -> Vec<Circle> {
        // the narrowest of the rectangles about a side (a convex polygon's width is measured
        // across one of its sides)
        let spread = |u: Vector2<f64>| {
            self.vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    let s = u.x * p.x_m + u.y * p.y_m;
                    (lo.min(s), hi.max(s))
                })
        };
        let Some((u, w)) = self
            .sides()
            .filter_map(|(a, b)| {
                let side = b - a;
                let u = side / side.norm();
                (side.norm() > 0.0).then_some((u, Vector2::new(-u.y, u.x)))
            })
            .min_by(|x, y| {
                let width = |w: Vector2<f64>| {
                    let (lo, hi) = spread(w);
                    hi - lo
                };
                width(x.1).total_cmp(&width(y.1))
            })
        else {
            return vec![self.bounding_circle()];
        };
        let ((a_lo, a_hi), (w_lo, w_hi)) = (spread(u), spread(w));
        let (len, width) = (a_hi - a_lo, (w_hi - w_lo).max(f64::MIN_POSITIVE));
        let pieces = ((len / width).ceil() as usize).clamp(1, MAX_COVERING_CIRCLES);
        let piece = len / pieces as f64;
        let radius = (piece / 2.0).hypot(width / 2.0);
        let mid = (w_lo + w_hi) / 2.0;
        (0..pieces)
            .map(|k| {
                let s = a_lo + piece * (k as f64 + 0.5);
                Circle::new(s * u.x + mid * w.x, s * u.y + mid * w.y, radius)
            })
            .collect()
    }

    /// Signed distance from `p` to the polygon (m): positive outside, negative inside (minus
    /// the depth below the nearest side).
    pub fn signed_distance(&self, p: &Point) -> f64 {
        let outside = self
            .sides()
            .map(|(a, b)| {
                let side = b - a;
                cross(side, *p - a) / -side.norm()
            })
            .fold(f64::NEG_INFINITY, f64::max);
        if outside <= 0.0 {
            return outside;
        }
        self.sides()
            .map(|(a, b)| segment_point_distance(&a, &b, p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The point of the polygon's boundary nearest to `p`.
    pub fn nearest_point(&self, p: &Point) -> Point {
        let mut best = (f64::INFINITY, *p);
        for (a, b) in self.sides() {
            let side = b - a;
            let s = ((*p - a).dot(&side) / side.norm_squared()).clamp(0.0, 1.0);
            let q = Point::new(a.x_m + s * side.x, a.y_m + s * side.y);
            let d = q.distance(p);
            if d < best.0 {
                best = (d, q);
            }
        }
        best.1
    }

    /// Signed distance from the segment `a`-`b` to the polygon (m): the smallest distance of
    /// a point of the segment, negative when the segment enters it.
    pub fn segment_distance(&self, a: &Point, b: &Point) -> f64 {
        let ends = self.signed_distance(a).min(self.signed_distance(b));
        if ends <= 0.0 {
            return ends;
        }
        let mut best = ends;
        for (c, d) in self.sides() {
            if segments_cross(a, b, &c, &d) {
                // the segment passes through: as deep as its deepest point, at least a hair
                let mid = Point::new((a.x_m + b.x_m) / 2.0, (a.y_m + b.y_m) / 2.0);
                return self.signed_distance(&mid).min(-f64::EPSILON);
            }
            best = best
                .min(segment_point_distance(a, b, &c))
                .min(segment_point_distance(a, b, &d));
        }
        best
    }

    /// True when the segment `a`-`b` comes nearer the polygon than `radius_m` plus `by_m`:
    /// `segment_distance(a, b) - radius_m < by_m`, the same answer, decided from `a` alone
    /// where `a` decides it (nearer than that itself, or farther by more than the segment is
    /// long, as the signed distance changes no faster than the way along).
    pub(crate) fn segment_nearer(&self, a: &Point, b: &Point, radius_m: f64, by_m: f64) -> bool {
        let from_a = self.signed_distance(a);
        // the segment's distance is at most either end's
        if from_a - radius_m < by_m {
            return true;
        }
        // a hair over the bound: rounding cannot undo what the margin keeps
        if from_a - a.distance(b) - radius_m >= by_m + 1e-9 {
            return false;
        }
        self.segment_distance(a, b) - radius_m < by_m
    }

    /// The sides as (start, end) vertex pairs.
    fn sides(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        ring_sides(&self.vertices)
    }
}

/// The sides of the closed ring `v` as (start, end) pairs, the last back to the first.
pub(crate) fn ring_sides(v: &[Point]) -> impl Iterator<Item = (Point, Point)> + '_ {
    (0..v.len()).map(move |k| (v[k], v[(k + 1) % v.len()]))
}

/// The z component of the cross product.
pub(crate) fn cross(u: Vector2<f64>, w: Vector2<f64>) -> f64 {
    u.x * w.y - u.y * w.x
}

/// True when the segments a-b and c-d cross (touching counts).
fn segments_cross(a: &Point, b: &Point, c: &Point, d: &Point) -> bool {
    let side = |p: &Point, q: &Point, r: &Point| cross(*q - *p, *r - *p);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && !(d1 == 0.0 && d2 == 0.0 && d3 == 0.0 && d4 == 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Polygon {
        Polygon::rectangle(0.0, 0.0, 2.0, 2.0)
    }

    #[test]
    fn a_bad_polygon_is_refused_naming_the_vertex() {
        let at =
            |v: &[(f64, f64)]| Polygon::new(v.iter().map(|&(x, y)| Point::new(x, y)).collect());
        let err = |p: Polygon| match p.validate("polygons[2].") {
            Err(Error::InvalidField { field, .. }) => field,
            other => panic!("expected a field error, got {other:?}"),
        };
        // clockwise
        assert_eq!(
            err(at(&[(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)])),
            "polygons[2].vertices[1]"
        );
        // not convex: vertex 2 turns right
        assert_eq!(
            err(at(&[
                (0.0, 0.0),
                (2.0, 0.0),
                (1.0, 0.5),
                (2.0, 2.0),
                (0.0, 2.0)
            ])),
            "polygons[2].vertices[2]"
        );
        // a repeated vertex, three in a line, too few
        assert_eq!(
            err(at(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (0.0, 1.0)])),
            "polygons[2].vertices[2]"
        );
        assert_eq!(
            err(at(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (0.0, 1.0)])),
            "polygons[2].vertices[1]"
        );
        assert_eq!(err(at(&[(0.0, 0.0), (1.0, 0.0)])), "polygons[2].vertices");
        // a pentagram: every turn left, wound twice
        let star: Vec<(f64, f64)> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                (a.cos(), a.sin())
            })
            .collect();
        assert_eq!(err(at(&star)), "polygons[2].vertices");
        assert_eq!(
            err(at(&[(0.0, 0.0), (f64::NAN, 0.0), (0.0, 1.0)])),
            "polygons[2].vertices[1].x_m"
        );
        assert!(square().validate("").is_ok());
        assert!(
            Polygon::wall(Point::new(0.0, -1.0), Point::new(0.3, 1.0), 0.04)
                .validate("")
                .is_ok()
        );
    }

    #[test]
    fn distances_are_to_the_true_polygon_not_a_circle() {
        let s = square();
        assert!((s.signed_distance(&Point::new(3.0, 0.0)) - 2.0).abs() < 1e-12);
        assert!((s.signed_distance(&Point::new(0.5, 0.0)) + 0.5).abs() < 1e-12);
        // off a corner: the distance to the corner, not to a facet's line
        let corner = s.signed_distance(&Point::new(2.0, 2.0));
        assert!((corner - 2f64.sqrt()).abs() < 1e-12);
        // a segment through the square is inside; one passing a corner keeps its distance
        assert!(s.segment_distance(&Point::new(-3.0, 0.0), &Point::new(3.0, 0.0)) < 0.0);
        let past = s.segment_distance(&Point::new(1.5, 3.0), &Point::new(3.0, 1.5));
        assert!(
            (past - (2.25f64.hypot(2.25) - 2f64.sqrt())).abs() < 1e-9,
            "{past}"
        );
        // within the bounding circle but outside the polygon
        let c = s.bounding_circle();
        let p = Point::new(1.2, 0.0);
        assert!(p.distance(&c.centre()) < c.radius_m && s.signed_distance(&p) > 0.0);
    }

    #[test]
    fn covering_circles_hold_the_polygon_and_a_wall_is_a_row_of_small_ones() {
        let wall = Polygon::wall(Point::new(-0.3, 0.2), Point::new(0.3, -0.1), 0.04);
        let circles = wall.covering_circles();
        assert_eq!(circles.len(), MAX_COVERING_CIRCLES);
        assert!(circles.iter().all(|c| c.radius_m < 0.04));
        // every point of the polygon (sampled) lies in some circle
        let held = |p: &Point| {
            circles
                .iter()
                .any(|c| p.distance(&c.centre()) <= c.radius_m + 1e-12)
        };
        for (a, b) in wall.sides() {
            for k in 0..=50 {
                let s = k as f64 / 50.0;
                let p = Point::new(a.x_m + s * (b.x_m - a.x_m), a.y_m + s * (b.y_m - a.y_m));
                assert!(held(&p), "{p:?}");
            }
        }
        assert_eq!(square().covering_circles().len(), 1);
    }

    #[test]
    fn rounded_facets_keep_the_radius_and_cut_the_corners() {
        let s = square();
        let facets = s.rounded_facets();
        assert_eq!(facets.len(), 4 * (CORNER_FACETS + 1));
        let r = 0.1;
        let outside = |p: &Point| {
            facets
                .iter()
                .any(|f| f.normal.x * p.x_m + f.normal.y * p.y_m >= f.offset_m + r)
        };
        for k in 0..2000 {
            let a = std::f64::consts::TAU * k as f64 / 2000.0;
            for d in [0.9, 1.0, 1.05, 1.2, 1.5] {
                let p = Point::new(1.0 + d * r * a.cos(), 1.0 + d * r * a.sin());
                // outside the facets: r clear of the polygon
                if outside(&p) {
                    assert!(s.signed_distance(&p) >= r - 1e-12, "{p:?}");
                }
            }
        }
        // off the corner the region is cut nearly round: 1.05 r diagonally out is outside
        let diagonal = Point::new(1.0 + 1.05 * r / 2f64.sqrt(), 1.0 + 1.05 * r / 2f64.sqrt());
        assert!(outside(&diagonal));
        let corners = Polygon::grown_corners(&facets, r);
        assert_eq!(corners.len(), facets.len());
        assert!(corners.iter().all(|c| s.signed_distance(c) >= r - 1e-9));
    }

    #[test]
    fn facets_face_outwards() {
        for f in square().facets() {
            assert!((f.offset_m - 1.0).abs() < 1e-12);
            assert!(f.normal.x * 2.0 + f.normal.y * 2.0 > 0.0 || f.normal.x + f.normal.y < 0.0);
        }
    }

    proptest::proptest! {
        #[test]
        fn a_segment_is_nearer_exactly_when_its_distance_says_so(
            (ax, ay, bx, by) in (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0),
            short in proptest::bool::ANY,
            radius in 0.0f64..0.5,
            margin in -0.3f64..0.3,
        ) {
            let a = Point::new(ax, ay);
            // short segments (a step of a plan) as well as long ones (a way on)
            let b = if short {
                Point::new(ax + 0.02 * bx, ay + 0.02 * by)
            } else {
                Point::new(bx, by)
            };
            let wall = Polygon::wall(Point::new(-0.3, 0.2), Point::new(0.3, -0.1), 0.04);
            for p in [square(), wall] {
                proptest::prop_assert_eq!(
                    p.segment_nearer(&a, &b, radius, margin),
                    p.segment_distance(&a, &b) - radius < margin
                );
            }
        }
    }
}
