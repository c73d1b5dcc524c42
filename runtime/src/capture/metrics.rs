//! The metrics of a capture run, gathered sample by sample, and the
//! `summary.json` they make.
//!
//! [`CaptureProbe`] is a [`Sink`] that sees every integrator step (the
//! capture's simulation logs every step) and forwards every `decimation`-th
//! sample, and the last, to the sink that records. Definitions (inertial
//! frame throughout):
//!
//! | key | definition |
//! |---|---|
//! | `success` | every hand closed, the run reached its end, and `final_target_rate_deg_s` < the scenario's `grasp.success_rate_deg_s` |
//! | `completed` | the run reached the end of its duration (no singularity stop, no divergence) |
//! | `time_to_grasp_s` | when the last hand closed (the references freeze) |
//! | `peak_contact_force_n`, `peak_contact_torque_nm` | largest \|f\|, \|n\| of any hand's contact wrench (true, not the noisy reading) |
//! | `max_base_position_dev_m`, `max_base_attitude_dev_deg` | largest \|r0(t) - r0(0)\|, angle of R0(t) R0(0)^T |
//! | `final_base_position_dev_m`, `final_base_attitude_dev_deg` | the same at the end |
//! | `final_target_rate_deg_s` | \|w\| of the target at the end |
//! | `rate_settling_time_s` | from the grasp to the last instant the target's rate was at or above the success threshold (0: never after the grasp) |
//! | `thruster_impulse_ns`, `thruster_angular_impulse_nms`, `thruster_pulses` | fuel: integral of \|F_c\| over the force channels, of \|T_c\| over the torque channels, pulses of all channels |
//! | `peak_joint_torque_nm` | largest \|tau_j\| |
//! | `min_singular_value_jh` | smallest sigma_min(Jh*) seen by the controller |
//! | `momentum_error` | bookkeeping: max over the run of \|P(t) - P(0) - J(t)\| over the largest \|P_robot\| + \|P_target\| + \|J\| of the run, with P = [p; L] the 6-D momentum (linear, and angular about the inertial origin; SI units, so angular momentum weighs as linear momentum times a metre), P(t) that of robot plus target, J the external impulse (thrusters and scheduled loads) |

use std::any::Any;

use nalgebra::{UnitQuaternion, Vector3};
use serde_json::{Map, Value, json};

use super::sequence::{CONTACT_IMPULSE, CaptureWorld};
use super::target::{self, TargetState};
use crate::control::base::FuelMetrics;
use crate::dynamics::momentum::Momentum;
use crate::sim::{Sample, Sink};

/// A per-run metric of a capture: a column of a study's `runs.csv` and a
/// key of `summary.json`, named once here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Metric {
    TimeToGrasp,
    PeakContactForce,
    PeakContactTorque,
    MaxBasePositionDev,
    MaxBaseAttitudeDev,
    FinalTargetRate,
    ThrusterImpulse,
    PeakJointTorque,
    MinSingularValueJh,
    MomentumError,
}

impl Metric {
    /// Every metric, in `runs.csv` order.
    pub const ALL: [Metric; 10] = [
        Metric::TimeToGrasp,
        Metric::PeakContactForce,
        Metric::PeakContactTorque,
        Metric::MaxBasePositionDev,
        Metric::MaxBaseAttitudeDev,
        Metric::FinalTargetRate,
        Metric::ThrusterImpulse,
        Metric::PeakJointTorque,
        Metric::MinSingularValueJh,
        Metric::MomentumError,
    ];

    /// Its name, with the unit: the column of `runs.csv`.
    pub const fn name(self) -> &'static str {
        match self {
            Metric::TimeToGrasp => "time_to_grasp_s",
            Metric::PeakContactForce => "peak_contact_force_n",
            Metric::PeakContactTorque => "peak_contact_torque_nm",
            Metric::MaxBasePositionDev => "max_base_position_dev_m",
            Metric::MaxBaseAttitudeDev => "max_base_attitude_dev_deg",
            Metric::FinalTargetRate => "final_target_rate_deg_s",
            Metric::ThrusterImpulse => "thruster_impulse_ns",
            Metric::PeakJointTorque => "peak_joint_torque_nm",
            Metric::MinSingularValueJh => "min_singular_value_jh",
            Metric::MomentumError => "momentum_error",
        }
    }
}

/// Where the run started.
#[derive(Debug, Clone, Copy)]
struct Start {
    r0: Vector3<f64>,
    attitude: UnitQuaternion<f64>,
    momentum: Momentum,
}

/// A running maximum and the last value.
#[derive(Debug, Clone, Copy, Default)]
struct Peak {
    max: f64,
    last: f64,
}

impl Peak {
    fn push(&mut self, x: f64) {
        self.max = self.max.max(x);
        self.last = x;
    }
}

/// What the probe has seen so far.
#[derive(Debug, Clone, Default)]
struct Tally {
    start: Option<Start>,
    t: f64,
    base_position: Peak,
    base_attitude: Peak,
    force: f64,
    torque: f64,
    joint_torque: f64,
    sigma: Option<f64>,
    momentum_error: f64,
    momentum_scale: f64,
    rate: f64,
    last_above: Option<f64>,
    grasp: Option<f64>,
}

