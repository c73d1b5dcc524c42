//! The study machinery on a cheap fake capture.

use std::path::{Path, PathBuf};

use super::output::{self, RUNS, SUMMARY};
use super::retain::History;
use super::*;

const STUDY: &str = "name: fake
x: 0.0
y: [0.0, 0.0, 1.0]
study:
  parameters:
    x: {uniform: {min: 0, max: 1}}
    y: {cone: {axis: [0, 0, 1], max_angle_deg: 40}}
    z: {normal: {mean: 0, std: 1}}
    w: [1, 2, 3]
";

/// Succeeds when x < 0.7; panics on every 17th run; the force grows with z.
struct Fake;

impl RunCapture for Fake {
    fn run(&self, run: usize, p: &SampledParameters) -> RunOutcome {
        if run % 17 == 5 {
            panic!("fake failure in run {run}");
        }
        let x = p.get("x").unwrap();
        let mut metrics = vec![
            ("time_to_grasp_s".to_string(), 1.0 + x),
            ("peak_contact_force_n".to_string(), 2.0 + p.get("z").unwrap()),
            (
                "max_base_attitude_dev_deg".to_string(),
                p.get("y:angle_deg").unwrap() / 10.0,
            ),
        ];
        if run.is_multiple_of(3) {
            metrics.push(("momentum_error".to_string(), f64::NAN));
        }
        if x < 0.7 {
            RunOutcome::success(metrics)
        } else {
            RunOutcome::failure(format!("t = {x} s: target still spinning, \"fast\""), metrics)
        }
    }
}

fn study() -> Study {
    Study::from_text(STUDY, "fake.yaml", Path::new(".")).unwrap()
}

fn meta(study: &Study, seed: u64, runs: usize, shard: Option<Shard>) -> StudyMeta {
    let columns = Columns {
        parameters: study.columns(),
        metrics: Fake.metric_names(),
    };
    StudyMeta {
        random_streams: RANDOM_STREAMS,
        scenario: "fake.yaml".into(),
        digest: study.digest.clone(),
        seed,
        runs,
        shard,
        backend: "generated".into(),
        columns: columns.header(),
        retain: None,
    }
}

/// Runs the runs of `meta` not yet in `dir` on `threads` threads; stops
/// after `limit` new rows if given (a "kill").
fn run(dir: &Path, meta: &StudyMeta, threads: usize, resume: bool, limit: Option<usize>) -> output::Prepared {
    let s = study();
    let prepared = output::prepare(dir, meta, resume).unwrap();
    let columns = Columns::from_header(&meta.columns).unwrap();
    let mut todo: Vec<usize> = meta
        .planned()
        .into_iter()
        .filter(|k| !prepared.done.contains(k))
        .collect();
    if let Some(n) = limit {
        todo.truncate(n);
    }
    let write = |row: &Row, history: Option<&History>| prepared.write(row, history);
    execute(&s, meta.seed, &Fake, &columns, &todo, threads, &write).unwrap();
    prepared
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

fn whole(tmp: &Path, name: &str, threads: usize) -> PathBuf {
    let dir = tmp.join(name);
    run(&dir, &meta(&study(), 11, 60, None), threads, false, None);
    output::finish(&dir).unwrap();
    dir
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let one = whole(tmp.path(), "one", 1);
    let two = whole(tmp.path(), "two", 2);
    let shards: Vec<PathBuf> = (0..3)
        .map(|i| {
            let dir = tmp.path().join(format!("shard{i}"));
            run(
                &dir,
                &meta(&study(), 11, 60, Some(Shard { index: i, count: 3 })),
                2,
                false,
                None,
            );
            let (summary, rows) = output::finish(&dir).unwrap();
            assert_eq!(summary.shard.as_deref(), Some(format!("{i}/3").as_str()));
            assert!(rows.iter().all(|r| r.run % 3 == i) && rows.len() == 20);
            dir
        })
        .collect();
    let merged = tmp.path().join("merged");
    let m = output::merge(&shards, &merged, false).unwrap();
    assert_eq!((m.rows, m.missing.len()), (60, 0));
    output::finish(&merged).unwrap();
    for dir in [&two, &merged] {
        assert_eq!(read(&one, RUNS), read(dir, RUNS), "{}", dir.display());
        assert_eq!(read(&one, SUMMARY), read(dir, SUMMARY), "{}", dir.display());
        assert_eq!(read(&one, "study.json"), read(dir, "study.json"), "{}", dir.display());
    }
    let e = output::merge(&shards[..2], &tmp.path().join("partial"), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("20 of the 60 runs are in none of the folders"), "{e}");
    assert!(output::merge(&shards[..2], &tmp.path().join("partial"), true).is_ok());
}

#[test]
fn panics_and_failures_are_rows_and_the_summary_sees_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = whole(tmp.path(), "s", 2);
    let (summary, rows) = output::finish(&dir).unwrap();
    assert_eq!(rows.len(), 60);
    let panicked: Vec<&Row> = rows
        .iter()
        .filter(|r| r.reason.starts_with("panic: fake failure"))
        .collect();
    assert_eq!(panicked.iter().map(|r| r.run).collect::<Vec<_>>(), [5, 22, 39, 56]);
    assert!(
        panicked
            .iter()
            .all(|r| !r.success && r.metrics.iter().all(|m| m.is_nan()))
    );
    let failed = rows.iter().filter(|r| !r.success).count();
    assert_eq!(summary.runs, 60);
    assert_eq!(summary.successes, 60 - failed);
    let (lo, hi) = stats::wilson(summary.successes, 60, stats::Z95);
    assert_eq!(summary.success_rate_wilson_95, [lo, hi]);
    assert_eq!(summary.failures.iter().map(|f| f.count).sum::<usize>(), failed);
    assert!(
        summary
            .failures
            .iter()
            .any(|f| f.reason == "t = # s: target still spinning, \"fast\"")
    );
    assert_eq!(summary.most_influential(1), ["x"]);
    let force = summary.metric("peak_contact_force_n").unwrap();
    assert_eq!(force.count, 56);
    let worst = summary.worst("peak_contact_force_n").unwrap();
    assert_eq!(worst.len(), summary::WORST);
    assert_eq!(worst[0].value, Some(force.max));
    assert!(worst.windows(2).all(|w| w[0].value >= w[1].value));
    assert_eq!(
        worst[0].replay,
        format!("spacearm simulate fake.yaml --run {} --seed 11", worst[0].run)
    );
    assert_eq!(summary.metric("thruster_impulse_ns").unwrap().count, 0);
    let text = read(&dir, RUNS);
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("run,x,y:angle_deg,y[0],y[1],y[2],z,w,success,reason,time_to_grasp_s,"));
    assert!(text.contains("\"t = "));
}

