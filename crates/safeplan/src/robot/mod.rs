//! The robot model: a serial chain of revolute and prismatic joints with mass properties,
//! collision geometry and joint limits. Immutable once built; every builder validates.

pub mod builtin;
pub mod dh;
pub mod urdf;
mod urdf_tree;
mod validate;

use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::kinematics::JointShape;
use crate::math::{Mat3, Pose, Vec3};

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis; q in [rad].
    Revolute,
    /// Translation along the joint axis; q in [m].
    Prismatic,
}

/// Limits of one joint. Units are [rad] or [m] per second^k for revolute or prismatic joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position [rad] or [m].
    pub lower: f64,
    /// Highest position [rad] or [m].
    pub upper: f64,
    /// Largest speed [rad/s] or [m/s].
    pub max_velocity: f64,
    /// Largest acceleration [rad/s^2] or [m/s^2].
    pub max_acceleration: f64,
    /// Largest jerk [rad/s^3] or [m/s^3].
    pub max_jerk: f64,
}

/// One joint: `parent_link_from_child_link = pre * motion(q + offset) * post`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name (URDF name, or `joint{i}` for DH tables).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the parent link frame to the joint frame before the motion.
    pub pre: Pose,
    /// Unit axis of the motion, in the joint frame.
    pub axis: Vec3,
    /// Fixed transform from the moved joint frame to the child link frame.
    pub post: Pose,
    /// Added to q before the motion (DH joint offset) [rad] or [m].
    pub offset: f64,
    /// Position, velocity, acceleration and jerk limits.
    pub limits: JointLimits,
}

/// One rigid link with its mass properties, expressed in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Link name.
    pub name: String,
    /// Mass [kg]; zero only for links explicitly allowed to be massless.
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: Vec3,
    /// Inertia tensor about the CoM in link axes [kg m^2].
    pub inertia: Mat3,
    /// Collision primitives in the link frame.
    pub collision: Vec<Shape>,
}

/// The scalar inertia measure used by the danger criterion (Sec. 2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InertiaMeasure {
    /// eq. 1: I_s = v^T I_b v, with v the unit normal of the sagittal plane. v is `axis`
    /// expressed in frame `frame` (0 = base, i = link i), so it turns with the arm.
    Sagittal {
        /// Frame that carries the normal: 0 for the base, i for link i.
        frame: usize,
        /// The normal in that frame (normalised on use).
        axis: Vec3,
    },
    /// The largest eigenvalue of I_b, for arms without one sagittal plane (Sec. 2.1).
    MaxEigenvalue,
}

/// Options of a robot model that are not per-link.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotOptions {
    /// Scalar inertia measure for the danger criterion.
    pub inertia_measure: InertiaMeasure,
    /// Number of leading joints that move the end effector grossly (Sec. 3).
    pub gross_joints: usize,
    /// Transform from the last link frame to the tool (end-effector) frame.
    pub tool: Pose,
    /// Home configuration; the zero vector when `None`.
    pub home: Option<Vec<f64>>,
    /// Let links have zero mass. Never implied: a builder sets it only when asked.
    pub allow_massless: bool,
    /// Accept link inertias whose principal moments break the triangle inequality
    /// (I1 + I2 >= I3). Only for published tables that lump motor and gearing inertia into the
    /// links, as Corke's PUMA560 does; symmetry and positive semi-definiteness are still checked.
    pub allow_lumped_inertia: bool,
}

impl Default for RobotOptions {
    fn default() -> Self {
        RobotOptions {
            inertia_measure: InertiaMeasure::MaxEigenvalue,
            gross_joints: 3,
            tool: Pose::IDENTITY,
            home: None,
            allow_massless: false,
            allow_lumped_inertia: false,
        }
    }
}

/// A serial robot arm. `links[i]` is moved by `joints[i]`; the base is frame 0 and is fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Model name.
    pub name: String,
    /// Joints, base to tip.
    pub joints: Vec<Joint>,
    /// Moving links, base to tip.
    pub links: Vec<Link>,
    /// Scalar inertia measure for the danger criterion.
    pub inertia_measure: InertiaMeasure,
    /// Number of leading joints that move the end effector grossly (Sec. 3).
    pub gross_joints: usize,
    /// Transform from the last link frame to the tool frame.
    pub tool: Pose,
    /// Home configuration.
    pub home: Vec<f64>,
    /// Total mass of the moving links [kg].
    pub total_mass: f64,
    /// Whether links may be massless (see `RobotOptions`).
    pub allow_massless: bool,
    /// Whether lumped, non-rigid-body link inertias are accepted (see `RobotOptions`).
    pub allow_lumped_inertia: bool,
    /// Per joint, which parts of its transform FK may skip (derived from `joints`).
    pub joint_shapes: Vec<JointShape>,
}

