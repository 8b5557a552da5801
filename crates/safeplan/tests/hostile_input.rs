//! Hostile input (issue 16): every case a clear error naming the field, never a crash, a
//! silent wrong answer or gigabytes. Tests are named after the item of the issue they cover.

use std::time::{Duration, Instant};

use safeplan::geometry::tree_budget::shape_balls;
use safeplan::geometry::{
    Environment, Human, HumanRegion, Obstacle, RobotGeometry, Shape, SphereTree, TreeSettings,
};
use safeplan::limits::{MAX_COORDINATE, MAX_OBJECT_SIZE, MAX_TREE_BALLS, MAX_URDF_DEPTH, MAX_URDF_LINKS};
use safeplan::math::{rpy, Pose, IDENTITY};
use safeplan::robot::urdf::{from_urdf, UrdfDefaults};
use safeplan::robot::{Joint, JointKind, JointLimits, Link, Robot, RobotOptions};
use safeplan::{Error, Result};

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIAL}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    let limit = if kind == "revolute" { r#"<limit lower="-1" upper="1" velocity="1"/>"# } else { "" };
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{limit}</joint>"#
    )
}

/// base -(j1, revolute)- l1, plus `extra` elements.
fn urdf(extra: &str) -> String {
    format!(
        r#"<robot name="r">{}{}{}{extra}</robot>"#,
        link("base"),
        link("l1"),
        joint("j1", "revolute", "base", "l1")
    )
}

fn load(xml: &str) -> Result<Robot> {
    from_urdf(
        xml,
        "base",
        "l1",
        UrdfDefaults::default(),
        RobotOptions { gross_joints: 1, ..Default::default() },
    )
}

fn model_field(r: Result<Robot>) -> (String, String) {
    match r {
        Err(Error::Model { field, reason, value }) => (field, format!("{value}: {reason}")),
        other => panic!("expected a model error, got {other:?}"),
    }
}

/// Runs `f` on a thread with a small stack: a recursion over a long input would overflow it.
fn in_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new().stack_size(256 << 10).spawn(f).unwrap().join().unwrap()
}

#[test]
fn item1_a_cycle_of_fixed_joints_is_refused_naming_the_link() {
    let extra = [link("a"), link("b"), joint("fa", "fixed", "l1", "a"), joint("fb", "fixed", "a", "b")]
        .concat()
        + &joint("back", "fixed", "b", "a");
    let (field, why) = model_field(in_small_stack(move || load(&urdf(&extra))));
    assert_eq!(field, "urdf.link[a]");
    assert!(why.contains("'fa'") && why.contains("'back'") && why.contains("one parent"), "{why}");
}

#[test]
fn item1_a_cycle_without_a_second_parent_is_refused_naming_the_joints() {
    let extra =
        [link("a"), link("b"), joint("ab", "fixed", "a", "b"), joint("ba", "fixed", "b", "a")].concat();
    let (field, why) = model_field(load(&urdf(&extra)));
    assert!(field == "urdf.joint[ab]" || field == "urdf.joint[ba]", "{field}");
    assert!(why.contains("cycle") && (why.contains("a -> b -> a") || why.contains("b -> a -> b")), "{why}");
}

#[test]
fn item2_thirty_thousand_fixed_links_are_refused_past_the_link_limit() {
    let mut extra = String::new();
    for i in 0..30_000 {
        extra += &link(&format!("f{i}"));
        extra += &joint(&format!("jf{i}"), "fixed", "l1", &format!("f{i}"));
    }
    let (field, why) = model_field(in_small_stack(move || load(&urdf(&extra))));
    assert_eq!(field, "urdf.links");
    assert!(why.contains("30002 links") && why.contains("MAX_URDF_LINKS"), "{why}");
}

