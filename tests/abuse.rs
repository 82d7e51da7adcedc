//! The service under abuse: a real `smpc serve` on a loopback port, driven over TCP by
//! clients that ask for too much, guess, hold connections, or go away. Every loop here is
//! bounded in count and time, and every server is stopped by its own pid.

use serde_json::{json, Value};
use smpc::controllers::{controller_spec, ControllerKind};
use smpc::scenario::paths::PathKind;
use smpc::scenario::{GeneratorSettings, Scenario};
use smpc::service::client::{fleet_spec, robot_poses, Http};
use smpc_formulations::MilpSettings;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A `smpc serve` child process on a free loopback port.
struct Server {
    child: Child,
    url: String,
    addr: String,
}

impl Server {
    fn start(extra: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_smpc"))
            .args(["serve", "--addr", "127.0.0.1:0"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn smpc serve");
        let stdout = child.stdout.take().expect("stdout");
        let mut line = String::new();
        BufReader::new(stdout).read_line(&mut line).expect("banner");
        let url = line
            .trim()
            .strip_prefix("smpc serving on ")
            .unwrap_or_else(|| panic!("unexpected banner {line:?}"))
            .to_string();
        let addr = url.trim_start_matches("http://").to_string();
        Server { child, url, addr }
    }

    /// A client that waits for replies as long as a loaded machine may need: these tests
    /// judge the server's answers, not the fleet client's 250 ms deadline.
    fn http(&self) -> Http {
        Http::connect(&self.url)
            .and_then(|h| h.with_read_timeout(Duration::from_secs(10)))
            .expect("connect")
    }

    fn signal(&self, name: &str) {
        let ok = Command::new("kill")
            .args([&format!("-{name}"), &self.child.id().to_string()])
            .status()
            .expect("kill")
            .success();
        assert!(ok, "kill -{name}");
    }

    /// Waits at most `limit` for the process to end; true when it did.
    fn exited_within(&mut self, limit: Duration) -> bool {
        let t0 = Instant::now();
        while t0.elapsed() < limit {
            if self.child.try_wait().expect("wait").is_some() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn scenario() -> Scenario {
    Scenario::generate(PathKind::Star, 1, &GeneratorSettings::default()).expect("scenario")
}

fn spec_with(controller: Value) -> Value {
    // an abuser's controller need not parse as ours: the spec is raw JSON here
    let mut spec = serde_json::to_value(fleet_spec(
        &scenario(),
        &controller_spec(ControllerKind::Milp, &MilpSettings::default()).expect("spec"),
    ))
    .expect("a spec is JSON");
    spec["controller"] = controller;
    spec
}

fn default_spec() -> Value {
    spec_with(json!({"kind": "milp"}))
}

fn create(http: &mut Http, spec: &Value) -> (u16, Value) {
    http.request("POST", "/v1/fleets", Some(spec))
        .expect("create")
}

fn step_body(sample: u64) -> Value {
    json!({"sample": sample, "robots": robot_poses(&scenario().starts)})
}

/// Sends raw bytes on a fresh connection and returns the reply's status line and body.
fn raw(addr: &str, request: &str) -> (String, String) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    s.write_all(request.as_bytes()).expect("send");
    let mut reply = Vec::new();
    let _ = s.read_to_end(&mut reply);
    let text = String::from_utf8_lossy(&reply).to_string();
    let status = text.lines().next().unwrap_or_default().to_string();
    let body = text
        .split("\r\n\r\n")
        .nth(1)
        .unwrap_or_default()
        .to_string();
    (status, body)
}

fn post(path: &str, content_type: &str, body: &str) -> String {
    format!(
        "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
}

/// True when the peer closed `s` (EOF or reset) within `limit`.
fn closed_within(s: &mut TcpStream, limit: Duration) -> bool {
    s.set_read_timeout(Some(Duration::from_millis(50)))
        .expect("timeout");
    let t0 = Instant::now();
    let mut buf = [0u8; 256];
    while t0.elapsed() < limit {
        match s.read(&mut buf) {
            Ok(0) => return true,
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return true,
        }
    }
    false
}

#[test]
fn no_request_can_ask_for_more_work_than_its_deadline() {
    let server = Server::start(&[]);
    let mut http = server.http();
    let (status, body) = create(
        &mut http,
        &spec_with(json!({"kind": "milp", "time_limit_s": 1e9})),
    );
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["error"]["field"], "controller.time_limit_s");
    let solve = json!({"fleet": spec_with(json!({"kind": "milp", "time_limit_s": 1e9}))});
    let (status, body) = http
        .request("POST", "/v1/solve", Some(&solve))
        .expect("solve");
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["error"]["field"], "fleet.controller.time_limit_s");
    // past the size limits: a 4xx naming the field
    let mut big = default_spec();
    big["controller"] = json!({"kind": "milp", "horizon": 31});
    let (status, body) = create(&mut http, &big);
    assert_eq!(
        (status, body["error"]["field"].clone()),
        (422, json!("controller.horizon"))
    );
}

#[test]
fn an_abandoned_solve_frees_its_slot() {
    let server = Server::start(&["--max-concurrent-solves", "1", "--queue-wait-s", "0"]);
    // a client sends the slowest solve it may ask for and hangs up at once
    let slow = json!({"fleet": spec_with(json!({"kind": "milp", "formulation": {"kind": "linearised", "max_assignments": 0}, "horizon": 20, "proximity_radius_m": 1.0, "time_limit_s": 0.03}))});
    for _ in 0..3 {
        let mut s = TcpStream::connect(&server.addr).expect("connect");
        let _ = s.write_all(post("/v1/solve", "application/json", &slow.to_string()).as_bytes());
        drop(s);
    }
    // a well-behaved fleet gets answers again within a bounded wait
    let mut http = server.http();
    let (status, created) = create(&mut http, &default_spec());
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    let t0 = Instant::now();
    let mut answered = false;
    while t0.elapsed() < Duration::from_secs(5) && !answered {
        let (status, _) = http
            .request(
                "POST",
                &format!("/v1/fleets/{id}/step"),
                Some(&step_body(0)),
            )
            .expect("step");
        answered = status == 200;
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(answered, "the abandoned solves kept the only slot");
}

#[test]
fn sessions_answer_only_to_the_key_that_created_them() {
    let dir = tempfile::tempdir().expect("tmp");
    let keys = dir.path().join("keys");
    std::fs::write(
        &keys,
        "# two operators\nalpha-0123456789abcdef\nbravo-0123456789abcdef\n",
    )
    .expect("keys");
    let server = Server::start(&["--api-key-file", keys.to_str().expect("path")]);
    // no key, a wrong key: 401
    let (status, _) = create(&mut server.http(), &default_spec());
    assert_eq!(status, 401);
    let (status, body) = create(
        &mut server.http().with_api_key("alpha-0123456789abcdeF"),
        &default_spec(),
    );
    assert_eq!(
        (status, body["error"]["code"].clone()),
        (401, json!("unauthorized"))
    );
    // alpha's fleet
    let mut alpha = server.http().with_api_key("alpha-0123456789abcdef");
    let (status, created) = create(&mut alpha, &default_spec());
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    assert_eq!(id.len(), 33, "f and 32 hex digits: {id}");
    assert!(id[1..].bytes().all(|b| b.is_ascii_hexdigit()));
    // bravo can neither read, step nor delete it: it does not exist for bravo
    let mut bravo = server.http().with_api_key("bravo-0123456789abcdef");
    let fleet = format!("/v1/fleets/{id}");
    let (s_get, _) = bravo.call("GET", &fleet).expect("get");
    let (s_step, _) = bravo
        .request("POST", &format!("{fleet}/step"), Some(&step_body(0)))
        .expect("step");
    let (s_del, _) = bravo.call("DELETE", &fleet).expect("delete");
    assert_eq!((s_get, s_step, s_del), (404, 404, 404));
    let (s_unknown, _) = bravo.call("GET", "/v1/fleets/fdeadbeef").expect("get");
    assert_eq!(s_unknown, 404, "another's session and none look the same");
    // alpha still can, whatever the case of the scheme's name (RFC 9110)
    let (status, _) = alpha.call("GET", &fleet).expect("get");
    assert_eq!(status, 200);
    for scheme in ["bearer", "BEARER"] {
        let (status, _) = raw(
            &server.addr,
            &format!("GET {fleet} HTTP/1.1\r\nHost: x\r\nAuthorization: {scheme} alpha-0123456789abcdef\r\nConnection: close\r\n\r\n"),
        );
        assert!(status.contains("200"), "{scheme}: {status}");
    }
    // every id is new: no two of 50 alike
    let mut ids = std::collections::BTreeSet::new();
    for _ in 0..50 {
        let (_, created) = create(&mut alpha, &spec_with(json!({"kind": "greedy"})));
        let id = created["id"].as_str().expect("id").to_string();
        alpha
            .call("DELETE", &format!("/v1/fleets/{id}"))
            .expect("delete");
        ids.insert(id);
    }
    assert_eq!(ids.len(), 50);
}

#[test]
fn without_keys_the_server_stays_on_loopback_and_json_routes_need_json() {
    let out = Command::new(env!("CARGO_BIN_EXE_smpc"))
        .args(["serve", "--addr", "0.0.0.0:0"])
        .output()
        .expect("run");
    assert!(
        !out.status.success(),
        "served on every interface without keys"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("addr"));
    let server = Server::start(&[]);
    let (status, body) = raw(
        &server.addr,
        &post("/v1/fleets", "text/plain", &default_spec().to_string()),
    );
    assert!(status.contains("415"), "{status} {body}");
}

#[test]
fn connection_limits_and_timeouts_hold() {
    let server = Server::start(&["--max-connections", "8", "--header-read-timeout-s", "0.5"]);
    // more idle sockets than the limit: the extra ones are closed at once, the others after
    // the header-read timeout, and the server answers fresh requests afterwards
    let mut idle: Vec<TcpStream> = (0..20)
        .map(|_| TcpStream::connect(&server.addr).expect("connect"))
        .collect();
    for s in &mut idle {
        assert!(
            closed_within(s, Duration::from_secs(5)),
            "an idle socket stayed open"
        );
    }
    let (status, _) = raw(
        &server.addr,
        "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
    );
    assert!(status.contains("200"), "{status}");
    // slow-loris: a header byte every 100 ms is closed by the header-read timeout
    let mut loris = TcpStream::connect(&server.addr).expect("connect");
    let head = b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
    let t0 = Instant::now();
    let mut cut = false;
    for b in head {
        if loris.write_all(&[*b]).is_err() {
            cut = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(
        cut || closed_within(&mut loris, Duration::from_secs(2)),
        "slow-loris kept its connection"
    );
    assert!(t0.elapsed() < Duration::from_secs(6));
    // a kept-alive connection that idles is closed too
    let mut http = server.http();
    let (status, _) = http.call("GET", "/healthz").expect("health");
    assert_eq!(status, 200);
    std::thread::sleep(Duration::from_millis(800));
    assert!(
        http.call("GET", "/healthz").is_err(),
        "idle keep-alive left open"
    );
}

/// A connection to `addr` from the loopback address `from` (127.0.0.0/8 is all loopback).
fn connect_from(from: [u8; 4], addr: &str) -> TcpStream {
    let socket =
        socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).expect("socket");
    let local = std::net::SocketAddr::from((from, 0));
    socket.bind(&local.into()).expect("bind");
    let peer: std::net::SocketAddr = addr.parse().expect("addr");
    socket.connect(&peer.into()).expect("connect");
    socket.into()
}

#[test]
fn one_client_address_cannot_hold_every_connection() {
    let server = Server::start(&[
        "--max-connections",
        "16",
        "--max-connections-per-client",
        "4",
    ]);
    // 127.0.0.1 holds its four; a fifth from it is closed at once
    let held: Vec<TcpStream> = (0..4)
        .map(|_| connect_from([127, 0, 0, 1], &server.addr))
        .collect();
    let mut fifth = connect_from([127, 0, 0, 1], &server.addr);
    assert!(
        closed_within(&mut fifth, Duration::from_secs(2)),
        "a fifth connection of one address stayed open"
    );
    // another address is answered meanwhile
    let mut other = connect_from([127, 0, 0, 2], &server.addr);
    other
        .set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    other
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        .expect("send");
    let mut reply = String::new();
    let _ = other.read_to_string(&mut reply);
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply}");
    // and once the first address lets one go, it may open one again
    drop(held);
    std::thread::sleep(Duration::from_millis(200));
    let (status, _) = raw(
        &server.addr,
        "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
    );
    assert!(status.contains("200"), "{status}");
}

#[test]
fn the_session_limit_answers_429_with_retry_after() {
    let server = Server::start(&["--max-sessions", "3"]);
    let mut http = server.http();
    let spec = spec_with(json!({"kind": "greedy"}));
    let ids: Vec<String> = (0..3)
        .map(|_| {
            let (status, created) = create(&mut http, &spec);
            assert_eq!(status, 201);
            created["id"].as_str().expect("id").to_string()
        })
        .collect();
    let (status, body) = raw(
        &server.addr,
        &post("/v1/fleets", "application/json", &spec.to_string()),
    );
    assert!(status.contains("429"), "{status}");
    assert!(body.contains("too_many_sessions"), "{body}");
    let (_, head) = {
        let mut s = TcpStream::connect(&server.addr).expect("connect");
        s.write_all(post("/v1/fleets", "application/json", &spec.to_string()).as_bytes())
            .expect("send");
        let mut text = String::new();
        let _ = s.read_to_string(&mut text);
        ((), text)
    };
    assert!(
        head.to_ascii_lowercase().contains("retry-after: 1"),
        "{head}"
    );
    http.call("DELETE", &format!("/v1/fleets/{}", ids[0]))
        .expect("delete");
    let (status, _) = create(&mut http, &spec);
    assert_eq!(status, 201, "a freed place is usable again");
}

#[test]
fn no_reply_amplification_and_no_echo_of_large_input() {
    let server = Server::start(&[]);
    let mut http = server.http();
    // a long mode name would be repeated in every command of every reply
    let mut spec = default_spec();
    let long = "x".repeat(10_000);
    spec["modes"] = json!({"modes": [
        {"name": "stop", "wheels": {"right_mps": 0.0, "left_mps": 0.0}},
        {"name": long, "wheels": {"right_mps": 0.2, "left_mps": 0.2}},
    ]});
    let (status, body) = create(&mut http, &spec);
    assert_eq!(
        (status, body["error"]["field"].clone()),
        (422, json!("modes.modes[1].name"))
    );
    // a 500 kB unknown key is not echoed back
    let mut spec = default_spec();
    spec["k".repeat(500_000)] = json!(1);
    let (status, body) = create(&mut http, &spec);
    assert_eq!(status, 422);
    assert!(
        body.to_string().len() < 2_000,
        "{} bytes echoed",
        body.to_string().len()
    );
}

#[test]
fn signals_say_what_happened() {
    let server = Server::start(&[]);
    let mut http = server.http();
    // a syntax error after a type error is malformed JSON, not an invalid field
    let (status, body) = raw(
        &server.addr,
        &post(
            "/v1/fleets",
            "application/json",
            r#"{"robots": 5, "path": [}"#,
        ),
    );
    assert!(
        status.contains("400") && body.contains("malformed_json"),
        "{status} {body}"
    );
    // absurd coordinates and NUL characters in ids are invalid fields
    let mut spec = default_spec();
    spec["robots"][0]["x_m"] = json!(1e160);
    let (status, body) = create(&mut http, &spec);
    assert_eq!(
        (status, body["error"]["field"].clone()),
        (422, json!("robots[0].x_m"))
    );
    // a client cannot turn the server's console into its log
    let (status, body) = create(
        &mut http,
        &spec_with(json!({"kind": "milp", "solver_log": true})),
    );
    assert_eq!(
        (status, body["error"]["field"].clone()),
        (422, json!("controller.solver_log"))
    );
    let mut spec = default_spec();
    spec["robots"][2]["id"] = json!("r\u{0}2");
    let (status, body) = create(&mut http, &spec);
    assert_eq!(
        (status, body["error"]["field"].clone()),
        (422, json!("robots[2].id"))
    );
}

#[test]
fn concurrent_steps_to_one_fleet_answer_busy_not_late() {
    let server = Server::start(&[
        "--solve-on",
        "blocking-pool",
        "--request-deadline-s",
        "0.03",
    ]);
    let mut http = server.http();
    let slow = spec_with(
        json!({"kind": "milp", "formulation": {"kind": "linearised", "max_assignments": 0}, "horizon": 20, "proximity_radius_m": 1.0, "time_limit_s": 0.03}),
    );
    let (status, created) = create(&mut http, &slow);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    let path = format!("/v1/fleets/{id}/step");
    let body = step_body(0).to_string();
    let replies: Vec<Value> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..6)
            .map(|_| {
                let (path, body, url) = (path.clone(), body.clone(), server.url.clone());
                scope.spawn(move || {
                    let mut h = Http::connect(&url).expect("connect");
                    let v: Value = serde_json::from_str(&body).expect("json");
                    h.request("POST", &path, Some(&v)).expect("step").1
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("thread"))
            .collect()
    });
    let busy: Vec<&Value> = replies.iter().filter(|r| r["busy"] == true).collect();
    assert!(
        !busy.is_empty(),
        "no step found its fleet busy: {replies:?}"
    );
    for r in &busy {
        assert_eq!(r["deadline_missed"], false, "busy is not late: {r}");
        assert!(r["robots"]
            .as_array()
            .expect("robots")
            .iter()
            .all(|c| c["v_mps"] == 0.0 && c["omega_radps"] == 0.0));
    }
    let (_, metrics) = raw(
        &server.addr,
        "GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
    );
    let busy_line = format!("smpc_busy_steps_total {}", busy.len());
    assert!(metrics.contains(&busy_line), "{busy_line} not in metrics");
}

#[test]
fn a_plan_held_up_past_its_deadline_is_answered_stop() {
    let server = Server::start(&["--request-deadline-s", "0.5"]);
    let mut http = server.http();
    let slow = spec_with(
        json!({"kind": "milp", "formulation": {"kind": "linearised", "max_assignments": 0}, "horizon": 20, "proximity_radius_m": 1.0, "time_limit_s": 0.4}),
    );
    let (status, created) = create(&mut http, &slow);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    let mut s = TcpStream::connect(&server.addr).expect("connect");
    let body = step_body(0).to_string();
    s.write_all(post(&format!("/v1/fleets/{id}/step"), "application/json", &body).as_bytes())
        .expect("send");
    // the server has the request and is solving; it is then stopped for a second
    std::thread::sleep(Duration::from_millis(60));
    server.signal("STOP");
    std::thread::sleep(Duration::from_millis(1000));
    server.signal("CONT");
    let mut reply = String::new();
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    let _ = s.read_to_string(&mut reply);
    let body = reply.split("\r\n\r\n").nth(1).unwrap_or_default();
    let v: Value = serde_json::from_str(body).unwrap_or_else(|_| panic!("{reply}"));
    assert_eq!(
        v["deadline_missed"], true,
        "a 1 s old plan answered as on time: {v}"
    );
    assert_eq!(v["report"]["status"], "fallback_stop");
}

#[test]
fn sigterm_ends_the_server_within_the_deadline_and_a_second() {
    let mut server = Server::start(&[]);
    let mut http = server.http();
    let (status, _) = create(&mut http, &default_spec());
    assert_eq!(status, 201);
    // an idle keep-alive client does not hold the shutdown up
    server.signal("TERM");
    assert!(
        server.exited_within(Duration::from_millis(1030 + 500)),
        "still running after SIGTERM"
    );
}

/// Steps `id` every 20 ms until it is answered, for at most `limit`; true when it was.
fn answered_within(http: &mut Http, id: &str, limit: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        let (status, _) = http
            .request(
                "POST",
                &format!("/v1/fleets/{id}/step"),
                Some(&step_body(0)),
            )
            .expect("step");
        if status == 200 {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// The largest accepted problem with a 4 s budget: its build takes seconds unless stopped.
fn slow_largest_problem() -> Value {
    let mut big = smpc::bench::abuse::largest_problem();
    big["fleet"]["controller"]["time_limit_s"] = json!(4.0);
    big
}

#[test]
fn a_deleted_session_or_a_departed_client_stops_its_solve() {
    // one slot, no queueing, a deadline long enough for the largest problem's build (seconds
    // without a cancel)
    let server = Server::start(&[
        "--max-concurrent-solves",
        "1",
        "--queue-wait-s",
        "0",
        "--request-deadline-s",
        "5",
        "--solve-on",
        "blocking-pool",
    ]);
    let big = slow_largest_problem();
    let mut http = server.http();
    let (status, small) = create(&mut http, &default_spec());
    assert_eq!(status, 201, "{small}");
    let small = small["id"].as_str().expect("id").to_string();
    // a session deleted while its step solves
    let (status, created) = create(&mut http, &big["fleet"]);
    assert_eq!(status, 201, "{created}");
    let id = created["id"].as_str().expect("id").to_string();
    let body = json!({"sample": 0, "robots": big["fleet"]["robots"].clone()}).to_string();
    let mut s = TcpStream::connect(&server.addr).expect("connect");
    s.write_all(post(&format!("/v1/fleets/{id}/step"), "application/json", &body).as_bytes())
        .expect("send");
    std::thread::sleep(Duration::from_millis(150));
    let (status, _) = http
        .call("DELETE", &format!("/v1/fleets/{id}"))
        .expect("delete");
    assert_eq!(status, 204);
    assert!(
        answered_within(&mut http, &small, Duration::from_secs(1)),
        "the deleted session's solve kept the slot"
    );
    drop(s);
    // a stateless solve whose client hangs up
    let mut s = TcpStream::connect(&server.addr).expect("connect");
    s.write_all(post("/v1/solve", "application/json", &big.to_string()).as_bytes())
        .expect("send");
    std::thread::sleep(Duration::from_millis(150));
    drop(s);
    assert!(
        answered_within(&mut http, &small, Duration::from_secs(1)),
        "the departed client's solve kept the slot"
    );
}

#[test]
fn heavy_steps_cannot_hold_every_solver_slot() {
    // two slots, one kept for light steps; a heavy step holds the other for seconds
    let server = Server::start(&[
        "--max-concurrent-solves",
        "2",
        "--reserved-light-solves",
        "1",
        "--queue-wait-s",
        "0",
        "--request-deadline-s",
        "5",
        "--solve-on",
        "blocking-pool",
    ]);
    let big = slow_largest_problem();
    let mut hold = TcpStream::connect(&server.addr).expect("connect");
    hold.write_all(post("/v1/solve", "application/json", &big.to_string()).as_bytes())
        .expect("send");
    std::thread::sleep(Duration::from_millis(300));
    // a second heavy request finds no slot it may take
    let (status, _) = raw(
        &server.addr,
        &post("/v1/solve", "application/json", &big.to_string()),
    );
    assert!(
        status.contains("503"),
        "a heavy step took the light slot: {status}"
    );
    // a light fleet is still answered at once
    let mut http = server.http();
    let (s, created) = create(&mut http, &default_spec());
    assert_eq!(s, 201);
    let id = created["id"].as_str().expect("id").to_string();
    let (status, reply) = http
        .request(
            "POST",
            &format!("/v1/fleets/{id}/step"),
            Some(&step_body(0)),
        )
        .expect("step");
    assert_eq!(status, 200, "{reply}");
    assert_eq!(reply["deadline_missed"], false);
    drop(hold);
}
