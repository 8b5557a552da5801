//! The engine's settings structs, bound field for field (as Ruckig binds `InputParameter`):
//! `PlannerSettings`, `Stages`, `CostSettings` and `PotentialFieldSettings`. Every default
//! is the engine's `Default`; every field's doc is its getter's. Setters check the type
//! (an `InputError` naming the field and the value), and so does `replace`; the constructors
//! and the planner check the ranges too, with the engine's own `validate`.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyTuple};
use safeplan::cost::{CostSettings, Criterion, Weights};
use safeplan::planning::{Neighbourhood, PlannerSettings, PotentialFieldSettings, SamplingSettings, Stages};
use safeplan::Error;

use crate::convert::to_py_err;

fn refused(field: &str, value: &Bound<'_, PyAny>, reason: &str) -> PyErr {
    let shown = value.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    to_py_err(Error::input(field, shown, reason))
}

/// A real number: an int or a float, not a bool.
fn real(field: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() || !(v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>()) {
        return Err(refused(field, v, "expected a number"));
    }
    v.extract::<f64>().map_err(|_| refused(field, v, "expected a number"))
}

/// A count: a non-negative int, not a bool.
fn count(field: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    if v.is_instance_of::<PyBool>() || !v.is_instance_of::<PyInt>() {
        return Err(refused(field, v, "expected a whole number"));
    }
    v.extract::<usize>().map_err(|_| refused(field, v, "expected a whole number >= 0"))
}

fn flag(field: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !v.is_instance_of::<PyBool>() {
        return Err(refused(field, v, "expected True or False"));
    }
    v.extract::<bool>()
}

fn text(field: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.extract::<String>().map_err(|_| refused(field, v, "expected a string"))
}

/// (W_G, W_O, W_D): three numbers, as a tuple or a list.
fn weights(field: &str, v: &Bound<'_, PyAny>) -> PyResult<Weights> {
    let items: Vec<Bound<'_, PyAny>> = if v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>() {
        v.try_iter()?.collect::<PyResult<_>>()?
    } else {
        return Err(refused(field, v, "expected three weights (W_G, W_O, W_D)"));
    };
    if items.len() != 3 {
        return Err(refused(field, v, "expected three weights (W_G, W_O, W_D)"));
    }
    let w: Vec<f64> = items.iter().map(|x| real(field, x)).collect::<PyResult<_>>()?;
    Ok(Weights::new(w[0], w[1], w[2]))
}

fn optional<T>(v: &Bound<'_, PyAny>, f: impl FnOnce() -> PyResult<T>) -> PyResult<Option<T>> {
    if v.is_none() {
        Ok(None)
    } else {
        f().map(Some)
    }
}

fn tuple(w: Weights) -> (f64, f64, f64) {
    (w.goal, w.obstacle, w.danger)
}

/// Sets each keyword on `obj` through its setter; an unknown name is an `InputError` that
/// lists the known ones.
fn apply(obj: &Bound<'_, PyAny>, fields: &[&str], kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    let Some(kwargs) = kwargs else { return Ok(()) };
    for (k, v) in kwargs.iter() {
        let name: String = k.extract()?;
        if !fields.contains(&name.as_str()) {
            let cls = obj.get_type().name()?.to_string();
            let shown = v.repr().map(|r| r.to_string()).unwrap_or_default();
            return Err(to_py_err(Error::input(
                name,
                shown,
                format!("{cls} has no such setting; known: {}", fields.join(", ")),
            )));
        }
        obj.setattr(name.as_str(), v)?;
    }
    Ok(())
}

/// Every field as a dict, in declaration order.
fn as_dict<'py>(obj: &Bound<'py, PyAny>, fields: &[&str]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(obj.py());
    for f in fields {
        d.set_item(*f, obj.getattr(*f)?)?;
    }
    Ok(d)
}

fn repr_of(obj: &Bound<'_, PyAny>, fields: &[&str]) -> PyResult<String> {
    let parts: Vec<String> =
        fields.iter().map(|f| Ok(format!("{f}={}", obj.getattr(*f)?.repr()?))).collect::<PyResult<_>>()?;
    Ok(format!("{}({})", obj.get_type().name()?, parts.join(", ")))
}

// ----- PlannerSettings ------------------------------------------------------------------------

