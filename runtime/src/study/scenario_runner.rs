//! A [`RunCapture`] for the scenarios of [`crate::scenario`]: the study's
//! scenario with one run's parameters applied, simulated to its end.
//!
//! A scenario with a target is a capture: [`crate::capture::CaptureRun`]
//! runs it, with its own success criterion (grasped, and the target's rate
//! below the threshold by the end) and every metric of the capture. Any
//! other scenario succeeds when it reaches the end of its duration (no
//! singularity stop, no divergence); of the capture metrics, it measures
//! those the simulator gives for any scenario — `max_base_position_dev_m`,
//! `max_base_attitude_dev_deg`, `peak_joint_torque_nm`,
//! `min_singular_value_jh`, `momentum_error` — and leaves the others empty.
//!
//! With `study.retain` ([`ScenarioRunner::with_retain`]) every run also
//! records its samples at the retained period and turns them into the
//! columns of `timeseries.csv` with the function `spacearm simulate` uses,
//! so a retained history is the replay's columns at the same steps. The
//! metrics see every step as before: retaining changes no row.

use nalgebra::{UnitQuaternion, Vector3};

use super::StudyError;
use super::outcome::{RunCapture, RunOutcome};
use super::retain::{History, RetainSpec, Source};
use super::sampling::SampledParameters;
use super::spec::Study;
use crate::capture::Metric;

use super::lockstep::SteppedRun;
use crate::description::RobotDescription;
use crate::dynamics::Dynamics;
use crate::dynamics::momentum::Momentum;
use crate::scenario::{CaptureRun, Scenario, SteppedCapture};
use crate::sim::{Progress, Recorder, Sample, SimError, Simulation, Sink, Watchdog};

/// Builds the dynamics of a robot on the chosen backend.
pub type DynamicsFactory = dyn Fn(&RobotDescription) -> Result<Box<dyn Dynamics>, String> + Send + Sync;

/// The named columns of `timeseries.csv` of a run's recorded samples (what
/// `spacearm simulate` writes; the CLI provides it).
pub type TimeseriesFactory = dyn Fn(&Scenario, &Recorder) -> Vec<(String, Vec<f64>)> + Send + Sync;

/// What a runner retains of every run, and how it computes it.
struct Retaining {
    spec: RetainSpec,
    sources: Vec<Source>,
    timeseries: Box<TimeseriesFactory>,
}

/// Runs a plain scenario per run.
pub struct ScenarioRunner<'a> {
    study: &'a Study,
    dynamics: Box<DynamicsFactory>,
    /// Limits of every run: the study's, or overridden.
    watchdog: Watchdog,
    retain: Option<Retaining>,
}

impl<'a> ScenarioRunner<'a> {
    /// A runner of `study`'s scenario on the dynamics `dynamics` builds.
    /// Checks that the scenario, and the scenario of run 0 with its sampled
    /// parameters, parse and that the backend takes the robot.
    pub fn new(study: &'a Study, dynamics: Box<DynamicsFactory>) -> Result<Self, StudyError> {
        let doc = &study.document;
        let scenario = doc.parse_scenario(&doc.text)?;
        dynamics(&scenario.robot).map_err(|e| StudyError::Other(format!("{}: {e}", doc.file)))?;
        let runner = ScenarioRunner {
            study,
            dynamics,
            watchdog: study.watchdog,
            retain: None,
        };
        let params = study.sample(0, 0);
        runner.scenario(&params).map_err(|e| {
            StudyError::Other(format!(
                "{} with the parameters sampled for run 0 of seed 0: {e}",
                doc.file
            ))
        })?;
        Ok(runner)
    }

    /// Replaces the study's run limits (a command-line override).
    pub fn with_watchdog(mut self, watchdog: Watchdog) -> Self {
        self.watchdog = watchdog;
        self
    }

    /// Keeps the histories `study.retain` asks for (if it does), computed
    /// by `timeseries`. The signals are checked against the columns of the
    /// first step of run 0, and the period against the scenario's output
    /// period; errors name the file and the field.
    pub fn with_retain(mut self, timeseries: Box<TimeseriesFactory>) -> Result<Self, StudyError> {
        let Some(section) = &self.study.retain else {
            return Ok(self);
        };
        let file = &self.study.document.file;
        let scenario = self.scenario(&self.study.sample(0, 0)).map_err(StudyError::Other)?;
        let first_step = Watchdog {
            wall_s: None,
            steps: Some(1),
        };
        let (outcome, rec) = self.simulate(&scenario, Some(1), first_step);
        let columns: Vec<String> = match rec.filter(|r| !r.is_empty()) {
            Some(rec) => timeseries(&scenario, &rec).into_iter().map(|(n, _)| n).collect(),
            None => {
                let why = outcome.reason.unwrap_or_default();
                return Err(StudyError::Other(format!("{file}: run 0 does not start: {why}")));
            }
        };
        let (spec, sources) = section
            .resolve(scenario.step, scenario.decimation, &columns)
            .map_err(|(field, why)| StudyError::invalid(file, field, why))?;
        self.retain = Some(Retaining {
            spec,
            sources,
            timeseries,
        });
        Ok(self)
    }

