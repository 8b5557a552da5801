//! Python bindings of the safeplan engine: conversion and thin wrappers only.
//! numpy in, numpy out; the GIL is released around long calls; no panic reaches Python.

mod convert;
mod robot;

use pyo3::prelude::*;

/// The compiled core of safeplan. Use it through the `safeplan` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    robot::register(m)?;
    Ok(())
}
