//! Dynamics of `robots/two_arm_6dof.yaml` (18 DOF with the base) and
//! `robots/three_arm_mixed.yaml` (a second layout, suffixed
//! `/three_arm_mixed`), one criterion group per quantity, three
//! implementations side by side:
//!
//! - `generated`: the code generated at build time (`spacearm_generated`),
//! - `generic`: the explicit model evaluated at run time (`spacearm_runtime`),
//! - `dynibo`: the peer library dynibo 0.5.3 (floating-base CRBA, RNEA, ABA),
//!   fed the URDF export of the same robot (`spacearm::urdf::to_urdf`) and
//!   loaded with `FloatingRobot` (a six-DOF floating root, the base link).
//!
//! Groups: `mass_matrix` (M; dynibo: CRBA), `mass_matrix_derivatives` (every
//! dM/dq_k; dynibo has no such routine and is left out), `bias` (C; dynibo:
//! `velocity_product_forces`, an RNEA with zero joint and base acceleration),
//! `tip_jacobians` (both arms; dynibo: one `jacobian` call per tip link) and
//! `forward_dynamics` (one evaluation; spacearm: `ForwardDynamics`, i.e. M, C
//! and a Cholesky solve; dynibo: its ABA).
//!
//! Before timing, the bench asserts that dynibo computes the same M, C, tip
//! Jacobians and accelerations as spacearm, at a random state, once the
//! conventions are mapped (base pose = identity, so world axes = base axes):
//!
//! - velocity: spacearm eta = [v0, w0, qdot] (v0 the velocity of the base
//!   origin, w0 the angular velocity, base axes); dynibo [w0, v0, qdot'] with
//!   the same "classical" v0 at the root origin and its joints in its own
//!   order (matched by name). So M_spacearm = P^T M_dynibo P, P a permutation.
//!   Forces map the same way ([F0, T0, tau] against [T0, F0, tau']).
//! - acceleration: spacearm differentiates the base-frame components of v0;
//!   dynibo prescribes and returns the classical acceleration of the root
//!   origin, a0 = v0' + w0 x v0. Hence C_spacearm = P^T C_dynibo + M[:, v0]
//!   (w0 x v0), and from dynibo's ABA v0' = a0 - w0 x v0.
//! - gravity: dynibo's floating ABA is gravity-free inside and only shifts the
//!   returned base linear acceleration by -9.80665 m/s^2 along world z (a
//!   uniform field moves the whole free-flyer alike); the check adds it back.
//!   CRBA, Jacobians and `velocity_product_forces` contain no gravity.
//! - Jacobians: dynibo's rows are [angular; linear at the tip-link origin] and
//!   its columns all 18 generalized velocities; spacearm's Jb (6 x 6) and Jm
//!   (6 x 6) per arm have rows [linear; angular] of the tip origin.
//!
//! Run: `cargo bench --bench dynamics` (about two minutes after the build).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use dynibo::{BaseState, FloatingRobot, Frame, LinkId, Twist};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm_generated::GeneratedDynamics;
use spacearm_runtime::nalgebra::{DMatrix, DVector};
use spacearm_runtime::{Dynamics, ForwardDynamics, GenericDynamics, Model, RobotDescription, TipJacobian};

/// The robots timed, with the suffix of their function names: the first
/// keeps the plain names (`mass_matrix/generated`, ...), the others add
/// their own (`mass_matrix/generated/three_arm_mixed`, ...).
const ROBOTS: [(&str, &str); 2] = [
    ("robots/two_arm_6dof.yaml", ""),
    ("robots/three_arm_mixed.yaml", "three_arm_mixed"),
];
/// States cycled through by every benchmark.
const STATES: usize = 8;
/// dynibo's gravity, m/s^2 along world -z (compiled in, not configurable).
const DYNIBO_GRAVITY: f64 = 9.80665;
/// spacearm index -> dynibo index of the base coordinates.
const BASE_MAP: [usize; 6] = [3, 4, 5, 0, 1, 2];

/// One state in both conventions.
struct State {
    q: Vec<f64>,
    eta: Vec<f64>,
    force: Vec<f64>,
    /// dynibo's joint order.
    q_d: Vec<f64>,
    qdot_d: Vec<f64>,
    force_d: Vec<f64>,
    base_d: BaseState,
}

