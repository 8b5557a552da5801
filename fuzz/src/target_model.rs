//! The model builders: a DH table, or a generated URDF tree of fixed and movable joints, from
//! numbers that are usually sensible and now and then odd. A model that validates must give
//! finite kinematics and mass properties everywhere within its limits.

use safeplan::geometry::{RobotGeometry, Shape, TreeSettings};
use safeplan::inertia::mass_properties;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::Pose;
use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
use safeplan::robot::{InertiaMeasure, JointKind, JointLimits, Robot, RobotOptions};

use super::input::Input;
use super::known_issues;
use super::scene;

/// Builds a model from a DH table or a generated URDF and checks what it computes.
pub fn model_builder(data: &[u8]) {
    let mut input = Input::new(data);
    let built = if input.one_in(2) { dh_model(&mut input) } else { urdf_model(&mut input) };
    let Some(robot) = built else { return };
    if super::input::verbose() {
        eprintln!("{robot:#?}");
    }
    let q = scene::configuration(&mut input, &robot);
    let frames = forward_kinematics(&robot, &q).expect("q is within the limits");
    let mp = mass_properties(&robot, &frames);
    // The engine refuses coordinates past 1e6 m (MAX_COORDINATE) in every model; masses have
    // no cap, so the model's products must stay finite where they are at most 1e6 kg too.
    if all_moderate(&robot) {
        assert!(frames.tool.translation.iter().all(|v| v.is_finite()), "{q:?}: {:?}", frames.tool);
        assert!(mp.mass.is_finite() && mp.com.iter().all(|v| v.is_finite()), "{q:?}: {mp:?}");
    }
    let _ = RobotGeometry::from_robot(&robot, &TreeSettings { levels: 2, ..TreeSettings::default() });
}

/// Whether every link's mass is within the engine's limits. No guard is needed any more: the
/// engine refuses a tool, a joint transform, a prismatic offset or a CoM past MAX_COORDINATE,
/// and a mass outside [MIN_LINK_MASS, MAX_LINK_MASS] (issue 16; fuzz_findings.rs); a model that
/// validates must give finite results, so this asserts it.
fn all_moderate(robot: &Robot) -> bool {
    let within =
        |m: f64| m == 0.0 || (safeplan::limits::MIN_LINK_MASS..=safeplan::limits::MAX_LINK_MASS).contains(&m);
    assert!(robot.links.iter().all(|l| within(l.mass)), "a link mass past the limits was accepted");
    true
}

fn limits(input: &mut Input) -> JointLimits {
    let lower = input.number(-4.0, 0.0);
    JointLimits {
        lower,
        upper: input.number(0.0, 4.0),
        max_velocity: input.number(0.0, 5.0),
        max_acceleration: input.number(0.0, 20.0),
        max_jerk: input.number(0.0, 200.0),
    }
}

fn dh_row(input: &mut Input) -> DhRow {
    let m = input.number(0.0, 10.0);
    let d = input.number(0.0, 0.1);
    DhRow {
        a: input.number(-1.0, 1.0),
        alpha: input.number(-3.2, 3.2),
        d: input.number(-1.0, 1.0),
        theta: input.number(-3.2, 3.2),
        kind: if input.one_in(5) { JointKind::Prismatic } else { JointKind::Revolute },
        mass: m,
        com: input.point(-0.5, 0.5),
        inertia: [[d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, input.number(0.0, 0.1)]],
        limits: limits(input),
        collision: (0..input.below(3)).map(|_| scene::shape(input, 0.5, 0.2)).collect(),
    }
}

fn options(input: &mut Input, dof: usize) -> RobotOptions {
    let inertia_measure = if input.one_in(2) {
        InertiaMeasure::MaxEigenvalue
    } else {
        InertiaMeasure::Sagittal { frame: input.below(dof + 2), axis: input.point(-1.0, 1.0) }
    };
    RobotOptions {
        inertia_measure,
        gross_joints: input.below(dof + 2),
        tool: Pose::from_translation(input.point(-0.3, 0.3)),
        home: if input.one_in(3) {
            Some((0..input.below(dof + 2)).map(|_| input.number(-1.0, 1.0)).collect())
        } else {
            None
        },
        allow_massless: input.one_in(2),
        allow_lumped_inertia: input.one_in(2),
    }
}

