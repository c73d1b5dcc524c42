//! The capture world's part of a stage rate, written once over any
//! [`Real`]: `f64` for a run's own evaluation ([`CaptureWorld`]) and
//! [`Lanes<N>`](spacearm_core::lanes::Lanes) for runs in lockstep, whose
//! study evaluates the contact of all its lanes at once. The closed hands'
//! wrenches on the tips ([`super::grasp`]), their resultant on the target,
//! the contact impulse's rate and the target's rates ([`super::target`]),
//! in the operations and the order of the nalgebra code of a run alone (no
//! fused multiply-add outside the rotation vector's series, which both
//! fuse alike), so that every lane equals the scalar result bit for bit.
//!
//! Matrices are column-major (`m[j][i]` = row i, column j), as nalgebra
//! stores them.
//!
//! [`CaptureWorld`]: super::CaptureWorld

use spacearm_core::spatial::{Mat3, Vec3};

use crate::control::reduction::Real;
use crate::control::rotation::rotation_vector_of;
use crate::sim::rates::{
    conjugate, cross, half_product, product, quaternion_rotate, rotate, transposed, unit, unit_rotation,
};

/// Number of a target's states: x (3), its quaternion (4), v (3), w_b (3).
pub const STATES: usize = 13;

/// The target at a stage point, as [`TargetState::read`](super::target::TargetState::read) reads it
/// (its quaternion made unit), with R_t.
#[derive(Debug, Clone, Copy)]
pub struct TargetPoint<T> {
    /// x, m.
    pub position: Vec3<T>,
    /// The unit quaternion [w, x, y, z], target -> inertial.
    pub attitude: [T; 4],
    /// R_t.
    pub rotation: Mat3<T>,
    /// v, m/s.
    pub velocity: Vec3<T>,
    /// w_b, target axes, rad/s.
    pub angular_velocity_body: Vec3<T>,
    /// R_t w_b: the handles' angular velocity, inertial, as
    /// [`super::target::Handle::motion`] computes it.
    pub angular_velocity: Vec3<T>,
    /// quat w_b quat^-1: the target's angular velocity, inertial, as the
    /// contact's velocity at the tip reads it.
    pub spin: Vec3<T>,
}

impl<T: Real> TargetPoint<T> {
    /// The target of the [`STATES`] states `s`.
    pub fn read(s: &[T]) -> Self {
        let attitude = unit(&[s[3], s[4], s[5], s[6]]);
        let rotation = unit_rotation(&attitude);
        let angular_velocity_body = [s[10], s[11], s[12]];
        TargetPoint {
            position: [s[0], s[1], s[2]],
            attitude,
            rotation,
            velocity: [s[7], s[8], s[9]],
            angular_velocity_body,
            angular_velocity: rotate(&rotation, &angular_velocity_body),
            spin: quaternion_rotate(&attitude, &angular_velocity_body),
        }
    }
}

/// A closed hand: its handle (target frame) and the tip's pose latched in
/// the handle's frame ([`super::grasp::Latch`]).
#[derive(Debug, Clone, Copy)]
pub struct ClosedHand<'a, T> {
    /// The handle's origin, target frame, m.
    pub handle_position: &'a Vec3<T>,
    /// Handle axes -> target axes.
    pub handle_rotation: &'a Mat3<T>,
    /// p_r, handle frame, m.
    pub latch_position: &'a Vec3<T>,
    /// R_r, tip axes -> handle axes.
    pub latch_rotation: &'a Mat3<T>,
}

/// The tip of a hand in inertial space.
#[derive(Debug, Clone, Copy)]
pub struct Tip<'a, T> {
    /// x_h, m.
    pub position: &'a Vec3<T>,
    /// R_h.
    pub rotation: &'a Mat3<T>,
    /// x_h', m/s.
    pub velocity: &'a Vec3<T>,
    /// w_h, rad/s.
    pub angular_velocity: &'a Vec3<T>,
}

/// The grasp's stiffness and damping [k_t, k_r, c_t, c_r]
/// ([`super::grasp::Contact`]).
pub type Gains<T> = [T; 4];

