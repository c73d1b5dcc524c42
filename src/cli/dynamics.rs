//! `spacearm dynamics`: M, dM/dq, C and the tip Jacobians at one state, as JSON.

use std::path::PathBuf;

use serde_json::{Value, json};
use spacearm_runtime::nalgebra::{DMatrix, DVector};
use spacearm_runtime::{Dynamics, RobotDescription, TipJacobian};

use super::{CliError, load_robot};
use crate::backend::{self, Backend};

/// Evaluate the dynamics at one state and print JSON (SPEC section 6):
/// `mass_matrix` M(q), `bias` C(q, eta), `mass_matrix_derivative` dM/dq_k for
/// every joint, and per arm the Jacobians Jb (6x6) and Jm (6 x n_arm).
///
/// Conventions (SPEC section 3): eta = [v0, w0, qdot] with v0, w0 in
/// base-frame components; M eta' + C = [F0; T0; tau].
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Robot description: YAML (SPEC section 2), or a URDF imported with the options of its companion file NAME.import (docs/urdf.md).
    robot: PathBuf,
    /// Joint angles q (rad), comma-separated, n values; zeros if omitted.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    q: Option<Vec<String>>,
    /// Velocities eta = [v0, w0, qdot], comma-separated, 6 + n values; zeros if omitted.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    eta: Option<Vec<String>>,
    /// Which implementation computes the quantities.
    #[arg(long, value_enum, default_value_t = Backend::Generic)]
    backend: Backend,
}

/// Parses a vector option of exactly `len` finite numbers.
fn numbers(name: &str, values: Option<Vec<String>>, len: usize) -> Result<Vec<f64>, CliError> {
    let Some(values) = values else {
        return Ok(vec![0.0; len]);
    };
    if values.len() != len {
        return Err(CliError::Input(format!(
            "--{name}: expected {len} values, got {}",
            values.len()
        )));
    }
    values
        .iter()
        .enumerate()
        .map(|(i, v)| match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(CliError::Input(format!(
                "--{name}: value {} ('{v}') is not a finite number",
                i + 1
            ))),
        })
        .collect()
}

fn rows(m: &DMatrix<f64>) -> Value {
    json!(
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

pub fn run(args: Args) -> Result<(), CliError> {
    let desc = load_robot(&args.robot)?;
    let out = json_at(&desc, args.backend, args.q, args.eta)?;
    println!("{}", serde_json::to_string_pretty(&out).expect("JSON of numbers"));
    Ok(())
}

/// The JSON of `spacearm dynamics` for `desc` at the state given as
/// command-line values (`None`: zeros); bad values are input errors.
pub fn json_at(
    desc: &RobotDescription,
    backend: Backend,
    q: Option<Vec<String>>,
    eta: Option<Vec<String>>,
) -> Result<Value, CliError> {
    let mut dynamics = backend::dynamics(desc, backend).map_err(|e| CliError::Input(e.to_string()))?;
    let (n, nv) = (desc.dof(), desc.dof() + 6);
    let q = numbers("q", q, n)?;
    let eta = numbers("eta", eta, nv)?;
    json_of(dynamics.as_mut(), &q, &eta)
}

/// The JSON of `spacearm dynamics` of `dynamics` at (q, eta), which must
/// have n and 6 + n values; a quantity that overflows is an input error.
pub fn json_of(dynamics: &mut dyn Dynamics, q: &[f64], eta: &[f64]) -> Result<Value, CliError> {
    let out = evaluate(dynamics, q, eta);
    match first_non_finite(&out, "") {
        Some(field) => Err(CliError::Input(format!(
            "{field} is not finite at this state (its terms overflow f64): give smaller --q / --eta"
        ))),
        None => Ok(out),
    }
}

/// The path of the first number of `v` that JSON holds as `null` (a NaN or
/// infinity), if any.
fn first_non_finite(v: &Value, at: &str) -> Option<String> {
    match v {
        Value::Null => Some(at.to_string()),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_non_finite(x, &format!("{at}[{i}]"))),
        Value::Object(map) => map.iter().find_map(|(k, x)| {
            let path = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
            first_non_finite(x, &path)
        }),
        _ => None,
    }
}

/// The JSON document of SPEC section 6.
fn evaluate(d: &mut dyn Dynamics, q: &[f64], eta: &[f64]) -> Value {
    let model = d.model().clone();
    let nv = model.nv();
    let mut m = DMatrix::zeros(nv, nv);
    d.mass_matrix(q, &mut m);
    let mut c = DVector::zeros(nv);
    d.bias(q, eta, &mut c);
    let mut dm = vec![DMatrix::zeros(nv, nv); model.dof()];
    d.mass_matrix_derivatives(q, &mut dm);
    let mut jac = TipJacobian::for_model(&model);
    d.tip_jacobians(q, &mut jac);
    let arms: Vec<Value> = model
        .arms
        .iter()
        .zip(&jac)
        .map(|(a, j)| {
            json!({
                "name": a.name,
                "jacobian_base": rows(&DMatrix::from_column_slice(6, 6, j.base.as_slice())),
                "jacobian_joints": rows(&j.joints),
            })
        })
        .collect();
    json!({
        "robot": model.name,
        "backend": d.backend_name(),
        "dof": model.dof(),
        "q": q,
        "eta": eta,
        "mass_matrix": rows(&m),
        "bias": c.as_slice(),
        "mass_matrix_derivative": dm.iter().map(rows).collect::<Vec<_>>(),
        "arms": arms,
    })
}
