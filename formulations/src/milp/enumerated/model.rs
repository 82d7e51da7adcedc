//! The enumerated model of one sample: its candidates, its pair rows and the maps that read
//! a solution.

use crate::geometry::facet_normals;
use crate::lp::LinearModel;
use crate::model::Pose;
use serde::{Deserialize, Serialize};

/// One robot's candidate: a sequence, its exact rollout and its cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Mode per step.
    pub sequence: Vec<usize>,
    /// Poses after each step, model (7).
    pub poses: Vec<Pose>,
    /// Stage cost: sum over steps of the true distance to the reference (m).
    pub stage_cost: f64,
    /// Terminal cost-to-go (m).
    pub cost_to_go: f64,
    /// `tie_break`: breaks ties in favour of acting now (m).
    pub tie_break: f64,
}

impl Candidate {
    /// The objective coefficient.
    pub fn cost(&self) -> f64 {
        self.stage_cost + self.cost_to_go + self.tie_break
    }
}

/// A (robot pair, step) whose polygon rows are in the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairStep {
    /// Robots i < j.
    pub robots: (usize, usize),
    /// Step t (1..=N).
    pub step: usize,
    /// Facets kept: (facet index, its binary column, or `None` for a plain row).
    pub facets: Vec<(usize, Option<usize>)>,
    /// The radius the facets must clear (m).
    pub radius_m: f64,
}

/// The clashing candidates of one proximal robot pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairClashes {
    /// Robots i < j.
    pub robots: (usize, usize),
    /// Per candidate a of robot i, the candidates b of robot j whose positions break the
    /// pair's polygon at some step.
    pub of_first: Vec<Vec<usize>>,
}

/// The enumerated model of one sample, with the maps to read a solution.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceModel {
    /// The model.
    pub lp: LinearModel,
    /// Number of robots n.
    pub robots: usize,
    /// Horizon N.
    pub horizon: usize,
    /// Per robot, the candidates that have a column.
    pub candidates: Vec<Vec<Candidate>>,
    /// Per robot, the column of each kept candidate.
    pub columns: Vec<Vec<usize>>,
    /// Per robot and step, the (x, y) columns of its position, for robots in a proximal pair.
    pub position_columns: Vec<Option<Vec<[usize; 2]>>>,
    /// The pair polygons in the model.
    pub pair_steps: Vec<PairStep>,
    /// Sequences enumerated per robot.
    pub enumerated: usize,
    /// Sequences removed by obstacles, walls or the fixed facets (summed over robots).
    pub removed: usize,
    /// Sequences dropped as dominated (robots in no proximal pair) or off the shortlist.
    pub dominated: usize,
    /// Clashing candidate pairs (written as conflict rows with [`crate::milp::PairRows::Conflicts`]).
    pub conflicts: usize,
    /// Which candidates of each proximal pair clash.
    pub clashes: Vec<PairClashes>,
    /// A feasible value for every column: the MIP start.
    pub start: Vec<f64>,
    /// True when the start is every robot's cheapest candidate: it attains the bound of the
    /// relaxation without the pair rows, so it is optimal and no solver is needed.
    pub bound_attained: bool,
    /// The margin in force (m).
    pub margin_m: f64,
    /// Facets of the polygons, n_pol.
    pub n_pol: usize,
    /// The robots' pair disc, when it is not the body.
    pub pair_footprint: Option<crate::model::Footprint>,
}

impl SequenceModel {
    /// Where a robot at `pose` has its pair disc's centre.
    fn pair_centre(&self, pose: &Pose) -> crate::model::Point {
        self.pair_footprint
            .map_or_else(|| pose.point(), |f| f.centre(pose))
    }

    /// Number of sequence binaries.
    pub fn sequence_binaries(&self) -> usize {
        self.columns.iter().map(Vec::len).sum()
    }

    /// The chosen candidate of each robot: its largest lambda.
    pub fn chosen(&self, x: &[f64]) -> Vec<usize> {
        self.columns
            .iter()
            .map(|cols| {
                (0..cols.len())
                    .max_by(|&a, &b| x[cols[a]].total_cmp(&x[cols[b]]))
                    .unwrap_or(0)
            })
            .collect()
    }

    /// The mode sequences of a solution.
    pub fn sequences(&self, x: &[f64]) -> Vec<Vec<usize>> {
        self.sequences_of(&self.chosen(x))
    }

    /// The mode sequences of one candidate per robot.
    pub fn sequences_of(&self, chosen: &[usize]) -> Vec<Vec<usize>> {
        chosen
            .iter()
            .enumerate()
            .map(|(i, &c)| self.candidates[i][c].sequence.clone())
            .collect()
    }

    /// Column values for one candidate per robot: lambdas, positions and, per pair step,
    /// the binary of the facet with the largest clearance.
    pub fn assignment(&self, chosen: &[usize]) -> Vec<f64> {
        let mut x = vec![0.0; self.lp.columns.len()];
        for (i, &c) in chosen.iter().enumerate() {
            x[self.columns[i][c]] = 1.0;
            if let Some(cols) = &self.position_columns[i] {
                for (t, xy) in cols.iter().enumerate() {
                    let p = self.pair_centre(&self.candidates[i][c].poses[t]);
                    x[xy[0]] = p.x_m;
                    x[xy[1]] = p.y_m;
                }
            }
        }
        let normals = facet_normals(self.n_pol);
        for ps in &self.pair_steps {
            let (i, j) = ps.robots;
            let pi = self.pair_centre(&self.candidates[i][chosen[i]].poses[ps.step - 1]);
            let pj = self.pair_centre(&self.candidates[j][chosen[j]].poses[ps.step - 1]);
            let d = pi - pj;
            let best = ps
                .facets
                .iter()
                .filter_map(|&(k, z)| z.map(|z| (z, normals[k].dot(&d))))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((z, _)) = best {
                x[z] = 1.0;
            }
        }
        x
    }
}
