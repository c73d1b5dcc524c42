//! `study.retain` end to end: a retained history equals the same columns of
//! its run replayed alone (`spacearm simulate STUDY --run K --seed S`), bit
//! for bit at the retained steps; `retained.parquet` is byte-identical on 1
//! or 2 threads, for merged shards and after a kill and `--resume`; bad
//! `retain:` sections are refused with one line naming the field.

mod common;

use std::path::{Path, PathBuf};

use common::spacearm_in as spacearm;
use spacearm::runtime::study::retain::{file, norm3};

fn scenario(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    path.display().to_string()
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

fn read(path: impl AsRef<Path>) -> Vec<u8> {
    std::fs::read(path.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", path.as_ref().display()))
}

/// A short capture study (2 s: the grasp is at 0.7 s) retaining plain
/// columns and norms, 20 Hz.
fn capture_study(dir: &Path) -> PathBuf {
    let text = format!(
        "extends: {}
name: retained_capture
duration: 2.0
study:
  seed_path: sensors.force.noise_seed
  parameters:
    target.spin_rate_deg_s: {{uniform: {{min: 2.0, max: 8.0}}}}
    sensors.force.noise_std_nm: {{log_uniform: {{min: 0.0005, max: 0.05}}}}
  retain:
    signals: [target_rate_deg_s, base_attitude_error_deg, tip1_force_n, tip2_torque_nm,
              tip1_position_error_m, tip2_dx, tau_3, jh_min_singular_value]
    every_s: 0.05
    runs: all
",
        scenario("capture.yaml")
    );
    let path = dir.join("capture_study.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `timeseries.csv` as (header, rows of numbers; empty cells NaN).
fn timeseries(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = String::from_utf8(read(path)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| if c.is_empty() { f64::NAN } else { c.parse().unwrap() })
                .collect()
        })
        .collect();
    (header, rows)
}

/// A signal's value in a replayed row: the column, or the norm of three.
fn replayed(signal: &str, header: &[String], row: &[f64]) -> f64 {
    let col = |name: &str| header.iter().position(|h| h == name).map(|i| row[i]);
    if let Some(v) = col(signal) {
        return v;
    }
    let norm = |prefix: &str, parts: [&str; 3], degrees: bool| {
        let [a, b, c] = parts.map(|p| col(&format!("{prefix}{p}")).unwrap());
        norm3(a, b, c, degrees)
    };
    for (suffix, parts, degrees) in [
        ("_attitude_error_deg", ["_drx", "_dry", "_drz"], true),
        ("_position_error_m", ["_dx", "_dy", "_dz"], false),
        ("_force_n", ["_fx", "_fy", "_fz"], false),
        ("_torque_nm", ["_tx", "_ty", "_tz"], false),
    ] {
        if let Some(prefix) = signal.strip_suffix(suffix) {
            return norm(prefix, parts, degrees);
        }
    }
    panic!("no column for {signal}")
}

#[test]
fn a_retained_history_is_its_replayed_runs_columns_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let study = capture_study(dir);
    let study = study.to_str().unwrap();
    ok(
        &["monte-carlo", study, "--runs", "3", "--seed", "4", "--out", "mc"],
        dir,
    );
    let kept = file::read(&dir.join("mc/retained.parquet")).unwrap();
    assert_eq!(kept.runs.iter().map(|(k, _)| *k).collect::<Vec<_>>(), [0, 1, 2]);
    for (k, history) in &kept.runs {
        let out = format!("replay{k}");
        let replay = spacearm(
            &["simulate", study, "--run", &k.to_string(), "--seed", "4", "--out", &out],
            dir,
        );
        assert!(
            replay.status.code().is_some_and(|c| c <= 1),
            "replay of run {k} crashed"
        );
        let (header, rows) = timeseries(&dir.join(&out).join("timeseries.csv"));
        // Output period 5 ms, retained 50 ms: every 10th row, and the last.
        let mut want: Vec<usize> = (0..rows.len()).step_by(10).collect();
        if want.last() != Some(&(rows.len() - 1)) {
            want.push(rows.len() - 1);
        }
        assert_eq!(history.t.len(), want.len(), "run {k}: retained sample count");
        assert_eq!(history.t.len(), 41, "run {k}: 2 s at 20 Hz");
        for (i, &r) in want.iter().enumerate() {
            assert_eq!(history.t[i].to_bits(), rows[r][0].to_bits(), "run {k}, sample {i}: t");
            for (s, signal) in kept.signals.iter().enumerate() {
                let (got, replay) = (history.values[s][i], replayed(signal, &header, &rows[r]));
                assert_eq!(
                    got.to_bits(),
                    replay.to_bits(),
                    "run {k}, t = {}: {signal} retained {got:e}, replayed {replay:e}",
                    history.t[i]
                );
            }
        }
    }
    let force = kept.signals.iter().position(|s| s == "tip1_force_n").unwrap();
    assert!(
        kept.runs.iter().any(|(_, h)| h.values[force].iter().any(|f| *f > 1e-3)),
        "a grasp's contact force is retained"
    );
}

/// A study of the static-load test retaining `runs`: a third of the runs
/// stop at once on a singularity threshold (as in tests/monte_carlo.rs),
/// half of the others run past the step limit (failed after 100 steps).
fn static_study(dir: &Path, runs: &str) -> PathBuf {
    let text = format!(
        "extends: {}
name: retained_static
duration: 0.05
study:
  parameters:
    loads[0].tip.force[0]: {{uniform: {{min: -15, max: -5}}}}
    controller.impedance.stiffness: {{apply: scale, log_uniform: {{min: 0.5, max: 2.0}}}}
    controller.impedance.singularity.threshold: [1.0e-3, 0.5, 1.0e-3]
    duration: [0.05, 0.2]
  limits: {{steps: 100}}
  retain:
    signals: [tip1_dx, base_attitude_error_deg, tau_1]
    rate_hz: 200
    runs: {runs}
",
        scenario("static_load.yaml")
    );
    let path = dir.join("static_study.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn threads_shards_and_policies_give_the_same_retained_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    for (policy, kept) in [
        ("{worst: {n: 5, by: max_base_attitude_dev_deg}}", Some(5)),
        ("{sample: 7}", Some(7)),
        ("failed", None),
    ] {
        static_study(dir, policy);
        let mc = |out: &str, extra: &[&str]| {
            let args = [
                &[
                    "monte-carlo",
                    "static_study.yaml",
                    "--runs",
                    "40",
                    "--seed",
                    "3",
                    "--out",
                    out,
                ][..],
                extra,
            ]
            .concat();
            ok(&args, dir);
        };
        mc("one", &["--threads", "1"]);
        mc("two", &["--threads", "2"]);
        mc("s0", &["--shard", "0/2"]);
        mc("s1", &["--shard", "1/2"]);
        ok(&["merge", "s0", "s1", "--out", "merged"], dir);
        let one = read(dir.join("one/retained.parquet"));
        for other in ["two", "merged"] {
            assert!(
                read(dir.join(other).join("retained.parquet")) == one,
                "{policy}: {other}/retained.parquet differs from one thread's"
            );
        }
        let runs = file::read(&dir.join("one/retained.parquet")).unwrap().runs;
        let csv = String::from_utf8(read(dir.join("one/runs.csv"))).unwrap();
        // Runs that stop at their first step have no samples, hence no rows.
        let started = |l: &&str| !l.contains("t = 0 s");
        let failed = csv.lines().filter(|l| l.contains(",false,")).filter(started).count();
        match kept {
            Some(n) => assert!((1..=n).contains(&runs.len()), "{policy}: {} runs", runs.len()),
            None => assert_eq!(runs.len(), failed, "{policy}"),
        }
        assert!(failed > 0, "some runs fail after they start");
        assert!(runs.windows(2).all(|w| w[0].0 < w[1].0), "{policy}: runs in order");
        assert!(dir.join("one/envelopes.png").exists());
        for d in ["one", "two", "s0", "s1", "merged"] {
            std::fs::remove_dir_all(dir.join(d)).unwrap();
        }
    }
}

#[test]
fn a_killed_study_resumes_to_the_same_retained_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    static_study(dir, "all");
    let args = [
        "monte-carlo",
        "static_study.yaml",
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
    assert!(
        std::fs::read_to_string(&csv).unwrap().lines().count() < 151,
        "killed before the end"
    );
    assert!(!dir.join("killed/retained.parquet").exists());
    // A record cut by the kill, after the last complete one.
    let store = dir.join("killed/retained.store");
    let mut bytes = read(&store);
    bytes.extend(b"RUN1\x07\0\0\0\0\0\0\0\x05\0");
    std::fs::write(&store, bytes).unwrap();
    ok(&[&args[..], &["--resume"]].concat(), dir);
    ok(
        &[
            "monte-carlo",
            "static_study.yaml",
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
        read(dir.join("killed/retained.parquet")) == read(dir.join("straight/retained.parquet")),
        "the resumed study's retained file differs from a straight study's"
    );
    // Runs that stop at their first step have no samples, hence no rows.
    let csv = String::from_utf8(read(dir.join("straight/runs.csv"))).unwrap();
    let started = csv.lines().skip(1).filter(|l| !l.contains("t = 0 s")).count();
    assert_eq!(
        file::read(&dir.join("straight/retained.parquet")).unwrap().runs.len(),
        started
    );
}

#[test]
fn bad_retain_sections_are_refused_with_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let good = String::from_utf8(read(static_study(dir, "all"))).unwrap();
    let cases = [
        ("tau_1]", "nope]", "study.retain.signals: 'nope' is neither"),
        (
            "tau_1]",
            "tau_1, tau_1]",
            "study.retain.signals: 'tau_1' is given twice",
        ),
        (
            "rate_hz: 200",
            "every_s: 0.0015",
            "study.retain.every_s: 0.0015 s is not a whole number",
        ),
        (
            "rate_hz: 200",
            "rate_hz: -1",
            "study.retain.rate_hz: must be a positive number",
        ),
        (
            "rate_hz: 200",
            "rate_hz: 200\n    every_s: 0.1",
            "study.retain: give `every_s` or `rate_hz`",
        ),
        (
            "runs: all",
            "runs: {worst: {n: 3, by: fuel}}",
            "study.retain.runs.worst.by: 'fuel' is not a metric",
        ),
        (
            "runs: all",
            "runs: {worst: {n: 0, by: momentum_error}}",
            "study.retain.runs.worst.n: must be >= 1",
        ),
        (
            "runs: all",
            "runs: {sample: 0}",
            "study.retain.runs.sample: must be >= 1",
        ),
        (
            "runs: all",
            "runs: most",
            "study.retain.runs: 'most': must be all, failed",
        ),
        (
            "runs: all",
            "runs: {best: 3}",
            "study.retain.runs: unknown field `best`",
        ),
        ("rate_hz: 200", "rate: 200", "unknown field `rate`"),
    ];
    for (from, to, want) in cases {
        std::fs::write(dir.join("static_study.yaml"), good.replacen(from, to, 1)).unwrap();
        let out = spacearm(&["monte-carlo", "static_study.yaml", "--runs", "2", "--seed", "1"], dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{to}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{to}: one line: {err}");
        assert!(err.contains("static_study.yaml") && err.contains(want), "{to}: {err}");
    }
}
