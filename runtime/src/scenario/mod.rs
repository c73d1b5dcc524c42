//! Scenarios (`scenarios/*.yaml`): which robot, from which state, under
//! which controller and loads, for how long — and turning one into a
//! [`Simulation`] on a given dynamics backend.
//!
//! ```yaml
//! name: static_load                  # [a-z0-9_]+, names the output folder
//! description: ...                   # optional
//! robot: ../robots/two_arm_6dof.yaml # relative to this file
//! duration: 5.0                      # s, a whole number of steps
//! integrator: {step: 0.001}          # s; method: rk4 (the default and only one)
//! initial:                           # every field optional (zeros, identity attitude)
//!   q: [...]                         # n angles, or {arm: [...], ...}
//!   base_position: [0, 0, 0]         # m, inertial
//!   base_attitude: [1, 0, 0, 0]      # unit quaternion w, x, y, z, base -> inertial
//!   base_velocity: [0, 0, 0]         # v0, m/s, base frame
//!   base_angular_velocity: [0, 0, 0] # w0, rad/s, base frame
//!   joint_rates: [...]               # n rates, {arm: [...]}, or tips_at_rest
//! controller:                        # optional: none means zero joint torques
//!   impedance:
//!     rate: 1000                     # Hz (a whole number of steps per period) or continuous
//!     mass: 1.0                      # Mi: a number (all six) or 6 numbers [x, y, z, rx, ry, rz]
//!     damping: 10.0                  # Di
//!     stiffness: 100.0               # Ki
//!     translation_only: false        # control the tip position only (3 numbers allowed)
//!     arms: {right: {stiffness: 50}} # optional per-arm overrides of the four above
//!     singularity: {threshold: 1.0e-3, action: stop}   # or action: damped, damping: 0.05
//! loads:                             # optional, summed
//!   - tip: {arm: left, force: [-10, 0, 0], torque: [0, 0, 0], from: 0.0, until: 2.0}
//!   - base: {force: [...], torque: [...], frame: inertial, from: 0.0}   # frame: inertial | base
//!   - joint_torques: {amplitude: 2.0, frequency: 0.5, phase: 0.0}      # numbers or n-lists; N m, Hz, rad
//! outputs: {decimation: 1}           # log every k-th step
//! ```
//!
//! Tip loads are inertial-frame wrenches at the tip-frame origin; base loads
//! act at the base-frame origin. The impedance references are the tips'
//! initial poses, fixed in inertial space. `tips_at_rest` chooses the joint
//! rates so that every tip starts at rest in inertial space
//! (Jm qdot = -Jb [v0; w0] per arm, minimum-norm for redundant arms).

mod capture_run;
mod parse;

use std::path::PathBuf;

use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3, Vector6};

pub use capture_run::{CaptureRun, SteppedCapture};

/// Why a scenario could not be read: the input error of every reader (one
/// line naming the file, the field and, where the YAML parser gives it, the
/// line and column; a bad robot file is the field `robot`).
pub type ScenarioError = spacearm_core::input_error::InputError;

/// The most integrator steps of one run (about three hours at 10 us a step).
pub const MAX_STEPS: usize = 1_000_000_000;

use crate::capture::{CaptureSpec, CaptureWorld};
use crate::control::analytic::{ComponentResponse, SecondOrder};
use crate::control::base::{BaseControlParams, BaseController, BaseReference, RigidBodyPlant};
use crate::control::{ArmImpedance, ImpedanceConfig, ImpedanceController, JointController, Task};
use crate::description::RobotDescription;
use crate::dynamics::Dynamics;
use crate::sim::{
    ControlRate, Environment, InitialConditions, Load, LoadKind, ScheduledLoads, SimError, Simulation, Timing,
};
use crate::snapshot::Snapshot;

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// `[a-z0-9_]+`.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// The scenario file, as given.
    pub file: String,
    /// The robot file, resolved against the scenario's folder.
    pub robot_file: PathBuf,
    /// The robot.
    pub robot: RobotDescription,
    /// Initial state.
    pub initial: InitialState,
    /// The joint controller, if any.
    pub controller: Option<ControllerSpec>,
    /// The base jets, if the base is controlled (free-floating otherwise).
    pub base_control: Option<BaseControlParams>,
    /// The target, the grasp and the sensors of a capture.
    pub capture: Option<CaptureSpec>,
    /// Integrator step, s.
    pub step: f64,
    /// Duration, s.
    pub duration: f64,
    /// External loads.
    pub loads: Vec<Load>,
    /// Log every `decimation` steps.
    pub decimation: usize,
}

