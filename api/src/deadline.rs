//! A solve under a solver slot and the request's deadline, counted from the request's
//! arrival.

use crate::error::{ApiError, Result};
use crate::session::Owner;
use crate::settings::SolveOn;
use crate::{AppState, SolverSlots};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::OwnedSemaphorePermit;

/// When a request's head arrived: put in its extensions by the connection loop, the first
/// thing that sees it. The deadline counts from here.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arrival(pub Instant);

/// Who asks for a solver slot: how heavy its step is, and whose fleet it is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Asker {
    /// The step's work is at most `light_work_max`.
    pub light: bool,
    /// The API key of the fleet.
    pub owner: Owner,
}

/// A free slot now: a light step tries the reserved pool first, then the shared one; a
/// heavy step takes none while a light one waits. `light` here stands for every step that
/// may take the reserved slots: a light one, or one of a key below the average use.
fn take_slot(slots: &SolverSlots, light: bool) -> Option<OwnedSemaphorePermit> {
    if light {
        if let Ok(p) = slots.light.clone().try_acquire_owned() {
            return Some(p);
        }
    } else if slots.light_waiting.load(Ordering::Relaxed) > 0 {
        return None;
    }
    slots.shared.clone().try_acquire_owned().ok()
}

/// One light step counted as waiting for as long as it lives: dropped with its wait, also
/// when the wait is cancelled (a timeout or a closed connection drops the future).
struct LightWaiting<'a>(&'a AtomicUsize);

impl<'a> LightWaiting<'a> {
    fn new(count: &'a AtomicUsize) -> Self {
        count.fetch_add(1, Ordering::Relaxed);
        Self(count)
    }
}

impl Drop for LightWaiting<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The first slot to free up that this step may take. Light steps go first: a heavy step
/// that gets a slot while a light one waits hands it on and waits again.
async fn wait_for_slot(slots: &SolverSlots, light: bool) -> Option<OwnedSemaphorePermit> {
    if light {
        let _waiting = LightWaiting::new(&slots.light_waiting);
        return tokio::select! {
            p = slots.light.clone().acquire_owned() => p.ok(),
            p = slots.shared.clone().acquire_owned() => p.ok(),
        };
    }
    loop {
        let permit = slots.shared.clone().acquire_owned().await.ok()?;
        if slots.light_waiting.load(Ordering::Relaxed) == 0 {
            return Some(permit);
        }
        drop(permit);
        tokio::time::sleep(Duration::from_micros(200)).await;
    }
}

