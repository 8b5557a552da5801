//! Distance queries: the branch and bound over sphere hierarchies equals brute force over the
//! finest balls, on seeded random scenes (the count is a knob: SAFEPLAN_DISTANCE_CASES).

use safeplan::geometry::*;
use safeplan::kinematics::forward_kinematics;
use safeplan::math::{rpy, Pose, Vec3};
use safeplan::robot::{builtin, Robot};

mod common;
use common::Rng;

fn cases() -> usize {
    common::cases("SAFEPLAN_DISTANCE_CASES", 1000)
}

fn random_shape(rng: &mut Rng) -> Shape {
    let center = rng.point(1.0);
    match rng.below(3) {
        0 => Shape::Sphere { center, radius: rng.uniform(0.02, 0.3) },
        1 => Shape::Capsule {
            a: center,
            b: safeplan::math::add(center, rng.point(0.4)),
            radius: rng.uniform(0.02, 0.15),
        },
        _ => Shape::Cuboid {
            pose: Pose::new(
                rpy(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)),
                center,
            ),
            half_extents: [rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4)],
        },
    }
}

fn random_human(rng: &mut Rng, name: &str, settings: &TreeSettings) -> Human {
    let regions = ["head", "torso", "right_hand", "left_hand"]
        .iter()
        .map(|r| HumanRegion::from_shapes(*r, &[random_shape(rng)], settings).unwrap())
        .collect();
    Human { name: name.into(), regions, com: [0.0; 3], points: Vec::new() }
}

fn random_q(rng: &mut Rng, robot: &Robot) -> Vec<f64> {
    robot.joints.iter().map(|j| rng.uniform(j.limits.lower, j.limits.upper)).collect()
}

struct Case {
    robot: Robot,
    geometry: RobotGeometry,
    env: Environment,
    excluded: Excluded,
    q: Vec<f64>,
}

fn random_case(rng: &mut Rng, robots: &[Robot]) -> Case {
    let settings = TreeSettings { levels: 1 + rng.below(5), ..TreeSettings::default() };
    let robot = robots[rng.below(robots.len())].clone();
    let generated = RobotGeometry::from_robot(&robot, &settings).unwrap();
    // Generated link hierarchies (their finest balls on lines), or explicit balls scattered
    // around them (no lines: the rows and tree walks), as spherized URDFs give them.
    let geometry =
        if rng.below(3) == 0 { scattered_link_spheres(rng, &robot, &generated) } else { generated };
    // One or two primitives per obstacle: a merged hierarchy, one leaf grid per primitive;
    // now and then explicit balls (no grid: the tree walks).
    let obstacles = (0..rng.below(4))
        .map(|i| {
            if rng.below(4) == 0 {
                let spheres =
                    (0..1 + rng.below(12)).map(|_| (rng.point(1.0), rng.uniform(0.02, 0.2))).collect();
                return Obstacle::from_tree(format!("o{i}"), SphereTree::from_spheres(spheres).unwrap());
            }
            let shapes: Vec<Shape> = (0..1 + rng.below(2)).map(|_| random_shape(rng)).collect();
            Obstacle::from_shapes(format!("o{i}"), &shapes, &settings).unwrap()
        })
        .collect();
    let humans: Vec<Human> =
        (0..rng.below(3)).map(|i| random_human(rng, &format!("h{i}"), &settings)).collect();
    let excluded = if !humans.is_empty() && rng.below(2) == 0 {
        Excluded::region(0, "right_hand")
    } else {
        Excluded::none()
    };
    let env = Environment::new(obstacles, humans).unwrap();
    let q = random_q(rng, &robot);
    Case { robot, geometry, env, excluded, q }
}