/// Settings of the searches (the engine's `PlannerSettings`; the stage weights are `Stages`).
/// Keyword arguments set fields; unset fields keep the engine's defaults.
#[pyclass(name = "PlannerSettings", module = "safeplan._core", eq)]
#[derive(Clone, PartialEq)]
pub struct PyPlannerSettings {
    pub inner: PlannerSettings,
}

const PLANNER_FIELDS: &[&str] = &[
    "resolution",
    "neighbourhood",
    "active_joints",
    "two_stage",
    "single_stage",
    "max_expansions",
    "max_time",
    "goal_tolerance",
    "smoothing",
    "check_step",
    "self_collision",
    "clearance_margin",
    "posture_half_width",
    "improve_iterations",
    "relative_threshold",
    "length_bound",
];

impl PyPlannerSettings {
    /// Ranges that need no robot (active_joints is checked against the robot when planning).
    fn check(&self) -> PyResult<()> {
        let s = PlannerSettings { active_joints: None, stages: Stages::TABLE_2, ..self.inner.clone() };
        s.validate(usize::MAX).map_err(to_py_err)
    }
}

#[pymethods]
impl PyPlannerSettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(py, PyPlannerSettings { inner: PlannerSettings::default() })?;
        apply(obj.as_any(), PLANNER_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        out.check()?;
        Ok(out)
    }

    /// The field names, in order.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        PLANNER_FIELDS.to_vec()
    }

    /// The paper's algorithm exactly as published (Secs. 2-4): the defaults with the
    /// improvement, the relative stage-1 threshold and self-collision off
    /// (`improve_iterations = 0`, `relative_threshold = 0`, `self_collision = false`); keyword arguments set fields.
    #[staticmethod]
    #[pyo3(signature = (**kwargs))]
    fn paper(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(py, PyPlannerSettings { inner: PlannerSettings::paper() })?;
        apply(obj.as_any(), PLANNER_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        out.check()?;
        Ok(out)
    }

    /// A copy with the given fields changed (types checked as by the setters).
    #[pyo3(signature = (**kwargs))]
    fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(slf.py(), slf.borrow().clone())?;
        apply(obj.as_any(), PLANNER_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        Ok(out)
    }

    /// Every field and its value.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        as_dict(slf.as_any(), PLANNER_FIELDS)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_of(slf.as_any(), PLANNER_FIELDS)
    }

    /// Grid step of the active joints [rad] (Sec. 2.1: 0.1 rad), in (1e-4, 1].
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution
    }
    #[setter]
    fn set_resolution(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.resolution = real("resolution", v)?;
        Ok(())
    }

    /// Neighbours visited per expansion: "full" (3^n - 1, ours) or "axis" (2n).
    #[getter]
    fn neighbourhood(&self) -> &'static str {
        self.inner.neighbourhood.as_str()
    }
    #[setter]
    fn set_neighbourhood(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.neighbourhood = Neighbourhood::parse(&text("neighbourhood", v)?).map_err(to_py_err)?;
        Ok(())
    }

    /// Joints searched over, the first `active_joints` (Sec. 3); None = the robot's
    /// gross-motion joints.
    #[getter]
    fn active_joints(&self) -> Option<usize> {
        self.inner.active_joints
    }
    #[setter]
    fn set_active_joints(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.active_joints = optional(v, || count("active_joints", v))?;
        Ok(())
    }

    /// The two-stage search of Sec. 3; False = one stage with the `single_stage` weights.
    #[getter]
    fn two_stage(&self) -> bool {
        self.inner.two_stage
    }
    #[setter]
    fn set_two_stage(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.two_stage = flag("two_stage", v)?;
        Ok(())
    }

    /// (W_G, W_O, W_D) of a single-stage search; None = the stage-1 weights.
    #[getter]
    fn single_stage(&self) -> Option<(f64, f64, f64)> {
        self.inner.single_stage.map(tuple)
    }
    #[setter]
    fn set_single_stage(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.single_stage = optional(v, || weights("single_stage", v))?;
        Ok(())
    }

    /// Node budget of the search: it stops after this many expansions (ours: 200 000).
    #[getter]
    fn max_expansions(&self) -> usize {
        self.inner.max_expansions
    }
    #[setter]
    fn set_max_expansions(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_expansions = count("max_expansions", v)?;
        Ok(())
    }

    /// Time budget of the search [s] (ours: 10 s).
    #[getter]
    fn max_time(&self) -> f64 {
        self.inner.max_time
    }
    #[setter]
    fn set_max_time(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_time = real("max_time", v)?;
        Ok(())
    }

    /// How close the tool must come to a position goal [m] (ours: 0.05 m); a configuration
    /// goal is reached within half a grid step, then joined exactly through a checked final
    /// edge.
    #[getter]
    fn goal_tolerance(&self) -> f64 {
        self.inner.goal_tolerance
    }
    #[setter]
    fn set_goal_tolerance(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.goal_tolerance = real("goal_tolerance", v)?;
        Ok(())
    }

    /// Shortcut the grid path (Sec. 3) without raising its danger or lowering its clearance.
    #[getter]
    fn smoothing(&self) -> bool {
        self.inner.smoothing
    }
    #[setter]
    fn set_smoothing(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.smoothing = flag("smoothing", v)?;
        Ok(())
    }

    /// The finer joint step at which shortcuts are checked [rad] (ours: 0.025 rad).
    #[getter]
    fn check_step(&self) -> f64 {
        self.inner.check_step
    }
    #[setter]
    fn set_check_step(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.check_step = real("check_step", v)?;
        Ok(())
    }

    /// Count collisions between link pairs not allowed to touch: not adjacent, not in contact
    /// by design, not disabled by an SRDF (ours: on; off in PlannerSettings.paper()).
    #[getter]
    fn self_collision(&self) -> bool {
        self.inner.self_collision
    }
    #[setter]
    fn set_self_collision(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.self_collision = flag("self_collision", v)?;
        Ok(())
    }

    /// A configuration closer than this to an obstacle counts as a collision [m] (ours: 0,
    /// only overlapping balls collide); distances and potentials stay the real surfaces'.
    #[getter]
    fn clearance_margin(&self) -> f64 {
        self.inner.clearance_margin
    }
    #[setter]
    fn set_clearance_margin(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.clearance_margin = real("clearance_margin", v)?;
        Ok(())
    }

    /// Half the width of the posture quadrant of eq. 12 [rad] (ours: pi/4).
    #[getter]
    fn posture_half_width(&self) -> f64 {
        self.inner.posture_half_width
    }
    #[setter]
    fn set_posture_half_width(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.posture_half_width = real("posture_half_width", v)?;
        Ok(())
    }

    /// Budget of the safe planner's anytime improvement of a solved path: trial moves
    /// evaluated per candidate path, counted so plans are deterministic; `max_time` also bounds it (ours: 4000,
    /// under a second). 0 = off, the paper's algorithm (`PlannerSettings.paper()`).
    #[getter]
    fn improve_iterations(&self) -> usize {
        self.inner.improve_iterations
    }
    #[setter]
    fn set_improve_iterations(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.improve_iterations = count("improve_iterations", v)?;
        Ok(())
    }

    /// Stage 1 also runs until the danger is below this fraction of the start's (ours: 0.5;
    /// 0 = off, the paper's absolute threshold alone), within a tenth of the node budget;
    /// short of it, stage 2 starts from the lowest danger reached. In [0, 1].
    #[getter]
    fn relative_threshold(&self) -> f64 {
        self.inner.relative_threshold
    }
    #[setter]
    fn set_relative_threshold(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.relative_threshold = real("relative_threshold", v)?;
        Ok(())
    }

    /// The improved safe planner returns a path at most this many times as long (joint-space
    /// length) as the shortest candidate it compared (ours: 2.5; >= 1). Unused when
    /// `improve_iterations` is 0.
    #[getter]
    fn length_bound(&self) -> f64 {
        self.inner.length_bound
    }
    #[setter]
    fn set_length_bound(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.length_bound = real("length_bound", v)?;
        Ok(())
    }
}

