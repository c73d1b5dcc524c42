//! Throughput of the capture study (`scenarios/capture_study.yaml`: 20 s
//! captures, 1 kHz control, RK4 at 1 ms): the first `RUNS` runs of seed 1
//! per iteration, on 1 and 2 threads, on each backend; and, in the group
//! `capture_study_lanes`, the first `LANE_RUNS` on one thread through the
//! study's executors, one capture at a time against 4 and 8 in lockstep on
//! SIMD lanes (generated backend). Besides criterion's report, prints runs
//! per minute.
//!
//! `cargo bench --bench capture_study`

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use spacearm::backend::{self, Backend};
use spacearm::runtime::RobotDescription;
use spacearm::runtime::study::retain::History;
use spacearm::runtime::study::scenario_runner::ScenarioRunner;
use spacearm::runtime::study::table::{Columns, Row};
use spacearm::runtime::study::{LaneDynamics, LaneKernels, Lockstep, RunCapture, Study, execute, execute_in_lanes};

/// Runs per timed iteration (one per thread and more, so that both threads work).
const RUNS: usize = 4;

/// Runs per timed iteration of the lanes group (every lane of 8 busy).
const LANE_RUNS: usize = 8;

fn runner(study: &Study, b: Backend) -> ScenarioRunner<'_> {
    let dynamics = move |d: &RobotDescription| backend::dynamics(d, b).map_err(|e| e.to_string());
    ScenarioRunner::new(study, Box::new(dynamics)).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs 0..RUNS of seed 1 on `pool`.
fn study_runs(study: &Study, runner: &ScenarioRunner<'_>, pool: &rayon::ThreadPool) {
    pool.install(|| {
        (0..RUNS).into_par_iter().for_each(|k| {
            std::hint::black_box(runner.run(k, &study.sample(1, k)));
        })
    });
}

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/capture_study.yaml");
    let study = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut group = c.benchmark_group("capture_study_4_runs");
    group.sample_size(10).warm_up_time(Duration::from_millis(500));
    for b in [Backend::Generated, Backend::Generic] {
        let runner = runner(&study, b);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let start = Instant::now();
            study_runs(&study, &runner, &pool);
            let per_min = RUNS as f64 * 60.0 / start.elapsed().as_secs_f64();
            eprintln!("{b}, {threads} thread(s): {per_min:.0} captures per minute");
            group.bench_function(format!("{b}/{threads}_threads"), |bench| {
                bench.iter(|| study_runs(&study, &runner, &pool))
            });
        }
    }
    group.finish();
}

/// Runs 0..LANE_RUNS of seed 1 on one thread, one at a time (`None`) or in
/// lockstep on `lanes`, as `spacearm monte-carlo --threads 1` runs them.
fn executed_runs(study: &Study, runner: &ScenarioRunner<'_>, columns: &Columns, lanes: Option<LaneDynamics>) {
    let todo: Vec<usize> = (0..LANE_RUNS).collect();
    let finished = |row: &Row, _: Option<&History>| {
        std::hint::black_box(row);
        Ok(())
    };
    match lanes {
        Some(dynamics) => {
            let workers = Lockstep { threads: 1, dynamics };
            execute_in_lanes(study, 1, runner, columns, &todo, workers, &finished)
        }
        None => execute(study, 1, runner, columns, &todo, 1, &finished),
    }
    .unwrap_or_else(|e| panic!("{e}"));
}

/// The lane functions of the study's robot at 4 and 8 lanes.
fn lane_dynamics(study: &Study) -> [(&'static str, LaneDynamics); 2] {
    let doc = &study.document;
    let robot = doc
        .parse_scenario(&doc.text)
        .unwrap_or_else(|e| panic!("{e}"))
        .robot
        .name;
    let four = spacearm_generated::find_lanes::<4>(&robot).expect("lane functions");
    let eight = spacearm_generated::find_lanes::<8>(&robot).expect("lane functions");
    [
        (
            "4_lanes",
            LaneDynamics::Four(LaneKernels {
                stage: four.stage,
                solve: four.solve_mass_matrix,
                tip_bias: four.tip_bias_accelerations,
            }),
        ),
        (
            "8_lanes",
            LaneDynamics::Eight(LaneKernels {
                stage: eight.stage,
                solve: eight.solve_mass_matrix,
                tip_bias: eight.tip_bias_accelerations,
            }),
        ),
    ]
}

fn bench_lanes(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/capture_study.yaml");
    let study = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let runner = runner(&study, Backend::Generated);
    let columns = Columns {
        parameters: study.columns(),
        metrics: runner.metric_names(),
    };
    let mut group = c.benchmark_group("capture_study_lanes");
    group.sample_size(10).warm_up_time(Duration::from_millis(500));
    let cases = std::iter::once(("1_lane", None)).chain(lane_dynamics(&study).map(|(name, l)| (name, Some(l))));
    for (name, lanes) in cases {
        let start = Instant::now();
        executed_runs(&study, &runner, &columns, lanes);
        let per_min = LANE_RUNS as f64 * 60.0 / start.elapsed().as_secs_f64();
        eprintln!("generated, 1 thread, {name}: {per_min:.0} captures per minute");
        group.bench_function(name, |bench| {
            bench.iter(|| executed_runs(&study, &runner, &columns, lanes))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_lanes);
criterion_main!(benches);
