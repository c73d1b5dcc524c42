//! `spacearm monte-carlo --lanes`: captures of a study in lockstep on SIMD
//! lanes give the rows and retained histories of the scalar path byte for
//! byte, at 4 and 8 lanes, on 1 and 2 threads, for a shard and for a
//! resumed study. The study's captures are short (0.2 or 0.4 s) and some
//! stop at once (a singularity threshold above the arms' smallest singular
//! value), so lanes end at different times and take the next runs (refill),
//! and with 7 runs some lanes stay empty. Half run their controller at
//! 500 Hz, so that some recorded stages (the momentum, from M) are not
//! controller evaluations. An error writing a row stops a lockstep study
//! as it stops one at one lane: the runs under way end and are handed over.
//! A lane whose M is not positive definite fails its own run, as the
//! scalar path does, and leaves the rows of the other lanes' runs as they
//! are; so does a run whose state becomes non-finite.

mod common;

use std::path::{Path, PathBuf};

use common::spacearm_in as spacearm;

/// A short capture study; with `retain`, it keeps two signals at 20 Hz.
fn study_file(dir: &Path, retain: bool) -> PathBuf {
    let base = common::workspace().join("scenarios/capture.yaml");
    let retain = if retain {
        "  retain:\n    signals: [target_rate_deg_s, tip1_force_n, l_z]\n    every_s: 0.05\n    runs: all\n"
    } else {
        ""
    };
    let text = format!(
        "extends: {}
name: lockstep_study
duration: 0.4
study:
  parameters:
    duration: [0.2, 0.4]
    target.spin_rate_deg_s: {{uniform: {{min: 2.0, max: 10.0}}}}
    controller.impedance.stiffness: {{apply: scale, log_uniform: {{min: 0.5, max: 2.0}}}}
    controller.impedance.singularity.threshold: [1.0e-3, 1.0e-3, 0.5]
    controller.impedance.rate: [1000, 500]
{retain}",
        base.display()
    );
    let path = dir.join(if retain.is_empty() { "plain.yaml" } else { "study.yaml" });
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `spacearm monte-carlo` with `args`, asserting it succeeds.
fn study(dir: &Path, args: &[&str]) {
    let mut all = vec!["monte-carlo"];
    all.extend_from_slice(args);
    let out = spacearm(&all, dir);
    assert!(
        out.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn bytes(path: PathBuf) -> Vec<u8> {
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn rows_and_histories_are_the_same_bytes_at_1_4_and_8_lanes_on_1_and_2_threads() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let file = study_file(dir, true);
    let file = file.to_str().unwrap();
    let common = ["--runs", "7", "--seed", "3"];
    study(
        dir,
        &[
            &[file][..],
            &common,
            &["--lanes", "1", "--threads", "1", "--out", "scalar"],
        ]
        .concat(),
    );
    let rows = String::from_utf8(bytes(dir.join("scalar/runs.csv"))).unwrap();
    assert!(rows.contains("nearly singular"), "no run stops early:\n{rows}");
    assert!(
        rows.contains(",0.2,") && rows.contains(",0.4,"),
        "one duration only:\n{rows}"
    );
    for lanes in ["4", "8"] {
        for threads in ["1", "2"] {
            let out = format!("l{lanes}_t{threads}");
            study(
                dir,
                &[
                    &[file][..],
                    &common,
                    &["--lanes", lanes, "--threads", threads, "--out", &out],
                ]
                .concat(),
            );
            for name in ["runs.csv", "retained.parquet"] {
                assert!(
                    bytes(dir.join("scalar").join(name)) == bytes(dir.join(&out).join(name)),
                    "{name} differs at {lanes} lanes on {threads} threads"
                );
            }
        }
    }
    for lanes in ["1", "4"] {
        let out = format!("shard_l{lanes}");
        study(
            dir,
            &[
                &[file][..],
                &common,
                &["--lanes", lanes, "--shard", "1/2", "--out", &out],
            ]
            .concat(),
        );
    }
    assert!(
        bytes(dir.join("shard_l1/runs.csv")) == bytes(dir.join("shard_l4/runs.csv")),
        "the shard's rows differ at 4 lanes"
    );
}

/// Lanes whose controllers take the tail on lanes (Jh* square, no damping)
/// and lanes that damp it (a threshold above the arms' smallest singular
/// value, `action: damped`: their controllers solve it themselves) in one
/// study give the scalar path's rows.
#[test]
fn damped_and_exact_lanes_in_one_study_give_the_scalar_rows() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let file = capture_study_file(
        dir,
        "lockstep_damped",
        "duration: 0.3
controller:
  impedance:
    singularity: {threshold: 1.0e-3, action: damped, damping: 0.05}
study:
  parameters:
    target.spin_rate_deg_s: {uniform: {min: 2.0, max: 10.0}}
    controller.impedance.singularity.threshold: [1.0e-3, 0.5]
",
    );
    let common = ["--runs", "6", "--seed", "5"];
    let rows = scalar_rows(dir, &file, &common);
    let sigma = rows
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "min_singular_value_jh");
    let sigma = sigma.expect("a sigma_min column");
    let damped = rows.lines().skip(1).filter(|row| {
        let cols: Vec<&str> = row.split(',').collect();
        cols.contains(&"0.5") && cols[sigma].parse::<f64>().is_ok_and(|s| s < 0.5)
    });
    assert!(damped.count() > 0, "no run was damped:\n{rows}");
    assert!(!rows.contains("nearly singular"), "a damped run stopped:\n{rows}");
    assert_scalar_rows_at_4_and_8_lanes(dir, &file, &common);
}

/// Runs whose state becomes non-finite (stiffnesses far beyond what the
/// 1-ms RK4 step resolves) stop on lanes where and as they stop alone: at
/// a stage's point (the lanes check the robot's states they integrate), at
/// a step's end, or in the controller, beside runs that go on.
#[test]
fn runs_that_diverge_on_lanes_stop_with_the_scalar_rows() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let parameters = "duration: 0.2
study:
  parameters:
    controller.impedance.stiffness: [100.0, 1.0e9, 100.0, 1.0e12, 1.0e7]
";
    let file = capture_study_file(dir, "lockstep_diverging", parameters);
    let common = ["--runs", "7", "--seed", "1"];
    let rows = scalar_rows(dir, &file, &common);
    let diverged = rows.matches("the state became non-finite").count();
    assert!(diverged >= 2, "fewer than two runs diverged:\n{rows}");
    assert!(
        rows.contains("0.0035 s: the state"),
        "no run stopped inside a step:\n{rows}"
    );
    assert_scalar_rows_at_4_and_8_lanes(dir, &file, &common);
}

