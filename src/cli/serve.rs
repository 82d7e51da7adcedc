//! `smpc serve`: the HTTP service, its flags and its shutdown.

use crate::console::{say, SolveOnArg};
use crate::error::{Error, Result};
use crate::watchers::DEFAULT_FOXGLOVE_ADDR;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `smpc serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: String,
    /// API keys, one a line: every `/v1` request then needs `Authorization: Bearer KEY`, and
    /// a session answers only to the key that created it.
    #[arg(long)]
    pub api_key_file: Option<PathBuf>,
    /// Allow serving without API keys on an address other than loopback.
    #[arg(long)]
    pub insecure_no_auth: bool,
    /// Also stream every fleet the service steps, of every API key, to the Foxglove app on
    /// this address (alone: 127.0.0.1:8765), a topic prefix per fleet (`/fleets/<id>`).
    /// Foxglove's protocol has no keys: whoever reaches it sees every tenant's fleets.
    #[arg(long, num_args = 0..=1, default_missing_value = DEFAULT_FOXGLOVE_ADDR, value_name = "ADDR")]
    pub foxglove: Option<String>,
    /// Allow `--foxglove` on an address other than loopback.
    #[arg(long, requires = "foxglove")]
    pub foxglove_public: bool,
    /// The service's settings; each one not given keeps its default.
    #[command(flatten)]
    pub service: ServiceFlags,
}

/// The flags of `smpc serve` that set the service's settings, one a field of
/// `smpc_api::ServiceSettings` by the same name (a test holds the two to the same fields).
#[derive(Debug, Default, Args, Serialize)]
pub struct ServiceFlags {
    /// Solves at once (default: one per core).
    #[arg(long)]
    pub max_concurrent_solves: Option<usize>,
    /// Per-request deadline (s).
    #[arg(long)]
    pub request_deadline_s: Option<f64>,
    /// How long a request may wait for a free solver slot before a 503 (s).
    #[arg(long)]
    pub queue_wait_s: Option<f64>,
    /// Idle time after which a session is dropped (s).
    #[arg(long)]
    pub session_idle_s: Option<f64>,
    /// Which thread runs a solve: the one that read the request (lower latency; the reply
    /// waits for the solve) or tokio's blocking pool (the reply leaves at the deadline).
    #[arg(long, value_enum)]
    pub solve_on: Option<SolveOnArg>,
    /// Live sessions in all (429 beyond).
    #[arg(long)]
    pub max_sessions: Option<usize>,
    /// Live sessions per API key (429 beyond).
    #[arg(long)]
    pub max_sessions_per_key: Option<usize>,
    /// Open connections at once; more are closed on arrival.
    #[arg(long)]
    pub max_connections: Option<usize>,
    /// Open connections from one client address at most (default 64).
    #[arg(long)]
    pub max_connections_per_client: Option<usize>,
    /// A connection must send a whole request head within this long of opening or of its
    /// previous reply (s): slow headers and idle keep-alive connections are closed.
    #[arg(long)]
    pub header_read_timeout_s: Option<f64>,
    /// A request body must arrive within this long of its head (s), else 408.
    #[arg(long)]
    pub body_read_timeout_s: Option<f64>,
    /// Largest request body (bytes).
    #[arg(long)]
    pub body_limit_bytes: Option<usize>,
    /// Longest robot id (characters).
    #[arg(long)]
    pub max_id_chars: Option<usize>,
    /// Longest mode name (characters).
    #[arg(long)]
    pub max_mode_name_chars: Option<usize>,
    /// Solver slots, of those beyond the first, that only light steps may take.
    #[arg(long)]
    pub reserved_light_solves: Option<usize>,
    /// A step is light when robots x horizon x (obstacles + robots) is at most this.
    #[arg(long)]
    pub light_work_max: Option<usize>,
    /// Live-view streams (`GET /v1/live`) open at once in all (default 16; 0: none).
    #[arg(long)]
    pub max_live_streams: Option<usize>,
    /// Live-view streams one API key may hold open (default 2).
    #[arg(long)]
    pub max_live_streams_per_key: Option<usize>,
    /// A live-view stream ends after this long (s; default 600); the page connects again.
    #[arg(long)]
    pub live_stream_max_s: Option<f64>,
    /// This replica's name, put before every session id (`r1-f...`) so that a load
    /// balancer can route a fleet to the replica that holds it (`deploy/haproxy.cfg`).
    #[arg(long)]
    pub replica_tag: Option<String>,
}

impl ServeArgs {
    /// The service settings these flags ask for, defaults elsewhere.
    fn settings(&self) -> Result<smpc_api::ServiceSettings> {
        let internal = |e: serde_json::Error| Error::invalid("serve", e.to_string());
        let mut settings =
            serde_json::to_value(smpc_api::ServiceSettings::default()).map_err(internal)?;
        if let (Some(all), serde_json::Value::Object(given)) = (
            settings.as_object_mut(),
            serde_json::to_value(&self.service).map_err(internal)?,
        ) {
            all.extend(given.into_iter().filter(|(_, v)| !v.is_null()));
        }
        serde_json::from_value(settings).map_err(internal)
    }

    /// The API keys of `--api-key-file`, or none.
    fn keys(&self) -> Result<smpc_api::auth::ApiKeys> {
        let Some(path) = &self.api_key_file else {
            return Ok(smpc_api::auth::ApiKeys::none());
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
        smpc_api::auth::ApiKeys::parse(&text)
            .map_err(|e| Error::invalid("api_key_file", e.to_string()))
    }
}

/// Refuses `addr` (the flag `field`) unless it is loopback: without keys anyone who reaches
/// the port could see every fleet. `remedy` says how to serve it anyway.
fn require_loopback(field: &str, addr: &str, remedy: &str) -> Result<()> {
    use std::net::ToSocketAddrs;
    let resolved: Vec<std::net::SocketAddr> = addr
        .to_socket_addrs()
        .map_err(|e| Error::invalid(field, format!("`{addr}`: {e}")))?
        .collect();
    if resolved.is_empty() || resolved.iter().any(|s| !s.ip().is_loopback()) {
        return Err(Error::invalid(
            field,
            format!("`{addr}` is not a loopback address: {remedy}"),
        ));
    }
    Ok(())
}

/// `--foxglove`: the bridge of every fleet to Foxglove, started on `state`.
fn start_foxglove(a: &ServeArgs, state: &smpc_api::AppState) -> Result<()> {
    let Some(addr) = &a.foxglove else {
        return Ok(());
    };
    if !a.foxglove_public {
        require_loopback(
            "foxglove",
            addr,
            "give --foxglove-public to serve every tenant's fleets there",
        )?;
    }
    start_bridge(state, addr)
}

#[cfg(feature = "live")]
fn start_bridge(state: &smpc_api::AppState, addr: &str) -> Result<()> {
    let port = crate::live::bridge::start(state, addr)?;
    let url = crate::live::ws_url(addr, port);
    say(&format!("Foxglove: every fleet of every key on {url}"))
}

#[cfg(not(feature = "live"))]
fn start_bridge(_: &smpc_api::AppState, _: &str) -> Result<()> {
    Err(crate::watchers::no_live_view("foxglove"))
}

/// Runs the HTTP service until SIGINT or SIGTERM; then in-flight requests get the request
/// deadline and a little more, and the process ends.
pub fn serve(a: &ServeArgs) -> Result<()> {
    let keys = a.keys()?;
    let open = !keys.required();
    let state = smpc_api::AppState::with_keys(a.settings()?, keys)
        .map_err(|e| Error::invalid("serve", e.to_string()))?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| Error::io("starting the runtime", e))?;
    if open && !a.insecure_no_auth {
        require_loopback(
            "addr",
            &a.addr,
            "give --api-key-file, or --insecure-no-auth to serve without keys",
        )?;
    }
    start_foxglove(a, &state)?;
    let out = rt.block_on(async {
        let listener = tokio::net::TcpListener::bind(&a.addr)
            .await
            .map_err(|e| Error::io(format!("binding {}", a.addr), e))?;
        let local = listener
            .local_addr()
            .map_err(|e| Error::io("reading the address", e))?;
        say(&format!("smpc serving on http://{local}"))?;
        smpc_api::serve(listener, state)
            .await
            .map_err(|e| Error::io("serving", e))
    });
    // a solve still running on the blocking pool is not waited for past this
    rt.shutdown_timeout(std::time::Duration::from_millis(200));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_service_setting_has_its_flag() {
        let keys = |v: serde_json::Value| -> Vec<String> {
            let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
            k.sort();
            k
        };
        let flags = keys(serde_json::to_value(ServiceFlags::default()).expect("flags"));
        let settings =
            keys(serde_json::to_value(smpc_api::ServiceSettings::default()).expect("settings"));
        assert_eq!(flags, settings);
    }

    #[test]
    fn foxglove_beyond_loopback_is_refused_unless_asked_for() {
        let state = smpc_api::AppState::new(smpc_api::ServiceSettings::default()).expect("state");
        let args = ServeArgs {
            addr: "127.0.0.1:0".into(),
            api_key_file: None,
            insecure_no_auth: false,
            foxglove: Some("192.0.2.1:8765".into()),
            foxglove_public: false,
            service: ServiceFlags::default(),
        };
        let e = start_foxglove(&args, &state).expect_err("not loopback");
        assert!(e.to_string().contains("`foxglove`"), "{e}");
        assert!(e.to_string().contains("--foxglove-public"), "{e}");
    }

    #[test]
    fn a_flag_given_sets_its_setting_and_the_rest_keep_their_defaults() {
        let args = ServeArgs {
            addr: "127.0.0.1:0".into(),
            api_key_file: None,
            insecure_no_auth: false,
            foxglove: None,
            foxglove_public: false,
            service: ServiceFlags {
                max_sessions: Some(7),
                solve_on: Some(SolveOnArg::BlockingPool),
                ..Default::default()
            },
        };
        let s = args.settings().expect("settings");
        let d = smpc_api::ServiceSettings::default();
        assert_eq!(s.max_sessions, 7);
        assert_eq!(s.solve_on, smpc_api::SolveOn::BlockingPool);
        assert_eq!(s.request_deadline_s, d.request_deadline_s);
        assert_eq!(s.replica_tag, d.replica_tag);
    }
}
