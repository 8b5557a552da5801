//! Links allowed to touch an obstacle (`Obstacle::allowed_links`, a MoveIt allowed collision
//! matrix's link-object entries), whole or in part (`Obstacle::allowed_parts`: the primitives a
//! URDF link merged into a moving link gave it): never measured against it, by the branch and
//! bound, below a cap, in batches and by brute force alike (the count is a knob:
//! SAFEPLAN_CONTACT_CASES).

use safeplan::geometry::*;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{rpy, Pose};
use safeplan::robot::{builtin, Robot};

mod common;
use common::Rng;

fn cases() -> usize {
    common::cases("SAFEPLAN_CONTACT_CASES", 400)
}

fn random_shape(rng: &mut Rng) -> Shape {
    let center = rng.point(0.8);
    match rng.below(3) {
        0 => Shape::Sphere { center, radius: rng.uniform(0.02, 0.3) },
        1 => Shape::Cylinder {
            pose: Pose::new(rpy(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), 0.0), center),
            radius: rng.uniform(0.02, 0.2),
            half_height: rng.uniform(0.02, 0.3),
        },
        _ => Shape::Cuboid {
            pose: Pose::new(rpy(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), 0.0), center),
            half_extents: [rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4)],
        },
    }
}

/// A box around the PUMA's wrist centre at home, which several links reach into.
fn wrist_box(robot: &Robot) -> Shape {
    let frames = forward_kinematics(robot, &robot.home).unwrap();
    let center = frames.links[5].translation;
    Shape::Cuboid { pose: Pose::new(rpy(0.0, 0.0, 0.0), center), half_extents: [0.03; 3] }
}

fn distance_with(robot: &Robot, geometry: &RobotGeometry, env: &Environment) -> (Distance, Distance) {
    let frames = forward_kinematics(robot, &robot.home).unwrap();
    let mut scratch = DistanceScratch::new(geometry);
    let links = &frames.links[1..];
    let fast = robot_distance(geometry, links, env, &Excluded::none(), &mut scratch);
    let slow = robot_distance_brute_force(geometry, links, env, &Excluded::none(), &mut scratch);
    (fast, slow)
}

/// Asserts that the query at `q` equals brute force, never reports an allowed link whole, that
/// `robot_distance_below` at `cap` agrees with both, and that a batch of one agrees too; returns
/// the query's answer.
fn agrees_with_brute_force(
    robot: &Robot,
    geometry: &RobotGeometry,
    env: &Environment,
    q: &[f64],
    cap: f64,
    case: usize,
) -> Distance {
    let frames = forward_kinematics(robot, q).unwrap();
    let links = &frames.links[1..];
    let mut scratch = DistanceScratch::new(geometry);
    let none = Excluded::none();
    let fast = robot_distance(geometry, links, env, &none, &mut scratch);
    let slow = robot_distance_brute_force(geometry, links, env, &none, &mut scratch);
    assert_eq!(fast.collision, slow.collision, "case {case}: {fast:?} vs {slow:?}");
    if slow.distance.is_finite() {
        assert!((fast.distance - slow.distance).abs() <= 1e-12, "case {case}: {fast:?} vs {slow:?}");
    } else {
        assert_eq!(fast, Distance::NOTHING, "case {case}");
    }
    if let ObjectRef::Obstacle(o) = fast.object {
        assert!(env.obstacles[o].measured_with(fast.link), "case {case}: {fast:?}");
    }
    let below = robot_distance_below(geometry, links, env, &none, cap, &mut scratch);
    if slow.distance < cap || slow.collision {
        assert_eq!((below.collision, below.distance), (fast.collision, fast.distance), "case {case}");
    } else {
        assert_eq!(below, Distance::NOTHING, "case {case}");
    }
    let batch = distance_batch(robot, geometry, env, &none, q, DistanceQuery::Hierarchical).unwrap();
    assert_eq!(batch, vec![fast], "case {case}");
    fast
}

fn names(robot: &Robot, links: &[usize]) -> Vec<(String, String)> {
    links.iter().map(|&l| ("box".to_string(), robot.links[l].name.clone())).collect()
}

