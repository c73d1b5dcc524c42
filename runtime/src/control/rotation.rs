//! Kinematics of the rotation vector (exponential coordinates) of an error
//! rotation, used for the orientation part of the impedance.
//!
//! Let R_e = exp([phi]x) with its spatial angular velocity w_e
//! (R_e' = [w_e]x R_e). With theta = |phi|,
//!
//! ```text
//! phi'  = Jl^-1(phi) w_e
//! Jl    = I + (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2      (left Jacobian of SO(3))
//! Jl^-1 = I - 1/2 [phi]x + c(t) [phi]x^2,   c(t) = 1/t^2 - (1 + cos t)/(2 t sin t)
//! ```
//!
//! and phi'' = Jl^-1 w_e' + (d/dt Jl^-1) w_e with
//!
//! ```text
//! (d/dt Jl^-1) w = -1/2 phi' x w + (c'(t)/t)(phi . phi') phi x (phi x w)
//!                  + c(t) (phi' x (phi x w) + phi x (phi' x w)).
//! ```
//!
//! Near theta = 0 the coefficients use their Taylor series
//! (c = 1/12 + t^2/720 + t^4/30240 + t^6/1209600,
//! c'/t = 1/360 + t^2/7560 + t^4/201600), which keeps full precision where the
//! closed forms cancel. Jl^-1 is singular only at theta = 2 pi, outside the
//! range [0, pi] of the rotation vector.
//!
//! The rotation vector itself comes from the rotation's unit quaternion
//! (w, v), w >= 0: phi = 2 atan2(|v|, w) v/|v|, accurate to rounding at every
//! angle (the trace-and-acos route loses half the digits near 0 and the
//! axis near pi).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use spacearm_core::spatial::{Mat3, Vec3};

use super::reduction::Real;

/// The rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix.
///
/// Below 14.3 deg (the tip and grasp errors) it is read off the matrix
/// directly: with a = vee(R - R^T) = 4 w v and b = 1 + tr R = 4 w^2, v/w = a/b
/// and phi = 2 atan(|v|/w)/(|v|/w) v/w, without a square root, a normalisation or libm.
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::from(rotation_vector_of(&r.data.0))
}

/// [`rotation_vector`] of a column-major matrix, over any [`Real`]: the
/// series on every lane, and the quaternion's route on the lanes beyond it.
pub fn rotation_vector_of<T: Real>(r: &Mat3<T>) -> Vec3<T> {
    let a = [r[1][2] - r[2][1], r[2][0] - r[0][2], r[0][1] - r[1][0]];
    let b = T::splat(1.0) + (T::splat(0.0) + r[0][0] + r[1][1] + r[2][2]);
    let a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    let inv_b = T::splat(1.0) / b;
    let scale = T::splat(2.0) * inv_b * atan_ratio(a2 * inv_b * inv_b);
    let mut phi = a.map(|x| x * scale);
    for l in 0..T::LANES {
        let (b, a2) = (b.lane(l), a2.lane(l));
        let limit = ATAN_SERIES_BELOW * b;
        if !(b > 0.0 && a2 <= limit * limit) {
            let m = Matrix3::from_fn(|i, j| r[j][i].lane(l));
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
            let v = quaternion_rotation_vector(&q);
            (0..3).for_each(|i| phi[i].set_lane(l, v[i]));
        }
    }
    phi
}

/// The rotation vector of a unit quaternion.
pub fn quaternion_rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    let s = v.norm();
    if s == 0.0 {
        Vector3::zeros()
    } else if s <= ATAN_SERIES_BELOW * w {
        v * (2.0 * atan_ratio((s / w).powi(2)) / w)
    } else {
        v * (2.0 * s.atan2(w) / s)
    }
}

/// Below this ratio |v|/w (an angle of 14.3 deg) [`atan_ratio`] replaces `atan2`.
const ATAN_SERIES_BELOW: f64 = 0.125;

/// atan(x)/x from y = x^2, for |x| <= [`ATAN_SERIES_BELOW`]: its
/// alternating series sum (-y)^j/(2j+1) to j = 8, whose first omitted term,
/// x^18/19, is below 3e-18; evaluated by Estrin's scheme (a dependency
/// chain of five multiply-adds instead of Horner's nine).
fn atan_ratio<T: Real>(y: T) -> T {
    let c = |j: i32| T::splat((-1f64).powi(j) / f64::from(2 * j + 1));
    let y2 = y * y;
    let y4 = y2 * y2;
    let pair = |j: i32| T::mul_add(c(j + 1), y, c(j));
    let low = T::mul_add(pair(2), y2, pair(0));
    let high = T::mul_add(pair(6), y2, pair(4));
    T::mul_add(T::mul_add(c(8), y4, high), y4, low)
}

/// Below this angle the Taylor series replace the closed forms.
const SERIES_BELOW: f64 = 0.1;

/// `(1 - cos t)/t^2` and `(t - sin t)/t^3`, the coefficients of Jl.
fn jl_coefficients(t: f64) -> (f64, f64) {
    if t < SERIES_BELOW {
        let t2 = t * t;
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0 - t2 * t2 * t2 / 40320.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 - t2 * t2 * t2 / 362880.0,
        )
    } else {
        let (s, c) = t.sin_cos();
        ((1.0 - c) / (t * t), (t - s) / (t * t * t))
    }
}

/// `c(t)` of Jl^-1 and `c'(t)/t`.
fn jl_inverse_coefficients(t: f64) -> (f64, f64) {
    if t < SERIES_BELOW {
        let t2 = t * t;
        (
            1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0 + t2 * t2 * t2 / 1209600.0,
            1.0 / 360.0 + t2 / 7560.0 + t2 * t2 / 201600.0,
        )
    } else {
        let half_cot = 1.0 / (0.5 * t).tan();
        let csc2 = 1.0 / (0.5 * t).sin().powi(2);
        let c = 1.0 / (t * t) - half_cot / (2.0 * t);
        let dc = -2.0 / (t * t * t) + csc2 / (4.0 * t) + half_cot / (2.0 * t * t);
        (c, dc / t)
    }
}

