//! `spacearm monte-carlo`: many runs of a scenario with sampled parameters
//! (its `study:` section), in parallel, into `runs.csv` (rows appended as
//! runs finish), `summary.json` and plots; resumable and shardable.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use spacearm_runtime::RobotDescription;
use spacearm_runtime::sim::Watchdog;
use spacearm_runtime::study::output::{self, RUNS, STUDY, SUMMARY};
use spacearm_runtime::study::retain::{self, History};
use spacearm_runtime::study::scenario_runner::ScenarioRunner;
use spacearm_runtime::study::{
    self, Columns, LaneDynamics, LaneKernels, Lockstep, RANDOM_STREAMS, Row, RunCapture, Shard, Study, StudyError,
    StudyMeta, Summary,
};

use super::CliError;
use crate::backend::{self, Backend};
use crate::generated;
use crate::output::{Job, run_longest_first, table};
use crate::study_plots;

/// Run a Monte-Carlo study: the scenario with its `study:` parameters
/// sampled per run (example: scenarios/capture_study.yaml); writes runs.csv, summary.json
/// and plots, and with a `study.retain` section the runs' time histories
/// (retained.parquet, envelopes.png; see docs/simulation.md).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Study file: a scenario with a `study:` section.
    pub scenario: PathBuf,
    /// Runs of the whole study (run indices 0..N).
    #[arg(long)]
    pub runs: usize,
    /// Seed: run k draws its parameters from (seed, k) only.
    #[arg(long)]
    pub seed: u64,
    /// Worker threads [default: one per core].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder [default: out/<scenario name>_monte_carlo/, with shard_<i>_of_<N>/ under it for a shard].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Which implementation of the dynamics to run.
    #[arg(long, value_enum, default_value_t = Backend::Generated)]
    pub backend: Backend,
    /// Run only the i-th of N disjoint slices (the runs k with k % N == i), e.g. one task of a job array (templates: deploy/slurm/, deploy/k8s/); `spacearm merge` combines them.
    #[arg(long, value_name = "i/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Continue the study already in the output folder: keep its rows, run the missing ones.
    /// Refused if the folder holds another study (another scenario, robot, seed, run count,
    /// backend or columns) or was written by a spacearm whose runs draw other random numbers
    /// (`random_streams` in its study.json).
    #[arg(long)]
    pub resume: bool,
    /// Wall-time limit of one run, s (overrides `study.limits.wall_s`); a run past it is a failed row with the reason "timeout".
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub run_timeout: Option<f64>,
    /// Step limit of one run (overrides `study.limits.steps`); reproducible, unlike the wall-time limit.
    #[arg(long, value_name = "STEPS", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
    /// Captures per thread advanced in lockstep on SIMD lanes: auto (the default, with the generated backend when the robot has lane functions: 8 when the build has 512-bit vectors (AVX-512) and the study has at least 8 runs to do per thread, else 4 when it has 256-bit ones (AVX2) and at least 4 runs per thread; else 1), 1 (one at a time), 4 or 8. Every run gives the same row, bit for bit, at any lane count, so the choice changes only the speed (measured figures: README, "Lanes in a study"). Under lanes a run's wall time, for its wall-time limit, is its thread's over the lane count. 4 and 8 need --backend generated; runs that are not captures run one at a time.
    #[arg(long, value_name = "1|4|8|auto", default_value = "auto", value_parser = parse_lanes)]
    pub lanes: LaneCount,
}

/// The `--lanes` of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneCount {
    /// 8 or 4 where lanes pay (see [`Args::lanes`]), else 1.
    Auto,
    /// This many.
    Exactly(usize),
}

fn parse_lanes(s: &str) -> Result<LaneCount, String> {
    match s {
        "auto" => Ok(LaneCount::Auto),
        "1" | "4" | "8" => Ok(LaneCount::Exactly(s.parse().expect("a lane count"))),
        _ => Err(format!("'{s}' is not a lane count: 1, 4, 8 or auto")),
    }
}

/// The f64s one vector register of the build holds: 8 with AVX-512, 4
/// with AVX2 (1: no lanes pay).
const VECTOR_LANES: usize = if cfg!(target_feature = "avx512f") {
    8
} else if cfg!(target_feature = "avx2") {
    4
} else {
    1
};

/// The lanes of `--lanes auto` (1: none): [`VECTOR_LANES`] if the study has
/// that many runs to do per thread (fewer would leave lanes idle), else 4
/// if it has 4 per thread.
fn auto_lanes(runs: usize, threads: usize) -> usize {
    [8, 4]
        .into_iter()
        .find(|&n| n <= VECTOR_LANES && runs >= n * threads)
        .unwrap_or(1)
}

