//! A singularity monitor of bounded cost: the smallest singular value
//! sigma_min of a k x n matrix A (k <= n; here Jh*), exact when it matters
//! and a rigorous lower bound otherwise.
//!
//! # The bound
//!
//! Weyl's inequality for singular values, |sigma_i(A) - sigma_i(B)| <=
//! ||A - B||_2 <= ||A - B||_F, gives, with B the matrix at the last exact
//! evaluation (the reference),
//!
//! ```text
//! sigma_min(A) >= sigma_min(B) - ||A - B||_F,
//! ```
//!
//! at k n multiply-adds. A controller that only needs to know whether
//! sigma_min is above a threshold computes it exactly only when this bound
//! falls below the threshold; between 1-ms control steps Jh* changes little,
//! so the bound stays within a fraction of a percent of sigma_min.
//!
//! # The exact value
//!
//! sigma_min^2 is the smallest eigenvalue of the Gram matrix G = A A^T
//! (k x k, SPD). G, scaled by its trace, is reduced to a tridiagonal T by
//! Householder reflections (Golub & Van Loan, *Matrix Computations*, 4th
//! ed., 8.3.1; 4/3 k^3 flops). The smallest eigenvalue of T is the smallest
//! root of p_k(mu) = det(T - mu I), the last of the leading principal
//! minors p_i of T - mu I: p_0 = 1, p_1 = a_1 - mu,
//! p_i = (a_i - mu) p_{i-1} - b_{i-1}^2 p_{i-2} (their ratios are the
//! pivots of the L D L^T factorisation, d_i = p_i / p_{i-1}). Newton's
//! iteration on it,
//!
//! ```text
//! mu <- mu - p_k / p_k' = mu + 1 / sum_j 1 / (lambda_j - mu),
//! ```
//!
//! started below lambda_1, increases monotonically to lambda_1 without
//! overshooting (each step is at most lambda_1 - mu): all minors stay
//! positive, which is checked (Sturm). The minors' recurrence has no
//! division: its chain is one multiply-add per row, where the pivots' is
//! a division (a fifth of the latency). With G scaled by its trace, the
//! minors are products of k pivots in (0, 1], far from underflow for the
//! tasks here (k <= 24: 1e-7^24 at a condition number of 3,000). It converges quadratically to a
//! simple eigenvalue, and still converges (linearly, halving the distance)
//! when the two smallest nearly coincide, the case of mirrored arms that
//! slowed inverse iteration. The start is the Weyl bound above, squared, so
//! a warm evaluation takes two or three steps.
//!
//! Accuracy: the eigenvalues of G are backward stable to eps ||G||, so
//! sigma_min carries a relative error of about eps (sigma_max/sigma_min)^2,
//! 1e-9 at a condition number of 3,000: far inside the 1e-3 a policy needs.

use spacearm_core::lanes::{Lanes, as_arrays, as_arrays_mut};

use super::linalg::{Fixed, Size, all_finite, paired_sum};

/// Relative tolerance of a running minimum of sigma_min
/// ([`Sample::min_singular_value_below`](crate::sim::Sample::min_singular_value_below)):
/// at the level of the exact value's own rounding error.
pub const MIN_TRACKING_TOLERANCE: f64 = 1e-10;

/// Iteration cap of the Newton iteration (a double eigenvalue needs about
/// 55 halvings to reach machine precision from the cold start 0).
const MAX_NEWTON: usize = 100;

/// The monitor of one matrix shape: reference, scratch.
#[derive(Debug, Clone)]
pub struct SingularityMonitor {
    rows: usize,
    cols: usize,
    /// A at the last exact evaluation (row-major, rows x cols).
    reference: Vec<f64>,
    /// sigma_min of `reference`; NaN before the first exact evaluation.
    reference_sigma: f64,
    /// A^T in blocks: column c of A is `columns[c * nb..(c + 1) * nb]`
    /// (nb = rows / W rounded up; the padding rows are zero).
    columns: Vec<Block>,
    /// G = A A^T / trace, whole and padded the same way: column i is
    /// `gram[i * nb..(i + 1) * nb]`; reduced in place.
    gram: Vec<Block>,
    /// W partial sums of a column of G.
    partial: Vec<Block>,
    /// Diagonal and squared off-diagonal of T.
    diag: Vec<f64>,
    off2: Vec<f64>,
    /// The Householder vector and the update vector of a reduction step.
    v: Vec<Block>,
    w: Vec<Block>,
}

