//! The MILP switching MPC in closed loop: prepare once per settings and scene, then per
//! sample solve, check exactly, fall back; the last plan is the warm start.

use super::engine::{empty_report, solve_groups};
use super::fallback::{shift, Settled};
use super::jams::{JamRule, Jams};
use super::paper::PolSettings;
use super::prepared::Prepared;
use super::settings::{FacetStrategy, MilpSettings};
use crate::check::{predicted_cost, rollout_fleet};
use crate::checked::{Checked, Settings};
use crate::controller::Controller;
use crate::deadline::Deadline;
use crate::error::Result;
use crate::model::Point;
use crate::problem::Problem;
use crate::report::{Plan, SolveReport};
use crate::solve::record::{ModelSink, SinkRef};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The MILP controller (`milp`, or `fixed-facet` with [`FacetStrategy::Fixed`]). It keeps the
/// last plan between calls (the linearisation point, the MIP start and the fallback), what
/// it prepared for the scene, and the jam rule's memory of who stood where.
#[derive(Debug, Clone)]
pub struct MilpController {
    settings: Checked<MilpSettings>,
    facets: FacetStrategy,
    /// `pol`: its settings, which give the MILP settings for the scene's mode count.
    pol: Option<Checked<PolSettings>>,
    prepared: Option<Prepared>,
    last: Option<Vec<Vec<usize>>>,
    /// Where every solve is recorded, when it is.
    sink: Option<SinkRef>,
    /// The jam rule's memory.
    jams: Jams,
}

impl MilpController {
    /// The `milp` controller (disjunctive facets), the settings checked (refused with the
    /// first bad field).
    pub fn new(settings: MilpSettings) -> Result<Self> {
        Self::with_facets(settings, FacetStrategy::Disjunctive)
    }

    /// A controller with the given facet strategy, the settings checked.
    pub fn with_facets(settings: MilpSettings, facets: FacetStrategy) -> Result<Self> {
        Ok(Self::from_checked(settings.checked()?, facets))
    }

    /// A controller with checked settings and the given facet strategy.
    pub fn from_checked(settings: Checked<MilpSettings>, facets: FacetStrategy) -> Self {
        Self {
            settings,
            facets,
            pol: None,
            prepared: None,
            last: None,
            sink: None,
            jams: Default::default(),
        }
    }

    /// The paper's method as published (`pol`), the settings checked.
    pub fn pol(settings: PolSettings) -> Result<Self> {
        Ok(Self::pol_from_checked(settings.checked()?))
    }

    /// The paper's method as published (`pol`) with checked settings.
    pub fn pol_from_checked(settings: Checked<PolSettings>) -> Self {
        Self {
            settings: Checked::derived(settings.milp(3)),
            facets: FacetStrategy::Disjunctive,
            pol: Some(settings),
            prepared: None,
            last: None,
            sink: None,
            jams: Default::default(),
        }
    }

    /// The settings in force.
    pub fn settings(&self) -> &MilpSettings {
        &self.settings
    }

    /// What was prepared for `scene`: kept while the scene stays the same.
    fn prepared_for(&mut self, scene: &crate::problem::Scene) -> Result<Prepared> {
        match self.prepared.take() {
            Some(p) if p.fits(scene) => Ok(p),
            _ => {
                if let Some(pol) = &self.pol {
                    self.settings = Checked::derived(pol.milp(scene.modes.len()));
                }
                let mut prepared = Prepared::new(&self.settings, self.facets, scene)?;
                prepared.sink = self.sink.clone();
                Ok(prepared)
            }
        }
    }

    /// The references with the jam rule's back-off points, when a robot is backing off.
    fn backing_off(&mut self, problem: &Problem<'_>) -> Option<Vec<Point>> {
        let scene = problem.scene;
        let rule = JamRule::of(&self.settings, scene)?;
        let now: Vec<Point> = problem.poses.iter().map(|p| p.point()).collect();
        self.jams.references(&rule, &now, problem.references)
    }

    /// Books the plan: its exact rollout, predicted cost and time; keeps it as the last plan.
    fn finish(
        &mut self,
        problem: &Problem<'_>,
        settled: Settled,
        mut report: SolveReport,
        t0: Instant,
    ) -> Plan {
        let sequences = settled.sequences;
        report.status = settled.status;
        report.objective = settled.objective;
        let predicted = rollout_fleet(problem.scene, problem.poses, &sequences);
        report.predicted_cost = predicted_cost(&predicted, problem.references);
        report.total_time_s = t0.elapsed().as_secs_f64();
        self.last = Some(sequences.clone());
        Plan {
            sequences,
            predicted,
            report,
            wheels: None,
        }
    }

    /// Plans within `time_limit_s`, and by `deadline` when that comes first.
    fn plan_within(&mut self, problem: &Problem<'_>, deadline: Option<&Deadline>) -> Result<Plan> {
        problem.validate()?;
        let t0 = Instant::now();
        let by_settings = t0 + Duration::from_secs_f64(self.settings.time_limit_s);
        let budget = deadline.map_or(Deadline::at(by_settings), |d| d.sooner(by_settings));
        let prepared = self.prepared_for(problem.scene)?;
        let horizon = self.settings.horizon;
        let mut report = empty_report();
        let n = problem.robots();
        let shifted = self
            .last
            .as_ref()
            .filter(|l| l.len() == n && l.iter().all(|s| s.len() == horizon))
            .map(|l| shift(l));
        let backing_off = self.backing_off(problem);
        let planned = backing_off.as_deref().map(|references| Problem {
            references,
            ..*problem
        });
        let solved = solve_groups(
            &prepared,
            planned.as_ref().unwrap_or(problem),
            shifted,
            &budget,
            &mut report,
        );
        self.prepared = Some(prepared);
        let (settled, groups) = solved?;
        report.groups = groups;
        Ok(self.finish(problem, settled, report, t0))
    }
}

impl Controller for MilpController {
    fn name(&self) -> &str {
        match (self.facets, &self.pol) {
            (_, Some(_)) => "pol",
            (FacetStrategy::Disjunctive, None) => "milp",
            (FacetStrategy::Fixed, None) => "fixed-facet",
        }
    }

    fn reset(&mut self) {
        self.last = None;
        self.jams = Jams::default();
    }

    fn warm_state(&self) -> Option<Vec<Vec<usize>>> {
        self.last.clone()
    }

    fn set_warm_state(&mut self, state: Option<Vec<Vec<usize>>>) {
        self.last = state;
    }

    fn plan(&mut self, problem: &Problem<'_>) -> Result<Plan> {
        self.plan_within(problem, None)
    }

    fn plan_until(&mut self, problem: &Problem<'_>, deadline: &Deadline) -> Result<Plan> {
        self.plan_within(problem, Some(deadline))
    }

    fn record_models(&mut self, sink: Arc<dyn ModelSink>) -> bool {
        self.sink = Some(SinkRef(sink));
        if let Some(p) = &mut self.prepared {
            p.sink = self.sink.clone();
        }
        true
    }
}
