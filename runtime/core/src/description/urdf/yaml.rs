//! The description as YAML in the layout of `robots/*.yaml`, with comments
//! naming the URDF joints and links each part comes from.
//!
//! Numbers are written in Rust's shortest round-trip form and exact angles
//! as `pi/2` and the like, so the file parses back to the same description,
//! bit for bit.

use std::fmt::Write;

use crate::description::{Angle, Inertia, Placement, RigidBody};

use super::tree::{Built, LinkOrigin};
use super::xml::JointKind;

/// The YAML text of `built`, imported from `source`.
pub fn write(built: &Built, source: &str) -> String {
    let d = &built.desc;
    let mut s = String::new();
    let _ = writeln!(s, "# Imported from {source} by `spacearm import`.");
    let _ = writeln!(
        s,
        "# Each link is the URDF link its joint moves; its frame is that link's frame, turned\n\
         # so that the joint axis is z where the URDF axis is not. Fixed links are merged."
    );
    let _ = writeln!(
        s,
        "# Base: URDF link '{}' (its frame is the base frame){}.",
        built.base_link,
        merged(&built.base_merged)
    );
    if !built.frozen.is_empty() {
        let frozen: Vec<String> = built.frozen.iter().map(|(j, v)| format!("{j} = {v}")).collect();
        let _ = writeln!(s, "# Frozen joints: {}.", frozen.join(", "));
    }
    if built.snapped > 0 {
        let _ = writeln!(
            s,
            "# {} angles snapped to multiples of pi/4 (--snap-angles).",
            built.snapped
        );
    }
    let _ = writeln!(s, "name: {}", scalar(&d.name));
    s.push_str("base:\n");
    body(&mut s, "  ", &d.base);
    s.push_str("arms:\n");
    for (arm, (tip_link, origins)) in d.arms.iter().zip(&built.arms) {
        let _ = writeln!(s, "  - name: {}\n    links:", scalar(&arm.name));
        for (link, origin) in arm.links.iter().zip(origins) {
            let _ = writeln!(s, "      # {}", describe(origin));
            let _ = writeln!(s, "      - name: {}", scalar(&link.name));
            let _ = writeln!(s, "        joint: {}", placement(&link.joint));
            body(&mut s, "        ", &link.body);
        }
        match tip_link {
            Some(t) => {
                let _ = writeln!(s, "    # Tip: URDF link '{t}'.");
            }
            None => {
                let last = &arm.links.last().expect("one link at least").name;
                let _ = writeln!(s, "    # Tip: the frame of link '{last}'.");
            }
        }
        let _ = writeln!(s, "    tip: {}", placement(&arm.tip));
    }
    s
}

fn describe(o: &LinkOrigin) -> String {
    let kind = if o.kind == JointKind::Continuous {
        "continuous"
    } else {
        "revolute"
    };
    let axis = o.axis.map(|a| format!("{a:?}")).join(", ");
    format!("URDF joint '{}' ({kind}, axis [{axis}]){}", o.joint, merged(&o.merged))
}

fn merged(names: &[String]) -> String {
    if names.is_empty() {
        String::new()
    } else {
        format!("; merged: {}", names.join(", "))
    }
}

fn body(s: &mut String, indent: &str, b: &RigidBody) {
    let _ = writeln!(s, "{indent}mass: {}", num(b.mass));
    let _ = writeln!(s, "{indent}com: {}", vec3(b.com));
    let _ = writeln!(s, "{indent}inertia: {}", inertia(&b.inertia));
}

fn inertia(i: &Inertia) -> String {
    let [xx, yy, zz, xy, xz, yz] = [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz].map(num);
    format!("{{ixx: {xx}, iyy: {yy}, izz: {zz}, ixy: {xy}, ixz: {xz}, iyz: {yz}}}")
}

fn placement(p: &Placement) -> String {
    let rpy = p.rpy.map(|a: Angle| a.to_string()).join(", ");
    format!("{{xyz: {}, rpy: [{rpy}]}}", vec3(p.xyz))
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}]", v.map(num).join(", "))
}

/// Rust's shortest round-trip form, with `-0.0` written as `0.0`.
fn num(x: f64) -> String {
    format!("{:?}", x + 0.0)
}

/// A name as a YAML scalar: plain when it cannot be read as anything but a
/// string, double-quoted otherwise.
fn scalar(name: &str) -> String {
    let plain = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(
            name.to_ascii_lowercase().as_str(),
            "true" | "false" | "null" | "yes" | "no" | "on" | "off" | "y" | "n"
        );
    if plain {
        name.to_string()
    } else {
        serde_json::to_string(name).expect("a string serialises")
    }
}
