//! The target: a free rigid body whose mass properties the controller does
//! not know, and the grasp handles fixed in it.
//!
//! # State (13 numbers, in the environment part of the simulation state)
//!
//! ```text
//! [ x (3) | quat w, x, y, z (4) | v (3) | w_b (3) ]
//! ```
//!
//! x: position of the centre of mass, inertial; quat: attitude, target ->
//! inertial (R_t); v = x', inertial; w_b: angular velocity in target axes.
//!
//! # Equations of motion
//!
//! With F the resultant force and T the moment about the centre of mass
//! (both inertial components) and I the inertia about the centre of mass in
//! target axes:
//!
//! ```text
//! x' = v,   quat' = 1/2 quat (0, w_b),   m v' = F,   I w_b' = R_t^T T - w_b x I w_b
//! ```
//!
//! (Newton and Euler). Momentum, inertial components, angular part about
//! the inertial origin: p = m v, L = R_t I w_b + x x p.
//!
//! # Handles
//!
//! A [`Handle`] is the frame the tip frame of its arm takes when the hand
//! holds it, fixed in the target: origin `position` and axes `rotation`
//! (handle -> target) in target coordinates. Its inertial pose and motion:
//! x_H = x + R_t p, R_H = R_t R_p, x_H' = v + w x (R_t p), w_H = w with
//! w = R_t w_b. What a vision system measures of a non-cooperative target is
//! this kinematics (pose, twist), not its inertia, so the reference
//! acceleration the tips get is the constant-twist prediction
//! a_H = w x (w x R_t p), alpha_H = 0 ([`Handle::motion`]).

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::rates::Body;

use crate::dynamics::momentum::Momentum;

pub use super::rates::STATES;

/// Mass properties of the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetBody {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, target axes, kg m^2 (symmetric
    /// positive definite).
    pub inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
}

/// The target's pose and twist (see the module docs for the frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetState {
    /// Centre of mass, inertial, m.
    pub position: Vector3<f64>,
    /// Attitude, target -> inertial.
    pub attitude: UnitQuaternion<f64>,
    /// Velocity of the centre of mass, inertial, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, target axes, rad/s.
    pub angular_velocity_body: Vector3<f64>,
}

/// A grasp handle: the pose of the holding tip frame in target coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handle {
    /// Origin, target frame, m.
    pub position: Vector3<f64>,
    /// Handle axes -> target axes.
    pub rotation: Matrix3<f64>,
}

/// A handle's pose and motion in inertial space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleMotion {
    /// Origin, m.
    pub position: Vector3<f64>,
    /// Handle axes -> inertial axes.
    pub rotation: Matrix3<f64>,
    /// Velocity of the origin, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, inertial components, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Constant-twist prediction of the origin's acceleration, m/s^2.
    pub acceleration: Vector3<f64>,
}

impl TargetBody {
    /// A body of `mass` (> 0) and `inertia` (SPD, about the centre of mass,
    /// target axes); `None` if the inertia cannot be inverted.
    pub fn new(mass: f64, inertia: Matrix3<f64>) -> Option<Self> {
        let inertia_inv = inertia.try_inverse()?;
        Some(TargetBody {
            mass,
            inertia,
            inertia_inv,
        })
    }

    /// The mass properties as [`target_rates`](super::rates::target_rates) reads them.
    pub fn view(&self) -> Body<'_, f64> {
        Body {
            mass: &self.mass,
            inertia: &self.inertia.data.0,
            inertia_inv: &self.inertia_inv.data.0,
        }
    }

    /// Momentum, inertial components; angular about the inertial origin.
    pub fn momentum(&self, s: &TargetState) -> Momentum {
        let p = s.velocity * self.mass;
        Momentum {
            linear: p,
            angular: s.attitude * (self.inertia * s.angular_velocity_body) + s.position.cross(&p),
        }
    }
}

impl TargetState {
    /// Reads the 13 states (the quaternion normalised).
    pub fn read(s: &[f64]) -> Self {
        TargetState {
            position: Vector3::new(s[0], s[1], s[2]),
            attitude: UnitQuaternion::from_quaternion(Quaternion::new(s[3], s[4], s[5], s[6])),
            velocity: Vector3::new(s[7], s[8], s[9]),
            angular_velocity_body: Vector3::new(s[10], s[11], s[12]),
        }
    }

