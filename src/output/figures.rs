//! The figures of a run, drawn from the `timeseries.csv` table:
//!
//! - `fig5.png` (scenarios with an analytic tip response, such as the
//!   static-load test): the six panels of the paper's Fig. 5 — tip position
//!   deviations of arms 1 and 2 with the analytic response dashed, joint
//!   angles of both arms, base position and attitude deviations;
//! - `fig6.png` (captures: scenarios with a target): the eight panels of
//!   the paper's Fig. 6 — position and angle deviations of both tips from
//!   their impedance references, base position and attitude deviations,
//!   thruster forces and moments, joint angles and joint torques of both
//!   arms — plus the target's angular velocity and the contact wrenches;
//! - `tips.png`: per arm, position and rotation deviations (with the
//!   analytic curves when there are any) and the tip wrench;
//! - `joints.png`: per arm, joint angles and applied torques;
//! - `base.png`: base position and attitude deviations, the momentum
//!   change against the external impulse, and the smallest singular value
//!   of Jh* when there is a controller.

use std::path::{Path, PathBuf};

use super::plots::{self, Line, Panel, PlotError, Series};
use super::table::Table;

const TIME: &str = "time (s)";

/// Arm `m`'s joints (1-based numbers over all arms) for labels.
pub struct ArmJoints {
    /// First joint number (1-based) of the arm.
    pub first: usize,
    /// Number of joints.
    pub count: usize,
}

/// A series from a column, if the table has it.
fn series(t: &Table, column: &str, name: &str, line: Line) -> Option<Series> {
    Some(Series {
        name: name.to_string(),
        x: t.column("t")?.to_vec(),
        y: t.column(column)?.to_vec(),
        line,
    })
}

/// A panel of the columns `prefix + suffix` named by `labels`, plus the
/// analytic columns where present and not zero (below 1e-9 m or rad: a
/// dashed line on the axis says nothing).
fn panel(t: &Table, title: &str, y_label: &str, prefix: &str, suffixes: &[(&str, &str)], analytic: bool) -> Panel {
    let mut s: Vec<Series> = suffixes
        .iter()
        .filter_map(|(suf, label)| series(t, &format!("{prefix}{suf}"), label, Line::Solid))
        .collect();
    if analytic {
        s.extend(
            suffixes
                .iter()
                .filter_map(|(suf, label)| {
                    series(
                        t,
                        &format!("{prefix}{suf}_analytic"),
                        &format!("{label} analytic"),
                        Line::Reference,
                    )
                })
                .filter(|s| s.y.iter().any(|y| y.abs() > 1e-9)),
        );
    }
    Panel {
        title: title.into(),
        x_label: TIME.into(),
        y_label: y_label.into(),
        series: s,
    }
}

const POSITION: [(&str, &str); 3] = [("_dx", "dx"), ("_dy", "dy"), ("_dz", "dz")];
const ROTATION: [(&str, &str); 3] = [("_drx", "drx"), ("_dry", "dry"), ("_drz", "drz")];
const FORCE: [(&str, &str); 3] = [("_fx", "fx"), ("_fy", "fy"), ("_fz", "fz")];

fn joints_panel(t: &Table, title: &str, y_label: &str, prefix: &str, arm: &ArmJoints) -> Panel {
    let series = (0..arm.count)
        .filter_map(|k| {
            series(
                t,
                &format!("{prefix}_{}", arm.first + k),
                &format!("joint {}", k + 1),
                Line::Solid,
            )
        })
        .collect();
    Panel {
        title: title.into(),
        x_label: TIME.into(),
        y_label: y_label.into(),
        series,
    }
}

const POSE: [(&str, &str); 6] = [
    ("_dx", "dx (m)"),
    ("_dy", "dy (m)"),
    ("_dz", "dz (m)"),
    ("_drx", "drx (rad)"),
    ("_dry", "dry (rad)"),
    ("_drz", "drz (rad)"),
];
const THRUST: [(&str, &str); 6] = [
    ("_fx", "Fx (N)"),
    ("_fy", "Fy (N)"),
    ("_fz", "Fz (N)"),
    ("_tx", "Tx (N m)"),
    ("_ty", "Ty (N m)"),
    ("_tz", "Tz (N m)"),
];

