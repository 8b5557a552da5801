//! One control step's measures: forward kinematics, the link balls at one level of the
//! robot's sphere trees (coarser levels enclose finer ones, so the distance never exceeds
//! the finest level's), their distance to the person, the fastest ball's speed since the
//! previous step, the arm's CoM and scalar inertia I_s (eq. 1), the danger criterion at the
//! person's CoM (eqs. 5-8 or 2-4, `cost::danger`), and the arm's effective mass at the nearest
//! ball along the direction to the person (`dynamics::effective_mass`, for the ISO margin).

use crate::cost::{danger, DangerSettings};
use crate::dynamics::{effective_mass_into, PointQuery, Workspace};
use crate::geometry::RobotGeometry;
use crate::inertia::{inertia_measure, mass_properties};
use crate::kinematics::forward_kinematics_into;
use crate::math::{distance, dot, norm, scale, sub, Vec3};
use crate::robot::Robot;

use super::person::{person_distance, BodyBox, BodyCapsule, Nearest};

fn robot_speed_of(now: [f64; 4], before: [f64; 4], dt: f64) -> f64 {
    distance([now[0], now[1], now[2]], [before[0], before[1], before[2]]) / dt
}

/// One frame of the person: the primitives, which of them count, and the CoM [m].
#[derive(Debug, Clone, Copy)]
pub struct PersonFrame<'a> {
    /// Capsules of the body regions.
    pub capsules: &'a [BodyCapsule],
    /// Per capsule: does it count (false: an excluded region)?
    pub capsule_on: &'a [bool],
    /// Boxes of the body regions.
    pub boxes: &'a [BodyBox],
    /// Per box: does it count?
    pub box_on: &'a [bool],
    /// The person's centre of mass [m] (D_CM of eqs. 3, 6).
    pub com: Vec3,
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
    /// The danger criterion DC at the person's CoM (`cost::danger`: eq. 8 or eq. 4).
    pub danger: f64,
    /// The arm's effective mass at the nearest ball's centre along the unit vector to the
    /// person's nearest point [kg] (inf: no joint moves it that way); `None` where it is not
    /// defined: no primitive counted, the centre on the person's point, or a robot without
    /// inertials or whose M(q) does not factor.
    pub effective_mass: Option<f64>,
}

/// Buffers kept between steps, so that a step never allocates.
#[derive(Debug, Clone)]
pub struct SafetyWorkspace {
    /// FK frames and the dynamics scratch (M(q), its factor) of the effective mass.
    dynamics: Workspace,
    balls: Vec<[f64; 4]>,
    /// Per ball, the frame that carries it (i = link i) and its centre in that frame.
    carriers: Vec<(usize, Vec3)>,
    previous: Vec<[f64; 4]>,
    level: usize,
    started: bool,
}