/// The lane functions of the study's robot for `--lanes` and `runs` runs to
/// do on `threads` threads (`None`: one run at a time).
fn lane_dynamics(study: &Study, args: &Args, runs: usize, threads: usize) -> Result<Option<LaneDynamics>, CliError> {
    let doc = &study.document;
    let robot = doc
        .parse_scenario(&doc.text)
        .map_err(|e| CliError::Input(e.to_string()))?
        .robot
        .name;
    let generated = args.backend == Backend::Generated;
    let auto = if generated && generated::find_lanes::<4>(&robot).is_some() {
        auto_lanes(runs, threads)
    } else {
        1
    };
    let lanes = match args.lanes {
        LaneCount::Auto if auto > 1 => auto,
        LaneCount::Auto | LaneCount::Exactly(1) => return Ok(None),
        LaneCount::Exactly(n) if !generated => {
            return Err(CliError::Input(format!(
                "--lanes {n}: lanes need --backend generated (or --lanes 1)"
            )));
        }
        LaneCount::Exactly(n) => n,
    };
    let stages = match lanes {
        4 => generated::find_lanes::<4>(&robot).map(|f| {
            LaneDynamics::Four(LaneKernels {
                stage: f.stage,
                solve: f.solve_mass_matrix,
                tip_bias: f.tip_bias_accelerations,
            })
        }),
        _ => generated::find_lanes::<8>(&robot).map(|f| {
            LaneDynamics::Eight(LaneKernels {
                stage: f.stage,
                solve: f.solve_mass_matrix,
                tip_bias: f.tip_bias_accelerations,
            })
        }),
    };
    stages.map(Some).ok_or_else(|| {
        CliError::Input(format!(
            "--lanes {lanes}: robot '{robot}' of {} has no generated lane functions (use --lanes 1)",
            doc.file
        ))
    })
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!("'{s}' is not a positive number of seconds")),
    }
}

/// Errors of the study machinery: bad input or a failure.
pub(super) fn study_error(e: StudyError) -> CliError {
    match e {
        StudyError::Io { .. } => CliError::Failure(e.to_string()),
        other => CliError::Input(other.to_string()),
    }
}

/// The runner of one study's runs ([`ScenarioRunner`]: a capture where the
/// scenario has a target, else the simulation of `spacearm simulate`).
fn runner<'a>(study: &'a Study, args: &Args) -> Result<Box<dyn RunCapture + 'a>, CliError> {
    let backend = args.backend;
    let dynamics = move |d: &RobotDescription| backend::dynamics(d, backend).map_err(|e| e.to_string());
    let watchdog = Watchdog {
        wall_s: args.run_timeout.or(study.watchdog.wall_s),
        steps: args.max_steps.map(|n| n as usize).or(study.watchdog.steps),
    };
    let runner = ScenarioRunner::new(study, Box::new(dynamics))
        .map_err(study_error)?
        .with_watchdog(watchdog)
        .with_retain(Box::new(table::study_timeseries))
        .map_err(study_error)?;
    Ok(Box::new(runner))
}

fn default_out(study: &Study, path: &Path, shard: Option<Shard>) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    let name = study.document.name().map(str::to_string).unwrap_or(stem);
    let dir = Path::new("out").join(format!("{name}_monte_carlo"));
    match shard {
        Some(s) => dir.join(format!("shard_{}_of_{}", s.index, s.count)),
        None => dir,
    }
}

fn progress_style(done: usize) -> ProgressStyle {
    let template = if done > 0 {
        format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} runs (+{done} before), {{per_sec}}, ETA {{eta}} {{msg}}"
        )
    } else {
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, {per_sec}, ETA {eta} {msg}".to_string()
    };
    ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar())
}

/// How a study reports its progress.
pub trait Observer: Sync {
    /// The study starts `todo` runs; `resumed` were done before.
    fn start(&self, todo: usize, resumed: usize);
    /// A run ended (in any order); an error stops the study (the runs under
    /// way still end and are written).
    fn finished(&self, row: &Row) -> Result<(), StudyError>;
}

/// A finished study: its folder has `runs.csv` (sorted), `summary.json`
/// and `study.json`, but no plots yet.
pub struct StudyRun {
    /// The output folder.
    pub dir: PathBuf,
    /// The columns of `runs.csv`.
    pub columns: Columns,
    /// Every row of the folder (resumed ones too), by run index.
    pub rows: Vec<Row>,
    /// The summary (`summary.json`).
    pub summary: Summary,
    /// The study's description (`study.json`).
    pub meta: StudyMeta,
    /// Worker threads used.
    pub threads: usize,
    /// Runs done by this call.
    pub ran: usize,
    /// Runs that were in the folder before (resumed).
    pub resumed: usize,
    /// Wall time of the runs, s.
    pub wall_s: f64,
}

