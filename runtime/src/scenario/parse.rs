//! Reading `scenarios/*.yaml` into a [`Scenario`].
//!
//! The YAML is deserialised into private raw structs that deny unknown
//! fields (serde_yaml then names the field path, line and column of unknown,
//! missing and mistyped fields), then converted and validated against the
//! robot the scenario names, field by field.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

use super::{ControllerSpec, InitialState, JointRates, MAX_STEPS, Rate, Scenario, ScenarioError};
use crate::capture::spec::{RawGrasp, RawSensors, RawTarget, capture_spec};
use crate::control::base::BaseControlParams;
use crate::control::{ArmImpedance, ImpedanceConfig, SingularityAction, SingularityPolicy, Task};
use crate::description::RobotDescription;
use crate::input_error::Check;
use crate::number_or_list::NumberOrList;
use crate::sim::{Load, LoadFrame, LoadKind};

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a scenario: a mapping with `name`, `robot`, `duration`, `integrator` and optional `description`, `initial`, `controller`, `base_control`, `target`, `grasp`, `sensors`, `loads`, `outputs`"
)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: Option<String>,
    robot: String,
    duration: f64,
    integrator: RawIntegrator,
    #[serde(default)]
    initial: RawInitial,
    #[serde(default)]
    controller: Option<RawController>,
    #[serde(default)]
    base_control: Option<BaseControlParams>,
    #[serde(default)]
    target: Option<RawTarget>,
    #[serde(default)]
    grasp: Option<RawGrasp>,
    #[serde(default)]
    sensors: Option<RawSensors>,
    #[serde(default)]
    loads: Vec<RawLoad>,
    #[serde(default)]
    outputs: RawOutputs,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum Method {
    Rk4,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an integrator: a mapping with `step` (s) and optional `method: rk4`"
)]
struct RawIntegrator {
    #[serde(default, rename = "method")]
    _method: Option<Method>,
    step: f64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    q: Option<PerJoint>,
    base_position: Option<[f64; 3]>,
    base_attitude: Option<[f64; 4]>,
    base_velocity: Option<[f64; 3]>,
    base_angular_velocity: Option<[f64; 3]>,
    joint_rates: Option<PerJoint>,
}

