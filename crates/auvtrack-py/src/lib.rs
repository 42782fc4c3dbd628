//! # auvtrack-py
//!
//! The Python extension module `auvtrack._core`: scenarios, single runs and
//! Monte Carlo campaigns of `auvtrack-sim` from Python, with results as
//! NumPy arrays. Everything numerical (plant, disturbances, controllers,
//! metrics, statistics) and every file format is `auvtrack-sim`'s and
//! `auvtrack-core`'s (docs/model.md); this crate converts arguments and
//! results, releases the GIL while the Rust loop runs, turns Ctrl-C into
//! `KeyboardInterrupt` and a Rust panic into a Python exception. A
//! controller written in Python runs on the same loop as an
//! `auvtrack_core::Controller` that calls into it (the `controller`
//! module); `Remus100` exposes the REMUS 100 equations of motion.
//!
//! Built by maturin from `python/pyproject.toml` (`pip install ./python`);
//! not a default workspace member, so `cargo test` needs no Python.

mod args;
mod blocks;
mod builtin;
mod controller;
mod guard;
mod gym;
mod linear;
mod mc;
mod plant;
mod remus;
mod run;
mod scenario;
mod simulation;
mod tune;

use pyo3::prelude::*;

/// Names of the built-in scenarios (`paper` first), for
/// `Scenario.builtin(name)`, `run(name)` and `mc(name, ...)`.
#[pyfunction]
fn builtin_scenarios() -> Vec<&'static str> {
    auvtrack_sim::scenario::BUILTIN
        .iter()
        .map(|(n, _)| *n)
        .collect()
}

/// Raise a Rust panic inside the worker that `run` and `mc` use, to test
/// that it reaches Python as a `RuntimeError` (internal use).
#[pyfunction]
fn _internal_error(py: Python<'_>) -> PyResult<()> {
    guard::background(py, |_| -> () {
        panic!("deliberate internal error (test hook)")
    })
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", m.py().get_type::<guard::ScenarioError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<run::RunResult>()?;
    m.add_class::<controller::PyReference>()?;
    m.add_class::<mc::McResult>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<builtin::PyBuiltinController>()?;
    m.add_class::<gym::PyTrackingEnv>()?;
    m.add_class::<gym::PyTrackingVectorEnv>()?;
    m.add_class::<blocks::PyTrackingDifferentiator>()?;
    m.add_class::<blocks::PyRleso>()?;
    m.add_class::<remus::PyRemus100>()?;
    m.add_function(wrap_pyfunction!(builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(mc::mc, m)?)?;
    m.add_function(wrap_pyfunction!(mc::merge_mc, m)?)?;
    m.add_function(wrap_pyfunction!(mc::_join_shards, m)?)?;
    m.add_function(wrap_pyfunction!(mc::_shard, m)?)?;
    m.add_function(wrap_pyfunction!(tune::tune, m)?)?;
    m.add_function(wrap_pyfunction!(linear::_trim, m)?)?;
    m.add_function(wrap_pyfunction!(linear::_linearize, m)?)?;
    m.add_function(wrap_pyfunction!(_internal_error, m)?)?;
    Ok(())
}
