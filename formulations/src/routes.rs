//! The shortest way to a reference through the static obstacles: a visibility graph of their
//! outlines grown as the way round grows them (`docs/formulation.md`, section 3). Where the
//! straight line to a reference crosses an obstacle, the cost-to-go heads for the route's
//! first corner and adds the rest of the route, so that a robot behind a wall with a circle
//! beside it, or in a pocket of two obstacles, is led out instead of standing at the wall.

use crate::geometry::{circumradius, segment_point_distance, Arena, Circle};
use crate::model::Point;
use crate::polygon::{cross, ring_sides};
use crate::problem::Scene;
use crate::way_around::{lifted, GrownPolygon, Rounding};
use std::sync::Arc;

/// Corners of the polygon a grown circle is drawn as in the graph (its sides touch the circle).
const CIRCLE_CORNERS: usize = 12;
/// How far inside an outline a point must be to count as inside it (m): points on an
/// outline, and segments along one, are outside.
const INSIDE_M: f64 = 1e-9;
/// Most corners a scene's outlines may have in all for it to have a route map (16 circles, or
/// 3 circles and 9 walls): the build tests every pair of corners against every side, each
/// query every corner. A polygon's outline has its sides and 3 corners more at each of its
/// corners.
const MAX_ROUTE_CORNERS: usize = 192;
/// How far beyond a circle's corners a start within them is lifted (m).
const LIFT_M: f64 = 1e-6;

/// A grown obstacle outline.
#[derive(Debug, Clone, PartialEq)]
enum Outline {
    /// A circle: centre and grown radius.
    Disc { centre: Point, radius_m: f64 },
    /// A convex polygon grown as the way round grows it.
    Hull(Arc<GrownPolygon>),
}

impl Outline {
    /// True when `p` lies inside, more than [`INSIDE_M`] from the outline.
    fn contains(&self, p: &Point) -> bool {
        match self {
            Self::Disc { centre, radius_m } => p.distance(centre) < radius_m - INSIDE_M,
            Self::Hull(grown) => {
                ring_sides(&grown.hull).all(|(a, b)| left_of(&a, &b, p) > INSIDE_M)
            }
        }
    }

    /// True when `p` lies inside the polygon the graph draws the outline as (a circle's
    /// corners lie outside the circle): a start there is lifted out first.
    fn holds(&self, p: &Point) -> bool {
        match self {
            Self::Disc { centre, radius_m } => {
                p.distance(centre) < circumradius(*radius_m, CIRCLE_CORNERS)
            }
            Self::Hull(_) => self.contains(p),
        }
    }

    /// `p` moved straight out of the outline's drawn polygon, a hair beyond it: out from a
    /// circle's centre to its corners' circle, or onto the nearest side of a hull (as the
    /// way round lifts it).
    fn lift(&self, p: &Point) -> Point {
        match self {
            Self::Disc { centre, radius_m } => {
                let out = *p - *centre;
                let r = circumradius(*radius_m, CIRCLE_CORNERS) + LIFT_M;
                let dir = if out.norm() > 0.0 {
                    out / out.norm()
                } else {
                    nalgebra::Vector2::new(1.0, 0.0)
                };
                Point::new(centre.x_m + r * dir.x, centre.y_m + r * dir.y)
            }
            Self::Hull(grown) => lifted(p, grown).map_or(*p, |(q, _)| q),
        }
    }

    /// True when the segment from `a` to `b` runs through the inside.
    fn blocks(&self, a: &Point, b: &Point) -> bool {
        match self {
            Self::Disc { centre, radius_m } => {
                segment_point_distance(a, b, centre) < radius_m - INSIDE_M
            }
            Self::Hull(grown) => crosses_hull(&grown.hull, a, b),
        }
    }

    /// The corners the graph may route through.
    fn corners(&self) -> Vec<Point> {
        match self {
            Self::Disc { centre, radius_m } => {
                let r = circumradius(*radius_m, CIRCLE_CORNERS);
                (0..CIRCLE_CORNERS)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / CIRCLE_CORNERS as f64;
                        Point::new(centre.x_m + r * a.cos(), centre.y_m + r * a.sin())
                    })
                    .collect()
            }
            Self::Hull(grown) => grown.hull.clone(),
        }
    }
}

/// (b - a) x (p - a): positive when `p` lies left of the line from `a` to `b`.
fn left_of(a: &Point, b: &Point, p: &Point) -> f64 {
    cross(*b - *a, *p - *a)
}

