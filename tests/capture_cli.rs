//! The capture through the command line (the README's main job), the replay
//! of one run of a study (`--run K --seed S`), and the same capture on both
//! dynamics backends.

mod common;

use std::path::Path;

use common::{simulate, workspace};

use spacearm::backend::{self, Backend};
use spacearm::runtime::scenario::CaptureRun;
use spacearm::runtime::scenario::Scenario;
use spacearm::runtime::sim::Recorder;
use spacearm::runtime::study::{METRICS, Study};

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("JSON")
}

#[test]
fn simulate_capture_writes_fig6_and_a_summary_with_every_metric() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("capture");
    let run = simulate(&["scenarios/capture.yaml", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    println!("{stdout}");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(
        stdout.contains("capture: SUCCESS") && stdout.contains("summary.json"),
        "{stdout}"
    );
    let json = summary(&out);
    assert_eq!(json["success"], serde_json::Value::Bool(true));
    for key in METRICS {
        assert!(json[key].is_number(), "{key}: {}", json[key]);
    }
    for file in [
        "fig6.png",
        "tips.png",
        "joints.png",
        "base.png",
        "state.csv",
        "timeseries.csv",
    ] {
        assert!(out.join(file).exists(), "{file}");
    }
    let series = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<_> = series.lines().next().unwrap().split(',').collect();
    for c in ["target_wy", "target_rate_deg_s", "fb_ty", "tip1_drx", "tau_12"] {
        assert!(header.contains(&c), "missing {c}");
    }
}

#[test]
fn a_bad_capture_section_exits_with_2_and_names_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(workspace().join("scenarios/capture.yaml")).unwrap();
    let bad = tmp.path().join("bad.yaml");
    let robot = workspace().join("robots/two_arm_6dof.yaml");
    let text = text
        .replace("../robots/two_arm_6dof.yaml", robot.to_str().unwrap())
        .replace("spin_rate_deg_s: 5.0", "spin_rate_deg_s: .nan");
    std::fs::write(&bad, text).unwrap();
    let run = simulate(&[bad.to_str().unwrap(), "--out", tmp.path().join("o").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("target.spin_rate_deg_s: must be finite"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
}

#[test]
fn run_k_seed_s_replays_the_parameters_the_study_draws_for_that_run() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("study.yaml");
    let base = workspace().join("scenarios/capture.yaml");
    std::fs::write(
        &study,
        format!(
            "extends: {}\nname: replay_test\nduration: 3.0\nstudy:\n  seed_path: sensors.force.noise_seed\n  parameters:\n    \
             target.spin_rate_deg_s: {{uniform: {{min: 2.0, max: 6.0}}}}\n    target.mass: {{apply: scale, uniform: {{min: 0.9, max: 1.1}}}}\n",
            base.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("replay");
    let run = simulate(&[
        study.to_str().unwrap(),
        "--run",
        "3",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}{}", String::from_utf8_lossy(&run.stderr));
    let drawn = Study::from_file(&study).unwrap().sample(7, 3);
    let rate = drawn.get("target.spin_rate_deg_s").expect("sampled");
    println!("{stdout}");
    assert!(
        stdout.contains("replayed run 3 of seed 7: target.spin_rate_deg_s = "),
        "{stdout}"
    );
    // The run used the drawn rate: the target's initial rate in the table.
    let series = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<_> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|c| *c == "target_rate_deg_s").unwrap();
    let first: f64 = lines.next().unwrap().split(',').nth(col).unwrap().parse().unwrap();
    assert!((first - rate).abs() < 1e-9 * rate, "{first} vs {rate}");
    let missing = simulate(&[study.to_str().unwrap(), "--run", "3"]);
    assert_eq!(missing.status.code(), Some(2));
}

/// A capture on one backend, every step recorded.
fn capture(s: &Scenario, b: Backend) -> (Recorder, f64) {
    let dynamics = backend::dynamics(&s.robot, b).unwrap_or_else(|e| panic!("{e}"));
    let mut run = CaptureRun::new(s, dynamics).unwrap();
    let mut rec = Recorder::new(run.simulation().layout(), 2, s.steps() + 2);
    let start = std::time::Instant::now();
    let report = run.run(&mut rec);
    assert!(report.success, "{b}: {:?}", report.reason);
    (rec, start.elapsed().as_secs_f64())
}

/// The generated code and the generic model give the same capture: the same
/// thruster firing sequence and the same states to 1e-9 over 20 s.
#[test]
fn both_backends_give_the_same_capture() {
    let mut s = Scenario::from_file(workspace().join("scenarios/capture_off_axis.yaml")).unwrap();
    s.decimation = 1;
    let ((a, wall_a), (b, wall_b)) = (capture(&s, Backend::Generic), capture(&s, Backend::Generated));
    assert_eq!(a.len(), b.len());
    let (mut worst, mut firings) = (0.0f64, 0usize);
    for (ra, rb) in a.rows().zip(b.rows()) {
        assert_eq!(ra.base_actuator(), rb.base_actuator(), "t {}: different firing", ra.t());
        firings += usize::from(ra.base_actuator().iter().any(|f| *f != 0.0));
        for (x, y) in ra.state().as_slice().iter().zip(rb.state().as_slice()) {
            worst = worst.max((x - y).abs() / (1.0 + x.abs()));
        }
    }
    println!(
        "20 s capture: generic {wall_a:.2} s, generated {wall_b:.2} s (logging every step); \
         {firings} steps with a thruster on, identical; largest state difference {worst:.1e}"
    );
    assert!(firings > 0 && worst < 1e-9, "{worst}");
}