/// Runs `work` under a solver slot and the request deadline (from `arrived`), on the thread
/// `solve_on` says; returns its value and `false`, or `on_timeout(elapsed_s)` and `true` when
/// the deadline passed first. `503` when no slot it may take frees within `queue_wait_s`; a
/// light step, and any step of a key that has used the solvers less than the average key
/// (`fair::KeyUsage`), may also take the slots reserved for them. The solve's time is booked
/// to its key.
pub(crate) async fn solve_with_deadline<T: Send + 'static>(
    state: &AppState,
    arrived: Instant,
    asker: Asker,
    work: impl FnOnce() -> Result<T> + Send + 'static,
    on_timeout: impl FnOnce(f64) -> T,
) -> Result<(T, bool)> {
    let light = asker.light || state.usage().below_average(asker.owner);
    let settings = state.settings();
    let deadline_s = settings.request_deadline_s;
    let elapsed_s = || arrived.elapsed().as_secs_f64();
    let late = |elapsed_s: f64| elapsed_s > deadline_s;
    if late(elapsed_s()) {
        return Ok((on_timeout(elapsed_s()), true));
    }
    // wait a little for a slot (fleets polling on the same clock arrive together), then
    // refuse: a solve that starts later than this would miss the sample anyway
    let wait = Duration::from_secs_f64(settings.queue_wait_s.min(deadline_s));
    let saturated = || ApiError::Saturated(settings.max_concurrent_solves);
    let (permit, queued) = match take_slot(state.solver_slots(), light) {
        Some(permit) => (permit, false),
        None if wait.is_zero() => return Err(saturated()),
        None => {
            match tokio::time::timeout(wait, wait_for_slot(state.solver_slots(), light)).await {
                Ok(Some(permit)) => (permit, true),
                _ => return Err(saturated()),
            }
        }
    };
    let multi_thread = tokio::runtime::Handle::current().runtime_flavor()
        == tokio::runtime::RuntimeFlavor::MultiThread;
    // a request that had to queue for its slot is in a busy spell and has spent part of its
    // deadline: it goes to the pool, where the deadline is kept even if the solve runs late
    let started = Instant::now();
    if settings.solve_on == SolveOn::RequestThread && multi_thread && !queued {
        // a panic in the solve is the same answer as on the pool, not a dropped connection
        let out = tokio::task::block_in_place(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(work))
        });
        drop(permit);
        state
            .usage()
            .record(asker.owner, started.elapsed().as_secs_f64());
        let done_s = elapsed_s();
        return match out {
            Err(_) => Err(ApiError::Internal("the solve panicked".into())),
            Ok(Ok(_)) if late(done_s) => Ok((on_timeout(done_s), true)),
            Ok(out) => out.map(|v| (v, false)),
        };
    }
    let booked = state.clone();
    let task = tokio::task::spawn_blocking(move || {
        let out = work();
        drop(permit);
        booked
            .usage()
            .record(asker.owner, started.elapsed().as_secs_f64());
        out
    });
    let left = Duration::from_secs_f64(deadline_s).saturating_sub(arrived.elapsed());
    let out = tokio::time::timeout(left, task).await;
    let done_s = elapsed_s();
    match out {
        Ok(Ok(Ok(_))) if late(done_s) => Ok((on_timeout(done_s), true)),
        Ok(Ok(out)) => out.map(|v| (v, false)),
        Ok(Err(join)) => Err(ApiError::Internal(format!("the solve failed: {join}"))),
        Err(_) => Ok((on_timeout(done_s), true)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ServiceSettings;

    #[tokio::test]
    async fn a_light_wait_that_times_out_leaves_heavy_steps_their_slots() {
        let settings = ServiceSettings {
            max_concurrent_solves: 2,
            reserved_light_solves: 1,
            ..ServiceSettings::default()
        };
        let slots = SolverSlots::new(&settings);
        // both pools busy: a light step has to wait, and gives up after 5 ms
        let held = (take_slot(&slots, true), take_slot(&slots, true));
        assert!(held.0.is_some() && held.1.is_some());
        let waited =
            tokio::time::timeout(Duration::from_millis(5), wait_for_slot(&slots, true)).await;
        assert!(waited.is_err(), "the wait should have timed out");
        assert_eq!(slots.light_waiting.load(Ordering::Relaxed), 0);
        drop(held);
        // idle again: a heavy step gets the shared slot at once
        assert!(take_slot(&slots, false).is_some());
    }

    #[tokio::test]
    async fn a_key_that_used_the_solvers_least_takes_the_kept_slot() {
        let settings = ServiceSettings {
            max_concurrent_solves: 2,
            reserved_light_solves: 1,
            queue_wait_s: 0.0,
            ..ServiceSettings::default()
        };
        let state = AppState::new(settings).expect("state");
        // key 1 has looped on heavy steps, key 0 has used the solvers a little
        state.usage().record(Some(1), 0.5);
        state.usage().record(Some(0), 0.001);
        let held = state.solver_slots().shared.clone().try_acquire_owned();
        assert!(held.is_ok(), "the shared slot");
        let heavy = |owner| Asker {
            light: false,
            owner,
        };
        let solve =
            |owner| solve_with_deadline(&state, Instant::now(), heavy(owner), || Ok(()), |_| ());
        assert!(solve(Some(0)).await.is_ok(), "key 0 takes the kept slot");
        assert!(
            matches!(solve(Some(1)).await, Err(ApiError::Saturated(_))),
            "key 1 may not"
        );
    }
}
