//! Steps 3 and 4 of the impedance law after the task (SPEC section 3;
//! [`super::impedance`]): with the [`Reduction`] of M and the Jacobians and
//! the task's right-hand side b,
//!
//! ```text
//! u = Fb + Jb^T Fh_b - cb,   r = b - Jb Hb^-1 u,   Jh* q'' = r,
//! tau = Hm q'' + cm - Hbm^T (X q'' - Hb^-1 u) - Jm^T Fh_b.
//! ```
//!
//! Written once over any [`Real`]: `f64` for one run (the controller) and
//! [`Lanes<N>`](spacearm_core::lanes::Lanes) for runs in lockstep, whose
//! controllers leave this part to the study when Jh* is square and no
//! damping applies ([`JointController::pending_tail`](super::JointController::pending_tail)).
//! Both run the same operations in the same order, so every lane equals
//! the scalar result bit for bit.

use spacearm_core::dynamics::tip_map;

use super::linalg::{Fixed, Size};
use super::reduction::{BLOCK, Real, Reduction, dot};

/// What the tail reads at one state (or one per lane) beyond the reduction.
#[derive(Debug, Clone, Copy)]
pub struct TailInput<'a, T> {
    /// M, column-major nv x nv.
    pub m: &'a [T],
    /// C, nv.
    pub c: &'a [T],
    /// Fb, base-frame components.
    pub base_wrench: &'a [T; 6],
    /// Each tip's measured wrench, base-frame components.
    pub tip_wrenches: &'a [[T; 6]],
}

/// Where the tail works: J^T Fh_b (6 + n), q'' (n).
#[derive(Debug, Clone)]
pub struct TailScratch<T> {
    /// sum over arms of J^T Fh_b.
    pub jt_fh: Vec<T>,
    /// q''.
    pub qdd: Vec<T>,
    /// Hb^-1 u.
    pub hb_inv_u: [T; 6],
}

impl<T: Real> TailScratch<T> {
    /// Buffers for `n` joints.
    pub fn new(n: usize) -> Self {
        TailScratch {
            jt_fh: vec![T::splat(0.0); 6 + n],
            qdd: vec![T::splat(0.0); n],
            hb_inv_u: [T::splat(0.0); 6],
        }
    }
}

/// Step 3 after the task: J^T Fh_b and Hb^-1 u into `scratch`, and
/// `r` -= Jb Hb^-1 u (`r` holds b on entry). `jacobian(a)` is arm a's Jb
/// and Jm, column-major.
pub fn reduce_task<'j, T: Real + 'j>(
    reduction: &Reduction<T>,
    input: &TailInput<'_, T>,
    jacobian: impl Fn(usize) -> (&'j [T], &'j [T]),
    r: &mut [T],
    scratch: &mut TailScratch<T>,
) {
    let jt_fh = &mut scratch.jt_fh;
    jt_fh.fill(T::splat(0.0));
    let (base, rest) = jt_fh.split_at_mut(6);
    for (a, (fh, joints)) in input.tip_wrenches.iter().zip(reduction.joints()).enumerate() {
        let (jb, jm) = jacobian(a);
        tip_map::add_transpose_mul(jb, jm, fh, base, &mut rest[joints.clone()]);
    }
    let mut u: [T; 6] = std::array::from_fn(|c| input.base_wrench[c] + jt_fh[c] - input.c[c]);
    reduction.solve_base(&mut u);
    scratch.hb_inv_u = u;
    for (a, rows) in reduction.rows().iter().enumerate() {
        let jb_u = Reduction::base_to_tip(jacobian(a).0, &u);
        for (r, jb_u) in r[rows.clone()].iter_mut().zip(jb_u) {
            *r = *r - jb_u;
        }
    }
}

/// Square Jh*, no damping: q'' = Jh*^-1 r with the LU factors.
pub fn solve_square<T: Real>(reduction: &Reduction<T>, r: &[T], scratch: &mut TailScratch<T>) {
    scratch.qdd.copy_from_slice(r);
    reduction.solve_task(&mut scratch.qdd);
}

/// Step 4: tau = H* q'' + cm - Jm^T Fh_b + X^T u, evaluated without H* as
/// Hm q'' + cm - Hbm^T (X q'' - Hb^-1 u) - Jm^T Fh_b (H* = Hm - Hbm^T X and
/// X^T u = Hbm^T Hb^-1 u).
pub fn torques<T: Real>(reduction: &Reduction<T>, input: &TailInput<'_, T>, scratch: &TailScratch<T>, tau: &mut [T]) {
    // The joint count known at compile time for one and two 6-joint arms
    // (the dot products then have constant lengths and unroll).
    match tau.len() {
        6 => torques_sized(Fixed::<6>, reduction, input, scratch, tau),
        12 => torques_sized(Fixed::<12>, reduction, input, scratch, tau),
        n => torques_sized(n, reduction, input, scratch, tau),
    }
}

/// [`torques`] for `n` joints.
#[inline(always)]
fn torques_sized<T: Real>(
    n: impl Size,
    reduction: &Reduction<T>,
    input: &TailInput<'_, T>,
    scratch: &TailScratch<T>,
    tau: &mut [T],
) {
    let n = n.get();
    let nv = 6 + n;
    let (qdd, tau) = (&scratch.qdd[..n], &mut tau[..n]);
    let mut y = scratch.hb_inv_u.map(|v| -v);
    for (xb, qb) in reduction.x().iter().zip(qdd.chunks(BLOCK)) {
        for (yc, xc) in y.iter_mut().zip(xb) {
            *yc = *yc + dot(xc, qb);
        }
    }
    for (i, t) in tau.iter_mut().enumerate() {
        let col = &input.m[nv * (6 + i)..][..nv];
        let inertial = dot(&col[6..], qdd);
        let coupling = dot(&col[..6], &y);
        *t = inertial + input.c[6 + i] - coupling - scratch.jt_fh[6 + i];
    }
}