/// The initial state as the scenario gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// r0, m.
    pub base_position: Vector3<f64>,
    /// Unit quaternion [w, x, y, z], base -> inertial.
    pub base_attitude: [f64; 4],
    /// v0, base frame, m/s.
    pub base_velocity: Vector3<f64>,
    /// w0, base frame, rad/s.
    pub base_angular_velocity: Vector3<f64>,
    /// q, rad.
    pub q: Vec<f64>,
    /// qdot.
    pub joint_rates: JointRates,
}

/// How the initial joint rates are given.
#[derive(Debug, Clone, PartialEq)]
pub enum JointRates {
    /// Explicitly, rad/s.
    Given(Vec<f64>),
    /// So that every tip starts at rest in inertial space.
    TipsAtRest,
}

/// When the controller runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rate {
    /// At every integrator stage.
    Continuous,
    /// Sampled at `hz`, i.e. every `every` integrator steps.
    Sampled {
        /// Rate, Hz.
        hz: f64,
        /// Integrator steps per control period.
        every: usize,
    },
}

/// The impedance controller and its rate.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Gains and singularity handling.
    pub impedance: ImpedanceConfig,
    /// Rate.
    pub rate: Rate,
    /// The impedance of every arm once the hands hold the target, if it changes then.
    pub post_grasp: Option<Vec<ArmImpedance>>,
}

/// The analytic response of each tip coordinate ([x, y, z, rx, ry, rz] per
/// arm); `None` for coordinates the impedance does not control.
pub type AnalyticResponse = Vec<[Option<ComponentResponse>; 6]>;

