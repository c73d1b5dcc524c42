//! `spacearm import`: a robot description from a URDF.

use std::path::PathBuf;

use crate::urdf::{ImportOptions, import};

use super::{CliError, write_output};

/// Import a URDF as a robot description (YAML, SPEC section 2).
///
/// The base is the root link (or --base LINK) and floats; its frame is the
/// base frame. Links on fixed joints merge into their parent (mass, CoM and
/// inertia combined exactly); every chain of revolute or continuous joints
/// from the base to a leaf becomes an arm, and each description link keeps
/// the name of the URDF link its joint moves. A joint axis other than z
/// turns that link's frame so the axis becomes z (exactly for +-x, +-y, -z).
/// Prismatic and mimic joints must be frozen (floating and planar joints are
/// refused); visual, collision and limits are ignored. What a description
/// cannot express is refused with one line naming the joint or link (exit
/// 2). The rules in full: docs/urdf.md.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The URDF file.
    urdf: PathBuf,
    /// Make a joint fixed at VALUE (default 0): an angle for a revolute or
    /// continuous joint (0.3, pi/2, 90deg), metres for a prismatic one, such
    /// as gripper fingers or a head joint on the torso. Repeat for each joint.
    #[arg(long, value_name = "JOINT[=VALUE]")]
    freeze: Vec<String>,
    /// The base link (default: the URDF's root link). It must be fixed to the
    /// root through fixed or frozen joints.
    #[arg(long, value_name = "LINK")]
    base: Option<String>,
    /// An arm's end-effector frame: a link fixed to the arm's last link
    /// (default: its only massless end link, else the last link's frame).
    /// Repeat for each arm.
    #[arg(long, value_name = "LINK")]
    tip: Vec<String>,
    /// The robot name, [a-z0-9_]+ (default: the URDF's, in lower case).
    #[arg(long)]
    name: Option<String>,
    /// Snap joint-origin angles within TOL radians of a multiple of pi/4 to
    /// that multiple exactly (URDFs often write 1.5708 for pi/2); the import
    /// says how many it snapped.
    #[arg(long, value_name = "TOL")]
    snap_angles: Option<f64>,
    /// Write the description to this file instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let source = args.urdf.display().to_string();
    let text = std::fs::read_to_string(&args.urdf).map_err(|e| CliError::Input(format!("{source}: {e}")))?;
    let opts = ImportOptions {
        freeze: args
            .freeze
            .iter()
            .map(|f| match f.split_once('=') {
                Some((joint, value)) => (joint.to_string(), Some(value.to_string())),
                None => (f.clone(), None),
            })
            .collect(),
        base: args.base,
        tips: args.tip,
        name: args.name,
        snap_angles: args.snap_angles,
    };
    let imported = import(&text, &source, &opts).map_err(|e| CliError::Input(e.to_string()))?;
    write_output(&imported.yaml, args.output.as_ref())?;
    let d = &imported.description;
    eprintln!(
        "imported {}: base '{}' {:.3} kg, {} arm(s), {} joints, {} fixed link(s) merged, {} joint(s) frozen",
        d.name,
        imported.base_link,
        d.base.mass,
        d.arms.len(),
        d.dof(),
        imported.merged,
        imported.frozen.len()
    );
    if let Some(tol) = opts.snap_angles {
        eprintln!(
            "snapped {} angle(s) within {tol} rad of a multiple of pi/4",
            imported.snapped
        );
    }
    for note in &imported.notes {
        eprintln!("note: {note}");
    }
    Ok(())
}
