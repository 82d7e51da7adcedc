//! The paper's Tables I and II, kept in the repository, and eta with the paper's sign.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// One row of the paper's tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// Path.
    pub path: String,
    /// J-tilde of the DVZ SMPC.
    pub j_dvz: f64,
    /// J-tilde of the polytope SMPC.
    pub j_pol: f64,
    /// eta_J (%).
    pub eta_j_pct: f64,
    /// t of the DVZ SMPC (s).
    pub t_dvz_s: f64,
    /// t of the polytope SMPC (s).
    pub t_pol_s: f64,
    /// eta_t (%).
    pub eta_t_pct: f64,
}

/// One of the paper's tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperTable {
    /// Its caption.
    pub title: String,
    /// Its rows.
    pub rows: Vec<PaperRow>,
}

/// The paper's Tables I and II (`data/paper_tables.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperTables {
    /// Where the numbers come from.
    pub source: String,
    /// Table I, simulation.
    pub table_1: PaperTable,
    /// Table II, Robotarium.
    pub table_2: PaperTable,
}

/// The paper's values, kept in the repository.
pub const PAPER_TABLES_JSON: &str = include_str!("../../data/paper_tables.json");

/// Parses the paper's values.
pub fn paper_tables() -> Result<PaperTables> {
    serde_json::from_str(PAPER_TABLES_JSON).map_err(|e| Error::Json {
        context: "data/paper_tables.json".into(),
        source: e,
    })
}

/// eta in percent with the paper's sign: positive when `other` is better (lower) than `reference`.
pub fn eta_pct(reference: f64, other: f64) -> f64 {
    if reference == 0.0 {
        0.0
    } else {
        100.0 * (reference - other) / reference
    }
}
