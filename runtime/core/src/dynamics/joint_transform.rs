//! Motion and force transforms across a revolute joint, in body coordinates
//! (the frames and notation of [`super::rnea`]): link i has the constant
//! placement (C_i, r_i) in its parent's frame, and its frame is the joint
//! frame turned by Rz(q_i), so E_i = C_i Rz(q_i) holds the link axes in
//! parent components.

use super::spatial_ops::Spatial;
use crate::model::Frame;
use crate::scalar::Scalar;
use crate::spatial::{Vec3, add, cross, mconst, mul_mtv, mul_mv, vconst};

/// `Rz(q)^T u` from `(sin q, cos q)`.
fn rz_t<S: Scalar>((s, c): (S, S), u: Vec3<S>) -> Vec3<S> {
    [c * u[0] + s * u[1], c * u[1] - s * u[0], u[2]]
}

/// `Rz(q) u` from `(sin q, cos q)`.
pub fn rz<S: Scalar>((s, c): (S, S), u: Vec3<S>) -> Vec3<S> {
    [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]
}

/// Motion transform parent -> link: `[E^T (v + w x r); E^T w]`, `E = C Rz(q)`.
pub fn to_child<S: Scalar>(joint: &Frame, sc: (S, S), m: &Spatial<S>) -> Spatial<S> {
    let c = mconst(joint.rotation);
    let r = vconst(joint.origin);
    let v = add(m[0], cross(m[1], r));
    [rz_t(sc, mul_mtv(&c, v)), rz_t(sc, mul_mtv(&c, m[1]))]
}

/// Force transform link -> parent: `[E f; E n + r x E f]`, `E = C Rz(q)`.
pub fn to_parent<S: Scalar>(joint: &Frame, sc: (S, S), f: &Spatial<S>) -> Spatial<S> {
    let c = mconst(joint.rotation);
    let r = vconst(joint.origin);
    let lin = mul_mv(&c, rz(sc, f[0]));
    let ang = add(mul_mv(&c, rz(sc, f[1])), cross(r, lin));
    [lin, ang]
}
