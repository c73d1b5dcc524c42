//! Floating-base recursive Newton-Euler algorithm in body coordinates.
//!
//! An independent route to the equations of motion of SPEC section 3: no
//! composite inertia, no base-coordinate kinematics, no dM/dq. Run with `f64`
//! it checks the explicit model; run with a symbolic scalar it gives the
//! generator a cheap C(q, eta) (the operation count is linear in n, where the
//! explicit route costs O(n^3)).
//!
//! # Frames and transforms
//!
//! Every body is described in its own frame (the paper's frames C_i). The
//! base twist is V_0 = [v0; w0], the first six entries of eta. Link i has the
//! constant joint placement (C_i, r_i) in its parent frame and the link frame
//! is the joint frame turned by Rz(q_i), so with E_i = C_i Rz(q_i)
//! (link axes in parent components) the motion transform parent -> link is
//!
//! ```text
//! X_i [v; w] = [E_i^T (v + w x r_i); E_i^T w]
//! ```
//!
//! and the force transform link -> parent is its dual
//! X_i^* [f; n] = [E_i f; E_i n + r_i x E_i f]. E_i^T u is computed as
//! Rz(q_i)^T (C_i^T u): a constant product (whose zeros the symbolic engine
//! folds for right-angle placements) and a planar rotation of two
//! components, with `sin_cos(q_i)` evaluated once per link.
//!
//! # The recursion
//!
//! With the joint axis S = [0; 0; 0; 0; 0; 1] (local z, eq. 5):
//!
//! ```text
//! outward:  V_i = X_i V_p + S qd_i
//!           A_i = X_i A_p + S qdd_i + V_i x (S qd_i)
//!           f_i = I_i A_i + V_i x* (I_i V_i)
//! inward:   tau_i = S^T f_i = (f_i)_n,z,     f_p += X_i^* f_i
//! base:     [F0; T0] = I_0 A_0 + V_0 x* (I_0 V_0) + sum over children X^* f
//! ```
//!
//! with `x` and `x*` the spatial motion and force cross products and I_i the
//! 6x6 spatial inertia about the frame origin, [m 1, -[h]x; [h]x, I_o]. The
//! term V_i x (S qd_i) = qd_i [v_y, -v_x, 0; w_y, -w_x, 0] needs only four
//! products.
//!
//! # Why this is M eta' + C in the conventions of SPEC section 3
//!
//! For a frame fixed in a moving body, the spatial acceleration expressed in
//! that frame is the time derivative of the body-frame components of its twist
//! (the frame's own motion adds V x V = 0). So A_0 = d/dt [v0; w0] = the first
//! six entries of eta', and the joint accelerations are the rest of eta'.
//!
//! Each f_i is the rate of change of body i's momentum h_i = I_i V_i,
//! f_i = d/dt h_i + V_i x* h_i in body coordinates (Newton-Euler). Summing
//! the inward pass, the base row is the wrench on the base at its origin,
//! base components:
//!
//! ```text
//! [F0; T0] = d/dt [p; L] + V_0 x* [p; L] = d/dt [p; L] + [w0 x p; w0 x L + v0 x p]
//! ```
//!
//! with [p; L] = sum_i X_0i^* h_i = dT/dV_0 the system momentum in base
//! coordinates, i.e. the first six rows of M eta: the quasi-Lagrange
//! (Kirchhoff) equation of the base, eq. (25) as SPEC section 3 corrects it.
//! The joint rows S^T f_i are the joint torques of the d'Alembert principle,
//! equal to Lagrange's equations (24). The result is linear in eta' with
//! coefficient M(q) (inverse_dynamics(q, 0, e_i) is column i of M), and its
//! value at eta' = 0 is C(q, eta); [`Rnea::bias`] computes only that.

use super::joint_transform::{to_child, to_parent};
use super::spatial_ops::{Spatial, cross_force, flat, inertia_mul};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{BodyInertia, Vec3, add};

/// The RNEA workspace: per-link sines and cosines, twists, accelerations and
/// forces, sized once for a model.
#[derive(Debug, Clone)]
pub struct Rnea<S> {
    links: Vec<LinkWork<S>>,
}

/// Intermediate values of one link.
#[derive(Debug, Clone, Copy)]
struct LinkWork<S> {
    sin_cos: (S, S),
    twist: Spatial<S>,
    accel: Spatial<S>,
    force: Spatial<S>,
}

impl<S: Scalar> LinkWork<S> {
    fn zero() -> Self {
        let o = S::zero();
        LinkWork {
            sin_cos: (o, o),
            twist: [[o; 3]; 2],
            accel: [[o; 3]; 2],
            force: [[o; 3]; 2],
        }
    }
}

