//! The generated code equals the generic explicit model, every quantity, on
//! 1,000 random states of every robot built in.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::generated::{GeneratedDynamics, ROBOTS};
use spacearm::runtime::dynamics::kinematics::Pose;
use spacearm::runtime::dynamics::{StageOut, TreeFactorization};
use spacearm::runtime::nalgebra::{DMatrix, DVector, Matrix6};
use spacearm::runtime::{Dynamics, ForwardDynamics, GenericDynamics, Model, RobotDescription, TipJacobian};

const STATES: usize = 1000;
const TOL: f64 = 1e-12;

/// Largest difference relative to the largest magnitude of the reference.
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    rel_err_scaled(a, b, max_abs(b))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(1e-300f64, |m, x| m.max(x.abs()))
}

/// Largest difference relative to `scale`.
fn rel_err_scaled(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn random_state(rng: &mut ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n)
        .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
        .collect();
    let eta = (0..n + 6).map(|_| rng.random_range(-1.0..1.0)).collect();
    (q, eta)
}

struct Outputs {
    m: DMatrix<f64>,
    dm: Vec<DMatrix<f64>>,
    c: DVector<f64>,
    jac: Vec<TipJacobian>,
    poses: Vec<Pose<f64>>,
    acc: Vec<[f64; 6]>,
}

impl Outputs {
    fn new(model: &Model) -> Self {
        let nv = model.nv();
        let zero_pose = Pose {
            rotation: [[0.0; 3]; 3],
            origin: [0.0; 3],
        };
        Outputs {
            m: DMatrix::zeros(nv, nv),
            dm: vec![DMatrix::zeros(nv, nv); model.dof()],
            c: DVector::zeros(nv),
            jac: TipJacobian::for_model(model),
            poses: vec![zero_pose; model.arms.len()],
            acc: vec![[0.0; 6]; model.arms.len()],
        }
    }

    fn fill(&mut self, d: &mut dyn Dynamics, q: &[f64], eta: &[f64]) {
        d.mass_matrix(q, &mut self.m);
        d.mass_matrix_derivatives(q, &mut self.dm);
        d.bias(q, eta, &mut self.c);
        d.tip_jacobians(q, &mut self.jac);
        d.tip_poses(q, &mut self.poses);
        d.tip_bias_accelerations(q, eta, &mut self.acc);
    }

    /// `(quantity, relative error)` of every quantity against `reference`.
    fn compare(&self, reference: &Outputs) -> Vec<(String, f64)> {
        let mut e = vec![
            ("M".to_string(), rel_err(self.m.as_slice(), reference.m.as_slice())),
            ("C".to_string(), rel_err(self.c.as_slice(), reference.c.as_slice())),
        ];
        // dM/dq_k is measured against the size of M, per radian: the derivative
        // of a small term (a light hand's roll) carries the rounding of the
        // large terms of M it is computed from, by either route.
        let m_scale = max_abs(reference.m.as_slice());
        for (k, (a, b)) in self.dm.iter().zip(&reference.dm).enumerate() {
            let scale = max_abs(b.as_slice()).max(m_scale);
            e.push((format!("dM/dq_{k}"), rel_err_scaled(a.as_slice(), b.as_slice(), scale)));
        }
        for (a, (x, y)) in self.jac.iter().zip(&reference.jac).enumerate() {
            e.push((format!("Jb[{a}]"), rel_err(x.base.as_slice(), y.base.as_slice())));
            e.push((format!("Jm[{a}]"), rel_err(x.joints.as_slice(), y.joints.as_slice())));
        }
        for (a, (x, y)) in self.poses.iter().zip(&reference.poses).enumerate() {
            e.push((
                format!("tip rotation[{a}]"),
                rel_err(x.rotation.as_flattened(), y.rotation.as_flattened()),
            ));
            e.push((format!("tip origin[{a}]"), rel_err(&x.origin, &y.origin)));
        }
        for (a, (x, y)) in self.acc.iter().zip(&reference.acc).enumerate() {
            e.push((format!("Jdot eta[{a}]"), rel_err(x, y)));
        }
        e
    }
}

#[test]
fn generated_equals_generic_on_random_states_of_every_robot() {
    assert!(!ROBOTS.is_empty(), "no robot was built in");
    for robot in ROBOTS {
        let desc = RobotDescription::from_yaml(robot.yaml, robot.source).unwrap();
        let model = Model::new(&desc);
        let mut generic = GenericDynamics::new(model.clone());
        let mut generated = GeneratedDynamics::new(&desc).unwrap();
        let (mut a, mut b) = (Outputs::new(&model), Outputs::new(&model));
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut worst: Vec<(String, f64)> = Vec::new();
        for _ in 0..STATES {
            let (q, eta) = random_state(&mut rng, model.dof());
            a.fill(&mut generated, &q, &eta);
            b.fill(&mut generic, &q, &eta);
            let errs = a.compare(&b);
            if worst.is_empty() {
                worst = errs;
            } else {
                for (w, e) in worst.iter_mut().zip(errs) {
                    w.1 = w.1.max(e.1);
                }
            }
        }
        for (what, e) in &worst {
            assert!(*e < TOL, "{}: {what} differs by {e:e} (relative)", robot.name);
        }
    }
}

