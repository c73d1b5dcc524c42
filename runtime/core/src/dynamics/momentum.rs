//! System momentum and kinetic energy.

use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};

/// Linear and angular momentum of the whole system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// Linear momentum.
    pub linear: Vector3<f64>,
    /// Angular momentum about the reference point.
    pub angular: Vector3<f64>,
}

/// `[p; L]` = the first six rows of M eta: momentum in base-frame
/// components, angular momentum about the base origin.
pub fn base_momentum(m: &DMatrix<f64>, eta: &[f64]) -> Momentum {
    let nv = eta.len();
    let row = |r: usize| (0..nv).map(|j| m[(r, j)] * eta[j]).sum::<f64>();
    Momentum {
        linear: Vector3::new(row(0), row(1), row(2)),
        angular: Vector3::new(row(3), row(4), row(5)),
    }
}

/// The momentum in inertial components, angular momentum about the inertial
/// origin, for a base at `r0` with attitude `quat` (base -> inertial).
pub fn inertial_momentum(base: &Momentum, r0: &Vector3<f64>, quat: &UnitQuaternion<f64>) -> Momentum {
    let r: Matrix3<f64> = quat.to_rotation_matrix().into_inner();
    let p = r * base.linear;
    Momentum {
        linear: p,
        angular: r * base.angular + r0.cross(&p),
    }
}

/// Kinetic energy 1/2 eta^T M eta.
pub fn kinetic_energy(m: &DMatrix<f64>, eta: &[f64]) -> f64 {
    let nv = eta.len();
    let mut t = 0.0;
    for i in 0..nv {
        for j in 0..nv {
            t += eta[i] * m[(i, j)] * eta[j];
        }
    }
    0.5 * t
}