impl SingularityMonitor {
    /// A monitor of `rows x cols` matrices, `rows <= cols`.
    pub fn new(rows: usize, cols: usize) -> Self {
        assert!(
            rows <= cols,
            "sigma_min of a {rows} x {cols} matrix: more rows than columns"
        );
        SingularityMonitor {
            rows,
            cols,
            reference: vec![0.0; rows * cols],
            reference_sigma: f64::NAN,
            columns: vec![Lanes::splat(0.0); cols * rows.div_ceil(W)],
            gram: vec![Lanes::splat(0.0); rows * rows.div_ceil(W)],
            partial: vec![Lanes::splat(0.0); W * rows.div_ceil(W)],
            diag: vec![0.0; rows],
            off2: vec![0.0; rows],
            v: vec![Lanes::splat(0.0); rows.div_ceil(W)],
            w: vec![Lanes::splat(0.0); rows.div_ceil(W)],
        }
    }

    /// A rigorous lower bound on sigma_min(a) (`a` row-major): the
    /// reference's sigma_min minus ||a - reference||_F; -inf before the first
    /// exact evaluation.
    pub fn lower_bound(&self, a: &[f64]) -> f64 {
        if self.reference_sigma.is_nan() {
            return f64::NEG_INFINITY;
        }
        let d2 = paired_sum(a, &self.reference, |x, r| (x - r) * (x - r));
        self.reference_sigma - d2.sqrt()
    }

    /// sigma_min(a) (`a` row-major, rows x cols); `a` becomes the
    /// reference of later bounds. 0 if `a` is rank-deficient, NaN if it is
    /// not finite.
    pub fn exact(&mut self, a: &[f64]) -> f64 {
        assert_eq!(a.len(), self.rows * self.cols);
        let start = self.lower_bound(a).max(0.0);
        let sigma = if all_finite(a) {
            self.smallest(a, start)
        } else {
            f64::NAN
        };
        self.reference.copy_from_slice(a);
        self.reference_sigma = if sigma.is_nan() { f64::NAN } else { sigma };
        sigma
    }

    /// sigma_min(a), with `start` <= sigma_min (a hint; 0 is always valid).
    fn smallest(&mut self, a: &[f64], start: f64) -> f64 {
        // The reduction with the block count known at compile time for up
        // to 24 rows (its loops then unroll), else at run time.
        let (k, n) = (self.rows, self.cols);
        let scale = match (k, n) {
            (12, 12) => self.reduce(Fixed::<3>, Fixed::<12>, Fixed::<12>, a),
            (6, 6) => self.reduce(Fixed::<2>, Fixed::<6>, Fixed::<6>, a),
            _ => match k.div_ceil(W) {
                1 => self.reduce(Fixed::<1>, k, n, a),
                2 => self.reduce(Fixed::<2>, k, n, a),
                3 => self.reduce(Fixed::<3>, k, n, a),
                4 => self.reduce(Fixed::<4>, k, n, a),
                5 => self.reduce(Fixed::<5>, k, n, a),
                6 => self.reduce(Fixed::<6>, k, n, a),
                nb => self.reduce(nb, k, n, a),
            },
        };
        if scale == 0.0 {
            return 0.0;
        }
        if !scale.is_finite() {
            // A A^T overflows.
            return f64::NAN;
        }
        // Rounding in G and T: back off the warm start by far more than it.
        let warm = (start * start / scale) * (1.0 - 1e-6);
        let lambda = newton_smallest(&self.diag, &self.off2, warm)
            .or_else(|| newton_smallest(&self.diag, &self.off2, 0.0))
            .unwrap_or(0.0);
        (lambda.max(0.0) * scale).sqrt()
    }

