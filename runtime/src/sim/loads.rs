//! External loads on the robot and the environment interface.
//!
//! An [`Environment`] computes, at every integrator stage, the wrenches that
//! the world applies to the robot ([`ExternalLoads`]) and the rates of its
//! own states (appended to the simulation state). [`ScheduledLoads`] is the
//! environment of the static-load and free-drift scenarios: loads given as
//! functions of time. A free-flying target with compliant grasp contacts is
//! another environment: its states are the target's pose and twist, and the
//! contact wrench on each hand is a tip load.
//!
//! Conventions: a tip wrench [f; n] is given in inertial components and acts
//! at the tip-frame origin; it enters the equations of motion as J^T [R0^T f;
//! R0^T n]. The base wrench of [`ExternalLoads`] is in base-frame components
//! about the base-frame origin, like [F0; T0] of SPEC section 3.

use std::any::Any;

use nalgebra::Vector3;

use crate::control::{ControlError, JointController, TipReference};
use crate::snapshot::Snapshot;

/// Wrenches and joint torques the environment applies to the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoads {
    /// Per arm `[f; n]`, inertial components, at the tip-frame origin.
    pub tips: Vec<[f64; 6]>,
    /// `[F0; T0]` on the base, base-frame components, at the base origin.
    pub base: [f64; 6],
    /// Torques added to the joints (open-loop excitation), N m.
    pub joints: Vec<f64>,
}

impl ExternalLoads {
    /// No load, sized for `arms` arms and `n` joints.
    pub fn new(arms: usize, n: usize) -> Self {
        ExternalLoads {
            tips: vec![[0.0; 6]; arms],
            base: [0.0; 6],
            joints: vec![0.0; n],
        }
    }

    /// Sets every load to zero.
    pub fn clear(&mut self) {
        self.tips.iter_mut().for_each(|w| *w = [0.0; 6]);
        self.base = [0.0; 6];
        self.joints.fill(0.0);
    }
}

/// When an integrator stage is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageTime {
    /// The stage's time, s.
    pub t: f64,
    /// The start of the integrator step it belongs to, s.
    pub step_start: f64,
}

/// What an environment sees, and may change, at a controller evaluation:
/// the hook of a supervisor (for example the capture sequence, which moves
/// the tips' impedance references with the target's handles, freezes them
/// at the grasp and retunes the controller).
pub struct ControlStep<'a> {
    /// The stage being evaluated.
    pub at: StageTime,
    /// `Some(dt)` at a sampling instant, whose stateful logic (timers, held
    /// sensor noise) advances by the sampling period `dt`; `None` at the
    /// other integrator stages of continuous mode.
    pub sample: Option<f64>,
    /// The environment's states at this stage.
    pub states: &'a [f64],
    /// The robot at this stage.
    pub robot: &'a Snapshot,
    /// The loads the environment has just computed for this stage.
    pub loads: &'a ExternalLoads,
    /// The tips' impedance references (kept between calls).
    pub references: &'a mut [TipReference],
    /// The tip wrenches the controller reads (set to the true tip loads
    /// before the call; a sensor model adds its errors).
    pub measured: &'a mut [[f64; 6]],
    /// The joint controller, to retune.
    pub controller: Option<&'a mut dyn JointController>,
}

/// The world around the robot.
///
/// `Any` lets a [`Sink`](super::Sink) read the environment of the samples
/// it receives back in its own type ([`Sample::environment`](super::Sample::environment)).
pub trait Environment: Send + Any {
    /// Number of states the environment integrates (appended to the state).
    fn states(&self) -> usize {
        0
    }

    /// Writes the initial values of its states.
    fn initial_states(&self, _out: &mut [f64]) {}

    /// The loads on the robot at stage time `at.t` (`loads` is cleared by
    /// the caller) and the rates of the environment's states. Inputs that
    /// jump should switch at `at.step_start`, so that every stage of a step
    /// sees the same piece.
    fn evaluate(
        &mut self,
        at: StageTime,
        states: &[f64],
        robot: &Snapshot,
        loads: &mut ExternalLoads,
        rates: &mut [f64],
    );

