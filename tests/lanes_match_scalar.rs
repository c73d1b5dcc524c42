//! Every lane function of every built-in robot equals its scalar generated
//! function lane by lane, bit for bit, at 4 and 8 lanes: random states that
//! differ per lane, some lanes with angles beyond `trig::FAST_LIMIT` (the
//! `f64::sin_cos` fallback) and, for `stage`, one lane whose M is not
//! positive definite (a NaN angle: its pivots are NaN; NaNs compare equal
//! whatever their payload).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::generated::lanes::{LaneCount, LaneStage, Lanes, SupportedLaneCount};
use spacearm::generated::{GeneratedRobot, LaneFunctions, ROBOTS};
use spacearm::runtime::dynamics::kinematics::Pose;
use spacearm::runtime::dynamics::{StageOut, TreeFactorization};
use spacearm::runtime::nalgebra::{DMatrix, DVector};
use spacearm::runtime::trig::FAST_LIMIT;
use spacearm::runtime::{Model, RobotDescription, TipJacobian};

/// Random batches per robot and lane count.
const BATCHES: usize = 25;

/// The scalar inputs of one lane.
struct State {
    q: Vec<f64>,
    eta: Vec<f64>,
    force: Vec<f64>,
    /// A right-hand side for `solve_mass_matrix`.
    b: Vec<f64>,
}

/// A random state; `far` puts one angle beyond the fast range of the sine.
fn random_state(rng: &mut ChaCha8Rng, model: &Model, far: bool) -> State {
    let (n, nv) = (model.dof(), model.nv());
    let mut q: Vec<f64> = (0..n).map(|_| rng.random_range(-3.5..3.5)).collect();
    if far {
        let k = rng.random_range(0..n);
        q[k] = rng.random_range(1.5..1e4) * FAST_LIMIT * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    }
    let mut values =
        |len: usize, scale: f64| -> Vec<f64> { (0..len).map(|_| rng.random_range(-scale..scale)).collect() };
    State {
        q,
        eta: values(nv, 2.0),
        force: values(nv, 50.0),
        b: values(nv, 10.0),
    }
}

/// The lanes of one quantity of every state, e.g. `pack(states, |s| &s.q)`.
fn pack<const N: usize>(states: &[State], field: impl Fn(&State) -> &[f64]) -> Vec<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    let len = field(&states[0]).len();
    (0..len).map(|k| Lanes::from_fn(|i| field(&states[i])[k])).collect()
}

/// Equal bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Asserts lane `lane` of `lanes` is `scalar`, bit for bit.
fn assert_lane<const N: usize>(what: &str, lanes: &[Lanes<N>], lane: usize, scalar: &[f64])
where
    LaneCount<N>: SupportedLaneCount,
{
    assert_eq!(lanes.len(), scalar.len(), "{what}: length");
    for (k, (l, s)) in lanes.iter().zip(scalar).enumerate() {
        let v = l.lane(lane);
        assert!(
            same(v, *s),
            "{what}[{k}] lane {lane}: {v:e} ({:#x}) != scalar {s:e} ({:#x})",
            v.to_bits(),
            s.to_bits()
        );
    }
}

/// The scalar stage outputs of one state.
struct ScalarStage {
    m: DMatrix<f64>,
    factors: TreeFactorization,
    c: DVector<f64>,
    jacobians: Vec<TipJacobian>,
    poses: Vec<Pose<f64>>,
}

fn scalar_stage(robot: &GeneratedRobot, model: &Model, s: &State) -> ScalarStage {
    let nv = model.nv();
    let zero_pose = Pose {
        rotation: [[0.0; 3]; 3],
        origin: [0.0; 3],
    };
    let mut out = ScalarStage {
        m: DMatrix::zeros(nv, nv),
        factors: TreeFactorization::for_model(model),
        c: DVector::zeros(nv),
        jacobians: TipJacobian::for_model(model),
        poses: vec![zero_pose; model.arms.len()],
    };
    (robot.functions.stage)(
        &s.q,
        &s.eta,
        &mut StageOut {
            m: &mut out.m,
            factors: &mut out.factors,
            c: &mut out.c,
            jacobians: &mut out.jacobians,
            tip_poses: &mut out.poses,
        },
    );
    out
}

fn check_stage<const N: usize>(robot: &GeneratedRobot, lanes: &LaneFunctions<N>, model: &Model, states: &[State])
where
    LaneCount<N>: SupportedLaneCount,
{
    let mut out = LaneStage::<N>::for_model(model);
    (lanes.stage)(&pack(states, |s| &s.q), &pack(states, |s| &s.eta), &mut out);
    let definite = out.positive_definite();
    for (i, s) in states.iter().enumerate() {
        let want = scalar_stage(robot, model, s);
        assert_lane("stage m", &out.m, i, want.m.as_slice());
        assert_lane("stage factors", &out.factors, i, want.factors.factors());
        assert_lane("stage c", &out.c, i, want.c.as_slice());
        for (lj, sj) in out.jacobians.iter().zip(&want.jacobians) {
            assert_lane("stage Jb", &lj.base, i, sj.base.as_slice());
            assert_lane("stage Jm", &lj.joints, i, sj.joints.as_slice());
        }
        for (lp, sp) in out.tip_poses.iter().zip(&want.poses) {
            assert_lane(
                "stage rotation",
                lp.rotation.as_flattened(),
                i,
                sp.rotation.as_flattened(),
            );
            assert_lane("stage origin", &lp.origin, i, &sp.origin);
        }
        assert_eq!(
            definite[i],
            want.factors.is_positive_definite(),
            "stage lane {i}: positive definite"
        );
    }
}

