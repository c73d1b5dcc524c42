//! Rust values as Python objects: numpy arrays and JSON documents.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::{IntoPyObjectExt, exceptions::PyRuntimeError};
use serde_json::Value;
use spacearm_runtime::nalgebra::DMatrix;

/// A 1-D float64 array.
pub fn vector<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, values).into_any())
}

/// A 2-D float64 array (rows x columns).
pub fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyAny>> {
    let row_major: Vec<f64> = m.transpose().as_slice().to_vec();
    Ok(PyArray1::from_vec(py, row_major)
        .reshape([m.nrows(), m.ncols()])?
        .into_any())
}

/// A JSON array of numbers, of arrays of numbers of one length, ... as
/// (shape, row-major values); `None` if it is not rectangular and numeric.
fn numeric(v: &Value) -> Option<(Vec<usize>, Vec<f64>)> {
    match v {
        Value::Number(x) => Some((Vec::new(), vec![x.as_f64()?])),
        Value::Array(items) if !items.is_empty() => {
            let mut parts = items.iter().map(numeric);
            let (inner, mut data) = parts.next()??;
            for part in parts {
                let (shape, values) = part?;
                if shape != inner {
                    return None;
                }
                data.extend(values);
            }
            Some(([vec![items.len()], inner].concat(), data))
        }
        _ => None,
    }
}

/// `v` as Python objects; with `arrays`, rectangular arrays of numbers
/// become float64 numpy arrays, otherwise lists.
pub fn json_to_py<'py>(py: Python<'py>, v: &Value, arrays: bool) -> PyResult<Bound<'py, PyAny>> {
    if arrays
        && v.is_array()
        && let Some((shape, data)) = numeric(v)
    {
        return Ok(PyArray1::from_vec(py, data).reshape(shape)?.into_any());
    }
    match v {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(x) => match (x.as_i64(), x.as_f64()) {
            (Some(i), _) => i.into_bound_py_any(py),
            (None, Some(f)) => f.into_bound_py_any(py),
            (None, None) => Err(PyRuntimeError::new_err(format!("number {x} does not fit a float"))),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item, arrays)?)?;
            }
            Ok(list.into_any())
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_to_py(py, item, arrays)?)?;
            }
            Ok(dict.into_any())
        }
    }
}
