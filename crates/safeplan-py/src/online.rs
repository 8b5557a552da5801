//! Bindings of the engine's online module: `SafetyStepper`, one safety step per call with
//! the person's motion handed over once per episode (no arrays cross per step but q), and
//! `time_steps`, the step timed in a loop inside the engine.

use std::sync::Arc;

use pyo3::prelude::*;
use safeplan::cost::{DangerCriterion, DangerSettings};
use safeplan::geometry::RobotGeometry;
use safeplan::online::{time_steps, BodyBox, BodyCapsule, PersonFrame, SafetyWorkspace};
use safeplan::robot::Robot;
use safeplan::Error;

use crate::convert::{detached, guard, RealArray};
use crate::geometry::CoreScene;

/// Frames of a person: capsules and boxes per frame, flags per primitive.
struct Motion {
    capsules: Vec<Vec<BodyCapsule>>,
    boxes: Vec<Vec<BodyBox>>,
    com: Vec<[f64; 3]>,
    capsule_on: Vec<bool>,
    box_on: Vec<bool>,
}

impl Motion {
    fn frame(&self, i: usize) -> Option<PersonFrame<'_>> {
        Some(PersonFrame {
            capsules: self.capsules.get(i)?,
            capsule_on: &self.capsule_on,
            boxes: self.boxes.get(i)?,
            box_on: &self.box_on,
            com: self.com.get(i).copied().unwrap_or([0.0; 3]),
        })
    }

    fn frame_error(&self, frame: usize) -> PyErr {
        let n = self.capsules.len();
        crate::convert::to_py_err(Error::input("frame", frame.to_string(), format!("expected < {n} frames")))
    }
}

/// The per-step measures of the safety module for one scene's robot: link balls at `level`
/// against a person's primitives, ball speed since the last step, CoM, I_s, the danger
/// criterion and the effective mass toward the person.
#[pyclass(name = "SafetyStepper", module = "safeplan._core")]
pub struct PySafetyStepper {
    robot: Arc<Robot>,
    geometry: Arc<RobotGeometry>,
    workspace: SafetyWorkspace,
    motion: Motion,
    danger: DangerSettings,
}

/// One step's answer as the binding hands it over: (distance, ball, primitive, robot speed,
/// approach speed, CoM, I_s, danger, effective mass or None).
type StepTuple = (f64, i64, i64, f64, f64, [f64; 3], f64, f64, Option<f64>);

fn frames<T>(
    a: &RealArray<'_>,
    name: &str,
    width: usize,
    make: impl Fn(&[f64]) -> T,
) -> PyResult<Vec<Vec<T>>> {
    let shape = a.shape().to_vec();
    if shape.len() != 3 || shape[2] != width {
        let got = format!("{shape:?}");
        return Err(crate::convert::to_py_err(Error::input(
            name,
            got,
            format!("expected (frames, n, {width})"),
        )));
    }
    let values = a.row_major(name)?;
    if values.iter().any(|v| !v.is_finite()) {
        return Err(crate::convert::to_py_err(Error::input(name, "NaN or inf", "expected finite values")));
    }
    if shape[1] == 0 {
        // No primitive of this kind: every frame is empty (chunks of 0 would panic).
        return Ok((0..shape[0]).map(|_| Vec::new()).collect());
    }
    Ok(values.chunks(shape[1] * width).map(|f| f.chunks(width).map(&make).collect()).collect())
}

fn capsule(v: &[f64]) -> BodyCapsule {
    BodyCapsule { a: [v[0], v[1], v[2]], b: [v[3], v[4], v[5]], radius: v[6] }
}

fn body_box(v: &[f64]) -> BodyBox {
    let r = [[v[6], v[7], v[8]], [v[9], v[10], v[11]], [v[12], v[13], v[14]]];
    BodyBox { center: [v[0], v[1], v[2]], half: [v[3], v[4], v[5]], rotation: r }
}

#[pymethods]
impl PySafetyStepper {
    /// A stepper for `scene`'s robot reading its sphere trees at `level`.
    #[new]
    #[pyo3(signature = (scene, level = 2))]
    fn new(scene: &CoreScene, level: usize) -> Self {
        let robot = scene.robot.clone();
        let workspace = SafetyWorkspace::new(&robot, level);
        let motion = Motion {
            capsules: Vec::new(),
            boxes: Vec::new(),
            com: Vec::new(),
            capsule_on: Vec::new(),
            box_on: Vec::new(),
        };
        let danger = DangerSettings::default();
        PySafetyStepper { robot, geometry: scene.geometry.clone(), workspace, motion, danger }
    }

    /// The product danger criterion (eq. 8) the steps report: D_min, D_max [m] (eqs. 6-7) and
    /// I_max [kg m^2] (eq. 5), checked (until set: the engine's defaults, I_max = 1).
    fn set_danger(&mut self, min_distance: f64, max_distance: f64, max_inertia: f64) -> PyResult<()> {
        let settings = DangerSettings {
            criterion: DangerCriterion::Product { max_inertia },
            min_distance,
            max_distance,
        };
        guard(|| settings.validate())?;
        self.danger = settings;
        Ok(())
    }