/// |(c_x, c_y, c_z)| of the columns `prefix_x`, ... as a series.
fn magnitude(t: &Table, prefix: &str, axes: [&str; 3], name: &str) -> Option<Series> {
    let cols: Vec<&[f64]> = axes
        .iter()
        .map(|a| t.column(&format!("{prefix}{a}")))
        .collect::<Option<_>>()?;
    Some(Series {
        name: name.to_string(),
        x: t.column("t")?.to_vec(),
        y: (0..cols[0].len())
            .map(|i| cols.iter().map(|c| c[i] * c[i]).sum::<f64>().sqrt())
            .collect(),
        line: Line::Solid,
    })
}

/// The target's angular velocity and the hands' contact wrenches.
fn capture_panels(t: &Table, arms: usize) -> Vec<Panel> {
    let mut rate = panel(
        t,
        "Angular velocity of the target (inertial)",
        "deg/s",
        "target",
        &[("_wx", "wx"), ("_wy", "wy"), ("_wz", "wz")],
        false,
    );
    rate.series
        .extend(series(t, "target_rate_deg_s", "|w|", Line::Reference));
    let contact = (1..=arms)
        .flat_map(|m| {
            let tip = format!("tip{m}");
            [
                magnitude(t, &tip, ["_fx", "_fy", "_fz"], &format!("|f| hand {m} (N)")),
                magnitude(t, &tip, ["_tx", "_ty", "_tz"], &format!("|n| hand {m} (N m)")),
            ]
        })
        .flatten()
        .collect();
    vec![
        rate,
        Panel {
            title: "Contact force and torque on the hands".into(),
            x_label: TIME.into(),
            y_label: "N, N m".into(),
            series: contact,
        },
    ]
}

/// The paper's Fig. 6 layout (two arms) and the capture's own panels.
fn fig6(t: &Table, arms: &[ArmJoints]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for m in 1..=arms.len().min(2) {
        let title = format!(
            "({}) Deviations of the position and angle of end-effector {m}",
            ["a", "b"][m - 1]
        );
        panels.push(panel(t, &title, "m, rad", &format!("tip{m}"), &POSE, false));
    }
    panels.push(panel(
        t,
        "(c) Deviations of the position and attitude of base",
        "m, rad",
        "base",
        &POSE,
        false,
    ));
    panels.push(panel(
        t,
        "(d) Forces and moments from base thruster",
        "N, N m",
        "fb",
        &THRUST,
        false,
    ));
    for (m, arm) in arms.iter().enumerate().take(2) {
        let title = format!("({}) Joint angles of manipulator {}", ["e", "f"][m], m + 1);
        panels.push(joints_panel(t, &title, "joint angle (rad)", "q", arm));
    }
    for (m, arm) in arms.iter().enumerate().take(2) {
        let title = format!("({}) Joint torques of manipulator {}", ["g", "h"][m], m + 1);
        panels.push(joints_panel(t, &title, "joint torque (N m)", "tau", arm));
    }
    panels.extend(capture_panels(t, arms.len()));
    panels
}

/// The paper's Fig. 5 layout (two arms).
fn fig5(t: &Table, arms: &[ArmJoints]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for m in 1..=arms.len().min(2) {
        let title = format!("({}) Deviations of the position of end-effector {m}", ["a", "b"][m - 1]);
        panels.push(panel(t, &title, "deviation (m)", &format!("tip{m}"), &POSITION, true));
    }
    for (m, arm) in arms.iter().enumerate().take(2) {
        let title = format!("({}) Joint angles of manipulator {}", ["c", "d"][m], m + 1);
        panels.push(joints_panel(t, &title, "joint angle (rad)", "q", arm));
    }
    panels.push(panel(
        t,
        "(e) Deviations of the position of base",
        "deviation (m)",
        "base",
        &POSITION,
        false,
    ));
    panels.push(panel(
        t,
        "(f) Deviations of the attitude of base",
        "rotation vector (rad)",
        "base",
        &ROTATION,
        false,
    ));
    panels
}

fn tips(t: &Table, arms: usize) -> Vec<Panel> {
    (1..=arms)
        .flat_map(|m| {
            let tip = format!("tip{m}");
            [
                panel(
                    t,
                    &format!("End-effector {m}: position deviation"),
                    "deviation (m)",
                    &tip,
                    &POSITION,
                    true,
                ),
                panel(
                    t,
                    &format!("End-effector {m}: attitude deviation"),
                    "rotation vector (rad)",
                    &tip,
                    &ROTATION,
                    true,
                ),
                panel(
                    t,
                    &format!("End-effector {m}: external force"),
                    "force (N)",
                    &tip,
                    &FORCE,
                    false,
                ),
            ]
        })
        .collect()
}

