//! The capture run of a scenario with a `target`: the simulation of the
//! scenario, probed for the capture's metrics (`capture::metrics`) at every
//! step whatever the scenario logs. It lives here, above `capture/`, so
//! that the capture modules do not depend on the scenario.

use crate::capture::{CaptureProbe, CaptureReport};
use crate::dynamics::Dynamics;
use crate::scenario::Scenario;
use crate::sim::{Progress, SimError, Simulation, Sink};

/// A capture run set up and ready to go.
pub struct CaptureRun {
    sim: Simulation,
    decimation: usize,
    threshold_deg_s: f64,
}

impl CaptureRun {
    /// Sets up the capture of `scenario` (which must have a target) on
    /// `dynamics`.
    pub fn new(scenario: &Scenario, dynamics: Box<dyn Dynamics>) -> Result<Self, SimError> {
        let Some(capture) = &scenario.capture else {
            return Err(SimError::Setup(format!(
                "{}: the scenario has no `target`: nothing to capture",
                scenario.file
            )));
        };
        let mut every_step = scenario.clone();
        every_step.decimation = 1;
        Ok(CaptureRun {
            sim: every_step.simulation(dynamics)?,
            decimation: scenario.decimation,
            threshold_deg_s: capture.grasp.success_rate.to_degrees(),
        })
    }

    /// Limits the run to `watchdog`'s wall time and steps.
    pub fn set_watchdog(&mut self, watchdog: crate::sim::Watchdog) {
        self.sim.set_watchdog(watchdog);
    }

    /// The simulation (its layout sizes a recorder).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Runs to the end (or until the run stops), handing every
    /// `outputs.decimation`-th step to `log`; the report says how it went.
    pub fn run(&mut self, log: &mut dyn Sink) -> CaptureReport {
        let timing = self.sim.timing();
        let mut probe = CaptureProbe::new(log, self.decimation, timing.step, timing.steps);
        let stopped = self.sim.run(&mut probe).err();
        self.report(&probe, stopped)
    }

    /// The run stage by stage (for lockstep on SIMD lanes), logging to `log`.
    pub fn stepped<L: Sink>(self, log: L) -> SteppedCapture<L> {
        let timing = self.sim.timing();
        SteppedCapture {
            probe: CaptureProbe::new(log, self.decimation, timing.step, timing.steps),
            run: self,
        }
    }

    fn report<L>(&self, probe: &CaptureProbe<L>, stopped: Option<SimError>) -> CaptureReport {
        let fuel = self.sim.base_controller().map(|b| b.metrics());
        let stopped = stopped.map(|e| format!("the run stopped: {e}"));
        probe.report(fuel, stopped, self.threshold_deg_s)
    }
}

/// A capture run driven stage by stage: [`Simulation::begin_stage`], the
/// dynamics stage, [`Simulation::end_stage_force`], the solve,
/// [`SteppedCapture::finish_stage`], until it finishes or
/// fails; then [`SteppedCapture::finish`]. The report is the one
/// [`CaptureRun::run`] gives.
pub struct SteppedCapture<L> {
    run: CaptureRun,
    probe: CaptureProbe<L>,
}

impl<L: Sink> SteppedCapture<L> {
    /// The simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.run.sim
    }

    /// The simulation, to begin a stage and to write its dynamics.
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.run.sim
    }

    /// Completes the current stage, eta' solved (see [`Simulation::finish_stage`]).
    pub fn finish_stage(&mut self) -> Result<Progress, SimError> {
        self.run.sim.finish_stage(&mut self.probe)
    }

    /// The report of the run, `stopped` by an error or not, and its log.
    pub fn finish(self, stopped: Option<SimError>) -> (CaptureReport, L) {
        let report = self.run.report(&self.probe, stopped);
        (report, self.probe.into_log())
    }
}
