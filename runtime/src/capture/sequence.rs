//! The capture as an [`Environment`] of the simulator: the target body, the
//! hands' grasp state, the force sensors and the supervisor of the capture
//! sequence (module docs of [`super`]).
//!
//! Environment states: `[target (13) | contact impulse (6)]`, the contact
//! impulse being the integral of the contact wrenches on the robot's tips
//! (linear, then angular about the inertial origin), so that the external
//! impulse on robot plus target (thrusters and scheduled loads) is the
//! robot's external impulse minus it.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::grasp::{Contact, Envelope, HandState, HandleDeviation, Latch};
use super::rates::{self, Resultant, TargetPoint};
use super::sensor::ForceSensors;
use super::spec::{CaptureSpec, TargetSpec};
use super::target::{self, Handle, HandleMotion, TargetBody, TargetState};
use crate::control::{ArmImpedance, ControlError, TipReference};
use crate::sim::{ControlStep, Environment, ExternalLoads, ScheduledLoads, StageTime};
use crate::snapshot::TipMotion;

/// Index of the contact impulse in the environment states.
pub const CONTACT_IMPULSE: std::ops::Range<usize> = target::STATES..target::STATES + 6;

/// Number of environment states of a capture.
pub const STATES: usize = target::STATES + 6;

/// Where the capture sequence is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// The tips follow their handles; hands close one by one.
    Tracking,
    /// Every hand holds its handle; the references are frozen.
    Holding {
        /// When the last hand closed, s.
        since: f64,
    },
}

/// Target, hands, sensors and sequence of one capture run.
#[derive(Debug, Clone)]
pub struct CaptureWorld {
    body: TargetBody,
    initial: TargetState,
    handles: Vec<Handle>,
    estimates: Vec<Handle>,
    contact: Contact,
    envelope: Envelope,
    dwell: f64,
    success_rate: f64,
    post_grasp: Option<Vec<ArmImpedance>>,
    hands: Vec<HandState>,
    phase: Phase,
    sensors: ForceSensors,
    scheduled: ScheduledLoads,
}

/// The target's initial state and the controller's estimate of its handles,
/// from the scenario and the robot's initial tips (each estimate is placed
/// relative to its tip).
fn place_target(spec: &TargetSpec, tips: &[TipMotion]) -> (TargetState, Vec<Handle>) {
    let poses: Vec<(Vector3<f64>, Matrix3<f64>)> = tips
        .iter()
        .zip(&spec.handles)
        .map(|(tip, off)| {
            let rotation = Rotation3::new(off.rotation).into_inner() * tip.rotation;
            (tip.position + off.position, rotation)
        })
        .collect();
    let centre = poses.iter().map(|(p, _)| p).sum::<Vector3<f64>>() / poses.len() as f64;
    let state = TargetState {
        position: centre + spec.com,
        attitude: spec.attitude,
        velocity: spec.velocity,
        angular_velocity_body: spec
            .attitude
            .inverse_transform_vector(&(spec.spin_axis * spec.spin_rate)),
    };
    let handles = poses.iter().map(|(p, r)| Handle::from_inertial(&state, p, r)).collect();
    (state, handles)
}

/// The impedance reference that follows a handle.
fn following(h: &HandleMotion) -> TipReference {
    TipReference {
        position: h.position,
        rotation: h.rotation,
        velocity: h.velocity,
        angular_velocity: h.angular_velocity,
        acceleration: h.acceleration,
        angular_acceleration: Vector3::zeros(),
    }
}

/// `r` stopped where it is, fixed in inertial space.
fn frozen(r: &TipReference) -> TipReference {
    TipReference {
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
        angular_acceleration: Vector3::zeros(),
        ..*r
    }
}

impl CaptureWorld {
    /// The world of `spec` for a robot whose tips start at `tips`, with the
    /// `scheduled` loads of the scenario and the post-grasp impedance of
    /// every arm, if any. `None` if the target's inertia is singular.
    pub fn new(
        spec: &CaptureSpec,
        tips: &[TipMotion],
        scheduled: ScheduledLoads,
        post_grasp: Option<Vec<ArmImpedance>>,
    ) -> Option<Self> {
        let t = &spec.target;
        let (initial, estimates) = place_target(t, tips);
        let handles = estimates
            .iter()
            .map(|h| Handle {
                position: h.position + t.grasp_offset,
                rotation: h.rotation,
            })
            .collect();
        Some(CaptureWorld {
            body: TargetBody::new(t.mass, t.inertia)?,
            initial,
            hands: vec![HandState::OPEN; estimates.len()],
            handles,
            estimates,
            contact: spec.grasp.contact,
            envelope: spec.grasp.envelope,
            dwell: spec.grasp.dwell,
            success_rate: spec.grasp.success_rate,
            post_grasp,
            phase: Phase::Tracking,
            sensors: ForceSensors::new(spec.sensors, tips.len()),
            scheduled,
        })
    }

    /// The target's mass properties.
    pub fn body(&self) -> &TargetBody {
        &self.body
    }

    /// The handles where they really are on the target (target frame), per arm.
    pub fn handles(&self) -> &[Handle] {
        &self.handles
    }

    /// When every hand held its handle, if they have.
    pub fn grasp_time(&self) -> Option<f64> {
        match self.phase {
            Phase::Holding { since } => Some(since),
            Phase::Tracking => None,
        }
    }

