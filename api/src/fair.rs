//! Each API key's recent use of the solver slots: the solve time of its requests, decayed
//! with a time constant of [`USAGE_TIME_CONSTANT_S`]. A key whose use is below the average
//! of the keys in use may take the slots kept back from heavy steps, so that keys looping
//! on heavy steps cannot starve another key's fleet (README, "Security model").

use crate::session::Owner;
use std::collections::HashMap;
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

/// How fast a key's use is forgotten (s): use 1 s ago counts 1/e.
pub const USAGE_TIME_CONSTANT_S: f64 = 1.0;

/// Use below this (s) is forgotten: the key is no longer in use.
const FORGOTTEN_S: f64 = 1e-4;

/// The decayed solve time of every key in use.
#[derive(Debug, Default)]
pub(crate) struct KeyUsage {
    by_owner: Mutex<HashMap<Owner, (f64, Instant)>>,
}

impl KeyUsage {
    /// Books `solve_s` of solver time to `owner`, now.
    pub(crate) fn record(&self, owner: Owner, solve_s: f64) {
        let now = Instant::now();
        let mut map = self.by_owner.lock().unwrap_or_else(PoisonError::into_inner);
        let entry = map.entry(owner).or_insert((0.0, now));
        entry.0 = decayed(entry.0, entry.1, now) + solve_s;
        entry.1 = now;
        map.retain(|_, (used, at)| decayed(*used, *at, now) >= FORGOTTEN_S);
    }

    /// True when `owner` has used less than the average of the keys in use (itself
    /// counted); never with a single key in use, so that without keys nothing changes.
    pub(crate) fn below_average(&self, owner: Owner) -> bool {
        let now = Instant::now();
        let map = self.by_owner.lock().unwrap_or_else(PoisonError::into_inner);
        let own = map.get(&owner).map_or(0.0, |(u, at)| decayed(*u, *at, now));
        let (mut total, mut keys) = (own, 1usize);
        for (_, (used, at)) in map.iter().filter(|(o, _)| **o != owner) {
            total += decayed(*used, *at, now);
            keys += 1;
        }
        keys > 1 && own < total / keys as f64
    }
}

/// `used` booked at `at`, as it counts at `now`.
fn decayed(used: f64, at: Instant, now: Instant) -> f64 {
    used * (-(now.saturating_duration_since(at).as_secs_f64()) / USAGE_TIME_CONSTANT_S).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_that_uses_little_is_below_the_average_and_a_lone_key_is_not() {
        let usage = KeyUsage::default();
        assert!(!usage.below_average(Some(0)), "no key in use");
        usage.record(Some(0), 0.5);
        assert!(!usage.below_average(Some(0)), "alone");
        for attacker in 1..=4 {
            usage.record(Some(attacker), 0.8);
        }
        usage.record(Some(5), 0.002);
        assert!(usage.below_average(Some(5)));
        assert!(usage.below_average(Some(9)), "a key not yet seen");
        assert!(!usage.below_average(Some(1)));
        // without keys every request has the same owner
        let none = KeyUsage::default();
        none.record(None, 0.8);
        assert!(!none.below_average(None));
    }
}
