//! `smpc bench-replicas`: R replicas of `smpc serve` behind HAProxy on loopback, each pinned to
//! a core of its own, with growing numbers of fleets of 5 robots at 30 Hz: how many fleets
//! each R serves with the round trip's p99 at most one sample (33 ms) and at most 1 % of the
//! steps refused, and that per core. A command that prints figures, not a test.

use crate::bench::http::{drive_fleets, FleetStats};
use crate::controllers::{controller_spec, ControllerKind};
use crate::error::{Error, Result};
use crate::scenario::paths::PathKind;
use crate::scenario::{GeneratorSettings, Scenario};
use crate::service::client::fleet_spec;
use crate::service::replicas::Cluster;
use crate::sim::metrics::percentile;
use clap::Args;
use smpc_formulations::MilpSettings;

/// `smpc bench-replicas` options.
#[derive(Debug, Args)]
pub struct BenchReplicasArgs {
    /// Numbers of replicas to try.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub replicas: Vec<usize>,
    /// Numbers of concurrent fleets to try with each (5 robots each, at 30 Hz).
    #[arg(long, value_delimiter = ',', default_value = "10,20,30,40,50")]
    pub fleets: Vec<usize>,
    /// Seconds each load lasts.
    #[arg(long, default_value_t = 10.0)]
    pub duration_s: f64,
}

/// The figures of one load: `fleets` milp fleets of `scenario` for `duration_s`.
fn load(url: &str, scenario: &Scenario, fleets: usize, duration_s: f64) -> Result<FleetStats> {
    let spec = fleet_spec(
        scenario,
        &controller_spec(ControllerKind::Milp, &MilpSettings::default())?,
    );
    drive_fleets(url, scenario, &spec, fleets, duration_s)
}

/// Runs the benchmark and prints its table.
pub fn run(args: &BenchReplicasArgs) -> Result<()> {
    crate::console::check_duration(args.duration_s)?;
    let smpc = std::env::current_exe().map_err(|e| Error::io("finding the smpc binary", e))?;
    let scenario = Scenario::generate(PathKind::Ellipse, 1, &GeneratorSettings::default())?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    crate::console::say(&format!(
        "milp fleets of 5 robots at 30 Hz through HAProxy, {} s each; replica k pinned to core k with one solver slot; the load generator and HAProxy share the machine's {cores} cores with them\n\n| replicas | fleets | steps answered | refused | round trip p50 ms | p99 ms | served (p99 <= 33 ms, refused <= 1 %) |\n|---|---|---|---|---|---|---|",
        args.duration_s
    ))?;
    let mut summary = Vec::new();
    for &r in &args.replicas {
        let dir = std::env::temp_dir().join(format!("smpc-replicas-{}-{r}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io("a temporary folder", e))?;
        let cluster = Cluster::start_pinned(&smpc, r, &dir, true)?;
        let mut served = 0;
        for &f in &args.fleets {
            let all = load(&cluster.url, &scenario, f, args.duration_s)?;
            let steps = all.round_trip_s.len() as u64 + all.refused + all.server_errors;
            let refused = (all.refused + all.server_errors) as f64 / steps.max(1) as f64;
            let ms: Vec<f64> = all.round_trip_s.iter().map(|x| x * 1e3).collect();
            let (p50, p99) = (percentile(&ms, 50.0), percentile(&ms, 99.0));
            let ok = p99 <= 33.0 && refused <= 0.01;
            if ok {
                served = served.max(f);
            }
            crate::console::say(&format!(
                "| {r} | {f} | {} | {:.2} % | {p50:.2} | {p99:.2} | {} |",
                all.round_trip_s.len(),
                100.0 * refused,
                if ok { "yes" } else { "no" }
            ))?;
        }
        drop(cluster);
        let _ = std::fs::remove_dir_all(&dir);
        summary.push((r, served));
    }
    crate::console::say("\n| replicas | fleets served | per replica core |\n|---|---|---|")?;
    for (r, served) in summary {
        crate::console::say(&format!(
            "| {r} | {served} | {:.1} |",
            served as f64 / r as f64
        ))?;
    }
    Ok(())
}
