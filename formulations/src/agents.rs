//! Moving agents (people, carts, other fleets' robots): not controlled, predicted at constant
//! velocity with a disc that grows with the look-ahead, and the check that a robot's motion
//! keeps clear of each prediction (`docs/formulation.md`, section 12).

use crate::error::{check_between, check_coordinate, Error, Result};
use crate::geometry::{moving_points_min_distance, Circle};
use crate::model::{Point, Pose};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Most agents one sample may carry.
pub const MAX_AGENTS: usize = 256;
/// Fastest an agent may be said to move (m/s): a running person.
pub const MAX_AGENT_SPEED_MPS: f64 = 5.0;
/// Largest radius an agent may have (m).
pub const MAX_AGENT_RADIUS_M: f64 = 2.0;
/// Longest agent id (characters, as JSON Schema's `maxLength` counts them).
pub const MAX_AGENT_ID_CHARS: usize = 64;

/// An agent as measured this sample: position, velocity and radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingAgent {
    /// The caller's name for it (may differ from one sample to the next).
    #[serde(default)]
    pub id: String,
    /// Position x (m).
    pub x_m: f64,
    /// Position y (m).
    pub y_m: f64,
    /// Velocity along x (m/s).
    pub vx_mps: f64,
    /// Velocity along y (m/s).
    pub vy_mps: f64,
    /// Radius (m).
    pub radius_m: f64,
}

impl MovingAgent {
    /// Checks every field; `prefix` names the agent in the error.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        if self.id.chars().count() > MAX_AGENT_ID_CHARS {
            return Err(Error::invalid(
                format!("{prefix}id"),
                format!("is longer than {MAX_AGENT_ID_CHARS} characters"),
            ));
        }
        check_coordinate(&format!("{prefix}x_m"), self.x_m)?;
        check_coordinate(&format!("{prefix}y_m"), self.y_m)?;
        let speed = self.vx_mps.hypot(self.vy_mps);
        check_coordinate(&format!("{prefix}vx_mps"), self.vx_mps)?;
        check_coordinate(&format!("{prefix}vy_mps"), self.vy_mps)?;
        if speed > MAX_AGENT_SPEED_MPS {
            return Err(Error::invalid(
                format!("{prefix}vx_mps"),
                format!("the speed {speed} m/s is over {MAX_AGENT_SPEED_MPS} m/s"),
            ));
        }
        check_between(
            &format!("{prefix}radius_m"),
            self.radius_m,
            1e-3,
            MAX_AGENT_RADIUS_M,
        )
    }

    /// The position now.
    pub fn position(&self) -> Point {
        Point::new(self.x_m, self.y_m)
    }

    /// The predicted disc `after_s` seconds on: the position moved at constant velocity, the
    /// radius grown by `growth_mps` per second of look-ahead.
    pub fn predicted(&self, after_s: f64, growth_mps: f64) -> Circle {
        Circle::new(
            self.x_m + self.vx_mps * after_s,
            self.y_m + self.vy_mps * after_s,
            self.radius_m + growth_mps * after_s,
        )
    }
}

/// Checks a sample's agents: at most [`MAX_AGENTS`], each valid; `field` names the list.
pub fn validate_agents(field: &str, agents: &[MovingAgent]) -> Result<()> {
    if agents.len() > MAX_AGENTS {
        return Err(Error::invalid(
            field,
            format!("holds {} agents, more than {MAX_AGENTS}", agents.len()),
        ));
    }
    for (k, a) in agents.iter().enumerate() {
        a.validate(&format!("{field}[{k}]."))?;
    }
    Ok(())
}

/// Robot `start` -> `poses` (its positions after each step of `step_s`) keeps clear of every
/// agent's predicted disc on the segments between samples (both moving linearly): at each step
/// its clearance from an agent is at least `tolerance_m`, or, where standing still would come
/// closer than that, no less than standing still comes. A robot that stops therefore always
/// passes: an agent that runs into a standing robot is the agent's doing.
pub fn keeps_agents(
    agents: &[MovingAgent],
    radius_m: f64,
    growth_mps: f64,
    step_s: f64,
    start: &Point,
    positions: &[Point],
    tolerance_m: f64,
) -> bool {
    agents.iter().all(|a| {
        let mut prev = *start;
        let mut was = a.predicted(0.0, growth_mps);
        positions.iter().enumerate().all(|(t, p)| {
            let next = a.predicted((t + 1) as f64 * step_s, growth_mps);
            let reach = radius_m + next.radius_m;
            let (w, n) = (was.centre(), next.centre());
            let moving = moving_points_min_distance(&prev, p, &w, &n) - reach;
            let standing = moving_points_min_distance(start, start, &w, &n) - reach;
            (prev, was) = (*p, next);
            moving >= tolerance_m.min(standing)
        })
    })
}