    /// G = A A^T / trace(A A^T), reduced to tridiagonal form into `diag`
    /// and `off2` unless the trace is 0 or not finite; returns the trace.
    #[inline(always)]
    fn reduce(&mut self, nb: impl Size, k: impl Size, n: impl Size, a: &[f64]) -> f64 {
        let scale = self.form_gram(nb, k, n, a);
        if scale != 0.0 && scale.is_finite() {
            let scratch = [&mut self.v[..], &mut self.w[..]];
            tridiagonalize(nb, k, &mut self.gram, &mut self.diag, &mut self.off2, scratch);
        }
        scale
    }

    /// G = A A^T / trace(A A^T) into `gram`; returns the trace. Column i of
    /// G is the sum of the columns of A weighted by row i of A: axpys of
    /// whole blocks, G exactly symmetric.
    #[inline(always)]
    fn form_gram(&mut self, nb: impl Size, k: impl Size, n: impl Size, a: &[f64]) -> f64 {
        let (k, n, nb) = (k.get(), n.get(), nb.get());
        for (i, row) in a.chunks_exact(n).enumerate() {
            for (column, x) in self.columns.chunks_exact_mut(nb).zip(row) {
                flat_mut(column)[i] = *x;
            }
        }
        // In W partial sums over the columns (c mod W), as a dot product of
        // the rows would sum: W columns at a time, one partial sum each.
        let (p0, rest) = self.partial.split_at_mut(nb);
        let (p1, rest) = rest.split_at_mut(nb);
        let (p2, rest) = rest.split_at_mut(nb);
        let p3 = &mut rest[..nb];
        let full = n - n % W;
        let (columns, tail) = self.columns.split_at(full * nb);
        for (g, row) in self.gram.chunks_exact_mut(nb).zip(a.chunks_exact(n)) {
            for p in [&mut *p0, &mut *p1, &mut *p2, &mut *p3] {
                p.fill(Lanes::splat(0.0));
            }
            for (four, x) in columns.chunks_exact(W * nb).zip(row.chunks_exact(W)) {
                let (c0, rest) = four.split_at(nb);
                let (c1, rest) = rest.split_at(nb);
                let (c2, c3) = rest.split_at(nb);
                axpy(p0, x[0], c0);
                axpy(p1, x[1], c1);
                axpy(p2, x[2], c2);
                axpy(p3, x[3], c3);
            }
            for (b, gb) in g.iter_mut().enumerate() {
                *gb = (p0[b] + p2[b]) + (p1[b] + p3[b]);
            }
            for (column, x) in tail.chunks_exact(nb).zip(&row[full..]) {
                axpy(g, *x, column);
            }
        }
        let trace: f64 = (0..k).map(|i| flat(&self.gram[i * nb..])[i]).sum();
        if trace == 0.0 || !trace.is_finite() {
            return trace;
        }
        let inv_trace = Lanes::splat(1.0 / trace);
        self.gram.iter_mut().for_each(|g| *g = *g * inv_trace);
        trace
    }
}

/// Width of the blocks that G and the vectors of its reduction are kept
/// and updated in (one 256-bit vector of f64): whole blocks, so that the
/// short loops of a 12 x 12 reduction run without remainders.
const W: usize = 4;

/// W consecutive entries of a column, one vector.
type Block = Lanes<W>;

/// x . y over whole blocks, in W partial sums.
#[inline]
fn block_dot(x: &[Block], y: &[Block]) -> f64 {
    let mut acc = Lanes::splat(0.0);
    for (a, b) in x.iter().zip(y) {
        acc += *a * *b;
    }
    let acc = acc.to_array();
    (acc[0] + acc[2]) + (acc[1] + acc[3])
}

/// y += alpha x over whole blocks.
#[inline]
fn axpy(y: &mut [Block], alpha: f64, x: &[Block]) {
    let alpha = Lanes::splat(alpha);
    for (a, b) in y.iter_mut().zip(x) {
        *a += alpha * *b;
    }
}

/// A blocked vector's entries.
#[inline]
fn flat(v: &[Block]) -> &[f64] {
    as_arrays(v).as_flattened()
}

/// A blocked vector's entries, to write.
#[inline]
fn flat_mut(v: &mut [Block]) -> &mut [f64] {
    as_arrays_mut(v).as_flattened_mut()
}

