//! URDF export of a robot description.
//!
//! The base becomes the root link; each arm link a link with a revolute
//! joint about its local z axis; each tip a massless link on a fixed joint.
//! Conventions match: URDF's rpy is the description's rpy, and its inertia
//! is about the CoM in the link axes.

use std::fmt::Write;

use spacearm_runtime::description::{Placement, RigidBody, RobotDescription};

/// The URDF text of `desc`.
pub fn to_urdf(desc: &RobotDescription) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>\n<robot name=\"{}\">", desc.name);
    link(&mut s, "base", Some(&desc.base));
    for arm in &desc.arms {
        let mut parent = "base".to_string();
        for l in &arm.links {
            link(&mut s, &l.name, Some(&l.body));
            joint(
                &mut s,
                &format!("{}_joint", l.name),
                "revolute",
                &parent,
                &l.name,
                &l.joint,
            );
            parent = l.name.clone();
        }
        let tip = format!("{}_tip", arm.name);
        link(&mut s, &tip, None);
        joint(&mut s, &format!("{tip}_joint"), "fixed", &parent, &tip, &arm.tip);
    }
    s.push_str("</robot>\n");
    s
}

fn vec3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn link(s: &mut String, name: &str, body: Option<&RigidBody>) {
    let _ = writeln!(s, "  <link name=\"{name}\">");
    if let Some(b) = body {
        let i = b.inertia;
        let _ = writeln!(
            s,
            "    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>",
            vec3(b.com),
            b.mass,
            i.ixx,
            i.ixy,
            i.ixz,
            i.iyy,
            i.iyz,
            i.izz
        );
    }
    let _ = writeln!(s, "  </link>");
}

fn joint(s: &mut String, name: &str, kind: &str, parent: &str, child: &str, p: &Placement) {
    let rpy = p.rpy.map(|a| a.value());
    let _ = writeln!(s, "  <joint name=\"{name}\" type=\"{kind}\">");
    let _ = writeln!(s, "    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>");
    let _ = writeln!(s, "    <origin xyz=\"{}\" rpy=\"{}\"/>", vec3(p.xyz), vec3(rpy));
    if kind == "revolute" {
        let _ = writeln!(
            s,
            "    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"-1e9\" upper=\"1e9\" effort=\"1e9\" velocity=\"1e9\"/>"
        );
    }
    let _ = writeln!(s, "  </joint>");
}
