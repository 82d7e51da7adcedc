//! `smpc bench-http --abusers K`: well-behaved fleets at 30 Hz beside K clients looping on
//! the largest problem the service accepts and K more holding slow-loris and idle
//! connections, against a `smpc serve` child process on loopback; then 20 000 session
//! creations. Prints what the well-behaved fleets saw and the server's memory. A command
//! that prints figures, not a test; every loop is bounded by the duration.

use crate::bench::http::{drive, joined, FleetStats};
use crate::controllers::{controller_spec, ControllerKind};
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::service::client::{fleet_spec, Http};
use crate::sim::metrics::percentile;
use serde_json::{json, Value};
use smpc_formulations::MilpSettings;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Slow-loris and idle sockets each holding thread keeps open.
const LORIS_PER_THREAD: usize = 20;
const IDLE_PER_THREAD: usize = 100;

/// The `smpc serve` child.
pub(crate) struct ServerProcess {
    child: Child,
    pub(crate) url: String,
}

impl ServerProcess {
    /// `smpc serve` on a free loopback port with `extra` arguments.
    pub(crate) fn start(extra: &[&str]) -> Result<Self> {
        let exe = std::env::current_exe().map_err(|e| Error::io("finding smpc", e))?;
        let mut child = Command::new(exe)
            .args(["serve", "--addr", "127.0.0.1:0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Error::io("starting smpc serve", e))?;
        let stdout = child
            .stdout
            .take()
            .ok_or_else(|| Error::invalid("serve", "no stdout"))?;
        let mut banner = String::new();
        BufReader::new(stdout)
            .read_line(&mut banner)
            .map_err(|e| Error::io("reading the banner", e))?;
        let url = banner
            .trim()
            .strip_prefix("smpc serving on ")
            .ok_or_else(|| Error::invalid("serve", format!("unexpected banner {banner:?}")))?
            .to_string();
        Ok(Self { child, url })
    }

    /// A figure of /proc/PID/status in MB (`VmRSS`, `VmHWM`).
    pub(crate) fn memory_mb(&self, key: &str) -> f64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()));
        status
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with(key))
                    .and_then(|l| l.split_whitespace().nth(1))
                    .and_then(|kb| kb.parse::<f64>().ok())
            })
            .map_or(0.0, |kb| kb / 1024.0)
    }
}

impl Drop for ServerProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The largest problem the service accepts: its most robots, 0.12 m apart in a block of
/// 25 x 8 (below 0.42 m), its most obstacles and its most polygons of the most vertices
/// (above 0.55 m), its most moving agents (walking along the top wall), its longest path,
/// horizon 30, the widest proximity radius that horizon needs, and the time limit the
/// deadline allows.
pub fn largest_problem() -> Value {
    let n_path = smpc_api::types::MAX_PATH_POINTS;
    let path: Vec<Value> = (0..n_path)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n_path as f64;
            json!({"x_m": 1.3 * a.cos(), "y_m": 0.8 * a.sin()})
        })
        .collect();
    let obstacles: Vec<Value> = (0..smpc_api::types::MAX_OBSTACLES)
        .map(|j| {
            let side = if j % 2 == 0 { -1.0 } else { 1.0 };
            let x = -1.5 + 3.0 * ((j * 37) % 100) as f64 / 100.0;
            let y = side * (0.55 + 0.4 * ((j * 61) % 97) as f64 / 97.0);
            json!({"x_m": x, "y_m": y, "radius_m": 0.005})
        })
        .collect();
    let polygons: Vec<Value> = (0..smpc_api::types::MAX_FLEET_POLYGONS)
        .map(|j| {
            let side = if j % 2 == 0 { -1.0 } else { 1.0 };
            let (x, y) = (
                -1.5 + 3.0 * ((j * 53) % 100) as f64 / 100.0,
                side * (0.6 + 0.35 * ((j * 29) % 97) as f64 / 97.0),
            );
            let n = smpc_formulations::MAX_POLYGON_VERTICES;
            let vertices: Vec<Value> = (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    json!({"x_m": x + 0.004 * a.cos(), "y_m": y + 0.004 * a.sin()})
                })
                .collect();
            json!({"vertices": vertices})
        })
        .collect();
    let agents: Vec<Value> = (0..smpc_api::types::MAX_STEP_AGENTS)
        .map(|k| json!({"id": format!("a{k}"), "x_m": -1.5 + 0.047 * k as f64, "y_m": 0.97, "vx_mps": 0.1, "vy_mps": 0.0, "radius_m": 0.02}))
        .collect();
    let robots: Vec<Value> = (0..smpc_api::types::MAX_ROBOTS)
        .map(|i| {
            let (x, y) = (
                -1.44 + 0.12 * (i % 25) as f64,
                -0.42 + 0.12 * (i / 25) as f64,
            );
            json!({"id": format!("r{i}"), "x_m": x, "y_m": y, "theta_rad": 0.0})
        })
        .collect();
    json!({"fleet": {
        "obstacles": obstacles,
        "polygons": polygons,
        "path": path,
        "controller": {"kind": "milp", "horizon": smpc_api::types::MAX_HORIZON, "proximity_radius_m": 1.5, "time_limit_s": 0.03},
        "robots": robots,
    }, "agents": agents, "sample": 0})
}

