//! Bindings of the robot model, kinematics and inertia.

use std::borrow::Cow;
use std::sync::Arc;

use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use safeplan::batch::{forward_kinematics_batch, mass_properties_batch, MassPropertiesOut};
use safeplan::inertia::{max_eigenvalue, sagittal_inertia, sagittal_normal};
use safeplan::kinematics::{forward_kinematics_into, jacobian, Frames};
use safeplan::math::{Mat3, Pose};
use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
use safeplan::robot::srdf::disabled_pairs;
use safeplan::robot::urdf::{from_urdf_allowing, AllowedPairs, UrdfDefaults};
use safeplan::robot::{builtin, InertiaMeasure, JointKind, JointLimits, Robot, RobotOptions};
use safeplan::Error;

use crate::convert::{array, detached, filled, guard, q_batch, zeros, QBatch, RealArray};
use crate::mass_properties::{One, PyMassProperties};

/// A serial robot arm: joints, links with mass properties and collision geometry, limits.
/// Immutable; every method that takes q accepts one configuration (dof,) or a batch (N, dof).
#[pyclass(name = "Robot", module = "safeplan._core", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub inner: Arc<Robot>,
}

fn mat3(values: &[f64], field: &str) -> Result<Mat3, Error> {
    if values.len() != 9 {
        return Err(Error::model(field, format!("{} values", values.len()), "expected a 3x3 matrix"));
    }
    Ok([
        [values[0], values[1], values[2]],
        [values[3], values[4], values[5]],
        [values[6], values[7], values[8]],
    ])
}

fn pose4(values: &[f64], field: &str) -> Result<Pose, Error> {
    if values.len() != 16 {
        return Err(Error::model(field, format!("{} values", values.len()), "expected a 4x4 matrix"));
    }
    let r = [
        [values[0], values[1], values[2]],
        [values[4], values[5], values[6]],
        [values[8], values[9], values[10]],
    ];
    Ok(Pose::new(r, [values[3], values[7], values[11]]))
}

fn measure_from(name: &str, frame: usize, axis: [f64; 3]) -> Result<InertiaMeasure, Error> {
    match name {
        "sagittal" => Ok(InertiaMeasure::Sagittal { frame, axis }),
        "max_eigenvalue" => Ok(InertiaMeasure::MaxEigenvalue),
        other => Err(Error::model("inertia_measure", other, "expected 'sagittal' or 'max_eigenvalue'")),
    }
}

/// Options shared by the DH and URDF builders, as Python passes them.
#[derive(FromPyObject)]
pub struct OptionsArgs {
    inertia_measure: String,
    sagittal_frame: usize,
    sagittal_axis: [f64; 3],
    gross_joints: usize,
    tool: Option<Vec<f64>>,
    home: Option<Vec<f64>>,
    allow_massless: bool,
    allow_lumped_inertia: bool,
}

impl OptionsArgs {
    fn build(&self) -> Result<RobotOptions, Error> {
        Ok(RobotOptions {
            inertia_measure: measure_from(&self.inertia_measure, self.sagittal_frame, self.sagittal_axis)?,
            gross_joints: self.gross_joints,
            tool: match &self.tool {
                Some(t) => pose4(t, "tool")?,
                None => Pose::IDENTITY,
            },
            home: self.home.clone(),
            allow_massless: self.allow_massless,
            allow_lumped_inertia: self.allow_lumped_inertia,
        })
    }
}

/// One DH row as Python passes it (already checked for missing fields on the Python side).
#[derive(FromPyObject)]
pub struct DhRowArgs {
    a: f64,
    alpha: f64,
    d: f64,
    theta: f64,
    prismatic: bool,
    mass: f64,
    com: [f64; 3],
    inertia: Vec<f64>,
    limits: [f64; 5],
}

impl PyRobot {
    fn batch<'a>(&self, q: &'a RealArray<'_>) -> PyResult<QBatch<'a>> {
        q_batch(q, self.inner.dof(), "q")
    }
}

#[pymethods]
impl PyRobot {
    /// A built-in model by name: "planar3", "puma560" or "crs_a465".
    #[staticmethod]
    #[pyo3(name = "_builtin")]
    fn builtin(name: &str) -> PyResult<Self> {
        guard(|| builtin::by_name(name)).map(|r| PyRobot { inner: Arc::new(r) })
    }

