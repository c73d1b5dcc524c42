//! Bad and hostile input, by class (issue 12): sizes that would allocate
//! without bound, deeply nested files, concurrent writers of one study
//! folder, a study resumed after its robot changed, rows that are not the
//! study's, and unreadable input; each is refused with one line and exit 2.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

use common::{spacearm_in as spacearm, workspace};

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit 2 with one line of stderr containing `want`.
fn refused(out: &Output, want: &str) {
    let mut err = stderr(out);
    if err.len() > 2000 {
        // Keep a failing assertion readable.
        err = format!(
            "{}... ({} bytes of stderr)",
            &err[..err.floor_char_boundary(2000)],
            err.len()
        );
    }
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(want), "want '{want}' in: {err}");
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
    let mut first = common::spawn_in(&args, dir);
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

/// A folder written by a spacearm whose runs drew other random numbers
/// (before `random_streams`: the sensor noise by Box-Muller) is another
/// study: a resume would mix two noise streams in one `runs.csv`.
#[test]
fn resuming_a_folder_of_other_random_streams_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    let args = ["monte-carlo", "study.yaml", "--runs", "2", "--seed", "2", "--out", "o"];
    assert!(spacearm(&args, dir).status.success());
    let meta = dir.join("o/study.json");
    let text = std::fs::read_to_string(&meta).unwrap();
    assert!(text.contains("\"random_streams\": 1,"), "{text}");
    std::fs::write(&meta, text.replacen("\"random_streams\": 1,", "", 1)).unwrap();
    let out = spacearm(&[&args[..], &["--resume"]].concat(), dir);
    refused(
        &out,
        "holds another study (random streams 1, not 0: written by another version of spacearm",
    );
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

#[test]
fn numbers_that_cannot_be_computed_are_errors_not_null_or_inf() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let robot = workspace().join("robots/one_arm_6dof.yaml");
    let out = spacearm(
        &[
            "dynamics",
            robot.to_str().unwrap(),
            "--q",
            "0,0,0,0,0,0",
            "--eta",
            "1e200,0,0,0,0,0,1e200,0,0,0,0,0",
        ],
        dir,
    );
    refused(&out, "bias[0] is not finite at this state");
    study_with_local_robot(dir, 0.01);
    let base = std::fs::read_to_string(dir.join("base.yaml")).unwrap();
    std::fs::write(
        dir.join("far.yaml"),
        base.replacen("initial:", "initial:\n  base_position: [1.0e300, 0.0, 0.0]", 1),
    )
    .unwrap();
    refused(
        &spacearm(&["simulate", "far.yaml"], dir),
        "far.yaml: initial.base_position[0]: must be within +-1e9",
    );
    for (dist, want) in [
        (
            "{uniform: {min: -1.0e308, max: 1.0e308}}",
            "the span max - min of [-1e308, 1e308] overflows",
        ),
        (
            "{normal: {mean: 0, std: 1.0e308}}",
            "1e308 is so large that draws around the mean 0.0 overflow",
        ),
    ] {
        std::fs::write(
            dir.join("wide.yaml"),
            format!("extends: base.yaml\nname: wide\nduration: 0.01\nstudy:\n  parameters:\n    loads[0].tip.force[0]: {dist}\n"),
        )
        .unwrap();
        refused(
            &spacearm(&["monte-carlo", "wide.yaml", "--runs", "2", "--seed", "1"], dir),
            want,
        );
    }
}

