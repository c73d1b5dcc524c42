//! The part of the impedance law that depends only on M and the Jacobians
//! (SPEC section 3, step 3): Hb = L L^T, X = Hb^-1 Hbm, Jh* = Jm - Jb X and,
//! for a square Jh*, its LU factors with partial pivoting. Written once over
//! any [`Real`]: `f64` for one run (the controller computes it itself) and
//! [`Lanes<N>`] for runs in lockstep (the study computes it for all lanes
//! at once and hands each lane's controller its own, [`Reduction::copy_lane`]).
//! Both run the same operations in the same order (no fused multiply-add;
//! the pivot of each lane is chosen as the scalar code chooses it), so every
//! lane equals the scalar result bit for bit.
//!
//! Layouts: M (nv x nv) and Jb (6 x 6), Jm (6 x n_arm) are column-major, as
//! a stage writes them; Jh* and its factors are row-major k x n.

use std::ops::{Add, Div, Mul, Neg, Range, Sub};

use spacearm_core::lanes::{LaneCount, Lanes, SupportedLaneCount, as_arrays};

use super::linalg::{Fixed, Size};

/// Columns of X solved and multiplied together (one vector register of f64).
pub const BLOCK: usize = 4;

/// What the reduction needs of a number: `f64`, or [`Lanes<N>`] of them.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Values held (1 for `f64`).
    const LANES: usize;

    /// `value` in every lane.
    fn splat(value: f64) -> Self;

    /// The square root of every lane.
    fn sqrt(self) -> Self;

    /// The lanes of a slice in place: lane `l` of `values[i]` is at
    /// `i * LANES + l`.
    fn flat(values: &[Self]) -> &[f64];

    /// Per lane, the pivot row of column j of the row-major n x n `a` in
    /// partial pivoting (the first row i >= j of largest |a_ij|), into
    /// `pivots` (`LANES` of them).
    fn pivot_rows(a: &[Self], n: usize, j: usize, pivots: &mut [usize]);

    /// Lane `l` of `a` where bit `l` of `mask` is set, else of `b`.
    fn select(mask: u32, a: Self, b: Self) -> Self;

    /// `a b + c`, fused iff the build's CPU has FMA
    /// ([`spacearm_core::scalar::mul_add`]).
    fn mul_add(a: Self, b: Self, c: Self) -> Self;

    /// The value of lane `l`.
    fn lane(self, l: usize) -> f64;

    /// Sets lane `l` to `value`.
    fn set_lane(&mut self, l: usize, value: f64);
}

impl Real for f64 {
    const LANES: usize = 1;

    #[inline(always)]
    fn splat(value: f64) -> f64 {
        value
    }

    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }

    #[inline(always)]
    fn flat(values: &[f64]) -> &[f64] {
        values
    }

    #[inline(always)]
    fn pivot_rows(a: &[f64], n: usize, j: usize, pivots: &mut [usize]) {
        pivots.copy_from_slice(&pivot_rows::<1>(a.as_chunks().0, n, j));
    }

    #[inline(always)]
    fn select(mask: u32, a: f64, b: f64) -> f64 {
        if mask & 1 == 1 { a } else { b }
    }

    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        spacearm_core::scalar::mul_add(a, b, c)
    }

    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }

    #[inline(always)]
    fn set_lane(&mut self, _: usize, value: f64) {
        *self = value;
    }
}

impl<const N: usize> Real for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    const LANES: usize = N;

    #[inline(always)]
    fn splat(value: f64) -> Self {
        Lanes::splat(value)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes::sqrt(self)
    }

    #[inline(always)]
    fn flat(values: &[Self]) -> &[f64] {
        as_arrays(values).as_flattened()
    }

    #[inline(always)]
    fn pivot_rows(a: &[Self], n: usize, j: usize, pivots: &mut [usize]) {
        pivots.copy_from_slice(&pivot_rows::<N>(as_arrays(a), n, j));
    }

    #[inline(always)]
    fn select(mask: u32, a: Self, b: Self) -> Self {
        Lanes::select(mask, a, b)
    }

    #[inline(always)]
    fn mul_add(a: Self, b: Self, c: Self) -> Self {
        Lanes::mul_add(a, b, c)
    }

    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        Lanes::lane(self, l)
    }

    #[inline(always)]
    fn set_lane(&mut self, l: usize, value: f64) {
        Lanes::set_lane(self, l, value);
    }
}

