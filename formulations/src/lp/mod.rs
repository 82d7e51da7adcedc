//! A solver-neutral linear model: columns, rows and their bounds. The formulations build
//! one of these (a pure function, testable without a solver); `solve` hands it to a backend,
//! [`mps`] writes it for any other solver and reads it back.

pub mod mps;

use serde::{Deserialize, Serialize};

/// One column (variable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Integrality (binaries are integer columns in [0, 1]).
    pub integer: bool,
    /// Objective coefficient (the model is minimised).
    pub cost: f64,
}

/// What a row stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RowKind {
    /// Exactly one mode per robot and step.
    ModeChoice,
    /// Cost epigraph e >= h_q . (p - p_ref).
    CostEpigraph,
    /// A facet of an obstacle polygon (one kept facet, or one big-M facet).
    Obstacle,
    /// A facet of a robot-pair polygon.
    RobotPair,
    /// At least one facet binary is set.
    Disjunction,
    /// An arena wall.
    Arena,
    /// A product of a mode binary and the heading's deviation (four big-M rows each).
    Product,
    /// A moving agent's predicted disc: one facet, softened by a costed slack where standing
    /// still cannot keep it.
    Agent,
}

impl RowKind {
    /// Every kind.
    pub const ALL: [RowKind; 8] = [
        RowKind::ModeChoice,
        RowKind::CostEpigraph,
        RowKind::Obstacle,
        RowKind::RobotPair,
        RowKind::Disjunction,
        RowKind::Arena,
        RowKind::Product,
        RowKind::Agent,
    ];

    /// The snake_case name (the prefix of the row's name in an MPS file).
    pub fn as_str(&self) -> &'static str {
        match self {
            RowKind::ModeChoice => "mode_choice",
            RowKind::CostEpigraph => "cost_epigraph",
            RowKind::Obstacle => "obstacle",
            RowKind::RobotPair => "robot_pair",
            RowKind::Disjunction => "disjunction",
            RowKind::Arena => "arena",
            RowKind::Product => "product",
            RowKind::Agent => "agent",
        }
    }
}

/// One row: lower <= sum coef * x <= upper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// (column, coefficient) pairs.
    pub terms: Vec<(usize, f64)>,
    /// Lower bound (may be -inf).
    pub lower: f64,
    /// Upper bound (may be +inf).
    pub upper: f64,
    /// What the row stands for.
    pub kind: RowKind,
}

impl Row {
    /// The row's activity at `x`.
    pub fn activity(&self, x: &[f64]) -> f64 {
        self.terms.iter().map(|&(c, a)| a * x[c]).sum()
    }
    /// How far `x` is outside the row's bounds (0 when satisfied).
    pub fn violation(&self, x: &[f64]) -> f64 {
        let a = self.activity(x);
        (self.lower - a).max(a - self.upper).max(0.0)
    }
}

/// A minimisation MILP.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    /// Columns.
    pub columns: Vec<Column>,
    /// Rows.
    pub rows: Vec<Row>,
}

impl LinearModel {
    /// Adds a column and returns its index.
    pub fn add_column(&mut self, lower: f64, upper: f64, integer: bool, cost: f64) -> usize {
        self.columns.push(Column {
            lower,
            upper,
            integer,
            cost,
        });
        self.columns.len() - 1
    }
    /// Adds a binary column.
    pub fn add_binary(&mut self) -> usize {
        self.add_column(0.0, 1.0, true, 0.0)
    }
    /// Adds a row; zero coefficients are dropped.
    pub fn add_row(&mut self, kind: RowKind, terms: Vec<(usize, f64)>, lower: f64, upper: f64) {
        let terms = terms.into_iter().filter(|&(_, a)| a != 0.0).collect();
        self.rows.push(Row {
            terms,
            lower,
            upper,
            kind,
        });
    }
    /// The objective at `x`.
    pub fn objective(&self, x: &[f64]) -> f64 {
        self.columns.iter().zip(x).map(|(c, v)| c.cost * v).sum()
    }
    /// The largest violation of any row or column bound at `x` (integrality aside).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let rows = self.rows.iter().map(|r| r.violation(x)).fold(0.0, f64::max);
        let cols = self
            .columns
            .iter()
            .zip(x)
            .map(|(c, &v)| (c.lower - v).max(v - c.upper).max(0.0))
            .fold(0.0, f64::max);
        rows.max(cols)
    }
    /// True when `x` keeps every row and bound within `tolerance` and its integer columns
    /// are within `tolerance` of an integer.
    pub fn is_feasible(&self, x: &[f64], tolerance: f64) -> bool {
        self.max_violation(x) <= tolerance
            && self
                .columns
                .iter()
                .zip(x)
                .all(|(c, v)| !c.integer || (v - v.round()).abs() <= tolerance)
    }
    /// Number of integer columns.
    pub fn integers(&self) -> usize {
        self.columns.iter().filter(|c| c.integer).count()
    }
}
