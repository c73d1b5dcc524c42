//! The rules of SPEC section 2 that the YAML shape cannot express.
//!
//! - `name` matches `[a-z0-9_]+`, starts with a letter and is not a Rust
//!   keyword (it becomes a module name in generated code);
//! - at least one arm, each with at least one link;
//! - arm names are unique, link names unique over the whole robot (they name
//!   bodies), both `[A-Za-z0-9_]+`;
//! - every number is finite (mass, CoM, inertia, placements, angles);
//! - mass > 0;
//! - the inertia tensor is positive definite and its principal moments
//!   (eigenvalues) satisfy the triangle inequality `I1 <= I2 + I3`, as the
//!   inertia of any real body does.
//!
//! The first broken rule, in file order, is reported with the path of its
//! field, e.g. `arms[1].links[0].inertia`.

use crate::yaml_error::shown;
use std::collections::HashMap;

use nalgebra::Matrix3;

use super::{Arm, DescriptionError, Inertia, Link, Placement, RigidBody, RobotDescription};

/// The smallest principal moment must exceed this fraction of the largest.
const DEFINITE_REL_TOL: f64 = 1e-12;

/// Slack of the triangle inequality, relative to the trace.
const TRIANGLE_REL_TOL: f64 = 1e-9;

/// Rust keywords, which cannot be module names.
const RUST_KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate", "do", "dyn", "else",
    "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "macro", "match", "mod",
    "move", "mut", "override", "priv", "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true",
    "try", "type", "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// A broken rule: the field path (relative to the item checked) and why.
type Problem = (String, String);

/// Checks every rule; the error names `file` and the first offending field.
pub(super) fn validate(robot: &RobotDescription, file: &str) -> Result<(), DescriptionError> {
    check_robot(robot).map_err(|(field, message)| DescriptionError::invalid(file, field, message))
}

fn check_robot(robot: &RobotDescription) -> Result<(), Problem> {
    check_robot_name(&robot.name).map_err(|m| ("name".to_string(), m))?;
    check_body(&robot.base).map_err(within("base"))?;
    if robot.arms.is_empty() {
        return Err(("arms".into(), "a robot needs at least one arm".into()));
    }
    let mut names = Names::default();
    for (a, arm) in robot.arms.iter().enumerate() {
        check_arm(arm, &format!("arms[{a}]"), &mut names)?;
    }
    Ok(())
}

/// Names seen so far: arm name -> its path, link name -> its path.
#[derive(Default)]
struct Names {
    arms: HashMap<String, String>,
    links: HashMap<String, String>,
}

fn check_arm(arm: &Arm, path: &str, names: &mut Names) -> Result<(), Problem> {
    let name_path = format!("{path}.name");
    check_identifier(&arm.name).map_err(|m| (name_path.clone(), m))?;
    check_unique(&mut names.arms, &arm.name, path, "arm").map_err(|m| (name_path, m))?;
    if arm.links.is_empty() {
        return Err((format!("{path}.links"), "an arm needs at least one link".into()));
    }
    for (l, link) in arm.links.iter().enumerate() {
        check_link(link, &format!("{path}.links[{l}]"), names)?;
    }
    check_placement(&arm.tip).map_err(within(&format!("{path}.tip")))
}

fn check_link(link: &Link, path: &str, names: &mut Names) -> Result<(), Problem> {
    let name_path = format!("{path}.name");
    check_identifier(&link.name).map_err(|m| (name_path.clone(), m))?;
    check_unique(&mut names.links, &link.name, path, "link").map_err(|m| (name_path, m))?;
    check_placement(&link.joint).map_err(within(&format!("{path}.joint")))?;
    check_body(&link.body).map_err(within(path))
}

/// Prefixes the field of a problem with `path`.
fn within(path: &str) -> impl Fn(Problem) -> Problem + '_ {
    move |(field, message)| (format!("{path}.{field}"), message)
}

