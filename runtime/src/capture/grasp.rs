//! The grasp: when a hand closes, and the compliant connection it makes.
//!
//! # Capture envelope and dwell
//!
//! An open hand measures, at every controller sample, its deviation from
//! its handle's frame (the pose the tip frame takes when it holds the
//! handle): position e_p = x_h - x_H, angle |log(R_h R_H^T)|, relative
//! velocity e_v = x_h' - x_H' and relative angular velocity
//! e_w = w_h - w_H. It is *inside the envelope* when all four are within
//! the limits of [`Envelope`], and it closes once it has stayed inside for
//! the dwell time. Without the dwell a hand that oscillates about its
//! handle would close at the first sample where the four conditions happen
//! to hold together — at a zero crossing of the relative rate, with the
//! relative motion not settled.
//!
//! # Contact model: a closed hand is a 6-D spring-damper
//!
//! When the hand closes (at the start of the integrator step after the
//! decision, so that every stage of a step sees the same contact), the
//! relative pose of the tip frame in the handle frame is latched:
//! p_r = R_H^T (x_h - x_H), R_r = R_H^T R_h. The fingers then hold the tip
//! at the *grasp pose* x_g = x_H + R_H p_r, R_g = R_H R_r, which moves with
//! the target, through a spring-damper. The wrench on the tip (inertial
//! components, at the tip-frame origin; what the hand's force sensor reads):
//!
//! ```text
//! f = -k_t (x_h - x_g) - c_t (x_h' - v_P)
//! n = -k_r log(R_h R_g^T) - c_r (w_h - w)
//! ```
//!
//! with v_P = v + w x (x_h - x) the velocity of the target's material
//! point at the tip, w the target's angular velocity. The target receives
//! -f at the tip-frame origin and -n: the moment about its centre of mass is
//! (x_h - x) x (-f) - n. Action and reaction act at the same point, so the
//! contact conserves the momentum of robot plus target exactly; its springs
//! derive from the potential k_t/2 |x_h - x_g|^2 + k_r/2 |phi|^2 (the
//! translational spring because (x_h - x_g) x (x_h - x_g) = 0, the
//! rotational one because Jl(phi)^T phi = phi), so apart from the dampers
//! the contact conserves energy too. Latching the relative pose means that
//! closing the hand does not jerk the target: the connection starts
//! unstretched, and the hands take up the target's motion through the
//! dampers and the impedance.
//!
//! # Choosing the stiffness
//!
//! The connection and the tip's apparent inertia Lambda form a fast mode
//! of frequency sqrt(k / Lambda) (the target, 100 kg, is nearly fixed at
//! that frequency). Two limits bound k: the 1 kHz RK4 step must resolve
//! the mode (sqrt(k / Lambda) h << 1), and the sampled impedance law, which
//! cancels the measured wrench with a zero-order-hold delay of up to one
//! period, must stay stable (see [`super`]). The lightest direction is the
//! rotation of the hand about its own axis (Lambda = 0.0117 kg m^2 on
//! `two_arm_6dof`): k_r = 200 N m/rad gives 130 rad/s (0.13 rad per step);
//! translation (Lambda about 19-34 kg) with k_t = 10^4 N/m gives about 20
//! rad/s.

use nalgebra::{Matrix3, Vector3};

use super::rates::{self, ClosedHand, Gains, TargetPoint, Tip};
use super::target::{Handle, HandleMotion};
use crate::control::rotation::rotation_vector;
use crate::snapshot::TipMotion;

/// Limits of the capture envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// |x_h - x_H|, m.
    pub position: f64,
    /// Angle of R_h R_H^T, rad.
    pub angle: f64,
    /// |x_h' - x_H'|, m/s.
    pub velocity: f64,
    /// |w_h - w_H|, rad/s.
    pub rate: f64,
}

/// Stiffness and damping of a closed hand (isotropic in translation and in
/// rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// k_t, N/m.
    pub stiffness_force: f64,
    /// k_r, N m/rad.
    pub stiffness_torque: f64,
    /// c_t, N s/m.
    pub damping_force: f64,
    /// c_r, N m s/rad.
    pub damping_torque: f64,
}

/// A hand's deviation from its handle, as the envelope judges it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleDeviation {
    /// |e_p|, m.
    pub position: f64,
    /// Angle, rad.
    pub angle: f64,
    /// |e_v|, m/s.
    pub velocity: f64,
    /// |e_w|, rad/s.
    pub rate: f64,
}

impl HandleDeviation {
    /// The deviation of `tip` from `handle`.
    pub fn new(tip: &TipMotion, handle: &HandleMotion) -> Self {
        HandleDeviation {
            position: (tip.position - handle.position).norm(),
            angle: rotation_vector(&(tip.rotation * handle.rotation.transpose())).norm(),
            velocity: (tip.velocity - handle.velocity).norm(),
            rate: (tip.angular_velocity - handle.angular_velocity).norm(),
        }
    }
}

impl Envelope {
    /// Whether `d` is within every limit.
    pub fn contains(&self, d: &HandleDeviation) -> bool {
        d.position <= self.position && d.angle <= self.angle && d.velocity <= self.velocity && d.rate <= self.rate
    }
}

/// The tip's pose in its handle's frame, latched when the hand closes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latch {
    /// p_r, handle frame, m.
    pub position: Vector3<f64>,
    /// R_r, tip axes -> handle axes.
    pub rotation: Matrix3<f64>,
}

