//! Controllers of the arms, written against the shared [`Snapshot`] of the
//! robot so that they run on either dynamics backend.
//!
//! - [`impedance`]: the multi-arm impedance controller of SPEC section 3
//!   (paper eqs. 31-38), exact in inertial space including the base-rotation
//!   and Jacobian-derivative terms; derivation in its module docs and in
//!   `docs/controller.md`.
//! - [`rotation`]: rotation-vector kinematics for the orientation impedance.
//! - [`analytic`]: the closed-form response the tips are checked against.
//!
//! A controller sees the robot through [`ControlInput`]: the snapshot at the
//! sampling instant, the tips' impedance references, the measured tip
//! wrenches and the base actuator wrench Fb that is fed forward (zero for a
//! free-floating base; the base thruster controller provides it).

pub mod analytic;
pub mod base;
pub mod impedance;
pub(crate) mod linalg;
pub mod reduction;
pub mod rotation;
pub mod singularity;
pub mod tail;

use nalgebra::{Matrix3, Vector3};

use crate::snapshot::{Snapshot, TipMotion};

pub use impedance::{
    ArmImpedance, ImpedanceConfig, ImpedanceController, SingularityAction, SingularityPolicy, Task, TipDeviation,
};

/// Where a tip's impedance is anchored: a frame moving in inertial space
/// (fixed for the static-load test; following a grasp handle during capture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipReference {
    /// Origin, inertial frame, m.
    pub position: Vector3<f64>,
    /// Orientation, reference frame -> inertial frame.
    pub rotation: Matrix3<f64>,
    /// Velocity of the origin, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, inertial components, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Acceleration of the origin, m/s^2.
    pub acceleration: Vector3<f64>,
    /// Angular acceleration, inertial components, rad/s^2.
    pub angular_acceleration: Vector3<f64>,
}

impl TipReference {
    /// A reference fixed in inertial space at the tip's current pose.
    pub fn fixed_at(tip: &TipMotion) -> Self {
        TipReference {
            position: tip.position,
            rotation: tip.rotation,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// What a joint controller reads at a sampling instant.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// Time, s.
    pub t: f64,
    /// The robot at this instant (with Jdot eta evaluated).
    pub snapshot: &'a Snapshot,
    /// One reference per arm.
    pub references: &'a [TipReference],
    /// Measured tip wrenches `[f; n]` per arm: inertial components, at the
    /// tip-frame origin (what the hand's force sensor reads).
    pub tip_wrenches: &'a [[f64; 6]],
    /// The base actuator wrench Fb `[F0; T0]`: base-frame components, at the
    /// base-frame origin (the thrusters' output; zero when free-floating).
    pub base_wrench: &'a [f64; 6],
}

/// What an evaluation that left its [`tail`] to the caller computed
/// itself: the task's right-hand side b and the measured tip wrenches in
/// base-frame components.
#[derive(Debug, Clone, Copy)]
pub struct PendingTail<'a> {
    /// b (one row per task coordinate).
    pub rhs: &'a [f64],
    /// Fh_b per arm.
    pub tip_wrenches: &'a [[f64; 6]],
}

/// Why a controller could not produce torques.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The controller does not fit the robot.
    #[error("{0}")]
    Config(String),
    /// Jh* is nearly singular and the scenario says to stop.
    #[error(
        "t = {t} s: the generalized Jacobian Jh* is nearly singular: smallest singular value {sigma:.3e} is below the threshold {threshold:.3e} (controller.impedance.singularity: stop; use `action: damped` to continue with damped least squares)"
    )]
    Singular {
        /// Time, s.
        t: f64,
        /// Smallest singular value of Jh*.
        sigma: f64,
        /// The scenario's threshold.
        threshold: f64,
    },
    /// The base block Hb of M is not positive definite (corrupt state).
    #[error("t = {t} s: the base inertia block Hb of M is not positive definite")]
    BaseInertia {
        /// Time, s.
        t: f64,
    },
    /// The torques came out NaN or infinite.
    #[error("t = {t} s: the impedance controller produced non-finite joint torques")]
    NonFinite {
        /// Time, s.
        t: f64,
    },
}

/// A controller of the joint torques.
pub trait JointController: Send {
    /// Joint torques tau (n values) for one sampling instant.
    fn torques(&mut self, input: &ControlInput<'_>, tau: &mut [f64]) -> Result<(), ControlError>;

    /// The smallest singular value of the task Jacobian at the last
    /// evaluation, if the controller has one (computed on demand: it may
    /// cost more than the bound the controller acted on).
    fn min_singular_value(&self) -> Option<f64>;

    /// A cheap lower bound on [`min_singular_value`](Self::min_singular_value).
    fn min_singular_value_bound(&self) -> Option<f64> {
        self.min_singular_value()
    }

    /// Each tip's [`TipDeviation`] from its reference at the last
    /// evaluation (`TipDeviation::new(&input.references[a], &input.snapshot.tips[a])`),
    /// if the controller computed them (a logger then need not).
    fn deviations(&self) -> Option<&[TipDeviation]> {
        None
    }

    /// The [`Reduction`](reduction::Reduction) of M and the Jacobians the
    /// next evaluation reads, for a caller in lockstep that computes it on
    /// lanes for many runs at once: it copies its lane in and calls
    /// [`supply_reduction`](Self::supply_reduction). `None` (the default)
    /// for controllers without one.
    fn reduction(&self) -> Option<&reduction::Reduction<f64>> {
        None
    }

    /// Lane `lane` of `lanes` is the reduction of the snapshot the next
    /// evaluation reads (same layout as [`reduction`](Self::reduction)'s):
    /// that evaluation uses it instead of computing it, and may leave its
    /// [`tail`] to the caller ([`pending_tail`](Self::pending_tail)), which
    /// then need not copy M, C and the Jacobians into the snapshot
    /// ([`reads_matrices`](Self::reads_matrices)). Ignored by controllers
    /// without a reduction.
    fn supply_reduction(&mut self, _lanes: &dyn reduction::LaneReduction, _lane: usize) {}

    /// Whether the next evaluation reads M, C and the Jacobians of its
    /// snapshot: not when a supplied reduction left its [`tail`] to the
    /// caller in lockstep (which evaluates it with the lanes' M, C and
    /// Jacobians).
    fn reads_matrices(&self) -> bool {
        true
    }

    /// After an evaluation that left its torques to the caller in lockstep
    /// (Jh* square and no damping, with a supplied reduction): the inputs
    /// of its [`tail`], which the caller evaluates on lanes and hands back
    /// with [`tail_done`](Self::tail_done). `None` (the default) otherwise.
    fn pending_tail(&self) -> Option<PendingTail<'_>> {
        None
    }

    /// The caller wrote the torques of the [`pending_tail`](Self::pending_tail).
    fn tail_done(&mut self) {}

    /// Replaces the impedance of arm `arm` (a supervisor retuning the
    /// controller, e.g. after a grasp). Controllers without an impedance
    /// refuse.
    fn set_impedance(&mut self, arm: usize, _impedance: &ArmImpedance) -> Result<(), ControlError> {
        Err(ControlError::Config(format!(
            "this controller has no impedance to set (arm {arm})"
        )))
    }
}

impl std::fmt::Debug for dyn JointController + '_ {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "JointController (sigma_min >= {:?})",
            self.min_singular_value_bound()
        )
    }
}
