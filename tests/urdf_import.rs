//! `spacearm import ROBOT.urdf`: URDFs written by others (tests/fixtures/urdf,
//! from the example-robot-data package) import to descriptions whose M and C
//! equal those of dynibo loading the same URDF, joints matched by name; the
//! export of every shipped robot imports back to the same description; bad
//! URDFs are refused with one line and exit code 2.
//!
//! Conventions as in tests/urdf_export.rs (base pose = identity): dynibo's
//! generalized velocity is [w0, v0, qdot'] with its joints in its own order,
//! spacearm's [v0, w0, qdot], so M_spacearm = P^T M_dynibo P; dynibo's base
//! acceleration is the classical one, so C_spacearm = P^T C_dynibo +
//! M[:, v0] (w0 x v0) (see benches/dynamics.rs). Frozen joints are joints in
//! dynibo: they are held at their frozen values with zero velocity, and the
//! rows and columns of the other coordinates are compared. dynibo refuses
//! `<mimic>`, so its copy of a URDF has the mimic elements removed (every
//! mimic joint is frozen in the import, so they do not matter).

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use dynibo::{BaseState, FloatingRobot, Frame, Twist};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spacearm::runtime::dynamics::kinematics::Pose;
use spacearm::runtime::nalgebra::{DMatrix, DVector};
use spacearm::runtime::{Dynamics, GenericDynamics, Model, RobotDescription};
use spacearm::urdf::{ImportOptions, import, to_urdf};

use common::{spacearm_in, workspace};

const STATES: usize = 12;
/// Relative to the largest entry of M (or C).
const TOL: f64 = 1e-10;

/// A vendored URDF, the import options it needs and its arms' tip links.
struct Fixture {
    file: &'static str,
    args: &'static [&'static str],
    /// `(root, base)`: a massless root link fixed to the link given as
    /// `--base`. dynibo floats the root and refuses one without mass, so its
    /// copy of the URDF floats `base` instead (see [`peer_copy`]).
    peer_root: Option<(&'static str, &'static str)>,
    /// Per arm, the URDF link whose frame is the tip.
    tips: &'static [&'static str],
}

const FIXTURES: &[Fixture] = &[
    Fixture {
        file: "ur5_robot.urdf",
        args: &["--base", "base_link", "--tip", "tool0"],
        peer_root: Some(("world", "base_link")),
        tips: &["tool0"],
    },
    Fixture {
        file: "panda.urdf",
        peer_root: None,
        args: &[
            "--freeze",
            "panda_finger_joint1=0.02",
            "--freeze",
            "panda_finger_joint2=0.03",
        ],
        tips: &["panda_hand_tcp"],
    },
    Fixture {
        file: "baxter.urdf",
        peer_root: Some(("base", "torso")),
        args: &[
            "--base",
            "torso",
            "--freeze",
            "head_pan=0.4",
            "--freeze",
            "l_gripper_l_finger_joint=0.01",
            "--freeze",
            "l_gripper_r_finger_joint=-0.01",
            "--freeze",
            "r_gripper_l_finger_joint",
            "--freeze",
            "r_gripper_r_finger_joint",
            "--tip",
            "left_gripper",
            "--tip",
            "right_gripper",
        ],
        tips: &["right_gripper", "left_gripper"],
    },
    Fixture {
        file: "so100.urdf",
        peer_root: None,
        args: &["--freeze", "gripper=0.3"],
        tips: &["gripper"],
    },
    Fixture {
        file: "kinova.urdf",
        args: &["--base", "j2s6s200_link_base"],
        peer_root: Some(("base", "j2s6s200_link_base")),
        tips: &["j2s6s200_end_effector"],
    },
];

fn fixture(file: &str) -> PathBuf {
    workspace().join("tests/fixtures/urdf").join(file)
}

/// `(joint, value)` of the `--freeze` arguments.
fn frozen(args: &[&str]) -> Vec<(String, f64)> {
    args.windows(2)
        .filter(|w| w[0] == "--freeze")
        .map(|w| match w[1].split_once('=') {
            Some((j, v)) => (j.to_string(), v.parse().expect("a number")),
            None => (w[1].to_string(), 0.0),
        })
        .collect()
}

