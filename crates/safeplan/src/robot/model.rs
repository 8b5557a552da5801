//! The robot model: a serial chain of joints and links, validated when it is built.

use super::joint::{Joint, JointLimits};
use super::joint_shape::JointShape;
use super::link::Link;
use super::options::{InertiaMeasure, RobotOptions};
use super::validate::{chain, sagittal};
use crate::error::{Error, Result};
use crate::math::Pose;
use std::ops::Range;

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
    /// Link pairs (i < j) allowed to touch whatever the configuration, beyond adjacent ones:
    /// an SRDF's `<disable_collisions>` or a MoveIt allowed collision matrix
    /// (`urdf::from_urdf_allowing`); empty otherwise.
    pub allowed_self_pairs: Vec<(usize, usize)>,
    /// Every `<link>` of the URDF the robot was built from, by name, with the moving link it
    /// is part of (`links[i]`, itself or merged into it by a fixed joint) and the run of that
    /// link's `collision` primitives it gave, None for one that does not move (the base and
    /// what is fixed to it) or is off the chain; sorted by name, empty for a robot not from a
    /// URDF (`link_named`, `part_named`).
    pub urdf_links: Vec<(String, Option<MergedInto>)>,
}

/// The moving link a URDF `<link>` is part of (`Robot::urdf_links`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergedInto {
    /// The moving link, as in `Robot::links`: itself, or the link a fixed joint merged it into.
    pub link: usize,
    /// The run of that link's `collision` primitives it gave.
    pub collision: Range<usize>,
}

/// What a link name stands for in a robot's geometry (`Robot::part_named`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkPart {
    /// Nothing any query measures: a URDF link that does not move, is off the chain, or gave
    /// no collision primitive to a moving link that has some.
    Nothing,
    /// The whole of `links[i]`.
    Whole(usize),
    /// The collision primitives `primitives` of `links[link]` (the run one URDF link merged
    /// into it gave), not the whole link.
    Primitives {
        /// The moving link, as in `Robot::links`.
        link: usize,
        /// The run of its `collision` primitives.
        primitives: Range<usize>,
    },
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
        chain(&joints, &links, &options)?;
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
            allowed_self_pairs: Vec::new(),
            urdf_links: Vec::new(),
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

    /// What the link called `name` is to the robot: `Some(Some(i))` for `links[i]` (or a URDF
    /// link merged into it), `Some(None)` for a URDF link that does not move or is off the
    /// chain (`urdf_links`), None when the robot has no such link.
    pub fn link_named(&self, name: &str) -> Option<Option<usize>> {
        if let Ok(k) = self.urdf_links.binary_search_by(|(n, _)| n.as_str().cmp(name)) {
            return Some(self.urdf_links[k].1.as_ref().map(|m| m.link));
        }
        self.links.iter().position(|l| l.name == name).map(Some)
    }

    /// The geometry the link called `name` stands for, None when the robot has no such link.
    /// A URDF link merged into a moving link is the run of collision primitives it gave; the
    /// whole link when that run is all of them, or when the moving link has no collision
    /// primitives (its geometry drawn along its segments: no part of it is told apart). A
    /// robot not from a URDF knows its own links, each whole.
    pub fn part_named(&self, name: &str) -> Option<LinkPart> {
        let Ok(k) = self.urdf_links.binary_search_by(|(n, _)| n.as_str().cmp(name)) else {
            return self.links.iter().position(|l| l.name == name).map(LinkPart::Whole);
        };
        let Some(MergedInto { link, collision: primitives }) = self.urdf_links[k].1.clone() else {
            return Some(LinkPart::Nothing);
        };
        let count = self.links[link].collision.len();
        Some(if count == 0 || primitives == (0..count) {
            LinkPart::Whole(link)
        } else if primitives.is_empty() {
            LinkPart::Nothing
        } else {
            LinkPart::Primitives { link, primitives }
        })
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
        let mut robot = Robot::new(self.name.clone(), joints, self.links.clone(), options)?;
        robot.allowed_self_pairs = self.allowed_self_pairs.clone();
        robot.urdf_links = self.urdf_links.clone();
        Ok(robot)
    }

    /// A copy with another inertia measure (validated).
    pub fn with_inertia_measure(&self, measure: InertiaMeasure) -> Result<Robot> {
        if let InertiaMeasure::Sagittal { frame, axis } = measure {
            sagittal(frame, axis, self.dof())?;
        }
        let mut r = self.clone();
        r.inertia_measure = measure;
        Ok(r)
    }
}

/// Slack on position limits for values that sit on a limit up to rounding [rad] or [m].
pub const LIMIT_TOLERANCE: f64 = 1e-9;