/// Explicit balls per link, each finest ball of `generated` moved and resized a little, and a
/// few more (up to 12 per link, so both the leaf blocks and the pairwise descent are used).
fn scattered_link_spheres(rng: &mut Rng, robot: &Robot, generated: &RobotGeometry) -> RobotGeometry {
    let spheres = generated
        .links
        .iter()
        .map(|tree| {
            let Some(tree) = tree else { return Vec::new() };
            let mut balls: Vec<(Vec3, f64)> = tree
                .leaves()
                .map(|n| (safeplan::math::add(n.center, rng.point(0.02)), n.radius * rng.uniform(0.7, 1.1)))
                .collect();
            for _ in 0..rng.below(5) {
                balls.push((rng.point(0.2), rng.uniform(0.02, 0.1)));
            }
            balls
        })
        .collect();
    RobotGeometry::from_link_spheres(robot, spheres).unwrap()
}

#[test]
fn hierarchical_distance_equals_brute_force_on_random_scenes() {
    let robots = [builtin::planar3().unwrap(), builtin::puma560().unwrap(), builtin::crs_a465().unwrap()];
    let mut rng = Rng(20240611);
    let (mut collisions, mut agreed) = (0, 0);
    for case_index in 0..cases() {
        let c = random_case(&mut rng, &robots);
        let frames = forward_kinematics(&c.robot, &c.q).unwrap();
        let mut scratch = DistanceScratch::new(&c.geometry);
        let fast = robot_distance(&c.geometry, &frames.links[1..], &c.env, &c.excluded, &mut scratch);
        let slow =
            robot_distance_brute_force(&c.geometry, &frames.links[1..], &c.env, &c.excluded, &mut scratch);
        assert_eq!(fast.collision, slow.collision, "case {case_index}: {fast:?} vs {slow:?}");
        // Below a cap: the same answer where the distance is below it, nothing where not.
        let cap = rng.uniform(0.0, 0.3);
        let links = &frames.links[1..];
        let below = robot_distance_below(&c.geometry, links, &c.env, &c.excluded, cap, &mut scratch);
        if slow.distance < cap || slow.collision {
            assert_eq!(
                (below.collision, below.distance),
                (fast.collision, fast.distance),
                "case {case_index}"
            );
        } else {
            assert_eq!(below, Distance::NOTHING, "case {case_index}: cap {cap}, {slow:?}");
        }
        if fast.distance.is_finite() || slow.distance.is_finite() {
            assert!(
                (fast.distance - slow.distance).abs() <= 1e-12,
                "case {case_index}: {fast:?} vs {slow:?}"
            );
        } else {
            assert_eq!(fast.object, ObjectRef::None);
        }
        collisions += usize::from(fast.collision);
        agreed += 1;
    }
    eprintln!("{agreed} random scenes agree with brute force ({collisions} in collision)");
    // Both kinds of answer occur, so the test exercises both.
    assert!(collisions > agreed / 20 && collisions < agreed, "{collisions} collisions in {agreed}");
}

fn random_cylinder(rng: &mut Rng) -> Shape {
    Shape::Cylinder {
        pose: Pose::new(
            rpy(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)),
            rng.point(1.0),
        ),
        radius: rng.uniform(0.01, 0.3),
        half_height: rng.uniform(0.01, 0.5),
    }
}

/// Cylinders (an exact primitive, covered like a box: no leaf grid, the tree walks), alone or
/// merged with another primitive, against the finest balls by brute force.
#[test]
fn cylinder_obstacles_equal_brute_force() {
    let robots = [builtin::puma560().unwrap(), builtin::crs_a465().unwrap()];
    let mut rng = Rng(1313);
    let (mut collisions, mut agreed) = (0, 0);
    for case_index in 0..cases() / 2 {
        let settings = TreeSettings { levels: 1 + rng.below(5), ..TreeSettings::default() };
        let robot = &robots[rng.below(2)];
        let geometry = RobotGeometry::from_robot(robot, &settings).unwrap();
        let obstacles = (0..1 + rng.below(3))
            .map(|i| {
                let mut shapes = vec![random_cylinder(&mut rng)];
                if rng.below(3) == 0 {
                    shapes.push(random_shape(&mut rng));
                }
                Obstacle::from_shapes(format!("c{i}"), &shapes, &settings).unwrap()
            })
            .collect();
        let env = Environment::new(obstacles, vec![]).unwrap();
        let frames = forward_kinematics(robot, &random_q(&mut rng, robot)).unwrap();
        let mut scratch = DistanceScratch::new(&geometry);
        let none = Excluded::none();
        let fast = robot_distance(&geometry, &frames.links[1..], &env, &none, &mut scratch);
        let slow = robot_distance_brute_force(&geometry, &frames.links[1..], &env, &none, &mut scratch);
        assert_eq!(fast.collision, slow.collision, "case {case_index}: {fast:?} vs {slow:?}");
        assert!((fast.distance - slow.distance).abs() <= 1e-12, "case {case_index}: {fast:?} vs {slow:?}");
        collisions += usize::from(fast.collision);
        agreed += 1;
    }
    assert!(collisions > agreed / 20 && collisions < agreed, "{collisions} collisions in {agreed}");
}

