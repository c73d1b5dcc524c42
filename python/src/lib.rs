//! `spacearm._spacearm`: the Python bindings of spacearm (PyO3).
//!
//! Thin wrappers over the library functions the CLI runs
//! (`spacearm::cli::json_of`, `simulate_cli::run_scenario`,
//! `study_cli::run_study`), so that Python gets the numbers, files and
//! one-line error messages of the command line. Input errors raise
//! `ValueError`; other failures `RuntimeError`. Simulations and studies run
//! on a worker thread with the GIL released, while the calling thread
//! watches for Ctrl-C (see [`interruptible`]).

mod convert;

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use spacearm::backend::{self, Backend};
use spacearm::cli::monte_carlo::{self as study_cli, Observer};
use spacearm::cli::simulate as simulate_cli;
use spacearm::cli::{CliError, json_of};
use spacearm_runtime::nalgebra::{DMatrix, DVector};
use spacearm_runtime::scenario::Scenario;
use spacearm_runtime::study::{Row, Shard, StudyError};
use spacearm_runtime::{Dynamics, RobotDescription, TipJacobian};

use convert::{json_to_py, matrix, vector};

/// A CLI error as a Python exception: bad input is a `ValueError`.
fn py_err(e: CliError) -> PyErr {
    match e {
        CliError::Input(m) => PyValueError::new_err(m),
        CliError::Failure(m) => PyRuntimeError::new_err(m),
    }
}

/// The backend called `name`; `None` is `default`.
fn parse_backend(name: Option<&str>, default: Backend) -> PyResult<Backend> {
    match name {
        None => Ok(default),
        Some("generic") => Ok(Backend::Generic),
        Some("generated") => Ok(Backend::Generated),
        Some(other) => Err(PyValueError::new_err(format!(
            "backend: '{other}' is not one of generic, generated"
        ))),
    }
}

/// Checks that `values` holds `len` finite numbers (the messages of the
/// CLI's `--q` / `--eta`, named after the Python argument).
fn check_vector(name: &str, values: &[f64], len: usize) -> PyResult<()> {
    if values.len() != len {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {len} values, got {}",
            values.len()
        )));
    }
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(PyValueError::new_err(format!(
            "{name}: value {} ('{}') is not a finite number",
            i + 1,
            values[i]
        ))),
        None => Ok(()),
    }
}

/// A robot description with one dynamics backend.
#[pyclass(module = "spacearm._spacearm", frozen)]
struct Robot {
    /// The robot's name.
    #[pyo3(get)]
    name: String,
    /// Number of joints n.
    #[pyo3(get)]
    dof: usize,
    /// Number of velocities, 6 + n.
    #[pyo3(get)]
    nv: usize,
    /// The arms' names, in joint order.
    #[pyo3(get)]
    arms: Vec<String>,
    /// The backend's name.
    #[pyo3(get)]
    backend: String,
    dynamics: Mutex<Box<dyn Dynamics>>,
}

impl Robot {
    /// Runs `f` on the dynamics after checking q (and eta if given).
    fn with<T>(&self, q: &[f64], eta: Option<&[f64]>, f: impl FnOnce(&mut dyn Dynamics) -> T) -> PyResult<T> {
        check_vector("q", q, self.dof)?;
        if let Some(eta) = eta {
            check_vector("eta", eta, self.nv)?;
        }
        let mut d = self.dynamics.lock().unwrap_or_else(|p| p.into_inner());
        Ok(f(d.as_mut()))
    }
}

#[pymethods]
impl Robot {
    /// Loads a robot description (YAML) for `backend` ("generic": the model
    /// evaluated at run time; "generated": the code generated at build time
    /// for the robots of robots/).
    #[new]
    #[pyo3(signature = (path, backend = "generic"))]
    fn new(path: PathBuf, backend: &str) -> PyResult<Self> {
        let backend = parse_backend(Some(backend), Backend::Generic)?;
        let desc = RobotDescription::from_file(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let dynamics = backend::dynamics(&desc, backend).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let model = dynamics.model();
        Ok(Robot {
            name: model.name.clone(),
            dof: model.dof(),
            nv: model.nv(),
            arms: model.arms.iter().map(|a| a.name.clone()).collect(),
            backend: backend.to_string(),
            dynamics: Mutex::new(dynamics),
        })
    }

    /// Everything `spacearm dynamics` prints, at q (n values) and eta =
    /// [v0, w0, qdot] (6 + n values), zeros where omitted.
    #[pyo3(signature = (q = None, eta = None))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Option<Vec<f64>>,
        eta: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = q.unwrap_or_else(|| vec![0.0; self.dof]);
        let eta = eta.unwrap_or_else(|| vec![0.0; self.nv]);
        let json = self.with(&q, Some(&eta), |d| json_of(d, &q, &eta))?.map_err(py_err)?;
        json_to_py(py, &json, true)
    }

