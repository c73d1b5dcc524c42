//! Sparse L^T D L factorisation of the mass matrix along the kinematic tree
//! (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, section 6.5).
//!
//! Number the velocities so that every parent comes before its children:
//! the six base velocities form a chain 0 -> 1 -> .. -> 5, the first joint of
//! each arm hangs from 5, and every other joint from the previous joint of its
//! arm. M_ij is then zero unless i is an ancestor of j or the reverse, and
//! M = L^T D L with L unit lower triangular *of the same sparsity*: no
//! fill-in. Factoring costs sum over velocities of depth^2 / 2, against n^3/6
//! for a dense Cholesky: for two 6-joint arms on a base, about 4x less, and no
//! work at all across arms. A chain parent array gives the dense
//! factorisation, so one algorithm serves both.

use nalgebra::DMatrix;

use crate::model::Model;
use crate::scalar::Scalar;

/// Parent of a root velocity.
pub const ROOT: usize = usize::MAX;

/// The parent array of `model`'s velocities (see the module docs).
pub fn velocity_parents(model: &Model) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..6usize).map(|i| i.wrapping_sub(1)).collect();
    parent.extend(model.links.iter().map(|l| l.parent.map_or(5, |p| 6 + p)));
    parent
}

/// Factors `h` (column-major, symmetric, nv x nv) in place: afterwards
/// `h[k + i nv]` (i an ancestor of k) holds L_ki and the diagonal holds
/// 1 / D_k. Entries outside the tree's sparsity are left alone.
pub fn factor_in_place<S: Scalar>(parent: &[usize], h: &mut [S]) {
    let nv = parent.len();
    for k in (0..nv).rev() {
        let inv = S::one() / h[k + k * nv];
        let mut i = parent[k];
        while i != ROOT {
            let a = h[k + i * nv] * inv;
            let mut j = i;
            while j != ROOT {
                h[i + j * nv] = h[i + j * nv] - a * h[k + j * nv];
                j = parent[j];
            }
            h[k + i * nv] = a;
            i = parent[i];
        }
        h[k + k * nv] = inv;
    }
}

/// Solves M x = b in place (`x` holds b on entry) with the factors of
/// [`factor_in_place`].
pub fn solve_in_place<S: Scalar>(parent: &[usize], h: &[S], x: &mut [S]) {
    let nv = parent.len();
    for i in (0..nv).rev() {
        let mut j = parent[i];
        while j != ROOT {
            x[j] = x[j] - h[i + j * nv] * x[i];
            j = parent[j];
        }
    }
    for (i, xi) in x.iter_mut().enumerate() {
        *xi = *xi * h[i + i * nv];
    }
    for i in 0..nv {
        subtract_ancestors(parent, h, x, i, parent[i]);
    }
}

/// `x[i] -= L_ij x[j]` for `j` and every ancestor of `j`, root first: the
/// last term is then the parent's, the one that becomes final last, so the
/// chain of each `x[i]` waits for it only once (the critical path of the
/// unrolled solve grows with the depth, not with its square).
fn subtract_ancestors<S: Scalar>(parent: &[usize], h: &[S], x: &mut [S], i: usize, j: usize) {
    if j == ROOT {
        return;
    }
    subtract_ancestors(parent, h, x, i, parent[j]);
    x[i] = x[i] - h[i + j * parent.len()] * x[j];
}

/// Whether a diagonal entry of the factors, 1 / D_k, is a positive finite
/// pivot (M is positive definite when every one is).
pub fn is_positive_pivot(inverse_pivot: f64) -> bool {
    inverse_pivot > 0.0 && inverse_pivot.is_finite()
}

/// Factorisation workspace: the parent array and the factors.
#[derive(Debug, Clone)]
pub struct TreeFactorization {
    parent: Vec<usize>,
    /// Factors of the last M (see [`factor_in_place`]).
    h: Vec<f64>,
}

impl TreeFactorization {
    /// The factorisation that follows the branches of `model`.
    pub fn for_model(model: &Model) -> Self {
        Self::with_parents(velocity_parents(model))
    }

    /// A dense factorisation of an `nv` x `nv` matrix (a chain).
    pub fn dense(nv: usize) -> Self {
        Self::with_parents((0..nv).map(|i| i.wrapping_sub(1)).collect())
    }

    fn with_parents(parent: Vec<usize>) -> Self {
        let nv = parent.len();
        debug_assert!(parent.iter().enumerate().all(|(i, &p)| p == ROOT || p < i));
        TreeFactorization {
            parent,
            h: vec![0.0; nv * nv],
        }
    }

    fn nv(&self) -> usize {
        self.parent.len()
    }

    /// The parent array it factors along.
    pub fn parents(&self) -> &[usize] {
        &self.parent
    }

    /// The factors of the last M (see [`factor_in_place`]).
    pub fn factors(&self) -> &[f64] {
        &self.h
    }

    /// The factor buffer, for a backend that factors by other means
    /// (generated code writes the same layout).
    pub fn factors_mut(&mut self) -> &mut [f64] {
        &mut self.h
    }

    /// Factors the symmetric `m`. Returns `false` if `m` is not positive definite.
    pub fn factor(&mut self, m: &DMatrix<f64>) -> bool {
        debug_assert_eq!(m.nrows(), self.nv());
        self.h.copy_from_slice(m.as_slice());
        factor_in_place(&self.parent, &mut self.h);
        self.is_positive_definite()
    }

    /// Whether the last factorisation had only positive, finite pivots.
    pub fn is_positive_definite(&self) -> bool {
        let nv = self.nv();
        (0..nv).fold(true, |ok, k| ok & is_positive_pivot(self.h[k + k * nv]))
    }

    /// Solves M x = b in place (`x` holds b on entry), with the last factors.
    pub fn solve(&self, x: &mut [f64]) {
        solve_in_place(&self.parent, &self.h, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive definite matrix with the sparsity of `parents`.
    fn tree_matrix(f: &TreeFactorization) -> DMatrix<f64> {
        let nv = f.nv();
        let mut m = DMatrix::zeros(nv, nv);
        for k in 0..nv {
            m[(k, k)] = 10.0 + k as f64;
            let mut i = f.parent[k];
            while i != ROOT {
                let v = 0.3 + 0.1 * ((k * 7 + i * 3) % 5) as f64;
                m[(k, i)] = v;
                m[(i, k)] = v;
                i = f.parent[i];
            }
        }
        m
    }

    #[test]
    fn solves_tree_and_dense_systems_like_a_dense_cholesky() {
        let branched = TreeFactorization::with_parents(vec![ROOT, 0, 1, 1, 3, 2, 5]);
        for mut f in [branched, TreeFactorization::dense(7)] {
            let m = tree_matrix(&f);
            let b: Vec<f64> = (0..7).map(|i| (i as f64 * 0.7).sin()).collect();
            let mut x = b.clone();
            assert!(f.factor(&m));
            f.solve(&mut x);
            let expect = m.clone().cholesky().unwrap().solve(&nalgebra::DVector::from_vec(b));
            for (a, e) in x.iter().zip(expect.iter()) {
                assert!((a - e).abs() < 1e-14, "{a} vs {e}");
            }
        }
    }

    #[test]
    fn refuses_a_matrix_that_is_not_positive_definite() {
        let mut f = TreeFactorization::dense(2);
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!f.factor(&m));
    }
}