#[test]
fn messages_stay_one_line_and_say_it_once() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    // A corrupted runs.csv header.
    let args = ["monte-carlo", "study.yaml", "--runs", "3", "--seed", "1", "--out", "o"];
    assert!(spacearm(&args, dir).status.success());
    let runs = std::fs::read_to_string(dir.join("o/runs.csv")).unwrap();
    let body = runs.split_once('\n').unwrap().1;
    std::fs::write(dir.join("o/runs.csv"), format!("run,broken header\n{body}")).unwrap();
    refused(
        &spacearm(&[&args[..], &["--resume"]].concat(), dir),
        "column 2 is 'broken header', the study's is 'loads[0].tip.force[0]'",
    );
    // An empty shard.
    refused(
        &spacearm(
            &[
                "monte-carlo",
                "study.yaml",
                "--runs",
                "3",
                "--seed",
                "1",
                "--shard",
                "5/8",
            ],
            dir,
        ),
        "shard 5/8 of a study of 3 runs holds no run",
    );
    // A huge name is not echoed whole.
    let robot = std::fs::read_to_string(dir.join("robot.yaml")).unwrap();
    let long = "x".repeat(100_000);
    std::fs::write(
        dir.join("long.yaml"),
        robot.replacen("name: two_arm_6dof", &format!("name: {long}-"), 1),
    )
    .unwrap();
    let out = spacearm(&["check", "long.yaml"], dir);
    refused(&out, "(100001 bytes)");
    assert!(stderr(&out).len() < 300, "{}", stderr(&out));
    // A run that stops says so once (here a singularity stop under a huge load).
    std::fs::write(
        dir.join("wild.yaml"),
        "extends: base.yaml\nname: wild\nduration: 0.01\nstudy:\n  parameters:\n    loads[0].tip.force[0]: {fixed: 1.0e9}\n",
    )
    .unwrap();
    let out = spacearm(
        &["simulate", "wild.yaml", "--run", "0", "--seed", "1", "--out", "w"],
        dir,
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.matches("the run stopped").count(), 1, "{err}");
}

#[test]
fn a_run_past_its_limits_is_a_failed_row_and_the_study_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 1.0);
    let text = std::fs::read_to_string(dir.join("study.yaml")).unwrap();
    std::fs::write(
        dir.join("limited.yaml"),
        text.replace("study:\n", "study:\n  limits: {steps: 5}\n"),
    )
    .unwrap();
    let out = spacearm(
        &[
            "monte-carlo",
            "limited.yaml",
            "--runs",
            "3",
            "--seed",
            "1",
            "--out",
            "s",
        ],
        dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let runs = std::fs::read_to_string(dir.join("s/runs.csv")).unwrap();
    assert_eq!(
        runs.matches("timeout: t = 0.005 s: the run passed its limit of 5 steps")
            .count(),
        3,
        "{runs}"
    );
    // The command line overrides the file: a wall-time limit far below a run's length.
    let out = spacearm(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "2",
            "--seed",
            "1",
            "--run-timeout",
            "1e-6",
            "--out",
            "w",
        ],
        dir,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let runs = std::fs::read_to_string(dir.join("w/runs.csv")).unwrap();
    assert_eq!(runs.matches("s of wall time").count(), 2, "{runs}");
    let out = spacearm(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "2",
            "--seed",
            "1",
            "--max-steps",
            "0",
        ],
        dir,
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn errors_in_a_study_that_extends_point_at_the_line_the_user_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_with_local_robot(dir, 0.01);
    let study = "extends: base.yaml\nname: typo_study\ncontroller:\n  impedance:\n    dampin: 3.0\nstudy:\n  parameters:\n    loads[0].tip.force[0]: {uniform: {min: -15, max: -5}}\n";
    std::fs::write(dir.join("typo.yaml"), study).unwrap();
    refused(
        &spacearm(&["monte-carlo", "typo.yaml", "--runs", "2", "--seed", "1"], dir),
        "typo.yaml:5:5: controller.impedance: unknown field `dampin`",
    );
    refused(
        &spacearm(&["simulate", "typo.yaml", "--run", "0", "--seed", "1"], dir),
        "typo.yaml:5:5: controller.impedance: unknown field `dampin`",
    );
    // A key of the extended file is found there.
    let base = std::fs::read_to_string(dir.join("base.yaml")).unwrap();
    let line = base.lines().position(|l| l.starts_with("duration:")).unwrap() + 1;
    std::fs::write(
        dir.join("base.yaml"),
        base.replacen("duration:", "duration: abc\n_was:", 1),
    )
    .unwrap();
    std::fs::write(dir.join("plain.yaml"), "extends: base.yaml\nname: plain\nstudy:\n  parameters:\n    loads[0].tip.force[0]: {uniform: {min: -15, max: -5}}\n").unwrap();
    refused(
        &spacearm(&["monte-carlo", "plain.yaml", "--runs", "2", "--seed", "1"], dir),
        &format!("base.yaml:{line}:1: duration: invalid type"),
    );
}
