//! The multi-arm impedance controller of SPEC section 3 (paper eqs. 31-38).
//!
//! Each tip m is to behave in inertial space as
//!
//! ```text
//! Mi z'' + Di z' + Ki z = Fh,   z = [x_h - x_ref; phi],   phi = log(R_h R_ref^T)
//! ```
//!
//! with Mi, Di, Ki diagonal, Fh = [f; n] the measured tip wrench (inertial
//! components, at the tip-frame origin) and phi the rotation vector of the
//! error rotation R_e = R_h R_ref^T (inertial components). The law is exact in
//! these coordinates: phi'' = Mi^-1 (n - Di phi' - Ki phi) holds for every
//! component, not only to first order (see [`super::rotation`] for
//! phi' = Jl^-1(phi) w_e and phi'').
//!
//! # From impedance to torques
//!
//! 1. Desired inertial tip accelerations a_d = [a; alpha]:
//!    a = a_ref + z''_p and, with w_e = w_h - R_e w_ref the error rotation's
//!    angular velocity,
//!    alpha = Jl(phi) (phi''_d - (d/dt Jl^-1) w_e) + w_e x (R_e w_ref) + R_e alpha_ref.
//! 2. The tips' inertial accelerations are x_h'' = Rbar (W J eta + Jdot eta + J eta')
//!    (Rbar = blockdiag(R0), W = blockdiag([w0]x)), so the base-frame task is
//!    J eta' = b, b = Rbar^T a_d - W J eta - Jdot eta (rows of the task only).
//! 3. Partition M = [Hb Hbm; Hbm^T Hm], C = [cb; cm], and let X = Hb^-1 Hbm.
//!    The base rows of M eta' + C = [Fb; tau] + J^T Fh_b give
//!    xb'' = Hb^-1 (u - Hbm q''), u = Fb + Jb^T Fh_b - cb, hence
//!    J eta' = Jb Hb^-1 u + Jh* q'' with Jh* = Jm - Jb X (the paper's
//!    generalized Jacobian). So Jh* q'' = r, r = b - Jb Hb^-1 u.
//! 4. The joint rows then give the torque: with H* = Hm - Hbm^T X,
//!    tau = H* q'' + cm - Jm^T Fh_b + X^T u,
//!    which is eq. (38) tau = H* q'' + c* - Jb* Fb - Jh*^T Fh with
//!    c* = cm - X^T cb, Jb* = -X^T.
//!
//! Fb is the actual base actuator (thruster) wrench, fed forward; Fh_b the
//! measured tip wrenches in base-frame components.
//!
//! # Solving Jh* q'' = r
//!
//! Jh* has one row per task coordinate (6 per arm, 3 for a translation-only
//! arm) and one column per joint; every arm needs at least as many joints as
//! task rows. Square: Gaussian elimination with partial pivoting. More joints than rows:
//! minimum-norm joint accelerations q'' = Jh*^T (Jh* Jh*^T)^-1 r (the
//! self-motion is left free). The policy acts on the smallest singular value
//! sigma of Jh* ([`super::singularity`]: a rigorous lower bound at every
//! evaluation, the exact value only when the bound is below the threshold,
//! and on demand for logging). Below the scenario's threshold eps the
//! controller either stops with an error, or switches to damped least
//! squares q'' = Jh*^T (Jh* Jh*^T + l^2 I)^-1 r with the variable damping
//! l^2 = l_max^2 (1 - (sigma/eps)^2) (Nakamura & Hanafusa
//! 1986; Chiaverini 1997), continuous at sigma = eps.

use std::cell::{Cell, RefCell};
use std::ops::Range;

use nalgebra::{Matrix3, Vector3, Vector6};

use super::linalg;
use super::reduction::{Failures, LaneReduction, Reduction};
use super::rotation::{left_jacobian, left_jacobian_inverse, left_jacobian_inverse_rate, rotation_vector};
use super::singularity::SingularityMonitor;
use super::tail::{self, TailInput, TailScratch};
use super::{ControlError, ControlInput, JointController, PendingTail, TipReference};
use crate::model::Model;
use crate::snapshot::TipMotion;