/// Loops on `POST /v1/solve` with `body` until `stop`, under `key` when there is one
/// (reconnecting when the server closes the connection); counts the answers: `answers[0]`
/// the 200s, `answers[1]` every other status.
pub(crate) fn hammer(
    url: &str,
    key: Option<&str>,
    body: &Value,
    stop: &AtomicBool,
    answers: &[AtomicU64; 2],
) {
    let connect = || {
        Http::connect(url).map(|h| match key {
            Some(k) => h.with_api_key(k),
            None => h,
        })
    };
    let Ok(mut http) = connect() else {
        return;
    };
    while !stop.load(Ordering::Relaxed) {
        match http.request("POST", "/v1/solve", Some(body)) {
            Ok((status, _)) => {
                answers[usize::from(status != 200)].fetch_add(1, Ordering::Relaxed);
            }
            Err(_) => match connect() {
                Ok(h) => http = h,
                Err(_) => std::thread::sleep(Duration::from_millis(10)),
            },
        }
    }
}

/// Holds slow-loris (a header byte every 500 ms) and idle connections until `stop`,
/// opening new ones as the server closes them; counts the connections opened.
fn hold(addr: &str, stop: &AtomicBool, opened: &AtomicU64) {
    let open = || {
        opened.fetch_add(1, Ordering::Relaxed);
        TcpStream::connect(addr).ok()
    };
    let mut loris: Vec<Option<TcpStream>> = (0..LORIS_PER_THREAD).map(|_| open()).collect();
    let mut idle: Vec<Option<TcpStream>> = (0..IDLE_PER_THREAD).map(|_| open()).collect();
    while !stop.load(Ordering::Relaxed) {
        for s in &mut loris {
            let alive = s.as_mut().is_some_and(|t| t.write_all(b"X").is_ok());
            if !alive {
                *s = open();
                if let Some(t) = s.as_mut() {
                    let _ = t.write_all(b"GET /healthz HTTP/1.1\r\nX-Slow: ");
                }
            }
        }
        for s in &mut idle {
            let alive = s.as_ref().is_some_and(|t| {
                let _ = t.set_nonblocking(true);
                let mut b = [0u8; 1];
                !matches!(std::io::Read::read(&mut &*t, &mut b), Ok(0))
            });
            if !alive {
                *s = open();
            }
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// Creates and deletes `count` sessions on one connection; then times `/healthz`.
fn churn(url: &str, count: usize) -> Result<(f64, f64)> {
    let scenario = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())?;
    let spec = fleet_spec(
        &scenario,
        &controller_spec(ControllerKind::Greedy, &MilpSettings::default())?,
    );
    let mut http = Http::connect(url)?;
    for _ in 0..count {
        let (status, created) = http.request("POST", "/v1/fleets", Some(&spec))?;
        if status == 201 {
            let id = created["id"].as_str().unwrap_or_default();
            http.call("DELETE", &format!("/v1/fleets/{id}"))?;
        }
    }
    let mut ms = Vec::with_capacity(100);
    for _ in 0..100 {
        let t = Instant::now();
        http.call("GET", "/healthz")?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((percentile(&ms, 50.0), percentile(&ms, 99.0)))
}

/// Creates `count` sessions with a path of the largest accepted length, then deletes them;
/// returns the server's RSS (MB) with them all alive and after.
fn big_sessions(server: &ServerProcess, count: usize) -> Result<(f64, f64)> {
    let mut spec = largest_problem()["fleet"].clone();
    spec["controller"] = json!({"kind": "greedy"});
    spec["robots"] = json!([{"id": "r0", "x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0}]);
    let mut http = Http::connect(&server.url)?;
    let mut ids = Vec::with_capacity(count);
    for _ in 0..count {
        let (status, created) = http.request("POST", "/v1/fleets", Some(&spec))?;
        if status == 201 {
            ids.push(created["id"].as_str().unwrap_or_default().to_string());
        }
    }
    let alive = server.memory_mb("VmRSS:");
    for id in &ids {
        http.call("DELETE", &format!("/v1/fleets/{id}"))?;
    }
    // the allocator returns freed memory after a decay time (jemalloc: about 10 s)
    std::thread::sleep(Duration::from_secs(RELEASE_WAIT_S));
    Ok((alive, server.memory_mb("VmRSS:")))
}

/// How long after deleting sessions their memory is read again (s).
const RELEASE_WAIT_S: u64 = 15;

/// Runs the abuse benchmark and prints its figures.
pub fn run(abusers: usize, good_fleets: usize, duration_s: f64) -> Result<()> {
    // every client of this bench connects from 127.0.0.1, the attackers' hundreds of
    // connections too: one address may hold all 512, as before the per-client limit
    let server = ServerProcess::start(&["--max-connections-per-client", "512"])?;
    let url = server.url.clone();
    let addr = url.trim_start_matches("http://").to_string();
    let scenario = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())?;
    let spec = fleet_spec(
        &scenario,
        &controller_spec(ControllerKind::Milp, &MilpSettings::default())?,
    );
    let big = largest_problem();
    crate::console::say(&format!(
        "{good_fleets} well-behaved milp fleets of 5 robots at 30 Hz for {duration_s} s beside {abusers} clients looping on the largest accepted problem ({} KB) and {abusers} holding {LORIS_PER_THREAD} slow-loris and {IDLE_PER_THREAD} idle connections each; smpc serve with its defaults on {url}\n",
        big.to_string().len() / 1024
    ))?;
    let stop = AtomicBool::new(false);
    let (answers, opened) = ([AtomicU64::new(0), AtomicU64::new(0)], AtomicU64::new(0));
    let mut peak_rss = 0.0f64;
    let good: Result<FleetStats> = std::thread::scope(|s| {
        for _ in 0..abusers {
            s.spawn(|| hammer(&url, None, &big, &stop, &answers));
            s.spawn(|| hold(&addr, &stop, &opened));
        }
        let fleets: Vec<_> = (0..good_fleets)
            .map(|_| s.spawn(|| drive(&url, &scenario, &spec, duration_s)))
            .collect();
        while fleets.iter().any(|f| !f.is_finished()) {
            peak_rss = peak_rss.max(server.memory_mb("VmRSS:"));
            std::thread::sleep(Duration::from_millis(100));
        }
        stop.store(true, Ordering::Relaxed);
        joined(fleets)
    });
    let all = good?;
    let ms = |q: f64| {
        percentile(
            &all.round_trip_s.iter().map(|x| x * 1e3).collect::<Vec<_>>(),
            q,
        )
    };
    let sent = all.round_trip_s.len() as u64 + all.refused + all.server_errors;
    crate::console::say("| well-behaved steps | answered | refused (4xx/503) | 5xx | deadline missed | round trip p50 ms | p99 ms | abuser solves answered | abuser connections opened | server peak RSS MB |\n|---|---|---|---|---|---|---|---|---|---|")?;
    crate::console::say(&format!(
        "| {sent} | {} | {} ({:.2} %) | {} | {} | {:.3} | {:.3} | {} | {} | {:.0} |",
        all.round_trip_s.len(),
        all.refused,
        100.0 * all.refused as f64 / sent.max(1) as f64,
        all.server_errors,
        all.deadline_missed,
        ms(50.0),
        ms(99.0),
        answers
            .iter()
            .map(|a| a.load(Ordering::Relaxed))
            .sum::<u64>(),
        opened.load(Ordering::Relaxed),
        peak_rss.max(server.memory_mb("VmHWM:")),
    ))?;
    let before = server.memory_mb("VmRSS:");
    let t0 = Instant::now();
    let (h50, h99) = churn(&url, 20_000)?;
    crate::console::say(&format!(
        "\nAfter 20 000 session creations (each deleted; {:.1} s): GET /healthz p50 {h50:.3} ms, p99 {h99:.3} ms; server RSS {before:.0} MB before, {:.0} MB after, peak {:.0} MB",
        t0.elapsed().as_secs_f64(),
        server.memory_mb("VmRSS:"),
        server.memory_mb("VmHWM:"),
    ))?;
    let count = 2_000;
    let (alive, after) = big_sessions(&server, count)?;
    crate::console::say(&format!(
        "{count} sessions with a {}-point path each: server RSS {alive:.0} MB with all alive, {after:.0} MB {RELEASE_WAIT_S} s after they were deleted",
        smpc_api::types::MAX_PATH_POINTS
    ))?;
    Ok(())
}
