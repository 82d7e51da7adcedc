//! Jobs run on the machine's cores: one worker thread per core, each pinned to its own core
//! when there are enough, so that the call times of concurrent runs do not share one; the
//! results in job order.

use crate::error::{Error, Result};
use std::collections::VecDeque;
use std::sync::{mpsc, Mutex};

/// How many workers run at once, and whether each has a core of its own.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Workers at once.
    pub workers: usize,
    /// Each worker pinned to its own core.
    pub pinned: bool,
    /// What that means for timings, for a table's caption.
    pub text: String,
}

impl Placement {
    /// `asked` workers (default one per core) for `jobs` jobs, pinned when the cores suffice
    /// and `may_pin` (a job that runs a child process would share its core).
    pub fn for_jobs(jobs: usize, asked: Option<usize>, may_pin: bool) -> Self {
        let cores = core_affinity::get_core_ids().unwrap_or_default().len();
        let workers = asked.unwrap_or(cores.max(1)).clamp(1, jobs.max(1));
        let pinned = may_pin && workers <= cores;
        let text = if pinned {
            format!("{workers} run(s) at once, each worker thread pinned to its own core ({cores} cores)")
        } else {
            format!("{workers} run(s) at once on {cores} core(s), not pinned: timings share cores")
        };
        Self {
            workers,
            pinned,
            text,
        }
    }
}

/// Runs `run` on every job with `placement`'s workers; the results in job order (the first
/// error, if any).
pub fn run_on_workers<J: Sync, T: Send>(
    jobs: &[J],
    placement: &Placement,
    run: impl Fn(&J) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let queue = Mutex::new((0..jobs.len()).collect::<VecDeque<_>>());
    let (tx, rx) = mpsc::channel::<(usize, Result<T>)>();
    std::thread::scope(|scope| {
        for w in 0..placement.workers {
            let tx = tx.clone();
            let (queue, run) = (&queue, &run);
            let core = if placement.pinned {
                cores.get(w).copied()
            } else {
                None
            };
            scope.spawn(move || {
                if let Some(c) = core {
                    core_affinity::set_for_current(c);
                }
                loop {
                    let next = queue.lock().ok().and_then(|mut q| q.pop_front());
                    let Some(k) = next else { break };
                    if tx.send((k, run(&jobs[k]))).is_err() {
                        break;
                    }
                }
            });
        }
    });
    drop(tx);
    let mut outputs: Vec<Option<T>> = (0..jobs.len()).map(|_| None).collect();
    for (k, out) in rx {
        outputs[k] = Some(out?);
    }
    outputs
        .into_iter()
        .enumerate()
        .map(|(k, o)| o.ok_or_else(|| Error::invalid("jobs", format!("run {k} did not finish"))))
        .collect()
}
