//! From the URDF's tree of links to the description's base and serial arms.
//!
//! 1. The joints must make one tree: every link has at most one parent
//!    joint, exactly one link (the root) has none, and every link is reached
//!    from the root.
//! 2. Each joint either turns (revolute or continuous, not frozen) or is
//!    rigid (fixed, or frozen at a value). Anything else is refused.
//! 3. Links joined by rigid joints are one body. The base body holds the base
//!    link (the root or `--base`) and is expressed in its frame. Every other
//!    body starts at the link a turning joint moves; its frame is that link's
//!    frame turned so that the joint axis becomes z (the description's joints
//!    all turn about z), exactly for the signed coordinate axes.
//! 4. Every turning joint on the base body starts an arm, in document order;
//!    a body may carry at most one turning joint (arms are serial chains).

use std::collections::{HashMap, HashSet, VecDeque};
use std::f64::consts::FRAC_PI_4;

use crate::description::{Angle, Arm, Link, Placement, RigidBody, RobotDescription};

use super::ImportOptions;
use super::frame::{self, Mass, Vec3, Xform};
use super::xml::{JointKind, Urdf, UrdfJoint};

/// A description and what it was made of, for the comments and the summary.
pub struct Built {
    pub desc: RobotDescription,
    pub base_link: String,
    /// Links merged into the base, besides the base link.
    pub base_merged: Vec<String>,
    /// Per arm: the tip link (if the tip is a URDF link) and per link.
    pub arms: Vec<(Option<String>, Vec<LinkOrigin>)>,
    pub frozen: Frozen,
    /// Angles moved to a multiple of pi/4 by `--snap-angles`.
    pub snapped: usize,
    /// Choices the user may want to know about (one line each).
    pub notes: Vec<String>,
}

/// `(joint, value)` of every frozen joint, the value as text.
pub type Frozen = Vec<(String, String)>;

/// Where one description link comes from.
pub struct LinkOrigin {
    pub joint: String,
    pub kind: JointKind,
    /// Unit axis in the URDF parent frame.
    pub axis: Vec3,
    /// Links fixed to it and merged into it.
    pub merged: Vec<String>,
}

/// What a joint does once frozen joints are fixed.
enum Motion {
    Rigid(Xform),
    /// Turns about this unit axis of the frame `origin` places.
    Turns {
        origin: Xform,
        axis: Vec3,
    },
}

/// The link tree with every joint's motion.
struct Tree<'a> {
    urdf: &'a Urdf,
    index: HashMap<&'a str, usize>,
    /// Per link: the joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// Per link: the joints whose parent it is, in document order.
    child_joints: Vec<Vec<usize>>,
    motions: Vec<Motion>,
}

/// An arm's tip: its placement, the URDF link it is (if any) and a note.
type Tip = (Placement, Option<String>, Option<String>);

/// One rigid body: its links and their frames in the body frame.
struct Body {
    links: Vec<(usize, Xform)>,
}

/// The description of `urdf`; an error is one line naming the joint, link or
/// option at fault.
pub fn build(urdf: &Urdf, opts: &ImportOptions) -> Result<Built, String> {
    let mut snapped = 0;
    let (motions, frozen) = motions(urdf, opts, &mut snapped)?;
    let tree = Tree::new(urdf, motions)?;
    let base_link = match &opts.base {
        Some(b) => *tree
            .index
            .get(b.as_str())
            .ok_or_else(|| format!("--base {b}: no link '{b}' in the URDF"))?,
        None => tree.root(),
    };
    let base = tree.base_body(base_link)?;
    let base_mass = tree.mass(&base).filter(|m| m.mass > 0.0).ok_or_else(|| {
        format!(
            "the base link '{}' and the links fixed to it have no mass",
            urdf.links[base_link].name
        )
    })?;
    let mut used_tips = HashSet::new();
    let mut arm_names = HashSet::new();
    let mut arms = Vec::new();
    let mut origins = Vec::new();
    let mut notes = Vec::new();
    for j in tree.turning_joints_on(&base) {
        let (links, last, link_origins) = tree.arm(j, &base)?;
        let (tip, tip_link, note) = tree.tip(&last, opts, &mut used_tips)?;
        let name = unique_name(arm_name(tip_link.as_deref(), &links), &mut arm_names);
        notes.extend(note.map(|n| format!("arm '{name}': {n}")));
        arms.push(Arm { name, links, tip });
        origins.push((tip_link, link_origins));
    }
    if arms.is_empty() {
        return Err("no joint turns: the description needs at least one arm of revolute joints".into());
    }
    if let Some(t) = opts.tips.iter().find(|t| !used_tips.contains(t.as_str())) {
        return Err(format!("--tip {t}: not a link fixed to the last link of an arm"));
    }
    let desc = RobotDescription {
        name: opts.name.clone().unwrap_or_else(|| robot_name(&urdf.name)),
        base: rigid_body(&base_mass),
        arms,
    };
    Ok(Built {
        desc,
        base_link: urdf.links[base_link].name.clone(),
        base_merged: tree.names(&base, base_link),
        arms: origins,
        frozen,
        snapped,
        notes,
    })
}

