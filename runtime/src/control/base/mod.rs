//! Jet control of the base (SPEC section 3, paper eq. 39 and Fig. 3).
//!
//! ```text
//!  base pose deviation      PID per inertial axis        R0^T          pseudo-rate        on/off
//!  (inertial frame)  ---->  u = kp e + ki Ie + kd e' ---> to base axes ---> modulator ---> thrusters ---> Fb = [F0; T0]
//!                           (pid.rs, eq. 39)                            (modulator.rs)  (thrusters.rs)
//! ```
//!
//! - Errors (inertial frame): e_r = r_ref - r0 (position of the base-frame
//!   origin), e_phi = -phi with phi = log(R0 R_ref^T) the rotation vector of
//!   the attitude error (inertial components, as the tips' orientation
//!   deviation). Their rates: the inertial velocity error (r0' = R0 v0) and
//!   the inertial angular-rate error (R0 w0); the rate of the rotation vector
//!   is replaced by the angular rate itself, exact to first order in phi and
//!   free of the singularity of d(phi)/dt at |phi| = pi.
//! - Six PIDs (x, y, z force; x, y, z torque, inertial axes) with gains from
//!   pole placement on the rigid-body model of [`RigidBodyPlant`] (see
//!   [`pid`] for the formulas).
//! - The inertial force and torque demands are turned into base axes,
//!   F_b = R0^T F, T_b = R0^T T, because the thrusters are fixed on the base.
//! - Demand scaling: channel c is fed r_c = Km F_b,c / F_max,c. The
//!   pseudo-rate modulator's average output is then about
//!   (1 + Tm s) F_b,c / F_max,c (the paper's approximation), i.e. the average
//!   thrust follows the demand in the linear range, up to the offset described
//!   in [`modulator`]. The dead zone in thrust units is (U_on/Km) F_max
//!   (1 N and 1 N m with the defaults), full-on saturation is reached at
//!   (1 + U_off/Km) F_max.
//! - Thrusters: +-10 N per force axis and +-10 N m per torque axis along the
//!   base axes by default. The applied wrench [F0; T0] (base-frame components,
//!   at the base-frame origin) is the output and is the Fb the impedance
//!   controller feeds forward.
//!
//! The controller is sampled: call [`BaseController::update`] once per
//! controller period with that period (never at integrator stages: the
//! modulator and the integral are stateful); the returned wrench is held
//! (zero-order hold) until the next call. `update` does not allocate.
//!
//! # Scenario YAML
//!
//! ```yaml
//! base_control:                      # every field optional; defaults shown
//!   translation: {bandwidth: 0.5, damping: 0.7, integral_ratio: 1.0}   # rad/s, -, -
//!   rotation:    {bandwidth: 1.0, damping: 0.7, integral_ratio: 1.0}
//!   modulator:   {km: 4.5, tm: 0.15, u_on: 0.45, u_off: 0.15}
//!   thrust_n: 10                     # or [fx, fy, fz]
//!   torque_nm: 10                    # or [tx, ty, tz]
//!   magnitude_error: [0, 0, 0, 0, 0, 0]   # relative, per channel
//!   design_with_modulator_lead: false     # keep 1 + Tm s in the design plant
//!   plant: {mass: 400, inertia: [150, 150, 150]}   # optional override of the model
//! ```
//!
//! Inside `translation` / `rotation`, `bandwidth` and `damping` are required.
//!
//! # Closed-loop figures (defaults, `runtime/tests/modulator.rs`)
//!
//! A free rigid body of 400 kg and 150 kg m^2 (gains: translation kp = 240 N/m,
//! ki = 50 N/(m s), kd = 480 N s/m; rotation kp = 360 N m/rad,
//! ki = 150 N m/(rad s), kd = 360 N m s/rad), 1 kHz, starting 5 deg and 14 cm
//! off: the attitude is within 0.5 deg after 5.5 s. With no disturbance it
//! then settles into a two-sided limit cycle of |phi| <= 0.27 deg,
//! |dr| <= 7.4 mm, |w| <= 0.09 deg/s. The dead zone alone would give a
//! dead band of (U_on/Km) F_max / kp = 0.16 deg and 4.2 mm; the integral keeps
//! pushing inside the dead band until a minimum pulse (10 ms, an impulse bit of
//! 0.10 N s or N m s) fires, which sets the larger figure. Under a constant
//! disturbance inside the dead zone (0.5 N, 0.5 N m) the integral holds the
//! demand at the firing threshold and the cycle becomes one-sided and much
//! tighter (|phi| < 0.001 deg), spending exactly the disturbance's impulse.