/// URDF child link -> the joint that moves it, read from the file.
fn joint_of_link(urdf: &str) -> HashMap<String, String> {
    let doc = roxmltree::Document::parse(urdf).expect("XML");
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
        .map(|j| {
            let child = j.children().find(|n| n.has_tag_name("child")).expect("child");
            (
                child.attribute("link").expect("link").to_string(),
                j.attribute("name").expect("name").to_string(),
            )
        })
        .collect()
}

/// dynibo's copy of a URDF: without `<mimic>` elements (it refuses them)
/// and, for `Some((root, base))`, without the massless root link and its
/// fixed joint to `base`; the root's other children, if any, hang from
/// `base` instead (the joint must then be the identity).
fn peer_copy(urdf: &str, reroot: Option<(&str, &str)>) -> String {
    let doc = roxmltree::Document::parse(urdf).expect("XML");
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for n in doc.descendants() {
        let name = n.attribute("name");
        let link_of = |tag: &str| {
            n.children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.attribute("link"))
        };
        if n.has_tag_name("mimic") {
            edits.push((n.range(), String::new()));
        } else if let Some((root, base)) = reroot {
            if n.has_tag_name("link") && name == Some(root) {
                edits.push((n.range(), String::new()));
            } else if n.has_tag_name("joint") && link_of("parent") == Some(root) && link_of("child") == Some(base) {
                let origin = n.children().find(|c| c.has_tag_name("origin"));
                let children = doc
                    .descendants()
                    .filter(|p| p.has_tag_name("parent") && p.attribute("link") == Some(root))
                    .count();
                for key in ["xyz", "rpy"] {
                    let v = origin.and_then(|o| o.attribute(key)).unwrap_or("0 0 0");
                    let identity = v.split_whitespace().all(|x| x.parse::<f64>() == Ok(0.0));
                    assert!(identity || children == 1, "{root} -> {base}: {v}, and other children");
                }
                edits.push((n.range(), String::new()));
            } else if n.has_tag_name("parent") && n.attribute("link") == Some(root) {
                edits.push((n.range(), format!("<parent link=\"{base}\"/>")));
            }
        }
    }
    edits.sort_by_key(|(r, _)| r.start);
    let mut out = String::new();
    let mut at = 0;
    for (r, text) in edits {
        if r.start < at {
            continue; // inside a removed joint
        }
        out.push_str(&urdf[at..r.start]);
        out.push_str(&text);
        at = r.end;
    }
    out.push_str(&urdf[at..]);
    out
}

struct Peer {
    robot: FloatingRobot,
    /// spacearm generalized index -> dynibo's.
    map: Vec<usize>,
    /// dynibo joint index -> its frozen value (for the frozen joints).
    frozen: Vec<(usize, f64)>,
    _dir: tempfile::TempDir,
}

impl Peer {
    fn new(urdf: &str, reroot: Option<(&str, &str)>, desc: &RobotDescription, frozen_joints: &[(String, f64)]) -> Peer {
        let dir = tempfile::tempdir().expect("temporary directory");
        let path = dir.path().join("peer.urdf");
        std::fs::write(&path, peer_copy(urdf, reroot)).expect("write URDF");
        let robot = FloatingRobot::from_urdf(&path).expect("dynibo loads the URDF");
        let index = |name: &str| {
            (0..robot.joint_count())
                .find(|&d| robot.joint_name(d).expect("valid index") == name)
                .unwrap_or_else(|| panic!("dynibo has no joint {name}"))
        };
        let joints = joint_of_link(urdf);
        let mut map = vec![3, 4, 5, 0, 1, 2];
        for l in desc.arms.iter().flat_map(|a| &a.links) {
            map.push(6 + index(&joints[&l.name]));
        }
        let frozen: Vec<(usize, f64)> = frozen_joints.iter().map(|(j, v)| (index(j), *v)).collect();
        assert_eq!(
            robot.joint_count(),
            desc.dof() + frozen.len(),
            "{}: every dynibo joint is a description joint or frozen",
            desc.name
        );
        Peer {
            robot,
            map,
            frozen,
            _dir: dir,
        }
    }

    /// dynibo's joint positions and velocities for spacearm's `q`, `eta`.
    fn state(&self, q: &[f64], eta: &[f64]) -> (Vec<f64>, Vec<f64>, BaseState) {
        let n = self.robot.joint_count();
        let (mut qd, mut vd) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..q.len() {
            qd[self.map[6 + k] - 6] = q[k];
            vd[self.map[6 + k] - 6] = eta[6 + k];
        }
        for &(d, v) in &self.frozen {
            qd[d] = v;
        }
        let mut twist = Twist::zeros();
        for i in 0..3 {
            twist.angular[i] = eta[3 + i];
            twist.linear[i] = eta[i];
        }
        let base = BaseState::new(Frame::identity(), twist, Twist::zeros()).expect("finite base state");
        (qd, vd, base)
    }

