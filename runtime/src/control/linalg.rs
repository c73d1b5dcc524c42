//! Small dense linear algebra on preallocated buffers: nothing here allocates.
//!
//! nalgebra's dynamic decompositions (`LU`, `Cholesky`, `SVD`) and its
//! dynamic matrix products allocate, and its fixed-size ones stop at sizes
//! known at compile time, so the control step uses these kernels. The
//! matrices are small (tens of rows), row-major and contiguous; every kernel
//! runs over whole rows (dot products and axpys, which the compiler
//! vectorises), never over strided columns.
//!
//! - [`solve_in_place`]: A x = b by Gaussian elimination with partial
//!   pivoting, b carried along (row swaps are contiguous).
//! - [`Cholesky6`]: Hb = L L^T of the 6 x 6 base inertia, and solves with
//!   one or many right-hand sides.
//! - [`gram_cholesky`] / [`cholesky_solve`]: A A^T + l^2 I = L L^T.

/// The sum of `f(a_i, b_i)` over the shorter length, in four interleaved
/// partial sums (one vector register: a sum in strict order cannot be
/// vectorised).
#[inline]
pub fn paired_sum(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ac.remainder().iter().zip(bc.remainder()).map(|(x, y)| f(*x, *y)).sum();
    for (x, y) in ac.zip(bc) {
        for i in 0..4 {
            acc[i] += f(x[i], y[i]);
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// a . b over the shorter length ([`paired_sum`] of the products).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    paired_sum(a, b, |x, y| x * y)
}

/// y += alpha x.
#[inline]
pub fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += alpha * x);
}

/// Rows `k` and `i > k` of a row-major matrix with rows of `n`.
fn two_rows(data: &mut [f64], n: usize, k: usize, i: usize) -> (&[f64], &mut [f64]) {
    debug_assert!(k < i);
    let (upper, lower) = data.split_at_mut(i * n);
    (&upper[k * n..(k + 1) * n], &mut lower[..n])
}

/// The Cholesky factor L (lower, row-major) of a 6 x 6 SPD matrix, with
/// the reciprocals of its diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cholesky6 {
    l: [[f64; 6]; 6],
    inv_diag: [f64; 6],
}

impl Cholesky6 {
    /// Factors the symmetric `a` (only its lower triangle is read); `None`
    /// if it is not positive definite.
    pub fn new(a: &[[f64; 6]; 6]) -> Option<Self> {
        let mut l = [[0.0; 6]; 6];
        let mut inv_diag = [0.0; 6];
        for i in 0..6 {
            for j in 0..=i {
                let s = a[i][j] - dot(&l[i][..j], &l[j][..j]);
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return None;
                    }
                    l[i][i] = s.sqrt();
                    inv_diag[i] = 1.0 / l[i][i];
                } else {
                    l[i][j] = s * inv_diag[j];
                }
            }
        }
        Some(Cholesky6 { l, inv_diag })
    }

    /// Solves A x = b in place (a block of one column).
    #[inline]
    pub fn solve(&self, b: &mut [f64; 6]) {
        let mut block = b.map(|v| [v]);
        self.solve_block(&mut block);
        *b = block.map(|[v]| v);
    }

    /// Solves A X = B in place for a block of `W` right-hand sides
    /// (`b[i]` holds row i of B on entry), the `W` columns at once.
    #[inline]
    pub fn solve_block<const W: usize>(&self, b: &mut [[f64; W]; 6]) {
        for i in 0..6 {
            for j in 0..i {
                let (bj, l) = (b[j], self.l[i][j]);
                b[i].iter_mut().zip(bj).for_each(|(v, w)| *v -= l * w);
            }
            b[i].iter_mut().for_each(|v| *v *= self.inv_diag[i]);
        }
        for i in (0..6).rev() {
            for j in i + 1..6 {
                let (bj, l) = (b[j], self.l[j][i]);
                b[i].iter_mut().zip(bj).for_each(|(v, w)| *v -= l * w);
            }
            b[i].iter_mut().for_each(|v| *v *= self.inv_diag[i]);
        }
    }
}

/// Y = A A^T + lambda2 I for the row-major k x n `a`, factored in place
/// into its Cholesky factor (lower, row-major k x k `y`). `false` if it is
/// not positive definite.
pub fn gram_cholesky(a: &[f64], k: usize, n: usize, lambda2: f64, y: &mut [f64]) -> bool {
    for i in 0..k {
        let ri = &a[i * n..(i + 1) * n];
        for j in 0..=i {
            let g = dot(ri, &a[j * n..(j + 1) * n]) + if i == j { lambda2 } else { 0.0 };
            let s = g - dot(&y[i * k..i * k + j], &y[j * k..j * k + j]);
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return false;
                }
                y[i * k + i] = s.sqrt();
            } else {
                y[i * k + j] = s / y[j * k + j];
            }
        }
    }
    true
}

