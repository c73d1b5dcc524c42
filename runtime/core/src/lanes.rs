//! N independent states at once on the SIMD lanes of the CPU.
//!
//! [`Lanes<N>`] holds one `f64` per lane; every operation acts on each lane
//! exactly as the scalar generated code acts on an `f64`: IEEE `+ - * /`
//! and negation, [`Lanes::mul_add`] as [`crate::scalar::mul_add`] (one FMA iff the
//! build's CPU has one), and [`sin_cos`] as [`trig::sin_cos`]. Lane `i` of a
//! lane function's result is therefore bit for bit the scalar function's
//! result on lane `i` of the inputs. The vectors are `wide`'s `f64x4` and
//! `f64x8`: one AVX2 or AVX-512 register where the build's CPU has it (the
//! instruction set is chosen where the build runs, `target-cpu=native`),
//! else two narrower registers or plain `f64`s.
//!
//! Data is a structure of arrays: `q: &[Lanes<N>]` holds joint `k` of every
//! state in `q[k]`, so a matrix is a slice of `Lanes` in the layout of the
//! scalar matrix.

use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use crate::Model;
use crate::dynamics::kinematics::Pose;
use crate::trig;

/// The lane counts [`Lanes`] supports (see [`SupportedLaneCount`]).
pub struct LaneCount<const N: usize>;

/// A lane count with a SIMD vector of its own (4 and 8).
pub trait SupportedLaneCount: sealed::Sealed {
    /// `N` `f64`s in a SIMD vector, aligned to its size.
    type Vector: Copy
        + Add<Output = Self::Vector>
        + Sub<Output = Self::Vector>
        + Mul<Output = Self::Vector>
        + Div<Output = Self::Vector>
        + Neg<Output = Self::Vector>;

    /// `value` in every lane.
    fn splat(value: f64) -> Self::Vector;

    /// The vector of `values` (`N` of them).
    fn load(values: &[f64]) -> Self::Vector;

    /// Writes the lanes of `v` into `out` (`N` of them).
    fn store(v: Self::Vector, out: &mut [f64]);

    /// `a b + c` with one rounding per lane (an FMA instruction).
    fn fused_mul_add(a: Self::Vector, b: Self::Vector, c: Self::Vector) -> Self::Vector;

    /// The square root of every lane, correctly rounded (as `f64::sqrt`).
    fn sqrt(v: Self::Vector) -> Self::Vector;

    /// Bit `i` set iff lane `i` is positive and finite (not NaN).
    fn positive_finite(v: Self::Vector) -> u32;

    /// Lane `i` of `a` where bit `i` of `mask` is set, else of `b` (a
    /// blend: every bit pattern passes unchanged).
    fn select(mask: u32, a: Self::Vector, b: Self::Vector) -> Self::Vector;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::LaneCount<4> {}
    impl Sealed for super::LaneCount<8> {}
}

macro_rules! lane_count {
    ($n:literal, $vector:ty) => {
        impl SupportedLaneCount for LaneCount<$n> {
            type Vector = $vector;

            #[inline(always)]
            fn splat(value: f64) -> $vector {
                <$vector>::splat(value)
            }

            #[inline(always)]
            fn load(values: &[f64]) -> $vector {
                <$vector>::new(values.try_into().expect(concat!($n, " lanes")))
            }

            #[inline(always)]
            fn store(v: $vector, out: &mut [f64]) {
                out.copy_from_slice(&v.to_array());
            }

            #[inline(always)]
            fn fused_mul_add(a: $vector, b: $vector, c: $vector) -> $vector {
                a.mul_add(b, c)
            }

            #[inline(always)]
            fn sqrt(v: $vector) -> $vector {
                v.sqrt()
            }

            #[inline(always)]
            fn positive_finite(v: $vector) -> u32 {
                // Ordered comparisons: false for NaN.
                let above = v.simd_gt(<$vector>::splat(0.0));
                let below = v.simd_lt(<$vector>::splat(f64::INFINITY));
                (above & below).to_bitmask()
            }

            #[inline(always)]
            fn select(mask: u32, a: $vector, b: $vector) -> $vector {
                let ones = |i: usize| f64::from_bits(if mask >> i & 1 == 1 { u64::MAX } else { 0 });
                <$vector>::new(std::array::from_fn(ones)).select(a, b)
            }
        }
    };
}

lane_count!(4, wide::f64x4);
lane_count!(8, wide::f64x8);

/// One `f64` per lane.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct Lanes<const N: usize>(<LaneCount<N> as SupportedLaneCount>::Vector)
where
    LaneCount<N>: SupportedLaneCount;