impl Scenario {
    /// Number of integrator steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.step).round() as usize
    }

    /// The controller's rate in the simulator's terms.
    pub fn control_rate(&self) -> ControlRate {
        match self.controller.as_ref().map(|c| c.rate) {
            Some(Rate::Sampled { every, .. }) => ControlRate::Sampled { every },
            _ => ControlRate::Continuous,
        }
    }

    /// The run of this scenario on `dynamics` (which must be built from
    /// this scenario's robot).
    pub fn simulation(&self, mut dynamics: Box<dyn Dynamics>) -> Result<Simulation, SimError> {
        self.check_backend(&*dynamics)?;
        let initial = self.initial_conditions(&mut *dynamics)?;
        let controller = match &self.controller {
            Some(spec) => {
                let c = ImpedanceController::new(dynamics.model(), spec.impedance.clone())?;
                Some(Box::new(c) as Box<dyn JointController>)
            }
            None => None,
        };
        let environment = self.environment(&mut *dynamics, &initial)?;
        let timing = Timing {
            step: self.step,
            steps: self.steps(),
            decimation: self.decimation,
        };
        let mut sim = Simulation::new(dynamics, &initial, controller, self.control_rate(), environment, timing)?;
        if let Some(params) = &self.base_control {
            let s = sim.snapshot();
            let plant = RigidBodyPlant::locked(&s.m, &initial.attitude);
            let jets = BaseController::new(params, &plant, sim.control_period())
                .map_err(|e| SimError::Setup(format!("{}: {e}", self.file)))?;
            sim.set_base_controller(jets, BaseReference::fixed(initial.r0, initial.attitude));
        }
        Ok(sim)
    }

    /// The scheduled loads, inside a capture's world if there is a target.
    fn environment(
        &self,
        dynamics: &mut dyn Dynamics,
        initial: &InitialConditions,
    ) -> Result<Box<dyn Environment>, SimError> {
        let scheduled = ScheduledLoads {
            loads: self.loads.clone(),
        };
        let Some(spec) = &self.capture else {
            return Ok(Box::new(scheduled));
        };
        let mut snap = Snapshot::new(dynamics.model());
        snap.update(dynamics, &initial.r0, &initial.attitude, &initial.q, &initial.eta);
        let post_grasp = self.controller.as_ref().and_then(|c| c.post_grasp.clone());
        let world = CaptureWorld::new(spec, &snap.tips, scheduled, post_grasp)
            .ok_or_else(|| SimError::Setup(format!("{}: target.inertia: cannot be inverted", self.file)))?;
        Ok(Box::new(world))
    }

    /// The backend must model this scenario's robot.
    fn check_backend(&self, dynamics: &dyn Dynamics) -> Result<(), SimError> {
        let model = dynamics.model();
        let arms: Vec<_> = model.arms.iter().map(|a| (a.name.as_str(), a.joints.len())).collect();
        let want: Vec<_> = self
            .robot
            .arms
            .iter()
            .map(|a| (a.name.as_str(), a.links.len()))
            .collect();
        if arms == want {
            Ok(())
        } else {
            Err(SimError::Setup(format!(
                "{}: the dynamics backend models robot '{}', not this scenario's robot '{}'",
                self.file, model.name, self.robot.name
            )))
        }
    }

    /// The initial state, with `tips_at_rest` resolved on `dynamics`.
    pub fn initial_conditions(&self, dynamics: &mut dyn Dynamics) -> Result<InitialConditions, SimError> {
        let init = &self.initial;
        let [w, x, y, z] = init.base_attitude;
        let attitude = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let n = self.robot.dof();
        let mut eta = vec![0.0; n + 6];
        eta[..3].copy_from_slice(init.base_velocity.as_slice());
        eta[3..6].copy_from_slice(init.base_angular_velocity.as_slice());
        match &init.joint_rates {
            JointRates::Given(qd) => eta[6..].copy_from_slice(qd),
            JointRates::TipsAtRest => self.tips_at_rest(dynamics, &init.q, &mut eta)?,
        }
        Ok(InitialConditions {
            r0: init.base_position,
            attitude,
            q: init.q.clone(),
            eta,
        })
    }

    /// Joint rates with Jm qdot = -Jb [v0; w0] for every arm.
    fn tips_at_rest(&self, dynamics: &mut dyn Dynamics, q: &[f64], eta: &mut [f64]) -> Result<(), SimError> {
        let model = dynamics.model().clone();
        let mut snap = Snapshot::new(&model);
        snap.update(dynamics, &Vector3::zeros(), &UnitQuaternion::identity(), q, eta);
        let base = Vector6::from_column_slice(&eta[..6]);
        for (arm, jac) in model.arms.iter().zip(&snap.jacobians) {
            let fail = |why: &str| {
                SimError::Setup(format!(
                    "{}: initial.joint_rates: tips_at_rest: arm '{}' {why}",
                    self.file, arm.name
                ))
            };
            if arm.joints.len() < 6 {
                return Err(fail(&format!("has {} joints; at least 6 are needed", arm.joints.len())));
            }
            let rhs = DVector::from_iterator(6, (-(jac.base * base)).iter().copied());
            let qd = jac
                .joints
                .clone()
                .svd(true, true)
                .solve(&rhs, 1e-12)
                .map_err(|e| fail(&format!("cannot be solved for: {e}")))?;
            let residual = (&jac.joints * &qd - &rhs).norm();
            if residual > 1e-9 * (1.0 + rhs.norm()) {
                return Err(fail("is singular at the initial configuration"));
            }
            eta[6 + arm.joints.start..6 + arm.joints.end].copy_from_slice(qd.as_slice());
        }
        Ok(())
    }

    /// The closed-form response of every controlled tip coordinate, for a
    /// scenario whose only loads are tip loads and whose references stay
    /// at the initial tip poses: each coordinate then obeys
    /// m z'' + d z' + k z = F(t) exactly, from z(0) = 0 and z'(0) = the
    /// tip's initial inertial velocity (phi' = w_e at phi = 0). `None` for
    /// any other scenario. Call it with the simulation before running it.
    pub fn analytic_response(&self, sim: &Simulation) -> Option<AnalyticResponse> {
        let spec = self.controller.as_ref()?;
        if !self.loads.iter().all(|l| matches!(l.kind, LoadKind::Tip { .. })) {
            return None;
        }
        let tips = &sim.snapshot().tips;
        let response = spec
            .impedance
            .arms
            .iter()
            .enumerate()
            .map(|(a, imp)| {
                let v = tips[a].velocity;
                let w = tips[a].angular_velocity;
                let rates = [v.x, v.y, v.z, w.x, w.y, w.z];
                std::array::from_fn(|i| {
                    (i < 3 || imp.task == Task::Full).then(|| ComponentResponse {
                        system: SecondOrder {
                            m: imp.mass[i],
                            d: imp.damping[i],
                            k: imp.stiffness[i],
                        },
                        x0: 0.0,
                        v0: rates[i],
                        steps: self.tip_steps(a, i),
                    })
                })
            })
            .collect();
        Some(response)
    }

    /// The jumps of tip `arm`'s wrench component `i` (force then torque).
    fn tip_steps(&self, arm: usize, i: usize) -> Vec<(f64, f64)> {
        let mut steps = Vec::new();
        for load in &self.loads {
            if let LoadKind::Tip { arm: a, force, torque } = &load.kind
                && *a == arm
            {
                let f = if i < 3 { force[i] } else { torque[i - 3] };
                steps.push((load.from, f));
                if let Some(u) = load.until {
                    steps.push((u, -f));
                }
            }
        }
        steps
    }
}