/// Zeroes the first `count` entries of a blocked vector: a blend per block
/// (no call for a short fill of a length known only at run time).
#[inline(always)]
fn zero_head(v: &mut [Block], count: usize) {
    for (b, x) in v.iter_mut().enumerate() {
        let zeroed = count.saturating_sub(b * W).min(W);
        *x = Lanes::select((1 << zeroed) - 1, Lanes::splat(0.0), *x);
    }
}

/// Householder reduction of the symmetric `k x k` matrix `g` (whole,
/// column-major in `nb` blocks of W rows a column, zero padding rows) to
/// tridiagonal form: its diagonal into `diag`, the squares of its
/// sub-diagonal into `off2[0..k-1]`. Step j updates columns j+1.. whole
/// (v and w are zero at rows <= j, so the rows above the active part, left
/// stale and never read again, and the padding do not change; the blocks
/// wholly above it, where v and w are zero, are skipped); `scratch` holds
/// two blocked vectors.
#[inline(always)]
fn tridiagonalize(
    nb: impl Size,
    k: impl Size,
    g: &mut [Block],
    diag: &mut [f64],
    off2: &mut [f64],
    scratch: [&mut [Block]; 2],
) {
    let [v, w] = scratch;
    let (v, w) = (&mut v[..nb.get()], &mut w[..nb.get()]);
    // The steps of a 12 x 12 G written out, each with its index a constant
    // (its loops, over whole blocks from the first active one, then have
    // constant lengths and unroll).
    macro_rules! steps {
        ($($j:literal)*) => { $(reflect(nb, k, $j, g, v, w, off2);)* };
    }
    if k.get() == 12 {
        steps!(0 1 2 3 4 5 6 7 8 9);
    } else {
        for j in 0..k.get().saturating_sub(2) {
            reflect(nb, k, j, g, v, w, off2);
        }
    }
    let (nb, k) = (nb.get(), k.get());
    for (i, d) in diag.iter_mut().enumerate().take(k) {
        *d = flat(&g[i * nb..])[i];
    }
    if k >= 2 {
        let last = flat(&g[(k - 2) * nb..])[k - 1];
        off2[k - 2] = last * last;
    }
}

/// Step `j` of [`tridiagonalize`]: the reflection of column j below the
/// diagonal onto its first entry (the square of its norm into `off2[j]`)
/// and the two-sided update of the columns after j.
#[inline(always)]
fn reflect(nb: impl Size, k: impl Size, j: usize, g: &mut [Block], v: &mut [Block], w: &mut [Block], off2: &mut [f64]) {
    let (nb, k) = (nb.get(), k.get());
    let rows = |c: usize| c * nb..(c + 1) * nb;
    // The first block with an active row (> j).
    let first = (j + 1) / W;
    // x = g[j+1.., j]; reflect it onto alpha e_1.
    v.copy_from_slice(&g[rows(j)]);
    zero_head(v, j + 1);
    let norm = block_dot(&v[first..], &v[first..]).sqrt();
    if norm == 0.0 {
        off2[j] = 0.0;
        return;
    }
    let x0 = flat(v)[j + 1];
    let alpha = if x0 > 0.0 { -norm } else { norm };
    flat_mut(v)[j + 1] -= alpha;
    // |v|^2 = |x|^2 - 2 alpha x0 + alpha^2 = 2 norm (norm + |x0|), without
    // a second dot product in the step's dependency chain.
    let vv = 2.0 * norm * (norm + x0.abs());
    off2[j] = alpha * alpha;
    if vv == 0.0 {
        return;
    }
    let tau = 2.0 / vv;
    // p = S v over the columns of S = g[j+1.., j+1..], then
    // w = tau p - (tau^2/2)(v.p) v.
    w.fill(Lanes::splat(0.0));
    let vf = flat(v);
    for c in j + 1..k {
        axpy(&mut w[first..], vf[c], &g[rows(c)][first..]);
    }
    zero_head(w, j + 1);
    let tau_lanes = Lanes::splat(tau);
    w.iter_mut().for_each(|x| *x = *x * tau_lanes);
    let kk = 0.5 * tau * block_dot(&v[first..], &w[first..]);
    axpy(&mut w[first..], -kk, &v[first..]);
    // S -= v w^T + w v^T.
    let (v, w) = (&*v, &*w);
    let (vf, wf) = (flat(v), flat(w));
    for c in j + 1..k {
        let (vc, wc) = (Lanes::splat(vf[c]), Lanes::splat(wf[c]));
        let (v, w) = (&v[first..], &w[first..]);
        for ((s, vr), wr) in g[rows(c)][first..].iter_mut().zip(v).zip(w) {
            *s = *s - (*vr * wc + *wr * vc);
        }
    }
}

