//! Command-line interface (SPEC section 6). Every command exits with 0 on
//! success, 2 on bad input (with one clear line naming what is wrong) and 1
//! on any other failure.

mod check;
mod codegen;
mod dynamics;
mod import;
mod merge;
pub mod monte_carlo;
pub mod simulate;
mod urdf;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub use dynamics::{json_at, json_of};

use clap::{Parser, Subcommand};
use spacearm_runtime::RobotDescription;

/// Dynamics, impedance control and capture simulation of multi-arm
/// free-flying space robots, with code generated for each arm layout.
#[derive(Debug, Parser)]
#[command(name = "spacearm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Check(check::Args),
    Dynamics(dynamics::Args),
    Codegen(codegen::Args),
    Urdf(urdf::Args),
    Import(import::Args),
    Simulate(simulate::Args),
    MonteCarlo(monte_carlo::Args),
    Merge(merge::Args),
}

/// A failed command: bad input (exit 2) or another failure (exit 1).
#[derive(Debug)]
pub enum CliError {
    Input(String),
    Failure(String),
}

impl CliError {
    fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Input(_) => ExitCode::from(2),
            CliError::Failure(_) => ExitCode::from(1),
        }
    }
}

/// Parses the command line, runs the command and reports any error.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(a) => check::run(a),
        Command::Dynamics(a) => dynamics::run(a),
        Command::Codegen(a) => codegen::run(a),
        Command::Urdf(a) => urdf::run(a),
        Command::Import(a) => import::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::MonteCarlo(a) => monte_carlo::run(a),
        Command::Merge(a) => merge::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (CliError::Input(m) | CliError::Failure(m)) = &e;
            eprintln!("error: {m}");
            e.exit_code()
        }
    }
}

/// Reads and validates a robot description; errors are bad input.
fn load_robot(path: &Path) -> Result<RobotDescription, CliError> {
    RobotDescription::from_file(path).map_err(|e| CliError::Input(e.to_string()))
}

/// Writes `text` to `out`, or to standard output.
fn write_output(text: &str, out: Option<&PathBuf>) -> Result<(), CliError> {
    match out {
        Some(path) => std::fs::write(path, text).map_err(|e| CliError::Failure(format!("{}: {e}", path.display()))),
        None => {
            use std::io::Write;
            match std::io::stdout().lock().write_all(text.as_bytes()) {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Failure(format!("stdout: {e}"))),
                _ => Ok(()),
            }
        }
    }
}