/// Hb = L L^T, X = Hb^-1 Hbm, Jh* and its factors at one state (or one per
/// lane), with what failed.
#[derive(Debug, Clone)]
pub struct Reduction<T: Real> {
    /// Task rows of each arm in Jh*.
    rows: Vec<Range<usize>>,
    /// Joints of each arm.
    joints: Vec<Range<usize>>,
    /// L, row-major (lower triangle), and the reciprocals of its diagonal.
    l: [[T; 6]; 6],
    inv_diag: [T; 6],
    /// The pivots of Hb's Cholesky factorisation (L_ii^2), to check.
    pivots: [T; 6],
    /// X in blocks of [`BLOCK`] columns (zero beyond n).
    x: Vec<[[T; BLOCK]; 6]>,
    /// Jh*, k x n.
    jh: Vec<T>,
    /// The LU factors of a square Jh*: multipliers below the diagonal, the
    /// reciprocal pivots on it, U above (empty if Jh* is not square).
    lu: Vec<T>,
    /// The row swapped with row j at elimination step j, `T::LANES` per step.
    swaps: Vec<usize>,
}

/// Per value of a [`Reduction`]: whether Hb was not positive definite, and
/// whether a square Jh* had a zero or non-finite pivot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failures {
    /// Hb = L L^T failed.
    pub base_inertia: bool,
    /// The elimination of Jh* met a zero or non-finite pivot.
    pub elimination: bool,
}

impl<T: Real> Reduction<T> {
    /// Buffers for the task `rows` of each arm, whose `joints` index q;
    /// `n` joints in all.
    pub fn new(rows: Vec<Range<usize>>, joints: Vec<Range<usize>>, n: usize) -> Self {
        let k = rows.last().map_or(0, |r| r.end);
        let zero = T::splat(0.0);
        Reduction {
            rows,
            joints,
            l: [[zero; 6]; 6],
            inv_diag: [zero; 6],
            pivots: [zero; 6],
            x: vec![[[zero; BLOCK]; 6]; n.div_ceil(BLOCK)],
            jh: vec![zero; k * n],
            lu: if k == n { vec![zero; k * k] } else { Vec::new() },
            swaps: vec![0; if k == n { n * T::LANES } else { 0 }],
        }
    }

    /// Buffers of the same task layout as `other`'s.
    pub fn like<U: Real>(other: &Reduction<U>) -> Self {
        Self::new(other.rows.clone(), other.joints.clone(), other.joint_count())
    }

    /// Whether `other` has the same task layout.
    pub fn same_layout<U: Real>(&self, other: &Reduction<U>) -> bool {
        self.rows == other.rows && self.joints == other.joints
    }

    /// Task rows k.
    pub fn task_rows(&self) -> usize {
        self.rows.last().map_or(0, |r| r.end)
    }

    /// Joints n.
    pub fn joint_count(&self) -> usize {
        self.joints.last().map_or(0, |j| j.end)
    }

    /// Task rows of each arm.
    pub fn rows(&self) -> &[Range<usize>] {
        &self.rows
    }

    /// Joints of each arm.
    pub fn joints(&self) -> &[Range<usize>] {
        &self.joints
    }

    /// Jh*, row-major k x n.
    pub fn jh(&self) -> &[T] {
        &self.jh
    }

    /// Jh*, to set in tests.
    #[cfg(test)]
    pub(crate) fn jh_mut(&mut self) -> &mut [T] {
        &mut self.jh
    }

    /// X in blocks of [`BLOCK`] columns.
    pub fn x(&self) -> &[[[T; BLOCK]; 6]] {
        &self.x
    }

    /// Evaluates everything from M (`m`, column-major) and each arm's Jb and
    /// Jm (`jacobians`, column-major).
    pub fn compute<'j>(&mut self, m: &[T], jacobians: impl Iterator<Item = (&'j [T], &'j [T])>)
    where
        T: 'j,
    {
        // The joint count known at compile time for the square tasks of one
        // and two 6-joint arms (the loops then unroll), else at run time.
        match self.joint_count() {
            6 => self.compute_sized(Fixed::<6>, m, jacobians),
            12 => self.compute_sized(Fixed::<12>, m, jacobians),
            n => self.compute_sized(n, m, jacobians),
        }
    }