/// The smallest eigenvalue of the symmetric tridiagonal matrix (`diag`,
/// squared off-diagonal `off2`) by Newton's iteration from `start`, which
/// must lie below it; `None` if it does not (a leading minor of
/// T - start I is not positive).
fn newton_smallest(diag: &[f64], off2: &[f64], start: f64) -> Option<f64> {
    let mut mu = start;
    for iteration in 0..MAX_NEWTON {
        // The leading minors p_i of T - mu I and their derivatives p_i'
        // (p_{i-1}, p_{i-2} and theirs carried along), and the first minor
        // that is not positive, if any.
        let (mut p, mut p_prev, mut dp, mut dp_prev) = (1.0, 0.0, 0.0, 0.0);
        let mut first_bad = None;
        for (i, &a) in diag.iter().enumerate() {
            let e = if i == 0 { 0.0 } else { off2[i - 1] };
            let shifted = a - mu;
            let next = shifted * p - e * p_prev;
            let dnext = shifted * dp - (p + e * dp_prev);
            (p_prev, p, dp_prev, dp) = (p, next, dp, dnext);
            if first_bad.is_none() && (p <= 0.0 || p.is_nan()) {
                first_bad = Some(p);
            }
        }
        if let Some(bad) = first_bad {
            // mu is at or above an eigenvalue: the start was not below it
            // (exactly singular if the start is 0 and a minor is 0), or the
            // last step rounded onto it (converged).
            return if iteration > 0 {
                Some(mu)
            } else {
                (mu == 0.0 && bad == 0.0).then_some(0.0)
            };
        }
        let step = -p / dp;
        mu += step;
        if step <= 4.0 * f64::EPSILON * mu {
            break;
        }
    }
    Some(mu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
        a.transpose().as_slice().to_vec()
    }

    fn reference_sigma(a: &DMatrix<f64>) -> f64 {
        a.clone().svd(false, false).singular_values.min()
    }

    fn random(rows: usize, cols: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
    }

    /// U diag(sigma) V^T with random orthogonal U, V.
    fn with_singular_values(sigma: &[f64], cols: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        let k = sigma.len();
        let u = random(k, k, rng).qr().q();
        let v = random(cols, cols, rng).qr().q();
        let mut s = DMatrix::zeros(k, cols);
        for (i, &x) in sigma.iter().enumerate() {
            s[(i, i)] = x;
        }
        u * s * v.transpose()
    }

    /// Within the accuracy of the module docs, eps (sigma_max/sigma_min)^2
    /// relative, at every conditioning: the random matrices range from well
    /// conditioned (a bound near 1e-14) to condition numbers of thousands
    /// (near 1e-8). Over 3,000 random 12 x 12 matrices the error stayed
    /// below 0.9 of eps (sigma_max/sigma_min)^2 (and below 0.75 of it with
    /// the lower-triangle reduction this one replaced); over 3,000 others
    /// (seed 11), 0.69 of it with |v|^2 of each reflection from its norm and
    /// G scaled by the reciprocal of its trace, 0.58 with a second dot
    /// product and a division per block, and 0.57 with Newton on the
    /// pivots instead of the minors' recurrence.
    #[test]
    fn exact_sigma_matches_the_svd_on_random_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for &(k, n) in &[(1, 1), (2, 3), (6, 6), (12, 12), (15, 17), (9, 12)] {
            for _ in 0..50 {
                let a = random(k, n, &mut rng);
                let sv = a.clone().svd(false, false).singular_values;
                let (want, cond) = (sv.min(), sv.max() / sv.min());
                let got = SingularityMonitor::new(k, n).exact(&row_major(&a));
                let tolerance = 2.0 * f64::EPSILON * (k as f64 + cond * cond) * want;
                assert!(
                    (got - want).abs() <= tolerance,
                    "{k}x{n}: {got} vs {want}, cond {cond:.0}"
                );
            }
        }
    }

    #[test]
    fn nearly_equal_and_equal_smallest_singular_values_are_resolved() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for gap in [1e-2, 1e-6, 1e-10, 0.0] {
            let mut sigma: Vec<f64> = (0..12).map(|i| 0.5 + 0.2 * i as f64).collect();
            sigma[0] = 0.01;
            sigma[1] = 0.01 * (1.0 + gap);
            let a = with_singular_values(&sigma, 12, &mut rng);
            let got = SingularityMonitor::new(12, 12).exact(&row_major(&a));
            assert!((got - 0.01).abs() < 1e-9, "gap {gap}: {got}");
        }
    }

    /// Warm evaluations along a path of matrices whose two smallest
    /// singular values are apart, close or equal (mirrored arms).
    #[test]
    fn warm_evaluations_match_the_svd_with_simple_and_nearly_double_minima() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for gap in [0.5, 1e-3, 1e-8, 0.0] {
            let mut sigma: Vec<f64> = (0..12).map(|i| 0.4 + 0.2 * i as f64).collect();
            sigma[0] = 0.02;
            sigma[1] = 0.02 * (1.0 + gap);
            let a0 = with_singular_values(&sigma, 12, &mut rng);
            let da = random(12, 12, &mut rng) * 1e-5;
            let mut monitor = SingularityMonitor::new(12, 12);
            for step in 0..20 {
                let a = &a0 + &da * step as f64;
                let want = reference_sigma(&a);
                let got = monitor.exact(&row_major(&a));
                assert!(
                    (got - want).abs() <= 1e-10 * want,
                    "gap {gap}, step {step}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn zero_head_zeroes_exactly_the_first_entries() {
        for count in 0..=13 {
            let mut v: Vec<Block> = (0..3)
                .map(|b| Lanes::from_fn(|i| -(1.0 + (b * W + i) as f64)))
                .collect();
            zero_head(&mut v, count);
            for (i, x) in flat(&v).iter().enumerate() {
                let want = if i < count { 0.0 } else { -(1.0 + i as f64) };
                assert_eq!(x.to_bits(), want.to_bits(), "count {count}, entry {i}");
            }
        }
    }

    #[test]
    fn rank_deficient_and_zero_matrices_give_zero() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut sigma = vec![1.0; 6];
        sigma[3] = 0.0;
        let a = with_singular_values(&sigma, 8, &mut rng);
        assert!(SingularityMonitor::new(6, 8).exact(&row_major(&a)) < 1e-7);
        assert_eq!(SingularityMonitor::new(3, 3).exact(&[0.0; 9]), 0.0);
        let mut nan = vec![1.0; 9];
        nan[4] = f64::NAN;
        assert!(SingularityMonitor::new(3, 3).exact(&nan).is_nan());
    }

    /// The Weyl bound holds along a path of slowly changing matrices, is
    /// tight when the matrix barely moved, and warm evaluations stay exact.
    #[test]
    fn the_lower_bound_holds_and_is_tight_for_small_changes() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let a0 = random(12, 12, &mut rng);
        let da = random(12, 12, &mut rng) * 1e-4;
        let mut monitor = SingularityMonitor::new(12, 12);
        assert_eq!(monitor.lower_bound(&row_major(&a0)), f64::NEG_INFINITY);
        monitor.exact(&row_major(&a0));
        for step in 1..200 {
            let a = &a0 + &da * step as f64;
            let exact = reference_sigma(&a);
            let bound = monitor.lower_bound(&row_major(&a));
            assert!(bound <= exact, "step {step}: bound {bound} above sigma {exact}");
            if step % 5 == 0 {
                let got = monitor.exact(&row_major(&a));
                assert!(
                    (got - exact).abs() < 1e-11 * exact.max(1.0),
                    "step {step}: {got} vs {exact}"
                );
            }
        }
        let a = &a0 + &da * 200.0;
        let gap = monitor.exact(&row_major(&a)) - monitor.lower_bound(&row_major(&(&a + &da)));
        assert!(gap <= da.norm() * (1.0 + 1e-12));
    }
}