// ----- Stages ---------------------------------------------------------------------------------

/// Weights (W_G, W_O, W_D) of the two stages of the search (eq. 11, Sec. 3) and the danger
/// threshold that ends stage 1. Defaults: Table 2; the threshold is ours (0.05).
#[pyclass(name = "Stages", module = "safeplan._core", eq)]
#[derive(Clone, PartialEq)]
pub struct PyStages {
    pub inner: Stages,
}

const STAGES_FIELDS: &[&str] = &["stage1", "stage2", "threshold"];

#[pymethods]
impl PyStages {
    /// `Stages(stage1, stage2, threshold)`, each optional (positionally or by keyword).
    #[new]
    #[pyo3(signature = (stage1 = None, stage2 = None, threshold = None))]
    fn new(
        stage1: Option<&Bound<'_, PyAny>>,
        stage2: Option<&Bound<'_, PyAny>>,
        threshold: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut s = PyStages { inner: Stages::TABLE_2 };
        s.set_fields(stage1, stage2, threshold)?;
        Ok(s)
    }

    /// The field names, in order.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        STAGES_FIELDS.to_vec()
    }

    /// Table 1 of the paper (planar arm): 0.2/0/0.8 then 0.9/0/0.1.
    #[staticmethod]
    #[pyo3(signature = (threshold = None))]
    fn table1(threshold: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut s = PyStages { inner: Stages::TABLE_1 };
        s.set_fields(None, None, threshold)?;
        Ok(s)
    }

    /// Table 2 of the paper (PUMA560): 0.1/0.2/0.7 then 0.7/0.2/0.1.
    #[staticmethod]
    #[pyo3(signature = (threshold = None))]
    fn table2(threshold: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut s = PyStages { inner: Stages::TABLE_2 };
        s.set_fields(None, None, threshold)?;
        Ok(s)
    }

    /// A copy with the given fields changed.
    #[pyo3(signature = (**kwargs))]
    fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(slf.py(), slf.borrow().clone())?;
        apply(obj.as_any(), STAGES_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        Ok(out)
    }

    /// Every field and its value.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        as_dict(slf.as_any(), STAGES_FIELDS)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_of(slf.as_any(), STAGES_FIELDS)
    }

    /// Stage 1, danger minimisation: (W_G, W_O, W_D) with W_D > W_G (Sec. 3).
    #[getter]
    fn stage1(&self) -> (f64, f64, f64) {
        tuple(self.inner.stage1)
    }
    #[setter]
    fn set_stage1(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.stage1 = weights("stage1", v)?;
        Ok(())
    }

    /// Stage 2, goal seeking: (W_G, W_O, W_D) with W_G > W_D (Sec. 3).
    #[getter]
    fn stage2(&self) -> (f64, f64, f64) {
        tuple(self.inner.stage2)
    }
    #[setter]
    fn set_stage2(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.stage2 = weights("stage2", v)?;
        Ok(())
    }

    /// Stage 1 ends once the danger criterion is below this (Sec. 3). Ours: 0.05 (the
    /// product criterion is 1 at I_max and D_min, eq. 8).
    #[getter]
    fn threshold(&self) -> f64 {
        self.inner.threshold
    }
    #[setter]
    fn set_threshold(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.threshold = real("threshold", v)?;
        Ok(())
    }
}