/// Solves L L^T x = b in place with the factor of [`gram_cholesky`].
pub fn cholesky_solve(l: &[f64], k: usize, b: &mut [f64]) {
    for i in 0..k {
        b[i] = (b[i] - dot(&l[i * k..i * k + i], &b[..i])) / l[i * k + i];
    }
    for i in (0..k).rev() {
        b[i] /= l[i * k + i];
        let xi = b[i];
        axpy(&mut b[..i], -xi, &l[i * k..i * k + i]);
    }
}

/// Solves A x = b in place by Gaussian elimination with partial pivoting,
/// b carried along (`a` row-major n x n, overwritten; `b` becomes x).
/// `false` if a pivot is zero or not finite.
pub fn solve_in_place(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    for k in 0..n {
        let mut pivot = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            pivot = if v > best { i } else { pivot };
            best = best.max(v);
        }
        let d = a[pivot * n + k];
        if d == 0.0 || !d.is_finite() {
            return false;
        }
        if pivot != k {
            let (upper, lower) = a.split_at_mut(pivot * n);
            upper[k * n..(k + 1) * n].swap_with_slice(&mut lower[..n]);
            b.swap(pivot, k);
        }
        let inv = 1.0 / d;
        a[k * n + k] = inv;
        let (bk, below) = b[k..n].split_first_mut().expect("k < n");
        for (i, bi) in (k + 1..n).zip(below) {
            let (rk, ri) = two_rows(a, n, k, i);
            let l = ri[k] * inv;
            axpy(&mut ri[k + 1..], -l, &rk[k + 1..]);
            *bi -= l * *bk;
        }
    }
    for i in (0..n).rev() {
        let row = &a[i * n..(i + 1) * n];
        b[i] = (b[i] - dot(&row[i + 1..], &b[i + 1..n])) * row[i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn test_matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(rows, cols, |_, _| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
        a.transpose().as_slice().to_vec()
    }

    #[test]
    fn elimination_solves() {
        let a = test_matrix(7, 7, 3);
        let x = DVector::from_fn(7, |i, _| i as f64 - 2.5);
        let mut b = (&a * &x).as_slice().to_vec();
        assert!(solve_in_place(&mut row_major(&a), 7, &mut b));
        for i in 0..7 {
            assert!((b[i] - x[i]).abs() < 1e-12, "{b:?}");
        }
    }

    #[test]
    fn elimination_pivots_past_a_zero_diagonal() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0]);
        let x = DVector::from_row_slice(&[1.0, -2.0, 0.5]);
        let mut b = (&a * &x).as_slice().to_vec();
        assert!(solve_in_place(&mut row_major(&a), 3, &mut b));
        assert!(b.iter().zip(x.iter()).all(|(b, x)| (b - x).abs() < 1e-14), "{b:?}");
    }

    #[test]
    fn elimination_reports_an_exactly_singular_matrix() {
        let mut a = test_matrix(4, 4, 5);
        let row = a.row(1).into_owned();
        a.set_row(3, &(row * 2.0));
        a.set_row(2, &nalgebra::RowDVector::zeros(4));
        assert!(!solve_in_place(&mut row_major(&a), 4, &mut [1.0; 4]));
    }

    fn spd6() -> DMatrix<f64> {
        let b = test_matrix(6, 9, 9);
        &b * b.transpose() + DMatrix::identity(6, 6) * 0.1
    }

    #[test]
    fn cholesky6_solves_one_and_many_right_hand_sides_and_rejects_indefinite_matrices() {
        let a = spd6();
        let rows: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
        let chol = Cholesky6::new(&rows).expect("SPD");
        let x = DVector::from_fn(6, |i, _| (i as f64).sin());
        let mut b: [f64; 6] = std::array::from_fn(|i| (&a * &x)[i]);
        chol.solve(&mut b);
        assert!(b.iter().zip(x.iter()).all(|(b, x)| (b - x).abs() < 1e-10), "{b:?}");
        let xs = test_matrix(6, 4, 11);
        let b = &a * &xs;
        let mut bs: [[f64; 4]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| b[(i, j)]));
        chol.solve_block(&mut bs);
        assert!((0..24).all(|e| (bs[e / 4][e % 4] - xs[(e / 4, e % 4)]).abs() < 1e-10));
        let neg: [[f64; 6]; 6] = rows.map(|r| r.map(|v| -v));
        assert!(Cholesky6::new(&neg).is_none());
    }

    #[test]
    fn the_gram_factor_solves_damped_normal_equations() {
        let a = test_matrix(4, 7, 2);
        let lambda2 = 0.3;
        let g = &a * a.transpose() + DMatrix::identity(4, 4) * lambda2;
        let x = DVector::from_fn(4, |i, _| 1.0 - i as f64);
        let mut y = vec![0.0; 16];
        assert!(gram_cholesky(&row_major(&a), 4, 7, lambda2, &mut y));
        let mut b = (&g * &x).as_slice().to_vec();
        cholesky_solve(&y, 4, &mut b);
        assert!(b.iter().zip(x.iter()).all(|(b, x)| (b - x).abs() < 1e-12), "{b:?}");
        assert!(!gram_cholesky(&[0.0; 8], 2, 4, 0.0, &mut y));
    }
}
