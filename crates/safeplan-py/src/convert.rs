//! Conversions shared by every binding file: errors, panics and numpy arrays.

use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use safeplan::Error;
use std::borrow::Cow;

/// Turns an engine error into the matching `safeplan.errors` exception, with `field` and
/// `value` attributes when the error has them.
pub fn to_py_err(e: Error) -> PyErr {
    Python::attach(|py| {
        let (class, field, value) = match &e {
            Error::Model { field, value, .. } => ("ModelError", Some(field.clone()), Some(value.clone())),
            Error::Urdf(_) => ("ModelError", None, None),
            Error::Input { field, value, .. } => ("InputError", Some(field.clone()), Some(value.clone())),
            Error::Scene { field, value, .. } => ("SceneError", Some(field.clone()), Some(value.clone())),
        };
        let build = || -> PyResult<PyErr> {
            let cls = py.import("safeplan.errors")?.getattr(class)?;
            let obj = cls.call1((e.to_string(),))?;
            obj.setattr("field", field.clone())?;
            obj.setattr("value", value.clone())?;
            Ok(PyErr::from_value(obj))
        };
        build().unwrap_or_else(|err| err)
    })
}

/// Runs `f`, turning an engine error into a Python exception and a panic into a
/// `RuntimeError` that names it as a bug, so no panic crosses into Python.
pub fn guard<T>(f: impl FnOnce() -> safeplan::Result<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py_err(e)),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in the safeplan engine (a bug, please report): {msg}"
            )))
        }
    }
}

/// Like `guard`, with the GIL released while `f` runs.
pub fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> safeplan::Result<T> + Send) -> PyResult<T> {
    py.detach(|| match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => Ok(r),
        Err(_) => Err(()),
    })
    .map_err(|_| PyRuntimeError::new_err("internal error in the safeplan engine (a bug, please report)"))?
    .map_err(to_py_err)
}

/// A batch of configurations: q as (dof,) or (N, dof), flattened row-major, and whether the
/// caller passed one configuration. Borrows the caller's array when it is C-contiguous float64.
pub struct QBatch<'a> {
    /// Row-major (N, dof) values.
    pub values: Cow<'a, [f64]>,
    /// Number of configurations.
    pub n: usize,
    /// True when q was one configuration (dof,).
    pub single: bool,
}

/// Reads q as (dof,) or (N, dof) of any numeric dtype: a C-contiguous float64 array in place
/// (the hot batched path: no copy of a large batch), any other converted element by element.
/// The engine reads a borrowed array with the GIL released, as `mass_properties` and numpy's
/// own functions do: the caller must not write to it from another thread meanwhile.
pub fn q_batch<'a>(
    q: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    dof: usize,
    name: &str,
) -> PyResult<QBatch<'a>> {
    let shape = q.shape().to_vec();
    let (n, single) = match shape.as_slice() {
        [d] if *d == dof => (1, true),
        [n, d] if *d == dof => (*n, false),
        _ => {
            return Err(to_py_err(Error::input(
                name,
                format!("shape {shape:?}"),
                format!("expected ({dof},) or (N, {dof})"),
            )))
        }
    };
    let values: Cow<'a, [f64]> = match q.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(q.as_array().iter().copied().collect()),
    };
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        let field = if single { format!("{name}[{i}]") } else { format!("{name}[{}][{}]", i / dof, i % dof) };
        return Err(to_py_err(Error::input(field, values[i], "joint values must be finite")));
    }
    Ok(QBatch { values, n, single })
}

/// A numpy array of `shape` from row-major `data`, with the leading N axis dropped when the
/// caller passed one configuration.
pub fn array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    batch: &QBatch,
    tail: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut shape = if batch.single { Vec::new() } else { vec![batch.n] };
    shape.extend_from_slice(tail);
    let flat = numpy::PyArray1::from_vec(py, data);
    flat.reshape(shape)
}
