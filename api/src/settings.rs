//! The service's settings: solver slots, deadlines, and the limits that keep one client from
//! starving the others (README "Security model").

use crate::error::{ApiError, Result};
use serde::{Deserialize, Serialize};

/// Service settings, validated once by [`crate::AppState::new`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServiceSettings {
    /// Solves allowed at once; a request that finds no free slot within `queue_wait_s`
    /// answers `503`.
    pub max_concurrent_solves: usize,
    /// How long a request may wait for a solver slot (s); at most the deadline.
    pub queue_wait_s: f64,
    /// A request not answered this long after it arrived answers all-stop (s); below the
    /// 0.033 s sample. A controller's `time_limit_s` may not exceed it.
    pub request_deadline_s: f64,
    /// Sessions idle for longer are dropped (s).
    pub session_idle_s: f64,
    /// Largest request body (bytes).
    pub body_limit_bytes: usize,
    /// Which thread runs a solve.
    pub solve_on: SolveOn,
    /// Live sessions in all (`429` beyond).
    pub max_sessions: usize,
    /// Live sessions one API key may hold (`429` beyond); with no keys, the same as
    /// `max_sessions`.
    pub max_sessions_per_key: usize,
    /// Open connections at once; a connection beyond is closed as soon as it is accepted.
    pub max_connections: usize,
    /// Open connections at once from one client address (IP); a connection beyond is
    /// closed as soon as it is accepted, so that one client cannot hold every connection
    /// (both limits hold: `max_connections` below this is the one that binds).
    pub max_connections_per_client: usize,
    /// A connection must deliver a whole request head within this long of opening or of its
    /// previous reply, else it is closed (s): bounds slow headers and idle keep-alive alike.
    pub header_read_timeout_s: f64,
    /// A request body must arrive within this long of its head (s), else `408`.
    pub body_read_timeout_s: f64,
    /// Longest robot id (characters).
    pub max_id_chars: usize,
    /// Longest mode name (characters); with the robot and horizon limits it bounds a reply.
    pub max_mode_name_chars: usize,
    /// Of the solver slots beyond the first, how many only light steps may take: heavy
    /// requests cannot hold every slot (with one slot in all, none is reserved).
    pub reserved_light_solves: usize,
    /// A step is light when robots x horizon x (obstacles + robots) is at most this.
    pub light_work_max: usize,
    /// Live-view streams (`GET /v1/live`) open at once in all (`429` beyond).
    pub max_live_streams: usize,
    /// Live-view streams one API key may hold open (`429` beyond).
    pub max_live_streams_per_key: usize,
    /// A live-view stream ends after this long (s); the page then connects again.
    pub live_stream_max_s: f64,
    /// This replica's name, put before every session id it makes (`r1-f...`), so that a
    /// load balancer can send a fleet's requests to the replica that holds it; empty for a
    /// single server. At most 16 lower-case letters and digits.
    pub replica_tag: String,
}

/// Which thread runs a solve. Either way the async runtime keeps serving other requests
/// while a solve runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveOn {
    /// The thread that read the request, after handing its runtime worker to a spare thread
    /// (`tokio::task::block_in_place`): no thread wake-up on the way in or out
    /// (`docs/decisions.md`). The reply
    /// waits for the solve (its `time_limit_s`, capped by the deadline, bounds it), and one
    /// that ends after the deadline answers all-stop with `deadline_missed`. A request that
    /// had to wait for its solver slot goes to the blocking pool instead. Needs a
    /// multi-thread runtime; on a current-thread runtime solves go to the blocking pool.
    #[default]
    RequestThread,
    /// tokio's blocking pool: the reply leaves at the deadline even when the solve is still
    /// running (the fleet's next step answers all-stop with `busy` until it has ended).
    BlockingPool,
}

impl Default for ServiceSettings {
    fn default() -> Self {
        Self {
            max_concurrent_solves: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(2),
            queue_wait_s: 0.02,
            request_deadline_s: 0.03,
            session_idle_s: 300.0,
            body_limit_bytes: 1 << 20,
            solve_on: SolveOn::default(),
            max_sessions: 2_000,
            max_sessions_per_key: 200,
            max_connections: 512,
            max_connections_per_client: 64,
            header_read_timeout_s: 10.0,
            body_read_timeout_s: 5.0,
            max_id_chars: 64,
            max_mode_name_chars: 32,
            reserved_light_solves: 1,
            light_work_max: 3_000,
            max_live_streams: 16,
            max_live_streams_per_key: 2,
            live_stream_max_s: 600.0,
            replica_tag: String::new(),
        }
    }
}

fn bad(field: &str, problem: &str) -> ApiError {
    ApiError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

fn check_count(field: &str, value: usize, lo: usize, hi: usize) -> Result<()> {
    if value < lo || value > hi {
        return Err(bad(field, &format!("must be in {lo}..={hi}, got {value}")));
    }
    Ok(())
}

fn check_seconds(field: &str, value: f64, allow_zero: bool) -> Result<()> {
    let ok = value.is_finite() && (value > 0.0 || (allow_zero && value == 0.0)) && value <= 3600.0;
    if !ok {
        let lower = if allow_zero { ">= 0" } else { "> 0" };
        return Err(bad(field, &format!("must be {lower} and at most 3600 s")));
    }
    Ok(())
}

impl ServiceSettings {
    /// The slots only light steps may take: `reserved_light_solves`, of those beyond the
    /// first.
    pub fn light_only_solves(&self) -> usize {
        self.reserved_light_solves
            .min(self.max_concurrent_solves.saturating_sub(1))
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check_count("max_concurrent_solves", self.max_concurrent_solves, 1, 1024)?;
        check_seconds("queue_wait_s", self.queue_wait_s, true)?;
        check_seconds("request_deadline_s", self.request_deadline_s, false)?;
        check_seconds("session_idle_s", self.session_idle_s, false)?;
        check_count("body_limit_bytes", self.body_limit_bytes, 1024, 64 << 20)?;
        check_count("max_sessions", self.max_sessions, 1, 1_000_000)?;
        check_count(
            "max_sessions_per_key",
            self.max_sessions_per_key,
            1,
            1_000_000,
        )?;
        check_count("max_connections", self.max_connections, 1, 1_000_000)?;
        check_count(
            "max_connections_per_client",
            self.max_connections_per_client,
            1,
            1_000_000,
        )?;
        check_seconds("header_read_timeout_s", self.header_read_timeout_s, false)?;
        check_seconds("body_read_timeout_s", self.body_read_timeout_s, false)?;
        check_count("max_id_chars", self.max_id_chars, 1, 4096)?;
        check_count("max_mode_name_chars", self.max_mode_name_chars, 1, 4096)?;
        check_count("reserved_light_solves", self.reserved_light_solves, 0, 1024)?;
        check_count("light_work_max", self.light_work_max, 1, usize::MAX)?;
        check_count("max_live_streams", self.max_live_streams, 0, 100_000)?;
        check_count(
            "max_live_streams_per_key",
            self.max_live_streams_per_key,
            0,
            100_000,
        )?;
        check_seconds("live_stream_max_s", self.live_stream_max_s, false)?;
        let tag_ok = self.replica_tag.len() <= 16
            && self
                .replica_tag
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit());
        if !tag_ok {
            return Err(bad(
                "replica_tag",
                "at most 16 lower-case letters and digits",
            ));
        }
        Ok(())
    }
}