struct Setup {
    desc: RobotDescription,
    nv: usize,
    /// `map[i]` = dynibo's generalized index of spacearm's index `i`.
    map: Vec<usize>,
    tips: Vec<LinkId>,
    dynibo: FloatingRobot,
    states: Vec<State>,
    /// Keeps the URDF file alive as long as the robot loaded from it.
    _urdf_dir: tempfile::TempDir,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn twist(angular: &[f64], linear: &[f64]) -> Twist {
    let mut t = Twist::zeros();
    for i in 0..3 {
        t.angular[i] = angular[i];
        t.linear[i] = linear[i];
    }
    t
}

impl Setup {
    fn new(robot: &str) -> Self {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(robot);
        let desc = RobotDescription::from_file(&path).expect("valid description");
        let model = Model::new(&desc);
        let (n, nv) = (model.dof(), model.nv());

        let urdf_dir = tempfile::tempdir().expect("temporary directory");
        let urdf = urdf_dir.path().join(format!("{}.urdf", desc.name));
        std::fs::write(&urdf, spacearm::urdf::to_urdf(&desc)).expect("write URDF");
        let dynibo = FloatingRobot::from_urdf(&urdf).expect("dynibo loads the URDF export");
        assert_eq!(dynibo.generalized_count(), nv);

        let mut map = BASE_MAP.to_vec();
        for l in desc.arms.iter().flat_map(|a| &a.links) {
            let name = format!("{}_joint", l.name);
            let d = (0..n)
                .find(|&d| dynibo.joint_name(d).expect("valid index") == name)
                .unwrap_or_else(|| panic!("dynibo has no joint {name}"));
            map.push(6 + d);
        }
        let tips = desc
            .arms
            .iter()
            .map(|a| dynibo.link_id(&format!("{}_tip", a.name)).expect("tip link"))
            .collect();

        let mut rng = ChaCha8Rng::seed_from_u64(0xd1ab_0000);
        let states = (0..STATES)
            .map(|_| {
                let q: Vec<f64> = (0..n)
                    .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
                    .collect();
                let eta: Vec<f64> = (0..nv).map(|_| rng.random_range(-1.0..1.0)).collect();
                let force: Vec<f64> = (0..nv).map(|_| rng.random_range(-10.0..10.0)).collect();
                let (mut q_d, mut qdot_d, mut force_d) = (vec![0.0; n], vec![0.0; n], vec![0.0; nv]);
                for k in 0..n {
                    q_d[map[6 + k] - 6] = q[k];
                    qdot_d[map[6 + k] - 6] = eta[6 + k];
                }
                for i in 0..nv {
                    force_d[map[i]] = force[i];
                }
                let base_d = BaseState::new(Frame::identity(), twist(&eta[3..6], &eta[0..3]), Twist::zeros())
                    .expect("finite base state");
                State {
                    q,
                    eta,
                    force,
                    q_d,
                    qdot_d,
                    force_d,
                    base_d,
                }
            })
            .collect();
        Setup {
            desc,
            nv,
            map,
            tips,
            dynibo,
            states,
            _urdf_dir: urdf_dir,
        }
    }

    fn generated(&self) -> GeneratedDynamics {
        GeneratedDynamics::new(&self.desc).expect("the robots of robots/ are built in")
    }

    fn generic(&self) -> GenericDynamics {
        GenericDynamics::new(Model::new(&self.desc))
    }

