//! The way to a reference round the obstacles and the other robots (tangent, arc,
//! tangent), and the terminal cost-to-go built on it (`docs/formulation.md`, section 3),
//! shared by the enumerated MILP and the DVZ search.

use crate::model::Point;

/// Weight (per rad) of the terminal heading cost-to-go: the samples a turn of 1 rad takes
/// (1 / (omega_max T)) times the distance that is not being closed meanwhile, scaled; 0 when
/// the robot is at its reference or cannot turn.
pub fn heading_cost_to_go_weight(
    scale: f64,
    distance_m: f64,
    omega_max_radps: f64,
    sample_time_s: f64,
) -> f64 {
    if scale <= 0.0 || omega_max_radps <= 0.0 || distance_m < 1e-3 {
        0.0
    } else {
        scale * distance_m / (omega_max_radps * sample_time_s)
    }
}

#[cfg(test)]
/// The shortest way from `from` to `to` round the first obstacle in the way, each obstacle
/// inflated by `inflate_m` and then circumscribed by its `n_pol`-gon (so that the way clears
/// the polygon's corners, which the MILP's rows see): its length (m) and the bearing of its
/// first leg (rad). Straight at `to` when the segment is free; else tangent to the circle,
/// round it and tangent again, on the shorter side. A grown circle that covers `to` (a
/// reference closer to an obstacle than the growth) is gone round on the circle through `to`
/// about the same centre, so that the way still bends round the obstacle instead of through it.
pub fn way_around_obstacles(
    from: &Point,
    to: &Point,
    obstacles: &[crate::geometry::Circle],
    inflate_m: f64,
    n_pol: usize,
) -> (f64, f64) {
    way_around(from, to, obstacles, &[], inflate_m, n_pol)
}

/// An obstacle as the way round sees it: `piece` decides whether it is in the way; a piece of
/// a polygon (one of its covering circles) has the way go round the whole polygon, along the
/// hull of its corners grown, so that a polygon across the way is gone round whole while one
/// beside it blocks nothing.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Obstruction {
    /// What is tested against the way.
    pub piece: crate::geometry::Circle,
    /// The corners of the polygon it is a piece of, if it is one.
    pub corners: Option<std::sync::Arc<[Point]>>,
}

impl From<crate::geometry::Circle> for Obstruction {
    fn from(c: crate::geometry::Circle) -> Self {
        Self {
            piece: c,
            corners: None,
        }
    }
}

/// The bearing of the way round `obstructions`: the heading of the terminal heading
/// cost-to-go.
pub(crate) fn bearing_around(
    from: &Point,
    to: &Point,
    obstructions: &[Obstruction],
    inflate_m: f64,
    n_pol: usize,
) -> f64 {
    let rounding = Rounding { inflate_m, n_pol };
    let blockers = rounding.in_the_way(from, to, 0.0, obstructions, std::iter::empty());
    way_round(from, to, &blockers).1
}

#[cfg(test)]
/// [`way_around_obstacles`] with two kinds of circles: `obstacles`, passed on the shorter
/// side, and `keep_right` ones (other robots), passed on the right (the circle on the left
/// of the way), so that two robots meeting head-on both swerve the same way, unless that
/// way is more than a quarter turn round the circle longer than the other side.
pub fn way_around(
    from: &Point,
    to: &Point,
    obstacles: &[crate::geometry::Circle],
    keep_right: &[crate::geometry::Circle],
    inflate_m: f64,
    n_pol: usize,
) -> (f64, f64) {
    let rounding = Rounding { inflate_m, n_pol };
    let obstacles: Vec<Obstruction> = obstacles.iter().map(|&c| c.into()).collect();
    let blockers = rounding.in_the_way(from, to, 0.0, &obstacles, keep_right.iter().copied());
    way_round(from, to, &blockers)
}

/// How circles are grown for the way round: by `inflate_m`, then circumscribed by their
/// `n_pol`-gon (so that the way clears the polygon's corners, which the MILP's rows see).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rounding {
    /// Added to every radius (m): the robot's radius and a margin.
    pub inflate_m: f64,
    /// Facets of the polygons whose corners the way clears.
    pub n_pol: usize,
}

