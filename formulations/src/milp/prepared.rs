//! What a MILP controller prepares once per settings and scene and reuses at every sample:
//! the validated settings, the facet normals, the move blocks, the enumerated sequences and
//! every mode's step.

use crate::error::Result;
use crate::geometry::facet_normals;
use crate::milp::sequences::{candidate_sequences, ModeStep};
use crate::milp::settings::{FacetStrategy, Formulation, MilpSettings};
use crate::problem::Scene;
use nalgebra::Vector2;

/// The per-settings cache of a MILP formulation, made for one scene (the modes, the robot and
/// the sample time decide the sequences' steps; the obstacles decide the proximity check).
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    settings: MilpSettings,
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
    /// The margin in force (m).
    pub(crate) margin_m: f64,
}

impl Prepared {
    /// Validates `settings` for `scene` and prepares what every sample reuses.
    pub fn new(settings: &MilpSettings, facets: FacetStrategy, scene: &Scene) -> Result<Self> {
        settings.validate_for(scene)?;
        scene.validate()?;
        let block_of_step = settings.block_of_step();
        let m = scene.modes.len();
        let sequences = match &settings.formulation {
            Formulation::Enumerated(e) => {
                candidate_sequences(m, &block_of_step, e.one_switch_sequences)
            }
            Formulation::Linearised(_) => Vec::new(),
        };
        let cost_directions = match &settings.formulation {
            Formulation::Linearised(l) => facet_normals(l.n_cost),
            Formulation::Enumerated(_) => Vec::new(),
        };
        let iw = scene.robot.inter_wheel_m;
        let v_max = scene.modes.max_speed_mps(iw);
        Ok(Self {
            settings: settings.clone(),
            facets,
            scene: scene.clone(),
            normals: facet_normals(settings.n_pol),
            cost_directions,
            block_of_step,
            sequences,
            steps: ModeStep::of_modes(scene),
            margin_m: settings.margin_for(scene.sample_time_s, v_max),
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
}
