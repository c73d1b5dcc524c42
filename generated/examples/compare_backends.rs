//! Compares the generated backend with the generic one on one description.
//!
//! `cargo run -p spacearm-generated --example compare_backends -- ROBOT.yaml`
//! prints the largest relative difference of M, C, the tip Jacobians and
//! Jdot eta over 200 pseudo-random states, and exits with 1 if it exceeds
//! 1e-12 (or if the robot was not built in).

use std::process::ExitCode;

use spacearm_core::nalgebra::{DMatrix, DVector};
use spacearm_core::{Dynamics, GenericDynamics, Model, RobotDescription, TipJacobian};
use spacearm_generated::GeneratedDynamics;

/// A small deterministic generator of values in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// M, C, the Jacobians and Jdot eta of one backend, flattened.
fn quantities(d: &mut dyn Dynamics, q: &[f64], eta: &[f64]) -> Vec<Vec<f64>> {
    let model = d.model().clone();
    let nv = model.nv();
    let mut m = DMatrix::zeros(nv, nv);
    let mut c = DVector::zeros(nv);
    let mut jac = TipJacobian::for_model(&model);
    let mut acc = vec![[0.0; 6]; model.arms.len()];
    d.mass_matrix(q, &mut m);
    d.bias(q, eta, &mut c);
    d.tip_jacobians(q, &mut jac);
    d.tip_bias_accelerations(q, eta, &mut acc);
    let mut out = vec![m.as_slice().to_vec(), c.as_slice().to_vec(), acc.concat()];
    out.extend(jac.iter().map(|j| [j.base.as_slice(), j.joints.as_slice()].concat()));
    out
}

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: compare_backends ROBOT.yaml");
        return ExitCode::from(2);
    };
    let desc = match RobotDescription::from_file(&path) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut generated = match GeneratedDynamics::new(&desc) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let model = Model::new(&desc);
    let mut generic = GenericDynamics::new(model.clone());
    let mut rng = Lcg(1);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q: Vec<f64> = (0..model.dof()).map(|_| 3.0 * rng.next()).collect();
        let eta: Vec<f64> = (0..model.nv()).map(|_| rng.next()).collect();
        let a = quantities(&mut generated, &q, &eta);
        let b = quantities(&mut generic, &q, &eta);
        worst = a.iter().zip(&b).map(|(x, y)| rel(x, y)).fold(worst, f64::max);
    }
    println!("{}: largest relative difference {worst:e}", desc.name);
    if worst < 1e-12 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
