//! The scenario sections of a capture — `target`, `grasp`, `sensors` — read
//! from YAML and validated (schema in [`super`]).

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use serde::Deserialize;

use super::grasp::{Contact, Envelope};
use super::sensor::SensorSpec;
use crate::description::RobotDescription;
use crate::input_error::{Check, InputError};

/// The target as the scenario gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, target axes, kg m^2.
    pub inertia: Matrix3<f64>,
    /// Attitude at t = 0, target -> inertial.
    pub attitude: UnitQuaternion<f64>,
    /// Centre of mass at t = 0 relative to the centre of the handles, inertial, m.
    pub com: Vector3<f64>,
    /// Velocity of the centre of mass at t = 0, inertial, m/s.
    pub velocity: Vector3<f64>,
    /// Unit spin axis at t = 0, inertial.
    pub spin_axis: Vector3<f64>,
    /// Spin rate at t = 0, rad/s.
    pub spin_rate: f64,
    /// Per arm (robot order): where the controller believes its handle is
    /// at t = 0, relative to the arm's initial tip pose.
    pub handles: Vec<HandleOffset>,
    /// Where every handle really is relative to where the controller
    /// believes it is (its grasp-point estimate), target frame, m.
    pub grasp_offset: Vector3<f64>,
}

/// A handle's pose at t = 0 relative to its arm's initial tip pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandleOffset {
    /// x_H(0) - x_h(0), inertial, m.
    pub position: Vector3<f64>,
    /// Rotation vector of R_H(0) R_h(0)^T, inertial, rad.
    pub rotation: Vector3<f64>,
}

/// The grasp as the scenario gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspSpec {
    /// The closed hands' spring-damper.
    pub contact: Contact,
    /// The capture envelope.
    pub envelope: Envelope,
    /// Time inside the envelope before a hand closes, s.
    pub dwell: f64,
    /// Success: the target's rate at the end below this, rad/s.
    pub success_rate: f64,
}

/// Everything a capture adds to a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureSpec {
    /// The target.
    pub target: TargetSpec,
    /// The grasp.
    pub grasp: GraspSpec,
    /// The force/torque sensors.
    pub sensors: SensorSpec,
}

/// `target:` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTarget {
    mass: f64,
    inertia: RawInertia,
    #[serde(default)]
    attitude: Option<[f64; 4]>,
    #[serde(default)]
    com: [f64; 3],
    #[serde(default)]
    velocity: [f64; 3],
    spin_axis: [f64; 3],
    spin_rate_deg_s: f64,
    #[serde(default)]
    handles: BTreeMap<String, RawHandle>,
    #[serde(default)]
    grasp_offset: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    #[serde(default)]
    iyz: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHandle {
    #[serde(default)]
    offset: [f64; 3],
    #[serde(default)]
    rotation_deg: [f64; 3],
}

/// `grasp:` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGrasp {
    stiffness: RawPair,
    damping: RawPair,
    envelope: RawEnvelope,
    dwell: f64,
    #[serde(default = "default_success_rate")]
    success_rate_deg_s: f64,
}

