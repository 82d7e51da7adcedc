//! How far a robot could drive straight on from the end of a candidate before it met an
//! obstacle, a wall, the arena's edge or another robot as it stands: the length of the
//! "driving on" way that the escape price follows (`docs/formulation.md`, section 12, "Ways
//! on").

use crate::check::CHECK_TOLERANCE_M;
use crate::geometry::{Arena, Circle};
use crate::model::{Point, Pose};
use crate::polygon::Polygon;
use crate::problem::Scene;

/// Bisection steps for the first point of a straight way that comes too near a polygon.
const POLYGON_STEPS: usize = 10;

/// What robot `i`'s straight ways on, at most `length_m` long from any end within its reach,
/// could run into: the circles (obstacles and the other robots as they stand, grown by the
/// robot's radius and the exact check's tolerance) and the polygons near enough, found once
/// for all its candidates.
pub(crate) struct Open<'a> {
    scene: &'a Scene,
    circles: Vec<Circle>,
    polygons: Vec<&'a Polygon>,
    length_m: f64,
}

impl<'a> Open<'a> {
    /// What the ways on of at most `length_m` of robot `i` of `robots` (where they stand;
    /// `others`: robots outside the problem), from ends within `reach_m` of it, could meet
    /// (nothing for ways of no length).
    pub fn of(
        scene: &'a Scene,
        robots: &[Point],
        others: &[Point],
        i: usize,
        reach_m: f64,
        length_m: f64,
    ) -> Self {
        if length_m <= 0.0 {
            return Open {
                scene,
                circles: Vec::new(),
                polygons: Vec::new(),
                length_m: 0.0,
            };
        }
        let r = scene.robot.radius_m + CHECK_TOLERANCE_M;
        let start = robots[i];
        let within = reach_m + length_m;
        let other_robots = robots
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, p)| p)
            .chain(others)
            .map(|p| Circle::new(p.x_m, p.y_m, scene.robot.radius_m));
        let circles = scene
            .obstacles
            .iter()
            .copied()
            .chain(other_robots)
            .map(|c| Circle::new(c.x_m, c.y_m, c.radius_m + r))
            .filter(|c| start.distance(&c.centre()) - c.radius_m < within)
            .collect();
        let polygons = scene
            .polygons
            .iter()
            .filter(|p| p.signed_distance(&start) - r < within)
            .collect();
        Open {
            scene,
            circles,
            polygons,
            length_m,
        }
    }

    /// How far (m, at most the length asked for) the robot at `end` can drive along its
    /// heading with its disc clear of everything found and within the arena.
    pub fn ahead_m(&self, end: &Pose) -> f64 {
        let r = self.scene.robot.radius_m + CHECK_TOLERANCE_M;
        let (from, dir) = (end.point(), (end.theta_rad.cos(), end.theta_rad.sin()));
        let at = |t: f64| Point::new(from.x_m + dir.0 * t, from.y_m + dir.1 * t);
        let mut open = self
            .length_m
            .min(arena_ahead_m(&self.scene.arena, &from, dir, r));
        for o in &self.circles {
            open = open.min(circle_ahead_m(&from, dir, o));
        }
        for p in &self.polygons {
            if !p.segment_nearer(&from, &at(open), 0.0, r) {
                continue;
            }
            let (mut clear, mut blocked) = (0.0, open);
            for _ in 0..POLYGON_STEPS {
                let mid = 0.5 * (clear + blocked);
                if !p.segment_nearer(&from, &at(mid), 0.0, r) {
                    clear = mid;
                } else {
                    blocked = mid;
                }
            }
            open = clear;
        }
        open
    }
}

/// How far from `from` along the unit direction `(c, s)` a point stays outside the circle
/// `o` (infinity when the line misses it or it lies behind; 0 from inside it).
fn circle_ahead_m(from: &Point, (c, s): (f64, f64), o: &Circle) -> f64 {
    let (dx, dy) = (o.x_m - from.x_m, o.y_m - from.y_m);
    let along = dx * c + dy * s;
    let off2 = dx * dx + dy * dy - along * along;
    let r2 = o.radius_m * o.radius_m;
    if dx * dx + dy * dy <= r2 {
        return 0.0;
    }
    if along <= 0.0 || off2 >= r2 {
        return f64::INFINITY;
    }
    along - (r2 - off2).sqrt()
}

