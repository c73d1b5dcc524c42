//! Reading `robots/*.yaml` (SPEC section 2) into a [`RobotDescription`].
//!
//! The YAML is first deserialised into private raw structs that mirror the
//! file exactly and deny unknown fields, so that serde_yaml reports unknown,
//! missing and mistyped fields with their path, line and column. Every field
//! is required except the `xyz` and `rpy` of a placement, which default to
//! zeros. The raw structs are then converted to the public types and checked
//! by [`super::validate`].

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Mutex, PoisonError};

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};

use super::{Angle, Arm, DescriptionError, Inertia, Link, Placement, RigidBody, RobotDescription, validate};

impl RobotDescription {
    /// Reads, parses and validates a description file: YAML, or a URDF
    /// (`.urdf`, imported with the options of its companion file; see
    /// [`super::urdf::import_file`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, DescriptionError> {
        if path.as_ref().extension().is_some_and(|e| e == "urdf") {
            return super::urdf::import_file(path.as_ref())
                .map(|i| i.description)
                .map_err(|e| DescriptionError::Import {
                    file: path.as_ref().display().to_string(),
                    message: e.to_string(),
                });
        }
        let file = path.as_ref().display().to_string();
        let text = std::fs::read_to_string(path.as_ref()).map_err(|source| DescriptionError::io(&file, source))?;
        Self::from_yaml_recalled(&text, &file)
    }

    /// [`from_yaml`](Self::from_yaml), remembered for the last few files
    /// read (by name and text, so an edited file is parsed again): each run
    /// of a study parses its scenario, whose robot file is the same for all.
    fn from_yaml_recalled(text: &str, file: &str) -> Result<Self, DescriptionError> {
        const KEPT: usize = 8;
        static PARSED: Mutex<VecDeque<(String, String, RobotDescription)>> = Mutex::new(VecDeque::new());
        let parsed = || PARSED.lock().unwrap_or_else(PoisonError::into_inner);
        let recall = |kept: &VecDeque<(String, String, RobotDescription)>| {
            kept.iter()
                .find(|(f, t, _)| f == file && t == text)
                .map(|(_, _, robot)| robot.clone())
        };
        if let Some(robot) = recall(&parsed()) {
            return Ok(robot);
        }
        // Parsed without the lock, so other threads' reads do not wait; a
        // thread that parsed the same file meanwhile has kept it already.
        let robot = Self::from_yaml(text, file)?;
        let mut kept = parsed();
        if recall(&kept).is_none() {
            if kept.len() == KEPT {
                kept.pop_front();
            }
            kept.push_back((file.to_owned(), text.to_owned(), robot.clone()));
        }
        Ok(robot)
    }

    /// Parses and validates a description given as YAML text; `file` names it
    /// in error messages.
    pub fn from_yaml(text: &str, file: &str) -> Result<Self, DescriptionError> {
        let raw: RawRobot = crate::yaml_error::parse(text).map_err(|err| DescriptionError::yaml(file, err))?;
        let robot = RobotDescription::from(raw);
        validate::validate(&robot, file)?;
        Ok(robot)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a robot: a mapping with `name`, `base`, `arms`")]
struct RawRobot {
    name: String,
    base: RawBody,
    arms: Vec<RawArm>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a body: a mapping with `mass`, `com`, `inertia`")]
struct RawBody {
    mass: f64,
    com: [f64; 3],
    inertia: RawInertia,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an inertia: a mapping with `ixx`, `iyy`, `izz`, `ixy`, `ixz`, `iyz`"
)]
struct RawInertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    ixy: f64,
    ixz: f64,
    iyz: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "an arm: a mapping with `name`, `links`, `tip`")]
struct RawArm {
    name: String,
    links: Vec<RawLink>,
    tip: RawPlacement,
}

/// A link: the joint placement and the body's mass properties side by side
/// (serde's `flatten` does not combine with `deny_unknown_fields`).
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a link: a mapping with `name`, `joint`, `mass`, `com`, `inertia`"
)]
struct RawLink {
    name: String,
    joint: RawPlacement,
    mass: f64,
    com: [f64; 3],
    inertia: RawInertia,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a placement: a mapping with optional `xyz`, `rpy`")]
struct RawPlacement {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [RawAngle; 3],
}

/// An angle written as a number of radians or as text such as `pi/2`.
#[derive(Default)]
struct RawAngle(Angle);

impl<'de> Deserialize<'de> for RawAngle {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(AngleVisitor).map(RawAngle)
    }
}

struct AngleVisitor;

