//! A fleet client of the HTTP service: a [`Controller`] whose plans come from
//! `POST /v1/fleets/{id}/step`, so that the closed-loop simulator can drive a remote
//! optimiser (`smpc simulate --server URL`, `examples/fleet_client.rs`). It speaks plain
//! HTTP/1.1 with keep-alive over one TCP connection.

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use serde::Serialize;
use serde_json::Value;
use smpc_api::types::{FleetSpec, ModesSpec, RobotPose, StepRequest, StepResponse};
use smpc_formulations::controller::Controller;
use smpc_formulations::model::Pose;
use smpc_formulations::problem::Problem;
use smpc_formulations::report::Plan;
use smpc_formulations::spec::ControllerSpec;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;

/// One keep-alive HTTP/1.1 connection.
#[derive(Debug)]
pub struct Http {
    host: String,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    authorization: String,
}

fn net(context: &str) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(context.to_string(), e)
}

impl Http {
    /// Connects to `http://host:port` (no TLS).
    pub fn connect(url: &str) -> Result<Self> {
        let host = url
            .strip_prefix("http://")
            .ok_or_else(|| Error::invalid("server", format!("`{url}` must start with http://")))?
            .trim_end_matches('/')
            .to_string();
        let stream = TcpStream::connect(&host).map_err(net("connecting to the server"))?;
        stream
            .set_nodelay(true)
            .map_err(net("setting TCP_NODELAY"))?;
        let writer = stream.try_clone().map_err(net("cloning the socket"))?;
        Ok(Self {
            host,
            reader: BufReader::new(stream),
            writer,
            authorization: String::new(),
        })
    }

    /// Sends `Authorization: Bearer KEY` with every request.
    pub fn with_api_key(mut self, key: &str) -> Self {
        self.authorization = format!("Authorization: Bearer {key}\r\n");
        self
    }

    /// Sends a request without a body: [`Http::request`].
    pub fn call(&mut self, method: &str, path: &str) -> Result<(u16, Value)> {
        self.request::<()>(method, path, None)
    }

    /// Sends a request and returns the status and the JSON body (`Null` when empty).
    pub fn request<B: Serialize>(
        &mut self,
        method: &str,
        path: &str,
        body: Option<&B>,
    ) -> Result<(u16, Value)> {
        let payload = match body {
            Some(b) => serde_json::to_string(b)
                .map_err(|e| Error::invalid("body", format!("not serialisable: {e}")))?,
            None => String::new(),
        };
        // one write: head and body in one segment, so that the server wakes once
        let mut message = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\n{}Content-Type: application/json\r\nContent-Length: {}\r\nConnection: keep-alive\r\n\r\n",
            self.host,
            self.authorization,
            payload.len()
        );
        message.push_str(&payload);
        self.writer
            .write_all(message.as_bytes())
            .map_err(net("sending"))?;
        let mut line = String::new();
        self.reader
            .read_line(&mut line)
            .map_err(net("reading the status"))?;
        let status: u16 = line
            .split_whitespace()
            .nth(1)
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| {
                Error::invalid("server", format!("bad status line `{}`", line.trim()))
            })?;
        let mut length = 0usize;
        loop {
            line.clear();
            self.reader
                .read_line(&mut line)
                .map_err(net("reading headers"))?;
            let h = line.trim_end();
            if h.is_empty() {
                break;
            }
            if let Some((k, v)) = h.split_once(':') {
                if k.eq_ignore_ascii_case("content-length") {
                    length = v.trim().parse().unwrap_or(0);
                }
            }
        }
        let mut buf = vec![0u8; length];
        self.reader
            .read_exact(&mut buf)
            .map_err(net("reading the body"))?;
        let value = if buf.is_empty() {
            Value::Null
        } else {
            serde_json::from_slice(&buf)
                .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&buf).into()))
        };
        Ok((status, value))
    }
}

/// Robot poses as the service takes them, robot `i` named `r{i}`.
pub fn robot_poses(poses: &[Pose]) -> Vec<RobotPose> {
    poses
        .iter()
        .enumerate()
        .map(|(i, p)| RobotPose {
            id: format!("r{i}"),
            x_m: p.x_m,
            y_m: p.y_m,
            theta_rad: p.theta_rad,
        })
        .collect()
}