/// A sink that measures a capture and forwards the logged samples.
pub struct CaptureProbe<L> {
    log: L,
    decimation: usize,
    step: f64,
    steps: usize,
    tally: Tally,
}

impl<L: Sink> CaptureProbe<L> {
    /// A probe of a run of `steps` steps of `step` seconds that forwards
    /// every `decimation`-th sample (and the last) to `log`.
    pub fn new(log: L, decimation: usize, step: f64, steps: usize) -> Self {
        CaptureProbe {
            log,
            decimation: decimation.max(1),
            step,
            steps,
            tally: Tally::default(),
        }
    }
}

/// The largest |.| of the three force (0) or torque (3) components of any hand.
fn peak_of(tips: &[[f64; 6]], first: usize) -> f64 {
    tips.iter()
        .map(|w| Vector3::new(w[first], w[first + 1], w[first + 2]).norm())
        .fold(0.0, f64::max)
}

impl Tally {
    fn momentum(&mut self, s: &Sample<'_>, world: &CaptureWorld, start: &Start) {
        let extra = s.state.extra();
        let target = world.body().momentum(&TargetState::read(&extra[..target::STATES]));
        let (lin, ang) = s.state.impulse();
        let c = &extra[CONTACT_IMPULSE];
        let external = [
            lin - Vector3::new(c[0], c[1], c[2]),
            ang - Vector3::new(c[3], c[4], c[5]),
        ];
        let robot = [s.momentum.linear, s.momentum.angular];
        let total = [robot[0] + target.linear, robot[1] + target.angular];
        let total0 = [start.momentum.linear, start.momentum.angular];
        let tgt = [target.linear, target.angular];
        let norm6 = |v: [Vector3<f64>; 2]| (v[0].norm_squared() + v[1].norm_squared()).sqrt();
        let err = norm6([0, 1].map(|i| total[i] - total0[i] - external[i]));
        let scale = norm6(robot) + norm6(tgt) + norm6(external);
        self.momentum_error = self.momentum_error.max(err);
        self.momentum_scale = self.momentum_scale.max(scale);
    }

    fn record(&mut self, s: &Sample<'_>, world: &CaptureWorld) {
        let extra = s.state.extra();
        let target_state = TargetState::read(&extra[..target::STATES]);
        let start = *self.start.get_or_insert_with(|| {
            let t = world.body().momentum(&target_state);
            Start {
                r0: s.state.r0(),
                attitude: s.state.attitude(),
                momentum: Momentum {
                    linear: s.momentum.linear + t.linear,
                    angular: s.momentum.angular + t.angular,
                },
            }
        });
        self.t = s.t;
        self.base_position.push((s.state.r0() - start.r0).norm());
        self.base_attitude
            .push((s.state.attitude() * start.attitude.inverse()).angle().to_degrees());
        self.force = self.force.max(peak_of(&s.loads.tips, 0));
        self.torque = self.torque.max(peak_of(&s.loads.tips, 3));
        self.joint_torque = s.tau.iter().fold(self.joint_torque, |m, t| m.max(t.abs()));
        self.sigma = s.min_singular_value_below(self.sigma);
        self.momentum(s, world, &start);
        self.rate = target_state.angular_velocity_body.norm();
        self.grasp = world.grasp_time();
        if self.rate >= world.success_rate() {
            self.last_above = Some(s.t);
        }
    }
}

impl<L: Sink> Sink for CaptureProbe<L> {
    fn record(&mut self, sample: &Sample<'_>) {
        if let Some(world) = (sample.environment as &dyn Any).downcast_ref::<CaptureWorld>() {
            self.tally.record(sample, world);
        }
        let k = (sample.t / self.step).round() as usize;
        if k.is_multiple_of(self.decimation) || k == self.steps {
            self.log.record(sample);
        }
    }
}

/// The outcome of one capture run (module docs for the definitions).
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureReport {
    /// Grasped, run to the end, and the target's final rate below the threshold.
    pub success: bool,
    /// Why not, when not.
    pub reason: Option<String>,
    /// Whether the run reached the end of its duration.
    pub completed: bool,
    /// Time reached, s.
    pub duration_s: f64,
    /// When every hand held the target, s.
    pub time_to_grasp_s: Option<f64>,
    /// Largest contact force, N.
    pub peak_contact_force_n: f64,
    /// Largest contact torque, N m.
    pub peak_contact_torque_nm: f64,
    /// Largest base displacement, m.
    pub max_base_position_dev_m: f64,
    /// Largest base rotation, deg.
    pub max_base_attitude_dev_deg: f64,
    /// Base displacement at the end, m.
    pub final_base_position_dev_m: f64,
    /// Base rotation at the end, deg.
    pub final_base_attitude_dev_deg: f64,
    /// The target's rate at the end, deg/s.
    pub final_target_rate_deg_s: f64,
    /// From the grasp until the rate stayed below the threshold, s.
    pub rate_settling_time_s: Option<f64>,
    /// Fuel of the force channels, N s.
    pub thruster_impulse_ns: f64,
    /// Fuel of the torque channels, N m s.
    pub thruster_angular_impulse_nms: f64,
    /// Pulses over all channels.
    pub thruster_pulses: u64,
    /// Largest joint torque, N m.
    pub peak_joint_torque_nm: f64,
    /// Smallest sigma_min(Jh*).
    pub min_singular_value_jh: Option<f64>,
    /// Relative momentum bookkeeping error.
    pub momentum_error: f64,
}