#[test]
fn hierarchical_self_distance_equals_brute_force() {
    let robots = [builtin::puma560().unwrap(), builtin::crs_a465().unwrap()];
    let mut rng = Rng(7);
    for _ in 0..cases() / 4 {
        let robot = &robots[rng.below(2)];
        let settings = TreeSettings { levels: 1 + rng.below(5), ..TreeSettings::default() };
        let geometry = RobotGeometry::from_robot(robot, &settings).unwrap();
        let frames = forward_kinematics(robot, &random_q(&mut rng, robot)).unwrap();
        let mut scratch = DistanceScratch::new(&geometry);
        let fast = self_distance(&geometry, &frames.links[1..], &mut scratch);
        let slow = self_distance_brute_force(&geometry, &frames.links[1..]);
        assert_eq!(fast.collision, slow.collision);
        assert_eq!(self_collides(&geometry, &frames.links[1..], &mut scratch), slow.collision);
        assert!((fast.distance - slow.distance).abs() <= 1e-12, "{fast:?} vs {slow:?}");
    }
}

fn one_ball_robot() -> (Robot, RobotGeometry) {
    let robot = builtin::planar3().unwrap();
    let tree = SphereTree::from_spheres(vec![([0.0; 3], 0.1)]).unwrap();
    let geometry = RobotGeometry::from_trees(&robot, vec![None, None, Some(tree)]).unwrap();
    (robot, geometry)
}

fn ball_env(center: Vec3, radius: f64) -> Environment {
    let o =
        Obstacle::from_shapes("ball", &[Shape::Sphere { center, radius }], &TreeSettings::default()).unwrap();
    Environment::new(vec![o], vec![]).unwrap()
}

fn query(robot: &Robot, geometry: &RobotGeometry, env: &Environment, excluded: &Excluded) -> Distance {
    let frames = forward_kinematics(robot, &[0.0, 0.0, 0.0]).unwrap();
    robot_distance(geometry, &frames.links[1..], env, excluded, &mut DistanceScratch::new(geometry))
}

#[test]
fn distance_is_zero_when_spheres_touch() {
    let (robot, geometry) = one_ball_robot();
    // planar3 at q = 0: the tip (link 3 origin) is at x = 1.05 m.
    let d = query(&robot, &geometry, &ball_env([1.05 + 0.3, 0.0, 0.0], 0.2), &Excluded::none());
    assert!(d.distance.abs() < 1e-12 && !d.collision, "{d:?}");
}

#[test]
fn overlapping_spheres_collide_with_distance_zero_at_the_finest_level() {
    let (robot, geometry) = one_ball_robot();
    let d = query(&robot, &geometry, &ball_env([1.2, 0.0, 0.0], 0.2), &Excluded::none());
    assert!(d.collision && d.distance == 0.0, "{d:?}");
    assert_eq!((d.link, d.object), (2, ObjectRef::Obstacle(0)));
}

#[test]
fn an_empty_environment_has_infinite_distance_and_no_object() {
    let (robot, geometry) = one_ball_robot();
    let d = query(&robot, &geometry, &Environment::default(), &Excluded::none());
    assert_eq!(d, Distance::NOTHING);
}

