//! Angles that stay exact when they are rational multiples of pi.
//!
//! A description writes `pi/2` or `90deg` where it means a right angle; the
//! code generator then folds the zeros and ones of the rotation away. An
//! [`Angle`] keeps such values as a reduced fraction `num/den` of pi, and its
//! [`Angle::sin_cos`] returns exact `0.0`, `1.0`, `-1.0` for multiples of pi/2
//! and [`FRAC_1_SQRT_2`] for odd multiples of pi/4. Anything else is a plain
//! number of radians.
//!
//! Accepted text ([`Angle::parse`]): a number of radians (`0.3`, `-1e-2`), a
//! multiple of pi (`pi`, `-pi`, `pi/2`, `3*pi/4`, `-3*pi/2`, `3pi/4`, `0.5*pi`,
//! with `π` for `pi`), or degrees (`90deg`, `-45deg`, `30.5deg`, `90°`).
//! Integer coefficients and integer degrees stay exact.

use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::fmt;

/// An angle in radians, exact when it is a rational multiple of pi.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angle(Repr);

#[derive(Clone, Copy, Debug, PartialEq)]
enum Repr {
    /// `num/den * pi`, reduced, `den > 0`.
    PiFraction { num: i64, den: i64 },
    /// Any other value, radians.
    Radians(f64),
}

/// Largest |k| for which a number is tested against k*pi/4 when snapping.
const MAX_SNAP_QUARTERS: f64 = 1.0e9;

/// Numbers within this many ulps of k*pi/4 snap to the exact fraction.
const SNAP_ULPS: f64 = 2.0;

impl Angle {
    /// The zero angle (exact).
    pub const ZERO: Angle = Angle(Repr::PiFraction { num: 0, den: 1 });

    /// `num/den * pi`, exact. Returns `None` when `den == 0` or the reduced
    /// fraction does not fit in `i64`.
    pub fn pi_fraction(num: i64, den: i64) -> Option<Angle> {
        if den == 0 {
            return None;
        }
        let (mut n, mut d) = (i128::from(num), i128::from(den));
        if d < 0 {
            (n, d) = (-n, -d);
        }
        let g = gcd(n.unsigned_abs(), d.unsigned_abs()).max(1) as i128;
        let (num, den) = (i64::try_from(n / g).ok()?, i64::try_from(d / g).ok()?);
        Some(Angle(Repr::PiFraction { num, den }))
    }

    /// A plain number of radians, kept as it is (no snapping to pi fractions).
    pub fn radians(value: f64) -> Angle {
        Angle(Repr::Radians(value))
    }

    /// The angle in radians.
    pub fn value(&self) -> f64 {
        match self.0 {
            Repr::PiFraction { num, den } => num as f64 * PI / den as f64,
            Repr::Radians(x) => x,
        }
    }

    /// `(num, den)` with the angle equal to `num/den * pi`, if it is exact.
    pub fn as_pi_fraction(&self) -> Option<(i64, i64)> {
        match self.0 {
            Repr::PiFraction { num, den } => Some((num, den)),
            Repr::Radians(_) => None,
        }
    }

    /// Whether the angle is an exact rational multiple of pi.
    pub fn is_exact(&self) -> bool {
        self.as_pi_fraction().is_some()
    }

    /// Whether the value is finite (exact angles always are).
    pub fn is_finite(&self) -> bool {
        self.value().is_finite()
    }

    /// `(sin, cos)`: exact for multiples of pi/2, `±FRAC_1_SQRT_2` for odd
    /// multiples of pi/4, `f64::sin_cos` otherwise.
    pub fn sin_cos(&self) -> (f64, f64) {
        match self.0 {
            Repr::PiFraction { num, den } => fraction_sin_cos(num, den),
            Repr::Radians(x) => x.sin_cos(),
        }
    }

