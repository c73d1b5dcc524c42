//! The robot's part of the state rate and of the RK4 update, written once
//! over any [`Real`]: `f64` for a run alone ([`super::simulator`]) and
//! [`Lanes<N>`](spacearm_core::lanes::Lanes) for runs in lockstep, whose
//! robot states the study integrates on lanes; and the 3 x 3 and
//! quaternion products they and the capture's rates
//! ([`crate::capture::rates`]) are made of. All run the same operations in
//! the same order as nalgebra's quaternion and 3 x 3 products (no fused
//! multiply-add), so every lane equals the scalar result bit for bit.

use spacearm_core::spatial::{Mat3, Vec3};

use crate::control::reduction::Real;

/// a x b, as nalgebra's `cross`.
#[inline(always)]
pub fn cross<T: Real>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// R x for R column-major, each sum over the columns in order (as
/// nalgebra's `Matrix3 * Vector3`).
#[inline(always)]
pub fn rotate<T: Real>(r: &Mat3<T>, x: &Vec3<T>) -> Vec3<T> {
    std::array::from_fn(|i| r[0][i] * x[0] + r[1][i] * x[1] + r[2][i] * x[2])
}

/// A B for A, B column-major, as nalgebra's `Matrix3 * Matrix3` (each
/// column A b_j, as [`rotate`]).
#[inline(always)]
pub fn product<T: Real>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    b.map(|column| rotate(a, &column))
}

/// A^T, column-major.
#[inline(always)]
pub fn transposed<T: Real>(a: &Mat3<T>) -> Mat3<T> {
    std::array::from_fn(|j| std::array::from_fn(|i| a[i][j]))
}

/// The vector x rotated by the quaternion [w, u] (`quat` = [w, x, y, z]),
/// as nalgebra's `UnitQuaternion * Vector3`: t = 2 u x v, v + w t + u x t
/// (summed as w t + u x t + v).
#[inline(always)]
pub fn quaternion_rotate<T: Real>(quat: &[T; 4], v: &Vec3<T>) -> Vec3<T> {
    let (w, u) = (quat[0], [quat[1], quat[2], quat[3]]);
    let two = T::splat(2.0);
    let t = cross(&u, v).map(|x| x * two);
    let ut = cross(&u, &t);
    std::array::from_fn(|i| t[i] * w + ut[i] + v[i])
}

/// The conjugate [w, -u] of the quaternion [w, u]: the inverse rotation of
/// a unit quaternion (nalgebra's `inverse_transform_vector` rotates by it).
#[inline(always)]
pub fn conjugate<T: Real>(quat: &[T; 4]) -> [T; 4] {
    [quat[0], -quat[1], -quat[2], -quat[3]]
}

/// 1/2 quat (0, w), nalgebra's quaternion product (its right factor's
/// w = 0), then the half: the rate of a quaternion [w, x, y, z] turning at
/// the body-frame angular velocity w.
#[inline(always)]
pub fn half_product<T: Real>(quat: &[T; 4], w: &Vec3<T>) -> [T; 4] {
    let (s, r) = ([quat[1], quat[2], quat[3], quat[0]], [w[0], w[1], w[2], T::splat(0.0)]);
    let product = [
        s[3] * r[3] - s[0] * r[0] - s[1] * r[1] - s[2] * r[2],
        s[3] * r[0] + s[0] * r[3] + s[1] * r[2] - s[2] * r[1],
        s[3] * r[1] - s[0] * r[2] + s[1] * r[3] + s[2] * r[0],
        s[3] * r[2] + s[0] * r[1] - s[1] * r[0] + s[2] * r[3],
    ];
    let half = T::splat(0.5);
    product.map(|x| x * half)
}

/// The base pose's rate from the quaternion `quat` = [w, x, y, z] (base ->
/// inertial) and eta's first six entries [v0; w0]: r0' = quat v0 (as
/// nalgebra's `UnitQuaternion * Vector3`: t = 2 u x v0,
/// v0 + w t + u x t) and quat' = 1/2 quat (0, w0) (nalgebra's quaternion
/// product, then the half).
#[inline(always)]
pub fn base_pose<T: Real>(quat: &[T; 4], eta_base: &[T; 6]) -> (Vec3<T>, [T; 4]) {
    let v0 = [eta_base[0], eta_base[1], eta_base[2]];
    let w0 = [eta_base[3], eta_base[4], eta_base[5]];
    (quaternion_rotate(quat, &v0), half_product(quat, &w0))
}

