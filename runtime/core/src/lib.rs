//! spacearm core: robot descriptions, the immutable model, the scalar trait
//! and the explicit dynamics written once over it (the generic backend and
//! the `Dynamics` interface), and the lane scalar of the generated lane
//! functions. The code generator and the generated code
//! depend on this crate alone; controllers, the simulator, scenarios and
//! studies live in `spacearm-runtime` above it.

pub mod description;
pub mod dynamics;
pub mod input_error;
pub mod lanes;
pub mod model;
pub mod number_or_list;
pub mod scalar;
pub mod spatial;
pub mod trig;
pub mod yaml_error;

pub use nalgebra;

pub use description::{DescriptionError, RobotDescription};
pub use dynamics::{Dynamics, ForwardDynamics, GenericDynamics, TipJacobian};
pub use model::Model;
pub use scalar::Scalar;
