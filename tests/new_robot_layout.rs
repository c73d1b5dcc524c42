//! A new arm layout needs no hand edit: drop its description into a copy of
//! the robots folder, rebuild, and the generated backend serves it, equal to
//! the generic model. A bad description fails the build with the same
//! message as `spacearm check`.
//!
//! The nested builds use their own target folder (`target/new-layout-test`),
//! so they neither wait on nor invalidate the outer build. They are release
//! builds: at the dev profile's opt-level 1, LLVM's mem2reg takes over 15
//! minutes on the long lane functions (the release build of the crate, 1 to 2).

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// A robot that is in no file of `robots/`: two arms of 3 and 5 joints.
const NEW_ROBOT: &str = r#"
name: test_new_layout
base:
  mass: 250.0
  com: [0.01, -0.02, 0.0]
  inertia: {ixx: 40, iyy: 45, izz: 50, ixy: 0.5, ixz: 0, iyz: -0.3}
arms:
  - name: short
    links:
      - name: s1
        joint: {xyz: [0.6, 0.3, 0.0], rpy: [0, pi/2, 0]}
        mass: 6.0
        com: [0, 0, 0.2]
        inertia: {ixx: 0.2, iyy: 0.2, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}
      - name: s2
        joint: {xyz: [0, 0, 0.4], rpy: [-pi/2, 0, 0]}
        mass: 4.0
        com: [0.3, 0, 0]
        inertia: {ixx: 0.03, iyy: 0.15, izz: 0.15, ixy: 0, ixz: 0, iyz: 0}
      - name: s3
        joint: {xyz: [0.6, 0, 0], rpy: [0, 0, 0.4]}
        mass: 2.0
        com: [0.1, 0.01, 0]
        inertia: {ixx: 0.01, iyy: 0.02, izz: 0.02, ixy: 0.001, ixz: 0, iyz: 0}
    tip: {xyz: [0.2, 0, 0], rpy: [0, 0, 0]}
  - name: long
    links:
      - {name: l1, joint: {xyz: [0.6, -0.3, 0.0], rpy: [0, pi/2, 0]}, mass: 6.0, com: [0, 0, 0.1], inertia: {ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}}
      - {name: l2, joint: {xyz: [0, 0, 0.2], rpy: [-pi/2, 0, 0]}, mass: 5.0, com: [0.4, 0, 0], inertia: {ixx: 0.02, iyy: 0.3, izz: 0.3, ixy: 0, ixz: 0, iyz: 0}}
      - {name: l3, joint: {xyz: [0.8, 0, 0], rpy: [0, 0, 0]}, mass: 4.0, com: [0.35, 0, 0], inertia: {ixx: 0.02, iyy: 0.2, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}}
      - {name: l4, joint: {xyz: [0.7, 0, 0], rpy: [0, pi/2, 0]}, mass: 2.0, com: [0, 0, 0.05], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.005, ixy: 0, ixz: 0, iyz: 0}}
      - {name: l5, joint: {xyz: [0, 0, 0.1], rpy: [0, -pi/2, 0]}, mass: 3.0, com: [0.05, 0, 0], inertia: {ixx: 0.01, iyy: 0.012, izz: 0.012, ixy: 0, ixz: 0, iyz: 0}}
    tip: {xyz: [0.15, 0, 0], rpy: [0, 0, 0]}
"#;

/// `cargo <args>` on the workspace with the robots folder `robots`.
fn cargo(robots: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO"))
        .args(args)
        .current_dir(workspace())
        .env("SPACEARM_ROBOTS_DIR", robots)
        .env("CARGO_TARGET_DIR", workspace().join("target/new-layout-test"))
        .output()
        .expect("cargo runs")
}

fn robots_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(workspace().join("robots")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
    }
    dir
}

/// Options of the Panda URDF (its fingers frozen), as a companion file.
const PANDA_IMPORT: &str = "freeze: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}\nname: test_urdf_panda\n";

/// A URDF written by others, with its companion options, beside the descriptions.
fn add_urdf(dir: &Path) -> PathBuf {
    let urdf = dir.join("test_urdf_panda.urdf");
    std::fs::copy(workspace().join("tests/fixtures/urdf/panda.urdf"), &urdf).unwrap();
    std::fs::write(dir.join("test_urdf_panda.import"), PANDA_IMPORT).unwrap();
    urdf
}

#[test]
fn a_new_description_is_generated_compiled_and_matches_generic() {
    let dir = robots_copy();
    let file = dir.path().join("test_new_layout.yaml");
    std::fs::write(&file, NEW_ROBOT).unwrap();
    let urdf = add_urdf(dir.path());
    let args = [
        "run",
        "--release",
        "-q",
        "-p",
        "spacearm-generated",
        "--example",
        "compare_backends",
        "--",
    ];
    let out = cargo(dir.path(), &[&args[..], &[file.to_str().unwrap()]].concat());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("test_new_layout: largest relative difference"),
        "{stdout}"
    );
    // A URDF in robots/ is built in like a description, and loads from its file.
    let out = cargo(dir.path(), &[&args[..], &[urdf.to_str().unwrap()]].concat());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("test_urdf_panda: largest relative difference"),
        "{stdout}"
    );

    std::fs::write(&file, NEW_ROBOT.replace("mass: 250.0", "mass: -1.0")).unwrap();
    let out = cargo(dir.path(), &["build", "--release", "-q", "-p", "spacearm-generated"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a bad description must fail the build");
    assert!(
        stderr.contains("robots/test_new_layout.yaml: base.mass: must be > 0"),
        "{stderr}"
    );
}
