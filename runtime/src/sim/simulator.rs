//! The step loop.
//!
//! Step k (t = k h):
//! 1. k1 = f(t, y): evaluate the robot (snapshot), the environment's loads
//!    and, if the controller is due (sampled mode: k a multiple of the
//!    control period; continuous mode: always), the environment's control
//!    hook ([`Environment::control`]: references, sensor readings), the
//!    base controller (sampling instants only) and the joint torques; then
//!    the forward dynamics.
//! 2. If k is a multiple of the log decimation, hand a [`Sample`] of this
//!    evaluation to the sink.
//! 3. k2, k3, k4 (the controller only in continuous mode; otherwise tau is
//!    held), the RK4 update, quaternion renormalisation, a finiteness check.
//!
//! The state rates are r0' = R0 v0, quat' = 1/2 quat (0, w0), q' = qdot,
//! eta' = M^-1 ([Fb + F_env; tau + tau_env] + sum_m Jm^T [R0^T f_m; R0^T n_m] - C),
//! and the external impulse rates sum_m f_m + R0 F_base (linear),
//! sum_m (x_m x f_m + n_m) + r0 x R0 F_base + R0 T_base (angular, about the
//! inertial origin).
//!
//! Base control: with a [`BaseController`] set
//! ([`Simulation::set_base_controller`]), the jets are updated at every
//! sampling instant of the joint controller (every step in continuous
//! mode) from the base pose at that instant; their wrench is held until the
//! next instant, applied to the base and fed forward to the impedance law
//! as Fb.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::integrator::Rk4;
use super::loads::{ControlStep, Environment, ExternalLoads, StageTime};
use super::log::{Sample, Sink};
use super::rates;
use super::state::{InitialConditions, StateLayout, StateView, normalize_quaternion};
use crate::control::base::{BaseController, BaseFeedback, BaseReference};
use crate::control::linalg;
use crate::control::{ControlError, ControlInput, JointController, PendingTail, TipDeviation, TipReference};
use crate::dynamics::momentum::{Momentum, base_momentum, inertial_momentum};
use crate::dynamics::{Dynamics, StageOut};
use crate::model::Model;
use crate::snapshot::{Snapshot, TipMotion};

/// When the joint controller is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlRate {
    /// At every integrator stage (verification).
    Continuous,
    /// Every `every` integrator steps, held in between (zero-order hold).
    Sampled {
        /// Control period in integrator steps (>= 1).
        every: usize,
    },
}

/// Step size, length and logging of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Integrator step h, s.
    pub step: f64,
    /// Number of steps.
    pub steps: usize,
    /// Log every `decimation` steps (>= 1).
    pub decimation: usize,
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The parts do not fit together.
    #[error("{0}")]
    Setup(String),
    /// The controller refused (singularity, ...).
    #[error(transparent)]
    Control(#[from] ControlError),
    /// M(q) lost positive definiteness (numerically: the state diverged).
    #[error(
        "t = {t} s: the state diverged: the mass matrix lost positive definiteness (a load, gain or initial rate too large for the step?)"
    )]
    MassMatrix {
        /// Time, s.
        t: f64,
    },
    /// The state became NaN or infinite.
    #[error("t = {t} s: the state became non-finite (NaN or infinite)")]
    NonFinite {
        /// Time, s.
        t: f64,
    },
    /// The run passed a limit of its [`Watchdog`].
    #[error("timeout: t = {t} s: the run passed its limit of {limit}")]
    Timeout {
        /// Time, s.
        t: f64,
        /// The limit, e.g. "60 s of wall time".
        limit: String,
    },
}

/// Limits of one run: wall time and integrator steps (none by default).
/// The step limit is reproducible; the wall-time limit depends on the
/// machine and its load.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Watchdog {
    /// Wall time, s.
    pub wall_s: Option<f64>,
    /// Integrator steps.
    pub steps: Option<usize>,
}

impl Watchdog {
    /// Steps between two looks at the clock.
    const CLOCK_EVERY: usize = 256;

    /// The first limit `k` steps after `start` passed, if any, for a run
    /// that shares its thread's wall clock with `sharing - 1` others (its
    /// wall time is the elapsed time over `sharing`).
    fn passed(&self, k: usize, start: std::time::Instant, sharing: usize) -> Option<String> {
        if let Some(n) = self.steps.filter(|&n| k >= n) {
            return Some(format!("{n} steps"));
        }
        let wall = self.wall_s.filter(|_| k.is_multiple_of(Self::CLOCK_EVERY))?;
        (start.elapsed().as_secs_f64() / sharing as f64 > wall).then(|| format!("{wall} s of wall time"))
    }
}

