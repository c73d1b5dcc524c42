//! `spacearm urdf`: export a description as URDF.

use std::path::PathBuf;

use super::{CliError, load_robot, write_output};

/// Export a robot description as URDF, to open it in other tools (the base
/// is the root link; add a floating joint there if the tool needs one).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Robot description: YAML (SPEC section 2), or a URDF imported with the options of its companion file NAME.import (docs/urdf.md).
    robot: PathBuf,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let desc = load_robot(&args.robot)?;
    write_output(&crate::urdf::to_urdf(&desc), args.output.as_ref())
}
