//! The control step on both backends: the fused generated stage equals the
//! separate functions and the generic model; the impedance torques agree on
//! random states of every robot; the singularity policy acts at the right
//! sigma_min(Jh*) when an arm is stretched into a singularity; a logged
//! sample's tip deviations are those of its own instant, whether the
//! controller ran at it or held its torques.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::generated::{GeneratedDynamics, ROBOTS};
use spacearm::runtime::control::{
    ArmImpedance, ControlError, ControlInput, ImpedanceConfig, ImpedanceController, JointController, SingularityAction,
    SingularityPolicy, Task, TipDeviation, TipReference,
};
use spacearm::runtime::nalgebra::{DMatrix, UnitQuaternion, Vector3};
use spacearm::runtime::scenario::{Rate, Scenario};
use spacearm::runtime::sim::{Sample, Sink};
use spacearm::runtime::snapshot::{Snapshot, TipMotion};
use spacearm::runtime::{Dynamics, GenericDynamics, Model, RobotDescription};

fn backends(robot: &spacearm::generated::GeneratedRobot) -> (Model, GeneratedDynamics, GenericDynamics) {
    let desc = RobotDescription::from_yaml(robot.yaml, robot.source).unwrap();
    let model = Model::new(&desc);
    let generated = GeneratedDynamics::new(&desc).unwrap();
    (model.clone(), generated, GenericDynamics::new(model))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(1e-300f64, |m, x| m.max(x.abs()))
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / max_abs(b)
}

fn random_state(rng: &mut ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
    let eta = (0..n + 6).map(|_| rng.random_range(-0.5..0.5)).collect();
    (q, eta)
}

/// Translation only for arms with fewer than six joints, full otherwise.
fn impedance(model: &Model, policy: SingularityPolicy) -> ImpedanceConfig {
    let arms = model
        .arms
        .iter()
        .map(|arm| ArmImpedance {
            mass: [1.0, 1.2, 0.9, 0.5, 0.6, 0.7],
            damping: [10.0, 11.0, 9.0, 3.0, 2.5, 3.5],
            stiffness: [100.0, 90.0, 110.0, 20.0, 25.0, 30.0],
            task: if arm.joints.len() >= 6 {
                Task::Full
            } else {
                Task::Translation
            },
        })
        .collect();
    ImpedanceConfig {
        arms,
        singularity: policy,
    }
}

/// A snapshot with Jdot eta, at a fixed base pose.
fn snapshot(dynamics: &mut dyn Dynamics, q: &[f64], eta: &[f64]) -> Snapshot {
    let mut snap = Snapshot::new(dynamics.model());
    let attitude = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    snap.update(dynamics, &Vector3::new(0.2, -0.1, 0.3), &attitude, q, eta);
    snap.update_bias_accelerations(dynamics, q);
    snap
}

#[test]
fn the_fused_stage_equals_the_separate_functions_and_the_generic_model() {
    for robot in ROBOTS {
        let (model, mut generated, mut generic) = backends(robot);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let (q, eta) = random_state(&mut rng, model.dof());
            let fused = snapshot(&mut generated, &q, &eta);
            let reference = snapshot(&mut generic, &q, &eta);
            let mut m = DMatrix::zeros(model.nv(), model.nv());
            generated.mass_matrix(&q, &mut m);
            assert_eq!(fused.m, m, "{}: M of the fused stage", robot.name);
            let mut c = fused.c.clone();
            generated.bias(&q, &eta, &mut c);
            assert_eq!(fused.c, c, "{}: C of the fused stage", robot.name);
            assert!(fused.positive_definite && reference.positive_definite);
            let rhs: Vec<f64> = (0..model.nv()).map(|_| rng.random_range(-1.0..1.0)).collect();
            let (mut xa, mut xb) = (rhs.clone(), rhs);
            generated.solve_mass_matrix(&fused.factors, &mut xa);
            generic.solve_mass_matrix(&reference.factors, &mut xb);
            for (what, a, b) in [
                ("M", fused.m.as_slice(), reference.m.as_slice()),
                ("C", fused.c.as_slice(), reference.c.as_slice()),
                ("M^-1 b by the factors", &xa[..], &xb[..]),
            ] {
                // The solve carries the conditioning of M.
                let tol = if what == "M^-1 b by the factors" { 1e-10 } else { 1e-12 };
                let e = rel_err(a, b);
                assert!(e < tol, "{}: {what} differs by {e:e}", robot.name);
            }
            for (x, y) in fused.jacobians.iter().zip(&reference.jacobians) {
                assert!(rel_err(x.joints.as_slice(), y.joints.as_slice()) < 1e-12);
                assert!(rel_err(x.base.as_slice(), y.base.as_slice()) < 1e-12);
            }
            for (x, y) in fused.tip_poses.iter().zip(&reference.tip_poses) {
                assert!(rel_err(&x.origin, &y.origin) < 1e-12, "{}: tip origin", robot.name);
            }
        }
    }
}