    /// Whether [`evaluate`](Self::evaluate) reads the robot's base pose and
    /// eta (the snapshot's `r0`, `attitude`, `rotation` and `eta`) besides
    /// its tips; a caller in lockstep hands them to a run only at the
    /// stages that read them ([`Simulation::reads_base_point`](super::Simulation::reads_base_point)).
    fn reads_robot_base(&self) -> bool {
        true
    }

    /// Projects the states back onto their manifold after a step (for
    /// example renormalises quaternions).
    fn normalize(&self, _states: &mut [f64]) {}

    /// Called at every controller evaluation, after [`evaluate`](Self::evaluate)
    /// of the same stage and before the base and joint controllers.
    fn control(&mut self, _step: &mut ControlStep<'_>) -> Result<(), ControlError> {
        Ok(())
    }
}

impl std::fmt::Debug for dyn Environment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Environment with {} states", self.states())
    }
}

/// The frame a base load's components are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadFrame {
    /// Inertial components (the moment still about the base origin).
    Inertial,
    /// Base-frame components.
    Base,
}

/// What a scheduled load acts on.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadKind {
    /// A constant wrench on a tip, inertial components, at the tip origin.
    Tip {
        /// Arm index.
        arm: usize,
        /// Force, N.
        force: Vector3<f64>,
        /// Moment, N m.
        torque: Vector3<f64>,
    },
    /// A constant wrench on the base, at the base origin.
    Base {
        /// Force, N.
        force: Vector3<f64>,
        /// Moment, N m.
        torque: Vector3<f64>,
        /// Components' frame.
        frame: LoadFrame,
    },
    /// Joint torques a_j sin(2 pi f_j (t - from) + phase_j) on every joint.
    JointSine {
        /// Amplitudes, N m.
        amplitude: Vec<f64>,
        /// Frequencies, Hz.
        frequency: Vec<f64>,
        /// Phases, rad.
        phase: Vec<f64>,
    },
}

/// A load and the time window it acts in, from <= t < until. The window is
/// judged at the start of each integrator step, so switching times on the
/// step grid are exact; the sine of [`LoadKind::JointSine`] is evaluated at
/// the stage time.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// The load.
    pub kind: LoadKind,
    /// Start, s.
    pub from: f64,
    /// End, s (never if `None`).
    pub until: Option<f64>,
}

impl Load {
    /// Whether the load acts at `t`.
    pub fn active(&self, t: f64) -> bool {
        t >= self.from && self.until.is_none_or(|u| t < u)
    }
}

/// Loads given as functions of time.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledLoads {
    /// The loads, summed.
    pub loads: Vec<Load>,
}

impl Environment for ScheduledLoads {
    fn reads_robot_base(&self) -> bool {
        let inertial = |l: &Load| {
            matches!(
                l.kind,
                LoadKind::Base {
                    frame: LoadFrame::Inertial,
                    ..
                }
            )
        };
        self.loads.iter().any(inertial)
    }

    fn evaluate(
        &mut self,
        at: StageTime,
        _states: &[f64],
        robot: &Snapshot,
        loads: &mut ExternalLoads,
        _rates: &mut [f64],
    ) {
        for load in self.loads.iter().filter(|l| l.active(at.step_start)) {
            match &load.kind {
                LoadKind::Tip { arm, force, torque } => {
                    let w = &mut loads.tips[*arm];
                    for i in 0..3 {
                        w[i] += force[i];
                        w[3 + i] += torque[i];
                    }
                }
                LoadKind::Base { force, torque, frame } => {
                    let (f, n) = match frame {
                        LoadFrame::Base => (*force, *torque),
                        LoadFrame::Inertial => (robot.rotation.tr_mul(force), robot.rotation.tr_mul(torque)),
                    };
                    for i in 0..3 {
                        loads.base[i] += f[i];
                        loads.base[3 + i] += n[i];
                    }
                }
                LoadKind::JointSine {
                    amplitude,
                    frequency,
                    phase,
                } => {
                    let s = at.t - load.from;
                    for (j, tau) in loads.joints.iter_mut().enumerate() {
                        *tau += amplitude[j] * (2.0 * std::f64::consts::PI * frequency[j] * s + phase[j]).sin();
                    }
                }
            }
        }
    }
}
