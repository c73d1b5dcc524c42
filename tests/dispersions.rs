//! Every dispersion of `scenarios/capture_study.yaml` is really applied
//! (Basilisk once shipped a Monte-Carlo whose dispersions silently were
//! not): each parameter, moved to another draw with everything else held,
//! changes the simulated capture.

use std::path::Path;

use spacearm::backend::{self, Backend};
use spacearm::runtime::scenario::Scenario;
use spacearm::runtime::study::{SampledParameters, Study};

/// The state vector after `seconds` of the capture whose scenario tree is
/// `value` (or where it stopped, and why).
fn final_state(study: &Study, value: &serde_yaml::Value, seconds: f64) -> (Vec<f64>, Option<String>) {
    let doc = &study.document;
    let text = serde_yaml::to_string(value).unwrap();
    let mut scenario = Scenario::from_yaml(&text, &doc.file, &doc.dir).unwrap_or_else(|e| panic!("{e}"));
    scenario.duration = seconds;
    let dynamics = backend::dynamics(&scenario.robot, Backend::Generated).unwrap();
    let mut sim = scenario.simulation(dynamics).unwrap();
    let stopped = sim.run(&mut ()).err().map(|e| e.to_string());
    (sim.state().as_slice().to_vec(), stopped)
}

/// The first run (after the bases) whose draw of parameter `i` differs from `base`'s.
fn other_draw(study: &Study, base: &SampledParameters, i: usize) -> SampledParameters {
    (BASES..BASES + 100)
        .map(|k| study.sample(1, k))
        .find(|s| s.edits()[i] != base.edits()[i])
        .expect("another draw")
}

/// Runs of seed 1 tried as the held draw: a parameter may matter only in
/// some runs (a thruster's magnitude error only if that jet fires, the
/// target's mass only once it is grasped).
const BASES: usize = 6;

#[test]
fn every_parameter_of_the_capture_study_changes_the_run() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/capture_study.yaml");
    let study = Study::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(study.parameters.len() >= 20, "{} parameters", study.parameters.len());
    let seconds = 8.0;
    type Outcome = (Vec<f64>, Option<String>);
    let mut bases: Vec<(SampledParameters, serde_yaml::Value, Option<Outcome>)> = (0..BASES)
        .map(|k| {
            let base = study.sample(1, k);
            let mut tree = study.document.value.clone();
            base.apply(&mut tree).unwrap();
            (base, tree, None)
        })
        .collect();
    let mut unchanged = Vec::new();
    for (i, p) in study.parameters.iter().enumerate() {
        let changes = bases.iter_mut().any(|(base, tree, reference)| {
            let other = other_draw(&study, base, i);
            let mut moved = tree.clone();
            other.edits()[i].apply(&mut moved).unwrap();
            assert_ne!(&moved, tree, "{}: the edit leaves the scenario as it was", p.name);
            let reference = reference.get_or_insert_with(|| final_state(&study, tree, seconds));
            final_state(&study, &moved, seconds) != *reference
        });
        if !changes {
            unchanged.push(p.name.clone());
        }
    }
    assert!(
        unchanged.is_empty(),
        "parameters that change none of {BASES} runs: {unchanged:?}"
    );
}
