//! The simulator: a free-flying multi-arm robot, its joint controller and
//! its environment, integrated with fixed-step RK4.
//!
//! - [`state`]: the flat state vector (base pose, q, eta, external impulse,
//!   environment states).
//! - [`integrator`]: RK4 on preallocated buffers.
//! - [`loads`]: external loads and the [`Environment`](loads::Environment)
//!   interface through which targets and contacts plug in.
//! - [`rates`]: the robot's part of the state rate and of the RK4 update,
//!   over `f64` and lanes.
//! - [`log`]: per-step samples, a preallocated [`Recorder`](log::Recorder)
//!   and the no-op sink `()`.
//! - [`simulator`]: the step loop.
//!
//! Every integrator stage evaluates the robot once ([`crate::snapshot::Snapshot`]:
//! M, C, J, tip poses and velocities) and shares it between the environment,
//! the controller and the plant's forward dynamics
//! eta' = M^-1 ([Fb; tau] + J^T Fh_b - C). The controller is either sampled
//! with zero-order hold at a multiple of the step (evaluated at the first
//! stage of the steps where it is due) or "continuous" (evaluated at every
//! stage, for verification). After the set-up nothing in the loop allocates.

pub mod integrator;
pub mod loads;
pub mod log;
pub mod rates;
pub mod simulator;
pub mod state;

pub use loads::{ControlStep, Environment, ExternalLoads, Load, LoadFrame, LoadKind, ScheduledLoads, StageTime};
pub use log::{Recorder, Sample, Sink};
pub use simulator::{ControlRate, Progress, RobotStates, SimError, Simulation, Timing, Watchdog};
pub use state::{InitialConditions, StateLayout, StateView};