/// The external impulse's rate (inertial; angular about the origin): the
/// base wrench `base` = [f; n] (base-frame components, Fb + F_env) on a
/// base at `r0` with attitude `rotation` (R0, column-major), plus each
/// tip's load [f; n] (inertial) at its position:
/// [R0 f + sum f_h; r0 x R0 f + R0 n + sum (x_h x f_h + n_h)].
#[inline(always)]
pub fn impulse<'a, T: Real + 'a>(
    rotation: &Mat3<T>,
    r0: &Vec3<T>,
    base: &[T; 6],
    tips: impl Iterator<Item = (&'a Vec3<T>, &'a [T; 6])>,
) -> [T; 6] {
    let f_in = rotate(rotation, &[base[0], base[1], base[2]]);
    let (arm, n_in) = (cross(r0, &f_in), rotate(rotation, &[base[3], base[4], base[5]]));
    let mut lin = f_in;
    let mut ang: Vec3<T> = std::array::from_fn(|i| arm[i] + n_in[i]);
    for (position, w) in tips {
        let f = [w[0], w[1], w[2]];
        let moment = cross(position, &f);
        for i in 0..3 {
            lin[i] = lin[i] + f[i];
            ang[i] = ang[i] + (moment[i] + w[3 + i]);
        }
    }
    [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]
}

/// `out` = y + a k, an RK4 stage's state.
#[inline(always)]
pub fn axpy<T: Real>(out: &mut [T], y: &[T], a: T, k: &[T]) {
    for ((o, y), k) in out.iter_mut().zip(y).zip(k) {
        *o = staged(*y, a, *k);
    }
}

/// One entry of [`axpy`]: y + a k.
#[inline(always)]
pub fn staged<T: Real>(y: T, a: T, k: T) -> T {
    y + a * k
}

/// The RK4 update y += w (k1 + 2 (k2 + k3) + k4), w = h/6.
#[inline(always)]
pub fn advance<T: Real>(y: &mut [T], w: T, k: [&[T]; 4]) {
    let stages = k[0].iter().zip(k[1]).zip(k[2]).zip(k[3]);
    for (y, (((k1, k2), k3), k4)) in y.iter_mut().zip(stages) {
        *y = advanced(*y, w, [*k1, *k2, *k3, *k4]);
    }
}

/// One entry of [`advance`]: y + w (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
pub fn advanced<T: Real>(y: T, w: T, k: [T; 4]) -> T {
    y + w * (k[0] + T::splat(2.0) * (k[1] + k[2]) + k[3])
}

/// R0 (column-major) of the stored quaternion [w, x, y, z], as nalgebra's
/// `UnitQuaternion::from_quaternion(q).to_rotation_matrix()`: q over its
/// norm sqrt((x^2 + z^2) + (y^2 + w^2)), then the products of its entries.
#[inline(always)]
pub fn rotation<T: Real>(quat: &[T; 4]) -> Mat3<T> {
    unit_rotation(&unit(quat))
}

/// The quaternion [w, x, y, z] as nalgebra's
/// `UnitQuaternion::from_quaternion` makes it unit: over its norm
/// sqrt((x^2 + z^2) + (y^2 + w^2)).
#[inline(always)]
pub fn unit<T: Real>(quat: &[T; 4]) -> [T; 4] {
    let [w, i, j, k] = *quat;
    let norm = (T::splat(0.0) + ((i * i + k * k) + (j * j + w * w))).sqrt();
    quat.map(|x| x / norm)
}

/// The rotation (column-major) of the unit quaternion [w, x, y, z], as
/// nalgebra's `to_rotation_matrix`.
#[inline(always)]
pub fn unit_rotation<T: Real>(quat: &[T; 4]) -> Mat3<T> {
    let [w, i, j, k] = *quat;
    let two = T::splat(2.0);
    let (ww, ii, jj, kk) = (w * w, i * i, j * j, k * k);
    let (ij, wk, wj) = (i * j * two, w * k * two, w * j * two);
    let (ik, jk, wi) = (i * k * two, j * k * two, w * i * two);
    [
        [ww + ii - jj - kk, wk + ij, ik - wj],
        [ij - wk, ww - ii + jj - kk, wi + jk],
        [wj + ik, jk - wi, ww - ii - jj + kk],
    ]
}