/// Where a hand is in its closing sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HandState {
    /// Open; `inside_since` is when it last entered the envelope.
    Open {
        /// Entry time into the envelope, if inside.
        inside_since: Option<f64>,
    },
    /// Decided to close at `decided`; closes at the next step start.
    Closing {
        /// Time of the decision, s.
        decided: f64,
    },
    /// Closed since `since`, holding the latched relative pose.
    Closed {
        /// Time the connection formed, s.
        since: f64,
        /// The latched relative pose.
        latch: Latch,
    },
}

impl HandState {
    /// An open hand outside the envelope.
    pub const OPEN: HandState = HandState::Open { inside_since: None };

    /// One controller sample of an open hand at time `t`: track the envelope
    /// and decide to close after `dwell` seconds inside.
    pub fn sample(&mut self, t: f64, inside: bool, dwell: f64) {
        if let HandState::Open { inside_since } = self {
            *inside_since = match (*inside_since, inside) {
                (_, false) => None,
                (None, true) => Some(t),
                (since, true) => since,
            };
            if inside_since.is_some_and(|t0| t - t0 >= dwell) {
                *self = HandState::Closing { decided: t };
            }
        }
    }

    /// At the start of a step at `step_start`: a closing hand closes,
    /// latching the tip's pose relative to `handle`.
    pub fn close_if_due(&mut self, step_start: f64, tip: &TipMotion, handle: &HandleMotion) {
        if let HandState::Closing { decided } = *self
            && step_start > decided
        {
            let rt = handle.rotation.transpose();
            *self = HandState::Closed {
                since: step_start,
                latch: Latch {
                    position: rt * (tip.position - handle.position),
                    rotation: rt * tip.rotation,
                },
            };
        }
    }

    /// When the hand closed, if it has.
    pub fn closed_since(&self) -> Option<f64> {
        match self {
            HandState::Closed { since, .. } => Some(*since),
            _ => None,
        }
    }
}

impl Contact {
    /// [k_t, k_r, c_t, c_r].
    pub fn gains(&self) -> Gains<f64> {
        [
            self.stiffness_force,
            self.stiffness_torque,
            self.damping_force,
            self.damping_torque,
        ]
    }

    /// The wrench `[f; n]` on the tip of a hand holding `handle` with
    /// `latch`, while the target is at `target` (module docs;
    /// [`rates::wrench`]).
    pub fn wrench(&self, tip: &TipMotion, handle: &Handle, latch: &Latch, target: &TargetPoint<f64>) -> [f64; 6] {
        let hand = ClosedHand {
            handle_position: &handle.position.data.0[0],
            handle_rotation: &handle.rotation.data.0,
            latch_position: &latch.position.data.0[0],
            latch_rotation: &latch.rotation.data.0,
        };
        let tip = Tip {
            position: &tip.position.data.0[0],
            rotation: &tip.rotation.data.0,
            velocity: &tip.velocity.data.0[0],
            angular_velocity: &tip.angular_velocity.data.0[0],
        };
        rates::wrench(target, &hand, &self.gains(), &tip)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::target::TargetState;
    use nalgebra::{Rotation3, UnitQuaternion, Vector6};

    fn target() -> TargetState {
        TargetState {
            position: Vector3::new(2.0, 0.0, 0.0),
            attitude: UnitQuaternion::from_euler_angles(0.1, 0.2, -0.1),
            velocity: Vector3::new(0.0, 0.01, 0.0),
            angular_velocity_body: Vector3::new(0.0, 0.087, 0.01),
        }
    }

    fn tip_at(h: &HandleMotion) -> TipMotion {
        TipMotion {
            position: h.position,
            rotation: h.rotation,
            velocity: h.velocity,
            angular_velocity: h.angular_velocity,
            twist_base: Vector6::zeros(),
        }
    }

    #[test]
    fn the_dwell_delays_the_decision_and_leaving_resets_it() {
        let mut h = HandState::OPEN;
        h.sample(0.0, true, 0.3);
        h.sample(0.2, false, 0.3);
        h.sample(0.25, true, 0.3);
        h.sample(0.5, true, 0.3);
        assert_eq!(
            h,
            HandState::Open {
                inside_since: Some(0.25)
            }
        );
        h.sample(0.55, true, 0.3);
        assert_eq!(h, HandState::Closing { decided: 0.55 });
    }

    #[test]
    fn a_hand_closed_on_a_moving_handle_feels_nothing_while_it_moves_with_it() {
        let s = target();
        let handle = Handle {
            position: Vector3::new(-0.1, 0.5, 0.05),
            rotation: *Rotation3::new(Vector3::new(0.0, 1.5, 0.0)).matrix(),
        };
        let m = handle.motion(&s);
        let mut tip = tip_at(&m);
        tip.position += Vector3::new(0.002, 0.0, -0.001);
        let mut state = HandState::Closing { decided: 0.0 };
        state.close_if_due(0.001, &tip, &m);
        let HandState::Closed { latch, .. } = state else {
            panic!("closed")
        };
        tip.velocity = s.point_velocity(&tip.position);
        let mut states = [0.0; 13];
        s.write(&mut states);
        let point = TargetPoint::read(&states);
        let c = Contact {
            stiffness_force: 1e4,
            stiffness_torque: 200.0,
            damping_force: 100.0,
            damping_torque: 2.0,
        };
        let w = c.wrench(&tip, &handle, &latch, &point);
        assert!(w.iter().all(|x| x.abs() < 1e-12), "{w:?}");
        tip.position.x += 1e-3;
        let w = c.wrench(&tip, &handle, &latch, &point);
        assert!((w[0] + 10.0).abs() < 1e-9, "{w:?}");
    }
}