/// The agents a robot that stays within `reach_m` of `start` could come within
/// `tolerance_m` of over `horizon_s` (their discs grown at `growth_mps`): the others pass
/// [`keeps_agents`] whatever the robot does, so testing these alone decides the same.
pub fn agents_within(
    agents: &[MovingAgent],
    radius_m: f64,
    growth_mps: f64,
    horizon_s: f64,
    start: &Point,
    reach_m: f64,
    tolerance_m: f64,
) -> Vec<MovingAgent> {
    agents
        .iter()
        .filter(|a| {
            let (now, then) = (
                a.predicted(0.0, growth_mps),
                a.predicted(horizon_s, growth_mps),
            );
            let apart =
                crate::geometry::segment_point_distance(&now.centre(), &then.centre(), start);
            apart - reach_m - radius_m - then.radius_m < tolerance_m
        })
        .cloned()
        .collect()
}

/// Discs along every agent's predicted path, from now to `lookahead_s` on (at its start,
/// middle and end, each grown to its time): what the way round goes round, on the right, as
/// it goes round other robots.
pub fn path_discs(agents: &[MovingAgent], growth_mps: f64, lookahead_s: f64) -> Vec<Circle> {
    agents
        .iter()
        .flat_map(|a| {
            [0.0, 0.5, 1.0]
                .into_iter()
                .filter(move |&k| k == 0.0 || lookahead_s > 0.0)
                .map(move |k| a.predicted(k * lookahead_s, growth_mps))
        })
        .collect()
}

/// How far a robot at `positions` (after each step of `step_s`) falls short of keeping clear
/// of the agents' predicted paths, summed over steps and agents (m): at step t + 1 the path is
/// the segment from the agent's position then to where it is `lookahead_s` later, kept
/// `radius_m` plus the agent's radius grown to that time. What a courteous robot pays for
/// standing in a walker's way (0 with no look-ahead and clear discs).
pub fn path_shortfall_m(
    agents: &[MovingAgent],
    radius_m: f64,
    growth_mps: f64,
    step_s: f64,
    lookahead_s: f64,
    positions: &[Point],
) -> f64 {
    let mut total = 0.0;
    for a in agents {
        for (t, p) in positions.iter().enumerate() {
            let at = (t + 1) as f64 * step_s;
            let (from, to) = (
                a.predicted(at, growth_mps),
                a.predicted(at + lookahead_s, growth_mps),
            );
            let d = crate::geometry::segment_point_distance(&from.centre(), &to.centre(), p);
            total += (radius_m + to.radius_m - d).max(0.0);
        }
    }
    total
}

/// The two ways on a robot has from the end of a candidate, against which
/// [`escape_shortfall_m`] measures the moving agents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaysOn {
    /// The robot's radius, with any margin (m).
    pub radius_m: f64,
    /// How fast an agent's disc grows per second of look-ahead (m/s).
    pub growth_mps: f64,
    /// The longest look-ahead the disc grows for (s).
    pub growth_for_s: f64,
    /// How far into the horizon the end lies (s).
    pub at_s: f64,
    /// How far ahead both ways are looked at (s).
    pub ahead_s: f64,
    /// The speed it would drive straight on at (m/s).
    pub speed_mps: f64,
}

