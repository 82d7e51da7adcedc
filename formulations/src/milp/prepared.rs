//! What a MILP controller prepares once per settings and scene and reuses at every sample:
//! the validated settings, the facet normals, the move blocks, the enumerated sequences and
//! every mode's step.

use crate::checked::Checked;
use crate::error::Result;
use crate::geometry::facet_normals;
use crate::milp::settings::{FacetStrategy, Formulation, MilpSettings};
use crate::model::{Point, Pose};
use crate::problem::Scene;
use crate::routes::RouteMap;
use crate::sequences::{candidate_sequences, rollout, ModeStep};
use crate::solve::record::SinkRef;
use crate::spatial::Grid;
use crate::way_around::Rounding;
use nalgebra::Vector2;

/// The per-settings cache of a MILP formulation, made for one scene (the modes, the robot and
/// the sample time decide the sequences' steps; the obstacles decide the proximity check).
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    settings: Checked<MilpSettings>,
    facets: FacetStrategy,
    scene: Scene,
    /// Facet normals h_nu of the collision polygons (12).
    pub(crate) normals: Vec<Vector2<f64>>,
    /// Directions of the polygonal cost norm (linearised formulation; empty otherwise).
    pub(crate) cost_directions: Vec<Vector2<f64>>,
    /// The move block of every step.
    pub(crate) block_of_step: Vec<usize>,
    /// Every candidate sequence (enumerated formulation; empty otherwise).
    pub(crate) sequences: Vec<Vec<usize>>,
    /// Per mode, its step of (7) in the robot's frame.
    pub(crate) steps: Vec<ModeStep>,
    /// Every candidate sequence rolled out by (7) from the origin, heading 0: a robot's
    /// rollout is this one moved by its pose (the model is invariant to rigid motions).
    pub(crate) origin_rollouts: Vec<Vec<Pose>>,
    /// The farthest any sequence takes a robot from where it starts, over the horizon (m).
    pub(crate) reach_m: f64,
    /// The scene's obstacle centres, bucketed by r_prx.
    pub(crate) obstacle_grid: Grid,
    /// The largest obstacle radius of the scene (m; 0 without obstacles).
    pub(crate) widest_obstacle_m: f64,
    /// The margin in force (m).
    pub(crate) margin_m: f64,
    /// Where every solve is recorded, when it is.
    pub(crate) sink: Option<SinkRef>,
    /// The visibility graph of the static obstacles the cost-to-go routes through; `None`
    /// for a scene of too many corners (`RouteMap::new`): its robots keep the way round the
    /// first obstacle in the way.
    pub(crate) routes: Option<RouteMap>,
}

impl Prepared {
    /// Checks that `settings` fit `scene` (and the scene itself, once) and prepares what
    /// every sample reuses.
    pub fn new(
        settings: &Checked<MilpSettings>,
        facets: FacetStrategy,
        scene: &Scene,
    ) -> Result<Self> {
        settings.fits(scene)?;
        scene.validate()?;
        let block_of_step = settings.block_of_step();
        let m = scene.modes.len();
        let (sequences, exact_arcs) = match &settings.formulation {
            Formulation::Enumerated(e) => (
                candidate_sequences(
                    m,
                    &block_of_step,
                    e.one_switch_sequences,
                    e.stop_in_sequences,
                ),
                e.exact_arcs,
            ),
            Formulation::Linearised(_) => (Vec::new(), false),
        };
        let cost_directions = match &settings.formulation {
            Formulation::Linearised(l) => facet_normals(l.n_cost),
            Formulation::Enumerated(_) => Vec::new(),
        };
        let iw = scene.robot.inter_wheel_m;
        let v_max = scene.modes.max_speed_mps(iw);
        let steps = ModeStep::of_modes(scene, exact_arcs);
        let origin_rollouts = origin_rollouts(&sequences, &steps);
        let centres: Vec<Point> = scene.obstacles.iter().map(|o| o.centre()).collect();
        let margin_m = settings.margin_for(scene.sample_time_s, v_max);
        let rounding = rounding_of(scene, margin_m, settings.n_pol);
        let routes = RouteMap::new(scene, &rounding);
        Ok(Self {
            settings: settings.clone(),
            facets,
            scene: scene.clone(),
            normals: facet_normals(settings.n_pol),
            cost_directions,
            block_of_step,
            sequences,
            steps,
            reach_m: reach_of(
                &origin_rollouts,
                settings.horizon,
                v_max,
                scene.sample_time_s,
            ),
            origin_rollouts,
            obstacle_grid: Grid::new(&centres, settings.proximity_radius_m),
            widest_obstacle_m: scene
                .obstacles
                .iter()
                .map(|o| o.radius_m)
                .fold(0.0, f64::max),
            margin_m,
            sink: None,
            routes,
        })
    }

