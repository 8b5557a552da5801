//! FK + CoM + I_b + the inertia measure for the PUMA560 over a batch, timed in Rust alone (no
//! Python): the lane kernel of `mass_properties_batch` beside the scalar path it replaces.
//! `cargo run --release --example bench_kinematics` prints median and p90 per configuration;
//! `-- --callgrind` runs one kernel batch only, for `valgrind --tool=callgrind`.

mod common;
use common::{machine, time};
use safeplan::batch::{mass_properties_batch, MassPropertiesOut};
use safeplan::inertia::{inertia_measure, mass_properties};
use safeplan::kinematics::{forward_kinematics_into, Frames};
use safeplan::robot::builtin::puma560;
use safeplan::Robot;

/// Configurations per batch.
const N: usize = 100_000;

fn main() {
    let robot = puma560().expect("built-in model is valid");
    let mut rng = safeplan::math::Lcg(12345);
    let q: Vec<f64> = (0..N * 6).map(|_| (rng.unit() - 0.5) * 5.0).collect();
    let mut out = Buffers::new(N);
    if std::env::args().any(|a| a == "--callgrind") {
        kernel(&robot, &q, &mut out);
        println!("one batch of {N}: com[0] = {:?}", &out.com[..3]);
        return;
    }
    let kernel_ns = time(N, || kernel(&robot, &q, &mut out));
    let check = out.measure.iter().sum::<f64>();
    let scalar_ns = time(N, || scalar_path(&robot, &q, &mut out));
    println!("PUMA560, N = {N}, one core ({}), ns per configuration:", machine());
    println!("{:<44} {:>8} {:>8}", "variant", "median", "p90");
    println!(
        "{:<44} {:>8.0} {:>8.0}",
        "scalar path (FK + mass_properties + measure)", scalar_ns.0, scalar_ns.1
    );
    println!("{:<44} {:>8.0} {:>8.0}", "mass_properties_batch (lane kernel)", kernel_ns.0, kernel_ns.1);
    let drift = (out.measure.iter().sum::<f64>() - check).abs();
    println!("(sum of measures differs by {drift:.1e} between the two)");
}

struct Buffers {
    com: Vec<f64>,
    base_inertia: Vec<f64>,
    measure: Vec<f64>,
}

impl Buffers {
    fn new(n: usize) -> Buffers {
        Buffers { com: vec![0.0; 3 * n], base_inertia: vec![0.0; 9 * n], measure: vec![0.0; n] }
    }
}

fn kernel(robot: &Robot, q: &[f64], out: &mut Buffers) {
    let o = MassPropertiesOut {
        com: &mut out.com,
        base_inertia: &mut out.base_inertia,
        measure: &mut out.measure,
    };
    mass_properties_batch(robot, q, o).expect("valid batch");
}

fn scalar_path(robot: &Robot, q: &[f64], out: &mut Buffers) {
    let mut frames = Frames::new(robot);
    for (i, qi) in q.chunks_exact(robot.dof()).enumerate() {
        forward_kinematics_into(robot, qi, &mut frames);
        let mp = mass_properties(robot, &frames);
        out.com[3 * i..3 * i + 3].copy_from_slice(&mp.com);
        for r in 0..3 {
            out.base_inertia[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(&mp.base_inertia[r]);
        }
        out.measure[i] = inertia_measure(robot, &frames, &mp.base_inertia);
    }
}