/// The wrench [f; n] on `tip` of `hand`, closed on the target at `s`
/// ([`super::grasp`]'s contact model; [`super::target::Handle::motion`]
/// for the handle's pose).
#[inline(always)]
pub fn wrench<T: Real>(s: &TargetPoint<T>, hand: &ClosedHand<'_, T>, gains: &Gains<T>, tip: &Tip<'_, T>) -> [T; 6] {
    let rt = &s.rotation;
    let arm = rotate(rt, hand.handle_position);
    let handle_rotation = product(rt, hand.handle_rotation);
    let offset = rotate(&handle_rotation, hand.latch_position);
    let grasp_position: Vec3<T> = std::array::from_fn(|i| (s.position[i] + arm[i]) + offset[i]);
    let grasp_rotation = product(&handle_rotation, hand.latch_rotation);
    let e_r = rotation_vector_of(&product(tip.rotation, &transposed(&grasp_rotation)));
    let lever = std::array::from_fn(|i| tip.position[i] - s.position[i]);
    let turn = cross(&s.spin, &lever);
    let [k_t, k_r, c_t, c_r] = *gains;
    let f = std::array::from_fn::<T, 3, _>(|i| {
        let e_p = tip.position[i] - grasp_position[i];
        let e_v = tip.velocity[i] - (s.velocity[i] + turn[i]);
        -e_p * k_t - e_v * c_t
    });
    let n = std::array::from_fn::<T, 3, _>(|i| {
        let e_w = tip.angular_velocity[i] - s.angular_velocity[i];
        -e_r[i] * k_r - e_w * c_r
    });
    [f[0], f[1], f[2], n[0], n[1], n[2]]
}

/// The resultant of the contact on the target (force, moment about its
/// centre of mass) and the contact impulse's rate on the robot, summed
/// over the closed hands in arm order.
#[derive(Debug, Clone, Copy)]
pub struct Resultant<T> {
    /// Force on the target, N.
    pub force: Vec3<T>,
    /// Moment on the target about its centre of mass, N m.
    pub torque: Vec3<T>,
    /// The contact impulse's rate on the tips (linear; angular about the
    /// inertial origin).
    pub impulse: [T; 6],
}

impl<T: Real> Resultant<T> {
    /// No contact.
    pub fn zero() -> Self {
        let zero = T::splat(0.0);
        Resultant {
            force: [zero; 3],
            torque: [zero; 3],
            impulse: [zero; 6],
        }
    }

    /// Adds the wrench `w` on a tip at `position` of the target at `s`: the
    /// target receives -f at the tip and -n.
    #[inline(always)]
    pub fn add(&mut self, s: &TargetPoint<T>, position: &Vec3<T>, w: &[T; 6]) {
        let (f, n) = ([w[0], w[1], w[2]], [w[3], w[4], w[5]]);
        let lever = std::array::from_fn(|i| position[i] - s.position[i]);
        let (about_com, about_origin) = (cross(&lever, &f), cross(position, &f));
        for i in 0..3 {
            self.force[i] = self.force[i] - f[i];
            self.torque[i] = self.torque[i] - (about_com[i] + n[i]);
            self.impulse[i] = self.impulse[i] + f[i];
            self.impulse[3 + i] = self.impulse[3 + i] + (about_origin[i] + n[i]);
        }
    }
}

/// The target's mass properties ([`super::target::TargetBody`]).
#[derive(Debug, Clone, Copy)]
pub struct Body<'a, T> {
    /// Mass, kg.
    pub mass: &'a T,
    /// I about the centre of mass, target axes.
    pub inertia: &'a Mat3<T>,
    /// I^-1.
    pub inertia_inv: &'a Mat3<T>,
}

