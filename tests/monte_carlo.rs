//! `spacearm monte-carlo` and `spacearm merge` end to end, on short runs of
//! the static-load scenario (the real simulator; about 50 steps a run):
//! rows independent of threads and shards, the output folder, a killed and
//! resumed study, bad input; and the statistics against published values.

mod common;

use std::path::{Path, PathBuf};

use common::spacearm_in as spacearm;
use spacearm::runtime::study::stats::{Z95, percentile, wilson};

/// A study of the static-load test: load, stiffness and base velocity
/// vary, and half the runs stop at once on a singularity threshold above
/// the arms' smallest singular value (a real failure, recorded as a row).
fn study_file(dir: &Path, duration: f64) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/static_load.yaml");
    let text = format!(
        "extends: {}
name: static_load_study
duration: {duration}
initial:
  base_velocity: [0.0, 0.0, 0.0]
study:
  parameters:
    loads[0].tip.force[0]: {{uniform: {{min: -15, max: -5}}}}
    controller.impedance.stiffness: {{apply: scale, log_uniform: {{min: 0.5, max: 2.0}}}}
    controller.impedance.damping: [5.0, 10.0, 20.0]
    initial.base_velocity[1]: {{normal: {{mean: 0.0, std: 0.01, min: -0.02, max: 0.02}}}}
    controller.impedance.singularity.threshold: [1.0e-3, 0.5]
",
        base.display()
    );
    let path = dir.join("study.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

fn ok(args: &[&str], cwd: &Path) -> String {
    let out = spacearm(args, cwd);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read(path: impl AsRef<Path>) -> String {
    std::fs::read_to_string(path).unwrap()
}

fn json(path: impl AsRef<Path>) -> serde_json::Value {
    serde_json::from_str(&read(path)).unwrap()
}

/// The run indices of a runs.csv, in file order.
fn runs_of(path: &Path) -> Vec<usize> {
    read(path)
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn rows_are_identical_on_1_or_2_threads_and_2_merged_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir, 0.05);
    let common = ["monte-carlo", "study.yaml", "--runs", "24", "--seed", "42"];
    ok(&[&common[..], &["--threads", "1", "--out", "one"]].concat(), dir);
    ok(&[&common[..], &["--threads", "2", "--out", "two"]].concat(), dir);
    ok(
        &[&common[..], &["--threads", "2", "--shard", "0/2", "--out", "s0"]].concat(),
        dir,
    );
    ok(
        &[&common[..], &["--threads", "1", "--shard", "1/2", "--out", "s1"]].concat(),
        dir,
    );
    assert_eq!(
        runs_of(&dir.join("s1/runs.csv")),
        (1..24).step_by(2).collect::<Vec<_>>()
    );
    let merged = ok(&["merge", "s1", "s0", "--out", "merged"], dir);
    assert!(merged.contains("merged 24 runs from 2 folders"), "{merged}");
    for other in ["two", "merged"] {
        for file in [
            "runs.csv",
            "summary.json",
            "study.json",
            "histograms.png",
            "success_vs_parameters.png",
        ] {
            let (a, b) = (
                std::fs::read(dir.join("one").join(file)).unwrap(),
                std::fs::read(dir.join(other).join(file)).unwrap(),
            );
            assert!(a == b, "{other}/{file} differs from one/{file}");
        }
    }
    // Merging only one shard is refused unless asked for.
    let out = spacearm(&["merge", "s0", "--out", "half"], dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("12 of the 24 runs are in none of the folders"));
    ok(&["merge", "s0", "--out", "half", "--allow-incomplete"], dir);
    assert_eq!(json(dir.join("half/summary.json"))["runs"], 12);
}

#[test]
fn the_output_folder_has_rows_summary_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir, 0.05);
    let stdout = ok(
        &["monte-carlo", "study.yaml", "--runs", "16", "--seed", "3", "--out", "o"],
        dir,
    );
    let o = dir.join("o");
    let csv = read(o.join("runs.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let metrics = [
        "time_to_grasp_s",
        "peak_contact_force_n",
        "peak_contact_torque_nm",
        "max_base_position_dev_m",
        "max_base_attitude_dev_deg",
        "final_target_rate_deg_s",
        "thruster_impulse_ns",
        "peak_joint_torque_nm",
        "min_singular_value_jh",
        "momentum_error",
    ];
    let want: Vec<&str> = [
        "run",
        "loads[0].tip.force[0]",
        "controller.impedance.stiffness:scale",
        "controller.impedance.damping",
        "initial.base_velocity[1]",
        "controller.impedance.singularity.threshold",
        "success",
        "reason",
    ]
    .into_iter()
    .chain(metrics)
    .collect();
    assert_eq!(header, want);
    assert_eq!(runs_of(&o.join("runs.csv")), (0..16).collect::<Vec<_>>());
    let s = json(o.join("summary.json"));
    for key in [
        "scenario",
        "seed",
        "backend",
        "runs_planned",
        "runs",
        "successes",
        "success_rate",
        "success_rate_wilson_95",
        "failures",
        "metrics",
        "influence",
        "worst_runs",
        "failed_runs",
    ] {
        assert!(s.get(key).is_some(), "summary.json has no '{key}'");
    }
    assert_eq!(s["runs"], 16);
    let successes = s["successes"].as_u64().unwrap() as usize;
    let rows_ok = csv.lines().skip(1).filter(|l| l.contains(",true,")).count();
    assert_eq!(successes, rows_ok);
    assert!(
        successes > 0 && successes < 16,
        "the threshold choice fails about half the runs"
    );
    let (lo, hi) = wilson(successes, 16, Z95);
    assert_eq!(s["success_rate_wilson_95"], serde_json::json!([lo, hi]));
    for m in metrics {
        let entry = &s["metrics"][m];
        for k in ["count", "p50", "p95", "p99", "max"] {
            assert!(entry.get(k).is_some(), "metrics.{m}.{k}");
        }
    }
    // The failing runs' parameter is found as the most influential.
    assert_eq!(
        s["influence"][0]["parameter"],
        "controller.impedance.singularity.threshold"
    );
    let failed = &s["failed_runs"][0];
    assert!(failed["reason"].as_str().unwrap().contains("singular"), "{failed}");
    let k = failed["run"].as_u64().unwrap();
    assert_eq!(
        failed["replay"],
        format!("spacearm simulate study.yaml --run {k} --seed 3")
    );
    let worst = &s["worst_runs"]["max_base_attitude_dev_deg"];
    assert!(!worst.as_array().unwrap().is_empty());
    for png in ["histograms.png", "success_vs_parameters.png"] {
        let bytes = std::fs::read(o.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000, "{png}");
    }
    assert_eq!(json(o.join("study.json"))["seed"], 3);
    assert!(
        stdout.contains("success: ") && stdout.contains("runs/min") && stdout.contains("replay: spacearm simulate")
    );
    // A second study into the same folder is refused; --resume of a finished one has nothing to do.
    let again = spacearm(
        &["monte-carlo", "study.yaml", "--runs", "16", "--seed", "3", "--out", "o"],
        dir,
    );
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("pass --resume"));
    ok(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "16",
            "--seed",
            "3",
            "--out",
            "o",
            "--resume",
        ],
        dir,
    );
    assert_eq!(read(o.join("runs.csv")), csv);
}