/// The torques of one evaluation, or the controller's error.
fn torques(
    model: &Model,
    snap: &Snapshot,
    references: &[TipReference],
    wrenches: &[[f64; 6]],
    policy: SingularityPolicy,
) -> Result<Vec<f64>, ControlError> {
    let mut ctl = ImpedanceController::new(model, impedance(model, policy)).expect("valid controller");
    let mut tau = vec![0.0; model.dof()];
    ctl.torques(
        &ControlInput {
            t: 0.0,
            snapshot: snap,
            references,
            tip_wrenches: wrenches,
            base_wrench: &[2.0, -1.0, 0.5, 0.3, -0.2, 0.1],
        },
        &mut tau,
    )?;
    Ok(tau)
}

#[test]
fn impedance_torques_agree_between_backends_on_random_states() {
    let policy = SingularityPolicy {
        threshold: 1e-3,
        action: SingularityAction::Damped { damping: 0.05 },
    };
    for robot in ROBOTS {
        let (model, mut generated, mut generic) = backends(robot);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (mut worst, mut worst_near, mut regular): (f64, f64, usize) = (0.0, 0.0, 0);
        for _ in 0..1000 {
            let (q, eta) = random_state(&mut rng, model.dof());
            let a = snapshot(&mut generated, &q, &eta);
            let b = snapshot(&mut generic, &q, &eta);
            let references: Vec<TipReference> = b
                .tips
                .iter()
                .map(|tip| TipReference {
                    position: tip.position + Vector3::new(0.01, -0.02, 0.005),
                    velocity: Vector3::new(0.01, 0.0, -0.02),
                    angular_velocity: Vector3::new(0.0, 0.02, 0.01),
                    ..TipReference::fixed_at(tip)
                })
                .collect();
            let wrenches: Vec<[f64; 6]> = (0..model.arms.len())
                .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
                .collect();
            let ta = torques(&model, &a, &references, &wrenches, policy).expect("generated");
            let tb = torques(&model, &b, &references, &wrenches, policy).expect("generic");
            let mut ctl = ImpedanceController::new(&model, impedance(&model, policy)).unwrap();
            let mut tau = tb.clone();
            let input = ControlInput {
                t: 0.0,
                snapshot: &b,
                references: &references,
                tip_wrenches: &wrenches,
                base_wrench: &[0.0; 6],
            };
            ctl.torques(&input, &mut tau).expect("generic");
            let sigma = ctl.min_singular_value().expect("an impedance controller has sigma");
            let e = rel_err(&ta, &tb);
            if sigma >= 10.0 * policy.threshold {
                regular += 1;
                worst = worst.max(e);
            } else {
                worst_near = worst_near.max(e);
            }
        }
        // Regular states (sigma_min(Jh*) >= 10 eps): 1e-10. Closer to the
        // singularity the torques amplify rounding by about cond(Jh*)^2
        // (damped least squares: the damping depends on sigma itself).
        assert!(regular >= 800, "{}: only {regular} regular states", robot.name);
        assert!(worst < 1e-10, "{}: torques differ by {worst:e} (relative)", robot.name);
        assert!(
            worst_near < 1e-7,
            "{}: near-singular torques differ by {worst_near:e}",
            robot.name
        );
    }
}