/// Every joint's motion, in document order, with the frozen joints' values.
fn motions(urdf: &Urdf, opts: &ImportOptions, snapped: &mut usize) -> Result<(Vec<Motion>, Frozen), String> {
    let mut freeze: HashMap<&str, Option<&str>> = HashMap::new();
    for (joint, value) in &opts.freeze {
        let known = urdf.joints.iter().find(|j| &j.name == joint);
        match known {
            None => return Err(format!("--freeze {joint}: no joint '{joint}' in the URDF")),
            Some(j) if j.kind == JointKind::Fixed => {
                return Err(format!("--freeze {joint}: joint '{joint}' is fixed already"));
            }
            Some(_) if freeze.insert(joint, value.as_deref()).is_some() => {
                return Err(format!("--freeze {joint}: given twice"));
            }
            Some(_) => {}
        }
    }
    if let Some(tol) = opts.snap_angles
        && !(tol.is_finite() && (0.0..FRAC_PI_4 / 2.0).contains(&tol))
    {
        return Err(format!("--snap-angles {tol}: the tolerance must be in [0, pi/8)"));
    }
    let mut frozen = Vec::new();
    let mut out = Vec::with_capacity(urdf.joints.len());
    for j in &urdf.joints {
        let rpy = j.origin.rpy.map(|a| snap(a, opts.snap_angles, snapped));
        let origin = Xform::from_rpy(j.origin.xyz, rpy);
        let motion = match freeze.get(j.name.as_str()) {
            Some(value) => {
                let (motion, shown) = frozen_motion(j, origin, *value)?;
                frozen.push((j.name.clone(), shown));
                motion
            }
            None => free_motion(j, origin)?,
        };
        out.push(motion);
    }
    Ok((out, frozen))
}

/// `x` as an angle; within `tol` of a multiple of pi/4 it becomes that
/// multiple exactly (counted).
fn snap(x: f64, tol: Option<f64>, snapped: &mut usize) -> Angle {
    let angle = pi_fraction_of(x);
    let Some(tol) = tol else { return angle };
    let k = (x / FRAC_PI_4).round();
    match Angle::pi_fraction(k as i64, 4) {
        Some(exact) if !angle.is_exact() && (x - exact.value()).abs() <= tol => {
            *snapped += 1;
            exact
        }
        _ => angle,
    }
}

/// Denominators tried by [`pi_fraction_of`]: up to 180, the degrees a
/// description writes as `30deg`.
const MAX_PI_DENOMINATOR: i64 = 180;

/// `x` as an angle, exact when it is the very `f64` a description computes
/// for `num/den * pi` (as `spacearm urdf` writes `pi/6` or `30deg`), or
/// within 2 ulp of a multiple of pi/4 (as the description reads numbers).
fn pi_fraction_of(x: f64) -> Angle {
    let angle = Angle::from(x);
    if angle.is_exact() || x.abs() > 8.0 {
        return angle;
    }
    (1..=MAX_PI_DENOMINATOR)
        .filter_map(|den| Angle::pi_fraction((x * den as f64 / std::f64::consts::PI).round() as i64, den))
        .find(|a| a.value() == x)
        .unwrap_or(angle)
}

fn free_motion(j: &UrdfJoint, origin: Xform) -> Result<Motion, String> {
    let name = &j.name;
    match j.kind {
        JointKind::Fixed => Ok(Motion::Rigid(origin)),
        JointKind::Revolute | JointKind::Continuous => {
            if let Some(m) = &j.mimic {
                return Err(format!(
                    "joint '{name}' mimics joint '{m}': a description has independent joints only (freeze it: --freeze {name})"
                ));
            }
            Ok(Motion::Turns {
                origin,
                axis: unit_axis(j)?,
            })
        }
        JointKind::Prismatic => Err(format!(
            "joint '{name}' is prismatic: a description has revolute joints only (freeze it: --freeze {name}[=METRES])"
        )),
        JointKind::Floating | JointKind::Planar => Err(format!(
            "joint '{name}' is {}: a description has revolute joints only (the base floats already: import from the link below it with --base)",
            if j.kind == JointKind::Floating {
                "floating"
            } else {
                "planar"
            }
        )),
    }
}

