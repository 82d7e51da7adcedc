//! The virtual zone's sensor model: beams with saturated range readings to circles and
//! walls, and the intrusion I of the paper's Section IV-A.

use crate::geometry::Arena;
#[cfg(test)]
use crate::geometry::Circle;
use crate::model::Point;

/// Intrusion of a reading: (r_vz - r_s + r) / (r_s - r), 0 at the zone's edge, growing
/// without bound as the reading reaches the body. Readings at or inside the body count as
/// `CONTACT_INTRUSION`.
pub fn beam_intrusion(reading_m: f64, radius_m: f64, zone_m: f64) -> f64 {
    let gap = reading_m - radius_m;
    if gap <= zone_m * 1e-3 {
        CONTACT_INTRUSION
    } else {
        ((zone_m - gap) / gap).clamp(0.0, CONTACT_INTRUSION)
    }
}

/// The intrusion value of one beam whose reading touches the body.
pub const CONTACT_INTRUSION: f64 = 1e3;

/// Distance from `p` along the unit direction `u` to the boundary of the circle (`c`, `rho`):
/// 0 when `p` is inside, `None` when the ray misses.
pub(crate) fn ray_circle(p: &Point, u: (f64, f64), c: &Point, rho: f64) -> Option<f64> {
    let (dx, dy) = (c.x_m - p.x_m, c.y_m - p.y_m);
    let c2 = dx * dx + dy * dy - rho * rho;
    if c2 <= 0.0 {
        return Some(0.0);
    }
    let b = u.0 * dx + u.1 * dy;
    if b <= 0.0 {
        return None;
    }
    let disc = b * b - c2;
    (disc >= 0.0).then(|| b - disc.sqrt())
}

pub(crate) fn ray_box(p: &Point, u: (f64, f64), a: &Arena) -> f64 {
    let mut s = f64::INFINITY;
    if u.0 > 0.0 {
        s = s.min((a.x_max_m - p.x_m) / u.0);
    } else if u.0 < 0.0 {
        s = s.min((a.x_min_m - p.x_m) / u.0);
    }
    if u.1 > 0.0 {
        s = s.min((a.y_max_m - p.y_m) / u.1);
    } else if u.1 < 0.0 {
        s = s.min((a.y_min_m - p.y_m) / u.1);
    }
    s.max(0.0)
}

/// I_i: the intrusion integral over `beams` (unit directions) of a robot at `p`, with the
/// obstacles, the walls and the other robots (`others`, circles of the robot radius) in view
/// (the search reads its beams per sample instead; this is the definition its tests hold it to).
#[cfg(test)]
pub fn intrusion(
    p: &Point,
    radius_m: f64,
    zone_m: f64,
    beams: &[(f64, f64)],
    obstacles: &[Circle],
    arena: &Arena,
    others: &[Point],
) -> f64 {
    let saturation = radius_m + zone_m;
    // nothing within reach of the zone: no beam can read below saturation
    let near = |c: &Point, rho: f64| p.distance(c) - rho < saturation;
    let close_obstacles: Vec<&Circle> = obstacles
        .iter()
        .filter(|o| near(&o.centre(), o.radius_m))
        .collect();
    let close_robots: Vec<&Point> = others.iter().filter(|q| near(q, radius_m)).collect();
    let near_wall = arena.clearance(p, 0.0) < saturation;
    if close_obstacles.is_empty() && close_robots.is_empty() && !near_wall {
        return 0.0;
    }
    let d_alpha = std::f64::consts::TAU / beams.len() as f64;
    beams
        .iter()
        .map(|&u| {
            let mut r_s = saturation;
            for o in &close_obstacles {
                if let Some(s) = ray_circle(p, u, &o.centre(), o.radius_m) {
                    r_s = r_s.min(s);
                }
            }
            for q in &close_robots {
                if let Some(s) = ray_circle(p, u, q, radius_m) {
                    r_s = r_s.min(s);
                }
            }
            if near_wall {
                r_s = r_s.min(ray_box(p, u, arena));
            }
            beam_intrusion(r_s, radius_m, zone_m) * d_alpha
        })
        .sum()
}

/// `n` beam directions, evenly over the full turn.
pub fn beams(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (a.cos(), a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_intrusion_with_nothing_in_the_zone() {
        let p = Point::new(0.0, 0.0);
        let obs = [Circle::new(0.5, 0.0, 0.1)];
        assert_eq!(
            intrusion(
                &p,
                0.055,
                0.15,
                &beams(16),
                &obs,
                &Arena::default(),
                &[Point::new(-0.5, 0.2)]
            ),
            0.0
        );
    }

    #[test]
    fn intrusion_grows_monotonically_as_an_obstacle_approaches() {
        let p = Point::new(0.0, 0.0);
        let mut last = 0.0;
        let mut grew = 0;
        for k in 0..60 {
            let x = 0.4 - k as f64 * 0.004; // gap from 0.245 down to 0.009
            let obs = [Circle::new(x, 0.013, 0.1)];
            let i = intrusion(&p, 0.055, 0.15, &beams(32), &obs, &Arena::default(), &[]);
            assert!(i >= last, "step {k}: {i} < {last}");
            if i > last {
                grew += 1;
            }
            last = i;
        }
        assert!(grew > 30 && last > 10.0, "grew {grew} times, final {last}");
    }

    #[test]
    fn beam_intrusion_is_zero_at_the_edge_and_large_at_contact() {
        assert_eq!(beam_intrusion(0.055 + 0.15, 0.055, 0.15), 0.0);
        assert!(beam_intrusion(0.056, 0.055, 0.15) > 100.0);
        assert_eq!(beam_intrusion(0.05, 0.055, 0.15), CONTACT_INTRUSION);
    }
}