/// The quaternion [w, x, y, z] over its norm sqrt(((w^2 + x^2) + y^2) + z^2).
#[inline(always)]
pub fn normalized<T: Real>(quat: &[T; 4]) -> [T; 4] {
    let norm = (quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3]).sqrt();
    quat.map(|x| x / norm)
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use spacearm_core::lanes::Lanes;

    use super::*;
    use crate::dynamics::base_pose_rate;
    use crate::sim::state::normalize_quaternion;

    /// Values of every magnitude and sign, zeros included.
    fn value(rng: &mut ChaCha8Rng) -> f64 {
        match rng.random_range(0..8) {
            0 => 0.0,
            1 => -0.0,
            _ => rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-6..4)),
        }
    }

    fn vector<const K: usize>(rng: &mut ChaCha8Rng) -> [f64; K] {
        std::array::from_fn(|_| value(rng))
    }

    #[test]
    fn the_rates_are_nalgebras_bit_for_bit_on_every_lane() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..2000 {
            let (quat, eta): ([f64; 4], [f64; 6]) = (vector(&mut rng), vector(&mut rng));
            let (rotation, r0, base): ([f64; 9], [f64; 3], [f64; 6]) =
                (vector(&mut rng), vector(&mut rng), vector(&mut rng));
            let tips: Vec<([f64; 3], [f64; 6])> = (0..2).map(|_| (vector(&mut rng), vector(&mut rng))).collect();
            let q = Quaternion::new(quat[0], quat[1], quat[2], quat[3]);
            let (v0, w0) = (
                Vector3::new(eta[0], eta[1], eta[2]),
                Vector3::new(eta[3], eta[4], eta[5]),
            );
            let (r_dot, q_dot) = base_pose_rate(&q, &v0, &w0);
            let want_pose: Vec<f64> = r_dot
                .iter()
                .chain(&[q_dot.w, q_dot.i, q_dot.j, q_dot.k])
                .copied()
                .collect();
            let want_impulse = nalgebra_impulse(&rotation, &r0, &base, &tips);
            let mut y = [0.0; 7];
            y[3..].copy_from_slice(&quat);
            normalize_quaternion(&mut y);
            let want_unit: [f64; 4] = y[3..].try_into().unwrap();
            let lanes = |x: f64| Lanes::<4>::new([x, -1.5, x, 0.25]);
            let (l_quat, l_eta) = (quat.map(lanes), eta.map(lanes));
            let l_rotation: Mat3<Lanes<4>> =
                std::array::from_fn(|j| std::array::from_fn(|i| lanes(rotation[3 * j + i])));
            let l_tips: Vec<_> = tips.iter().map(|(p, w)| (p.map(lanes), w.map(lanes))).collect();
            let (pose, unit) = (base_pose(&l_quat, &l_eta), normalized(&l_quat));
            let want_rotation = UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner();
            let got_rotation = super::rotation(&l_quat);
            let got_impulse = impulse(
                &l_rotation,
                &r0.map(lanes),
                &base.map(lanes),
                l_tips.iter().map(|(p, w)| (p, w)),
            );
            let got_pose: Vec<_> = pose.0.iter().chain(&pose.1).collect();
            for lane in [0, 2] {
                let bits = |v: &[Lanes<4>]| v.iter().map(|x| x.lane(lane).to_bits()).collect::<Vec<_>>();
                let got_pose: Vec<_> = got_pose.iter().map(|x| x.lane(lane).to_bits()).collect();
                assert_eq!(
                    got_pose,
                    want_pose.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    "{quat:?} {eta:?}"
                );
                assert_eq!(bits(&got_impulse), want_impulse.map(f64::to_bits));
                assert_eq!(bits(&unit), want_unit.map(f64::to_bits), "{quat:?}");
                let want: Vec<_> = want_rotation.iter().map(|x| x.to_bits()).collect();
                assert_eq!(bits(got_rotation.as_flattened()), want, "{quat:?}");
            }
        }
    }

    /// The impulse rate as the simulator wrote it with nalgebra.
    fn nalgebra_impulse(
        rotation: &[f64; 9],
        r0: &[f64; 3],
        base: &[f64; 6],
        tips: &[([f64; 3], [f64; 6])],
    ) -> [f64; 6] {
        let (rotation, r0) = (Matrix3::from_column_slice(rotation), Vector3::from_column_slice(r0));
        let f_in = rotation * Vector3::new(base[0], base[1], base[2]);
        let mut lin = f_in;
        let mut ang = r0.cross(&f_in) + rotation * Vector3::new(base[3], base[4], base[5]);
        for (p, w) in tips {
            let f = Vector3::new(w[0], w[1], w[2]);
            lin += f;
            ang += Vector3::from_column_slice(p).cross(&f) + Vector3::new(w[3], w[4], w[5]);
        }
        [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]
    }
}
