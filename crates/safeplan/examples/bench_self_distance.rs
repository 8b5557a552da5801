//! The self queries (`self_distance`, `self_collides`, `self_clearance_scaled`,
//! `self_motion_ends`) of the PUMA560 (seldom in self-collision) and the CRS A465 (a quarter of
//! its configurations are), timed in Rust alone over seeded configurations, FK excluded.
//! `cargo run --release --example bench_self_distance` prints median and p90 per configuration;
//! `-- --callgrind` runs each query once over every configuration, for
//! `valgrind --tool=callgrind`, and `-- --callgrind --dump FILE` also writes each
//! configuration's answers (distances as bits) to FILE, to compare engine variants bit for bit.
//!
//! A motion is a configuration and a short step (a twentieth of the way) toward the next one:
//! its pair bounds (`pair_motion_bounds`) are the scales of `self_clearance_scaled` and the
//! bounds of `self_motion_ends`, as the planners check an edge.

mod common;
use common::{configurations, machine, time};
use safeplan::geometry::{
    self_clearance_scaled, self_collides, self_distance, self_motion_ends, Distance, DistanceScratch,
    RobotGeometry, TreeSettings,
};
use safeplan::kinematics::{forward_kinematics_into, Frames};
use safeplan::math::Pose;
use safeplan::planning::scene::{link_reach_bounds, pair_motion_bounds};
use safeplan::robot::builtin::{crs_a465, puma560};
use safeplan::Robot;

/// Motions per run.
const N: usize = 5_000;
/// Seed of the random configurations (ours).
const SEED: u64 = 20261220;
/// How far each motion steps toward the next configuration (ours).
const STEP: f64 = 0.05;
/// The cap of `self_clearance_scaled`, in units of the pair bounds (ours: a little above the
/// 1 that certifies an edge).
const CAP: f64 = 2.0;

/// The posed links at both ends of each motion and each motion's pair bounds.
struct Motions {
    a: Vec<Vec<Pose>>,
    b: Vec<Vec<Pose>>,
    bounds: Vec<Vec<f64>>,
}

/// Each query's answer for one motion.
#[derive(PartialEq)]
struct Answers {
    distance: Distance,
    collides: bool,
    clearance: f64,
    ends: Option<(f64, f64)>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dump_path = args.iter().position(|a| a == "--dump").and_then(|i| args.get(i + 1));
    let robots = [("PUMA560", puma560()), ("CRS A465", crs_a465())];
    let mut dumped = String::new();
    for (name, robot) in robots {
        let robot = robot.expect("built-in model is valid");
        let geometry = RobotGeometry::from_robot(&robot, &TreeSettings::default()).expect("valid geometry");
        let motions = motions(&robot, &geometry);
        if args.iter().any(|a| a == "--callgrind") {
            let answers = answer(&geometry, &motions);
            let collisions = answers.iter().filter(|a| a.collides).count();
            let pairs = geometry.self_pairs.len();
            println!("{name}: {N} motions, {pairs} self pairs: {collisions} in self-collision");
            if dump_path.is_some() {
                dumped += &dump(&answers);
            }
        } else {
            print_times(name, &geometry, &motions);
        }
    }
    if let Some(path) = dump_path {
        std::fs::write(path, dumped).expect("writable dump file");
    }
}

