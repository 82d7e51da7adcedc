//! What every part of one sample's enumerated build shares: the robots as they stand, the
//! last trajectory, the proximal pairs, the radii, the keep rules and the cost-to-go.

use super::keep::KeepRule;
use crate::check::strict_pair_clearance_m;
use crate::geometry::circumradius;
use crate::milp::prepared::Prepared;
use crate::milp::settings::EnumeratedSettings;
use crate::model::{Point, Pose};
use crate::problem::{Problem, Scene};
use crate::way_around::{CostToGo, Obstruction};

/// One sample's shared data.
pub(crate) struct Sample<'a> {
    pub problem: Problem<'a>,
    pub prepared: &'a Prepared,
    pub settings: &'a EnumeratedSettings,
    /// Positions as they stand.
    pub now: Vec<Point>,
    /// The centres of the robots' pair discs as they stand (the positions, without a
    /// footprint).
    pub now_pair: Vec<Point>,
    /// The last trajectory's rollout per robot, when there is one.
    pub nominal_rollouts: Option<Vec<Vec<Pose>>>,
    /// Robot pairs i < j closer than r_prx.
    pub pairs: Vec<(usize, usize)>,
    /// Robots in some proximal pair.
    pub paired: Vec<bool>,
    /// The terminal cost-to-go.
    pub cost_to_go: CostToGo,
    /// The distance two robots' pair discs keep at the samples ([`pair_radius_m`], m).
    pub pair_radius_m: f64,
    pub obstacle_rule: KeepRule,
    pub pair_rule: KeepRule,
    /// The radius of the way round another robot, before `way_around` grows it by r + margin
    /// (`docs/decisions.md`, "The berth round another robot").
    pub pair_way_round_m: f64,
    /// Robots outside this problem that the cost-to-go also goes round (other proximity
    /// groups' robots in some robot's way).
    pub others: &'a [Point],
    /// The scene's obstacles as the way round sees them ([`Scene::obstructions`]), made once
    /// for every robot of the sample.
    pub obstructions: Vec<Obstruction>,
}

/// Twice the pair disc's radius (r without a footprint) plus the margin, or, where the margin
/// is smaller, the clearance that reads the strict inequality (14a) (m).
fn pair_radius_m(scene: &Scene, prepared: &Prepared) -> f64 {
    let robot = &scene.robot;
    let touching = 2.0 * robot.pair_radius_m();
    let iw = robot.inter_wheel_m;
    let offset = robot.pair_footprint.map_or(0.0, |f| f.offset_m.abs());
    let step = scene.sample_time_s
        * (scene.modes.max_speed_mps(iw) + offset * scene.modes.max_turn_radps(iw));
    touching
        + prepared
            .margin_m
            .max(strict_pair_clearance_m(touching, step))
}

/// The radius of the way round another robot, before the cost-to-go grows it by r + margin:
/// the pair's circle, or its polygon's circumcircle (m).
pub(crate) fn robot_way_round_m(
    scene: &Scene,
    prepared: &Prepared,
    settings: &EnumeratedSettings,
) -> f64 {
    let pair_radius = pair_radius_m(scene, prepared);
    let grown = match KeepRule::pairs(settings, prepared.facets()) {
        KeepRule::Circle => pair_radius,
        KeepRule::Polygon | KeepRule::FixedFacet => {
            circumradius(pair_radius, prepared.settings().n_pol)
        }
    };
    grown - prepared.rounding(scene).inflate_m
}

impl<'a> Sample<'a> {
    /// The sample's shared data; `previous` has been checked.
    pub fn new(
        problem: Problem<'a>,
        previous: Option<&[Vec<usize>]>,
        prepared: &'a Prepared,
        settings: &'a EnumeratedSettings,
        others: &'a [Point],
    ) -> Self {
        let scene = problem.scene;
        let n = problem.robots();
        let s = prepared.settings();
        let (dt, iw) = (scene.sample_time_s, scene.robot.inter_wheel_m);
        let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
        let nominal_rollouts = previous.map(|prev| {
            prev.iter()
                .zip(problem.poses)
                .map(|(seq, p)| scene.modes.rollout(p, seq, iw, dt))
                .collect()
        });
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
            .filter(|&(i, j)| now[i].distance(&now[j]) < s.proximity_radius_m)
            .collect();
        let mut paired = vec![false; n];
        for &(i, j) in &pairs {
            paired[i] = true;
            paired[j] = true;
        }
        let rounding = prepared.rounding(scene);
        let cost_to_go = CostToGo {
            distance_scale: s.distance_scale(),
            heading_scale: s.terminal_heading_scale,
            inflate_m: rounding.inflate_m,
            n_pol: rounding.n_pol,
            v_max_mps: scene.modes.max_speed_mps(iw),
            w_max_radps: scene.modes.max_turn_radps(iw),
            sample_time_s: dt,
        };
        let pair_radius_m = pair_radius_m(problem.scene, prepared);
        let now_pair = problem
            .poses
            .iter()
            .map(|p| scene.robot.pair_centre(p))
            .collect();
        let pair_rule = KeepRule::pairs(settings, prepared.facets());
        let pair_way_round_m = robot_way_round_m(problem.scene, prepared, settings);
        Self {
            problem,
            prepared,
            settings,
            now,
            now_pair,
            nominal_rollouts,
            pairs,
            paired,
            cost_to_go,
            pair_radius_m,
            obstacle_rule: KeepRule::obstacles(settings, prepared.facets()),
            pair_rule,
            pair_way_round_m,
            others,
            obstructions: scene.obstructions(),
        }
    }

    /// Robot `i`'s position at step `t` (0-based) of the last trajectory, where the fixed
    /// facets are chosen; where it stands without one.
    pub fn nominal(&self, i: usize, t: usize) -> Point {
        self.nominal_rollouts
            .as_ref()
            .map_or(self.now[i], |r| r[i][t].point())
    }

    /// Robot `i`'s pair disc centre at step `t` (0-based) of the last trajectory; as it
    /// stands without one.
    pub fn nominal_pair(&self, i: usize, t: usize) -> Point {
        self.nominal_rollouts
            .as_ref()
            .map_or(self.now_pair[i], |r| {
                self.problem.scene.robot.pair_centre(&r[i][t])
            })
    }

    /// Horizon N.
    pub fn horizon(&self) -> usize {
        self.prepared.horizon()
    }
}