impl<S: Scalar> Rnea<S> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        Rnea {
            links: vec![LinkWork::zero(); model.dof()],
        }
    }

    /// `[F0; T0; tau] = M(q) eta_dot + C(q, eta)`, SPEC section 3
    /// conventions, written into `out` (6 + n values).
    pub fn inverse_dynamics(&mut self, model: &Model, q: &[S], eta: &[S], eta_dot: &[S], out: &mut [S]) {
        debug_assert_eq!(eta_dot.len(), model.nv());
        self.run(model, q, eta, Some(eta_dot), out);
    }

    /// `C(q, eta)`: [`Rnea::inverse_dynamics`] with `eta_dot = 0`, the zero
    /// terms skipped.
    pub fn bias(&mut self, model: &Model, q: &[S], eta: &[S], out: &mut [S]) {
        self.run(model, q, eta, None, out);
    }

    fn run(&mut self, model: &Model, q: &[S], eta: &[S], eta_dot: Option<&[S]>, out: &mut [S]) {
        debug_assert_eq!(q.len(), model.dof());
        debug_assert_eq!(eta.len(), model.nv());
        debug_assert_eq!(out.len(), model.nv());
        let base_twist = spatial(&eta[..6]);
        let base_accel = eta_dot.map(|a| spatial(&a[..6]));
        self.outward(model, q, eta, eta_dot, &base_twist, base_accel.as_ref());
        let base = BodyInertia::constant(&model.base);
        let mut f0 = body_force(&base, &base_twist, base_accel.as_ref());
        for (k, link) in model.links.iter().enumerate().rev() {
            let w = self.links[k];
            out[6 + k] = w.force[1][2];
            let f = to_parent(&link.joint, w.sin_cos, &w.force);
            let target = match link.parent {
                Some(p) => &mut self.links[p].force,
                None => &mut f0,
            };
            *target = add6(target, &f);
        }
        out[..6].copy_from_slice(&flat(&f0));
    }

    /// Twists, accelerations and body forces of every link, outwards.
    fn outward(
        &mut self,
        model: &Model,
        q: &[S],
        eta: &[S],
        eta_dot: Option<&[S]>,
        base_twist: &Spatial<S>,
        base_accel: Option<&Spatial<S>>,
    ) {
        for (k, link) in model.links.iter().enumerate() {
            let sc = q[k].sin_cos();
            let (pv, pa) = match link.parent {
                Some(p) => (self.links[p].twist, Some(self.links[p].accel)),
                None => (*base_twist, base_accel.copied()),
            };
            let qd = eta[6 + k];
            let mut twist = to_child(&link.joint, sc, &pv);
            let c = velocity_product(&twist, qd);
            twist[1][2] += qd;
            let mut accel = match pa {
                Some(a) => add6(&to_child(&link.joint, sc, &a), &c),
                None => c,
            };
            if let Some(ed) = eta_dot {
                accel[1][2] += ed[6 + k];
            }
            let inertia = BodyInertia::constant(&link.inertia);
            self.links[k] = LinkWork {
                sin_cos: sc,
                twist,
                accel,
                force: body_force(&inertia, &twist, Some(&accel)),
            };
        }
    }
}

/// `I A + V x* (I V)`; `A = None` means zero acceleration.
fn body_force<S: Scalar>(i: &BodyInertia<S>, v: &Spatial<S>, a: Option<&Spatial<S>>) -> Spatial<S> {
    let gyro = cross_force(v, &inertia_mul(i, v));
    match a {
        Some(a) => add6(&inertia_mul(i, a), &gyro),
        None => gyro,
    }
}

/// `V x (S qd)` for the joint axis S = local z: `qd [v_y, -v_x, 0; w_y, -w_x, 0]`.
/// Only the x and y components of `V` enter, so the twist before or after
/// adding `S qd` gives the same result.
fn velocity_product<S: Scalar>(v: &Spatial<S>, qd: S) -> Spatial<S> {
    let o = S::zero();
    let planar = |u: &Vec3<S>| [qd * u[1], -(qd * u[0]), o];
    [planar(&v[0]), planar(&v[1])]
}

fn add6<S: Scalar>(a: &Spatial<S>, b: &Spatial<S>) -> Spatial<S> {
    [add(a[0], b[0]), add(a[1], b[1])]
}

fn spatial<S: Scalar>(x: &[S]) -> Spatial<S> {
    [[x[0], x[1], x[2]], [x[3], x[4], x[5]]]
}