fn check_robot_name(name: &str) -> Result<(), String> {
    let valid = name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !valid {
        return Err(format!(
            "invalid robot name {:?}: it must match [a-z0-9_]+ and start with a letter \
             (it becomes a Rust module name)",
            shown(name)
        ));
    }
    if RUST_KEYWORDS.contains(&name) {
        return Err(format!(
            "invalid robot name {name:?}: a Rust keyword cannot be a module name"
        ));
    }
    Ok(())
}

fn check_identifier(name: &str) -> Result<(), String> {
    let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if valid {
        Ok(())
    } else {
        Err(format!("invalid name {:?}: it must match [A-Za-z0-9_]+", shown(name)))
    }
}

/// Records `name` at `path`; fails if it was already used.
fn check_unique(seen: &mut HashMap<String, String>, name: &str, path: &str, what: &str) -> Result<(), String> {
    match seen.get(name) {
        Some(first) => Err(format!(
            "duplicate {what} name {:?} (also used by {first})",
            shown(name)
        )),
        None => {
            seen.insert(name.to_string(), path.to_string());
            Ok(())
        }
    }
}

fn check_placement(placement: &Placement) -> Result<(), Problem> {
    check_finite_vec("xyz", &placement.xyz)?;
    let angles = placement.rpy.map(|a| a.value());
    check_finite_vec("rpy", &angles)
}

fn check_body(body: &RigidBody) -> Result<(), Problem> {
    check_finite("mass", body.mass)?;
    if body.mass <= 0.0 {
        return Err(("mass".into(), format!("must be > 0, got {}", body.mass)));
    }
    check_finite_vec("com", &body.com)?;
    check_inertia(&body.inertia).map_err(|(f, m)| (format!("inertia{f}"), m))
}

fn check_finite(field: &str, value: f64) -> Result<(), Problem> {
    if value.is_finite() {
        Ok(())
    } else {
        Err((field.to_string(), format!("must be a finite number, got {value}")))
    }
}