    /// The grasp's contact model.
    pub fn contact(&self) -> &Contact {
        &self.contact
    }

    /// Arm `arm`'s handle and latch if its hand is closed.
    pub fn closed_hand(&self, arm: usize) -> Option<(&Handle, &Latch)> {
        match &self.hands[arm] {
            HandState::Closed { latch, .. } => Some((&self.handles[arm], latch)),
            _ => None,
        }
    }

    /// Whether a stage's evaluation is [`rates`] of the closed hands
    /// ([`closed_hand`](Self::closed_hand)) alone, which a caller in
    /// lockstep may then evaluate itself: no scheduled loads, and no hand
    /// about to close (at a step's start, `at_step_start`).
    pub fn contact_alone(&self, at_step_start: bool) -> bool {
        let closing = |h: &HandState| matches!(h, HandState::Closing { .. });
        self.scheduled.loads.is_empty() && !(at_step_start && self.hands.iter().any(closing))
    }

    /// The success threshold on the target's final rate, rad/s.
    pub fn success_rate(&self) -> f64 {
        self.success_rate
    }

    /// The contact wrenches of the closed hands at the target's 13 stage
    /// `states` into `loads.tips` (a hand due to close closes first, at a
    /// step's start); returns the target and the contact's resultant.
    fn contact_wrenches(
        &mut self,
        at: StageTime,
        states: &[f64],
        robot: &crate::snapshot::Snapshot,
        loads: &mut ExternalLoads,
    ) -> (TargetPoint<f64>, Resultant<f64>) {
        let s = TargetPoint::read(states);
        let mut resultant = Resultant::zero();
        for (a, hand) in self.hands.iter_mut().enumerate() {
            if matches!(hand, HandState::Open { .. }) {
                continue; // neither closes nor touches: its handle's motion is not needed
            }
            let tip = &robot.tips[a];
            if at.t == at.step_start && matches!(hand, HandState::Closing { .. }) {
                let handle = self.handles[a].motion(&TargetState::read(states));
                hand.close_if_due(at.step_start, tip, &handle);
            }
            let HandState::Closed { latch, .. } = hand else {
                continue;
            };
            let w = self.contact.wrench(tip, &self.handles[a], latch, &s);
            loads.tips[a].iter_mut().zip(&w).for_each(|(l, w)| *l += w);
            resultant.add(&s, &tip.position.data.0[0], &w);
        }
        (s, resultant)
    }

    /// At a sampling instant at `t`: the open hands' envelope and dwell.
    fn sample_hands(&mut self, t: f64, s: &TargetState, tips: &[TipMotion]) {
        for (a, hand) in self.hands.iter_mut().enumerate() {
            let d = HandleDeviation::new(&tips[a], &self.handles[a].motion(s));
            hand.sample(t, self.envelope.contains(&d), self.dwell);
        }
    }

    /// Once every hand is closed: freeze the references where they are and
    /// switch to the post-grasp impedance.
    fn hold(&mut self, t: f64, step: &mut ControlStep<'_>) -> Result<(), ControlError> {
        if self.phase != Phase::Tracking || !self.hands.iter().all(|h| h.closed_since().is_some()) {
            return Ok(());
        }
        self.phase = Phase::Holding { since: t };
        for r in step.references.iter_mut() {
            *r = frozen(r);
        }
        if let (Some(post), Some(controller)) = (&self.post_grasp, step.controller.as_deref_mut()) {
            for (a, imp) in post.iter().enumerate() {
                controller.set_impedance(a, imp)?;
            }
        }
        Ok(())
    }
}

impl Environment for CaptureWorld {
    fn states(&self) -> usize {
        STATES
    }

    fn initial_states(&self, out: &mut [f64]) {
        self.initial.write(&mut out[..target::STATES]);
        out[CONTACT_IMPULSE].fill(0.0);
    }

    fn evaluate(
        &mut self,
        at: StageTime,
        states: &[f64],
        robot: &crate::snapshot::Snapshot,
        loads: &mut ExternalLoads,
        rates: &mut [f64],
    ) {
        self.scheduled.evaluate(at, &[], robot, loads, &mut []);
        let (s, r) = self.contact_wrenches(at, &states[..target::STATES], robot, loads);
        rates::target_rates(&self.body.view(), &s, &r.force, &r.torque, &mut rates[..target::STATES]);
        rates[CONTACT_IMPULSE].copy_from_slice(&r.impulse);
    }

    fn reads_robot_base(&self) -> bool {
        // The contact reads the tips alone.
        self.scheduled.reads_robot_base()
    }

    fn normalize(&self, states: &mut [f64]) {
        target::normalize(&mut states[..target::STATES]);
    }

    fn control(&mut self, step: &mut ControlStep<'_>) -> Result<(), ControlError> {
        let s = TargetState::read(&step.states[..target::STATES]);
        if self.phase == Phase::Tracking {
            for (r, h) in step.references.iter_mut().zip(&self.estimates) {
                *r = following(&h.motion(&s));
            }
        }
        if let Some(dt) = step.sample {
            let t = step.at.t;
            self.sample_hands(t, &s, &step.robot.tips);
            self.hold(t, step)?;
            self.sensors.sample(dt, &step.loads.tips);
        }
        self.sensors.read(step.measured);
        Ok(())
    }
}