#[test]
fn clear_level_zero_balls_need_no_decomposition() {
    let robot = builtin::puma560().unwrap();
    let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
    let frames = forward_kinematics(&robot, &robot.home).unwrap();
    let far = ball_env([5.0, 0.0, 0.0], 0.2);
    let d = robot_distance(
        &geometry,
        &frames.links[1..],
        &far,
        &Excluded::none(),
        &mut DistanceScratch::new(&geometry),
    );
    assert_eq!(d.level, 0);
    // A tilted table right under the reaching arm (its box around it overlaps the arm's
    // capsules, the table itself does not) makes the query open finer levels.
    let table = Shape::Cuboid {
        pose: Pose::new(rpy(0.1, 0.0, 0.0), [0.6, 0.0, -0.2]),
        half_extents: [0.4, 0.4, 0.05],
    };
    let near = Environment::new(
        vec![Obstacle::from_shapes("table", &[table], &TreeSettings::default()).unwrap()],
        vec![],
    )
    .unwrap();
    let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let frames = forward_kinematics(&robot, &q).unwrap();
    let d = robot_distance(
        &geometry,
        &frames.links[1..],
        &near,
        &Excluded::none(),
        &mut DistanceScratch::new(&geometry),
    );
    assert!(d.level >= 1 && !d.collision, "{d:?}");
}

#[test]
fn an_excluded_region_is_not_an_obstacle_but_the_rest_of_the_person_is() {
    let (robot, geometry) = one_ball_robot();
    let settings = TreeSettings::default();
    let hand = HumanRegion::from_shapes(
        "right_hand",
        &[Shape::Sphere { center: [1.2, 0.0, 0.0], radius: 0.05 }],
        &settings,
    )
    .unwrap();
    let torso = HumanRegion::from_shapes(
        "torso",
        &[Shape::Sphere { center: [1.8, 0.0, 0.0], radius: 0.2 }],
        &settings,
    )
    .unwrap();
    let person = Human { name: "p".into(), regions: vec![hand, torso], com: [1.8, 0.0, 0.0], points: vec![] };
    let env = Environment::new(vec![], vec![person]).unwrap();
    let all = query(&robot, &geometry, &env, &Excluded::none());
    assert!(all.collision);
    let interactive = query(&robot, &geometry, &env, &Excluded::region(0, "right_hand"));
    assert!(!interactive.collision);
    assert_eq!(interactive.object, ObjectRef::Human { human: 0, region: 1 });
    assert!((interactive.distance - (1.8 - 0.2 - 1.05 - 0.1)).abs() < 1e-12);
}

#[test]
fn an_unknown_excluded_region_is_rejected_with_its_name() {
    let env = Environment::default();
    let err = Excluded::region(0, "tail").validate(&env).unwrap_err();
    assert!(err.to_string().contains("excluded[0].human"), "{err}");
}

#[test]
fn links_without_collision_geometry_get_capsules_along_the_links() {
    let mut robot = builtin::puma560().unwrap();
    for l in &mut robot.links {
        l.collision.clear();
    }
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    assert!(geometry.links.iter().all(|t| t.is_some()));
    // Link 2 (the upper arm, a = 0.4318 m): its root ball spans the link.
    let root = geometry.links[1].as_ref().unwrap().root();
    assert!((root.radius - (0.5 * 0.4318 + settings.link_radius)).abs() < 1e-6, "{root:?}");
}

#[test]
fn wrist_links_in_contact_at_home_are_not_self_pairs() {
    let robot = builtin::puma560().unwrap();
    let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).unwrap();
    assert!(!geometry.self_pairs.contains(&(3, 5)));
    let frames = forward_kinematics(&robot, &robot.home).unwrap();
    let d = self_distance(&geometry, &frames.links[1..], &mut DistanceScratch::new(&geometry));
    assert!(!d.collision, "{d:?}");
}

