//! The capture of a tumbling target (paper section 4, Fig. 6; issue 5):
//! grasp time, rate decay with and without the post-grasp impedance,
//! contact wrenches, the base attitude with and without jets and its floor,
//! the momentum bookkeeping of robot plus target, continuous mode, the
//! outcome a Monte-Carlo run gives and the scenario errors.
//!
//! `cargo test --release --test capture -- --nocapture` prints the figures.

mod common;

use common::{continuous, generic, momentum_from_state, scenario};
use spacearm_runtime::capture::CaptureReport;
use spacearm_runtime::capture::sequence::CONTACT_IMPULSE;
use spacearm_runtime::capture::target::{self, TargetState};
use spacearm_runtime::control::rotation::rotation_vector;
use spacearm_runtime::nalgebra::Vector3;
use spacearm_runtime::scenario::CaptureRun;
use spacearm_runtime::scenario::Scenario;
use spacearm_runtime::sim::Recorder;
use spacearm_runtime::study::{METRICS, RunOutcome};
use std::sync::OnceLock;

/// Runs a capture on the generic backend, recording every `every` steps.
fn capture(s: &Scenario, every: usize) -> (CaptureReport, Recorder) {
    let mut s = s.clone();
    s.decimation = every;
    let mut run = CaptureRun::new(&s, generic(&s)).unwrap_or_else(|e| panic!("{e}"));
    let mut rec = Recorder::new(run.simulation().layout(), s.robot.arms.len(), s.steps() / every + 2);
    let report = run.run(&mut rec);
    (report, rec)
}

/// The report of one of the repository's three capture scenarios, run
/// once per test binary.
fn report_of(name: &'static str) -> CaptureReport {
    static ON_AXIS: OnceLock<CaptureReport> = OnceLock::new();
    static FREE_FLOATING: OnceLock<CaptureReport> = OnceLock::new();
    static OFF_AXIS: OnceLock<CaptureReport> = OnceLock::new();
    let cell = match name {
        "capture" => &ON_AXIS,
        "capture_free_floating" => &FREE_FLOATING,
        _ => &OFF_AXIS,
    };
    cell.get_or_init(|| capture(&scenario(name), 100).0).clone()
}

fn show(label: &str, r: &CaptureReport) {
    println!(
        "{label}: success {}, grasp at {:?} s, rate below 0.1 deg/s {:?} s after it, peak contact {:.3} N / {:.3} N m, \
         base max {:.2} mm / {:.4} deg, final {:.4} deg, jets {} pulses {:.3} N s + {:.3} N m s, peak tau {:.2} N m, \
         sigma_min {:.4}, momentum error {:.1e}",
        r.success,
        r.time_to_grasp_s,
        r.rate_settling_time_s,
        r.peak_contact_force_n,
        r.peak_contact_torque_nm,
        r.max_base_position_dev_m * 1e3,
        r.max_base_attitude_dev_deg,
        r.final_base_attitude_dev_deg,
        r.thruster_pulses,
        r.thruster_impulse_ns,
        r.thruster_angular_impulse_nms,
        r.peak_joint_torque_nm,
        r.min_singular_value_jh.unwrap_or(f64::NAN),
        r.momentum_error
    );
}

#[test]
fn the_default_capture_grasps_within_2_s_and_stops_the_target_within_3_s() {
    let s = scenario("capture");
    assert!(matches!(
        s.controller.as_ref().map(|c| c.rate),
        Some(spacearm_runtime::scenario::Rate::Sampled { hz: 1000.0, .. })
    ));
    let r = report_of("capture");
    show("capture.yaml", &r);
    assert!(r.success && r.completed, "{:?}", r.reason);
    assert!(r.time_to_grasp_s.is_some_and(|t| t <= 2.0));
    assert!(r.rate_settling_time_s.is_some_and(|t| t <= 3.0));
    assert!(r.peak_contact_torque_nm <= 5.0 && r.peak_contact_force_n <= 5.0);
    assert!(r.max_base_attitude_dev_deg <= 1.5);
    assert!(r.momentum_error <= 1e-8);
}

