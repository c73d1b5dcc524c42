//! J eta and J^T w of one tip, and the tip in inertial space
//! ([`inertial`]), written once over any arithmetic: `f64` for a run alone
//! ([`TipJacobian::twist`](super::TipJacobian::twist),
//! [`TipJacobian::add_transpose_mul`](super::TipJacobian::add_transpose_mul))
//! and [`Lanes<N>`](crate::lanes::Lanes) for runs in lockstep. Both run the
//! same operations in the same order (no fused multiply-add), so every lane
//! equals the scalar result bit for bit. `jb` is Jb (6 x 6) and `jm` Jm
//! (6 x n_arm), both column-major.

use std::ops::{Add, Mul};

use super::kinematics::Pose;
use crate::spatial::{Mat3, Vec3};

/// What the maps need of a number: `f64` and `Lanes<N>`.
pub trait Arithmetic: Copy + Add<Output = Self> + Mul<Output = Self> {}

impl<T: Copy + Add<Output = T> + Mul<Output = T>> Arithmetic for T {}

/// [v_h; w_h] = Jb eta_b + Jm qd (`eta_base` = [v0; w0], `qd` the arm's
/// joint rates), each row summed from the first column on.
#[inline]
pub fn twist<T: Arithmetic>(jb: &[T], jm: &[T], eta_base: &[T], qd: &[T]) -> [T; 6] {
    // Plain loops: `std::array::from_fn` here was not inlined (a closure
    // call per row).
    let mut t: [T; 6] = jb[..6].try_into().expect("Jb is 6 x 6");
    for t in &mut t {
        *t = *t * eta_base[0];
    }
    for (col, &e) in jb.chunks_exact(6).zip(eta_base).skip(1) {
        for (t, &j) in t.iter_mut().zip(col) {
            *t = *t + j * e;
        }
    }
    for (col, &q) in jm.chunks_exact(6).zip(qd) {
        for (t, &j) in t.iter_mut().zip(col) {
            *t = *t + j * q;
        }
    }
    t
}

/// `force_base += Jb^T w`, `force_joints += Jm^T w`: the generalised force
/// of a wrench `w` = [f; n] at the tip (base-frame components) on the base
/// and on the arm's joints.
#[inline]
pub fn add_transpose_mul<T: Arithmetic>(jb: &[T], jm: &[T], w: &[T; 6], force_base: &mut [T], force_joints: &mut [T]) {
    for (f, col) in force_base.iter_mut().zip(jb.chunks_exact(6)) {
        *f = *f + column_dot(col, w);
    }
    for (f, col) in force_joints.iter_mut().zip(jm.chunks_exact(6)) {
        *f = *f + column_dot(col, w);
    }
}

/// col . w, summed in order.
#[inline]
fn column_dot<T: Arithmetic>(col: &[T], w: &[T; 6]) -> T {
    let mut s = col[0] * w[0];
    for r in 1..6 {
        s = s + col[r] * w[r];
    }
    s
}

/// A tip in inertial space: position, rotation (tip frame -> inertial,
/// column-major: `rotation[j][i]` = R_ij, as nalgebra stores it), velocity
/// of the origin and angular velocity, inertial components.
#[derive(Debug, Clone, Copy)]
pub struct InertialTip<T> {
    /// x_h, m.
    pub position: Vec3<T>,
    /// R_h.
    pub rotation: Mat3<T>,
    /// x_h', m/s.
    pub velocity: Vec3<T>,
    /// w_h, rad/s.
    pub angular_velocity: Vec3<T>,
}

