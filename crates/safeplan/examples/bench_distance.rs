//! FK + `robot_distance` for the PUMA560 against a seated person (14 regions) and a table,
//! timed in Rust alone (no Python), beside brute force: the scene of `safeplan bench distance`.
//! `cargo run --release --example bench_distance` prints median and p90 per configuration of
//! `distance_batch` (what the Python binding runs), of one `forward_kinematics_into` +
//! `robot_distance` call per configuration (what the planner runs), and of brute force;
//! `-- --callgrind` runs one `distance_batch` only, for `valgrind --tool=callgrind`, and
//! `-- --callgrind --dump FILE` also writes each configuration's result (distance bits,
//! object, link, level, collision) to FILE, to compare engine variants bit for bit.
//!
//! The person is `sp.Human.seated(position=[1.15, 0.1, -0.66], facing=[-1, 0, 0],
//! right_hand=[0.7, 0.25, 0.05])` as the Python package builds it (its regions' primitives,
//! printed by `Human._core_args()`, rounded to 0.1 mm); the table is the bench's box.

mod common;
use common::{configurations, machine, time};
use safeplan::geometry::{
    distance_batch, robot_distance, robot_distance_brute_force, Distance, DistanceQuery, DistanceScratch,
    Environment, Excluded, Human, HumanRegion, Obstacle, RobotGeometry, Shape, TreeSettings,
};
use safeplan::kinematics::{forward_kinematics_into, Frames};
use safeplan::math::{Mat3, Pose, Vec3};
use safeplan::robot::builtin::puma560;
use safeplan::Robot;

/// Configurations per hierarchical batch.
const N: usize = 20_000;
/// Configurations per brute-force batch.
const N_BRUTE: usize = 500;
/// Seed of the random configurations (ours).
const SEED: u64 = 20240611;
/// The person's torso and pelvis boxes face -x: their axes are the world's turned about z by pi.
const FACING_MINUS_X: Mat3 = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];

fn main() {
    let robot = puma560().expect("built-in model is valid");
    let settings = TreeSettings::default();
    let geometry = RobotGeometry::from_robot(&robot, &settings).expect("valid geometry");
    let env = scene(&settings);
    let q = configurations(&robot, N, SEED);
    let mut out = Vec::with_capacity(N);
    let args: Vec<String> = std::env::args().collect();
    let batched = || {
        distance_batch(&robot, &geometry, &env, &Excluded::none(), &q, DistanceQuery::Hierarchical)
            .expect("valid batch")
    };
    if args.iter().any(|a| a == "--callgrind") {
        let results = batched();
        let collisions = results.iter().filter(|d| d.collision).count();
        println!("one batch of {N}: {collisions} in collision");
        if let Some(path) = args.iter().position(|a| a == "--dump").and_then(|i| args.get(i + 1)) {
            std::fs::write(path, dump(&results)).expect("writable dump file");
        }
        return;
    }
    let mut batch_out = Vec::new();
    let fast_batch = time(N, || batch_out = batched());
    let fast = time(N, || calls(&robot, &geometry, &env, &q, robot_distance, &mut out));
    let same = batch_out == out;
    let fast_out = out.clone();
    let slow = time(N_BRUTE, || {
        calls(&robot, &geometry, &env, &q[..N_BRUTE * 6], robot_distance_brute_force, &mut out)
    });
    let worst = fast_out.iter().zip(&out).map(|(a, b)| (a.distance - b.distance).abs()).fold(0.0, f64::max);
    let flags = fast_out.iter().zip(&out).all(|(a, b)| a.collision == b.collision);
    println!("PUMA560 vs a seated person and a table, one core ({}), ns per configuration:", machine());
    println!("{:<36} {:>8} {:>8} {:>8}", "query (FK included)", "configs", "median", "p90");
    println!("{:<36} {:>8} {:>8.0} {:>8.0}", "distance_batch", N, fast_batch.0, fast_batch.1);
    println!("{:<36} {:>8} {:>8.0} {:>8.0}", "robot_distance, one call each", N, fast.0, fast.1);
    println!("{:<36} {:>8} {:>8.0} {:>8.0}", "robot_distance_brute_force", N_BRUTE, slow.0, slow.1);
    println!("batch equals one call each: {same}");
    println!("max |difference| on {N_BRUTE}: {worst:.1e} m; collision flags agree: {flags}");
}