#[test]
fn a_killed_study_resumes_without_losing_or_repeating_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = whole(tmp.path(), "reference", 1);
    let dir = tmp.path().join("killed");
    let m = meta(&study(), 11, 60, None);
    run(&dir, &m, 2, false, Some(25));
    // The kill cut the last line in the middle.
    let mut text = read(&dir, RUNS);
    text += "59,0.12";
    std::fs::write(dir.join(RUNS), text).unwrap();
    let e = output::prepare(&dir, &m, false).unwrap_err().to_string();
    assert!(e.contains("already holds 25 runs: pass --resume"), "{e}");
    let e = output::prepare(&dir, &meta(&study(), 12, 60, None), true)
        .unwrap_err()
        .to_string();
    assert!(e.contains("it holds another study (seed 12, not 11)"), "{e}");
    let shard = meta(&study(), 11, 60, Some(Shard { index: 0, count: 2 }));
    assert!(
        output::prepare(&dir, &shard, true)
            .unwrap_err()
            .to_string()
            .contains("shard 0/2, not the whole study")
    );
    // Each "killed" run releases the folder's lock as a killed process does.
    let resumed = run(&dir, &m, 2, true, Some(10));
    assert_eq!(resumed.done.len(), 25);
    assert!(resumed.dropped_cut_line);
    drop(resumed);
    let resumed = run(&dir, &m, 1, true, None);
    assert_eq!(resumed.done.len(), 35);
    assert!(!resumed.dropped_cut_line);
    drop(resumed);
    output::finish(&dir).unwrap();
    assert_eq!(read(&reference, RUNS), read(&dir, RUNS));
    assert_eq!(read(&reference, SUMMARY), read(&dir, SUMMARY));
}

#[test]
fn replay_gives_the_scenario_of_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("fake.yaml");
    std::fs::write(&path, STUDY).unwrap();
    let r = replay(&path, 11, 7).unwrap();
    let want = study().sample(11, 7);
    let v: serde_yaml::Value = serde_yaml::from_str(&r.text).unwrap();
    assert_eq!(v["x"].as_f64(), want.get("x"));
    assert_eq!(r.parameters, want);
    assert!(v.get("study").is_none());
    let doc = scenario_of(&path).unwrap();
    assert_eq!(doc.text.lines().count(), STUDY.lines().count());
    assert!(doc.text.starts_with("name: fake\nx: 0.0\n"));
}