/// `controller: {impedance: {...}}` (the only kind for now).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    impedance: RawImpedance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawImpedance {
    rate: RawRate,
    mass: NumberOrList,
    damping: NumberOrList,
    stiffness: NumberOrList,
    #[serde(default)]
    translation_only: bool,
    #[serde(default)]
    arms: BTreeMap<String, RawArmImpedance>,
    #[serde(default)]
    singularity: Option<RawSingularity>,
    #[serde(default)]
    post_grasp: Option<RawArmImpedance>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArmImpedance {
    mass: Option<NumberOrList>,
    damping: Option<NumberOrList>,
    stiffness: Option<NumberOrList>,
    translation_only: Option<bool>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum RawAction {
    Stop,
    Damped,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSingularity {
    threshold: f64,
    action: RawAction,
    damping: Option<f64>,
}

/// One of `tip`, `base`, `joint_torques` (a map with exactly one key).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    tip: Option<RawTipLoad>,
    base: Option<RawBaseLoad>,
    joint_torques: Option<RawJointTorques>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTipLoad {
    arm: String,
    #[serde(default)]
    force: [f64; 3],
    #[serde(default)]
    torque: [f64; 3],
    #[serde(default)]
    from: f64,
    until: Option<f64>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum RawFrame {
    Inertial,
    Base,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBaseLoad {
    #[serde(default)]
    force: [f64; 3],
    #[serde(default)]
    torque: [f64; 3],
    frame: Option<RawFrame>,
    #[serde(default)]
    from: f64,
    until: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJointTorques {
    amplitude: NumberOrList,
    frequency: NumberOrList,
    phase: Option<NumberOrList>,
    #[serde(default)]
    from: f64,
    until: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutputs {
    #[serde(default = "one")]
    decimation: usize,
}

impl Default for RawOutputs {
    fn default() -> Self {
        RawOutputs { decimation: 1 }
    }
}

fn one() -> usize {
    1
}

/// An arm's own gain if it has one, else the shared one; with its field name.
fn choose_gain<'n>(
    field: &str,
    arm: &str,
    what: &str,
    shared: &'n NumberOrList,
    own: Option<&'n NumberOrList>,
) -> (String, &'n [f64]) {
    match own {
        Some(v) => (format!("{field}.arms.{arm}.{what}"), v.as_slice()),
        None => (format!("{field}.{what}"), shared.as_slice()),
    }
}

/// A control rate: Hz, or `continuous`.
enum RawRate {
    Hz(f64),
    Continuous,
}

impl<'de> Deserialize<'de> for RawRate {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawRate;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a rate in Hz or `continuous`")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawRate, E> {
                Ok(RawRate::Hz(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawRate, E> {
                Ok(RawRate::Hz(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawRate, E> {
                Ok(RawRate::Hz(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawRate, E> {
                match v {
                    "continuous" => Ok(RawRate::Continuous),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// Values for every joint: one flat list, a mapping from arm names to
/// lists, or a keyword.
enum PerJoint {
    Flat(Vec<f64>),
    PerArm(Vec<(String, Vec<f64>)>),
    Keyword(String),
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PerJoint;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of n numbers or a mapping from arm names to lists")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PerJoint, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(PerJoint::Flat(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PerJoint, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, Vec<f64>>()? {
                    out.push((k, v));
                }
                Ok(PerJoint::PerArm(out))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<PerJoint, E> {
                Ok(PerJoint::Keyword(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

impl Scenario {
    /// Reads, parses and validates a scenario file; the robot path in it is
    /// relative to the scenario file's folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::io(&file, source))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_yaml(&text, &file, dir)
    }

    /// Parses and validates a scenario given as YAML text; `file` names it in
    /// errors and `dir` is the folder the robot path is relative to.
    pub fn from_yaml(text: &str, file: &str, dir: &Path) -> Result<Self, ScenarioError> {
        let raw: RawScenario = crate::yaml_error::parse(text).map_err(|e| ScenarioError::yaml(file, e))?;
        Reader { check: Check { file } }.scenario(raw, dir)
    }
}

/// Validation, with the scenario file's name for the errors.
struct Reader<'a> {
    check: Check<'a>,
}

impl Reader<'_> {
    fn scenario(&self, raw: RawScenario, dir: &Path) -> Result<Scenario, ScenarioError> {
        if raw.name.is_empty()
            || !raw
                .name
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_')
        {
            return Err(self.check.err(
                "name",
                format!(
                    "must match [a-z0-9_]+ (it names the output folder), got '{}'",
                    crate::yaml_error::shown(&raw.name)
                ),
            ));
        }
        let robot_file = dir.join(&raw.robot);
        let robot = RobotDescription::from_file(&robot_file).map_err(|e| self.check.err("robot", e.to_string()))?;
        let step = self.check.positive("integrator.step", raw.integrator.step)?;
        let duration = self.check.positive("duration", raw.duration)?;
        if duration / step > MAX_STEPS as f64 {
            return Err(self.check.err(
                "duration",
                format!(
                    "{duration} s at a step of {step} s is {:.3e} integrator steps, more than the {MAX_STEPS:.0e} a run may take",
                    duration / step
                ),
            ));
        }
        self.whole_multiple("duration", duration, step, "integrator steps")?;
        let controller = raw.controller.map(|c| self.controller(c, &robot, step)).transpose()?;
        let capture = capture_spec(self.check.file, raw.target, raw.grasp, raw.sensors, &robot)?;
        self.capture_fits(capture.is_some(), controller.as_ref())?;
        if let Some(b) = &raw.base_control {
            b.validate().map_err(|e| self.check.err(e.field, e.message))?;
        }
        let loads = raw
            .loads
            .into_iter()
            .enumerate()
            .map(|(i, l)| self.load(i, l, &robot))
            .collect::<Result<_, _>>()?;
        if raw.outputs.decimation == 0 {
            return Err(self.check.err("outputs.decimation", "must be >= 1"));
        }
        Ok(Scenario {
            name: raw.name,
            description: raw.description,
            file: self.check.file.to_string(),
            initial: self.initial(raw.initial, &robot)?,
            robot_file,
            robot,
            controller,
            base_control: raw.base_control,
            capture,
            step,
            duration,
            loads,
            decimation: raw.outputs.decimation,
        })
    }

    /// A finite 3-vector (position, velocity, force, ...) within +-1e9: far
    /// beyond, the tips' positions (r0 + R0 p) lose the millimetres the
    /// contact and the impedance act on.
    fn vector(&self, field: &str, v: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            let at = format!("{field}[{i}]");
            if self.check.finite(&at, *x)?.abs() > 1e9 {
                return Err(self
                    .check
                    .err(at, format!("must be within +-1e9 (SI units), got {x:?}")));
            }
        }
        Ok(Vector3::from(v))
    }

    /// `a / b` must be a whole number >= 1.
    fn whole_multiple(&self, field: &str, a: f64, b: f64, of: &str) -> Result<usize, ScenarioError> {
        let ratio = a / b;
        let whole = ratio.round();
        if whole >= 1.0 && (ratio - whole).abs() <= 1e-9 * whole {
            Ok(whole as usize)
        } else {
            Err(self
                .check
                .err(field, format!("must be a whole number of {of} ({a} / {b} = {ratio})")))
        }
    }

    fn initial(&self, raw: RawInitial, robot: &RobotDescription) -> Result<InitialState, ScenarioError> {
        let q = match raw.q {
            None => vec![0.0; robot.dof()],
            Some(values) => self.per_joint("initial.q", values, robot)?,
        };
        let joint_rates = match raw.joint_rates {
            None => JointRates::Given(vec![0.0; robot.dof()]),
            Some(PerJoint::Keyword(k)) if k == "tips_at_rest" => JointRates::TipsAtRest,
            Some(values) => JointRates::Given(self.per_joint("initial.joint_rates", values, robot)?),
        };
        let attitude = raw.base_attitude.unwrap_or([1.0, 0.0, 0.0, 0.0]);
        for (i, x) in attitude.iter().enumerate() {
            self.check.finite(&format!("initial.base_attitude[{i}]"), *x)?;
        }
        let norm = attitude.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(self.check.err(
                "initial.base_attitude",
                format!("must be a unit quaternion [w, x, y, z] (norm {norm})"),
            ));
        }
        Ok(InitialState {
            base_position: self.vector("initial.base_position", raw.base_position.unwrap_or_default())?,
            base_attitude: attitude.map(|x| x / norm),
            base_velocity: self.vector("initial.base_velocity", raw.base_velocity.unwrap_or_default())?,
            base_angular_velocity: self.vector(
                "initial.base_angular_velocity",
                raw.base_angular_velocity.unwrap_or_default(),
            )?,
            q,
            joint_rates,
        })
    }

    /// n values from a flat list or from lists per arm (missing arms: zeros).
    fn per_joint(&self, field: &str, values: PerJoint, robot: &RobotDescription) -> Result<Vec<f64>, ScenarioError> {
        let n = robot.dof();
        let out = match values {
            PerJoint::Flat(v) => {
                if v.len() != n {
                    return Err(self.check.err(
                        field,
                        format!("robot {} has {n} joints, got {} values", robot.name, v.len()),
                    ));
                }
                v
            }
            PerJoint::PerArm(arms) => {
                let mut out = vec![0.0; n];
                for (name, v) in arms {
                    let (start, arm) = self.arm_offset(&format!("{field}.{name}"), &name, robot)?;
                    if v.len() != arm.links.len() {
                        return Err(self.check.err(
                            format!("{field}.{name}"),
                            format!("arm '{name}' has {} joints, got {} values", arm.links.len(), v.len()),
                        ));
                    }
                    out[start..start + v.len()].copy_from_slice(&v);
                }
                out
            }
            PerJoint::Keyword(k) => {
                let rest = if field.ends_with("joint_rates") {
                    ", or `tips_at_rest`"
                } else {
                    ""
                };
                return Err(self.check.err(
                    field,
                    format!("expected a list of {n} numbers or a mapping by arm{rest}, got '{k}'"),
                ));
            }
        };
        for (i, x) in out.iter().enumerate() {
            self.check.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok(out)
    }

    /// The index of the arm called `name`.
    fn arm_index(&self, field: &str, name: &str, robot: &RobotDescription) -> Result<usize, ScenarioError> {
        robot.arms.iter().position(|a| a.name == name).ok_or_else(|| {
            let names: Vec<_> = robot.arms.iter().map(|a| a.name.as_str()).collect();
            self.check.err(
                field,
                format!("robot {} has no arm '{name}' (arms: {})", robot.name, names.join(", ")),
            )
        })
    }

    /// The first joint index and the arm called `name`.
    fn arm_offset<'r>(
        &self,
        field: &str,
        name: &str,
        robot: &'r RobotDescription,
    ) -> Result<(usize, &'r crate::description::Arm), ScenarioError> {
        let a = self.arm_index(field, name, robot)?;
        let start = robot.arms[..a].iter().map(|x| x.links.len()).sum();
        Ok((start, &robot.arms[a]))
    }

    fn controller(
        &self,
        raw: RawController,
        robot: &RobotDescription,
        step: f64,
    ) -> Result<ControllerSpec, ScenarioError> {
        let imp = raw.impedance;
        let field = "controller.impedance";
        let rate = match imp.rate {
            RawRate::Continuous => Rate::Continuous,
            RawRate::Hz(hz) => {
                let hz = self.check.positive(&format!("{field}.rate"), hz)?;
                let every = self.whole_multiple(
                    &format!("{field}.rate"),
                    1.0 / hz,
                    step,
                    "integrator steps per control period",
                )?;
                Rate::Sampled { hz, every }
            }
        };
        for name in imp.arms.keys() {
            self.arm_index(&format!("{field}.arms.{name}"), name, robot)?;
        }
        let arms = robot
            .arms
            .iter()
            .map(|arm| {
                let over = imp.arms.get(&arm.name);
                let translation = over.and_then(|o| o.translation_only).unwrap_or(imp.translation_only);
                let task = if translation { Task::Translation } else { Task::Full };
                let choose = |what, shared, own| choose_gain(field, &arm.name, what, shared, own);
                let (mf, mv) = choose("mass", &imp.mass, over.and_then(|o| o.mass.as_ref()));
                let (df, dv) = choose("damping", &imp.damping, over.and_then(|o| o.damping.as_ref()));
                let (kf, kv) = choose("stiffness", &imp.stiffness, over.and_then(|o| o.stiffness.as_ref()));
                Ok(ArmImpedance {
                    mass: self.gains(&mf, mv, task, true, 1.0)?,
                    damping: self.gains(&df, dv, task, false, 0.0)?,
                    stiffness: self.gains(&kf, kv, task, false, 0.0)?,
                    task,
                })
            })
            .collect::<Result<Vec<_>, ScenarioError>>()?;
        for (arm, a) in robot.arms.iter().zip(&arms) {
            let dim = a.task.dim();
            if arm.links.len() < dim {
                return Err(self.check.err(
                    field,
                    format!(
                        "arm '{}' has {} joints, fewer than the {dim} tip coordinates of its impedance{}",
                        arm.name,
                        arm.links.len(),
                        if dim == 6 {
                            "; set translation_only: true to control the tip position only"
                        } else {
                            ""
                        }
                    ),
                ));
            }
        }
        let post_grasp = imp.post_grasp.map(|p| self.post_grasp(&p, &arms)).transpose()?;
        let singularity = match imp.singularity {
            None => SingularityPolicy {
                threshold: 1e-3,
                action: SingularityAction::Stop,
            },
            Some(s) => self.singularity(s)?,
        };
        Ok(ControllerSpec {
            impedance: ImpedanceConfig { arms, singularity },
            rate,
            post_grasp,
        })
    }

    /// The post-grasp impedance of every arm: the given gains, each arm's
    /// own where one is missing.
    fn post_grasp(&self, raw: &RawArmImpedance, arms: &[ArmImpedance]) -> Result<Vec<ArmImpedance>, ScenarioError> {
        let field = "controller.impedance.post_grasp";
        if raw.translation_only.is_some() {
            return Err(self.check.err(
                format!("{field}.translation_only"),
                "the task cannot change at the grasp; set translation_only on the impedance itself",
            ));
        }
        arms.iter()
            .map(|a| {
                let gains = |what: &str, v: &Option<NumberOrList>, mass: bool, fill: f64, own: [f64; 6]| match v {
                    Some(v) => self.gains(&format!("{field}.{what}"), v.as_slice(), a.task, mass, fill),
                    None => Ok(own),
                };
                Ok(ArmImpedance {
                    mass: gains("mass", &raw.mass, true, 1.0, a.mass)?,
                    damping: gains("damping", &raw.damping, false, 0.0, a.damping)?,
                    stiffness: gains("stiffness", &raw.stiffness, false, 0.0, a.stiffness)?,
                    task: a.task,
                })
            })
            .collect()
    }

    /// A capture needs an impedance controller; post-grasp gains need a capture.
    fn capture_fits(&self, capture: bool, controller: Option<&ControllerSpec>) -> Result<(), ScenarioError> {
        match (capture, controller) {
            (true, None) => Err(self.check.err(
                "controller",
                "a capture (`target`, `grasp`) needs `controller.impedance`: the tips follow the handles under impedance control",
            )),
            (false, Some(c)) if c.post_grasp.is_some() => Err(self.check.err(
                "controller.impedance.post_grasp",
                "applies once the hands hold a target: the scenario has no `target`",
            )),
            _ => Ok(()),
        }
    }

    /// Diagonal gains from a scalar or a list of 6 (3 for translation only);
    /// `fill` pads the unused rotational entries.
    fn gains(&self, field: &str, v: &[f64], task: Task, mass: bool, fill: f64) -> Result<[f64; 6], ScenarioError> {
        let values = match v {
            [x] => [*x; 6].to_vec(),
            v if v.len() == 6 || (task == Task::Translation && v.len() == 3) => v.to_vec(),
            v => {
                let want = if task == Task::Translation { "3 or 6" } else { "6" };
                return Err(self
                    .check
                    .err(field, format!("expected a number or {want} numbers, got {}", v.len())));
            }
        };
        let mut out = [fill; 6];
        for (i, x) in values.iter().enumerate() {
            let ok = x.is_finite() && if mass { *x > 0.0 } else { *x >= 0.0 };
            if !ok {
                return Err(self.check.err(
                    field,
                    format!(
                        "entry {i} must be {} and finite, got {x}",
                        if mass { "> 0" } else { ">= 0" }
                    ),
                ));
            }
            out[i] = *x;
        }
        Ok(out)
    }

    fn singularity(&self, s: RawSingularity) -> Result<SingularityPolicy, ScenarioError> {
        let field = "controller.impedance.singularity";
        if !(s.threshold >= 0.0 && s.threshold.is_finite()) {
            return Err(self.check.err(
                format!("{field}.threshold"),
                format!("must be >= 0, got {}", s.threshold),
            ));
        }
        let action = match (s.action, s.damping) {
            (RawAction::Stop, None) => SingularityAction::Stop,
            (RawAction::Stop, Some(_)) => {
                return Err(self
                    .check
                    .err(format!("{field}.damping"), "is only used with `action: damped`"));
            }
            (RawAction::Damped, None) => {
                return Err(self
                    .check
                    .err(format!("{field}.damping"), "`action: damped` needs `damping` (> 0)"));
            }
            (RawAction::Damped, Some(d)) => SingularityAction::Damped {
                damping: self.check.positive(&format!("{field}.damping"), d)?,
            },
        };
        Ok(SingularityPolicy {
            threshold: s.threshold,
            action,
        })
    }

    fn window(&self, field: &str, from: f64, until: Option<f64>) -> Result<(f64, Option<f64>), ScenarioError> {
        if !(from >= 0.0 && from.is_finite()) {
            return Err(self
                .check
                .err(format!("{field}.from"), format!("must be >= 0, got {from}")));
        }
        if let Some(u) = until
            && !(u > from && u.is_finite())
        {
            return Err(self.check.err(
                format!("{field}.until"),
                format!("must be after `from` ({from}), got {u}"),
            ));
        }
        Ok((from, until))
    }

    fn load(&self, i: usize, raw: RawLoad, robot: &RobotDescription) -> Result<Load, ScenarioError> {
        let n = robot.dof();
        let (kind, from, until) = match (raw.tip, raw.base, raw.joint_torques) {
            (Some(t), None, None) => {
                let f = format!("loads[{i}].tip");
                let arm = self.arm_index(&format!("{f}.arm"), &t.arm, robot)?;
                let kind = LoadKind::Tip {
                    arm,
                    force: self.vector(&format!("{f}.force"), t.force)?,
                    torque: self.vector(&format!("{f}.torque"), t.torque)?,
                };
                let (from, until) = self.window(&f, t.from, t.until)?;
                (kind, from, until)
            }
            (None, Some(b), None) => {
                let f = format!("loads[{i}].base");
                let kind = LoadKind::Base {
                    force: self.vector(&format!("{f}.force"), b.force)?,
                    torque: self.vector(&format!("{f}.torque"), b.torque)?,
                    frame: match b.frame {
                        None | Some(RawFrame::Inertial) => LoadFrame::Inertial,
                        Some(RawFrame::Base) => LoadFrame::Base,
                    },
                };
                let (from, until) = self.window(&f, b.from, b.until)?;
                (kind, from, until)
            }
            (None, None, Some(j)) => {
                let f = format!("loads[{i}].joint_torques");
                let per_joint = |what: &str, v: NumberOrList, nonneg: bool| -> Result<Vec<f64>, ScenarioError> {
                    let field = format!("{f}.{what}");
                    let values = match v {
                        NumberOrList::Number(x) => vec![x; n],
                        NumberOrList::List(v) if v.len() == n => v,
                        NumberOrList::List(v) => {
                            return Err(self.check.err(
                                field,
                                format!("robot {} has {n} joints, got {} values", robot.name, v.len()),
                            ));
                        }
                        NumberOrList::Map(never) => match never {},
                    };
                    for (k, x) in values.iter().enumerate() {
                        if !x.is_finite() || (nonneg && *x < 0.0) {
                            return Err(self.check.err(
                                format!("{field}[{k}]"),
                                format!("must be finite{}, got {x}", if nonneg { " and >= 0" } else { "" }),
                            ));
                        }
                    }
                    Ok(values)
                };
                let kind = LoadKind::JointSine {
                    amplitude: per_joint("amplitude", j.amplitude, false)?,
                    frequency: per_joint("frequency", j.frequency, true)?,
                    phase: per_joint("phase", j.phase.unwrap_or(NumberOrList::Number(0.0)), false)?,
                };
                let (from, until) = self.window(&f, j.from, j.until)?;
                (kind, from, until)
            }
            _ => {
                return Err(self.check.err(
                    format!("loads[{i}]"),
                    "needs exactly one of `tip`, `base`, `joint_torques`",
                ));
            }
        };
        Ok(Load { kind, from, until })
    }
}
