//! The distance query on a random scene and configuration, now and then with links allowed to
//! touch obstacles whole or in part (a URDF arm whose moving links have merged parts): the
//! branch and bound must equal brute force over the finest balls (distance to 1e-12 m, the
//! collision flag exactly), for the environment and for self-distance, one query at a time and
//! in a batch.

use safeplan::geometry::{
    distance_batch, robot_distance, robot_distance_brute_force, self_distance, self_distance_brute_force,
    DistanceQuery, DistanceScratch, Environment, Excluded, ObjectRef,
};
use safeplan::kinematics::forward_kinematics;

use super::input::Input;
use super::scene;

/// Ours: levels of the fuzzed trees (deeper ones only slow the fuzzer down; the engine's
/// test `distance.rs` covers levels up to 5).
const MAX_FUZZ_LEVELS: usize = 3;
/// Tolerance of the comparison with brute force [m], as in `crates/safeplan/tests/distance.rs`.
const TOLERANCE: f64 = 1e-12;

/// Builds a scene, poses the robot and compares the hierarchical query with brute force.
pub fn distance_query(data: &[u8]) {
    let mut input = Input::new(data);
    let settings = scene::tree_settings(&mut input, MAX_FUZZ_LEVELS);
    let arm = scene::robot_with_geometry(&mut input, 3, &settings);
    let mut env = scene::environment(&mut input, &settings);
    let excluded = excluded(&mut input, &env);
    let mut q = scene::configuration(&mut input, &arm.0);
    // Drawn after the scene and the configuration, so the seeds read as before up to here.
    let arm = if input.one_in(4) {
        let merged = scene::merged_arm_with_geometry(&settings);
        q = scene::configuration(&mut input, &merged.0);
        merged
    } else {
        arm
    };
    let (robot, geometry) = (&*arm.0, &*arm.1);
    scene::allow_contacts(&mut input, &mut env, robot);
    let frames = forward_kinematics(robot, &q).expect("q is within the limits");
    let links = &frames.links[1..];
    let mut scratch = DistanceScratch::new(geometry);
    let fast = robot_distance(geometry, links, &env, &excluded, &mut scratch);
    let slow = robot_distance_brute_force(geometry, links, &env, &excluded, &mut scratch);
    assert_eq!(fast.collision, slow.collision, "{q:?}: {fast:?} vs {slow:?}");
    assert!(agree(fast.distance, slow.distance), "{q:?}: {fast:?} vs {slow:?}");
    if let ObjectRef::Obstacle(o) = fast.object {
        assert!(env.obstacles[o].measured_with(fast.link), "{q:?}: {fast:?} is allowed to touch");
    }
    let fast_self = self_distance(geometry, links, &mut scratch);
    let slow_self = self_distance_brute_force(geometry, links);
    assert_eq!(fast_self.collision, slow_self.collision, "{q:?}: {fast_self:?} vs {slow_self:?}");
    assert!(agree(fast_self.distance, slow_self.distance), "{q:?}: {fast_self:?} vs {slow_self:?}");
    let batch = distance_batch(robot, geometry, &env, &excluded, &q, DistanceQuery::Hierarchical)
        .expect("one valid configuration");
    assert_eq!(batch[0], fast, "{q:?}");
}

/// Equal to `TOLERANCE`, or to a few ulps of the distance: objects may lie up to
/// `MAX_COORDINATE` (1e6 m) away, where one ulp is 1.2e-10 m and the two queries round apart
/// (found by fuzzing: 999999.1460547177 vs ...178 m).
fn agree(a: f64, b: f64) -> bool {
    let ulps = 4.0 * f64::EPSILON * a.abs().max(b.abs());
    (a.is_infinite() && b.is_infinite()) || (a - b).abs() <= TOLERANCE.max(ulps)
}

/// Now and then one region of a person left out, as in an interactive segment.
fn excluded(input: &mut Input, env: &Environment) -> Excluded {
    let Some((i, h)) = env.humans.iter().enumerate().find(|(_, h)| !h.regions.is_empty()) else {
        return Excluded::none();
    };
    if input.one_in(2) {
        return Excluded::none();
    }
    Excluded::region(i, h.regions[input.below(h.regions.len())].name.clone())
}