/// A frozen joint's fixed transform, and its value as shown in comments.
fn frozen_motion(j: &UrdfJoint, origin: Xform, value: Option<&str>) -> Result<(Motion, String), String> {
    let name = &j.name;
    let bad = |why: String| format!("--freeze {name}={}: {why}", value.unwrap_or(""));
    match j.kind {
        JointKind::Revolute | JointKind::Continuous => {
            let angle = value.map_or(Ok(Angle::ZERO), Angle::parse).map_err(bad)?;
            let turn = Xform::from_rot([0.0; 3], frame::about(unit_axis(j)?, angle));
            Ok((Motion::Rigid(origin.then(&turn)), angle.to_string()))
        }
        JointKind::Prismatic => {
            let d = match value {
                None => 0.0,
                Some(v) => v
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|d| d.is_finite())
                    .ok_or_else(|| bad("not a finite number of metres".into()))?,
            };
            let a = unit_axis(j)?;
            let slide = Xform::from_rpy([a[0] * d, a[1] * d, a[2] * d], [Angle::ZERO; 3]);
            Ok((Motion::Rigid(origin.then(&slide)), format!("{d:?} m")))
        }
        JointKind::Fixed | JointKind::Floating | JointKind::Planar => Err(format!(
            "--freeze {name}: only revolute, continuous and prismatic joints can be frozen"
        )),
    }
}

/// The joint axis, normalised (the six signed coordinate axes stay exact).
fn unit_axis(j: &UrdfJoint) -> Result<Vec3, String> {
    let [x, y, z] = j.axis;
    let scale = x.abs().max(y.abs()).max(z.abs());
    if scale == 0.0 {
        return Err(format!("joint '{}': the axis is zero", j.name));
    }
    let v = [x / scale, y / scale, z / scale];
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    Ok(v.map(|c| c / n))
}