    /// [`compute`](Self::compute) for `n` joints.
    #[inline(always)]
    fn compute_sized<'j>(&mut self, n: impl Size, m: &[T], jacobians: impl Iterator<Item = (&'j [T], &'j [T])>)
    where
        T: 'j,
    {
        let nv = 6 + n.get();
        self.factor_base(m, nv);
        for (xb, cols) in self.x.iter_mut().zip(m[6 * nv..].chunks(BLOCK * nv)) {
            *xb = [[T::splat(0.0); BLOCK]; 6];
            for (w, col) in cols.chunks_exact(nv).enumerate() {
                for (row, v) in xb.iter_mut().zip(col) {
                    row[w] = *v;
                }
            }
        }
        let (l, inv_diag) = (&self.l, &self.inv_diag);
        for xb in &mut self.x {
            solve_block(l, inv_diag, xb);
        }
        self.form_jh(n, jacobians);
        if !self.lu.is_empty() {
            self.lu.copy_from_slice(&self.jh);
            factor_lu(&mut self.lu, n, &mut self.swaps);
        }
    }

    /// Hb = L L^T (only the lower triangle of Hb is read).
    fn factor_base(&mut self, m: &[T], nv: usize) {
        for i in 0..6 {
            for j in 0..=i {
                let mut s = m[i + nv * j];
                for c in 0..j {
                    s = s - self.l[i][c] * self.l[j][c];
                }
                if i == j {
                    self.pivots[i] = s;
                    self.l[i][i] = s.sqrt();
                    self.inv_diag[i] = T::splat(1.0) / self.l[i][i];
                } else {
                    self.l[i][j] = s * self.inv_diag[j];
                }
            }
        }
    }

    /// Jh* = Jm - Jb X, Jb X by the form of Jb ([`base_to_tip`]).
    #[inline(always)]
    fn form_jh<'j>(&mut self, n: impl Size, jacobians: impl Iterator<Item = (&'j [T], &'j [T])>)
    where
        T: 'j,
    {
        let n = n.get();
        let x = &self.x[..n.div_ceil(BLOCK)];
        for ((jb, jm), (rows, cols)) in jacobians.zip(self.rows.iter().zip(&self.joints)) {
            let p = tip_position(jb);
            for (i, jh) in self.jh[rows.start * n..rows.end * n].chunks_exact_mut(n).enumerate() {
                for (out, xb) in jh.chunks_mut(BLOCK).zip(x) {
                    let jb_x = base_to_tip_row(xb, &p, i);
                    out.iter_mut().zip(&jb_x).for_each(|(h, v)| *h = -*v);
                }
                for (h, c) in jh[cols.clone()].iter_mut().zip(0..) {
                    *h = *h + jm[i + 6 * c];
                }
            }
        }
    }

    /// What failed, lane `l`.
    pub fn failures(&self, l: usize) -> Failures {
        // Every value tested, without early exit (the tests are cheap and
        // the loop then has no branch per value); NaN fails both tests.
        // Indexed, not `step_by`, which costs a call per value here.
        let (lanes, pivots, lu) = (T::LANES, T::flat(&self.pivots), T::flat(&self.lu));
        let definite = (0..6).fold(true, |ok, i| {
            let s = pivots[i * lanes + l];
            ok & (s > 0.0) & (s < f64::INFINITY)
        });
        let n = if lu.is_empty() { 0 } else { self.joint_count() };
        let pivots_usable = (0..n).fold(true, |ok, i| {
            let inv = lu[i * (n + 1) * lanes + l];
            ok & (inv.abs() < f64::INFINITY) & (inv != 0.0)
        });
        Failures {
            base_inertia: !definite,
            elimination: !self.lu.is_empty() && !pivots_usable,
        }
    }

    /// Hb^-1 b in place.
    pub fn solve_base(&self, b: &mut [T; 6]) {
        let mut block = b.map(|v| [v]);
        solve_block(&self.l, &self.inv_diag, &mut block);
        *b = block.map(|[v]| v);
    }

    /// Jb b = [b_v + b_w x p; b_w] for an arm's Jb `jb` (column-major).
    pub fn base_to_tip(jb: &[T], b: &[T; 6]) -> [T; 6] {
        base_to_tip(&b.map(|v| [v]), &tip_position(jb)).map(|[v]| v)
    }

