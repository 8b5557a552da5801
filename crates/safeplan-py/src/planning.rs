//! Bindings of the planners: one request object in, one dict of numpy arrays out.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use safeplan::cost::{CostSettings, DangerCriterion, DangerSettings, Weights};
use safeplan::geometry::Excluded;
use safeplan::ik::{solve_all, IkGoal, IkSettings};
use safeplan::planning::{
    evaluate, hold_orientation, max_inertia, plan_best_first, plan_potential_field, plan_with_backwards,
    BackwardsReport, Goal, Neighbourhood, PlanResult, PlannerSettings, Posture, PotentialFieldSettings,
    Problem, SmoothingSettings, Stages, Waypoint,
};
use safeplan::Error;
use std::borrow::Cow;

use crate::convert::{array, detached, guard, QBatch};
use crate::geometry::CoreScene as PyCoreScene;
use crate::robot::PyRobot;

/// The cost settings as Python passes them (attributes of `safeplan.planner.CostSettings`).
#[derive(FromPyObject)]
pub struct CostArgs {
    criterion: String,
    min_distance: f64,
    max_distance: f64,
    epsilon: f64,
    inertia_weight: f64,
    distance_weight: f64,
    max_inertia: f64,
    influence_distance: f64,
    danger_scale: f64,
    posture_weight: f64,
}

impl CostArgs {
    fn build(&self, mass: f64) -> Result<CostSettings, Error> {
        let criterion = match self.criterion.as_str() {
            "product" => DangerCriterion::Product { max_inertia: self.max_inertia },
            "sum" => DangerCriterion::Sum {
                inertia_weight: self.inertia_weight,
                distance_weight: self.distance_weight,
                epsilon: self.epsilon,
                mass,
            },
            other => return Err(Error::input("danger", other, "expected 'product' or 'sum'")),
        };
        let cost = CostSettings {
            danger: DangerSettings {
                criterion,
                min_distance: self.min_distance,
                max_distance: self.max_distance,
            },
            influence_distance: self.influence_distance,
            danger_scale: self.danger_scale,
            posture_weight: self.posture_weight,
        };
        cost.validate()?;
        Ok(cost)
    }
}

/// One planning request (attributes of `safeplan.planner._Request`).
#[derive(FromPyObject)]
pub struct RequestArgs {
    method: String,
    start: Vec<f64>,
    goal_position: Option<[f64; 3]>,
    goal_configuration: Option<Vec<f64>>,
    goal_tolerance: f64,
    excluded: Vec<(usize, String)>,
    active_joints: usize,
    resolution: f64,
    neighbourhood: String,
    stage1: (f64, f64, f64),
    stage2: (f64, f64, f64),
    threshold: f64,
    two_stage: bool,
    single_stage: Option<(f64, f64, f64)>,
    max_expansions: usize,
    max_time: f64,
    smoothing: bool,
    check_step: f64,
    self_collision: bool,
    posture_center: Option<Vec<f64>>,
    posture_half_width: f64,
    pf_attractive_gain: f64,
    pf_repulsive_gain: f64,
    pf_max_step: f64,
    pf_stall_iterations: usize,
    hold_orientation: Option<[[f64; 3]; 3]>,
}

fn weights(w: (f64, f64, f64)) -> Weights {
    Weights::new(w.0, w.1, w.2)
}

impl RequestArgs {
    fn problem(&self, scene: &PyCoreScene) -> Result<Problem, Error> {
        let goal = match (&self.goal_position, &self.goal_configuration) {
            (Some(p), None) => Goal::Position(*p),
            (None, Some(q)) => Goal::Configuration(q.clone()),
            _ => return Err(Error::input("goal", "", "give exactly one of a position or a configuration")),
        };
        let posture = self.posture_center.as_ref().map(|c| Posture {
            center: c.clone(),
            half_width: self.posture_half_width,
            joints: self.active_joints,
        });
        Ok(Problem {
            robot: scene.robot.clone(),
            geometry: scene.geometry.clone(),
            environment: scene.environment.clone(),
            excluded: Excluded::from_list(self.excluded.clone()),
            goal,
            goal_tolerance: self.goal_tolerance,
            active_joints: self.active_joints,
            posture,
            self_collision: self.self_collision,
        })
    }

    fn settings(&self) -> Result<PlannerSettings, Error> {
        let neighbourhood = match self.neighbourhood.as_str() {
            "full" => Neighbourhood::Full,
            "axis" => Neighbourhood::Axis,
            other => {
                return Err(Error::input("neighbourhood", other, "expected 'full' (3^n - 1) or 'axis' (2n)"))
            }
        };
        Ok(PlannerSettings {
            resolution: self.resolution,
            neighbourhood,
            active_joints: Some(self.active_joints),
            stages: Stages {
                stage1: weights(self.stage1),
                stage2: weights(self.stage2),
                threshold: self.threshold,
            },
            two_stage: self.two_stage,
            single_stage: self.single_stage.map(weights),
            max_expansions: self.max_expansions,
            max_time: self.max_time,
        })
    }
}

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
    Ok(d)
}