#[test]
fn a_batch_matches_one_query_per_configuration() {
    let robot = builtin::puma560().unwrap();
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    let env = ball_env([0.5, 0.3, 0.0], 0.2);
    let mut rng = Rng(3);
    let qs: Vec<f64> = (0..20).flat_map(|_| random_q(&mut rng, &robot)).collect();
    let batch =
        distance_batch(&robot, &geometry, &env, &Excluded::none(), &qs, DistanceQuery::Hierarchical).unwrap();
    for (q, d) in qs.chunks(6).zip(&batch) {
        let frames = forward_kinematics(&robot, q).unwrap();
        let one = robot_distance(
            &geometry,
            &frames.links[1..],
            &env,
            &Excluded::none(),
            &mut DistanceScratch::new(&geometry),
        );
        assert_eq!(&one, d);
    }
}

/// A ball grown ulp by ulp to the radius at which brute force first says it touches a link
/// ball: on both sides of that radius the collision flag and the distance agree with brute
/// force bit for bit (grid comparisons are measured again exactly near contact).
#[test]
fn near_contact_the_collision_flag_agrees_with_brute_force_bit_for_bit() {
    let robot = builtin::puma560().unwrap();
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    let mut rng = Rng(99);
    let query = |frames: &safeplan::kinematics::Frames, center: Vec3, radius: f64| {
        let ball = Shape::Sphere { center, radius };
        let env =
            Environment::new(vec![Obstacle::from_shapes("b", &[ball], &settings).unwrap()], vec![]).unwrap();
        let mut scratch = DistanceScratch::new(&geometry);
        let links = &frames.links[1..];
        let fast = robot_distance(&geometry, links, &env, &Excluded::none(), &mut scratch);
        let slow = robot_distance_brute_force(&geometry, links, &env, &Excluded::none(), &mut scratch);
        (fast, slow)
    };
    let mut boundaries = 0;
    for _ in 0..600 {
        let q = random_q(&mut rng, &robot);
        let frames = forward_kinematics(&robot, &q).unwrap();
        // A ball just off a finest ball of a random link, in a random direction.
        let link = rng.below(6);
        let Some(tree) = geometry.links[link].as_ref() else { continue };
        let leaf = tree.leaves().nth(rng.below(tree.leaves().count())).copied().unwrap();
        let c = frames.links[link + 1].transform_point(leaf.center);
        let dir = rng.point(1.0);
        let gap = leaf.radius + rng.uniform(0.03, 0.2);
        let center = safeplan::math::add(c, safeplan::math::scale(gap / safeplan::math::norm(dir), dir));
        let mut radius = gap - leaf.radius - 1e-15;
        let (_, slow) = query(&frames, center, radius);
        if slow.collision || slow.distance > 1e-14 {
            continue; // another part of the robot is nearer
        }
        // Grow by ulps until brute force collides: the flag's boundary.
        while !query(&frames, center, radius).1.collision {
            radius = f64::from_bits(radius.to_bits() + 1);
        }
        for r in [f64::from_bits(radius.to_bits() - 1), radius] {
            let (fast, slow) = query(&frames, center, r);
            assert_eq!((fast.collision, fast.distance), (slow.collision, slow.distance), "radius {r:e}");
        }
        boundaries += 1;
    }
    assert!(boundaries >= 60, "{boundaries} boundaries");
}

