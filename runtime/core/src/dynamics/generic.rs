//! The generic runtime backend: the explicit model evaluated in `f64`.

use nalgebra::{DMatrix, DVector};

use super::bias::explicit_bias;
use super::jacobian::{tip_bias_acceleration, tip_jacobian};
use super::kinematics::{Kinematics, Pose};
use super::mass_matrix::{Composite, mass_matrix};
use super::mass_matrix_derivative::mass_matrix_derivative;
use super::{Dynamics, TipJacobian};
use crate::model::Model;

/// The explicit model of any robot, evaluated at run time; the reference the
/// generated code must match.
#[derive(Debug, Clone)]
pub struct GenericDynamics {
    model: Model,
    kin: Kinematics<f64>,
    comp: Composite<f64>,
    m: Vec<f64>,
    dm: Vec<Vec<f64>>,
    scratch: Vec<f64>,
}

impl GenericDynamics {
    /// A backend with its workspace sized for `model`.
    pub fn new(model: Model) -> Self {
        let nv = model.nv();
        GenericDynamics {
            kin: Kinematics::new(&model),
            comp: Composite::new(&model),
            m: vec![0.0; nv * nv],
            dm: vec![vec![0.0; nv * nv]; model.dof()],
            scratch: vec![0.0; nv],
            model,
        }
    }

    /// Kinematics and composite inertias at `q`.
    fn update(&mut self, q: &[f64]) {
        self.kin.update(&self.model, q);
        self.comp.update(&self.model, &self.kin);
    }

    fn update_derivatives(&mut self) {
        for (k, dmk) in self.dm.iter_mut().enumerate() {
            mass_matrix_derivative(&self.model, &self.kin, &self.comp, k, dmk);
        }
    }
}

impl Dynamics for GenericDynamics {
    fn model(&self) -> &Model {
        &self.model
    }

    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) {
        self.update(q);
        mass_matrix(&self.model, &self.kin, &self.comp, m.as_mut_slice());
    }

    fn mass_matrix_derivatives(&mut self, q: &[f64], dm: &mut [DMatrix<f64>]) {
        self.update(q);
        for (k, out) in dm.iter_mut().enumerate() {
            mass_matrix_derivative(&self.model, &self.kin, &self.comp, k, out.as_mut_slice());
        }
    }

    fn bias(&mut self, q: &[f64], eta: &[f64], c: &mut DVector<f64>) {
        self.update(q);
        mass_matrix(&self.model, &self.kin, &self.comp, &mut self.m);
        self.update_derivatives();
        explicit_bias(&self.m, &self.dm, eta, &mut self.scratch, c.as_mut_slice());
    }

    fn tip_jacobians(&mut self, q: &[f64], jac: &mut [TipJacobian]) {
        self.kin.update(&self.model, q);
        for (a, j) in jac.iter_mut().enumerate() {
            tip_jacobian(
                &self.model,
                &self.kin,
                a,
                j.base.as_mut_slice(),
                j.joints.as_mut_slice(),
            );
        }
    }

    fn tip_poses(&mut self, q: &[f64], poses: &mut [Pose<f64>]) {
        self.kin.update(&self.model, q);
        for (a, p) in poses.iter_mut().enumerate() {
            *p = self.kin.tip_pose(&self.model, a);
        }
    }

    fn tip_bias_accelerations(&mut self, q: &[f64], eta: &[f64], acc: &mut [[f64; 6]]) {
        self.kin.update(&self.model, q);
        for (a, out) in acc.iter_mut().enumerate() {
            *out = tip_bias_acceleration(&self.model, &self.kin, a, eta);
        }
    }

    fn boxed_clone(&self) -> Box<dyn Dynamics> {
        Box::new(self.clone())
    }

    fn backend_name(&self) -> &'static str {
        "generic"
    }
}
