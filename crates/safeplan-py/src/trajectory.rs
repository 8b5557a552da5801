//! Bindings of the engine's trajectory module: `time_path` and the timed `Trajectory`.

use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use safeplan::trajectory::{time_path, time_path_scaled, KinematicLimits, Trajectory, TrajectorySettings};
use safeplan::Error;
use std::borrow::Cow;

use crate::convert::{array, detached, guard, to_py_err, zeros, QBatch, RealArray};
use crate::robot::PyRobot;

/// A timed joint trajectory, piecewise cubic per joint (eq. 13). Built by `_time_path`; use it
/// through `safeplan.Trajectory`.
#[pyclass(name = "Trajectory", module = "safeplan._core", frozen)]
pub struct PyTrajectory {
    inner: Trajectory,
}

/// A 2-D array as (rows, cols, row-major values).
fn matrix(a: RealArray<'_>, name: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    a.get(name)?;
    match *a.shape() {
        [rows, cols] => Ok((rows, cols, a.row_major(name)?.into_owned())),
        ref shape => {
            Err(to_py_err(Error::input(name, format!("shape {shape:?}"), "expected a 2-D array (N, dof)")))
        }
    }
}

/// An (n, tail...) numpy array from row-major values.
fn rows<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    n: usize,
    tail: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    array(py, data, &QBatch { values: Cow::Borrowed(&[]), n, single: false }, tail)
}

impl PyTrajectory {
    /// (t, q, qd, qdd, qddd) at `times`, written by the engine straight into numpy arrays
    /// (`MemoryError` when they do not fit), the GIL released.
    fn samples<'py>(&self, py: Python<'py>, times: &[f64]) -> PyResult<Bound<'py, PyTuple>> {
        let (n, dof) = (times.len(), self.inner.dof);
        let t = zeros::<f64>(py, &[n])?;
        let outs = [(); 4].map(|_| zeros::<f64>(py, &[n, dof]));
        let [q, qd, qdd, qddd] = outs;
        let (q, qd, qdd, qddd) = (q?, qd?, qdd?, qddd?);
        {
            let mut w = [t.readwrite(), q.readwrite(), qd.readwrite(), qdd.readwrite(), qddd.readwrite()];
            let [wt, wq, wqd, wqdd, wqddd] = &mut w;
            let (ts, qs) = (wt.as_slice_mut()?, wq.as_slice_mut()?);
            let (qds, qdds, qddds) = (wqd.as_slice_mut()?, wqdd.as_slice_mut()?, wqddd.as_slice_mut()?);
            let inner = &self.inner;
            detached(py, || {
                ts.copy_from_slice(times);
                let rows = qs
                    .chunks_exact_mut(dof)
                    .zip(qds.chunks_exact_mut(dof))
                    .zip(qdds.chunks_exact_mut(dof).zip(qddds.chunks_exact_mut(dof)));
                for (&ti, ((q, qd), (qdd, qddd))) in times.iter().zip(rows) {
                    inner.evaluate_into(ti, q, qd, qdd, qddd);
                }
                Ok(())
            })?;
        }
        PyTuple::new(py, [t, q, qd, qdd, qddd])
    }
}

#[pymethods]
impl PyTrajectory {
    /// Times `path` (N, dof) [rad] under the limits [rad/s, rad/s^2, rad/s^3] at speed factor
    /// `speed` (eq. 14), with the GIL released.
    #[staticmethod]
    #[pyo3(name = "_time_path")]
    #[allow(clippy::too_many_arguments)]
    fn time_path_py(
        py: Python<'_>,
        path: RealArray<'_>,
        max_velocity: Vec<f64>,
        max_acceleration: Vec<f64>,
        max_jerk: Vec<f64>,
        speed: f64,
        control_period: f64,
        tolerance: f64,
    ) -> PyResult<Self> {
        let (_, dof, values) = matrix(path, "path")?;
        let limits = KinematicLimits { max_velocity, max_acceleration, max_jerk };
        let settings = TrajectorySettings { control_period, tolerance };
        let inner = detached(py, || time_path(&values, dof, &limits, speed, &settings))?;
        Ok(PyTrajectory { inner })
    }

    /// Times `path` (N, dof) [rad] under `robot`'s joint limits, read in the engine (no
    /// Python dict of limits is built), at speed factor `speed` (eq. 14), with the GIL
    /// released. `segment_speeds`: a speed factor per path segment (N - 1), each in (0, 1],
    /// on top of `speed` (the engine's `time_path_scaled`).
    #[staticmethod]
    #[pyo3(name = "_time_path_for", signature = (path, robot, speed, control_period, tolerance, segment_speeds = None))]
    fn time_path_for(
        py: Python<'_>,
        path: RealArray<'_>,
        robot: &PyRobot,
        speed: f64,
        control_period: f64,
        tolerance: f64,
        segment_speeds: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        path.get("path")?;
        let dof = robot.inner.dof();
        match *path.shape() {
            [_, cols] if cols == dof => {}
            ref shape => {
                return Err(to_py_err(Error::input(
                    "path",
                    format!("shape {shape:?}"),
                    format!("expected (N, {dof}): robot '{}' has {dof} joints", robot.inner.name),
                )))
            }
        }
        let values = path.row_major("path")?;
        let joints = &robot.inner.joints;
        let limits = KinematicLimits {
            max_velocity: joints.iter().map(|j| j.limits.max_velocity).collect(),
            max_acceleration: joints.iter().map(|j| j.limits.max_acceleration).collect(),
            max_jerk: joints.iter().map(|j| j.limits.max_jerk).collect(),
        };
        let settings = TrajectorySettings { control_period, tolerance };
        let factors = segment_speeds.as_deref();
        let inner = detached(py, || time_path_scaled(&values, dof, &limits, speed, &settings, factors))?;
        Ok(PyTrajectory { inner })
    }

