//! One control step's measures: forward kinematics, the link balls at one level of the
//! robot's sphere trees (coarser levels enclose finer ones, so the distance never exceeds
//! the finest level's), their distance to the person, the fastest ball's speed since the
//! previous step, and the arm's CoM and scalar inertia I_s (eq. 1) for the danger criterion.

use crate::geometry::RobotGeometry;
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::{distance, dot, norm, sub, Vec3};
use crate::robot::Robot;

use super::person::{person_distance, BodyBox, BodyCapsule, Nearest};

fn robot_speed_of(now: [f64; 4], before: [f64; 4], dt: f64) -> f64 {
    distance([now[0], now[1], now[2]], [before[0], before[1], before[2]]) / dt
}

/// The measures of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyMeasures {
    /// Nearest ball and body primitive.
    pub nearest: Nearest,
    /// Fastest ball speed since the previous step [m/s] (0 on the first step).
    pub robot_speed: f64,
    /// Speed of the nearest ball toward the person's nearest point [m/s]: positive when
    /// approaching (ISO/TS 15066's directed robot speed; 0 on the first step).
    pub approach_speed: f64,
    /// Arm's centre of mass [m].
    pub com: Vec3,
    /// Scalar inertia I_s (the robot's inertia measure) [kg m^2].
    pub inertia: f64,
}

/// Buffers kept between steps, so that a step never allocates.
#[derive(Debug, Clone)]
pub struct SafetyWorkspace {
    frames: Frames,
    balls: Vec<[f64; 4]>,
    previous: Vec<[f64; 4]>,
    level: usize,
    started: bool,
}

impl SafetyWorkspace {
    /// A workspace for `robot` reading its trees at `level`.
    pub fn new(robot: &Robot, level: usize) -> Self {
        SafetyWorkspace {
            frames: Frames::new(robot),
            balls: Vec::new(),
            previous: Vec::new(),
            level,
            started: false,
        }
    }

    /// The balls of the last step, world frame [x y z r].
    pub fn balls(&self) -> &[[f64; 4]] {
        &self.balls
    }

    /// Forgets the previous step (the next speed is 0).
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Step 1: link balls at q, world frame.
    fn place_balls(&mut self, robot: &Robot, geometry: &RobotGeometry, q: &[f64]) {
        forward_kinematics_into(robot, q, &mut self.frames);
        std::mem::swap(&mut self.balls, &mut self.previous);
        self.balls.clear();
        for (l, link) in geometry.links.iter().enumerate() {
            let Some(tree) = link else { continue };
            let pose = &self.frames.links[l + 1];
            for n in tree.level(self.level) {
                let c = pose.transform_point(n.center);
                self.balls.push([c[0], c[1], c[2], n.radius]);
            }
        }
    }

    /// Step 2: the fastest ball's speed over `dt` [s].
    fn ball_speed(&self, dt: f64) -> f64 {
        if !self.started || self.previous.len() != self.balls.len() || dt <= 0.0 {
            return 0.0;
        }
        let moved = self
            .balls
            .iter()
            .zip(&self.previous)
            .map(|(a, b)| distance([a[0], a[1], a[2]], [b[0], b[1], b[2]]));
        moved.fold(0.0, f64::max) / dt
    }

    /// Step 3: the nearest ball's displacement since the last step along the unit vector
    /// from its centre to the person's nearest point, over `dt`.
    fn approach_speed(&self, nearest: &Nearest, dt: f64) -> f64 {
        let i = nearest.ball;
        if !self.started || i >= self.balls.len() || self.previous.len() != self.balls.len() || dt <= 0.0 {
            return 0.0;
        }
        let (now, before) = (self.balls[i], self.previous[i]);
        let centre = [now[0], now[1], now[2]];
        let to_person = sub(nearest.closest, centre);
        let len = norm(to_person);
        if len < 1e-12 {
            return robot_speed_of(now, before, dt);
        }
        let moved = [now[0] - before[0], now[1] - before[1], now[2] - before[2]];
        dot(moved, to_person) / len / dt
    }

    /// One step at `q` (checked by the caller) against the person's primitives.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        robot: &Robot,
        geometry: &RobotGeometry,
        q: &[f64],
        capsules: &[BodyCapsule],
        capsule_on: &[bool],
        boxes: &[BodyBox],
        box_on: &[bool],
        dt: f64,
    ) -> SafetyMeasures {
        self.place_balls(robot, geometry, q);
        let robot_speed = self.ball_speed(dt);
        let nearest = person_distance(&self.balls, capsules, capsule_on, boxes, box_on);
        let approach_speed = self.approach_speed(&nearest, dt);
        self.started = true;
        let mp = mass_properties(robot, &self.frames);
        let inertia = inertia_measure(robot, &self.frames, &mp.base_inertia);
        SafetyMeasures { nearest, robot_speed, approach_speed, com: mp.com, inertia }
    }
}