#[test]
fn with_the_papers_impedance_the_target_stops_within_10_s_of_the_grasp() {
    let mut s = scenario("capture");
    s.controller.as_mut().expect("a controller").post_grasp = None;
    let (r, _) = capture(&s, 100);
    show("paper impedance after the grasp", &r);
    let settle = r.rate_settling_time_s.expect("stopped");
    assert!(r.success && settle <= 10.0, "{settle}");
    // Lightly damped: far slower than with the post-grasp dampers.
    assert!(settle > 3.0, "{settle}");
}

/// The base's rotation vector from its initial attitude, per recorded row.
fn base_rotation(rec: &Recorder) -> Vec<Vector3<f64>> {
    let r0 = rec.row(0).state().attitude().to_rotation_matrix().into_inner();
    rec.rows()
        .map(|row| rotation_vector(&(row.state().attitude().to_rotation_matrix().into_inner() * r0.transpose())))
        .collect()
}

#[test]
fn without_jets_the_target_is_still_stopped_but_the_base_ends_turned_5_times_more() {
    let (on, off) = (report_of("capture"), report_of("capture_free_floating"));
    show("jets on", &on);
    show("jets off", &off);
    assert!(on.success && off.success, "{:?} {:?}", on.reason, off.reason);
    let ratio = off.final_base_attitude_dev_deg / on.final_base_attitude_dev_deg;
    println!(
        "final base attitude: {:.4} deg with jets, {:.4} deg without: ratio {ratio:.0}",
        on.final_base_attitude_dev_deg, off.final_base_attitude_dev_deg
    );
    assert!(ratio >= 5.0, "{ratio}");
    assert_eq!(off.thruster_pulses, 0);
}

/// With the jets on, the base attitude stays within the dead band of the
/// attitude PID's proportional term, (U_on / Km) T_max / kp: demands below
/// the modulator's dead zone fire nothing, so the base drifts freely inside
/// it at the rate the last pulse left, until the demand reaches the dead
/// zone again on the other side and fires one short pulse (about the
/// minimum pulse width; shorter when the demand falls during the pulse).
#[test]
fn the_jets_on_attitude_floor_is_the_modulators_dead_band() {
    let mut s = scenario("capture");
    s.decimation = 1;
    let mut run = CaptureRun::new(&s, generic(&s)).expect("set up");
    let jets = run.simulation().base_controller().expect("jets on").clone();
    let mut rec = Recorder::new(run.simulation().layout(), 2, s.steps() + 2);
    let report = run.run(&mut rec);
    let (m, kp) = (jets.params().modulator, jets.gains()[4].kp);
    let torque = jets.params().torque_nm.0[1];
    let dead_band = m.u_on / m.km * torque / kp;
    let bit = torque * m.minimum_pulse_width();
    let inertia = jets.plant().inertia.0[1];
    let phi = base_rotation(&rec);
    let worst = phi.iter().map(|p| p.y.abs()).fold(0.0, f64::max);
    // Pulses of the pitch channel after the capture (t > 3 s): widths, and
    // the drift rate of the base between them.
    let rows: Vec<_> = rec.rows().collect();
    let firing = |i: usize| rows[i].base_actuator()[4] != 0.0;
    let (mut widths, mut drifts, mut start) = (Vec::new(), Vec::new(), None);
    for i in 3000..rows.len() {
        match (firing(i), start) {
            (true, None) => start = Some(i),
            (false, Some(s0)) => {
                widths.push((i - s0) as f64 * 1e-3);
                start = None;
                drifts.push((phi[i + 100].y - phi[i + 50].y) / 0.05);
            }
            _ => {}
        }
    }
    let min_width = m.minimum_pulse_width();
    println!(
        "rotation about y: kp {kp:.1} N m/rad, dead band (U_on/Km) T_max / kp = {:.3} mrad = {:.4} deg; \
         largest |phi_y| {:.3} mrad ({:.2} of it); after the capture {} pulses of {:?} ms (minimum {:.2} ms: \
         an impulse bit of {bit:.4} N m s, {:.3} mrad/s of the locked robot's {inertia:.0} kg m^2), \
         drift after each {:?} mrad/s",
        dead_band * 1e3,
        dead_band.to_degrees(),
        worst * 1e3,
        worst / dead_band,
        widths.len(),
        widths.iter().map(|w| (w * 1e3).round()).collect::<Vec<_>>(),
        min_width * 1e3,
        bit / inertia * 1e3,
        drifts.iter().map(|d| (d * 1e4).round() / 10.0).collect::<Vec<_>>()
    );
    assert!(
        worst > 0.5 * dead_band && worst < 1.5 * dead_band,
        "{worst} vs {dead_band}"
    );
    // A limit cycle of single short pulses (impulse bits), not sustained firing.
    assert!(!widths.is_empty() && widths.iter().all(|w| *w <= 1.5 * min_width));
    assert!(report.max_base_attitude_dev_deg <= 1.5);
}