/// Captures whose hands close (at different times on different lanes)
/// hold the target through the contact evaluated on lanes: their rows
/// (time to grasp, peak contact wrenches, the target's final rate) are the
/// scalar path's.
#[test]
fn captures_whose_hands_close_on_lanes_give_the_scalar_rows() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let parameters = "duration: 1.2
study:
  parameters:
    target.spin_rate_deg_s: {uniform: {min: 2.0, max: 6.0}}
    target.velocity[0]: [0.0, 0.01, -0.01]
";
    let file = capture_study_file(dir, "lockstep_grasp", parameters);
    let common = ["--runs", "6", "--seed", "2"];
    let rows = scalar_rows(dir, &file, &common);
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let grasp = header.iter().position(|c| *c == "time_to_grasp_s");
    let grasp = grasp.expect("a time_to_grasp_s column");
    let times: Vec<&str> = rows.lines().skip(1).map(|r| r.split(',').nth(grasp).unwrap()).collect();
    let grasped = times.iter().filter(|t| !t.is_empty()).count();
    assert!(grasped >= 4, "fewer than four runs grasped the target:\n{rows}");
    let distinct: std::collections::BTreeSet<_> = times.iter().collect();
    assert!(
        distinct.len() >= 3,
        "the hands closed at the same time in every run:\n{rows}"
    );
    assert_scalar_rows_at_4_and_8_lanes(dir, &file, &common);
}

/// A study named `name` that extends `scenarios/capture.yaml` with `rest`.
fn capture_study_file(dir: &Path, name: &str, rest: &str) -> String {
    let base = common::workspace().join("scenarios/capture.yaml");
    let file = dir.join(format!("{name}.yaml"));
    let text = format!("extends: {}\nname: {name}\n{rest}", base.display());
    std::fs::write(&file, text).unwrap();
    file.to_str().unwrap().to_owned()
}

/// The rows of the study `file` run with `args` at one lane (into `scalar/`).
fn scalar_rows(dir: &Path, file: &str, args: &[&str]) -> String {
    study(dir, &[&[file][..], args, &["--lanes", "1", "--out", "scalar"]].concat());
    String::from_utf8(bytes(dir.join("scalar/runs.csv"))).unwrap()
}

