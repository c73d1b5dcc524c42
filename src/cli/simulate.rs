//! `spacearm simulate`: runs a scenario and writes `state.csv`,
//! `timeseries.csv`, PNG figures and the 3-D replay `replay.html` into a
//! folder, with a progress bar and a summary at the end. A capture (a scenario with a `target`) also
//! writes `summary.json` and the paper's Fig. 6; `--run K --seed S` replays
//! run K of a Monte-Carlo study with seed S (the parameters the study
//! draws for that run).

use std::any::Any;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use spacearm_runtime::capture::target::Handle;
use spacearm_runtime::capture::{CaptureReport, CaptureWorld};
use spacearm_runtime::control::ControlError;
use spacearm_runtime::scenario::{AnalyticResponse, CaptureRun, Rate, Scenario};
use spacearm_runtime::sim::log::{Row, RowLayout};
use spacearm_runtime::sim::{Recorder, Sample, SimError, Sink, StateLayout};
use spacearm_runtime::study;

use super::CliError;
use crate::backend::{self, Backend};
use crate::output::figures::{self, ArmJoints};
use crate::output::replay::Replay;
use crate::output::table::{self, Table};
use crate::output::{Job, run_longest_first};

/// Simulate a scenario (YAML: robot, initial state, controller, loads, and
/// for a capture target, grasp, base control; see docs/simulation.md) and
/// write time series (CSV), plots (PNG), a 3-D replay and, for a capture,
/// summary.json.
///
/// Written into the output folder: state.csv (the state at every logged
/// step), timeseries.csv (tips, wrenches, torques, jets, momentum; a
/// capture adds the target), PNG plots (a capture adds fig6.png and
/// summary.json), and replay.html: a self-contained 3-D replay (base,
/// arms, hands, tip trails, target and handles, jet pulses; play, pause,
/// time slider, speed, orbiting camera) that any browser opens from disk;
/// `replay.html#t=SECONDS` opens it paused at that time.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (with --run and --seed: a Monte-Carlo study file).
    scenario: PathBuf,
    /// Output folder [default: out/<scenario name>/, out/<name>_run<K>_seed<S>/ for a replay].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Which implementation of the dynamics to run.
    #[arg(long, value_enum, default_value_t = Backend::Generated)]
    backend: Backend,
    /// Replay run K of the study in the scenario file (needs --seed).
    #[arg(long, value_name = "K", requires = "seed")]
    run: Option<usize>,
    /// The study's seed for --run.
    #[arg(long, value_name = "S", requires = "run")]
    seed: Option<u64>,
    /// Do not write replay.html (1.6 MB for the 20-s capture, written in about 15 ms).
    #[arg(long)]
    no_replay: bool,
}

/// A sink that records, keeps a capture's handles and reports the time of
/// each sample.
struct Progress<'a> {
    recorder: &'a mut Recorder,
    handles: Vec<Handle>,
    on_sample: &'a mut dyn FnMut(f64),
}

impl<'a> Progress<'a> {
    fn new(recorder: &'a mut Recorder, on_sample: &'a mut dyn FnMut(f64)) -> Self {
        Progress {
            recorder,
            handles: Vec::new(),
            on_sample,
        }
    }
}

impl Sink for Progress<'_> {
    fn record(&mut self, sample: &Sample<'_>) {
        self.recorder.record(sample);
        if self.handles.is_empty()
            && let Some(world) = (sample.environment as &dyn Any).downcast_ref::<CaptureWorld>()
        {
            self.handles = world.handles().to_vec();
        }
        (self.on_sample)(sample.t);
    }
}

