//! Bad and hostile input, by class (issue 12): sizes that would allocate
//! without bound, deeply nested files, concurrent writers of one study
//! folder, a study resumed after its robot changed, rows that are not the
//! study's, and unreadable input; each is refused with one line and exit 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_spacearm");

fn spacearm(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN).args(args).current_dir(cwd).output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit 2 with one line of stderr containing `want`.
fn refused(out: &Output, want: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(want), "want '{want}' in: {err}");
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The static-load scenario on a copy of its robot (`robot.yaml`) in `dir`,
/// and a study of it with `duration` and one varied load.
fn study_with_local_robot(dir: &Path, duration: f64) -> PathBuf {
    let robot = std::fs::read_to_string(workspace().join("robots/two_arm_6dof.yaml")).unwrap();
    std::fs::write(dir.join("robot.yaml"), robot).unwrap();
    let scenario = std::fs::read_to_string(workspace().join("scenarios/static_load.yaml"))
        .unwrap()
        .replace("../robots/two_arm_6dof.yaml", "robot.yaml");
    std::fs::write(dir.join("base.yaml"), scenario).unwrap();
    let study = format!(
        "extends: base.yaml\nname: reliability_study\nduration: {duration}\nstudy:\n  parameters:\n    loads[0].tip.force[0]: {{uniform: {{min: -15, max: -5}}}}\n"
    );
    let path = dir.join("study.yaml");
    std::fs::write(&path, study).unwrap();
    path
}

#[test]
fn sizes_that_would_allocate_without_bound_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    let out = spacearm(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "18446744073709551615",
            "--seed",
            "1",
        ],
        dir,
    );
    refused(&out, "more than the 10000000 runs");
    for duration in ["1e9", "1e20"] {
        let text = std::fs::read_to_string(dir.join("base.yaml")).unwrap().replacen(
            "duration:",
            &format!("duration: {duration}\n_old_duration:"),
            1,
        );
        // Keep the file valid YAML with the new duration only.
        let text = text
            .lines()
            .filter(|l| !l.starts_with("_old_duration"))
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(dir.join("long.yaml"), text).unwrap();
        let start = Instant::now();
        let out = spacearm(&["simulate", "long.yaml", "--out", "o"], dir);
        refused(&out, "integrator steps, more than the");
        assert!(start.elapsed() < Duration::from_secs(10));
    }
}

#[test]
fn deeply_nested_files_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let text = format!("name: x\nbase: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    for (file, command) in [("r.yaml", "check"), ("s.yaml", "simulate")] {
        std::fs::write(dir.join(file), &text).unwrap();
        let start = Instant::now();
        let out = spacearm(&[command, file], dir);
        refused(&out, &format!("{file}:2:71: collections nested more than 64 deep"));
        assert!(start.elapsed() < Duration::from_secs(5));
    }
}

#[test]
fn a_description_with_a_byte_order_mark_is_accepted() {
    let tmp = tempfile::tempdir().unwrap();
    let mut text = vec![0xef, 0xbb, 0xbf];
    text.extend(std::fs::read(workspace().join("robots/one_arm_6dof.yaml")).unwrap());
    std::fs::write(tmp.path().join("bom.yaml"), text).unwrap();
    let out = spacearm(&["check", "bom.yaml"], tmp.path());
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_second_writer_of_a_study_folder_is_refused_while_the_first_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // About 0.1 s a run: the first writer is still at work when the second comes.
    study_with_local_robot(dir, 10.0);
    let args = [
        "monte-carlo",
        "study.yaml",
        "--runs",
        "12",
        "--seed",
        "2",
        "--threads",
        "1",
        "--out",
        "o",
    ];
    let mut first = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir.join("o/study.json").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the first study never started"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = spacearm(&[&args[..], &["--resume"]].concat(), dir);
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first study ended before the second started"
    );
    assert!(first.wait().unwrap().success());
    refused(&second, "is being written by another spacearm");
    // The lock is released with the first process; the rows are unique.
    let again = spacearm(&[&args[..], &["--resume"]].concat(), dir);
    assert!(again.status.success(), "{}", stderr(&again));
    let runs = std::fs::read_to_string(dir.join("o/runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 13, "{runs}");
}

#[test]
fn resuming_after_the_robot_changed_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    let args = [
        "monte-carlo",
        "study.yaml",
        "--runs",
        "2",
        "--seed",
        "2",
        "--backend",
        "generic",
        "--out",
        "o",
    ];
    assert!(spacearm(&args, dir).status.success());
    let robot = std::fs::read_to_string(dir.join("robot.yaml"))
        .unwrap()
        .replacen("mass: 400.0", "mass: 4000.0", 1);
    std::fs::write(dir.join("robot.yaml"), robot).unwrap();
    let out = spacearm(&[&args[..], &["--resume"]].concat(), dir);
    refused(&out, "holds another study (scenario and study digest");
}

#[test]
fn merge_refuses_rows_that_are_not_the_study_s() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    let args = ["monte-carlo", "study.yaml", "--runs", "6", "--seed", "2", "--out", "o"];
    assert!(spacearm(&args, dir).status.success());
    let runs = std::fs::read_to_string(dir.join("o/runs.csv")).unwrap();
    let last = runs.lines().last().unwrap();
    let forged = format!("{runs}99{}\n", &last[last.find(',').unwrap()..]);
    std::fs::write(dir.join("o/runs.csv"), forged).unwrap();
    let out = spacearm(&["merge", "o", "--out", "m"], dir);
    refused(&out, "run 99 is not one of the runs of its study.json (6 runs)");
}

#[test]
fn unreadable_input_exits_2_everywhere() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir(dir.join("empty")).unwrap();
    refused(
        &spacearm(&["monte-carlo", "missing.yaml", "--runs", "2", "--seed", "1"], dir),
        "missing.yaml: cannot read the file",
    );
    refused(
        &spacearm(&["merge", "missing", "--out", "m"], dir),
        "missing/study.json: cannot read",
    );
    refused(
        &spacearm(&["merge", "empty", "--out", "m"], dir),
        "empty/study.json: cannot read",
    );
    refused(&spacearm(&["check", "missing.yaml"], dir), "missing.yaml");
    refused(&spacearm(&["simulate", "missing.yaml"], dir), "missing.yaml");
}
