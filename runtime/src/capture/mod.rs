//! Capture of a tumbling non-cooperative target (paper section 4, Fig. 6).
//!
//! The robot's hands follow two grasp handles of a free-tumbling target,
//! close on them, and the arms stop the target under impedance control
//! while the base jets hold the base. The pieces:
//!
//! - [`target`]: the target, a free rigid body (mass properties unknown to
//!   the controller), and its handles;
//! - [`grasp`]: the capture envelope, the dwell, and the closed hand as a
//!   compliant 6-D spring-damper (its wrench on the tip is what the hand's
//!   force sensor measures);
//! - [`sensor`]: the force/torque sensors (noise, low-pass filter);
//! - [`sequence`]: all of it as a simulator [`Environment`](crate::sim::Environment)
//!   with the supervisor hook that moves, then freezes, the impedance
//!   references and switches to the post-grasp impedance;
//! - [`rates`]: the contact wrenches and the target's rates at a stage,
//!   written once over `f64` and lanes (a study evaluates its lanes' at once);
//! - [`metrics`]: the per-run metrics and `summary.json`;
//! - [`spec`]: the scenario sections `target`, `grasp`, `sensors`.
//!
//! The base jets (`base_control`, [`crate::control::base`]) and the
//! post-grasp gains (`controller.impedance.post_grasp`) are scenario fields
//! of their own; the simulator updates the jets at every controller sample
//! and feeds their wrench forward to the impedance law as Fb.
//!
//! # The sequence
//!
//! Let H_m be the handle of arm m as the controller estimates it (target
//! frame: position p, axes R_p; see `target.grasp_offset` for an estimate
//! that is off), the target at x with attitude R_t, velocity v and angular
//! velocity w. Until every hand has closed (*tracking*), the impedance
//! reference of tip m moves with its handle:
//!
//! ```text
//! x_ref = x + R_t p,   R_ref = R_t R_p,   x_ref' = v + w x (R_t p),   w_ref = w,
//! x_ref'' = w x (w x R_t p),   w_ref' = 0
//! ```
//!
//! (the measured pose and twist of the target, and a constant-twist
//! prediction of the accelerations: the target's inertia is unknown). A
//! hand closes after staying `grasp.dwell` seconds within the capture
//! envelope of its true handle ([`grasp`]); when the last one closes, at
//! t_g (`time_to_grasp_s`), every reference freezes in inertial space at
//! its pose at t_g with zero velocity, and the impedance of every arm
//! becomes `controller.impedance.post_grasp` if the scenario gives it. From
//! then on the velocity error the tips see is the target's motion, and the
//! impedance brings the target to rest while the jets hold the base.
//!
//! # Post-grasp impedance: which, and why
//!
//! Once the target hangs on the tips, each tip carries about half of it
//! (m/2 in translation, I/2 about the capture axis when the handles are on
//! it). With stiff grasps the loaded tips obey, per tip and coordinate,
//!
//! ```text
//! (Mi + m/2) x'' + Di x' + Ki x = 0            (translation)
//! (I + 2 Mi) phi'' + 2 Di phi' + 2 Ki phi = 0    (both tips, rotation about the axis)
//! ```
//!
//! With the paper's Mi = 1, Di = 10, Ki = 100 and I = 15 kg m^2 the rotation
//! has zeta = 2 Di / (2 sqrt(2 Ki (I + 2 Mi))) = 0.17: a lightly damped
//! oscillation at 3.4 rad/s decaying with time constant (I + 2 Mi)/Di = 1.7 s,
//! which takes about 7 s to bring 5 deg/s below 0.1 deg/s
//! (`runtime/tests/capture.rs`: 7.6 s). The post-grasp values of
//! `scenarios/capture.yaml` turn the tips into dampers sized for the loaded
//! tips:
//!
//! - rotation Mi = 2, Di = 20, Ki = 0: phi' decays as exp(-2 Di t / (I + 2 Mi)),
//!   time constant 19/40 = 0.48 s, 0.1 deg/s after ln(50) 0.48 = 1.9 s
//!   (measured 1.8 s). No rotational spring: after an overdamped stop a
//!   spring swings the target back at about w0 Ki (I + 2 Mi) / (2 Di^2)
//!   (0.1 deg/s already for Ki = 1);
//! - translation Mi = 10, Di = 100, Ki = 10: overdamped with the 50 kg a tip
//!   carries (zeta = Di / (2 sqrt(Ki (Mi + m/2))) = 2.0), time constant
//!   (Mi + m/2)/Di = 0.6 s, and a soft spring that keeps the target where it
//!   was caught;
//! - Di/Mi = 10 1/s as in the paper. At the freeze the reference velocity
//!   jumps to zero and the law asks the tip, for the few milliseconds
//!   before the grasp force builds up, for the deceleration Di dv / Mi;
//!   with Mi = 1 kg, Di = 100 N s/m and handles moving at 26 mm/s (the
//!   off-axis capture) that is 2.6 m/s^2 on a tip of 20-30 kg apparent
//!   mass: 70 N m joint torque spikes, against 10 N m with Mi = 10 kg.
//!   (Mi also sets the sampled force-feedback loop below.)
//!
//! Only the order of magnitude of the target enters these values; the
//! target's actual mass and inertia stay unknown to the controller.
//!
//! # Why the hands need real mass, and the sampled force feedback
//!
//! The law (38) cancels the measured tip wrench through the arm and puts
//! back Mi^-1 of it: per tip direction of apparent inertia Lambda, the
//! closed loop is Lambda x'' = Fh(t) - Fh_k + (Lambda / Mi)(Fh_k - Di x' - Ki x)
//! with Fh_k the wrench sampled at the last controller instant. Against a
//! stiff grasp (k) the residual Fh(t) - Fh_k drives a fast mode of
//! frequency sqrt(k / Lambda), whose amplitude relative to the impedance's
//! own response grows as Mi / Lambda; the 1 ms step (and sample) must
//! resolve it. `robots/two_arm_6dof.yaml` gives each hand a 5.5 kg gripper;
//! its lightest direction, the roll about its own axis (0.0117 kg m^2),
//! meets the 2000 N m/rad grasp at 410 rad/s (0.41 rad per step), and the
//! capture is stable and identical in sampled and continuous mode. With the
//! hand at 3 % of that mass the grasp diverges within 60 ms of closing in
//! both modes: at 1 ms the RK4 step no longer resolves sqrt(k/Lambda)
//! (2.4 rad per step) nor the grasp's damping (c/Lambda h = 5.7). Sensor
//! noise takes the same path: see [`sensor`] for the filter.
//!
//! # The base: jets and the attitude floor
//!
//! The PID gains come from pole placement on the locked robot (every joint
//! frozen: 488 kg, 182 / 317 / 328 kg m^2 about the system's centre of
//! mass; [`crate::control::base::RigidBodyPlant::locked`]): kp = J wn^2
//! (1 + 2 zeta alpha), ki = J alpha wn^3, kd = J wn (2 zeta + alpha)
//! ([`crate::control::base::pid`]); with the defaults (rotation wn = 1 rad/s,
//! zeta = 0.7, alpha = 1) kp = 760 N m/rad about y. The pseudo-rate
//! modulator fires nothing for demands below its dead zone (U_on/Km) T_max
//! = 1 N m, so the attitude is held only to the dead band
//! (U_on/Km) T_max / kp = 1.3 mrad = 0.075 deg: inside it the base drifts
//! at the rate the last pulse left (a pulse of about the minimum width
//! -Tm ln(1 - (U_on - U_off)/Km) = 10 ms, an impulse bit of 0.1 N m s, or
//! 0.33 mrad/s on the locked robot) until the demand reaches the dead zone
//! on the other side. That limit cycle is the floor of the base attitude:
//! the capture peaks at 0.080 deg (1.06 dead bands), well within the
//! issue's 1.5 deg. Without jets the target's angular momentum
//! (1.3 N m s) ends in the base: 8.5 deg at 20 s.
//!
//! # Momentum bookkeeping
//!
//! The contact acts on tip and target at the same point with opposite
//! signs, so robot plus target exchange momentum only with the thrusters
//! (and any scheduled loads). The simulator integrates the external impulse
//! on the robot, the capture integrates the contact impulse on the tips
//! ([`sequence`]); their difference J is the thrusters' impulse, and
//! P_robot + P_target - P(0) - J is the bookkeeping error (`momentum_error`:
//! about 1e-11 relative for the shipped captures).
//!
//! # Scenario YAML
//!
//! ```yaml
//! controller:
//!   impedance:
//!     ...                            # the impedance until the grasp
//!     post_grasp:                    # optional: from the grasp on; each of
//!       mass: [10, 10, 10, 2, 2, 2]  # mass, damping, stiffness optional
//!       damping: [100, 100, 100, 20, 20, 20]   # (missing: the arm's own)
//!       stiffness: [10, 10, 10, 0, 0, 0]
//! base_control: {}                   # jets on (control::base); absent: free-floating
//! target:
//!   mass: 100.0                      # kg
//!   inertia: {ixx: 12, iyy: 15, izz: 10, ixy: 0, ixz: 0, iyz: 0}  # kg m^2, about the CoM, target axes
//!   attitude: [1, 0, 0, 0]           # optional, target -> inertial at t = 0
//!   com: [0, 0, 0]                   # CoM at t = 0 relative to the midpoint of the handles, inertial, m
//!   velocity: [0, 0, 0]              # CoM velocity at t = 0, inertial, m/s
//!   spin_axis: [0, 1, 0]             # inertial at t = 0 (normalised)
//!   spin_rate_deg_s: 5.0
//!   handles:                         # optional, per arm: the handle (as the controller
//!     left: {offset: [0, 0, 0], rotation_deg: [0, 0, 0]}   # estimates it) relative to the initial tip pose
//!   grasp_offset: [0, 0, 0]          # true handles - estimated handles, target frame, m
//! grasp:
//!   stiffness: {force: 5.0e4, torque: 2000.0}    # N/m, N m/rad
//!   damping: {force: 200.0, torque: 2.0}         # N s/m, N m s/rad
//!   envelope: {position: 0.01, angle_deg: 2.0, velocity: 0.005, rate_deg_s: 0.5}
//!   dwell: 0.3                       # s
//!   success_rate_deg_s: 0.1          # default 0.1
//! sensors:                           # optional
//!   force: {noise_std_n: 0.0, noise_std_nm: 0.0, noise_seed: 0, filter_hz: 100.0}   # filter optional
//! ```
//!
//! # Monte-Carlo interface
//!
//! A study varies a capture the one way it varies any scenario: by editing
//! the scenario's YAML tree (`study::document`). `scenario::CaptureRun` runs one
//! capture of the parsed scenario; its report converts into the study's
//! row (`study::RunOutcome`): success, the reason of a failure, and the
//! metrics of [`Metric::ALL`] (each named once, by [`Metric::name`]). Its step loop
//! allocates nothing (`runtime/tests/allocation.rs`).

pub mod grasp;
pub mod metrics;
pub mod rates;
pub mod sensor;
pub mod sequence;
pub mod spec;
pub mod target;

pub use metrics::{CaptureProbe, CaptureReport, Metric};
pub use sequence::CaptureWorld;
pub use spec::{CaptureSpec, GraspSpec, HandleOffset, TargetSpec};