fn progress_bar(steps: usize) -> ProgressBar {
    let bar = ProgressBar::new(steps as u64);
    let style = ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps, ETA {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// Setting-up errors are bad input (exit 2); a run that stops is a failure.
fn setup_error(e: SimError) -> CliError {
    match e {
        SimError::Setup(m) | SimError::Control(ControlError::Config(m)) => CliError::Input(m),
        other => CliError::Failure(other.to_string()),
    }
}

/// The scenario to run: the file, or run K of the study in it; with the
/// replayed run's parameters.
fn load(args: &Args) -> Result<(Scenario, Option<study::SampledParameters>), CliError> {
    let input = |e: &dyn std::fmt::Display| CliError::Input(e.to_string());
    let (Some(run), Some(seed)) = (args.run, args.seed) else {
        return Ok((Scenario::from_file(&args.scenario).map_err(|e| input(&e))?, None));
    };
    let replay = study::replay(&args.scenario, seed, run).map_err(|e| input(&e))?;
    let scenario = replay.document.parse_scenario(&replay.text).map_err(|e| input(&e))?;
    Ok((scenario, Some(replay.parameters)))
}

/// What a run leaves.
pub struct Finished {
    recorder: Recorder,
    analytic: Option<AnalyticResponse>,
    /// Why the run stopped before its end ("the run stopped: ...").
    pub stopped: Option<String>,
    /// The capture's metrics (those of `summary.json`), for a capture.
    pub capture: Option<CaptureReport>,
    /// A capture's handles, target frame.
    handles: Vec<Handle>,
}

impl Finished {
    /// The tables of `state.csv` and `timeseries.csv`.
    pub fn tables(&self, scenario: &Scenario) -> (Table, Table) {
        let rec = &self.recorder;
        let mut timeseries = table::timeseries_table(rec, scenario.robot.arms.len(), self.analytic.as_ref());
        if scenario.capture.is_some() {
            table::add_target_columns(&mut timeseries, rec);
        }
        (table::state_table(rec), timeseries)
    }
}

/// The most memory the in-memory log of one simulation may take.
const MAX_LOG_BYTES: usize = 4 << 30;

/// The recorder of `s`'s log, if it fits in [`MAX_LOG_BYTES`].
fn recorder(s: &Scenario, layout: StateLayout) -> Result<Recorder, CliError> {
    let rows = s.steps() / s.decimation + 2;
    let row_bytes = 8 * RowLayout {
        state: layout,
        arms: s.robot.arms.len(),
    }
    .width();
    if rows.saturating_mul(row_bytes) > MAX_LOG_BYTES {
        return Err(CliError::Input(format!(
            "{}: outputs.decimation: logging {rows} rows of {row_bytes} bytes would take more than {} GiB; raise outputs.decimation or shorten the duration",
            s.file,
            MAX_LOG_BYTES >> 30
        )));
    }
    Ok(Recorder::new(layout, s.robot.arms.len(), rows))
}

/// A scenario without a target.
fn simulate_plain(s: &Scenario, backend: Backend, on_sample: &mut dyn FnMut(f64)) -> Result<Finished, CliError> {
    let dynamics = backend::dynamics(&s.robot, backend).map_err(|e| CliError::Input(e.to_string()))?;
    let mut sim = s.simulation(dynamics).map_err(setup_error)?;
    let analytic = s.analytic_response(&sim);
    let mut recorder = recorder(s, sim.layout())?;
    let result = sim.run(&mut Progress::new(&mut recorder, on_sample));
    Ok(Finished {
        recorder,
        analytic,
        stopped: result.err().map(|e| format!("the run stopped: {e}")),
        capture: None,
        handles: Vec::new(),
    })
}

/// A capture: the capture run with its metrics.
fn simulate_capture(s: &Scenario, backend: Backend, on_sample: &mut dyn FnMut(f64)) -> Result<Finished, CliError> {
    let dynamics = backend::dynamics(&s.robot, backend).map_err(|e| CliError::Input(e.to_string()))?;
    let mut run = CaptureRun::new(s, dynamics).map_err(setup_error)?;
    let layout = run.simulation().layout();
    let mut recorder = recorder(s, layout)?;
    let mut progress = Progress::new(&mut recorder, on_sample);
    let report = run.run(&mut progress);
    let handles = progress.handles;
    Ok(Finished {
        recorder,
        analytic: None,
        stopped: (!report.completed).then(|| report.reason.clone().unwrap_or_default()),
        capture: Some(report),
        handles,
    })
}

fn default_dir(s: &Scenario, args: &Args) -> PathBuf {
    let name = match (args.run, args.seed) {
        (Some(k), Some(seed)) => format!("{}_run{k}_seed{seed}", s.name),
        _ => s.name.clone(),
    };
    Path::new("out").join(name)
}

/// Runs `scenario` (a capture if it has a target) on `backend`, calling
/// `on_sample(t)` after each logged sample. A run that stops early is not
/// an error: [`Finished::stopped`] says why.
pub fn run_scenario(
    scenario: &Scenario,
    backend: Backend,
    on_sample: &mut dyn FnMut(f64),
) -> Result<Finished, CliError> {
    match scenario.capture {
        Some(_) => simulate_capture(scenario, backend, on_sample),
        None => simulate_plain(scenario, backend, on_sample),
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    let (scenario, replayed) = load(&args)?;
    let dir = args.out.clone().unwrap_or_else(|| default_dir(&scenario, &args));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Failure(format!("{}: {e}", dir.display())))?;
    let bar = progress_bar(scenario.steps());
    let start = Instant::now();
    let finished = run_scenario(&scenario, args.backend, &mut |t| {
        bar.set_position((t / scenario.step).round() as u64)
    })?;
    let wall = start.elapsed();
    bar.finish_and_clear();
    let files = write_outputs(&dir, &scenario, &finished, !args.no_replay)?;
    let mut text = String::new();
    if let Some(p) = &replayed {
        text += &replay_line(p);
    }
    text += &summary(&scenario, args.backend, &finished, wall, &files);
    print!("{text}");
    match finished.stopped {
        Some(e) => Err(CliError::Failure(format!(
            "{e} (outputs until then are in {})",
            dir.display()
        ))),
        None => Ok(()),
    }
}

/// `replayed run K of seed S: name = value, ...`.
fn replay_line(p: &study::SampledParameters) -> String {
    let values: Vec<_> = p.values().iter().map(|(n, v)| format!("{n} = {v:.6}")).collect();
    format!("replayed run {} of seed {}: {}\n", p.run(), p.seed(), values.join(", "))
}

/// Writes `state.csv`, `timeseries.csv`, `summary.json` (a capture), the
/// figures and, with `replay`, `replay.html` of a finished run into `dir`;
/// returns the files written, in that order. Each file is a job of
/// [`run_longest_first`]: the machine's cores write and draw them at once.
pub fn write_outputs(dir: &Path, scenario: &Scenario, f: &Finished, replay: bool) -> Result<Vec<PathBuf>, CliError> {
    let (state_table, timeseries) = f.tables(scenario);
    let figures = figures::all(&scenario.name, &timeseries, &arm_joints(scenario));
    let mut jobs = vec![
        table_job(dir, "state.csv", &state_table),
        table_job(dir, "timeseries.csv", &timeseries),
    ];
    if let Some(report) = &f.capture {
        jobs.push(Job::new(0, move || write_summary(dir, report)));
    }
    jobs.extend(figures.iter().map(|figure| {
        Job::new(figure.points(), move || {
            figure.draw(dir).map_err(|e| CliError::Failure(e.to_string()))
        })
    }));
    let rec = &f.recorder;
    if replay && !rec.is_empty() {
        let grasp = f.capture.as_ref().and_then(|r| r.time_to_grasp_s);
        let page = move || {
            let page = Replay::new(scenario, rec, &f.handles, grasp);
            page.write(dir).map_err(|e| io(&dir.join("replay.html"), e))
        };
        jobs.push(Job::new(rec.len(), page));
    }
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    run_longest_first(cores, jobs)
        .into_iter()
        .map(|written| written.unwrap_or_else(|_| Err(CliError::Failure("writing the outputs panicked".into()))))
        .collect()
}

/// The job that writes `table` as `dir/name`.
fn table_job<'a>(dir: &'a Path, name: &'static str, table: &'a Table) -> Job<'a, Result<PathBuf, CliError>> {
    Job::new(table.rows() * table.names().len(), move || {
        let path = dir.join(name);
        table.write_csv(&path).map_err(|e| io(&path, e))?;
        Ok(path)
    })
}