/// Which tip coordinates an arm's impedance acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// Position and orientation (6 rows).
    Full,
    /// Position only (3 rows); orientation is left free.
    Translation,
}

impl Task {
    /// Number of task rows.
    pub fn dim(self) -> usize {
        match self {
            Task::Full => 6,
            Task::Translation => 3,
        }
    }
}

/// Diagonal impedance of one tip, `[x, y, z, rx, ry, rz]` (inertial axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmImpedance {
    /// Mi, kg and kg m^2 (> 0).
    pub mass: [f64; 6],
    /// Di, N s/m and N m s/rad (>= 0).
    pub damping: [f64; 6],
    /// Ki, N/m and N m/rad (>= 0).
    pub stiffness: [f64; 6],
    /// Which coordinates are controlled.
    pub task: Task,
}

/// What to do when Jh* is nearly singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SingularityAction {
    /// Stop with [`ControlError::Singular`].
    Stop,
    /// Damped least squares with maximum damping `damping` (> 0).
    Damped {
        /// l_max.
        damping: f64,
    },
}

/// Near-singularity detection and handling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityPolicy {
    /// Smallest singular value of Jh* below which `action` applies.
    pub threshold: f64,
    /// The action.
    pub action: SingularityAction,
}

/// The impedance controller's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpedanceConfig {
    /// One entry per arm of the robot, in file order.
    pub arms: Vec<ArmImpedance>,
    /// Singularity handling.
    pub singularity: SingularityPolicy,
}

/// A tip's deviation from its impedance reference, inertial components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipDeviation {
    /// x_h - x_ref, m.
    pub position: Vector3<f64>,
    /// phi = log(R_h R_ref^T), rad.
    pub rotation: Vector3<f64>,
    /// x_h' - x_ref', m/s.
    pub velocity: Vector3<f64>,
    /// phi', rad/s.
    pub rotation_rate: Vector3<f64>,
    /// w_e = w_h - R_e w_ref, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// R_e = R_h R_ref^T.
    pub error_rotation: Matrix3<f64>,
}

impl TipDeviation {
    /// The deviation of `tip` from `reference`.
    pub fn new(reference: &TipReference, tip: &TipMotion) -> Self {
        let error_rotation = tip.rotation * reference.rotation.transpose();
        let phi = rotation_vector(&error_rotation);
        let angular_velocity = tip.angular_velocity - error_rotation * reference.angular_velocity;
        TipDeviation {
            position: tip.position - reference.position,
            rotation: phi,
            velocity: tip.velocity - reference.velocity,
            rotation_rate: left_jacobian_inverse(&phi) * angular_velocity,
            angular_velocity,
            error_rotation,
        }
    }

    /// z = [x_h - x_ref; phi].
    pub fn coordinates(&self) -> [f64; 6] {
        let (p, r) = (self.position, self.rotation);
        [p.x, p.y, p.z, r.x, r.y, r.z]
    }

    /// z' = [x_h' - x_ref'; phi'].
    pub fn rates(&self) -> [f64; 6] {
        let (v, r) = (self.velocity, self.rotation_rate);
        [v.x, v.y, v.z, r.x, r.y, r.z]
    }
}

/// Preallocated matrices of one control evaluation (row-major).
#[derive(Debug, Clone)]
struct Workspace {
    /// Hb = L L^T, X = Hb^-1 Hbm, Jh* and its factors.
    reduction: Reduction<f64>,
    /// Where `reduction` came from for the next evaluation.
    supply: Supply,
    /// J^T Fh_b, q'' and Hb^-1 u.
    tail: TailScratch<f64>,
    /// The elimination of a square Jh* met a zero pivot.
    elimination_failed: bool,
    /// b, then r; k.
    r: Vec<f64>,
    /// Measured tip wrenches, base-frame components.
    fh_b: Vec<[f64; 6]>,
    /// Desired inertial tip accelerations a_d.
    accel: Vec<Vector6<f64>>,
    /// The tips' deviations from their references.
    deviations: Vec<TipDeviation>,
    /// Cholesky factor of Jh* Jh*^T (+ l^2 I), k x k.
    y: Vec<f64>,
}