#[test]
fn item2_a_chain_of_fixed_links_at_the_limit_is_merged_without_recursion() {
    let n = MAX_URDF_LINKS - 2;
    let mut extra = String::new();
    for i in 0..n {
        let parent = if i == 0 { "l1".to_string() } else { format!("f{}", i - 1) };
        extra += &link(&format!("f{i}"));
        extra += &joint(&format!("jf{i}"), "fixed", &parent, &format!("f{i}"));
    }
    let robot = in_small_stack(move || load(&urdf(&extra))).unwrap();
    assert_eq!(robot.dof(), 1);
    assert!((robot.links[0].mass - (n + 1) as f64).abs() < 1e-9, "{}", robot.links[0].mass);
}

#[test]
fn item2_elements_nested_past_the_depth_limit_are_refused() {
    let deep = 100_000;
    let extra = "<x>".repeat(deep) + &"</x>".repeat(deep);
    let (field, why) = model_field(in_small_stack(move || load(&urdf(&extra))));
    assert_eq!(field, "urdf.depth");
    assert!(why.contains(&format!("{}", MAX_URDF_DEPTH + 1)) && why.contains("MAX_URDF_DEPTH"), "{why}");
}

fn cube(side: f64) -> Shape {
    Shape::Cuboid { pose: Pose::IDENTITY, half_extents: [0.5 * side; 3] }
}

#[test]
fn item3_eight_levels_on_a_one_metre_box_are_refused_before_building() {
    let start = Instant::now();
    let err =
        Obstacle::from_shapes("box0", &[cube(1.0)], &TreeSettings { levels: 8, ..Default::default() }).err();
    // A bound for a blow-up, not a timing: building the 8^7 leaves takes minutes in a test build.
    assert!(start.elapsed() < Duration::from_secs(5), "{:?}", start.elapsed());
    let Some(Error::Input { field, value, reason }) = err else {
        panic!("expected an input error, got {err:?}")
    };
    assert_eq!((field.as_str(), value.as_str()), ("levels", "8"));
    assert!(
        reason.contains("box0") && reason.contains("2396745 balls") && reason.contains("MiB"),
        "{reason}"
    );
    assert!(reason.contains("MAX_TREE_BALLS"), "{reason}");
}

#[test]
fn item3_seven_levels_on_a_one_metre_box_stay_within_the_caps() {
    assert!(shape_balls(&[cube(1.0)], 7) <= MAX_TREE_BALLS);
}

#[test]
fn item3_the_ball_count_estimate_equals_the_built_hierarchy() {
    let shapes = [
        Shape::Capsule { a: [0.1, 0.2, 0.3], b: [-0.4, 0.5, 0.0], radius: 0.07 },
        Shape::Cuboid {
            pose: Pose::new(rpy(0.3, 0.2, 0.1), [1.0, 0.0, 0.0]),
            half_extents: [0.6, 0.4, 0.02],
        },
        Shape::Sphere { center: [0.0, 0.0, 1.0], radius: 0.2 },
        Shape::Capsule { a: [0.0; 3], b: [3.0, 0.0, 0.0], radius: 0.01 },
    ];
    for levels in 1..=5 {
        let settings = TreeSettings { levels, ..Default::default() };
        for s in &shapes {
            let tree = SphereTree::from_shape(s, &settings).unwrap();
            assert_eq!(shape_balls(std::slice::from_ref(s), levels), tree.nodes().len() as u64, "{s:?}");
        }
        let tree = SphereTree::from_shapes(&shapes, &settings).unwrap();
        assert_eq!(shape_balls(&shapes, levels), tree.nodes().len() as u64, "levels {levels}");
    }
}

#[test]
fn item3_a_robot_whose_links_together_pass_the_cap_is_refused() {
    // One 1 m box per link at 7 levels: each link within the cap, the four together past it.
    let robot = chain(4, vec![cube(1.0)]);
    assert!(shape_balls(&[cube(1.0)], 7) * 4 > MAX_TREE_BALLS);
    let err = RobotGeometry::from_robot(&robot, &TreeSettings { levels: 7, ..Default::default() }).err();
    assert!(matches!(&err, Some(Error::Input { field, .. }) if field == "levels"), "{err:?}");
}

