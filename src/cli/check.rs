//! `spacearm check`: validate a description and summarise it.

use std::path::PathBuf;

use spacearm_runtime::Model;

use super::{CliError, load_robot};

/// Validate a robot description and print a summary (arms, joints, mass, DOF).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Robot description: YAML (SPEC section 2), or a URDF imported with the options of its companion file NAME.import (docs/urdf.md).
    robot: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let desc = load_robot(&args.robot)?;
    let model = Model::new(&desc);
    println!("{}: ok", args.robot.display());
    println!("robot       {}", desc.name);
    println!("base mass   {:.3} kg", desc.base.mass);
    println!("total mass  {:.3} kg", desc.total_mass());
    println!("DOF         {} joints + 6 base = {}", model.dof(), model.nv());
    for (arm, a) in desc.arms.iter().zip(&model.arms) {
        let mass: f64 = arm.links.iter().map(|l| l.body.mass).sum();
        let names: Vec<&str> = arm.links.iter().map(|l| l.name.as_str()).collect();
        println!(
            "arm {:<8} {} joints (q[{}..{}]), {:.3} kg: {}",
            arm.name,
            arm.links.len(),
            a.joints.start,
            a.joints.end,
            mass,
            names.join(", ")
        );
    }
    let generated = match spacearm_generated::GeneratedDynamics::new(&desc) {
        Ok(_) => "built in".to_string(),
        Err(e) => format!("not available ({e})"),
    };
    println!("generated   {generated}");
    Ok(())
}