/// Robot (momentum recomputed from the logged state with a fresh M) plus
/// target: the total changes by the thruster impulse, and the target's
/// change is minus the contact impulse on the tips (action and reaction).
#[test]
fn momentum_of_robot_and_target_changes_by_the_thruster_impulse_to_1e_8() {
    let s = scenario("capture_off_axis");
    let (report, rec) = capture(&s, 10);
    let mut dynamics = generic(&s);
    let body = spacearm_runtime::capture::target::TargetBody::new(
        s.capture.as_ref().expect("a target").target.mass,
        s.capture.as_ref().expect("a target").target.inertia,
    )
    .expect("SPD");
    let mut total = |i: usize| {
        let st = rec.row(i).state();
        let robot = momentum_from_state(&mut *dynamics, &st);
        let target = body.momentum(&TargetState::read(&st.extra()[..target::STATES]));
        (robot, target)
    };
    let (r0, t0) = total(0);
    let (mut worst_total, mut worst_contact, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..rec.len() {
        let st = rec.row(i).state();
        let (r, t) = total(i);
        let (lin, ang) = st.impulse();
        let c = &st.extra()[CONTACT_IMPULSE];
        let (c_lin, c_ang) = (Vector3::new(c[0], c[1], c[2]), Vector3::new(c[3], c[4], c[5]));
        let (j_lin, j_ang) = (lin - c_lin, ang - c_ang);
        let e_total = ((r.linear + t.linear - r0.linear - t0.linear - j_lin).norm_squared()
            + (r.angular + t.angular - r0.angular - t0.angular - j_ang).norm_squared())
        .sqrt();
        let e_contact =
            ((t.linear - t0.linear + c_lin).norm_squared() + (t.angular - t0.angular + c_ang).norm_squared()).sqrt();
        worst_total = worst_total.max(e_total);
        worst_contact = worst_contact.max(e_contact);
        scale = scale.max(t.angular.norm() + t.linear.norm() + j_lin.norm() + j_ang.norm());
    }
    println!(
        "off-axis capture: thruster impulse {:.3} N s + {:.3} N m s; bookkeeping error {:.1e} (robot + target vs thrusters), \
         {:.1e} (target vs contact), relative to {scale:.3}; the probe's metric {:.1e}",
        report.thruster_impulse_ns,
        report.thruster_angular_impulse_nms,
        worst_total / scale,
        worst_contact / scale,
        report.momentum_error
    );
    assert!(report.success && report.thruster_pulses > 0);
    assert!(worst_total / scale < 1e-8 && worst_contact / scale < 1e-8);
    assert!(report.momentum_error < 1e-8);
}

/// On the axis the hands stop the target by torque alone (the only force
/// is the damper's answer to the small relative velocity at closing); off
/// the axis the handles circle it and forces do the work.
#[test]
fn handles_on_the_axis_are_pure_torsion_and_handles_off_it_need_forces() {
    let (on, off) = (report_of("capture"), report_of("capture_off_axis"));
    show("on the axis", &on);
    show("off the axis", &off);
    let ratio = on.peak_contact_force_n / off.peak_contact_force_n;
    println!("peak contact force on the axis / off it: {ratio:.3}");
    assert!(ratio < 0.15, "{ratio}");
    assert!(off.success && off.peak_contact_force_n > 1.0 && off.peak_contact_force_n <= 5.0);
    assert!(off.peak_contact_torque_nm <= 5.0);
}

/// The verification mode: the law evaluated at every RK4 stage gives the
/// same capture as the 1 kHz zero-order-hold controller, to the effect of
/// the hold.
#[test]
fn continuous_mode_gives_the_same_capture() {
    let sampled = report_of("capture");
    let (cont, _) = capture(&continuous(scenario("capture")), 100);
    show("sampled", &sampled);
    show("continuous", &cont);
    assert!(cont.success);
    let (a, b) = (
        sampled.time_to_grasp_s.unwrap_or(0.0),
        cont.time_to_grasp_s.unwrap_or(9.0),
    );
    assert!((a - b).abs() <= 0.002, "{a} {b}");
    let (a, b) = (
        sampled.rate_settling_time_s.unwrap_or(0.0),
        cont.rate_settling_time_s.unwrap_or(9.0),
    );
    assert!((a - b).abs() <= 0.05, "{a} {b}");
    assert!((sampled.peak_contact_torque_nm - cont.peak_contact_torque_nm).abs() < 0.05);
}

#[test]
fn a_capture_outcome_gives_the_studys_metrics_in_order() {
    let mut s = scenario("capture");
    s.duration = 3.0;
    let out: RunOutcome = CaptureRun::new(&s, generic(&s)).unwrap().run(&mut ()).into();
    assert!(out.success, "{:?}", out.reason);
    let names: Vec<_> = out.metrics.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, METRICS);
    assert!(out.metrics.iter().all(|(_, v)| v.is_finite()), "{:?}", out.metrics);
}