    /// Simulates `scenario`; with `every`, records every `every`-th step
    /// (and the last) into the recorder it returns with the outcome.
    fn simulate(
        &self,
        scenario: &Scenario,
        every: Option<usize>,
        watchdog: Watchdog,
    ) -> (RunOutcome, Option<Recorder>) {
        let dynamics = match (self.dynamics)(&scenario.robot) {
            Ok(d) => d,
            Err(e) => return (RunOutcome::failure(format!("backend: {e}"), Vec::new()), None),
        };
        if scenario.capture.is_some() {
            return match Self::capture(scenario, dynamics, every, watchdog) {
                Ok((mut run, mut rec)) => {
                    let report = match &mut rec {
                        Some(rec) => run.run(rec),
                        None => run.run(&mut ()),
                    };
                    (report.into(), rec)
                }
                Err(e) => (RunOutcome::failure(format!("set-up: {e}"), Vec::new()), None),
            };
        }
        let rows = scenario.steps() / every.unwrap_or(1) + 2;
        let arms = scenario.robot.arms.len();
        let mut sim = match scenario.simulation(dynamics) {
            Ok(s) => s,
            Err(e) => return (RunOutcome::failure(format!("set-up: {e}"), Vec::new()), None),
        };
        sim.set_watchdog(watchdog);
        let mut rec = every.map(|_| Recorder::new(sim.layout(), arms, rows));
        let mut probe = BaseMetrics::default();
        let result = sim.run(&mut Decimated {
            metrics: &mut probe,
            log: rec.as_mut(),
            every: every.unwrap_or(1) / scenario.decimation.max(1),
            seen: 0,
            last: scenario.steps(),
            step: scenario.step,
        });
        let metrics = probe.metrics();
        let outcome = match result {
            Ok(()) => RunOutcome::success(metrics),
            Err(e) => RunOutcome::failure(e.to_string(), metrics),
        };
        (outcome, rec)
    }

    /// The capture run of `scenario` (it has a target) with its watchdog,
    /// logging every `every`-th step (and the last) to the recorder with it.
    fn capture(
        scenario: &Scenario,
        dynamics: Box<dyn Dynamics>,
        every: Option<usize>,
        watchdog: Watchdog,
    ) -> Result<(CaptureRun, Option<Recorder>), SimError> {
        let mut decimated = scenario.clone();
        decimated.decimation = every.unwrap_or(scenario.decimation);
        let mut run = CaptureRun::new(&decimated, dynamics)?;
        run.set_watchdog(watchdog);
        let rows = scenario.steps() / every.unwrap_or(1) + 2;
        let rec = every.map(|_| Recorder::new(run.simulation().layout(), scenario.robot.arms.len(), rows));
        Ok((run, rec))
    }

    /// The outcome of a run with its retained history, from its recorder.
    fn with_history(&self, scenario: &Scenario, outcome: RunOutcome, rec: Option<&Recorder>) -> RunOutcome {
        let history = self.retain.as_ref().map(|r| match rec {
            Some(rec) => History::from_table(&(r.timeseries)(scenario, rec), &r.sources),
            None => History::default(),
        });
        outcome.with_history(history)
    }

    /// The scenario of one run.
    fn scenario(&self, params: &SampledParameters) -> Result<Scenario, String> {
        let text = self.study.scenario_text(params)?;
        self.study.document.parse_scenario(&text).map_err(|e| e.to_string())
    }
}

