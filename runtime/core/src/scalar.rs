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
