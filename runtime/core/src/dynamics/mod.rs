//! Kinematics and dynamics of the explicit model (paper section 2, corrected
//! as SPEC section 3 says), written once over [`Scalar`](crate::scalar::Scalar)
//! and shared by the generic runtime ([`GenericDynamics`]) and the code
//! generator, plus the [`Dynamics`] interface both backends implement.

pub mod bias;
pub mod crba;
mod forward;
mod generic;
pub mod jacobian;
pub mod joint_transform;
pub mod kinematics;
pub mod mass_matrix;
pub mod mass_matrix_derivative;
pub mod momentum;
pub mod rnea;
pub mod spatial_ops;
pub mod tip_map;
pub mod tree_factorization;

pub use forward::{ForwardDynamics, base_pose_rate};
pub use generic::GenericDynamics;
pub use tree_factorization::TreeFactorization;

use std::ops::Range;

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use crate::model::Model;
use kinematics::Pose;

/// The Jacobians of one arm's tip: [v_h; w_h] = Jb [v0; w0] + Jm qdot_arm,
/// base-frame components.
#[derive(Debug, Clone, PartialEq)]
pub struct TipJacobian {
    /// 6 x 6.
    pub base: Matrix6<f64>,
    /// 6 x n_arm.
    pub joints: DMatrix<f64>,
}

impl TipJacobian {
    /// J eta = Jb [v0; w0] + Jm qdot_arm: the tip's twist [v_h; w_h],
    /// base-frame components, for `eta` = [v0; w0; qdot] and the arm's
    /// `joints` (indices into qdot); [`tip_map::twist`].
    pub fn twist(&self, eta: &[f64], joints: Range<usize>) -> Vector6<f64> {
        let qd = &eta[6 + joints.start..6 + joints.end];
        Vector6::from(tip_map::twist(
            self.base.as_slice(),
            self.joints.as_slice(),
            &eta[..6],
            qd,
        ))
    }

    /// The tip's position p_h in the base frame, read off
    /// Jb = [1, -[p_h]x; 0, 1], the form every backend's Jb has (module
    /// `jacobian`; tested on both backends): a product with Jb is then
    /// Jb [v; w] = [v + w x p_h; w], 12 flops instead of 66.
    pub fn tip_position(&self) -> [f64; 3] {
        let b = &self.base;
        [b[(1, 5)], b[(2, 3)], b[(0, 4)]]
    }

    /// `force += J^T w`: the generalised force [on the base; on the arm's
    /// `joints`] of a wrench `w` = [f; n] at the tip (base-frame
    /// components); [`tip_map::add_transpose_mul`].
    pub fn add_transpose_mul(&self, w: &Vector6<f64>, joints: Range<usize>, force: &mut [f64]) {
        let (base, rest) = force.split_at_mut(6);
        let w = [w[0], w[1], w[2], w[3], w[4], w[5]];
        tip_map::add_transpose_mul(
            self.base.as_slice(),
            self.joints.as_slice(),
            &w,
            base,
            &mut rest[joints],
        );
    }

    /// Zeroed Jacobians for every arm of `model`.
    pub fn for_model(model: &Model) -> Vec<TipJacobian> {
        model
            .arms
            .iter()
            .map(|a| TipJacobian {
                base: Matrix6::zeros(),
                joints: DMatrix::zeros(6, a.joints.len()),
            })
            .collect()
    }
}

/// Where [`Dynamics::stage`] writes: everything a simulation stage reads
/// about the robot at one state.
pub struct StageOut<'a> {
    /// M(q).
    pub m: &'a mut DMatrix<f64>,
    /// M factored along the kinematic tree.
    pub factors: &'a mut TreeFactorization,
    /// C(q, eta).
    pub c: &'a mut DVector<f64>,
    /// Jb and Jm of every arm.
    pub jacobians: &'a mut [TipJacobian],
    /// Tip poses in the base frame.
    pub tip_poses: &'a mut [Pose<f64>],
}

/// [`Dynamics::stage`] by the backend's separate functions, one after the
/// other (the default, and a backend's fallback).
pub fn stage_in_parts<D: Dynamics + ?Sized>(d: &mut D, q: &[f64], eta: &[f64], out: &mut StageOut<'_>) -> bool {
    d.mass_matrix(q, out.m);
    d.bias(q, eta, out.c);
    d.tip_jacobians(q, out.jacobians);
    d.tip_poses(q, out.tip_poses);
    d.factor_mass_matrix(out.m, out.factors)
}

/// What a dynamics backend computes. Both the generic runtime and the
/// generated code implement it, so everything above (forward dynamics,
/// controllers, simulator, studies) runs on either.
///
/// Methods take `&mut self` so a backend keeps its scratch space; clone one
/// per thread with [`Dynamics::boxed_clone`].
pub trait Dynamics: Send {
    /// The model the backend was built for.
    fn model(&self) -> &Model;

    /// M(q), (6+n) x (6+n).
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>);

    /// dM/dq_k for every joint k.
    fn mass_matrix_derivatives(&mut self, q: &[f64], dm: &mut [DMatrix<f64>]);

    /// C(q, eta): M eta' + C = [F0; T0; tau].
    fn bias(&mut self, q: &[f64], eta: &[f64], c: &mut DVector<f64>);

    /// Jb and Jm of every arm.
    fn tip_jacobians(&mut self, q: &[f64], jac: &mut [TipJacobian]);

    /// Pose of every tip in the base frame.
    fn tip_poses(&mut self, q: &[f64], poses: &mut [Pose<f64>]);

    /// Jdot eta of every arm, `[linear; angular]`, base-frame components.
    fn tip_bias_accelerations(&mut self, q: &[f64], eta: &[f64], acc: &mut [[f64; 6]]);

    /// Factors M (from [`mass_matrix`](Self::mass_matrix)) into `f`.
    /// Returns `false` if M is not positive definite.
    fn factor_mass_matrix(&mut self, m: &DMatrix<f64>, f: &mut TreeFactorization) -> bool {
        f.factor(m)
    }

    /// Solves M x = b in place with factors from
    /// [`factor_mass_matrix`](Self::factor_mass_matrix) of the same backend.
    fn solve_mass_matrix(&mut self, f: &TreeFactorization, x: &mut [f64]) {
        f.solve(x);
    }

    /// eta' = M(q)^-1 (force - C(q, eta)) into `eta_dot`, with the factors
    /// of M left in `work` (solve further right-hand sides with them). The
    /// generated backend evaluates one fused function; the default calls
    /// the separate ones. Returns `false` if M is not positive definite.
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        eta: &[f64],
        force: &[f64],
        work: &mut ForwardDynamics,
        eta_dot: &mut [f64],
    ) -> bool {
        work.accelerations_in_parts(self, q, eta, force, eta_dot)
    }

    /// M, its factorisation, C, the tip Jacobians and the tip poses at
    /// (q, eta): what the simulator reads at every integrator stage, in one
    /// pass where the backend can share the work (the generated backend
    /// evaluates one fused function). Returns `false` if M is not positive
    /// definite.
    fn stage(&mut self, q: &[f64], eta: &[f64], out: &mut StageOut<'_>) -> bool {
        stage_in_parts(self, q, eta, out)
    }

    /// A fresh copy with its own scratch space.
    fn boxed_clone(&self) -> Box<dyn Dynamics>;

    /// Name of the backend ("generic" or "generated").
    fn backend_name(&self) -> &'static str;
}