/// One line per result: distance (as bits), object, link, level, collision.
fn dump(results: &[Distance]) -> String {
    let line = |d: &Distance| {
        format!("{} {:?} {} {} {}\n", d.distance.to_bits(), d.object, d.link, d.level, d.collision)
    };
    results.iter().map(line).collect()
}

type Query = fn(&RobotGeometry, &[Pose], &Environment, &Excluded, &mut DistanceScratch) -> Distance;

/// `query` once per configuration of `q`, after `forward_kinematics_into`, as the planner runs it.
fn calls(
    robot: &Robot,
    geometry: &RobotGeometry,
    env: &Environment,
    q: &[f64],
    query: Query,
    out: &mut Vec<Distance>,
) {
    out.clear();
    let mut frames = Frames::new(robot);
    let mut scratch = DistanceScratch::new(geometry);
    let excluded = Excluded::none();
    for qi in q.chunks_exact(robot.dof()) {
        forward_kinematics_into(robot, qi, &mut frames);
        out.push(query(geometry, &frames.links[1..], env, &excluded, &mut scratch));
    }
}

fn scene(settings: &TreeSettings) -> Environment {
    let table =
        Shape::Cuboid { pose: Pose::from_translation([0.55, -0.65, -0.38]), half_extents: [0.3, 0.3, 0.28] };
    let table = Obstacle::from_shapes("table", &[table], settings).expect("valid table");
    let region =
        |name: &str, shape: Shape| HumanRegion::from_shapes(name, &[shape], settings).expect("valid region");
    let capsule = |a: Vec3, b: Vec3, radius: f64| Shape::Capsule { a, b, radius };
    let boxed = |center: Vec3, half_extents: Vec3| Shape::Cuboid {
        pose: Pose::new(FACING_MINUS_X, center),
        half_extents,
    };
    let regions = vec![
        region("head", Shape::Sphere { center: [1.15, 0.1, 0.5888], radius: 0.115 }),
        region("neck", capsule([1.15, 0.1, 0.384], [1.15, 0.1, 0.475], 0.06)),
        region("torso", boxed([1.15, 0.1, 0.2107], [0.11, 0.175, 0.1732])),
        region("pelvis", boxed([1.15, 0.1, -0.06], [0.11, 0.1671, 0.0975])),
        region("right_upper_arm", capsule([1.15, 0.275, 0.384], [1.0005, 0.3507, 0.105], 0.05)),
        region("left_upper_arm", capsule([1.15, -0.075, 0.384], [1.15, -0.075, 0.0585], 0.05)),
        region("right_forearm", capsule([1.0005, 0.3507, 0.105], [0.8552, 0.302, 0.0784], 0.04)),
        region("left_forearm", capsule([1.15, -0.075, 0.0585], [0.9945, -0.075, 0.0585], 0.04)),
        region("right_hand", capsule([0.8552, 0.302, 0.0784], [0.6382, 0.2293, 0.0387], 0.045)),
        region("left_hand", capsule([0.9945, -0.075, 0.0585], [0.7622, -0.075, 0.0585], 0.045)),
        region("right_thigh", capsule([1.15, 0.1875, -0.12], [0.7213, 0.1875, -0.12], 0.075)),
        region("left_thigh", capsule([1.15, 0.0125, -0.12], [0.7213, 0.0125, -0.12], 0.075)),
        region("right_lower_leg", capsule([0.7213, 0.1875, -0.12], [0.7213, 0.1875, -0.5505], 0.055)),
        region("left_lower_leg", capsule([0.7213, 0.0125, -0.12], [0.7213, 0.0125, -0.5505], 0.055)),
    ];
    let person = Human { name: "person".into(), regions, com: [1.0368, 0.1017, 0.0424], points: Vec::new() };
    Environment::new(vec![table], vec![person]).expect("valid scene")
}
