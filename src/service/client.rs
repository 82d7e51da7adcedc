//! The HTTP client side of the service: one keep-alive HTTP/1.1 connection ([`Http`]), the
//! wire format of a scenario, and an in-process server for tests and benches. The fleet
//! client that plans through the service is [`crate::service::remote`].

use crate::error::{Error, Result};
use crate::scenario::robot_id;
use crate::scenario::Scenario;
use serde::Serialize;
use serde_json::Value;
use smpc_api::types::{FleetSpec, ModesSpec, RobotPose};
use smpc_formulations::ControllerSpec;
use smpc_formulations::Pose;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;

/// The longest a reply is waited for: a fleet is not kept waiting past it.
pub const STEP_TIMEOUT: std::time::Duration = std::time::Duration::from_millis(250);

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
        stream
            .set_read_timeout(Some(STEP_TIMEOUT))
            .map_err(net("setting the read timeout"))?;
        let writer = stream.try_clone().map_err(net("cloning the socket"))?;
        Ok(Self {
            host,
            reader: BufReader::new(stream),
            writer,
            authorization: String::new(),
        })
    }

    /// The same connection, waiting up to `timeout` for each reply instead of
    /// [`STEP_TIMEOUT`].
    pub fn with_read_timeout(self, timeout: std::time::Duration) -> Result<Self> {
        self.reader
            .get_ref()
            .set_read_timeout(Some(timeout))
            .map_err(net("setting the read timeout"))?;
        Ok(self)
    }

    /// A new connection to the same server with the same key.
    pub fn reconnect(&self) -> Result<Self> {
        let mut fresh = Self::connect(&format!("http://{}", self.host))?;
        fresh.authorization = self.authorization.clone();
        Ok(fresh)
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
            id: robot_id(i),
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
        polygons: scenario.polygons.clone(),
        agent_growth_mps: smpc_formulations::AGENT_GROWTH_MPS,
        path: scenario.path_points.clone(),
        reference: scenario.reference,
        controller: controller.clone(),
        robots: robot_poses(&scenario.starts),
        ref_indices: None,
        tracks: scenario.tracks.clone(),
    }
}

/// The reply of the service as `T`, or what went wrong in the words of `context`.
pub(crate) fn parse<T: serde::de::DeserializeOwned>(context: &str, body: Value) -> Result<T> {
    serde_json::from_value(body).map_err(|e| Error::invalid("server", format!("{context}: {e}")))
}