/// Runs the study of `args` into its output folder (`args.out` or the
/// default one), reporting to `observer`.
pub fn run_study(args: &Args, observer: &dyn Observer) -> Result<StudyRun, CliError> {
    if args.runs == 0 {
        return Err(CliError::Input("--runs: must be at least 1".into()));
    }
    let threads = match args.threads {
        Some(0) => return Err(CliError::Input("--threads: must be at least 1".into())),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let study = Study::from_file(&args.scenario).map_err(study_error)?;
    let runner = runner(&study, args)?;
    let columns = Columns {
        parameters: study.columns(),
        metrics: runner.metric_names(),
    };
    let meta = StudyMeta {
        random_streams: RANDOM_STREAMS,
        scenario: args.scenario.display().to_string(),
        digest: study.digest.clone(),
        seed: args.seed,
        runs: args.runs,
        shard: args.shard,
        backend: args.backend.to_string(),
        columns: columns.header(),
        retain: runner.retained().cloned(),
    };
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&study, &args.scenario, args.shard));
    let prepared = output::prepare(&dir, &meta, args.resume).map_err(study_error)?;
    if prepared.dropped_cut_line {
        eprintln!(
            "note: {} ended in a cut line (an interrupted study); its run is done again",
            dir.join(RUNS).display()
        );
    }
    let todo: Vec<usize> = meta
        .planned()
        .into_iter()
        .filter(|k| !prepared.done.contains(k))
        .collect();
    observer.start(todo.len(), prepared.done.len());
    let finished = |row: &Row, history: Option<&History>| {
        prepared.write(row, history)?;
        observer.finished(row)
    };
    let start = Instant::now();
    match lane_dynamics(&study, args, todo.len(), threads)? {
        Some(dynamics) => {
            let workers = Lockstep { threads, dynamics };
            study::execute_in_lanes(&study, args.seed, &*runner, &columns, &todo, workers, &finished)
        }
        None => study::execute(&study, args.seed, &*runner, &columns, &todo, threads, &finished),
    }
    .map_err(study_error)?;
    let wall_s = start.elapsed().as_secs_f64();
    prepared.sync().map_err(study_error)?;
    let (summary, rows) = output::finish(&dir).map_err(study_error)?;
    Ok(StudyRun {
        dir,
        columns,
        rows,
        summary,
        meta,
        threads,
        ran: todo.len(),
        resumed: prepared.done.len(),
        wall_s,
    })
}

/// The progress bar of `spacearm monte-carlo`.
struct Bar {
    bar: ProgressBar,
    failed: std::sync::atomic::AtomicUsize,
}

impl Observer for Bar {
    fn start(&self, todo: usize, resumed: usize) {
        self.bar.set_length(todo as u64);
        self.bar.set_style(progress_style(resumed));
    }

