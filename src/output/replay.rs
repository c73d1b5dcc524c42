//! `replay.html`: a self-contained 3-D replay of one simulation that any
//! browser opens from disk (no network access).
//!
//! The page is `assets/replay/replay.html` with the viewer
//! (`assets/replay/replay.js`), three.js 0.170.0 (its npm package's
//! `build/three.module.min.js`, unmodified, MIT: `assets/replay/`) and the
//! [`Replay`] data inlined, the data as JSON in `<script
//! type="application/json" id="replay-data">`. Frames are the recorded
//! samples decimated to [`FRAME_HZ`]; every pose is computed from the
//! recorded state (r0, the base quaternion, q) with the model's forward
//! kinematics ([`Kinematics`]). A pose is `[x, y, z, qw, qx, qy, qz]`:
//! position in m and unit quaternion body -> reference frame, rounded to
//! 1e-5.

use std::path::{Path, PathBuf};

use serde::Serialize;
use spacearm_runtime::capture::target::{self, Handle, TargetState};
use spacearm_runtime::dynamics::kinematics::Kinematics;
use spacearm_runtime::model::Model;
use spacearm_runtime::nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use spacearm_runtime::scenario::Scenario;
use spacearm_runtime::sim::Recorder;
use spacearm_runtime::sim::log::Row;

/// Frames per simulated second in the page (at most: the log's own rate if lower).
pub const FRAME_HZ: f64 = 50.0;

const TEMPLATE: &str = include_str!("../../assets/replay/replay.html");
const VIEWER: &str = include_str!("../../assets/replay/replay.js");
const THREE: &str = include_str!("../../assets/replay/three.module.min.js");

/// `[x, y, z, qw, qx, qy, qz]`.
pub type Pose = [f64; 7];

/// What the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct Replay {
    /// Scenario name.
    pub name: String,
    /// Robot name.
    pub robot: String,
    /// The base: the homogeneous box of its mass and inertia, base frame.
    pub base: Solid,
    /// The arms; each is a serial chain of links ending at its tip.
    pub arms: Vec<ArmView>,
    /// The target of a capture.
    pub target: Option<TargetView>,
    /// The largest jet force and torque of the run (arrow scales), N and N m.
    pub jet_scale: [f64; 2],
    /// The frames, in time order.
    pub frames: Vec<Frame>,
}

/// A box, centred at `centre`, axes along its body's frame.
#[derive(Debug, Clone, Serialize)]
pub struct Solid {
    /// Edge lengths, m.
    pub size: [f64; 3],
    /// Centre in the body frame, m.
    pub centre: [f64; 3],
}

/// One arm: its links are `first..end` of a frame's `links`, its tip is `tips[arm]`.
#[derive(Debug, Clone, Serialize)]
pub struct ArmView {
    pub name: String,
    pub first: usize,
    pub end: usize,
}

/// The target of a capture.
#[derive(Debug, Clone, Serialize)]
pub struct TargetView {
    /// The box of the target's mass and inertia, centred at its centre of mass.
    pub body: Solid,
    /// Each arm's handle, target frame.
    pub handles: Vec<Pose>,
    /// When both hands held the target, s.
    pub grasp_time: Option<f64>,
}

/// The simulation at one instant, inertial frame.
#[derive(Debug, Clone, Serialize)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// The base frame.
    pub base: Pose,
    /// Each link's frame (origin on its joint axis, z along it).
    pub links: Vec<Pose>,
    /// Each arm's tip (hand) frame.
    pub tips: Vec<Pose>,
    /// The target's centre-of-mass frame.
    pub target: Option<Pose>,
    /// The jets' wrench Fb `[F; T]` (base frame): the strongest value of
    /// each channel since the previous frame, so that short pulses show.
    pub jets: [f64; 6],
}