pub mod modulator;
pub mod pid;
pub mod thrusters;

use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};
use serde::de::Deserializer;
use serde::ser::{SerializeTuple, Serializer};
use serde::{Deserialize, Serialize};

use crate::number_or_list::{NumberOrList, deserialize_number_or_list};

pub use modulator::{Modulator, ModulatorParams, duty_cycle, static_characteristic};
pub use pid::{ChannelDesign, Pid, PidGains};
pub use thrusters::{FuelMetrics, Thrusters};

/// A rejected parameter: the field path and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ParamError {
    /// Field path, e.g. `base_control.modulator.u_off`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl ParamError {
    /// A new error for `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        ParamError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Three per-axis values, written in YAML as one number (all axes) or a list
/// of three.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerAxis(pub [f64; 3]);

impl<'de> Deserialize<'de> for PerAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: NumberOrList = deserialize_number_or_list(d, "a number or a list of 3 numbers (x, y, z)", Some(3))?;
        Ok(PerAxis(match v {
            NumberOrList::Number(x) => [x; 3],
            // Exactly three: the length is checked as they are read.
            NumberOrList::List(v) => [v[0], v[1], v[2]],
            NumberOrList::Map(never) => match never {},
        }))
    }
}

impl Serialize for PerAxis {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(3)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

fn check_per_axis(field: &str, v: &PerAxis, what: &str) -> Result<(), ParamError> {
    for (i, x) in v.0.iter().enumerate() {
        if !x.is_finite() || *x <= 0.0 {
            return Err(ParamError::new(
                field,
                format!("{what} must be finite and > 0, got {x} (axis {})", ["x", "y", "z"][i]),
            ));
        }
    }
    Ok(())
}

/// The rigid-body model the gains are designed on: the mass for the three
/// translation channels and, per inertial axis, the moment of inertia about
/// that axis for the rotation channels.
///
/// The thrusters move the whole robot, so the natural choice is the total
/// mass and the inertia of the locked system; [`RigidBodyPlant::from_inertia_matrix`]
/// takes a base-frame inertia matrix and the reference attitude.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBodyPlant {
    /// Mass, kg.
    pub mass: f64,
    /// Moments of inertia about the inertial x, y, z axes, kg m^2.
    pub inertia: PerAxis,
}

impl RigidBodyPlant {
    /// The plant of a body with `mass` and inertia matrix `inertia_base`
    /// (base-frame components) held at `reference` (base -> inertial): the
    /// diagonal of R_ref I R_ref^T.
    pub fn from_inertia_matrix(mass: f64, inertia_base: &Matrix3<f64>, reference: &UnitQuaternion<f64>) -> Self {
        let r = reference.to_rotation_matrix();
        let i = r.matrix() * inertia_base * r.matrix().transpose();
        RigidBodyPlant {
            mass,
            inertia: PerAxis([i[(0, 0)], i[(1, 1)], i[(2, 2)]]),
        }
    }

    /// The locked system (every joint frozen) of a robot with mass matrix
    /// `m` (SPEC section 3), held at `reference`: the total mass `M[0][0]`,
    /// and the inertia about the system's centre of mass c, from the base
    /// block `Hb = [m 1, -m [c]x; m [c]x, I_o]` (about the base origin, base
    /// axes): `I_c = I_o - m (|c|^2 1 - c c^T)`.
    pub fn locked(m: &DMatrix<f64>, reference: &UnitQuaternion<f64>) -> Self {
        let mass = m[(0, 0)];
        let c = Vector3::new(m[(5, 1)], m[(3, 2)], m[(4, 0)]) / mass;
        let i_o = Matrix3::from_fn(|i, j| m[(3 + i, 3 + j)]);
        let i_c = i_o - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        Self::from_inertia_matrix(mass, &i_c, reference)
    }