    /// M and C of spacearm's coordinates, from dynibo.
    fn m_and_c(&mut self, q: &[f64], eta: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let (qd, vd, base) = self.state(q, eta);
        let nd = 6 + self.robot.joint_count();
        let nv = eta.len();
        let (mut md, mut cd) = (vec![0.0; nd * nd], vec![0.0; nd]);
        self.robot.mass_matrix(&base, &qd, &mut md).expect("dynibo CRBA");
        self.robot
            .velocity_product_forces(&base, &qd, &vd, &mut cd)
            .expect("dynibo RNEA");
        let map = &self.map;
        let m = DMatrix::from_fn(nv, nv, |i, j| md[map[i] + map[j] * nd]);
        let wxv = cross([eta[3], eta[4], eta[5]], [eta[0], eta[1], eta[2]]);
        let c = DVector::from_fn(nv, |i, _| cd[map[i]] + (0..3).map(|j| m[(i, j)] * wxv[j]).sum::<f64>());
        (m, c)
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn random_state(rng: &mut ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|_| rng.random_range(-3.1..3.1)).collect();
    let eta = (0..6 + n).map(|_| rng.random_range(-1.0..1.0)).collect();
    (q, eta)
}

/// `spacearm import` into a temporary folder: the description and stderr.
fn import_cli(urdf: &Path, args: &[&str]) -> (RobotDescription, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("imported.yaml");
    let mut all = vec![
        "import",
        urdf.to_str().expect("UTF-8 path"),
        "-o",
        out.to_str().expect("UTF-8"),
    ];
    all.extend_from_slice(args);
    let run = spacearm_in(&all, &workspace());
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "import {}: {stderr}", urdf.display());
    (RobotDescription::from_file(&out).expect("valid import"), stderr, dir)
}

/// M and C of spacearm (generic model) and of dynibo agree at random states,
/// and the tips sit where dynibo puts the tip links.
fn assert_matches_dynibo(
    label: &str,
    (urdf, reroot): (&str, Option<(&str, &str)>),
    desc: &RobotDescription,
    freeze: &[(String, f64)],
    tips: &[&str],
) {
    let mut peer = Peer::new(urdf, reroot, desc, freeze);
    let model = Model::new(desc);
    let (n, nv) = (model.dof(), model.nv());
    let mut generic = GenericDynamics::new(model);
    let mut rng = ChaCha8Rng::seed_from_u64(0x1a9d);
    let (mut m, mut c) = (DMatrix::zeros(nv, nv), DVector::zeros(nv));
    let zero = Pose {
        rotation: [[0.0; 3]; 3],
        origin: [0.0; 3],
    };
    let mut poses = vec![zero; desc.arms.len()];
    assert_eq!(tips.len(), desc.arms.len(), "{label}: arms");
    let tip_ids: Vec<_> = tips.iter().map(|t| peer.robot.link_id(t).expect("tip link")).collect();
    let (mut worst_m, mut worst_c) = (0.0f64, 0.0f64);
    for _ in 0..STATES {
        let (q, eta) = random_state(&mut rng, n);
        generic.mass_matrix(&q, &mut m);
        generic.bias(&q, &eta, &mut c);
        let (md, cd) = peer.m_and_c(&q, &eta);
        worst_m = worst_m.max(rel_err(m.as_slice(), md.as_slice()));
        worst_c = worst_c.max(rel_err(c.as_slice(), cd.as_slice()));
        generic.tip_poses(&q, &mut poses);
        let (qd, _, base) = peer.state(&q, &eta);
        for (a, id) in tip_ids.iter().enumerate() {
            let f = peer.robot.forward_kinematics(&base, &qd, *id).expect("dynibo FK");
            let r = f.rotation.to_rotation_matrix();
            for i in 0..3 {
                let dp = (poses[a].origin[i] - f.translation.vector[i]).abs();
                assert!(dp < 1e-12, "{label}: tip {} position differs by {dp:.2e}", tips[a]);
                for j in 0..3 {
                    let dr = (poses[a].rotation[i][j] - r[(i, j)]).abs();
                    assert!(dr < 1e-12, "{label}: tip {} rotation differs by {dr:.2e}", tips[a]);
                }
            }
        }
    }
    eprintln!("{label}: M {worst_m:.1e}, C {worst_c:.1e} relative to dynibo over {STATES} states");
    assert!(
        worst_m < TOL,
        "{label}: M differs from dynibo's by {worst_m:.3e} relative"
    );
    assert!(
        worst_c < TOL,
        "{label}: C differs from dynibo's by {worst_c:.3e} relative"
    );
}