#[test]
fn a_link_allowed_to_touch_a_box_is_not_in_collision_but_another_link_still_is() {
    let robot = builtin::puma560().unwrap();
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    let build = |allowed: &[usize]| {
        let box_ = Obstacle::from_shapes("box", &[wrist_box(&robot)], &settings).unwrap();
        let mut env = Environment::new(vec![box_], vec![]).unwrap();
        env.allow_contacts(&robot, &names(&robot, allowed), "allowed_contacts").unwrap();
        env
    };
    // The links that touch the box, each measured alone (every other link allowed).
    let all: Vec<usize> = (0..robot.dof()).collect();
    let touching: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&l| {
            let others: Vec<usize> = all.iter().copied().filter(|&k| k != l).collect();
            distance_with(&robot, &geometry, &build(&others)).0.collision
        })
        .collect();
    assert!(touching.len() >= 2, "the wrist box touches links {touching:?}");
    let (first, rest) = (touching[0], &touching[1..]);
    let (fast, slow) = distance_with(&robot, &geometry, &build(&[first]));
    assert!(fast.collision && slow.collision);
    assert!(rest.contains(&fast.link) && rest.contains(&slow.link), "{fast:?} {slow:?}");
    let (fast, slow) = distance_with(&robot, &geometry, &build(&touching));
    assert!(!fast.collision && !slow.collision, "{fast:?}");
    assert!(fast.distance > 0.0 && (fast.distance - slow.distance).abs() <= 1e-12);
    assert!(!touching.contains(&fast.link));
    // Every link allowed: nothing is measured.
    assert_eq!(distance_with(&robot, &geometry, &build(&all)).0, Distance::NOTHING);
}

#[test]
fn the_query_equals_brute_force_under_random_masks() {
    let robots = [builtin::planar3().unwrap(), builtin::puma560().unwrap(), builtin::crs_a465().unwrap()];
    let mut rng = Rng(20261220);
    let (mut collisions, mut masked) = (0, 0);
    for case in 0..cases() {
        let robot = &robots[rng.below(robots.len())];
        let settings = TreeSettings { levels: 1 + rng.below(4), ..TreeSettings::default() };
        let geometry = RobotGeometry::from_robot(robot, &settings).unwrap();
        let obstacles = (0..1 + rng.below(4))
            .map(|i| {
                let shapes: Vec<Shape> = (0..1 + rng.below(2)).map(|_| random_shape(&mut rng)).collect();
                Obstacle::from_shapes(format!("o{i}"), &shapes, &settings).unwrap()
            })
            .collect();
        let mut env = Environment::new(obstacles, vec![]).unwrap();
        let mut contacts = Vec::new();
        for o in 0..env.obstacles.len() {
            for l in 0..robot.dof() {
                if rng.below(3) == 0 {
                    contacts.push((format!("o{o}"), robot.links[l].name.clone()));
                }
            }
        }
        env.allow_contacts(robot, &contacts, "allowed_contacts").unwrap();
        masked += usize::from(!contacts.is_empty());
        let q = rng.q(robot);
        let cap = rng.uniform(0.0, 0.3);
        let fast = agrees_with_brute_force(robot, &geometry, &env, &q, cap, case);
        collisions += usize::from(fast.collision);
    }
    eprintln!("{} random masked scenes agree with brute force ({collisions} in collision)", cases());
    assert!(collisions > 0 && collisions < cases() && masked > cases() / 2, "{collisions} {masked}");
}

#[test]
fn an_unknown_obstacle_or_link_is_an_error_naming_the_pair() {
    let robot = builtin::puma560().unwrap();
    let settings = TreeSettings::default();
    let box_ = Obstacle::from_shapes("box", &[wrist_box(&robot)], &settings).unwrap();
    let mut env = Environment::new(vec![box_], vec![]).unwrap();
    let pair = |o: &str, l: &str| vec![(o.to_string(), l.to_string())];
    let e = env.allow_contacts(&robot, &pair("crate", "link1"), "acm").unwrap_err().to_string();
    assert!(e.contains("acm[0]") && e.contains("(crate, link1)") && e.contains("no obstacle"), "{e}");
    let e = env.allow_contacts(&robot, &pair("box", "gripper"), "acm").unwrap_err().to_string();
    assert!(e.contains("(box, gripper)") && e.contains("no link 'gripper'"), "{e}");
    assert!(env.obstacles[0].allowed_links.is_empty());
    env.allow_contacts(&robot, &pair("box", "link6"), "acm").unwrap();
    assert_eq!(env.allowed_contacts(), pair("box", "link6"));
}

#[test]
fn a_link_mask_holds_links_past_the_first_word() {
    let mut mask = LinkMask::default();
    assert!(mask.is_empty() && !mask.contains(0) && !mask.contains(200));
    for l in [3, 64, 130] {
        mask.insert(l);
    }
    assert_eq!(mask.links().collect::<Vec<_>>(), vec![3, 64, 130]);
    assert!(!mask.contains(65) && !mask.contains(1000));
}