/// The study `file` run with `args` at 4 and 8 lanes gives the rows of `scalar/`.
fn assert_scalar_rows_at_4_and_8_lanes(dir: &Path, file: &str, args: &[&str]) {
    for lanes in ["4", "8"] {
        let out = format!("l{lanes}");
        study(dir, &[&[file][..], args, &["--lanes", lanes, "--out", &out]].concat());
        assert!(
            bytes(dir.join("scalar/runs.csv")) == bytes(dir.join(&out).join("runs.csv")),
            "runs.csv differs at {lanes} lanes"
        );
    }
}

#[test]
fn a_study_resumed_with_lanes_has_the_rows_of_one_scalar_run() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let file = study_file(dir, false);
    let file = file.to_str().unwrap();
    let common = ["--runs", "6", "--seed", "4"];
    study(
        dir,
        &[&[file][..], &common, &["--lanes", "1", "--out", "whole"]].concat(),
    );
    study(dir, &[&[file][..], &common, &["--lanes", "4", "--out", "cut"]].concat());
    let csv = dir.join("cut/runs.csv");
    let kept: Vec<String> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .take(3)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&csv, kept.concat()).unwrap();
    study(
        dir,
        &[&[file][..], &common, &["--lanes", "4", "--resume", "--out", "cut"]].concat(),
    );
    assert!(
        bytes(dir.join("whole/runs.csv")) == bytes(csv),
        "the resumed study's rows differ"
    );
}