#[test]
fn vendored_urdfs_match_dynibo() {
    for f in FIXTURES {
        let path = fixture(f.file);
        let text = std::fs::read_to_string(&path).expect("fixture");
        let (desc, stderr, _dir) = import_cli(&path, f.args);
        assert!(stderr.starts_with(&format!("imported {}", desc.name)), "{stderr}");
        // Each description link is named after a URDF link moved by a turning joint.
        let joints = joint_of_link(&text);
        for l in desc.arms.iter().flat_map(|a| &a.links) {
            assert!(joints.contains_key(&l.name), "{}: {} is no URDF link", f.file, l.name);
        }
        assert_matches_dynibo(f.file, (&text, f.peer_root), &desc, &frozen(f.args), f.tips);
    }
}

/// `spacearm dynamics` on an imported file prints what dynibo computes.
#[test]
fn dynamics_command_on_an_import_matches_dynibo() {
    let f = &FIXTURES[1];
    let path = fixture(f.file);
    let text = std::fs::read_to_string(&path).expect("fixture");
    let (desc, _, dir) = import_cli(&path, f.args);
    let mut peer = Peer::new(&text, f.peer_root, &desc, &frozen(f.args));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (q, eta) = random_state(&mut rng, desc.dof());
    let join = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    let yaml = dir.path().join("imported.yaml");
    let run = spacearm_in(
        &[
            "dynamics",
            yaml.to_str().expect("UTF-8"),
            "--q",
            &join(&q),
            "--eta",
            &join(&eta),
        ],
        &workspace(),
    );
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON");
    let nv = eta.len();
    let m: Vec<f64> = (0..nv * nv)
        .map(|k| json["mass_matrix"][k % nv][k / nv].as_f64().expect("number"))
        .collect();
    let c: Vec<f64> = (0..nv).map(|i| json["bias"][i].as_f64().expect("number")).collect();
    let (md, cd) = peer.m_and_c(&q, &eta);
    assert!(
        rel_err(&m, md.as_slice()) < TOL,
        "M: {:.3e}",
        rel_err(&m, md.as_slice())
    );
    assert!(
        rel_err(&c, cd.as_slice()) < TOL,
        "C: {:.3e}",
        rel_err(&c, cd.as_slice())
    );
}

/// A URDF with what real files rarely combine: oblique, negative and
/// non-unit joint axes, rotated inertial origins, massive links on fixed
/// joints with rotations, a frozen oblique revolute joint, two arms.
const OBLIQUE: &str = r#"<?xml version="1.0"?>
<robot name="Oblique Test-Robot">
  <link name="root"><inertial><mass value="20"/>
    <inertia ixx="2" ixy="0" ixz="0" iyy="3" iyz="0" izz="2.5"/></inertial></link>
  <joint name="root_fix" type="fixed"><parent link="root"/><child link="hub"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0.3 -0.2 1.1"/></joint>
  <link name="hub"><inertial><origin xyz="0.01 0.02 -0.03" rpy="0.5 0.1 -0.4"/><mass value="50"/>
    <inertia ixx="4" ixy="0.1" ixz="-0.2" iyy="5" iyz="0.05" izz="6"/></inertial></link>
  <joint name="a1" type="revolute"><parent link="hub"/><child link="a_l1"/>
    <origin xyz="0.5 0 0.2" rpy="0 0.4 0"/><axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="a_l1"><inertial><origin xyz="0.1 0.02 0.03" rpy="0.2 0.3 0.4"/><mass value="3"/>
    <inertia ixx="0.04" ixy="0.001" ixz="0.002" iyy="0.05" iyz="-0.003" izz="0.03"/></inertial></link>
  <joint name="a1_plate" type="fixed"><parent link="a_l1"/><child link="a_plate"/>
    <origin xyz="0.2 0.1 0" rpy="1.2 0 -0.7"/></joint>
  <link name="a_plate"><inertial><origin xyz="0 0.05 0" rpy="0 0 0.9"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial></link>
  <joint name="a2" type="continuous"><parent link="a_plate"/><child link="a_l2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 -2"/></joint>
  <link name="a_l2"><inertial><origin xyz="0.15 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <joint name="a_lock" type="revolute"><parent link="a_l2"/><child link="a_l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="a_l3"><inertial><origin xyz="0.05 0 0" rpy="0 1 0"/><mass value="0.8"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial></link>
  <joint name="a3" type="revolute"><parent link="a_l3"/><child link="a_l4"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.2"/><axis xyz="-1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="a_l4"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="a_tool" type="fixed"><parent link="a_l4"/><child link="a_tool"/>
    <origin xyz="0.05 0.01 0.02" rpy="0.1 0.2 0.3"/></joint>
  <link name="a_tool"/>
  <joint name="b1" type="revolute"><parent link="root"/><child link="b_l1"/>
    <origin xyz="-0.5 0 0" rpy="3.1 0 0"/><axis xyz="0 -1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="b_l1"><inertial><origin xyz="0 0.2 0"/><mass value="2.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
  <joint name="b2" type="revolute"><parent link="b_l1"/><child link="b_l2"/>
    <origin xyz="0 0.4 0"/><axis xyz="0 0 -1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="b_l2"><inertial><origin xyz="0 0.1 0" rpy="-0.6 0 0"/><mass value="1"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.005"/></inertial></link>
