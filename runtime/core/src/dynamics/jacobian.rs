//! Tip Jacobians and the tips' bias acceleration, base coordinates.
//!
//! With p_h the tip position: v_h = v0 + w0 x p_h + sum_j z_j x (p_h - p_j) qd_j,
//! w_h = w0 + sum_j z_j qd_j (paper eqs. 14-16 in base coordinates), so
//! Jb = [1, -[p_h]x; 0, 1] and column j of Jm is [z_j x (p_h - p_j); z_j].
//!
//! The bias acceleration Jdot eta (the time derivative of J at fixed eta,
//! base frame held still) is [w0 x pdot_h + a_h; alpha_e], where pdot_h, a_h
//! are the tip's velocity and (qdd = 0) acceleration relative to the base and
//! alpha_e the last link's relative angular acceleration, from the usual
//! outward recursion.

use super::kinematics::Kinematics;
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Vec3, add, cross, scale, sub};

/// Jb (6x6) and Jm (6 x n_arm) of one arm, column-major.
pub fn tip_jacobian<S: Scalar>(model: &Model, kin: &Kinematics<S>, arm: usize, jb: &mut [S], jm: &mut [S]) {
    let a = &model.arms[arm];
    let ph = kin.tip_pose(model, arm).origin;
    debug_assert_eq!(jb.len(), 36);
    debug_assert_eq!(jm.len(), 6 * a.joints.len());
    jb.fill(S::zero());
    for c in 0..6 {
        jb[c + 6 * c] = S::one();
    }
    // -[p]x in rows 0..3, columns 3..6.
    let skew = [
        [None, Some((2, 1.0)), Some((1, -1.0))],
        [Some((2, -1.0)), None, Some((0, 1.0))],
        [Some((1, 1.0)), Some((0, -1.0)), None],
    ];
    for (r, row) in skew.iter().enumerate() {
        for (c, e) in row.iter().enumerate() {
            if let Some((i, sign)) = e {
                jb[r + 6 * (3 + c)] = S::constant(*sign) * ph[*i];
            }
        }
    }
    for (c, j) in a.joints.clone().enumerate() {
        let l = &kin.links[j];
        let lin = cross(l.axis, sub(ph, l.origin));
        for i in 0..3 {
            jm[i + 6 * c] = lin[i];
            jm[3 + i + 6 * c] = l.axis[i];
        }
    }
}

/// The tip's bias acceleration Jdot eta of one arm: `[linear; angular]`.
pub fn tip_bias_acceleration<S: Scalar>(model: &Model, kin: &Kinematics<S>, arm: usize, eta: &[S]) -> [S; 6] {
    let a = &model.arms[arm];
    let zero = [S::zero(); 3];
    let (mut w, mut alpha, mut vel, mut acc) = (zero, zero, zero, zero);
    let mut prev: Vec3<S> = kin.links[a.joints.start].origin;
    for j in a.joints.clone() {
        let l = &kin.links[j];
        let d = sub(l.origin, prev);
        (vel, acc) = carry(w, alpha, vel, acc, d);
        let wz = scale(eta[6 + j], l.axis);
        alpha = add(alpha, cross(w, wz));
        w = add(w, wz);
        prev = l.origin;
    }
    let ph = kin.tip_pose(model, arm).origin;
    let (vel, acc) = carry(w, alpha, vel, acc, sub(ph, prev));
    let w0 = [eta[3], eta[4], eta[5]];
    let lin = add(cross(w0, vel), acc);
    [lin[0], lin[1], lin[2], alpha[0], alpha[1], alpha[2]]
}

/// Carries a point's velocity and acceleration along a rigid offset `d`.
fn carry<S: Scalar>(w: Vec3<S>, alpha: Vec3<S>, vel: Vec3<S>, acc: Vec3<S>, d: Vec3<S>) -> (Vec3<S>, Vec3<S>) {
    let wd = cross(w, d);
    (add(vel, wd), add(acc, add(cross(alpha, d), cross(w, wd))))
}