impl PyStages {
    fn set_fields(
        &mut self,
        stage1: Option<&Bound<'_, PyAny>>,
        stage2: Option<&Bound<'_, PyAny>>,
        threshold: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        if let Some(v) = stage1.filter(|v| !v.is_none()) {
            self.set_stage1(v)?;
        }
        if let Some(v) = stage2.filter(|v| !v.is_none()) {
            self.set_stage2(v)?;
        }
        if let Some(v) = threshold.filter(|v| !v.is_none()) {
            self.set_threshold(v)?;
        }
        Ok(())
    }
}

// ----- CostSettings ---------------------------------------------------------------------------

/// Parameters of the cost terms (the engine's `CostSettings`). The paper gives none of
/// these numbers: all defaults are ours.
#[pyclass(name = "CostSettings", module = "safeplan._core", eq)]
#[derive(Clone, PartialEq)]
pub struct PyCostSettings {
    pub inner: CostSettings,
}

const COST_FIELDS: &[&str] = &[
    "criterion",
    "min_distance",
    "max_distance",
    "epsilon",
    "inertia_weight",
    "distance_weight",
    "max_inertia",
    "influence_distance",
    "danger_scale",
    "posture_weight",
];

impl PyCostSettings {
    fn check(&self) -> PyResult<()> {
        self.inner.resolve(1.0, || 1.0).map(|_| ()).map_err(to_py_err)
    }
}

