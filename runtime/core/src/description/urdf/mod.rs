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

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::description::{DescriptionError, RobotDescription};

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

/// The options of `NAME.urdf` kept beside it in `NAME.import`, a YAML file
/// (not `.yaml`, so that tools that read every `robots/*.yaml` as a
/// description pass it by) with the
/// keys of `spacearm import`'s options: `freeze: {JOINT: VALUE}`, `base`,
/// `tips: [LINK]`, `name`, `snap_angles`), so that a URDF in `robots/`
/// builds and loads like a description.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Companion {
    #[serde(default)]
    freeze: BTreeMap<String, serde_yaml::Value>,
    base: Option<String>,
    #[serde(default)]
    tips: Vec<String>,
    name: Option<String>,
    snap_angles: Option<f64>,
}

/// The companion options file of `urdf`: `NAME.import` beside `NAME.urdf`.
pub fn companion_path(urdf: &Path) -> PathBuf {
    urdf.with_extension("import")
}

/// Imports the URDF file `path` with the options of its companion file
/// ([`companion_path`]; absent: the defaults).
pub fn import_file(path: &Path) -> Result<Imported, ImportError> {
    let source = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| ImportError(format!("{source}: cannot read the file: {e}")))?;
    import(&text, &source, &companion_options(path)?)
}

/// The options in the companion file of `urdf` ([`companion_path`]), or
/// the defaults if it has none.
pub fn companion_options(urdf: &Path) -> Result<ImportOptions, ImportError> {
    let path = companion_path(urdf);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(ImportOptions::default());
    };
    let file = path.display().to_string();
    let c: Companion =
        crate::yaml_error::parse(&text).map_err(|e| ImportError(DescriptionError::yaml(&file, e).to_string()))?;
    let value = |v: &serde_yaml::Value| match v {
        serde_yaml::Value::String(s) => Ok(s.clone()),
        serde_yaml::Value::Number(n) => Ok(n.to_string()),
        _ => Err(ImportError(format!(
            "{file}: freeze: a value is a number or an angle such as pi/2"
        ))),
    };
    Ok(ImportOptions {
        freeze: c
            .freeze
            .iter()
            .map(|(j, v)| Ok((j.clone(), Some(value(v)?))))
            .collect::<Result<_, ImportError>>()?,
        base: c.base,
        tips: c.tips,
        name: c.name,
        snap_angles: c.snap_angles,
    })
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn companion(text: &str) -> (tempfile_free::Dir, Result<ImportOptions, ImportError>) {
        let dir = tempfile_free::Dir::new();
        let urdf = dir.0.join("arm.urdf");
        std::fs::write(companion_path(&urdf), text).unwrap();
        let opts = companion_options(&urdf);
        (dir, opts)
    }

    /// A scratch folder removed on drop (the core has no tempfile dependency).
    mod tempfile_free {
        pub struct Dir(pub std::path::PathBuf);
        impl Dir {
            pub fn new() -> Self {
                static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
                let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let p = std::env::temp_dir().join(format!("spacearm-companion-{}-{n}", std::process::id()));
                std::fs::create_dir_all(&p).unwrap();
                Dir(p)
            }
        }
        impl Drop for Dir {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    #[test]
    fn a_companion_file_gives_the_options_of_the_command() {
        let (_d, opts) =
            companion("freeze: {finger: 0.02, head: pi/2}\nbase: hub\ntips: [hand]\nname: arm\nsnap_angles: 1.0e-9\n");
        let o = opts.unwrap();
        assert_eq!(
            o.freeze,
            vec![
                ("finger".to_string(), Some("0.02".to_string())),
                ("head".to_string(), Some("pi/2".to_string()))
            ]
        );
        assert_eq!(
            (o.base.as_deref(), o.tips, o.name.as_deref()),
            (Some("hub"), vec!["hand".to_string()], Some("arm"))
        );
        assert_eq!(o.snap_angles, Some(1e-9));
    }

    #[test]
    fn no_companion_file_means_the_defaults_and_a_bad_one_is_refused_with_its_place() {
        let dir = tempfile_free::Dir::new();
        let o = companion_options(&dir.0.join("none.urdf")).unwrap();
        assert!(o.freeze.is_empty() && o.base.is_none() && o.tips.is_empty());
        let (_d, err) = companion("base: hub\nfreez: {}\n");
        let msg = err.unwrap_err().to_string();
        assert!(
            msg.contains("arm.import:2:1") && msg.contains("unknown field `freez`"),
            "{msg}"
        );
        let (_d, err) = companion("freeze: {finger: [1, 2]}\n");
        assert!(err.unwrap_err().to_string().contains("freeze"));
    }
}