/// The tip of base-frame pose `pose` and twist [v_h; w_h] = `twist` on a
/// base at `r0` with attitude `r0_rotation` (R0, column-major):
/// x_h = r0 + R0 p_b, R_h = R0 R_b, x_h' = R0 v_h, w_h = R0 w_h, each
/// product's sum taken over its inner index in order (as nalgebra's 3 x 3
/// products take it).
#[inline]
pub fn inertial<T: Arithmetic>(r0: &Vec3<T>, r0_rotation: &Mat3<T>, pose: &Pose<T>, twist: &[T; 6]) -> InertialTip<T> {
    let r = r0_rotation;
    let mv = |x: [T; 3]| -> Vec3<T> { std::array::from_fn(|i| r[0][i] * x[0] + r[1][i] * x[1] + r[2][i] * x[2]) };
    let p = mv(pose.origin);
    let rb = &pose.rotation;
    InertialTip {
        position: std::array::from_fn(|i| r0[i] + p[i]),
        rotation: std::array::from_fn(|j| {
            std::array::from_fn(|i| r[0][i] * rb[0][j] + r[1][i] * rb[1][j] + r[2][i] * rb[2][j])
        }),
        velocity: mv([twist[0], twist[1], twist[2]]),
        angular_velocity: mv([twist[3], twist[4], twist[5]]),
    }
}