/// True when the segment from `a` to `b` runs through the inside of the convex polygon
/// `corners` (counter-clockwise): the part of it left of every side, by more than
/// [`INSIDE_M`], is not empty (Cyrus-Beck clipping).
fn crosses_hull(corners: &[Point], a: &Point, b: &Point) -> bool {
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for (p, q) in ring_sides(corners) {
        // inside of this side: left_of(p, q, x) > INSIDE_M, linear along the segment
        let at_a = left_of(&p, &q, a) - INSIDE_M;
        let at_b = left_of(&p, &q, b) - INSIDE_M;
        if at_a <= 0.0 && at_b <= 0.0 {
            return false;
        }
        if at_a <= 0.0 {
            enter = enter.max(at_a / (at_a - at_b));
        } else if at_b <= 0.0 {
            leave = leave.min(at_a / (at_a - at_b));
        }
        if enter >= leave {
            return false;
        }
    }
    true
}

/// The first corner of the way to a reference whose straight line is blocked, and the
/// length of the route from that corner on (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Via {
    /// Where the robot heads first.
    pub point: Point,
    /// The route's length from there to the reference (m).
    pub rest_m: f64,
}

/// The visibility graph of a scene's static obstacles, built once per scene: the grown
/// outlines, their corners that lie in the arena and in no other outline, and which corners
/// see each other.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RouteMap {
    outlines: Vec<Outline>,
    corners: Vec<Point>,
    /// Per corner, the corners it sees and how far each is.
    edges: Vec<Vec<(usize, f64)>>,
}

impl RouteMap {
    /// The graph of `scene`'s circles and polygons, grown by `rounding` (circles to their
    /// n_pol-gon's corners, polygons as the way round grows them); `None` when their outlines
    /// have more than [`MAX_ROUTE_CORNERS`] corners in all.
    pub fn new(scene: &Scene, rounding: &Rounding) -> Option<Self> {
        let mut outlines: Vec<Outline> = scene
            .obstacles
            .iter()
            .map(|o| Outline::Disc {
                centre: o.centre(),
                radius_m: rounding.blocker(o, false).radius_m,
            })
            .collect();
        outlines.extend(
            scene
                .polygons
                .iter()
                .map(|p| Outline::Hull(rounding.grown_hull(&p.vertices))),
        );
        let all: Vec<Point> = outlines.iter().flat_map(Outline::corners).collect();
        if all.len() > MAX_ROUTE_CORNERS {
            return None;
        }
        let corners: Vec<Point> = all
            .into_iter()
            .filter(|c| in_arena(&scene.arena, c) && !outlines.iter().any(|o| o.contains(c)))
            .collect();
        let mut edges = vec![Vec::new(); corners.len()];
        for a in 0..corners.len() {
            for b in (a + 1)..corners.len() {
                let (p, q) = (corners[a], corners[b]);
                if !outlines.iter().any(|o| o.blocks(&p, &q)) {
                    let d = p.distance(&q);
                    edges[a].push((b, d));
                    edges[b].push((a, d));
                }
            }
        }
        Some(Self {
            outlines,
            corners,
            edges,
        })
    }

    /// True when no outline lies across the segment from `from` to `to`, but those marked
    /// `ignored` (those that hold a reference close to an obstacle).
    fn sees(&self, from: &Point, to: &Point, ignored: &[bool]) -> bool {
        self.outlines
            .iter()
            .zip(ignored)
            .all(|(o, &skip)| skip || !o.blocks(from, to))
    }

    /// `from` lifted out of every outline that holds it (a robot along an obstacle), in
    /// turn.
    fn lifted(&self, from: &Point) -> Point {
        self.outlines
            .iter()
            .fold(*from, |p, o| if o.holds(&p) { o.lift(&p) } else { p })
    }

    /// Where a robot at `from` heads first on the shortest route to `to` and the rest of
    /// it; `None` when the straight line is free (or no route is found): then the way round
    /// is as before. A robot within an outline is lifted out of it first; a first corner
    /// within `near_m` of it (the robot is at it) is passed on to the next. The route keeps
    /// out of the discs `gives_way_to` (other robots): no corner in one, no leg or edge into
    /// one, but for a disc over `to` (ignored) and one over the start (only the legs further
    /// into it are barred).
    pub fn via(
        &self,
        from: &Point,
        to: &Point,
        near_m: f64,
        gives_way_to: &[Circle],
    ) -> Option<Via> {
        let start = self.lifted(from);
        let at_start: Vec<bool> = self.outlines.iter().map(|o| o.contains(&start)).collect();
        let at_to: Vec<bool> = self.outlines.iter().map(|o| o.contains(to)).collect();
        let either: Vec<bool> = at_start.iter().zip(&at_to).map(|(a, b)| *a || *b).collect();
        if self.sees(&start, to, &either) {
            return None;
        }
        // a disc over the reference is not given way to (its robot stands there); one over
        // the start only bars the ways into it
        let discs: Vec<Circle> = gives_way_to
            .iter()
            .filter(|d| to.distance(&d.centre()) >= d.radius_m)
            .copied()
            .collect();
        let from_start: Vec<Circle> = discs
            .iter()
            .map(|d| {
                let r = d.radius_m.min(start.distance(&d.centre()) - INSIDE_M);
                Circle::new(d.x_m, d.y_m, r)
            })
            .collect();
        let (rest, next) = self.to_target(to, &at_to, &discs);
        // the corner that gives the shortest route, seen from the start
        let first = (0..self.corners.len())
            .filter(|&k| {
                rest[k].is_finite()
                    && self.sees(&start, &self.corners[k], &at_start)
                    && clear_of(&from_start, &start, &self.corners[k])
            })
            .min_by(|&a, &b| {
                let len = |k: usize| start.distance(&self.corners[k]) + rest[k];
                len(a).total_cmp(&len(b))
            })?;
        let mut k = first;
        while start.distance(&self.corners[k]) < near_m {
            match next[k] {
                Some(n) => k = n,
                None => {
                    return Some(Via {
                        point: *to,
                        rest_m: 0.0,
                    })
                }
            }
        }
        Some(Via {
            point: self.corners[k],
            rest_m: rest[k],
        })
    }