    fn finished(&self, row: &Row) -> Result<(), StudyError> {
        if !row.success {
            let n = self.failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            self.bar.set_message(format!("{n} failed"));
        }
        self.bar.inc(1);
        Ok(())
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    let bar = Bar {
        bar: ProgressBar::new(0),
        failed: Default::default(),
    };
    let done = run_study(&args, &bar)?;
    bar.bar.finish_and_clear();
    let files = finish_outputs(
        &done.dir,
        &plot_title(&done.meta.scenario),
        &done.columns,
        &done.rows,
        &done.summary,
        done.threads,
    )?;
    let (wall, threads) = (done.wall_s, done.threads);
    let rate = if wall > 0.0 {
        done.ran as f64 / wall * 60.0
    } else {
        f64::INFINITY
    };
    let head = format!(
        "{}: {} runs{} on {threads} thread{}, {} backend, in {wall:.2} s: {rate:.0} runs/min\n",
        done.meta.scenario,
        done.ran,
        if done.resumed == 0 {
            String::new()
        } else {
            format!(" (+{} resumed)", done.resumed)
        },
        if threads == 1 { "" } else { "s" },
        args.backend,
    );
    super::write_output(&(head + &report(&done.summary, &done.dir, &files)), None)
}

/// The plots' title: the study file's stem (the same for a merged study).
pub fn plot_title(scenario: &str) -> String {
    Path::new(scenario)
        .file_stem()
        .map_or_else(|| scenario.to_string(), |s| s.to_string_lossy().into_owned())
}

/// Draws the plots of a finished folder; returns every file of it. The
/// histograms, the success rates and the retained histories (their files
/// and envelopes) are jobs of [`run_longest_first`] on `threads` threads.
pub fn finish_outputs(
    dir: &Path,
    title: &str,
    columns: &Columns,
    rows: &[Row],
    summary: &Summary,
    threads: usize,
) -> Result<Vec<PathBuf>, CliError> {
    let plot = |e: String| CliError::Failure(e);
    let listed = |file: Option<PathBuf>| file.into_iter().collect::<Vec<_>>();
    let histograms = move || {
        study_plots::draw_histograms(dir, title, columns, rows)
            .map(listed)
            .map_err(plot)
    };
    let success = move || {
        study_plots::draw_success(dir, title, columns, rows, summary)
            .map(listed)
            .map_err(plot)
    };
    let retained = move || -> Result<Vec<PathBuf>, CliError> {
        let Some(kept) = output::finish_retained(dir, rows).map_err(study_error)? else {
            return Ok(Vec::new());
        };
        let mut files = [retain::RETAINED, retain::STORE].map(|f| dir.join(f)).to_vec();
        files.extend(study_plots::draw_envelopes(dir, title, &kept, rows).map_err(plot)?);
        Ok(files)
    };
    // The work of each: the values it plots (the retained histories' store
    // holds 8 bytes a value).
    let stored = std::fs::metadata(dir.join(retain::STORE)).map_or(0, |m| m.len() as usize / 8);
    let jobs = vec![
        Job::new(rows.len() * columns.metrics.len(), histograms),
        Job::new(rows.len(), success),
        Job::new(stored, retained),
    ];
    let mut files: Vec<PathBuf> = [RUNS, SUMMARY, STUDY].iter().map(|f| dir.join(f)).collect();
    for written in run_longest_first(threads, jobs) {
        files.extend(written.unwrap_or_else(|_| Err(CliError::Failure("drawing the study's plots panicked".into())))?);
    }
    Ok(files)
}

/// Percent with one decimal.
fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// The end-of-study report.
pub(super) fn report(s: &Summary, dir: &Path, files: &[PathBuf]) -> String {
    let mut out = String::new();
    let [lo, hi] = s.success_rate_wilson_95;
    out += &if s.runs == 0 {
        "success: no runs in this folder\n".to_string()
    } else {
        format!(
            "success: {}/{} = {} (95% Wilson interval {} - {}){}\n",
            s.successes,
            s.runs,
            pct(s.success_rate),
            pct(lo),
            pct(hi),
            if s.runs < s.runs_planned {
                format!(
                    "; {} of {} planned runs missing",
                    s.runs_planned - s.runs,
                    s.runs_planned
                )
            } else {
                String::new()
            }
        )
    };
    for f in s.failures.iter().take(5) {
        out += &format!("  failed {:>5} x {}\n", f.count, f.reason);
    }
    out += &format!(
        "{:<28} {:>6} {:>11} {:>11} {:>11} {:>11}\n",
        "metric", "runs", "p50", "p95", "p99", "max"
    );
    for (name, m) in &s.metrics {
        if m.count > 0 {
            out += &format!(
                "{name:<28} {:>6} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e}\n",
                m.count, m.p50, m.p95, m.p99, m.max
            );
        } else {
            out += &format!("{name:<28} {:>6} (not measured)\n", 0);
        }
    }
    let top: Vec<String> = s
        .influence
        .iter()
        .take(2)
        .map(|i| match i.point_biserial {
            Some(r) => format!("{} (r = {r:.3})", i.parameter),
            None => format!("{} (r undefined)", i.parameter),
        })
        .collect();
    if !top.is_empty() {
        out += &format!("most influential on success: {}\n", top.join(", "));
    }
    for (metric, runs) in &s.worst_runs {
        if let Some(worst) = runs.first() {
            out += &format!(
                "worst by {metric}: run {} ({:.4e}); replay: {}\n",
                worst.run,
                worst.value.unwrap_or(f64::NAN),
                worst.replay
            );
        }
    }
    if let Some(f) = s.failed_runs.first() {
        out += &format!("first failed run: {} ({}); replay: {}\n", f.run, f.reason, f.replay);
    }
    let names: Vec<_> = files
        .iter()
        .filter_map(|f| f.file_name())
        .map(|f| f.to_string_lossy().into_owned())
        .collect();
    out += &format!("wrote {}/: {}\n", dir.display(), names.join(", "));
    out
}

#[cfg(test)]
mod tests {
    use super::{VECTOR_LANES, auto_lanes};

    #[test]
    fn auto_lanes_fill_a_vector_register_without_idle_lanes() {
        for threads in 1..=4 {
            for runs in 0..=40 {
                let n = auto_lanes(runs, threads);
                assert!(
                    [1, 4, 8].contains(&n) && (n == 1 || runs >= n * threads),
                    "{runs} runs, {threads} threads: {n}"
                );
            }
        }
        assert_eq!(auto_lanes(16, 2), VECTOR_LANES);
        assert_eq!(auto_lanes(12, 2), VECTOR_LANES.min(4));
        assert_eq!(auto_lanes(7, 2), 1);
    }
}