/// sigma_min(Jh*), Jh* = Jm - Jb Hb^-1 Hbm, by nalgebra's dense algebra and SVD.
fn reference_sigma(model: &Model, snap: &Snapshot, tasks: &[Task]) -> f64 {
    let n = model.dof();
    let k: usize = tasks.iter().map(|t| t.dim()).sum();
    let (mut jb, mut jm) = (DMatrix::zeros(k, 6), DMatrix::zeros(k, n));
    let mut row = 0;
    for ((arm, jac), task) in model.arms.iter().zip(&snap.jacobians).zip(tasks) {
        for i in 0..task.dim() {
            for c in 0..6 {
                jb[(row, c)] = jac.base[(i, c)];
            }
            for (c, j) in arm.joints.clone().enumerate() {
                jm[(row, j)] = jac.joints[(i, c)];
            }
            row += 1;
        }
    }
    let hb = snap.m.view((0, 0), (6, 6)).into_owned();
    let hbm = snap.m.view((0, 6), (6, n)).into_owned();
    let x = hb.try_inverse().expect("Hb is invertible") * hbm;
    (jm - jb * x).svd(false, false).singular_values.min()
}

/// Stretches the elbow of the first arm of `two_arm_6dof` from its bent
/// start to -pi/2 (forearm in line with the upper arm, a singularity of Jh*) and checks that the stop policy
/// fires at the first configuration whose sigma_min (by SVD) is below the
/// threshold, with that sigma, and that the damped policy applies the
/// damping of its formula there.
#[test]
fn the_singularity_policy_acts_at_the_threshold_on_a_stretched_arm() {
    let robot = ROBOTS.iter().find(|r| r.name == "two_arm_6dof").expect("built in");
    let (model, mut generated, mut generic) = backends(robot);
    let tasks = vec![Task::Full; model.arms.len()];
    let elbow = model.arms[0].joints.start + 2;
    let q0 = vec![
        0.0, -1.0216, 0.5108, 0.0, 0.5108, 0.0, 0.0, -1.0216, 0.5108, 0.0, 0.5108, 0.0,
    ];
    let eta = vec![0.0; model.nv()];
    let path = |s: f64| {
        let mut q = q0.clone();
        q[elbow] = 0.5108 + s * (-std::f64::consts::FRAC_PI_2 - 0.5108);
        q
    };
    let steps = 2000;
    let sigmas: Vec<f64> = (0..=steps)
        .map(|i| {
            reference_sigma(
                &model,
                &snapshot(&mut generic, &path(i as f64 / steps as f64), &eta),
                &tasks,
            )
        })
        .collect();
    let threshold = 0.05;
    assert!(
        sigmas[0] > 5.0 * threshold && sigmas[steps] < 0.5 * threshold,
        "{} .. {}",
        sigmas[0],
        sigmas[steps]
    );
    let crossing = sigmas
        .iter()
        .position(|&s| s < threshold)
        .expect("the path crosses the threshold");
    for dynamics in [&mut generated as &mut dyn Dynamics, &mut generic] {
        let name = dynamics.backend_name();
        let stop = SingularityPolicy {
            threshold,
            action: SingularityAction::Stop,
        };
        let mut ctl = ImpedanceController::new(&model, impedance(&model, stop)).unwrap();
        let mut tau = vec![0.0; model.dof()];
        let mut fired = None;
        for i in 0..=steps {
            let snap = snapshot(dynamics, &path(i as f64 / steps as f64), &eta);
            let references: Vec<_> = snap.tips.iter().map(TipReference::fixed_at).collect();
            let input = ControlInput {
                t: i as f64,
                snapshot: &snap,
                references: &references,
                tip_wrenches: &vec![[0.0; 6]; model.arms.len()],
                base_wrench: &[0.0; 6],
            };
            match ctl.torques(&input, &mut tau) {
                Ok(()) => {}
                Err(ControlError::Singular { sigma, .. }) => {
                    fired = Some((i, sigma));
                    break;
                }
                Err(e) => panic!("{name}: {e}"),
            }
        }
        let (i, sigma) = fired.unwrap_or_else(|| panic!("{name}: the stop policy never fired"));
        assert_eq!(i, crossing, "{name}: fired at step {i}, sigma crosses at {crossing}");
        assert!(
            (sigma - sigmas[i]).abs() < 1e-9 * sigmas[i],
            "{name}: sigma {sigma} vs SVD {}",
            sigmas[i]
        );
        // The damped policy at the crossing: l = l_max sqrt(1 - (sigma/eps)^2).
        let damped = SingularityPolicy {
            threshold,
            action: SingularityAction::Damped { damping: 0.05 },
        };
        let mut ctl = ImpedanceController::new(&model, impedance(&model, damped)).unwrap();
        let snap = snapshot(dynamics, &path(crossing as f64 / steps as f64), &eta);
        let references: Vec<_> = snap.tips.iter().map(TipReference::fixed_at).collect();
        let input = ControlInput {
            t: 0.0,
            snapshot: &snap,
            references: &references,
            tip_wrenches: &vec![[0.0; 6]; model.arms.len()],
            base_wrench: &[0.0; 6],
        };
        ctl.torques(&input, &mut tau).expect("damped least squares");
        let want = 0.05 * (1.0 - (sigmas[crossing] / threshold).powi(2)).sqrt();
        assert!(
            (ctl.damping() - want).abs() < 1e-9 * want,
            "{name}: damping {}",
            ctl.damping()
        );
        assert!((ctl.min_singular_value().unwrap() - sigmas[crossing]).abs() < 1e-9 * sigmas[crossing]);
    }
}

