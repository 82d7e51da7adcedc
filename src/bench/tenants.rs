//! `smpc bench-http --tenants K`: one legitimate 30-robot fleet at 30 Hz, under its own API
//! key, beside K clients of K other keys looping on the heaviest problem the service accepts
//! for the DVZ (200 robots among 240 obstacles), against a `smpc serve` child process on
//! loopback. Prints what the legitimate fleet saw. A command that prints figures, not a
//! test; every loop is bounded by the duration.

use crate::bench::abuse::{hammer, largest_problem, ServerProcess};
use crate::bench::http::{drive_as, FleetStats};
use crate::controllers::{controller_spec, ControllerKind};
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::service::client::{fleet_spec, Http};
use crate::sim::metrics::percentile;
use serde_json::{json, Value};
use smpc_formulations::MilpSettings;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Robots of the legitimate fleet.
const LEGITIMATE_ROBOTS: usize = 30;

/// The key of tenant `k` (k = 0 is the legitimate fleet's).
fn key(k: usize) -> String {
    format!("tenant-{k:02}-0123456789abcdef")
}

/// The heaviest DVZ problem the service accepts: the largest problem with the DVZ.
fn heaviest_dvz() -> Value {
    let mut body = largest_problem();
    body["fleet"]["controller"] = json!({"kind": "dvz", "horizon": 5, "time_limit_s": 0.03});
    body
}

/// Runs the benchmark and prints its figures.
pub fn run(attackers: usize, duration_s: f64) -> Result<()> {
    let dir = std::env::temp_dir().join(format!("smpc-tenants-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io("making the key folder", e))?;
    let keys = dir.join("keys");
    let text: String = (0..=attackers).map(|k| key(k) + "\n").collect();
    std::fs::write(&keys, text).map_err(|e| Error::io("writing the keys", e))?;
    let keys_arg = keys.to_string_lossy().to_string();
    let server = ServerProcess::start(&["--api-key-file", &keys_arg])?;
    let url = server.url.clone();
    let scenario = Scenario::tiled(
        PathKind::Ellipse,
        1,
        LEGITIMATE_ROBOTS,
        &GeneratorSettings::default(),
    )?;
    let spec = fleet_spec(
        &scenario,
        &controller_spec(ControllerKind::Milp, &MilpSettings::default())?,
    );
    let heavy = heaviest_dvz();
    crate::console::say(&format!(
        "one milp fleet of {LEGITIMATE_ROBOTS} robots at 30 Hz for {duration_s} s (key 0) beside {attackers} clients (keys 1..={attackers}) looping on /v1/solve with DVZ, {} robots, {} obstacles; smpc serve with its defaults on {url}\n",
        smpc_api::types::MAX_ROBOTS,
        smpc_api::types::MAX_OBSTACLES
    ))?;
    let stop = AtomicBool::new(false);
    let counts = [AtomicU64::new(0), AtomicU64::new(0)];
    let legitimate: Result<FleetStats> = std::thread::scope(|s| {
        for k in 1..=attackers {
            let (url, heavy, stop, counts) = (&url, &heavy, &stop, &counts);
            s.spawn(move || hammer(url, Some(&key(k)), heavy, stop, counts));
        }
        let http = Http::connect(&url).map(|h| h.with_api_key(&key(0)));
        let out = http.and_then(|h| drive_as(h, &scenario, &spec, duration_s));
        stop.store(true, Ordering::Relaxed);
        out
    });
    let _ = std::fs::remove_dir_all(&dir);
    let stats = legitimate?;
    let answered = stats.round_trip_s.len() as u64;
    let sent = answered + stats.refused + stats.server_errors;
    let in_time = answered - stats.deadline_missed;
    let ms: Vec<f64> = stats.round_trip_s.iter().map(|x| x * 1e3).collect();
    crate::console::say("| legitimate steps | answered with a plan in time | refused (4xx/503) | 5xx | deadline missed | round trip p50 ms | p99 ms | attacker solves answered | attacker solves refused | server peak RSS MB |\n|---|---|---|---|---|---|---|---|---|---|")?;
    crate::console::say(&format!(
        "| {sent} | {in_time} ({:.1} %) | {} | {} | {} | {:.3} | {:.3} | {} | {} | {:.0} |",
        100.0 * in_time as f64 / sent.max(1) as f64,
        stats.refused,
        stats.server_errors,
        stats.deadline_missed,
        percentile(&ms, 50.0),
        percentile(&ms, 99.0),
        counts[0].load(Ordering::Relaxed),
        counts[1].load(Ordering::Relaxed),
        server.memory_mb("VmHWM:"),
    ))?;
    Ok(())
}