#[pymethods]
impl PyCostSettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(py, PyCostSettings { inner: CostSettings::default() })?;
        apply(obj.as_any(), COST_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        out.check()?;
        Ok(out)
    }

    /// The field names, in order.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        COST_FIELDS.to_vec()
    }

    /// A copy with the given fields changed (types checked as by the setters).
    #[pyo3(signature = (**kwargs))]
    fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(slf.py(), slf.borrow().clone())?;
        apply(obj.as_any(), COST_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        Ok(out)
    }

    /// Every field and its value.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        as_dict(slf.as_any(), COST_FIELDS)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_of(slf.as_any(), COST_FIELDS)
    }

    /// K of eq. 11 as the planner uses it: `danger_scale`, or 1 (sum) / 30 (product).
    #[getter]
    fn effective_danger_scale(&self) -> f64 {
        self.inner.effective_danger_scale()
    }

    /// The danger criterion: "product" (eqs. 5-8, ours by default) or "sum" (eqs. 2-4).
    #[getter]
    fn criterion(&self) -> &'static str {
        self.inner.criterion.as_str()
    }
    #[setter]
    fn set_criterion(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.criterion = Criterion::parse("criterion", &text("criterion", v)?).map_err(to_py_err)?;
        Ok(())
    }

    /// D_min: the smallest allowed distance between the robot's and the person's CoMs [m]
    /// (eqs. 3, 7). Ours: 0.3 m.
    #[getter]
    fn min_distance(&self) -> f64 {
        self.inner.min_distance
    }
    #[setter]
    fn set_min_distance(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.min_distance = real("min_distance", v)?;
        Ok(())
    }

    /// D_max: the CoM distance beyond which the distance factor vanishes [m] (eqs. 3, 6).
    /// Ours: 1.5 m.
    #[getter]
    fn max_distance(&self) -> f64 {
        self.inner.max_distance
    }
    #[setter]
    fn set_max_distance(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_distance = real("max_distance", v)?;
        Ok(())
    }

    /// eps: where the sum criterion's f_CM is capped near D_min [m] (eq. 3). Ours: 0.01 m.
    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.epsilon
    }
    #[setter]
    fn set_epsilon(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.epsilon = real("epsilon", v)?;
        Ok(())
    }

    /// W_i: weight of the sum criterion's inertia factor (eq. 4). Ours: 0.5.
    #[getter]
    fn inertia_weight(&self) -> f64 {
        self.inner.inertia_weight
    }
    #[setter]
    fn set_inertia_weight(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.inertia_weight = real("inertia_weight", v)?;
        Ok(())
    }

    /// W_d: weight of the sum criterion's distance factor (eq. 4); W_i + W_d = 1. Ours: 0.5.
    #[getter]
    fn distance_weight(&self) -> f64 {
        self.inner.distance_weight
    }
    #[setter]
    fn set_distance_weight(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.distance_weight = real("distance_weight", v)?;
        Ok(())
    }

    /// I_max of the product criterion [kg m^2] (eq. 5); None = the robot's largest inertia
    /// (Sec. 5).
    #[getter]
    fn max_inertia(&self) -> Option<f64> {
        self.inner.max_inertia
    }
    #[setter]
    fn set_max_inertia(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_inertia = optional(v, || real("max_inertia", v))?;
        Ok(())
    }

    /// D_Omin: the obstacle influence distance [m] (eq. 10). Ours: 0.15 m.
    #[getter]
    fn influence_distance(&self) -> f64 {
        self.inner.influence_distance
    }
    #[setter]
    fn set_influence_distance(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.influence_distance = real("influence_distance", v)?;
        Ok(())
    }

    /// K: scale of the danger criterion in J (eq. 11); None = 1 for the sum criterion (the
    /// paper, Sec. 5), 30 for the product criterion (ours).
    #[getter]
    fn danger_scale(&self) -> Option<f64> {
        self.inner.danger_scale
    }
    #[setter]
    fn set_danger_scale(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.danger_scale = optional(v, || real("danger_scale", v))?;
        Ok(())
    }

    /// Weight of the posture potential (eq. 12) in J. Ours: 1.
    #[getter]
    fn posture_weight(&self) -> f64 {
        self.inner.posture_weight
    }
    #[setter]
    fn set_posture_weight(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.posture_weight = real("posture_weight", v)?;
        Ok(())
    }
}

