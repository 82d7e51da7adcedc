//! Where a controller can hand every model it gives its solver, with the solver's word on
//! it: what `smpc simulate --record-models` writes out as MPS files (docs/solvers.md).

use super::{LpOutcome, SolverKind, SolverOptions};
use crate::lp::LinearModel;
use std::sync::Arc;

/// One solve, as the controller ran it.
#[derive(Debug, Clone, Copy)]
pub struct RecordedSolve<'a> {
    /// The model handed over.
    pub lp: &'a LinearModel,
    /// The backend that solved it.
    pub solver: SolverKind,
    /// Its options (time limit, gap, threads).
    pub options: &'a SolverOptions,
    /// How it ended.
    pub outcome: &'a LpOutcome,
}

/// Takes every solve a controller records. Called on the solving thread, inside the
/// controller's budget: an implementation should hand the work on, not do it there.
pub trait ModelSink: Send + Sync + std::fmt::Debug {
    /// Takes one solve.
    fn record(&self, solve: &RecordedSolve<'_>);
}

/// A shared sink; two are equal when they are the same sink.
#[derive(Debug, Clone)]
pub struct SinkRef(pub Arc<dyn ModelSink>);

impl PartialEq for SinkRef {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::addr_eq(Arc::as_ptr(&self.0), Arc::as_ptr(&other.0))
    }
}
