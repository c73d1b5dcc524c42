//! The generalised inertia matrix M(q) of the explicit model.
//!
//! The paper writes M = sum_i Gamma_i^T M_i Gamma_i (eqs. 17-22), with
//! Gamma_i mapping eta to the twist of body i. Carried to base coordinates
//! (the kinetic energy does not depend on the frame), body i has inertia
//! I_i (about the base origin) and Gamma_i = [1_6, s_1, .., s_i, 0..] over its
//! chain, so the sum regroups exactly into composite inertias
//! Ic_k = sum over links k.. of the arm of I_i:
//!
//! - base block:       I_0 + sum over arms of Ic_(first link)
//! - base-joint column: F_k = Ic_k s_k
//! - joint-joint entry: M_jk = s_j . F_k for j before k on the same arm, 0 across arms.

use super::kinematics::Kinematics;
use super::spatial_ops::{Spatial, dot6, flat, inertia_mul, unit};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::BodyInertia;

/// Composite inertias (base coordinates) and the momenta F_k = Ic_k s_k.
#[derive(Debug, Clone)]
pub struct Composite<S> {
    /// Ic_k: link k and every link after it on its arm, about the base origin.
    pub links: Vec<BodyInertia<S>>,
    /// The whole robot about the base origin: the base block of M.
    pub total: BodyInertia<S>,
    /// F_k = Ic_k s_k.
    pub momenta: Vec<Spatial<S>>,
}

impl<S: Scalar> Composite<S> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        Composite {
            links: vec![BodyInertia::zero(); model.dof()],
            total: BodyInertia::zero(),
            momenta: vec![[[S::zero(); 3]; 2]; model.dof()],
        }
    }

    /// Composite inertias for the link poses in `kin`.
    pub fn update(&mut self, model: &Model, kin: &Kinematics<S>) {
        let mut total = BodyInertia::constant(&model.base);
        for arm in &model.arms {
            let mut outer: Option<BodyInertia<S>> = None;
            for k in arm.joints.clone().rev() {
                let l = &kin.links[k];
                let own = BodyInertia::constant(&model.links[k].inertia).transformed(&l.rotation, l.origin);
                let ic = match outer {
                    Some(o) => own.plus(&o),
                    None => own,
                };
                self.momenta[k] = inertia_mul(&ic, &l.motion());
                self.links[k] = ic;
                outer = Some(ic);
            }
            if let Some(o) = outer {
                total = total.plus(&o);
            }
        }
        self.total = total;
    }
}

/// Writes M (column-major, (6+n) x (6+n), both triangles) into `out`.
pub fn mass_matrix<S: Scalar>(model: &Model, kin: &Kinematics<S>, comp: &Composite<S>, out: &mut [S]) {
    let nv = model.nv();
    debug_assert_eq!(out.len(), nv * nv);
    out.fill(S::zero());
    for c in 0..6 {
        let col = flat(&inertia_mul(&comp.total, &unit(c)));
        out[c * nv..c * nv + 6].copy_from_slice(&col);
    }
    for arm in &model.arms {
        for k in arm.joints.clone() {
            let f = flat(&comp.momenta[k]);
            for (r, fr) in f.iter().enumerate() {
                out[r + (6 + k) * nv] = *fr;
                out[(6 + k) + r * nv] = *fr;
            }
            for j in arm.joints.start..=k {
                let m = dot6(&kin.links[j].motion(), &comp.momenta[k]);
                out[(6 + j) + (6 + k) * nv] = m;
                out[(6 + k) + (6 + j) * nv] = m;
            }
        }
    }
}