    /// A robot from a DH table (rows of `DhRowArgs`), `convention` "standard" or "modified".
    #[staticmethod]
    #[pyo3(name = "_from_dh")]
    fn from_dh(name: &str, convention: &str, rows: Vec<DhRowArgs>, options: OptionsArgs) -> PyResult<Self> {
        guard(|| {
            let convention = match convention {
                "standard" => DhConvention::Standard,
                "modified" => DhConvention::Modified,
                other => return Err(Error::model("convention", other, "expected 'standard' or 'modified'")),
            };
            let rows = rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let [lower, upper, v, a, j] = r.limits;
                    Ok(DhRow {
                        a: r.a,
                        alpha: r.alpha,
                        d: r.d,
                        theta: r.theta,
                        kind: if r.prismatic { JointKind::Prismatic } else { JointKind::Revolute },
                        mass: r.mass,
                        com: r.com,
                        inertia: mat3(&r.inertia, &format!("rows[{i}].inertia"))?,
                        limits: JointLimits {
                            lower,
                            upper,
                            max_velocity: v,
                            max_acceleration: a,
                            max_jerk: j,
                        },
                        collision: Vec::new(),
                    })
                })
                .collect::<Result<Vec<_>, Error>>()?;
            from_dh(name, convention, &rows, options.build()?)
        })
        .map(|r| PyRobot { inner: Arc::new(r) })
    }

    /// A robot from URDF text: the chain from link `base` to link `tip`; `srdf` (SRDF text)
    /// allows the link pairs its `<disable_collisions>` names to touch, and `allowed_pairs`
    /// (URDF link names, e.g. a MoveIt allowed collision matrix's) the pairs it lists.
    #[staticmethod]
    #[pyo3(name = "_from_urdf", signature = (xml, base, tip, options, max_acceleration, max_jerk, max_velocity, srdf = None, allowed_pairs = Vec::new()))]
    #[allow(clippy::too_many_arguments)] // a Python signature with keyword defaults
    fn from_urdf(
        xml: &str,
        base: &str,
        tip: &str,
        options: OptionsArgs,
        max_acceleration: f64,
        max_jerk: f64,
        max_velocity: f64,
        srdf: Option<&str>,
        allowed_pairs: Vec<(String, String)>,
    ) -> PyResult<Self> {
        guard(|| {
            let defaults = UrdfDefaults { max_acceleration, max_jerk, max_velocity };
            let mut allowed = Vec::new();
            if let Some(srdf) = srdf {
                allowed
                    .push(AllowedPairs { source: "srdf.disable_collisions", pairs: disabled_pairs(srdf)? });
            }
            allowed.push(AllowedPairs { source: "allowed_pairs", pairs: allowed_pairs });
            from_urdf_allowing(xml, &allowed, base, tip, defaults, options.build()?)
        })
        .map(|r| PyRobot { inner: Arc::new(r) })
    }

    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Total mass of the moving links [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass
    }

    /// Number of leading joints that move the end effector grossly (Sec. 3).
    #[getter]
    fn gross_joints(&self) -> usize {
        self.inner.gross_joints
    }

    /// Link names, base to tip.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner.links.iter().map(|l| l.name.clone()).collect()
    }

    /// Every `<link>` name of the URDF the robot was built from, sorted (merged, fixed to the
    /// base or off the chain included); empty for a robot not from a URDF. The names an
    /// allowed contact may give (`Scene(allowed_contacts=)`).
    #[getter]
    fn urdf_link_names(&self) -> Vec<String> {
        self.inner.urdf_links.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Home configuration [rad or m].
    #[getter]
    fn q_home(&self) -> Vec<f64> {
        self.inner.home.clone()
    }

    /// Link masses [kg].
    #[getter]
    fn link_masses(&self) -> Vec<f64> {
        self.inner.links.iter().map(|l| l.mass).collect()
    }

    /// Joint limits as a dict of lists: lower, upper, max_velocity, max_acceleration, max_jerk.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let col =
            |f: fn(&JointLimits) -> f64| self.inner.joints.iter().map(|j| f(&j.limits)).collect::<Vec<_>>();
        d.set_item("lower", col(|l| l.lower))?;
        d.set_item("upper", col(|l| l.upper))?;
        d.set_item("max_velocity", col(|l| l.max_velocity))?;
        d.set_item("max_acceleration", col(|l| l.max_acceleration))?;
        d.set_item("max_jerk", col(|l| l.max_jerk))?;
        Ok(d)
    }

    /// The scalar inertia measure: "sagittal" (eq. 1) or "max_eigenvalue".
    #[getter]
    fn inertia_measure(&self) -> &'static str {
        match self.inner.inertia_measure {
            InertiaMeasure::Sagittal { .. } => "sagittal",
            InertiaMeasure::MaxEigenvalue => "max_eigenvalue",
        }
    }

    /// A copy with other joint limits: five lists of dof values.
    fn with_limits(
        &self,
        lower: Vec<f64>,
        upper: Vec<f64>,
        max_velocity: Vec<f64>,
        max_acceleration: Vec<f64>,
        max_jerk: Vec<f64>,
    ) -> PyResult<Self> {
        guard(|| {
            let n = self.inner.dof();
            for (name, v) in [
                ("lower", &lower),
                ("upper", &upper),
                ("max_velocity", &max_velocity),
                ("max_acceleration", &max_acceleration),
                ("max_jerk", &max_jerk),
            ] {
                if v.len() != n {
                    return Err(Error::input(name, format!("{} values", v.len()), format!("expected {n}")));
                }
            }
            let limits: Vec<JointLimits> = (0..n)
                .map(|i| JointLimits {
                    lower: lower[i],
                    upper: upper[i],
                    max_velocity: max_velocity[i],
                    max_acceleration: max_acceleration[i],
                    max_jerk: max_jerk[i],
                })
                .collect();
            self.inner.with_limits(&limits)
        })
        .map(|r| PyRobot { inner: Arc::new(r) })
    }

    /// A copy with another scalar inertia measure ("sagittal" needs frame and axis).
    #[pyo3(signature = (measure, frame = 1, axis = [0.0, 0.0, 1.0]))]
    fn with_inertia_measure(&self, measure: &str, frame: usize, axis: [f64; 3]) -> PyResult<Self> {
        guard(|| self.inner.with_inertia_measure(measure_from(measure, frame, axis)?))
            .map(|r| PyRobot { inner: Arc::new(r) })
    }

    /// Frames of the base, each link and the tool as 4x4 `base_from_frame`: (dof + 2, 4, 4),
    /// or (N, dof + 2, 4, 4) for a batch.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = self.batch(&q)?;
        let (robot, values) = (&self.inner, &b.values);
        filled(py, &b, &[robot.dof() + 2, 4, 4], |out| forward_kinematics_batch(robot, values, out))
    }

    /// Tool (end-effector) position [m]: (3,) or (N, 3).
    fn tool_position<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = self.batch(&q)?;
        let (robot, values) = (&self.inner, &b.values);
        filled(py, &b, &[3], |out| {
            safeplan::batch::check_batch(robot, values)?;
            let mut frames = Frames::new(robot);
            for (qi, tool) in values.chunks_exact(robot.dof()).zip(out.chunks_exact_mut(3)) {
                forward_kinematics_into(robot, qi, &mut frames);
                tool.copy_from_slice(&frames.tool.translation);
            }
            Ok(())
        })
    }

    /// FK + CoM + I_b + the scalar inertia measure in one pass, as a `MassProperties`: com
    /// (3,) or (N, 3) [m], base_inertia (3, 3) or (N, 3, 3) [kg m^2] and inertia, a numpy
    /// float64 or (N,) [kg m^2].
    fn mass_properties(&self, py: Python<'_>, q: RealArray<'_>) -> PyResult<PyMassProperties> {
        let b = self.batch(&q)?;
        if b.single {
            return self.one_mass_properties(&b.values).map(PyMassProperties::one);
        }
        // A C-contiguous float64 batch is read in place and the results are written straight
        // into fresh numpy arrays: no copies (the hot batched path).
        // Zeroed, not uninitialised: no Rust slice ever covers uninitialised memory (calloc's
        // fresh pages cost no more than the writes would).
        let com = zeros::<f64>(py, &b.shape(&[3]))?;
        let inertia = zeros::<f64>(py, &b.shape(&[3, 3]))?;
        let measure = zeros::<f64>(py, &b.shape(&[]))?;
        {
            let (mut c, mut i, mut m) = (com.readwrite(), inertia.readwrite(), measure.readwrite());
            let (cs, is, ms) = (c.as_slice_mut()?, i.as_slice_mut()?, m.as_slice_mut()?);
            let (robot, values) = (&self.inner, &b.values);
            detached(py, || {
                mass_properties_batch(
                    robot,
                    values,
                    MassPropertiesOut { com: cs, base_inertia: is, measure: ms },
                )
            })?;
        }
        Ok(PyMassProperties::many(
            com.into_any().unbind(),
            inertia.into_any().unbind(),
            measure.into_any().unbind(),
        ))
    }

    /// Robot centre of mass [m]: (3,) or (N, 3).
    fn center_of_mass<'py>(&self, py: Python<'py>, q: RealArray<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.mass_properties(py, q)?.com(py)
    }

    /// I_b, the composite inertia about the base origin in base axes [kg m^2]: (3, 3) or (N, 3, 3).
    fn base_inertia<'py>(&self, py: Python<'py>, q: RealArray<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.mass_properties(py, q)?.base_inertia(py)
    }

    /// The robot's scalar inertia measure (its `inertia_measure` setting) [kg m^2]: a numpy
    /// float64 or (N,).
    fn scalar_inertia<'py>(&self, py: Python<'py>, q: RealArray<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.mass_properties(py, q)?.inertia(py)
    }

    /// eq. 1: I_s = v^T I_b v, v the sagittal-plane normal [kg m^2]: () or (N,). Needs the
    /// "sagittal" measure.
    fn sagittal_inertia<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.scalar_with(py, q, |robot, frames, ib| match robot.inertia_measure {
            InertiaMeasure::Sagittal { frame, axis } => {
                Ok(sagittal_inertia(ib, sagittal_normal(frames, frame, axis)))
            }
            InertiaMeasure::MaxEigenvalue => Err(Error::model(
                "inertia_measure",
                "max_eigenvalue",
                "this robot has no sagittal plane set; use with_inertia_measure('sagittal', ...)",
            )),
        })
    }

    /// The largest eigenvalue of I_b [kg m^2]: () or (N,).
    fn max_eigenvalue_inertia<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.scalar_with(py, q, |_, _, ib| Ok(max_eigenvalue(ib)))
    }

    /// Geometric Jacobian (6, dof) of `point` [m] given in frame `link` (0 = base, i = link i,
    /// dof + 1 = tool); rows are linear x y z then angular x y z.
    #[pyo3(signature = (q, link, point = [0.0, 0.0, 0.0]))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        link: usize,
        point: [f64; 3],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let cols = guard(|| jacobian(&self.inner, &q, link, point))?;
        let dof = self.inner.dof();
        let mut data = vec![0.0; 6 * dof];
        for (c, col) in cols.iter().enumerate() {
            for r in 0..6 {
                data[r * dof + c] = col[r];
            }
        }
        let b = QBatch { values: Cow::Borrowed(&[]), n: 1, single: true };
        array(py, data, &b, &[6, dof])
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, total_mass={:.4} kg)",
            self.inner.name,
            self.inner.dof(),
            self.inner.total_mass
        )
    }
}