    /// Writes the 13 states.
    pub fn write(&self, out: &mut [f64]) {
        let q = self.attitude.quaternion();
        out[0..3].copy_from_slice(self.position.as_slice());
        out[3..7].copy_from_slice(&[q.w, q.i, q.j, q.k]);
        out[7..10].copy_from_slice(self.velocity.as_slice());
        out[10..13].copy_from_slice(self.angular_velocity_body.as_slice());
    }

    /// Angular velocity, inertial components, rad/s.
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.attitude * self.angular_velocity_body
    }

    /// Velocity of the target's material point at `point` (inertial), m/s.
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity().cross(&(point - self.position))
    }
}

/// Rescales the quaternion of a target state slice to unit norm.
pub fn normalize(s: &mut [f64]) {
    let q = &mut s[3..7];
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    q.iter_mut().for_each(|x| *x /= norm);
}

impl Handle {
    /// The handle whose inertial pose is (`position`, `rotation`) while the
    /// target is in state `s`.
    pub fn from_inertial(s: &TargetState, position: &Vector3<f64>, rotation: &Matrix3<f64>) -> Self {
        let rt = s.attitude.to_rotation_matrix().into_inner();
        Handle {
            position: rt.transpose() * (position - s.position),
            rotation: rt.transpose() * rotation,
        }
    }

    /// Pose, twist and constant-twist acceleration in inertial space.
    pub fn motion(&self, s: &TargetState) -> HandleMotion {
        let rt = s.attitude.to_rotation_matrix().into_inner();
        let arm = rt * self.position;
        let w = rt * s.angular_velocity_body;
        HandleMotion {
            position: s.position + arm,
            rotation: rt * self.rotation,
            velocity: s.velocity + w.cross(&arm),
            angular_velocity: w,
            acceleration: w.cross(&w.cross(&arm)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::rates::{TargetPoint, target_rates};

    fn body() -> TargetBody {
        let i = Matrix3::new(12.0, 0.3, 0.0, 0.3, 15.0, -0.2, 0.0, -0.2, 10.0);
        TargetBody::new(100.0, i).expect("SPD")
    }

    fn state() -> TargetState {
        TargetState {
            position: Vector3::new(2.0, 0.1, -0.3),
            attitude: UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
            velocity: Vector3::new(0.01, -0.02, 0.005),
            angular_velocity_body: Vector3::new(0.02, 0.08, -0.03),
        }
    }

    /// Torque-free tumbling keeps the momentum and the energy (RK4, small steps).
    #[test]
    fn torque_free_motion_keeps_momentum_and_energy() {
        let (b, mut s) = (body(), state());
        let energy = |s: &TargetState| {
            let w = s.angular_velocity_body;
            0.5 * b.mass * s.velocity.norm_squared() + 0.5 * w.dot(&(b.inertia * w))
        };
        let (m0, e0) = (b.momentum(&s), energy(&s));
        let (mut y, mut k) = ([0.0; STATES], [[0.0; STATES]; 4]);
        let h = 0.01;
        for _ in 0..2000 {
            s.write(&mut y);
            let mut stage = y;
            for i in 0..4 {
                let st = TargetPoint::read(&stage);
                target_rates(&b.view(), &st, &[0.0; 3], &[0.0; 3], &mut k[i]);
                let c = [0.5, 0.5, 1.0, 0.0][i] * h;
                stage = std::array::from_fn(|j| y[j] + c * k[i][j]);
            }
            let y1: [f64; STATES] =
                std::array::from_fn(|j| y[j] + h / 6.0 * (k[0][j] + 2.0 * (k[1][j] + k[2][j]) + k[3][j]));
            s = TargetState::read(&y1);
        }
        let m1 = b.momentum(&s);
        assert!((m1.linear - m0.linear).norm() < 1e-12);
        assert!((m1.angular - m0.angular).norm() < 1e-9 * m0.angular.norm());
        assert!((energy(&s) - e0).abs() < 1e-9 * e0);
    }

    #[test]
    fn a_handle_round_trips_through_its_inertial_pose() {
        let s = state();
        let (p, r) = (
            Vector3::new(1.9, 0.5, 0.0),
            *nalgebra::Rotation3::new(Vector3::new(0.1, 1.2, 0.0)).matrix(),
        );
        let m = Handle::from_inertial(&s, &p, &r).motion(&s);
        assert!((m.position - p).norm() < 1e-14 && (m.rotation - r).norm() < 1e-14);
        assert!((m.velocity - s.point_velocity(&p)).norm() < 1e-15);
    }
}
