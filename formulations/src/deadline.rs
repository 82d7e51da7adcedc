//! When a controller call must end: a time, and a flag another thread can raise to cancel
//! the call (its fleet's session was deleted, its client went away).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// The end of a call's budget; checked by the builds and searches as they go.
#[derive(Debug, Clone)]
pub struct Deadline {
    /// The time the call must be done by.
    pub at: Instant,
    /// Raised by another thread to end the call now.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Deadline {
    /// A deadline at `at`, not cancellable.
    pub fn at(at: Instant) -> Self {
        Self { at, cancel: None }
    }

    /// A deadline at `at` that `cancel` ends early.
    pub fn cancellable(at: Instant, cancel: Arc<AtomicBool>) -> Self {
        Self {
            at,
            cancel: Some(cancel),
        }
    }

    /// The same cancel flag with an earlier time, when `at` comes first.
    pub fn sooner(&self, at: Instant) -> Self {
        Self {
            at: self.at.min(at),
            cancel: self.cancel.clone(),
        }
    }

    /// True once the time has come or the call was cancelled.
    pub fn passed(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
            || Instant::now() >= self.at
    }
}