    /// The mass matrix M(q), nv x nv.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.with(&q, None, |d| {
            let mut m = DMatrix::zeros(self.nv, self.nv);
            d.mass_matrix(&q, &mut m);
            m
        })?;
        matrix(py, &m)
    }

    /// The bias C(q, eta), nv values: M eta' + C = [F0; T0; tau].
    fn bias<'py>(&self, py: Python<'py>, q: Vec<f64>, eta: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.with(&q, Some(&eta), |d| {
            let mut c = DVector::zeros(self.nv);
            d.bias(&q, &eta, &mut c);
            c
        })?;
        vector(py, c.as_slice())
    }

    /// Per arm, a dict with `name`, `jacobian_base` Jb (6 x 6) and
    /// `jacobian_joints` Jm (6 x n_arm) of its tip.
    fn tip_jacobians<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let jac = self.with(&q, None, |d| {
            let mut jac = TipJacobian::for_model(d.model());
            d.tip_jacobians(&q, &mut jac);
            jac
        })?;
        self.arms
            .iter()
            .zip(&jac)
            .map(|(name, j)| {
                let arm = PyDict::new(py);
                arm.set_item("name", name)?;
                arm.set_item(
                    "jacobian_base",
                    matrix(py, &DMatrix::from_column_slice(6, 6, j.base.as_slice()))?,
                )?;
                arm.set_item("jacobian_joints", matrix(py, &j.joints)?)?;
                Ok(arm)
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, arms={:?}, backend={:?})",
            self.name, self.dof, self.arms, self.backend
        )
    }
}

/// Raised on the worker thread to end a simulation early.
struct Interrupted;

/// How often the calling thread looks for Ctrl-C while a worker runs.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Runs `work` on a worker thread with the GIL released. Until it ends
/// (which wakes the calling thread), every [`SIGNAL_POLL`] the calling
/// thread runs Python's signal handlers; when
/// one raises (Ctrl-C: `KeyboardInterrupt`), the stop flag handed to `work`
/// is set, the worker is awaited, and the handler's exception is raised.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let (result, signal) = py.detach(|| {
        let caller = std::thread::current();
        std::thread::scope(|s| {
            let worker = s.spawn(|| {
                let value = work(&stop);
                caller.unpark();
                value
            });
            let mut signal = None;
            while !worker.is_finished() {
                std::thread::park_timeout(SIGNAL_POLL);
                if signal.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
            (worker.join(), signal)
        })
    });
    match (signal, result) {
        (Some(e), _) => Err(e),
        (None, Ok(value)) => Ok(value),
        (None, Err(panic)) => Err(PyRuntimeError::new_err(match panic.downcast_ref::<&str>() {
            Some(s) => format!("panic: {s}"),
            None => match panic.downcast_ref::<String>() {
                Some(s) => format!("panic: {s}"),
                None => "panic".to_string(),
            },
        })),
    }
}

/// A table of `spacearm simulate` as {column: array}.
fn table_dict<'py>(py: Python<'py>, table: &spacearm::output::table::Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for name in table.names() {
        dict.set_item(name, vector(py, table.column(name).unwrap_or_default())?)?;
    }
    Ok(dict)
}

/// Runs a scenario like `spacearm simulate` (a capture if it has a target).
///
/// Returns {"state": {column: array}, "timeseries": {column: array},
/// "summary": dict}: the columns of state.csv and timeseries.csv (NaN for an
/// empty cell) and, for a capture, summary.json (else success, completed
/// and reason). `out` also writes the command's files there. `backend`:
/// "generated" (default) or "generic". A run that stops early is no
/// exception: summary["completed"] is False and summary["reason"] says why.
/// Bad input raises ValueError; Ctrl-C stops the run (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (scenario_path, out = None, backend = None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario_path: PathBuf,
    out: Option<PathBuf>,
    backend: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let backend = parse_backend(backend, Backend::Generated)?;
    let scenario = Scenario::from_file(&scenario_path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let finished = interruptible(py, |stop| {
        let mut on_sample = |_t: f64| {
            if stop.load(Ordering::Relaxed) {
                std::panic::resume_unwind(Box::new(Interrupted));
            }
        };
        simulate_cli::run_scenario(&scenario, backend, &mut on_sample)
    })?
    .map_err(py_err)?;
    if let Some(dir) = &out {
        std::fs::create_dir_all(dir).map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", dir.display())))?;
        simulate_cli::write_outputs(dir, &scenario, &finished, true).map_err(py_err)?;
    }
    let (state, timeseries) = finished.tables(&scenario);
    let summary = match &finished.capture {
        Some(report) => report.to_json(),
        None => {
            let mut s =
                serde_json::json!({"success": finished.stopped.is_none(), "completed": finished.stopped.is_none()});
            if let Some(why) = &finished.stopped {
                s["reason"] = why.clone().into();
            }
            s
        }
    };
    let result = PyDict::new(py);
    result.set_item("state", table_dict(py, &state)?)?;
    result.set_item("timeseries", table_dict(py, &timeseries)?)?;
    result.set_item("summary", json_to_py(py, &summary, false)?)?;
    Ok(result)
}

/// Stops a study when the stop flag is set.
struct StopFlag<'a>(&'a AtomicBool);

