//! Bindings of the planners: the scene, the segment and the settings objects of
//! `settings.rs` in, one dict of numpy arrays out.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use safeplan::cost::Cost;
use safeplan::geometry::Excluded;
use safeplan::ik::{solve_with, IkGoal, IkMethod, IkSettings};
use safeplan::planning::{
    evaluate, hold_orientation, max_inertia, plan_potential_field, plan_rrt_connect, plan_safe,
    BackwardsReport, Goal, ImproveReport, PlanResult, PlannerSettings, Posture, PotentialFieldSettings,
    Problem, SamplingSettings, SearchReport, Waypoint,
};
use safeplan::Error;
use std::borrow::Cow;

use crate::convert::{array, detached, guard, QBatch};
use crate::geometry::CoreScene as PyCoreScene;
use crate::robot::PyRobot;
use crate::settings::{
    PyCostSettings, PyPlannerSettings, PyPotentialFieldSettings, PySamplingSettings, PyStages,
};

/// The goal of a segment as Python passes it: ("position", [x, y, z]) [m] or
/// ("configuration", q) [rad].
#[derive(FromPyObject)]
pub struct GoalArg(String, Vec<f64>);

impl GoalArg {
    fn goal(self) -> Result<Goal, Error> {
        match (self.0.as_str(), self.1.as_slice()) {
            ("position", &[x, y, z]) => Ok(Goal::Position([x, y, z])),
            ("configuration", _) => Ok(Goal::Configuration(self.1)),
            (kind, v) => Err(Error::input(
                "goal",
                format!("({kind:?}, {v:?})"),
                "expected a position (3,) or a configuration",
            )),
        }
    }
}

/// What one call plans: the scene's problem, the resolved cost and the settings with the
/// stages and the active joints filled in.
struct Request {
    problem: Problem,
    cost: Cost,
    settings: PlannerSettings,
}

#[allow(clippy::too_many_arguments)] // one argument per engine input, as the Python call gives them
fn request(
    scene: &PyCoreScene,
    goal: GoalArg,
    excluded: Vec<(usize, String)>,
    settings: &PyPlannerSettings,
    stages: Option<&PyStages>,
    cost: &PyCostSettings,
    posture: Option<Vec<f64>>,
    robot_max_inertia: Option<f64>,
) -> Result<Request, Error> {
    let robot = &scene.robot;
    let mut s = settings.inner.clone();
    if let Some(st) = stages {
        s.stages = st.inner;
    }
    let active = s.active_joints.unwrap_or(robot.gross_joints);
    s.active_joints = Some(active);
    s.validate(robot.dof())?;
    let goal = goal.goal()?;
    let posture = posture.map(|center| Posture { center, half_width: s.posture_half_width, joints: active });
    let problem = Problem {
        robot: scene.robot.clone(),
        geometry: scene.geometry.clone(),
        environment: scene.environment.clone(),
        excluded: Excluded::from_list(excluded),
        goal_tolerance: s.tolerance_for(&goal),
        goal,
        active_joints: active,
        posture,
        self_collision: s.self_collision,
        clearance_margin: s.clearance_margin,
        floor: scene.floor.clone(),
    };
    let cost = cost.inner.resolve(robot.total_mass, || {
        robot_max_inertia.unwrap_or_else(|| max_inertia(robot, MAX_INERTIA_SAMPLES))
    })?;
    Ok(Request { problem, cost, settings: s })
}

/// Seeded samples of the robot's largest inertia when Python does not pass it (ours: the
/// same count as `robot_max_inertia`'s default).
const MAX_INERTIA_SAMPLES: usize = 20_000;