impl<const N: usize> Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Lane `i` holds `values[i]`.
    #[inline(always)]
    pub fn new(values: [f64; N]) -> Self {
        Lanes(LaneCount::<N>::load(&values))
    }

    /// `value` in every lane.
    #[inline(always)]
    pub fn splat(value: f64) -> Self {
        Lanes(LaneCount::<N>::splat(value))
    }

    /// Lane `i` holds `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self::new(std::array::from_fn(f))
    }

    /// The value of every lane.
    #[inline(always)]
    pub fn to_array(self) -> [f64; N] {
        let mut values = [0.0; N];
        LaneCount::<N>::store(self.0, &mut values);
        values
    }

    /// The value of lane `i`.
    #[inline(always)]
    pub fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }

    /// Sets lane `i` to `value`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, value: f64) {
        let mut values = self.to_array();
        values[i] = value;
        *self = Self::new(values);
    }

    /// Lane `i` of `a` where bit `i` of `mask` is set, else of `b`.
    #[inline(always)]
    pub fn select(mask: u32, a: Self, b: Self) -> Self {
        Lanes(LaneCount::<N>::select(mask, a.0, b.0))
    }

    /// The lanes as an array, to read and write in place.
    #[inline(always)]
    pub fn lanes_mut(&mut self) -> &mut [f64; N] {
        &mut as_arrays_mut(std::slice::from_mut(self))[0]
    }

    /// `f64::sqrt` per lane (IEEE square roots are correctly rounded, so
    /// each lane equals the scalar root).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        Lanes(LaneCount::<N>::sqrt(self.0))
    }

    /// `a b + c` per lane, exactly as [`crate::scalar::mul_add`]: fused iff the
    /// build's CPU has FMA.
    #[inline(always)]
    pub fn mul_add(a: Self, b: Self, c: Self) -> Self {
        if cfg!(target_feature = "fma") {
            Lanes(LaneCount::<N>::fused_mul_add(a.0, b.0, c.0))
        } else {
            a * b + c
        }
    }

    /// `f64::sin_cos` per lane (the standard library's, as the scalar
    /// generated code takes the sine and cosine of a computed angle).
    #[inline]
    pub fn sin_cos(x: Self) -> (Self, Self) {
        let pairs = x.to_array().map(f64::sin_cos);
        (Self::from_fn(|i| pairs[i].0), Self::from_fn(|i| pairs[i].1))
    }

    /// `f64::sin` per lane.
    #[inline]
    pub fn sin(x: Self) -> Self {
        Self::new(x.to_array().map(f64::sin))
    }

    /// `f64::cos` per lane.
    #[inline]
    pub fn cos(x: Self) -> Self {
        Self::new(x.to_array().map(f64::cos))
    }
}

impl<const N: usize> Default for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        Self::splat(0.0)
    }
}

impl<const N: usize> fmt::Debug for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Lanes").field(&self.to_array()).finish()
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident) => {
        impl<const N: usize> $trait for Lanes<N>
        where
            LaneCount<N>: SupportedLaneCount,
        {
            type Output = Self;

            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                Lanes($trait::$method(self.0, other.0))
            }
        }
    };
}

binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);
binary!(Div, div);

impl<const N: usize> Neg for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    type Output = Self;

    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(-self.0)
    }
}

impl<const N: usize> AddAssign for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn add_assign(&mut self, other: Self) {
        *self = *self + other;
    }
}

/// `values` as arrays of their lanes: `as_arrays(v)[k][i]` is lane `i` of
/// `v[k]`, read in place (a lane count not known at compile time picks a
/// lane with a plain load, not a vector round trip through the stack).
pub fn as_arrays<const N: usize>(values: &[Lanes<N>]) -> &[[f64; N]]
where
    LaneCount<N>: SupportedLaneCount,
{
    const { assert!(std::mem::size_of::<Lanes<N>>() == std::mem::size_of::<[f64; N]>()) };
    // SAFETY: `Lanes<N>` is `repr(transparent)` over `wide`'s vector of N
    // f64s, which is plain data (`bytemuck::Pod`) whose `to_array` is a cast
    // to `[f64; N]`: the same N f64s in lane order, with the size checked
    // above and an alignment at least that of f64.
    unsafe { std::slice::from_raw_parts(values.as_ptr().cast(), values.len()) }
}

/// [`as_arrays`], mutable: writing `as_arrays_mut(v)[k][i]` sets lane `i`
/// of `v[k]`.
pub fn as_arrays_mut<const N: usize>(values: &mut [Lanes<N>]) -> &mut [[f64; N]]
where
    LaneCount<N>: SupportedLaneCount,
{
    const { assert!(std::mem::size_of::<Lanes<N>>() == std::mem::size_of::<[f64; N]>()) };
    // SAFETY: as in `as_arrays`; every bit pattern is a valid f64 and a valid vector.
    unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast(), values.len()) }
}

