//! Shapes, people, environments and configurations decoded from the fuzzer's bytes.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use safeplan::geometry::{Environment, Human, HumanRegion, Obstacle, RobotGeometry, Shape, TreeSettings};
use safeplan::math::{rpy, Pose};
use safeplan::robot::{builtin, Robot};

use super::input::Input;
use super::known_issues;

/// A robot and its sphere trees, shared as `Problem` holds them.
pub type Arm = (Arc<Robot>, Arc<RobotGeometry>);

/// Ours: the link radii a case picks from, so that robot trees can be cached.
const LINK_RADII: [f64; 4] = [0.02, 0.05, 0.08, 0.1];

/// A sphere, capsule or box with coordinates in `[-half, half]` and sizes up to `size` [m]
/// (now and then an odd number: see `Input::number`).
pub fn shape(input: &mut Input, half: f64, size: f64) -> Shape {
    let shape = decode_shape(input, half, size);
    if super::input::verbose() {
        eprintln!("{shape:?}");
    }
    shape
}

fn decode_shape(input: &mut Input, half: f64, size: f64) -> Shape {
    let center = input.point(-half, half);
    match input.below(3) {
        0 => Shape::Sphere { center, radius: input.number(0.0, size) },
        1 => Shape::Capsule { a: center, b: input.point(-half, half), radius: input.number(0.0, size) },
        _ => Shape::Cuboid {
            pose: Pose::new(
                rpy(input.range(-4.0, 4.0), input.range(-4.0, 4.0), input.range(-4.0, 4.0)),
                center,
            ),
            half_extents: input.point(0.0, size),
        },
    }
}

/// Tree settings with `levels` in 1..=`max_levels`.
pub fn tree_settings(input: &mut Input, max_levels: usize) -> TreeSettings {
    TreeSettings {
        levels: 1 + input.below(max_levels),
        link_radius: LINK_RADII[input.below(LINK_RADII.len())],
    }
}

/// A built-in arm (of the first `choices` of planar3, puma560, crs_a465) and its sphere trees
/// under `settings`, built once per process and then cached: building them is deterministic,
/// and rebuilding them would take most of a case's time.
pub fn robot_with_geometry(input: &mut Input, choices: usize, settings: &TreeSettings) -> Rc<Arm> {
    type Cache = HashMap<(usize, usize, u64), Rc<Arm>>;
    thread_local!(static CACHE: RefCell<Cache> = RefCell::new(HashMap::new()));
    let index = input.below(choices.min(3));
    let key = (index, settings.levels, settings.link_radius.to_bits());
    CACHE.with(|cache| {
        let mut cache = cache.borrow_mut();
        let entry = cache.entry(key).or_insert_with(|| {
            let make = [builtin::planar3, builtin::puma560, builtin::crs_a465][index];
            let robot = make().expect("the built-in models are valid");
            let geometry = RobotGeometry::from_robot(&robot, settings).expect("valid settings");
            Rc::new((Arc::new(robot), Arc::new(geometry)))
        });
        Rc::clone(entry)
    })
}

/// `tests/data/merged_arm.urdf` (moving links with URDF links merged into them) and its sphere
/// trees under `settings`, cached as `robot_with_geometry`'s.
pub fn merged_arm_with_geometry(settings: &TreeSettings) -> Rc<Arm> {
    use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
    use safeplan::robot::RobotOptions;
    type Cache = HashMap<(usize, u64), Rc<Arm>>;
    thread_local!(static CACHE: RefCell<Cache> = RefCell::new(HashMap::new()));
    let key = (settings.levels, settings.link_radius.to_bits());
    CACHE.with(|cache| {
        let mut cache = cache.borrow_mut();
        let entry = cache.entry(key).or_insert_with(|| {
            let urdf = include_str!("../../tests/data/merged_arm.urdf");
            let options = RobotOptions { gross_joints: 3, ..Default::default() };
            let robot =
                from_urdf(urdf, "base", "hand", UrdfDefaults::default(), options).expect("a valid URDF");
            let geometry = RobotGeometry::from_robot(&robot, settings).expect("valid settings");
            Rc::new((Arc::new(robot), Arc::new(geometry)))
        });
        Rc::clone(entry)
    })
}

/// Now and then (one case in two) some (obstacle, link) pairs allowed to touch, each one time
/// in three, the names a URDF robot's `<link>`s (merged ones stand for part of a moving link)
/// or the robot's links.
pub fn allow_contacts(input: &mut Input, env: &mut Environment, robot: &Robot) {
    if input.one_in(2) {
        return;
    }
    let names: Vec<String> = if robot.urdf_links.is_empty() {
        robot.links.iter().map(|l| l.name.clone()).collect()
    } else {
        robot.urdf_links.iter().map(|(n, _)| n.clone()).collect()
    };
    let mut contacts = Vec::new();
    for o in &env.obstacles {
        for n in &names {
            if input.one_in(3) {
                contacts.push((o.name.clone(), n.clone()));
            }
        }
    }
    env.allow_contacts(robot, &contacts, "allowed_contacts").expect("names of the scene and the robot");
}

/// A configuration within the robot's limits (continuous joints within one turn either way).
pub fn configuration(input: &mut Input, robot: &Robot) -> Vec<f64> {
    let turn = std::f64::consts::TAU;
    robot.joints.iter().map(|j| input.range(j.limits.lower.max(-turn), j.limits.upper.min(turn))).collect()
}

/// Up to two obstacles of one or two shapes and one person of two regions, within 1.5 m of the
/// base (bigger scenes make brute force, the reference, slow).
/// Shapes the engine refuses are left out, so the scene is always valid.
pub fn environment(input: &mut Input, settings: &TreeSettings) -> Environment {
    let obstacles = (0..input.below(3))
        .filter_map(|i| {
            let shapes: Vec<Shape> = (0..1 + input.below(2)).map(|_| shape(input, 1.5, 0.4)).collect();
            if shapes.iter().any(known_issues::shape_is_past_limits) {
                return None;
            }
            Obstacle::from_shapes(format!("o{i}"), &shapes, settings).ok()
        })
        .collect();
    let humans = (0..input.below(2)).map(|i| human(input, i, settings)).collect();
    Environment::new(obstacles, humans).unwrap_or_default()
}

fn human(input: &mut Input, i: usize, settings: &TreeSettings) -> Human {
    let regions = ["torso", "right_hand"]
        .iter()
        .filter_map(|r| {
            let s = shape(input, 1.5, 0.3);
            if known_issues::shape_is_past_limits(&s) {
                return None;
            }
            HumanRegion::from_shapes(*r, &[s], settings).ok()
        })
        .collect();
    Human { name: format!("h{i}"), regions, com: input.point(-1.5, 1.5), points: Vec::new() }
}
