# Monte-Carlo study of the capture of a tumbling target (issue 6): how often
# does the capture of scenarios/capture.yaml succeed over the plausible range
# of target tumble, target mass properties, grasp-point errors, approach
# velocity, force-sensor noise, thruster errors and controller gains, and
# what are the worst contact forces and base disturbances?
#
#   spacearm monte-carlo scenarios/capture_study.yaml --runs 1000 --seed 1
#   spacearm monte-carlo scenarios/capture_study.yaml --runs 1000 --seed 1 --shard 0/4   # one of 4 machines
#   spacearm merge out/capture_study_monte_carlo/shard_* --out out/capture_study_monte_carlo/merged
#
# The file is the capture scenario (`extends: capture.yaml`, with the
# overrides below merged into it) plus a `study:` section; every parameter
# is a path into the resulting scenario (see runtime/src/study/spec.rs for
# the distributions and `apply`). Run k of seed S draws from (S, k) only, so
# `spacearm simulate scenarios/capture_study.yaml --run K --seed S` replays
# one run alone.
#
# The paths are validated against the capture scenario's schema (an unknown
# field is refused with its name). Torque noise above about 0.05 N m keeps
# the hands out of the capture envelope (runtime/src/capture/sensor.rs): the
# study's upper end (0.05 N m) is where the capture starts to fail.
extends: capture.yaml
name: capture_study
description: "Monte-Carlo study of the Fig. 6 capture: tumble, mass properties, grasp errors, sensor noise, thruster errors, gains"

# Nominal values written out here so that single entries can be varied
# (a study path can index into a list but cannot create one).
base_control:
  magnitude_error: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # relative thrust error per channel
target:
  velocity: [0.0, 0.0, 0.0]        # m/s, inertial: relative velocity of the target at the start
  grasp_offset: [0.0, 0.0, 0.0]    # m, target frame: where the handles really are vs. where the controller thinks

study:
  description: "1 to 10 deg/s about an axis within 20 deg of the capture axis; mass and inertia +-30%; 5 mm grasp errors"
  # Each run's own seed for the sensor-noise generator.
  seed_path: sensors.force.noise_seed
  parameters:
    # Target tumble: rate, and an axis uniformly distributed within a cone
    # around the nominal capture axis.
    target.spin_rate_deg_s: {uniform: {min: 1.0, max: 10.0}}
    target.spin_axis: {cone: {axis: [0.0, 1.0, 0.0], max_angle_deg: 20.0}}
    # Mass properties unknown to the controller: scale factors.
    target.mass: {apply: scale, normal: {mean: 1.0, std: 0.1, min: 0.7, max: 1.3}}
    target.inertia: {apply: scale, log_uniform: {min: 0.7, max: 1.4}}
    # Grasp-point errors, per axis.
    target.grasp_offset[0]: {apply: add, normal: {mean: 0.0, std: 0.005, min: -0.015, max: 0.015}}
    target.grasp_offset[1]: {apply: add, normal: {mean: 0.0, std: 0.005, min: -0.015, max: 0.015}}
    target.grasp_offset[2]: {apply: add, normal: {mean: 0.0, std: 0.005, min: -0.015, max: 0.015}}
    # Initial relative velocity of the target, per axis.
    target.velocity[0]: {apply: add, normal: {mean: 0.0, std: 0.01, min: -0.03, max: 0.03}}
    target.velocity[1]: {apply: add, normal: {mean: 0.0, std: 0.01, min: -0.03, max: 0.03}}
    target.velocity[2]: {apply: add, normal: {mean: 0.0, std: 0.01, min: -0.03, max: 0.03}}
    # Force/torque-sensor noise (standard deviation of white noise).
    sensors.force.noise_std_n: {log_uniform: {min: 0.005, max: 0.1}}
    sensors.force.noise_std_nm: {log_uniform: {min: 0.0005, max: 0.05}}
    # Thruster magnitude errors (relative), per force axis and torque axis.
    base_control.magnitude_error[0]: {uniform: {min: -0.1, max: 0.1}}
    base_control.magnitude_error[1]: {uniform: {min: -0.1, max: 0.1}}
    base_control.magnitude_error[2]: {uniform: {min: -0.1, max: 0.1}}
    base_control.magnitude_error[3]: {uniform: {min: -0.1, max: 0.1}}
    base_control.magnitude_error[4]: {uniform: {min: -0.1, max: 0.1}}
    base_control.magnitude_error[5]: {uniform: {min: -0.1, max: 0.1}}
    # Controller gains: impedance stiffness and damping (scale factors on
    # the paper's Ki = 100 I, Di = 10 I), base-attitude bandwidth.
    controller.impedance.stiffness: {apply: scale, log_uniform: {min: 0.5, max: 2.0}}
    controller.impedance.damping: {apply: scale, log_uniform: {min: 0.5, max: 2.0}}
    base_control.rotation.bandwidth: {uniform: {min: 0.6, max: 1.5}}
  # Time histories kept for every run (runtime/src/study/retain/mod.rs):
  # the paper's Fig. 6 quantities at 20 Hz, into retained.parquet and
  # envelopes.png. `runs` may also be failed, {worst: {n, by}} or {sample: n}.
  retain:
    signals: [target_rate_deg_s, base_attitude_error_deg,
              tip1_force_n, tip2_force_n, tip1_torque_nm, tip2_torque_nm,
              tip1_position_error_m, tip2_position_error_m]
    every_s: 0.05
    runs: all