/// Plans one segment; `request.method` is "best_first" or "potential_field". Returns a dict
/// with status, path (N, dof), metrics (named arrays per waypoint), stage2_index,
/// expansions, evaluations and nanoseconds.
#[pyfunction]
fn plan<'py>(
    py: Python<'py>,
    scene: PyRef<'py, PyCoreScene>,
    request: RequestArgs,
    cost: CostArgs,
) -> PyResult<Bound<'py, PyDict>> {
    let scene_ref: &PyCoreScene = &scene;
    let mass = scene_ref.robot.total_mass;
    let dof = scene_ref.robot.dof();
    let (problem, cost, settings) =
        guard(|| Ok((request.problem(scene_ref)?, cost.build(mass)?, request.settings()?)))?;
    let smoothing = SmoothingSettings { check_step: request.check_step, output_step: request.resolution };
    let (result, report, held) = detached(py, || {
        let (mut result, report) = plan_with(&request, &problem, &cost, &settings, &smoothing)?;
        let held = match &request.hold_orientation {
            Some(r) => Some(hold_orientation(&problem, &mut result, r, &cost, &settings)?),
            None => None,
        };
        Ok((result, report, held))
    })?;
    let d = result_dict(py, result, dof)?;
    if let Some(b) = report {
        d.set_item("backwards", report_dict(py, &b)?)?;
    }
    d.set_item("orientation_held", held)?;
    Ok(d)
}

type Planned = (PlanResult, Option<BackwardsReport>);

fn plan_with(
    request: &RequestArgs,
    problem: &Problem,
    cost: &CostSettings,
    settings: &PlannerSettings,
    smoothing: &SmoothingSettings,
) -> Result<Planned, Error> {
    match request.method.as_str() {
        "best_first" => {
            plan_best_first(problem, &request.start, cost, settings, request.smoothing.then_some(smoothing))
                .map(|r| (r, None))
        }
        "backwards" => plan_with_backwards(
            problem,
            &request.start,
            cost,
            settings,
            request.smoothing.then_some(smoothing),
            &IkSettings::default(),
        )
        .map(|(r, b)| (r, Some(b))),
        "potential_field" => {
            let pf = PotentialFieldSettings {
                attractive_gain: request.pf_attractive_gain,
                repulsive_gain: request.pf_repulsive_gain,
                max_step: request.pf_max_step,
                stall_iterations: request.pf_stall_iterations,
                max_iterations: settings.max_expansions,
                ..Default::default()
            };
            plan_potential_field(problem, &request.start, cost, &pf, request.smoothing.then_some(smoothing))
                .map(|r| (r, None))
        }
        other => {
            Err(Error::input("method", other, "expected 'best_first', 'backwards' or 'potential_field'"))
        }
    }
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
/// moving the first `joints` joints from `reference`: a list of configurations.
#[pyfunction]
#[pyo3(signature = (robot, position, reference, joints, orientation = None, starts = 600, seed = 7))]
fn ik_solutions(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    position: [f64; 3],
    reference: Vec<f64>,
    joints: usize,
    orientation: Option<[[f64; 3]; 3]>,
    starts: usize,
    seed: u64,
) -> PyResult<Vec<Vec<f64>>> {
    let r = robot.inner.clone();
    let settings = IkSettings { starts, seed, ..Default::default() };
    detached(py, || solve_all(&r, &IkGoal { position, orientation }, &reference, joints, &settings))
}

/// Every measure and cost term at each configuration of q (N, dof): a dict like `metrics`.
#[pyfunction]
fn evaluate_terms<'py>(
    py: Python<'py>,
    scene: PyRef<'py, PyCoreScene>,
    request: RequestArgs,
    cost: CostArgs,
    q: Vec<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene_ref: &PyCoreScene = &scene;
    let (problem, cost) =
        guard(|| Ok((request.problem(scene_ref)?, cost.build(scene_ref.robot.total_mass)?)))?;
    let flat: Vec<f64> = q.into_iter().flatten().collect();
    let wps = detached(py, || evaluate(&problem, &flat, &cost))?;
    let d = PyDict::new(py);
    metrics(py, &d, &wps, scene_ref.robot.dof())?;
    Ok(d)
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
    m.add_function(wrap_pyfunction!(robot_max_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(ik_solutions, m)?)?;
    Ok(())
}
