//! URDF export and import.
//!
//! [`to_urdf`] writes a description as URDF (the base is the root link, each
//! arm link a link on a revolute joint about its z axis, each tip a massless
//! link on a fixed joint); [`import`] (in the core crate, so that
//! `generated/build.rs` reads `robots/*.urdf` too) reads a URDF written by anyone into a
//! description, merging fixed links and mapping joint axes exactly. The two
//! round-trip: importing an export gives back the same description.

mod export;

pub use export::to_urdf;
pub use spacearm_runtime::description::urdf::{ImportError, ImportOptions, Imported, import, import_file};
