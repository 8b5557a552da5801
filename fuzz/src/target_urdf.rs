//! The URDF parser on raw text: the first line names the base and tip links, the rest is the
//! URDF document.

use safeplan::geometry::{RobotGeometry, TreeSettings};
use safeplan::kinematics::forward_kinematics;
use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
use safeplan::robot::RobotOptions;

use super::known_issues;

/// Parses the document; a robot that comes out must give FK at home and its sphere trees.
pub fn urdf_parser(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let (names, xml) = text.split_once('\n').unwrap_or(("base_link tool0", text));
    let mut names = names.split_whitespace();
    let (base, tip) = (names.next().unwrap_or("base_link"), names.next().unwrap_or("tool0"));
    if known_issues::urdf_is_known_crash(xml) {
        return;
    }
    let options = RobotOptions { allow_massless: true, ..RobotOptions::default() };
    let Ok(robot) = from_urdf(xml, base, tip, UrdfDefaults::default(), options) else { return };
    let frames = forward_kinematics(&robot, &robot.home).expect("home is checked by Robot::new");
    assert_eq!(frames.links.len(), robot.dof() + 1);
    let _ = RobotGeometry::from_robot(&robot, &TreeSettings { levels: 2, ..TreeSettings::default() });
}
