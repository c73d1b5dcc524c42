//! The nonlinear terms C(q, eta) of the explicit model (SPEC section 3).
//!
//! Lagrange's equations for the joints and the quasi-Lagrange (Kirchhoff)
//! equations for the base give M eta' + C = [F0; T0; tau] with
//!
//! ```text
//! C = Mdot eta - [0_6; (1/2 eta^T dM/dq_k eta)_k] + [w0 x p; w0 x L + v0 x p; 0_n]
//! ```
//!
//! where Mdot = sum_k qdot_k dM/dq_k and [p; L] are the first six rows of
//! M eta. (The paper's eq. 25-26 misplaces the v0 x p term and carries an
//! extra factor 2.)

use crate::scalar::Scalar;
use crate::spatial::{add, cross};

/// Computes C from M, every dM/dq_k (column-major, nv x nv each) and eta.
/// `scratch` holds nv values.
pub fn explicit_bias<S: Scalar>(m: &[S], dm: &[Vec<S>], eta: &[S], scratch: &mut [S], out: &mut [S]) {
    let nv = eta.len();
    let n = nv - 6;
    debug_assert_eq!(dm.len(), n);
    out.fill(S::zero());
    for (k, dmk) in dm.iter().enumerate() {
        mat_vec(dmk, eta, scratch);
        let qd = eta[6 + k];
        let mut quad = S::zero();
        for (r, v) in scratch.iter().enumerate() {
            out[r] += qd * *v;
            quad += eta[r] * *v;
        }
        out[6 + k] = out[6 + k] - S::constant(0.5) * quad;
    }
    mat_vec(m, eta, scratch);
    let p = [scratch[0], scratch[1], scratch[2]];
    let l = [scratch[3], scratch[4], scratch[5]];
    let v0 = [eta[0], eta[1], eta[2]];
    let w0 = [eta[3], eta[4], eta[5]];
    let lin = cross(w0, p);
    let ang = add(cross(w0, l), cross(v0, p));
    for c in 0..3 {
        out[c] += lin[c];
        out[3 + c] += ang[c];
    }
}

/// `y = A x` for a column-major square matrix.
pub fn mat_vec<S: Scalar>(a: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    y.fill(S::zero());
    for (j, xj) in x.iter().enumerate() {
        for (i, yi) in y.iter_mut().enumerate() {
            *yi += a[i + j * n] * *xj;
        }
    }
}