impl Replay {
    /// The replay of `rec`, a run of `s`; a capture gives its `handles`
    /// (target frame) and its grasp time.
    pub fn new(s: &Scenario, rec: &Recorder, handles: &[Handle], grasp_time: Option<f64>) -> Self {
        let model = Model::new(&s.robot);
        let b = &s.robot.base;
        let inertia = [b.inertia.ixx, b.inertia.iyy, b.inertia.izz];
        let frames = frames(&model, rec, s.capture.is_some());
        let jet_scale = [0, 3].map(|c| {
            frames
                .iter()
                .flat_map(|f| &f.jets[c..c + 3])
                .fold(0.0, |m: f64, x| m.max(x.abs()))
        });
        Replay {
            name: s.name.clone(),
            robot: s.robot.name.clone(),
            base: Solid {
                size: box_size(b.mass, inertia),
                centre: b.com,
            },
            arms: arms(&model),
            target: s.capture.as_ref().map(|c| TargetView {
                body: Solid {
                    size: box_size(c.target.mass, c.target.inertia.diagonal().into()),
                    centre: [0.0; 3],
                },
                handles: handles.iter().map(|h| pose(&h.position, &h.rotation)).collect(),
                grasp_time,
            }),
            jet_scale,
            frames,
        }
    }

    /// The page: template, viewer, three.js and this data as JSON.
    pub fn html(&self) -> String {
        let json = serde_json::to_string(self).expect("plain data serialises");
        fill(
            TEMPLATE,
            &[
                ("{{TITLE}}", &html_escape(&self.name)),
                ("{{DATA}}", &json.replace('<', "\\u003c")),
                ("{{THREE}}", &three_expression()),
                ("{{VIEWER}}", VIEWER),
            ],
        )
    }

    /// Writes `replay.html` into `dir`.
    pub fn write(&self, dir: &Path) -> std::io::Result<PathBuf> {
        let path = dir.join("replay.html");
        std::fs::write(&path, self.html())?;
        Ok(path)
    }
}

/// Edge lengths of the homogeneous box of `mass` whose moments about its
/// centre are `i` (products of inertia ignored): a_x^2 = 6 (I_yy + I_zz -
/// I_xx) / m, and so on; no edge shorter than a tenth of the longest (or
/// 0.1 m for a point mass).
fn box_size(mass: f64, i: [f64; 3]) -> [f64; 3] {
    let edge = |k: usize| (6.0 * (i[(k + 1) % 3] + i[(k + 2) % 3] - i[k]) / mass).max(0.0).sqrt();
    let e = [edge(0), edge(1), edge(2)].map(|x| if x.is_finite() { x } else { 0.0 });
    let longest = e.iter().copied().fold(0.0, f64::max);
    let floor = if longest > 0.0 { 0.1 * longest } else { 0.1 };
    e.map(|x| round(x.max(floor)))
}

fn arms(model: &Model) -> Vec<ArmView> {
    model
        .arms
        .iter()
        .map(|a| ArmView {
            name: a.name.clone(),
            first: a.joints.start,
            end: a.joints.end,
        })
        .collect()
}

/// The recorded rows decimated to [`FRAME_HZ`] (the first and the last row kept).
fn frames(model: &Model, rec: &Recorder, capture: bool) -> Vec<Frame> {
    let n = rec.len();
    let row_dt = if n > 1 { rec.row(1).t() - rec.row(0).t() } else { 1.0 };
    let stride = ((1.0 / FRAME_HZ / row_dt).round() as usize).max(1);
    let mut kept: Vec<usize> = (0..n).step_by(stride).collect();
    if n > 0 && kept.last() != Some(&(n - 1)) {
        kept.push(n - 1);
    }
    let mut kin = Kinematics::<f64>::new(model);
    let mut previous = 0;
    kept.iter()
        .map(|&i| {
            let jets = strongest_jets(rec, previous..=i);
            previous = i + 1;
            frame(model, &mut kin, &rec.row(i), capture, jets)
        })
        .collect()
}

/// Per channel, the base actuator value of largest magnitude in `rows`.
fn strongest_jets(rec: &Recorder, rows: std::ops::RangeInclusive<usize>) -> [f64; 6] {
    let mut out = [0.0f64; 6];
    for r in rows {
        for (o, &v) in out.iter_mut().zip(rec.row(r).base_actuator()) {
            if v.abs() > o.abs() {
                *o = v;
            }
        }
    }
    out.map(|x| round_to(x, 1e3))
}