/// An inertial-frame wrench [f; n] in base-frame components
/// [R0^T f; R0^T n], R0 = `r0_rotation` (column-major), each sum over the
/// inner index in order (as nalgebra's `R0.transpose() * f`).
#[inline]
pub fn to_base<T: Arithmetic>(r0_rotation: &Mat3<T>, w: &[T; 6]) -> [T; 6] {
    let r = r0_rotation;
    std::array::from_fn(|k| {
        let (i, o) = (k % 3, k - k % 3);
        r[i][0] * w[o] + r[i][1] * w[o + 1] + r[i][2] * w[o + 2]
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, Matrix6};

    use super::*;
    use crate::lanes::Lanes;

    fn jacobian() -> (Matrix6<f64>, DMatrix<f64>) {
        let jb = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.37 - 1.1);
        let jm = DMatrix::from_fn(6, 4, |i, j| ((i * 5 + j * 13) % 7) as f64 * 0.61 - 1.7);
        (jb, jm)
    }

    #[test]
    fn the_maps_are_j_eta_and_j_transpose_w() {
        let (jb, jm) = jacobian();
        let eta = [0.3, -0.2, 0.5, 0.01, -0.04, 0.02];
        let qd = [0.7, -0.1, 0.25, 1.3];
        let mut j = DMatrix::zeros(6, 10);
        j.view_mut((0, 0), (6, 6)).copy_from(&jb);
        j.view_mut((0, 6), (6, 4)).copy_from(&jm);
        let x = nalgebra::DVector::from_iterator(10, eta.iter().chain(&qd).copied());
        let want = &j * &x;
        let got = twist(jb.as_slice(), jm.as_slice(), &eta, &qd);
        assert!((0..6).all(|i| (got[i] - want[i]).abs() < 1e-14), "{got:?} vs {want}");
        let w = [1.5, -2.0, 0.3, 0.2, 0.05, -0.4];
        let mut force = [0.5; 10];
        let (base, joints) = force.split_at_mut(6);
        add_transpose_mul(jb.as_slice(), jm.as_slice(), &w, base, joints);
        let want = j.transpose() * nalgebra::DVector::from_row_slice(&w);
        assert!(
            (0..10).all(|k| (force[k] - 0.5 - want[k]).abs() < 1e-14),
            "{force:?} vs {want}"
        );
    }

    /// Values of every sign and of magnitudes 1e-6 to 1e6, from `seed` in (0, 1).
    fn values(seed: f64) -> impl FnMut() -> f64 {
        let mut x = seed;
        move || {
            x = (x * 3.7 + 0.11).fract();
            (x - 0.5) * 10f64.powi((x * 13.0) as i32 - 6)
        }
    }

    /// The same bits as nalgebra's products (the snapshot's tips were
    /// computed by them), on values of every magnitude and sign.
    #[test]
    fn the_inertial_tip_equals_nalgebras_products_bit_for_bit() {
        use nalgebra::{Matrix3, Vector3};
        let mut next = values(0.3);
        for _ in 0..2000 {
            let r0: [f64; 3] = std::array::from_fn(|_| next());
            let rot: [[f64; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            let pose = Pose {
                rotation: std::array::from_fn(|_| std::array::from_fn(|_| next())),
                origin: std::array::from_fn(|_| next()),
            };
            let twist: [f64; 6] = std::array::from_fn(|_| next());
            let r = Matrix3::from_fn(|i, j| rot[i][j]);
            let tip = inertial(&r0, &r.data.0, &pose, &twist);
            let rb = Matrix3::from_fn(|i, j| pose.rotation[i][j]);
            let bits = |v: Vector3<f64>| [v.x, v.y, v.z].map(f64::to_bits);
            assert_eq!(
                tip.position.map(f64::to_bits),
                bits(Vector3::from(r0) + r * Vector3::from(pose.origin))
            );
            let want = r * rb;
            assert_eq!(
                tip.rotation.map(|c| c.map(f64::to_bits)),
                want.data.0.map(|c| c.map(f64::to_bits))
            );
            assert_eq!(
                tip.velocity.map(f64::to_bits),
                bits(r * Vector3::new(twist[0], twist[1], twist[2]))
            );
            assert_eq!(
                tip.angular_velocity.map(f64::to_bits),
                bits(r * Vector3::new(twist[3], twist[4], twist[5]))
            );
        }
    }

    #[test]
    fn to_base_equals_nalgebras_transposed_product_bit_for_bit() {
        use nalgebra::{Matrix3, Vector3};
        let mut next = values(0.7);
        for _ in 0..2000 {
            let r = Matrix3::from_fn(|_, _| next());
            let w: [f64; 6] = std::array::from_fn(|_| next());
            let rt = r.transpose();
            let (f, n) = (rt * Vector3::new(w[0], w[1], w[2]), rt * Vector3::new(w[3], w[4], w[5]));
            let want = [f.x, f.y, f.z, n.x, n.y, n.z];
            assert_eq!(to_base(&r.data.0, &w).map(f64::to_bits), want.map(f64::to_bits));
        }
    }

    #[test]
    fn each_lane_equals_the_scalar_map_bit_for_bit() {
        let (jb, jm) = jacobian();
        let lanes = |m: &[f64]| -> Vec<Lanes<4>> {
            m.iter()
                .map(|&v| Lanes::from_fn(|i| v * (1.0 + 0.1 * i as f64)))
                .collect()
        };
        let (ljb, ljm) = (lanes(jb.as_slice()), lanes(jm.as_slice()));
        let (eta, qd) = (
            lanes(&[0.3, -0.2, 0.5, 0.01, -0.04, 0.02]),
            lanes(&[0.7, -0.1, 0.25, 1.3]),
        );
        let w: [Lanes<4>; 6] = std::array::from_fn(|r| Lanes::from_fn(|i| (r as f64 - 2.5) / (1.0 + i as f64)));
        let lane_twist = twist(&ljb, &ljm, &eta, &qd);
        let mut lane_force = [Lanes::splat(0.25); 10];
        let (lb, lj) = lane_force.split_at_mut(6);
        add_transpose_mul(&ljb, &ljm, &w, lb, lj);
        for i in 0..4 {
            let at = |v: &[Lanes<4>]| v.iter().map(|x| x.lane(i)).collect::<Vec<f64>>();
            let scalar = twist(&at(&ljb), &at(&ljm), &at(&eta), &at(&qd));
            assert_eq!(lane_twist.map(|x| x.lane(i).to_bits()), scalar.map(f64::to_bits));
            let mut force = [0.25; 10];
            let (b, j) = force.split_at_mut(6);
            add_transpose_mul(&at(&ljb), &at(&ljm), &w.map(|x| x.lane(i)), b, j);
            assert_eq!(lane_force.map(|x| x.lane(i).to_bits()), force.map(f64::to_bits));
        }
    }
}