    fn model(&self) -> Model {
        Model::new(&self.desc)
    }
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn check(label: &str, err: f64, tol: f64) {
    eprintln!("check {label}: {err:.2e} relative");
    assert!(err < tol, "{label}: {err:.3e} relative (tolerance {tol:.0e})");
}

/// dynibo, generated and generic compute the same quantities at state 0.
fn check_agreement(s: &mut Setup) {
    let (nv, map) = (s.nv, s.map.clone());
    let model = s.model();
    let st = &s.states[0];
    let mut gen_ = s.generated();
    let mut gnc = s.generic();

    // M.
    let mut m = DMatrix::zeros(nv, nv);
    let mut m_gnc = DMatrix::zeros(nv, nv);
    let mut m_d = vec![0.0; nv * nv];
    gen_.mass_matrix(&st.q, &mut m);
    gnc.mass_matrix(&st.q, &mut m_gnc);
    s.dynibo
        .mass_matrix(&st.base_d, &st.q_d, &mut m_d)
        .expect("dynibo CRBA");
    let m_from_d = DMatrix::from_fn(nv, nv, |i, j| m_d[map[i] + map[j] * nv]);
    check("M generated vs generic", rel_err(m.as_slice(), m_gnc.as_slice()), 1e-12);
    check("M dynibo vs spacearm", rel_err(m_from_d.as_slice(), m.as_slice()), 1e-9);

    // C.
    let mut c = DVector::zeros(nv);
    let mut c_gnc = DVector::zeros(nv);
    let mut c_d = vec![0.0; nv];
    gen_.bias(&st.q, &st.eta, &mut c);
    gnc.bias(&st.q, &st.eta, &mut c_gnc);
    s.dynibo
        .velocity_product_forces(&st.base_d, &st.q_d, &st.qdot_d, &mut c_d)
        .expect("dynibo RNEA");
    let wxv = cross([st.eta[3], st.eta[4], st.eta[5]], [st.eta[0], st.eta[1], st.eta[2]]);
    let c_from_d: Vec<f64> = (0..nv)
        .map(|i| c_d[map[i]] + (0..3).map(|j| m[(i, j)] * wxv[j]).sum::<f64>())
        .collect();
    check("C generated vs generic", rel_err(c.as_slice(), c_gnc.as_slice()), 1e-12);
    check("C dynibo vs spacearm", rel_err(&c_from_d, c.as_slice()), 1e-9);

    // Tip Jacobians.
    let mut jac = TipJacobian::for_model(&model);
    let mut jac_gnc = TipJacobian::for_model(&model);
    gen_.tip_jacobians(&st.q, &mut jac);
    gnc.tip_jacobians(&st.q, &mut jac_gnc);
    let mut j_d = vec![0.0; 6 * nv];
    for (a, arm) in model.arms.iter().enumerate() {
        s.dynibo
            .jacobian(&st.base_d, &st.q_d, s.tips[a], &mut j_d)
            .expect("dynibo Jacobian");
        let jb = DMatrix::from_fn(6, 6, |r, c| j_d[BASE_MAP[r] + 6 * map[c]]);
        let jm = DMatrix::from_fn(6, arm.joints.len(), |r, c| {
            j_d[BASE_MAP[r] + 6 * map[6 + arm.joints.start + c]]
        });
        let (gb, gm) = (&jac[a].base, &jac[a].joints);
        check(
            &format!("Jb[{a}] generated vs generic"),
            rel_err(gb.as_slice(), jac_gnc[a].base.as_slice()),
            1e-12,
        );
        check(
            &format!("Jm[{a}] generated vs generic"),
            rel_err(gm.as_slice(), jac_gnc[a].joints.as_slice()),
            1e-12,
        );
        check(
            &format!("Jb[{a}] dynibo vs spacearm"),
            rel_err(jb.as_slice(), gb.as_slice()),
            1e-9,
        );
        check(
            &format!("Jm[{a}] dynibo vs spacearm"),
            rel_err(jm.as_slice(), gm.as_slice()),
            1e-9,
        );
    }

    // Forward dynamics.
    let mut fd = ForwardDynamics::for_model(&model);
    let mut acc = DVector::zeros(nv);
    let mut acc_gnc = DVector::zeros(nv);
    assert!(fd.accelerations(&mut gen_, &st.q, &st.eta, &st.force, &mut acc));
    assert!(fd.accelerations(&mut gnc, &st.q, &st.eta, &st.force, &mut acc_gnc));
    let mut acc_d = vec![0.0; nv];
    s.dynibo
        .forward_dynamics(&st.base_d, &st.q_d, &st.qdot_d, &st.force_d, &[], &mut acc_d)
        .expect("dynibo ABA");
    let mut acc_from_d: Vec<f64> = (0..nv).map(|i| acc_d[map[i]]).collect();
    for r in 0..3 {
        acc_from_d[r] -= wxv[r];
    }
    acc_from_d[2] += DYNIBO_GRAVITY;
    check(
        "eta' generated vs generic",
        rel_err(acc.as_slice(), acc_gnc.as_slice()),
        1e-10,
    );
    check("eta' dynibo vs spacearm", rel_err(&acc_from_d, acc.as_slice()), 1e-9);
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2))
        .sample_size(40)
        // No HTML plots: plotters needs system fonts this machine may lack.
        .without_plots()
}

/// Cycles through the states: `next(&mut i)` is the index of the next one.
#[inline(always)]
fn next(i: &mut usize) -> usize {
    *i = (*i + 1) % STATES;
    *i
}

fn benches(c: &mut Criterion) {
    for (robot, label) in ROBOTS {
        bench_robot(c, robot, label);
    }
}

/// The function name `kind` of a robot with suffix `label`.
fn id(kind: &str, label: &str) -> String {
    if label.is_empty() {
        kind.to_string()
    } else {
        format!("{kind}/{label}")
    }
}

