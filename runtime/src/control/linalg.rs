//! Small dense linear algebra on preallocated buffers: nothing here allocates.
//!
//! nalgebra's dynamic decompositions (`LU`, `Cholesky`, `SVD`) and its
//! matrix-matrix products of dynamic size allocate (the products go through
//! `matrixmultiply`, which allocates packing buffers), so the control and
//! simulation loops use these instead. The matrices are small (tens of rows).
//!
//! - [`Lu`]: P A = L U with partial pivoting.
//! - [`cholesky_in_place`] / [`cholesky_solve`]: A = U^T U for SPD A.
//! - [`mul_add`], [`mul_nt_add`]: C += alpha op(A) op(B).
//!
//! Matrices are column-major and contiguous; the kernels run over whole
//! column slices (dot products and axpys) rather than element indexing.

use nalgebra::DMatrix;

/// a . b.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// y += alpha x.
fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += alpha * x);
}

/// Columns `k < j` of a column-major `n x n` matrix: (column k, column j).
fn two_columns(data: &mut [f64], n: usize, k: usize, j: usize) -> (&[f64], &mut [f64]) {
    debug_assert!(k < j);
    let (left, right) = data.split_at_mut(j * n);
    (&left[k * n..(k + 1) * n], &mut right[..n])
}

/// An LU factorisation with partial pivoting, P A = L U, in its own storage.
#[derive(Debug, Clone)]
pub struct Lu {
    lu: DMatrix<f64>,
    /// Row `i` of P A is row `perm[i]` of A.
    perm: Vec<usize>,
}

impl Lu {
    /// A workspace for `n x n` matrices.
    pub fn new(n: usize) -> Self {
        Lu {
            lu: DMatrix::zeros(n, n),
            perm: (0..n).collect(),
        }
    }

    /// Factorises `a` (copied). Returns `false` if `a` is exactly singular.
    /// Column-oriented: every update is an axpy on a contiguous column.
    pub fn factor(&mut self, a: &DMatrix<f64>) -> bool {
        let n = self.lu.nrows();
        debug_assert_eq!(a.shape(), (n, n));
        self.lu.copy_from(a);
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let col = &self.lu.as_slice()[k * n..(k + 1) * n];
            let pivot = (k..n)
                .max_by(|&i, &j| col[i].abs().total_cmp(&col[j].abs()))
                .unwrap_or(k);
            let d = col[pivot];
            if d == 0.0 || !d.is_finite() {
                return false;
            }
            if pivot != k {
                self.lu.swap_rows(pivot, k);
                self.perm.swap(pivot, k);
            }
            let data = self.lu.as_mut_slice();
            data[k * n + k + 1..(k + 1) * n].iter_mut().for_each(|l| *l /= d);
            for j in k + 1..n {
                let (ck, cj) = two_columns(data, n, k, j);
                let ukj = cj[k];
                if ukj != 0.0 {
                    axpy(&mut cj[k + 1..], -ukj, &ck[k + 1..]);
                }
            }
        }
        true
    }

    /// Solves A x = b in place (after a successful [`Lu::factor`]).
    pub fn solve(&self, b: &mut [f64], tmp: &mut [f64]) {
        let n = self.lu.nrows();
        let data = self.lu.as_slice();
        let y = &mut tmp[..n];
        for (i, y) in y.iter_mut().enumerate() {
            *y = b[self.perm[i]];
        }
        for j in 0..n {
            let yj = y[j];
            axpy(&mut y[j + 1..], -yj, &data[j * n + j + 1..(j + 1) * n]);
        }
        for j in (0..n).rev() {
            y[j] /= data[j * n + j];
            let xj = y[j];
            axpy(&mut y[..j], -xj, &data[j * n..j * n + j]);
        }
        b[..n].copy_from_slice(y);
    }
}

/// Factorises the SPD matrix `a` = U^T U in place, U upper triangular in
/// the upper triangle (only the upper triangle of `a` is read). Returns
/// `false` (and leaves `a` partly overwritten) if a pivot is not positive,
/// i.e. `a` is not positive definite to working precision.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    let data = a.as_mut_slice();
    for j in 0..n {
        for k in 0..j {
            let (ck, cj) = two_columns(data, n, k, j);
            cj[k] = (cj[k] - dot(&ck[..k], &cj[..k])) / ck[k];
        }
        let cj = &mut data[j * n..(j + 1) * n];
        let d = cj[j] - dot(&cj[..j], &cj[..j]);
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        cj[j] = d.sqrt();
    }
    true
}

