//! The Python module `biped._biped`: the simulation core behind the `biped` package. The Python
//! layer (`python/biped/`) turns what these functions return into numpy arrays, dicts and
//! result objects; everything that computes is here, on the core, so a run from Python has the
//! trace hash of the same run from the CLI, the WebAssembly build and the tuner.
//!
//! Results that mirror the CLI's JSON are returned as that JSON text (the Python layer reads it
//! with `json.loads`), so the two cannot drift apart key by key. The GIL is released while the
//! core computes; sweeps, push searches and tunes run on all cores with rayon.

mod model;
mod run;
mod studies;
mod tune;
mod walk;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The core's message as a Python `ValueError`: every core error is about the input.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A JSON value as text (serialising the core's own types cannot fail).
pub(crate) fn json_text(v: &serde_json::Value) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

/// The simulation core of the compliant biped (DOI 10.5772/62330).
#[pymodule]
fn _biped(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run::run_walk, m)?)?;
    m.add_function(wrap_pyfunction!(run::trace_columns, m)?)?;
    m.add_function(wrap_pyfunction!(run::params, m)?)?;
    m.add_function(wrap_pyfunction!(run::presets, m)?)?;
    m.add_function(wrap_pyfunction!(run::link, m)?)?;
    m.add_function(wrap_pyfunction!(run::value, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(studies::push_recovery, m)?)?;
    m.add_function(wrap_pyfunction!(studies::stability_report, m)?)?;
    m.add_function(wrap_pyfunction!(tune::tune, m)?)?;
    m.add_function(wrap_pyfunction!(tune::score, m)?)?;
    m.add_function(wrap_pyfunction!(model::dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(model::export_mjcf, m)?)?;
    m.add_class::<walk::Walk>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_BASE_URL", run::DEFAULT_BASE_URL)?;
    Ok(())
}