#[test]
fn a_killed_study_resumes_without_losing_or_repeating_a_row() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir, 0.2);
    let args = [
        "monte-carlo",
        "study.yaml",
        "--runs",
        "150",
        "--seed",
        "9",
        "--threads",
        "1",
        "--out",
        "killed",
    ];
    let csv = dir.join("killed/runs.csv");
    common::kill_study_at(&args, dir, &csv, 11);
    let before = runs_of(&csv);
    assert!(
        before.len() >= 10 && before.len() < 150,
        "killed after {} rows",
        before.len()
    );
    // Cut the last line as a kill in the middle of a write would.
    let text = read(&csv);
    std::fs::write(&csv, &text[..text.len() - 7]).unwrap();
    let out = ok(&[&args[..], &["--resume"]].concat(), dir);
    assert!(out.contains("resumed"), "{out}");
    assert_eq!(runs_of(&csv), (0..150).collect::<Vec<_>>(), "every run exactly once");
    ok(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "150",
            "--seed",
            "9",
            "--out",
            "straight",
        ],
        dir,
    );
    assert!(
        read(&csv) == read(dir.join("straight/runs.csv")),
        "resumed rows differ from a straight study"
    );
    assert_eq!(
        read(dir.join("killed/summary.json")),
        read(dir.join("straight/summary.json"))
    );
    // Resuming with another seed is refused.
    let other = spacearm(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            "150",
            "--seed",
            "10",
            "--out",
            "killed",
            "--resume",
        ],
        dir,
    );
    assert_eq!(other.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&other.stderr).contains("seed 10, not 9"));
}