/// Starts `smpc serve` with default settings in this process, on a free loopback port, on a
/// thread of its own; returns its URL.
pub fn spawn_local_server() -> Result<String> {
    spawn_local_server_with(smpc_api::ServiceSettings::default())
}

/// [`spawn_local_server`] with these settings.
pub fn spawn_local_server_with(settings: smpc_api::ServiceSettings) -> Result<String> {
    let rt = tokio::runtime::Runtime::new().map_err(|e| Error::io("starting the runtime", e))?;
    let listener = rt
        .block_on(tokio::net::TcpListener::bind("127.0.0.1:0"))
        .map_err(|e| Error::io("binding", e))?;
    let url = format!(
        "http://{}",
        listener.local_addr().map_err(|e| Error::io("address", e))?
    );
    let state =
        smpc_api::AppState::new(settings).map_err(|e| Error::invalid("serve", e.to_string()))?;
    std::thread::spawn(move || rt.block_on(smpc_api::serve(listener, state)));
    Ok(url)
}

/// The fleet spec of a scenario, as `POST /v1/fleets` takes it.
pub fn fleet_spec(scenario: &Scenario, controller: &ControllerSpec) -> FleetSpec {
    FleetSpec {
        robot: scenario.robot,
        modes: ModesSpec::Library(scenario.modes.clone()),
        sample_time_s: scenario.sample_time_s,
        arena: scenario.arena,
        obstacles: scenario.obstacles.clone(),
        path: scenario.path_points.clone(),
        reference: scenario.reference,
        controller: controller.clone(),
        robots: robot_poses(&scenario.starts),
    }
}

/// The reply of the service as `T`, or what went wrong in the words of `context`.
fn parse<T: serde::de::DeserializeOwned>(context: &str, body: Value) -> Result<T> {
    serde_json::from_value(body).map_err(|e| Error::invalid("server", format!("{context}: {e}")))
}

/// A controller that asks the service.
#[derive(Debug)]
pub struct RemoteController {
    http: Http,
    id: String,
    name: String,
    sample: u64,
}

impl RemoteController {
    /// Creates a session for `scenario` on the server at `url`.
    pub fn new(url: &str, scenario: &Scenario, controller: &ControllerSpec) -> Result<Self> {
        Self::over(Http::connect(url)?, scenario, controller)
    }

    /// Creates a session for `scenario` over `http` (e.g. one with an API key).
    pub fn over(mut http: Http, scenario: &Scenario, controller: &ControllerSpec) -> Result<Self> {
        let (status, body) = http.request(
            "POST",
            "/v1/fleets",
            Some(&fleet_spec(scenario, controller)),
        )?;
        if status != 201 {
            return Err(Error::invalid(
                "server",
                format!("creating the fleet: {status} {body}"),
            ));
        }
        // only the id is needed (`FleetCreated` has it beside the effective settings)
        let id = body["id"]
            .as_str()
            .ok_or_else(|| Error::invalid("server", "no id in the reply"))?
            .to_string();
        Ok(Self {
            http,
            id,
            name: format!("{} (http)", controller.name()),
            sample: 0,
        })
    }

    /// Ends the session.
    pub fn close(mut self) -> Result<()> {
        let path = format!("/v1/fleets/{}", self.id);
        self.http.call("DELETE", &path).map(|_| ())
    }
}

impl Controller for RemoteController {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        let body = StepRequest {
            sample: self.sample,
            robots: robot_poses(problem.poses),
        };
        let path = format!("/v1/fleets/{}/step", self.id);
        self.sample += 1;
        let unavailable = |problem: String| smpc_formulations::Error::Unavailable(problem);
        let t0 = std::time::Instant::now();
        let (status, reply) = self
            .http
            .request("POST", &path, Some(&body))
            .map_err(|e| unavailable(e.to_string()))?;
        if status == 503 {
            // the service is busy: the safe command is stop, and the report says so
            return Ok(Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64()));
        }
        if status != 200 {
            return Err(unavailable(format!("the server answered {status} {reply}")));
        }
        let reply: StepResponse =
            parse("the step's reply", reply).map_err(|e| unavailable(e.to_string()))?;
        let (sequences, predicted) = reply
            .robots
            .into_iter()
            .map(|c| (vec![c.mode], c.predicted))
            .unzip();
        Ok(Plan {
            sequences,
            predicted,
            report: reply.report,
        })
    }
}