    /// Check the model; `prefix` is the field path used in messages.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        if !self.mass.is_finite() || self.mass <= 0.0 {
            return Err(ParamError::new(
                format!("{prefix}.mass"),
                format!("must be finite and > 0 kg, got {}", self.mass),
            ));
        }
        check_per_axis(&format!("{prefix}.inertia"), &self.inertia, "each moment of inertia")
    }
}

/// Parameters of the base jet control (the scenario's `base_control`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaseControlParams {
    /// Pole placement of the three translation channels.
    pub translation: ChannelDesign,
    /// Pole placement of the three rotation channels.
    pub rotation: ChannelDesign,
    /// The pseudo-rate modulator of every channel.
    pub modulator: ModulatorParams,
    /// Force thruster magnitudes along base x, y, z, N.
    pub thrust_n: PerAxis,
    /// Torque thruster magnitudes about base x, y, z, N m.
    pub torque_nm: PerAxis,
    /// Relative magnitude error per channel (forces x, y, z, torques x, y, z),
    /// unknown to the controller. Each > -1.
    pub magnitude_error: [f64; 6],
    /// Keep the modulator's 1 + Tm s in the plant of the pole placement.
    pub design_with_modulator_lead: bool,
    /// Override of the rigid-body model (default: the one the simulator
    /// derives from the robot).
    pub plant: Option<RigidBodyPlant>,
}

impl Default for BaseControlParams {
    fn default() -> Self {
        BaseControlParams {
            translation: ChannelDesign {
                bandwidth: 0.5,
                damping: 0.7,
                integral_ratio: 1.0,
            },
            rotation: ChannelDesign {
                bandwidth: 1.0,
                damping: 0.7,
                integral_ratio: 1.0,
            },
            modulator: ModulatorParams::default(),
            thrust_n: PerAxis([10.0; 3]),
            torque_nm: PerAxis([10.0; 3]),
            magnitude_error: [0.0; 6],
            design_with_modulator_lead: false,
            plant: None,
        }
    }
}

impl BaseControlParams {
    /// Field path prefix used in messages.
    pub const PREFIX: &'static str = "base_control";

    /// Check every field; the error names the field
    /// (`base_control.modulator.u_off: must be in [0, u_on) ...`).
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = Self::PREFIX;
        self.translation.validate(&format!("{p}.translation"))?;
        self.rotation.validate(&format!("{p}.rotation"))?;
        self.modulator.validate(&format!("{p}.modulator"))?;
        check_per_axis(&format!("{p}.thrust_n"), &self.thrust_n, "each thrust")?;
        check_per_axis(&format!("{p}.torque_nm"), &self.torque_nm, "each torque")?;
        for (c, e) in self.magnitude_error.iter().enumerate() {
            if !e.is_finite() || *e <= -1.0 {
                return Err(ParamError::new(
                    format!("{p}.magnitude_error"),
                    format!("each relative error must be finite and > -1, got {e} (channel {c})"),
                ));
            }
        }
        if let Some(plant) = &self.plant {
            plant.validate(&format!("{p}.plant"))?;
        }
        Ok(())
    }

    /// Nominal channel magnitudes: [Fx, Fy, Fz, Tx, Ty, Tz].
    pub fn magnitudes(&self) -> [f64; 6] {
        let (f, t) = (self.thrust_n.0, self.torque_nm.0);
        [f[0], f[1], f[2], t[0], t[1], t[2]]
    }
}