/// Writes a capture's `summary.json` into `dir`.
fn write_summary(dir: &Path, report: &CaptureReport) -> Result<PathBuf, CliError> {
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&report.to_json()).map_err(|e| CliError::Failure(e.to_string()))?;
    std::fs::write(&path, text + "\n").map_err(|e| io(&path, e))?;
    Ok(path)
}

/// An error writing `path`.
fn io(path: &Path, e: std::io::Error) -> CliError {
    CliError::Failure(format!("{}: {e}", path.display()))
}

/// The first joint (1-based) and joint count of each arm, for the figures.
fn arm_joints(scenario: &Scenario) -> Vec<ArmJoints> {
    let mut first = 1;
    scenario
        .robot
        .arms
        .iter()
        .map(|a| {
            let j = ArmJoints {
                first,
                count: a.links.len(),
            };
            first += a.links.len();
            j
        })
        .collect()
}

/// `[a, b, c]` with `digits` significant decimals.
fn vec3(v: &[f64], digits: usize) -> String {
    let parts: Vec<_> = v.iter().map(|x| format!("{x:.digits$}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The first lines: what ran, and how fast.
fn header(s: &Scenario, backend: Backend, last: &Row<'_>, wall: Duration) -> String {
    let control = match s.controller.as_ref().map(|c| c.rate) {
        None => "no controller".to_string(),
        Some(Rate::Continuous) => "impedance control, continuous".to_string(),
        Some(Rate::Sampled { hz, .. }) => format!("impedance control at {hz} Hz (zero-order hold)"),
    };
    let base = if s.base_control.is_some() {
        "base jets on"
    } else {
        "free-floating base"
    };
    let steps = (last.t() / s.step).round().max(1.0);
    format!(
        "{}: robot {}, {backend} backend, {control}, {base}, RK4 step {} s\nsimulated {} s in {:.3} s: real-time factor {:.1}, {:.0} ns per step\n",
        s.name,
        s.robot.name,
        s.step,
        last.t(),
        wall.as_secs_f64(),
        last.t() / wall.as_secs_f64().max(1e-12),
        wall.as_secs_f64() * 1e9 / steps
    )
}

/// The end-of-run summary.
fn summary(s: &Scenario, backend: Backend, f: &Finished, wall: Duration, files: &[PathBuf]) -> String {
    let rec = &f.recorder;
    let (Some(first), Some(last)) = (rec.rows().next(), rec.rows().last()) else {
        return "nothing was recorded\n".into();
    };
    let mut out = header(s, backend, &last, wall);
    out += &match &f.capture {
        Some(report) => capture_lines(report),
        None => plain_lines(s, rec, f.analytic.as_ref(), &first, &last),
    };
    let names: Vec<_> = files
        .iter()
        .filter_map(|f| f.file_name())
        .map(|f| f.to_string_lossy().into_owned())
        .collect();
    let dir = files
        .first()
        .and_then(|f| f.parent())
        .map(|d| d.display().to_string())
        .unwrap_or_default();
    out += &format!("wrote {dir}/: {}\n", names.join(", "));
    out
}

/// Tips against the analytic response, base drift, momentum, Jh*.
fn plain_lines(s: &Scenario, rec: &Recorder, analytic: Option<&AnalyticResponse>, first: &Row, last: &Row) -> String {
    let mut out = String::new();
    for arm in 0..s.robot.arms.len() {
        let d = last.deviation(arm);
        out += &format!(
            "tip {}: final deviation {} m, {} rad",
            arm + 1,
            vec3(&d[..3], 5),
            vec3(&d[3..], 5)
        );
        if let Some(a) = analytic {
            let worst = rec
                .rows()
                .flat_map(|r| {
                    (0..6).filter_map(move |i| a[arm][i].as_ref().map(|c| (r.deviation(arm)[i] - c.at(r.t())).abs()))
                })
                .fold(0.0, f64::max);
            out += &format!("; worst error against the analytic response {worst:.2e}");
        }
        out += "\n";
    }
    let (s0, s1) = (first.state(), last.state());
    let attitude = (s1.attitude() * s0.attitude().inverse()).angle();
    out += &format!(
        "base: moved {} m, turned {attitude:.5} rad\n",
        vec3((s1.r0() - s0.r0()).as_slice(), 5)
    );
    let (p0, p1) = (first.momentum(), last.momentum());
    let (impulse, angular_impulse) = s1.impulse();
    let lin_err = (p1.linear - p0.linear - impulse).norm();
    let ang_err = (p1.angular - p0.angular - angular_impulse).norm();
    let scale = p0.linear.norm().max(p1.linear.norm()).max(impulse.norm());
    out += &format!(
        "momentum: linear change {} N s against the external impulse {} N s; bookkeeping error {lin_err:.1e} N s ({:.1e} relative), angular {ang_err:.1e} N m s\n",
        vec3((p1.linear - p0.linear).as_slice(), 4),
        vec3(impulse.as_slice(), 4),
        lin_err / scale.max(1e-300)
    );
    let sigma = rec
        .rows()
        .map(|r| r.min_singular_value())
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    if sigma.is_finite() {
        out += &format!("Jh*: smallest singular value over the run {sigma:.4}\n");
    }
    out
}

/// The capture's metrics (those of summary.json).
fn capture_lines(r: &CaptureReport) -> String {
    let or_none = |x: Option<f64>, unit: &str| x.map_or("-".to_string(), |v| format!("{v:.3} {unit}"));
    let verdict = match &r.reason {
        None => "SUCCESS".to_string(),
        Some(why) => format!("FAILED: {why}"),
    };
    format!(
        "capture: {verdict}\n\
         grasp: both hands closed at {}; the target's rate fell below the threshold {} after it and ends at {:.4} deg/s\n\
         contact: peak force {:.3} N, peak torque {:.3} N m; joints: peak torque {:.2} N m; smallest singular value of Jh* {}\n\
         base: largest deviation {:.2} mm and {:.3} deg, at the end {:.2} mm and {:.3} deg\n\
         jets: {} pulses, impulse {:.3} N s (forces) and {:.3} N m s (torques)\n\
         momentum of robot + target against the thruster impulse: bookkeeping error {:.1e} (relative)\n",
        or_none(r.time_to_grasp_s, "s"),
        or_none(r.rate_settling_time_s, "s"),
        r.final_target_rate_deg_s,
        r.peak_contact_force_n,
        r.peak_contact_torque_nm,
        r.peak_joint_torque_nm,
        r.min_singular_value_jh.map_or("-".to_string(), |v| format!("{v:.4}")),
        r.max_base_position_dev_m * 1e3,
        r.max_base_attitude_dev_deg,
        r.final_base_position_dev_m * 1e3,
        r.final_base_attitude_dev_deg,
        r.thruster_pulses,
        r.thruster_impulse_ns,
        r.thruster_angular_impulse_nms,
        r.momentum_error
    )
}