</robot>
"#;

#[test]
fn oblique_axes_rotated_inertials_and_frozen_joints_match_dynibo() {
    let opts = ImportOptions {
        freeze: vec![("a_lock".into(), Some("0.7".into()))],
        ..ImportOptions::default()
    };
    let imported = import(OBLIQUE, "oblique.urdf", &opts).expect("imports");
    let desc = &imported.description;
    assert_eq!(desc.name, "oblique_test_robot");
    let names: Vec<Vec<&str>> = desc
        .arms
        .iter()
        .map(|a| a.links.iter().map(|l| l.name.as_str()).collect())
        .collect();
    assert_eq!(names, [vec!["a_l1", "a_l2", "a_l4"], vec!["b_l1", "b_l2"]]);
    assert_eq!(
        desc.arms.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(),
        ["a_tool", "b_l2"]
    );
    // a_plate merges into a_l1, a_l3 (frozen) into a_l2, a_tool into a_l4, hub into the base.
    assert_eq!(imported.merged, 4);
    assert_eq!(imported.notes.len(), 1, "{:?}", imported.notes);
    assert!(imported.notes[0].contains("arm 'b_l2'"), "{:?}", imported.notes);
    assert_matches_dynibo(
        "oblique",
        (OBLIQUE, None),
        desc,
        &[("a_lock".into(), 0.7)],
        &["a_tool", "b_l2"],
    );
    // --base hub: the same robot seen from another base frame. The joint
    // block of M (base at rest) and the total mass do not depend on it.
    let hub = import(
        OBLIQUE,
        "oblique.urdf",
        &ImportOptions {
            base: Some("hub".into()),
            ..opts.clone()
        },
    )
    .expect("imports with --base hub");
    assert_eq!(hub.description.arms.len(), 2);
    let n = desc.dof();
    let q: Vec<f64> = (0..n).map(|k| 0.3 * k as f64 - 0.5).collect();
    let mass_matrix = |d: &RobotDescription| {
        let mut m = DMatrix::zeros(n + 6, n + 6);
        GenericDynamics::new(Model::new(d)).mass_matrix(&q, &mut m);
        m
    };
    let (m_root, m_hub) = (mass_matrix(desc), mass_matrix(&hub.description));
    let block = |m: &DMatrix<f64>| m.view((6, 6), (n, n)).iter().copied().collect::<Vec<_>>();
    assert!(rel_err(&block(&m_hub), &block(&m_root)) < 1e-13);
    assert!((m_hub[(0, 0)] - m_root[(0, 0)]).abs() < 1e-12);
}

fn robots() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(workspace().join("robots"))
        .expect("robots/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    files
}

