//! URDF import: a robot description from a URDF written by anyone.
//!
//! - The base is the URDF root link, or the link named by
//!   [`ImportOptions::base`]; the base frame is that link's frame, so M and C
//!   compare directly with any tool that floats the same link.
//! - Links joined by fixed joints (or by joints frozen at a value) are merged
//!   into one body: masses, centres of mass and inertias are combined
//!   exactly, inertial origins with rotations included.
//! - Every serial chain from the base to a leaf becomes an arm; each
//!   description link keeps the name of the URDF link its joint moves.
//! - `continuous` joints are revolute joints. A joint axis other than z
//!   turns the link's frame so that the axis becomes z: by exact quarter
//!   turns for the six signed coordinate axes, by the shortest rotation
//!   otherwise. The link's mass properties and children follow the frame.
//! - Refused, with one line naming the joint or link: malformed XML,
//!   missing links, cycles and closed loops, several roots, unknown joint
//!   types, unfrozen prismatic, floating, planar or mimic joints, a body
//!   carrying two turning joints (a branch inside an arm), a link without
//!   mass, and whatever the description's own rules refuse (an inertia that
//!   is not positive definite, an invalid name).
//!
//! Visual, collision, limits, dynamics, transmissions and Gazebo elements
//! are ignored.

mod frame;
mod tree;
mod xml;
mod yaml;

use spacearm_runtime::description::{DescriptionError, RobotDescription};

/// How to read the URDF.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Joints made fixed, each at a value (`None`: 0): an angle for revolute
    /// and continuous joints (`0.3`, `pi/2`, `90deg`), metres for prismatic.
    pub freeze: Vec<(String, Option<String>)>,
    /// The base link (default: the root link).
    pub base: Option<String>,
    /// End-effector links, at most one per arm, fixed to an arm's last link
    /// (default: the arm's only massless end link, else its last link).
    pub tips: Vec<String>,
    /// The robot name (default: the URDF's, made lower-case `[a-z0-9_]`).
    pub name: Option<String>,
    /// Joint-origin angles within this many radians of a multiple of pi/4
    /// become that multiple exactly.
    pub snap_angles: Option<f64>,
}

/// An imported description.
#[derive(Debug)]
pub struct Imported {
    /// The description, as read back from [`Imported::yaml`].
    pub description: RobotDescription,
    /// The description file, with comments naming the URDF parts.
    pub yaml: String,
    /// The URDF link whose frame is the base frame.
    pub base_link: String,
    /// The number of URDF links merged into other links' bodies.
    pub merged: usize,
    /// The joints frozen, with their values.
    pub frozen: Vec<(String, String)>,
    /// The number of angles `--snap-angles` made exact.
    pub snapped: usize,
    /// Choices made for the user, one line each (e.g. which frame is a tip).
    pub notes: Vec<String>,
}

/// Why a URDF could not be imported: one line naming the file and the joint,
/// link or option at fault.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ImportError(String);

/// Imports URDF `text`; `source` names it in messages and in the YAML header.
pub fn import(text: &str, source: &str, opts: &ImportOptions) -> Result<Imported, ImportError> {
    let fail = |e: String| ImportError(format!("{source}: {e}"));
    let urdf = xml::parse(text).map_err(fail)?;
    let built = tree::build(&urdf, opts).map_err(fail)?;
    let yaml = yaml::write(&built, source);
    let description = RobotDescription::from_yaml(&yaml, source).map_err(|e| ImportError(explain(&e, &built)))?;
    let merged = built.base_merged.len()
        + built
            .arms
            .iter()
            .flat_map(|(_, links)| links)
            .map(|l| l.merged.len())
            .sum::<usize>();
    Ok(Imported {
        description,
        yaml,
        base_link: built.base_link,
        merged,
        frozen: built.frozen,
        snapped: built.snapped,
        notes: built.notes,
    })
}

/// A description rule broken by the import, in the URDF's terms: the field
/// `arms[0].links[2].inertia` becomes link 'forearm_link' (the URDF link).
fn explain(e: &DescriptionError, built: &tree::Built) -> String {
    let DescriptionError::Invalid { file, field, message } = e else {
        return e.to_string();
    };
    let d = &built.desc;
    let what = if field == "name" {
        format!("robot name (choose one with --name); {field}")
    } else if field.starts_with("base") {
        format!(
            "the base (URDF link '{}' and the links fixed to it); {field}",
            built.base_link
        )
    } else {
        let index = |key: &str| -> Option<usize> {
            let start = field.find(key)? + key.len();
            field[start..].split(']').next()?.parse().ok()
        };
        match (index("arms["), index("links[")) {
            (Some(a), Some(l)) => format!("URDF link '{}'; {field}", d.arms[a].links[l].name),
            (Some(a), None) => format!("arm '{}'; {field}", d.arms[a].name),
            _ => field.clone(),
        }
    };
    format!("{file}: {what}: {message}")
}
