//! A panic inside a lane call, which every lane of a thread shares, fails
//! the runs of those lanes as rows (the scalar path's panic rows), and the
//! study goes on with its other runs.

use std::sync::Mutex;

use spacearm_core::lanes::{LaneStage, Lanes};
use spacearm_runtime::study::scenario_runner::ScenarioRunner;
use spacearm_runtime::study::table::{Columns, Row};
use spacearm_runtime::study::{LaneDynamics, LaneKernels, Lockstep, RunCapture, Study, execute_in_lanes};
use spacearm_runtime::{Dynamics, GenericDynamics, Model};

fn failing_stage(_: &[Lanes<4>], _: &[Lanes<4>], _: &mut LaneStage<4>) {
    panic!("a lane stage that fails");
}

fn unused_solve(_: &[Lanes<4>], _: &mut [Lanes<4>]) {
    unreachable!("the stage fails first")
}

fn unused_tip_bias(_: &[Lanes<4>], _: &[Lanes<4>], _: &mut [[Lanes<4>; 6]]) {
    unreachable!("the stage fails first")
}

#[test]
fn a_panic_in_a_lane_call_fails_its_lanes_runs_and_the_study_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/capture.yaml");
    let text = format!(
        "extends: {}\nname: lane_panic\nduration: 0.01\nstudy:\n  parameters:\n    target.spin_rate_deg_s: {{uniform: {{min: 2.0, max: 10.0}}}}\n",
        base.display()
    );
    let path = dir.path().join("study.yaml");
    std::fs::write(&path, text).unwrap();
    let study = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let generic = |d: &_| Ok(Box::new(GenericDynamics::new(Model::new(d))) as Box<dyn Dynamics>);
    let runner = ScenarioRunner::new(&study, Box::new(generic)).unwrap_or_else(|e| panic!("{e}"));
    let columns = Columns {
        parameters: study.columns(),
        metrics: runner.metric_names(),
    };
    let rows = Mutex::new(Vec::new());
    let finished = |row: &Row, _: Option<&_>| {
        rows.lock().unwrap().push(row.clone());
        Ok(())
    };
    let workers = Lockstep {
        threads: 2,
        dynamics: LaneDynamics::Four(LaneKernels {
            stage: failing_stage,
            solve: unused_solve,
            tip_bias: unused_tip_bias,
        }),
    };
    let todo: Vec<usize> = (0..6).collect();
    execute_in_lanes(&study, 1, &runner, &columns, &todo, workers, &finished).unwrap_or_else(|e| panic!("{e}"));
    let mut rows = rows.into_inner().unwrap();
    rows.sort_by_key(|r| r.run);
    assert_eq!(rows.iter().map(|r| r.run).collect::<Vec<_>>(), todo);
    for row in &rows {
        assert!(!row.success, "run {} succeeded", row.run);
        assert_eq!(row.reason, "panic: a lane stage that fails", "run {}", row.run);
    }
}
