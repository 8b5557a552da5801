//! Bindings of the engine's online module: `SafetyStepper`, one safety step per call with
//! the person's motion handed over once per episode (no arrays cross per step but q).

use std::sync::Arc;

use pyo3::prelude::*;
use safeplan::geometry::RobotGeometry;
use safeplan::online::{BodyBox, BodyCapsule, SafetyWorkspace};
use safeplan::robot::Robot;
use safeplan::Error;

use crate::convert::{guard, RealArray};
use crate::geometry::CoreScene;

/// Frames of a person: capsules and boxes per frame, flags per primitive.
struct Motion {
    capsules: Vec<Vec<BodyCapsule>>,
    boxes: Vec<Vec<BodyBox>>,
    capsule_on: Vec<bool>,
    box_on: Vec<bool>,
}

/// The per-step measures of the safety module for one scene's robot: link balls at `level`
/// against a person's primitives, ball speed since the last step, CoM and I_s.
#[pyclass(name = "SafetyStepper", module = "safeplan._core")]
pub struct PySafetyStepper {
    robot: Arc<Robot>,
    geometry: Arc<RobotGeometry>,
    workspace: SafetyWorkspace,
    motion: Motion,
}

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
        let motion =
            Motion { capsules: Vec::new(), boxes: Vec::new(), capsule_on: Vec::new(), box_on: Vec::new() };
        PySafetyStepper { robot, geometry: scene.geometry.clone(), workspace, motion }
    }

    /// The person's frames: capsules (T, C, 7) [a, b, r] and boxes (T, K, 15) [centre, half
    /// extents, world_from_box row-major] [m]. Every primitive counts until `set_counted`.
    /// The previous step is kept (a tracker hands over one frame per step): `reset` forgets it.
    fn set_motion(&mut self, capsules: RealArray<'_>, boxes: RealArray<'_>) -> PyResult<()> {
        let c = frames(&capsules, "capsules", 7, capsule)?;
        let b = frames(&boxes, "boxes", 15, body_box)?;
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
    /// [m/s], the nearest ball's speed toward the person [m/s], arm CoM [m], I_s [kg m^2]).
    #[allow(clippy::type_complexity)]
    fn step(
        &mut self,
        q: Vec<f64>,
        frame: usize,
        dt: f64,
    ) -> PyResult<(f64, i64, i64, f64, f64, [f64; 3], f64)> {
        guard(|| self.robot.check_q(&q, "q"))?;
        let m = &self.motion;
        let (Some(caps), Some(boxes)) = (m.capsules.get(frame), m.boxes.get(frame)) else {
            let n = m.capsules.len();
            return Err(crate::convert::to_py_err(Error::input(
                "frame",
                frame.to_string(),
                format!("expected < {n} frames"),
            )));
        };
        let (robot, geometry, workspace) = (&self.robot, &self.geometry, &mut self.workspace);
        let s = guard(|| Ok(workspace.step(robot, geometry, &q, caps, &m.capsule_on, boxes, &m.box_on, dt)))?;
        let index = |i: usize| if i == usize::MAX { -1 } else { i as i64 };
        Ok((
            s.nearest.distance,
            index(s.nearest.ball),
            index(s.nearest.primitive),
            s.robot_speed,
            s.approach_speed,
            s.com,
            s.inertia,
        ))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySafetyStepper>()
}
