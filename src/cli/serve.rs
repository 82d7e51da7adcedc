//! `smpc serve`: the HTTP service, its flags and its shutdown.

use crate::console::{say, SolveOnArg};
use crate::error::{Error, Result};
use clap::Args;
use std::path::PathBuf;

/// `smpc serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: String,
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
    #[arg(long, value_enum, default_value = "request-thread")]
    pub solve_on: SolveOnArg,
    /// API keys, one a line: every `/v1` request then needs `Authorization: Bearer KEY`, and
    /// a session answers only to the key that created it.
    #[arg(long)]
    pub api_key_file: Option<PathBuf>,
    /// Allow serving without API keys on an address other than loopback.
    #[arg(long)]
    pub insecure_no_auth: bool,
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
    /// This replica's name, put before every session id (`r1-f...`) so that a load
    /// balancer can route a fleet to the replica that holds it (`deploy/haproxy.cfg`).
    #[arg(long)]
    pub replica_tag: Option<String>,
}

impl ServeArgs {
    /// The service settings these flags ask for, defaults elsewhere.
    fn settings(&self) -> smpc_api::ServiceSettings {
        let d = smpc_api::ServiceSettings::default();
        smpc_api::ServiceSettings {
            max_concurrent_solves: self
                .max_concurrent_solves
                .unwrap_or(d.max_concurrent_solves),
            request_deadline_s: self.request_deadline_s.unwrap_or(d.request_deadline_s),
            queue_wait_s: self.queue_wait_s.unwrap_or(d.queue_wait_s),
            session_idle_s: self.session_idle_s.unwrap_or(d.session_idle_s),
            solve_on: self.solve_on.into(),
            max_sessions: self.max_sessions.unwrap_or(d.max_sessions),
            max_sessions_per_key: self.max_sessions_per_key.unwrap_or(d.max_sessions_per_key),
            max_connections: self.max_connections.unwrap_or(d.max_connections),
            max_connections_per_client: self
                .max_connections_per_client
                .unwrap_or(d.max_connections_per_client),
            header_read_timeout_s: self
                .header_read_timeout_s
                .unwrap_or(d.header_read_timeout_s),
            body_read_timeout_s: self.body_read_timeout_s.unwrap_or(d.body_read_timeout_s),
            body_limit_bytes: self.body_limit_bytes.unwrap_or(d.body_limit_bytes),
            max_id_chars: self.max_id_chars.unwrap_or(d.max_id_chars),
            max_mode_name_chars: self.max_mode_name_chars.unwrap_or(d.max_mode_name_chars),
            reserved_light_solves: self
                .reserved_light_solves
                .unwrap_or(d.reserved_light_solves),
            light_work_max: self.light_work_max.unwrap_or(d.light_work_max),
            replica_tag: self.replica_tag.clone().unwrap_or(d.replica_tag),
        }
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

/// Refuses an address that is not loopback: without API keys anyone who reaches the port
/// could read and steer every fleet.
fn require_loopback(addr: &str) -> Result<()> {
    use std::net::ToSocketAddrs;
    let resolved: Vec<std::net::SocketAddr> = addr
        .to_socket_addrs()
        .map_err(|e| Error::invalid("addr", format!("`{addr}`: {e}")))?
        .collect();
    if resolved.is_empty() || resolved.iter().any(|s| !s.ip().is_loopback()) {
        return Err(Error::invalid(
            "addr",
            format!("`{addr}` is not a loopback address: give --api-key-file, or --insecure-no-auth to serve without keys"),
        ));
    }
    Ok(())
}

/// Runs the HTTP service until SIGINT or SIGTERM; then in-flight requests get the request
/// deadline and a little more, and the process ends.
pub fn serve(a: &ServeArgs) -> Result<()> {
    let keys = a.keys()?;
    let open = !keys.required();
    let state = smpc_api::AppState::with_keys(a.settings(), keys)
        .map_err(|e| Error::invalid("serve", e.to_string()))?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| Error::io("starting the runtime", e))?;
    if open && !a.insecure_no_auth {
        require_loopback(&a.addr)?;
    }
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