fn metrics<'py>(py: Python<'py>, d: &Bound<'py, PyDict>, wps: &[Waypoint], dof_tail: usize) -> PyResult<()> {
    let n = wps.len();
    let batch = QBatch { values: Cow::Borrowed(&[]), n, single: false };
    let col = |f: &dyn Fn(&Waypoint) -> f64| wps.iter().map(f).collect::<Vec<f64>>();
    let m = PyDict::new(py);
    m.set_item("cost", PyArray1::from_vec(py, col(&|w| w.cost)))?;
    m.set_item("goal", PyArray1::from_vec(py, col(&|w| w.terms.goal)))?;
    m.set_item("obstacle", PyArray1::from_vec(py, col(&|w| w.terms.obstacle)))?;
    m.set_item("danger", PyArray1::from_vec(py, col(&|w| w.terms.danger)))?;
    m.set_item("posture", PyArray1::from_vec(py, col(&|w| w.terms.posture)))?;
    m.set_item("inertia", PyArray1::from_vec(py, col(&|w| w.sample.measures.inertia)))?;
    m.set_item("com_distance", PyArray1::from_vec(py, col(&|w| w.sample.measures.com_distance)))?;
    m.set_item("obstacle_distance", PyArray1::from_vec(py, col(&|w| w.sample.measures.obstacle_distance)))?;
    m.set_item("goal_distance", PyArray1::from_vec(py, col(&|w| w.sample.measures.goal_distance)))?;
    m.set_item("level", PyArray1::from_vec(py, col(&|w| w.sample.level as f64)))?;
    m.set_item("collision", PyArray1::from_vec(py, col(&|w| f64::from(u8::from(w.sample.collision)))))?;
    let tool: Vec<f64> = wps.iter().flat_map(|w| w.sample.tool).collect();
    m.set_item("tool", array(py, tool, &batch, &[3])?)?;
    let _ = dof_tail;
    d.set_item("metrics", m)
}

fn result_dict<'py>(py: Python<'py>, r: PlanResult, dof: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", r.status.as_str())?;
    let n = r.path.len();
    let flat: Vec<f64> = r.path.into_iter().flatten().collect();
    d.set_item("path", array(py, flat, &QBatch { values: Cow::Borrowed(&[]), n, single: false }, &[dof])?)?;
    metrics(py, &d, &r.waypoints, dof)?;
    d.set_item("stage2_index", r.stage2_index)?;
    d.set_item("expansions", r.expansions)?;
    d.set_item("evaluations", r.evaluations)?;
    d.set_item("nanoseconds", r.nanoseconds)?;
    let a = PyDict::new(py);
    a.set_item("max_danger", r.along_path.max_danger)?;
    a.set_item("mean_danger", r.along_path.mean_danger)?;
    a.set_item("min_clearance", r.along_path.min_clearance)?;
    a.set_item("collision", r.along_path.collision)?;
    a.set_item("samples", r.along_path.samples)?;
    a.set_item("step", r.along_path.step)?;
    d.set_item("along_path", a)?;
    Ok(d)
}

/// Plans one segment with `method` "best_first", "backwards" or "potential_field". Returns a
/// dict with status, path (N, dof), metrics (named arrays per waypoint), stage2_index,
/// expansions, evaluations, nanoseconds, along_path (max_danger, min_clearance, collision,
/// samples, step: the path resampled densely) (and "backwards", "orientation_held",
/// "improvement", "searches").
#[pyfunction]
#[pyo3(signature = (scene, method, start, goal, excluded, settings, stages, cost,
                    potential_field = None, posture = None, orientation = None, robot_max_inertia = None,
                    sampling = None))]
#[allow(clippy::too_many_arguments)] // a Python signature with keyword defaults
fn plan<'py>(
    py: Python<'py>,
    scene: PyRef<'py, PyCoreScene>,
    method: String,
    start: Vec<f64>,
    goal: GoalArg,
    excluded: Vec<(usize, String)>,
    settings: PyRef<'py, PyPlannerSettings>,
    stages: PyRef<'py, PyStages>,
    cost: PyRef<'py, PyCostSettings>,
    potential_field: Option<PyRef<'py, PyPotentialFieldSettings>>,
    posture: Option<Vec<f64>>,
    orientation: Option<[[f64; 3]; 3]>,
    robot_max_inertia: Option<f64>,
    sampling: Option<PyRef<'py, PySamplingSettings>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene_ref: &PyCoreScene = &scene;
    let dof = scene_ref.robot.dof();
    let sampling = sampling.map(|s| s.inner.clone()).unwrap_or_default();
    let req = guard(|| {
        request(scene_ref, goal, excluded, &settings, Some(&stages), &cost, posture, robot_max_inertia)
    })?;
    let pf = potential_field.map(|p| p.inner).unwrap_or_default();
    let (result, report, held, improved, searches) = detached(py, || {
        let (mut result, report, improved, searches) = plan_with(&method, &start, &req, &pf, &sampling)?;
        let held = match &orientation {
            Some(r) => Some(hold_orientation(&req.problem, &mut result, r, &req.cost, &req.settings)?),
            None => None,
        };
        Ok((result, report, held, improved, searches))
    })?;
    let d = result_dict(py, result, dof)?;
    if let Some(im) = improved {
        d.set_item("improvement", improvement_dict(py, &im)?)?;
    }
    if let Some(b) = report {
        d.set_item("backwards", report_dict(py, &b)?)?;
    }
    d.set_item("orientation_held", held)?;
    if let Some(s) = searches {
        d.set_item("searches", searches_list(py, &s)?)?;
    }
    Ok(d)
}