/// The target's state rates under `force` and `torque` (inertial, the
/// moment about the centre of mass) into `rates` (13 values):
/// x' = v, quat' = 1/2 quat (0, w_b), v' = F / m,
/// w_b' = I^-1 (R_t^T T - w_b x I w_b).
#[inline(always)]
pub fn target_rates<T: Real>(
    body: &Body<'_, T>,
    s: &TargetPoint<T>,
    force: &Vec3<T>,
    torque: &Vec3<T>,
    rates: &mut [T],
) {
    let w = &s.angular_velocity_body;
    let quat_dot = half_product(&s.attitude, w);
    let torque_body = quaternion_rotate(&conjugate(&s.attitude), torque);
    let gyro = cross(w, &rotate(body.inertia, w));
    let w_dot = rotate(body.inertia_inv, &std::array::from_fn(|i| torque_body[i] - gyro[i]));
    rates[0..3].copy_from_slice(&s.velocity);
    rates[3..7].copy_from_slice(&quat_dot);
    for i in 0..3 {
        rates[7 + i] = force[i] / *body.mass;
    }
    rates[10..13].copy_from_slice(&w_dot);
    debug_assert_eq!(rates.len(), STATES);
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3, Vector6};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use spacearm_core::lanes::Lanes;

    use super::*;
    use crate::capture::grasp::{Contact, Latch};
    use crate::capture::target::{Handle, HandleMotion, TargetBody, TargetState};
    use crate::control::rotation::rotation_vector;
    use crate::snapshot::TipMotion;

    /// The wrench as the run alone computed it with nalgebra.
    fn nalgebra_wrench(
        c: &Contact,
        tip: &TipMotion,
        handle: &HandleMotion,
        latch: &Latch,
        s: &TargetState,
    ) -> [f64; 6] {
        let grasp_position = handle.position + handle.rotation * latch.position;
        let grasp_rotation = handle.rotation * latch.rotation;
        let e_p = tip.position - grasp_position;
        let e_r = rotation_vector(&(tip.rotation * grasp_rotation.transpose()));
        let e_v = tip.velocity - s.point_velocity(&tip.position);
        let e_w = tip.angular_velocity - handle.angular_velocity;
        let f = -e_p * c.stiffness_force - e_v * c.damping_force;
        let n = -e_r * c.stiffness_torque - e_w * c.damping_torque;
        [f.x, f.y, f.z, n.x, n.y, n.z]
    }

    /// The target's rates as the run alone computed them with nalgebra.
    fn nalgebra_rates(b: &TargetBody, s: &TargetState, force: &Vector3<f64>, torque: &Vector3<f64>) -> [f64; 13] {
        let w = s.angular_velocity_body;
        let quat_dot = s.attitude.quaternion() * Quaternion::from_imag(w) * 0.5;
        let torque_body = s.attitude.inverse_transform_vector(torque);
        let w_dot = b.inertia.try_inverse().unwrap() * (torque_body - w.cross(&(b.inertia * w)));
        let v_dot = force / b.mass;
        let mut rates = [0.0; 13];
        rates[0..3].copy_from_slice(s.velocity.as_slice());
        rates[3..7].copy_from_slice(&[quat_dot.w, quat_dot.i, quat_dot.j, quat_dot.k]);
        rates[7..10].copy_from_slice(v_dot.as_slice());
        rates[10..13].copy_from_slice(w_dot.as_slice());
        rates
    }

    fn rotation(rng: &mut ChaCha8Rng, angle: f64) -> Matrix3<f64> {
        let axis = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        *Rotation3::new(axis.normalize() * angle).matrix()
    }

    fn vector(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
        Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0) * scale)
    }

    /// A target state (its stored quaternion not quite unit), a handle, a
    /// tip near its grasp pose (`error` rad off, beyond the series at the
    /// larger angles) and a latch.
    fn case(rng: &mut ChaCha8Rng, error: f64) -> ([f64; 13], Handle, TipMotion, Latch) {
        let angle = rng.random_range(0.0..3.0);
        let q = UnitQuaternion::from_matrix(&rotation(rng, angle));
        let scale = 1.0 + rng.random_range(-1e-9..1e-9);
        let mut states = [0.0; 13];
        states[0..3].copy_from_slice(vector(rng, 2.0).as_slice());
        states[3..7].copy_from_slice(&[q.w, q.i, q.j, q.k].map(|x| x * scale));
        states[7..10].copy_from_slice(vector(rng, 0.05).as_slice());
        states[10..13].copy_from_slice(vector(rng, 0.1).as_slice());
        let angle = rng.random_range(0.0..3.0);
        let handle = Handle {
            position: vector(rng, 0.6),
            rotation: rotation(rng, angle),
        };
        let latch = Latch {
            position: vector(rng, 0.01),
            rotation: rotation(rng, 0.02),
        };
        let s = TargetState::read(&states);
        let m = handle.motion(&s);
        let tip = TipMotion {
            position: m.position + m.rotation * latch.position + vector(rng, 0.003),
            rotation: rotation(rng, error) * m.rotation * latch.rotation,
            velocity: s.point_velocity(&m.position) + vector(rng, 0.01),
            angular_velocity: m.angular_velocity + vector(rng, 0.02),
            twist_base: Vector6::zeros(),
        };
        (states, handle, tip, latch)
    }

    /// Lane `l` of every lane's value.
    fn lanes<const K: usize>(values: &[[f64; K]]) -> [Lanes<4>; K] {
        std::array::from_fn(|i| Lanes::from_fn(|l| values[l][i]))
    }

    fn mat(values: &[Matrix3<f64>]) -> Mat3<Lanes<4>> {
        std::array::from_fn(|j| std::array::from_fn(|i| Lanes::from_fn(|l| values[l][(i, j)])))
    }

    fn vec(values: &[Vector3<f64>]) -> Vec3<Lanes<4>> {
        std::array::from_fn(|i| Lanes::from_fn(|l| values[l][i]))
    }

    #[test]
    fn the_contact_and_the_target_rates_are_nalgebras_bit_for_bit_on_every_lane() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let contact = Contact {
            stiffness_force: 5e4,
            stiffness_torque: 2000.0,
            damping_force: 200.0,
            damping_torque: 2.0,
        };
        let body = TargetBody::new(100.0, Matrix3::new(12.0, 0.3, 0.0, 0.3, 15.0, -0.2, 0.0, -0.2, 10.0)).unwrap();
        let inertia_inv = body.inertia.try_inverse().unwrap();
        for round in 0..500 {
            // Errors within the series, at the switch and beyond it (2.5 rad).
            let errors = [0.0, 1e-3, [0.2, 0.2485, 0.249, 2.5][round % 4], 0.05];
            let cases: Vec<_> = errors.iter().map(|&e| case(&mut rng, e)).collect();
            let mut want_w = Vec::new();
            let mut want_rates = Vec::new();
            for (states, handle, tip, latch) in &cases {
                let s = TargetState::read(states);
                let w = nalgebra_wrench(&contact, tip, &handle.motion(&s), latch, &s);
                let (f, n) = (Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]));
                let (mut force, mut torque, mut impulse) = (Vector3::zeros(), Vector3::zeros(), [0.0; 6]);
                force -= f;
                torque -= (tip.position - s.position).cross(&f) + n;
                let m = tip.position.cross(&f) + n;
                for i in 0..3 {
                    impulse[i] += f[i];
                    impulse[3 + i] += m[i];
                }
                want_w.push(w);
                want_rates.push((nalgebra_rates(&body, &s, &force, &torque), impulse));
            }
            let states = lanes(&cases.iter().map(|c| c.0).collect::<Vec<_>>());
            let s = TargetPoint::read(&states);
            let (hp, hr) = (
                vec(&cases.iter().map(|c| c.1.position).collect::<Vec<_>>()),
                mat(&cases.iter().map(|c| c.1.rotation).collect::<Vec<_>>()),
            );
            let (lp, lr) = (
                vec(&cases.iter().map(|c| c.3.position).collect::<Vec<_>>()),
                mat(&cases.iter().map(|c| c.3.rotation).collect::<Vec<_>>()),
            );
            let tips: Vec<&TipMotion> = cases.iter().map(|c| &c.2).collect();
            let (tp, tr) = (
                vec(&tips.iter().map(|t| t.position).collect::<Vec<_>>()),
                mat(&tips.iter().map(|t| t.rotation).collect::<Vec<_>>()),
            );
            let (tv, tw) = (
                vec(&tips.iter().map(|t| t.velocity).collect::<Vec<_>>()),
                vec(&tips.iter().map(|t| t.angular_velocity).collect::<Vec<_>>()),
            );
            let gains = [
                contact.stiffness_force,
                contact.stiffness_torque,
                contact.damping_force,
                contact.damping_torque,
            ]
            .map(Lanes::splat);
            let hand = ClosedHand {
                handle_position: &hp,
                handle_rotation: &hr,
                latch_position: &lp,
                latch_rotation: &lr,
            };
            let tip = Tip {
                position: &tp,
                rotation: &tr,
                velocity: &tv,
                angular_velocity: &tw,
            };
            let w = wrench(&s, &hand, &gains, &tip);
            let mut resultant = Resultant::zero();
            resultant.add(&s, &tp, &w);
            let (mass, inertia, inv) = (Lanes::splat(body.mass), mat(&[body.inertia; 4]), mat(&[inertia_inv; 4]));
            let body_lanes = Body {
                mass: &mass,
                inertia: &inertia,
                inertia_inv: &inv,
            };
            let mut rates = [Lanes::splat(0.0); 13];
            target_rates(&body_lanes, &s, &resultant.force, &resultant.torque, &mut rates);
            for l in 0..4 {
                let bits = |v: &[Lanes<4>]| v.iter().map(|x| x.lane(l).to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&w), want_w[l].map(f64::to_bits), "lane {l}, error {}", errors[l]);
                assert_eq!(bits(&rates), want_rates[l].0.map(f64::to_bits), "lane {l}");
                assert_eq!(bits(&resultant.impulse), want_rates[l].1.map(f64::to_bits), "lane {l}");
            }
        }
    }
}
