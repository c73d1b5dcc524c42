//! The controller's kernels on the Jh* shape of `robots/two_arm_6dof.yaml`
//! (12 x 12): criterion group `singularity_monitor`, the exact sigma_min
//! along a slowly moving path of matrices (warm, as in a capture, where
//! each evaluation starts from the last one's Weyl bound) and the bound;
//! group `impedance_controller`, one evaluation of the joint torques
//! (deviations, X = Hb^-1 Hbm, Jh*, its solve, tau) at a state of the
//! capture of `scenarios/capture.yaml` on the generated backend; group
//! `reduction_lanes`, the controllers' reduction (Hb = L L^T, X, Jh* and
//! its LU factors) of four states at once on lanes, as a study in lockstep
//! computes it (the capture's state, each lane's M scaled differently).
//!
//! Run: `cargo bench --bench control`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::backend::{self, Backend};
use spacearm::generated::lanes::Lanes;
use spacearm::runtime::control::reduction::Reduction;
use spacearm::runtime::control::singularity::SingularityMonitor;
use spacearm::runtime::control::{ControlInput, ImpedanceController, JointController};
use spacearm::runtime::scenario::Scenario;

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

/// The controller of `scenarios/capture.yaml` at its state after 0.5 s.
fn controller(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/capture.yaml");
    let s = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = s
        .simulation(backend::dynamics(&s.robot, Backend::Generated).unwrap())
        .unwrap();
    for _ in 0..500 {
        sim.step(&mut ()).unwrap();
    }
    let spec = s.controller.as_ref().expect("capture.yaml has a controller");
    let mut ctl = ImpedanceController::new(sim.model(), spec.impedance.clone()).unwrap();
    let wrenches = vec![[0.5, -0.2, 0.1, 0.02, 0.01, -0.03]; sim.model().arms.len()];
    let input = ControlInput {
        t: sim.time(),
        snapshot: sim.snapshot(),
        references: sim.references(),
        tip_wrenches: &wrenches,
        base_wrench: &[1.0, -0.5, 0.2, 0.1, 0.05, -0.02],
    };
    let mut tau = vec![0.0; sim.model().dof()];
    let mut g = c.benchmark_group("impedance_controller");
    g.bench_function("torques_two_arm_6dof", |b| {
        b.iter(|| {
            ctl.torques(black_box(&input), &mut tau).unwrap();
            black_box(&tau);
        })
    });
    g.finish();
    reduction_lanes(c, &ctl, sim.snapshot());
}

/// The reduction of `snapshot` on four lanes (lane l's M scaled by 1 + l/100).
fn reduction_lanes(c: &mut Criterion, ctl: &ImpedanceController, snapshot: &spacearm::runtime::snapshot::Snapshot) {
    let mut lanes = Reduction::<Lanes<4>>::like(ctl.reduction().expect("an impedance controller has one"));
    let m: Vec<Lanes<4>> = snapshot
        .m
        .iter()
        .map(|v| Lanes::from_fn(|l| v * (1.0 + l as f64 / 100.0)))
        .collect();
    let lane = |v: &[f64]| v.iter().map(|x| Lanes::splat(*x)).collect::<Vec<_>>();
    let jacobians: Vec<_> = snapshot
        .jacobians
        .iter()
        .map(|j| (lane(j.base.as_slice()), lane(j.joints.as_slice())))
        .collect();
    let mut g = c.benchmark_group("reduction_lanes");
    g.bench_function("compute_two_arm_6dof_4_lanes", |b| {
        b.iter(|| {
            lanes.compute(
                black_box(&m),
                jacobians.iter().map(|(b, j)| (b.as_slice(), j.as_slice())),
            );
            black_box(lanes.jh());
        })
    });
    g.finish();
}

criterion_group!(benches, bench, controller);
criterion_main!(benches);
