//! Helpers shared by the command-line tests (each test file uses some).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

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

/// `spacearm <args>` started in `cwd` in the background, its output discarded.
pub fn spawn_in(args: &[&str], cwd: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts")
}

/// Starts the study `spacearm <args>` in `cwd` and kills it once `csv` (its
/// runs.csv) has `lines` lines, the header included; panics if it ends first
/// or has written nothing after a minute.
pub fn kill_study_at(args: &[&str], cwd: &Path, csv: &Path, lines: usize) {
    let mut child = spawn_in(args, cwd);
    let start = Instant::now();
    let count = || std::fs::read_to_string(csv).map_or(0, |t| t.lines().count());
    while count() < lines {
        assert!(start.elapsed() < Duration::from_secs(60), "no rows after a minute");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the study ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}