/// Where the reduction of an evaluation comes from
/// ([`JointController::supply_reduction`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum Supply {
    /// The evaluation computes it.
    #[default]
    None,
    /// Supplied whole, with what failed and the policy's decision on it.
    Whole(Failures, Option<Decision>),
    /// Only Jh* was supplied: the policy found Jh* square, regular and
    /// undamped, and the caller evaluates the tail on lanes.
    Tail,
    /// The tail was left to the caller, who has not written the torques yet.
    Pending,
}

/// The policy's decision on sigma_min(Jh*): the damping l^2 (0: exact
/// inversion), or the sigma below the threshold at which to stop.
type Decision = Result<f64, f64>;

/// What the controller knows of sigma_min(Jh*) at the last evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sigma {
    /// Not evaluated yet.
    Unknown,
    /// At least this (the monitor's bound), above the threshold.
    Above(f64),
    /// Exactly this.
    Exact(f64),
}

/// The controller: configuration, per-arm layout and workspace.
#[derive(Debug, Clone)]
pub struct ImpedanceController {
    config: ImpedanceConfig,
    /// Task rows of each arm in Jh*.
    rows: Vec<Range<usize>>,
    ws: Workspace,
    /// The monitor and what it knows; interior mutability lets a logger
    /// ask for the exact sigma through `&self`.
    monitor: RefCell<SingularityMonitor>,
    sigma: Cell<Sigma>,
    /// Damping l of the last solve.
    damping: f64,
}

impl ImpedanceController {
    /// A controller for `model`. Errors if the arm count differs or an arm
    /// has fewer joints than task rows.
    pub fn new(model: &Model, config: ImpedanceConfig) -> Result<Self, ControlError> {
        if config.arms.len() != model.arms.len() {
            return Err(ControlError::Config(format!(
                "the impedance has {} arm(s), robot '{}' has {}",
                config.arms.len(),
                model.name,
                model.arms.len()
            )));
        }
        let mut rows = Vec::with_capacity(model.arms.len());
        let mut k = 0;
        for (arm, imp) in model.arms.iter().zip(&config.arms) {
            let (dim, nj) = (imp.task.dim(), arm.joints.len());
            if nj < dim {
                return Err(ControlError::Config(format!(
                    "arm '{}' has {nj} joint(s), fewer than the {dim} coordinates of its impedance{}",
                    arm.name,
                    if dim == 6 {
                        "; restrict it to translation (translation_only: true) or add joints"
                    } else {
                        ""
                    }
                )));
            }
            rows.push(k..k + dim);
            k += dim;
        }
        let n = model.dof();
        let joints: Vec<_> = model.arms.iter().map(|a| a.joints.clone()).collect();
        let ws = Workspace {
            reduction: Reduction::new(rows.clone(), joints, n),
            supply: Supply::None,
            tail: TailScratch::new(n),
            elimination_failed: false,
            r: vec![0.0; k],
            fh_b: vec![[0.0; 6]; model.arms.len()],
            accel: vec![Vector6::zeros(); model.arms.len()],
            deviations: Vec::with_capacity(model.arms.len()),
            y: vec![0.0; k * k],
        };
        Ok(ImpedanceController {
            config,
            rows,
            ws,
            monitor: RefCell::new(SingularityMonitor::new(k, n)),
            sigma: Cell::new(Sigma::Unknown),
            damping: 0.0,
        })
    }