/// How far from `from` along `(c, s)` a disc of `radius_m` stays within the arena.
fn arena_ahead_m(a: &Arena, from: &Point, (c, s): (f64, f64), radius_m: f64) -> f64 {
    let along = |p: f64, d: f64, lo: f64, hi: f64| {
        if d > 0.0 {
            (hi - radius_m - p) / d
        } else if d < 0.0 {
            (lo + radius_m - p) / d
        } else {
            f64::INFINITY
        }
    };
    along(from.x_m, c, a.x_min_m, a.x_max_m)
        .min(along(from.y_m, s, a.y_min_m, a.y_max_m))
        .max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How far a disc can be moved from `end` along its heading, in 1 mm steps, keeping the
    /// clearances `Open` keeps from everything in the scene and the other robots.
    fn marched_m(scene: &Scene, robots: &[Point], i: usize, end: &Pose, length_m: f64) -> f64 {
        let r = scene.robot.radius_m + CHECK_TOLERANCE_M;
        let clear = |p: &Point| {
            scene.arena.clearance(p, r) >= 0.0
                && scene
                    .obstacles
                    .iter()
                    .all(|o| p.distance(&o.centre()) >= o.radius_m + r)
                && scene.polygons.iter().all(|o| o.signed_distance(p) >= r)
                && robots
                    .iter()
                    .enumerate()
                    .all(|(j, q)| j == i || p.distance(q) >= scene.robot.radius_m + r)
        };
        let (c, s) = (end.theta_rad.cos(), end.theta_rad.sin());
        let mut t = 0.0;
        while t < length_m {
            let next = (t + 1e-3_f64).min(length_m);
            if !clear(&Point::new(end.x_m + c * next, end.y_m + s * next)) {
                return t;
            }
            t = next;
        }
        length_m
    }

    #[test]
    fn the_open_way_is_the_way_a_marching_disc_finds() {
        let scene = super::super::walled_scene();
        let length_m = 0.6;
        let (mut blocked, mut open) = (0usize, 0usize);
        for step_x in 0..22 {
            for step_y in 0..14 {
                let (x, y) = (-1.5 + 0.14 * step_x as f64, -0.9 + 0.13 * step_y as f64);
                let robots = [Point::new(x, y), Point::new(x + 0.25, y - 0.1)];
                for k in 0..12 {
                    let end = Pose::new(x, y, 0.52 * k as f64);
                    let marched = marched_m(&scene, &robots, 0, &end, length_m);
                    if marched == 0.0 {
                        continue;
                    }
                    let found = Open::of(&scene, &robots, &[], 0, 0.0, length_m).ahead_m(&end);
                    assert!(
                        (found - marched).abs() < 2e-3,
                        "from {end:?}: {found} against {marched}"
                    );
                    if marched < length_m {
                        blocked += 1;
                    } else {
                        open += 1;
                    }
                }
            }
        }
        assert!(
            blocked > 500 && open > 500,
            "{blocked} blocked, {open} open"
        );
    }

    #[test]
    fn a_straight_way_stops_at_the_first_circle_it_would_touch() {
        let from = Point::new(0.0, 0.0);
        let ahead = Circle::new(1.0, 0.0, 0.2);
        assert!((circle_ahead_m(&from, (1.0, 0.0), &ahead) - 0.8).abs() < 1e-12);
        // behind, beside and around
        assert_eq!(circle_ahead_m(&from, (-1.0, 0.0), &ahead), f64::INFINITY);
        let beside = Circle::new(1.0, 0.3, 0.2);
        assert_eq!(circle_ahead_m(&from, (1.0, 0.0), &beside), f64::INFINITY);
        assert_eq!(
            circle_ahead_m(&from, (1.0, 0.0), &Circle::new(0.1, 0.0, 0.2)),
            0.0
        );
    }
}