/// How far a robot at `end` falls short of keeping clear of the agents (its radius plus each
/// agent's grown radius), summed over the agents (m), on the better of its two ways on over
/// the look-ahead ([`WaysOn`]): standing there, or driving straight on along its heading for
/// as far as `open_m()` says the way is open (obstacles, walls, other robots), then standing.
/// Zero where either keeps clear of every agent, so that crossing ahead of a walker or
/// waiting for it costs nothing; what is priced is an end from which neither does: in a
/// walker's line, facing it, across its way, or with the way on blocked
/// (`docs/formulation.md`, section 12).
pub fn escape_shortfall_m(
    agents: &[MovingAgent],
    ways: &WaysOn,
    end: &Pose,
    open_m: impl FnOnce() -> f64,
) -> f64 {
    // (velocity, for how long) of the robot's two legs: driving, then standing
    let way_on = |u: Vector2<f64>, driving_s: f64| -> f64 {
        agents
            .iter()
            .map(|a| {
                let from = a.predicted(ways.at_s, ways.growth_mps);
                let va = Vector2::new(a.vx_mps, a.vy_mps);
                let reach = |tau: f64| {
                    ways.radius_m + from.radius_m + ways.growth_mps * tau.min(ways.growth_for_s)
                };
                // leg 1 from 0 to driving_s, leg 2 standing from there to the end
                let d0 = end.point() - from.centre();
                let d1 = d0 + (u - va) * driving_s;
                let leg1 = [0.0, closest_time(d0, u - va, driving_s), driving_s]
                    .map(|tau| reach(tau) - (d0 + (u - va) * tau).norm());
                let rest = ways.ahead_s - driving_s;
                let leg2 = [0.0, closest_time(d1, -va, rest), rest]
                    .map(|tau| reach(driving_s + tau) - (d1 - va * tau).norm());
                leg1.into_iter().chain(leg2).fold(0.0, f64::max)
            })
            .sum()
    };
    let standing = way_on(Vector2::zeros(), 0.0);
    if standing == 0.0 {
        return 0.0;
    }
    let heading = Vector2::new(end.theta_rad.cos(), end.theta_rad.sin());
    let driving_s = if ways.speed_mps > 0.0 {
        (open_m().max(0.0) / ways.speed_mps).min(ways.ahead_s)
    } else {
        0.0
    };
    standing.min(way_on(heading * ways.speed_mps, driving_s))
}

