//! The engine's settings structs, bound field for field (as Ruckig binds `InputParameter`):
//! `PlannerSettings`, `Stages`, `CostSettings`, `PotentialFieldSettings` and
//! `SamplingSettings`, each written once as a list of fields (`settings_class!`). Every default
//! is the engine's `Default`; every field's doc is its getter's. Setters check the type
//! (an `InputError` naming the field and the value), and so does `replace`; the constructors
//! and the planner check the ranges too, with the engine's own `validate`.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyTuple};
use pyo3::{PyClass, PyClassInitializer};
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

/// `parse`, or None for None.
fn or_none<T>(
    parse: fn(&str, &Bound<'_, PyAny>) -> PyResult<T>,
) -> impl Fn(&str, &Bound<'_, PyAny>) -> PyResult<Option<T>> {
    move |field, v| if v.is_none() { Ok(None) } else { parse(field, v).map(Some) }
}

/// A seed: a count, as 64 bits.
fn count_u64(field: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
    Ok(count(field, v)? as u64)
}

/// A count that fits 32 bits.
fn count_u32(field: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    u32::try_from(count(field, v)?).map_err(|_| refused(field, v, "too large"))
}

fn neighbourhood(field: &str, v: &Bound<'_, PyAny>) -> PyResult<Neighbourhood> {
    Neighbourhood::parse(&text(field, v)?).map_err(to_py_err)
}

fn criterion(field: &str, v: &Bound<'_, PyAny>) -> PyResult<Criterion> {
    Criterion::parse(field, &text(field, v)?).map_err(to_py_err)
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

/// `value` with each keyword set through its setter (`apply`), unchecked.
fn with_kwargs<T>(
    py: Python<'_>,
    value: T,
    fields: &[&str],
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<T>
where
    T: PyClass + Clone + Into<PyClassInitializer<T>>,
{
    let obj = Bound::new(py, value)?;
    apply(obj.as_any(), fields, kwargs)?;
    let out = obj.borrow().clone();
    Ok(out)
}

/// Binds an engine settings struct: the `#[pyclass]` newtype over it named `$name`, its field
/// names `$fields` in the order listed, and one `#[pymethods]` block of the given `methods`,
/// `fields`, `replace`, `to_dict`, `__repr__`, and per field its getter (the field, or
/// `show(field)` after `get`) and its setter, which checks the type with
/// `parse(field name, value)`.
macro_rules! settings_class {
    (
        $(#[$class_doc:meta])*
        $py:ident($engine:ty) as $name:literal, fields $fields:ident;
        methods { $($methods:tt)* }
        fields {
            $(
                $(#[$doc:meta])*
                $field:ident, $set:ident: $ty:ty = $parse:expr $(, get $show:expr)?;
            )*
        }
    ) => {
        $(#[$class_doc])*
        #[pyclass(name = $name, module = "safeplan._core", eq)]
        #[derive(Clone, PartialEq)]
        pub struct $py {
            pub inner: $engine,
        }

        const $fields: &[&str] = &[$(stringify!($field)),*];

        #[pymethods]
        impl $py {
            $($methods)*

            /// The field names, in order.
            #[classattr]
            fn fields() -> Vec<&'static str> {
                $fields.to_vec()
            }

            /// A copy with the given fields changed (types checked as by the setters).
            #[pyo3(signature = (**kwargs))]
            fn replace(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                with_kwargs(slf.py(), slf.borrow().clone(), $fields, kwargs)
            }

            /// Every field and its value.
            fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
                as_dict(slf.as_any(), $fields)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                repr_of(slf.as_any(), $fields)
            }

            $(
                $(#[$doc])*
                #[getter]
                fn $field(&self) -> $ty {
                    settings_class!(@show self.inner.$field $(, $show)?)
                }
                #[setter]
                fn $set(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
                    self.inner.$field = ($parse)(stringify!($field), v)?;
                    Ok(())
                }
            )*
        }
    };
    (@show $value:expr) => { $value };
    (@show $value:expr, $show:expr) => { ($show)($value) };
}

// ----- PlannerSettings ------------------------------------------------------------------------

impl PyPlannerSettings {
    /// Ranges that need no robot (active_joints is checked against the robot when planning).
    fn check(&self) -> PyResult<()> {
        let s = PlannerSettings { active_joints: None, stages: Stages::TABLE_2, ..self.inner.clone() };
        s.validate(usize::MAX).map_err(to_py_err)
    }
}

settings_class! {
    /// Settings of the searches (the engine's `PlannerSettings`; the stage weights are `Stages`).
    /// Keyword arguments set fields; unset fields keep the engine's defaults.
    PyPlannerSettings(PlannerSettings) as "PlannerSettings", fields PLANNER_FIELDS;
    methods {
        #[new]
        #[pyo3(signature = (**kwargs))]
        fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
            let default = PyPlannerSettings { inner: PlannerSettings::default() };
            let out = with_kwargs(py, default, PLANNER_FIELDS, kwargs)?;
            out.check()?;
            Ok(out)
        }

        /// The paper's algorithm exactly as published (Secs. 2-4): the defaults with the
        /// improvement, the relative stage-1 threshold and self-collision off
        /// (`improve_iterations = 0`, `relative_threshold = 0`, `self_collision = false`); keyword arguments set fields.
        #[staticmethod]
        #[pyo3(signature = (**kwargs))]
        fn paper(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
            let paper = PyPlannerSettings { inner: PlannerSettings::paper() };
            let out = with_kwargs(py, paper, PLANNER_FIELDS, kwargs)?;
            out.check()?;
            Ok(out)
        }
    }
    fields {
        /// Grid step of the active joints [rad] (Sec. 2.1: 0.1 rad), in (1e-4, 1].
        resolution, set_resolution: f64 = real;
        /// Neighbours visited per expansion: "full" (3^n - 1, ours) or "axis" (2n).
        neighbourhood, set_neighbourhood: &'static str = neighbourhood, get Neighbourhood::as_str;
        /// Joints searched over, the first `active_joints` (Sec. 3); None = the robot's
        /// gross-motion joints.
        active_joints, set_active_joints: Option<usize> = or_none(count);
        /// The two-stage search of Sec. 3; False = one stage with the `single_stage` weights.
        two_stage, set_two_stage: bool = flag;
        /// (W_G, W_O, W_D) of a single-stage search; None = the stage-1 weights.
        single_stage, set_single_stage: Option<(f64, f64, f64)> = or_none(weights), get |w: Option<Weights>| w.map(tuple);
        /// Node budget of the search: it stops after this many expansions (ours: 200 000).
        max_expansions, set_max_expansions: usize = count;
        /// Time budget of the plan call [s] (ours: 10 s; holding a tool orientation runs after it, unbudgeted): IK, searches, smoothing and the
        /// safe planner's portfolio, which is anytime: the danger-blind search first, the rest
        /// while time remains, the best plan it has returned (`PlanResult.searches`: the
        /// searches that ran).
        max_time, set_max_time: f64 = real;
        /// How close the tool must come to a position goal [m] (ours: 0.05 m); a configuration
        /// goal is reached within half a grid step, then joined exactly through a checked final
        /// edge.
        goal_tolerance, set_goal_tolerance: f64 = real;
        /// Shortcut the grid path (Sec. 3) without raising its danger or lowering its clearance.
        smoothing, set_smoothing: bool = flag;
        /// The finer joint step at which shortcuts are checked [rad] (ours: 0.025 rad).
        check_step, set_check_step: f64 = real;
        /// Count collisions between link pairs not allowed to touch: not adjacent, not in contact
        /// by design, not disabled by an SRDF (ours: on; off in PlannerSettings.paper()).
        self_collision, set_self_collision: bool = flag;
        /// A configuration closer than this to an obstacle counts as a collision [m] (ours: 0,
        /// only overlapping balls collide); distances and potentials stay the real surfaces'.
        clearance_margin, set_clearance_margin: f64 = real;
        /// Half the width of the posture quadrant of eq. 12 [rad] (ours: pi/4).
        posture_half_width, set_posture_half_width: f64 = real;
        /// Budget of the safe planner's anytime improvement of a solved path: trial moves
        /// evaluated per candidate path, counted so plans are deterministic; `max_time` also bounds it (ours: 4000,
        /// under a second). 0 = off, the paper's algorithm (`PlannerSettings.paper()`).
        improve_iterations, set_improve_iterations: usize = count;
        /// Stage 1 also runs until the danger is below this fraction of the start's (ours: 0.5;
        /// 0 = off, the paper's absolute threshold alone), within a tenth of the node and time
        /// budgets; short of it, stage 2 starts from the lowest danger reached. In [0, 1].
        relative_threshold, set_relative_threshold: f64 = real;
        /// The improved safe planner returns a path at most this many times as long (joint-space
        /// length) as the shortest candidate it compared (ours: 3; >= 1). Unused when
        /// `improve_iterations` is 0.
        length_bound, set_length_bound: f64 = real;
        /// Stage 2 takes a successor of higher danger than its parent only when it brings the
        /// goal closer by enough: (D + 0.003) * goal distance must not rise (ours: on; off in
        /// PlannerSettings.paper()). Where no path keeps the rule, stage 2 runs without it.
        progress_rule, set_progress_rule: bool = flag;
    }
}

// ----- Stages ---------------------------------------------------------------------------------

settings_class! {
    /// Weights (W_G, W_O, W_D) of the two stages of the search (eq. 11, Sec. 3) and the danger
    /// threshold that ends stage 1. Defaults: Table 2; the threshold is ours (0.05).
    PyStages(Stages) as "Stages", fields STAGES_FIELDS;
    methods {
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
    }
    fields {
        /// Stage 1, danger minimisation: (W_G, W_O, W_D) with W_D > W_G (Sec. 3).
        stage1, set_stage1: (f64, f64, f64) = weights, get tuple;
        /// Stage 2, goal seeking: (W_G, W_O, W_D) with W_G > W_D (Sec. 3).
        stage2, set_stage2: (f64, f64, f64) = weights, get tuple;
        /// Stage 1 ends once the danger criterion is below this (Sec. 3). Ours: 0.05 (the
        /// product criterion is 1 at I_max and D_min, eq. 8).
        threshold, set_threshold: f64 = real;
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

impl PyCostSettings {
    fn check(&self) -> PyResult<()> {
        self.inner.resolve(1.0, || 1.0).map(|_| ()).map_err(to_py_err)
    }
}

settings_class! {
    /// Parameters of the cost terms (the engine's `CostSettings`). The paper gives none of
    /// these numbers: all defaults are ours.
    PyCostSettings(CostSettings) as "CostSettings", fields COST_FIELDS;
    methods {
        #[new]
        #[pyo3(signature = (**kwargs))]
        fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
            let out = with_kwargs(py, PyCostSettings { inner: CostSettings::default() }, COST_FIELDS, kwargs)?;
            out.check()?;
            Ok(out)
        }

        /// K of eq. 11 as the planner uses it: `danger_scale`, or 1 (sum) / 30 (product).
        #[getter]
        fn effective_danger_scale(&self) -> f64 {
            self.inner.effective_danger_scale()
        }
    }
    fields {
        /// The danger criterion: "product" (eqs. 5-8, ours by default) or "sum" (eqs. 2-4).
        criterion, set_criterion: &'static str = criterion, get Criterion::as_str;
        /// D_min: the smallest allowed distance between the robot's and the person's CoMs [m]
        /// (eqs. 3, 7). Ours: 0.3 m.
        min_distance, set_min_distance: f64 = real;
        /// D_max: the CoM distance beyond which the distance factor vanishes [m] (eqs. 3, 6).
        /// Ours: 1.5 m.
        max_distance, set_max_distance: f64 = real;
        /// eps: where the sum criterion's f_CM is capped near D_min [m] (eq. 3). Ours: 0.01 m.
        epsilon, set_epsilon: f64 = real;
        /// W_i: weight of the sum criterion's inertia factor (eq. 4). Ours: 0.5.
        inertia_weight, set_inertia_weight: f64 = real;
        /// W_d: weight of the sum criterion's distance factor (eq. 4); W_i + W_d = 1. Ours: 0.5.
        distance_weight, set_distance_weight: f64 = real;
        /// I_max of the product criterion [kg m^2] (eq. 5); None = the robot's largest inertia
        /// (Sec. 5).
        max_inertia, set_max_inertia: Option<f64> = or_none(real);
        /// D_Omin: the obstacle influence distance [m] (eq. 10). Ours: 0.15 m.
        influence_distance, set_influence_distance: f64 = real;
        /// K: scale of the danger criterion in J (eq. 11); None = 1 for the sum criterion (the
        /// paper, Sec. 5), 30 for the product criterion (ours).
        danger_scale, set_danger_scale: Option<f64> = or_none(real);
        /// Weight of the posture potential (eq. 12) in J. Ours: 1.
        posture_weight, set_posture_weight: f64 = real;
    }
}

// ----- PotentialFieldSettings -----------------------------------------------------------------

impl PyPotentialFieldSettings {
    fn check(&self) -> PyResult<()> {
        self.inner.validate().map_err(to_py_err)
    }
}

settings_class! {
    /// Settings of Khatib's potential-field descent (the engine's `PotentialFieldSettings`). All
    /// values are ours.
    PyPotentialFieldSettings(PotentialFieldSettings) as "PotentialFieldSettings", fields PF_FIELDS;
    methods {
        #[new]
        #[pyo3(signature = (**kwargs))]
        fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
            let default = PyPotentialFieldSettings { inner: PotentialFieldSettings::default() };
            let out = with_kwargs(py, default, PF_FIELDS, kwargs)?;
            out.check()?;
            Ok(out)
        }
    }
    fields {
        /// Gain of the attractive potential (k_p; f_G of eq. 9 scaled). Ours: 1.
        attractive_gain, set_attractive_gain: f64 = real;
        /// Gain of the repulsive potential (eta; f_O of eq. 10 scaled, D_Omin as rho_0). Ours: 1e-4.
        repulsive_gain, set_repulsive_gain: f64 = real;
        /// Largest joint step per iteration [rad]. Ours: 0.02 rad.
        max_step, set_max_step: f64 = real;
        /// Step per unit gradient [rad per unit potential gradient]. Ours: 2.
        step_gain, set_step_gain: f64 = real;
        /// Finite-difference step of the gradient [rad]. Ours: 1e-4 rad.
        gradient_step, set_gradient_step: f64 = real;
        /// Iteration budget of the descent (ours: 20 000).
        max_iterations, set_max_iterations: usize = count;
        /// A local minimum: the goal distance has not improved by `stall_distance` within this
        /// many iterations. Ours: 300.
        stall_iterations, set_stall_iterations: usize = count;
        /// Improvement of the goal distance that counts as progress [m]. Ours: 1 mm.
        stall_distance, set_stall_distance: f64 = real;
        /// A waypoint is kept whenever some joint has moved this far since the last one [rad].
        /// Ours: 0.05 rad.
        output_step, set_output_step: f64 = real;
    }
}

// ----- SamplingSettings ------------------------------------------------------------------------

settings_class! {
    /// Settings of the sampling planner, RRT-Connect over all joints with shortcuts (the engine's
    /// `SamplingSettings`). All values are ours.
    PySamplingSettings(SamplingSettings) as "SamplingSettings", fields SAMPLING_FIELDS;
    methods {
        #[new]
        #[pyo3(signature = (**kwargs))]
        fn new(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
            let default = PySamplingSettings { inner: SamplingSettings::default() };
            let out = with_kwargs(py, default, SAMPLING_FIELDS, kwargs)?;
            out.inner.validate().map_err(to_py_err)?;
            Ok(out)
        }
    }
    fields {
        /// Seed of the random samples: the same seed gives the same path. Ours: 0.
        seed, set_seed: u64 = count_u64;
        /// Most tree extensions. Ours: 100 000.
        max_expansions, set_max_expansions: usize = count;
        /// Wall-time budget of the search, the shortcuts and the optimisation [s]. Ours: 1 s.
        max_time, set_max_time: f64 = real;
        /// Longest extension step, the largest joint difference [rad]. Ours: 0.5 rad.
        step, set_step: f64 = real;
        /// Shortcut attempts after a path is found (0: none). Ours: 100.
        shortcut_attempts, set_shortcut_attempts: usize = count;
        /// Deepest bisection of an edge before it is refused as uncertified. Ours: 10.
        edge_depth, set_edge_depth: u32 = count_u32;
        /// Trial moves of the anytime optimisation of the path's cost after the shortcuts (the
        /// integral of W_G + W_O f_O + W_D K DC over the path, stage-1 weights), counted, not
        /// timed, so a plan is deterministic; `max_time` also bounds it. Ours: 0, off.
        improve_iterations, set_improve_iterations: usize = count;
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