    /// Solves Jh* x = r in place with the LU factors (square Jh* only),
    /// each lane with its own row swaps.
    pub fn solve_task(&self, r: &mut [T]) {
        match self.joint_count() {
            6 => self.solve_task_sized(Fixed::<6>, r),
            12 => self.solve_task_sized(Fixed::<12>, r),
            n => self.solve_task_sized(n, r),
        }
    }

    /// [`solve_task`](Self::solve_task) for `n` joints.
    #[inline(always)]
    fn solve_task_sized(&self, n: impl Size, r: &mut [T]) {
        let (n, lanes) = (n.get(), T::LANES);
        let (lu, r) = (&self.lu[..n * n], &mut r[..n]);
        for j in 0..n {
            // The right-hand side as an n x 1 matrix.
            swap_rows(r, 1, j, &self.swaps[j * lanes..(j + 1) * lanes]);
        }
        let forward = |r: &mut [T], i: usize| r[i] = r[i] - dot(&lu[i * n..i * n + i], &r[..i]);
        let back = |r: &mut [T], i: usize| {
            let row = &lu[i * n..(i + 1) * n];
            r[i] = (r[i] - dot(&row[i + 1..], &r[i + 1..])) * row[i];
        };
        // The rows of a 12 x 12 system written out, each index a constant
        // (the dot products then have constant lengths and unroll).
        macro_rules! rows {
            ($step:ident: $($i:literal)*) => { $($step(r, $i);)* };
        }
        if n == 12 {
            rows!(forward: 1 2 3 4 5 6 7 8 9 10 11);
            rows!(back: 11 10 9 8 7 6 5 4 3 2 1 0);
        } else {
            (1..n).for_each(|i| forward(r, i));
            (0..n).rev().for_each(|i| back(r, i));
        }
    }
}

impl Reduction<f64> {
    /// Lane `l` of `lanes`, which must have the same layout.
    pub fn copy_lane<const N: usize>(&mut self, lanes: &Reduction<Lanes<N>>, l: usize)
    where
        LaneCount<N>: SupportedLaneCount,
    {
        debug_assert!(self.same_layout(lanes));
        for (d, s) in self.l.iter_mut().zip(&lanes.l) {
            copy(s, l, d);
        }
        copy(&lanes.inv_diag, l, &mut self.inv_diag);
        copy(&lanes.pivots, l, &mut self.pivots);
        for (d, s) in self.x.iter_mut().zip(&lanes.x) {
            for (d, s) in d.iter_mut().zip(s) {
                copy(s, l, d);
            }
        }
        copy(&lanes.jh, l, &mut self.jh);
        copy(&lanes.lu, l, &mut self.lu);
        for (d, s) in self.swaps.iter_mut().zip(lanes.swaps.chunks_exact(N)) {
            *d = s[l];
        }
    }

    /// Jh* of lane `l` of `lanes` (same layout), the rest left as it is.
    pub fn copy_jh_lane<const N: usize>(&mut self, lanes: &Reduction<Lanes<N>>, l: usize)
    where
        LaneCount<N>: SupportedLaneCount,
    {
        debug_assert!(self.same_layout(lanes));
        copy(&lanes.jh, l, &mut self.jh);
    }
}

/// A reduction on lanes, whose lanes controllers copy out
/// ([`JointController::supply_reduction`](super::JointController::supply_reduction)).
pub trait LaneReduction {
    /// Writes lane `lane` into `dst`, which must have the same layout.
    fn copy_lane_into(&self, dst: &mut Reduction<f64>, lane: usize);

    /// Writes Jh* of lane `lane` into `dst` (same layout), nothing else.
    fn copy_jh_into(&self, dst: &mut Reduction<f64>, lane: usize);

    /// What failed in lane `lane`.
    fn lane_failures(&self, lane: usize) -> Failures;
}

impl<const N: usize> LaneReduction for Reduction<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn copy_lane_into(&self, dst: &mut Reduction<f64>, lane: usize) {
        dst.copy_lane(self, lane);
    }

    fn copy_jh_into(&self, dst: &mut Reduction<f64>, lane: usize) {
        dst.copy_jh_lane(self, lane);
    }

    fn lane_failures(&self, lane: usize) -> Failures {
        self.failures(lane)
    }
}

