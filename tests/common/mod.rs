//! Helpers shared by the command-line tests (each test file uses some).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// `spacearm simulate <args>`, run from the workspace root.
pub fn simulate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .arg("simulate")
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the binary runs")
}

/// `spacearm <args>`, run from `cwd`.
pub fn spacearm_in(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}
