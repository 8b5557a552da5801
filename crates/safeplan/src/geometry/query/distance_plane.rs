//! Distance from the robot to its support plane: the floor or table top the base stands on,
//! an exact half-space `z <= height` of the base frame (not a covering by balls). A ball's
//! distance to it is its centre's height above the plane less its radius.

use crate::error::{Error, Result};
use crate::geometry::build::sphere_tree::SphereTree;
use crate::geometry::layout::robot_geometry::RobotGeometry;
use crate::kinematics::{forward_kinematics_into, Frames};
use crate::math::Pose;
use crate::robot::joint::JointKind;
use crate::robot::model::Robot;

/// Ours: a joint axis within this of the base z axis counts as vertical (a unit vector's
/// components, far below any modelling tolerance).
const VERTICAL_TOLERANCE: f64 = 1e-9;

/// The support plane of a robot: the half-space below `height`, and the links checked against
/// it (`checked_links`).
#[derive(Debug, Clone, PartialEq)]
pub struct SupportPlane {
    /// Height of the plane's top in the base frame [m].
    pub height: f64,
    /// Links checked against it: every link with geometry but those whose height no joint can
    /// change (moved only by revolute joints about vertical axes, such as a turntable first
    /// link standing on the plane by construction): they touch it always or never.
    pub checked_links: Vec<usize>,
}

impl SupportPlane {
    /// The plane at `height` [m] under `robot`, with its checked links.
    pub fn new(height: f64, robot: &Robot, geometry: &RobotGeometry) -> Result<SupportPlane> {
        if !(height.is_finite() && height.abs() <= crate::limits::MAX_COORDINATE) {
            return Err(Error::input("floor.z", height, "must be finite, within MAX_COORDINATE [m]"));
        }
        let fixed = links_of_fixed_height(robot);
        let checked_links =
            (0..geometry.links.len()).filter(|&i| geometry.links[i].is_some() && !fixed[i]).collect();
        Ok(SupportPlane { height, checked_links })
    }
}

/// Per link, whether its height is the same at every configuration: every joint up to it is
/// revolute about an axis along base z at home, so (inductively) about base z everywhere, and
/// a rotation about a vertical axis keeps every point's height.
fn links_of_fixed_height(robot: &Robot) -> Vec<bool> {
    let mut frames = Frames::new(robot);
    forward_kinematics_into(robot, &robot.home, &mut frames);
    let mut fixed = true;
    robot
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let frame = frames.links[k].compose(&j.pre);
            let axis = crate::math::mat_vec(&frame.rotation, j.axis);
            let vertical = axis[0].abs() < VERTICAL_TOLERANCE && axis[1].abs() < VERTICAL_TOLERANCE;
            fixed = fixed && j.kind == JointKind::Revolute && vertical;
            fixed
        })
        .collect()
}

/// The signed distance from the checked links posed at `link_poses` (`&frames.links[1..]`) to
/// `plane` [m]: negative when a finest ball reaches below it; `f64::INFINITY` with no link
/// checked. `link` is the closest link.
pub fn plane_distance(geometry: &RobotGeometry, link_poses: &[Pose], plane: &SupportPlane) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for &i in &plane.checked_links {
        if let Some(tree) = &geometry.links[i] {
            let d = descend(tree, 0, &link_poses[i], plane.height, best.0);
            if d < best.0 {
                best = (d, i);
            }
        }
    }
    best
}

/// The least height above the plane of node `n`'s leaves, less their radii, when below
/// `best`: every leaf lies inside its ancestors' balls, so a node no lower than `best` is
/// skipped whole.
fn descend(tree: &SphereTree, n: usize, pose: &Pose, height: f64, mut best: f64) -> f64 {
    let node = &tree.nodes()[n];
    let bound = pose.transform_point(node.center)[2] - node.radius - height;
    if bound >= best {
        return best;
    }
    if node.is_leaf() {
        return bound;
    }
    for c in node.children() {
        best = best.min(descend(tree, c, pose, height, best));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::build::tree_settings::TreeSettings;

    #[test]
    fn the_plane_distance_is_the_lowest_finest_ball_by_brute_force() {
        let robot = crate::robot::builtin::crs_a465().expect("built-in");
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).expect("geometry");
        let plane = SupportPlane::new(-0.2, &robot, &geometry).expect("a plane");
        // Joint 1 turns about base z: link 0 stands on the plane by construction.
        assert_eq!(plane.checked_links, vec![1, 2, 3, 4, 5]);
        let mut frames = Frames::new(&robot);
        for q in [[0.0; 6], [0.3, 1.2, 1.5, 0.0, 1.0, 0.0], [-1.0, -1.4, -1.7, 0.5, -1.2, 0.3]] {
            forward_kinematics_into(&robot, &q, &mut frames);
            let poses = &frames.links[1..];
            let brute = plane
                .checked_links
                .iter()
                .flat_map(|&i| {
                    let t = geometry.links[i].as_ref().expect("geometry");
                    t.leaves().map(move |l| poses[i].transform_point(l.center)[2] - l.radius + 0.2)
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(plane_distance(&geometry, poses, &plane).0, brute);
        }
    }

    #[test]
    fn every_link_of_the_planar_arm_keeps_its_height() {
        let robot = crate::robot::builtin::planar3().expect("built-in");
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).expect("geometry");
        assert!(SupportPlane::new(0.0, &robot, &geometry).expect("a plane").checked_links.is_empty());
        assert!(SupportPlane::new(f64::NAN, &robot, &geometry).is_err());
    }
}