/// A chain of `n` revolute links 0.1 m apart along z, each with `collision`.
fn chain(n: usize, collision: Vec<Shape>) -> Robot {
    let limits =
        JointLimits { lower: -3.0, upper: 3.0, max_velocity: 1.0, max_acceleration: 1.0, max_jerk: 1.0 };
    let joints = (0..n)
        .map(|i| Joint {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            pre: Pose::new(IDENTITY, [0.0, 0.0, 0.1]),
            axis: [0.0, 1.0, 0.0],
            post: Pose::IDENTITY,
            offset: 0.0,
            limits,
        })
        .collect();
    let links = (0..n)
        .map(|i| Link {
            name: format!("l{i}"),
            mass: 1.0,
            com: [0.0; 3],
            inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
            collision: collision.clone(),
        })
        .collect();
    Robot::new("chain", joints, links, RobotOptions::default()).unwrap()
}

#[test]
fn item4_a_four_hundred_link_chain_gets_its_self_pairs_in_quadratic_time() {
    // Links 0.1 m apart, each a capsule of radius 6 cm along it: links two apart overlap,
    // three apart do not.
    let capsule = vec![Shape::Capsule { a: [0.0; 3], b: [0.0, 0.0, 0.1], radius: 0.06 }];
    let apart = |n: usize| (0..n).map(|i| n.saturating_sub(i + 3)).sum::<usize>();
    let small = RobotGeometry::from_robot(&chain(40, capsule.clone()), &TreeSettings::default()).unwrap();
    assert_eq!(small.self_pairs.len(), apart(40));
    let start = Instant::now();
    let big = RobotGeometry::from_robot(&chain(400, capsule), &TreeSettings::default()).unwrap();
    assert!(start.elapsed() < Duration::from_secs(20), "{:?}", start.elapsed());
    assert_eq!(big.self_pairs.len(), apart(400));
}

fn scene_field(r: Result<Obstacle>) -> (String, String) {
    match r {
        Err(Error::Scene { field, value, reason }) => (field, format!("{value}: {reason}")),
        other => panic!("expected a scene error, got {other:?}"),
    }
}

fn obstacle(shape: Shape) -> Result<Obstacle> {
    Obstacle::from_shapes("o", &[shape], &TreeSettings::default())
}

#[test]
fn item5_boxes_of_1e300_and_1e20_metres_are_refused_naming_the_side() {
    for side in [1e300, 1e20, 2.0 * MAX_OBJECT_SIZE] {
        let (field, why) = scene_field(obstacle(cube(side)));
        assert_eq!(field, "o.shapes[0].half_extents.x");
        assert!(why.contains("MAX_OBJECT_SIZE"), "{why}");
    }
    assert!(obstacle(cube(MAX_OBJECT_SIZE)).is_ok());
}

#[test]
fn item5_coordinates_past_a_million_metres_are_refused_naming_the_field() {
    let far = [2.0 * MAX_COORDINATE, 0.0, 0.0];
    let cases = [
        (Shape::Sphere { center: far, radius: 0.1 }, "o.shapes[0].center"),
        (Shape::Capsule { a: [0.0; 3], b: far, radius: 0.1 }, "o.shapes[0].b"),
        (
            Shape::Cuboid { pose: Pose::new(IDENTITY, far), half_extents: [0.1; 3] },
            "o.shapes[0].pose.translation",
        ),
    ];
    for (shape, want) in cases {
        let (field, why) = scene_field(obstacle(shape));
        assert_eq!(field, want);
        assert!(why.contains("MAX_COORDINATE"), "{why}");
    }
}