/// The left Jacobian Jl(phi).
pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = jl_coefficients(phi.norm());
    let k = phi.cross_matrix();
    Matrix3::identity() + k * a + k * k * b
}

/// Its inverse Jl^-1(phi): phi' = Jl^-1(phi) w_e.
pub fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (c, _) = jl_inverse_coefficients(phi.norm());
    let k = phi.cross_matrix();
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// `(d/dt Jl^-1(phi)) w` for a rotation vector moving at `phi_dot`.
pub fn left_jacobian_inverse_rate(phi: &Vector3<f64>, phi_dot: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let (c, dc_over_t) = jl_inverse_coefficients(phi.norm());
    let phi_w = phi.cross(w);
    -0.5 * phi_dot.cross(w)
        + phi.cross(&phi_w) * (dc_over_t * phi.dot(phi_dot))
        + (phi_dot.cross(&phi_w) + phi.cross(&phi_dot.cross(w))) * c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(r: &Rotation3<f64>) -> Vector3<f64> {
        rotation_vector(r.matrix())
    }

    #[test]
    fn the_rotation_vector_is_accurate_near_zero_and_near_pi() {
        for phi in [
            Vector3::new(1e-11, -3e-11, 2e-11),
            Vector3::new(2e-7, 1e-7, -4e-7),
            Vector3::new(0.3, -0.2, 0.1),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-9),
            Vector3::new(1.0, 2.0, -2.0).normalize() * (std::f64::consts::PI - 1e-6),
        ] {
            let got = log(&Rotation3::new(phi));
            assert!(
                (got - phi).norm() <= 1e-14 * phi.norm().max(1.0) + 1e-12 * phi.norm(),
                "{got:?} vs {phi:?}"
            );
        }
        assert_eq!(rotation_vector(&Matrix3::identity()), Vector3::zeros());
    }

    #[test]
    fn jacobian_and_inverse_are_inverses_for_small_and_large_angles() {
        for phi in [
            Vector3::new(1e-9, -2e-9, 0.0),
            Vector3::new(0.03, -0.05, 0.02),
            Vector3::new(0.3, 0.9, -1.2),
            Vector3::new(-2.0, 1.0, 1.5),
        ] {
            let p = left_jacobian(&phi) * left_jacobian_inverse(&phi);
            assert!((p - Matrix3::identity()).norm() < 1e-13, "{phi:?}");
        }
    }

    #[test]
    fn the_atan_series_matches_libm_up_to_its_switch() {
        for i in 0..=1000 {
            let x = ATAN_SERIES_BELOW * i as f64 / 1000.0 + 1e-300;
            let want = x.atan() / x;
            assert!((atan_ratio(x * x) - want).abs() <= 3e-16 * want, "x = {x}");
        }
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let switch = 2.0 * ATAN_SERIES_BELOW.atan();
        for angle in [switch * (1.0 - 1e-12), switch * (1.0 + 1e-12)] {
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            assert!((quaternion_rotation_vector(&q) - axis * angle).norm() < 1e-15);
            let r = q.to_rotation_matrix();
            assert!((rotation_vector(r.matrix()) - axis * angle).norm() < 1e-15);
        }
    }

    #[test]
    fn the_series_and_the_closed_forms_agree_at_the_switch() {
        let below = jl_inverse_coefficients(SERIES_BELOW * (1.0 - 1e-12));
        let above = jl_inverse_coefficients(SERIES_BELOW * (1.0 + 1e-12));
        assert!((below.0 - above.0).abs() < 1e-12);
        assert!((below.1 - above.1).abs() < 1e-9);
        let below = jl_coefficients(SERIES_BELOW * (1.0 - 1e-12));
        let above = jl_coefficients(SERIES_BELOW * (1.0 + 1e-12));
        assert!((below.0 - above.0).abs() < 1e-12 && (below.1 - above.1).abs() < 1e-12);
    }

    /// phi(t) = log(exp(t w) R) from the closed forms vs finite differences.
    #[test]
    fn rates_match_finite_differences() {
        let w = Vector3::new(0.4, -0.7, 0.25);
        let wd = Vector3::new(-0.3, 0.2, 0.9);
        for phi0 in [Vector3::new(0.02, 0.01, -0.03), Vector3::new(0.8, -1.1, 0.6)] {
            let r0 = Rotation3::new(phi0);
            // Spatial angular velocity w + t wd + O(t^2): exact enough for phi', phi'' at t = 0.
            let at = |t: f64| Rotation3::new(w * t + wd * (0.5 * t * t)) * r0;
            let h = 1e-4;
            let (pm, p0, pp) = (log(&at(-h)), log(&at(0.0)), log(&at(h)));
            let phi_dot_fd = (pp - pm) / (2.0 * h);
            let phi_ddot_fd = (pp - 2.0 * p0 + pm) / (h * h);
            let phi_dot = left_jacobian_inverse(&p0) * w;
            let phi_ddot = left_jacobian_inverse(&p0) * wd + left_jacobian_inverse_rate(&p0, &phi_dot, &w);
            assert!((phi_dot - phi_dot_fd).norm() < 1e-7, "{phi_dot:?} vs {phi_dot_fd:?}");
            assert!(
                (phi_ddot - phi_ddot_fd).norm() < 1e-4,
                "{phi_ddot:?} vs {phi_ddot_fd:?}"
            );
        }
    }
}
