//! The MILP over enumerated mode sequences ([`crate::milp::Formulation::Enumerated`]).
//!
//! Under move blocking (Remark 3.1's motion policy) a robot has m^blocks mode sequences over
//! the horizon (216 for the `extended` library and the default `[1, 1, N - 2]` blocks). The
//! model has one binary lambda_{i,s} per robot i and sequence s, with sum_s lambda_{i,s} = 1;
//! the per-step mode binaries of `docs/formulation.md` (section 5) are the sums delta_{i,t,sigma} =
//! sum_{s : s_t = sigma} lambda_{i,s}. Because every sequence's rollout of (7) is computed
//! exactly, the predicted position p_{i,t} = sum_s lambda_{i,s} p_{i,s,t} is exact for a
//! binary lambda (no linearisation), and the cost of a sequence (the true 2-norm of (10)
//! summed over the horizon, plus the terminal cost-to-go) is a constant objective coefficient.
//!
//! - Obstacles and walls: a sequence's positions are constants, so "outside the obstacle" is
//!   decided for every sequence when the model is built, and a sequence that breaks it (or the
//!   arena box, or the true circles along the segments between samples) gets no column: the
//!   feasible set of the big-M rows, without their binaries. With `exact_circles` (default)
//!   the test is the circle of radius r + r_obs + margin itself, for both facet strategies
//!   (the obstacle and the candidate's positions are constants: no binary and no guess is
//!   needed); without, the paper's n_pol-gon (12)-(13), or with [`crate::milp::FacetStrategy::Fixed`] the
//!   one facet (13b) chosen on the last trajectory.
//! - Robot pairs closer than r_prx (15): [`crate::milp::PairRows::Conflicts`] (default) writes one
//!   set-packing row per sequence of robot i over the sequences of robot j it clashes with;
//!   [`crate::milp::PairRows::Facets`] ties position columns to the lambdas and writes the pair polygon (14)
//!   with one big-M facet binary per facet and step, each with its own tight M.
//! - A robot in no proximal pair keeps only its cheapest feasible sequence: its lambdas
//!   appear in its own choice row and the objective alone, so every other one is dominated.
//!   A robot in a pair keeps a shortlist (`candidates_per_robot`).
//! - Every radius is floored at what standing still keeps, so that the all-stop sequence
//!   always has a column and the model is always feasible (Remark 3.1).

mod aim;
mod candidates;
mod keep;
mod model;
mod open;
mod pairs;
mod polish;
mod sample;
mod scan;
mod start;
mod ways_out;

pub use polish::polish;
pub(crate) use sample::robot_way_round_m;
pub use scan::{scan, Scanned};

pub use crate::sequences::{tie_break, IDLE_COST_M, MOTION_COST_M};
pub use model::{Candidate, PairClashes, PairStep, SequenceModel};

use crate::deadline::Deadline;
use crate::error::{Error, Result};
use crate::lp::{LinearModel, RowKind};
use crate::milp::prepared::Prepared;
use crate::milp::settings::{Formulation, PairRows};
use crate::problem::Problem;
use sample::Sample;

/// Builds the enumerated MILP for one sample. `previous` is the last plan shifted by one
/// sample (the fixed facets are chosen on its rollout, and it is a MIP start tried).
pub fn build(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    prepared: &Prepared,
) -> Result<SequenceModel> {
    build_until(problem, previous, prepared, None)?
        .ok_or_else(|| Error::Internal("a build without a deadline ran out of time".into()))
}

/// [`build`] that gives up once `stop_at` has passed (checked between robots, between robot
/// pairs): `Ok(None)` then, and the caller falls back.
pub fn build_until(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    prepared: &Prepared,
    stop_at: Option<&Deadline>,
) -> Result<Option<SequenceModel>> {
    build_group_until(problem, previous, prepared, stop_at, &[])
}