/// A box whose rotation is orthonormal only to ~1e-14, hundreds of metres away: its grid's
/// frame is made orthonormal, so the distance still equals brute force to 1e-12 m.
#[test]
fn a_far_box_with_a_slightly_skewed_rotation_still_equals_brute_force() {
    let robot = builtin::planar3().unwrap();
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).unwrap();
    let mut rng = Rng(7);
    for distance in [1.0, 100.0, 400.0] {
        for _ in 0..100 {
            let mut r = rpy(rng.uniform(0.0, 6.0), rng.uniform(0.0, 3.0), rng.uniform(0.0, 6.0));
            for row in r.iter_mut() {
                for v in row.iter_mut() {
                    *v += rng.uniform(-5e-15, 5e-15);
                }
            }
            let dir = rng.point(1.0);
            let center = safeplan::math::scale(distance / safeplan::math::norm(dir), dir);
            let b = Shape::Cuboid { pose: Pose::new(r, center), half_extents: [0.4, 0.3, 0.2] };
            let env =
                Environment::new(vec![Obstacle::from_shapes("b", &[b], &settings).unwrap()], vec![]).unwrap();
            let q = random_q(&mut rng, &robot);
            let frames = forward_kinematics(&robot, &q).unwrap();
            let mut scratch = DistanceScratch::new(&geometry);
            let fast = robot_distance(&geometry, &frames.links[1..], &env, &Excluded::none(), &mut scratch);
            let slow = robot_distance_brute_force(
                &geometry,
                &frames.links[1..],
                &env,
                &Excluded::none(),
                &mut scratch,
            );
            assert!((fast.distance - slow.distance).abs() <= 1e-12, "{distance} m: {fast:?} vs {slow:?}");
        }
    }
}

/// Points on the surface of a box or a cylinder, about `spacing` [m] apart (world frame): an
/// independent reference for the exact measure.
fn surface_points(shape: &Shape, spacing: f64) -> Vec<Vec3> {
    let steps = |length: f64| ((length / spacing).ceil() as usize).max(1);
    let mut local = Vec::new();
    let pose = match shape {
        Shape::Cuboid { pose, half_extents: h } => {
            for k in 0..3 {
                let (u, v) = ((k + 1) % 3, (k + 2) % 3);
                let (nu, nv) = (steps(2.0 * h[u]), steps(2.0 * h[v]));
                for side in [-1.0, 1.0] {
                    for i in 0..=nu {
                        for j in 0..=nv {
                            let mut p = [0.0; 3];
                            p[k] = side * h[k];
                            p[u] = -h[u] + 2.0 * h[u] * i as f64 / nu as f64;
                            p[v] = -h[v] + 2.0 * h[v] * j as f64 / nv as f64;
                            local.push(p);
                        }
                    }
                }
            }
            pose
        }
        Shape::Cylinder { pose, radius, half_height } => {
            let around = steps(std::f64::consts::TAU * radius);
            let rings = steps(2.0 * half_height);
            let discs = steps(*radius);
            for a in 0..around {
                let (s, c) = (std::f64::consts::TAU * a as f64 / around as f64).sin_cos();
                for i in 0..=rings {
                    let z = -half_height + 2.0 * half_height * i as f64 / rings as f64;
                    local.push([radius * c, radius * s, z]);
                }
                for i in 0..=discs {
                    let r = radius * i as f64 / discs as f64;
                    local.push([r * c, r * s, *half_height]);
                    local.push([r * c, r * s, -half_height]);
                }
            }
            pose
        }
        _ => unreachable!("boxes and cylinders only"),
    };
    local.into_iter().map(|p| pose.transform_point(p)).collect()
}