fn bench_robot(c: &mut Criterion, robot: &str, label: &str) {
    let mut s = Setup::new(robot);
    check_agreement(&mut s);
    let nv = s.nv;
    let n = nv - 6;
    let model = s.model();
    let mut gen_ = s.generated();
    let mut gnc = s.generic();
    let Setup {
        states, dynibo, tips, ..
    } = &mut s;
    let states = &*states;
    let tips = &*tips;

    {
        let mut g = c.benchmark_group("mass_matrix");
        let mut m = DMatrix::zeros(nv, nv);
        let mut m_d = vec![0.0; nv * nv];
        let mut i = 0;
        g.bench_function(id("generated", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gen_.mass_matrix(black_box(&st.q), &mut m);
                black_box(&mut m);
            })
        });
        g.bench_function(id("generic", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gnc.mass_matrix(black_box(&st.q), &mut m);
                black_box(&mut m);
            })
        });
        g.bench_function(id("dynibo", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                dynibo
                    .mass_matrix(black_box(&st.base_d), black_box(&st.q_d), &mut m_d)
                    .unwrap();
                black_box(&mut m_d);
            })
        });
        g.finish();
    }

    {
        // dynibo has no mass-matrix derivative routine: spacearm only.
        let mut g = c.benchmark_group("mass_matrix_derivatives");
        let mut dm = vec![DMatrix::zeros(nv, nv); n];
        let mut i = 0;
        g.bench_function(id("generated", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gen_.mass_matrix_derivatives(black_box(&st.q), &mut dm);
                black_box(&mut dm);
            })
        });
        g.bench_function(id("generic", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gnc.mass_matrix_derivatives(black_box(&st.q), &mut dm);
                black_box(&mut dm);
            })
        });
        g.finish();
    }

    {
        let mut g = c.benchmark_group("bias");
        let mut cv = DVector::zeros(nv);
        let mut c_d = vec![0.0; nv];
        let mut i = 0;
        g.bench_function(id("generated", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gen_.bias(black_box(&st.q), black_box(&st.eta), &mut cv);
                black_box(&mut cv);
            })
        });
        g.bench_function(id("generic", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gnc.bias(black_box(&st.q), black_box(&st.eta), &mut cv);
                black_box(&mut cv);
            })
        });
        g.bench_function(id("dynibo", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                dynibo
                    .velocity_product_forces(
                        black_box(&st.base_d),
                        black_box(&st.q_d),
                        black_box(&st.qdot_d),
                        &mut c_d,
                    )
                    .unwrap();
                black_box(&mut c_d);
            })
        });
        g.finish();
    }

    {
        let mut g = c.benchmark_group("tip_jacobians");
        let mut jac = TipJacobian::for_model(&model);
        let mut j_d = vec![vec![0.0; 6 * nv]; tips.len()];
        let mut i = 0;
        g.bench_function(id("generated", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gen_.tip_jacobians(black_box(&st.q), &mut jac);
                black_box(&mut jac);
            })
        });
        g.bench_function(id("generic", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                gnc.tip_jacobians(black_box(&st.q), &mut jac);
                black_box(&mut jac);
            })
        });
        g.bench_function(id("dynibo", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                for (tip, out) in tips.iter().zip(j_d.iter_mut()) {
                    dynibo
                        .jacobian(black_box(&st.base_d), black_box(&st.q_d), *tip, out)
                        .unwrap();
                }
                black_box(&mut j_d);
            })
        });
        g.finish();
    }

    {
        let mut g = c.benchmark_group("forward_dynamics");
        let mut fd = ForwardDynamics::for_model(&model);
        let mut acc = DVector::zeros(nv);
        let mut acc_d = vec![0.0; nv];
        let mut i = 0;
        g.bench_function(id("generated", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                let ok = fd.accelerations(
                    &mut gen_,
                    black_box(&st.q),
                    black_box(&st.eta),
                    black_box(&st.force),
                    &mut acc,
                );
                black_box((ok, &mut acc));
            })
        });
        g.bench_function(id("generic", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                let ok = fd.accelerations(
                    &mut gnc,
                    black_box(&st.q),
                    black_box(&st.eta),
                    black_box(&st.force),
                    &mut acc,
                );
                black_box((ok, &mut acc));
            })
        });
        g.bench_function(id("dynibo", label), |b| {
            b.iter(|| {
                let st = &states[next(&mut i)];
                dynibo
                    .forward_dynamics(
                        black_box(&st.base_d),
                        black_box(&st.q_d),
                        black_box(&st.qdot_d),
                        black_box(&st.force_d),
                        &[],
                        &mut acc_d,
                    )
                    .unwrap();
                black_box(&mut acc_d);
            })
        });
        g.finish();
    }
}

criterion_group! {
    name = dynamics;
    config = config();
    targets = benches
}
criterion_main!(dynamics);