impl<L> CaptureProbe<L> {
    /// The log the probe forwards to.
    pub fn into_log(self) -> L {
        self.log
    }

    /// The report, from the probe's tally, the jets' counters and how the run ended.
    pub fn report(&self, fuel: Option<&FuelMetrics>, stopped: Option<String>, threshold_deg_s: f64) -> CaptureReport {
        let stopped_early = stopped.clone();
        let t = &self.tally;
        let rate = t.rate.to_degrees();
        let settling = t
            .grasp
            .filter(|_| rate < threshold_deg_s)
            .map(|g| t.last_above.map_or(0.0, |a| (a - g).max(0.0)));
        let reason = stopped.or_else(|| match t.grasp {
            None => Some("the hands did not grasp the target".to_string()),
            Some(_) if rate >= threshold_deg_s => Some(format!(
                "the target still turns at {rate:.3} deg/s at the end (threshold {threshold_deg_s} deg/s)"
            )),
            Some(_) => None,
        });
        let fuel = fuel.copied().unwrap_or_default();
        CaptureReport {
            success: reason.is_none(),
            completed: stopped_early.is_none(),
            reason,
            duration_s: t.t,
            time_to_grasp_s: t.grasp,
            peak_contact_force_n: t.force,
            peak_contact_torque_nm: t.torque,
            max_base_position_dev_m: t.base_position.max,
            max_base_attitude_dev_deg: t.base_attitude.max,
            final_base_position_dev_m: t.base_position.last,
            final_base_attitude_dev_deg: t.base_attitude.last,
            final_target_rate_deg_s: rate,
            rate_settling_time_s: settling,
            thruster_impulse_ns: fuel.force_impulse_ns(),
            thruster_angular_impulse_nms: fuel.torque_impulse_nms(),
            thruster_pulses: fuel.total_pulses(),
            peak_joint_torque_nm: t.joint_torque,
            min_singular_value_jh: t.sigma,
            momentum_error: if t.momentum_scale > 0.0 {
                t.momentum_error / t.momentum_scale
            } else {
                t.momentum_error
            },
        }
    }
}

impl CaptureReport {
    /// The per-run metrics, in `runs.csv` order ([`Metric::ALL`]); NaN
    /// where the run did not get there.
    pub fn metrics(&self) -> Vec<(Metric, f64)> {
        Metric::ALL.iter().map(|&m| (m, self.value(m))).collect()
    }

    /// The value of metric `m` (NaN where the run did not get there).
    pub fn value(&self, m: Metric) -> f64 {
        match m {
            Metric::TimeToGrasp => self.time_to_grasp_s.unwrap_or(f64::NAN),
            Metric::PeakContactForce => self.peak_contact_force_n,
            Metric::PeakContactTorque => self.peak_contact_torque_nm,
            Metric::MaxBasePositionDev => self.max_base_position_dev_m,
            Metric::MaxBaseAttitudeDev => self.max_base_attitude_dev_deg,
            Metric::FinalTargetRate => self.final_target_rate_deg_s,
            Metric::ThrusterImpulse => self.thruster_impulse_ns,
            Metric::PeakJointTorque => self.peak_joint_torque_nm,
            Metric::MinSingularValueJh => self.min_singular_value_jh.unwrap_or(f64::NAN),
            Metric::MomentumError => self.momentum_error,
        }
    }

    /// Further metrics of `summary.json`.
    pub fn extra_metrics(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("duration_s", self.duration_s),
            ("final_base_position_dev_m", self.final_base_position_dev_m),
            ("final_base_attitude_dev_deg", self.final_base_attitude_dev_deg),
            ("rate_settling_time_s", self.rate_settling_time_s.unwrap_or(f64::NAN)),
            ("thruster_angular_impulse_nms", self.thruster_angular_impulse_nms),
            ("thruster_pulses", self.thruster_pulses as f64),
        ]
    }

    /// `summary.json`: `success`, `reason` (when failed) and every metric
    /// (null where the run did not get there).
    pub fn to_json(&self) -> Value {
        let mut map = Map::new();
        map.insert("success".into(), json!(self.success));
        map.insert("completed".into(), json!(self.completed));
        if let Some(r) = &self.reason {
            map.insert("reason".into(), json!(r));
        }
        let metrics = self.metrics().into_iter().map(|(m, v)| (m.name(), v));
        for (k, v) in metrics.chain(self.extra_metrics()) {
            let value = if v.is_finite() { json!(v) } else { Value::Null };
            map.insert(k.into(), value);
        }
        Value::Object(map)
    }
}