/// The distance to a box or a cylinder obstacle is the exact distance of the robot's finest
/// balls to the primitive, not to its covering: it equals the distance to points sampled on the
/// primitive's surface (to their spacing), the query equals brute force, and the covering's
/// balls alone would measure less.
#[test]
fn obstacle_distance_is_the_exact_distance_to_its_primitives() {
    let robots = [builtin::puma560().unwrap(), builtin::crs_a465().unwrap()];
    let mut rng = Rng(4242);
    let spacing = 0.005;
    let (mut clear, mut nearer_by_covering) = (0, 0);
    for case_index in 0..cases() / 10 {
        let settings = TreeSettings { levels: 1 + rng.below(5), ..TreeSettings::default() };
        let robot = &robots[rng.below(2)];
        let geometry = RobotGeometry::from_robot(robot, &settings).unwrap();
        let shape = if rng.below(2) == 0 {
            random_cylinder(&mut rng)
        } else {
            Shape::Cuboid {
                pose: Pose::new(rpy(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), 0.0), rng.point(1.0)),
                half_extents: [rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4), rng.uniform(0.01, 0.4)],
            }
        };
        let obstacle = Obstacle::from_shapes("o", std::slice::from_ref(&shape), &settings).unwrap();
        let covering = Obstacle::from_tree(
            "covering",
            SphereTree::from_spheres(obstacle.tree.leaves().map(|n| (n.center, n.radius)).collect()).unwrap(),
        );
        let exact_env = Environment::new(vec![obstacle], vec![]).unwrap();
        let covering_env = Environment::new(vec![covering], vec![]).unwrap();
        let frames = forward_kinematics(robot, &random_q(&mut rng, robot)).unwrap();
        let links = &frames.links[1..];
        let mut scratch = DistanceScratch::new(&geometry);
        let none = Excluded::none();
        let fast = robot_distance(&geometry, links, &exact_env, &none, &mut scratch);
        let slow = robot_distance_brute_force(&geometry, links, &exact_env, &none, &mut scratch);
        assert_eq!(fast.collision, slow.collision, "case {case_index}: {fast:?} vs {slow:?}");
        assert!((fast.distance - slow.distance).abs() <= 1e-12, "case {case_index}: {fast:?} vs {slow:?}");
        let balls = robot_distance(&geometry, links, &covering_env, &none, &mut scratch);
        assert!(balls.distance <= fast.distance + 1e-12, "case {case_index}: {balls:?} vs {fast:?}");
        nearer_by_covering += usize::from(balls.distance < fast.distance - 1e-3 || balls.collision);
        if fast.collision {
            continue;
        }
        // Every finest robot ball against the sampled surface (outside the primitive, the
        // nearest point of a solid is on its surface).
        let mut sampled = f64::INFINITY;
        let points = surface_points(&shape, spacing);
        for (l, tree) in geometry.links.iter().enumerate() {
            let Some(tree) = tree else { continue };
            for leaf in tree.leaves() {
                let c = links[l].transform_point(leaf.center);
                for p in &points {
                    sampled = sampled.min(safeplan::math::distance(c, *p) - leaf.radius);
                }
            }
        }
        assert!(
            sampled >= fast.distance - 1e-12 && sampled <= fast.distance + spacing,
            "case {case_index}: sampled {sampled} vs {fast:?}"
        );
        clear += 1;
    }
    assert!(clear > 10 && nearer_by_covering > 10, "{clear} clear, {nearer_by_covering} nearer by covering");
}

/// A ball 1 mm off a box's face, or a cylinder's side, is clear by 1 mm; the balls covering
/// the same box, standing out of its face, touch it.
#[test]
fn a_ball_beside_a_box_face_or_a_cylinder_side_is_clear_by_its_true_gap() {
    let (robot, geometry) = one_ball_robot();
    // planar3 at q = 0: the tip ball (radius 0.1) is centred at x = 1.05 m.
    let gap = 1e-3;
    let face = 1.05 + 0.1 + gap;
    let settings = TreeSettings::default();
    let shapes = [
        Shape::Cuboid {
            pose: Pose::from_translation([face + 0.2, 0.1, 0.05]),
            half_extents: [0.2, 0.3, 0.25],
        },
        Shape::Cylinder {
            pose: Pose::from_translation([face + 0.2, 0.0, 0.1]),
            radius: 0.2,
            half_height: 0.3,
        },
    ];
    for shape in shapes {
        let obstacle = Obstacle::from_shapes("o", std::slice::from_ref(&shape), &settings).unwrap();
        let covering =
            SphereTree::from_spheres(obstacle.tree.leaves().map(|n| (n.center, n.radius)).collect());
        let env = Environment::new(vec![obstacle], vec![]).unwrap();
        let d = query(&robot, &geometry, &env, &Excluded::none());
        assert!(!d.collision && (d.distance - gap).abs() < 1e-12, "{shape:?}: {d:?}");
        let balls =
            Environment::new(vec![Obstacle::from_tree("covering", covering.unwrap())], vec![]).unwrap();
        assert!(query(&robot, &geometry, &balls, &Excluded::none()).collision, "{shape:?}");
    }
}