/// [`build_until`] for one proximity group, whose cost-to-go also goes round `others`
/// (robots of other groups).
pub(crate) fn build_group_until(
    problem: &Problem<'_>,
    previous: Option<&[Vec<usize>]>,
    prepared: &Prepared,
    stop_at: Option<&Deadline>,
    others: &[crate::model::Point],
) -> Result<Option<SequenceModel>> {
    let Formulation::Enumerated(settings) = &prepared.settings().formulation else {
        return Err(Error::invalid(
            "settings.formulation",
            "prepared for the linearised formulation, not the enumerated one",
        ));
    };
    problem.validate()?;
    problem.check_plan("last_trajectory", previous, prepared.horizon())?;
    let out_of_time = || stop_at.is_some_and(Deadline::passed);
    let sample = Sample::new(*problem, previous, prepared, settings, others);
    let keeps = pairs::pair_keeps(&sample);
    let Some(generated) = candidates::generate(&sample, &keeps, previous, &out_of_time) else {
        return Ok(None);
    };
    let candidates = generated.candidates;
    let mut lp = LinearModel::default();
    let columns = choice_columns(&mut lp, &candidates);
    let Some(clashes) = pairs::clashes(&sample, &keeps, &candidates, &out_of_time) else {
        return Ok(None);
    };
    if out_of_time() {
        return Ok(None);
    }
    let n = problem.robots();
    let (position_columns, pair_steps) = match settings.pair_rows {
        PairRows::Conflicts => {
            pairs::conflict_rows(&mut lp, &clashes, &columns);
            (vec![None; n], Vec::new())
        }
        PairRows::Facets => {
            let positions = pairs::position_columns(&mut lp, &sample, &candidates, &columns);
            let steps = pairs::facet_rows(&mut lp, &sample, &keeps, &candidates, &positions);
            (positions, steps)
        }
    };
    let mut model = SequenceModel {
        lp,
        robots: n,
        horizon: prepared.horizon(),
        candidates,
        columns,
        position_columns,
        pair_steps,
        enumerated: prepared.sequences.len(),
        conflicts: clashes
            .iter()
            .flat_map(|pc| &pc.of_first)
            .map(Vec::len)
            .sum(),
        clashes,
        removed: generated.removed,
        dominated: generated.dominated,
        start: Vec::new(),
        bound_attained: false,
        margin_m: prepared.margin_m,
        n_pol: prepared.settings().n_pol,
        pair_footprint: problem.scene.robot.pair_footprint,
    };
    if out_of_time() {
        return Ok(None);
    }
    (model.start, model.bound_attained) = start::start_values(&model, previous);
    Ok(Some(model))
}

/// One binary lambda per kept candidate (its cost the objective coefficient) and one choice
/// row per robot, sum lambda = 1.
fn choice_columns(
    lp: &mut LinearModel,
    candidates: &[Vec<crate::milp::enumerated::Candidate>],
) -> Vec<Vec<usize>> {
    let columns: Vec<Vec<usize>> = candidates
        .iter()
        .map(|cands| {
            cands
                .iter()
                .map(|c| lp.add_column(0.0, 1.0, true, c.cost()))
                .collect()
        })
        .collect();
    for cols in &columns {
        lp.add_row(
            RowKind::ModeChoice,
            cols.iter().map(|&c| (c, 1.0)).collect(),
            1.0,
            1.0,
        );
    }
    columns
}

/// A test scene: the Robotarium's arena with two circles and a wall.
#[cfg(test)]
fn walled_scene() -> crate::problem::Scene {
    use crate::geometry::Circle;
    use crate::model::{Point, RobotParams};
    let mut scene = crate::problem::Scene::robotarium(
        RobotParams::default(),
        vec![Circle::new(0.3, 0.1, 0.1), Circle::new(-0.5, -0.3, 0.15)],
    );
    scene.polygons = vec![crate::polygon::Polygon::wall(
        Point::new(-0.3, 0.45),
        Point::new(0.6, 0.45),
        0.04,
    )];
    scene
}