fn joints(t: &Table, arms: &[ArmJoints]) -> Vec<Panel> {
    arms.iter()
        .enumerate()
        .flat_map(|(m, arm)| {
            [
                joints_panel(
                    t,
                    &format!("Joint angles of manipulator {}", m + 1),
                    "joint angle (rad)",
                    "q",
                    arm,
                ),
                joints_panel(
                    t,
                    &format!("Joint torques of manipulator {}", m + 1),
                    "joint torque (N m)",
                    "tau",
                    arm,
                ),
            ]
        })
        .collect()
}

/// p(t) - p(0) of the robot against the external impulse.
fn momentum_panel(t: &Table) -> Panel {
    let mut series = Vec::new();
    for axis in ["x", "y", "z"] {
        if let (Some(p), Some(x)) = (t.column(&format!("p_{axis}")), t.column("t")) {
            let p0 = p.first().copied().unwrap_or(0.0);
            series.push(Series {
                name: format!("p{axis} - p{axis}(0)"),
                x: x.to_vec(),
                y: p.iter().map(|v| v - p0).collect(),
                line: Line::Solid,
            });
        }
    }
    for axis in ["x", "y", "z"] {
        series.extend(self::series(
            t,
            &format!("impulse_{axis}"),
            &format!("impulse {axis}"),
            Line::Reference,
        ));
    }
    Panel {
        title: "Linear momentum change and external impulse (inertial)".into(),
        x_label: TIME.into(),
        y_label: "momentum (N s)".into(),
        series,
    }
}

fn base(t: &Table) -> Vec<Panel> {
    let mut panels = vec![
        panel(
            t,
            "Base position deviation (inertial)",
            "deviation (m)",
            "base",
            &POSITION,
            false,
        ),
        panel(
            t,
            "Base attitude deviation (inertial)",
            "rotation vector (rad)",
            "base",
            &ROTATION,
            false,
        ),
        momentum_panel(t),
    ];
    if t.column("jh_min_singular_value")
        .is_some_and(|c| c.iter().any(|x| x.is_finite()))
    {
        panels.push(Panel {
            title: "Smallest singular value of Jh*".into(),
            x_label: TIME.into(),
            y_label: "sigma_min (-)".into(),
            series: series(t, "jh_min_singular_value", "sigma_min(Jh*)", Line::Solid)
                .into_iter()
                .collect(),
        });
    }
    panels
}

/// One figure of a run: its file, title, panel columns and panels.
pub struct Figure {
    /// File name (`fig6.png`, ...).
    file: &'static str,
    title: String,
    columns: usize,
    panels: Vec<Panel>,
}

impl Figure {
    /// Draws the figure into `dir`; returns its path.
    pub fn draw(&self, dir: &Path) -> Result<PathBuf, PlotError> {
        let path = dir.join(self.file);
        plots::draw(&path, &self.title, self.columns, &self.panels)?;
        Ok(path)
    }

    /// The points of all its curves (the work of drawing it).
    pub fn points(&self) -> usize {
        self.panels.iter().flat_map(|p| &p.series).map(|s| s.x.len()).sum()
    }
}

/// Every figure of a run, in the order they are listed.
pub fn all(scenario: &str, t: &Table, arms: &[ArmJoints]) -> Vec<Figure> {
    let figure = |file, title, columns, panels| Figure {
        file,
        title,
        columns,
        panels,
    };
    let mut figures = Vec::new();
    if t.names().iter().any(|n| n.ends_with("_analytic")) {
        let title = format!("{scenario}: static load response (paper Fig. 5)");
        figures.push(figure("fig5.png", title, 2, fig5(t, arms)));
    }
    if t.column("target_rate_deg_s").is_some() {
        let title = format!("{scenario}: capture of a tumbling target (paper Fig. 6)");
        figures.push(figure("fig6.png", title, 2, fig6(t, arms)));
    }
    let title = format!("{scenario}: end-effectors in inertial space");
    figures.push(figure("tips.png", title, 3, tips(t, arms.len())));
    figures.push(figure("joints.png", format!("{scenario}: joints"), 2, joints(t, arms)));
    figures.push(figure("base.png", format!("{scenario}: base"), 2, base(t)));
    figures
}
