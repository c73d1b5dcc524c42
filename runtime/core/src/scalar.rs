//! The scalar type the dynamics algorithms are written over.
//!
//! Every algorithm of [`crate::dynamics`] is generic over [`Scalar`]: run with
//! `f64` it is the generic runtime; run with the symbolic scalar of
//! `spacearm-codegen` it records the expression graph that becomes generated
//! code. One algorithm, two backends, equal by construction.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A real number as the dynamics algorithms need it.
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// A known constant (lets a symbolic scalar fold it).
    fn constant(value: f64) -> Self;

    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self);

    /// Zero.
    fn zero() -> Self {
        Self::constant(0.0)
    }

    /// One.
    fn one() -> Self {
        Self::constant(1.0)
    }
}

impl Scalar for f64 {
    #[inline(always)]
    fn constant(value: f64) -> Self {
        value
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
}

/// `a b + c`, as one fused multiply-add where the build's CPU has one (one
/// rounding; the generated code uses it wherever a product feeds a single
/// sum), else as a product and a sum.
#[inline(always)]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    if cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}