    /// Step 1: the desired inertial acceleration [a; alpha] of one tip.
    fn desired_acceleration(
        &self,
        arm: usize,
        dev: &TipDeviation,
        reference: &TipReference,
        fh: &[f64; 6],
    ) -> Vector6<f64> {
        let imp = &self.config.arms[arm];
        let (z, zd) = (dev.coordinates(), dev.rates());
        let zdd: [f64; 6] =
            std::array::from_fn(|i| (fh[i] - imp.damping[i] * zd[i] - imp.stiffness[i] * z[i]) / imp.mass[i]);
        let lin = reference.acceleration + Vector3::new(zdd[0], zdd[1], zdd[2]);
        let ang = match imp.task {
            Task::Translation => Vector3::zeros(),
            Task::Full => {
                let phi_dd = Vector3::new(zdd[3], zdd[4], zdd[5]);
                let we = dev.angular_velocity;
                let we_dot = left_jacobian(&dev.rotation)
                    * (phi_dd - left_jacobian_inverse_rate(&dev.rotation, &dev.rotation_rate, &we));
                we_dot
                    + we.cross(&(dev.error_rotation * reference.angular_velocity))
                    + dev.error_rotation * reference.angular_acceleration
            }
        };
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }

    /// Steps 1-2: desired accelerations, b (into `ws.r`) and the measured
    /// wrenches in base components.
    fn task(&mut self, input: &ControlInput<'_>) {
        let s = input.snapshot;
        let rt = s.rotation.transpose();
        let w0 = s.w0();
        self.ws.deviations.clear();
        for a in 0..self.rows.len() {
            let dev = TipDeviation::new(&input.references[a], &s.tips[a]);
            self.ws.deviations.push(dev);
            let acc = self.desired_acceleration(a, &dev, &input.references[a], &input.tip_wrenches[a]);
            self.ws.accel[a] = acc;
            self.ws.fh_b[a] = s.to_base(&input.tip_wrenches[a]).into();
            let twist = &s.tips[a].twist_base;
            let lin = rt * acc.fixed_rows::<3>(0) - w0.cross(&twist.fixed_rows::<3>(0));
            let ang = rt * acc.fixed_rows::<3>(3) - w0.cross(&twist.fixed_rows::<3>(3));
            let b = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
            for (i, row) in self.rows[a].clone().enumerate() {
                self.ws.r[row] = b[i] - s.tip_bias[a][i];
            }
        }
    }

    /// The reduction of the evaluation (Hb = L L^T, X = Hb^-1 Hbm,
    /// Jh* = Jm - Jb X, [`Reduction`]), computed unless supplied; the
    /// policy's decision, made unless made at the supply; the base-inertia
    /// check first.
    fn reduce(&mut self, input: &ControlInput<'_>) -> Result<(Decision, bool), ControlError> {
        let (failures, decision, tail) = match std::mem::take(&mut self.ws.supply) {
            // (Pending: a tail that was never finished; nothing supplied since.)
            Supply::None | Supply::Pending => {
                let s = input.snapshot;
                let jacobians = s.jacobians.iter().map(|j| (j.base.as_slice(), j.joints.as_slice()));
                self.ws.reduction.compute(s.m.as_slice(), jacobians);
                (self.ws.reduction.failures(0), None, false)
            }
            Supply::Whole(failures, decision) => (failures, decision, false),
            Supply::Tail => (Failures::default(), Some(Ok(0.0)), true),
        };
        if failures.base_inertia {
            return Err(ControlError::BaseInertia { t: input.t });
        }
        self.ws.elimination_failed = failures.elimination;
        Ok((decision.unwrap_or_else(|| self.decide()), tail))
    }

