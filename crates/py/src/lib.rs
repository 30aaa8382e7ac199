//! Python bindings of windarena (`py` in docs/architecture.md#crates): the native module
//! `windarena._native` behind the Python package in `python/windarena`, which adds the Gymnasium,
//! PettingZoo and Ray layers. Everything here is a thin skin over the Rust crates: the same
//! configuration (TOML keys), the same episodes (bit-identical to `windarena simulate`), the same
//! messages (Rust errors arrive as `ValueError`/`RuntimeError` with their text). The GIL is
//! released while the physics runs.

mod audit;
mod farm;
mod gauntlet;
mod info;
mod policy;
mod render;
mod setup;
mod train;

use pyo3::prelude::*;

/// `windarena bench`'s `env_step_us` measured in this process: the median over `batches` of
/// the mean Rust agent step (2 turbines, both farms, procedural noise, resets excluded), µs.
/// The reference for the Python-side overhead (`examples/bench_step.py`).
#[pyfunction]
fn rust_env_step_us(py: Python<'_>, batches: usize, steps_per_batch: usize) -> f64 {
    py.detach(|| env::bench::env_step_us(batches, steps_per_batch))
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<farm::NativeFarmEnv>()?;
    m.add_class::<farm::NativeArenaEnv>()?;
    m.add_class::<farm::NativeVecFarmEnv>()?;
    m.add_class::<policy::NativePolicy>()?;
    m.add_function(wrap_pyfunction!(farm::adversary_action_len, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::gauntlet, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::gauntlet_plan, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::episode_gain, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::run_layout, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::run_case_columns, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::run_turbine, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::run_env, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::gauntlet_csv, m)?)?;
    m.add_function(wrap_pyfunction!(gauntlet::standard_inflows, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(audit::audit, m)?)?;
    m.add_function(wrap_pyfunction!(rust_env_step_us, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
