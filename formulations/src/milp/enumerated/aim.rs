//! Where a robot's cost-to-go heads: its reference round the obstacles and the other robots,
//! or the first corner of its route through the static obstacles, giving way to the robots
//! before it (`docs/formulation.md`, section 3).

use super::sample::Sample;
use crate::agents::path_discs;
use crate::geometry::Circle;
use crate::model::Point;
use crate::routes::Via;
use crate::way_around::{way_round, Blocker, Rounding};

/// How near a route's first corner a robot is at it, as a share of the grown radius R (the
/// robot's radius and margin): nearer, the route passes it on to the next corner.
const AT_CORNER_SHARE: f64 = 0.5;

/// Where a robot's cost-to-go heads ([`aim_of`]).
pub(crate) struct Aim {
    /// What the way to the target goes round.
    pub blockers: Vec<Blocker>,
    /// The reference, or the first corner of the route to it.
    pub target: Point,
    /// The route's length beyond the target (m).
    pub rest_m: f64,
    /// The bearing of the way from where the robot stands (rad), when the target lies beyond
    /// twice the robot's reach over the horizon: the heading the cost-to-go prices every
    /// candidate's end heading against. Nearer, each end's own bearing is.
    pub bearing_rad: Option<f64>,
}

/// Where robot `i`'s cost-to-go heads and what it goes round on the way from any end of its
/// sequences: the first corner of its route through the static obstacles ([`route_of`]),
/// round the robots and any obstacle the straight line from the robot to it cuts, the rest
/// of the route added; without a route, its reference, round the obstacles (shorter side),
/// then the other robots as they stand, of this problem and outside it (on the right); only
/// those that can be in the way; and the way's bearing from where the robot stands.
pub(crate) fn aim_of(sample: &Sample<'_>, i: usize) -> Aim {
    let problem = &sample.problem;
    let s = sample.prepared.settings();
    let walkers = path_discs(
        problem.agents,
        s.agent_price_growth_mps,
        s.agent_lookahead_s,
    );
    let robots = (0..problem.robots())
        .filter(|&j| j != i)
        .map(|j| &sample.now[j])
        .chain(sample.others)
        .map(|p| Circle::new(p.x_m, p.y_m, sample.pair_way_round_m))
        .chain(walkers);
    let rounding = sample.cost_to_go.rounding();
    let (now, rf) = (&sample.now[i], &problem.references[i]);
    let reach = sample.prepared.reach_m;
    let (blockers, target, rest_m) = match route_of(sample, i, &rounding) {
        Some(via) => {
            // the route's leg runs from the robot lifted out of the outline it stands in; from
            // the robot itself it may cut that obstacle, which the way then goes round
            let cut = rounding.in_the_way(now, &via.point, 0.0, &sample.obstructions, []);
            let mut blockers = rounding.in_the_way(now, &via.point, reach, &[], robots);
            blockers.extend(cut);
            (blockers, via.point, via.rest_m)
        }
        None => (
            rounding.in_the_way(now, rf, reach, &sample.obstructions, robots),
            *rf,
            0.0,
        ),
    };
    let (length_m, bearing) = way_round(now, &target, &blockers);
    let bearing_rad = (length_m + rest_m > 2.0 * reach).then_some(bearing);
    Aim {
        blockers,
        target,
        rest_m,
        bearing_rad,
    }
}

/// The route through the static obstacles (`docs/formulation.md`, section 3) of robot `i` to
/// its reference, when it has a cost-to-go (grown by `rounding`), the scene a route map, the
/// reference lies farther than r_prx with an obstacle across the straight line, and the
/// route is longer than the way round the first obstacle in the way (which then runs through
/// another): otherwise that way, with its exact arcs, is kept. The route gives way to the
/// robots before `i` within r_prx ([`given_way_to`]).
fn route_of(sample: &Sample<'_>, i: usize, rounding: &Rounding) -> Option<Via> {
    let map = sample.prepared.routes.as_ref()?;
    let (now, rf) = (&sample.now[i], &sample.problem.references[i]);
    let proximity = sample.prepared.settings().proximity_radius_m;
    if sample.cost_to_go.is_zero() || now.distance(rf) <= proximity {
        return None;
    }
    let discs = given_way_to(sample, i, rounding);
    let via = map.via(now, rf, AT_CORNER_SHARE * rounding.inflate_m, &discs)?;
    let alone = rounding.in_the_way(now, rf, 0.0, &sample.obstructions, std::iter::empty());
    let (round_m, _) = way_round(now, rf, &alone);
    (now.distance(&via.point) + via.rest_m > round_m).then_some(via)
}

/// What robot `i`'s route keeps out of: for every robot `j < i` within r_prx, the disc of the
/// way round another robot about it, grown by `rounding`.
fn given_way_to(sample: &Sample<'_>, i: usize, rounding: &Rounding) -> Vec<Circle> {
    let now = &sample.now[i];
    let proximity = sample.prepared.settings().proximity_radius_m;
    sample.now[..i]
        .iter()
        .filter(|p| p.distance(now) < proximity)
        .map(|p| {
            let disc = Circle::new(p.x_m, p.y_m, sample.pair_way_round_m);
            Circle::new(p.x_m, p.y_m, rounding.blocker(&disc, true).radius_m)
        })
        .collect()
}