/// The robot, its controller and its environment as one ODE system.
struct Plant {
    layout: StateLayout,
    dynamics: Box<dyn Dynamics>,
    snapshot: Snapshot,
    controller: Option<Box<dyn JointController>>,
    environment: Box<dyn Environment>,
    loads: ExternalLoads,
    references: Vec<TipReference>,
    /// Fb of the base actuators (zero: free-floating).
    base_actuator: [f64; 6],
    /// The jets and the pose they hold, if the base is controlled.
    base: Option<(BaseController, BaseReference)>,
    /// The tip wrenches the controller reads.
    measured: Vec<[f64; 6]>,
    tau: Vec<f64>,
    /// Generalised force, then eta'.
    force: Vec<f64>,
    /// Evaluate the controller at the next `rate` call.
    control_now: bool,
    /// That evaluation is a sampling instant (stateful controllers advance).
    sampling: bool,
    /// Time between sampling instants, s.
    control_period: f64,
    /// The snapshot's Jdot eta was supplied for this stage's controller
    /// evaluation ([`Simulation::supply_tip_bias`]).
    tip_bias_supplied: bool,
    /// The environment's loads and rates were supplied for this stage
    /// ([`Simulation::supply_environment`]).
    environment_supplied: bool,
    /// Start of the current step.
    step_start: f64,
}

impl Plant {
    /// The generalised force [Fb + F_env; tau + tau_env] - C + J^T Fh_b into
    /// `force` (eta' = M^-1 force is [`Self::solve`]'s), unless `in_lockstep`:
    /// then [Fb + F_env; tau + tau_env] only (a caller in lockstep subtracts
    /// C and adds J^T Fh_b on lanes, in the same order).
    fn generalized_force(&mut self, t: f64, in_lockstep: bool) -> Result<(), SimError> {
        let s = &self.snapshot;
        let (base, joints) = self.force.split_at_mut(6);
        for (f, (a, l)) in base.iter_mut().zip(self.base_actuator.iter().zip(&self.loads.base)) {
            *f = a + l;
        }
        for (f, (t, l)) in joints.iter_mut().zip(self.tau.iter().zip(&self.loads.joints)) {
            *f = t + l;
        }
        if !in_lockstep {
            for (f, c) in self.force.iter_mut().zip(s.c.as_slice()) {
                *f -= c;
            }
            for (a, arm) in self.dynamics.model().arms.iter().enumerate() {
                s.jacobians[a].add_transpose_mul(&s.to_base(&self.loads.tips[a]), arm.joints.clone(), &mut self.force);
            }
        }
        if !s.positive_definite {
            return Err(SimError::MassMatrix { t });
        }
        Ok(())
    }

    /// eta' = M^-1 force, in place.
    fn solve(&mut self) {
        self.dynamics.solve_mass_matrix(&self.snapshot.factors, &mut self.force);
    }

    /// A controller evaluation: the environment's hook, the jets at a
    /// sampling instant, then the joint torques.
    /// `q` is the stage's joint angles, `None` where a caller in lockstep
    /// holds them (it then supplies Jdot eta: [`Simulation::supply_tip_bias`]).
    fn control(&mut self, at: StageTime, q: Option<&[f64]>, env_states: &[f64]) -> Result<(), SimError> {
        self.measured.copy_from_slice(&self.loads.tips);
        let sample = self.sampling.then_some(self.control_period);
        self.environment.control(&mut ControlStep {
            at,
            sample,
            states: env_states,
            robot: &self.snapshot,
            loads: &self.loads,
            references: &mut self.references,
            measured: &mut self.measured,
            controller: self.controller.as_deref_mut().map(|c| c as &mut dyn JointController),
        })?;
        if let (Some((jets, reference)), Some(dt)) = (self.base.as_mut(), sample) {
            let s = &self.snapshot;
            let (v0, w0) = (s.eta.fixed_rows::<3>(0).into(), s.w0());
            self.base_actuator = jets.update(dt, &BaseFeedback::new(reference, &s.r0, &s.attitude, &v0, &w0));
        }
        if let Some(controller) = self.controller.as_mut() {
            if !std::mem::take(&mut self.tip_bias_supplied) {
                let q = q.expect("a caller in lockstep that holds q supplies Jdot eta");
                self.snapshot.update_bias_accelerations(&mut *self.dynamics, q);
            }
            let input = ControlInput {
                t: at.t,
                snapshot: &self.snapshot,
                references: &self.references,
                tip_wrenches: &self.measured,
                base_wrench: &self.base_actuator,
            };
            controller.torques(&input, &mut self.tau)?;
        }
        Ok(())
    }

    /// The tail the controller left to the caller in lockstep, if it did.
    fn pending_tail(&self) -> Option<PendingTail<'_>> {
        self.controller.as_ref()?.pending_tail()
    }

    /// Rates of the external impulse (inertial; angular about the origin).
    fn impulse_rates(&self) -> [f64; 6] {
        let s = &self.snapshot;
        let base = std::array::from_fn(|i| self.loads.base[i] + self.base_actuator[i]);
        let tips = s
            .tips
            .iter()
            .zip(&self.loads.tips)
            .map(|(tip, w)| (&tip.position.data.0[0], w));
        rates::impulse(&s.rotation.data.0, &s.r0.data.0[0], &base, tips)
    }
}