#[test]
fn item5_radii_and_capsule_lengths_past_a_kilometre_are_refused() {
    let (field, _) = scene_field(obstacle(Shape::Sphere { center: [0.0; 3], radius: 1e6 }));
    assert_eq!(field, "o.shapes[0].radius");
    let long = Shape::Capsule { a: [0.0; 3], b: [0.0, 0.0, 2e3], radius: 0.1 };
    assert_eq!(scene_field(obstacle(long)).0, "o.shapes[0].length");
    let err = SphereTree::from_spheres(vec![([0.0; 3], 1e6)]).unwrap_err();
    assert!(err.to_string().contains("spheres[0].radius"), "{err}");
    let err = TreeSettings { link_radius: 1e4, ..Default::default() }.validate().unwrap_err();
    assert!(err.to_string().contains("link_radius"), "{err}");
}

#[test]
fn item5_a_box_whose_rotation_is_not_a_rotation_is_refused() {
    let stretched = [[1e20, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let (field, _) =
        scene_field(obstacle(Shape::Cuboid { pose: Pose::new(stretched, [0.0; 3]), half_extents: [0.1; 3] }));
    assert_eq!(field, "o.shapes[0].pose.rotation");
}

#[test]
fn item5_a_person_far_away_or_as_big_as_a_city_is_refused() {
    let huge = HumanRegion::from_shapes(
        "torso",
        &[Shape::Sphere { center: [0.0; 3], radius: 1e5 }],
        &TreeSettings::default(),
    );
    assert!(
        matches!(&huge, Err(Error::Scene { field, .. }) if field == "torso.shapes[0].radius"),
        "{huge:?}"
    );
    let torso = HumanRegion::from_shapes(
        "torso",
        &[Shape::Sphere { center: [0.0; 3], radius: 0.2 }],
        &TreeSettings::default(),
    )
    .unwrap();
    let person = Human { name: "p".into(), regions: vec![torso], com: [1e7, 0.0, 0.0], points: Vec::new() };
    let err = Environment::new(Vec::new(), vec![person]).unwrap_err();
    assert!(matches!(&err, Error::Scene { field, .. } if field == "humans.p.com"), "{err:?}");
}

#[test]
fn item5_a_urdf_collision_sphere_of_a_million_metres_is_refused() {
    let xml = urdf("").replace(
        r#"<link name="l1">"#,
        r#"<link name="l1"><collision><geometry><sphere radius="1e6"/></geometry></collision>"#,
    );
    let (field, why) = model_field(load(&xml));
    assert!(field.contains("collision[0]"), "{field}");
    assert!(why.contains("radius") && why.contains("MAX_OBJECT_SIZE"), "{why}");
}

#[test]
fn item6_a_negative_mass_on_a_fixed_child_link_is_refused() {
    let extra = r#"<link name="tool"><inertial><mass value="-5"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>"#
        .to_string()
        + &joint("jt", "fixed", "l1", "tool");
    let (field, why) = model_field(load(&urdf(&extra)));
    assert_eq!(field, "urdf.link[tool].inertial.mass");
    assert!(why.starts_with("-5"), "{why}");
}

#[test]
fn item6_a_negative_definite_inertia_on_a_fixed_child_link_is_refused() {
    let extra = r#"<link name="tool"><inertial><mass value="1"/><inertia ixx="-1" iyy="0.01" izz="0.01"/></inertial></link>"#
        .to_string()
        + &joint("jt", "fixed", "l1", "tool");
    assert_eq!(model_field(load(&urdf(&extra))).0, "urdf.link[tool].inertial.inertia");
}

#[test]
fn item6_duplicate_link_and_joint_names_are_refused() {
    let (field, why) = model_field(load(&urdf(&link("l1"))));
    assert_eq!(field, "urdf.link[l1]");
    assert!(why.contains("second <link>"), "{why}");
    let extra = link("x") + &joint("j1", "fixed", "l1", "x");
    let (field, why) = model_field(load(&urdf(&extra)));
    assert_eq!(field, "urdf.joint[j1]");
    assert!(why.contains("second <joint>"), "{why}");
}

#[test]
fn item6_a_revolute_or_prismatic_joint_without_limit_is_refused() {
    for kind in ["revolute", "prismatic"] {
        let xml =
            urdf("").replace(r#"<limit lower="-1" upper="1" velocity="1"/>"#, "").replace("revolute", kind);
        let (field, why) = model_field(load(&xml));
        assert_eq!(field, "urdf.joint[j1].limit");
        assert!(why.contains("missing") && why.contains(kind) && why.contains("continuous"), "{why}");
    }
}

#[test]
fn item6_a_continuous_joint_without_limit_keeps_unbounded_limits() {
    let xml = urdf("")
        .replace(r#"<limit lower="-1" upper="1" velocity="1"/>"#, "")
        .replace("revolute", "continuous");
    let robot = load(&xml).unwrap();
    let l = robot.joints[0].limits;
    assert_eq!((l.lower, l.upper), (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(l.max_velocity, UrdfDefaults::default().max_velocity);
}

#[test]
fn item6_a_limit_without_lower_and_upper_reads_zero_as_the_spec_says() {
    let xml = urdf("").replace(r#"lower="-1" upper="1" "#, "");
    let l = load(&xml).unwrap().joints[0].limits;
    assert_eq!((l.lower, l.upper, l.max_velocity), (0.0, 0.0, 1.0));
}

#[test]
fn item7_every_limit_is_a_documented_constant_listed_in_the_readme() {
    let source = include_str!("../src/limits.rs");
    let readme = include_str!("../../../README.md");
    let section = readme.split("## Limits").nth(1).unwrap_or("");
    let names: Vec<&str> = source
        .lines()
        .filter_map(|l| l.strip_prefix("pub const "))
        .filter_map(|l| l.split(':').next())
        .collect();
    assert!(names.len() >= 10, "{names:?}");
    for name in names {
        assert!(section.contains(&format!("`{name}`")), "{name} is not in the README's Limits");
        let doc = source.split(&format!("pub const {name}")).next().unwrap_or("");
        let last_doc = doc.lines().rev().take_while(|l| l.starts_with("///")).collect::<Vec<_>>().join(" ");
        assert!(last_doc.contains("ours"), "{name} is not marked ours: {last_doc}");
    }
}

#[test]
fn item2_a_urdf_past_the_node_limit_is_refused() {
    let extra = "<!---->".repeat(safeplan::limits::MAX_URDF_NODES as usize);
    let (field, why) = model_field(load(&urdf(&extra)));
    assert_eq!(field, "urdf");
    assert!(why.contains("MAX_URDF_NODES"), "{why}");
}

#[test]
fn a_subnormal_or_enormous_link_mass_is_refused_naming_the_link() {
    use safeplan::robot::dh::{from_dh, DhConvention, DhRow};
    use safeplan::robot::{JointKind, JointLimits, RobotOptions};
    let row = |mass: f64| DhRow {
        a: 0.3,
        alpha: 0.0,
        d: 0.0,
        theta: 0.0,
        kind: JointKind::Revolute,
        mass,
        com: [0.1, 0.0, 0.0],
        inertia: [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
        limits: JointLimits {
            lower: -1.0,
            upper: 1.0,
            max_velocity: 1.0,
            max_acceleration: 1.0,
            max_jerk: 10.0,
        },
        collision: vec![],
    };
    let options = || RobotOptions { gross_joints: 1, allow_lumped_inertia: true, ..RobotOptions::default() };
    for mass in [5e-324, 1e-12, 1e7, f64::MAX] {
        let err = from_dh("odd mass", DhConvention::Standard, &[row(mass)], options()).err();
        let Some(Error::Model { field, .. }) = err else {
            panic!("mass {mass}: expected a model error, got {err:?}")
        };
        assert!(field.ends_with(".mass"), "{field}");
    }
    assert!(from_dh("one kilo", DhConvention::Standard, &[row(1.0)], options()).is_ok());
}