/// Solves U^T U x = b in place with the factor of [`cholesky_in_place`].
pub fn cholesky_solve(u: &DMatrix<f64>, b: &mut [f64]) {
    let n = u.nrows();
    let data = u.as_slice();
    for i in 0..n {
        let col = &data[i * n..(i + 1) * n];
        b[i] = (b[i] - dot(&col[..i], &b[..i])) / col[i];
    }
    for j in (0..n).rev() {
        b[j] /= data[j * n + j];
        let xj = b[j];
        axpy(&mut b[..j], -xj, &data[j * n..j * n + j]);
    }
}

/// C += alpha A B.
pub fn mul_add(c: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (m, k) = a.shape();
    debug_assert_eq!((m, b.ncols(), k), (c.nrows(), c.ncols(), b.nrows()));
    let a = a.as_slice();
    for (cj, bj) in c.as_mut_slice().chunks_exact_mut(m).zip(b.as_slice().chunks_exact(k)) {
        for (l, blj) in bj.iter().enumerate() {
            if *blj != 0.0 {
                axpy(cj, alpha * blj, &a[l * m..(l + 1) * m]);
            }
        }
    }
}

/// C += alpha A B^T.
pub fn mul_nt_add(c: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (m, k) = a.shape();
    debug_assert_eq!((m, b.nrows(), k), (c.nrows(), c.ncols(), b.ncols()));
    let (a, b, nb) = (a.as_slice(), b.as_slice(), b.nrows());
    for l in 0..k {
        let al = &a[l * m..(l + 1) * m];
        for (j, cj) in c.as_mut_slice().chunks_exact_mut(m).enumerate() {
            let bjl = b[l * nb + j];
            if bjl != 0.0 {
                axpy(cj, alpha * bjl, al);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn test_matrix(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(n, n, |_, _| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    #[test]
    fn lu_solves() {
        let a = test_matrix(7, 3);
        let x = DVector::from_fn(7, |i, _| i as f64 - 2.5);
        let mut lu = Lu::new(7);
        assert!(lu.factor(&a));
        let mut tmp = vec![0.0; 7];
        let mut b = (&a * &x).as_slice().to_vec();
        lu.solve(&mut b, &mut tmp);
        for i in 0..7 {
            assert!((b[i] - x[i]).abs() < 1e-12, "{b:?}");
        }
    }

    #[test]
    fn lu_reports_an_exactly_singular_matrix() {
        let mut a = test_matrix(4, 5);
        let row = a.row(1).into_owned();
        a.set_row(3, &(row * 2.0));
        a.set_row(2, &nalgebra::RowDVector::zeros(4));
        let mut lu = Lu::new(4);
        assert!(!lu.factor(&a));
    }

    #[test]
    fn cholesky_solves_spd_systems_and_rejects_indefinite_ones() {
        let b = test_matrix(6, 9);
        let a = &b * b.transpose() + DMatrix::identity(6, 6) * 0.1;
        let x = DVector::from_fn(6, |i, _| (i as f64).sin());
        let mut l = a.clone();
        assert!(cholesky_in_place(&mut l));
        let mut rhs = (&a * &x).as_slice().to_vec();
        cholesky_solve(&l, &mut rhs);
        for i in 0..6 {
            assert!((rhs[i] - x[i]).abs() < 1e-10);
        }
        let mut bad = -a;
        assert!(!cholesky_in_place(&mut bad));
    }

    #[test]
    fn products_match_nalgebra() {
        let a = test_matrix(5, 1).columns(0, 3).into_owned();
        let b = test_matrix(5, 2).columns(0, 4).into_owned();
        let mut d = DMatrix::zeros(5, 5);
        mul_nt_add(&mut d, -1.0, &a, &a);
        assert!((d + &a * a.transpose()).norm() < 1e-14);
        let mut e = DMatrix::zeros(3, 4);
        mul_add(&mut e, 1.0, &a.transpose(), &b);
        assert!((e - a.transpose() * &b).norm() < 1e-14);
        let mut f = DMatrix::zeros(3, 4);
        mul_nt_add(&mut f, 0.5, &a.transpose(), &b.transpose());
        assert!((f - a.transpose() * &b * 0.5).norm() < 1e-14);
    }
}