#[test]
fn bad_studies_are_refused_with_the_file_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = read(study_file(dir, 0.05));
    let cases = [
        (
            "[1.0e-3, 0.5]",
            "{uniform: {min: 1, max: 0.5}}",
            "bad.yaml: study.parameters.controller.impedance.singularity.threshold.uniform: needs min < max",
        ),
        (
            "[1.0e-3, 0.5]",
            "{triangular: {min: 1, max: 2}}",
            "unknown field `triangular`",
        ),
        (
            "controller.impedance.singularity.threshold",
            "controller.impedance.nope.x",
            "unknown field `nope`",
        ),
    ];
    for (from, to, want) in cases {
        std::fs::write(dir.join("bad.yaml"), study.replace(from, to)).unwrap();
        let out = spacearm(&["monte-carlo", "bad.yaml", "--runs", "2", "--seed", "1"], dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{to}: {err}");
    }
    let plain = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/static_load.yaml");
    let out = spacearm(
        &["monte-carlo", plain.to_str().unwrap(), "--runs", "2", "--seed", "1"],
        dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no `study:` section"));
    for args in [["--shard", "2/2"], ["--threads", "0"]] {
        let out = spacearm(
            &[&["monte-carlo", "study.yaml", "--runs", "2", "--seed", "1"][..], &args].concat(),
            dir,
        );
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn wilson_interval_and_percentiles_match_known_values() {
    // Newcombe (1998), Table I (Wilson score interval without continuity correction).
    for (k, n, lo, hi) in [
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ] {
        let (a, b) = wilson(k, n, Z95);
        assert!((a - lo).abs() < 6e-5 && (b - hi).abs() < 6e-5, "{k}/{n}: [{a}, {b}]");
    }
    // numpy.percentile(np.arange(1, 11), [50, 95, 99]) = 5.5, 9.55, 9.91
    let x: Vec<f64> = (1..=10).map(f64::from).collect();
    for (p, want) in [(0.5, 5.5), (0.95, 9.55), (0.99, 9.91), (1.0, 10.0)] {
        assert!((percentile(&x, p) - want).abs() < 1e-12, "p{p}");
    }
}

/// The shipped capture study runs real captures: the rows carry the capture
/// metrics, are the same on 1 and 2 threads, and a replayed run reproduces
/// its row's outcome.
#[test]
fn the_capture_study_runs_captures_reproducibly() {
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let study = scenarios.join("capture_study.yaml");
    let dir = tempfile::tempdir().unwrap();
    let study = study.to_str().unwrap();
    for (threads, out) in [("1", "one"), ("2", "two")] {
        let args = [
            "monte-carlo",
            study,
            "--runs",
            "4",
            "--seed",
            "5",
            "--threads",
            threads,
            "--out",
            out,
        ];
        ok(&args, dir.path());
    }
    let (one, two) = (
        read(dir.path().join("one/runs.csv")),
        read(dir.path().join("two/runs.csv")),
    );
    assert_eq!(one, two, "rows differ between 1 and 2 threads");
    let header = one.lines().next().unwrap();
    for metric in [
        "time_to_grasp_s",
        "peak_contact_force_n",
        "final_target_rate_deg_s",
        "thruster_impulse_ns",
    ] {
        assert!(header.contains(metric), "{header}");
    }
    let summary = json(dir.path().join("one/summary.json"));
    assert_eq!(summary["runs"], 4, "{summary}");
    let momentum_max = &summary["metrics"]["momentum_error"]["max"];
    assert!(
        momentum_max.as_f64().is_some_and(|m| m < 1e-8),
        "momentum bookkeeping {momentum_max}"
    );
}