impl SafetyWorkspace {
    /// A workspace for `robot` reading its trees at `level`.
    pub fn new(robot: &Robot, level: usize) -> Self {
        SafetyWorkspace {
            dynamics: Workspace::new(robot),
            balls: Vec::new(),
            carriers: Vec::new(),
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
        forward_kinematics_into(robot, q, &mut self.dynamics.frames);
        std::mem::swap(&mut self.balls, &mut self.previous);
        self.balls.clear();
        self.carriers.clear();
        for (l, link) in geometry.links.iter().enumerate() {
            let Some(tree) = link else { continue };
            let pose = &self.dynamics.frames.links[l + 1];
            for n in tree.level(self.level) {
                let c = pose.transform_point(n.center);
                self.balls.push([c[0], c[1], c[2], n.radius]);
                self.carriers.push((l + 1, n.center));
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

    /// Step 4: the effective mass at the nearest ball's centre toward the person.
    fn effective_mass(&mut self, robot: &Robot, nearest: &Nearest) -> Option<f64> {
        let &(link, point) = self.carriers.get(nearest.ball)?;
        if robot.total_mass <= 0.0 {
            return None;
        }
        let b = self.balls[nearest.ball];
        let toward = sub(nearest.closest, [b[0], b[1], b[2]]);
        let length = norm(toward);
        if length.is_nan() || length <= 1e-12 {
            return None;
        }
        let query = PointQuery { link, point, direction: scale(1.0 / length, toward) };
        effective_mass_into(robot, &mut self.dynamics, &query).ok()
    }

    /// One step at `q` (checked by the caller) against one frame of the person, `dt` [s]
    /// after the previous step; the danger by `danger_settings` (validated by the caller).
    pub fn step(
        &mut self,
        robot: &Robot,
        geometry: &RobotGeometry,
        q: &[f64],
        person: &PersonFrame<'_>,
        danger_settings: &DangerSettings,
        dt: f64,
    ) -> SafetyMeasures {
        self.place_balls(robot, geometry, q);
        let robot_speed = self.ball_speed(dt);
        let nearest =
            person_distance(&self.balls, person.capsules, person.capsule_on, person.boxes, person.box_on);
        let approach_speed = self.approach_speed(&nearest, dt);
        self.started = true;
        let (com, inertia) = self.com_and_inertia(robot);
        let danger = danger(danger_settings, inertia, distance(com, person.com));
        let effective_mass = self.effective_mass(robot, &nearest);
        SafetyMeasures { nearest, robot_speed, approach_speed, com, inertia, danger, effective_mass }
    }

    /// The arm's CoM [m] and I_s [kg m^2] for the frames of the last FK.
    fn com_and_inertia(&self, robot: &Robot) -> (Vec3, f64) {
        let frames = &self.dynamics.frames;
        let mp = mass_properties(robot, frames);
        (mp.com, inertia_measure(robot, frames, &mp.base_inertia))
    }

    /// The danger criterion at `q` for a person whose CoM is `person_com`, without touching
    /// the step's state (the previous balls stay; only the FK scratch is reused): a candidate
    /// configuration's danger.
    pub fn danger_at(
        &mut self,
        robot: &Robot,
        q: &[f64],
        person_com: Vec3,
        danger_settings: &DangerSettings,
    ) -> f64 {
        forward_kinematics_into(robot, q, &mut self.dynamics.frames);
        let (com, inertia) = self.com_and_inertia(robot);
        danger(danger_settings, inertia, distance(com, person_com))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::DangerCriterion;
    use crate::dynamics::effective_mass;
    use crate::geometry::TreeSettings;
    use crate::robot::builtin::puma560;

    fn person_at(x: f64) -> (Vec<BodyCapsule>, Vec3) {
        let c = BodyCapsule { a: [x, 0.0, 0.2], b: [x, 0.0, 1.2], radius: 0.1 };
        (vec![c], [x, 0.0, 0.7])
    }

    #[test]
    fn step_danger_is_the_cost_modules_and_mass_is_the_dynamics_effective_mass() {
        let robot = puma560().unwrap();
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
        let settings = DangerSettings {
            criterion: DangerCriterion::Product { max_inertia: 2.0 },
            min_distance: 0.3,
            max_distance: 1.5,
        };
        let (caps, com) = person_at(0.9);
        let person = PersonFrame { capsules: &caps, capsule_on: &[true], boxes: &[], box_on: &[], com };
        let mut ws = SafetyWorkspace::new(&robot, 2);
        let q = [0.3, -0.4, 0.5, 0.1, 0.2, 0.0];
        let s = ws.step(&robot, &geometry, &q, &person, &settings, 0.01);
        assert!((s.danger - danger(&settings, s.inertia, distance(s.com, com))).abs() < 1e-15);
        assert_eq!(ws.danger_at(&robot, &q, com, &settings), s.danger);
        let (link, point) = ws.carriers[s.nearest.ball];
        let b = ws.balls[s.nearest.ball];
        let u = sub(s.nearest.closest, [b[0], b[1], b[2]]);
        let want = effective_mass(&robot, &q, link, point, u).unwrap();
        let got = s.effective_mass.unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
    }

    #[test]
    fn no_counted_primitive_has_no_effective_mass() {
        let robot = puma560().unwrap();
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
        let (caps, com) = person_at(0.9);
        let person = PersonFrame { capsules: &caps, capsule_on: &[false], boxes: &[], box_on: &[], com };
        let mut ws = SafetyWorkspace::new(&robot, 2);
        let s = ws.step(&robot, &geometry, &[0.0; 6], &person, &DangerSettings::default(), 0.01);
        assert_eq!(s.effective_mass, None);
    }
}