/// base -(j1, revolute)- l1 -(fixed)- hand, and a finger on a prismatic joint off the chain.
const URDF: &str = r#"<robot name="r">
  <link name="base"/><link name="l1"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="hand"/><link name="finger"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="l1"/><child link="hand"/><origin xyz="0 0 0.1"/></joint>
  <joint name="slide" type="prismatic"><parent link="hand"/><child link="finger"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" velocity="1"/></joint>
</robot>"#;

#[test]
fn a_urdf_link_merged_into_a_moving_link_stands_for_it() {
    use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
    use safeplan::robot::RobotOptions;
    let options = RobotOptions { gross_joints: 1, ..Default::default() };
    let robot = from_urdf(URDF, "base", "hand", UrdfDefaults::default(), options).unwrap();
    assert_eq!(robot.link_names(), vec!["l1"]);
    assert_eq!(robot.link_named("l1"), Some(Some(0)));
    assert_eq!(robot.link_named("hand"), Some(Some(0)));
    // The base does not move and the finger is off the chain: known, but nothing to skip.
    assert_eq!(robot.link_named("base"), Some(None));
    assert_eq!(robot.link_named("finger"), Some(None));
    assert_eq!(robot.link_named("palm"), None);
    // A robot not from a URDF knows its own link names only.
    let puma = builtin::puma560().unwrap();
    assert_eq!(puma.link_named("link3"), Some(Some(2)));
    assert_eq!(puma.link_named("hand"), None);
}

/// base -(j1)- l1 (a box) -(fixed)- hand (a ball at the end of l1) -(j2)- l2 (a capsule)
/// -(fixed)- flange (no collision) -(fixed)- tool (a box).
const MERGED: &str = r#"<robot name="m">
  <link name="base"><collision><geometry><box size="0.3 0.3 0.1"/></geometry></collision></link>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision></link>
  <link name="hand"><collision><geometry><sphere radius="0.06"/></geometry></collision></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision></link>
  <link name="flange"/>
  <link name="tool"><collision><geometry><box size="0.05 0.08 0.02"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="f1" type="fixed"><parent link="l1"/><child link="hand"/><origin xyz="0.4 0 0"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="f2" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0.3 0 0"/></joint>
  <joint name="f3" type="fixed"><parent link="flange"/><child link="tool"/><origin xyz="0.02 0 0"/></joint>
</robot>"#;

fn merged() -> Robot {
    use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
    use safeplan::robot::RobotOptions;
    let options = RobotOptions { gross_joints: 2, ..Default::default() };
    from_urdf(MERGED, "base", "tool", UrdfDefaults::default(), options).unwrap()
}

#[test]
fn a_merged_urdf_link_stands_for_the_primitives_it_gave() {
    use safeplan::robot::LinkPart;
    let robot = merged();
    assert_eq!(robot.link_names(), vec!["l1", "l2"]);
    let part = |link, primitives| Some(LinkPart::Primitives { link, primitives });
    assert_eq!(robot.part_named("l1"), part(0, 0..1));
    assert_eq!(robot.part_named("hand"), part(0, 1..2));
    assert_eq!(robot.part_named("tool"), part(1, 1..2));
    // The flange gave nothing; the base does not move.
    assert_eq!(robot.part_named("flange"), Some(LinkPart::Nothing));
    assert_eq!(robot.part_named("base"), Some(LinkPart::Nothing));
    assert_eq!(robot.part_named("palm"), None);
    // A robot not from a URDF, or a link whose geometry is drawn along it: the whole link.
    assert_eq!(builtin::puma560().unwrap().part_named("link3"), Some(LinkPart::Whole(2)));
    let bare = {
        use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
        let options = safeplan::robot::RobotOptions { gross_joints: 1, ..Default::default() };
        from_urdf(URDF, "base", "hand", UrdfDefaults::default(), options).unwrap()
    };
    assert_eq!(bare.part_named("hand"), Some(LinkPart::Whole(0)));
}