    /// Every corner's route length to `to` and the next corner on it (`None`: straight to
    /// `to`), by Dijkstra's method from `to` over the graph.
    fn to_target(
        &self,
        to: &Point,
        at_to: &[bool],
        discs: &[Circle],
    ) -> (Vec<f64>, Vec<Option<usize>>) {
        let n = self.corners.len();
        let mut rest = vec![f64::INFINITY; n];
        let mut next: Vec<Option<usize>> = vec![None; n];
        for (k, c) in self.corners.iter().enumerate() {
            if self.sees(c, to, at_to) && clear_of(discs, c, to) {
                rest[k] = c.distance(to);
            }
        }
        let mut done = vec![false; n];
        // dense Dijkstra: a scene's corners are a few dozen
        while let Some(k) = (0..n)
            .filter(|&k| !done[k] && rest[k].is_finite())
            .min_by(|&a, &b| rest[a].total_cmp(&rest[b]))
        {
            done[k] = true;
            for &(m, d) in &self.edges[k] {
                if rest[k] + d < rest[m] && clear_of(discs, &self.corners[k], &self.corners[m]) {
                    rest[m] = rest[k] + d;
                    next[m] = Some(k);
                }
            }
        }
        (rest, next)
    }
}

/// True when the segment from `a` to `b` keeps out of every disc of `discs`.
fn clear_of(discs: &[Circle], a: &Point, b: &Point) -> bool {
    discs
        .iter()
        .all(|d| segment_point_distance(a, b, &d.centre()) >= d.radius_m)
}