type Planned = (PlanResult, Option<BackwardsReport>, Option<ImproveReport>, Option<Vec<SearchReport>>);

fn plan_with(
    method: &str,
    start: &[f64],
    req: &Request,
    pf: &PotentialFieldSettings,
    sampling: &SamplingSettings,
) -> Result<Planned, Error> {
    let (problem, cost, settings) = (&req.problem, &req.cost, &req.settings);
    match method {
        // The safe planner (and, with improve_iterations 0, the paper's and the baseline's search).
        "best_first" | "backwards" => {
            let ik = IkSettings::default();
            plan_safe(problem, start, cost, settings, method == "backwards", &ik)
                .map(|p| (p.result, p.backwards, p.improvement, Some(p.searches)))
        }
        "potential_field" => {
            let smoothing = settings.smoothing_settings();
            plan_potential_field(problem, start, cost, pf, smoothing.as_ref()).map(|r| (r, None, None, None))
        }
        "rrt_connect" => {
            plan_rrt_connect(problem, start, cost, sampling, settings.check_step, &settings.stages.stage1)
                .map(|r| (r, None, None, None))
        }
        other => Err(Error::input(
            "method",
            other,
            "expected 'best_first', 'backwards', 'potential_field' or 'rrt_connect'",
        )),
    }
}

/// The portfolio's report: counters, the chosen candidate's objective, and every candidate
/// (origin, improved, max_danger, mean_danger, length) with the index of the chosen one.
fn improvement_dict<'py>(py: Python<'py>, im: &ImproveReport) -> PyResult<Bound<'py, PyDict>> {
    let r = PyDict::new(py);
    r.set_item("iterations", im.iterations)?;
    r.set_item("accepted", im.accepted)?;
    r.set_item("objective_before", im.objective.0)?;
    r.set_item("objective_after", im.objective.1)?;
    let cands = pyo3::types::PyList::empty(py);
    for c in &im.candidates {
        let e = PyDict::new(py);
        e.set_item("origin", c.origin.as_str())?;
        e.set_item("improved", c.improved)?;
        e.set_item("length_weight", c.length_weight)?;
        e.set_item("max_danger", c.max_danger)?;
        e.set_item("mean_danger", c.mean_danger)?;
        e.set_item("length", c.length)?;
        cands.append(e)?;
    }
    r.set_item("candidates", cands)?;
    r.set_item("chosen", im.chosen)?;
    r.set_item("origin", im.candidates[im.chosen].origin.as_str())?;
    Ok(r)
}

/// The searches the safe planner ran, in order: origin, two_stage, status, expansions,
/// nanoseconds each.
fn searches_list<'py>(
    py: Python<'py>,
    searches: &[SearchReport],
) -> PyResult<Bound<'py, pyo3::types::PyList>> {
    let out = pyo3::types::PyList::empty(py);
    for s in searches {
        let e = PyDict::new(py);
        e.set_item("origin", s.origin.as_str())?;
        e.set_item("two_stage", s.two_stage)?;
        e.set_item("status", s.status.as_str())?;
        e.set_item("expansions", s.expansions)?;
        e.set_item("nanoseconds", s.nanoseconds)?;
        out.append(e)?;
    }
    Ok(out)
}

fn report_dict<'py>(py: Python<'py>, b: &BackwardsReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("used", b.used)?;
    d.set_item("reason", b.reason.clone())?;
    d.set_item("candidates", b.candidates.iter().map(|c| c.q.clone()).collect::<Vec<_>>())?;
    d.set_item("candidate_danger", b.candidates.iter().map(|c| c.danger).collect::<Vec<_>>())?;
    d.set_item("candidate_clearance", b.candidates.iter().map(|c| c.clearance).collect::<Vec<_>>())?;
    d.set_item("candidate_collision", b.candidates.iter().map(|c| c.collision).collect::<Vec<_>>())?;
    d.set_item("chosen", b.chosen)?;
    d.set_item("intermediate", b.intermediate.clone())?;
    d.set_item("intermediate_index", b.intermediate_index)?;
    d.set_item("backward_expansions", b.backward_expansions)?;
    d.set_item("forward_expansions", b.forward_expansions)?;
    Ok(d)
}