fn dh_model(input: &mut Input) -> Option<Robot> {
    let convention = if input.one_in(2) { DhConvention::Standard } else { DhConvention::Modified };
    let rows: Vec<DhRow> = (0..input.below(8)).map(|_| dh_row(input)).collect();
    let options = options(input, rows.len());
    from_dh("fuzz", convention, &rows, options).ok()
}

/// A URDF of up to 12 links l0..; each joint names a parent and child by index (so trees,
/// repeated children, dangling names and cycles all occur), a type and numbers.
fn urdf_model(input: &mut Input) -> Option<Robot> {
    let links = 2 + input.below(11);
    let mut xml = String::from("<robot name=\"fuzz\">\n");
    for i in 0..links {
        xml += &urdf_link(input, i);
    }
    for k in 0..input.below(14) {
        xml += &urdf_joint(input, k, links);
    }
    xml += "</robot>\n";
    if known_issues::urdf_is_known_crash(&xml) {
        return None;
    }
    let (base, tip) = (format!("l{}", input.below(links)), format!("l{}", input.below(links)));
    let options = options(input, links);
    from_urdf(&xml, &base, &tip, UrdfDefaults::default(), options).ok()
}

fn urdf_link(input: &mut Input, i: usize) -> String {
    let mut s = format!("  <link name=\"l{i}\">\n");
    if !input.one_in(4) {
        let [x, y, z] = input.point(-0.3, 0.3);
        let (m, d) = (input.number(0.0, 5.0), input.number(0.0, 0.1));
        s += &format!(
            "    <inertial><origin xyz=\"{x} {y} {z}\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"{d}\" iyy=\"{d}\" izz=\"{d}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n"
        );
    }
    for _ in 0..input.below(3) {
        s += &urdf_collision(input);
    }
    s + "  </link>\n"
}

fn urdf_collision(input: &mut Input) -> String {
    let geometry = match scene::shape(input, 0.3, 0.2) {
        Shape::Sphere { radius, .. } => format!("<sphere radius=\"{radius}\"/>"),
        Shape::Capsule { radius, a, .. } => format!("<cylinder radius=\"{radius}\" length=\"{}\"/>", a[0]),
        Shape::Cuboid { half_extents: [x, y, z], .. } => format!("<box size=\"{x} {y} {z}\"/>"),
        Shape::Cylinder { radius, half_height, .. } => {
            format!("<cylinder radius=\"{radius}\" length=\"{}\"/>", 2.0 * half_height)
        }
    };
    let [x, y, z] = input.point(-0.3, 0.3);
    format!("    <collision><origin xyz=\"{x} {y} {z}\"/><geometry>{geometry}</geometry></collision>\n")
}

fn urdf_joint(input: &mut Input, k: usize, links: usize) -> String {
    let kind = ["fixed", "revolute", "continuous", "prismatic", "fixed", "planar"][input.below(6)];
    let (parent, child) = (input.below(links), input.below(links));
    let [x, y, z] = input.point(-0.5, 0.5);
    let [r, p, w] = input.point(-3.2, 3.2);
    let [ax, ay, az] = input.point(-1.0, 1.0);
    let mut s = format!(
        "  <joint name=\"j{k}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{child}\"/>\
         <origin xyz=\"{x} {y} {z}\" rpy=\"{r} {p} {w}\"/><axis xyz=\"{ax} {ay} {az}\"/>"
    );
    if !input.one_in(5) {
        let (lo, hi, v) = (input.number(-3.2, 0.0), input.number(0.0, 3.2), input.number(0.0, 3.0));
        s += &format!("<limit lower=\"{lo}\" upper=\"{hi}\" velocity=\"{v}\"/>");
    }
    s + "</joint>\n"
}
