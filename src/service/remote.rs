//! A fleet client of the HTTP service: a [`Controller`] whose plans come from
//! `POST /v1/fleets/{id}/step`, so that the closed-loop simulator can drive a remote
//! optimiser (`smpc simulate --server URL`, `examples/fleet_client.rs`).
//!
//! It survives the loss of the replica that holds its fleet: on a lost connection, a `404`
//! (the session is gone) or a balancer's `502`/`504`, it connects again and creates its
//! fleet again from the spec, the robots' poses now and the reference indices of the last
//! reply, and steps on. Until that works every robot is told to stop, and the report says
//! `server_unavailable`; [`RemoteController::outages`] counts both. A reply that takes longer
//! than [`crate::service::client::STEP_TIMEOUT`] counts as lost too: a fleet is not kept waiting.

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::service::client::{fleet_spec, parse, robot_poses, Http};
use smpc_api::types::{FleetSpec, StepRequest, StepResponse};
use smpc_formulations::Controller;
use smpc_formulations::ControllerSpec;
use smpc_formulations::Plan;
use smpc_formulations::Problem;

/// What the client went through while the service was away.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Outages {
    /// Times the fleet was created again.
    pub recreated: u64,
    /// Samples answered all-stop because no replica could be reached.
    pub stopped: u64,
}

/// Why a step did not come back.
enum Failure {
    /// The session or the connection is gone: create the fleet again.
    Lost(String),
    /// The request itself is wrong: an error.
    Refused(Error),
}

/// A controller that asks the service.
#[derive(Debug)]
pub struct RemoteController {
    http: Option<Http>,
    template: Http,
    spec: FleetSpec,
    id: Option<String>,
    name: String,
    sample: u64,
    ref_indices: Option<Vec<usize>>,
    outages: Outages,
}

impl RemoteController {
    /// Creates a session for `scenario` on the server at `url`.
    pub fn new(url: &str, scenario: &Scenario, controller: &ControllerSpec) -> Result<Self> {
        Self::over(Http::connect(url)?, scenario, controller)
    }

    /// Creates a session for `scenario` over `http` (e.g. one with an API key).
    pub fn over(http: Http, scenario: &Scenario, controller: &ControllerSpec) -> Result<Self> {
        let template = http.reconnect()?;
        let mut remote = Self {
            http: Some(http),
            template,
            spec: fleet_spec(scenario, controller),
            id: None,
            name: format!("{} (http)", controller.name()),
            sample: 0,
            ref_indices: None,
            outages: Outages::default(),
        };
        match remote.create() {
            Ok(()) => Ok(remote),
            Err(Failure::Lost(why))
            | Err(Failure::Refused(Error::Invalid { problem: why, .. })) => Err(Error::invalid(
                "server",
                format!("creating the fleet: {why}"),
            )),
            Err(Failure::Refused(e)) => Err(e),
        }
    }

    /// What the client went through while the service was away.
    pub fn outages(&self) -> Outages {
        self.outages
    }

    /// Ends the session.
    pub fn close(mut self) -> Result<()> {
        match (self.http.as_mut(), &self.id) {
            (Some(http), Some(id)) => http.call("DELETE", &format!("/v1/fleets/{id}")).map(|_| ()),
            _ => Ok(()),
        }
    }

    /// The connection, made again when there is none.
    fn connection(&mut self) -> std::result::Result<&mut Http, Failure> {
        if self.http.is_none() {
            let fresh = self
                .template
                .reconnect()
                .map_err(|e| Failure::Lost(e.to_string()))?;
            self.http = Some(fresh);
        }
        self.http
            .as_mut()
            .ok_or_else(|| Failure::Lost("no connection".into()))
    }

    /// Creates the fleet from the spec (the robots as they stand now).
    fn create(&mut self) -> std::result::Result<(), Failure> {
        let spec = self.spec.clone();
        let (status, body) = self
            .connection()?
            .request("POST", "/v1/fleets", Some(&spec))
            .map_err(|e| Failure::Lost(e.to_string()))?;
        if status != 201 {
            return Err(classify(status, &body.to_string()));
        }
        let id = body["id"]
            .as_str()
            .ok_or_else(|| Failure::Lost("no id in the reply".into()))?;
        self.id = Some(id.to_string());
        Ok(())
    }

    /// One step on the session as it is.
    fn step(&mut self, problem: &Problem<'_>) -> std::result::Result<Plan, Failure> {
        let Some(id) = self.id.clone() else {
            return Err(Failure::Lost("no session".into()));
        };
        let body = StepRequest {
            sample: self.sample,
            robots: robot_poses(problem.poses),
            agents: problem.agents.to_vec(),
        };
        let t0 = std::time::Instant::now();
        let (status, reply) = self
            .connection()?
            .request("POST", &format!("/v1/fleets/{id}/step"), Some(&body))
            .map_err(|e| Failure::Lost(e.to_string()))?;
        if status == 503 {
            // the service is busy: the safe command is stop, and the report says so
            return Ok(Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64()));
        }
        if status != 200 {
            return Err(classify(status, &reply.to_string()));
        }
        let reply: StepResponse =
            parse("the step's reply", reply).map_err(|e| Failure::Lost(e.to_string()))?;
        self.ref_indices = Some(reply.robots.iter().map(|c| c.ref_index).collect());
        let (sequences, predicted) = reply
            .robots
            .into_iter()
            .map(|c| (vec![c.mode], c.predicted))
            .unzip();
        Ok(Plan {
            sequences,
            predicted,
            report: reply.report,
            wheels: None,
        })
    }

    /// After a loss: connect again, create the fleet again where it was, and step.
    fn recover(&mut self, problem: &Problem<'_>) -> std::result::Result<Plan, Failure> {
        self.http = None;
        self.id = None;
        self.spec.robots = robot_poses(problem.poses);
        self.spec.ref_indices = self.ref_indices.clone();
        self.create()?;
        self.outages.recreated += 1;
        self.step(problem)
    }
}

/// A failed answer: the session or the replica is gone (`404`; a balancer's `502`, `503`
/// with no replica up, `504`), or the request was refused.
fn classify(status: u16, body: &str) -> Failure {
    let what = format!("the server answered {status} {body}");
    match status {
        404 | 502..=504 => Failure::Lost(what),
        _ => Failure::Refused(Error::invalid("server", what)),
    }
}

impl Controller for RemoteController {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(&mut self, problem: &Problem<'_>) -> smpc_formulations::Result<Plan> {
        let t0 = std::time::Instant::now();
        let outcome = match self.step(problem) {
            Err(Failure::Lost(_)) => self.recover(problem),
            other => other,
        };
        self.sample += 1;
        match outcome {
            Ok(plan) => Ok(plan),
            Err(Failure::Lost(why)) => {
                // no replica now: every robot stops, and the next sample tries again
                self.outages.stopped += 1;
                self.http = None;
                let mut plan = Plan::all_stop(problem.poses, t0.elapsed().as_secs_f64());
                plan.report.solver_status = Some(format!("server_unavailable: {why}"));
                Ok(plan)
            }
            Err(Failure::Refused(e)) => Err(smpc_formulations::Error::Unavailable(e.to_string())),
        }
    }
}
