//! One 1-ms step of the capture of `scenarios/capture.yaml` (two 6-DOF
//! arms, 1 kHz impedance control with its singularity monitor, jets, the
//! tumbling target, compliant grasp and force sensors): one control
//! evaluation plus one RK4 step (four stage evaluations of the dynamics),
//! per backend, without logging. Each timed batch starts from a capture
//! advanced to t = 0.5 s (approach) and runs at most `CHUNK` steps, so
//! that the steps timed are those of a capture, not of a long hold.
//!
//! `cargo bench --bench capture_step`

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use spacearm::backend::{self, Backend};
use spacearm::runtime::scenario::Scenario;
use spacearm::runtime::sim::Simulation;

/// Steps timed per fresh simulation.
const CHUNK: u64 = 5000;

fn simulation(s: &Scenario, b: Backend) -> Simulation {
    let mut sim = s.simulation(backend::dynamics(&s.robot, b).unwrap()).unwrap();
    for _ in 0..500 {
        sim.step(&mut ()).unwrap();
    }
    sim
}

/// Time of `iters` steps, in fresh simulations of at most `CHUNK` steps.
fn steps(s: &Scenario, b: Backend, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(CHUNK);
        let mut sim = simulation(s, b);
        let start = Instant::now();
        for _ in 0..n {
            sim.step(&mut ()).unwrap();
        }
        total += start.elapsed();
        left -= n;
    }
    total
}

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/capture.yaml");
    let s = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let mut group = c.benchmark_group("capture_step");
    group.warm_up_time(Duration::from_millis(500));
    for b in [Backend::Generated, Backend::Generic] {
        group.bench_function(b.to_string(), |bench| bench.iter_custom(|iters| steps(&s, b, iters)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