impl Robot {
    /// Builds and validates a robot. Errors name the field and the value.
    pub fn new(
        name: impl Into<String>,
        joints: Vec<Joint>,
        links: Vec<Link>,
        options: RobotOptions,
    ) -> Result<Robot> {
        let name = name.into();
        validate::chain(&joints, &links, &options)?;
        let total_mass = links.iter().map(|l| l.mass).sum();
        let (allow_massless, allow_lumped_inertia) = (options.allow_massless, options.allow_lumped_inertia);
        let dof = joints.len();
        let home = options.home.clone().unwrap_or_else(|| vec![0.0; dof]);
        let joint_shapes = joints.iter().map(JointShape::of).collect();
        let robot = Robot {
            joint_shapes,
            name,
            joints,
            links,
            inertia_measure: options.inertia_measure,
            gross_joints: options.gross_joints,
            tool: options.tool,
            home,
            total_mass,
            allow_massless,
            allow_lumped_inertia,
        };
        robot.check_configuration(&robot.home, "home")?;
        Ok(robot)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Link names, base to tip.
    pub fn link_names(&self) -> Vec<&str> {
        self.links.iter().map(|l| l.name.as_str()).collect()
    }

    /// Checks that q has `dof` finite entries (limits are not checked here).
    pub fn check_q(&self, q: &[f64], field: &str) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::input(
                field,
                format!("length {}", q.len()),
                format!("expected {} joint values for robot '{}'", self.dof(), self.name),
            ));
        }
        if let Some((i, v)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::input(format!("{field}[{i}]"), v, "joint values must be finite"));
        }
        Ok(())
    }

    /// Checks length, finiteness and the position limits of q.
    pub fn check_configuration(&self, q: &[f64], field: &str) -> Result<()> {
        self.check_q(q, field)?;
        for (i, (v, j)) in q.iter().zip(&self.joints).enumerate() {
            if *v < j.limits.lower - LIMIT_TOLERANCE || *v > j.limits.upper + LIMIT_TOLERANCE {
                return Err(Error::input(
                    format!("{field}[{i}]"),
                    v,
                    format!(
                        "outside the limits [{}, {}] of joint '{}'",
                        j.limits.lower, j.limits.upper, j.name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// True when q is inside the position limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(&self.joints)
            .all(|(v, j)| *v >= j.limits.lower - LIMIT_TOLERANCE && *v <= j.limits.upper + LIMIT_TOLERANCE)
    }

    /// A copy with other joint limits (validated).
    pub fn with_limits(&self, limits: &[JointLimits]) -> Result<Robot> {
        if limits.len() != self.dof() {
            return Err(Error::input("limits", limits.len(), "one entry per joint"));
        }
        let mut joints = self.joints.clone();
        for (j, l) in joints.iter_mut().zip(limits) {
            j.limits = *l;
        }
        let options = RobotOptions {
            inertia_measure: self.inertia_measure,
            gross_joints: self.gross_joints,
            tool: self.tool,
            home: Some(self.home.clone()),
            allow_massless: self.allow_massless,
            allow_lumped_inertia: self.allow_lumped_inertia,
        };
        Robot::new(self.name.clone(), joints, self.links.clone(), options)
    }

    /// A copy with another inertia measure (validated).
    pub fn with_inertia_measure(&self, measure: InertiaMeasure) -> Result<Robot> {
        if let InertiaMeasure::Sagittal { frame, axis } = measure {
            validate::sagittal(frame, axis, self.dof())?;
        }
        let mut r = self.clone();
        r.inertia_measure = measure;
        Ok(r)
    }
}

/// Slack on position limits for values that sit on a limit up to rounding [rad] or [m].
pub const LIMIT_TOLERANCE: f64 = 1e-9;
