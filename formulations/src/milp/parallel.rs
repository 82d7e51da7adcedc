//! Jobs run side by side on a few scoped threads, each thread taking the next job as it is
//! free; the results in the jobs' order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Runs `job(0)`, ..., `job(jobs - 1)` on `workers` threads (the calling thread one of them;
/// inline when `workers` is 1 or there is one job) and returns the results in job order.
/// Jobs are taken in order, so the first ones start first.
pub(crate) fn run_parallel<T, F>(jobs: usize, workers: usize, job: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync,
{
    if workers <= 1 || jobs <= 1 {
        return (0..jobs).map(job).collect();
    }
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..jobs).map(|_| None).collect());
    let work = || loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        if k >= jobs {
            break;
        }
        let out = job(k);
        // a poisoned lock means another job panicked; that panic is re-raised by the scope
        if let Ok(mut r) = results.lock() {
            r[k] = Some(out);
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..workers.min(jobs) {
            scope.spawn(work);
        }
        work();
    });
    results
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .into_iter()
        .map(|r| r.expect("every job ran: the scope joined every thread"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_runs_once_and_results_keep_the_job_order() {
        let runs = AtomicUsize::new(0);
        for workers in [1, 2, 3, 8] {
            runs.store(0, Ordering::Relaxed);
            let out = run_parallel(50, workers, |k| {
                runs.fetch_add(1, Ordering::Relaxed);
                (k * k, std::thread::current().id())
            });
            assert_eq!(runs.load(Ordering::Relaxed), 50);
            assert_eq!(
                out.iter().map(|o| o.0).collect::<Vec<_>>(),
                (0..50).map(|k| k * k).collect::<Vec<_>>()
            );
        }
        // with more than one worker, more than one thread does the work
        let out = run_parallel(64, 2, |_| {
            std::thread::sleep(std::time::Duration::from_millis(1));
            std::thread::current().id()
        });
        let threads: std::collections::HashSet<_> = out.into_iter().collect();
        assert_eq!(threads.len(), 2);
    }
}