/// `dst[k]` = lane `i` of `src[k]`.
#[inline]
pub fn read_lane<const N: usize>(src: &[Lanes<N>], i: usize, dst: &mut [f64])
where
    LaneCount<N>: SupportedLaneCount,
{
    for (d, s) in dst.iter_mut().zip(as_arrays(src)) {
        *d = s[i];
    }
}

/// Lane `i` of `dst[k]` = `src[k]`.
#[inline]
pub fn write_lane<const N: usize>(dst: &mut [Lanes<N>], i: usize, src: &[f64])
where
    LaneCount<N>: SupportedLaneCount,
{
    for (d, s) in as_arrays_mut(dst).iter_mut().zip(src) {
        d[i] = *s;
    }
}

/// `(sin x_k, cos x_k)` of every lane of every angle: [`trig::sin_cos`] of
/// each angle's lanes, so lane `i` is the scalar generated code's value.
#[inline]
pub fn sin_cos<const K: usize, const N: usize>(x: [Lanes<N>; K]) -> ([Lanes<N>; K], [Lanes<N>; K])
where
    LaneCount<N>: SupportedLaneCount,
{
    let (mut s, mut c) = ([Lanes::splat(0.0); K], [Lanes::splat(0.0); K]);
    let (sf, cf) = (
        as_arrays_mut(&mut s).as_flattened_mut(),
        as_arrays_mut(&mut c).as_flattened_mut(),
    );
    trig::sin_cos_into(as_arrays(&x).as_flattened(), sf, cf);
    (s, c)
}

/// Per lane, whether tree factors (the layout of
/// [`TreeFactorization`](crate::dynamics::TreeFactorization), `nv` x `nv`)
/// have only positive, finite pivots: its `is_positive_definite` per lane.
pub fn positive_definite<const N: usize>(factors: &[Lanes<N>], nv: usize) -> [bool; N]
where
    LaneCount<N>: SupportedLaneCount,
{
    assert_eq!(factors.len(), nv * nv, "factors of an nv x nv matrix");
    // Every lane's pivots at once: `tree_factorization::is_positive_pivot` of each.
    let mut definite = u32::MAX;
    for d in factors.iter().step_by(nv + 1) {
        definite &= LaneCount::<N>::positive_finite(d.0);
    }
    std::array::from_fn(|i| definite >> i & 1 == 1)
}

/// The Jacobians of one arm's tip per lane (the lane form of
/// [`TipJacobian`](crate::TipJacobian), column-major).
#[derive(Debug, Clone)]
pub struct LaneTipJacobian<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Jb, 6 x 6.
    pub base: [Lanes<N>; 36],
    /// Jm, 6 x n_arm.
    pub joints: Vec<Lanes<N>>,
}

/// What the lane `stage` function writes: the lane form of
/// [`StageOut`](crate::dynamics::StageOut), in the same layouts.
#[derive(Debug, Clone)]
pub struct LaneStage<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// nv x nv, column-major (both triangles).
    pub m: Vec<Lanes<N>>,
    /// nv x nv tree factors of M (the layout of `TreeFactorization`).
    pub factors: Vec<Lanes<N>>,
    /// C, nv.
    pub c: Vec<Lanes<N>>,
    /// Jb and Jm of every arm.
    pub jacobians: Vec<LaneTipJacobian<N>>,
    /// Tip poses in the base frame, one per arm.
    pub tip_poses: Vec<Pose<Lanes<N>>>,
}

