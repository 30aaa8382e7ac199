//! Step information as a Python dict of numpy arrays, and environment errors as Python
//! exceptions.

use env::{EnvError, Reading, StepInfo};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `EnvError` → `ValueError` for bad actions and configurations, `RuntimeError` for calls
/// out of order (step before reset, after the episode ended); the message is Rust's.
pub fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::ActionLength { .. } | EnvError::NonFiniteAction { .. } | EnvError::Config(_) => {
            PyValueError::new_err(e.to_string())
        }
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// Readings per turbine as an (n, 4) float64 array (columns ws m/s, wd deg, yaw deg, power W).
fn readings<'py>(py: Python<'py>, r: &[Reading]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = r.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([r.len(), 4])?
        .into_any())
}

/// The info dict of a step (see `FarmEnv` in the Python package for the keys).
pub fn info_dict<'py>(py: Python<'py>, s: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("step", s.step)?;
    d.set_item("time_s", s.time_s)?;
    d.set_item("ws", s.ws)?;
    d.set_item("wd", s.wd)?;
    d.set_item("wd_frame", s.wd_frame)?;
    d.set_item("truth", readings(py, &s.truth)?)?;
    d.set_item("sensed", readings(py, &s.sensed)?)?;
    d.set_item("errors", readings(py, &s.errors)?)?;
    let last: Vec<Reading> = s
        .last
        .iter()
        .map(|t| [t.ws, t.wd_deg, t.yaw_deg, t.power])
        .collect();
    d.set_item("last", readings(py, &last)?)?;
    d.set_item("own_yaw", PyArray1::from_slice(py, &s.own_yaw))?;
    d.set_item(
        "yaw_frame",
        match s.yaw_frame {
            physics::dwm::YawFrame::Wind => "wind",
            physics::dwm::YawFrame::Ground => "ground",
        },
    )?;
    d.set_item("base_power", PyArray1::from_slice(py, &s.base_power))?;
    d.set_item(
        "base_power_last",
        PyArray1::from_slice(py, &s.base_power_last),
    )?;
    d.set_item("farm_power", s.farm_power)?;
    d.set_item("base_farm_power", s.base_farm_power)?;
    d.set_item("reward", s.reward)?;
    d.set_item("clean_obs", PyArray1::from_slice(py, &s.clean_obs))?;
    d.set_item("error_model", &s.error_model)?;
    Ok(d)
}
