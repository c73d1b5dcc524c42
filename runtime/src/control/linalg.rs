//! Small dense linear algebra on preallocated buffers: nothing here allocates.
//!
//! nalgebra's dynamic decompositions (`LU`, `Cholesky`, `SVD`) and its
//! dynamic matrix products allocate, and its fixed-size ones stop at sizes
//! known at compile time, so the control step uses these kernels. The
//! matrices are small (tens of rows), row-major and contiguous; every kernel
//! runs over whole rows (dot products and axpys, which the compiler
//! vectorises), never over strided columns.
//!
//! - [`gram_cholesky`] / [`cholesky_solve`]: A A^T + l^2 I = L L^T (the
//!   minimum-norm and damped solves of Jh*).
//!
//! The Cholesky factors of Hb and the LU factors of a square Jh* are in
//! [`super::reduction`], written once for one run and for lanes.

/// A size: a constant known at compile time ([`Fixed`]), so that the loops
/// over it unroll and their bounds checks go, or a `usize`.
pub trait Size: Copy {
    /// The size.
    fn get(self) -> usize;
}

/// The size `N`, known at compile time.
#[derive(Clone, Copy)]
pub struct Fixed<const N: usize>;

impl<const N: usize> Size for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

impl Size for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// Whether every value is finite: an integer reduction over all of them
/// (no early exit, so it vectorises), true iff no exponent is all ones
/// (inf and NaN): the exponent field plus one exponent step carries into
/// the sign bit exactly when the field is all ones (three operations a
/// value: and, add, or).
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const STEP: u64 = 0x0010_0000_0000_0000;
    let carries = values.iter().fold(0, |bad, x| bad | ((x.to_bits() & EXPONENT) + STEP));
    carries >> 63 == 0
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn all_finite_is_every_value_is_finite() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
        ];
        for len in 0..12 {
            for at in 0..len.max(1) {
                for x in specials {
                    let mut v = vec![1.5; len];
                    if len > 0 {
                        v[at] = x;
                    }
                    assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()), "{x} at {at} of {len}");
                }
            }
        }
    }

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