    /// Parses an angle from text; see the module documentation for the forms.
    pub fn parse(text: &str) -> Result<Angle, String> {
        let compact: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        let lower = compact.to_lowercase().replace('π', "pi");
        let angle = if lower.is_empty() {
            Err("empty angle".to_string())
        } else if let Some(deg) = lower.strip_suffix("deg").or_else(|| lower.strip_suffix('°')) {
            parse_degrees(deg)
        } else if let Some((coef, div)) = lower.split_once("pi") {
            parse_pi_multiple(coef, div)
        } else {
            parse_number(&lower).map(Angle::from)
        };
        angle.map_err(|why| format!("invalid angle '{}': {why}", text.trim()))
    }
}

impl Default for Angle {
    fn default() -> Angle {
        Angle::ZERO
    }
}

/// A number of radians; values within 2 ulp of a multiple of pi/4 (such as
/// `std::f64::consts::FRAC_PI_2`) become exact, every other value is kept.
impl From<f64> for Angle {
    fn from(x: f64) -> Angle {
        snap_to_quarter_pi(x).unwrap_or(Angle(Repr::Radians(x)))
    }
}

/// Writes exact angles as `pi`, `-pi/2`, `3*pi/4`, others as radians; the
/// output parses back to the same angle.
impl fmt::Display for Angle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Repr::PiFraction { num: 0, .. } => f.write_str("0"),
            Repr::PiFraction { num, den } => {
                let coef = match num {
                    1 => String::new(),
                    -1 => "-".to_string(),
                    n => format!("{n}*"),
                };
                let div = if den == 1 { String::new() } else { format!("/{den}") };
                write!(f, "{coef}pi{div}")
            }
            Repr::Radians(x) => write!(f, "{x:?}"),
        }
    }
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `(sin, cos)` of `num/den * pi`.
fn fraction_sin_cos(num: i64, den: i64) -> (f64, f64) {
    let (num, den) = (i128::from(num), i128::from(den));
    let r = num.rem_euclid(2 * den);
    if (4 * r) % den == 0 {
        return quarter_sin_cos((4 * r / den) as usize);
    }
    let centred = if r > den { r - 2 * den } else { r };
    (centred as f64 * PI / den as f64).sin_cos()
}

/// `(sin, cos)` of `k * pi/4`, `k` in `0..8`.
fn quarter_sin_cos(k: usize) -> (f64, f64) {
    const H: f64 = FRAC_1_SQRT_2;
    const TABLE: [(f64, f64); 8] = [
        (0.0, 1.0),
        (H, H),
        (1.0, 0.0),
        (H, -H),
        (0.0, -1.0),
        (-H, -H),
        (-1.0, 0.0),
        (-H, H),
    ];
    TABLE[k]
}

/// The exact multiple of pi/4 that `x` rounds to, if it lies within 2 ulp.
fn snap_to_quarter_pi(x: f64) -> Option<Angle> {
    let k = (x / std::f64::consts::FRAC_PI_4).round();
    if !k.is_finite() || k.abs() > MAX_SNAP_QUARTERS {
        return None;
    }
    let exact = Angle::pi_fraction(k as i64, 4)?;
    let tolerance = SNAP_ULPS * ulp(x.abs().max(exact.value().abs()));
    ((x - exact.value()).abs() <= tolerance).then_some(exact)
}

/// The distance from `x >= 0` to the next larger `f64`.
fn ulp(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1) - x
}

/// A finite decimal number.
fn parse_number(text: &str) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|_| "not a number".to_string())?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err("must be finite".to_string())
    }
}

/// `coef` is what stands before `pi` (`""`, `"-"`, `"3*"`, `"0.5*"`), `div`
/// what follows it (`""`, `"/4"`).
fn parse_pi_multiple(coef: &str, div: &str) -> Result<Angle, String> {
    let coef = coef.strip_suffix('*').unwrap_or(coef);
    let den = match div {
        "" => 1,
        _ => parse_divisor(div)?,
    };
    let num = match coef {
        "" | "+" => Some(1),
        "-" => Some(-1),
        c => c.parse::<i64>().ok(),
    };
    match num {
        Some(num) => Angle::pi_fraction(num, den).ok_or_else(|| "out of range".to_string()),
        None => Ok(Angle::from(parse_number(coef)? * PI / den as f64)),
    }
}