/// Bad capture sections name the file and the field.
#[test]
fn bad_capture_sections_name_the_field() {
    let path = common::scenario_path("capture");
    let text = std::fs::read_to_string(&path).expect("readable");
    let dir = path.parent().expect("a folder");
    let cases = [
        ("  dwell: 0.3\n", "  dwell: -0.3\n", "grasp.dwell: must be >= 0"),
        (
            "inertia: {ixx: 12.0, iyy: 15.0, izz: 10.0}",
            "inertia: {ixx: 1.0, iyy: 15.0, izz: 1.0}",
            "target.inertia: must be positive definite",
        ),
        (
            "  spin_axis: [0.0, 1.0, 0.0]",
            "  spin_axis: [0.0, 0.0, 0.0]",
            "target.spin_axis",
        ),
        ("  dwell: 0.3\n", "  dwel: 0.3\n", "unknown field `dwel`"),
        ("u_off: 0.15}", "u_off: 0.5}", "base_control.modulator.u_off"),
        (
            "filter_hz: 100.0",
            "filter_hz: 0.0",
            "sensors.force.filter_hz: must be > 0",
        ),
    ];
    for (from, to, want) in cases {
        assert!(text.contains(from), "{from}");
        let err = Scenario::from_yaml(&text.replacen(from, to, 1), "capture.yaml", dir)
            .expect_err(want)
            .to_string();
        assert!(err.contains(want) && err.starts_with("capture.yaml"), "{err}");
    }
    let start = text.find("grasp:\n").expect("a grasp");
    let end = text.find("sensors:\n").expect("sensors");
    let no_grasp = format!("{}{}", &text[..start], &text[end..]);
    let err = Scenario::from_yaml(&no_grasp, "capture.yaml", dir)
        .expect_err("no grasp")
        .to_string();
    assert!(err.contains("grasp: a `target` needs a `grasp`"), "{err}");
}
