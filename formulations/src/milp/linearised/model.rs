//! The linearised model of one sample, with the maps to read a solution and start the solver.

use crate::lp::LinearModel;
use serde::{Deserialize, Serialize};

/// The other party of a collision constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Agent {
    /// Obstacle j.
    Obstacle(usize),
    /// Robot j.
    Robot(usize),
    /// Polygonal obstacle j.
    Polygon(usize),
    /// Moving agent j of the sample.
    Moving(usize),
}

/// A facet found satisfied by every reachable position: its (robot, agent, step) needs no row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrunedFacet {
    /// Robot i.
    pub robot: usize,
    /// The obstacle or robot j.
    pub agent: Agent,
    /// Step t (1..=N).
    pub step: usize,
    /// Facet nu (0-based) of the polygon turned to face the robot.
    pub facet: usize,
    /// That facet's normal h_nu (unit).
    pub normal: [f64; 2],
    /// The radius that facet is guaranteed to clear (m).
    pub radius_m: f64,
}

/// A predicted coordinate: constant + sum coef * mode column, linear in the mode binaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Affine {
    /// Constant part.
    pub constant: f64,
    /// (column, coefficient) pairs.
    pub terms: Vec<(usize, f64)>,
}

impl Affine {
    /// Value at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(c, a)| a * x[c]).sum::<f64>()
    }
}

/// A built MILP with the maps needed to read a solution and to start the solver.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearisedModel {
    /// The model.
    pub lp: LinearModel,
    /// Number of robots n.
    pub robots: usize,
    /// Horizon N.
    pub horizon: usize,
    /// Number of modes m.
    pub modes: usize,
    /// Linearised predicted positions `[x, y]` of robot i after step t + 1, `positions[i][t]`.
    pub positions: Vec<Vec<[Affine; 2]>>,
    /// Facets pruned as always satisfied.
    pub pruned: Vec<PrunedFacet>,
    /// A value for every column from the nominal trajectory (the MIP start).
    pub start: Vec<f64>,
    /// The margin in force (m).
    pub margin_m: f64,
    /// The move block of every step.
    pub block_of_step: Vec<usize>,
    /// The product columns u = delta_{robot, step, mode} dtheta_step.
    pub products: Vec<Product>,
}

/// A product column of the linearised model (`docs/formulation.md`, section 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Product {
    /// Its column.
    pub column: usize,
    /// Robot i.
    pub robot: usize,
    /// Step t (0-based).
    pub step: usize,
    /// Mode k.
    pub mode: usize,
    /// dtheta_t as an affine function of the mode columns.
    pub dtheta: Affine,
}

impl LinearisedModel {
    /// Number of move blocks per robot.
    pub fn blocks(&self) -> usize {
        crate::sequences::block_count(&self.block_of_step)
    }
    /// Number of mode binaries (robots x blocks x modes).
    pub fn mode_binaries(&self) -> usize {
        self.robots * self.blocks() * self.modes
    }
    /// Column of the binary delta_{i,t,sigma} (shared by the steps of a move block).
    pub fn mode_column(&self, robot: usize, step: usize, mode: usize) -> usize {
        (robot * self.blocks() + self.block_of_step[step]) * self.modes + mode
    }
    /// Reads the mode sequences from a solution: the largest binary per robot and step.
    pub fn sequences(&self, x: &[f64]) -> Vec<Vec<usize>> {
        (0..self.robots)
            .map(|i| {
                (0..self.horizon)
                    .map(|t| {
                        (0..self.modes)
                            .max_by(|&a, &b| {
                                x[self.mode_column(i, t, a)]
                                    .total_cmp(&x[self.mode_column(i, t, b)])
                            })
                            .unwrap_or(crate::modes::STOP)
                    })
                    .collect()
            })
            .collect()
    }
    /// The column values of a mode assignment (binaries only; other columns 0).
    pub fn assignment(&self, sequences: &[Vec<usize>]) -> Vec<f64> {
        let mut x = vec![0.0; self.lp.columns.len()];
        for (i, seq) in sequences.iter().enumerate() {
            for (t, &s) in seq.iter().enumerate() {
                x[self.mode_column(i, t, s)] = 1.0;
            }
        }
        // the products u = delta dtheta, from the binaries just set
        for p in &self.products {
            let delta = x[self.mode_column(p.robot, p.step, p.mode)];
            x[p.column] = delta * p.dtheta.eval(&x);
        }
        x
    }
}
