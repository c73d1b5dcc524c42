//! The parts of a URDF that carry kinematics and mass: `<link>` with its
//! `<inertial>`, `<joint>` with its type, parent, child, origin, axis and
//! mimic. Visual, collision, limits, transmissions, Gazebo and any other
//! element are ignored.

use std::collections::HashSet;

use roxmltree::Node;

use super::frame::Vec3;

/// A URDF document reduced to what the import reads.
#[derive(Debug)]
pub struct Urdf {
    pub name: String,
    /// In document order.
    pub links: Vec<UrdfLink>,
    /// In document order.
    pub joints: Vec<UrdfJoint>,
}

#[derive(Debug)]
pub struct UrdfLink {
    pub name: String,
    pub inertial: Option<Inertial>,
}

/// `<inertial>`: the inertia tensor is about the CoM, in the axes of `origin`.
#[derive(Debug)]
pub struct Inertial {
    pub origin: Origin,
    pub mass: f64,
    /// `[ixx, ixy, ixz, iyy, iyz, izz]`.
    pub inertia: [f64; 6],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    pub xyz: Vec3,
    pub rpy: Vec3,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

#[derive(Debug)]
pub struct UrdfJoint {
    pub name: String,
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    pub origin: Origin,
    /// As written (URDF's default is `1 0 0`), not normalised.
    pub axis: Vec3,
    /// The joint this one mimics, if any.
    pub mimic: Option<String>,
}

/// Parses URDF text; an error is one line (no file name).
pub fn parse(text: &str) -> Result<Urdf, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("malformed XML: {e}"))?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(format!(
            "the root element is <{}>, not <robot>",
            robot.tag_name().name()
        ));
    }
    let name = required(robot, "name", "<robot>")?.to_string();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in robot.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => links.push(link(node)?),
            "joint" => joints.push(joint(node)?),
            _ => {}
        }
    }
    unique(links.iter().map(|l| l.name.as_str()), "link")?;
    unique(joints.iter().map(|j| j.name.as_str()), "joint")?;
    Ok(Urdf { name, links, joints })
}

fn unique<'a>(names: impl Iterator<Item = &'a str>, what: &str) -> Result<(), String> {
    let mut seen = HashSet::new();
    for name in names {
        if !seen.insert(name) {
            return Err(format!("two {what}s are named '{name}'"));
        }
    }
    Ok(())
}

fn link(node: Node) -> Result<UrdfLink, String> {
    let name = required(node, "name", "<link>")?.to_string();
    let inertial = match child(node, "inertial") {
        None => None,
        Some(i) => Some(inertial(i).map_err(|e| format!("link '{name}': <inertial>: {e}"))?),
    };
    Ok(UrdfLink { name, inertial })
}

fn inertial(node: Node) -> Result<Inertial, String> {
    let origin = origin(node)?;
    let mass_node = child(node, "mass").ok_or("no <mass>")?;
    let mass = number(required(mass_node, "value", "<mass>")?, "<mass> value")?;
    if mass < 0.0 {
        return Err(format!("negative mass {mass}"));
    }
    let inertia_node = child(node, "inertia").ok_or("no <inertia>")?;
    let mut inertia = [0.0; 6];
    for (v, key) in inertia.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
        *v = number(required(inertia_node, key, "<inertia>")?, key)?;
    }
    Ok(Inertial { origin, mass, inertia })
}

fn joint(node: Node) -> Result<UrdfJoint, String> {
    let name = required(node, "name", "<joint>")?.to_string();
    let within = |e: String| format!("joint '{name}': {e}");
    let kind = match required(node, "type", "<joint>").map_err(within)? {
        "revolute" => JointKind::Revolute,
        "continuous" => JointKind::Continuous,
        "prismatic" => JointKind::Prismatic,
        "fixed" => JointKind::Fixed,
        "floating" => JointKind::Floating,
        "planar" => JointKind::Planar,
        other => {
            return Err(within(format!(
                "unknown joint type '{other}' (URDF has revolute, continuous, prismatic, fixed, floating, planar)"
            )));
        }
    };
    let end = |tag: &str| -> Result<String, String> {
        let n = child(node, tag).ok_or_else(|| within(format!("no <{tag}>")))?;
        Ok(required(n, "link", &format!("<{tag}>")).map_err(within)?.to_string())
    };
    let (parent, child_link) = (end("parent")?, end("child")?);
    let origin = origin(node).map_err(within)?;
    let axis = match child(node, "axis") {
        None => [1.0, 0.0, 0.0],
        Some(a) => vec3(required(a, "xyz", "<axis>").map_err(within)?, "<axis> xyz").map_err(within)?,
    };
    let mimic = match child(node, "mimic") {
        None => None,
        Some(m) => Some(required(m, "joint", "<mimic>").map_err(within)?.to_string()),
    };
    Ok(UrdfJoint {
        name,
        kind,
        parent,
        child: child_link,
        origin,
        axis,
        mimic,
    })
}