/// True when `p` lies within the arena.
fn in_arena(arena: &Arena, p: &Point) -> bool {
    (arena.x_min_m..=arena.x_max_m).contains(&p.x_m)
        && (arena.y_min_m..=arena.y_max_m).contains(&p.y_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotParams;
    use crate::polygon::Polygon;

    fn rounding() -> Rounding {
        Rounding {
            inflate_m: 0.06,
            n_pol: 8,
        }
    }

    fn scene(obstacles: Vec<Circle>, polygons: Vec<Polygon>) -> Scene {
        let mut s = Scene::robotarium(RobotParams::default(), obstacles);
        s.polygons = polygons;
        s
    }

    fn map_of(obstacles: Vec<Circle>, polygons: Vec<Polygon>) -> RouteMap {
        RouteMap::new(&scene(obstacles, polygons), &rounding()).expect("within the corners")
    }

    #[test]
    fn a_scene_of_too_many_corners_has_no_map() {
        // 16 circles are 192 corners; one more circle, or a polygon of 64 vertices (256
        // facets), is too many
        let circles = |n: usize| -> Vec<Circle> {
            (0..n)
                .map(|k| Circle::new(-1.4 + 0.17 * k as f64, 0.0, 0.05))
                .collect()
        };
        assert!(RouteMap::new(&scene(circles(16), vec![]), &rounding()).is_some());
        assert!(RouteMap::new(&scene(circles(17), vec![]), &rounding()).is_none());
        let round: Vec<Point> = (0..64)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 64.0;
                Point::new(0.3 * a.cos(), 0.3 * a.sin())
            })
            .collect();
        let polygon = Polygon::new(round);
        assert!(RouteMap::new(&scene(vec![], vec![polygon]), &rounding()).is_none());
    }

    #[test]
    fn a_robot_given_way_to_in_the_gap_sends_the_route_round_the_other_side() {
        // a circle straight across the way: the route passes one side of it; with another
        // robot's disc over that side's first corner, the other side; a disc over the
        // reference is not given way to, and one over the start bars only the ways into it
        let map = map_of(vec![Circle::new(0.0, 0.0, 0.1)], vec![]);
        let (from, to) = (Point::new(-0.6, 0.0), Point::new(0.6, 0.0));
        let free = map.via(&from, &to, 0.01, &[]).expect("blocked");
        let other = Circle::new(free.point.x_m, free.point.y_m, 0.1);
        let given_way = map.via(&from, &to, 0.01, &[other]).expect("blocked");
        assert!(
            free.point.y_m * given_way.point.y_m < 0.0,
            "{free:?} then {given_way:?}"
        );
        let on_goal = Circle::new(to.x_m, to.y_m, 0.3);
        assert_eq!(map.via(&from, &to, 0.01, &[on_goal]), Some(free));
        // a disc whose edge the start is on, on the far side from the circle
        let behind = Circle::new(from.x_m - 0.1, from.y_m, 0.1 + 1e-3);
        assert_eq!(map.via(&from, &to, 0.01, &[behind]), Some(free));
    }

    #[test]
    fn a_free_line_needs_no_route() {
        let map = map_of(vec![Circle::new(0.0, 0.5, 0.1)], vec![]);
        assert_eq!(
            map.via(&Point::new(-1.0, 0.0), &Point::new(1.0, 0.0), 0.01, &[]),
            None
        );
    }

    #[test]
    fn a_wall_with_a_circle_at_one_end_is_gone_round_the_other_end() {
        // a wall across the way from y = -0.2 to 0.3, a wide circle closing the gap above it
        let wall = Polygon::wall(Point::new(0.0, -0.2), Point::new(0.0, 0.3), 0.04);
        let circle = Circle::new(0.0, 0.6, 0.25);
        let map = map_of(vec![circle], vec![wall]);
        let (from, to) = (Point::new(-0.5, 0.2), Point::new(0.5, 0.2));
        let via = map.via(&from, &to, 0.01, &[]).expect("blocked");
        // round the lower end, though the upper is nearer the line: it is closed
        assert!(via.point.y_m < -0.2, "{via:?}");
        let length = from.distance(&via.point) + via.rest_m;
        // longer than the straight line, and about the two legs round the lower end
        let bottom = Point::new(0.0, -0.2 - 0.02 - 0.06 * 1.05);
        let round = from.distance(&bottom) + bottom.distance(&to);
        assert!(
            length > round - 0.01 && length < round + 0.05,
            "{length} against {round}"
        );
        // every leg of the route is free: the corner sees the start
        assert!(map.sees(&from, &via.point, &[false, false]));
    }

    #[test]
    fn a_robot_along_a_circle_is_routed_on_round_it_not_back() {
        // a robot just outside the grown circle (0.1732 m) but within its 12-gon's corners
        // (0.1793 m), 5 degrees east of north, its goal past the circle to the south-east:
        // the corner ahead (60 degrees) is hidden by the circle from where it stands
        let map = map_of(vec![Circle::new(0.0, 0.0, 0.1)], vec![]);
        let a = 85f64.to_radians();
        let (from, to) = (
            Point::new(0.1735 * a.cos(), 0.1735 * a.sin()),
            Point::new(0.6, -0.15),
        );
        let via = map.via(&from, &to, 0.01, &[]).expect("blocked");
        assert!(via.point.x_m > 0.05, "on to the corner ahead: {via:?}");
        let length = from.distance(&via.point) + via.rest_m;
        assert!(length < 0.9, "{length}");
    }

    #[test]
    fn a_robot_at_a_corner_heads_for_the_next() {
        let wall = Polygon::wall(Point::new(0.0, -0.4), Point::new(0.0, 0.4), 0.04);
        let map = map_of(vec![], vec![wall]);
        let to = Point::new(0.5, 0.0);
        let from = Point::new(-0.5, 0.0);
        let first = map.via(&from, &to, 0.01, &[]).expect("blocked");
        // standing on that corner, the robot is sent on
        let on = Point::new(first.point.x_m - 0.001, first.point.y_m);
        let next = map.via(&on, &to, 0.01, &[]);
        assert!(next.is_none_or(|v| v.point != first.point), "{next:?}");
    }

    #[test]
    fn segments_along_an_outline_are_free_and_through_it_are_not() {
        let square = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        assert!(!crosses_hull(&square, &square[0], &square[1]));
        assert!(!crosses_hull(
            &square,
            &Point::new(-1.0, 0.0),
            &Point::new(2.0, 0.0)
        ));
        assert!(crosses_hull(&square, &square[0], &square[2]));
        assert!(crosses_hull(
            &square,
            &Point::new(-1.0, 0.5),
            &Point::new(2.0, 0.5)
        ));
        assert!(!crosses_hull(
            &square,
            &Point::new(-1.0, 1.5),
            &Point::new(2.0, 1.5)
        ));
    }
}