    /// Rebuilds a trajectory from its parts (as `to_json` writes them), validated.
    #[staticmethod]
    #[pyo3(name = "_from_parts")]
    #[allow(clippy::too_many_arguments)]
    fn from_parts(
        speed: f64,
        max_velocity: Vec<f64>,
        max_acceleration: Vec<f64>,
        max_jerk: Vec<f64>,
        control_period: f64,
        tolerance: f64,
        knots: Vec<f64>,
        coefficients: RealArray<'_>,
        corners: RealArray<'_>,
        max_deviation: f64,
    ) -> PyResult<Self> {
        let (_, dof, corner_values) = matrix(corners, "corners")?;
        coefficients.get("coefficients")?;
        let shape = coefficients.shape().to_vec();
        if shape.len() != 3 || shape[1] != dof || shape[2] != 4 {
            return Err(to_py_err(Error::input(
                "coefficients",
                format!("shape {shape:?}"),
                "expected (pieces, dof, 4)",
            )));
        }
        let flat = coefficients.row_major("coefficients")?;
        let cubics = flat.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        let limits = KinematicLimits { max_velocity, max_acceleration, max_jerk };
        let settings = TrajectorySettings { control_period, tolerance };
        guard(|| {
            Trajectory::from_parts(dof, speed, limits, settings, knots, cubics, corner_values, max_deviation)
        })
        .map(|inner| PyTrajectory { inner })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof
    }

    /// Speed factor k of eq. 14.
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }

    /// Total duration [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Time between samples of `sample()` [s].
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.settings.control_period
    }

    /// Largest per-joint distance allowed between a path point and the trajectory [rad].
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.settings.tolerance
    }

    /// Upper bound on the per-joint distance from any path point to the trajectory [rad].
    #[getter]
    fn max_deviation(&self) -> f64 {
        self.inner.max_deviation
    }

    /// Time spent building it [ns].
    #[getter]
    fn nanoseconds(&self) -> u64 {
        self.inner.nanoseconds
    }

    /// Velocity limits at k = 1 [rad/s].
    #[getter]
    fn max_velocity(&self) -> Vec<f64> {
        self.inner.limits.max_velocity.clone()
    }

    /// Acceleration limits at k = 1 [rad/s^2].
    #[getter]
    fn max_acceleration(&self) -> Vec<f64> {
        self.inner.limits.max_acceleration.clone()
    }

    /// Jerk limits at k = 1 [rad/s^3].
    #[getter]
    fn max_jerk(&self) -> Vec<f64> {
        self.inner.limits.max_jerk.clone()
    }

    /// Start of each piece and the end [s]: (pieces + 1,).
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        rows(py, self.inner.knots.clone(), self.inner.knots.len(), &[])
    }

    /// b0..b3 of eq. 13 per piece and joint, in the piece's local time: (pieces, dof, 4).
    #[getter]
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let flat: Vec<f64> = self.inner.coefficients.iter().flatten().copied().collect();
        rows(py, flat, self.inner.pieces(), &[self.inner.dof, 4])
    }

    /// The path after repeated and collinear points were merged: (M, dof) [rad].
    #[getter]
    fn corners<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.corners.len() / self.inner.dof;
        rows(py, self.inner.corners.clone(), n, &[self.inner.dof])
    }

    /// Exact per-joint peaks of |qd|, |qdd|, |qddd|: three lists [rad/s, rad/s^2, rad/s^3].
    fn peaks(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let p = self.inner.peaks();
        (p.velocity, p.acceleration, p.jerk)
    }

    /// (t, q, qd, qdd, qddd) at the times `t` [s]: (N,) and four (N, dof) arrays.
    fn evaluate<'py>(&self, py: Python<'py>, t: RealArray<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let times = t.row_major("t")?;
        if let Some(i) = times.iter().position(|v| !v.is_finite()) {
            return Err(to_py_err(Error::input(format!("t[{i}]"), times[i], "times must be finite [s]")));
        }
        self.samples(py, &times)
    }

    /// (t, q, qd, qdd, qddd) every `dt` [s] (the control period when None), end included.
    #[pyo3(signature = (dt = None))]
    fn sample<'py>(&self, py: Python<'py>, dt: Option<f64>) -> PyResult<Bound<'py, PyTuple>> {
        let times = guard(|| self.inner.sample_times(dt))?;
        self.samples(py, &times)
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory(dof={}, duration={:.4} s, speed={}, pieces={})",
            self.inner.dof,
            self.inner.duration(),
            self.inner.speed,
            self.inner.pieces()
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrajectory>()
}
