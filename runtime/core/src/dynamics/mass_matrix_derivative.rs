//! The derivatives dM/dq_k of the explicit model, analytically.
//!
//! Turning joint k turns every body after it rigidly about s_k, so with
//! u fixed, d(Ic u)/dq_k = s_k x* (Ic_k u) - Ic_k (s_k x u) for every
//! composite that contains the subtree of k, and a motion or force vector
//! attached to that subtree (s_l, F_l with l >= k) changes as s_k x (.).
//! An entry s_j . Ic_max s_l only depends on the joints between j and l, so
//! for j <= l (the base counting as the root):
//!
//! - k <= j:      0
//! - j < k <= l:  s_j . (s_k x* F_l)
//! - k > l:       s_j . (s_k x* (Ic_k s_l) - Ic_k (s_k x s_l))
//!
//! dM/dq_k is non-zero only in the base block and in the rows and columns of
//! the arm of joint k. The code generator differentiates M symbolically
//! instead: the two routes are compared in the tests.

use super::kinematics::Kinematics;
use super::mass_matrix::Composite;
use super::spatial_ops::{Spatial, cross_force, dot6, flat, inertia_rate_mul, unit};
use crate::model::Model;
use crate::scalar::Scalar;

/// Writes dM/dq_k (column-major, both triangles) into `out`.
pub fn mass_matrix_derivative<S: Scalar>(
    model: &Model,
    kin: &Kinematics<S>,
    comp: &Composite<S>,
    k: usize,
    out: &mut [S],
) {
    let nv = model.nv();
    debug_assert_eq!(out.len(), nv * nv);
    out.fill(S::zero());
    let arm = &model.arms[model.arm_of(k)];
    let sk = kin.links[k].motion();
    let ick = &comp.links[k];
    let mut set = |r: usize, c: usize, v: S| {
        out[r + c * nv] = v;
        out[c + r * nv] = v;
    };
    for c in 0..6 {
        let col = flat(&inertia_rate_mul(ick, &sk, &unit(c)));
        for (r, v) in col.iter().enumerate().take(c + 1) {
            set(r, c, *v);
        }
    }
    for l in arm.joints.clone() {
        let sl = kin.links[l].motion();
        // The column of l (rows: base, then joints j <= l of the arm).
        let dl: Spatial<S> = if k <= l {
            cross_force(&sk, &comp.momenta[l])
        } else {
            inertia_rate_mul(ick, &sk, &sl)
        };
        for (r, v) in flat(&dl).iter().enumerate() {
            set(r, 6 + l, *v);
        }
        for j in arm.joints.start..=l {
            if k > j {
                set(6 + j, 6 + l, dot6(&kin.links[j].motion(), &dl));
            }
        }
    }
}
