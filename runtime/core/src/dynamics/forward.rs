//! Forward dynamics eta' = M^-1 (T - C) and the base-pose kinematics.

use nalgebra::{DMatrix, DVector, Quaternion, Vector3};

use super::Dynamics;
use super::tree_factorization::TreeFactorization;
use crate::model::Model;

/// Workspace for forward dynamics; one evaluation allocates nothing.
#[derive(Debug, Clone)]
pub struct ForwardDynamics {
    m: DMatrix<f64>,
    c: DVector<f64>,
    factors: TreeFactorization,
}

impl ForwardDynamics {
    /// A workspace that factors M along the branches of `model`.
    pub fn for_model(model: &Model) -> Self {
        Self::with_factorization(model.nv(), TreeFactorization::for_model(model))
    }

    /// A workspace for `nv` = 6 + n velocities, factoring M as a dense matrix.
    pub fn new(nv: usize) -> Self {
        Self::with_factorization(nv, TreeFactorization::dense(nv))
    }

    fn with_factorization(nv: usize, factors: TreeFactorization) -> Self {
        ForwardDynamics {
            m: DMatrix::zeros(nv, nv),
            c: DVector::zeros(nv),
            factors,
        }
    }

    /// eta' = M(q)^-1 (force - C(q, eta)), with `force` = [F0; T0; tau] in
    /// base-frame components, by the backend's
    /// [`Dynamics::forward_dynamics`]. Returns `false` if M is not positive
    /// definite.
    pub fn accelerations(
        &mut self,
        dynamics: &mut dyn Dynamics,
        q: &[f64],
        eta: &[f64],
        force: &[f64],
        eta_dot: &mut DVector<f64>,
    ) -> bool {
        dynamics.forward_dynamics(q, eta, force, self, eta_dot.as_mut_slice())
    }

    /// [`accelerations`](Self::accelerations) by the backend's separate
    /// functions: M, C, the factorisation, the solve (the default of
    /// [`Dynamics::forward_dynamics`], and a backend's fallback).
    pub fn accelerations_in_parts<D: Dynamics + ?Sized>(
        &mut self,
        dynamics: &mut D,
        q: &[f64],
        eta: &[f64],
        force: &[f64],
        eta_dot: &mut [f64],
    ) -> bool {
        dynamics.mass_matrix(q, &mut self.m);
        dynamics.bias(q, eta, &mut self.c);
        for (i, e) in eta_dot.iter_mut().enumerate() {
            *e = force[i] - self.c[i];
        }
        if !dynamics.factor_mass_matrix(&self.m, &mut self.factors) {
            return false;
        }
        dynamics.solve_mass_matrix(&self.factors, eta_dot);
        true
    }

    /// The factors of the last M: solve further right-hand sides with them.
    pub fn factors(&self) -> &TreeFactorization {
        &self.factors
    }

    /// The factor buffer, for a backend that computes the factors itself.
    pub fn factors_mut(&mut self) -> &mut TreeFactorization {
        &mut self.factors
    }
}

/// Time derivative of the base pose: r0' = R0 v0, quat' = 1/2 quat (0, w0).
pub fn base_pose_rate(quat: &Quaternion<f64>, v0: &Vector3<f64>, w0: &Vector3<f64>) -> (Vector3<f64>, Quaternion<f64>) {
    let unit = nalgebra::UnitQuaternion::new_unchecked(*quat);
    let r_dot = unit.transform_vector(v0);
    let q_dot = quat * Quaternion::from_imag(*w0) * 0.5;
    (r_dot, q_dot)
}