    /// True when this was prepared for `scene`.
    pub fn fits(&self, scene: &Scene) -> bool {
        self.scene == *scene
    }

    /// The settings.
    pub fn settings(&self) -> &MilpSettings {
        &self.settings
    }

    /// The facet strategy.
    pub fn facets(&self) -> FacetStrategy {
        self.facets
    }

    /// Horizon N.
    pub fn horizon(&self) -> usize {
        self.settings.horizon
    }

    /// How the cost-to-go grows circles in `scene` for the way round: by the robot's radius
    /// and the margin, then to the n_pol-gon's corners.
    pub(crate) fn rounding(&self, scene: &Scene) -> Rounding {
        rounding_of(scene, self.margin_m, self.settings.n_pol)
    }
}

/// How the cost-to-go grows circles in `scene` with the margin `margin_m`: by the robot's
/// radius and the margin, then to the `n_pol`-gon's corners.
fn rounding_of(scene: &Scene, margin_m: f64, n_pol: usize) -> Rounding {
    Rounding {
        inflate_m: scene.robot.radius_m + margin_m,
        n_pol,
    }
}

/// Every sequence rolled out from the origin, heading 0.
fn origin_rollouts(sequences: &[Vec<usize>], steps: &[ModeStep]) -> Vec<Vec<Pose>> {
    let origin = Pose::new(0.0, 0.0, 0.0);
    sequences
        .iter()
        .map(|seq| {
            let mut out = Vec::with_capacity(seq.len());
            rollout(&origin, seq, steps, &mut out);
            out
        })
        .collect()
}

/// How far from its start a robot can get within the horizon (m): the farthest point of the
/// enumerated rollouts, or N T v_max without them (the linearised formulation).
fn reach_of(rollouts: &[Vec<Pose>], horizon: usize, v_max_mps: f64, sample_time_s: f64) -> f64 {
    if rollouts.is_empty() {
        return horizon as f64 * sample_time_s * v_max_mps;
    }
    rollouts
        .iter()
        .flatten()
        .map(|p| p.x_m.hypot(p.y_m))
        .fold(0.0, f64::max)
}

/// Robot pose `start` moved along the origin rollout `origin`: rotated by its heading (whose
/// `sin_cos` is given, the same for all of a robot's sequences) and shifted to its position,
/// into `out`.
pub(crate) fn place(start: &Pose, (s, c): (f64, f64), origin: &[Pose], out: &mut Vec<Pose>) {
    out.clear();
    out.extend(origin.iter().map(|q| {
        Pose::new(
            start.x_m + c * q.x_m - s * q.y_m,
            start.y_m + s * q.x_m + c * q.y_m,
            start.theta_rad + q.theta_rad,
        )
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checked::Settings;
    use crate::geometry::Circle;
    use crate::model::RobotParams;

    #[test]
    fn a_placed_origin_rollout_is_the_rollout_from_the_pose() {
        let scene = Scene::robotarium(RobotParams::default(), vec![Circle::new(0.3, 0.2, 0.1)]);
        let p = Prepared::new(
            &MilpSettings::default().checked().expect("valid"),
            FacetStrategy::Disjunctive,
            &scene,
        )
        .expect("prepared");
        assert_eq!(p.origin_rollouts.len(), p.sequences.len());
        let mut placed = Vec::new();
        let mut direct = Vec::new();
        let mut farthest = 0.0f64;
        for start in [Pose::new(0.4, -0.7, 2.9), Pose::new(-1.1, 0.3, -0.4)] {
            for (seq, origin) in p.sequences.iter().zip(&p.origin_rollouts) {
                place(&start, start.theta_rad.sin_cos(), origin, &mut placed);
                rollout(&start, seq, &p.steps, &mut direct);
                for (a, b) in placed.iter().zip(&direct) {
                    assert!(a.point().distance(&b.point()) < 1e-12, "{a:?} vs {b:?}");
                    assert!((a.theta_rad - b.theta_rad).abs() < 1e-12);
                    farthest = farthest.max(a.point().distance(&start.point()));
                }
            }
        }
        assert!(farthest <= p.reach_m + 1e-12 && farthest > 0.99 * p.reach_m);
    }
}