    /// The policy on sigma_min(Jh*): the exact sigma_min is computed only
    /// when the monitor's lower bound falls below the threshold.
    fn decide(&mut self) -> Decision {
        let policy = self.config.singularity;
        let jh = self.ws.reduction.jh();
        let monitor = self.monitor.get_mut();
        let bound = monitor.lower_bound(jh);
        let sigma = if bound >= policy.threshold {
            Sigma::Above(bound)
        } else {
            Sigma::Exact(monitor.exact(jh))
        };
        self.sigma.set(sigma);
        match sigma {
            Sigma::Exact(sigma) if sigma < policy.threshold => match policy.action {
                SingularityAction::Stop => Err(sigma),
                SingularityAction::Damped { damping } => {
                    Ok(damping * damping * (1.0 - (sigma / policy.threshold).powi(2)))
                }
            },
            _ => Ok(0.0),
        }
    }

    /// Solves Jh* q'' = r (into `ws.tail.qdd`) with damping l^2 = `lambda2`:
    /// by the LU factors when Jh* is square and l = 0, else by the
    /// minimum-norm (damped) least squares.
    fn solve_task(&mut self, t: f64, lambda2: f64) -> Result<(), ControlError> {
        self.damping = lambda2.sqrt();
        let singular = |sigma| ControlError::Singular {
            t,
            sigma,
            threshold: self.config.singularity.threshold,
        };
        let ws = &mut self.ws;
        let (k, n) = (ws.r.len(), ws.tail.qdd.len());
        if lambda2 == 0.0 && k == n {
            if ws.elimination_failed {
                return Err(singular(0.0));
            }
            tail::solve_square(&ws.reduction, &ws.r, &mut ws.tail);
            return Ok(());
        }
        let jh = ws.reduction.jh();
        if !linalg::gram_cholesky(jh, k, n, lambda2, &mut ws.y) {
            return Err(singular(self.monitor.get_mut().exact(jh)));
        }
        linalg::cholesky_solve(&ws.y, k, &mut ws.r);
        // q'' = Jh*^T y.
        let qdd = &mut ws.tail.qdd;
        qdd.fill(0.0);
        for (row, y) in jh.chunks_exact(n).zip(&ws.r) {
            linalg::axpy(qdd, *y, row);
        }
        Ok(())
    }

    /// Damping l of the last damped-least-squares solve (0 when exact).
    pub fn damping(&self) -> f64 {
        self.damping
    }
}

/// The tail's input at the snapshot of `input`, with the measured tip
/// wrenches `fh_b` in base components.
fn tail_input<'a>(input: &ControlInput<'a>, fh_b: &'a [[f64; 6]]) -> TailInput<'a, f64> {
    let s = input.snapshot;
    TailInput {
        m: s.m.as_slice(),
        c: s.c.as_slice(),
        base_wrench: input.base_wrench,
        tip_wrenches: fh_b,
    }
}

impl JointController for ImpedanceController {
    fn torques(&mut self, input: &ControlInput<'_>, tau: &mut [f64]) -> Result<(), ControlError> {
        self.task(input);
        let (decision, tail) = self.reduce(input)?;
        let threshold = self.config.singularity.threshold;
        let lambda2 = decision.map_err(|sigma| ControlError::Singular {
            t: input.t,
            sigma,
            threshold,
        })?;
        if tail {
            self.damping = 0.0;
            self.ws.supply = Supply::Pending;
            return Ok(());
        }
        let ws = &mut self.ws;
        let jacobians = &input.snapshot.jacobians;
        let jacobian = |a: usize| (jacobians[a].base.as_slice(), jacobians[a].joints.as_slice());
        let tail_in = tail_input(input, &ws.fh_b);
        tail::reduce_task(&ws.reduction, &tail_in, jacobian, &mut ws.r, &mut ws.tail);
        self.solve_task(input.t, lambda2)?;
        let ws = &self.ws;
        tail::torques(&ws.reduction, &tail_input(input, &ws.fh_b), &ws.tail, tau);
        if linalg::all_finite(tau) {
            Ok(())
        } else {
            Err(ControlError::NonFinite { t: input.t })
        }
    }