impl Rounding {
    /// `obstacles` (passed on the shorter side), then `robots` (passed on the right unless
    /// that is a quarter turn longer), grown,
    /// keeping only those that may be in the way from any point within `reach_m` of `from` to
    /// `to` ([`Blocker::may_block`]): [`way_round`] from there gives the same way with these
    /// as with all of them.
    pub fn in_the_way(
        &self,
        from: &Point,
        to: &Point,
        reach_m: f64,
        obstacles: &[Obstruction],
        robots: impl IntoIterator<Item = crate::geometry::Circle>,
    ) -> Vec<Blocker> {
        // a piece's hull is grown only once the piece may block: the test needs its circle
        obstacles
            .iter()
            .map(|o| (self.blocker(&o.piece, false), o))
            .filter(|(b, _)| b.may_block(from, to, reach_m))
            .map(|(b, o)| Blocker {
                hull: o.corners.as_deref().map(|c| self.grown_hull(c)),
                ..b
            })
            .chain(
                robots
                    .into_iter()
                    .map(|c| self.blocker(&c, true))
                    .filter(|b| b.may_block(from, to, reach_m)),
            )
            .collect()
    }

    /// The circle `o` as the way round sees it.
    pub fn blocker(&self, o: &crate::geometry::Circle, keep_right: bool) -> Blocker {
        Blocker {
            centre: o.centre(),
            radius_m: crate::geometry::circumradius(o.radius_m + self.inflate_m, self.n_pol),
            keep_right,
            hull: None,
        }
    }

    /// A polygon of `corners` grown for the way round: its sides and corner facets moved out
    /// by the inflation (a little more), as the MILP's facet rows move them, so that the way
    /// goes round the corners those rows keep.
    pub(crate) fn grown_hull(&self, corners: &[Point]) -> std::sync::Arc<GrownPolygon> {
        let polygon = crate::polygon::Polygon::new(corners.to_vec());
        let facets = polygon.rounded_facets();
        let grown = crate::polygon::Polygon::grown_corners(&facets, HULL_GROWTH * self.inflate_m);
        std::sync::Arc::new(GrownPolygon {
            polygon,
            hull: convex_hull(&grown),
            inflate_m: self.inflate_m,
        })
    }
}

/// A circle that the way to a reference goes round, already grown ([`Rounding`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Blocker {
    /// Centre.
    pub centre: Point,
    /// Grown radius (m).
    pub radius_m: f64,
    /// Passed on the right (another robot) rather than on the shorter side (an obstacle).
    pub keep_right: bool,
    /// For a piece of a polygon: the polygon grown, gone round instead of the circle.
    pub hull: Option<std::sync::Arc<GrownPolygon>>,
}

/// A polygon grown for the way round.
#[derive(Debug, Clone, PartialEq)]
pub struct GrownPolygon {
    /// The polygon itself.
    polygon: crate::polygon::Polygon,
    /// The hull of its corners grown, counter-clockwise.
    pub(crate) hull: Vec<Point>,
    /// The growth of its sides (m).
    inflate_m: f64,
}

/// How much more than the inflation a polygon's sides are moved out for the way round: a
/// robot the rows keep at the inflation lies inside, and is lifted out first.
const HULL_GROWTH: f64 = 1.05;

impl Blocker {
    /// True when this circle can be in the way from any point within `reach_m` of `from`
    /// to `to`: only then can [`way_round`] go round it (the way's closest approach to the
    /// centre is then within the radius, and a start moved by `reach_m` moves the segment
    /// by at most that much).
    pub fn may_block(&self, from: &Point, to: &Point, reach_m: f64) -> bool {
        crate::geometry::segment_point_distance(from, to, &self.centre) < self.radius_m + reach_m
    }
}