/// The `<origin>` child of `node` (identity when absent).
fn origin(node: Node) -> Result<Origin, String> {
    let Some(o) = child(node, "origin") else {
        return Ok(Origin {
            xyz: [0.0; 3],
            rpy: [0.0; 3],
        });
    };
    let read = |key: &str| match o.attribute(key) {
        None => Ok([0.0; 3]),
        Some(text) => vec3(text, &format!("<origin> {key}")),
    };
    Ok(Origin {
        xyz: read("xyz")?,
        rpy: read("rpy")?,
    })
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|n| n.is_element() && n.tag_name().name() == tag)
}

fn required<'a>(node: Node<'a, '_>, key: &str, what: &str) -> Result<&'a str, String> {
    node.attribute(key)
        .ok_or_else(|| format!("{what} has no {key} attribute"))
}

fn vec3(text: &str, what: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = text.split_whitespace().collect();
    let [x, y, z] = parts[..] else {
        return Err(format!("{what} '{text}': expected three numbers"));
    };
    Ok([number(x, what)?, number(y, what)?, number(z, what)?])
}

fn number(text: &str, what: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{what} '{text}': not a finite number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_links_joints_and_defaults() {
        let urdf = parse(
            r#"<robot name="r"><link name="a"><inertial><mass value="2"/>
               <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
               <link name="b"/><joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
               <material name="m"/></robot>"#,
        )
        .unwrap();
        assert_eq!(urdf.name, "r");
        let a = urdf.links[0].inertial.as_ref().unwrap();
        assert_eq!((a.mass, a.inertia[3], a.origin.xyz), (2.0, 2.0, [0.0; 3]));
        assert!(urdf.links[1].inertial.is_none());
        let j = &urdf.joints[0];
        assert_eq!(
            (j.kind, j.axis, j.mimic.as_deref()),
            (JointKind::Continuous, [1.0, 0.0, 0.0], None)
        );
    }

    #[test]
    fn errors_name_the_element() {
        let bad = [
            ("<robot name='r'><link name='a'>", "malformed XML"),
            ("<robo name='r'/>", "not <robot>"),
            (
                "<robot name='r'><link name='a'/><link name='a'/></robot>",
                "two links are named 'a'",
            ),
            (
                "<robot name='r'><joint name='j' type='ball'><parent link='a'/><child link='b'/></joint></robot>",
                "joint 'j': unknown joint type 'ball'",
            ),
            (
                "<robot name='r'><joint name='j' type='fixed'><parent link='a'/></joint></robot>",
                "joint 'j': no <child>",
            ),
            (
                "<robot name='r'><joint name='j' type='fixed'><parent link='a'/><child link='b'/><origin xyz='1 2'/></joint></robot>",
                "joint 'j': <origin> xyz '1 2': expected three numbers",
            ),
            (
                "<robot name='r'><link name='a'><inertial><mass value='x'/></inertial></link></robot>",
                "link 'a': <inertial>: <mass> value 'x': not a finite number",
            ),
            (
                "<robot name='r'><link name='a'><inertial><mass value='-1'/></inertial></link></robot>",
                "link 'a': <inertial>: negative mass -1",
            ),
        ];
        for (text, want) in bad {
            let err = parse(text).unwrap_err();
            assert!(err.contains(want), "{text}: {err}");
            assert!(!err.contains('\n'), "{err}");
        }
    }
}