#[test]
fn lane_counts_the_build_cannot_serve_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let file = study_file(dir, false);
    let file = file.to_str().unwrap();
    for (extra, says) in [
        (&["--lanes", "3"][..], "not a lane count"),
        (&["--lanes", "4", "--backend", "generic"][..], "--backend generated"),
    ] {
        let args = [
            &["monte-carlo", file, "--runs", "1", "--seed", "1", "--out", "o"][..],
            extra,
        ]
        .concat();
        let out = spacearm(&args, dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// The generated 4-lane functions of `two_arm_6dof`.
fn four_lanes() -> spacearm::runtime::study::LaneDynamics {
    let f = spacearm_generated::find_lanes::<4>("two_arm_6dof").expect("lane functions");
    spacearm::runtime::study::LaneDynamics::Four(spacearm::runtime::study::LaneKernels {
        stage: f.stage,
        solve: f.solve_mass_matrix,
        tip_bias: f.tip_bias_accelerations,
    })
}

/// A capture study of `name` in `dir`: capture.yaml for `duration` s with
/// the study `parameters` (YAML lines under `parameters:`).
fn capture_study(dir: &Path, name: &str, duration: f64, parameters: &str) -> spacearm::runtime::study::Study {
    let base = common::workspace().join("scenarios/capture.yaml");
    let text = format!(
        "extends: {}\nname: {name}\nduration: {duration}\nstudy:\n  parameters:\n{parameters}",
        base.display()
    );
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, text).unwrap();
    spacearm::runtime::study::Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The runner of `study` on the generated backend, and its row columns.
fn generated_runner(
    study: &spacearm::runtime::study::Study,
) -> (
    spacearm::runtime::study::scenario_runner::ScenarioRunner<'_>,
    spacearm::runtime::study::table::Columns,
) {
    use spacearm::runtime::study::RunCapture;
    let generated =
        |d: &_| spacearm::backend::dynamics(d, spacearm::backend::Backend::Generated).map_err(|e| e.to_string());
    let runner = spacearm::runtime::study::scenario_runner::ScenarioRunner::new(study, Box::new(generated))
        .unwrap_or_else(|e| panic!("{e}"));
    let columns = spacearm::runtime::study::table::Columns {
        parameters: study.columns(),
        metrics: runner.metric_names(),
    };
    (runner, columns)
}

#[test]
fn an_error_writing_a_row_stops_the_study_after_the_runs_under_way() {
    use spacearm::runtime::study::table::Row;
    use spacearm::runtime::study::{Lockstep, StudyError, execute_in_lanes};
    use std::sync::Mutex;

    let dir = tempfile::tempdir().unwrap();
    // Runs that start stepping (none ends at set-up), so that every lane
    // fills, of two lengths, so that some are under way when the first ends.
    let study = capture_study(
        dir.path(),
        "stop_study",
        0.05,
        "    duration: [0.02, 0.05]\n    target.spin_rate_deg_s: {uniform: {min: 2.0, max: 10.0}}\n",
    );
    let (runner, columns) = generated_runner(&study);
    // Every write fails ("a full disk"), after the row is seen.
    let seen = Mutex::new(Vec::new());
    let finished = |row: &Row, _: Option<&_>| {
        seen.lock().unwrap().push(row.run);
        Err(StudyError::Other("disk full".into()))
    };
    let workers = Lockstep {
        threads: 1,
        dynamics: four_lanes(),
    };
    let todo: Vec<usize> = (0..12).collect();
    let result = execute_in_lanes(&study, 3, &runner, &columns, &todo, workers, &finished);
    assert!(
        matches!(&result, Err(e) if e.to_string().contains("disk full")),
        "{result:?}"
    );
    // The thread's 4 lanes were filled before any run ended: those 4 runs
    // (of both lengths) end and are handed over; no run starts after the
    // first error.
    let mut seen = seen.into_inner().unwrap();
    seen.sort();
    assert_eq!(seen, [0, 1, 2, 3]);
}

/// The initial shoulder angle (rad) that marks the runs whose lane
/// [`stage_losing_definiteness`] reports not positive definite.
const MARKED_SHOULDER: f64 = 0.05;

/// The generated 4-lane stage, except that a lane at the marked initial
/// shoulder angle gets a negative pivot: a lane whose M is not positive
/// definite, beside lanes whose M is.
fn stage_losing_definiteness(
    q: &[spacearm_generated::lanes::Lanes<4>],
    eta: &[spacearm_generated::lanes::Lanes<4>],
    out: &mut spacearm_generated::lanes::LaneStage<4>,
) {
    let f = spacearm_generated::find_lanes::<4>("two_arm_6dof").expect("lane functions");
    (f.stage)(q, eta, out);
    let nv = out.c.len();
    for (lane, shoulder) in q[0].to_array().into_iter().enumerate() {
        if shoulder == MARKED_SHOULDER {
            out.factors[nv * nv - 1].set_lane(lane, -1.0);
        }
    }
}

#[test]
fn a_lane_whose_mass_matrix_is_not_positive_definite_fails_its_own_run_only() {
    use spacearm::runtime::study::table::Row;
    use spacearm::runtime::study::{LaneDynamics, LaneKernels, Lockstep, execute_in_lanes};
    use std::sync::Mutex;

    let dir = tempfile::tempdir().unwrap();
    // About a third of the runs (a random choice, the same draws for both
    // calls) start at the marked shoulder angle, exact at the first stage.
    let parameters = format!(
        "    initial.q.left[0]: [0.0, 0.0, {MARKED_SHOULDER}]\n    target.spin_rate_deg_s: {{uniform: {{min: 2.0, max: 10.0}}}}\n"
    );
    let study = capture_study(dir.path(), "definite_study", 0.02, &parameters);
    let (runner, columns) = generated_runner(&study);
    let todo: Vec<usize> = (0..9).collect();
    let rows = |dynamics: LaneDynamics| {
        let rows = Mutex::new(Vec::new());
        let finished = |row: &Row, _: Option<&_>| {
            rows.lock().unwrap().push(row.clone());
            Ok(())
        };
        let workers = Lockstep { threads: 1, dynamics };
        execute_in_lanes(&study, 3, &runner, &columns, &todo, workers, &finished).unwrap_or_else(|e| panic!("{e}"));
        let mut rows = rows.into_inner().unwrap();
        rows.sort_by_key(|r| r.run);
        rows
    };
    let healthy = rows(four_lanes());
    let LaneDynamics::Four(kernels) = four_lanes() else {
        unreachable!("four lanes")
    };
    let failing = rows(LaneDynamics::Four(LaneKernels {
        stage: stage_losing_definiteness,
        ..kernels
    }));
    assert_eq!(failing.len(), todo.len());
    let marked = |r: &Row| r.parameters[0] == MARKED_SHOULDER;
    assert!(healthy.iter().any(marked) && !healthy.iter().all(marked));
    for (h, f) in healthy.iter().zip(&failing) {
        assert!(
            !h.reason.contains("definiteness"),
            "run {} without the negative pivot: {h:?}",
            h.run
        );
        if marked(h) {
            assert!(
                !f.success
                    && f.reason
                        .contains("t = 0 s: the state diverged: the mass matrix lost positive definiteness"),
                "run {}, in a lane with a negative pivot: {f:?}",
                f.run
            );
        } else {
            assert_eq!(
                format!("{f:?}"),
                format!("{h:?}"),
                "run {}, beside a lane with a negative pivot",
                f.run
            );
        }
    }
}