#[test]
fn generated_forward_dynamics_equals_generic() {
    for robot in ROBOTS {
        let desc = RobotDescription::from_yaml(robot.yaml, robot.source).unwrap();
        let model = Model::new(&desc);
        let mut generic = GenericDynamics::new(model.clone());
        let mut generated = GeneratedDynamics::new(&desc).unwrap();
        let (mut fa, mut fb) = (ForwardDynamics::for_model(&model), ForwardDynamics::for_model(&model));
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut a, mut b) = (DVector::zeros(model.nv()), DVector::zeros(model.nv()));
        for _ in 0..200 {
            let (q, eta) = random_state(&mut rng, model.dof());
            let force: Vec<f64> = (0..model.nv()).map(|_| rng.random_range(-10.0..10.0)).collect();
            assert!(fa.accelerations(&mut generated, &q, &eta, &force, &mut a));
            assert!(fb.accelerations(&mut generic, &q, &eta, &force, &mut b));
            let e = rel_err(a.as_slice(), b.as_slice());
            assert!(e < 1e-10, "{}: eta' differs by {e:e}", robot.name);
            // The fused function (`fa`) against the separate ones: they round
            // apart only where a product fuses with a sum across what the
            // separate functions store.
            let mut parts = vec![0.0; model.nv()];
            let mut fc = ForwardDynamics::for_model(&model);
            assert!(fc.accelerations_in_parts(&mut generated, &q, &eta, &force, &mut parts));
            let e = rel_err(a.as_slice(), &parts);
            assert!(e < 1e-10, "{}: fused and separate eta' differ by {e:e}", robot.name);
        }
    }
}

/// What the impedance controller relies on (`TipJacobian::tip_position`):
/// on both backends, through `stage` (what a simulation reads), every Jb is
/// exactly [1, -[p]x; 0, 1] with p the tip's position in the base frame.
#[test]
fn every_base_jacobian_is_the_transport_to_the_tip_position_on_both_backends() {
    for robot in ROBOTS {
        let desc = RobotDescription::from_yaml(robot.yaml, robot.source).unwrap();
        let model = Model::new(&desc);
        let backends: [Box<dyn Dynamics>; 2] = [
            Box::new(GenericDynamics::new(model.clone())),
            Box::new(GeneratedDynamics::new(&desc).unwrap()),
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for mut d in backends {
            let mut out = Outputs::new(&model);
            let mut factors = TreeFactorization::for_model(&model);
            for _ in 0..100 {
                let (q, eta) = random_state(&mut rng, model.dof());
                d.stage(
                    &q,
                    &eta,
                    &mut StageOut {
                        m: &mut out.m,
                        factors: &mut factors,
                        c: &mut out.c,
                        jacobians: &mut out.jac,
                        tip_poses: &mut out.poses,
                    },
                );
                for (jac, pose) in out.jac.iter().zip(&out.poses) {
                    let p = pose.origin;
                    let skew = [[0.0, p[2], -p[1]], [-p[2], 0.0, p[0]], [p[1], -p[0], 0.0]];
                    let want = Matrix6::from_fn(|i, j| match (i < 3, j < 3) {
                        (true, false) => skew[i][j - 3],
                        (false, true) => 0.0,
                        _ => f64::from(u8::from(i == j)),
                    });
                    assert_eq!(jac.base, want, "{}: Jb", robot.name);
                    assert_eq!(jac.tip_position(), p, "{}", robot.name);
                }
            }
        }
    }
}

#[test]
fn generated_backend_refuses_a_changed_description() {
    let robot = &ROBOTS[0];
    let mut desc = RobotDescription::from_yaml(robot.yaml, robot.source).unwrap();
    desc.base.mass *= 1.01;
    let err = GeneratedDynamics::new(&desc)
        .err()
        .expect("a changed description is refused");
    assert!(err.to_string().contains("differs from"), "{err}");
    desc.name = "not_built_in".into();
    let err = GeneratedDynamics::new(&desc)
        .err()
        .expect("an unknown robot is refused");
    assert!(err.to_string().contains("not in robots/ at build time"), "{err}");
}
