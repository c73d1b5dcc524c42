//! The composite-rigid-body algorithm in body coordinates (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, section 6.2), for the generator.
//!
//! A second route to the explicit model's M (which [`super::mass_matrix`]
//! builds from base-frame composites): every composite inertia is held in
//! its own link frame, so carrying it to the parent costs a turn about the
//! joint's z axis and a constant placement (a signed permutation and a short
//! offset for right-angle placements, which the symbolic engine folds).
//! With the frames and transforms of [`super::rnea`]:
//!
//! ```text
//! Ic_k = I_k + sum over children j of X_j^* Ic_j X_j     (inwards)
//! F = Ic_k S_k,  M_kk = S_k^T F                          (S_k = local z rotation)
//! F <- X_i^* F,  M_ik = S_i^T F  for each ancestor i of k, up the arm
//! F <- X^* F at the base: column k of the base rows of M
//! ```
//!
//! and the base block is the whole robot's composite about the base origin.
//! S^T F is the z component of F's moment, so the joint entries are read,
//! not computed.

use super::joint_transform::{rz, to_parent};
use super::spatial_ops::{Spatial, flat, inertia_mul, unit};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{BodyInertia, mconst, vconst};

/// The composite inertias, each in its own link frame (workspace).
#[derive(Debug, Clone)]
pub struct Crba<S> {
    composite: Vec<BodyInertia<S>>,
    sin_cos: Vec<(S, S)>,
}

impl<S: Scalar> Crba<S> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        Crba {
            composite: vec![BodyInertia::zero(); model.dof()],
            sin_cos: vec![(S::zero(), S::one()); model.dof()],
        }
    }

    /// Writes M(q) (column-major, both triangles) into `out`.
    pub fn mass_matrix(&mut self, model: &Model, q: &[S], out: &mut [S]) {
        let nv = model.nv();
        debug_assert_eq!(q.len(), model.dof());
        debug_assert_eq!(out.len(), nv * nv);
        out.fill(S::zero());
        let total = self.composites(model, q);
        for c in 0..6 {
            let col = flat(&inertia_mul(&total, &unit(c)));
            out[c * nv..c * nv + 6].copy_from_slice(&col);
        }
        for k in 0..model.dof() {
            let ic = &self.composite[k];
            let [xz, yz, zz] = [ic.i[4], ic.i[5], ic.i[2]];
            // Ic S for S = [0; e_z]: [-(h x e_z); I e_z].
            let mut f: Spatial<S> = [[-ic.h[1], ic.h[0], S::zero()], [xz, yz, zz]];
            out[(6 + k) * (nv + 1)] = zz;
            let mut j = k;
            loop {
                let link = &model.links[j];
                f = to_parent(&link.joint, self.sin_cos[j], &f);
                match link.parent {
                    Some(p) => {
                        out[(6 + p) + (6 + k) * nv] = f[1][2];
                        out[(6 + k) + (6 + p) * nv] = f[1][2];
                        j = p;
                    }
                    None => break,
                }
            }
            for (r, fr) in flat(&f).into_iter().enumerate() {
                out[r + (6 + k) * nv] = fr;
                out[(6 + k) + r * nv] = fr;
            }
        }
    }

    /// Fills `composite` (link frames) and returns the whole robot's
    /// composite about the base origin.
    fn composites(&mut self, model: &Model, q: &[S]) -> BodyInertia<S> {
        for (k, link) in model.links.iter().enumerate() {
            self.sin_cos[k] = q[k].sin_cos();
            self.composite[k] = BodyInertia::constant(&link.inertia);
        }
        let mut total = BodyInertia::constant(&model.base);
        for (k, link) in model.links.iter().enumerate().rev() {
            let seen = turned(&self.composite[k], self.sin_cos[k])
                .transformed(&mconst(link.joint.rotation), vconst(link.joint.origin));
            match link.parent {
                Some(p) => self.composite[p] = self.composite[p].plus(&seen),
                None => total = total.plus(&seen),
            }
        }
        total
    }
}

/// The body seen from the joint frame, given in the link frame turned by
/// Rz(q) about their common z axis: `Rz I Rz^T`, `Rz h`, written with the
/// double angle (`c2 = c^2 - s^2`, `s2 = 2 s c`) as a symmetric 2-D rotation.
fn turned<S: Scalar>(b: &BodyInertia<S>, sc: (S, S)) -> BodyInertia<S> {
    let (s, c) = sc;
    let [xx, yy, zz, xy, xz, yz] = b.i;
    let c2 = c * c - s * s;
    let s2 = S::constant(2.0) * (s * c);
    let half = S::constant(0.5);
    let mean = half * (xx + yy);
    let diff = half * (xx - yy);
    let t = diff * c2 - xy * s2;
    let [xz2, yz2, _] = rz(sc, [xz, yz, zz]);
    BodyInertia {
        mass: b.mass,
        h: rz(sc, b.h),
        i: [mean + t, mean - t, zz, diff * s2 + xy * c2, xz2, yz2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::RobotDescription;
    use crate::dynamics::kinematics::Kinematics;
    use crate::dynamics::mass_matrix::{Composite, mass_matrix};

    /// The explicit model's M at `q`.
    fn explicit(model: &Model, q: &[f64]) -> Vec<f64> {
        let mut kin = Kinematics::new(model);
        kin.update(model, q);
        let mut comp = Composite::new(model);
        comp.update(model, &kin);
        let mut m = vec![0.0; model.nv() * model.nv()];
        mass_matrix(model, &kin, &comp, &mut m);
        m
    }

    #[test]
    fn equals_the_explicit_model_on_every_shipped_robot() {
        let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        let mut checked = 0;
        for entry in std::fs::read_dir(robots).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "yaml") {
                continue;
            }
            let model = Model::new(&RobotDescription::from_file(&path).unwrap());
            let mut crba = Crba::new(&model);
            for trial in 0..50 {
                let q: Vec<f64> = (0..model.dof())
                    .map(|k| 3.0 * ((trial * 31 + k * 17) as f64 * 0.37).sin())
                    .collect();
                let expect = explicit(&model, &q);
                let mut m = vec![0.0; expect.len()];
                crba.mass_matrix(&model, &q, &mut m);
                let scale = expect.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                for (i, (a, e)) in m.iter().zip(&expect).enumerate() {
                    assert!(
                        (a - e).abs() <= 1e-13 * scale,
                        "{}: entry {i}: {a} vs {e}",
                        path.display()
                    );
                }
            }
            checked += 1;
        }
        assert!(checked >= 3, "only {checked} robots found");
    }
}