impl Plant {
    /// The part of f(t, y) before the dynamics stage: the finiteness check
    /// (unless y is `checked` already) and the base pose and eta of the
    /// snapshot.
    /// The robot's part is left to a caller in lockstep where
    /// `robot_outside` ([`Simulation::set_robot_outside`]).
    fn begin_rate(&mut self, t: f64, y: &[f64], checked: bool, robot_outside: bool) -> Result<(), SimError> {
        let checks = if robot_outside { &y[self.layout.extra()] } else { y };
        if !checked && !linalg::all_finite(checks) {
            return Err(SimError::NonFinite { t });
        }
        if !robot_outside {
            let state = StateView::new(self.layout, y);
            self.snapshot.begin_update(&state.r0(), &state.attitude(), state.eta());
        }
        Ok(())
    }

    /// The dynamics stage of f(t, y) on the plant's own backend.
    fn evaluate_stage(&mut self, y: &[f64]) {
        let state = StateView::new(self.layout, y);
        let (q, eta) = (state.q(), state.eta());
        let definite = self.dynamics.stage(q, eta, &mut self.snapshot.stage_out());
        self.snapshot.finish_update(self.dynamics.model(), definite);
    }

    /// The part of f(t, y) after the dynamics stage up to the solve: loads,
    /// environment (its rates into `dy`), controller and the generalised
    /// force (C and J^T Fh_b left to the caller `in_lockstep`).
    fn end_rate(
        &mut self,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        in_lockstep: bool,
        robot_outside: bool,
    ) -> Result<(), SimError> {
        let layout = self.layout;
        let state = StateView::new(layout, y);
        let at = StageTime {
            t,
            step_start: self.step_start,
        };
        if !std::mem::take(&mut self.environment_supplied) {
            self.loads.clear();
            let env_rates = &mut dy[layout.extra()];
            self.environment
                .evaluate(at, state.extra(), &self.snapshot, &mut self.loads, env_rates);
        }
        if self.control_now {
            let q = (!robot_outside).then(|| state.q());
            self.control(at, q, state.extra())?;
            if self.pending_tail().is_some() {
                // tau and the generalised force wait for Simulation::finish_tail.
                return Ok(());
            }
        }
        self.generalized_force(t, in_lockstep)
    }

    /// The robot's rates into `dy`, once `force` holds eta'.
    fn robot_rates(&self, y: &[f64], dy: &mut [f64]) {
        let layout = self.layout;
        let eta = &y[layout.eta()];
        let quat = y[StateLayout::QUAT].try_into().expect("4 entries");
        let (r_dot, quat_dot) = rates::base_pose(quat, eta[..6].try_into().expect("6 entries"));
        dy[StateLayout::R0].copy_from_slice(&r_dot);
        dy[StateLayout::QUAT].copy_from_slice(&quat_dot);
        dy[layout.q()].copy_from_slice(&eta[6..]);
        dy[layout.eta()].copy_from_slice(&self.force);
        dy[layout.impulse()].copy_from_slice(&self.impulse_rates());
    }
}

/// Where a run is after a stage evaluation ([`Simulation::end_stage`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// More stages to go.
    Running,
    /// The run reached its end (its last sample is recorded).
    Finished,
}

/// The robot's states and stage rates of a run ([`Simulation::robot_states`]).
pub struct RobotStates<'a> {
    /// r0, the quaternion (w, x, y, z), q, eta, the impulse.
    pub y: &'a mut [f64],
    /// k1..k4 of the same entries.
    pub rates: [&'a mut [f64]; 4],
}

/// A run in progress.
pub struct Simulation {
    plant: Plant,
    rk4: Rk4,
    y: Vec<f64>,
    timing: Timing,
    rate: ControlRate,
    /// Steps done.
    k: usize,
    /// Limits of `run`.
    watchdog: Watchdog,
    deviations: Vec<TipDeviation>,
    /// The RK4 stage evaluated next (0..4).
    stage: usize,
    /// The next evaluation is the final one, after the last step.
    finishing: bool,
    /// When the run started (its first stage).
    started: Option<std::time::Instant>,
    /// Runs advanced in lockstep on this run's thread, itself included.
    sharing: usize,
    /// The caller writes the current dynamics stage ([`Simulation::stage_out`]).
    external_stage: bool,
    /// A stage written in lockstep ([`Simulation::set_lane_stage`]): whether
    /// M is positive definite (the caller left the factors out).
    lane_stage: Option<bool>,
    /// The sinks read M and the Jacobians of a sample's snapshot
    /// ([`Simulation::set_sample_matrices`]).
    sample_matrices: bool,
    /// The first six rows of M eta of the stage, from a caller in lockstep
    /// ([`Simulation::supply_base_momentum`]).
    base_momentum: Option<Momentum>,
    /// A caller in lockstep integrates the robot's states
    /// ([`Simulation::set_robot_outside`]).
    robot_outside: bool,
}