impl RunCapture for ScenarioRunner<'_> {
    fn run(&self, _run: usize, params: &SampledParameters) -> RunOutcome {
        let scenario = match self.scenario(params) {
            Ok(s) => s,
            Err(e) => {
                let history = self.retain.as_ref().map(|_| History::default());
                return RunOutcome::failure(format!("invalid scenario: {e}"), Vec::new()).with_history(history);
            }
        };
        let (outcome, rec) = self.simulate(
            &scenario,
            self.retain.as_ref().map(|r| r.spec.every_steps),
            self.watchdog,
        );
        self.with_history(&scenario, outcome, rec.as_ref())
    }

    /// A capture that sets up steps; anything else (not a capture, a
    /// scenario or set-up that fails) runs with `run`.
    fn stepped(&self, params: &SampledParameters) -> Option<Result<Box<dyn SteppedRun + '_>, RunOutcome>> {
        let scenario = self.scenario(params).ok().filter(|s| s.capture.is_some())?;
        let dynamics = (self.dynamics)(&scenario.robot).ok()?;
        let every = self.retain.as_ref().map(|r| r.spec.every_steps);
        let (run, rec) = Self::capture(&scenario, dynamics, every, self.watchdog).ok()?;
        let mut capture = run.stepped(rec);
        // The capture's probe, the base metrics and the recorder read
        // neither M nor the Jacobians of a sample's snapshot.
        capture.simulation_mut().set_sample_matrices(false);
        Some(Ok(Box::new(SteppedScenario {
            capture,
            scenario,
            runner: self,
        })))
    }

    fn retained(&self) -> Option<&RetainSpec> {
        self.retain.as_ref().map(|r| &r.spec)
    }
}

/// A capture of a [`ScenarioRunner`] driven stage by stage.
struct SteppedScenario<'a> {
    capture: SteppedCapture<Option<Recorder>>,
    scenario: Scenario,
    runner: &'a ScenarioRunner<'a>,
}

impl SteppedRun for SteppedScenario<'_> {
    fn simulation(&self) -> &Simulation {
        self.capture.simulation()
    }

    fn simulation_mut(&mut self) -> &mut Simulation {
        self.capture.simulation_mut()
    }

    fn finish_stage(&mut self) -> Result<Progress, SimError> {
        self.capture.finish_stage()
    }

    fn finish(self: Box<Self>, stopped: Option<SimError>) -> RunOutcome {
        let (report, rec) = self.capture.finish(stopped);
        self.runner.with_history(&self.scenario, report.into(), rec.as_ref())
    }
}

/// Hands every sample to `metrics` and every `every`-th (and the last) to `log`.
struct Decimated<'a> {
    metrics: &'a mut BaseMetrics,
    log: Option<&'a mut Recorder>,
    every: usize,
    seen: usize,
    last: usize,
    step: f64,
}

impl Sink for Decimated<'_> {
    fn record(&mut self, s: &Sample<'_>) {
        self.metrics.record(s);
        if let Some(log) = &mut self.log {
            let k = (s.t / self.step).round() as usize;
            if self.seen.is_multiple_of(self.every.max(1)) || k == self.last {
                log.record(s);
            }
        }
        self.seen += 1;
    }
}

/// The metrics any simulation gives, gathered sample by sample.
#[derive(Debug, Default)]
pub struct BaseMetrics {
    start: Option<(Vector3<f64>, UnitQuaternion<f64>, Momentum)>,
    position: f64,
    attitude: f64,
    torque: f64,
    sigma: Option<f64>,
    momentum: f64,
}

impl Sink for BaseMetrics {
    fn record(&mut self, s: &Sample<'_>) {
        let (r0, q0, p0) = *self.start.get_or_insert((s.state.r0(), s.state.attitude(), s.momentum));
        self.position = self.position.max((s.state.r0() - r0).norm());
        self.attitude = self
            .attitude
            .max((s.state.attitude() * q0.inverse()).angle().to_degrees());
        self.torque = s.tau.iter().fold(self.torque, |m, t| m.max(t.abs()));
        self.sigma = s.min_singular_value_below(self.sigma);
        let (lin, ang) = s.state.impulse();
        let relative = |now: Vector3<f64>, start: Vector3<f64>, impulse: Vector3<f64>| {
            let scale = now.norm().max(start.norm()).max(impulse.norm());
            let err = (now - start - impulse).norm();
            if scale > 1e-12 { err / scale } else { err }
        };
        let err = relative(s.momentum.linear, p0.linear, lin).max(relative(s.momentum.angular, p0.angular, ang));
        self.momentum = self.momentum.max(err);
    }
}

impl BaseMetrics {
    /// The metrics so far (none before the first sample).
    pub fn metrics(&self) -> Vec<(String, f64)> {
        if self.start.is_none() {
            return Vec::new();
        }
        let mut m = vec![
            (Metric::MaxBasePositionDev, self.position),
            (Metric::MaxBaseAttitudeDev, self.attitude),
            (Metric::PeakJointTorque, self.torque),
            (Metric::MomentumError, self.momentum),
        ];
        if let Some(s) = self.sigma {
            m.push((Metric::MinSingularValueJh, s));
        }
        m.into_iter().map(|(k, v)| (k.name().to_string(), v)).collect()
    }
}