/// The shortest way from `from` to `to` round the first of `blockers` in the way: its length
/// (m) and the bearing of its first leg (rad); see [`way_around`].
pub fn way_round(from: &Point, to: &Point, blockers: &[Blocker]) -> (f64, f64) {
    let len = from.distance(to);
    let (cos_d, sin_d) = if len > 0.0 {
        ((to.x_m - from.x_m) / len, (to.y_m - from.y_m) / len)
    } else {
        (1.0, 0.0)
    };
    let blocking = blockers
        .iter()
        .filter_map(|b| {
            // a reference inside the grown circle is gone round on the circle through it
            let (c, radius) = (b.centre, b.radius_m.min(to.distance(&b.centre)));
            let ahead = (c.x_m - from.x_m) * cos_d + (c.y_m - from.y_m) * sin_d;
            // distance along the segment to the closest approach; for a circle beyond `to`
            // that is `to`, which no circle here covers (the radius is at most its distance)
            let along = ahead.clamp(0.0, len);
            let closest = Point::new(from.x_m + along * cos_d, from.y_m + along * sin_d);
            (ahead > 0.0 && closest.distance(&c) < radius - 1e-9).then_some((
                along,
                c,
                radius,
                b.keep_right,
                b.hull.as_deref(),
            ))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let direct = (to.y_m - from.y_m).atan2(to.x_m - from.x_m);
    let Some((_, c, rho, right, hull)) = blocking else {
        return (len, direct);
    };
    hull.and_then(|h| round_hull(from, to, h))
        .unwrap_or_else(|| round_circle(from, to, &c, rho, right, direct))
}

/// The shortest way round a grown polygon from `from` to `to`: along the shorter of the two
/// chains of the hull of both points and its grown corners; (length, bearing of the first
/// leg). A start within the growth (a robot along the polygon) is first lifted straight out
/// to it, so that the first leg runs along the side. `None` when `to` lies within the growth.
fn round_hull(from: &Point, to: &Point, grown: &GrownPolygon) -> Option<(f64, f64)> {
    if grown.polygon.signed_distance(to) < grown.inflate_m {
        return None;
    }
    let (start, lift_m) = lifted(from, grown)?;
    let mut cloud = grown.hull.clone();
    cloud.push(start);
    cloud.push(*to);
    let ring = convex_hull(&cloud);
    let ia = ring.iter().position(|p| *p == start)?;
    let ib = ring.iter().position(|p| p == to)?;
    let n = ring.len();
    let chain = |step: usize| {
        let (mut k, mut length) = (ia, 0.0);
        while k != ib {
            let next = (k + step) % n;
            length += ring[k].distance(&ring[next]);
            k = next;
        }
        // the first corner on the way not within a hair of the start: a corner the robot
        // is at gives no bearing
        let mut k = (ia + step) % n;
        while k != ib && ring[k].distance(&start) < grown.inflate_m / 4.0 {
            k = (k + step) % n;
        }
        let first = ring[k];
        (
            lift_m + length,
            (first.y_m - start.y_m).atan2(first.x_m - start.x_m),
        )
    };
    let (ccw, cw) = (chain(1), chain(n - 1));
    Some(if ccw.0 <= cw.0 { ccw } else { cw })
}

/// `from`, or, when it lies within the grown polygon (a robot along a side), its projection
/// onto the nearest side of the hull, a hair outside, and how far that is: the way then runs
/// along that side.
pub(crate) fn lifted(from: &Point, grown: &GrownPolygon) -> Option<(Point, f64)> {
    let hull = &grown.hull;
    let n = hull.len();
    let side = |k: usize| (hull[k], hull[(k + 1) % n]);
    let inside = (0..n).all(|k| {
        let (a, b) = side(k);
        (b.x_m - a.x_m) * (from.y_m - a.y_m) - (b.y_m - a.y_m) * (from.x_m - a.x_m) >= -1e-12
    });
    if !inside {
        return Some((*from, 0.0));
    }
    let nearest = (0..n).min_by(|&x, &y| {
        let d = |k: usize| {
            let (a, b) = side(k);
            crate::geometry::segment_point_distance(&a, &b, from)
        };
        d(x).total_cmp(&d(y))
    })?;
    let (a, b) = side(nearest);
    let along = b - a;
    let len = along.norm();
    if len <= 0.0 {
        return None;
    }
    let s = ((*from - a).dot(&along) / (len * len)).clamp(0.0, 1.0);
    // outward: the right of a counter-clockwise side
    let (nx, ny) = (along.y / len, -along.x / len);
    let p = Point::new(
        a.x_m + s * along.x + LIFT_M * nx,
        a.y_m + s * along.y + LIFT_M * ny,
    );
    Some((p, p.distance(from)))
}

/// How far outside the hull a lifted start is put (m).
const LIFT_M: f64 = 1e-4;

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's
/// monotone chain).
fn convex_hull(points: &[Point]) -> Vec<Point> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x_m.total_cmp(&b.x_m).then(a.y_m.total_cmp(&b.y_m)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Point, a: &Point, b: &Point| {
        (a.x_m - o.x_m) * (b.y_m - o.y_m) - (a.y_m - o.y_m) * (b.x_m - o.x_m)
    };
    let mut hull: Vec<Point> = Vec::with_capacity(2 * pts.len());
    for pass in [false, true] {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Point>> = if pass {
            Box::new(pts.iter().rev())
        } else {
            Box::new(pts.iter())
        };
        for p in ordered {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

/// The shortest way round the circle of radius `rho` about `c` (tangent, arc, tangent), on
/// the shorter side or, with `left`, with the circle on the left unless that side is longer
/// by more than a quarter turn round the circle: (length, bearing of the first leg). From
/// inside the circle the first leg runs along it.
fn round_circle(
    from: &Point,
    to: &Point,
    c: &Point,
    rho: f64,
    left: bool,
    direct: f64,
) -> (f64, f64) {
    let (df, dt) = (from.distance(c), to.distance(c));
    let alpha_f = (from.y_m - c.y_m).atan2(from.x_m - c.x_m);
    let alpha_t = (to.y_m - c.y_m).atan2(to.x_m - c.x_m);
    // half-angle at the centre between a point and its tangent point
    let (open_f, leg_f) = if df > rho {
        ((rho / df).acos(), (df * df - rho * rho).sqrt())
    } else {
        (0.0, 0.0)
    };
    let open_t = (rho / dt).acos();
    let leg_t = (dt * dt - rho * rho).sqrt();
    // side +1 goes round counter-clockwise about the centre: the circle on the left
    let mut ways = [(f64::INFINITY, direct); 2];
    for (k, side) in [1.0, -1.0].into_iter().enumerate() {
        let beta_f = alpha_f + side * open_f;
        let beta_t = alpha_t - side * open_t;
        let arc = (side * (beta_t - beta_f)).rem_euclid(std::f64::consts::TAU);
        let length = leg_f + rho * arc + leg_t;
        let bearing = if df > rho {
            let tx = c.x_m + rho * beta_f.cos();
            let ty = c.y_m + rho * beta_f.sin();
            (ty - from.y_m).atan2(tx - from.x_m)
        } else {
            alpha_f + side * std::f64::consts::FRAC_PI_2
        };
        if length.is_finite() {
            ways[k] = (length, bearing);
        }
    }
    // the convention keeps the circle on the left unless that way is a quarter turn
    // round it longer than the other
    let [left_way, right_way] = ways;
    let keep_left = left && left_way.0 <= right_way.0 + rho * std::f64::consts::FRAC_PI_2;
    let chosen = if keep_left || left_way.0 <= right_way.0 {
        left_way
    } else {
        right_way
    };
    if chosen.0.is_finite() {
        chosen
    } else {
        (from.distance(to), direct)
    }
}

/// The terminal cost-to-go of the enumerated MILP and the DVZ search: the sum of the
/// distances still to come if the robot turned on the spot to the bearing of the way to its
/// reference ([`way_around`]) and drove it at full speed,
/// b L |theta_N - bearing| / (omega_max T) + a L^2 / (2 v_max T) (0 and 0: the paper's
/// cost (10)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostToGo {
    /// a, the scale of the distance part.
    pub distance_scale: f64,
    /// b, the scale of the heading part.
    pub heading_scale: f64,
    /// How much the obstacles are grown for the way round (m): the robot radius and a margin.
    pub inflate_m: f64,
    /// Facets of the polygons whose corners the way round clears.
    pub n_pol: usize,
    /// v_max (m/s).
    pub v_max_mps: f64,
    /// omega_max (rad/s).
    pub w_max_radps: f64,
    /// T (s).
    pub sample_time_s: f64,
}

impl CostToGo {
    /// True when both scales are 0: the paper's cost (10) alone, no cost-to-go.
    pub fn is_zero(&self) -> bool {
        self.distance_scale <= 0.0 && self.heading_scale <= 0.0
    }

    /// How this cost-to-go grows circles for the way round.
    pub fn rounding(&self) -> Rounding {
        Rounding {
            inflate_m: self.inflate_m,
            n_pol: self.n_pol,
        }
    }

    /// The cost-to-go of a robot ending at `end`, heading for `reference`, round `blockers`
    /// (obstacles on the shorter side, other robots on the right as [`way_round`] says).
    pub fn eval(&self, blockers: &[Blocker], end: &crate::model::Pose, reference: &Point) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let (length, bearing) = way_round(&end.point(), reference, blockers);
        self.price(length, bearing, end.theta_rad)
    }

    /// The cost-to-go of a robot ending at `end` on a way that runs round `blockers` to
    /// `target` and on for `rest_m` (a route's first corner and the rest of it,
    /// `crate::routes`), its heading part measured from `bearing_rad` when given (the bearing
    /// of the way from where the robot stands, the same for every candidate of the sample),
    /// else from the way's bearing at `end`.
    pub(crate) fn eval_from(
        &self,
        blockers: &[Blocker],
        end: &crate::model::Pose,
        target: &Point,
        rest_m: f64,
        bearing_rad: Option<f64>,
    ) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let (to_target, at_end) = way_round(&end.point(), target, blockers);
        self.price(
            to_target + rest_m,
            bearing_rad.unwrap_or(at_end),
            end.theta_rad,
        )
    }

    /// b L |theta - bearing| / (omega_max T) + a L^2 / (2 v_max T) for a way of `length_m`.
    fn price(&self, length_m: f64, bearing_rad: f64, theta_rad: f64) -> f64 {
        let (a, b) = (self.distance_scale, self.heading_scale);
        let turn = crate::model::wrap_angle(bearing_rad - theta_rad).abs();
        let heading =
            heading_cost_to_go_weight(b, length_m, self.w_max_radps, self.sample_time_s) * turn;
        let distance = if self.v_max_mps > 0.0 {
            a * length_m * length_m / (2.0 * self.v_max_mps * self.sample_time_s)
        } else {
            0.0
        };
        heading + distance
    }
}

#[cfg(test)]
/// The bearing of [`way_around_obstacles`]: the heading of the terminal heading cost-to-go.
pub fn bearing_around_obstacles(
    from: &Point,
    to: &Point,
    obstacles: &[crate::geometry::Circle],
    inflate_m: f64,
    n_pol: usize,
) -> f64 {
    way_around_obstacles(from, to, obstacles, inflate_m, n_pol).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Circle;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_circles_that_may_block_give_the_same_way_as_all_of_them(
            (fx, fy, tx, ty) in (-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0),
            (reach, angle, along) in (0.0f64..0.4, -3.2f64..3.2, 0.0f64..1.0),
            circles in proptest::collection::vec((-2.5f64..2.5, -2.5f64..2.5, 0.02f64..0.4, any::<bool>()), 0..12),
        ) {
            let (from, to) = (Point::new(fx, fy), Point::new(tx, ty));
            // an end anywhere within `reach` of `from`
            let end = Point::new(fx + reach * along * angle.cos(), fy + reach * along * angle.sin());
            let rounding = Rounding { inflate_m: 0.06, n_pol: 8 };
            let of_kind = |right: bool| -> Vec<Circle> {
                circles
                    .iter()
                    .filter(|c| c.3 == right)
                    .map(|&(x, y, r, _)| Circle::new(x, y, r))
                    .collect()
            };
            let (obstacles, robots) = (of_kind(false), of_kind(true));
            let obstacles: Vec<Obstruction> = obstacles.iter().map(|&c| c.into()).collect();
            let all: Vec<Blocker> = obstacles
                .iter()
                .map(|o| rounding.blocker(&o.piece, false))
                .chain(robots.iter().map(|o| rounding.blocker(o, true)))
                .collect();
            let kept = rounding.in_the_way(&from, &to, reach, &obstacles, robots.iter().copied());
            prop_assert_eq!(way_round(&end, &to, &kept), way_round(&end, &to, &all));
        }
    }

    #[test]
    fn bearing_goes_round_a_blocking_obstacle() {
        let from = Point::new(-0.5, 0.0);
        let to = Point::new(0.5, 0.01);
        // free: straight at the target
        assert!(
            (bearing_around_obstacles(&from, &to, &[], 0.06, 8) - (0.01f64).atan2(1.0)).abs()
                < 1e-12
        );
        // blocked by a circle of inflated radius 0.2 (0.2 / cos(pi/8) with its octagon's
        // corners) centred on the segment, slightly below
        let obs = [Circle::new(0.0, -0.02, 0.14)];
        let b = bearing_around_obstacles(&from, &to, &obs, 0.06, 8);
        let radius = 0.2 / (std::f64::consts::PI / 8.0).cos();
        let tangent = (radius / 0.5f64.hypot(0.02)).asin() + (-0.02f64).atan2(0.5);
        assert!(
            (b - tangent).abs() < 1e-9,
            "{b} vs {tangent}: passes above, the shorter side"
        );
        // an obstacle behind does not matter
        let behind = [Circle::new(-0.8, 0.0, 0.1)];
        assert!(
            (bearing_around_obstacles(&from, &to, &behind, 0.06, 8) - (0.01f64).atan2(1.0)).abs()
                < 1e-12
        );
    }

    #[test]
    fn a_reference_within_the_growth_is_reached_round_the_obstacle_not_through_it() {
        // seed 1's cardioid, 21.4 s: the reference 0.149 m from an obstacle's centre, inside
        // its grown circle (0.087 m + 0.0616 m, with the octagon's corners 0.161 m), the robot
        // on the far side of the obstacle from it, 0.152 m from the centre
        let obs = [Circle::new(0.708, -0.594, 0.087)];
        let (from, to) = (Point::new(0.557, -0.610), Point::new(0.650, -0.457));
        let direct = (to.y_m - from.y_m).atan2(to.x_m - from.x_m);
        let (l, b) = way_around(&from, &to, &obs, &[], 0.0616, 8);
        assert!(l > from.distance(&to) + 0.01, "{l}: round, not straight");
        // the first leg runs along the circle through the reference, anticlockwise of the
        // straight line (the robot is west of the centre, the reference north-west)
        assert!(
            b > direct + 0.3,
            "bearing {b} against the straight {direct}"
        );
        // the same reference approached from its own side is straight at it
        let near = Point::new(0.55, -0.30);
        let (l, b) = way_around(&near, &to, &obs, &[], 0.0616, 8);
        assert!((l - near.distance(&to)).abs() < 1e-12);
        assert!((b - (to.y_m - near.y_m).atan2(to.x_m - near.x_m)).abs() < 1e-12);
    }

    #[test]
    fn other_robots_are_passed_on_the_right() {
        let (from, to) = (Point::new(-1.0, 0.0), Point::new(1.0, 0.0));
        for y in [0.01, -0.01] {
            let robot = [Circle::new(0.0, y, 0.2)];
            // an obstacle goes round the shorter side, away from its centre
            let (_, b) = way_around(&from, &to, &robot, &[], 0.0, 64);
            assert!(b * y < 0.0, "obstacle at y = {y}: bearing {b}");
            // a robot always on the right: heading east, that is below
            let (_, b) = way_around(&from, &to, &[], &robot, 0.0, 64);
            assert!(b < 0.0, "robot at y = {y}: bearing {b}");
        }
        // beside a robot, with the reference past it on the far side, the convention's way is
        // more than a quarter turn round it longer (0.866 m against 0.414 m): the shorter
        // side is taken; head-on (the two ways equally long) the convention holds
        let (beside, robot) = (Point::new(0.0, 0.0), [Circle::new(-0.2, 0.0, 0.19)]);
        let (l, b) = way_around(&beside, &Point::new(-0.3, -0.25), &[], &robot, 0.0, 1 << 20);
        assert!(
            (l - 0.414).abs() < 1e-3 && b < 0.0,
            "length {l}, bearing {b}"
        );
        let (l, b) = way_around(&beside, &Point::new(-0.45, 0.0), &[], &robot, 0.0, 1 << 20);
        assert!(
            (l - 0.627).abs() < 1e-3 && b > 0.0,
            "length {l}, bearing {b}"
        );
        // the length of the way round is the tangents plus the arc
        let (l, _) = way_around(&from, &to, &[Circle::new(0.0, 0.0, 0.5)], &[], 0.0, 1 << 20);
        let expected = 2.0 * (1.0f64 - 0.25).sqrt() + 0.5 * std::f64::consts::FRAC_PI_3;
        assert!((l - expected).abs() < 1e-6, "{l} vs {expected}");
    }
}
