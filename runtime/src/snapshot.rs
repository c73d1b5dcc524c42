//! Everything the controllers and the plant need about the robot at one
//! state, evaluated once per integrator stage and shared by both.
//!
//! With R0 the base attitude, p_b, R_b a tip's pose in the base frame and
//! [v_h; w_h] = J eta its twist in base-frame components (SPEC section 3),
//! the tip in inertial space is
//!
//! ```text
//! x_h = r0 + R0 p_b,   R_h = R0 R_b,   x_h' = R0 v_h,   w_h(inertial) = R0 w_h.
//! ```

use nalgebra::{ArrayStorage, DMatrix, DVector, Matrix3, UnitQuaternion, Vector3, Vector6};

use crate::dynamics::kinematics::Pose;
use crate::dynamics::tip_map::{self, InertialTip};
use crate::dynamics::{Dynamics, StageOut, TipJacobian, TreeFactorization};
use crate::model::Model;

/// One tip's pose and motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipMotion {
    /// Tip-frame origin, inertial frame, m.
    pub position: Vector3<f64>,
    /// Tip frame -> inertial frame.
    pub rotation: Matrix3<f64>,
    /// Velocity of the tip-frame origin, inertial components, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, inertial components, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// [v_h; w_h] = J eta, base-frame components.
    pub twist_base: Vector6<f64>,
}

impl TipMotion {
    /// Sets the pose and motion in inertial space ([`tip_map::inertial`]).
    pub fn set_inertial(&mut self, tip: &InertialTip<f64>) {
        self.position = tip.position.into();
        self.rotation = Matrix3::from_data(ArrayStorage(tip.rotation));
        self.velocity = tip.velocity.into();
        self.angular_velocity = tip.angular_velocity.into();
    }
}

/// The robot evaluated at one state.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Base position r0, inertial frame.
    pub r0: Vector3<f64>,
    /// Base attitude, base -> inertial.
    pub attitude: UnitQuaternion<f64>,
    /// R0 as a matrix.
    pub rotation: Matrix3<f64>,
    /// eta = [v0; w0; qdot].
    pub eta: DVector<f64>,
    /// M(q).
    pub m: DMatrix<f64>,
    /// M factored along the kinematic tree.
    pub factors: TreeFactorization,
    /// Whether M is positive definite (the factorisation succeeded).
    pub positive_definite: bool,
    /// C(q, eta).
    pub c: DVector<f64>,
    /// Jb, Jm of every arm.
    pub jacobians: Vec<TipJacobian>,
    /// Tip poses in the base frame.
    pub tip_poses: Vec<Pose<f64>>,
    /// Tips in inertial space.
    pub tips: Vec<TipMotion>,
    /// Jdot eta of every arm (base-frame components); valid after
    /// [`Snapshot::update_bias_accelerations`].
    pub tip_bias: Vec<[f64; 6]>,
}

impl Snapshot {
    /// A zeroed snapshot sized for `model`.
    pub fn new(model: &Model) -> Self {
        let nv = model.nv();
        let arms = model.arms.len();
        let pose = Pose {
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            origin: [0.0; 3],
        };
        let tip = TipMotion {
            position: Vector3::zeros(),
            rotation: Matrix3::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            twist_base: Vector6::zeros(),
        };
        Snapshot {
            r0: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            rotation: Matrix3::identity(),
            eta: DVector::zeros(nv),
            m: DMatrix::zeros(nv, nv),
            factors: TreeFactorization::for_model(model),
            positive_definite: false,
            c: DVector::zeros(nv),
            jacobians: TipJacobian::for_model(model),
            tip_poses: vec![pose; arms],
            tips: vec![tip; arms],
            tip_bias: vec![[0.0; 6]; arms],
        }
    }

    /// Number of arms.
    pub fn arms(&self) -> usize {
        self.tips.len()
    }

    /// w0, base-frame components.
    pub fn w0(&self) -> Vector3<f64> {
        Vector3::new(self.eta[3], self.eta[4], self.eta[5])
    }

    /// Evaluates the base pose, M and its factors, C, the Jacobians and the
    /// tips' poses and velocities at (pose, q, eta).
    pub fn update(
        &mut self,
        dynamics: &mut dyn Dynamics,
        r0: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
        q: &[f64],
        eta: &[f64],
    ) {
        self.begin_update(r0, attitude, eta);
        let definite = dynamics.stage(q, eta, &mut self.stage_out());
        self.finish_update(dynamics.model(), definite);
    }

    /// The first part of [`Snapshot::update`]: the base pose and eta.
    pub fn begin_update(&mut self, r0: &Vector3<f64>, attitude: &UnitQuaternion<f64>, eta: &[f64]) {
        self.r0 = *r0;
        self.attitude = *attitude;
        self.rotation = *attitude.to_rotation_matrix().matrix();
        self.eta.copy_from_slice(eta);
    }

    /// Where the dynamics stage of [`Snapshot::update`] writes (M, its
    /// factors, C, the Jacobians and the tip poses).
    pub fn stage_out(&mut self) -> StageOut<'_> {
        StageOut {
            m: &mut self.m,
            factors: &mut self.factors,
            c: &mut self.c,
            jacobians: &mut self.jacobians,
            tip_poses: &mut self.tip_poses,
        }
    }

    /// The last part of [`Snapshot::update`], once the stage is in: whether
    /// M was positive definite, and the tips' motion (J eta, then
    /// [`tip_map::inertial`], as a caller in lockstep computes them on
    /// lanes).
    pub fn finish_update(&mut self, model: &Model, positive_definite: bool) {
        self.positive_definite = positive_definite;
        let (r0, rotation) = (self.r0.into(), self.rotation.data.0);
        for (a, arm) in model.arms.iter().enumerate() {
            let twist = self.jacobians[a].twist(self.eta.as_slice(), arm.joints.clone());
            let tip = &mut self.tips[a];
            tip.twist_base = twist;
            tip.set_inertial(&tip_map::inertial(&r0, &rotation, &self.tip_poses[a], &twist.into()));
        }
    }

    /// An inertial-frame wrench [f; n] in base-frame components (R0^T f, R0^T n).
    pub fn to_base(&self, w: &[f64; 6]) -> Vector6<f64> {
        tip_map::to_base(&self.rotation.data.0, w).into()
    }

    /// Evaluates Jdot eta of every tip (needed by the impedance controller).
    pub fn update_bias_accelerations(&mut self, dynamics: &mut dyn Dynamics, q: &[f64]) {
        dynamics.tip_bias_accelerations(q, self.eta.as_slice(), &mut self.tip_bias);
    }
}