/// `dst[i]` = lane `l` of `src[i]`.
fn copy<const N: usize>(src: &[Lanes<N>], l: usize, dst: &mut [f64])
where
    LaneCount<N>: SupportedLaneCount,
{
    for (d, s) in dst.iter_mut().zip(as_arrays(src)) {
        *d = s[l];
    }
}

/// a . b in four interleaved partial sums (as `linalg::dot`).
#[inline]
pub fn dot<T: Real>(a: &[T], b: &[T]) -> T {
    let n = a.len().min(b.len());
    let zero = T::splat(0.0);
    let mut acc = [zero; 4];
    let (ac, bc) = (a[..n].chunks_exact(4), b[..n].chunks_exact(4));
    let mut tail = zero;
    for (x, y) in ac.remainder().iter().zip(bc.remainder()) {
        tail = tail + *x * *y;
    }
    for (x, y) in ac.zip(bc) {
        for i in 0..4 {
            acc[i] = acc[i] + x[i] * y[i];
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// Solves Hb X = B in place for `W` columns (`b[i]` holds row i of B), with
/// Hb = L L^T.
#[inline]
fn solve_block<T: Real, const W: usize>(l: &[[T; 6]; 6], inv_diag: &[T; 6], b: &mut [[T; W]; 6]) {
    for i in 0..6 {
        for j in 0..i {
            let (bj, lij) = (b[j], l[i][j]);
            b[i].iter_mut().zip(bj).for_each(|(v, w)| *v = *v - lij * w);
        }
        b[i].iter_mut().for_each(|v| *v = *v * inv_diag[i]);
    }
    for i in (0..6).rev() {
        for j in i + 1..6 {
            let (bj, lji) = (b[j], l[j][i]);
            b[i].iter_mut().zip(bj).for_each(|(v, w)| *v = *v - lji * w);
        }
        b[i].iter_mut().for_each(|v| *v = *v * inv_diag[i]);
    }
}

/// The tip position p read off Jb = [1, -[p]x; 0, 1] (column-major), as
/// [`TipJacobian::tip_position`](crate::dynamics::TipJacobian::tip_position).
#[inline]
fn tip_position<T: Real>(jb: &[T]) -> [T; 3] {
    [jb[1 + 6 * 5], jb[2 + 6 * 3], jb[6 * 4]]
}

/// Jb X = [X_v + X_w x p; X_w] for `W` columns X = [X_v; X_w] of base
/// motion and the tip position p.
#[inline]
fn base_to_tip<T: Real, const W: usize>(x: &[[T; W]; 6], p: &[T; 3]) -> [[T; W]; 6] {
    let mut out = *x;
    for (i, out) in out.iter_mut().enumerate().take(3) {
        *out = base_to_tip_row(x, p, i);
    }
    out
}

/// Row `i` of [`base_to_tip`].
#[inline]
fn base_to_tip_row<T: Real, const W: usize>(x: &[[T; W]; 6], p: &[T; 3], i: usize) -> [T; W] {
    let mut row = x[i];
    if i < 3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for (c, v) in row.iter_mut().enumerate() {
            *v = *v + (x[3 + j][c] * p[k] - x[3 + k][c] * p[j]);
        }
    }
    row
}

/// LU factors of the row-major n x n `a` in place by Gaussian elimination
/// with partial pivoting (per lane: the first row of largest magnitude),
/// the reciprocal pivots on the diagonal; `swaps[j * T::LANES + l]` is the
/// row lane `l` swapped with row j at step j (whole rows: P A = L U). A zero or non-finite pivot is left in
/// place (its reciprocal is not finite, [`Reduction::failures`]).
#[inline(always)]
fn factor_lu<T: Real>(a: &mut [T], n: impl Size, swaps: &mut [usize]) {
    let nn = n.get();
    let (a, swaps) = (&mut a[..nn * nn], &mut swaps[..nn * T::LANES]);
    // The steps of the 12 x 12 Jh* of two 6-joint arms written out, each
    // with its index a constant, so that with `n` known at compile time
    // the loops of every step have constant lengths and unroll.
    macro_rules! steps {
        ($($j:literal)*) => { $(eliminate(a, n, $j, swaps);)* };
    }
    if nn == 12 {
        steps!(0 1 2 3 4 5 6 7 8 9 10 11);
    } else {
        for j in 0..nn {
            eliminate(a, n, j, swaps);
        }
    }
}

/// Step `j` of [`factor_lu`]: the pivot row swapped in, the reciprocal
/// pivot, the multipliers of column j and the update of the rows below.
#[inline(always)]
fn eliminate<T: Real>(a: &mut [T], n: impl Size, j: usize, swaps: &mut [usize]) {
    let (lanes, n) = (T::LANES, n.get());
    let pivots = &mut swaps[j * lanes..(j + 1) * lanes];
    T::pivot_rows(a, n, j, pivots);
    swap_rows(a, n, j, pivots);
    let inv = T::splat(1.0) / a[j * n + j];
    a[j * n + j] = inv;
    let (upper, lower) = a.split_at_mut((j + 1) * n);
    let rj = &upper[j * n..];
    for ri in lower.chunks_exact_mut(n) {
        let m = ri[j] * inv;
        ri[j] = m;
        for (v, u) in ri[j + 1..].iter_mut().zip(&rj[j + 1..]) {
            *v = *v - m * *u;
        }
    }
}

/// Per lane (`L` of them, in place), the first row i >= j of largest
/// |a_ij| of the row-major n x n `a`, all lanes in one pass down the
/// column (the lane loops vectorise).
#[inline(always)]
fn pivot_rows<const L: usize>(a: &[[f64; L]], n: usize, j: usize) -> [usize; L] {
    let mut pivot = [j; L];
    let mut best = a[j * n + j].map(f64::abs);
    for i in j + 1..n {
        let v = a[i * n + j].map(f64::abs);
        for l in 0..L {
            pivot[l] = if v[l] > best[l] { i } else { pivot[l] };
            best[l] = best[l].max(v[l]);
        }
    }
    pivot
}

/// Swaps whole rows j and `pivots[l]` in lane `l` of the row-major n x n
/// `a` (multipliers included: P A = L U), each pivot row of some lane once
/// for all lanes, by blends.
#[inline(always)]
fn swap_rows<T: Real>(a: &mut [T], n: usize, j: usize, pivots: &[usize]) {
    for (k, &p) in pivots.iter().enumerate() {
        if p == j || pivots[..k].contains(&p) {
            continue;
        }
        let mask = pivots
            .iter()
            .enumerate()
            .fold(0, |m, (l, &q)| m | u32::from(q == p) << l);
        let (upper, lower) = a.split_at_mut(p * n);
        for (x, y) in upper[j * n..(j + 1) * n].iter_mut().zip(&mut lower[..n]) {
            (*x, *y) = (T::select(mask, *y, *x), T::select(mask, *x, *y));
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Two arms of six joints, full tasks: Jh* is 12 x 12.
    fn layout<T: Real>() -> Reduction<T> {
        Reduction::new(vec![0..6, 6..12], vec![0..6, 6..12], 12)
    }

    /// Jb and Jm of one arm, column-major.
    type Jacobian = (Vec<f64>, Vec<f64>);

    /// A random SPD M (18 x 18) and Jacobians of the form of Jb.
    fn inputs(rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<Jacobian>) {
        let a = DMatrix::from_fn(18, 18, |_, _| rng.random_range(-1.0..1.0));
        let m = &a * a.transpose() + DMatrix::identity(18, 18) * 0.5;
        let jacobians = (0..2)
            .map(|_| {
                let p: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
                let mut jb = vec![0.0; 36];
                for c in 0..6 {
                    jb[c + 6 * c] = 1.0;
                }
                let skew = [[0.0, p[2], -p[1]], [-p[2], 0.0, p[0]], [p[1], -p[0], 0.0]];
                for (r, row) in skew.iter().enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        jb[r + 6 * (3 + c)] = *v;
                    }
                }
                let jm = (0..36).map(|_| rng.random_range(-1.0..1.0)).collect();
                (jb, jm)
            })
            .collect();
        (m.as_slice().to_vec(), jacobians)
    }

    fn computed(m: &[f64], jacobians: &[Jacobian]) -> Reduction<f64> {
        let mut r = layout::<f64>();
        r.compute(m, jacobians.iter().map(|(b, j)| (b.as_slice(), j.as_slice())));
        r
    }

    #[test]
    fn the_reduction_is_the_schur_complement_and_its_solve_inverts_jh() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (m, jacobians) = inputs(&mut rng);
        let r = computed(&m, &jacobians);
        assert_eq!(r.failures(0), Failures::default());
        let mm = DMatrix::from_column_slice(18, 18, &m);
        let x = mm
            .view((0, 0), (6, 6))
            .cholesky()
            .unwrap()
            .solve(&mm.view((0, 6), (6, 12)).into_owned());
        let mut jh = DMatrix::zeros(12, 12);
        for (a, (jb, jm)) in jacobians.iter().enumerate() {
            let jb = DMatrix::from_column_slice(6, 6, jb);
            let jm = DMatrix::from_column_slice(6, 6, jm);
            jh.view_mut((6 * a, 6 * a), (6, 6)).copy_from(&jm);
            let jbx = &jb * &x;
            let rows = jh.rows(6 * a, 6) - jbx;
            jh.rows_mut(6 * a, 6).copy_from(&rows);
        }
        let got = DMatrix::from_row_slice(12, 12, r.jh());
        assert!((&got - &jh).amax() < 1e-12 * jh.amax(), "Jh* differs");
        let want = DVector::from_fn(12, |i, _| i as f64 - 5.5);
        let mut b = (&jh * &want).as_slice().to_vec();
        r.solve_task(&mut b);
        assert!(b.iter().zip(want.iter()).all(|(b, w)| (b - w).abs() < 1e-9), "{b:?}");
    }

    #[test]
    fn failures_are_reported_per_lane() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let (mut m, jacobians) = inputs(&mut rng);
        m[0] = -1.0;
        assert!(computed(&m, &jacobians).failures(0).base_inertia);
        // Hbm = 0 decouples the base (X = 0, Jh* = blockdiag(Jm)); a zero
        // column of arm 0's Jm makes Jh* exactly singular.
        let (mut m, mut jacobians) = inputs(&mut rng);
        for c in 6..18 {
            for i in 0..6 {
                m[i + 18 * c] = 0.0;
                m[c + 18 * i] = 0.0;
            }
        }
        jacobians[0].1[6..12].fill(0.0);
        let r = computed(&m, &jacobians);
        let f = r.failures(0);
        assert!(!f.base_inertia && f.elimination, "{f:?}");
    }

    /// `failures` against its definition (any pivot of Hb not positive and
    /// finite; any reciprocal LU pivot zero or not finite) on every special
    /// value at every position.
    #[test]
    fn failures_flag_every_unusable_pivot() {
        let specials = [1.0, 0.0, -0.0, -1.0, 1e-300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let mut r = layout::<f64>();
        for (at, x) in (0..12).flat_map(|at| specials.map(|x| (at, x))) {
            r.pivots = [2.0; 6];
            r.lu.fill(0.5);
            r.pivots[at % 6] = x;
            r.lu[at * 12 + at] = x;
            let want_base = r.pivots.iter().any(|s| !(*s > 0.0 && s.is_finite()));
            let want_elimination = (0..12).any(|j| {
                let inv = r.lu[j * 12 + j];
                !(inv.is_finite() && inv != 0.0)
            });
            let got = r.failures(0);
            assert_eq!(
                (got.base_inertia, got.elimination),
                (want_base, want_elimination),
                "{x} at {at}"
            );
        }
    }

    #[test]
    fn the_elimination_pivots_past_a_zero_diagonal() {
        let a = [0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[3 * i + j] * x[j]).sum()).collect();
        let one_arm = || std::iter::once(0..3).collect::<Vec<_>>();
        let mut r = Reduction::<f64>::new(one_arm(), one_arm(), 3);
        r.lu.copy_from_slice(&a);
        factor_lu(&mut r.lu, 3, &mut r.swaps);
        assert_eq!(r.swaps[0], 2);
        r.solve_task(&mut b);
        assert!(b.iter().zip(x).all(|(b, x)| (b - x).abs() < 1e-14), "{b:?}");
    }

    /// Lane `l` of lanes built from per-lane inputs.
    /// The LU factors on lanes against each lane's scalar factors, bit for
    /// bit (factors and swaps), on matrices whose pivot search meets ties
    /// (equal magnitudes of either sign: the first row wins), zeros, NaN and
    /// infinities, with pivot rows shared by lanes and not.
    fn lane_pivots_are_the_scalar_ones<const N: usize>()
    where
        LaneCount<N>: SupportedLaneCount,
    {
        let n = 6;
        let mut rng = ChaCha8Rng::seed_from_u64(11 + N as u64);
        let specials = [0.0, -0.0, 2.0, -2.0, f64::NAN, f64::INFINITY, -f64::INFINITY];
        for case in 0..200 {
            let matrices: Vec<Vec<f64>> = (0..N)
                .map(|_| {
                    (0..n * n)
                        .map(|_| match rng.random_range(0..10) {
                            0..3 if case > 0 => specials[rng.random_range(0..specials.len())],
                            3..5 => [1.0, -1.0, 0.5][rng.random_range(0..3)],
                            _ => rng.random_range(-2.0..2.0),
                        })
                        .collect()
                })
                .collect();
            let mut lanes = pack::<N>(&matrices);
            let mut lane_swaps = vec![0; n * N];
            factor_lu(&mut lanes, n, &mut lane_swaps);
            for (l, matrix) in matrices.iter().enumerate() {
                let (mut a, mut swaps) = (matrix.clone(), vec![0; n]);
                factor_lu(&mut a, n, &mut swaps);
                let got: Vec<u64> = lanes.iter().map(|v| v.lane(l).to_bits()).collect();
                assert_eq!(
                    got,
                    a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "case {case}, lane {l}"
                );
                let got_swaps: Vec<usize> = lane_swaps.chunks_exact(N).map(|s| s[l]).collect();
                assert_eq!(got_swaps, swaps, "case {case}, lane {l}");
            }
        }
    }

    #[test]
    fn lane_pivots_are_the_scalar_ones_at_4_and_8_lanes() {
        lane_pivots_are_the_scalar_ones::<4>();
        lane_pivots_are_the_scalar_ones::<8>();
    }

    fn pack<const N: usize>(values: &[Vec<f64>]) -> Vec<Lanes<N>>
    where
        LaneCount<N>: SupportedLaneCount,
    {
        (0..values[0].len()).map(|i| Lanes::from_fn(|l| values[l][i])).collect()
    }

    fn lanes_equal_the_scalar_reduction<const N: usize>()
    where
        LaneCount<N>: SupportedLaneCount,
    {
        let mut rng = ChaCha8Rng::seed_from_u64(N as u64);
        let states: Vec<_> = (0..N).map(|_| inputs(&mut rng)).collect();
        let mut states = states;
        // A lane whose Hb is not positive definite, and one with a dominant
        // first entry of Jh* (other swaps than its neighbours').
        states[1].0[0] = -2.0;
        states[2].1[0].1[0] = 50.0;
        let m = pack::<N>(&states.iter().map(|s| s.0.clone()).collect::<Vec<_>>());
        let jac: Vec<(Vec<Lanes<N>>, Vec<Lanes<N>>)> = (0..2)
            .map(|a| {
                let jb = pack::<N>(&states.iter().map(|s| s.1[a].0.clone()).collect::<Vec<_>>());
                let jm = pack::<N>(&states.iter().map(|s| s.1[a].1.clone()).collect::<Vec<_>>());
                (jb, jm)
            })
            .collect();
        let mut lanes = layout::<Lanes<N>>();
        lanes.compute(&m, jac.iter().map(|(b, j)| (b.as_slice(), j.as_slice())));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (l, (m, jacobians)) in states.iter().enumerate() {
            let want = computed(m, jacobians);
            let mut got = layout::<f64>();
            got.copy_lane(&lanes, l);
            assert_eq!(bits(got.jh()), bits(want.jh()), "Jh*, lane {l}");
            assert_eq!(bits(&got.lu), bits(&want.lu), "LU, lane {l}");
            assert_eq!(got.swaps, want.swaps, "swaps, lane {l}");
            assert_eq!(got.failures(0), want.failures(0), "lane {l}");
            let x = |r: &Reduction<f64>| {
                r.x()
                    .iter()
                    .flatten()
                    .flatten()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(x(&got), x(&want), "X, lane {l}");
            let mut b = [0.3, -1.0, 2.0, 0.1, 0.5, -0.7];
            let mut c = b;
            got.solve_base(&mut b);
            want.solve_base(&mut c);
            assert_eq!(bits(&b), bits(&c), "Hb^-1 b, lane {l}");
        }
        assert!(layout::<f64>().same_layout(&lanes));
    }

    #[test]
    fn every_lane_equals_the_scalar_reduction_bit_for_bit() {
        lanes_equal_the_scalar_reduction::<4>();
        lanes_equal_the_scalar_reduction::<8>();
    }
}