/// Export then import gives back every shipped robot exactly (names, arms,
/// numbers bit for bit), and importing the import's own export reproduces
/// the YAML text.
#[test]
fn export_then_import_round_trips_every_robot() {
    for file in robots() {
        let desc = RobotDescription::from_file(&file).expect("valid description");
        let imported = import(&to_urdf(&desc), "robot.urdf", &ImportOptions::default()).expect("imports");
        assert_eq!(imported.description, desc, "{}", file.display());
        assert_eq!(imported.snapped, 0);
        assert!(imported.notes.is_empty(), "{:?}", imported.notes);
        let again = import(&to_urdf(&imported.description), "robot.urdf", &ImportOptions::default()).expect("imports");
        assert_eq!(again.yaml, imported.yaml, "{}", file.display());
    }
}

/// The same through the commands: `spacearm urdf` then `spacearm import`.
#[test]
fn urdf_then_import_commands_round_trip() {
    let dir = tempfile::tempdir().expect("temporary directory");
    for file in robots() {
        let desc = RobotDescription::from_file(&file).expect("valid description");
        let urdf = dir.path().join(format!("{}.urdf", desc.name));
        let yaml = dir.path().join(format!("{}.yaml", desc.name));
        let (u, y) = (urdf.to_str().expect("UTF-8"), yaml.to_str().expect("UTF-8"));
        let run = spacearm_in(&["urdf", file.to_str().expect("UTF-8"), "-o", u], &workspace());
        assert!(run.status.success());
        let run = spacearm_in(&["import", u, "-o", y], &workspace());
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        assert_eq!(
            RobotDescription::from_file(&yaml).expect("valid"),
            desc,
            "{}",
            file.display()
        );
    }
}

/// `--snap-angles` makes the UR5's 1.57079632679 exact and says how many
/// angles it moved: the joint-origin angles within the tolerance of a
/// multiple of pi/4 that are not already one (to 2 ulp).
#[test]
fn snap_angles_makes_right_angles_exact_and_counts_them() {
    let path = fixture("ur5_robot.urdf");
    let text = std::fs::read_to_string(&path).expect("fixture");
    let tol = 1e-8;
    let doc = roxmltree::Document::parse(&text).expect("XML");
    let expected = doc
        .descendants()
        .filter(|n| n.has_tag_name("origin") && n.parent().is_some_and(|p| p.has_tag_name("joint")))
        .flat_map(|o| {
            o.attribute("rpy")
                .unwrap_or("0 0 0")
                .split_whitespace()
                .map(|v| v.parse::<f64>().expect("number"))
                .collect::<Vec<_>>()
        })
        .filter(|&v| {
            let off = (v - (v / std::f64::consts::FRAC_PI_4).round() * std::f64::consts::FRAC_PI_4).abs();
            off > 1e-15 && off <= tol
        })
        .count();
    assert!(expected >= 4, "the UR5 writes right angles to 11 decimals");
    let (desc, stderr, _dir) = import_cli(&path, &["--tip", "tool0", "--snap-angles", "1e-8"]);
    assert!(
        stderr.contains(&format!("snapped {expected} angle(s) within 0.00000001 rad")),
        "{stderr}"
    );
    for arm in &desc.arms {
        for p in arm.links.iter().map(|l| &l.joint).chain([&arm.tip]) {
            assert!(p.rpy.iter().all(|a| a.is_exact()), "{:?}", p.rpy);
        }
    }
    let (plain, _, _d) = import_cli(&path, &["--tip", "tool0"]);
    assert!(plain.arms[0].links[1].joint.rpy.iter().any(|a| !a.is_exact()));
}