fn check_separate<const N: usize>(robot: &GeneratedRobot, lanes: &LaneFunctions<N>, model: &Model, states: &[State])
where
    LaneCount<N>: SupportedLaneCount,
{
    let (nv, f) = (model.nv(), &robot.functions);
    let (q, eta, force) = (
        pack(states, |s| &s.q),
        pack(states, |s| &s.eta),
        pack(states, |s| &s.force),
    );
    let zero = Lanes::splat(0.0);
    let mut m = vec![zero; nv * nv];
    (lanes.mass_matrix)(&q, &mut m);
    let mut c = vec![zero; nv];
    (lanes.bias)(&q, &eta, &mut c);
    let (mut l_fd, mut acc) = (vec![zero; nv * nv], vec![zero; nv]);
    (lanes.forward_dynamics)(&q, &eta, &force, &mut l_fd, &mut acc);
    let mut l = vec![zero; nv * nv];
    (lanes.factor_mass_matrix)(&m, &mut l);
    let mut x = pack(states, |s| &s.b);
    (lanes.solve_mass_matrix)(&l, &mut x);
    let mut bias_acc = vec![[zero; 6]; model.arms.len()];
    (lanes.tip_bias_accelerations)(&q, &eta, &mut bias_acc);
    for (i, s) in states.iter().enumerate() {
        let mut sm = vec![0.0; nv * nv];
        (f.mass_matrix)(&s.q, &mut sm);
        assert_lane("mass_matrix", &m, i, &sm);
        let mut sc = vec![0.0; nv];
        (f.bias)(&s.q, &s.eta, &mut sc);
        assert_lane("bias", &c, i, &sc);
        let (mut sl_fd, mut sacc) = (vec![0.0; nv * nv], vec![0.0; nv]);
        (f.forward_dynamics)(&s.q, &s.eta, &s.force, &mut sl_fd, &mut sacc);
        assert_lane("forward_dynamics factors", &l_fd, i, &sl_fd);
        assert_lane("forward_dynamics acc", &acc, i, &sacc);
        let mut sl = vec![0.0; nv * nv];
        (f.factor_mass_matrix)(&sm, &mut sl);
        assert_lane("factor_mass_matrix", &l, i, &sl);
        let mut sx = s.b.clone();
        (f.solve_mass_matrix)(&sl, &mut sx);
        assert_lane("solve_mass_matrix", &x, i, &sx);
        let mut sbias = vec![[0.0; 6]; model.arms.len()];
        (f.tip_bias_accelerations)(&s.q, &s.eta, &mut sbias);
        assert_lane(
            "tip_bias_accelerations",
            bias_acc.as_flattened(),
            i,
            sbias.as_flattened(),
        );
    }
}

/// Every lane function of every robot at `N` lanes.
fn check_all<const N: usize>()
where
    LaneCount<N>: SupportedLaneCount,
{
    let mut rng = ChaCha8Rng::seed_from_u64(13 + N as u64);
    for robot in ROBOTS {
        let desc = RobotDescription::from_yaml(robot.yaml, robot.source).expect("built-in description");
        let model = Model::new(&desc);
        let lanes = robot.lanes::<N>().expect("lane functions built in");
        for batch in 0..BATCHES {
            // Lane 1 of every other batch has an angle beyond the fast range.
            let mut states: Vec<State> = (0..N)
                .map(|i| random_state(&mut rng, &model, i == 1 && batch % 2 == 0))
                .collect();
            check_separate(robot, lanes, &model, &states);
            if batch == 0 {
                states[2].q[0] = f64::NAN;
            }
            check_stage(robot, lanes, &model, &states);
        }
    }
}

#[test]
fn four_lanes_equal_the_scalar_functions_bit_for_bit() {
    check_all::<4>();
}

#[test]
fn eight_lanes_equal_the_scalar_functions_bit_for_bit() {
    check_all::<8>();
}

#[test]
fn a_nan_angle_makes_only_its_own_lane_not_positive_definite() {
    let robot = &ROBOTS[0];
    let model = Model::new(&RobotDescription::from_yaml(robot.yaml, robot.source).expect("built-in description"));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut states: Vec<State> = (0..8).map(|_| random_state(&mut rng, &model, false)).collect();
    states[5].q[0] = f64::NAN;
    let mut out = LaneStage::<8>::for_model(&model);
    let lanes = robot.lanes::<8>().expect("lane functions built in");
    (lanes.stage)(&pack(&states, |s| &s.q), &pack(&states, |s| &s.eta), &mut out);
    let want: [bool; 8] = std::array::from_fn(|i| i != 5);
    assert_eq!(out.positive_definite(), want);
}
