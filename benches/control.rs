//! The controller's kernels on the Jh* shape of `robots/two_arm_6dof.yaml`
//! (12 x 12): criterion group `singularity_monitor`, the exact sigma_min
//! along a slowly moving path of matrices (warm, as in a capture, where
//! each evaluation starts from the last one's Weyl bound) and the bound.
//!
//! Run: `cargo bench --bench control`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::runtime::control::singularity::SingularityMonitor;

/// Matrices on the path, evaluated in turn.
const PATH: usize = 64;

/// A 12 x 12 path A0 + k dA (row-major), |dA| ~ 1e-4 |A0|.
fn path() -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let a0: Vec<f64> = (0..144).map(|_| rng.random_range(-1.0..1.0)).collect();
    let da: Vec<f64> = (0..144).map(|_| rng.random_range(-1e-4..1e-4)).collect();
    (0..PATH)
        .map(|k| a0.iter().zip(&da).map(|(a, d)| a + k as f64 * d).collect())
        .collect()
}

fn bench(c: &mut Criterion) {
    let path = path();
    let mut g = c.benchmark_group("singularity_monitor");
    let mut monitor = SingularityMonitor::new(12, 12);
    let mut k = 0;
    g.bench_function("exact_12x12", |b| {
        b.iter(|| {
            k = (k + 1) % PATH;
            black_box(monitor.exact(black_box(&path[k])))
        })
    });
    g.bench_function("lower_bound_12x12", |b| {
        b.iter(|| {
            k = (k + 1) % PATH;
            black_box(monitor.lower_bound(black_box(&path[k])))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