impl PyRobot {
    /// The mass properties of one configuration, with the GIL held (the call is shorter than
    /// releasing and taking back the GIL), without the batch kernel's set-up.
    fn one_mass_properties(&self, q: &[f64]) -> PyResult<One> {
        let robot = &*self.inner;
        guard(|| {
            safeplan::batch::check_batch(robot, q)?;
            // A batch's configuration past its last full block of lanes takes this path too.
            let mut frames = Frames::new(robot);
            forward_kinematics_into(robot, q, &mut frames);
            let mp = safeplan::inertia::mass_properties(robot, &frames);
            let mut base_inertia = [0.0; 9];
            for r in 0..3 {
                base_inertia[3 * r..3 * r + 3].copy_from_slice(&mp.base_inertia[r]);
            }
            let inertia = safeplan::inertia::inertia_measure(robot, &frames, &mp.base_inertia);
            Ok(One { com: mp.com, base_inertia, inertia })
        })
    }

    fn scalar_with<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
        f: impl Fn(&Robot, &Frames, &Mat3) -> Result<f64, Error> + Send + Sync,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let b = self.batch(&q)?;
        let (robot, values) = (&self.inner, &b.values);
        filled(py, &b, &[], |out| {
            safeplan::batch::check_batch(robot, values)?;
            let mut frames = Frames::new(robot);
            for (qi, value) in values.chunks_exact(robot.dof()).zip(out.iter_mut()) {
                forward_kinematics_into(robot, qi, &mut frames);
                let mp = safeplan::inertia::mass_properties(robot, &frames);
                *value = f(robot, &frames, &mp.base_inertia)?;
            }
            Ok(())
        })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyMassProperties>()
}
