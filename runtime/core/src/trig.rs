//! Sine and cosine of a small array of angles at once, in a form the
//! compiler vectorises (generated code calls it once for all joint angles).
//!
//! Each angle is reduced to r in [-pi/4, pi/4] with x = k pi/2 + r, pi/2
//! split in three parts (Cody and Waite) so that k * part is exact for
//! |x| < 2^19; sin r and cos r are their Taylor series to r^15 and r^16
//! (truncation below 7e-17 relative on the interval), and the quadrant
//! k mod 4 swaps and negates them without branches. Angles beyond
//! [`FAST_LIMIT`] (or not finite) fall back to `f64::sin_cos`. The result is
//! within a few ulp of `f64::sin_cos`.

/// Largest |x| reduced by the fast path.
pub const FAST_LIMIT: f64 = 4.0e5;

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// pi/2 = P1 + P2 + P3, with P1 and P2 of 33 significant bits.
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;

/// Taylor coefficients of sin r / r - 1 in powers of r^2: -1/3!, 1/5!, ...
const SIN: [f64; 7] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];
/// Taylor coefficients of cos r from r^4: 1/4!, -1/6!, ...
const COS: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `(sin x_i, cos x_i)` of every element.
#[inline]
pub fn sin_cos<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..N {
        (s[i], c[i]) = reduced_sin_cos(x[i]);
    }
    fall_back(&x, &mut s, &mut c);
    (s, c)
}

/// [`sin_cos`] of a slice of angles, into `s` and `c` (as long as `x`): one
/// call for the angles of all lanes.
#[inline]
pub fn sin_cos_into(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    let (s, c) = (&mut s[..x.len()], &mut c[..x.len()]);
    for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
        (*s, *c) = reduced_sin_cos(*x);
    }
    fall_back(x, s, c);
}

/// `f64::sin_cos` of the angles the fast path does not reduce.
#[inline(always)]
fn fall_back(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    // A fold, not `any`: without an early exit the test vectorises.
    if !x.iter().fold(true, |ok, v| ok & in_fast_range(*v)) {
        for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            if !in_fast_range(*x) {
                (*s, *c) = x.sin_cos();
            }
        }
    }
}

/// Whether the fast path reduces `x` (false for NaN).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    x.abs() <= FAST_LIMIT
}

#[inline(always)]
fn reduced_sin_cos(x: f64) -> (f64, f64) {
    let shifted = x * FRAC_2_PI + ROUND;
    let k = shifted - ROUND;
    let quadrant = shifted.to_bits();
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let sp = horner(&SIN, z);
    let cp = horner(&COS, z);
    let sin_r = r + r * z * sp;
    let cos_r = 1.0 - 0.5 * z + z * z * cp;
    let swap = quadrant & 1 == 1;
    let (a, b) = if swap { (cos_r, sin_r) } else { (sin_r, cos_r) };
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(a.to_bits() ^ sin_sign),
        f64::from_bits(b.to_bits() ^ cos_sign),
    )
}

/// c_0 + z (c_1 + z (... + z c_6)), from c_6 (the same bits as a fold
/// from 0, as 0 z + c_6 = c_6 for the finite z of the fast path).
#[inline(always)]
fn horner(c: &[f64; 7], z: f64) -> f64 {
    c[..6].iter().rev().fold(c[6], |acc, &k| acc * z + k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / f64::EPSILON
    }

    #[test]
    fn agrees_with_std_to_a_few_ulp_over_the_fast_range() {
        let mut worst = 0.0f64;
        let mut x = -FAST_LIMIT;
        while x < FAST_LIMIT {
            for dx in [0.0, 1e-9, 0.3, std::f64::consts::FRAC_PI_4] {
                let v = x + dx;
                let (s, c) = sin_cos([v]);
                let (es, ec) = v.sin_cos();
                worst = worst.max(ulps(s[0], es)).max(ulps(c[0], ec));
            }
            x += 37.3;
        }
        for v in [
            0.0,
            -0.0,
            1e-300,
            1e-8,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::PI,
            3.0,
            -2.5,
        ] {
            let (s, c) = sin_cos([v]);
            worst = worst.max(ulps(s[0], v.sin())).max(ulps(c[0], v.cos()));
        }
        assert!(worst <= 4.0, "worst difference {worst} ulp");
    }

    #[test]
    fn falls_back_outside_the_fast_range_and_propagates_nan() {
        let (s, c) = sin_cos([1e9, f64::NAN, 0.5]);
        assert_eq!((s[0], c[0]), 1e9f64.sin_cos());
        assert!(s[1].is_nan() && c[1].is_nan());
        assert!((s[2] - 0.5f64.sin()).abs() < 1e-16);
    }
}
