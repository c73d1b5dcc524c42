//! What one run gives back, and the interface a study drives.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::lockstep::SteppedRun;
use super::retain::{History, RetainSpec};
use super::sampling::SampledParameters;
use crate::capture::{CaptureReport, Metric};

/// The per-run metrics of a capture (the keys of the capture's `summary.json`),
/// in `runs.csv` order: the names of [`Metric::ALL`].
pub const METRICS: [&str; 10] = {
    let mut names = [""; 10];
    let mut i = 0;
    while i < names.len() {
        names[i] = Metric::ALL[i].name();
        i += 1;
    }
    names
};

/// How one run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// Whether the run met its scenario's success criterion.
    pub success: bool,
    /// Why not (a failed run), or a note.
    pub reason: Option<String>,
    /// (metric, value) pairs; a metric the run did not reach is left out
    /// (or NaN) and shows as an empty cell.
    pub metrics: Vec<(String, f64)>,
    /// The retained samples (`study.retain`), if the runner keeps any.
    pub history: Option<History>,
}

impl RunOutcome {
    /// A successful run.
    pub fn success(metrics: Vec<(String, f64)>) -> Self {
        RunOutcome {
            success: true,
            reason: None,
            metrics,
            history: None,
        }
    }

    /// A failed run, with the metrics it got until it stopped.
    pub fn failure(reason: impl Into<String>, metrics: Vec<(String, f64)>) -> Self {
        RunOutcome {
            success: false,
            reason: Some(reason.into()),
            metrics,
            history: None,
        }
    }

    /// The outcome with the run's retained samples.
    pub fn with_history(mut self, history: Option<History>) -> Self {
        self.history = history;
        self
    }

    /// The value of `name`, if reported.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

impl From<CaptureReport> for RunOutcome {
    /// A capture's row: its verdict and every metric of [`Metric::ALL`].
    fn from(r: CaptureReport) -> Self {
        let metrics = r
            .metrics()
            .into_iter()
            .map(|(m, v)| (m.name().to_string(), v))
            .collect();
        match r.reason {
            None if r.success => RunOutcome::success(metrics),
            reason => RunOutcome::failure(reason.unwrap_or_else(|| "capture failed".into()), metrics),
        }
    }
}

/// Runs one capture (or any scenario) with sampled parameters. `run` must
/// depend on `params` only (which depend on the study's seed and the run
/// index only), so that a study gives the same rows on any number of
/// threads or machines. Implementations need not catch panics: the study
/// records a panicking run as failed with the panic's message.
pub trait RunCapture: Sync {
    /// Runs the scenario with `params` applied.
    fn run(&self, run: usize, params: &SampledParameters) -> RunOutcome;

    /// The metric columns of `runs.csv`, in order.
    fn metric_names(&self) -> Vec<String> {
        METRICS.iter().map(|m| m.to_string()).collect()
    }

    /// What the runner retains of every run (the outcomes' histories).
    fn retained(&self) -> Option<&RetainSpec> {
        None
    }

    /// The run with `params` set up to be driven stage by stage (in
    /// lockstep with others, [`super::lockstep`]), with the outcome `run`
    /// would give; `None` if this runner does not step this run (it is then
    /// run with `run`). `Err`: the run's outcome already.
    fn stepped(&self, _params: &SampledParameters) -> Option<Result<Box<dyn SteppedRun + '_>, RunOutcome>> {
        None
    }
}

/// `runner.run` with panics turned into failed outcomes and metrics checked
/// against the runner's columns.
pub fn run_guarded(runner: &dyn RunCapture, params: &SampledParameters, columns: &[String]) -> RunOutcome {
    let outcome = catch_unwind(AssertUnwindSafe(|| runner.run(params.run(), params)))
        .unwrap_or_else(|payload| panic_failure(&*payload));
    checked(outcome, columns)
}

/// The failed outcome of a run that panicked with `payload`.
pub(super) fn panic_failure(payload: &(dyn std::any::Any + Send)) -> RunOutcome {
    RunOutcome::failure(format!("panic: {}", panic_message(payload)), Vec::new())
}

/// `outcome`, or a failure if it reports a metric not in `columns`.
pub(super) fn checked(outcome: RunOutcome, columns: &[String]) -> RunOutcome {
    match outcome.metrics.iter().find(|(n, _)| !columns.contains(n)) {
        Some((name, _)) => RunOutcome::failure(format!("the runner reported an unknown metric '{name}'"), Vec::new()),
        None => outcome,
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}