#[allow(clippy::too_many_arguments)] // a Python signature with keyword defaults
/// Every distinct IK solution for a tool position [m] (and orientation, a 3x3 rotation),
/// moving the first `joints` joints from `reference`: a list of configurations. `method`:
/// "auto" (closed form where the model allows it, numeric otherwise), "closed_form" or
/// "numeric"; `starts` and `seed` are the numeric solver's.
#[pyfunction]
#[pyo3(signature = (robot, position, reference, joints, orientation = None, starts = 64, seed = 7, method = "auto"))]
fn ik_solutions(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    position: [f64; 3],
    reference: Vec<f64>,
    joints: usize,
    orientation: Option<[[f64; 3]; 3]>,
    starts: usize,
    seed: u64,
    method: &str,
) -> PyResult<Vec<Vec<f64>>> {
    let r = robot.inner.clone();
    let settings = IkSettings { starts, seed, ..Default::default() };
    let method = match method {
        "auto" => Ok(IkMethod::Auto),
        "closed_form" => Ok(IkMethod::ClosedForm),
        "numeric" => Ok(IkMethod::Numeric),
        other => Err(Error::input("method", other, "expected 'auto', 'closed_form' or 'numeric'")),
    };
    detached(py, || solve_with(&r, &IkGoal { position, orientation }, &reference, joints, &settings, method?))
}

/// Every measure and cost term at each configuration of q (N, dof): a dict like `metrics`.
#[pyfunction]
#[pyo3(signature = (scene, goal, excluded, settings, cost, q, robot_max_inertia = None))]
#[allow(clippy::too_many_arguments)] // a Python signature with keyword defaults
fn evaluate_terms<'py>(
    py: Python<'py>,
    scene: PyRef<'py, PyCoreScene>,
    goal: GoalArg,
    excluded: Vec<(usize, String)>,
    settings: PyRef<'py, PyPlannerSettings>,
    cost: PyRef<'py, PyCostSettings>,
    q: Vec<Vec<f64>>,
    robot_max_inertia: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene_ref: &PyCoreScene = &scene;
    let req = guard(|| request(scene_ref, goal, excluded, &settings, None, &cost, None, robot_max_inertia))?;
    let flat: Vec<f64> = q.into_iter().flatten().collect();
    let wps = detached(py, || evaluate(&req.problem, &flat, &req.cost))?;
    let d = PyDict::new(py);
    metrics(py, &d, &wps, scene_ref.robot.dof())?;
    Ok(d)
}

/// Checks the settings with the engine's rules, as the planner will (all but the robot's own:
/// the active joints are checked against the robot when planning); an `InputError` names the
/// first field refused.
#[pyfunction]
fn validate_settings(
    settings: PyRef<'_, PyPlannerSettings>,
    stages: PyRef<'_, PyStages>,
    cost: PyRef<'_, PyCostSettings>,
) -> PyResult<()> {
    let s = PlannerSettings { active_joints: None, stages: stages.inner, ..settings.inner.clone() };
    guard(|| {
        s.validate(usize::MAX)?;
        if s.two_stage {
            s.stages.validate_for(cost.inner.criterion)?;
        }
        cost.inner.resolve(1.0, || 1.0).map(|_| ())
    })
}

/// The robot's largest scalar inertia over its joint ranges from `samples` seeded samples
/// [kg m^2]: the I_max of eq. 5 as the paper's simulations use it.
#[pyfunction]
#[pyo3(signature = (robot, samples = 20000))]
fn robot_max_inertia(py: Python<'_>, robot: PyRef<'_, PyRobot>, samples: usize) -> PyResult<f64> {
    let r = robot.inner.clone();
    detached(py, || Ok(max_inertia(&r, samples)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_terms, m)?)?;
    m.add_function(wrap_pyfunction!(validate_settings, m)?)?;
    m.add_function(wrap_pyfunction!(robot_max_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(ik_solutions, m)?)?;
    Ok(())
}