impl Visitor<'_> for AngleVisitor {
    type Value = Angle;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an angle: radians, or text such as `pi/2`, `-3*pi/4`, `90deg`")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Angle, E> {
        Ok(Angle::from(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Angle, E> {
        Ok(Angle::from(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Angle, E> {
        Ok(Angle::from(v as f64))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Angle, E> {
        Angle::parse(v).map_err(E::custom)
    }
}

impl From<RawRobot> for RobotDescription {
    fn from(raw: RawRobot) -> Self {
        RobotDescription {
            name: raw.name,
            base: body(raw.base.mass, raw.base.com, raw.base.inertia),
            arms: raw.arms.into_iter().map(Arm::from).collect(),
        }
    }
}

impl From<RawArm> for Arm {
    fn from(raw: RawArm) -> Self {
        Arm {
            name: raw.name,
            links: raw.links.into_iter().map(Link::from).collect(),
            tip: raw.tip.into(),
        }
    }
}

impl From<RawLink> for Link {
    fn from(raw: RawLink) -> Self {
        Link {
            name: raw.name,
            joint: raw.joint.into(),
            body: body(raw.mass, raw.com, raw.inertia),
        }
    }
}

impl From<RawPlacement> for Placement {
    fn from(raw: RawPlacement) -> Self {
        Placement {
            xyz: raw.xyz,
            rpy: raw.rpy.map(|a| a.0),
        }
    }
}

impl From<RawInertia> for Inertia {
    fn from(r: RawInertia) -> Self {
        Inertia {
            ixx: r.ixx,
            iyy: r.iyy,
            izz: r.izz,
            ixy: r.ixy,
            ixz: r.ixz,
            iyz: r.iyz,
        }
    }
}

fn body(mass: f64, com: [f64; 3], inertia: RawInertia) -> RigidBody {
    RigidBody {
        mass,
        com,
        inertia: inertia.into(),
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A valid one-arm, two-link robot; tests replace parts of it.
    pub(crate) const GOOD: &str = "\
name: test_bot
base:
  mass: 100.0
  com: [0.0, 0.0, 0.0]
  inertia: {ixx: 10, iyy: 10, izz: 10, ixy: 0, ixz: 0, iyz: 0}
arms:
  - name: left
    links:
      - name: shoulder
        joint: {xyz: [0.5, 0.0, 0.0], rpy: [0, 0, 0]}
        mass: 5.0
        com: [0.0, 0.0, 0.1]
        inertia: {ixx: 0.1, iyy: 0.1, izz: 0.05, ixy: 0, ixz: 0, iyz: 0}
      - name: elbow
        joint: {xyz: [0, 0, 0.2], rpy: [-pi/2, 0, 90deg]}
        mass: 3.0
        com: [0.3, 0.0, 0.0]
        inertia: {ixx: 0.01, iyy: 0.2, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}
    tip: {xyz: [0.6, 0, 0]}
";

    /// `GOOD` with the first occurrence of `from` replaced by `to`.
    pub(crate) fn good_with(from: &str, to: &str) -> String {
        assert!(GOOD.contains(from), "{from:?} is not in GOOD");
        GOOD.replacen(from, to, 1)
    }

    /// The error of parsing `text` as `bad.yaml`, as one line.
    pub(crate) fn error_of(text: &str) -> String {
        let err = RobotDescription::from_yaml(text, "bad.yaml").expect_err("should be rejected");
        let line = err.to_string();
        assert!(line.starts_with("bad.yaml"), "{line}");
        assert!(!line.contains('\n'), "{line}");
        line
    }

    #[test]
    fn parses_the_good_robot() {
        let robot = RobotDescription::from_yaml(GOOD, "good.yaml").unwrap();
        assert_eq!(robot.name, "test_bot");
        assert_eq!(robot.dof(), 2);
        assert_eq!(robot.total_mass(), 108.0);
        let elbow = &robot.arms[0].links[1];
        assert_eq!(elbow.joint.xyz, [0.0, 0.0, 0.2]);
        assert_eq!(elbow.joint.rpy[0], Angle::pi_fraction(-1, 2).unwrap());
        assert_eq!(elbow.joint.rpy[2], Angle::pi_fraction(1, 2).unwrap());
        assert_eq!(elbow.body.inertia.iyy, 0.2);
        assert_eq!(robot.arms[0].tip.xyz, [0.6, 0.0, 0.0]);
    }

    /// A file read again gives its description again, and an edited file
    /// (or a bad one) is not answered from what was read before.
    #[test]
    fn a_file_read_again_is_parsed_again_when_it_changed() {
        let path = std::env::temp_dir().join(format!("spacearm_recalled_{}.yaml", std::process::id()));
        let read = |text: &str| {
            std::fs::write(&path, text).unwrap();
            RobotDescription::from_file(&path)
        };
        let good = RobotDescription::from_yaml(GOOD, "good.yaml").unwrap();
        assert_eq!(read(GOOD).unwrap(), good);
        assert_eq!(read(GOOD).unwrap(), good);
        let heavier = read(&good_with("mass: 100.0", "mass: 120.0")).unwrap();
        assert_eq!(heavier.total_mass(), 128.0);
        assert!(read(&good_with("mass: 100.0", "mass: -1.0")).is_err());
        assert_eq!(read(GOOD).unwrap(), good);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn placement_xyz_and_rpy_default_to_zero() {
        let robot = RobotDescription::from_yaml(GOOD, "good.yaml").unwrap();
        assert_eq!(robot.arms[0].tip.rpy, [Angle::ZERO; 3]);
        let text = good_with("joint: {xyz: [0.5, 0.0, 0.0], rpy: [0, 0, 0]}", "joint: {}");
        let robot = RobotDescription::from_yaml(&text, "good.yaml").unwrap();
        assert_eq!(robot.arms[0].links[0].joint, Placement::IDENTITY);
    }

    #[test]
    fn exact_rotation_has_exact_zeros() {
        let robot = RobotDescription::from_yaml(GOOD, "good.yaml").unwrap();
        let r = robot.arms[0].links[1].joint.rotation();
        assert_eq!(r, [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]);
    }

    #[test]
    fn rejects_unknown_field_with_location() {
        let msg = error_of(&good_with("mass: 3.0", "mas: 3.0"));
        assert!(msg.starts_with("bad.yaml:16:9: "), "{msg}");
        assert!(msg.contains("arms[0].links[1]"), "{msg}");
        assert!(msg.contains("unknown field `mas`"), "{msg}");
        let msg = error_of(&good_with("tip: {xyz", "tip: {rot: 1, xyz"));
        assert!(
            msg.contains("arms[0].tip") && msg.contains("unknown field `rot`"),
            "{msg}"
        );
    }

    #[test]
    fn rejects_missing_field() {
        let msg = error_of(&good_with("  mass: 100.0\n", ""));
        assert!(msg.contains("base") && msg.contains("missing field `mass`"), "{msg}");
        let msg = error_of(&good_with("    tip: {xyz: [0.6, 0, 0]}\n", ""));
        assert!(msg.contains("arms[0]") && msg.contains("missing field `tip`"), "{msg}");
        let msg = error_of(&good_with(", iyz: 0}", "}"));
        assert!(
            msg.contains("base.inertia") && msg.contains("missing field `iyz`"),
            "{msg}"
        );
    }

    #[test]
    fn rejects_non_numeric_value_with_line() {
        let msg = error_of(&good_with("mass: 5.0", "mass: abc"));
        assert!(msg.starts_with("bad.yaml:11:15: "), "{msg}");
        assert!(msg.contains("arms[0].links[0].mass"), "{msg}");
        assert!(msg.contains("invalid type: string \"abc\", expected f64"), "{msg}");
    }

    #[test]
    fn rejects_malformed_angle_with_line() {
        let msg = error_of(&good_with("rpy: [-pi/2, 0, 90deg]", "rpy: [-pi/2, 0, pi/0]"));
        assert!(msg.starts_with("bad.yaml:15:"), "{msg}");
        assert!(msg.contains("arms[0].links[1].joint.rpy[2]"), "{msg}");
        assert!(msg.contains("invalid angle 'pi/0'"), "{msg}");
    }

    #[test]
    fn rejects_wrong_vector_length() {
        let msg = error_of(&good_with("com: [0.3, 0.0, 0.0]", "com: [0.3, 0.0]"));
        assert!(msg.starts_with("bad.yaml:17:14: "), "{msg}");
        assert!(msg.contains("arms[0].links[1].com"), "{msg}");
        assert!(msg.contains("invalid length 2"), "{msg}");
    }

    #[test]
    fn rejects_duplicate_key() {
        let msg = error_of(&good_with("  mass: 100.0\n", "  mass: 100.0\n  mass: 1.0\n"));
        assert!(msg.contains("base") && msg.contains("duplicate field `mass`"), "{msg}");
    }

    #[test]
    fn rejects_yaml_syntax_errors_and_empty_files() {
        let msg = error_of("name: [unclosed\n");
        assert!(msg.starts_with("bad.yaml:"), "{msg}");
        let msg = error_of("");
        assert!(msg.contains("missing field `name`"), "{msg}");
    }

    #[test]
    fn rejects_unreadable_file() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/no/such/robot.yaml");
        let err = RobotDescription::from_file(path).unwrap_err();
        assert!(matches!(err, DescriptionError::Io { .. }), "{err:?}");
        assert_eq!(err.file(), path);
        let msg = err.to_string();
        assert!(msg.starts_with(path) && msg.contains("cannot read"), "{msg}");
        let dir = env!("CARGO_MANIFEST_DIR");
        let msg = RobotDescription::from_file(dir).unwrap_err().to_string();
        assert!(msg.starts_with(dir) && msg.contains("cannot read"), "{msg}");
    }
}