impl<'a> Tree<'a> {
    /// Checks that the joints make one tree of the URDF's links.
    fn new(urdf: &'a Urdf, motions: Vec<Motion>) -> Result<Tree<'a>, String> {
        let index: HashMap<&str, usize> = urdf
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let n = urdf.links.len();
        let mut parent_joint = vec![None; n];
        let mut child_joints = vec![Vec::new(); n];
        for (k, j) in urdf.joints.iter().enumerate() {
            let find = |link: &str, role: &str| {
                index
                    .get(link)
                    .copied()
                    .ok_or_else(|| format!("joint '{}': {role} link '{link}' is not defined", j.name))
            };
            let (p, c) = (find(&j.parent, "parent")?, find(&j.child, "child")?);
            if p == c {
                return Err(format!("joint '{}' joins link '{}' to itself", j.name, j.parent));
            }
            if let Some(other) = parent_joint[c].replace(k) {
                return Err(format!(
                    "link '{}' is the child of two joints, '{}' and '{}' (a closed loop; a URDF is a tree)",
                    j.child, urdf.joints[other].name, j.name
                ));
            }
            child_joints[p].push(k);
        }
        let roots: Vec<&str> = (0..n)
            .filter(|&l| parent_joint[l].is_none())
            .map(|l| urdf.links[l].name.as_str())
            .collect();
        match roots[..] {
            [] if n == 0 => return Err("the URDF has no link".into()),
            [] => return Err("the joints form a cycle: every link has a parent".into()),
            [_] => {}
            _ => {
                return Err(format!(
                    "{} root links ('{}'): the links of a URDF make one tree",
                    roots.len(),
                    roots.join("', '")
                ));
            }
        }
        let tree = Tree {
            urdf,
            index,
            parent_joint,
            child_joints,
            motions,
        };
        let mut reached = vec![false; n];
        let mut queue = VecDeque::from([tree.root()]);
        while let Some(l) = queue.pop_front() {
            reached[l] = true;
            queue.extend(tree.child_joints[l].iter().map(|&j| tree.child(j)));
        }
        if let Some(l) = reached.iter().position(|r| !r) {
            return Err(format!("the joints form a cycle through link '{}'", urdf.links[l].name));
        }
        Ok(tree)
    }

    fn root(&self) -> usize {
        self.parent_joint
            .iter()
            .position(Option::is_none)
            .expect("checked in Tree::new")
    }

    fn child(&self, joint: usize) -> usize {
        self.index[self.urdf.joints[joint].child.as_str()]
    }

    fn parent(&self, joint: usize) -> usize {
        self.index[self.urdf.joints[joint].parent.as_str()]
    }

    fn link_name(&self, link: usize) -> &str {
        &self.urdf.links[link].name
    }

    /// The base link and every link rigidly joined to it, above or below, in
    /// the base link's frame.
    fn base_body(&self, base: usize) -> Result<Body, String> {
        let mut links = vec![(base, Xform::IDENTITY)];
        let mut seen = HashSet::from([base]);
        let mut k = 0;
        while k < links.len() {
            let (l, pose) = links[k];
            k += 1;
            if let Some(j) = self.parent_joint[l] {
                let p = self.parent(j);
                match &self.motions[j] {
                    Motion::Rigid(x) if seen.insert(p) => links.push((p, pose.then(&x.inverse()))),
                    Motion::Rigid(_) => {}
                    Motion::Turns { .. } => {
                        return Err(format!(
                            "joint '{}' turns between the root link '{}' and the base link '{}': the base must be fixed to the root (freeze it, or choose another --base)",
                            self.urdf.joints[j].name,
                            self.link_name(self.root()),
                            self.link_name(base)
                        ));
                    }
                }
            }
            for &j in &self.child_joints[l] {
                let c = self.child(j);
                if let Motion::Rigid(x) = &self.motions[j]
                    && seen.insert(c)
                {
                    links.push((c, pose.then(x)));
                }
            }
        }
        Ok(Body { links })
    }

    /// `top` and the links rigidly fixed below it, in the frame `top_frame`
    /// (the frame of `top` in the body frame).
    fn body_below(&self, top: usize, top_frame: Xform) -> Body {
        let mut links = vec![(top, top_frame)];
        let mut k = 0;
        while k < links.len() {
            let (l, pose) = links[k];
            k += 1;
            for &j in &self.child_joints[l] {
                if let Motion::Rigid(x) = &self.motions[j] {
                    links.push((self.child(j), pose.then(x)));
                }
            }
        }
        Body { links }
    }

    /// The turning joints whose parent link is in `body`, in document order.
    fn turning_joints_on(&self, body: &Body) -> Vec<usize> {
        let links: HashSet<usize> = body.links.iter().map(|&(l, _)| l).collect();
        (0..self.urdf.joints.len())
            .filter(|&j| matches!(self.motions[j], Motion::Turns { .. }) && links.contains(&self.parent(j)))
            .collect()
    }

    /// The arm that starts with turning joint `first` on body `on`: its
    /// links, its last body and where each link comes from.
    fn arm(&self, first: usize, on: &Body) -> Result<(Vec<Link>, Body, Vec<LinkOrigin>), String> {
        let mut links = Vec::new();
        let mut origins = Vec::new();
        let (mut joint, mut parent_body) = (first, None::<Body>);
        loop {
            let parent_pose = self.pose_in(parent_body.as_ref().unwrap_or(on), self.parent(joint));
            let Motion::Turns { origin, axis } = &self.motions[joint] else {
                unreachable!("arm joints turn")
            };
            let align = Xform::from_rot([0.0; 3], frame::z_to(*axis));
            let placement = parent_pose.then(origin).then(&align);
            let top = self.child(joint);
            let body = self.body_below(top, align.inverse());
            let j = &self.urdf.joints[joint];
            let mass = self.mass(&body).filter(|m| m.mass > 0.0).ok_or_else(|| {
                format!(
                    "link '{}' (moved by joint '{}') has no mass, nor has any link fixed to it: a description link needs mass > 0 (freeze '{}' if it carries nothing)",
                    self.link_name(top),
                    j.name,
                    j.name
                )
            })?;
            links.push(Link {
                name: self.link_name(top).to_string(),
                joint: placement.placement(),
                body: rigid_body(&mass),
            });
            origins.push(LinkOrigin {
                joint: j.name.clone(),
                kind: j.kind,
                axis: *axis,
                merged: self.names(&body, top),
            });
            match self.turning_joints_on(&body)[..] {
                [] => return Ok((links, body, origins)),
                [next] => (joint, parent_body) = (next, Some(body)),
                [a, b, ..] => {
                    return Err(format!(
                        "link '{l}' branches: joints '{}' and '{}' both turn, and an arm is a serial chain (freeze one of them, or the joints from the base to '{l}' so that it joins the base)",
                        self.urdf.joints[a].name,
                        self.urdf.joints[b].name,
                        l = self.link_name(self.parent(a)),
                    ));
                }
            }
        }
    }

    /// The frame of `link` in the frame of `body`, which holds it.
    fn pose_in(&self, body: &Body, link: usize) -> Xform {
        body.links
            .iter()
            .find(|&&(l, _)| l == link)
            .expect("the parent is in the body")
            .1
    }

    /// The tip of an arm whose last body is `last`: a `--tip` link in it, else
    /// its only massless leaf link, else the body frame itself (with a note).
    fn tip(&self, last: &Body, opts: &ImportOptions, used: &mut HashSet<String>) -> Result<Tip, String> {
        let named: Vec<&(usize, Xform)> = last
            .links
            .iter()
            .filter(|(l, _)| opts.tips.iter().any(|t| t == self.link_name(*l)))
            .collect();
        let top = last.links[0].0;
        let chosen = match named[..] {
            [one] => Some(*one),
            [a, b, ..] => {
                return Err(format!(
                    "--tip {} and --tip {}: both on the last link of one arm",
                    self.link_name(a.0),
                    self.link_name(b.0)
                ));
            }
            [] => None,
        };
        if let Some((l, pose)) = chosen {
            used.insert(self.link_name(l).to_string());
            return Ok((pose.placement(), Some(self.link_name(l).to_string()), None));
        }
        let leaves: Vec<&(usize, Xform)> = last
            .links
            .iter()
            .skip(1)
            .filter(|(l, _)| self.child_joints[*l].is_empty() && !self.has_mass(*l))
            .collect();
        match leaves[..] {
            [&(l, pose)] => Ok((pose.placement(), Some(self.link_name(l).to_string()), None)),
            _ => {
                let why = if leaves.is_empty() {
                    "no massless end link".to_string()
                } else {
                    let names: Vec<&str> = leaves.iter().map(|(l, _)| self.link_name(*l)).collect();
                    format!("{} massless end links ({})", names.len(), names.join(", "))
                };
                Ok((
                    last.links[0].1.placement(),
                    None,
                    Some(format!(
                        "{why}: the tip is the frame of link '{}' (choose another with --tip LINK)",
                        self.link_name(top)
                    )),
                ))
            }
        }
    }

    fn has_mass(&self, link: usize) -> bool {
        self.urdf.links[link]
            .inertial
            .as_ref()
            .is_some_and(|i| i.mass > 0.0 || i.inertia.iter().any(|&v| v != 0.0))
    }

    /// The combined mass properties of `body` in its frame.
    fn mass(&self, body: &Body) -> Option<Mass> {
        let parts: Vec<Mass> = body
            .links
            .iter()
            .filter(|(l, _)| self.has_mass(*l))
            .map(|(l, pose)| {
                let i = self.urdf.links[*l].inertial.as_ref().expect("has_mass");
                let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
                let axes = Xform::from_rpy(i.origin.xyz, i.origin.rpy.map(Angle::from));
                Mass {
                    mass: i.mass,
                    com: [0.0; 3],
                    inertia: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
                }
                .moved(&pose.then(&axes))
            })
            .collect();
        Mass::combined(&parts)
    }

    /// The names of the links of `body` other than `except`.
    fn names(&self, body: &Body, except: usize) -> Vec<String> {
        body.links
            .iter()
            .filter(|(l, _)| *l != except)
            .map(|(l, _)| self.link_name(*l).to_string())
            .collect()
    }
}

fn rigid_body(m: &Mass) -> RigidBody {
    RigidBody {
        mass: m.mass,
        com: m.com,
        inertia: m.inertia_elements(),
    }
}

/// The arm's name: its tip link without a `_tip` suffix (as `spacearm urdf`
/// writes tips), else its last link.
fn arm_name(tip: Option<&str>, links: &[Link]) -> String {
    let base = match tip {
        Some(t) => t.strip_suffix("_tip").filter(|s| !s.is_empty()).unwrap_or(t),
        None => &links.last().expect("one link at least").name,
    };
    base.chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' })
        .collect()
}

fn unique_name(name: String, seen: &mut HashSet<String>) -> String {
    let mut candidate = name.clone();
    let mut k = 2;
    while !seen.insert(candidate.clone()) {
        candidate = format!("{name}_{k}");
        k += 1;
    }
    candidate
}

/// A module-safe robot name from the URDF's: lower case, `[a-z0-9_]`,
/// starting with a letter.
fn robot_name(urdf_name: &str) -> String {
    let mut name: String = urdf_name
        .to_ascii_lowercase()
        .chars()
        .map(|c| {
            if c.is_ascii_lowercase() || c.is_ascii_digit() {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !name.starts_with(|c: char| c.is_ascii_lowercase()) {
        name.insert_str(0, "robot_");
    }
    name
}