fn default_success_rate() -> f64 {
    0.1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPair {
    force: f64,
    torque: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnvelope {
    position: f64,
    angle_deg: f64,
    velocity: f64,
    rate_deg_s: f64,
}

/// `sensors:` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensors {
    force: RawForceSensor,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawForceSensor {
    #[serde(default)]
    noise_std_n: f64,
    #[serde(default)]
    noise_std_nm: f64,
    #[serde(default)]
    noise_seed: u64,
    #[serde(default)]
    filter_hz: Option<f64>,
}

/// Validation of the capture sections, with the scenario file's name for
/// the errors.
struct Reader<'a> {
    check: Check<'a>,
}

impl Reader<'_> {
    fn inertia(&self, raw: &RawInertia) -> Result<Matrix3<f64>, InputError> {
        let i = Matrix3::new(
            raw.ixx, raw.ixy, raw.ixz, raw.ixy, raw.iyy, raw.iyz, raw.ixz, raw.iyz, raw.izz,
        );
        let eig = i.symmetric_eigen().eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        let sum = eig.sum();
        let physical = i.iter().all(|x| x.is_finite()) && lo > 0.0 && 2.0 * hi <= sum * (1.0 + 1e-9);
        if physical {
            Ok(i)
        } else {
            Err(self.check.err(
                "target.inertia",
                format!(
                    "must be positive definite with principal moments satisfying the triangle inequality, got principal moments {:?}",
                    eig.as_slice()
                ),
            ))
        }
    }

    fn attitude(&self, q: Option<[f64; 4]>) -> Result<UnitQuaternion<f64>, InputError> {
        let [w, x, y, z] = q.unwrap_or([1.0, 0.0, 0.0, 0.0]);
        let norm = (w * w + x * x + y * y + z * z).sqrt();
        if norm.is_finite() && (norm - 1.0).abs() <= 1e-6 {
            Ok(UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)))
        } else {
            Err(self.check.err(
                "target.attitude",
                format!("must be a unit quaternion [w, x, y, z] (norm {norm})"),
            ))
        }
    }

    fn handles(
        &self,
        raw: BTreeMap<String, RawHandle>,
        robot: &RobotDescription,
    ) -> Result<Vec<HandleOffset>, InputError> {
        let mut out = vec![HandleOffset::default(); robot.arms.len()];
        for (name, h) in raw {
            let field = format!("target.handles.{name}");
            let Some(a) = robot.arms.iter().position(|a| a.name == name) else {
                let names: Vec<_> = robot.arms.iter().map(|a| a.name.as_str()).collect();
                return Err(self.check.err(
                    field,
                    format!("robot {} has no arm '{name}' (arms: {})", robot.name, names.join(", ")),
                ));
            };
            out[a] = HandleOffset {
                position: self.check.finite_vector(&format!("{field}.offset"), h.offset)?,
                rotation: self
                    .check
                    .finite_vector(&format!("{field}.rotation_deg"), h.rotation_deg)?
                    .map(f64::to_radians),
            };
        }
        Ok(out)
    }

    fn target(&self, raw: RawTarget, robot: &RobotDescription) -> Result<TargetSpec, InputError> {
        let axis = self.check.finite_vector("target.spin_axis", raw.spin_axis)?;
        if axis.norm() < 1e-9 {
            return Err(self.check.err("target.spin_axis", "must not be the zero vector"));
        }
        let rate = self.check.finite("target.spin_rate_deg_s", raw.spin_rate_deg_s)?;
        Ok(TargetSpec {
            mass: self.check.positive("target.mass", raw.mass)?,
            inertia: self.inertia(&raw.inertia)?,
            attitude: self.attitude(raw.attitude)?,
            com: self.check.finite_vector("target.com", raw.com)?,
            velocity: self.check.finite_vector("target.velocity", raw.velocity)?,
            spin_axis: axis.normalize(),
            spin_rate: rate.to_radians(),
            handles: self.handles(raw.handles, robot)?,
            grasp_offset: self.check.finite_vector("target.grasp_offset", raw.grasp_offset)?,
        })
    }

    fn grasp(&self, raw: RawGrasp) -> Result<GraspSpec, InputError> {
        let e = &raw.envelope;
        Ok(GraspSpec {
            contact: Contact {
                stiffness_force: self.check.positive("grasp.stiffness.force", raw.stiffness.force)?,
                stiffness_torque: self.check.positive("grasp.stiffness.torque", raw.stiffness.torque)?,
                damping_force: self.check.non_negative("grasp.damping.force", raw.damping.force)?,
                damping_torque: self.check.non_negative("grasp.damping.torque", raw.damping.torque)?,
            },
            envelope: Envelope {
                position: self.check.positive("grasp.envelope.position", e.position)?,
                angle: self
                    .check
                    .positive("grasp.envelope.angle_deg", e.angle_deg)?
                    .to_radians(),
                velocity: self.check.positive("grasp.envelope.velocity", e.velocity)?,
                rate: self
                    .check
                    .positive("grasp.envelope.rate_deg_s", e.rate_deg_s)?
                    .to_radians(),
            },
            dwell: self.check.non_negative("grasp.dwell", raw.dwell)?,
            success_rate: self
                .check
                .positive("grasp.success_rate_deg_s", raw.success_rate_deg_s)?
                .to_radians(),
        })
    }

    fn sensors(&self, raw: Option<RawSensors>) -> Result<SensorSpec, InputError> {
        let Some(raw) = raw else {
            return Ok(SensorSpec::default());
        };
        let f = raw.force;
        Ok(SensorSpec {
            force_noise_std: self.check.non_negative("sensors.force.noise_std_n", f.noise_std_n)?,
            torque_noise_std: self.check.non_negative("sensors.force.noise_std_nm", f.noise_std_nm)?,
            noise_seed: f.noise_seed,
            filter_hz: f
                .filter_hz
                .map(|hz| self.check.positive("sensors.force.filter_hz", hz))
                .transpose()?,
        })
    }
}

/// The capture sections of scenario `file`: all of `target` and `grasp`,
/// or neither (then `sensors` must be absent too).
pub(crate) fn capture_spec(
    file: &str,
    target: Option<RawTarget>,
    grasp: Option<RawGrasp>,
    sensors: Option<RawSensors>,
    robot: &RobotDescription,
) -> Result<Option<CaptureSpec>, InputError> {
    let check = Check { file };
    let reader = Reader { check };
    match (target, grasp) {
        (Some(t), Some(g)) => Ok(Some(CaptureSpec {
            target: reader.target(t, robot)?,
            grasp: reader.grasp(g)?,
            sensors: reader.sensors(sensors)?,
        })),
        (None, None) if sensors.is_none() => Ok(None),
        (None, None) => Err(check.err("sensors", "the force/torque sensors need a `target` and a `grasp`")),
        (Some(_), None) => Err(check.err("grasp", "a `target` needs a `grasp` (how the hands hold it)")),
        (None, Some(_)) => Err(check.err("target", "a `grasp` needs a `target` to hold")),
    }
}