/// Bad URDFs and options: one line naming the file and the joint or link,
/// exit code 2.
#[test]
fn bad_urdfs_are_refused_with_one_line() {
    let link = |name: &str| {
        format!(
            "<link name='{name}'><inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>"
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str| {
        format!(
            "<joint name='{name}' type='{kind}'><parent link='{parent}'/><child link='{child}'/><axis xyz='0 0 1'/></joint>"
        )
    };
    let robot = |parts: &[String]| format!("<robot name='bad'>{}</robot>", parts.concat());
    let chain = || vec![link("a"), link("b"), joint("j1", "revolute", "a", "b")];
    let with = |extra: Vec<String>| robot(&[chain(), extra].concat());
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        ("<robot name='bad'><link name='a'>".into(), vec![], "malformed XML"),
        ("<robot name='bad'><link name='a'></robot>".into(), vec![], "malformed XML"),
        (with(vec![joint("j2", "revolute", "b", "nowhere")]), vec![], "joint 'j2': child link 'nowhere' is not defined"),
        (with(vec![joint("j2", "revolute", "ghost", "b")]), vec![], "joint 'j2': parent link 'ghost' is not defined"),
        (
            with(vec![link("c"), link("d"), joint("j2", "fixed", "c", "d"), joint("j3", "fixed", "d", "c")]),
            vec![],
            "the joints form a cycle through link 'c'",
        ),
        (
            robot(&[link("a"), link("b"), joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "a")]),
            vec![],
            "cycle",
        ),
        (with(vec![link("c"), joint("j2", "revolute", "a", "c"), joint("j3", "revolute", "b", "c")]), vec![], "link 'c' is the child of two joints, 'j2' and 'j3'"),
        (with(vec![link("c"), joint("j2", "ball", "b", "c")]), vec![], "joint 'j2': unknown joint type 'ball'"),
        (with(vec![link("c"), joint("j2", "prismatic", "b", "c")]), vec![], "joint 'j2' is prismatic"),
        (with(vec![link("c"), joint("j2", "floating", "b", "c")]), vec![], "joint 'j2' is floating"),
        (with(vec![link("c")]), vec![], "2 root links ('a', 'c')"),
        (
            with(vec![link("c"), link("d"), joint("j2", "revolute", "b", "c"), joint("j3", "continuous", "b", "d")]),
            vec![],
            "link 'b' branches: joints 'j2' and 'j3' both turn",
        ),
        (
            with(vec!["<link name='m'/>".into(), link("c"), joint("j2", "revolute", "b", "m"), joint("j3", "revolute", "m", "c")]),
            vec![],
            "link 'm' (moved by joint 'j2') has no mass",
        ),
        (
            with(vec![
                link("c"),
                "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><mimic joint='j1'/></joint>".into(),
            ]),
            vec![],
            "joint 'j2' mimics joint 'j1'",
        ),
        (robot(&[link("a"), link("b"), joint("j1", "fixed", "a", "b")]), vec![], "no joint turns"),
        (
            robot(&[link("a"), link("b-1"), joint("j1", "revolute", "a", "b-1")]),
            vec![],
            "URDF link 'b-1'; arms[0].links[0].name: invalid name",
        ),
        (
            robot(&[
                link("a"),
                "<link name='b'><inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='-1'/></inertial></link>".into(),
                joint("j1", "revolute", "a", "b"),
            ]),
            vec![],
            "URDF link 'b'; arms[0].links[0].inertia: not positive definite",
        ),
        (
            robot(&["<link name='a'/>".into(), link("b"), joint("j1", "revolute", "a", "b")]),
            vec![],
            "the base link 'a' and the links fixed to it have no mass",
        ),
        (with(vec![]), vec!["--freeze", "nope"], "--freeze nope: no joint 'nope'"),
        (with(vec![]), vec!["--freeze", "j1=abc"], "--freeze j1=abc: invalid angle 'abc'"),
        (with(vec![]), vec!["--freeze", "j1", "--freeze", "j1=0.1"], "--freeze j1: given twice"),
        (
            with(vec![link("c"), joint("j2", "fixed", "b", "c")]),
            vec!["--freeze", "j2"],
            "--freeze j2: joint 'j2' is fixed already",
        ),
        (with(vec![]), vec!["--base", "nope"], "--base nope: no link 'nope'"),
        (with(vec![]), vec!["--base", "b"], "joint 'j1' turns between the root link 'a' and the base link 'b'"),
        (with(vec![]), vec!["--tip", "a"], "--tip a: not a link fixed to the last link of an arm"),
        (with(vec![]), vec!["--snap-angles", "1"], "--snap-angles 1: the tolerance must be in [0, pi/8)"),
        (with(vec![]), vec!["--name", "Bad Name"], "robot name (choose one with --name)"),
    ];
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("bad.urdf");
    let shown = path.to_str().expect("UTF-8");
    for (text, args, want) in &cases {
        std::fs::write(&path, text).expect("write");
        let mut all = vec!["import", shown];
        all.extend_from_slice(args);
        let run = spacearm_in(&all, &workspace());
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{text} {args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{text}: {stderr}");
        assert!(stderr.starts_with(&format!("error: {shown}: ")), "{stderr}");
        assert!(stderr.contains(want), "{text} {args:?}:\n  {stderr}  lacks {want:?}");
        assert!(run.stdout.is_empty());
    }
    let missing = spacearm_in(&["import", "no/such.urdf"], &workspace());
    assert_eq!(missing.status.code(), Some(2));
}