impl Observer for StopFlag<'_> {
    fn start(&self, _todo: usize, _resumed: usize) {}

    fn finished(&self, _row: &Row) -> Result<(), StudyError> {
        match self.0.load(Ordering::Relaxed) {
            true => Err(StudyError::Other("interrupted".into())),
            false => Ok(()),
        }
    }
}

/// The rows of a study as {column: values}.
fn runs_dict<'py>(
    py: Python<'py>,
    columns: &spacearm_runtime::study::Columns,
    rows: &[Row],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let runs: Vec<i64> = rows.iter().map(|r| r.run as i64).collect();
    dict.set_item("run", numpy::PyArray1::from_vec(py, runs))?;
    for (i, name) in columns.parameters.iter().enumerate() {
        let values: Vec<f64> = rows.iter().map(|r| r.parameters[i]).collect();
        dict.set_item(name, vector(py, &values)?)?;
    }
    let success: Vec<bool> = rows.iter().map(|r| r.success).collect();
    dict.set_item("success", numpy::PyArray1::from_vec(py, success))?;
    dict.set_item("reason", rows.iter().map(|r| r.reason.as_str()).collect::<Vec<_>>())?;
    for (i, name) in columns.metrics.iter().enumerate() {
        let values: Vec<f64> = rows.iter().map(|r| r.metrics[i]).collect();
        dict.set_item(name, vector(py, &values)?)?;
    }
    Ok(dict)
}

/// Runs a Monte-Carlo study like `spacearm monte-carlo`.
///
/// Runs 0..runs-1 with seed `seed` on `threads` threads (default: one per
/// core). Returns {"runs": {column: values}, "summary": dict}: the columns
/// of runs.csv (run: int64, parameters and metrics: float64 with NaN for an
/// empty cell, success: bool, reason: list of str), so that
/// pandas.DataFrame(result["runs"]) works, and summary.json. `out` also
/// writes the command's files there (runs.csv, summary.json, study.json,
/// plots); `resume=True` continues the study in `out`; `shard="i/N"` runs
/// the runs k with k % N == i; `run_timeout` (s) and `max_steps` limit one
/// run. Bad input raises ValueError; Ctrl-C stops the study after the runs
/// under way (KeyboardInterrupt; with `out`, resume=True continues it).
#[pyfunction]
#[pyo3(signature = (study_path, runs, seed, threads = None, out = None, resume = false, shard = None,
    backend = None, run_timeout = None, max_steps = None))]
#[allow(clippy::too_many_arguments)]
fn monte_carlo<'py>(
    py: Python<'py>,
    study_path: PathBuf,
    runs: usize,
    seed: u64,
    threads: Option<usize>,
    out: Option<PathBuf>,
    resume: bool,
    shard: Option<&str>,
    backend: Option<&str>,
    run_timeout: Option<f64>,
    max_steps: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let shard = shard
        .map(Shard::parse)
        .transpose()
        .map_err(|e| PyValueError::new_err(format!("shard: {e}")))?;
    if resume && out.is_none() {
        return Err(PyValueError::new_err(
            "resume: needs out, the folder of the study to continue",
        ));
    }
    if let Some(s) = run_timeout.filter(|s| !(*s > 0.0 && s.is_finite())) {
        return Err(PyValueError::new_err(format!(
            "run_timeout: {s} is not a positive number of seconds"
        )));
    }
    if max_steps == Some(0) {
        return Err(PyValueError::new_err("max_steps: must be at least 1"));
    }
    // Without `out`, the study runs in a temporary folder (and draws no plots).
    let scratch;
    let dir = match &out {
        Some(dir) => dir.clone(),
        None => {
            scratch = tempfile::tempdir().map_err(|e| PyRuntimeError::new_err(format!("temporary folder: {e}")))?;
            scratch.path().to_path_buf()
        }
    };
    let args = study_cli::Args {
        scenario: study_path,
        runs,
        seed,
        threads,
        out: Some(dir),
        backend: parse_backend(backend, Backend::Generated)?,
        shard,
        resume,
        run_timeout,
        max_steps,
        // As on the command line: lanes where they pay (the rows are the same at any lane count).
        lanes: study_cli::LaneCount::Auto,
    };
    let done = interruptible(py, |stop| study_cli::run_study(&args, &StopFlag(stop)))?.map_err(py_err)?;
    if out.is_some() {
        let title = study_cli::plot_title(&done.meta.scenario);
        study_cli::finish_outputs(
            &done.dir,
            &title,
            &done.columns,
            &done.rows,
            &done.summary,
            done.threads,
        )
        .map_err(py_err)?;
    }
    // Python's parser reads the numbers back exactly (serde_json's default one may be 1 ulp off).
    let summary = py.import("json")?.call_method1("loads", (done.summary.to_json(),))?;
    let result = PyDict::new(py);
    result.set_item("runs", runs_dict(py, &done.columns, &done.rows)?)?;
    result.set_item("summary", summary)?;
    Ok(result)
}

/// The native module; `spacearm/__init__.py` re-exports it.
#[pymodule]
fn _spacearm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo, m)?)?;
    Ok(())
}