// ----- PotentialFieldSettings -----------------------------------------------------------------

/// Settings of Khatib's potential-field descent (the engine's `PotentialFieldSettings`). All
/// values are ours.
#[pyclass(name = "PotentialFieldSettings", module = "safeplan._core", eq)]
#[derive(Clone, PartialEq)]
pub struct PyPotentialFieldSettings {
    pub inner: PotentialFieldSettings,
}

const PF_FIELDS: &[&str] = &[
    "attractive_gain",
    "repulsive_gain",
    "max_step",
    "step_gain",
    "gradient_step",
    "max_iterations",
    "stall_iterations",
    "stall_distance",
    "output_step",
];

impl PyPotentialFieldSettings {
    fn check(&self) -> PyResult<()> {
        self.inner.validate().map_err(to_py_err)
    }
}

#[pymethods]
impl PyPotentialFieldSettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(py, PyPotentialFieldSettings { inner: PotentialFieldSettings::default() })?;
        apply(obj.as_any(), PF_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        out.check()?;
        Ok(out)
    }

    /// The field names, in order.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        PF_FIELDS.to_vec()
    }

    /// A copy with the given fields changed (types checked as by the setters).
    #[pyo3(signature = (**kwargs))]
    fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(slf.py(), slf.borrow().clone())?;
        apply(obj.as_any(), PF_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        Ok(out)
    }

    /// Every field and its value.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        as_dict(slf.as_any(), PF_FIELDS)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_of(slf.as_any(), PF_FIELDS)
    }

    /// Gain of the attractive potential (k_p; f_G of eq. 9 scaled). Ours: 1.
    #[getter]
    fn attractive_gain(&self) -> f64 {
        self.inner.attractive_gain
    }
    #[setter]
    fn set_attractive_gain(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.attractive_gain = real("attractive_gain", v)?;
        Ok(())
    }

    /// Gain of the repulsive potential (eta; f_O of eq. 10 scaled, D_Omin as rho_0). Ours: 1e-4.
    #[getter]
    fn repulsive_gain(&self) -> f64 {
        self.inner.repulsive_gain
    }
    #[setter]
    fn set_repulsive_gain(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.repulsive_gain = real("repulsive_gain", v)?;
        Ok(())
    }

    /// Largest joint step per iteration [rad]. Ours: 0.02 rad.
    #[getter]
    fn max_step(&self) -> f64 {
        self.inner.max_step
    }
    #[setter]
    fn set_max_step(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_step = real("max_step", v)?;
        Ok(())
    }

    /// Step per unit gradient [rad per unit potential gradient]. Ours: 2.
    #[getter]
    fn step_gain(&self) -> f64 {
        self.inner.step_gain
    }
    #[setter]
    fn set_step_gain(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.step_gain = real("step_gain", v)?;
        Ok(())
    }

    /// Finite-difference step of the gradient [rad]. Ours: 1e-4 rad.
    #[getter]
    fn gradient_step(&self) -> f64 {
        self.inner.gradient_step
    }
    #[setter]
    fn set_gradient_step(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.gradient_step = real("gradient_step", v)?;
        Ok(())
    }

    /// Iteration budget of the descent (ours: 20 000).
    #[getter]
    fn max_iterations(&self) -> usize {
        self.inner.max_iterations
    }
    #[setter]
    fn set_max_iterations(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_iterations = count("max_iterations", v)?;
        Ok(())
    }

    /// A local minimum: the goal distance has not improved by `stall_distance` within this
    /// many iterations. Ours: 300.
    #[getter]
    fn stall_iterations(&self) -> usize {
        self.inner.stall_iterations
    }
    #[setter]
    fn set_stall_iterations(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.stall_iterations = count("stall_iterations", v)?;
        Ok(())
    }

    /// Improvement of the goal distance that counts as progress [m]. Ours: 1 mm.
    #[getter]
    fn stall_distance(&self) -> f64 {
        self.inner.stall_distance
    }
    #[setter]
    fn set_stall_distance(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.stall_distance = real("stall_distance", v)?;
        Ok(())
    }

    /// A waypoint is kept whenever some joint has moved this far since the last one [rad].
    /// Ours: 0.05 rad.
    #[getter]
    fn output_step(&self) -> f64 {
        self.inner.output_step
    }
    #[setter]
    fn set_output_step(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.output_step = real("output_step", v)?;
        Ok(())
    }
}