    /// The person's frames: capsules (T, C, 7) [a, b, r], boxes (T, K, 15) [centre, half
    /// extents, world_from_box row-major] and the CoM (T, 3) [m] (None: the origin). Every
    /// primitive counts until `set_counted`. The previous step is kept (a tracker hands over
    /// one frame per step): `reset` forgets it.
    #[pyo3(signature = (capsules, boxes, com = None))]
    fn set_motion(
        &mut self,
        capsules: RealArray<'_>,
        boxes: RealArray<'_>,
        com: Option<RealArray<'_>>,
    ) -> PyResult<()> {
        let c = frames(&capsules, "capsules", 7, capsule)?;
        let b = frames(&boxes, "boxes", 15, body_box)?;
        let centres = match &com {
            Some(a) => {
                let shape =
                    [1, a.shape().first().copied().unwrap_or(0), a.shape().get(1).copied().unwrap_or(0)];
                if a.shape().len() != 2 || shape[1] != c.len() || shape[2] != 3 {
                    let got = format!("{:?}", a.shape());
                    return Err(crate::convert::to_py_err(Error::input(
                        "com",
                        got,
                        format!("expected ({}, 3), one per frame", c.len()),
                    )));
                }
                let v = a.row_major("com")?;
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(crate::convert::to_py_err(Error::input(
                        "com",
                        "NaN or inf",
                        "expected finite values",
                    )));
                }
                v.chunks(3).map(|p| [p[0], p[1], p[2]]).collect()
            }
            None => vec![[0.0; 3]; c.len()],
        };
        if c.len() != b.len() {
            let got = format!("{} and {}", c.len(), b.len());
            return Err(crate::convert::to_py_err(Error::input(
                "boxes",
                got,
                "expected as many frames as capsules",
            )));
        }
        self.motion.capsule_on = vec![true; c.first().map_or(0, Vec::len)];
        self.motion.box_on = vec![true; b.first().map_or(0, Vec::len)];
        self.motion.capsules = c;
        self.motion.boxes = b;
        self.motion.com = centres;
        Ok(())
    }

    /// Forgets the previous step: the next step's ball speed is 0 (a new episode).
    fn reset(&mut self) {
        self.workspace.reset();
    }

    /// Which primitives count (false: an excluded region, e.g. an interactive segment's target).
    fn set_counted(&mut self, capsule_on: Vec<bool>, box_on: Vec<bool>) {
        self.motion.capsule_on = capsule_on;
        self.motion.box_on = box_on;
    }

    /// One step at `q` against frame `frame`, `dt` [s] after the previous step: (distance [m],
    /// ball index, primitive index (capsules first; -1 when none counts), fastest ball speed
    /// [m/s], the nearest ball's speed toward the person [m/s], arm CoM [m], I_s [kg m^2], the
    /// danger criterion at the frame's CoM (`set_danger`), the effective mass at the nearest
    /// ball toward the person [kg] or None where it is not defined).
    fn step(&mut self, q: Vec<f64>, frame: usize, dt: f64) -> PyResult<StepTuple> {
        guard(|| self.robot.check_q(&q, "q"))?;
        let person = self.motion.frame(frame).ok_or_else(|| self.motion.frame_error(frame))?;
        let (robot, geometry, workspace, danger) =
            (&self.robot, &self.geometry, &mut self.workspace, &self.danger);
        let s = guard(|| Ok(workspace.step(robot, geometry, &q, &person, danger, dt)))?;
        let index = |i: usize| if i == usize::MAX { -1 } else { i as i64 };
        Ok((
            s.nearest.distance,
            index(s.nearest.ball),
            index(s.nearest.primitive),
            s.robot_speed,
            s.approach_speed,
            s.com,
            s.inertia,
            s.danger,
            s.effective_mass,
        ))
    }

    /// The danger criterion at `q` for a person whose CoM is `person_com` [m] (a candidate
    /// configuration's; the step's previous balls are kept).
    fn danger_at(&mut self, q: Vec<f64>, person_com: [f64; 3]) -> PyResult<f64> {
        guard(|| self.robot.check_q(&q, "q"))?;
        let (robot, workspace, danger) = (&self.robot, &mut self.workspace, &self.danger);
        guard(|| Ok(workspace.danger_at(robot, &q, person_com, danger)))
    }

    /// `steps` steps timed inside the engine: step i at row i mod N of `qs` (N, dof) against
    /// frame i mod T of the motion, `dt` [s] apart; each step's time [ns]. The previous step is
    /// forgotten first (as `reset`).
    fn time_steps(&mut self, py: Python<'_>, qs: RealArray<'_>, steps: usize, dt: f64) -> PyResult<Vec<u64>> {
        let dof = self.robot.dof();
        let shape = qs.shape().to_vec();
        if shape.len() != 2 || shape[1] != dof || shape[0] == 0 {
            let got = format!("{shape:?}");
            return Err(crate::convert::to_py_err(Error::input(
                "qs",
                got,
                format!("expected (N, {dof}), N > 0"),
            )));
        }
        let values = qs.row_major("qs")?.into_owned();
        for row in values.chunks(dof) {
            guard(|| self.robot.check_q(row, "qs"))?;
        }
        let n = self.motion.capsules.len();
        let person: Vec<PersonFrame<'_>> = (0..n).filter_map(|i| self.motion.frame(i)).collect();
        if person.is_empty() {
            return Err(crate::convert::to_py_err(Error::input(
                "motion",
                "no frames",
                "call set_motion first",
            )));
        }
        let mut out = vec![0u64; steps];
        let (robot, geometry, workspace, danger) =
            (&self.robot, &self.geometry, &mut self.workspace, &self.danger);
        detached(py, || {
            time_steps(workspace, robot, geometry, &values, &person, danger, dt, &mut out);
            Ok(())
        })?;
        Ok(out)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySafetyStepper>()
}