#[test]
fn allowing_the_hand_leaves_the_link_it_is_merged_into_measured() {
    let robot = merged();
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    let frames = forward_kinematics(&robot, &robot.home).unwrap();
    // A slab through the hand's ball and the end of l1's box (l1 is [0, 0.4] along x).
    let hand = frames.links[1].transform_point([0.4, 0.0, 0.0]);
    let slab = Shape::Cuboid { pose: Pose::new(rpy(0.0, 0.0, 0.0), hand), half_extents: [0.04, 0.2, 0.005] };
    let build = |links: &[&str]| {
        let mut env = Environment::new(
            vec![Obstacle::from_shapes("box", std::slice::from_ref(&slab), &settings).unwrap()],
            vec![],
        )
        .unwrap();
        let contacts: Vec<(String, String)> =
            links.iter().map(|l| ("box".to_string(), l.to_string())).collect();
        env.allow_contacts(&robot, &contacts, "allowed_contacts").unwrap();
        env
    };
    // l2 starts at the hand too: allowed throughout, so that l1 and the hand are what touch.
    let env = build(&["l2", "tool", "hand"]);
    assert!(env.obstacles[0].allowed_links.contains(1), "l2 and its tool: all of link 1");
    assert_eq!(env.obstacles[0].allowed_parts, vec![AllowedPart { link: 0, primitives: vec![1] }]);
    assert_eq!(env.allowed_contacts().len(), 3);
    let (fast, slow) = distance_with(&robot, &geometry, &env);
    assert!(fast.collision && slow.collision && fast.link == 0, "l1's own box: {fast:?}");
    // The box is l1's only other primitive: both allowed, the whole link is.
    let env = build(&["l2", "tool", "hand", "l1"]);
    assert!(env.obstacles[0].allowed_links.contains(0) && env.obstacles[0].allowed_parts.is_empty());
    assert_eq!(distance_with(&robot, &geometry, &env).0, Distance::NOTHING);
    // Without the hand, its ball touches the slab again.
    let env = build(&["l2", "tool", "l1"]);
    let (fast, slow) = distance_with(&robot, &geometry, &env);
    assert!(fast.collision && slow.collision && fast.link == 0, "{fast:?}");
}

#[test]
fn the_query_equals_brute_force_under_random_masks_of_merged_links() {
    let robot = merged();
    let names = ["base", "l1", "hand", "l2", "flange", "tool"];
    let mut rng = Rng(20261221);
    let (mut collisions, mut parts) = (0, 0);
    for case in 0..cases() {
        let settings = TreeSettings { levels: 1 + rng.below(4), ..TreeSettings::default() };
        let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
        let obstacles = (0..1 + rng.below(3))
            .map(|i| {
                let name = format!("o{i}");
                if rng.below(4) == 0 {
                    // Explicit balls: no primitive to measure exactly.
                    let balls =
                        (0..1 + rng.below(6)).map(|_| (rng.point(0.6), rng.uniform(0.02, 0.2))).collect();
                    return Obstacle::from_tree(name, SphereTree::from_spheres(balls).unwrap());
                }
                let shapes: Vec<Shape> = (0..1 + rng.below(2)).map(|_| random_shape(&mut rng)).collect();
                Obstacle::from_shapes(name, &shapes, &settings).unwrap()
            })
            .collect();
        let mut env = Environment::new(obstacles, vec![]).unwrap();
        let mut contacts = Vec::new();
        for o in 0..env.obstacles.len() {
            for n in names {
                if rng.below(3) == 0 {
                    contacts.push((format!("o{o}"), n.to_string()));
                }
            }
        }
        env.allow_contacts(&robot, &contacts, "allowed_contacts").unwrap();
        parts += env.obstacles.iter().map(|o| o.allowed_parts.len()).sum::<usize>();
        let q = rng.q(&robot);
        let cap = rng.uniform(0.0, 0.3);
        let fast = agrees_with_brute_force(&robot, &geometry, &env, &q, cap, case);
        collisions += usize::from(fast.collision);
    }
    eprintln!(
        "{} random scenes of merged links agree with brute force ({collisions} in collision, {parts} parts)",
        cases()
    );
    assert!(collisions > 0 && collisions < cases() && parts > cases() / 2, "{collisions} {parts}");
}

#[test]
fn explicit_balls_replacing_a_link_are_measured_whole_against_a_part() {
    let robot = merged();
    let frames = forward_kinematics(&robot, &robot.home).unwrap();
    // l1 as three explicit balls along it, l2 without geometry.
    let balls = vec![([0.1, 0.0, 0.0], 0.05), ([0.25, 0.0, 0.0], 0.05), ([0.4, 0.0, 0.0], 0.06)];
    let geometry = RobotGeometry::from_link_spheres(&robot, vec![balls, vec![]]).unwrap();
    let hand = frames.links[1].transform_point([0.4, 0.0, 0.0]);
    let ball = Shape::Sphere { center: hand, radius: 0.02 };
    let settings = TreeSettings::default();
    let mut env =
        Environment::new(vec![Obstacle::from_shapes("box", &[ball], &settings).unwrap()], vec![]).unwrap();
    env.allow_contacts(&robot, &[("box".to_string(), "hand".to_string())], "acm").unwrap();
    let (fast, slow) = distance_with(&robot, &geometry, &env);
    assert!(fast.collision && slow.collision, "no ball is told to be the hand's: {fast:?}");
}