/// When `d0 + dv t` comes closest to the origin, for t in [0, `until`].
fn closest_time(d0: Vector2<f64>, dv: Vector2<f64>, until: f64) -> f64 {
    let speed2 = dv.dot(&dv);
    if speed2 <= 0.0 {
        return 0.0;
    }
    (-d0.dot(&dv) / speed2).clamp(0.0, until)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker(x: f64, vx: f64) -> MovingAgent {
        MovingAgent {
            id: "w".into(),
            x_m: x,
            y_m: 0.0,
            vx_mps: vx,
            vy_mps: 0.0,
            radius_m: 0.1,
        }
    }

    /// Ways on of a robot of 5 cm at 0.2 m/s over 3 s, against discs that do not grow.
    fn plain_ways() -> WaysOn {
        WaysOn {
            radius_m: 0.05,
            growth_mps: 0.0,
            growth_for_s: 0.0,
            at_s: 0.0,
            ahead_s: 3.0,
            speed_mps: 0.2,
        }
    }

    #[test]
    fn an_end_in_a_walkers_line_is_priced_unless_a_way_on_leaves_it() {
        let ways = plain_ways();
        let open = || f64::INFINITY;
        let coming = [walker(0.5, -0.2)];
        // facing it in its line: standing and driving on both meet it, head on
        let facing = Pose::new(0.0, 0.0, 0.0);
        let shortfall = escape_shortfall_m(&coming, &ways, &facing, open);
        assert!((shortfall - 0.15).abs() < 1e-9, "{shortfall}");
        // turned across its line, driving on leaves it
        let across = Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert_eq!(escape_shortfall_m(&coming, &ways, &across, open), 0.0);
        // beside its line, standing keeps clear; a walker going away is no matter
        assert_eq!(
            escape_shortfall_m(&coming, &ways, &Pose::new(0.0, 0.3, 0.0), open),
            0.0
        );
        assert_eq!(
            escape_shortfall_m(&[walker(2.0, 0.2)], &ways, &facing, open),
            0.0
        );
        // a walker 10 s off from a standing robot: priced only when the ways look that far
        let far = [walker(2.0, -0.2)];
        assert_eq!(escape_shortfall_m(&far, &ways, &facing, open), 0.0);
        let longer = WaysOn {
            ahead_s: 10.0,
            ..ways
        };
        assert!(escape_shortfall_m(&far, &longer, &facing, open) > 0.1);
    }

    #[test]
    fn a_way_on_that_runs_into_something_is_no_way_out() {
        let ways = plain_ways();
        // a walker slower than the robot closes from behind along its line
        let behind = [walker(-0.3, 0.15)];
        let ahead = Pose::new(0.0, 0.0, 0.0);
        // open ahead, driving on stays clear of it
        assert_eq!(
            escape_shortfall_m(&behind, &ways, &ahead, || f64::INFINITY),
            0.0
        );
        // blocked 10 cm ahead, the robot stands there and is caught: priced
        let blocked = escape_shortfall_m(&behind, &ways, &ahead, || 0.1);
        assert!(blocked > 0.1, "{blocked}");
        // no farther than standing where it is
        let standing = escape_shortfall_m(&behind, &ways, &ahead, || 0.0);
        assert!(blocked <= standing + 1e-12, "{blocked} {standing}");
    }

    #[test]
    fn the_prediction_moves_and_grows() {
        let c = walker(1.0, -0.2).predicted(2.0, 0.05);
        assert!((c.x_m - 0.6).abs() < 1e-12 && (c.radius_m - 0.2).abs() < 1e-12);
    }

    #[test]
    fn moving_into_an_agent_fails_standing_still_never_does() {
        let (r, dt) = (0.05, 0.1);
        let towards: Vec<Point> = (1..=5).map(|t| Point::new(0.05 * t as f64, 0.0)).collect();
        let away: Vec<Point> = (1..=5).map(|t| Point::new(-0.05 * t as f64, 0.0)).collect();
        let still = vec![Point::new(0.0, 0.0); 5];
        let coming = [walker(0.6, -0.5)];
        let start = Point::new(0.0, 0.0);
        assert!(!keeps_agents(&coming, r, 0.0, dt, &start, &towards, 1e-3));
        assert!(keeps_agents(&coming, r, 0.0, dt, &start, &still, 1e-3));
        assert!(keeps_agents(&coming, r, 0.0, dt, &start, &away, 1e-3));
        // the same agent standing: the robot's way in is clear for these 5 steps
        assert!(keeps_agents(
            &[walker(0.6, 0.0)],
            r,
            0.0,
            dt,
            &start,
            &towards,
            1e-3
        ));
        // its velocity counts: crossing the robot's way from the side
        let mut side = walker(0.15, 0.0);
        side.y_m = -0.3;
        side.vy_mps = 1.0;
        assert!(!keeps_agents(&[side], r, 0.0, dt, &start, &towards, 1e-3));
    }

    proptest::proptest! {
        #[test]
        fn the_agents_within_reach_decide_what_all_of_them_decide(
            walkers in proptest::collection::vec(
                (-1.0f64..1.0, -1.0f64..1.0, -0.5f64..0.5, -0.5f64..0.5, 0.02f64..0.2), 1..6),
            steps in proptest::collection::vec((-0.06f64..0.06, -0.06f64..0.06), 1..6),
            growth in 0.0f64..0.2,
        ) {
            let agents: Vec<MovingAgent> = walkers
                .iter()
                .map(|&(x, y, vx, vy, r)| MovingAgent {
                    id: String::new(),
                    x_m: x,
                    y_m: y,
                    vx_mps: vx,
                    vy_mps: vy,
                    radius_m: r,
                })
                .collect();
            let (r, dt, tol) = (0.05, 0.1, 1e-3);
            let start = Point::new(0.0, 0.0);
            let mut at = start;
            let positions: Vec<Point> = steps
                .iter()
                .map(|&(dx, dy)| {
                    at = Point::new(at.x_m + dx, at.y_m + dy);
                    at
                })
                .collect();
            let reach = positions.iter().map(|p| p.distance(&start)).fold(0.0, f64::max);
            let horizon = positions.len() as f64 * dt;
            let near = agents_within(&agents, r, growth, horizon, &start, reach, tol);
            proptest::prop_assert_eq!(
                keeps_agents(&agents, r, growth, dt, &start, &positions, tol),
                keeps_agents(&near, r, growth, dt, &start, &positions, tol)
            );
        }
    }

    #[test]
    fn a_bad_agent_is_refused_naming_the_field() {
        let mut fast = walker(0.0, 9.0);
        let e = validate_agents("agents", &[walker(0.0, 0.0), fast.clone()]).unwrap_err();
        assert!(e.to_string().contains("agents[1].vx_mps"), "{e}");
        fast.vx_mps = 0.0;
        fast.radius_m = 0.0;
        let e = validate_agents("agents", &[fast]).unwrap_err();
        assert!(e.to_string().contains("agents[0].radius_m"), "{e}");
        // the id's length is counted in characters, as the API's schema counts it
        let mut named = walker(0.0, 0.0);
        named.id = "\u{1F6B6}".repeat(MAX_AGENT_ID_CHARS);
        assert!(validate_agents("agents", std::slice::from_ref(&named)).is_ok());
        named.id = "w".repeat(MAX_AGENT_ID_CHARS + 1);
        let e = validate_agents("agents", &[named]).unwrap_err();
        assert!(e.to_string().contains("agents[0].id"), "{e}");
        let many = vec![walker(0.0, 0.0); MAX_AGENTS + 1];
        assert!(validate_agents("agents", &many).is_err());
    }
}