/// The deviations and tips of every logged sample.
#[derive(Default)]
struct Deviations(Vec<(Vec<TipDeviation>, Vec<TipMotion>)>);

impl Sink for Deviations {
    fn record(&mut self, s: &Sample<'_>) {
        self.0.push((s.deviations.to_vec(), s.snapshot.tips.clone()));
    }
}

/// The capture (its references follow the target at each control instant)
/// with the controller at a quarter of the step rate and every step logged:
/// each logged deviation must be TipDeviation::new of that instant's
/// reference and tip, bit for bit, both where the controller ran (the
/// simulator reuses the controller's) and where it held (computed afresh).
#[test]
fn logged_tip_deviations_are_those_of_their_instant_with_and_without_a_control_evaluation() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/capture.yaml");
    let mut scenario = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let every = 4;
    let controller = scenario.controller.as_mut().expect("the capture has a controller");
    controller.rate = Rate::Sampled {
        hz: 1.0 / (every as f64 * scenario.step),
        every,
    };
    scenario.decimation = 1;
    let arms = scenario.robot.arms.len();
    let mut sim = scenario
        .simulation(Box::new(GeneratedDynamics::new(&scenario.robot).unwrap()))
        .unwrap();
    let mut changed = 0;
    let mut previous: Vec<TipReference> = sim.references().to_vec();
    for k in 0..1200 {
        let mut sink = Deviations::default();
        sim.step(&mut sink).unwrap();
        let [(deviations, tips)] = &sink.0[..] else {
            panic!("step {k}: one sample per step, got {}", sink.0.len());
        };
        for a in 0..arms {
            let want = TipDeviation::new(&sim.references()[a], &tips[a]);
            assert_eq!(deviations[a], want, "step {k}, arm {a}");
        }
        changed += usize::from(sim.references() != &previous[..]);
        previous = sim.references().to_vec();
    }
    // They follow the target at each control instant until the grasp (~0.7 s).
    assert!(changed > 100, "the references moved at only {changed} steps");
}