// ----- SamplingSettings ------------------------------------------------------------------------

/// Settings of the sampling planner, RRT-Connect over all joints with shortcuts (the engine's
/// `SamplingSettings`). All values are ours.
#[pyclass(name = "SamplingSettings", module = "safeplan._core", eq)]
#[derive(Clone, PartialEq)]
pub struct PySamplingSettings {
    pub inner: SamplingSettings,
}

const SAMPLING_FIELDS: &[&str] =
    &["seed", "max_expansions", "max_time", "step", "shortcut_attempts", "edge_depth", "improve_iterations"];

#[pymethods]
impl PySamplingSettings {
    #[new]
    #[pyo3(signature = (**kwargs))]
    fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(py, PySamplingSettings { inner: SamplingSettings::default() })?;
        apply(obj.as_any(), SAMPLING_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        out.inner.validate().map_err(to_py_err)?;
        Ok(out)
    }

    /// The field names, in order.
    #[classattr]
    fn fields() -> Vec<&'static str> {
        SAMPLING_FIELDS.to_vec()
    }

    /// A copy with the given fields changed (types checked as by the setters).
    #[pyo3(signature = (**kwargs))]
    fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let obj = Bound::new(slf.py(), slf.borrow().clone())?;
        apply(obj.as_any(), SAMPLING_FIELDS, kwargs)?;
        let out = obj.borrow().clone();
        Ok(out)
    }

    /// Every field and its value.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        as_dict(slf.as_any(), SAMPLING_FIELDS)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        repr_of(slf.as_any(), SAMPLING_FIELDS)
    }

    /// Seed of the random samples: the same seed gives the same path. Ours: 0.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }
    #[setter]
    fn set_seed(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.seed = count("seed", v)? as u64;
        Ok(())
    }

    /// Most tree extensions. Ours: 100 000.
    #[getter]
    fn max_expansions(&self) -> usize {
        self.inner.max_expansions
    }
    #[setter]
    fn set_max_expansions(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_expansions = count("max_expansions", v)?;
        Ok(())
    }

    /// Wall-time budget of the search, the shortcuts and the optimisation [s]. Ours: 1 s.
    #[getter]
    fn max_time(&self) -> f64 {
        self.inner.max_time
    }
    #[setter]
    fn set_max_time(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.max_time = real("max_time", v)?;
        Ok(())
    }

    /// Longest extension step, the largest joint difference [rad]. Ours: 0.5 rad.
    #[getter]
    fn step(&self) -> f64 {
        self.inner.step
    }
    #[setter]
    fn set_step(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.step = real("step", v)?;
        Ok(())
    }

    /// Shortcut attempts after a path is found (0: none). Ours: 100.
    #[getter]
    fn shortcut_attempts(&self) -> usize {
        self.inner.shortcut_attempts
    }
    #[setter]
    fn set_shortcut_attempts(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.shortcut_attempts = count("shortcut_attempts", v)?;
        Ok(())
    }

    /// Deepest bisection of an edge before it is refused as uncertified. Ours: 10.
    #[getter]
    fn edge_depth(&self) -> u32 {
        self.inner.edge_depth
    }
    #[setter]
    fn set_edge_depth(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.edge_depth =
            u32::try_from(count("edge_depth", v)?).map_err(|_| refused("edge_depth", v, "too large"))?;
        Ok(())
    }

    /// Trial moves of the anytime optimisation of the path's cost after the shortcuts (the
    /// integral of W_G + W_O f_O + W_D K DC over the path, stage-1 weights), counted, not
    /// timed, so a plan is deterministic; `max_time` also bounds it. Ours: 0, off.
    #[getter]
    fn improve_iterations(&self) -> usize {
        self.inner.improve_iterations
    }
    #[setter]
    fn set_improve_iterations(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.improve_iterations = count("improve_iterations", v)?;
        Ok(())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlannerSettings>()?;
    m.add_class::<PyStages>()?;
    m.add_class::<PyCostSettings>()?;
    m.add_class::<PyPotentialFieldSettings>()?;
    m.add_class::<PySamplingSettings>()?;
    Ok(())
}