    fn min_singular_value(&self) -> Option<f64> {
        match self.sigma.get() {
            Sigma::Unknown => None,
            Sigma::Exact(sigma) => Some(sigma),
            Sigma::Above(_) => {
                let sigma = self.monitor.borrow_mut().exact(self.ws.reduction.jh());
                self.sigma.set(Sigma::Exact(sigma));
                Some(sigma)
            }
        }
    }

    fn min_singular_value_bound(&self) -> Option<f64> {
        match self.sigma.get() {
            Sigma::Unknown => None,
            Sigma::Exact(sigma) => Some(sigma),
            Sigma::Above(bound) => Some(bound),
        }
    }

    fn deviations(&self) -> Option<&[TipDeviation]> {
        Some(&self.ws.deviations)
    }

    fn reduction(&self) -> Option<&Reduction<f64>> {
        Some(&self.ws.reduction)
    }

    /// Takes Jh* of the lane and decides the policy on it at once: when Jh*
    /// is square, regular and needs no damping, nothing else is copied and
    /// the evaluation leaves its tail to the caller
    /// ([`pending_tail`](JointController::pending_tail)); otherwise the
    /// whole reduction is copied.
    fn supply_reduction(&mut self, lanes: &dyn LaneReduction, lane: usize) {
        let failures = lanes.lane_failures(lane);
        lanes.copy_jh_into(&mut self.ws.reduction, lane);
        let decision = (!failures.base_inertia).then(|| self.decide());
        let square = self.ws.r.len() == self.ws.tail.qdd.len();
        self.ws.supply = if square && !failures.elimination && decision == Some(Ok(0.0)) {
            Supply::Tail
        } else {
            lanes.copy_lane_into(&mut self.ws.reduction, lane);
            Supply::Whole(failures, decision)
        };
    }

    fn reads_matrices(&self) -> bool {
        self.ws.supply != Supply::Tail
    }