/// Where the base is to be held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseReference {
    /// Position of the base-frame origin, inertial, m.
    pub position: Vector3<f64>,
    /// Attitude, base -> inertial.
    pub attitude: UnitQuaternion<f64>,
    /// Velocity of the reference origin, inertial, m/s (zero for station keeping).
    pub velocity: Vector3<f64>,
    /// Angular velocity of the reference, inertial components, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl BaseReference {
    /// A reference fixed in inertial space.
    pub fn fixed(position: Vector3<f64>, attitude: UnitQuaternion<f64>) -> Self {
        BaseReference {
            position,
            attitude,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// What the base controller measures at a sampling instant: the deviations
/// (actual - reference) in the inertial frame, and the base attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseFeedback {
    /// r0 - r_ref, inertial, m.
    pub position_deviation: Vector3<f64>,
    /// r0' - v_ref, inertial, m/s.
    pub velocity_deviation: Vector3<f64>,
    /// phi = log(R0 R_ref^T), inertial components, rad.
    pub attitude_deviation: Vector3<f64>,
    /// R0 w0 - w_ref, inertial components, rad/s.
    pub rate_deviation: Vector3<f64>,
    /// The base attitude R0 (base -> inertial), to turn demands into base axes.
    pub attitude: UnitQuaternion<f64>,
}

impl BaseFeedback {
    /// From the base state in the SPEC conventions: `r0` inertial position,
    /// `q0` attitude (base -> inertial), `v0` and `w0` the linear and angular
    /// velocity in base-frame components.
    pub fn new(
        reference: &BaseReference,
        r0: &Vector3<f64>,
        q0: &UnitQuaternion<f64>,
        v0: &Vector3<f64>,
        w0: &Vector3<f64>,
    ) -> Self {
        BaseFeedback {
            position_deviation: r0 - reference.position,
            velocity_deviation: q0 * v0 - reference.velocity,
            attitude_deviation: crate::control::rotation::quaternion_rotation_vector(
                &(q0 * reference.attitude.inverse()),
            ),
            rate_deviation: q0 * w0 - reference.angular_velocity,
            attitude: *q0,
        }
    }
}

/// The base jet controller: 6 PIDs, 6 modulators, 6 thruster channels.
#[derive(Debug, Clone)]
pub struct BaseController {
    params: BaseControlParams,
    plant: RigidBodyPlant,
    pids: [Pid; 6],
    modulators: [Modulator; 6],
    thrusters: Thrusters,
    /// Input scale Km / F_max per channel.
    scale: [f64; 6],
    demand_inertial: [f64; 6],
    demand_base: [f64; 6],
}

impl BaseController {
    /// A controller at rest. `plant` is the default rigid-body model (the
    /// parameters' `plant` overrides it); `dt` the intended sampling period,
    /// checked against the modulator's minimum pulse width (at least two
    /// periods).
    pub fn new(params: &BaseControlParams, plant: &RigidBodyPlant, dt: f64) -> Result<Self, ParamError> {
        params.validate()?;
        let p = BaseControlParams::PREFIX;
        let plant = match params.plant {
            Some(own) => own,
            None => {
                plant.validate(&format!("{p}.plant (from the robot)"))?;
                *plant
            }
        };
        if !dt.is_finite() || dt <= 0.0 {
            return Err(ParamError::new(
                format!("{p} (controller rate)"),
                format!("the sampling period must be finite and > 0, got {dt}"),
            ));
        }
        let min_pulse = params.modulator.minimum_pulse_width();
        if min_pulse < 2.0 * dt {
            return Err(ParamError::new(
                format!("{p}.modulator"),
                format!(
                    "the minimum pulse width -tm ln(1 - (u_on - u_off)/km) = {min_pulse:.3e} s is shorter than two controller periods (2 x {dt} s): raise tm or u_on - u_off, or sample faster"
                ),
            ));
        }
        let lead = params.design_with_modulator_lead.then_some(params.modulator.tm);
        let magnitude = params.magnitudes();
        let f_lim = magnitude[..3].iter().copied().fold(f64::INFINITY, f64::min);
        let t_lim = magnitude[3..].iter().copied().fold(f64::INFINITY, f64::min);
        let design = |c: usize| -> Result<Pid, ParamError> {
            let (design, inertia, limit, name) = if c < 3 {
                (&params.translation, plant.mass, f_lim, "translation")
            } else {
                (&params.rotation, plant.inertia.0[c - 3], t_lim, "rotation")
            };
            let gains = PidGains::pole_placement(inertia, design, lead)
                .map_err(|m| ParamError::new(format!("{p}.{name}"), m))?;
            Ok(Pid::new(gains, limit))
        };
        let pids = [design(0)?, design(1)?, design(2)?, design(3)?, design(4)?, design(5)?];
        let mut thrusters = Thrusters::new(magnitude);
        thrusters.set_magnitude_error(params.magnitude_error);
        let km = params.modulator.km;
        Ok(BaseController {
            params: params.clone(),
            plant,
            pids,
            modulators: std::array::from_fn(|_| Modulator::new(params.modulator)),
            thrusters,
            scale: magnitude.map(|m| km / m),
            demand_inertial: [0.0; 6],
            demand_base: [0.0; 6],
        })
    }

    /// One sampling instant: PID on the deviations, demands into base axes,
    /// modulation, firing for `dt` seconds. Returns the applied base wrench
    /// [F0; T0] (base-frame components, at the base-frame origin), to be held
    /// over [t, t + dt] and fed forward as Fb.
    pub fn update(&mut self, dt: f64, feedback: &BaseFeedback) -> [f64; 6] {
        for i in 0..3 {
            self.demand_inertial[i] =
                self.pids[i].update(dt, -feedback.position_deviation[i], -feedback.velocity_deviation[i]);
            self.demand_inertial[3 + i] =
                self.pids[3 + i].update(dt, -feedback.attitude_deviation[i], -feedback.rate_deviation[i]);
        }
        let to_base = feedback.attitude.inverse();
        let d = &self.demand_inertial;
        let f = to_base * Vector3::new(d[0], d[1], d[2]);
        let t = to_base * Vector3::new(d[3], d[4], d[5]);
        self.demand_base = [f.x, f.y, f.z, t.x, t.y, t.z];
        let mut firing = [0i8; 6];
        for (c, y) in firing.iter_mut().enumerate() {
            *y = self.modulators[c].step(dt, self.scale[c] * self.demand_base[c]);
        }
        self.thrusters.fire(dt, firing)
    }

    /// The applied wrench of the last update [F0; T0].
    pub fn wrench(&self) -> &[f64; 6] {
        self.thrusters.wrench()
    }

    /// Channel states of the last update (-1, 0, +1).
    pub fn firing(&self) -> &[i8; 6] {
        self.thrusters.firing()
    }

    /// PID demands of the last update, inertial axes: [F; T].
    pub fn demand_inertial(&self) -> &[f64; 6] {
        &self.demand_inertial
    }

    /// The same demands in base axes (the modulators' inputs divided by
    /// Km / F_max).
    pub fn demand_base(&self) -> &[f64; 6] {
        &self.demand_base
    }

    /// Pulse and impulse counters.
    pub fn metrics(&self) -> &FuelMetrics {
        self.thrusters.metrics()
    }

    /// Gains per channel (x, y, z translation; x, y, z rotation).
    pub fn gains(&self) -> [PidGains; 6] {
        std::array::from_fn(|c| *self.pids[c].gains())
    }

    /// The PIDs (for their integral states).
    pub fn pids(&self) -> &[Pid; 6] {
        &self.pids
    }

    /// The modulators.
    pub fn modulators(&self) -> &[Modulator; 6] {
        &self.modulators
    }

    /// The parameters.
    pub fn params(&self) -> &BaseControlParams {
        &self.params
    }

    /// The rigid-body model the gains were designed on.
    pub fn plant(&self) -> &RigidBodyPlant {
        &self.plant
    }

    /// Set the relative thruster magnitude errors (Monte-Carlo), each > -1.
    pub fn set_magnitude_error(&mut self, error: [f64; 6]) {
        self.thrusters.set_magnitude_error(error);
    }

    /// Back to rest: integrals, modulators, thrusters and counters cleared.
    pub fn reset(&mut self) {
        self.pids.iter_mut().for_each(Pid::reset);
        self.modulators.iter_mut().for_each(Modulator::reset);
        self.thrusters.reset();
        self.demand_inertial = [0.0; 6];
        self.demand_base = [0.0; 6];
    }
}
