//! The generated dynamics of `robots/two_arm_6dof.yaml` over SIMD lanes
//! against the scalar generated code: one criterion group per quantity
//! (`lanes/mass_matrix`, `lanes/bias`, `lanes/forward_dynamics`), one
//! function per lane count:
//!
//! - `1`: the scalar generated function, called once per state,
//! - `4`, `8`: its lane version over `Lanes<4>`, `Lanes<8>`, called once per
//!   4 or 8 states.
//!
//! Every iteration evaluates the same 64 different states (throughput in
//! states per second), so the time per state is the iteration's time / 64
//! and the ratio of two lane counts is their speed-up per core.
//!
//! Run: `cargo bench --bench lanes` (about a minute after the build).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main, measurement::WallTime};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::generated::lanes::{LaneCount, LaneStage, Lanes, SupportedLaneCount};
use spacearm::generated::{LaneFunctions, find};
use spacearm::runtime::{Model, RobotDescription};

/// States per iteration (a multiple of every lane count).
const STATES: usize = 64;

/// The inputs of every state (`T = f64`, one entry per state) or of every
/// batch of states (`T = Lanes<N>`, one entry per N states).
struct Inputs<T> {
    q: Vec<Vec<T>>,
    eta: Vec<Vec<T>>,
    force: Vec<Vec<T>>,
}

impl Inputs<f64> {
    fn random(n: usize, nv: usize) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut draw = |len: usize, scale: f64| -> Vec<Vec<f64>> {
            (0..STATES)
                .map(|_| (0..len).map(|_| rng.random_range(-scale..scale)).collect())
                .collect()
        };
        Inputs {
            q: draw(n, 3.0),
            eta: draw(nv, 1.0),
            force: draw(nv, 20.0),
        }
    }

    /// The same states in batches of `N` lanes.
    fn batched<const N: usize>(&self) -> Inputs<Lanes<N>>
    where
        LaneCount<N>: SupportedLaneCount,
    {
        Inputs {
            q: batches(&self.q),
            eta: batches(&self.eta),
            force: batches(&self.force),
        }
    }
}

/// `batches[b][k]` holds entry `k` of states `b N .. b N + N`.
fn batches<const N: usize>(per_state: &[Vec<f64>]) -> Vec<Vec<Lanes<N>>>
where
    LaneCount<N>: SupportedLaneCount,
{
    per_state
        .chunks_exact(N)
        .map(|chunk| (0..chunk[0].len()).map(|k| Lanes::from_fn(|i| chunk[i][k])).collect())
        .collect()
}

/// Times `f(q, eta, force)` over every entry of `inputs` as function `id`.
fn time<T>(g: &mut BenchmarkGroup<WallTime>, id: &str, inputs: &Inputs<T>, mut f: impl FnMut(&[T], &[T], &[T])) {
    g.bench_function(id, |b| {
        b.iter(|| {
            for ((q, eta), force) in inputs.q.iter().zip(&inputs.eta).zip(&inputs.force) {
                f(black_box(q), black_box(eta), black_box(force));
            }
        })
    });
}

fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(STATES as u64));
    g.measurement_time(Duration::from_secs(4));
    g
}

fn lanes(c: &mut Criterion) {
    let robot = find("two_arm_6dof").expect("two_arm_6dof is built in");
    let model = Model::new(&RobotDescription::from_yaml(robot.yaml, robot.source).expect("built-in description"));
    let (nv, nn) = (model.nv(), model.nv() * model.nv());
    let s1 = Inputs::random(model.dof(), nv);
    let (s4, s8) = (s1.batched::<4>(), s1.batched::<8>());
    let (f1, f4, f8): (_, &LaneFunctions<4>, &LaneFunctions<8>) = (
        &robot.functions,
        robot.lanes().expect("4 lanes"),
        robot.lanes().expect("8 lanes"),
    );
    let (z4, z8) = (Lanes::<4>::splat(0.0), Lanes::<8>::splat(0.0));

    let mut g = group(c, "lanes/mass_matrix");
    let (mut m1, mut m4, mut m8) = (vec![0.0; nn], vec![z4; nn], vec![z8; nn]);
    time(&mut g, "1", &s1, |q, _, _| (f1.mass_matrix)(q, &mut m1));
    time(&mut g, "4", &s4, |q, _, _| (f4.mass_matrix)(q, &mut m4));
    time(&mut g, "8", &s8, |q, _, _| (f8.mass_matrix)(q, &mut m8));
    g.finish();

    let mut g = group(c, "lanes/bias");
    let (mut c1, mut c4, mut c8) = (vec![0.0; nv], vec![z4; nv], vec![z8; nv]);
    time(&mut g, "1", &s1, |q, eta, _| (f1.bias)(q, eta, &mut c1));
    time(&mut g, "4", &s4, |q, eta, _| (f4.bias)(q, eta, &mut c4));
    time(&mut g, "8", &s8, |q, eta, _| (f8.bias)(q, eta, &mut c8));
    g.finish();

    let mut g = group(c, "lanes/forward_dynamics");
    let (mut l1, mut l4, mut l8) = (vec![0.0; nn], vec![z4; nn], vec![z8; nn]);
    time(&mut g, "1", &s1, |q, eta, f| {
        (f1.forward_dynamics)(q, eta, f, &mut l1, &mut c1)
    });
    time(&mut g, "4", &s4, |q, eta, f| {
        (f4.forward_dynamics)(q, eta, f, &mut l4, &mut c4)
    });
    time(&mut g, "8", &s8, |q, eta, f| {
        (f8.forward_dynamics)(q, eta, f, &mut l8, &mut c8)
    });
    g.finish();

    let mut g = group(c, "lanes/stage");
    let mut o1 = spacearm::runtime::snapshot::Snapshot::new(&model);
    let (mut o4, mut o8) = (LaneStage::<4>::for_model(&model), LaneStage::<8>::for_model(&model));
    time(&mut g, "1", &s1, |q, eta, _| (f1.stage)(q, eta, &mut o1.stage_out()));
    time(&mut g, "4", &s4, |q, eta, _| (f4.stage)(q, eta, &mut o4));
    time(&mut g, "8", &s8, |q, eta, _| (f8.stage)(q, eta, &mut o8));
    g.finish();
}

criterion_group!(benches, lanes);
criterion_main!(benches);