impl<const N: usize> LaneStage<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Zeroed outputs for `model`.
    pub fn for_model(model: &Model) -> Self {
        let (nv, zero) = (model.nv(), Lanes::splat(0.0));
        LaneStage {
            m: vec![zero; nv * nv],
            factors: vec![zero; nv * nv],
            c: vec![zero; nv],
            jacobians: model
                .arms
                .iter()
                .map(|a| LaneTipJacobian {
                    base: [zero; 36],
                    joints: vec![zero; 6 * a.joints.len()],
                })
                .collect(),
            tip_poses: vec![
                Pose {
                    rotation: [[zero; 3]; 3],
                    origin: [zero; 3],
                };
                model.arms.len()
            ],
        }
    }

    /// Per lane, whether the last M was positive definite.
    pub fn positive_definite(&self) -> [bool; N] {
        positive_definite(&self.factors, self.c.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar;

    #[test]
    fn lanes_are_aligned_to_their_size() {
        assert_eq!(std::mem::size_of::<Lanes<4>>(), 32);
        assert_eq!(std::mem::align_of::<Lanes<4>>(), 32);
        assert_eq!(std::mem::size_of::<Lanes<8>>(), 64);
        assert_eq!(std::mem::align_of::<Lanes<8>>(), 64);
    }

    #[test]
    fn every_operation_acts_per_lane_as_on_f64() {
        let a = Lanes::<4>::new([1.5, -2.0, 1e300, 0.1]);
        let b = Lanes::<4>::new([3.0, 0.7, 1e10, 0.2]);
        let c = Lanes::<4>::new([-0.25, 4.0, -1e300, 0.3]);
        for i in 0..4 {
            let (x, y, z) = (a.lane(i), b.lane(i), c.lane(i));
            assert_eq!((a + b).lane(i).to_bits(), (x + y).to_bits());
            assert_eq!((a - b).lane(i).to_bits(), (x - y).to_bits());
            assert_eq!((a * b).lane(i).to_bits(), (x * y).to_bits());
            assert_eq!((a / b).lane(i).to_bits(), (x / y).to_bits());
            assert_eq!((-a).lane(i).to_bits(), (-x).to_bits());
            let fma = Lanes::mul_add(a, b, c).lane(i);
            assert_eq!(fma.to_bits(), scalar::mul_add(x, y, z).to_bits());
            assert_eq!((b * b).sqrt().lane(i).to_bits(), (y * y).sqrt().to_bits());
            assert!(a.sqrt().lane(i).is_nan() == x.sqrt().is_nan());
        }
        let mut d = a;
        d.lanes_mut()[2] = 7.0;
        assert_eq!(d.to_array(), [1.5, -2.0, 7.0, 0.1]);
    }

    #[test]
    fn sin_cos_is_the_scalar_one_per_lane_including_the_fallback() {
        let x = [
            Lanes::<8>::new([0.0, 1.0, -3.0, 1e6, f64::NAN, 2.5, -1e9, 0.25]),
            Lanes::<8>::splat(0.5),
        ];
        let (s, c) = sin_cos(x);
        for (k, angle) in x.iter().enumerate() {
            for i in 0..8 {
                let (es, ec) = trig::sin_cos([angle.lane(i)]);
                assert_eq!(s[k].lane(i).to_bits(), es[0].to_bits());
                assert_eq!(c[k].lane(i).to_bits(), ec[0].to_bits());
            }
        }
    }

    #[test]
    fn lanes_read_and_written_as_arrays_are_the_lanes() {
        let mut v = vec![Lanes::<4>::new([1.0, 2.0, 3.0, 4.0]), Lanes::<4>::splat(-1.0)];
        assert_eq!(as_arrays(&v), &[[1.0, 2.0, 3.0, 4.0], [-1.0; 4]]);
        as_arrays_mut(&mut v)[1][2] = 7.0;
        assert_eq!(v[1].to_array(), [-1.0, -1.0, 7.0, -1.0]);
        let w = [Lanes::<8>::from_fn(|i| i as f64)];
        assert_eq!(as_arrays(&w)[0], std::array::from_fn(|i| i as f64));
    }

    #[test]
    fn positive_definiteness_is_per_lane() {
        let mut f = vec![Lanes::<4>::splat(1.0); 4];
        f[3].set_lane(1, -1.0);
        f[0].set_lane(2, f64::INFINITY);
        f[1].set_lane(3, -5.0);
        assert_eq!(positive_definite(&f, 2), [true, false, false, true]);
        let pivots = [0.0, -0.0, 1e-300, f64::NAN, -f64::INFINITY, f64::MAX, 5e-324, -1.0];
        let mut f = vec![Lanes::<8>::splat(1.0); 4];
        f[0] = Lanes::new(pivots);
        let want = pivots.map(crate::dynamics::tree_factorization::is_positive_pivot);
        assert_eq!(positive_definite(&f, 2), want);
        assert_eq!(want, [false, false, true, false, false, true, true, false]);
    }

    /// Every mask of 4 and of 8 lanes picks exactly its lanes, each bit
    /// pattern (signed zero, NaN payload, infinity) passed unchanged.
    #[test]
    fn select_takes_the_masked_lanes_bit_for_bit() {
        let a = [
            -0.0,
            f64::from_bits(0x7ff8_0000_dead_beef),
            f64::INFINITY,
            1.5,
            5e-324,
            -2.0,
            0.0,
            3.0,
        ];
        let b = [0.0, -1.0, f64::NEG_INFINITY, f64::NAN, 7.0, -0.0, 1e300, -3.0];
        for mask in 0..256u32 {
            let got = Lanes::<8>::select(mask, Lanes::new(a), Lanes::new(b)).to_array();
            let four = Lanes::<4>::select(mask & 15, Lanes::from_fn(|i| a[i]), Lanes::from_fn(|i| b[i])).to_array();
            for i in 0..8 {
                let want = if mask >> i & 1 == 1 { a[i] } else { b[i] };
                assert_eq!(got[i].to_bits(), want.to_bits(), "mask {mask:08b}, lane {i}");
                if i < 4 {
                    assert_eq!(four[i].to_bits(), want.to_bits(), "mask {:04b}, lane {i}", mask & 15);
                }
            }
        }
    }
}
