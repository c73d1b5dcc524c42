//! spacearm runtime: controllers, the simulator, scenarios, captures and
//! studies, over the core crate (descriptions, model, dynamics), whose
//! modules it re-exports so that `spacearm_runtime::dynamics::..` and
//! `spacearm_runtime::RobotDescription` name the same items.

pub mod capture;
pub mod control;
pub mod scenario;
pub mod sim;
pub mod snapshot;
pub mod study;

use spacearm_core::yaml_error;
pub use spacearm_core::{description, dynamics, input_error, model, nalgebra, number_or_list, scalar, spatial, trig};

pub use spacearm_core::{
    DescriptionError, Dynamics, ForwardDynamics, GenericDynamics, Model, RobotDescription, Scalar, TipJacobian,
};