impl Simulation {
    /// Sets up a run. The tips' impedance references are fixed in inertial
    /// space at their initial poses.
    pub fn new(
        mut dynamics: Box<dyn Dynamics>,
        initial: &InitialConditions,
        controller: Option<Box<dyn JointController>>,
        rate: ControlRate,
        environment: Box<dyn Environment>,
        timing: Timing,
    ) -> Result<Self, SimError> {
        let model = dynamics.model().clone();
        let n = model.dof();
        if initial.q.len() != n || initial.eta.len() != n + 6 {
            return Err(SimError::Setup(format!(
                "robot '{}' has {n} joints: the initial state needs {n} joint angles and {} velocities, got {} and {}",
                model.name,
                n + 6,
                initial.q.len(),
                initial.eta.len()
            )));
        }
        if timing.step <= 0.0 || timing.decimation == 0 || matches!(rate, ControlRate::Sampled { every: 0 }) {
            return Err(SimError::Setup(
                "the step, the log decimation and the control period must be positive".into(),
            ));
        }
        let layout = StateLayout {
            n,
            extra: environment.states(),
        };
        let mut y = vec![0.0; layout.len()];
        initial.write(layout, &mut y);
        environment.initial_states(&mut y[layout.extra()]);
        let mut snapshot = Snapshot::new(&model);
        snapshot.update(&mut *dynamics, &initial.r0, &initial.attitude, &initial.q, &initial.eta);
        let references: Vec<_> = snapshot.tips.iter().map(TipReference::fixed_at).collect();
        let deviations = snapshot
            .tips
            .iter()
            .zip(&references)
            .map(|(tip, r)| TipDeviation::new(r, tip))
            .collect();
        let plant = Plant {
            layout,
            loads: ExternalLoads::new(model.arms.len(), n),
            snapshot,
            dynamics,
            controller,
            environment,
            references,
            base_actuator: [0.0; 6],
            base: None,
            measured: vec![[0.0; 6]; model.arms.len()],
            tau: vec![0.0; n],
            force: vec![0.0; n + 6],
            control_now: false,
            tip_bias_supplied: false,
            environment_supplied: false,
            sampling: false,
            control_period: match rate {
                ControlRate::Continuous => timing.step,
                ControlRate::Sampled { every } => every as f64 * timing.step,
            },
            step_start: 0.0,
        };
        Ok(Simulation {
            plant,
            rk4: Rk4::new(layout.len()),
            y,
            timing,
            rate,
            k: 0,
            watchdog: Watchdog::default(),
            deviations,
            stage: 0,
            finishing: false,
            started: None,
            sharing: 1,
            external_stage: false,
            lane_stage: None,
            sample_matrices: true,
            base_momentum: None,
            robot_outside: false,
        })
    }

    /// The robot's model.
    pub fn model(&self) -> &Model {
        self.plant.dynamics.model()
    }

    /// The state layout.
    pub fn layout(&self) -> StateLayout {
        self.plant.layout
    }

