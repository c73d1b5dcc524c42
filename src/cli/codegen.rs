//! `spacearm codegen`: print the generated Rust of any description.

use std::path::PathBuf;

use super::{CliError, load_robot, write_output};

/// Print the unrolled, specialised Rust generated for a robot description,
/// with a header of operation counts per function.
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
    let source = args.robot.display().to_string();
    let text = spacearm_codegen::render(&desc, &source)
        .map_err(|e| CliError::Failure(format!("generated code does not parse: {e}")))?;
    write_output(&text, args.output.as_ref())
}