/// `"/d"` with `d` a positive integer.
fn parse_divisor(div: &str) -> Result<i64, String> {
    let digits = div
        .strip_prefix('/')
        .ok_or_else(|| "expected '/' and an integer after 'pi'".to_string())?;
    match digits.parse::<i64>() {
        Ok(d) if d > 0 => Ok(d),
        _ => Err("the divisor of pi must be a positive integer".to_string()),
    }
}

/// Degrees; integer degrees are exact (`d/180 * pi`).
fn parse_degrees(deg: &str) -> Result<Angle, String> {
    if let Ok(d) = deg.parse::<i64>() {
        return Angle::pi_fraction(d, 180).ok_or_else(|| "out of range".to_string());
    }
    let d = parse_number(deg)?;
    if d.fract() == 0.0 && d.abs() < 1e15 {
        return Angle::pi_fraction(d as i64, 180).ok_or_else(|| "out of range".to_string());
    }
    Ok(Angle::radians(d.to_radians()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    /// pi/2 to six decimals: not pi/2, and must not become it.
    #[allow(clippy::approx_constant)]
    const NEARLY_FRAC_PI_2: f64 = 1.570796;

    fn exact(num: i64, den: i64) -> Angle {
        Angle::pi_fraction(num, den).unwrap()
    }

    #[test]
    fn parses_pi_multiples_exactly() {
        assert_eq!(Angle::parse("pi"), Ok(exact(1, 1)));
        assert_eq!(Angle::parse("-pi"), Ok(exact(-1, 1)));
        assert_eq!(Angle::parse("pi/2"), Ok(exact(1, 2)));
        assert_eq!(Angle::parse(" -pi/2 "), Ok(exact(-1, 2)));
        assert_eq!(Angle::parse("3*pi/4"), Ok(exact(3, 4)));
        assert_eq!(Angle::parse("3 * pi / 4"), Ok(exact(3, 4)));
        assert_eq!(Angle::parse("2*pi/3"), Ok(exact(2, 3)));
        assert_eq!(Angle::parse("-3*pi/2"), Ok(exact(-3, 2)));
        assert_eq!(Angle::parse("3pi/4"), Ok(exact(3, 4)));
        assert_eq!(Angle::parse("π/4"), Ok(exact(1, 4)));
        assert_eq!(Angle::parse("2*pi/4"), Ok(exact(1, 2)));
    }

    #[test]
    fn decimal_coefficient_snaps_when_it_lands_on_a_quarter() {
        assert_eq!(Angle::parse("0.5*pi"), Ok(exact(1, 2)));
        let a = Angle::parse("0.3*pi").unwrap();
        assert!(!a.is_exact());
        assert_eq!(a.value(), 0.3 * PI);
    }

    #[test]
    fn parses_degrees() {
        assert_eq!(Angle::parse("90deg"), Ok(exact(1, 2)));
        assert_eq!(Angle::parse("-45deg"), Ok(exact(-1, 4)));
        assert_eq!(Angle::parse("90°"), Ok(exact(1, 2)));
        assert_eq!(Angle::parse("180.0 deg"), Ok(exact(1, 1)));
        assert_eq!(Angle::parse("30deg"), Ok(exact(1, 6)));
        let a = Angle::parse("30.5deg").unwrap();
        assert!(!a.is_exact());
        assert!((a.value() - 30.5 * PI / 180.0).abs() < 1e-15);
    }

    #[test]
    fn parses_plain_numbers_as_radians() {
        assert_eq!(Angle::parse("0.3"), Ok(Angle::radians(0.3)));
        assert_eq!(Angle::parse("0"), Ok(Angle::ZERO));
        assert_eq!(Angle::parse("1.5707963267948966"), Ok(exact(1, 2)));
        assert!(!Angle::parse("1.570796").unwrap().is_exact());
    }

    #[test]
    fn rejects_malformed_text() {
        for bad in [
            "", "abc", "pi/0", "pi/-2", "pi/x", "pi*2", "2*pi/2.5", "xpi", "nan", "inf", "deg", "1e400",
        ] {
            let err = Angle::parse(bad).expect_err(bad);
            assert!(err.contains("invalid angle"), "{bad}: {err}");
        }
    }

    #[test]
    fn numbers_near_quarter_pi_snap_within_two_ulp() {
        assert_eq!(Angle::from(FRAC_PI_2), exact(1, 2));
        assert_eq!(Angle::from(-FRAC_PI_4), exact(-1, 4));
        assert_eq!(Angle::from(PI), exact(1, 1));
        assert_eq!(Angle::from(3.0 * FRAC_PI_2), exact(3, 2));
        assert_eq!(Angle::from(f64::from_bits(FRAC_PI_2.to_bits() + 2)), exact(1, 2));
        assert!(!Angle::from(f64::from_bits(FRAC_PI_2.to_bits() + 4)).is_exact());
        assert!(!Angle::from(NEARLY_FRAC_PI_2).is_exact());
        assert_eq!(Angle::from(0.0), Angle::ZERO);
        assert_eq!(Angle::from(-0.0), Angle::ZERO);
        assert!(!Angle::from(1e-300).is_exact());
        assert!(!Angle::from(f64::NAN).is_finite());
        assert!(!Angle::from(f64::INFINITY).is_finite());
    }

    #[test]
    fn sin_cos_is_exact_on_right_angles() {
        assert_eq!(exact(0, 1).sin_cos(), (0.0, 1.0));
        assert_eq!(exact(1, 2).sin_cos(), (1.0, 0.0));
        assert_eq!(exact(1, 1).sin_cos(), (0.0, -1.0));
        assert_eq!(exact(-1, 2).sin_cos(), (-1.0, 0.0));
        assert_eq!(exact(3, 2).sin_cos(), (-1.0, 0.0));
        assert_eq!(exact(-3, 2).sin_cos(), (1.0, 0.0));
        assert_eq!(exact(7, 1).sin_cos(), (0.0, -1.0));
        assert_eq!(exact(-4, 1).sin_cos(), (0.0, 1.0));
    }

    #[test]
    fn sin_cos_of_odd_quarters_is_frac_1_sqrt_2() {
        let h = FRAC_1_SQRT_2;
        assert_eq!(exact(1, 4).sin_cos(), (h, h));
        assert_eq!(exact(3, 4).sin_cos(), (h, -h));
        assert_eq!(exact(-1, 4).sin_cos(), (-h, h));
        assert_eq!(exact(-3, 4).sin_cos(), (-h, -h));
        assert_eq!(exact(9, 4).sin_cos(), (h, h));
    }

    #[test]
    fn sin_cos_of_other_values_is_close_to_f64() {
        for a in [exact(2, 3), exact(1, 6), exact(-5, 3), Angle::radians(0.3)] {
            let (s, c) = a.sin_cos();
            let (s0, c0) = a.value().sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "{a}");
        }
        assert_eq!(Angle::radians(0.3).sin_cos(), 0.3f64.sin_cos());
    }

    #[test]
    fn value_of_exact_angles_matches_consts() {
        assert_eq!(exact(1, 2).value(), FRAC_PI_2);
        assert_eq!(exact(1, 4).value(), FRAC_PI_4);
        assert_eq!(exact(-1, 1).value(), -PI);
        assert_eq!(Angle::ZERO.value(), 0.0);
    }

    #[test]
    fn display_round_trips() {
        for a in [
            exact(1, 1),
            exact(-1, 2),
            exact(3, 4),
            exact(2, 1),
            exact(-3, 2),
            Angle::ZERO,
            Angle::radians(0.3),
            Angle::radians(-NEARLY_FRAC_PI_2),
        ] {
            assert_eq!(Angle::parse(&a.to_string()), Ok(a), "{a}");
        }
        assert_eq!(exact(-3, 2).to_string(), "-3*pi/2");
    }

    #[test]
    fn pi_fraction_reduces_and_rejects_zero_denominator() {
        assert_eq!(Angle::pi_fraction(6, -8).unwrap().as_pi_fraction(), Some((-3, 4)));
        assert_eq!(Angle::pi_fraction(0, 5), Some(Angle::ZERO));
        assert_eq!(Angle::pi_fraction(1, 0), None);
        assert!(Angle::pi_fraction(i64::MIN, -1).is_none());
    }
}