fn check_finite_vec(field: &str, values: &[f64]) -> Result<(), Problem> {
    for (i, &v) in values.iter().enumerate() {
        check_finite(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

/// The field of a problem is `""` (the whole tensor) or `".ixy"` and so on.
fn check_inertia(inertia: &Inertia) -> Result<(), Problem> {
    let elements = [
        ("ixx", inertia.ixx),
        ("iyy", inertia.iyy),
        ("izz", inertia.izz),
        ("ixy", inertia.ixy),
        ("ixz", inertia.ixz),
        ("iyz", inertia.iyz),
    ];
    for (name, value) in elements {
        check_finite(&format!(".{name}"), value)?;
    }
    let [small, middle, large] = principal_moments(inertia);
    let moments = format!("principal moments [{small:.6e}, {middle:.6e}, {large:.6e}]");
    if small <= DEFINITE_REL_TOL * large.abs() {
        return Err((String::new(), format!("not positive definite: {moments}")));
    }
    if large > small + middle + TRIANGLE_REL_TOL * (small + middle + large) {
        return Err((
            String::new(),
            format!(
                "violates the triangle inequality (largest principal moment > sum of the other \
                 two): {moments}"
            ),
        ));
    }
    Ok(())
}

/// Eigenvalues of the inertia tensor, ascending.
fn principal_moments(inertia: &Inertia) -> [f64; 3] {
    let m = inertia.matrix();
    let matrix = Matrix3::from_fn(|r, c| m[r][c]);
    let mut moments: [f64; 3] = matrix.symmetric_eigenvalues().into();
    moments.sort_by(f64::total_cmp);
    moments
}

#[cfg(test)]
mod tests {
    use super::super::parse::tests::{error_of, good_with};
    use super::*;
    use nalgebra::{DMatrix, Vector3};

    fn assert_contains(msg: &str, parts: &[&str]) {
        for part in parts {
            assert!(msg.contains(part), "{msg:?} lacks {part:?}");
        }
    }

    #[test]
    fn rejects_non_finite_numbers() {
        let msg = error_of(&good_with("mass: 5.0", "mass: .nan"));
        assert_contains(&msg, &["bad.yaml: ", "arms[0].links[0].mass:", "finite", "NaN"]);
        let msg = error_of(&good_with("com: [0.0, 0.0, 0.0]", "com: [0.0, .inf, 0.0]"));
        assert_contains(&msg, &["bad.yaml: base.com[1]: ", "finite", "inf"]);
        let msg = error_of(&good_with("ixy: 0", "ixy: -.inf"));
        assert_contains(&msg, &["bad.yaml: base.inertia.ixy: ", "finite"]);
        let msg = error_of(&good_with("xyz: [0, 0, 0.2]", "xyz: [0, .NaN, 0.2]"));
        assert_contains(&msg, &["bad.yaml: arms[0].links[1].joint.xyz[1]: ", "finite"]);
        let msg = error_of(&good_with("rpy: [0, 0, 0]", "rpy: [0, .inf, 0]"));
        assert_contains(&msg, &["bad.yaml: arms[0].links[0].joint.rpy[1]: ", "finite"]);
        let msg = error_of(&good_with("tip: {xyz: [0.6,", "tip: {xyz: [.nan,"));
        assert_contains(&msg, &["bad.yaml: arms[0].tip.xyz[0]: ", "finite"]);
    }

    #[test]
    fn rejects_non_positive_mass() {
        let msg = error_of(&good_with("mass: 3.0", "mass: -1"));
        assert_contains(&msg, &["bad.yaml: arms[0].links[1].mass: must be > 0, got -1"]);
        let msg = error_of(&good_with("mass: 100.0", "mass: 0"));
        assert_contains(&msg, &["bad.yaml: base.mass: must be > 0, got 0"]);
    }

    #[test]
    fn rejects_inertia_not_positive_definite() {
        let bad = "{ixx: 1, iyy: 1, izz: 1, ixy: 1, ixz: 0, iyz: 0}";
        let msg = error_of(&good_with(
            "{ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}",
            bad,
        ));
        assert_contains(&msg, &["bad.yaml: arms[0].links[0].inertia: ", "not positive definite"]);
        let bad = "{ixx: -10, iyy: 10, izz: 10, ixy: 0, ixz: 0, iyz: 0}";
        let msg = error_of(&good_with("{ixx: 10, iyy: 10, izz: 10, ixy: 0, ixz: 0, iyz: 0}", bad));
        assert_contains(&msg, &["bad.yaml: base.inertia: ", "not positive definite"]);
        let bad = "{ixx: 0, iyy: 0, izz: 0, ixy: 0, ixz: 0, iyz: 0}";
        let msg = error_of(&good_with(
            "{ixx: 0.01, iyy: 0.2, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}",
            bad,
        ));
        assert_contains(&msg, &["arms[0].links[1].inertia: ", "not positive definite"]);
    }

    #[test]
    fn rejects_triangle_inequality_violation() {
        let bad = "{ixx: 0.1, iyy: 0.1, izz: 0.25, ixy: 0, ixz: 0, iyz: 0}";
        let msg = error_of(&good_with(
            "{ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}",
            bad,
        ));
        assert_contains(&msg, &["bad.yaml: arms[0].links[0].inertia: ", "triangle inequality"]);
    }

    #[test]
    fn accepts_the_triangle_equality_of_a_thin_disc() {
        let disc = "{ixx: 0.1, iyy: 0.1, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}";
        let text = good_with("{ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}", disc);
        RobotDescription::from_yaml(&text, "disc.yaml").unwrap();
    }

    #[test]
    fn rejects_triangle_violation_hidden_by_products_of_inertia() {
        // diag(1, 1, 2.2) breaks the inequality; turned 45 degrees about x its
        // diagonal (1, 1.6, 1.6) alone would look fine.
        let (c, s) = (0.5f64.sqrt(), 0.5f64.sqrt());
        let (iyy, izz, iyz) = (c * c + 2.2 * s * s, s * s + 2.2 * c * c, (2.2 - 1.0) * c * s);
        let bad = format!("{{ixx: 1, iyy: {iyy}, izz: {izz}, ixy: 0, ixz: 0, iyz: {iyz}}}");
        let msg = error_of(&good_with("{ixx: 10, iyy: 10, izz: 10, ixy: 0, ixz: 0, iyz: 0}", &bad));
        assert_contains(&msg, &["bad.yaml: base.inertia: ", "triangle inequality"]);
    }

    #[test]
    fn rejects_duplicate_arm_name() {
        let arm = "  - name: left\n    links:\n      - name: other\n        joint: {}\n        \
                   mass: 1\n        com: [0, 0, 0]\n        inertia: {ixx: 1, iyy: 1, izz: 1, \
                   ixy: 0, ixz: 0, iyz: 0}\n    tip: {}\n";
        let text = format!("{}{arm}", good_with("", ""));
        let msg = error_of(&text);
        assert_contains(
            &msg,
            &["bad.yaml: arms[1].name: ", "duplicate arm name \"left\"", "arms[0]"],
        );
    }

    #[test]
    fn rejects_duplicate_link_name() {
        let msg = error_of(&good_with("name: elbow", "name: shoulder"));
        assert_contains(
            &msg,
            &[
                "bad.yaml: arms[0].links[1].name: ",
                "duplicate link name \"shoulder\"",
                "arms[0].links[0]",
            ],
        );
    }

    #[test]
    fn rejects_duplicate_link_name_across_arms() {
        let arm = "  - name: right\n    links:\n      - name: elbow\n        joint: {}\n        \
                   mass: 1\n        com: [0, 0, 0]\n        inertia: {ixx: 1, iyy: 1, izz: 1, \
                   ixy: 0, ixz: 0, iyz: 0}\n    tip: {}\n";
        let msg = error_of(&format!("{}{arm}", good_with("", "")));
        assert_contains(&msg, &["bad.yaml: arms[1].links[0].name: ", "duplicate link name"]);
    }

    #[test]
    fn rejects_invalid_robot_name() {
        for bad in [
            "Test_bot",
            "1bot",
            "test-bot",
            "\"\"",
            "_bot",
            "\"bot x\"",
            "mod",
            "self",
        ] {
            let msg = error_of(&good_with("name: test_bot", &format!("name: {bad}")));
            assert_contains(&msg, &["bad.yaml: name: invalid robot name"]);
        }
        RobotDescription::from_yaml(&good_with("name: test_bot", "name: r2_d2"), "ok.yaml").unwrap();
    }

    #[test]
    fn rejects_invalid_arm_and_link_names() {
        let msg = error_of(&good_with("name: left", "name: \"left arm\""));
        assert_contains(&msg, &["bad.yaml: arms[0].name: invalid name \"left arm\""]);
        let msg = error_of(&good_with("name: elbow", "name: \"\""));
        assert_contains(&msg, &["bad.yaml: arms[0].links[1].name: invalid name"]);
        let text = good_with("name: elbow", "name: Elbow_2");
        RobotDescription::from_yaml(&text, "ok.yaml").unwrap();
    }

    #[test]
    fn rejects_zero_arms() {
        let end = good_with("", "").find("arms:").unwrap();
        let text = format!("{}arms: []\n", &good_with("", "")[..end]);
        let msg = error_of(&text);
        assert_contains(&msg, &["bad.yaml: arms: ", "at least one arm"]);
    }

    #[test]
    fn rejects_an_arm_with_no_links() {
        let text = "name: r\nbase: {mass: 1, com: [0, 0, 0], inertia: {ixx: 1, iyy: 1, izz: 1, \
                    ixy: 0, ixz: 0, iyz: 0}}\narms:\n  - {name: a, links: [], tip: {}}\n";
        let msg = error_of(text);
        assert_contains(&msg, &["bad.yaml: arms[0].links: ", "at least one link"]);
    }

    /// A joint's origin and axis in the base frame.
    type Joint = (Vector3<f64>, Vector3<f64>);

    /// Joint origins and axes, and the tip position, at q = 0, in the base frame.
    fn home_chain(arm: &Arm) -> (Vec<Joint>, Vector3<f64>) {
        let (mut r, mut p) = (Matrix3::identity(), Vector3::zeros());
        let mut joints = Vec::new();
        for link in &arm.links {
            p += r * Vector3::from(link.joint.xyz);
            r *= Matrix3::from_fn(|i, j| link.joint.rotation()[i][j]);
            joints.push((p, r * Vector3::z()));
        }
        (joints, p + r * Vector3::from(arm.tip.xyz))
    }

    /// Singular values (descending) of the fixed-base tip Jacobian at q = 0,
    /// and the tip position.
    fn home_singular_values(arm: &Arm) -> (Vec<f64>, Vector3<f64>) {
        let (joints, tip) = home_chain(arm);
        let jacobian = DMatrix::from_fn(6, joints.len(), |i, k| {
            let (origin, axis) = joints[k];
            let linear = axis.cross(&(tip - origin));
            if i < 3 { linear[i] } else { axis[i - 3] }
        });
        let mut sv: Vec<f64> = jacobian.svd(false, false).singular_values.iter().copied().collect();
        sv.sort_by(|a, b| b.total_cmp(a));
        (sv, tip)
    }

    fn load(path: &str) -> RobotDescription {
        RobotDescription::from_file(path).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn two_arm_6dof_is_the_papers_robot() {
        let robot = load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/two_arm_6dof.yaml"));
        assert_eq!(robot.name, "two_arm_6dof");
        assert_eq!(robot.dof(), 12);
        assert_eq!(robot.base.mass, 400.0);
        assert_eq!(robot.base.inertia.ixx, 150.0);
        assert!((robot.total_mass() - 488.0).abs() < 1e-9);
        for (arm, y) in robot.arms.iter().zip([0.5, -0.5]) {
            assert_eq!(arm.links.len(), 6);
            let (sv, tip) = home_singular_values(arm);
            assert!((tip - Vector3::new(1.87, y, -0.88)).norm() < 1e-12, "{tip}");
            assert!(sv[5] > 0.3, "{}: home is near a singularity: {sv:?}", arm.name);
            assert!(arm.links.iter().all(|l| l.joint.rpy.iter().all(|a| a.is_exact())));
        }
    }

    #[test]
    fn one_arm_6dof_loads_and_home_is_regular() {
        let robot = load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/one_arm_6dof.yaml"));
        assert_eq!(robot.name, "one_arm_6dof");
        assert_eq!(robot.dof(), 6);
        assert_eq!(robot.base.mass, 200.0);
        let (sv, _) = home_singular_values(&robot.arms[0]);
        assert!(sv[5] > 0.3, "home is near a singularity: {sv:?}");
    }

    #[test]
    fn three_arm_mixed_covers_the_general_case() {
        let robot = load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/three_arm_mixed.yaml"
        ));
        assert_eq!(robot.name, "three_arm_mixed");
        assert_eq!(robot.dof(), 17);
        let joints: Vec<usize> = robot.arms.iter().map(|a| a.links.len()).collect();
        assert_eq!(joints, [7, 6, 4]);
        let links: Vec<&Link> = robot.arms.iter().flat_map(|a| &a.links).collect();
        assert!(links.iter().any(|l| l.joint.rpy.iter().any(|a| !a.is_exact())));
        assert!(links.iter().any(|l| l.body.com[1] != 0.0 && l.body.com[2] != 0.0));
        let products = |i: &Inertia| i.ixy != 0.0 && i.ixz != 0.0 && i.iyz != 0.0;
        assert!(products(&robot.base.inertia) && robot.base.com != [0.0; 3]);
        assert!(links.iter().any(|l| products(&l.body.inertia)));
        for arm in &robot.arms {
            let (sv, _) = home_singular_values(arm);
            let rank = arm.links.len().min(6);
            assert!(sv[rank - 1] > 0.2, "{}: {sv:?}", arm.name);
        }
    }

    #[test]
    fn every_robot_file_is_valid() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots");
        let mut count = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "yaml" || e == "yml") {
                RobotDescription::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
        assert!(count >= 3, "found {count} robot files in {dir}");
    }

    #[test]
    fn principal_moments_are_the_sorted_eigenvalues() {
        let inertia = Inertia {
            ixx: 2.0,
            iyy: 3.0,
            izz: 1.0,
            ixy: 0.0,
            ixz: 0.0,
            iyz: 0.0,
        };
        let m = principal_moments(&inertia);
        for (got, want) in m.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{m:?}");
        }
    }
}
