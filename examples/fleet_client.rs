//! A fleet client of `smpc serve`: creates a session for a built-in scenario, then at every
//! sample POSTs its plant's poses, applies the reply and steps the plant, with live progress;
//! at the end prints the same metrics as `smpc simulate` and the HTTP round trip beside the
//! server's own solve time.
//!
//! ```sh
//! cargo run --release -- serve --addr 127.0.0.1:8080 &
//! cargo run --release --example fleet_client -- --server http://127.0.0.1:8080 --path star --duration-s 30
//! cargo run --release --example fleet_client -- --walkers 5 --walker-kind cv
//! ```
//! Without `--server` it starts a server in process on a free loopback port. With
//! `--walkers N` seeded walkers cross the arena and every step sends them as `agents`.

use clap::ValueEnum;
use smpc::controllers::{controller_spec, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::service::client::spawn_local_server;
use smpc::service::remote::RemoteController;
use smpc::sim::plant::Profile;
use smpc::sim::walkers::{WalkerKind, WalkerSettings};
use smpc::sim::{simulate, SimOptions};
use smpc_formulations::MilpSettings;

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|k| args.get(k + 1).cloned())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = <PathKind as ValueEnum>::from_str(
        &arg(&args, "--path").unwrap_or_else(|| "ellipse".into()),
        true,
    )?;
    let seed: u64 = arg(&args, "--seed")
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(1);
    let duration_s: f64 = arg(&args, "--duration-s")
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(30.0);
    let kind = <ControllerKind as std::str::FromStr>::from_str(
        &arg(&args, "--controller").unwrap_or_else(|| "milp".into()),
    )?;
    let url = match arg(&args, "--server") {
        Some(u) => u,
        None => spawn_local_server()?,
    };
    let scenario = Scenario::generate(path, seed, &GeneratorSettings::default())?;
    let spec = controller_spec(kind, &MilpSettings::default())?;
    let mut remote = RemoteController::new(&url, &scenario, &spec)?;
    let mut options = SimOptions::new(Profile::Simulation, duration_s);
    if let Some(count) = arg(&args, "--walkers").map(|s| s.parse()).transpose()? {
        let kind = <WalkerKind as ValueEnum>::from_str(
            &arg(&args, "--walker-kind").unwrap_or_else(|| "cv".into()),
            true,
        )?;
        options.walkers = Some(WalkerSettings::new(kind, count, seed));
    }
    let pb = smpc::console::progress_bar(&format!("{path} via {url}"));
    let run = simulate(&scenario, &mut remote, &options, Some(&pb))?;
    pb.finish_and_clear();
    remote.close()?;
    let m = &run.metrics;
    println!("{}", serde_json::to_string_pretty(m)?);
    let server_ms = m.mean_build_ms + m.mean_lp_solve_ms;
    println!(
        "HTTP round trip: p50 {:.3} ms, p99 {:.3} ms, mean {:.3} ms; server-side build + solve mean {:.3} ms; HTTP adds {:.3} ms on average",
        m.p50_solve_ms,
        m.p99_solve_ms,
        m.mean_solve_ms,
        server_ms,
        m.mean_solve_ms - server_ms
    );
    Ok(())
}
