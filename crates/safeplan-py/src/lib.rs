//! Python bindings of the safeplan engine: conversion and thin wrappers only.
//! numpy in, numpy out; the GIL is released around long calls; no panic reaches Python.
#![allow(clippy::needless_range_loop)]

mod convert;
mod distance_result;
mod dynamics;
mod geometry;
mod mass_properties;
mod online;
mod planning;
mod robot;
mod settings;
mod trajectory;

use pyo3::prelude::*;

/// The compiled core of safeplan. Use it through the `safeplan` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The engine's limits (crates/safeplan/src/limits.rs), so Python checks the same numbers.
    m.add("MAX_OBJECT_SIZE", safeplan::limits::MAX_OBJECT_SIZE)?;
    m.add("MAX_COORDINATE", safeplan::limits::MAX_COORDINATE)?;
    robot::register(m)?;
    geometry::register(m)?;
    settings::register(m)?;
    planning::register(m)?;
    trajectory::register(m)?;
    dynamics::register(m)?;
    online::register(m)?;
    Ok(())
}