    /// The current state.
    pub fn state(&self) -> StateView<'_> {
        StateView::new(self.plant.layout, &self.y)
    }

    /// The robot at the last evaluation (the initial state before the run).
    pub fn snapshot(&self) -> &Snapshot {
        &self.plant.snapshot
    }

    /// Limits [`run`](Self::run) to `watchdog`'s wall time and steps.
    pub fn set_watchdog(&mut self, watchdog: Watchdog) {
        self.watchdog = watchdog;
    }

    /// Tells the run that its thread advances `runs` runs in lockstep, itself
    /// included: its wall time, for the watchdog, is then its thread's over `runs`.
    pub fn share_wall_clock(&mut self, runs: usize) {
        self.sharing = runs.max(1);
    }

    /// The tips' impedance references.
    pub fn references(&self) -> &[TipReference] {
        &self.plant.references
    }

    /// Controls the base with `jets`, holding it at `reference` (see the
    /// module docs for when the jets are updated). `jets` must have been
    /// built for the sampling period of this simulation's controller.
    pub fn set_base_controller(&mut self, jets: BaseController, reference: BaseReference) {
        self.plant.base = Some((jets, reference));
    }

    /// The base controller, if the base is controlled.
    pub fn base_controller(&self) -> Option<&BaseController> {
        self.plant.base.as_ref().map(|(jets, _)| jets)
    }

    /// Time between the controller's sampling instants, s.
    pub fn control_period(&self) -> f64 {
        self.plant.control_period
    }

    /// Step size, length and logging.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Time reached, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.timing.step
    }

    /// Runs every remaining step, logging every `decimation` steps and at the end.
    pub fn run(&mut self, sink: &mut dyn Sink) -> Result<(), SimError> {
        loop {
            self.begin_stage()?;
            self.evaluate_stage();
            if self.end_stage(sink)? == Progress::Finished {
                return Ok(());
            }
        }
    }

    /// Whether the sampled controller is due at step k.
    fn control_due(&self, k: usize) -> bool {
        match self.rate {
            ControlRate::Continuous => true,
            ControlRate::Sampled { every } => k.is_multiple_of(every),
        }
    }

    /// Advances one integrator step (logging its first stage to `sink` if
    /// the step is a multiple of the decimation).
    pub fn step(&mut self, sink: &mut dyn Sink) -> Result<(), SimError> {
        for _ in 0..Rk4::STAGES {
            self.prepare_stage()?;
            self.evaluate_stage();
            self.end_stage(sink)?;
        }
        Ok(())
    }

    /// Prepares the next stage evaluation of [`run`](Self::run) (the run
    /// stage by stage: `begin_stage`, the dynamics stage at
    /// [`stage_point`](Self::stage_point) by [`evaluate_stage`](Self::evaluate_stage)
    /// or by the caller into [`stage_out`](Self::stage_out), then
    /// [`end_stage`](Self::end_stage)): the watchdog at each step's start,
    /// and after the last step the final evaluation.
    pub fn begin_stage(&mut self) -> Result<(), SimError> {
        let start = *self.started.get_or_insert_with(std::time::Instant::now);
        if self.stage == 0 {
            if self.k >= self.timing.steps {
                self.finishing = true;
            } else if let Some(limit) = self.watchdog.passed(self.k, start, self.sharing) {
                return Err(SimError::Timeout { t: self.time(), limit });
            }
        }
        self.prepare_stage()
    }

    /// The stage's state and the plant's part of f before the dynamics.
    fn prepare_stage(&mut self) -> Result<(), SimError> {
        self.base_momentum = None;
        let (t, h, i) = (self.time(), self.timing.step, self.stage);
        if i == 0 {
            self.plant.control_now = self.control_due(self.k);
            self.plant.sampling = self.plant.control_now;
            self.plant.step_start = t;
        } else {
            self.plant.control_now = self.rate == ControlRate::Continuous;
            self.plant.sampling = false;
            self.rk4.prepare_part(i, h, &self.y, self.integrated());
        }
        // A step's first stage is at y, which the last step's end checked.
        let checked = i == 0 && self.k > 0;
        let (t, outside) = (self.stage_time(), self.robot_outside);
        self.plant.begin_rate(t, self.rk4.point(i, &self.y), checked, outside)
    }

    /// The entries of the state the run integrates itself: all, or the
    /// environment's where a caller in lockstep integrates the robot's.
    fn integrated(&self) -> std::ops::Range<usize> {
        let extra = self.plant.layout.extra();
        if self.robot_outside { extra } else { 0..extra.end }
    }

    /// The time of the next stage (of the stage being evaluated, after
    /// [`begin_stage`](Self::begin_stage)).
    pub fn stage_time(&self) -> f64 {
        match self.stage {
            0 => self.time(),
            i => self.time() + Rk4::offset(i, self.timing.step),
        }
    }

    /// q and eta of the stage being evaluated (after
    /// [`begin_stage`](Self::begin_stage)); not while a caller integrates
    /// the robot's states ([`set_robot_outside`](Self::set_robot_outside)),
    /// which holds them.
    pub fn stage_point(&self) -> (&[f64], &[f64]) {
        let state = StateView::new(self.plant.layout, self.rk4.point(self.stage, &self.y));
        (state.q(), state.eta())
    }

    /// Evaluates the dynamics stage at [`stage_point`](Self::stage_point)
    /// on the simulation's backend.
    pub fn evaluate_stage(&mut self) {
        self.plant.evaluate_stage(self.rk4.point(self.stage, &self.y));
    }

    /// Where a caller that evaluates the dynamics stage itself writes it
    /// (it must be the backend's `stage` at [`stage_point`](Self::stage_point)),
    /// before [`end_stage`](Self::end_stage) (or its parts). Of the factors
    /// only the entries of the tree's sparsity are read. A caller in
    /// lockstep that declares the stage with [`set_lane_stage`](Self::set_lane_stage)
    /// leaves the factors out, and M, the Jacobians, C and the base-frame
    /// tip poses too where [`reads_matrices`](Self::reads_matrices) is
    /// false.
    pub fn stage_out(&mut self) -> StageOut<'_> {
        self.external_stage = true;
        self.plant.snapshot.stage_out()
    }

    /// Completes the stage evaluation whose dynamics are in (the plant's
    /// part of f after the dynamics, then the integrator: logging at a
    /// step's first stage, the RK4 update after its last).
    pub fn end_stage(&mut self, sink: &mut dyn Sink) -> Result<Progress, SimError> {
        self.end_stage_force()?;
        self.plant.solve();
        self.finish_stage(sink)
    }

    /// The first part of [`end_stage`](Self::end_stage), for a caller that
    /// solves M eta' = f itself: the plant's part of f up to the
    /// generalised force f ([`stage_force`](Self::stage_force)).
    pub fn end_stage_force(&mut self) -> Result<(), SimError> {
        let lane_stage = self.lane_stage.take();
        if std::mem::take(&mut self.external_stage) {
            let snapshot = &mut self.plant.snapshot;
            match lane_stage {
                Some(definite) => snapshot.positive_definite = definite,
                None => {
                    let definite = snapshot.factors.is_positive_definite();
                    snapshot.finish_update(self.plant.dynamics.model(), definite);
                }
            }
        }
        let (t, i) = (self.stage_time(), self.stage);
        let (point, rate) = self.rk4.stage(i, &self.y);
        self.plant
            .end_rate(t, point, rate, lane_stage.is_some(), self.robot_outside)
    }

    /// The generalised force f of the stage after
    /// [`end_stage_force`](Self::end_stage_force), which a caller that
    /// solves itself replaces by eta' = M^-1 f before
    /// [`finish_stage`](Self::finish_stage); at a stage in lockstep
    /// ([`set_lane_stage`](Self::set_lane_stage)) without C and J^T w,
    /// which the caller subtracts and adds. A caller that integrates the
    /// robot's states ([`set_robot_outside`](Self::set_robot_outside))
    /// keeps eta' for their rates and need not write it back.
    pub fn stage_force(&mut self) -> &mut [f64] {
        &mut self.plant.force
    }

    /// Declares the stage written through [`stage_out`](Self::stage_out) a
    /// stage in lockstep: M was positive definite or not (its factors are
    /// left out), the caller writes each tip's motion into the returned
    /// tips (J eta and [`tip_map::inertial`](crate::dynamics::tip_map::inertial)
    /// at the snapshot's base pose, as [`Snapshot::finish_update`]
    /// computes them), and it subtracts C from the generalised force
    /// ([`stage_force`](Self::stage_force)), adds J^T w of the tip loads
    /// ([`stage_tip_loads`](Self::stage_tip_loads)) and solves. C is
    /// written into the snapshot only at a stage that reads matrices.
    pub fn set_lane_stage(&mut self, definite: bool) -> &mut [TipMotion] {
        self.lane_stage = Some(definite);
        &mut self.plant.snapshot.tips
    }

    /// Where a caller in lockstep writes each tip's Jdot eta at the stage
    /// being evaluated (it must be the backend's `tip_bias_accelerations`
    /// at [`stage_point`](Self::stage_point)), before
    /// [`end_stage_force`](Self::end_stage_force) of a stage whose
    /// controller evaluates ([`stage_controller`](Self::stage_controller)):
    /// that evaluation reads them instead of computing them.
    pub fn supply_tip_bias(&mut self) -> &mut [[f64; 6]] {
        self.plant.tip_bias_supplied = true;
        &mut self.plant.snapshot.tip_bias
    }

    /// Each tip's load w = [f; n] of the stage after
    /// [`end_stage_force`](Self::end_stage_force), inertial components:
    /// the generalised force J^T w_b of its base-frame components w_b
    /// ([`Snapshot::to_base`]) that a stage in lockstep
    /// ([`set_lane_stage`](Self::set_lane_stage)) adds itself.
    pub fn stage_tip_loads(&self) -> &[[f64; 6]] {
        &self.plant.loads.tips
    }

    /// The last part of [`end_stage`](Self::end_stage), eta' in
    /// [`stage_force`](Self::stage_force): the rates, logging and the integrator.
    pub fn finish_stage(&mut self, sink: &mut dyn Sink) -> Result<Progress, SimError> {
        let i = self.stage;
        if !self.robot_outside {
            let (point, rate) = self.rk4.stage(i, &self.y);
            self.plant.robot_rates(point, rate);
        }
        if self.records() {
            self.record(sink);
        }
        if self.finishing {
            return Ok(Progress::Finished);
        }
        if i + 1 < Rk4::STAGES {
            self.stage = i + 1;
            return Ok(Progress::Running);
        }
        self.stage = 0;
        let integrated = self.integrated();
        self.rk4.finish_part(self.timing.step, &mut self.y, integrated.clone());
        if !self.robot_outside {
            normalize_quaternion(&mut self.y);
        }
        let extra = self.plant.layout.extra();
        self.plant.environment.normalize(&mut self.y[extra]);
        self.k += 1;
        if linalg::all_finite(&self.y[integrated]) {
            Ok(Progress::Running)
        } else {
            Err(SimError::NonFinite { t: self.time() })
        }
    }

    /// Whether the stage being evaluated reads M, the Jacobians, C and the
    /// base-frame tip poses themselves (beyond M's factors, J eta, J^T w,
    /// the generalised force and the tips in inertial space): a controller
    /// evaluation or a recorded stage.
    pub fn reads_matrices(&self) -> bool {
        let plant = &self.plant;
        let control = plant.control_now && plant.controller.as_ref().is_some_and(|c| c.reads_matrices());
        let record = self.records() && (self.sample_matrices || self.base_momentum.is_none());
        control || record
    }

    /// Declares whether the sinks read M, the Jacobians, C and the
    /// base-frame tip poses of a sample's snapshot (they do by default). When they do
    /// not (a study's metrics and retained signals), a caller in lockstep
    /// leaves them out of a recorded stage, and the sample's momentum comes
    /// from [`supply_base_momentum`](Self::supply_base_momentum).
    pub fn set_sample_matrices(&mut self, read: bool) {
        self.sample_matrices = read;
    }

    /// Whether the stage being evaluated is recorded and the caller in
    /// lockstep may supply its momentum instead of its M
    /// ([`set_sample_matrices`](Self::set_sample_matrices)).
    pub fn takes_base_momentum(&self) -> bool {
        !self.sample_matrices && self.records()
    }

    /// The first six rows of M eta at the stage being evaluated, base-frame
    /// components ([`base_rows`](crate::dynamics::momentum::base_rows),
    /// as [`base_momentum`] computes them), for a caller in lockstep before
    /// it writes the stage: the sample takes its momentum from them.
    pub fn supply_base_momentum(&mut self, rows: &[f64; 6]) {
        self.base_momentum = Some(Momentum {
            linear: Vector3::new(rows[0], rows[1], rows[2]),
            angular: Vector3::new(rows[3], rows[4], rows[5]),
        });
    }

    /// After [`end_stage_force`](Self::end_stage_force) of a stage whose
    /// controller left its tail to the caller in lockstep
    /// ([`JointController::pending_tail`]): the tail's inputs and Fb. The
    /// caller evaluates the tail ([`crate::control::tail`]) with the lane
    /// stage's M, C, Jacobians and reduction, and hands the torques to
    /// [`finish_tail`](Self::finish_tail).
    pub fn pending_tail(&self) -> Option<(PendingTail<'_>, &[f64; 6])> {
        let plant = &self.plant;
        Some((plant.pending_tail()?, &plant.base_actuator))
    }

    /// Completes [`end_stage_force`](Self::end_stage_force) with the
    /// torques of the [`pending_tail`](Self::pending_tail): the finiteness
    /// check of the controller, then the generalised force (without J^T w
    /// of the tip loads, which the caller in lockstep adds).
    pub fn finish_tail(&mut self, tau: &[f64]) -> Result<(), SimError> {
        let t = self.stage_time();
        let plant = &mut self.plant;
        plant.tau.copy_from_slice(tau);
        if let Some(controller) = plant.controller.as_mut() {
            controller.tail_done();
        }
        if !linalg::all_finite(tau) {
            return Err(ControlError::NonFinite { t }.into());
        }
        plant.generalized_force(t, true)
    }

    /// Declares that a caller in lockstep integrates the robot's states
    /// (r0, the quaternion, q, eta and the impulse: [`robot_states`](Self::robot_states))
    /// on lanes (`true`), or that the run integrates them again (`false`,
    /// once the caller wrote them back). While it does, the run integrates
    /// only the environment's states and checks only their finiteness; the
    /// caller computes the stage's robot state from its own, checks it,
    /// hands the base pose and eta to [`begin_robot_point`](Self::begin_robot_point)
    /// after [`begin_stage`](Self::begin_stage), supplies Jdot eta at a
    /// controller evaluation, computes the robot's rates
    /// ([`rates`](super::rates)), writes y back before a recorded stage's
    /// [`finish_stage`](Self::finish_stage) ([`records`](Self::records))
    /// and updates and checks its states after a step's last stage.
    pub fn set_robot_outside(&mut self, outside: bool) {
        self.robot_outside = outside;
    }

    /// The robot's states (y up to the environment's) and their RK4 stage
    /// rates k1..k4: what a caller that integrates them reads when the run
    /// enters its lanes and writes back when it leaves them (the stage is
    /// [`stage_index`](Self::stage_index)).
    pub fn robot_states(&mut self) -> RobotStates<'_> {
        let robot = 0..self.plant.layout.extra().start;
        let [k1, k2, k3, k4] = self.rk4.rates_mut();
        RobotStates {
            y: &mut self.y[robot.clone()],
            rates: [
                &mut k1[robot.clone()],
                &mut k2[robot.clone()],
                &mut k3[robot.clone()],
                &mut k4[robot],
            ],
        }
    }

    /// The stage evaluated next (0..4) and the step, s.
    pub fn stage_index(&self) -> (usize, f64) {
        (self.stage, self.timing.step)
    }

    /// Whether the stage being evaluated reads the snapshot's base pose and
    /// eta: a controller's (or the jets') evaluation, a recorded stage, or
    /// an environment that reads them ([`Environment::reads_robot_base`]).
    /// A caller that integrates the robot's states hands them over
    /// ([`begin_robot_point`](Self::begin_robot_point)) only then.
    pub fn reads_base_point(&self) -> bool {
        self.plant.control_now || self.records() || self.plant.environment.reads_robot_base()
    }

    /// The base pose (r0, the quaternion w, x, y, z) and eta of the stage,
    /// from a caller that integrates the robot's states, after
    /// [`begin_stage`](Self::begin_stage): the snapshot's, as the run's own
    /// stage would set them.
    pub fn begin_robot_point(&mut self, r0: &[f64; 3], quat: &[f64; 4], eta: &[f64]) {
        let attitude = UnitQuaternion::from_quaternion(Quaternion::new(quat[0], quat[1], quat[2], quat[3]));
        self.plant.snapshot.begin_update(&Vector3::from(*r0), &attitude, eta);
    }

    /// The run's environment (for a caller in lockstep that evaluates it:
    /// [`supply_environment`](Self::supply_environment)).
    pub fn environment(&self) -> &dyn Environment {
        &*self.plant.environment
    }

    /// The environment's states at the stage being evaluated (after
    /// [`begin_stage`](Self::begin_stage)).
    pub fn environment_point(&self) -> &[f64] {
        &self.rk4.point(self.stage, &self.y)[self.plant.layout.extra()]
    }

    /// Where a caller in lockstep writes the environment's evaluation of
    /// the stage being evaluated, in place of [`Environment::evaluate`]
    /// (it must be that evaluation, at
    /// [`environment_point`](Self::environment_point), with no load on the
    /// base or the joints), before [`end_stage_force`](Self::end_stage_force):
    /// the loads on the tips (cleared, as every load) and the rates of the
    /// environment's states.
    pub fn supply_environment(&mut self) -> (&mut [[f64; 6]], &mut [f64]) {
        let plant = &mut self.plant;
        plant.environment_supplied = true;
        plant.loads.clear();
        let (_, rate) = self.rk4.stage(self.stage, &self.y);
        (&mut plant.loads.tips, &mut rate[plant.layout.extra()])
    }

    /// The joint controller that evaluates at the stage being prepared
    /// (after [`begin_stage`](Self::begin_stage)), if it does: for a caller
    /// in lockstep that supplies its
    /// [`reduction`](JointController::supply_reduction).
    pub fn stage_controller(&mut self) -> Option<&mut dyn JointController> {
        let plant = &mut self.plant;
        match plant.controller.as_deref_mut() {
            Some(c) if plant.control_now => Some(c),
            _ => None,
        }
    }

    /// Whether the stage being evaluated is recorded: a step's first stage
    /// at a multiple of the decimation, and the final evaluation (its
    /// sample reads the state: a caller that integrates the robot's states
    /// writes them back before [`finish_stage`](Self::finish_stage)).
    pub fn records(&self) -> bool {
        self.finishing || (self.stage == 0 && self.k.is_multiple_of(self.timing.decimation))
    }

    /// Hands the first-stage evaluation of the current step to `sink`.
    fn record(&mut self, sink: &mut dyn Sink) {
        let plant = &self.plant;
        let s = &plant.snapshot;
        let evaluated = plant.controller.as_ref().filter(|_| plant.control_now);
        match evaluated.and_then(|c| c.deviations()) {
            Some(deviations) => self.deviations.copy_from_slice(deviations),
            None => {
                for ((d, tip), r) in self.deviations.iter_mut().zip(&s.tips).zip(&plant.references) {
                    *d = TipDeviation::new(r, tip);
                }
            }
        }
        let base = self
            .base_momentum
            .take()
            .unwrap_or_else(|| base_momentum(&s.m, s.eta.as_slice()));
        let momentum = inertial_momentum(&base, &s.r0, &s.attitude);
        sink.record(&Sample {
            t: self.k as f64 * self.timing.step,
            state: StateView::new(plant.layout, &self.y),
            snapshot: s,
            tau: &plant.tau,
            loads: &plant.loads,
            base_actuator: &plant.base_actuator,
            deviations: &self.deviations,
            controller: plant.controller.as_deref(),
            momentum,
            environment: &*plant.environment,
        });
    }
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use super::Watchdog;

    #[test]
    fn a_run_that_shares_its_thread_has_the_share_of_its_wall_time() {
        let watchdog = Watchdog {
            wall_s: Some(2.0),
            steps: None,
        };
        let start = Instant::now() - Duration::from_secs(3);
        let k = Watchdog::CLOCK_EVERY;
        assert_eq!(watchdog.passed(k, start, 1).as_deref(), Some("2 s of wall time"));
        assert_eq!(watchdog.passed(k, start, 2), None);
        assert_eq!(
            watchdog.passed(k + 1, start, 1),
            None,
            "the clock is read every CLOCK_EVERY steps"
        );
    }
}
