//! Expectation tests of the generator, as bindgen and prost-build have:
//! the emitted code of a small robot is checked in (`tests/golden/tiny.rs`)
//! so that a review shows what a change does to the generated code, and the
//! README's operation-count table is checked against the generator.
//!
//! `SPACEARM_BLESS=1 cargo test -p spacearm-codegen --test golden` rewrites
//! the expectation (and prints the README's table rows) after a deliberate
//! change.

use std::path::Path;

use spacearm_core::RobotDescription;

fn bless() -> bool {
    std::env::var_os("SPACEARM_BLESS").is_some_and(|v| v == "1")
}

fn description(path: &Path, label: &str) -> RobotDescription {
    let yaml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    RobotDescription::from_yaml(&yaml, label).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_generated_code_of_the_golden_robot_is_as_checked_in() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let label = "codegen/tests/golden/tiny.yaml";
    let code = spacearm_codegen::render(&description(&dir.join("tiny.yaml"), label), label).expect("valid Rust");
    let expected_path = dir.join("tiny.rs");
    if bless() {
        std::fs::write(&expected_path, &code).expect("write the expectation");
        return;
    }
    let expected = std::fs::read_to_string(&expected_path).unwrap_or_default();
    if code != expected {
        let first = code
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(code.lines().count().min(expected.lines().count()));
        panic!(
            "the generated code of the golden robot changed (first difference at line {}: {:?}); \
             review it, then rerun with SPACEARM_BLESS=1 to accept",
            first + 1,
            code.lines().nth(first)
        );
    }
}

/// The rows `| \`function\` ... | flops ...` of the README's operation-count
/// table: (function, flops with exact angles).
fn readme_table() -> Vec<(String, usize)> {
    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md");
    let text = std::fs::read_to_string(readme).expect("README.md");
    let start = text
        .find("Operation counts for `two_arm_6dof`")
        .expect("the table's heading");
    text[start..]
        .lines()
        .skip_while(|l| !l.starts_with("| function"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let name = cells[1].split('`').nth(1).expect("a function name in backticks");
            let flops = cells[2]
                .split_whitespace()
                .next()
                .expect("flops")
                .parse()
                .expect("a number");
            (name.to_string(), flops)
        })
        .collect()
}

#[test]
fn the_readme_operation_counts_are_the_generators() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/two_arm_6dof.yaml");
    let code = spacearm_codegen::generate(
        &description(&path, "robots/two_arm_6dof.yaml"),
        "robots/two_arm_6dof.yaml",
    );
    let actual: Vec<(String, usize)> = code.ops.iter().map(|(n, o)| (n.clone(), o.flops())).collect();
    if bless() {
        for (name, flops) in &actual {
            eprintln!("| `{name}` | {flops} |");
        }
    }
    let table = readme_table();
    assert!(!table.is_empty(), "README: no operation-count rows");
    let mut listed: Vec<&String> = table.iter().map(|(n, _)| n).collect();
    listed.sort();
    let mut generated: Vec<&String> = actual.iter().map(|(n, _)| n).collect();
    generated.sort();
    assert_eq!(
        listed, generated,
        "README: the table must list every generated function"
    );
    for (name, flops) in &table {
        let want = actual.iter().find(|(n, _)| n == name).map(|(_, f)| *f);
        assert_eq!(Some(*flops), want, "README: `{name}` has {flops} flops in the table");
    }
}

#[test]
fn the_generator_emits_exactly_the_declared_functions() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/three_arm_mixed.yaml");
    let code = spacearm_codegen::generate(&description(&path, "three_arm_mixed.yaml"), "three_arm_mixed.yaml");
    let emitted: Vec<&str> = code.ops.iter().map(|(n, _)| n.as_str()).collect();
    let declared: Vec<String> = spacearm_codegen::DECLARATIONS
        .iter()
        .flat_map(|d| d.function_names(3))
        .collect();
    assert_eq!(emitted, declared);
    let types: Vec<String> = spacearm_codegen::DECLARATIONS
        .iter()
        .map(|d| d.field_type().to_string())
        .collect();
    assert_eq!(types[0], "fn (& [f64] , & mut [f64])");
    assert!(types[1].starts_with("& 'static [fn"), "{}", types[1]);
}