fn frame(model: &Model, kin: &mut Kinematics<f64>, row: &Row<'_>, capture: bool, jets: [f64; 6]) -> Frame {
    let s = row.state();
    kin.update(model, s.q());
    let r0 = s.r0();
    let rot0 = s.attitude().to_rotation_matrix().into_inner();
    let inertial = |rotation: &[[f64; 3]; 3], origin: [f64; 3]| {
        pose(&(r0 + rot0 * Vector3::from(origin)), &(rot0 * matrix(rotation)))
    };
    let links = kin.links.iter().map(|l| inertial(&l.rotation, l.origin)).collect();
    let tips = (0..model.arms.len())
        .map(|a| {
            let tip = kin.tip_pose(model, a);
            inertial(&tip.rotation, tip.origin)
        })
        .collect();
    let target = capture.then(|| {
        let t = TargetState::read(&s.extra()[..target::STATES]);
        pose(&t.position, &t.attitude.to_rotation_matrix().into_inner())
    });
    Frame {
        t: round_to(row.t(), 1e6),
        base: pose(&r0, &rot0),
        links,
        tips,
        target,
        jets,
    }
}

/// The row-major array `m` as a matrix.
fn matrix(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

/// `[x, y, z, qw, qx, qy, qz]` of a position and a rotation matrix, rounded.
fn pose(p: &Vector3<f64>, r: &Matrix3<f64>) -> Pose {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    [p.x, p.y, p.z, q.w, q.i, q.j, q.k].map(round)
}

fn round(x: f64) -> f64 {
    round_to(x, 1e5)
}

/// `x` rounded to `1 / scale`.
fn round_to(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// `template` with each marker (in order, each once) replaced by its text;
/// the inserted texts are not searched.
fn fill(template: &str, parts: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(template.len() + parts.iter().map(|(_, v)| v.len()).sum::<usize>());
    let mut rest = template;
    for (marker, value) in parts {
        let at = rest
            .find(marker)
            .unwrap_or_else(|| panic!("the replay template has {marker}"));
        out += &rest[..at];
        out += value;
        rest = &rest[at + marker.len()..];
    }
    out + rest
}

/// three.js as one expression: its module's code in a function that
/// returns the exports (`export{a as B, ..}` becomes `return {B: a, ..}`),
/// so that it can sit inline in the page's script.
fn three_expression() -> String {
    let at = THREE
        .rfind("export{")
        .expect("three.module.min.js ends with its export list");
    let list = &THREE[at + "export{".len()..];
    let list = &list[..list.find('}').expect("the export list is closed")];
    let fields: Vec<String> = list
        .split(',')
        .map(|item| match item.split_once(" as ") {
            Some((local, name)) => format!("{}:{}", name.trim(), local.trim()),
            None => item.trim().to_string(),
        })
        .collect();
    format!("(()=>{{{}\nreturn {{{}}};}})()", &THREE[..at], fields.join(","))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_of_the_shipped_robot_and_a_box_of_the_capture_target() {
        assert_eq!(box_size(400.0, [150.0; 3]), [1.5; 3]);
        let t = box_size(100.0, [12.0, 15.0, 10.0]);
        assert!((t[0] - (6.0f64 * 13.0 / 100.0).sqrt()).abs() < 1e-5, "{t:?}");
        assert_eq!(box_size(1.0, [0.0; 3]), [0.1; 3]);
    }

    #[test]
    fn three_becomes_one_expression_with_every_export() {
        let e = three_expression();
        assert!(e.starts_with("(()=>{"));
        assert!(!e.contains("export{"));
        for name in [
            "WebGLRenderer:",
            "Scene:",
            "PerspectiveCamera:",
            "ArrowHelper:",
            "CylinderGeometry:",
        ] {
            assert!(e.contains(name), "{name}");
        }
    }

    #[test]
    fn markers_are_replaced_once_and_inserted_text_is_left_alone() {
        let out = fill("a{{X}}b{{Y}}c", &[("{{X}}", "{{Y}}"), ("{{Y}}", "2")]);
        assert_eq!(out, "a{{Y}}b2c");
    }
}