    fn pending_tail(&self) -> Option<PendingTail<'_>> {
        (self.ws.supply == Supply::Pending).then(|| PendingTail {
            rhs: &self.ws.r,
            tip_wrenches: &self.ws.fh_b,
        })
    }

    fn tail_done(&mut self) {
        self.ws.supply = Supply::None;
    }

    /// Replaces arm `arm`'s gains; the task (full or translation only) must
    /// stay the same.
    fn set_impedance(&mut self, arm: usize, impedance: &ArmImpedance) -> Result<(), ControlError> {
        let Some(current) = self.config.arms.get_mut(arm) else {
            return Err(ControlError::Config(format!("the impedance has no arm {arm}")));
        };
        if current.task != impedance.task {
            return Err(ControlError::Config(format!(
                "arm {arm}: a new impedance must keep the task ({:?}), got {:?}",
                current.task, impedance.task
            )));
        }
        *current = *impedance;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RobotDescription;
    use crate::dynamics::{Dynamics, ForwardDynamics, GenericDynamics};
    use crate::snapshot::Snapshot;
    use nalgebra::{DVector, UnitQuaternion};

    /// A base with one arm of `links` joints whose axes alternate z, y, x.
    fn robot(arms: &[usize]) -> GenericDynamics {
        let mut yaml = String::from(
            "name: test\nbase: {mass: 300, com: [0.05, 0, 0], inertia: {ixx: 90, iyy: 110, izz: 100, ixy: 1, ixz: 0, iyz: 2}}\narms:\n",
        );
        for (a, &links) in arms.iter().enumerate() {
            yaml += &format!("  - name: arm{a}\n    links:\n");
            for l in 0..links {
                let rpy = ["[0, 0, 0]", "[-pi/2, 0, 0]", "[0, pi/2, 0]"][l % 3];
                let xyz = if l == 0 {
                    format!("[0.7, {}, 0.1]", a as f64 - 0.5)
                } else {
                    "[0.3, 0.05, 0.1]".into()
                };
                yaml += &format!(
                    "      - {{name: l{a}_{l}, joint: {{xyz: {xyz}, rpy: {rpy}}}, mass: {}, com: [0.1, 0, 0.02], inertia: {{ixx: 0.05, iyy: 0.2, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}}}}\n",
                    4.0 + l as f64
                );
            }
            yaml += "    tip: {xyz: [0.1, 0, 0.05], rpy: [0, 0, 0]}\n";
        }
        let desc = RobotDescription::from_yaml(&yaml, "test.yaml").expect("valid test robot");
        GenericDynamics::new(Model::new(&desc))
    }

    fn impedance(task: Task) -> ArmImpedance {
        ArmImpedance {
            mass: [1.0, 2.0, 1.5, 0.5, 0.7, 0.9],
            damping: [10.0, 12.0, 9.0, 3.0, 2.0, 4.0],
            stiffness: [100.0, 80.0, 120.0, 20.0, 30.0, 25.0],
            task,
        }
    }

    /// The tips' inertial accelerations under the computed torques equal the
    /// desired ones: the controller inverts the dynamics exactly.
    fn check_exact_inversion(arms: &[usize], tasks: &[Task]) {
        let mut dynamics = robot(arms);
        let model = dynamics.model().clone();
        let n = model.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.2 * (i as f64).sin()).collect();
        let eta: Vec<f64> = (0..6 + n).map(|i| 0.05 * (1.3 * i as f64).cos()).collect();
        let attitude = UnitQuaternion::from_euler_angles(0.2, -0.3, 0.4);
        let r0 = Vector3::new(0.5, -0.2, 0.1);
        let mut snap = Snapshot::new(&model);
        snap.update(&mut dynamics, &r0, &attitude, &q, &eta);
        snap.update_bias_accelerations(&mut dynamics, &q);
        let references: Vec<TipReference> = snap
            .tips
            .iter()
            .map(|tip| TipReference {
                position: tip.position + Vector3::new(0.01, -0.02, 0.015),
                rotation: *nalgebra::Rotation3::new(Vector3::new(0.3, -0.2, 0.25)).matrix() * tip.rotation,
                velocity: Vector3::new(0.02, 0.0, -0.01),
                angular_velocity: Vector3::new(0.01, 0.03, -0.02),
                acceleration: Vector3::new(0.1, -0.2, 0.05),
                angular_acceleration: Vector3::new(-0.05, 0.02, 0.1),
            })
            .collect();
        let wrenches: Vec<[f64; 6]> = (0..arms.len())
            .map(|a| [1.0, -2.0, 0.5, 0.3, -0.1, 0.2].map(|x| x * (a + 1) as f64))
            .collect();
        let base_wrench = [3.0, -1.0, 2.0, 0.5, 0.2, -0.4];
        let config = ImpedanceConfig {
            arms: tasks.iter().map(|&t| impedance(t)).collect(),
            singularity: SingularityPolicy {
                threshold: 1e-6,
                action: SingularityAction::Stop,
            },
        };
        let mut ctl = ImpedanceController::new(&model, config).expect("valid controller");
        let input = ControlInput {
            t: 0.0,
            snapshot: &snap,
            references: &references,
            tip_wrenches: &wrenches,
            base_wrench: &base_wrench,
        };
        let mut tau = vec![0.0; n];
        ctl.torques(&input, &mut tau).expect("regular configuration");
        // Plant: M eta' = [Fb; tau] + J^T Fh_b - C.
        let mut force = DVector::zeros(6 + n);
        force.fixed_rows_mut::<6>(0).copy_from_slice(&base_wrench);
        force.rows_mut(6, n).copy_from_slice(&tau);
        for (a, arm) in model.arms.iter().enumerate() {
            snap.jacobians[a].add_transpose_mul(&snap.to_base(&wrenches[a]), arm.joints.clone(), force.as_mut_slice());
        }
        let mut fd = ForwardDynamics::new(6 + n);
        let mut eta_dot = DVector::zeros(6 + n);
        assert!(fd.accelerations(&mut dynamics, &q, &eta, force.as_slice(), &mut eta_dot));
        let w0 = snap.w0();
        for (a, arm) in model.arms.iter().enumerate() {
            let j_eta_dot = snap.jacobians[a].twist(eta_dot.as_slice(), arm.joints.clone());
            let twist = snap.tips[a].twist_base;
            let bias = Vector6::from_column_slice(&snap.tip_bias[a]);
            let acc_b = j_eta_dot + bias;
            let lin = snap.rotation * (w0.cross(&twist.fixed_rows::<3>(0)) + acc_b.fixed_rows::<3>(0));
            let ang = snap.rotation * (w0.cross(&twist.fixed_rows::<3>(3)) + acc_b.fixed_rows::<3>(3));
            let want = ctl.ws.accel[a];
            let dim = tasks[a].dim();
            let got = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
            let err = (got - want).rows(0, dim).norm();
            assert!(err < 1e-9 * (1.0 + want.norm()), "arm {a}: {got:?} vs {want:?}");
        }
        assert!(ctl.min_singular_value().expect("evaluated") > 0.0);
    }

    #[test]
    fn two_six_dof_arms_follow_the_desired_accelerations_exactly() {
        check_exact_inversion(&[6, 6], &[Task::Full, Task::Full]);
    }

    #[test]
    fn redundant_and_translation_only_arms_follow_the_desired_accelerations() {
        check_exact_inversion(&[7, 4], &[Task::Full, Task::Translation]);
    }

    #[test]
    fn an_arm_with_fewer_than_six_joints_needs_translation_only() {
        let dynamics = robot(&[6, 5]);
        let config = ImpedanceConfig {
            arms: vec![impedance(Task::Full); 2],
            singularity: SingularityPolicy {
                threshold: 1e-3,
                action: SingularityAction::Stop,
            },
        };
        let err = ImpedanceController::new(dynamics.model(), config)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("arm 'arm1' has 5 joint(s)") && err.contains("translation"),
            "{err}"
        );
    }

    #[test]
    fn the_deviation_of_a_tip_at_its_reference_is_zero() {
        let tip = TipMotion {
            position: Vector3::new(1.0, 2.0, 3.0),
            rotation: *nalgebra::Rotation3::new(Vector3::new(0.1, 0.2, 0.3)).matrix(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            twist_base: Vector6::zeros(),
        };
        let dev = TipDeviation::new(&TipReference::fixed_at(&tip), &tip);
        assert!(dev.coordinates().iter().all(|x| x.abs() < 1e-15));
    }

    #[test]
    fn damped_least_squares_stays_finite_at_an_exact_singularity() {
        let mut ctl = ImpedanceController::new(
            robot(&[6]).model(),
            ImpedanceConfig {
                arms: vec![impedance(Task::Full)],
                singularity: SingularityPolicy {
                    threshold: 1e-2,
                    action: SingularityAction::Damped { damping: 0.1 },
                },
            },
        )
        .expect("valid");
        ctl.ws
            .reduction
            .jh_mut()
            .iter_mut()
            .enumerate()
            .for_each(|(e, v)| *v = if e % 7 == 0 && e < 35 { 1.0 } else { 0.0 });
        ctl.ws.r = vec![1.0; 6];
        let lambda2 = ctl.decide().expect("damped");
        ctl.solve_task(0.0, lambda2).expect("damped");
        assert_eq!(ctl.min_singular_value(), Some(0.0));
        assert!((ctl.damping() - 0.1).abs() < 1e-15);
        assert!(ctl.ws.tail.qdd.iter().all(|x| x.is_finite()));
        assert_eq!(ctl.ws.tail.qdd[5], 0.0);
        ctl.config.singularity.action = SingularityAction::Stop;
        assert_eq!(ctl.decide(), Err(0.0), "stops at sigma = 0");
    }
}