/// The median and p90 of each query over the motions of one robot.
fn print_times(name: &str, geometry: &RobotGeometry, motions: &Motions) {
    let mut scratch = DistanceScratch::new(geometry);
    let mut ends_scratch = DistanceScratch::new(geometry);
    let distance = time(N, || {
        motions.a.iter().for_each(|a| {
            std::hint::black_box(self_distance(geometry, a, &mut scratch));
        })
    });
    let collides = time(N, || {
        motions.a.iter().for_each(|a| {
            std::hint::black_box(self_collides(geometry, a, &mut scratch));
        })
    });
    let clearance = time(N, || {
        motions.a.iter().zip(&motions.bounds).for_each(|(a, s)| {
            std::hint::black_box(self_clearance_scaled(geometry, a, s, CAP, &mut scratch));
        })
    });
    let mut bounds = motions.bounds.clone();
    let ends = time(N, || {
        for ((a, b), (s, out)) in motions.a.iter().zip(&motions.b).zip(motions.bounds.iter().zip(&mut bounds))
        {
            out.copy_from_slice(s);
            let scratches = (&mut ends_scratch, &mut scratch);
            std::hint::black_box(self_motion_ends(geometry, (a, b), out, scratches));
        }
    });
    println!("{name} self queries, one core ({}), ns per configuration (FK excluded):", machine());
    println!("{:<24} {:>8} {:>8} {:>8}", "query", "configs", "median", "p90");
    for (query, (median, p90)) in [
        ("self_distance", distance),
        ("self_collides", collides),
        ("self_clearance_scaled", clearance),
        ("self_motion_ends", ends),
    ] {
        println!("{query:<24} {N:>8} {median:>8.0} {p90:>8.0}");
    }
}

/// Every query once per motion, in the order the timed runs use.
fn answer(geometry: &RobotGeometry, motions: &Motions) -> Vec<Answers> {
    let mut scratch = DistanceScratch::new(geometry);
    let mut ends_scratch = DistanceScratch::new(geometry);
    let mut out = Vec::with_capacity(N);
    for ((a, b), s) in motions.a.iter().zip(&motions.b).zip(&motions.bounds) {
        let distance = self_distance(geometry, a, &mut scratch);
        let collides = self_collides(geometry, a, &mut scratch);
        let clearance = self_clearance_scaled(geometry, a, s, CAP, &mut scratch);
        let mut bounds = s.clone();
        let ends = self_motion_ends(geometry, (a, b), &mut bounds, (&mut ends_scratch, &mut scratch));
        out.push(Answers { distance, collides, clearance, ends });
    }
    out
}

/// One line per motion: the self distance (as bits), link, object, level and collision, then
/// self_collides, the scaled clearance (bits) and the ends (bits, or "none").
fn dump(answers: &[Answers]) -> String {
    let line = |a: &Answers| {
        let d = &a.distance;
        let ends = a.ends.map_or("none".to_string(), |(x, y)| format!("{} {}", x.to_bits(), y.to_bits()));
        format!(
            "{} {} {:?} {} {} {} {} {ends}\n",
            d.distance.to_bits(),
            d.link,
            d.object,
            d.level,
            d.collision,
            a.collides,
            a.clearance.to_bits()
        )
    };
    answers.iter().map(line).collect()
}

/// `N` seeded motions: configurations uniform within the joint limits, each stepping `STEP`
/// of the way toward the next.
fn motions(robot: &Robot, geometry: &RobotGeometry) -> Motions {
    let dof = robot.dof();
    let q = configurations(robot, N + 1, SEED);
    let reach = link_reach_bounds(robot, geometry);
    let mut frames = Frames::new(robot);
    let mut posed = |q: &[f64]| {
        forward_kinematics_into(robot, q, &mut frames);
        frames.links[1..].to_vec()
    };
    let mut m = Motions { a: Vec::new(), b: Vec::new(), bounds: Vec::new() };
    for k in 0..N {
        let (qa, next) = (&q[k * dof..(k + 1) * dof], &q[(k + 1) * dof..(k + 2) * dof]);
        let qb: Vec<f64> = qa.iter().zip(next).map(|(a, n)| a + STEP * (n - a)).collect();
        let mut bounds = vec![0.0; geometry.self_pairs.len()];
        pair_motion_bounds(&geometry.self_pairs, &reach, qa, &qb, &mut bounds);
        m.a.push(posed(qa));
        m.b.push(posed(&qb));
        m.bounds.push(bounds);
    }
    m
}
