//! Service metrics in the Prometheus text format: requests by route and code, a latency
//! histogram per route, solve statuses, missed deadlines, live sessions.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Mutex;

/// Upper bounds of the latency buckets (s).
pub const LATENCY_BUCKETS_S: [f64; 12] = [
    0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.033, 0.05, 0.1, 0.25, 0.5, 1.0,
];

#[derive(Debug, Default, Clone)]
struct Histogram {
    counts: [u64; LATENCY_BUCKETS_S.len()],
    count: u64,
    sum_s: f64,
}

#[derive(Debug, Default)]
struct Inner {
    requests: BTreeMap<(String, u16), u64>,
    latency: BTreeMap<String, Histogram>,
    statuses: BTreeMap<String, u64>,
    deadline_missed: u64,
    busy_steps: u64,
    connections_refused: u64,
}

/// The registry.
#[derive(Debug, Default)]
pub struct ServiceMetrics {
    inner: Mutex<Inner>,
}

impl ServiceMetrics {
    /// Records one request.
    pub fn request(&self, route: &str, code: u16, latency_s: f64) {
        if let Ok(mut m) = self.inner.lock() {
            *m.requests.entry((route.to_string(), code)).or_insert(0) += 1;
            let h = m.latency.entry(route.to_string()).or_default();
            for (k, b) in LATENCY_BUCKETS_S.iter().enumerate() {
                if latency_s <= *b {
                    h.counts[k] += 1;
                }
            }
            h.count += 1;
            h.sum_s += latency_s;
        }
    }

    /// Records how a solve ended.
    pub fn solve(&self, status: &str, deadline_missed: bool) {
        if let Ok(mut m) = self.inner.lock() {
            *m.statuses.entry(status.to_string()).or_insert(0) += 1;
            if deadline_missed {
                m.deadline_missed += 1;
            }
        }
    }

    /// Records a step answered all-stop because its fleet's previous step was still solving.
    pub fn busy(&self) {
        if let Ok(mut m) = self.inner.lock() {
            m.busy_steps += 1;
        }
    }

    /// Records a connection closed on arrival: the connection limit was reached.
    pub fn connection_refused(&self) {
        if let Ok(mut m) = self.inner.lock() {
            m.connections_refused += 1;
        }
    }

    /// The text exposition.
    pub fn render(&self, live_sessions: usize) -> String {
        let mut s = String::new();
        let Ok(m) = self.inner.lock() else {
            return s;
        };
        let _ = writeln!(
            s,
            "# HELP smpc_http_requests_total HTTP requests by route and status code."
        );
        let _ = writeln!(s, "# TYPE smpc_http_requests_total counter");
        for ((route, code), n) in &m.requests {
            let _ = writeln!(
                s,
                "smpc_http_requests_total{{route=\"{route}\",code=\"{code}\"}} {n}"
            );
        }
        let _ = writeln!(
            s,
            "# HELP smpc_http_request_duration_seconds Request latency."
        );
        let _ = writeln!(s, "# TYPE smpc_http_request_duration_seconds histogram");
        for (route, h) in &m.latency {
            for (k, b) in LATENCY_BUCKETS_S.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "smpc_http_request_duration_seconds_bucket{{route=\"{route}\",le=\"{b}\"}} {}",
                    h.counts[k]
                );
            }
            let _ = writeln!(
                s,
                "smpc_http_request_duration_seconds_bucket{{route=\"{route}\",le=\"+Inf\"}} {}",
                h.count
            );
            let _ = writeln!(
                s,
                "smpc_http_request_duration_seconds_sum{{route=\"{route}\"}} {}",
                h.sum_s
            );
            let _ = writeln!(
                s,
                "smpc_http_request_duration_seconds_count{{route=\"{route}\"}} {}",
                h.count
            );
        }
        let _ = writeln!(
            s,
            "# HELP smpc_solves_total Controller calls by how they ended."
        );
        let _ = writeln!(s, "# TYPE smpc_solves_total counter");
        for (status, n) in &m.statuses {
            let _ = writeln!(s, "smpc_solves_total{{status=\"{status}\"}} {n}");
        }
        let _ = writeln!(
            s,
            "# HELP smpc_deadline_missed_total Solves that ran past the request deadline."
        );
        let _ = writeln!(s, "# TYPE smpc_deadline_missed_total counter");
        let _ = writeln!(s, "smpc_deadline_missed_total {}", m.deadline_missed);
        let _ = writeln!(
            s,
            "# HELP smpc_busy_steps_total Steps answered stop because the fleet's previous step was still solving."
        );
        let _ = writeln!(s, "# TYPE smpc_busy_steps_total counter");
        let _ = writeln!(s, "smpc_busy_steps_total {}", m.busy_steps);
        let _ = writeln!(
            s,
            "# HELP smpc_connections_refused_total Connections closed on arrival at the connection limit."
        );
        let _ = writeln!(s, "# TYPE smpc_connections_refused_total counter");
        let _ = writeln!(
            s,
            "smpc_connections_refused_total {}",
            m.connections_refused
        );
        let _ = writeln!(s, "# HELP smpc_sessions Live fleet sessions.");
        let _ = writeln!(s, "# TYPE smpc_sessions gauge");
        let _ = writeln!(s, "smpc_sessions {live_sessions}");
        s
    }
}
